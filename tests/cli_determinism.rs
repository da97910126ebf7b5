//! Same input, same output: a plan does not depend on how fast or how busy the machine
//! is. Each task is planned on an idle machine and again while every core is kept busy;
//! `trajectory.json` must be byte for byte the same, and `report.json` the same but for
//! its stage timings.

mod common;

use common::loadplan;
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, BusyCores, TempDir};
use std::path::Path;

/// The report without its timings (the one part that measures the machine).
fn report_without_timings(dir: &Path) -> serde_json::Value {
    let mut report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    report
        .as_object_mut()
        .unwrap()
        .remove("timings_ms")
        .expect("the report has timings");
    report
}

/// Plans `task` (the example when `None`) idle and busy, compares the outputs, and returns
/// the report (without timings).
fn assert_same_plan_idle_and_busy(task: Option<&Path>, label: &str) -> serde_json::Value {
    let dir = TempDir::new(label);
    let outs = [dir.path().join("idle"), dir.path().join("busy")];
    for (i, out) in outs.iter().enumerate() {
        let mut args = vec!["plan", "--out", out.to_str().unwrap()];
        if let Some(t) = task {
            args.insert(1, t.to_str().unwrap());
        }
        let _load = (i == 1).then(BusyCores::start);
        loadplan(&args).expect_code(0);
    }
    let trajectories = outs
        .each_ref()
        .map(|o| std::fs::read_to_string(o.join("trajectory.json")).unwrap());
    assert!(
        trajectories[0] == trajectories[1],
        "{label}: trajectory.json differs"
    );
    let report = report_without_timings(&outs[0]);
    assert_eq!(
        report,
        report_without_timings(&outs[1]),
        "{label}: report.json differs"
    );
    report
}

#[test]
fn the_example_plans_the_same_on_a_busy_machine() {
    let report = assert_same_plan_idle_and_busy(None, "same-example");
    assert_eq!(report["outcome"], "clear");
}

#[test]
fn a_seven_axis_arm_with_numeric_ik_plans_the_same_on_a_busy_machine() {
    let dir = TempDir::new("same-panda");
    let urdf = dir.write("panda.urdf", tk::chains::panda().urdf());
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let mut ws = robot.workspace();
    // Key poses from configurations within the limits, so each is reachable with a
    // continuum of solutions (seven joints for six pose coordinates).
    let mut keys = String::new();
    for (i, q) in [
        [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8],
        [0.8, 0.2, 0.1, -1.6, 0.1, 1.9, 0.5],
        [-0.7, 0.4, -0.2, -1.2, -0.1, 1.7, 1.0],
    ]
    .iter()
    .enumerate()
    {
        robot.forward(q, &mut ws);
        let pose = robot.tip_pose(&ws);
        let (t, r) = (pose.translation.vector, pose.rotation);
        keys.push_str(&format!(
            "[[key]]\nname = \"k{i}\"\nxyz = [{}, {}, {}]\nquaternion = [{}, {}, {}, {}]\n\n",
            t.x, t.y, t.z, r.i, r.j, r.k, r.w
        ));
    }
    dir.write(
        "cell.toml",
        "name = \"panda cell\"\nmargin = 0.01\n\n[[obstacle]]\nname = \"post\"\ntype = \"box\"\nsize = [0.2, 0.2, 1.0]\nxyz = [1.2, 0.0, 0.5]\n",
    );
    let task = dir.write(
        "task.toml",
        format!(
            "name = \"panda\"\nrobot = \"panda.urdf\"\nscene = \"cell.toml\"\nseed = 3\n\n{keys}"
        ),
    );
    let report = assert_same_plan_idle_and_busy(Some(&task), "same-panda-plan");
    assert_eq!(report["solver"], "numeric");
    // Many solutions per key: the count rule, not a clock, ended each search.
    for key in report["keys"].as_array().unwrap() {
        assert!(key["solutions_found"].as_u64().unwrap() > 10, "{key}");
    }
}
