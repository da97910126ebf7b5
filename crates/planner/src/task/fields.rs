//! A task file's fields read into the values of a [`Task`](super::Task): the method,
//! the timing, the limits, the robot's load options, the scene, the keys' times and
//! gravity. Each refuses a value it cannot use with a message naming the field.

use super::{Invalid, Key, TaskFile, Timing};
use crate::error::TaskError;
use loadplan_collision::Scene;
use loadplan_robot::LoadOptions;
use loadplan_robot::limits::LimitsFile;
use loadplan_trajectory::{Method, ViaRule};
use std::path::{Path, PathBuf};

/// The interpolation method and its via rule (default `bspline-rest`).
pub(super) fn method(file: &TaskFile, invalid: Invalid<'_>) -> Result<Method, TaskError> {
    Ok(
        match (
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
        },
    )
}

/// How keys without times are timed (default `allocate`).
pub(super) fn timing(file: &TaskFile, invalid: Invalid<'_>) -> Result<Timing, TaskError> {
    Ok(match file.timing.as_deref().unwrap_or("allocate") {
        "allocate" => Timing::Allocate,
        "uniform" => Timing::Uniform,
        other => {
            return Err(invalid(
                "timing",
                format!("'{other}': use allocate or uniform"),
            ));
        }
    })
}

/// The limits file named (resolved by `resolve`) with the task's `[joint_limits]` on top,
/// checked, and that file's path.
pub(super) fn limits(
    file: &TaskFile,
    path: &Path,
    resolve: &dyn Fn(&str) -> PathBuf,
) -> Result<(Option<PathBuf>, LimitsFile), TaskError> {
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
    Ok((limits_path, limits))
}

/// The robot's load options: the task's chain, packages (resolved, then
/// `ROS_PACKAGE_PATH`), mesh mode, hull size and xacro arguments; its limits are the
/// limits file's, else the task file's own (named in messages).
pub(super) fn load_options(
    file: &TaskFile,
    path: &Path,
    resolve: &dyn Fn(&str) -> PathBuf,
    limits_path: Option<&Path>,
    invalid: Invalid<'_>,
) -> Result<LoadOptions, TaskError> {
    Ok(LoadOptions {
        base: file.base.clone(),
        tip: file.tip.clone(),
        package_paths: loadplan_robot::geometry::package_search_paths(
            file.package_paths.iter().map(|p| resolve(p)),
        ),
        mesh_mode: match file.mesh.as_deref() {
            None => loadplan_robot::MeshMode::ConvexHull,
            Some(name) => {
                loadplan_robot::MeshMode::from_name(name).map_err(|m| invalid("mesh", m))?
            }
        },
        hull_vertices: match file.hull_vertices {
            None => loadplan_robot::hull::DEFAULT_HULL_VERTICES,
            Some(n) => {
                loadplan_robot::hull::vertex_cap(n).map_err(|m| invalid("hull_vertices", m))?
            }
        },
        limits: Some(limits_path.unwrap_or(path).to_path_buf()),
        require_chain: true,
        xacro_args: file
            .robot_args
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
    })
}

/// The scene at `scene_path` with the task's attached objects and margin.
pub(super) fn scene(
    file: &TaskFile,
    path: &Path,
    scene_path: &Path,
    invalid: Invalid<'_>,
) -> Result<Scene, TaskError> {
    let mut scene = Scene::load(scene_path)?;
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
    Ok(scene)
}

/// Refuses a TCP speed that is not positive, and key times given to some keys only or
/// not strictly increasing.
pub(super) fn check_key_times(
    keys: &[Key],
    tcp_speed: Option<f64>,
    invalid: Invalid<'_>,
) -> Result<(), TaskError> {
    if let Some(v) = tcp_speed
        && !(v.is_finite() && v > 0.0)
    {
        return Err(invalid(
            "tcp_speed",
            format!("{v}: give a positive speed, m/s"),
        ));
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
    Ok(())
}

/// Gravity in the world frame, m/s^2 (default `[0, 0, -9.81]`).
pub(super) fn gravity(file: &TaskFile, invalid: Invalid<'_>) -> Result<[f64; 3], TaskError> {
    let gravity = file.gravity.unwrap_or([0.0, 0.0, -9.81]);
    if gravity.iter().any(|g| !g.is_finite()) {
        return Err(invalid(
            "gravity",
            format!("{gravity:?}: give three finite numbers, m/s^2"),
        ));
    }
    Ok(gravity)
}
