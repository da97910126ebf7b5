//! Fifth-degree polynomial segments (the paper's Method 1).
//!
//! One segment of duration `h` from boundary values (position, velocity, acceleration at
//! both ends) has the coefficients below, derived by solving the six conditions
//! `q(0) = p0, q'(0) = v0, q''(0) = a0, q(h) = p1, q'(h) = v1, q''(h) = a1` (the paper's
//! print has slips; these are the standard ones, and the tests check all six):
//!
//! ```text
//! c0 = p0,  c1 = v0,  c2 = a0 / 2
//! c3 = [ 20 (p1 - p0) - (8 v1 + 12 v0) h - (3 a0 - a1) h^2 ] / (2 h^3)
//! c4 = [-30 (p1 - p0) + (14 v1 + 16 v0) h + (3 a0 - 2 a1) h^2 ] / (2 h^4)
//! c5 = [ 12 (p1 - p0) - 6 (v1 + v0) h + (a1 - a0) h^2 ] / (2 h^5)
//! ```
//!
//! Through several key points the velocity and acceleration at each interior key point
//! (a "via") come from a [`ViaRule`].

use crate::TrajectoryError;
use crate::bspline::BSpline;
use crate::keypoints::{EndConditions, KeyPoints};
use crate::trajectory::Trajectory;

/// Coefficients (lowest power first, in local time) of the quintic with the given
/// boundary values over a segment of duration `h`.
pub fn segment(h: f64, p0: f64, v0: f64, a0: f64, p1: f64, v1: f64, a1: f64) -> [f64; 6] {
    let d = p1 - p0;
    let (h2, h3) = (h * h, h * h * h);
    [
        p0,
        v0,
        a0 / 2.0,
        (20.0 * d - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3),
        (-30.0 * d + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2) / (2.0 * h3 * h),
        (12.0 * d - 6.0 * (v1 + v0) * h + (a1 - a0) * h2) / (2.0 * h3 * h2),
    ]
}

/// How the velocity and acceleration at interior key points are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ViaRule {
    /// Velocity = mean of the slopes of the two neighbouring segments when they have the
    /// same sign, else 0; acceleration 0. The curve is C2 (acceleration continuous and
    /// zero at every via). The default, the rule the paper's description suggests.
    #[default]
    MeanSlope,
    /// Velocity and acceleration of the quintic spline through the key points (the
    /// degree-5 B-spline with the same end conditions). The curve is C4, and equals that
    /// spline.
    Spline,
}

impl ViaRule {
    /// The rule's name on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            ViaRule::MeanSlope => "mean-slope",
            ViaRule::Spline => "spline",
        }
    }
}

/// Piecewise quintic through `key`, one segment per pair of key points, with the via
/// values from `rule` and the end values from `ends` (rest where not given).
pub fn interpolate(
    key: &KeyPoints,
    rule: ViaRule,
    ends: &EndConditions,
    joint_names: Vec<String>,
) -> Result<Trajectory, TrajectoryError> {
    let [v_start, v_end, a_start, a_end] = ends.resolve(key.dof())?;
    let (n, dof) = (key.len(), key.dof());
    let t = key.times();
    let mut velocity = vec![0.0; n * dof];
    let mut acceleration = vec![0.0; n * dof];
    match rule {
        ViaRule::MeanSlope => {
            for i in 1..n - 1 {
                for j in 0..dof {
                    let before = (key.point(i)[j] - key.point(i - 1)[j]) / (t[i] - t[i - 1]);
                    let after = (key.point(i + 1)[j] - key.point(i)[j]) / (t[i + 1] - t[i]);
                    velocity[i * dof + j] = if before * after > 0.0 {
                        0.5 * (before + after)
                    } else {
                        0.0
                    };
                }
            }
        }
        ViaRule::Spline => {
            let spline = BSpline::interpolate(key, 5, ends)?
                .to_trajectory(joint_names.clone(), "bspline5")?;
            for i in 1..n - 1 {
                for j in 0..dof {
                    velocity[i * dof + j] = spline.value(j, 1, t[i]);
                    acceleration[i * dof + j] = spline.value(j, 2, t[i]);
                }
            }
        }
    }
    velocity[..dof].copy_from_slice(&v_start);
    velocity[(n - 1) * dof..].copy_from_slice(&v_end);
    acceleration[..dof].copy_from_slice(&a_start);
    acceleration[(n - 1) * dof..].copy_from_slice(&a_end);
    let mut coefficients = Vec::with_capacity((n - 1) * dof * 6);
    for i in 0..n - 1 {
        let h = t[i + 1] - t[i];
        for j in 0..dof {
            let (a, b) = (i * dof + j, (i + 1) * dof + j);
            coefficients.extend(segment(
                h,
                key.point(i)[j],
                velocity[a],
                acceleration[a],
                key.point(i + 1)[j],
                velocity[b],
                acceleration[b],
            ));
        }
    }
    Trajectory::new(
        joint_names,
        &format!("quintic/{}", rule.as_str()),
        5,
        t.to_vec(),
        coefficients,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::Poly;

    #[test]
    fn a_segment_meets_all_six_boundary_conditions() {
        let (h, p0, v0, a0, p1, v1, a1) = (1.7, 0.3, -0.8, 2.5, -1.1, 0.4, -3.0);
        let q = Poly::new(&segment(h, p0, v0, a0, p1, v1, a1));
        let v = q.derivative();
        let a = v.derivative();
        for (got, want) in [
            (q.eval(0.0), p0),
            (v.eval(0.0), v0),
            (a.eval(0.0), a0),
            (q.eval(h), p1),
            (v.eval(h), v1),
            (a.eval(h), a1),
        ] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}
