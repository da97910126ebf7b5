//! A task's `[[key]]` entries: read, checked, and relative keys resolved to poses.

use super::{JointValues, Key, KeyFields, KeyTarget, LinearTolerance, Motion};
use crate::error::TaskError;
use loadplan_collision::scene::pose_from;
use loadplan_robot::{Isometry, Robot};
use std::collections::BTreeMap;

/// A key as read, before relative poses are resolved.
enum Target {
    Pose(Isometry),
    Joints(Vec<f64>),
    /// `relative_to` a key, an offset in that key's TCP frame (`world`: false) or in the
    /// world.
    Relative {
        of: String,
        offset: Isometry,
        world: bool,
    },
}

/// Reads and checks the `[[key]]` entries and resolves relative ones. `world_tcp_of`
/// gives the TCP pose of a joint vector (for keys relative to a joint-space key); what
/// is read but not used goes to `notes`.
pub(super) fn read_keys(
    fields: &[KeyFields],
    robot: &Robot,
    default_tolerance: LinearTolerance,
    world_tcp_of: &dyn Fn(&[f64]) -> Isometry,
    invalid: super::Invalid<'_>,
    notes: &mut Vec<String>,
) -> Result<Vec<Key>, TaskError> {
    if fields.len() < 2 {
        return Err(invalid(
            "[[key]]",
            format!("{} key(s): give at least two, in order", fields.len()),
        ));
    }
    let names: Vec<String> = fields
        .iter()
        .enumerate()
        .map(|(i, k)| k.name.clone().unwrap_or_else(|| format!("key {}", i + 1)))
        .collect();
    if let Some(dup) = (0..names.len()).find(|&i| names[..i].contains(&names[i])) {
        return Err(invalid(
            &format!("key '{}'", names[dup]),
            "a second key of this name: give keys unique names".into(),
        ));
    }
    let mut targets = Vec::with_capacity(fields.len());
    for (k, name) in fields.iter().zip(&names) {
        let element = format!("key '{name}'");
        let bad = |m: String| invalid(&element, m);
        targets.push(read_target(k, robot, &bad, notes)?);
        if let Some(t) = k.time
            && !t.is_finite()
        {
            return Err(bad(format!("time {t} is not a finite number")));
        }
    }
    let mut keys = Vec::with_capacity(fields.len());
    for (i, (k, name)) in fields.iter().zip(&names).enumerate() {
        let element = format!("key '{name}'");
        let bad = |m: String| invalid(&element, m);
        let target = match &targets[i] {
            Target::Pose(p) => KeyTarget::Pose(*p),
            Target::Joints(q) => KeyTarget::Joints(q.clone()),
            Target::Relative { .. } => KeyTarget::Pose(resolve(
                i,
                &targets,
                &names,
                world_tcp_of,
                &mut Vec::new(),
                &bad,
            )?),
        };
        let motion = match k.motion.as_deref() {
            None | Some("free") => {
                if k.linear_tolerance.is_some() {
                    return Err(bad("linear_tolerance applies to motion = \"linear\"".into()));
                }
                Motion::Free
            }
            Some("linear") => {
                if i == 0 {
                    return Err(bad(
                        "the first key cannot be reached by a linear move: there is no line to it"
                            .into(),
                    ));
                }
                if matches!(target, KeyTarget::Joints(_)) {
                    return Err(bad(
                        "a linear move ends at a pose: give xyz (or relative_to), not joints"
                            .into(),
                    ));
                }
                Motion::Linear(match &k.linear_tolerance {
                    Some(t) => t.resolve(default_tolerance, &bad)?,
                    None => default_tolerance,
                })
            }
            Some(other) => {
                return Err(bad(format!(
                    "motion = \"{other}\": use \"free\" or \"linear\""
                )));
            }
        };
        keys.push(Key {
            name: name.clone(),
            target,
            time: k.time,
            motion,
        });
    }
    Ok(keys)
}

/// One key's target as written: a pose, a joint vector, or an offset from another key.
fn read_target(
    k: &KeyFields,
    robot: &Robot,
    bad: &dyn Fn(String) -> TaskError,
    notes: &mut Vec<String>,
) -> Result<Target, TaskError> {
    if k.frame.is_some() && k.relative_to.is_none() {
        return Err(bad(
            "frame applies to a key given relative_to another".into()
        ));
    }
    match (&k.joints, k.xyz, &k.relative_to) {
        (Some(_), Some(_), _) => Err(bad("give xyz (a pose) or joints, not both".into())),
        (Some(_), _, Some(_)) => Err(bad("give joints or relative_to, not both".into())),
        (None, None, None) => Err(bad(
            "give xyz (with rpy or quaternion), joints, or relative_to with an offset".into(),
        )),
        (Some(values), None, None) => {
            if k.rpy.is_some() || k.quaternion.is_some() {
                return Err(bad("a joint-space key takes no rpy or quaternion".into()));
            }
            let q = &match values {
                JointValues::List(q) => q.clone(),
                JointValues::Named(named) => by_name(named, robot, bad, notes)?,
            };
            if q.len() != robot.dof() {
                return Err(bad(format!(
                    "{} joint values for {} joints ({})",
                    q.len(),
                    robot.dof(),
                    robot.active_joint_names().join(", ")
                )));
            }
            if let Some(v) = q.iter().find(|v| !v.is_finite()) {
                return Err(bad(format!("joint value {v} is not a finite number")));
            }
            for (joint, &v) in robot.active_joints().zip(q) {
                if !joint.limits.contains(v, 0.0) {
                    return Err(bad(format!(
                        "{} = {v} is outside its limits [{}, {}]",
                        joint.name, joint.limits.lower, joint.limits.upper
                    )));
                }
            }
            Ok(Target::Joints(q.clone()))
        }
        (None, xyz, relative) => {
            let xyz = xyz.unwrap_or([0.0; 3]);
            if xyz
                .iter()
                .chain(k.rpy.iter().flatten())
                .chain(k.quaternion.iter().flatten())
                .any(|v| !v.is_finite())
            {
                return Err(bad(
                    "its pose holds a value that is not a finite number".into()
                ));
            }
            let pose = pose_from(xyz, k.rpy, k.quaternion, bad)?;
            match relative {
                None => Ok(Target::Pose(pose)),
                Some(of) => Ok(Target::Relative {
                    of: of.clone(),
                    offset: pose,
                    world: match k.frame.as_deref() {
                        None | Some("tool") => false,
                        Some("world") => true,
                        Some(other) => {
                            return Err(bad(format!(
                                "frame = \"{other}\": use \"tool\" (the other key's TCP frame) or \"world\""
                            )));
                        }
                    },
                }),
            }
        }
    }
}

/// The world pose of target `i`, following `relative_to` (`visiting`: the chain so far,
/// to refuse cycles).
fn resolve(
    i: usize,
    targets: &[Target],
    names: &[String],
    world_tcp_of: &dyn Fn(&[f64]) -> Isometry,
    visiting: &mut Vec<usize>,
    bad: &dyn Fn(String) -> TaskError,
) -> Result<Isometry, TaskError> {
    match &targets[i] {
        Target::Pose(p) => Ok(*p),
        Target::Joints(q) => Ok(world_tcp_of(q)),
        Target::Relative { of, offset, world } => {
            let j = names.iter().position(|n| n == of).ok_or_else(|| {
                bad(format!(
                    "relative_to = \"{of}\": no key has that name (keys: {})",
                    names.join(", ")
                ))
            })?;
            if visiting.contains(&j) || j == i {
                return Err(bad(format!(
                    "relative_to \"{of}\" leads back to itself: keys given relative to each other need one with a pose"
                )));
            }
            visiting.push(i);
            let base = resolve(j, targets, names, world_tcp_of, visiting, bad)?;
            Ok(if *world {
                // The offset in the world frame: moved by its translation, turned by its
                // rotation about the key's own position.
                Isometry::from_parts(
                    (offset.translation.vector + base.translation.vector).into(),
                    offset.rotation * base.rotation,
                )
            } else {
                base * offset
            })
        }
    }
}

/// A joint-space key given by joint names: one value per active joint of the chain, in
/// chain order. A name of another joint of the robot (fixed, or off the chain, as a
/// MotionPlanRequest's start state lists a gripper's joints), or of a joint the robot
/// does not have (a gripper another model carries), is left out with a note; a
/// misspelt chain joint still fails, as a joint with no value.
fn by_name(
    named: &BTreeMap<String, f64>,
    robot: &Robot,
    bad: &dyn Fn(String) -> TaskError,
    notes: &mut Vec<String>,
) -> Result<Vec<f64>, TaskError> {
    let active = robot.active_joint_names();
    let missing: Vec<&str> = active
        .iter()
        .copied()
        .filter(|n| !named.contains_key(*n))
        .collect();
    if !missing.is_empty() {
        return Err(bad(format!(
            "no value for joint(s) {} (the chain's joints: {})",
            missing.join(", "),
            active.join(", ")
        )));
    }
    let (others, unknown): (Vec<&str>, Vec<&str>) = named
        .keys()
        .map(String::as_str)
        .filter(|n| !active.contains(n))
        .partition(|n| robot.joint_index(n).is_some());
    if !others.is_empty() {
        notes.push(bad(format!(
            "the value(s) of {} are not used: not active joints of the chain (fixed, or off it)",
            others.join(", ")
        ))
        .to_string());
    }
    if !unknown.is_empty() {
        notes.push(
            bad(format!(
                "the value(s) of {} are not used: robot '{}' has no such joint",
                unknown.join(", "),
                robot.name()
            ))
            .to_string(),
        );
    }
    Ok(active.iter().map(|n| named[*n]).collect())
}
