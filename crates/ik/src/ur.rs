//! The analytic solver for arms built like Universal Robots': axes 2, 3 and 4 parallel,
//! and axes 5 and 6 meeting (a wrist that is not spherical, so not OPW).
//!
//! The chain is taken as a product of exponentials from the URDF's zero configuration:
//! `T(q) = E_1(q_1) ... E_6(q_6) M`, where `E_i(a)` turns by `a` about joint `i`'s axis
//! line there (through `origin[i]` along `direction[i]`, base frame) and `M` is the tip's
//! pose there, so no joint offsets or sign conventions need to be found. With `g = T M^-1`:
//!
//! 1. The point `w` where axes 5 and 6 meet is moved by joints 1 to 4 only, and turns
//!    about the parallel axes keep its component along them: `q_1` makes `E_1(q_1)^-1 g w`
//!    have the component of `w` along axis 2 (two solutions).
//! 2. Likewise for directions: `E_5(q_5)` must give axis 6's direction the component
//!    along axis 2 that `R_1^-1 R_g` gives it (two solutions, from an `atan2` of the
//!    parts along and across axis 2, exact near the wrist singularity).
//! 3. `q_6` turns `R_g^-1 R_1 z_2` onto `R_5^-1 z_2` about axis 6 (one solution). At the
//!    wrist singularity, where both lie along axis 6, `q_6` is free along a family of
//!    solutions: it is the reference's where the arm then reaches, else the one that puts
//!    the elbow nearest a right angle.
//! 4. What is left, `E_2 E_3 E_4`, is a motion in the plane across the parallel axes: its
//!    turn is `q_2 + q_3 + q_4` (signed by each axis's sense), and it carries a point of
//!    axis 4 to where joints 2 and 3 must put it, a planar two-link problem (two
//!    solutions of `q_3` by the law of cosines, then `q_2`).
//!
//! Eight solutions at most, each verified by forward kinematics. Frames: the planning
//! chain's base frame; metres and radians.

use crate::analytic::{self, ZeroAxes, closest_points, revolute_chain, wrap, zero_axes};
use crate::subproblems::{Turns, angle_taking, screw, turn, turns_meeting};
use crate::{AnalyticSolver, ClosedForm};
use k::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use std::f64::consts::PI;

/// Geometric tolerance of detection, metres and radians (as for OPW arms).
const TOLERANCE: f64 = 1e-7;

/// The model of a chain with three parallel axes and an offset wrist: its joint axes and
/// tip at the zero configuration, in the chain's base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrModel {
    /// A point of each joint axis, metres.
    pub origin: [na::Vector3<f64>; 6],
    /// Each joint axis's unit direction (positive angles turn by the right-hand rule).
    pub direction: [na::Vector3<f64>; 6],
    /// `T_base_tip` at the zero configuration.
    pub tip: Isometry,
    /// Where axes 5 and 6 meet, metres.
    pub wrist: na::Vector3<f64>,
}

/// Whether the planning chain of `robot` has three parallel axes (2, 3, 4) and axes 5 and
/// 6 meeting, with its model when it does and the reason when it does not. The model is
/// verified on 32 random configurations: every solution must reproduce the pose by
/// forward kinematics to 1e-9 m and 1e-9 rad, and one must be the configuration itself.
pub fn detect(robot: &Robot) -> Result<UrModel, String> {
    revolute_chain(robot, 6, "an arm with three parallel axes")?;
    let ZeroAxes {
        origin,
        direction: z,
        tip,
    } = zero_axes::<6>(robot);
    let across = |x: na::Vector3<f64>| x - z[1] * x.dot(&z[1]);
    let (wrist, _, apart) = closest_points(origin[4], z[4], origin[5], z[5]);
    // What must vanish, and what must not (where the subproblems degenerate).
    let vanishing = [
        (z[2].cross(&z[1]).norm(), "axis 3 is not parallel to axis 2"),
        (z[3].cross(&z[1]).norm(), "axis 4 is not parallel to axis 2"),
        (
            z[4].dot(&z[1]).abs(),
            "axis 5 is not perpendicular to axes 2 to 4",
        ),
        (
            z[5].dot(&z[4]).abs(),
            "axis 6 is not perpendicular to axis 5",
        ),
        (apart, "axes 5 and 6 do not meet"),
    ];
    for (amount, what) in vanishing {
        if amount > TOLERANCE {
            return Err(format!("{what} (off by {amount:.3e})"));
        }
    }
    let apart_enough = [
        (z[0].cross(&z[1]).norm(), "axis 1 is parallel to axis 2"),
        (
            across(origin[2] - origin[1]).norm(),
            "axes 2 and 3 coincide",
        ),
        (
            across(origin[3] - origin[2]).norm(),
            "axes 3 and 4 coincide",
        ),
    ];
    for (amount, what) in apart_enough {
        if amount <= TOLERANCE {
            return Err(format!("{what} (apart by {amount:.3e})"));
        }
    }
    let model = UrModel {
        origin,
        direction: z,
        tip,
        wrist,
    };
    analytic::verify(robot, "three-parallel-axes", |target, reference| {
        inverse(&model, target, reference)
    })?;
    Ok(model)
}

/// Every joint vector (URDF angles, each in `(-pi, pi]`) reaching `target` (`T_base_tip`),
/// up to eight. Where an angle is free it is `reference`'s: the wrist point on axis 1 with
/// no lateral offset (joint 1), and at the wrist singularity joint 6 where the arm then
/// reaches (see the module's step 3).
pub fn inverse(model: &UrModel, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
    let (o, z) = (&model.origin, &model.direction);
    let g = target * model.tip.inverse();
    let across = |x: na::Vector3<f64>| x - z[1] * x.dot(&z[1]);
    let wrist = g.transform_point(&na::Point3::from(model.wrist)).coords;
    let first = turns_meeting(
        &z[0],
        &z[1],
        &(wrist - o[0]),
        (model.wrist - o[0]).dot(&z[1]),
    )
    .unwrap_or_else(|| Turns::one(reference[0]));
    let (s3, s4) = (z[2].dot(&z[1]).signum(), z[3].dot(&z[1]).signum());
    // A direction across the parallel axes, to read the turn of joints 2 to 4 from.
    let helper = if z[1].x.abs() < 0.9 {
        na::Vector3::x()
    } else {
        na::Vector3::y()
    };
    let sideways = z[1].cross(&helper).normalize();
    let (a, b) = (across(o[2] - o[1]), across(o[3] - o[2]));
    let mut out = Vec::with_capacity(8);
    for q1 in first.angles() {
        let e1 = screw(&o[0], &z[0], q1);
        let r1 = e1.rotation;
        // Axis 6's direction must have the component `n . z_2` along the parallel axes.
        // Axis 5 is across them and axis 6 across axis 5, so `R_5(a) z_6` sweeps a unit
        // circle through `z_2`: `z_2 . R_5(a) z_6 = cos(a - middle)`, and the sine is the
        // part of `n` across `z_2`, which stays exact near the wrist singularity, where
        // the cosine is near 1.
        let n = r1.inverse() * (g.rotation * z[5]);
        let middle = z[1].dot(&z[4].cross(&z[5])).atan2(z[1].dot(&z[5]));
        let spread = across(n).norm().atan2(n.dot(&z[1]));
        // At the singularity the two coincide (and `Solutions` keeps one).
        for q5 in [middle + spread, middle - spread] {
            let u = g.rotation.inverse() * (r1 * z[1]);
            let w = turn(&z[4], -q5) * z[1];
            // What joints 2 to 4 must do for a given `q6`: their turn, and where axis 4
            // must be put, across the parallel axes from axis 2.
            let planar_at = |q6: f64| {
                let planar = e1.inverse() * g * screw(&o[5], &z[5], -q6) * screw(&o[4], &z[4], -q5);
                let sum = angle_taking(&z[1], &sideways, &(planar.rotation * sideways))
                    .map(|t| t.angle());
                let d = across(planar.transform_point(&na::Point3::from(o[3])).coords - o[1]);
                (sum, d)
            };
            let reaches = |d: &na::Vector3<f64>| {
                (d.norm_squared() - a.norm_squared() - b.norm_squared()).abs()
                    <= 2.0 * a.norm() * b.norm()
            };
            let q6 = angle_taking(&z[5], &u, &w).map_or_else(
                || {
                    // The wrist singularity: axis 6 along the parallel axes, so joint 6 shares
                    // one turn with joints 2 to 4 and carries axis 4's place round a circle
                    // (its squared distance from axis 2 a sinusoid in `q6`). The reference's
                    // `q6` where the arm reaches that place; else the `q6` that brings it
                    // nearest the elbow's right angle.
                    if reaches(&planar_at(reference[5]).1) {
                        return reference[5];
                    }
                    let f = |q6: f64| planar_at(q6).1.norm_squared();
                    let (f0, f1, f2) = (f(0.0), f(0.5 * PI), f(PI));
                    let mean = 0.5 * (f0 + f2);
                    let (c, s) = (0.5 * (f0 - f2), f1 - mean);
                    let right_angle = a.norm_squared() + b.norm_squared();
                    s.atan2(c) + ((right_angle - mean) / c.hypot(s)).clamp(-1.0, 1.0).acos()
                },
                |t| t.angle(),
            );
            let (sum, d) = planar_at(q6);
            let Some(sum) = sum else {
                continue;
            };
            let third = turns_meeting(
                &z[2],
                &b,
                &a,
                0.5 * (d.norm_squared() - a.norm_squared() - b.norm_squared()),
            )
            .unwrap_or_else(|| Turns::one(reference[2]));
            for q3 in third.angles() {
                let elbow = a + turn(&z[2], q3) * b;
                let q2 = angle_taking(&z[1], &elbow, &d).map_or(reference[1], |t| t.angle());
                let q4 = s4 * (sum - q2 - s3 * q3);
                let q = [q1, q2, q3, q4, q5, q6].map(wrap);
                if q.iter().all(|v| v.is_finite()) {
                    out.push(q);
                }
            }
        }
    }
    out
}

/// The analytic solver for a chain with three parallel axes and an offset wrist.
pub type UrSolver<'a> = AnalyticSolver<'a, UrModel>;

impl ClosedForm for UrModel {
    const NAME: &'static str = "ur";

    fn solutions(&self, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
        inverse(self, target, reference)
    }
}
