//! One way to load what a command works on: a robot, and where the command uses them its
//! SRDF, a scene (with a margin that replaces the scene's) and a trajectory file. The
//! command line and the Python package gather their arguments into an [`Inputs`] and
//! call [`Inputs::load`]; a task file loads the same parts with the same functions
//! ([`apply_margin`], [`read_srdf`]). Every error is a [`TaskError`]: bad input, naming the
//! file and the line or element.
//!
//! The number tables of the command line (trajectory CSVs, pose and joint lists) are read
//! here too, by the `csv` crate.

use crate::TaskError;
use loadplan_collision::{CollisionWorld, DisabledPair, Scene, read_disabled_pairs};
use loadplan_robot::{FileError, LoadOptions, Location, Robot};
use loadplan_trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// What to load: the robot's description (URDF or xacro) with its load options, and the
/// optional parts. Paths are used as given (relative to the working folder).
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// The robot's URDF or xacro file.
    pub robot: PathBuf,
    /// How to load it (chain, packages, meshes, limits, xacro arguments).
    pub options: LoadOptions,
    /// An SRDF whose `<disable_collisions>` pairs are allowed.
    pub srdf: Option<PathBuf>,
    /// The scene (TOML or JSON, a MoveIt `.scene` file, a PlanningScene `.yaml`); none: an
    /// empty scene.
    pub scene: Option<PathBuf>,
    /// A margin (metres, non-negative) that replaces the scene's.
    pub margin: Option<f64>,
    /// A trajectory file for the robot (see [`read_trajectory`]).
    pub trajectory: Option<PathBuf>,
}

/// What [`Inputs::load`] read.
#[derive(Debug)]
pub struct Loaded {
    /// The robot.
    pub robot: Robot,
    /// The scene, with the margin applied (empty when none was named).
    pub scene: Scene,
    /// The SRDF's disabled pairs (none without an SRDF).
    pub disabled: Vec<DisabledPair>,
    /// The SRDF file, for messages about its pairs.
    pub srdf: Option<PathBuf>,
    /// The trajectory, in the robot's active-joint order, when one was named.
    pub trajectory: Option<Trajectory>,
    /// What loading noticed (the scene's notes, a margin replaced), one sentence each.
    pub notes: Vec<String>,
}

impl Inputs {
    /// Inputs of the robot at `robot` alone, loaded with `options`.
    pub fn robot(robot: PathBuf, options: LoadOptions) -> Self {
        Inputs {
            robot,
            options,
            ..Inputs::default()
        }
    }

    /// Loads the robot, then the scene, the SRDF and the trajectory where named.
    pub fn load(&self) -> Result<Loaded, TaskError> {
        let robot = Robot::load(&self.robot, &self.options)?;
        let mut notes = Vec::new();
        let mut scene = match &self.scene {
            Some(path) => {
                let scene = Scene::load(path)?;
                notes.extend(scene.notes.iter().cloned());
                scene
            }
            None => Scene::empty(),
        };
        if let Some(m) = self.margin {
            notes.extend(apply_margin(&mut scene, m));
        }
        let disabled = read_srdf(self.srdf.as_deref())?;
        let trajectory = self
            .trajectory
            .as_deref()
            .map(|path| read_trajectory(path, &robot))
            .transpose()?;
        Ok(Loaded {
            robot,
            scene,
            disabled,
            srdf: self.srdf.clone(),
            trajectory,
            notes,
        })
    }
}

impl Loaded {
    /// The collision world of the robot in the scene, with the SRDF's pairs allowed; an
    /// error when an attached object or an allowed pair names no link of the robot.
    pub fn world(&self) -> Result<CollisionWorld<'_>, TaskError> {
        Ok(CollisionWorld::new(
            &self.robot,
            &self.scene,
            &self.disabled,
            self.srdf.as_deref(),
        )?)
    }
}

/// Sets `scene`'s margin to `margin` (metres); when that replaces a margin the scene gave,
/// the note that says so.
pub fn apply_margin(scene: &mut Scene, margin: f64) -> Option<String> {
    let replaced = (scene.margin != 0.0 && scene.margin != margin).then(|| {
        format!(
            "the margin {margin} replaces the scene's margin {}",
            scene.margin
        )
    });
    scene.margin = margin;
    replaced
}

/// The disabled pairs of the SRDF at `path`; none without one.
pub fn read_srdf(path: Option<&Path>) -> Result<Vec<DisabledPair>, FileError> {
    path.map(read_disabled_pairs)
        .transpose()
        .map(Option::unwrap_or_default)
}

/// A trajectory file for `robot`: exact JSON (from `plan` or `fit --trajectory`), or CSV
/// samples (a `t` column and one column per active joint named `NAME` or `NAME.pos`;
/// other columns ignored) as straight segments between rows. The result is in the robot's
/// active-joint order.
pub fn read_trajectory(path: &Path, robot: &Robot) -> Result<Trajectory, FileError> {
    let names = robot.active_joint_names();
    let trajectory = if path.extension().is_some_and(|e| e == "json") {
        Trajectory::from_json(&FileError::read_text(path)?).and_then(|t| t.with_joint_order(&names))
    } else {
        let table = read_number_table(path)?;
        let header = table.header.as_ref().ok_or_else(|| {
            parse_error(
                path,
                None,
                "the first row must be a header: t, then one column per joint".into(),
            )
        })?;
        let column = |name: &str| header.iter().position(|h| h == name);
        let time = column("t").ok_or_else(|| parse_error(path, None, "no 't' column".into()))?;
        let joints: Vec<usize> = names
            .iter()
            .map(|n| {
                column(n)
                    .or_else(|| column(&format!("{n}.pos")))
                    .ok_or_else(|| {
                        parse_error(
                            path,
                            None,
                            format!("no column for joint '{n}' (named {n} or {n}.pos)"),
                        )
                    })
            })
            .collect::<Result<_, _>>()?;
        let times: Vec<f64> = table.rows.iter().map(|(_, r)| r[time]).collect();
        let positions: Vec<Vec<f64>> = table
            .rows
            .iter()
            .map(|(_, r)| joints.iter().map(|&c| r[c]).collect())
            .collect();
        Trajectory::from_samples(
            names.iter().map(|n| n.to_string()).collect(),
            &times,
            &positions,
        )
    };
    trajectory.map_err(|e| parse_error(path, None, e.to_string()))
}

/// A CSV table of numbers: a header row of column names (when the first row is not
/// numeric) and rows of finite numbers, all of the same length.
#[derive(Debug)]
pub struct NumberTable {
    /// Column names, when the file has a header row.
    pub header: Option<Vec<String>>,
    /// Rows with their 1-based line numbers.
    pub rows: Vec<(usize, Vec<f64>)>,
}

fn parse_error(path: &Path, line: Option<usize>, message: String) -> FileError {
    FileError::Parse {
        at: Location::new(path, line.map(|l| u32::try_from(l).unwrap_or(u32::MAX))),
        message,
    }
}

/// Reads a CSV file of numbers (comma separated, fields trimmed and optionally quoted,
/// a UTF-8 byte-order mark at the start ignored; comment lines (`#` after any blanks) and
/// blank lines skipped), read by the `csv` crate. The first row is a header when any of its
/// cells is not a number. Ragged rows and non-numbers are errors naming the file, the
/// line and the column.
pub fn read_number_table(path: &Path) -> Result<NumberTable, FileError> {
    let text = FileError::read_text(path)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut header: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    let mut width = None;
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            parse_error(path, line, e.to_string())
        })?;
        let line_no = record.position().map_or(0, |p| p.line() as usize);
        let cells: Vec<&str> = record.iter().collect();
        // A line of blanks, or a comment after blanks.
        if cells.iter().all(|c| c.is_empty()) || cells[0].starts_with('#') {
            continue;
        }
        if header.is_none() && rows.is_empty() && cells.iter().any(|c| c.parse::<f64>().is_err()) {
            header = Some(cells.iter().map(|c| c.to_string()).collect());
            width = Some(cells.len());
            continue;
        }
        if let Some(w) = width
            && cells.len() != w
        {
            let what = if header.is_some() {
                "header"
            } else {
                "first row"
            };
            return Err(parse_error(
                path,
                Some(line_no),
                format!(
                    "{} values where the {what} has {w}; every row needs the same columns",
                    cells.len()
                ),
            ));
        }
        width = Some(cells.len());
        let mut values = Vec::with_capacity(cells.len());
        for (column, cell) in cells.iter().enumerate() {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    let name = header
                        .as_ref()
                        .map_or_else(|| format!("{}", column + 1), |h| h[column].clone());
                    return Err(parse_error(
                        path,
                        Some(line_no),
                        format!("column {name}: '{cell}' is not a finite number"),
                    ));
                }
            }
        }
        rows.push((line_no, values));
    }
    if rows.is_empty() {
        return Err(parse_error(path, None, "no rows of numbers".into()));
    }
    Ok(NumberTable { header, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_margin_that_replaces_the_scenes_is_said() {
        let mut scene = Scene::empty();
        assert_eq!(
            apply_margin(&mut scene, 0.02),
            None,
            "the empty scene has none"
        );
        assert_eq!(scene.margin, 0.02);
        assert_eq!(apply_margin(&mut scene, 0.02), None, "the same margin");
        let note = apply_margin(&mut scene, 0.005).expect("0.02 is replaced");
        assert!(note.contains("0.005") && note.contains("0.02"), "{note}");
        assert_eq!(scene.margin, 0.005);
    }
}
