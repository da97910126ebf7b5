//! Inverse kinematics of six-axis revolute arms by subproblem decomposition, after IK-Geo
//! (Elias and Wen, "IK-Geo: Unified Robot Inverse Kinematics Using Subproblem
//! Decomposition"), found from the URDF whatever its frames: every solution, in closed
//! form or by a 1-D search.
//!
//! The chain is taken as a product of exponentials from the URDF's zero configuration,
//! as in [`crate::ur`]: `T(q) = E_1(q_1) ... E_6(q_6) M`, with `E_i(a)` the turn by `a`
//! about joint `i`'s axis line there and `M` the tip's pose there. Only the axis lines
//! enter, so axis directions, zero positions, joint signs and the base and tip frames are
//! free: an arm is detected by its geometry alone. Each family is also tried read from the
//! tip: the chain is then solved reversed, `T^-1 = M^-1 E_6(-q_6) ... E_1(-q_1)`.
//!
//! Every family needs two of the first three axes parallel or meeting, so that where three
//! joints put one point has a closed form ([`Position`], up to four solutions). Then:
//!
//! - **Spherical wrist** (closed form): axes 4, 5 and 6 meet at `w`. With `g = T M^-1`,
//!   `E_4 E_5 E_6` keep `w`, so `E_1 E_2 E_3 w = g w` gives joints 1 to 3. The wrist must
//!   turn by `R_w = (R_1 R_2 R_3)^-1 R_g`: axis 6's direction `h_6` goes to `t = R_w h_6`,
//!   `q_5` makes `R_5 h_6` lie at `t`'s angle from `h_4` (two solutions), `q_4` turns it
//!   onto `t`, and `q_6` does the rest. Where axis 5 is square to axes 4 and 6 (every
//!   industrial wrist), `R_5 h_6` sweeps a great circle through `h_4`, and `q_5` is the
//!   angle along it, `atan2(|h_4 x t|, h_4 . t)` from the singular one: exact to rounding
//!   however near the singularity. At the singularity (`t` within 1e-10 rad of `+-h_4`)
//!   only `q_4 + q_6` is determined; `q_4` is the reference's and the two flips
//!   coincide. Up to eight solutions.
//! - **Two neighbouring axes meeting** (5 and 6, or 4 and 5) without a spherical wrist: a
//!   1-D search over joint 4 (or 6), on which the rest has the closed form above; up to
//!   sixteen solutions. How the search finds every root, and what it can miss, is in the
//!   docs of the search (`geo/search.rs`).
//!
//! Each solution is verified by forward kinematics; every joint then takes every angle
//! equal to it modulo 2 pi within its limits, as for OPW arms. A chain with no such pair
//! (no two neighbouring axes meeting or parallel at either end) is left to the numeric
//! solver.
//!
//! Detection tolerance: [`TOLERANCE`] (axes parallel or meeting to 1e-7 m and rad). The
//! model is then verified on 32 random configurations, as the OPW and UR models are.
//! Frames: the planning chain's base frame; metres and radians.

mod position;
pub mod redundant;
mod search;

pub use position::Position;

use crate::analytic::{self, ZeroAxes, closest_points, revolute_chain, wrap, zero_axes};
use crate::subproblems::{angle_taking, turn, turns_meeting};
use crate::{AnalyticSolver, ClosedForm};
use k::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use std::f64::consts::PI;

type V = na::Vector3<f64>;

/// Geometric tolerance of detection: axes closer to parallel than this (the sine of
/// their angle) are parallel, axis lines nearer than this (metres) meet.
pub const TOLERANCE: f64 = 1e-7;

/// How near (radians) axis 6's goal direction may come to axis 4 before the wrist is
/// taken as singular: joint 5 then lies exactly at the singularity and joint 4 keeps the
/// reference's angle, which moves the pose by at most this much.
const SINGULAR: f64 = 1e-10;

/// Which family an arm belongs to, in the order its axes are solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Family {
    /// Axes 4, 5 and 6 meet; `square`: axis 5 is square to axes 4 and 6.
    SphericalWrist {
        /// Axis 5 square to axes 4 and 6 (to [`TOLERANCE`]).
        square: bool,
    },
    /// Axes 5 and 6 meet; joint 4 is searched (see the module docs).
    SearchJoint4,
    /// Axes 4 and 5 meet; joint 6 is searched (see the module docs).
    SearchJoint6,
}

/// A model of a six-axis arm solved by subproblems: its axes at the zero configuration
/// (in the order solved: reversed when the chain is read from the tip), the point where
/// its meeting axes meet, and the closed form of the position problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoModel {
    /// A point of each joint axis, metres, in the order solved.
    pub origin: [V; 6],
    /// Each joint axis's unit direction, in the order solved.
    pub direction: [V; 6],
    /// The tip's pose at the zero configuration (`M^-1` when reversed).
    pub tip: Isometry,
    /// Where the meeting axes meet (the wrist centre of a spherical wrist), metres.
    pub wrist: V,
    /// The closed form of the position problem of the first three axes solved.
    pub position: Position,
    /// True when the chain is solved from the tip (`T^-1`, joints 6 to 1).
    pub reversed: bool,
    /// The family.
    pub kind: Family,
}

impl GeoModel {
    /// The family, in words, with the URDF's joint numbers: "spherical wrist (axes 4, 5,
    /// 6 meet); axes 2 and 3 parallel", "1-D search over joint 4 (axes 5 and 6 meet);
    /// axes 2 and 3 parallel".
    pub fn family(&self) -> String {
        self.family_numbered(1)
    }

    /// [`GeoModel::family`] with the six joints numbered from `first` (2 where they are a
    /// seven-axis arm's joints 2 to 7).
    pub(crate) fn family_numbered(&self, first: usize) -> String {
        let number = |i: usize| {
            if self.reversed {
                first + 5 - i
            } else {
                first + i
            }
        };
        let pair = |a: usize, b: usize| {
            let (a, b) = (number(a), number(b));
            (a.min(b), a.max(b))
        };
        let position = self.position.describe([0, 1, 2].map(number));
        match self.kind {
            Family::SphericalWrist { .. } => {
                let name = if self.reversed {
                    "spherical shoulder"
                } else {
                    "spherical wrist"
                };
                let mut axes = [3, 4, 5].map(number);
                axes.sort_unstable();
                format!(
                    "{name} (axes {}, {}, {} meet); {position}",
                    axes[0], axes[1], axes[2]
                )
            }
            Family::SearchJoint4 | Family::SearchJoint6 => {
                let (searched, (a, b)) = match self.kind {
                    Family::SearchJoint4 => (number(3), pair(4, 5)),
                    _ => (number(5), pair(3, 4)),
                };
                format!("1-D search over joint {searched} (axes {a} and {b} meet); {position}")
            }
        }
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

/// Where axes `a` and `b` of `axes` meet, or why they do not (parallel, or apart by more
/// than [`TOLERANCE`]).
fn meeting(axes: &ZeroAxes, a: usize, b: usize) -> Result<V, String> {
    let (o, z) = (&axes.origin, &axes.direction);
    if z[a].cross(&z[b]).norm() <= TOLERANCE {
        return Err(format!("axes {} and {} are parallel", a + 1, b + 1));
    }
    let (w, _, apart) = closest_points(o[a], z[a], o[b], z[b]);
    if apart > TOLERANCE {
        return Err(format!(
            "axes {} and {} do not meet (apart by {apart:.3e})",
            a + 1,
            b + 1
        ));
    }
    Ok(w)
}

/// The model of `axes` (read in their order) in `family`, or why it does not fit.
fn model(axes: &ZeroAxes, reversed: bool, family: Family) -> Result<GeoModel, String> {
    let (o, z) = (&axes.origin, &axes.direction);
    let wrist = match family {
        Family::SphericalWrist { .. } => {
            let w = meeting(axes, 3, 4)?;
            let off6 = ((w - o[5]) - z[5] * (w - o[5]).dot(&z[5])).norm();
            if z[5].cross(&z[4]).norm() <= TOLERANCE || off6 > TOLERANCE {
                return Err(format!("axes 4, 5 and 6 do not meet (apart by {off6:.3e})"));
            }
            w
        }
        Family::SearchJoint4 => meeting(axes, 4, 5)?,
        Family::SearchJoint6 => meeting(axes, 3, 4)?,
    };
    let position = Position::detect(o, z, &wrist, TOLERANCE)?;
    let kind = match family {
        Family::SphericalWrist { .. } => Family::SphericalWrist {
            square: z[4].dot(&z[3]).abs().max(z[4].dot(&z[5]).abs()) <= TOLERANCE,
        },
        other => other,
    };
    Ok(GeoModel {
        origin: *o,
        direction: *z,
        tip: axes.tip,
        wrist,
        position,
        reversed,
        kind,
    })
}

/// Whether `robot`'s planning chain is solved by subproblems here, with its model when it
/// is and the reason when it is not. The families are tried in this order, each read from
/// the base and then from the tip: a spherical wrist (closed form), then axes 5 and 6
/// meeting (joint 4 searched), then axes 4 and 5 meeting (joint 6 searched); each with
/// two of the first three axes parallel or meeting. The first whose model is verified is
/// taken: on 32 random configurations every solution must reproduce the pose by forward
/// kinematics to 1e-9 m and 1e-9 rad, and one must be the configuration itself.
pub fn detect(robot: &Robot) -> Result<GeoModel, String> {
    revolute_chain(robot, 6, "an arm solved by subproblems")?;
    let forward = zero_axes::<6>(robot);
    let backward = reversed(&forward);
    let mut reasons = Vec::new();
    for family in [
        Family::SphericalWrist { square: false },
        Family::SearchJoint4,
        Family::SearchJoint6,
    ] {
        for (axes, from_tip) in [(&forward, false), (&backward, true)] {
            let found = model(axes, from_tip, family).and_then(|model| {
                analytic::verify(robot, "subproblem", |target, reference| {
                    inverse(&model, target, reference)
                })
                .map(|()| model)
            });
            match found {
                Ok(model) => return Ok(model),
                Err(reason) => reasons.push(if from_tip {
                    format!("read from the tip, {reason}")
                } else {
                    reason
                }),
            }
        }
    }
    Err(reasons.join("; "))
}

/// Every joint vector (URDF angles, each in `(-pi, pi]`) reaching `target` (`T_base_tip`):
/// up to eight in closed form, up to sixteen by search. Where an angle is free,
/// `reference`'s is taken (see the module docs).
pub fn inverse(model: &GeoModel, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
    inverse_within_reach(model, target, reference, &mut [0.0; 4])
}

/// [`inverse`], with `margins` set, for a spherical wrist, to how far within reach each of
/// the four branches of the position problem is ([`Position::solve`]: above zero where it
/// exists); a search family leaves them as they are.
pub(super) fn inverse_within_reach(
    model: &GeoModel,
    target: &Isometry,
    reference: &[f64; 6],
    margins: &mut [f64; 4],
) -> Vec<[f64; 6]> {
    let (target, reference) = if model.reversed {
        (target.inverse(), std::array::from_fn(|i| -reference[5 - i]))
    } else {
        (*target, *reference)
    };
    let mut out = match model.kind {
        Family::SphericalWrist { square } => {
            solve_spherical(model, square, &target, &reference, margins)
        }
        Family::SearchJoint4 | Family::SearchJoint6 => search::solve(model, &target, &reference),
    };
    if model.reversed {
        for q in &mut out {
            *q = std::array::from_fn(|i| wrap(-q[5 - i]));
        }
    }
    out
}

/// [`inverse`] in the order solved.
fn solve_spherical(
    model: &GeoModel,
    square: bool,
    target: &Isometry,
    reference: &[f64; 6],
    margins: &mut [f64; 4],
) -> Vec<[f64; 6]> {
    let (o, z) = (&model.origin, &model.direction);
    let g = target * model.tip.inverse();
    let p = g.transform_point(&na::Point3::from(model.wrist)).coords;
    let mut arm = Vec::with_capacity(4);
    model
        .position
        .solve(o, z, &model.wrist, &p, reference, None, &mut arm, margins);
    // A direction across axis 6, to read its turn from.
    let helper = if z[5].x.abs() < 0.9 { V::x() } else { V::y() };
    let across6 = z[5].cross(&helper).normalize();
    let mut out = Vec::with_capacity(8);
    for (_, arm) in arm {
        let [q1, q2, q3] = arm.map(|t| t.angle());
        let r123 = turn(&z[0], q1) * turn(&z[1], q2) * turn(&z[2], q3);
        let rw = r123.inverse() * g.rotation;
        let t = rw * z[5];
        let mut fifth = [0.0; 2];
        let n5 = if square {
            // R(h5, q5) h6 sweeps a great circle through h4.
            let Some(singular) = angle_taking(&z[4], &z[5], &z[3]).map(|t| t.angle()) else {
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
                    for a in turns.angles() {
                        fifth[n] = a;
                        n += 1;
                    }
                    n
                }
                None => continue,
            }
        };
        for &q5 in &fifth[..n5] {
            let u = turn(&z[4], q5) * z[5];
            let q4 = if n5 == 1 && square {
                reference[3]
            } else {
                angle_taking(&z[3], &u, &t).map_or(reference[3], |t| t.angle())
            };
            let r6 = (turn(&z[3], q4) * turn(&z[4], q5)).inverse() * rw;
            let Some(q6) = angle_taking(&z[5], &across6, &(r6 * across6)).map(|t| t.angle()) else {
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
pub type GeoSolver<'a> = AnalyticSolver<'a, GeoModel>;

impl ClosedForm for GeoModel {
    const NAME: &'static str = "geo";

    fn family(&self) -> String {
        GeoModel::family(self)
    }

    fn solutions(&self, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
        inverse(self, target, reference)
    }
}
