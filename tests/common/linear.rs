//! Checking linear moves independently of loadplan's model: the closed-form OPW
//! kinematics, distances to segments and arcs, dense sampling of a planned trajectory.

use loadplan_robot::Isometry;
use loadplan_robot::nalgebra as na;
use loadplan_testkit::{self as tk, OpwReference};
use loadplan_trajectory::Trajectory;
use std::path::Path;

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `T_base_tcp` at `q` by the closed-form OPW formula, the TCP `tool_z` metres along
/// tool0's z axis.
pub fn opw_tcp(reference: &OpwReference, q: &[f64], tool_z: f64) -> Isometry {
    let (p, r) = tk::opw_forward(reference, &[q[0], q[1], q[2], q[3], q[4], q[5]]);
    let rotation = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_row_slice(&r.concat()));
    let position = na::Vector3::new(p[0], p[1], p[2]) + rotation * na::Vector3::z() * tool_z;
    Isometry::from_parts(
        position.into(),
        na::UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// Distance of `p` from the segment `a`-`b`.
fn distance_to_segment(p: &na::Vector3<f64>, a: &na::Vector3<f64>, b: &na::Vector3<f64>) -> f64 {
    let d = b - a;
    let s = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - (a + d * s)).norm()
}

/// Angle of `r` from the shortest arc between `a` and `b`: a grid over the arc, then a
/// golden-section search around the nearest grid point.
fn angle_to_arc(
    r: &na::UnitQuaternion<f64>,
    a: &na::UnitQuaternion<f64>,
    b: &na::UnitQuaternion<f64>,
) -> f64 {
    let at = |s: f64| r.angle_to(&a.try_slerp(b, s, 1e-12).unwrap_or(*a));
    let grid = 200;
    let best = (0..=grid)
        .min_by(|&i, &j| at(i as f64 / grid as f64).total_cmp(&at(j as f64 / grid as f64)))
        .unwrap();
    let (mut lo, mut hi) = (
        (best as f64 - 1.0).max(0.0) / grid as f64,
        (best as f64 + 1.0).min(grid as f64) / grid as f64,
    );
    for _ in 0..60 {
        let (c, d) = (hi - 0.618 * (hi - lo), lo + 0.618 * (hi - lo));
        if at(c) < at(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    at(0.5 * (lo + hi)).min(at(best as f64 / grid as f64))
}

/// The largest distance from the line (m), angle from the arc (rad) and average speed
/// between samples (m/s) of the TCP over `[ta, tb]`, sampled so that it moves at most
/// 0.1 mm from one sample to the next.
pub fn dense(
    trajectory: &Trajectory,
    (ta, tb): (f64, f64),
    tcp: &dyn Fn(&[f64]) -> Isometry,
    (from, to): (&Isometry, &Isometry),
) -> (f64, f64, f64) {
    let mut q = vec![0.0; trajectory.dof()];
    let mut pose_at = |t: f64| {
        trajectory.position_into(t, &mut q);
        tcp(&q)
    };
    let (a, b) = (from.translation.vector, to.translation.vector);
    let (mut worst_p, mut worst_o, mut fastest) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut t, mut dt) = (ta, 1e-3);
    let mut here = pose_at(t);
    loop {
        worst_p = worst_p.max(distance_to_segment(&here.translation.vector, &a, &b));
        worst_o = worst_o.max(angle_to_arc(&here.rotation, &from.rotation, &to.rotation));
        if t >= tb {
            break;
        }
        let (next_t, next) = loop {
            let n = (t + dt).min(tb);
            let pose = pose_at(n);
            if (pose.translation.vector - here.translation.vector).norm() <= 1e-4 || dt < 1e-9 {
                break (n, pose);
            }
            dt *= 0.5;
        };
        let step = (next.translation.vector - here.translation.vector).norm();
        fastest = fastest.max(step / (next_t - t));
        if step < 0.5e-4 {
            dt *= 2.0;
        }
        (t, here) = (next_t, next);
    }
    (worst_p, worst_o, fastest)
}

/// Checks every linear move of a plan in `out` against the dense recomputation, the TCP
/// by `tcp`, each line's ends `lines[i]` (in the frame of `tcp`).
pub fn check_moves(out: &Path, tcp: &dyn Fn(&[f64]) -> Isometry, lines: &[(Isometry, Isometry)]) {
    let report = read_json(&out.join("report.json"));
    let trajectory =
        Trajectory::from_json(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    let moves = report["linear"].as_array().unwrap();
    assert_eq!(moves.len(), lines.len());
    for (m, (from, to)) in moves.iter().zip(lines) {
        let f = |path: &str| {
            path.split('.')
                .fold(m, |v, k| &v[k])
                .as_f64()
                .unwrap_or_else(|| panic!("{path} in {m}"))
        };
        let span = (
            m["time"][0].as_f64().unwrap(),
            m["time"][1].as_f64().unwrap(),
        );
        let (p, o, speed) = dense(&trajectory, span, tcp, (from, to));
        let name = format!("{} -> {}", m["from"], m["to"]);
        // Within the tolerance, and never beyond the certified bound.
        assert!(p <= f("position.tolerance"), "{name}: {p} m");
        assert!(o <= f("orientation.tolerance"), "{name}: {o} rad");
        assert!(
            p <= f("position.certified") + 1e-9,
            "{name}: {p} m beyond the bound"
        );
        assert!(
            o <= f("orientation.certified") + 1e-9,
            "{name}: {o} rad beyond the bound"
        );
        assert!(
            speed <= f("tcp_speed_bound") + 1e-9,
            "{name}: {speed} m/s beyond the bound"
        );
        // The bound is within twice the deviation (or 1% of the tolerance, for a move
        // that hardly strays), and what the certification measured is what is there.
        let slack = |measured: f64, tolerance: f64| 2.0 * measured.max(0.01 * tolerance) + 1e-9;
        assert!(
            f("position.certified") <= slack(p, f("position.tolerance")),
            "{name}: bound {} for {p} m",
            f("position.certified")
        );
        assert!(
            f("orientation.certified") <= slack(o, f("orientation.tolerance")),
            "{name}: bound {} for {o} rad",
            f("orientation.certified")
        );
        assert!((f("position.measured") - p).abs() < 1e-5, "{name}");
        assert!(
            (f("tcp_speed_measured") - speed).abs() < 0.02 * speed + 1e-6,
            "{name}"
        );
    }
}

pub fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry {
    Isometry::from_parts(
        na::Translation3::new(xyz[0], xyz[1], xyz[2]),
        na::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}
