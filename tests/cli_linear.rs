//! Linear moves end to end: the TCP of the planned trajectory, recomputed by the
//! closed-form OPW kinematics (independent of the model loadplan builds) every 0.1 mm of
//! its motion, stays within the tolerance of its line wherever the report says so, and
//! never beyond the certified bound.

mod common;

use common::linear::{check_moves, opw_tcp, pose, read_json};
use common::loadplan;
use loadplan_robot::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use loadplan_testkit::{self as tk, OpwReference, TempDir};
use proptest::prelude::*;
use std::path::Path;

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
