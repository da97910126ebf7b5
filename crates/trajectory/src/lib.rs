//! # loadplan-trajectory
//!
//! Trajectory math, knowing joint vectors and times only (no robot): interpolation of
//! key points by cubic B-splines (the paper's Method 2), fifth-degree polynomial
//! segments (Method 1) and degree-5 B-splines (continuous jerk, rest at both ends);
//! straight moves from rest to rest, as fast as jerk-limited joints allow ([`scurve`]);
//! exact evaluation, metrics and limit checks; time scaling.
//!
//! Every method yields a [`Trajectory`]: per joint, one polynomial per interval between
//! break times, which is evaluated exactly, checked exactly (peaks from the roots of the
//! next derivative), scaled in time, and saved as JSON.
//!
//! Units: seconds for time; joint values in radians (metres for prismatic joints), and
//! their derivatives per second.
//!
//! ```
//! use loadplan_trajectory::{fit, EndConditions, KeyPoints, Method};
//! let key = KeyPoints::new(vec![0.0, 1.0, 2.5], &[vec![0.0], vec![1.0], vec![0.5]])?;
//! let q = fit(&key, Method::BSpline, &EndConditions::default(), vec!["j1".into()])?;
//! assert!((q.value(0, 0, 1.0) - 1.0).abs() < 1e-12); // passes the key point
//! assert!(q.value(0, 1, 0.0).abs() < 1e-12);         // starts at rest
//! # Ok::<(), loadplan_trajectory::TrajectoryError>(())
//! ```

mod banded;
pub mod bspline;
mod error;
mod keypoints;
pub mod limits;
pub mod metrics;
pub mod poly;
pub mod quintic;
pub mod scurve;
pub mod timing;
mod trajectory;

pub use bspline::BSpline;
pub use error::TrajectoryError;
pub use keypoints::{EndConditions, KeyPoints};
pub use limits::{JointBounds, LimitReport};
pub use quintic::ViaRule;
pub use trajectory::{State, Trajectory, Travel};

/// An interpolation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Cubic B-spline (the paper's Method 2): C2, given end velocities (default rest);
    /// the acceleration at both ends is in general not zero.
    BSpline,
    /// Cubic B-spline at rest at both ends: C2, given end velocities and accelerations
    /// (default zero), two more knots than [`Method::BSpline`]; a motion from rest to rest
    /// without a step in acceleration (or torque) at either end.
    BSplineRest,
    /// Degree-5 B-spline: C4 (continuous jerk), given end velocities and accelerations
    /// (default rest).
    BSpline5,
    /// Fifth-degree polynomial per segment (the paper's Method 1), via values by rule.
    Quintic(ViaRule),
}

impl Method {
    /// The method's name on the command line: `bspline`, `bspline-rest`, `bspline5`,
    /// `quintic`.
    pub fn name(self) -> &'static str {
        match self {
            Method::BSpline => "bspline",
            Method::BSplineRest => "bspline-rest",
            Method::BSpline5 => "bspline5",
            Method::Quintic(_) => "quintic",
        }
    }
}

/// Fits a trajectory through `key` with `method`, meeting `ends`; `joint_names` names
/// the joints (one per key-point entry).
pub fn fit(
    key: &KeyPoints,
    method: Method,
    ends: &EndConditions,
    joint_names: Vec<String>,
) -> Result<Trajectory, TrajectoryError> {
    if joint_names.len() != key.dof() {
        return Err(TrajectoryError::WrongLength {
            what: "joint names".into(),
            got: joint_names.len(),
            expected: key.dof(),
        });
    }
    match method {
        Method::BSpline => {
            BSpline::interpolate(key, 3, ends)?.to_trajectory(joint_names, "bspline")
        }
        Method::BSplineRest => {
            BSpline::interpolate_at_rest(key, ends)?.to_trajectory(joint_names, "bspline-rest")
        }
        Method::BSpline5 => {
            BSpline::interpolate(key, 5, ends)?.to_trajectory(joint_names, "bspline5")
        }
        Method::Quintic(rule) => quintic::interpolate(key, rule, ends, joint_names),
    }
}
