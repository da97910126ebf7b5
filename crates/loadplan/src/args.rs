//! Argument groups shared by several commands.

use crate::error::CliError;
use loadplan_planner::inputs::{Inputs, Loaded};
use loadplan_robot::{LoadOptions, MeshMode, Robot};
use std::path::PathBuf;

/// Parses a step in seconds: a positive finite number (clap value parser).
pub fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("give a positive number of seconds".into()),
    }
}

/// Parses a distance in metres: a non-negative finite number (clap value parser).
pub fn non_negative_metres(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err("give a non-negative number of metres".into()),
    }
}

/// Parses a hull size: a whole number of at least 4 vertices (clap value parser).
pub fn hull_size(text: &str) -> Result<usize, String> {
    let n = text
        .trim()
        .parse::<usize>()
        .map_err(|_| "give a whole number of vertices, at least 4".to_string())?;
    loadplan_robot::hull::vertex_cap(n)
}

/// How to load the robot and which chain to plan for.
#[derive(clap::Args, Debug, Clone)]
pub struct RobotOptions {
    /// Tip link of the planning chain [default: tool0 when it exists, else the one leaf]
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Base link of the planning chain; poses are in its frame [default: the URDF root]
    #[arg(long, value_name = "LINK")]
    pub base: Option<String>,
    /// Folder searched for package://NAME/... meshes (repeatable; searched before
    /// ROS_PACKAGE_PATH)
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_paths: Vec<PathBuf>,
    /// Joint limits file (TOML, or MoveIt joint_limits.yaml) with acceleration and jerk
    #[arg(long, value_name = "FILE")]
    pub limits: Option<PathBuf>,
    /// How meshes become collision shapes
    #[arg(long, value_enum, default_value_t = MeshArg(MeshMode::ConvexHull))]
    pub mesh: MeshArg,
    /// Most vertices of a mesh's convex hull; the hull is dilated to hold the whole mesh
    #[arg(long, value_name = "N", default_value_t = loadplan_robot::hull::DEFAULT_HULL_VERTICES,
          value_parser = hull_size)]
    pub hull_vertices: usize,
    /// An argument of a xacro description, NAME:=VALUE (repeatable)
    #[arg(long = "xacro-arg", value_name = "NAME:=VALUE", value_parser = xacro_arg)]
    pub xacro_args: Vec<(String, String)>,
}

/// The robot's description file: `--robot URDF`, as every command that takes a robot
/// takes it; the URDF as the first positional argument is kept as a deprecated alias.
#[derive(clap::Args, Debug)]
pub struct RobotFile {
    /// The robot's URDF (or xacro) file
    #[arg(
        long = "robot",
        value_name = "URDF",
        required_unless_present = "positional_urdf"
    )]
    robot: Option<PathBuf>,
    /// Deprecated: the URDF as a positional argument (give --robot URDF)
    #[arg(value_name = "URDF", conflicts_with = "robot")]
    positional_urdf: Option<PathBuf>,
}

impl RobotFile {
    /// The file given. The deprecated positional form is said on stderr.
    pub fn path(&self) -> PathBuf {
        match (&self.robot, &self.positional_urdf) {
            (Some(path), _) => path.clone(),
            (None, Some(path)) => {
                eprintln!(
                    "note: the URDF as a positional argument is deprecated: give --robot {}",
                    path.display()
                );
                path.clone()
            }
            (None, None) => unreachable!("clap requires --robot or the positional URDF"),
        }
    }
}

/// Parses `NAME:=VALUE` (clap value parser).
pub fn xacro_arg(text: &str) -> Result<(String, String), String> {
    match text.split_once(":=") {
        // As xacro (roslaunch's remapping): a second `:=` is an error, not part of the value.
        Some((_, value)) if value.contains(":=") => {
            Err(format!("'{text}' has two ':=': give NAME:=VALUE"))
        }
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_string(), value.to_string()))
        }
        _ => Err("give NAME:=VALUE".into()),
    }
}

/// A mesh mode on the command line: [`MeshMode`]'s names and summaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshArg(pub MeshMode);

impl clap::ValueEnum for MeshArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [MeshArg; 3] = [
            MeshArg(MeshMode::ALL[0]),
            MeshArg(MeshMode::ALL[1]),
            MeshArg(MeshMode::ALL[2]),
        ];
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.summary()))
    }
}

impl RobotOptions {
    /// The library's load options: the given package paths, then `ROS_PACKAGE_PATH`.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            base: self.base.clone(),
            tip: self.tip.clone(),
            package_paths: loadplan_robot::geometry::package_search_paths(
                self.package_paths.iter().cloned(),
            ),
            mesh_mode: self.mesh.0,
            hull_vertices: self.hull_vertices,
            limits: self.limits.clone(),
            require_chain: true,
            xacro_args: self.xacro_args.clone(),
        }
    }

    /// What to load: the robot at `urdf` with these options, nothing else yet.
    pub fn inputs(&self, urdf: PathBuf) -> Inputs {
        Inputs::robot(urdf, self.load_options())
    }
}

/// Loads `inputs`, saying on stderr what loading noticed (`note: ...`).
pub fn load(inputs: &Inputs) -> Result<Loaded, CliError> {
    let loaded = inputs.load()?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    Ok(loaded)
}

/// Checks that `q` has one finite value per active joint; warns on stderr about values
/// outside the position limits (they are used as given).
pub fn check_joint_vector(robot: &Robot, q: &[f64], what: &str) -> Result<(), CliError> {
    if q.len() != robot.dof() {
        return Err(CliError(format!(
            "{what}: {} values for {} joints ({}); give one value per joint, in that order",
            q.len(),
            robot.dof(),
            robot.active_joint_names().join(", ")
        )));
    }
    for (joint, &value) in robot.active_joints().zip(q) {
        if !joint.limits.contains(value, 0.0) {
            eprintln!(
                "warning: {what}: {} = {value} is outside its limits [{}, {}]; used as given",
                joint.name, joint.limits.lower, joint.limits.upper
            );
        }
    }
    Ok(())
}

/// Interpolation method on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodArg {
    /// Cubic B-spline (the paper's Method 2): C2, zero velocity at both ends (a step in
    /// acceleration there)
    Bspline,
    /// Cubic B-spline at rest: C2, zero velocity and acceleration at both ends (two more
    /// knots)
    BsplineRest,
    /// Fifth-degree polynomial per segment (the paper's Method 1), vias by --via-rule
    Quintic,
    /// Degree-5 B-spline: C4 (continuous jerk), rest at both ends
    Bspline5,
}

/// Via rule for quintic segments on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViaRuleArg {
    /// Mean of the neighbouring slopes when they agree in sign, else 0; acceleration 0
    #[default]
    MeanSlope,
    /// Velocity and acceleration of the quintic spline through the points (C4)
    Spline,
}

impl MethodArg {
    /// The library's method.
    pub fn method(self, via: ViaRuleArg) -> loadplan_trajectory::Method {
        use loadplan_trajectory::{Method, ViaRule};
        match self {
            MethodArg::Bspline => Method::BSpline,
            MethodArg::BsplineRest => Method::BSplineRest,
            MethodArg::Bspline5 => Method::BSpline5,
            MethodArg::Quintic => Method::Quintic(match via {
                ViaRuleArg::MeanSlope => ViaRule::MeanSlope,
                ViaRuleArg::Spline => ViaRule::Spline,
            }),
        }
    }
}

/// Per-column limits for trajectories without a robot: each joint column takes its
/// `[joints.NAME]` entry of the limits file, and `[defaults]` for what that entry lacks;
/// anything given nowhere is not limited, but for the velocity, which the timing (uniform
/// scaling, allocation, the time-optimal yardstick) needs for every joint: a column
/// without one is an error naming it and the entry to add. An entry for a name that is
/// not a column is an error.
pub fn bounds_for_columns(
    path: &std::path::Path,
    names: &[String],
) -> Result<Vec<loadplan_trajectory::JointBounds>, CliError> {
    let file = loadplan_robot::LimitsFile::read(path)?;
    if let Some(unknown) = file.joints.keys().find(|k| !names.contains(k)) {
        return Err(CliError(format!(
            "{}: [joints.{unknown}] names no column of the points ({}); fix the name or remove the entry",
            path.display(),
            names.join(", ")
        )));
    }
    if file.defaults.velocity.is_none()
        && let Some(n) = names
            .iter()
            .find(|n| file.joints.get(*n).is_none_or(|e| e.velocity.is_none()))
    {
        return Err(CliError(format!(
            "{}: no velocity limit for column '{n}': the timing needs one for every joint; add \
             `velocity = ...` to [joints.{n}] (or to [defaults], for every joint)",
            path.display()
        )));
    }
    Ok(names
        .iter()
        .map(|n| {
            let own = file.joints.get(n).cloned().unwrap_or_default();
            let d = &file.defaults;
            loadplan_trajectory::JointBounds {
                lower: own.lower.unwrap_or(f64::NEG_INFINITY),
                upper: own.upper.unwrap_or(f64::INFINITY),
                velocity: own.velocity.or(d.velocity).unwrap_or(f64::INFINITY),
                acceleration: own.acceleration.or(d.acceleration).unwrap_or(f64::INFINITY),
                jerk: own.jerk.or(d.jerk).unwrap_or(f64::INFINITY),
            }
        })
        .collect())
}

/// A file of the project (the workspace this binary was built from), for the built-in
/// examples: `relative` to the workspace root.
pub fn project_file(relative: &str) -> PathBuf {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(relative);
    path.canonicalize().unwrap_or(path)
}
