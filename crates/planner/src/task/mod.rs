//! The task file: what to plan. TOML; paths are relative to the task file.
//!
//! ```toml
//! name = "loading cell"
//! robot = "../robots/loader6/loader6.urdf"    # or a xacro file (.xacro)
//! robot_args = { ur_type = "ur5" }           # optional: the xacro's arguments
//! limits = "../robots/loader6/limits.toml"   # optional: acceleration and jerk limits
//! srdf = "arm.srdf"                          # optional: allowed link pairs
//! package_paths = ["../ws/src"]              # optional: for package:// meshes
//! scene = "loading_cell.toml"                # obstacles (TOML/JSON, MoveIt .scene or .yaml)
//! tip = "tool0"                              # optional: the chain's tip link
//! tool = { xyz = [0.0, 0.0, 0.56] }          # optional: T_tip_tcp, the point key poses place
//! method = "bspline-rest"                    # bspline-rest (default), bspline, bspline5, quintic
//! margin = 0.01                              # optional: replaces the scene's margin
//! gravity = [0.0, 0.0, -9.81]                # optional: m/s^2 in the world frame (torques)
//! hull_vertices = 256                        # optional: most vertices of a robot mesh's hull
//! mesh = "decomposed"                        # optional: robot meshes as convex-hull (default),
//!                                            # decomposed (convex pieces) or trimesh
//! seed = 1                                   # seed of every random choice (repair)
//! timing = "allocate"                        # allocate (default) or uniform, when no times are given
//!
//! [search]                                   # optional: repair's search budget (work, not time)
//! samples = 20000                            # random samples before it gives up
//! step = 1.0                                 # longest extension (joint-space distance), rad (m)
//! shortcuts = 80                             # shortcut attempts on the path found
//! smoothing = 5                              # rounds pulling its waypoints straighter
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
//! joints = [0.0, 1.2, 1.6, 0.0, 0.4, 0.0]    # or a joint-space key (chain order), or
//!                                            # by name: joints = { joint_1 = 0.0, ... }
//! ```

mod fields;
mod keys;
mod request;

use crate::error::TaskError;
use crate::rrt::RrtOptions;
use loadplan_collision::scene::{ObjectFields, PoseFields};
use loadplan_collision::{CollisionWorld, DisabledPair, LinkBodies, Scene};
use loadplan_ik::numeric::NumericOptions;
use loadplan_ik::{IkSolver, SolverKind, SolverSetup};
use loadplan_robot::limits::{LimitEntry, LimitsFile};
use loadplan_robot::xacro::Expansion;
use loadplan_robot::{FileError, Isometry, LoadOptions, Robot};
use loadplan_trajectory::Method;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

#[derive(Default, Deserialize)]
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
    #[serde(default)]
    robot_args: BTreeMap<String, String>,
    tool: Option<PoseFields>,
    method: Option<String>,
    via_rule: Option<String>,
    margin: Option<f64>,
    gravity: Option<[f64; 3]>,
    linear_tolerance: Option<ToleranceFields>,
    tcp_speed: Option<f64>,
    hull_vertices: Option<usize>,
    mesh: Option<String>,
    seed: Option<u64>,
    timing: Option<String>,
    search: Option<SearchFields>,
    #[serde(default)]
    attached: Vec<ObjectFields>,
    #[serde(default)]
    joint_limits: BTreeMap<String, LimitEntry>,
    #[serde(default, rename = "key")]
    keys: Vec<KeyFields>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFields {
    name: Option<String>,
    xyz: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
    joints: Option<JointValues>,
    time: Option<f64>,
    motion: Option<String>,
    linear_tolerance: Option<ToleranceFields>,
    relative_to: Option<String>,
    frame: Option<String>,
}

/// `[search]`: the work budget of repair's search, any part optional.
#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SearchFields {
    samples: Option<usize>,
    step: Option<f64>,
    shortcuts: Option<usize>,
    smoothing: Option<usize>,
}

impl SearchFields {
    /// The search's settings, parts not given the defaults; `bad` builds the error.
    fn resolve(&self, bad: &dyn Fn(String) -> TaskError) -> Result<RrtOptions, TaskError> {
        let defaults = RrtOptions::default();
        if self.samples == Some(0) {
            return Err(bad("samples = 0: give at least 1".into()));
        }
        if let Some(step) = self.step
            && !(step.is_finite() && step > 0.0)
        {
            return Err(bad(format!(
                "step = {step}: give a positive change of any joint per extension, rad (m)"
            )));
        }
        Ok(RrtOptions {
            samples: self.samples.unwrap_or(defaults.samples),
            step: self.step.unwrap_or(defaults.step),
            shortcuts: self.shortcuts.unwrap_or(defaults.shortcuts),
            smoothing: self.smoothing.unwrap_or(defaults.smoothing),
            ..defaults
        })
    }
}

/// A joint-space key's values: a list in chain order, or a table of joint names.
#[derive(Clone, Debug, PartialEq)]
enum JointValues {
    List(Vec<f64>),
    Named(BTreeMap<String, f64>),
}

impl<'de> Deserialize<'de> for JointValues {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = JointValues;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of joint values in chain order, or a table of joint names to values (radians, metres)")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<Self::Value, A::Error> {
                Deserialize::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(JointValues::List)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                Deserialize::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(JointValues::Named)
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// `linear_tolerance = { position = M, orientation = RAD }`, either part optional.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToleranceFields {
    position: Option<f64>,
    orientation: Option<f64>,
}

impl ToleranceFields {
    /// The tolerance, parts not given taken from `base`; `bad` builds the error.
    fn resolve(
        &self,
        base: LinearTolerance,
        bad: &dyn Fn(String) -> TaskError,
    ) -> Result<LinearTolerance, TaskError> {
        let check = |v: Option<f64>, default: f64, what: &str| match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(x) => Err(bad(format!("{what} = {x}: give a positive number"))),
        };
        Ok(LinearTolerance {
            position: check(self.position, base.position, "position (m)")?,
            orientation: check(self.orientation, base.orientation, "orientation (rad)")?,
        })
    }
}

/// How far a linear move's TCP may stray from its line: its distance from the straight
/// segment (metres) and the angle of its orientation from the shortest arc between the
/// end orientations (radians).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LinearTolerance {
    /// Metres (default 0.001).
    pub position: f64,
    /// Radians (default 0.01).
    pub orientation: f64,
}

impl Default for LinearTolerance {
    fn default() -> Self {
        Self {
            position: 0.001,
            orientation: 0.01,
        }
    }
}

/// How the TCP reaches a key from the previous one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Any path in joint space that the planner chooses (point to point).
    Free,
    /// The straight segment from the previous key's TCP, its orientation along the
    /// shortest arc (slerp), within the tolerance.
    Linear(LinearTolerance),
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
    /// How it is reached from the previous key.
    pub motion: Motion,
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
#[derive(Clone)]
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
    /// The largest TCP speed on linear moves, m/s, when capped.
    pub tcp_speed: Option<f64>,
    /// The keys, in order.
    pub keys: Vec<Key>,
    /// Repair's search: its work budget (`[search]`); its seed is the task's, one more
    /// for each segment.
    pub search: RrtOptions,
    /// What reading the task noticed and did not use (each naming its file).
    pub notes: Vec<String>,
    /// How to load the robot again with its meshes in convex pieces, when the task leaves
    /// the mesh mode to the default (convex hulls): see [`Task::with_decomposed_meshes`].
    reload: Option<Reload>,
    /// The IK solver's setup (which closed form fits, the numeric solver's starts), found
    /// on the first plan and kept for the robot and seed it was found for.
    ik: Arc<IkSetup>,
    /// The collision bodies of the robot's links (proxy spheres and the rest), built at
    /// load with the task's collision world, which they keep; a plan builds them anew
    /// where the robot is no longer the one loaded, and the world where the robot, the
    /// scene or the SRDF is no longer as loaded.
    links: Arc<LinkBodies>,
}

/// A [`SolverSetup`] and what it was made for.
struct IkSetup {
    robot: Robot,
    seed: u64,
    setup: SolverSetup,
}

impl Task {
    /// The collision world of the task's robot and scene: the one built at load while the
    /// robot, the scene and the SRDF are as loaded, else built anew (from the link bodies
    /// built at load while the robot's links are as loaded).
    pub fn world(&self) -> Result<CollisionWorld<'_>, FileError> {
        CollisionWorld::with_links(
            &self.robot,
            &self.links,
            &self.scene,
            &self.srdf.0,
            self.srdf.1.as_deref(),
        )
    }

    /// The IK solver plans use (the automatic choice, every solution, the task's seed),
    /// from what loading found of the robot (which closed form fits, the numeric solver's
    /// starts) while the robot's kinematics and the seed are as loaded, else found anew.
    pub fn ik_solver(&self) -> Box<dyn IkSolver + '_> {
        let numeric = NumericOptions {
            all: true,
            random_seed: self.seed,
            ..NumericOptions::default()
        };
        let fresh;
        let setup = if self.ik.seed == self.seed && self.ik.robot.same_kinematics(&self.robot) {
            &self.ik.setup
        } else {
            fresh = SolverSetup::new();
            &fresh
        };
        setup
            .solver(&self.robot, SolverKind::Auto, numeric)
            .expect("the automatic choice always builds")
    }
}

/// The robot's description and load options, for [`Task::with_decomposed_meshes`].
#[derive(Clone)]
struct Reload {
    description: Expansion,
    path: PathBuf,
    options: LoadOptions,
    limits: LimitsFile,
}

impl Task {
    /// The same task with the robot's meshes as convex pieces (`mesh = "decomposed"`), for
    /// a folded arm whose convex hulls overlap where its meshes do not; `None` when the
    /// task names its mesh mode (the user's choice stands). Loading the pieces takes
    /// seconds (V-HACD), once per process.
    pub fn with_decomposed_meshes(&self) -> Option<Result<Task, TaskError>> {
        let r = self.reload.as_ref()?;
        let options = LoadOptions {
            mesh_mode: loadplan_robot::MeshMode::Decomposed,
            ..r.options.clone()
        };
        Some(
            load_robot(&r.description, &r.path, &options, &r.limits)
                .map(|robot| Task {
                    links: Arc::new(LinkBodies::new(&robot)),
                    robot,
                    reload: None,
                    ..self.clone()
                })
                .map_err(TaskError::from),
        )
    }
}

/// Makes the error of an invalid field of the task file: the element, and what is wrong.
type Invalid<'a> = &'a dyn Fn(&str, String) -> TaskError;

/// The robot of a URDF text with its load options and limits, built once per process
/// for each distinct combination (the cases of a regression run often share an arm),
/// then cloned (its meshes are shared, not copied).
fn load_robot(
    description: &Expansion,
    path: &Path,
    options: &LoadOptions,
    limits: &LimitsFile,
) -> Result<Robot, loadplan_robot::RobotError> {
    use std::hash::{Hash, Hasher};
    static ROBOTS: OnceLock<Mutex<HashMap<u64, Robot>>> = OnceLock::new();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    (
        description,
        path,
        format!("{options:?}"),
        format!("{limits:?}"),
    )
        .hash(&mut hasher);
    let key = hasher.finish();
    let robots = ROBOTS.get_or_init(Default::default);
    if let Some(robot) = robots.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(robot.clone());
    }
    let robot = Robot::from_urdf_str(&description.urdf, path, options, Some(limits))?
        .with_notes(loadplan_robot::description_notes(description));
    robots
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, robot.clone());
    Ok(robot)
}

/// Planning times the motion from every active joint's velocity limit (the acceleration
/// and jerk limits default from it): a joint whose URDF gives none (`velocity="0"` or no
/// attribute: unknown) needs one from the task or a limits file.
fn require_velocity_limits(robot: &Robot, invalid: Invalid<'_>) -> Result<(), TaskError> {
    let unknown: Vec<&loadplan_robot::Joint> = robot
        .active_joints()
        .filter(|j| !j.limits.velocity.is_finite())
        .collect();
    let Some(first) = unknown.first() else {
        return Ok(());
    };
    let unit = if first.kind.is_rotational() {
        "rad/s"
    } else {
        "m/s"
    };
    Err(invalid(
        "joint_limits",
        format!(
            "no velocity limit for {} (the URDF gives velocity=\"0\" or none, which means unknown): planning times the motion from it; \
             give it in the task ([joint_limits.{name}] velocity = ..., {unit}) or in a limits file ([joints.{name}] velocity = ...)",
            unknown
                .iter()
                .map(|j| format!("'{}'", j.name))
                .collect::<Vec<_>>()
                .join(", "),
            name = first.name,
        ),
    ))
}

impl Task {
    /// Reads and checks a task file, loading the robot, scene and SRDF it names.
    pub fn load(path: &Path) -> Result<Task, TaskError> {
        Task::from_text(path, &FileError::read_text(path)?)
    }

    /// Checks a task given as TOML text, as if read from `path`: relative paths in it are
    /// resolved against `path`'s folder, and messages name `path`.
    pub fn from_text(path: &Path, text: &str) -> Result<Task, TaskError> {
        Task::from_file(path, FileError::parse_toml(path, text)?, Vec::new())
    }

    /// The task of a MoveIt MotionPlanRequest file `request` (YAML, as MotionBenchMaker
    /// and robowflex write it): two keys, `start` from its `start_state` and `goal` from
    /// its one set of `goal_constraints` (joint constraints, joints matched by name, or a
    /// pose goal in the world frame on the chain's tip), with the robot `robot`, its SRDF
    /// and the scene `scene`. Its `group_name` picks the chain's tip where the SRDF
    /// defines that group by a `<chain>`. Path constraints and a moving base are refused
    /// with the line; what it gives and is
    /// not read (the planner's name and time, scaling factors) is said in
    /// [`Task::notes`]. Messages about the keys name the request file.
    pub fn from_request(
        robot: &Path,
        srdf: Option<&Path>,
        scene: &Path,
        request: &Path,
    ) -> Result<Task, TaskError> {
        let read = request::read(request, &FileError::read_text(request)?)?;
        let (file, notes) = request::task_file(robot, srdf, scene, (request, read))?;
        Task::from_file(request, file, notes)
    }

    /// A task from its file's fields, `path` naming it in messages and placing its
    /// relative paths; `notes` are what reading it noticed so far.
    fn from_file(path: &Path, file: TaskFile, mut notes: Vec<String>) -> Result<Task, TaskError> {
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
        let method = fields::method(&file, &invalid)?;
        let timing = fields::timing(&file, &invalid)?;
        let (limits_path, limits) = fields::limits(&file, path, &resolve)?;
        let options =
            fields::load_options(&file, path, &resolve, limits_path.as_deref(), &invalid)?;
        let description = loadplan_robot::read_description(&robot_path, &options)?;
        let robot = load_robot(&description, &robot_path, &options, &limits)?;
        require_velocity_limits(&robot, &invalid)?;
        let scene = fields::scene(&file, path, &scene_path, &invalid)?;
        let srdf_path = file.srdf.as_deref().map(resolve);
        let srdf = crate::inputs::read_srdf(srdf_path.as_deref())?;
        let tool = match &file.tool {
            Some(t) => t.to_pose(&|m| invalid("tool", m))?,
            None => Isometry::identity(),
        };
        let default_tolerance = match &file.linear_tolerance {
            Some(t) => t.resolve(LinearTolerance::default(), &|m| {
                invalid("linear_tolerance", m)
            })?,
            None => LinearTolerance::default(),
        };
        let world_tcp_of = |q: &[f64]| {
            let mut fk = robot.workspace();
            robot.forward(q, &mut fk);
            scene.robot_pose * fk.link_pose(robot.chain().tip) * tool
        };
        let keys = keys::read_keys(
            &file.keys,
            &robot,
            default_tolerance,
            &world_tcp_of,
            &invalid,
            &mut notes,
        )?;
        fields::check_key_times(&keys, file.tcp_speed, &invalid)?;
        let gravity = fields::gravity(&file, &invalid)?;
        // Building the collision world checks the attached objects' links and the SRDF's
        // and scene's allowed pairs against this robot now, as bad input. Its link bodies
        // keep it, with its sphere model (what the search's edge checks measure), for the
        // plans: a plan of this robot in this scene builds neither again.
        let links = LinkBodies::new(&robot);
        CollisionWorld::with_links(&robot, &links, &scene, &srdf, srdf_path.as_deref())?
            .sphere_model();
        let seed = file.seed.unwrap_or(1);
        let search = file
            .search
            .unwrap_or_default()
            .resolve(&|m| invalid("[search]", m))?;
        let task = Task {
            links: Arc::new(links),
            ik: Arc::new(IkSetup {
                robot: robot.clone(),
                seed,
                setup: SolverSetup::new(),
            }),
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
            seed,
            timing,
            gravity,
            tcp_speed: file.tcp_speed,
            keys,
            search,
            notes,
            reload: file.mesh.is_none().then_some(Reload {
                description,
                path: robot_path,
                options,
                limits,
            }),
        };
        // What the IK solver needs of the robot is found now, with the rest of loading.
        task.ik_solver();
        Ok(task)
    }
}
