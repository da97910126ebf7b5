//! Linear moves end to end: the TCP of the planned trajectory, recomputed by the
//! closed-form OPW kinematics (independent of the model loadplan builds) every 0.1 mm of
//! its motion, stays within the tolerance of its line wherever the report says so, and
//! never beyond the certified bound.

mod common;

use common::loadplan;
use loadplan_robot::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use loadplan_testkit::{self as tk, OpwReference, TempDir};
use loadplan_trajectory::Trajectory;
use proptest::prelude::*;
use std::path::Path;

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `T_base_tcp` at `q` by the closed-form OPW formula, the TCP `tool_z` metres along
/// tool0's z axis.
fn opw_tcp(reference: &OpwReference, q: &[f64], tool_z: f64) -> Isometry {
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
fn dense(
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
fn check_moves(out: &Path, tcp: &dyn Fn(&[f64]) -> Isometry, lines: &[(Isometry, Isometry)]) {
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

fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry {
    Isometry::from_parts(
        na::Translation3::new(xyz[0], xyz[1], xyz[2]),
        na::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// The example's lines as its task file writes them: the lift 0.525 m up from the pick,
/// the insertion 0.32 m down from the port mouth (loader6 stands at the world origin).
fn example_lines() -> Vec<(Isometry, Isometry)> {
    let pi = std::f64::consts::PI;
    vec![
        (
            pose([0.675, 0.804, 0.375], [pi, 0.0, 0.8727]),
            pose([0.675, 0.804, 0.9], [pi, 0.0, 0.8727]),
        ),
        (
            pose([0.675, -0.804, 0.72], [pi, 0.0, -0.8727]),
            pose([0.675, -0.804, 0.4], [pi, 0.0, -0.8727]),
        ),
    ]
}

#[test]
fn the_example_lifts_and_inserts_within_the_tolerance_at_every_tenth_of_a_millimetre() {
    let dir = TempDir::new("linear-example");
    let out = dir.path().join("out");
    loadplan(&["plan", "--out", out.to_str().unwrap()]).expect_code(0);
    check_moves(
        &out,
        &|q| opw_tcp(&tk::loader6_opw(), q, 0.56),
        &example_lines(),
    );
}

#[test]
fn a_tcp_speed_cap_holds_on_every_linear_move() {
    let dir = TempDir::new("linear-speed");
    let text = tk::example_task_text().replace("seed = 1", "seed = 1\ntcp_speed = 0.3");
    let task = dir.write("task.toml", text);
    let out = dir.path().join("out");
    loadplan(&[
        "plan",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
    check_moves(
        &out,
        &|q| opw_tcp(&tk::loader6_opw(), q, 0.56),
        &example_lines(),
    );
    let report = read_json(&out.join("report.json"));
    for m in report["linear"].as_array().unwrap() {
        assert_eq!(m["tcp_speed_limit"].as_f64(), Some(0.3));
        assert!(m["tcp_speed_bound"].as_f64().unwrap() <= 0.3, "{m}");
    }
}

/// A task moving `urdf` (its SRDF beside it, when it has one) from joints `q` by the
/// offset `xyz`, `rpy` in its tool frame, linearly, in a scene with nothing in it.
fn line_task(dir: &TempDir, urdf: &Path, q: &[f64], xyz: [f64; 3], rpy: [f64; 3]) -> String {
    dir.write("empty.toml", "name = \"empty\"\nmargin = 0.01\n");
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.12}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let srdf = urdf.with_extension("srdf");
    let srdf = if srdf.is_file() {
        format!("srdf = \"{}\"\n", srdf.display())
    } else {
        String::new()
    };
    format!(
        "name = \"random line\"\nrobot = \"{}\"\n{srdf}scene = \"empty.toml\"\ntip = \"tool0\"\n\n\
         [[key]]\nname = \"start\"\njoints = [{}]\n\n\
         [[key]]\nname = \"end\"\nmotion = \"linear\"\nrelative_to = \"start\"\nxyz = [{}]\nrpy = [{}]\n",
        urdf.display(),
        list(q),
        list(&xyz),
        list(&rpy)
    )
}

/// The OPW arms at hand: loader6 and, with `../shared`, three vendors' arms.
fn arms() -> Vec<(String, std::path::PathBuf, OpwReference)> {
    let mut arms = vec![("loader6".to_string(), tk::loader6_urdf(), tk::loader6_opw())];
    if let Some(dir) = tk::shared_robots() {
        let references = tk::opw_references(&dir);
        for robot in tk::shared_robot_list(&dir) {
            if ["abb_irb2400", "kuka_kr6r900_2", "fanuc_m20ia"].contains(&robot.name.as_str()) {
                let reference = references[&robot.name].clone();
                arms.push((robot.name, robot.urdf, reference));
            }
        }
    }
    arms
}

#[test]
fn random_lines_on_several_arms_are_certified_only_where_they_hold() {
    for (name, urdf, reference) in arms() {
        let robot = Robot::load(&urdf, &Default::default()).unwrap();
        let ranges: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| {
                let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
                let pad = 0.2 * (hi - lo);
                (lo + pad, hi - pad)
            })
            .collect();
        let dir = TempDir::new("linear-random");
        let clear = std::cell::Cell::new(0);
        let mut runner = proptest::test_runner::TestRunner::new_with_rng(
            proptest::test_runner::Config {
                cases: 10,
                failure_persistence: None,
                ..Default::default()
            },
            proptest::test_runner::TestRng::deterministic_rng(
                proptest::test_runner::RngAlgorithm::ChaCha,
            ),
        );
        let joint = |(lo, hi): (f64, f64)| lo..hi;
        let strategy = (
            ranges.iter().map(|&r| joint(r)).collect::<Vec<_>>(),
            prop::array::uniform3(-1.0..1.0_f64),
            0.03..0.25_f64,
            prop::array::uniform3(-0.3..0.3_f64),
        );
        runner
            .run(&strategy, |(mut q, direction, length, rpy)| {
                // Away from the wrist singularity (joint 5 at 0) at the start.
                if q[4].abs() < 0.3 {
                    q[4] = 0.3_f64.copysign(q[4] + 1e-12);
                }
                let d = na::Vector3::from(direction);
                prop_assume!(d.norm() > 0.2);
                let xyz: [f64; 3] = (d.normalize() * length).into();
                let task = dir.write("task.toml", line_task(&dir, &urdf, &q, xyz, rpy));
                let out = dir.path().join("out");
                let run = loadplan(&[
                    "plan",
                    task.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                    "--json",
                ]);
                let report = run.json();
                if report["outcome"] == "clear" {
                    clear.set(clear.get() + 1);
                    let start = opw_tcp(&reference, &q, 0.0);
                    let end = start * pose(xyz, rpy);
                    check_moves(&out, &|q| opw_tcp(&reference, q, 0.0), &[(start, end)]);
                } else {
                    // A line it cannot follow (a limit, a singularity, the arm in its own
                    // way) fails at a named stage with exit 1, never a wrong "clear".
                    prop_assert_eq!(run.code, 1);
                    let stage = report["failure"]["stage"].as_str().unwrap();
                    prop_assert!(["linear", "ik", "collision"].contains(&stage), "{}", report);
                }
                Ok(())
            })
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            clear.get() >= 2,
            "{name}: only {} of the random lines planned",
            clear.get()
        );
    }
}
