//! The analytic solver for ortho-parallel arms with a spherical wrist (OPW), after
//! Brandstoetter, Angerer and Hofbaur, "An analytical solution of the inverse kinematics
//! problem of industrial serial manipulators with an ortho-parallel basis and a
//! spherical wrist" (2014), in the convention of the opw_kinematics library.
//!
//! An OPW arm at its OPW zero has axis 1 along the base z axis through the base origin;
//! axes 2 and 3 parallel to the base y axis at `(a1, b, c1)` and `(a1, b, c1 + c2)`;
//! axis 4 vertical at `x = a1 + a2`; axes 4, 5, 6 meeting at the wrist centre
//! `(a1 + a2, b, c1 + c2 + c3)`; and the tip `c4` above the wrist centre with the base's
//! orientation. A URDF's joint angles relate to the OPW angles by
//! `q_opw[i] = sign_corrections[i] * q_urdf[i] - offsets[i]`.

use crate::analytic::{self, ZeroAxes, closest_points, revolute_chain, wrap, zero_axes};
use crate::{AnalyticSolver, ClosedForm};
use k::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use serde::Serialize;
use std::f64::consts::PI;

/// The seven OPW parameters, metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OpwParameters {
    /// Shoulder offset: axis 2 from axis 1, along x.
    pub a1: f64,
    /// Elbow offset: axis 4 from axis 3, perpendicular to the forearm.
    pub a2: f64,
    /// Lateral offset of the arm plane from axis 1, along y.
    pub b: f64,
    /// Height of axis 2 above the base.
    pub c1: f64,
    /// Upper arm: axis 2 to axis 3.
    pub c2: f64,
    /// Forearm: axis 3 to the wrist centre, along axis 4.
    pub c3: f64,
    /// Wrist centre to the tip, along axis 6.
    pub c4: f64,
}

/// An OPW model of a robot's planning chain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OpwModel {
    /// The geometry.
    pub parameters: OpwParameters,
    /// Joint offsets, radians: `q_opw = sign * q_urdf - offset`.
    pub offsets: [f64; 6],
    /// Sign corrections, +1 or -1.
    pub sign_corrections: [f64; 6],
}

impl OpwModel {
    fn urdf_angles(&self, q_opw: &[f64; 6]) -> [f64; 6] {
        std::array::from_fn(|i| self.sign_corrections[i] * (q_opw[i] + self.offsets[i]))
    }

    fn opw_angles(&self, q_urdf: &[f64]) -> [f64; 6] {
        std::array::from_fn(|i| self.sign_corrections[i] * q_urdf[i] - self.offsets[i])
    }
}

/// Geometric tolerance of detection, metres and radians. Real models are exact to about
/// 1e-11; the KUKA KR 210's CAD-derived origins are off by millimetres.
const TOLERANCE: f64 = 1e-7;

fn sign_of(x: f64) -> f64 {
    if x < 0.0 { -1.0 } else { 1.0 }
}

fn rot_z(angle: f64) -> na::Rotation3<f64> {
    na::Rotation3::from_axis_angle(&na::Vector3::z_axis(), angle)
}

fn rot_y(angle: f64) -> na::Rotation3<f64> {
    na::Rotation3::from_axis_angle(&na::Vector3::y_axis(), angle)
}

/// Whether the planning chain of `robot` is OPW, with its model when it is and the
/// reason when it is not. The model is derived from the joint axes at the URDF's zero
/// configuration and then verified: on 32 random configurations, forward kinematics of
/// every OPW solution must reproduce the pose to 1e-9 m and 1e-9 rad, and one of them
/// must be the configuration itself.
pub fn detect(robot: &Robot) -> Result<OpwModel, String> {
    revolute_chain(robot, 6, "an OPW arm")?;
    let axes = zero_axes::<6>(robot);
    let wrist = spherical_wrist(&axes)?;
    let model = derive(&axes, wrist)?;
    analytic::verify(robot, "OPW", |target, q| {
        inverse(&model.parameters, target, &model.opw_angles(q))
            .iter()
            .map(|solution| model.urdf_angles(solution))
            .collect()
    })?;
    Ok(model)
}

/// Checks the axes of an OPW arm at the zero configuration (axis 1 along the base z
/// axis through its origin, axes 2 and 3 parallel and perpendicular to it, a spherical
/// wrist); where axes 4, 5 and 6 meet, in the base frame.
fn spherical_wrist(axes: &ZeroAxes) -> Result<na::Vector3<f64>, String> {
    let (o, z) = (&axes.origin, &axes.direction);
    let up = na::Vector3::z();
    let fail = |what: &str, amount: f64| Err(format!("{what} (off by {amount:.3e})"));
    if z[0].cross(&up).norm() > TOLERANCE {
        return fail(
            "axis 1 is not along the base z axis",
            z[0].cross(&up).norm(),
        );
    }
    if o[0].xy().norm() > TOLERANCE {
        return fail(
            "axis 1 does not pass through the base origin",
            o[0].xy().norm(),
        );
    }
    let checks = [
        (
            z[1].dot(&z[0]).abs(),
            "axis 2 is not perpendicular to axis 1",
        ),
        (z[2].cross(&z[1]).norm(), "axis 3 is not parallel to axis 2"),
        (
            z[3].dot(&z[2]).abs(),
            "axis 4 is not perpendicular to axis 3",
        ),
        (
            z[4].dot(&z[3]).abs(),
            "axis 5 is not perpendicular to axis 4",
        ),
        (
            z[5].dot(&z[4]).abs(),
            "axis 6 is not perpendicular to axis 5",
        ),
    ];
    for (amount, what) in checks {
        if amount > TOLERANCE {
            return fail(what, amount);
        }
    }
    let (w, _, d45) = closest_points(o[3], z[3], o[4], z[4]);
    if d45 > TOLERANCE {
        return fail(
            "axes 4 and 5 do not meet, so the wrist is not spherical",
            d45,
        );
    }
    let (_, _, d6) = closest_points(w, z[4], o[5], z[5]);
    let off6 = ((w - o[5]) - z[5] * (w - o[5]).dot(&z[5])).norm();
    if off6 > TOLERANCE {
        return fail(
            "axis 6 misses the meeting point of axes 4 and 5, so the wrist is not spherical",
            off6.max(d6),
        );
    }

    Ok(w)
}

/// The OPW parameters, offsets and signs of the arm whose zero-configuration axes are
/// `axes` and whose wrist centre is `w` ([`spherical_wrist`]); an error when the tip frame
/// is not on axis 6 with its z axis along it.
fn derive(axes: &ZeroAxes, w: na::Vector3<f64>) -> Result<OpwModel, String> {
    let (o, z, tip) = (&axes.origin, &axes.direction, &axes.tip);
    let up = na::Vector3::z();
    let fail = |what: &str, amount: f64| Err(format!("{what} (off by {amount:.3e})"));
    // The arm plane: y' along +-axis 2, x' = y' x z; pick the side where the shoulder
    // offset (or, without one, the wrist) is in front.
    let frame = |y: na::Vector3<f64>| (y.cross(&up), y);
    let (mut x_arm, mut y_arm) = frame(z[1]);
    let in_front = |x: &na::Vector3<f64>| {
        let a1 = o[1].dot(x);
        if a1.abs() > TOLERANCE {
            a1 > 0.0
        } else {
            w.dot(x) >= 0.0
        }
    };
    if !in_front(&x_arm) {
        (x_arm, y_arm) = frame(-z[1]);
    }
    let plane = |p: &na::Vector3<f64>| (p.dot(&x_arm), p.dot(&y_arm), p.z);
    let phi1 = x_arm.y.atan2(x_arm.x);
    let (a1, _, c1) = plane(&o[1]);
    let (x3, _, z3) = plane(&o[2]);
    let c2 = (x3 - a1).hypot(z3 - c1);
    if c2 < TOLERANCE {
        return fail("axes 2 and 3 coincide", c2);
    }
    let theta2 = (x3 - a1).atan2(z3 - c1);
    let (xw, b, zw) = plane(&w);
    let (dx, dz) = (xw - x3, zw - z3);
    // Forearm direction in the arm plane, pointing from axis 3 toward the wrist.
    let (mut fx, mut fz) = (z[3].dot(&x_arm), z[3].z);
    let norm = fx.hypot(fz);
    (fx, fz) = (fx / norm, fz / norm);
    if fx * dx + fz * dz < 0.0 {
        (fx, fz) = (-fx, -fz);
    }
    let forearm = x_arm * fx + up * fz;
    let alpha = fx.atan2(fz);
    let a2 = dx * alpha.cos() - dz * alpha.sin();
    let c3 = dx * fx + dz * fz;
    let theta3 = alpha - theta2;
    let r0c = rot_z(phi1) * rot_y(alpha);
    let z5 = r0c.inverse() * z[4];
    let s5 = if z5.y.abs() > TOLERANCE {
        sign_of(z5.y)
    } else {
        sign_of(-z5.x)
    };
    let theta4 = (-s5 * z5.x).atan2(s5 * z5.y);
    let r0d = r0c * rot_z(theta4);
    let z6 = r0d.inverse() * z[5];
    let s6 = if z6.z.abs() > TOLERANCE {
        sign_of(z6.z)
    } else {
        sign_of(z6.x)
    };
    let theta5 = (s6 * z6.x).atan2(s6 * z6.z);
    let r0e = r0d * rot_y(theta5);
    let m = r0e.inverse() * tip.rotation.to_rotation_matrix();
    let tilt = (m[(2, 2)] - 1.0).abs();
    if tilt > TOLERANCE {
        return fail("the tip frame's z axis is not along axis 6", tilt);
    }
    let theta6 = m[(1, 0)].atan2(m[(0, 0)]);
    let z_tip = r0e * up;
    let reach = tip.translation.vector - w;
    let c4 = reach.dot(&z_tip);
    let off_axis = (reach - z_tip * c4).norm();
    if off_axis > TOLERANCE {
        return fail("the tip is not on axis 6", off_axis);
    }
    Ok(OpwModel {
        parameters: OpwParameters {
            a1,
            a2,
            b,
            c1,
            c2,
            c3,
            c4,
        },
        offsets: [-phi1, -theta2, -theta3, -theta4, -theta5, -theta6],
        sign_corrections: [
            sign_of(z[0].z),
            sign_of(z[1].dot(&y_arm)),
            sign_of(z[2].dot(&y_arm)),
            sign_of(z[3].dot(&forearm)),
            s5,
            s6,
        ],
    })
}

/// Up to eight OPW joint vectors (OPW angles, each in `(-pi, pi]` up to the offsets'
/// range) reaching `target`.
#[derive(Clone, Copy, Debug, Default)]
pub struct RawSolutions {
    q: [[f64; 6]; 8],
    n: usize,
}

impl RawSolutions {
    /// The solutions found.
    pub fn iter(&self) -> impl Iterator<Item = &[f64; 6]> {
        self.q[..self.n].iter()
    }

    fn push(&mut self, q: [f64; 6]) {
        if self.n < 8 && q.iter().all(|v| v.is_finite()) {
            self.q[self.n] = q;
            self.n += 1;
        }
    }
}

/// The closed-form inverse in OPW angles, with defined choices at the singularities,
/// taken from `reference` (OPW angles of a configuration to stay near):
///
/// - wrist (sin q5 below 1e-9): only the sum (q5 = 0) or difference (q5 = pi) of q4 and
///   q6 is determined; q4 is the reference's q4 and q6 takes the rest, and the two wrist
///   flips coincide;
/// - shoulder (the wrist centre within 1e-9 m of axis 1, lateral offset 0): q1 is free;
///   it is the reference's q1 (and that minus pi).
pub fn inverse(p: &OpwParameters, target: &Isometry, reference: &[f64; 6]) -> RawSolutions {
    let reference_q4 = reference[3];
    let r = target.rotation.to_rotation_matrix();
    let r = r.matrix();
    let t = target.translation.vector;
    let c = t - r.column(2) * p.c4;
    let (cx, cy, cz) = (c.x, c.y, c.z);
    let mut out = RawSolutions::default();
    let radial2 = cx * cx + cy * cy - p.b * p.b;
    if radial2 < 0.0 {
        return out;
    }
    let nx1 = radial2.sqrt() - p.a1;
    let tmp1 = if cx.hypot(cy) < 1e-9 && p.b == 0.0 {
        reference[0]
    } else {
        cy.atan2(cx)
    };
    let tmp2 = p.b.atan2(nx1 + p.a1);
    let theta1 = [tmp1 - tmp2, tmp1 + tmp2 - PI];
    let tmp3 = cz - p.c1;
    let s1_2 = nx1 * nx1 + tmp3 * tmp3;
    let tmp4 = nx1 + 2.0 * p.a1;
    let s2_2 = tmp4 * tmp4 + tmp3 * tmp3;
    let kappa_2 = p.a2 * p.a2 + p.c3 * p.c3;
    let c2_2 = p.c2 * p.c2;
    let acos = |x: f64| {
        if x.abs() <= 1.0 {
            x.acos()
        } else if x.abs() <= 1.0 + 1e-12 {
            if x > 0.0 { 0.0 } else { PI }
        } else {
            f64::NAN
        }
    };
    let (s1, s2) = (s1_2.sqrt(), s2_2.sqrt());
    let tmp13 = acos((s1_2 + c2_2 - kappa_2) / (2.0 * s1 * p.c2));
    let tmp14 = nx1.atan2(cz - p.c1);
    let tmp15 = acos((s2_2 + c2_2 - kappa_2) / (2.0 * s2 * p.c2));
    let tmp16 = (nx1 + 2.0 * p.a1).atan2(cz - p.c1);
    let theta2 = [-tmp13 + tmp14, tmp13 + tmp14, -tmp15 - tmp16, tmp15 - tmp16];
    let tmp9 = 2.0 * p.c2 * kappa_2.sqrt();
    let tmp10 = p.a2.atan2(p.c3);
    let tmp11 = acos((s1_2 - c2_2 - kappa_2) / tmp9);
    let tmp12 = acos((s2_2 - c2_2 - kappa_2) / tmp9);
    let theta3 = [tmp11 - tmp10, -tmp11 - tmp10, tmp12 - tmp10, -tmp12 - tmp10];
    for k in 0..4 {
        let q1 = theta1[k / 2];
        let (q2, q3) = (theta2[k], theta3[k]);
        if !(q1.is_finite() && q2.is_finite() && q3.is_finite()) {
            continue;
        }
        // The wrist: R_ce = R_0c^T R = Rz(q4) Ry(q5) Rz(q6).
        let r0c = rot_z(q1) * rot_y(q2 + q3);
        let rce = r0c.inverse().matrix() * r;
        let sin5 = rce[(0, 2)].hypot(rce[(1, 2)]);
        if sin5 < 1e-9 {
            let (q5, q6) = if rce[(2, 2)] > 0.0 {
                (0.0, rce[(1, 0)].atan2(rce[(0, 0)]) - reference_q4)
            } else {
                (PI, reference_q4 - (-rce[(1, 0)]).atan2(-rce[(0, 0)]))
            };
            out.push([q1, q2, q3, reference_q4, q5, wrap(q6)]);
            continue;
        }
        let q5 = sin5.atan2(rce[(2, 2)]);
        let q4 = rce[(1, 2)].atan2(rce[(0, 2)]);
        // Near the singularity q4 and q6 are each ill-determined (their entries are
        // O(sin q5)) but their sum (q5 near 0) or difference (near pi) is not:
        // R00 + R11 = (1 + c5) cos(q4 + q6), R10 - R01 = (1 + c5) sin(q4 + q6), and
        // R00 - R11 = (c5 - 1) cos(q4 - q6), R10 + R01 = (c5 - 1) sin(q4 - q6). Taking q6
        // from them keeps the pose exact to rounding however small sin q5 is.
        let q6 = if rce[(2, 2)] >= 0.0 {
            wrap((rce[(1, 0)] - rce[(0, 1)]).atan2(rce[(0, 0)] + rce[(1, 1)]) - q4)
        } else {
            wrap(q4 - (-(rce[(1, 0)] + rce[(0, 1)])).atan2(rce[(1, 1)] - rce[(0, 0)]))
        };
        out.push([q1, q2, q3, q4, q5, q6]);
        out.push([q1, q2, q3, wrap(q4 + PI), -q5, wrap(q6 + PI)]);
    }
    out
}

/// The analytic solver for an OPW chain.
pub type OpwSolver<'a> = AnalyticSolver<'a, OpwModel>;

impl ClosedForm for OpwModel {
    const NAME: &'static str = "opw";

    fn solutions(&self, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
        let reference = self.opw_angles(reference).map(wrap);
        inverse(&self.parameters, target, &reference)
            .iter()
            .map(|q| self.urdf_angles(q))
            .collect()
    }
}
