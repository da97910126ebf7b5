//! Which reader a scene file goes to, by its extension: MoveIt's `.scene` text format
//! ([`crate::moveit`]), its PlanningScene message in YAML ([`crate::planning_scene`]),
//! JSON, or TOML ([`crate::scene`]). The readers build the scene model; the model knows
//! none of them.

use crate::scene::{Scene, SceneFile};
use loadplan_robot::{FileError, Location};
use std::path::Path;

impl Scene {
    /// Reads a scene: MoveIt's text format for `.scene` files, MoveIt's PlanningScene
    /// message for `.yaml` and `.yml` ([`crate::planning_scene`]), JSON for `.json`,
    /// TOML otherwise.
    pub fn load(path: &Path) -> Result<Scene, FileError> {
        let text = FileError::read_text(path)?;
        let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match extension {
            "scene" => crate::moveit::parse(&text, path),
            "yaml" | "yml" => crate::planning_scene::parse(&text, path),
            "json" => {
                let file: SceneFile =
                    serde_json::from_str(&text).map_err(|e| FileError::Parse {
                        at: Location::new(path, u32::try_from(e.line()).ok()),
                        message: e.to_string(),
                    })?;
                Self::from_file(file, path)
            }
            _ => {
                let file: SceneFile = FileError::parse_toml(path, &text)?;
                Self::from_file(file, path)
            }
        }
    }
}
