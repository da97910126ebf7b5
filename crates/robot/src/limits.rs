//! Joint limits beyond URDF. A URDF gives position and velocity limits; acceleration and
//! jerk come from a limits file, or from documented defaults when it has none:
//!
//! - acceleration = [`DEFAULT_ACCELERATION_PER_VELOCITY`] x velocity (full speed in 0.5 s),
//! - jerk = [`DEFAULT_JERK_PER_ACCELERATION`] x acceleration (full acceleration in 0.1 s).
//!
//! Two formats are read, told apart by extension. TOML (loadplan's own):
//!
//! ```toml
//! # Units: rad, rad/s, rad/s^2, rad/s^3 (m, m/s, ... for prismatic joints).
//! [defaults]            # optional: for every joint without its own value
//! velocity = 2.0        # (only where the URDF has none: continuous joints, velocity 0)
//! acceleration = 4.0
//! jerk = 40.0
//!
//! [joints.joint_1]      # any of lower, upper, velocity, acceleration, jerk, effort
//! velocity = 2.0
//! acceleration = 3.0
//! effort = 1200.0       # N m (N for prismatic joints): where the URDF's is 0 (unknown)
//! ```
//!
//! and MoveIt's `joint_limits.yaml` (`.yaml`/`.yml`: `joint_limits: NAME:
//! has_velocity_limits/max_velocity, has_acceleration_limits/max_acceleration,
//! has_jerk_limits/max_jerk, has_position_limits/min_position/max_position`; the values
//! may carry xacro's `!degrees`). A value
//! from a file replaces the URDF's, and the robot's notes say so.

use crate::Location;
use crate::error::RobotError;
use crate::model::Joint;
use crate::yaml::{self, YamlValue};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Default acceleration limit per unit of velocity limit (1/s).
pub const DEFAULT_ACCELERATION_PER_VELOCITY: f64 = 2.0;
/// Default jerk limit per unit of acceleration limit (1/s).
pub const DEFAULT_JERK_PER_ACCELERATION: f64 = 10.0;

/// Limits given for one joint (or as defaults); `None` leaves the value as it was.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitEntry {
    /// Lowest position (rad or m).
    pub lower: Option<f64>,
    /// Highest position (rad or m).
    pub upper: Option<f64>,
    /// Largest |velocity| (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Largest |acceleration| (rad/s^2 or m/s^2).
    pub acceleration: Option<f64>,
    /// Largest |jerk| (rad/s^3 or m/s^3).
    pub jerk: Option<f64>,
    /// Largest |torque| (N m, or N for prismatic joints).
    pub effort: Option<f64>,
}

/// The contents of a limits file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    /// Velocity, acceleration and jerk for joints that have none of their own (a URDF
    /// gives velocities of revolute and prismatic joints, unless it writes 0: unknown).
    #[serde(default)]
    pub defaults: LimitEntry,
    /// Entries by joint name.
    #[serde(default)]
    pub joints: BTreeMap<String, LimitEntry>,
}

impl LimitsFile {
    /// Reads a TOML limits file, or a MoveIt `joint_limits.yaml` when the extension is
    /// `.yaml` or `.yml`.
    pub fn read(path: &Path) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let is_yaml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
        let file = if is_yaml {
            parse_moveit_yaml(&text, path)?
        } else {
            toml::from_str::<LimitsFile>(&text).map_err(|e| RobotError::Limits {
                at: Location::at_offset(path, &text, e.span().map(|s| s.start)),
                message: format!(
                    "{}; see the limits-file format in docs/robot-models.md",
                    e.message()
                ),
            })?
        };
        file.validate(path)?;
        Ok(file)
    }

    /// Checks every value: finite positions, positive finite rates and efforts, lower not
    /// above upper, no position or effort limits among the defaults. `path` names the
    /// file in the error.
    pub fn validate(&self, path: &Path) -> Result<(), RobotError> {
        let bad = |message: String| RobotError::Limits {
            at: Location::new(path, None),
            message,
        };
        let entries = std::iter::once(("[defaults]".to_string(), &self.defaults)).chain(
            self.joints
                .iter()
                .map(|(n, e)| (format!("[joints.{n}]"), e)),
        );
        for (label, e) in entries {
            for (field, value) in [("lower", e.lower), ("upper", e.upper)] {
                if value.is_some_and(|v| !v.is_finite()) {
                    return Err(bad(format!("{label}: {field} must be a finite number")));
                }
            }
            for (field, value) in [
                ("velocity", e.velocity),
                ("acceleration", e.acceleration),
                ("jerk", e.jerk),
                ("effort", e.effort),
            ] {
                if value.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
                    return Err(bad(format!(
                        "{label}: {field} must be a positive finite number, got {}",
                        value.unwrap_or_default()
                    )));
                }
            }
            if let (Some(lo), Some(hi)) = (e.lower, e.upper)
                && lo > hi
            {
                return Err(bad(format!("{label}: lower ({lo}) is above upper ({hi})")));
            }
        }
        if self.defaults.lower.is_some() || self.defaults.upper.is_some() {
            return Err(bad(
                "[defaults] may give velocity, acceleration and jerk; give position limits per joint".into(),
            ));
        }
        if self.defaults.effort.is_some() {
            return Err(bad(
                "[defaults] may give velocity, acceleration and jerk; give effort limits per joint"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// Applies a limits file (if any) and the built-in defaults to `joints` (all joints of the
/// model); explains every change in `notes`.
pub(crate) fn apply(
    joints: &mut [Joint],
    file: Option<(&Path, &LimitsFile)>,
    notes: &mut Vec<String>,
) -> Result<(), RobotError> {
    let empty = LimitsFile::default();
    let (path, file) = match file {
        Some((p, f)) => (Some(p), f),
        None => (None, &empty),
    };
    for (name, entry) in &file.joints {
        let path = path.expect("a file with entries has a path");
        let joint = joints.iter_mut().find(|j| &j.name == name).ok_or_else(|| RobotError::Limits {
            at: Location::new(path, None),
            message: format!(
                "[joints.{name}]: the robot has no joint named '{name}'; remove the entry or fix the name"
            ),
        })?;
        let l = &mut joint.limits;
        for (field, given, value) in [
            ("lower", entry.lower, &mut l.lower),
            ("upper", entry.upper, &mut l.upper),
            ("velocity", entry.velocity, &mut l.velocity),
            ("acceleration", entry.acceleration, &mut l.acceleration),
            ("jerk", entry.jerk, &mut l.jerk),
            ("effort", entry.effort, &mut l.effort),
        ] {
            if let Some(v) = given {
                if value.is_finite() && *value != v {
                    notes.push(format!(
                        "{name}: {field} {v} from {} replaces the URDF's {value}",
                        path.display()
                    ));
                }
                *value = v;
            }
        }
        if l.lower > l.upper {
            return Err(RobotError::Limits {
                at: Location::new(path, None),
                message: format!(
                    "[joints.{name}]: lower ({}) is above upper ({})",
                    l.lower, l.upper
                ),
            });
        }
    }
    let mut defaulted = Vec::new();
    for joint in joints
        .iter_mut()
        .filter(|j| j.kind.is_movable() && j.mimic.is_none())
    {
        let l = &mut joint.limits;
        let mut used_builtin = false;
        if l.velocity.is_infinite()
            && let Some(v) = file.defaults.velocity
        {
            l.velocity = v;
        }
        if l.acceleration.is_infinite() {
            l.acceleration = file.defaults.acceleration.unwrap_or_else(|| {
                used_builtin = true;
                DEFAULT_ACCELERATION_PER_VELOCITY * l.velocity
            });
        }
        if l.jerk.is_infinite() {
            l.jerk = file.defaults.jerk.unwrap_or_else(|| {
                used_builtin = true;
                DEFAULT_JERK_PER_ACCELERATION * l.acceleration
            });
        }
        if used_builtin {
            defaulted.push(joint.name.clone());
        }
    }
    if !defaulted.is_empty() {
        notes.push(format!(
            "no acceleration or jerk limit given for {}: defaults used (acceleration = {} x velocity, \
             jerk = {} x acceleration); give them in a limits file (--limits)",
            defaulted.join(", "),
            DEFAULT_ACCELERATION_PER_VELOCITY,
            DEFAULT_JERK_PER_ACCELERATION
        ));
    }
    Ok(())
}

/// Reads MoveIt's `joint_limits.yaml`: a `joint_limits:` mapping holding one mapping of
/// scalar values per joint (read by [`crate::yaml`]); other top-level keys are ignored.
fn parse_moveit_yaml(text: &str, path: &Path) -> Result<LimitsFile, RobotError> {
    let err = |line: u32, message: String| RobotError::Limits {
        at: Location::new(path, Some(line)),
        message,
    };
    let document = yaml::parse(text).map_err(|e| err(e.line, e.message))?;
    let mut file = LimitsFile::default();
    let Some(limits) = document.get("joint_limits") else {
        return Ok(file);
    };
    let YamlValue::Map(joints) = &limits.value else {
        return Err(err(
            limits.line,
            "joint_limits must map joint names to their limits".into(),
        ));
    };
    for (name, entry) in joints {
        let YamlValue::Map(_) = &entry.value else {
            return Err(err(
                entry.line,
                format!("expected a joint name followed by ':' and its limits, got '{name}'"),
            ));
        };
        let flag = |key: &str| -> Result<bool, RobotError> {
            match entry.get(key) {
                None => Ok(false),
                Some(y) => match &y.value {
                    YamlValue::Bool(b) => Ok(*b),
                    other => Err(err(
                        y.line,
                        format!("{name}: {key} must be true or false, got {other:?}"),
                    )),
                },
            }
        };
        let number = |key: &str| -> Result<Option<f64>, RobotError> {
            match entry.get(key) {
                None => Ok(None),
                Some(y) => y.as_f64().map(Some).ok_or_else(|| {
                    err(
                        y.line,
                        format!("{name}: {key} must be a number, got {:?}", y.value),
                    )
                }),
            }
        };
        let mut limit = LimitEntry::default();
        if flag("has_position_limits")? {
            limit.lower = number("min_position")?;
            limit.upper = number("max_position")?;
        }
        if flag("has_velocity_limits")? {
            limit.velocity = number("max_velocity")?;
        }
        if flag("has_acceleration_limits")? {
            limit.acceleration = number("max_acceleration")?;
        }
        if flag("has_jerk_limits")? {
            limit.jerk = number("max_jerk")?;
        }
        file.joints.insert(name.clone(), limit);
    }
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moveit_yaml_reads_enabled_limits_only() {
        let text = "# comment\njoint_limits:\n  joint_1:\n    has_velocity_limits: true\n    max_velocity: 2.5\n    \
                    has_acceleration_limits: false\n    max_acceleration: 0\n  joint_2:\n    has_acceleration_limits: true\n    \
                    max_acceleration: 1.5 # rad/s^2\n";
        let file = parse_moveit_yaml(text, Path::new("limits.yaml")).unwrap();
        assert_eq!(file.joints["joint_1"].velocity, Some(2.5));
        assert_eq!(file.joints["joint_1"].acceleration, None);
        assert_eq!(file.joints["joint_2"].acceleration, Some(1.5));
        assert_eq!(file.joints["joint_2"].velocity, None);
    }

    #[test]
    fn moveit_yaml_error_names_the_line() {
        let text = "joint_limits:\n  joint_1:\n    has_velocity_limits: yes please\n";
        let e = parse_moveit_yaml(text, Path::new("l.yaml")).unwrap_err();
        assert!(e.to_string().starts_with("l.yaml:3:"), "{e}");
    }
}
