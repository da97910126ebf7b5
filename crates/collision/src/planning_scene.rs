//! MoveIt's `moveit_msgs/PlanningScene` message as YAML (`.yaml`, `.yml`), as ROS users
//! save it (`ros2 topic echo`, MoveIt's scene export) and benchmark suites ship it.
//!
//! Read: `name`; `world: collision_objects:`, each with `id`, `header: frame_id:`, an
//! object `pose` (newer messages; shapes are relative to it), `primitives` (`type` as
//! MoveIt's number, BOX 1, SPHERE 2, CYLINDER 3, CONE 4, or its name; `dimensions` in
//! MoveIt's order: box `[x, y, z]` full extents, sphere `[radius]`, cylinder and cone
//! `[height, radius]`, along z) with `primitive_poses`, `meshes` (inline `vertices`
//! `{x, y, z}` and `triangles` `{vertex_indices: [i, j, k]}`; each becomes its convex
//! hull, as in `.scene` files) with `mesh_poses`, and `operation` (ADD 0 or APPEND 2;
//! APPEND adds shapes to the object of that id); `robot_state: attached_collision_objects:`
//! (`link_name`, `object`, `touch_links`) become attached objects; and
//! `fixed_frame_transforms` name frames that objects may be placed in; and the allowed
//! pairs of `allowed_collision_matrix` (rows as `enabled: [...]` or as plain lists, as
//! MotionBenchMaker writes them) are allowed pairs, links with links included, where
//! both names are links of the robot or objects of the scene (see
//! [`Scene::matrix_allowed`]). Poses are `position` and `orientation` as mappings
//! (`{x, y, z}`, `{x, y, z, w}`, missing fields 0 as in the message) or as lists of every
//! component in order (`[x, y, z]`, `[x, y, z, w]`, as MotionBenchMaker and robowflex
//! write them); any other form is refused with its line. As MoveIt does, a quaternion
//! is normalised, and an all-zero one is the identity (with a note).
//!
//! Frames: the world frame is `world` (or empty); a frame given by
//! `fixed_frame_transforms` is placed by them; any other frame must be the robot's root
//! link (which a PlanningScene file places at the world origin), checked when the scene
//! meets a robot. Attached objects are in their link's frame.
//!
//! Refused with the line, rather than misread: planes, a non-empty octomap, REMOVE and
//! MOVE operations. What is read but not used (the robot's joint state, link padding and
//! scale, the matrix's default entries, weights) is said in a note when it holds a value
//! that would matter.

use crate::moveit::inline_mesh;
use crate::scene::{Attached, Object, Scene, ShapeDims, shape};
use loadplan_robot::geometry::CollisionGeometry;
use loadplan_robot::yaml::{self, Yaml, YamlValue};
use loadplan_robot::{FileError, Isometry, Location, nalgebra as na};
use parry3d_f64::math::Vector;
use std::collections::BTreeMap;
use std::path::Path;

/// The reader's state: the file, frames known so far and notes.
struct Reader<'a> {
    path: &'a Path,
    frames: BTreeMap<String, Isometry>,
    notes: Vec<String>,
}

const EMPTY: &[Yaml] = &[];

impl Reader<'_> {
    fn error(&self, line: u32, message: String) -> FileError {
        FileError::Parse {
            at: Location::new(self.path, Some(line)),
            message,
        }
    }

    fn note(&mut self, line: u32, message: String) {
        self.notes
            .push(format!("{}:{line}: {message}", self.path.display()));
    }

    /// The items of a list entry (none when absent or null).
    fn list<'y>(&self, parent: &'y Yaml, key: &str) -> Result<&'y [Yaml], FileError> {
        match parent.get(key) {
            None => Ok(EMPTY),
            Some(Yaml {
                value: YamlValue::Null,
                ..
            }) => Ok(EMPTY),
            Some(Yaml {
                value: YamlValue::List(items),
                ..
            }) => Ok(items),
            Some(other) => Err(self.error(other.line, format!("'{key}' must be a list"))),
        }
    }

    /// A list entry of names (none when absent).
    fn names(&self, parent: &Yaml, key: &str) -> Result<Vec<String>, FileError> {
        self.list(parent, key)?
            .iter()
            .map(|n| match &n.value {
                YamlValue::Str(s) => Ok(s.clone()),
                _ => Err(self.error(n.line, format!("'{key}' must be a list of names"))),
            })
            .collect()
    }

    /// A text entry (empty when absent).
    fn text<'y>(&self, parent: &'y Yaml, key: &str) -> Result<&'y str, FileError> {
        match parent.get(key).map(|y| (&y.value, y.line)) {
            None | Some((YamlValue::Null, _)) => Ok(""),
            Some((YamlValue::Str(s), _)) => Ok(s),
            Some((_, line)) => Err(self.error(line, format!("'{key}' must be text"))),
        }
    }

    /// The components of the field `key` (see [`Yaml::components`]); all zero when
    /// absent.
    fn components<const N: usize>(
        &self,
        key: &str,
        y: Option<&Yaml>,
        names: [&str; N],
    ) -> Result<[f64; N], FileError> {
        y.map_or(Ok([0.0; N]), |y| {
            y.components(key, names)
                .map_err(|e| self.error(e.line, e.message))
        })
    }

    /// A point or vector (`position`, `translation`, a mesh vertex): see
    /// [`Reader::components`].
    fn vector(&self, key: &str, y: Option<&Yaml>) -> Result<[f64; 3], FileError> {
        self.components(key, y, ["x", "y", "z"])
    }

    /// A quaternion `{x, y, z, w}` or `[x, y, z, w]` as MoveIt reads it: normalised, all
    /// zero (or absent) the identity.
    fn rotation(
        &mut self,
        key: &str,
        y: Option<&Yaml>,
    ) -> Result<na::UnitQuaternion<f64>, FileError> {
        let Some(q) = y else {
            return Ok(na::UnitQuaternion::identity());
        };
        let [x, yy, z, w] = self.components(key, Some(q), ["x", "y", "z", "w"])?;
        let norm = (x * x + yy * yy + z * z + w * w).sqrt();
        if norm == 0.0 {
            self.note(
                q.line,
                "an all-zero quaternion is read as the identity, as MoveIt does".into(),
            );
            return Ok(na::UnitQuaternion::identity());
        }
        if (norm - 1.0).abs() > 1e-3 {
            self.note(
                q.line,
                format!("a quaternion of norm {norm:.6} is normalised, as MoveIt does"),
            );
        }
        Ok(na::UnitQuaternion::from_quaternion(na::Quaternion::new(
            w, x, yy, z,
        )))
    }

    /// A `geometry_msgs/Pose` (`position`, `orientation`); identity when absent or null.
    fn pose(&mut self, y: Option<&Yaml>) -> Result<Isometry, FileError> {
        let Some(p) = y else {
            return Ok(Isometry::identity());
        };
        match &p.value {
            YamlValue::Null => return Ok(Isometry::identity()),
            YamlValue::Map(entries) => {
                if let Some((k, v)) = entries
                    .iter()
                    .find(|(k, _)| k != "position" && k != "orientation")
                {
                    return Err(self.error(
                        v.line,
                        format!("a pose has position and orientation, not '{k}'"),
                    ));
                }
            }
            _ => {
                return Err(self.error(
                    p.line,
                    "a pose is a mapping with position and orientation".into(),
                ));
            }
        }
        let [x, yy, z] = self.vector("position", p.get("position"))?;
        let rotation = self.rotation("orientation", p.get("orientation"))?;
        Ok(Isometry::from_parts(
            na::Translation3::new(x, yy, z),
            rotation,
        ))
    }

    /// `fixed_frame_transforms`: each child frame placed in the world through a parent
    /// already known (in any order).
    fn read_frames(&mut self, root: &Yaml) -> Result<(), FileError> {
        let mut pending: Vec<(String, String, Isometry, u32)> = Vec::new();
        for t in self.list(root, "fixed_frame_transforms")? {
            let parent = self.text(t.get("header").unwrap_or(t), "frame_id")?;
            let child = self.text(t, "child_frame_id")?;
            let transform = t.get("transform");
            let [x, y, z] =
                self.vector("translation", transform.and_then(|t| t.get("translation")))?;
            let rotation = self.rotation("rotation", transform.and_then(|t| t.get("rotation")))?;
            let pose = Isometry::from_parts(na::Translation3::new(x, y, z), rotation);
            pending.push((parent.to_string(), child.to_string(), pose, t.line));
        }
        while !pending.is_empty() {
            let before = pending.len();
            let mut rest = Vec::new();
            for (parent, child, pose, line) in pending {
                match self.frame(&parent) {
                    Some(base) if child != parent => {
                        let placed = base * pose;
                        self.frames.insert(child, placed);
                    }
                    // A frame placed in itself (as files write the identity) adds nothing.
                    Some(_) => {}
                    None => rest.push((parent, child, pose, line)),
                }
            }
            if rest.len() == before {
                // Frames relative to a frame of the robot (such as its root link) are
                // the robot's own; objects are placed in them through the root check.
                break;
            }
            pending = rest;
        }
        Ok(())
    }

    /// The shapes of a `moveit_msgs/CollisionObject`, relative to its frame.
    fn shapes(&mut self, o: &Yaml, id: &str) -> Result<Vec<CollisionGeometry>, FileError> {
        let object_pose = self.pose(o.get("pose"))?;
        if let Some(p) = self.list(o, "planes")?.first() {
            return Err(self.error(
                p.line,
                format!(
                    "object '{id}': planes are not supported (a plane is infinite); give a thin box instead"
                ),
            ));
        }
        let mut out = Vec::new();
        let primitives = self.list(o, "primitives")?;
        let poses = self.list(o, "primitive_poses")?;
        self.same_length(
            o,
            id,
            ("primitives", primitives),
            ("primitive_poses", poses),
        )?;
        for (p, pose) in primitives.iter().zip(poses) {
            let origin = object_pose * self.pose(Some(pose))?;
            out.push(self.primitive(p, id, origin)?);
        }
        let meshes = self.list(o, "meshes")?;
        let poses = self.list(o, "mesh_poses")?;
        self.same_length(o, id, ("meshes", meshes), ("mesh_poses", poses))?;
        for (m, pose) in meshes.iter().zip(poses) {
            let origin = object_pose * self.pose(Some(pose))?;
            out.push(self.mesh(m, id, origin)?);
        }
        Ok(out)
    }

    fn same_length(
        &self,
        o: &Yaml,
        id: &str,
        (shapes, a): (&str, &[Yaml]),
        (poses, b): (&str, &[Yaml]),
    ) -> Result<(), FileError> {
        if a.len() == b.len() {
            return Ok(());
        }
        let line = a.first().or(b.first()).map_or(o.line, |y| y.line);
        Err(self.error(
            line,
            format!(
                "object '{id}' has {} {shapes} and {} {poses}: give one pose per shape",
                a.len(),
                b.len()
            ),
        ))
    }

    /// A `shape_msgs/SolidPrimitive` placed at `origin`.
    fn primitive(
        &self,
        p: &Yaml,
        id: &str,
        origin: Isometry,
    ) -> Result<CollisionGeometry, FileError> {
        let kind = match p.get("type").map(|t| (&t.value, t.line)) {
            Some((YamlValue::Int(1), _)) => "box",
            Some((YamlValue::Int(2), _)) => "sphere",
            Some((YamlValue::Int(3), _)) => "cylinder",
            Some((YamlValue::Int(4), _)) => "cone",
            Some((YamlValue::Str(s), line)) => match s.to_ascii_lowercase().as_str() {
                "box" => "box",
                "sphere" => "sphere",
                "cylinder" => "cylinder",
                "cone" => "cone",
                _ => {
                    return Err(self.error(
                        line,
                        format!(
                            "object '{id}': primitive type '{s}': use box (1), sphere (2), cylinder (3) or cone (4)"
                        ),
                    ));
                }
            },
            Some((other, line)) => {
                let given = match other {
                    YamlValue::Int(k) => k.to_string(),
                    YamlValue::Float(x) => x.to_string(),
                    _ => "that is not a number or a name".into(),
                };
                return Err(self.error(
                    line,
                    format!(
                        "object '{id}': primitive type {given}: use box (1), sphere (2), cylinder (3) or cone (4)"
                    ),
                ));
            }
            None => {
                return Err(self.error(p.line, format!("object '{id}': a primitive needs type")));
            }
        };
        let dims_line = p.get("dimensions").map_or(p.line, |d| d.line);
        let dims: Vec<f64> = self
            .list(p, "dimensions")?
            .iter()
            .map(|d| d.as_f64())
            .collect::<Option<_>>()
            .ok_or_else(|| {
                self.error(
                    dims_line,
                    format!("object '{id}': dimensions must be numbers"),
                )
            })?;
        let (needed, order) = match kind {
            "box" => (3, "[x, y, z]"),
            "sphere" => (1, "[radius]"),
            _ => (2, "[height, radius]"),
        };
        if dims.len() != needed {
            return Err(self.error(
                dims_line,
                format!(
                    "object '{id}': a {kind} has {needed} dimension(s) {order}, got {}",
                    dims.len()
                ),
            ));
        }
        let dims = match kind {
            "box" => ShapeDims {
                size: Some([dims[0], dims[1], dims[2]]),
                ..ShapeDims::default()
            },
            "sphere" => ShapeDims {
                radius: Some(dims[0]),
                ..ShapeDims::default()
            },
            _ => ShapeDims {
                length: Some(dims[0]),
                radius: Some(dims[1]),
                ..ShapeDims::default()
            },
        };
        let what = |message: String| self.error(dims_line, format!("object '{id}': {message}"));
        shape(kind, dims, origin, Path::new("."), &what)
    }

    /// A `shape_msgs/Mesh` placed at `origin`, as its convex hull.
    fn mesh(&self, m: &Yaml, id: &str, origin: Isometry) -> Result<CollisionGeometry, FileError> {
        let vertices = self
            .list(m, "vertices")?
            .iter()
            .map(|v| {
                self.vector("vertices", Some(v))
                    .map(|p| Vector::new(p[0], p[1], p[2]))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut triangles = Vec::new();
        for t in self.list(m, "triangles")? {
            let indices = self.list(t, "vertex_indices")?;
            let ok: Option<Vec<u32>> = indices
                .iter()
                .map(|i| match i.value {
                    YamlValue::Int(k) if (0..vertices.len() as i64).contains(&k) => {
                        u32::try_from(k).ok()
                    }
                    _ => None,
                })
                .collect();
            match ok.as_deref() {
                Some(&[a, b, c]) => triangles.push([a, b, c]),
                _ => {
                    return Err(self.error(
                        t.line,
                        format!(
                            "object '{id}': a triangle is three vertex_indices, each 0..{}",
                            vertices.len().saturating_sub(1)
                        ),
                    ));
                }
            }
        }
        inline_mesh(id, vertices, triangles, origin, self.path)
            .map_err(|message| self.error(m.line, format!("object '{id}': {message}")))
    }

    /// Where frame `frame` sits in the world, when the file says; `None` for a frame it
    /// does not place (the robot's root link, checked later).
    fn frame(&self, frame: &str) -> Option<Isometry> {
        match frame.trim_start_matches('/') {
            "" | "world" => Some(Isometry::identity()),
            f => self.frames.get(f).copied(),
        }
    }
}

/// Parses a PlanningScene YAML text; `path` names it in messages.
pub fn parse(text: &str, path: &Path) -> Result<Scene, FileError> {
    let root = yaml::parse(text).map_err(|e| FileError::Parse {
        at: Location::new(path, Some(e.line)),
        message: e.message,
    })?;
    if !matches!(root.value, YamlValue::Map(_)) {
        return Err(FileError::Parse {
            at: Location::new(path, Some(root.line)),
            message: "a PlanningScene is a mapping with 'world: collision_objects:'".into(),
        });
    }
    let mut r = Reader {
        path,
        frames: BTreeMap::new(),
        notes: Vec::new(),
    };
    r.read_frames(&root)?;
    let mut obstacles: Vec<Object> = Vec::new();
    let mut root_frames = Vec::new();
    if let Some(world) = root.get("world") {
        if let Some(octomap) = world.get("octomap").and_then(|o| o.get("octomap")) {
            if let Some(first) = r.list(octomap, "data")?.first() {
                return Err(r.error(
                    first.line,
                    "octomaps are not supported: give the occupied space as boxes or meshes".into(),
                ));
            }
        }
        for o in r.list(world, "collision_objects")? {
            let id = r.text(o, "id")?.to_string();
            if id.is_empty() {
                return Err(r.error(o.line, "a collision object needs an id".into()));
            }
            let append = operation(&r, o, &id)?;
            let frame = r
                .text(o.get("header").unwrap_or(o), "frame_id")?
                .to_string();
            let mut geometry = r.shapes(o, &id)?;
            match r.frame(&frame) {
                Some(base) => {
                    for g in &mut geometry {
                        g.origin = base * g.origin;
                    }
                }
                None => root_frames.push((id.clone(), frame)),
            }
            match obstacles.iter_mut().find(|x| x.name == id) {
                Some(existing) if append => existing.geometry.extend(geometry),
                _ => obstacles.push(Object { name: id, geometry }),
            }
        }
    }
    let mut attached = Vec::new();
    if let Some(state) = root.get("robot_state") {
        if let Some(js) = state.get("joint_state") {
            if let Some(first) = r.list(js, "position")?.first() {
                r.note(
                    first.line,
                    "robot_state's joint positions are not read: a task's keys give the start"
                        .into(),
                );
            }
        }
        for a in r.list(state, "attached_collision_objects")? {
            attached.push(read_attached(&mut r, a)?);
        }
    }
    let differs = |key: &str, field: &str, default: f64| -> Result<bool, FileError> {
        Ok(r.list(&root, key)?.iter().any(|e| {
            e.get(field)
                .and_then(Yaml::as_f64)
                .is_some_and(|v| v != default)
        }))
    };
    for (key, matters) in [
        ("link_padding", differs("link_padding", "padding", 0.0)?),
        ("link_scale", differs("link_scale", "scale", 1.0)?),
    ] {
        if matters {
            let line = root.get(key).map_or(1, |y| y.line);
            r.note(
                line,
                format!("{key} is not read: every pair is checked with the scene's margin"),
            );
        }
    }
    let matrix_allowed = match root.get("allowed_collision_matrix") {
        Some(m) => read_allowed(&mut r, m)?,
        None => Vec::new(),
    };
    let name = match root.get("name").map(|n| &n.value) {
        Some(YamlValue::Str(s)) if !s.is_empty() => s.clone(),
        _ => path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
    };
    let scene = Scene {
        source: path.to_path_buf(),
        name,
        margin: 0.0,
        robot_pose: Isometry::identity(),
        obstacles,
        attached,
        allowed: Vec::new(),
        matrix_allowed,
        root_frames,
        notes: r.notes,
    };
    scene.check_names()?;
    Ok(scene)
}

/// The allowed collision matrix's allowed pairs, as MoveIt reads the message: row `i`
/// of `entry_values` (a list of booleans, or `enabled:` with that list) says for each
/// name `j` whether the pair is allowed; MoveIt reads the values above the diagonal
/// (`j > i`), so the earlier row of a pair decides (a note says where two rows disagree).
/// `default_entry_names` are said in a note, not read.
fn read_allowed(r: &mut Reader<'_>, m: &Yaml) -> Result<Vec<(String, String)>, FileError> {
    let names = r.names(m, "entry_names")?;
    let rows = r.list(m, "entry_values")?;
    if rows.len() != names.len() {
        return Err(r.error(
            m.line,
            format!(
                "allowed_collision_matrix has {} entry_names and {} entry_values: give one row per name",
                names.len(),
                rows.len()
            ),
        ));
    }
    let mut matrix = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let values = match &row.value {
            YamlValue::List(values) => values.as_slice(),
            YamlValue::Map(_) => r.list(row, "enabled")?,
            _ => {
                return Err(r.error(
                    row.line,
                    "a row of entry_values is a list of true/false, or enabled: that list".into(),
                ));
            }
        };
        if values.len() != names.len() {
            return Err(r.error(
                row.line,
                format!(
                    "row '{}' of allowed_collision_matrix has {} values for {} names",
                    names[i],
                    values.len(),
                    names.len()
                ),
            ));
        }
        let row: Vec<bool> = values
            .iter()
            .map(|e| match e.value {
                YamlValue::Bool(b) => Ok(b),
                _ => Err(r.error(e.line, "enabled values must be true or false".into())),
            })
            .collect::<Result<_, _>>()?;
        matrix.push(row);
    }
    let mut allowed = Vec::new();
    let mut disagree = 0;
    for i in 0..names.len() {
        for j in i + 1..names.len() {
            disagree += usize::from(matrix[i][j] != matrix[j][i]);
            if matrix[i][j] {
                allowed.push((names[i].clone(), names[j].clone()));
            }
        }
    }
    if disagree > 0 {
        r.note(
            m.line,
            format!(
                "allowed_collision_matrix: {disagree} pair(s) have different values in their two rows; the earlier row's is used, as MoveIt does"
            ),
        );
    }
    if let Some(d) = r.list(m, "default_entry_names")?.first() {
        r.note(
            d.line,
            "allowed_collision_matrix: default_entry_names are not read; give the pairs as entries"
                .into(),
        );
    }
    Ok(allowed)
}

/// Whether the object's `operation` appends (APPEND) rather than adds (ADD, or none).
fn operation(r: &Reader<'_>, o: &Yaml, id: &str) -> Result<bool, FileError> {
    let Some(op) = o.get("operation") else {
        return Ok(false);
    };
    let word = match &op.value {
        YamlValue::Int(0) => "add",
        YamlValue::Int(2) => "append",
        YamlValue::Int(1) => "remove",
        YamlValue::Int(3) => "move",
        YamlValue::Str(s) => match s.to_ascii_lowercase().as_str() {
            "add" => "add",
            "append" => "append",
            "remove" => "remove",
            "move" => "move",
            _ => "unknown",
        },
        _ => "unknown",
    };
    match word {
        "add" => Ok(false),
        "append" => Ok(true),
        _ => Err(r.error(
            op.line,
            format!(
                "object '{id}': operation {word}: a scene file adds objects (ADD 0, APPEND 2); REMOVE and MOVE edit a scene that is not in the file"
            ),
        )),
    }
}

/// A `moveit_msgs/AttachedCollisionObject`: its object in its link's frame.
fn read_attached(r: &mut Reader<'_>, a: &Yaml) -> Result<Attached, FileError> {
    let link = r.text(a, "link_name")?.to_string();
    let o = a.get("object").unwrap_or(a);
    let id = r.text(o, "id")?.to_string();
    if link.is_empty() || id.is_empty() {
        return Err(r.error(
            a.line,
            "an attached collision object needs link_name and object: id".into(),
        ));
    }
    operation(r, o, &id)?;
    let frame = r.text(o.get("header").unwrap_or(o), "frame_id")?;
    if !frame.is_empty() && frame.trim_start_matches('/') != link {
        return Err(r.error(
            a.line,
            format!(
                "attached object '{id}' is placed in frame '{frame}': give its shapes in the frame of its link '{link}'"
            ),
        ));
    }
    let geometry = r.shapes(o, &id)?;
    if a.get("weight")
        .and_then(Yaml::as_f64)
        .is_some_and(|w| w != 0.0)
    {
        r.note(
            a.line,
            format!(
                "attached object '{id}': weight is not read; give mass in a task's [[attached]] entry"
            ),
        );
    }
    let touch_links = r.names(a, "touch_links")?;
    Ok(Attached {
        object: Object { name: id, geometry },
        link,
        touch_links,
        inertial: None,
    })
}
