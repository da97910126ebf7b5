//! Closed-form inverse kinematics of six-axis revolute arms by subproblem decomposition,
//! after IK-Geo (Elias and Wen, "IK-Geo: Unified Robot Inverse Kinematics Using
//! Subproblem Decomposition"), found from the URDF whatever its frames.
//!
//! The chain is taken as a product of exponentials from the URDF's zero configuration,
//! as in [`crate::ur`]: `T(q) = E_1(q_1) ... E_6(q_6) M`, with `E_i(a)` the turn by `a`
//! about joint `i`'s axis line there and `M` the tip's pose there. Only the axis lines
//! enter, so axis directions, zero positions, joint signs and the base and tip frames are
//! free: an arm is detected by its geometry alone.
//!
//! The family solved here is the **spherical wrist**: axes 4, 5 and 6 meet at one point
//! `w` (or, read from the tip, axes 1, 2 and 3 meet: the chain is then solved reversed,
//! `T^-1 = M^-1 E_6(-q_6) ... E_1(-q_1)`). With `g = T M^-1`:
//!
//! 1. `E_4 E_5 E_6` keep `w`, so `E_1 E_2 E_3 w = g w`: a position problem of three
//!    joints, solved in closed form where two of axes 1 to 3 are parallel or meet
//!    ([`position`]); up to four solutions.
//! 2. The wrist must turn by `R_w = (R_1 R_2 R_3)^-1 R_g`. Axis 6's direction `h_6` goes
//!    to `t = R_w h_6`: `q_5` makes `R_5 h_6` lie at `t`'s angle from `h_4` (two
//!    solutions), `q_4` turns it onto `t`, and `q_6` does the rest. Where axis 5 is
//!    square to axes 4 and 6 (every industrial wrist), `R_5 h_6` sweeps a great circle
//!    through `h_4`, and `q_5` is the angle along it, `atan2(|h_4 x t|, h_4 . t)` from the
//!    singular one: exact to rounding however near the singularity. At the singularity
//!    (`t` within 1e-10 rad of `+-h_4`) only `q_4 + q_6` is determined; `q_4` is the
//!    reference's and the two flips coincide.
//!
//! Up to eight solutions, each verified by forward kinematics; every joint then takes
//! every angle equal to it modulo 2 pi within its limits, as for OPW arms.
//!
//! Detection tolerance: [`TOLERANCE`] (axes parallel or meeting to 1e-7 m and rad). The
//! model is then verified on 32 random configurations, as the OPW and UR models are.
//! Frames: the planning chain's base frame; metres and radians.

mod position;

pub use position::Position;

use crate::analytic::{
    self, ZeroAxes, closest_points, limits_of, six_revolute, solutions_within_limits, wrap,
    zero_axes,
};
use crate::subproblems::{angle_taking, rotate, turn, turns_meeting};
use crate::{IkSolver, Solutions};
use k::nalgebra as na;
use loadplan_robot::{FkWorkspace, Isometry, Robot};
use std::cell::RefCell;
use std::f64::consts::PI;

type V = na::Vector3<f64>;

/// Geometric tolerance of detection: axes closer to parallel than this (the sine of
/// their angle) are parallel, axis lines nearer than this (metres) meet.
pub const TOLERANCE: f64 = 1e-7;

/// How near (radians) axis 6's goal direction may come to axis 4 before the wrist is
/// taken as singular: joint 5 then lies exactly at the singularity and joint 4 keeps the
/// reference's angle, which moves the pose by at most this much.
const SINGULAR: f64 = 1e-10;

/// A model of a six-axis arm solved by subproblems: its axes at the zero configuration
/// (in the order solved: reversed when the chain is read from the tip), the wrist point
/// and the closed form of the position problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoModel {
    /// A point of each joint axis, metres, in the order solved.
    pub origin: [V; 6],
    /// Each joint axis's unit direction, in the order solved.
    pub direction: [V; 6],
    /// The tip's pose at the zero configuration (`M^-1` when reversed).
    pub tip: Isometry,
    /// Where the three wrist axes meet, metres.
    pub wrist: V,
    /// The closed form of the position problem of the first three axes solved.
    pub position: Position,
    /// True when the chain is solved from the tip: axes 1, 2 and 3 of the URDF meet.
    pub reversed: bool,
    /// True when axis 5 (solved order) is square to axes 4 and 6.
    square_wrist: bool,
}

impl GeoModel {
    /// The family, in words, with the URDF's joint numbers: "spherical wrist (axes 4, 5,
    /// 6 meet); axes 2 and 3 parallel".
    pub fn family(&self) -> String {
        let number = |i: usize| if self.reversed { 6 - i } else { i + 1 };
        let wrist = [3, 4, 5].map(number);
        let (name, mut axes) = if self.reversed {
            ("spherical shoulder", wrist)
        } else {
            ("spherical wrist", wrist)
        };
        axes.sort_unstable();
        format!(
            "{name} (axes {}, {}, {} meet); {}",
            axes[0],
            axes[1],
            axes[2],
            self.position.describe([0, 1, 2].map(number))
        )
    }
}

/// The axes of `robot`'s chain read from the tip: `T^-1 = M' E'_1(-q_6) ... E'_6(-q_1)`,
/// with each axis carried into the tip frame at the zero configuration.
fn reversed(axes: &ZeroAxes) -> ZeroAxes {
    let m_inv = axes.tip.inverse();
    ZeroAxes {
        origin: std::array::from_fn(|i| {
            m_inv
                .transform_point(&na::Point3::from(axes.origin[5 - i]))
                .coords
        }),
        direction: std::array::from_fn(|i| m_inv.rotation * axes.direction[5 - i]),
        tip: m_inv,
    }
}

/// The spherical-wrist model of `axes` read in their order, or why it is not one.
fn spherical(axes: &ZeroAxes, reversed: bool) -> Result<GeoModel, String> {
    let (o, z) = (&axes.origin, &axes.direction);
    let parallel = |a: usize, b: usize| z[a].cross(&z[b]).norm() <= TOLERANCE;
    if parallel(3, 4) || parallel(4, 5) {
        return Err("two neighbouring wrist axes are parallel".into());
    }
    let (w, _, apart) = closest_points(o[3], z[3], o[4], z[4]);
    let off6 = ((w - o[5]) - z[5] * (w - o[5]).dot(&z[5])).norm();
    if apart.max(off6) > TOLERANCE {
        return Err(format!(
            "axes 4, 5 and 6 do not meet (apart by {:.3e})",
            apart.max(off6)
        ));
    }
    let position = Position::detect(o, z, &w, TOLERANCE)?;
    Ok(GeoModel {
        origin: *o,
        direction: *z,
        tip: axes.tip,
        wrist: w,
        position,
        reversed,
        square_wrist: z[4].dot(&z[3]).abs().max(z[4].dot(&z[5]).abs()) <= TOLERANCE,
    })
}

/// Whether `robot`'s planning chain is solved by subproblems here (a spherical wrist, or a
/// spherical shoulder, with two of the other three axes parallel or meeting), with its
/// model when it is and the reason when it is not. The model is verified on 32 random
/// configurations: every solution must reproduce the pose by forward kinematics to
/// 1e-9 m and 1e-9 rad, and one must be the configuration itself.
pub fn detect(robot: &Robot) -> Result<GeoModel, String> {
    six_revolute(robot, "an arm solved by subproblems")?;
    let axes = zero_axes(robot);
    let model = match spherical(&axes, false) {
        Ok(model) => model,
        Err(wrist) => spherical(&reversed(&axes), true).map_err(|shoulder| {
            format!("no spherical wrist: {wrist}; read from the tip, {shoulder}")
        })?,
    };
    analytic::verify(robot, "subproblem", |target, reference| {
        inverse(&model, target, reference)
    })?;
    Ok(model)
}

/// Every joint vector (URDF angles, each in `(-pi, pi]`) reaching `target` (`T_base_tip`),
/// up to eight. Where an angle is free, `reference`'s is taken (see the module docs).
pub fn inverse(model: &GeoModel, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
    let (target, reference) = if model.reversed {
        (target.inverse(), std::array::from_fn(|i| -reference[5 - i]))
    } else {
        (*target, *reference)
    };
    let mut out = solve_spherical(model, &target, &reference);
    if model.reversed {
        for q in &mut out {
            *q = std::array::from_fn(|i| wrap(-q[5 - i]));
        }
    }
    out
}

/// [`inverse`] in the order solved.
fn solve_spherical(model: &GeoModel, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
    let (o, z) = (&model.origin, &model.direction);
    let g = target * model.tip.inverse();
    let p = g.transform_point(&na::Point3::from(model.wrist)).coords;
    let mut arm = Vec::with_capacity(4);
    model
        .position
        .solve(o, z, &model.wrist, &p, reference, &mut arm);
    // A direction across axis 6, to read its turn from.
    let helper = if z[5].x.abs() < 0.9 { V::x() } else { V::y() };
    let across6 = z[5].cross(&helper).normalize();
    let mut out = Vec::with_capacity(8);
    for [q1, q2, q3] in arm {
        let r123 = turn(&z[0], q1) * turn(&z[1], q2) * turn(&z[2], q3);
        let rw = r123.inverse() * g.rotation;
        let t = rw * z[5];
        let mut fifth = [0.0; 2];
        let n5 = if model.square_wrist {
            // R(h5, q5) h6 sweeps a great circle through h4.
            let Some(singular) = angle_taking(&z[4], &z[5], &z[3]) else {
                continue;
            };
            let spread = z[3].cross(&t).norm().atan2(z[3].dot(&t));
            if spread.min(PI - spread) < SINGULAR {
                // At the singularity: the flips coincide, and joint 4 keeps the
                // reference's angle (the pose moves by at most SINGULAR).
                fifth[0] = singular + if spread < SINGULAR { 0.0 } else { PI };
                1
            } else {
                fifth = [singular + spread, singular - spread];
                2
            }
        } else {
            match turns_meeting(&z[4], &z[5], &z[3], z[3].dot(&t)) {
                Some(turns) => {
                    let mut n = 0;
                    for a in turns {
                        fifth[n] = a;
                        n += 1;
                    }
                    n
                }
                None => continue,
            }
        };
        for &q5 in &fifth[..n5] {
            let u = rotate(&z[4], q5, &z[5]);
            let q4 = if n5 == 1 && model.square_wrist {
                reference[3]
            } else {
                angle_taking(&z[3], &u, &t).unwrap_or(reference[3])
            };
            let r6 = (turn(&z[3], q4) * turn(&z[4], q5)).inverse() * rw;
            let Some(q6) = angle_taking(&z[5], &across6, &(r6 * across6)) else {
                continue;
            };
            let q = [q1, q2, q3, q4, q5, q6].map(wrap);
            if q.iter().all(|v| v.is_finite()) {
                out.push(q);
            }
        }
    }
    out
}

/// The solver for an arm solved by subproblems.
pub struct GeoSolver<'a> {
    robot: &'a Robot,
    model: GeoModel,
    limits: Vec<(f64, f64)>,
    /// Forward kinematics for the checks, reused by every solve.
    ws: RefCell<FkWorkspace>,
}

impl<'a> GeoSolver<'a> {
    /// The solver for `robot` with its detected `model`.
    pub fn new(robot: &'a Robot, model: GeoModel) -> Self {
        Self {
            robot,
            model,
            limits: limits_of(robot),
            ws: RefCell::new(robot.workspace()),
        }
    }

    /// The model in use.
    pub fn model(&self) -> &GeoModel {
        &self.model
    }
}

impl IkSolver for GeoSolver<'_> {
    fn name(&self) -> &'static str {
        "geo"
    }

    fn family(&self) -> String {
        self.model.family()
    }

    /// Every solution within the limits, as the OPW solver gives them: each of the (up
    /// to eight) closed-form solutions with every angle equal to it modulo 2 pi within
    /// its joint's limits, confirmed by forward kinematics to 1e-9 m and 1e-9 rad.
    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        let reference: [f64; 6] = match seed {
            Some(s) => std::array::from_fn(|i| wrap(s[i])),
            None => [0.0; 6],
        };
        let solutions = inverse(&self.model, target, &reference);
        let ws = &mut *self.ws.borrow_mut();
        solutions_within_limits(self.robot, &self.limits, ws, solutions, target, out);
    }
}
