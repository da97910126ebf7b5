//! Joint torques end to end: the plan's effort report, torque plot and CSV columns; the
//! `dynamics` command against the textbook two-link arm; a column too heavy (gravity
//! alone exceeds a limit: the plan fails naming the joint) and one whose inertial torques
//! exceed a limit (the plan is slowed until they fit); the torque step that the paper's
//! cubic B-spline has at its ends and the at-rest form does not.

mod common;

use common::{expect_bad_input, json_as, loadplan};
use loadplan_testkit::{self as tk, TempDir};
use std::path::Path;

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The example task with absolute paths, edited by `edit`, written into `dir`.
fn example_task(dir: &TempDir, name: &str, edit: impl Fn(String) -> String) -> String {
    dir.write(name, edit(tk::example_task_text()))
        .display()
        .to_string()
}

/// Plans `task` into `dir/out-NAME`, expecting `code`; the report.
fn plan(dir: &TempDir, task: &str, label: &str, code: i32) -> serde_json::Value {
    let out = dir.path().join(format!("out-{label}"));
    loadplan(&["plan", task, "--out", out.to_str().unwrap()]).expect_code(code);
    read_json(&out.join("report.json"))
}

fn largest_step(report: &serde_json::Value) -> f64 {
    report["effort"]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["largest_step"].as_f64().unwrap())
        .fold(0.0, f64::max)
}

#[test]
fn the_example_carries_its_steel_column_within_the_effort_limits_without_a_torque_step() {
    let dir = TempDir::new("effort-example");
    let out = dir.path().join("out");
    let run = loadplan(&["plan", "--out", out.to_str().unwrap()]).expect_code(0);
    assert!(
        run.stdout.contains("torques: peak use of an effort limit"),
        "{}",
        run.stdout
    );
    let report = read_json(&out.join("report.json"));
    let effort = &report["effort"];
    assert_eq!(effort["within"], true);
    assert!(effort["method"].as_str().unwrap().contains("not exact"));
    for j in effort["joints"].as_array().unwrap() {
        assert!(j["limit"].as_f64().unwrap() > 0.0, "{j}");
        assert!(j["ratio"].as_f64().unwrap() <= 1.0, "{j}");
    }
    // At rest at both ends: no step from rest to motion or back.
    let peak = effort["joints"][2]["peak"].as_f64().unwrap();
    assert!(
        largest_step(&report) < 1e-6 * peak,
        "{}",
        largest_step(&report)
    );
    assert!(out.join("torque.svg").is_file());
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("joint_1.effort") && header.contains("joint_6.effort"),
        "{header}"
    );
    // The dynamics command on the same trajectory, with the column in a scene of its
    // own, finds the same peaks.
    let cell = dir.write(
        "column.toml",
        "[[attached]]\nname = \"column\"\nlink = \"gripper\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.5\nxyz = [0.0, 0.0, 0.31]\ndensity = 7850.0\n",
    );
    let urdf = tk::loader6_urdf();
    let run = loadplan(&[
        "dynamics",
        urdf.to_str().unwrap(),
        "--trajectory",
        out.join("trajectory.json").to_str().unwrap(),
        "--scene",
        cell.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0);
    let summary: serde_json::Value =
        serde_json::from_str(run.stdout.lines().last().unwrap()).unwrap();
    for (a, b) in summary["summary"]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .zip(effort["joints"].as_array().unwrap())
    {
        let (pa, pb) = (a["peak"].as_f64().unwrap(), b["peak"].as_f64().unwrap());
        assert!((pa - pb).abs() < 1e-9 * pb, "{pa} against {pb}");
    }
}

#[test]
fn the_papers_cubic_bspline_steps_in_torque_at_its_ends_and_the_rest_form_does_not() {
    let dir = TempDir::new("effort-step");
    let clamped = example_task(&dir, "clamped.toml", |t| {
        t.replace("seed = 1", "seed = 1\nmethod = \"bspline\"")
    });
    let rest = example_task(&dir, "rest.toml", |t| t);
    let (clamped, rest) = (
        plan(&dir, &clamped, "clamped", 0),
        plan(&dir, &rest, "rest", 0),
    );
    let (a, b) = (largest_step(&clamped), largest_step(&rest));
    assert!(a > 50.0, "the clamped cubic's step: {a} N m");
    assert!(b < 1e-6 * a, "the at-rest cubic's step: {b} N m");
}

#[test]
fn a_column_too_heavy_for_gravity_fails_naming_the_joint() {
    let dir = TempDir::new("effort-heavy");
    let task = example_task(&dir, "heavy.toml", |t| {
        t.replace("density = 7850.0", "density = 200000.0")
    });
    let report = plan(&dir, &task, "heavy", 1);
    let failure = &report["failure"];
    assert_eq!(failure["stage"], "dynamics", "{failure}");
    let message = failure["message"].as_str().unwrap();
    assert!(
        message.contains("joint_2") && message.contains("gravity"),
        "{message}"
    );
}

#[test]
fn a_torque_beyond_its_limit_is_slowed_until_it_fits() {
    let dir = TempDir::new("effort-slowed");
    let base = plan(&dir, &example_task(&dir, "base.toml", |t| t), "base", 0);
    let peak = base["effort"]["joints"][0]["peak"].as_f64().unwrap();
    // Joint 1 (about the vertical) carries no gravity: its whole torque is inertial, so
    // a lower limit is met by moving more slowly.
    let limit = 0.6 * peak;
    let task = example_task(&dir, "slowed.toml", |t| {
        t.replacen(
            "[[key]]",
            &format!("[joint_limits.joint_1]\neffort = {limit}\n\n[[key]]"),
            1,
        )
    });
    let slowed = plan(&dir, &task, "slowed", 0);
    let effort = &slowed["effort"];
    assert_eq!(effort["within"], true, "{effort}");
    let ratio = effort["joints"][0]["ratio"].as_f64().unwrap();
    assert!(ratio <= 1.0 && ratio > 0.95, "{ratio}");
    let notes: Vec<String> = json_as(&slowed["notes"]);
    assert!(
        notes.iter().any(|n| n.contains("slowed uniformly")),
        "{notes:?}"
    );
    // Torque falls with the square of the time scale: about 1 / sqrt(0.6) slower.
    let stretch = slowed["duration"].as_f64().unwrap() / base["duration"].as_f64().unwrap();
    assert!(stretch > 1.2 && stretch < 1.4, "{stretch}");
}

#[test]
fn dynamics_at_given_states_gives_the_textbook_torques() {
    let dir = TempDir::new("dynamics-states");
    let urdf = dir.write("two_link.urdf", tk::two_link::urdf());
    let states: [[f64; 6]; 2] = [
        [0.3, -0.7, 1.0, 0.5, -2.0, 3.0],
        [1.2, 0.4, -0.5, 1.5, 0.7, -1.0],
    ];
    let mut csv =
        String::from("t,shoulder.pos,elbow.pos,shoulder.vel,elbow.vel,shoulder.acc,elbow.acc\n");
    for (k, s) in states.iter().enumerate() {
        csv.push_str(&format!(
            "{k},{}\n",
            s.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(",")
        ));
    }
    let file = dir.write("states.csv", csv);
    let run = loadplan(&[
        "dynamics",
        urdf.to_str().unwrap(),
        "--trajectory",
        file.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0);
    let lines: Vec<serde_json::Value> = run
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3, "two states and a summary");
    for (line, s) in lines.iter().zip(&states) {
        let [q1, q2, v1, v2, a1, a2] = *s;
        let [t1, t2] = tk::two_link::torques([q1, q2], [v1, v2], [a1, a2]);
        let effort: Vec<f64> = json_as(&line["effort"]);
        assert!(
            (effort[0] - t1).abs() < 1e-9 * t1.abs().max(1.0),
            "{effort:?} {t1}"
        );
        assert!(
            (effort[1] - t2).abs() < 1e-9 * t2.abs().max(1.0),
            "{effort:?} {t2}"
        );
    }
    assert!(lines[2]["summary"]["joints"][0]["largest_step"].is_null());
}

#[test]
fn bad_dynamics_input_exits_2_naming_what_is_wrong() {
    let dir = TempDir::new("dynamics-bad");
    let urdf = dir.write("two_link.urdf", tk::two_link::urdf());
    let partial = dir.write("partial.csv", "t,shoulder.pos,elbow.pos\n0,0.1,0.2\n");
    expect_bad_input(
        &[
            "dynamics",
            urdf.to_str().unwrap(),
            "--trajectory",
            partial.to_str().unwrap(),
        ],
        &["partial.csv", "shoulder.vel"],
    );
    expect_bad_input(
        &[
            "dynamics",
            urdf.to_str().unwrap(),
            "--trajectory",
            partial.to_str().unwrap(),
            "--gravity",
            "0,-9.81",
        ],
        &["--gravity", "gx,gy,gz"],
    );
    let massless = dir.write("rod.urdf", tk::ROD_URDF);
    expect_bad_input(
        &[
            "dynamics",
            massless.to_str().unwrap(),
            "--trajectory",
            partial.to_str().unwrap(),
        ],
        &["rod.urdf", "<inertial>"],
    );
}
