//! The task file: what to plan. TOML; paths are relative to the task file.
//!
//! ```toml
//! name = "loading cell"
//! robot = "../robots/loader6/loader6.urdf"
//! limits = "../robots/loader6/limits.toml"   # optional: acceleration and jerk limits
//! srdf = "arm.srdf"                          # optional: allowed link pairs
//! package_paths = ["../ws/src"]              # optional: for package:// meshes
//! scene = "loading_cell.toml"                # obstacles (TOML/JSON or MoveIt .scene)
//! tip = "tool0"                              # optional: the chain's tip link
//! tool = { xyz = [0.0, 0.0, 0.56] }          # optional: T_tip_tcp, the point key poses place
//! method = "bspline-rest"                    # bspline-rest (default), bspline, bspline5, quintic
//! margin = 0.01                              # optional: replaces the scene's margin
//! gravity = [0.0, 0.0, -9.81]                # optional: m/s^2 in the world frame (torques)
//! hull_vertices = 256                        # optional: most vertices of a robot mesh's hull
//! seed = 1                                   # seed of every random choice (repair)
//! timing = "allocate"                        # allocate (default) or uniform, when no times are given
//!
//! [[attached]]                               # the carried column, as in a scene
//! name = "column"
//! link = "gripper"
//! type = "cylinder"
//! radius = 0.06
//! length = 0.5
//! xyz = [0.0, 0.0, 0.31]
//! touch_links = ["link_6"]
//!
//! [joint_limits.joint_1]                     # optional overrides, as in a limits file
//! velocity = 1.5
//!
//! [[key]]                                    # key poses, in order: at least two
//! name = "pick"
//! xyz = [0.7, 0.85, 0.41]                    # the TCP in the world (scene) frame
//! quaternion = [1.0, 0.0, 0.0, 0.0]          # or rpy = [r, p, y]
//! time = 0.0                                 # optional; all keys or none
//!
//! [[key]]
//! name = "home"
//! joints = [0.0, 1.2, 1.6, 0.0, 0.4, 0.0]    # or a joint-space key
//! ```

use crate::error::TaskError;
use loadplan_collision::scene::{ObjectFields, PoseFields, pose_from};
use loadplan_collision::{DisabledPair, Scene, read_disabled_pairs};
use loadplan_robot::limits::{LimitEntry, LimitsFile};
use loadplan_robot::{FileError, Isometry, LoadOptions, Robot};
use loadplan_trajectory::{Method, ViaRule};
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskFile {
    name: Option<String>,
    robot: Option<String>,
    srdf: Option<String>,
    limits: Option<String>,
    #[serde(default)]
    package_paths: Vec<String>,
    scene: Option<String>,
    tip: Option<String>,
    base: Option<String>,
    tool: Option<PoseFields>,
    method: Option<String>,
    via_rule: Option<String>,
    margin: Option<f64>,
    gravity: Option<[f64; 3]>,
    hull_vertices: Option<usize>,
    seed: Option<u64>,
    timing: Option<String>,
    #[serde(default)]
    attached: Vec<ObjectFields>,
    #[serde(default)]
    joint_limits: BTreeMap<String, LimitEntry>,
    #[serde(default, rename = "key")]
    keys: Vec<KeyFields>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFields {
    name: Option<String>,
    xyz: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
    joints: Option<Vec<f64>>,
    time: Option<f64>,
}

/// What a key fixes.
#[derive(Clone, Debug, PartialEq)]
pub enum KeyTarget {
    /// `T_world_tcp`: the TCP (tip with the tool offset) in the world frame.
    Pose(Isometry),
    /// A joint vector, one value per active joint.
    Joints(Vec<f64>),
}

/// One key, with its name (`key N` when the file gives none) and optional time (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    /// Name, for reports.
    pub name: String,
    /// What it fixes.
    pub target: KeyTarget,
    /// Time, seconds, when given.
    pub time: Option<f64>,
}

/// How key times are chosen when the task gives none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    /// Per-segment allocation within the limits (shorter).
    Allocate,
    /// One uniform time scale within the limits.
    Uniform,
}

/// A loaded, checked task.
pub struct Task {
    /// The task file.
    pub path: PathBuf,
    /// Its name.
    pub name: String,
    /// The robot, with the task's limit overrides applied.
    pub robot: Robot,
    /// The scene, with the task's attached objects and margin.
    pub scene: Scene,
    /// SRDF pairs, and the SRDF's path.
    pub srdf: (Vec<DisabledPair>, Option<PathBuf>),
    /// `T_tip_tcp`.
    pub tool: Isometry,
    /// Interpolation method.
    pub method: Method,
    /// Seed of the random choices.
    pub seed: u64,
    /// Timing when no times are given.
    pub timing: Timing,
    /// Gravity in the world (scene) frame, m/s^2 (default `[0, 0, -9.81]`).
    pub gravity: [f64; 3],
    /// The keys, in order.
    pub keys: Vec<Key>,
}

/// The robot of a URDF text with its load options and limits, built once per process
/// for each distinct combination (the cases of a regression run often share an arm),
/// then cloned (its meshes are shared, not copied).
fn load_robot(
    urdf: &str,
    path: &Path,
    options: &LoadOptions,
    limits: &LimitsFile,
) -> Result<Robot, loadplan_robot::RobotError> {
    use std::hash::{Hash, Hasher};
    static ROBOTS: OnceLock<Mutex<HashMap<u64, Robot>>> = OnceLock::new();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    (urdf, path, format!("{options:?}"), format!("{limits:?}")).hash(&mut hasher);
    let key = hasher.finish();
    let robots = ROBOTS.get_or_init(Default::default);
    if let Some(robot) = robots.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(robot.clone());
    }
    let robot = Robot::from_urdf_str(urdf, path, options, Some(limits))?;
    robots
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, robot.clone());
    Ok(robot)
}

impl Task {
    /// Reads and checks a task file, loading the robot, scene and SRDF it names.
    pub fn load(path: &Path) -> Result<Task, TaskError> {
        let text = FileError::read_text(path)?;
        let file: TaskFile = FileError::parse_toml(path, &text)?;
        let invalid = |element: &str, message: String| {
            TaskError::File(FileError::Invalid {
                path: path.to_path_buf(),
                element: element.to_string(),
                message,
            })
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        let resolve = |p: &str| dir.join(p);
        let robot_path = resolve(file.robot.as_deref().ok_or_else(|| {
            invalid("robot", "missing: give robot = \"PATH/TO/ARM.urdf\"".into())
        })?);
        let scene_path = resolve(file.scene.as_deref().ok_or_else(|| {
            invalid(
                "scene",
                "missing: give scene = \"PATH/TO/CELL.toml\"".into(),
            )
        })?);
        let method = match (
            file.method.as_deref().unwrap_or("bspline-rest"),
            file.via_rule.as_deref(),
        ) {
            ("bspline", None) => Method::BSpline,
            ("bspline-rest", None) => Method::BSplineRest,
            ("bspline5", None) => Method::BSpline5,
            ("quintic", None | Some("mean-slope")) => Method::Quintic(ViaRule::MeanSlope),
            ("quintic", Some("spline")) => Method::Quintic(ViaRule::Spline),
            ("quintic", Some(other)) => {
                return Err(invalid(
                    "via_rule",
                    format!("'{other}': use mean-slope or spline"),
                ));
            }
            ("bspline" | "bspline-rest" | "bspline5", Some(_)) => {
                return Err(invalid(
                    "via_rule",
                    "applies to method = \"quintic\" only".into(),
                ));
            }
            (other, _) => {
                return Err(invalid(
                    "method",
                    format!(
                        "unknown method '{other}': use bspline-rest, bspline, bspline5 or quintic"
                    ),
                ));
            }
        };
        let timing = match file.timing.as_deref().unwrap_or("allocate") {
            "allocate" => Timing::Allocate,
            "uniform" => Timing::Uniform,
            other => {
                return Err(invalid(
                    "timing",
                    format!("'{other}': use allocate or uniform"),
                ));
            }
        };
        // Limits: the file named, then the task's overrides on top.
        let limits_path = file.limits.as_deref().map(resolve);
        let mut limits = match &limits_path {
            Some(p) => LimitsFile::read(p)?,
            None => LimitsFile::default(),
        };
        for (joint, entry) in &file.joint_limits {
            let slot = limits.joints.entry(joint.clone()).or_default();
            for (to, from) in [
                (&mut slot.lower, entry.lower),
                (&mut slot.upper, entry.upper),
                (&mut slot.velocity, entry.velocity),
                (&mut slot.acceleration, entry.acceleration),
                (&mut slot.jerk, entry.jerk),
                (&mut slot.effort, entry.effort),
            ] {
                if from.is_some() {
                    *to = from;
                }
            }
        }
        limits.validate(path)?;
        let options = LoadOptions {
            base: file.base.clone(),
            tip: file.tip.clone(),
            package_paths: file
                .package_paths
                .iter()
                .map(|p| resolve(p))
                .chain(loadplan_robot::geometry::ros_package_path())
                .collect(),
            mesh_mode: Default::default(),
            hull_vertices: match file.hull_vertices {
                None => loadplan_robot::hull::DEFAULT_HULL_VERTICES,
                Some(n) if n >= 4 => n,
                Some(n) => {
                    return Err(invalid(
                        "hull_vertices",
                        format!("{n}: a hull needs at least 4 vertices"),
                    ));
                }
            },
            limits: Some(limits_path.clone().unwrap_or_else(|| path.to_path_buf())),
        };
        let urdf = std::fs::read_to_string(&robot_path).map_err(|source| {
            TaskError::Robot(loadplan_robot::RobotError::Read {
                path: robot_path.clone(),
                source,
            })
        })?;
        let robot = load_robot(&urdf, &robot_path, &options, &limits)?;
        let mut scene = Scene::load(&scene_path)?;
        for a in &file.attached {
            scene.attached.push(a.to_attached(path)?);
        }
        scene.check_names()?;
        if let Some(m) = file.margin {
            if !(m.is_finite() && m >= 0.0) {
                return Err(invalid(
                    "margin",
                    format!("{m}: give a non-negative number of metres"),
                ));
            }
            scene.margin = m;
        }
        let srdf_path = file.srdf.as_deref().map(resolve);
        let srdf = match &srdf_path {
            Some(p) => read_disabled_pairs(p)?,
            None => Vec::new(),
        };
        let tool = match &file.tool {
            Some(t) => t.to_pose(&|m| invalid("tool", m))?,
            None => Isometry::identity(),
        };
        if file.keys.len() < 2 {
            return Err(invalid(
                "[[key]]",
                format!("{} key(s): give at least two, in order", file.keys.len()),
            ));
        }
        let mut keys = Vec::with_capacity(file.keys.len());
        for (i, k) in file.keys.iter().enumerate() {
            let name = k.name.clone().unwrap_or_else(|| format!("key {}", i + 1));
            let element = format!("key '{name}'");
            let target = match (&k.joints, k.xyz) {
                (Some(_), Some(_)) => {
                    return Err(invalid(
                        &element,
                        "give xyz (a pose) or joints, not both".into(),
                    ));
                }
                (None, None) => {
                    return Err(invalid(
                        &element,
                        "give xyz (with rpy or quaternion) or joints".into(),
                    ));
                }
                (Some(q), None) => {
                    if k.rpy.is_some() || k.quaternion.is_some() {
                        return Err(invalid(
                            &element,
                            "a joint-space key takes no rpy or quaternion".into(),
                        ));
                    }
                    if q.len() != robot.dof() {
                        return Err(invalid(
                            &element,
                            format!(
                                "{} joint values for {} joints ({})",
                                q.len(),
                                robot.dof(),
                                robot.active_joint_names().join(", ")
                            ),
                        ));
                    }
                    if let Some(v) = q.iter().find(|v| !v.is_finite()) {
                        return Err(invalid(
                            &element,
                            format!("joint value {v} is not a finite number"),
                        ));
                    }
                    for (joint, &v) in robot.active_joints().zip(q) {
                        if !joint.limits.contains(v, 0.0) {
                            return Err(invalid(
                                &element,
                                format!(
                                    "{} = {v} is outside its limits [{}, {}]",
                                    joint.name, joint.limits.lower, joint.limits.upper
                                ),
                            ));
                        }
                    }
                    KeyTarget::Joints(q.clone())
                }
                (None, Some(xyz)) => {
                    if xyz
                        .iter()
                        .chain(k.rpy.iter().flatten())
                        .chain(k.quaternion.iter().flatten())
                        .any(|v| !v.is_finite())
                    {
                        return Err(invalid(
                            &element,
                            "its pose holds a value that is not a finite number".into(),
                        ));
                    }
                    KeyTarget::Pose(pose_from(xyz, k.rpy, k.quaternion, &|m| {
                        invalid(&element, m)
                    })?)
                }
            };
            if let Some(t) = k.time
                && !t.is_finite()
            {
                return Err(invalid(
                    &element,
                    format!("time {t} is not a finite number"),
                ));
            }
            keys.push(Key {
                name,
                target,
                time: k.time,
            });
        }
        let timed = keys.iter().filter(|k| k.time.is_some()).count();
        if timed != 0 && timed != keys.len() {
            return Err(invalid(
                "[[key]]",
                format!(
                    "{timed} of {} keys have a time: give every key a time, or none",
                    keys.len()
                ),
            ));
        }
        for w in keys.windows(2) {
            if let (Some(a), Some(b)) = (w[0].time, w[1].time)
                && b <= a
            {
                return Err(invalid(
                    &format!("key '{}'", w[1].name),
                    format!(
                        "time {b} s is not after the previous key's {a} s: times must strictly increase"
                    ),
                ));
            }
        }
        let gravity = file.gravity.unwrap_or([0.0, 0.0, -9.81]);
        if gravity.iter().any(|g| !g.is_finite()) {
            return Err(invalid(
                "gravity",
                format!("{gravity:?}: give three finite numbers, m/s^2"),
            ));
        }
        // Building the collision world checks the attached objects' links and the SRDF's
        // and scene's allowed pairs against this robot now, as bad input.
        loadplan_collision::CollisionWorld::new(&robot, &scene, &srdf, srdf_path.as_deref())?;
        Ok(Task {
            path: path.to_path_buf(),
            name: file.name.unwrap_or_else(|| {
                path.file_stem()
                    .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
            }),
            robot,
            scene,
            srdf: (srdf, srdf_path),
            tool,
            method,
            seed: file.seed.unwrap_or(1),
            timing,
            gravity,
            keys,
        })
    }
}
