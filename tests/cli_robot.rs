//! `loadplan inspect` and `loadplan fk` end to end.

mod common;

use common::{expect_bad_input, json_as, loadplan};
use loadplan_testkit::{self as tk, TempDir, TestRng};

const LOADER6: &str = "robots/loader6/loader6.urdf";

#[test]
fn inspect_json_describes_the_loader_arm() {
    let v = loadplan(&[
        "inspect",
        LOADER6,
        "--limits",
        "robots/loader6/limits.toml",
        "--json",
    ])
    .expect_code(0)
    .json();
    assert_eq!(v["robot"], "loader6");
    assert_eq!(v["base"], "base_link");
    assert_eq!(v["tip"], "tool0");
    assert_eq!(v["dof"], 6);
    let joints = v["joints"].as_array().unwrap();
    let j2 = joints.iter().find(|j| j["name"] == "joint_2").unwrap();
    assert_eq!(j2["type"], "revolute");
    assert_eq!(j2["lower"], -0.4);
    assert_eq!(j2["upper"], 2.7);
    assert_eq!(j2["velocity"], 2.0);
    assert_eq!(j2["acceleration"], 4.0);
    let links = v["links"].as_array().unwrap();
    let gripper = links.iter().find(|l| l["name"] == "gripper").unwrap();
    assert_eq!(gripper["collision"].as_array().unwrap().len(), 3);
    assert_eq!(gripper["collision"][1]["type"], "box");
}

#[test]
fn inspect_shows_continuous_joints_without_position_limits() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let urdf = dir.join("abb_irb6640_185_280/abb_irb6640_185_280.urdf");
    let v = loadplan(&["inspect", urdf.to_str().unwrap(), "--json"])
        .expect_code(0)
        .json();
    let cylinder = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "joint_cylinder")
        .unwrap();
    assert_eq!(cylinder["type"], "continuous");
    assert!(cylinder["lower"].is_null() && cylinder["upper"].is_null());
    assert_eq!(cylinder["mimic"]["joint"], "joint_2");
    assert_eq!(v["dof"], 6);
}

#[test]
fn inspect_loads_every_shared_robot() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    for r in tk::shared_robot_list(&dir) {
        let v = loadplan(&["inspect", r.urdf.to_str().unwrap(), "--json"])
            .expect_code(0)
            .json();
        assert_eq!(v["dof"], 6, "{}", r.name);
    }
}

#[test]
fn fk_json_matches_the_closed_form_opw_kinematics() {
    let opw = tk::loader6_opw();
    let mut rng = TestRng::new(21);
    for _ in 0..5 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
        let joints = q.map(|x| format!("{x:.17}")).join(",");
        let v = loadplan(&["fk", LOADER6, "--joints", &joints, "--json"])
            .expect_code(0)
            .json();
        let (position, _) = tk::opw_forward(&opw, &q);
        for i in 0..3 {
            assert!((v["position"][i].as_f64().unwrap() - position[i]).abs() < 1e-9);
        }
        let quaternion: Vec<f64> = json_as(&v["quaternion"]);
        assert!((quaternion.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(v["tip"], "tool0");
        assert_eq!(
            v["links"].as_object().unwrap().len(),
            9,
            "base_link, link_1..link_6, tool0, gripper"
        );
        assert!(v["links"]["link_3"]["position"].is_array());
    }
}

#[test]
fn fk_batch_reads_a_header_in_any_order_and_writes_json_lines() {
    let dir = TempDir::new("fk-batch");
    let csv = dir.write(
        "q.csv",
        "joint_6,joint_5,joint_4,joint_3,joint_2,joint_1\n0,0,0,0,1.5707963267948966,0\n0,0,0,0,1.5707963267948966,1.5707963267948966\n",
    );
    let run = loadplan(&["fk", LOADER6, "--joints-file", csv.to_str().unwrap()]).expect_code(0);
    let lines: Vec<serde_json::Value> = run
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    // Upper arm and forearm vertical: tool0 at (a1 + a2, 0, c1 + c2 + c3 + c4).
    let p0: Vec<f64> = json_as(&lines[0]["position"]);
    assert!(
        (p0[0] - 0.08).abs() < 1e-12 && p0[1].abs() < 1e-12 && (p0[2] - 2.45).abs() < 1e-12,
        "{p0:?}"
    );
    // joint_1 at pi/2 turns that point onto +y.
    let p1: Vec<f64> = json_as(&lines[1]["position"]);
    assert!(
        p1[0].abs() < 1e-12 && (p1[1] - 0.08).abs() < 1e-12,
        "{p1:?}"
    );
    assert_eq!(lines[1]["index"], 1);
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let dir = TempDir::new("cli-bad");
    let malformed = dir.write(
        "bad.urdf",
        "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n",
    );
    let ragged = dir.write("ragged.csv", "0,0,0,0,0,0\n0,0,0\n");
    let unknown_column = dir.write(
        "unknown.csv",
        "joint_1,joint_9,joint_3,joint_4,joint_5,joint_6\n0,0,0,0,0,0\n",
    );
    expect_bad_input(
        &["inspect", "no/such/robot.urdf"],
        &["no/such/robot.urdf", "cannot read"],
    );
    expect_bad_input(
        &["inspect", malformed.to_str().unwrap()],
        &["bad.urdf:3", "malformed XML"],
    );
    expect_bad_input(
        &["inspect", LOADER6, "--tip", "flange"],
        &["no link named 'flange' for the tip"],
    );
    expect_bad_input(
        &["fk", LOADER6, "--joints", "0,0,0"],
        &["3 values for 6 joints"],
    );
    expect_bad_input(
        &["fk", LOADER6, "--joints", "0,0,nan,0,0,0"],
        &["'nan' is not a finite number"],
    );
    expect_bad_input(
        &["fk", LOADER6, "--joints-file", ragged.to_str().unwrap()],
        &["ragged.csv:2", "3 values"],
    );
    expect_bad_input(
        &[
            "fk",
            LOADER6,
            "--joints-file",
            unknown_column.to_str().unwrap(),
        ],
        &["column 'joint_9'"],
    );
}

/// Every command that takes a robot takes `--robot URDF`; the URDF as a positional
/// argument, the older form of `inspect`, `fk`, `ik` and `dynamics`, gives the same
/// output and says on stderr that it is deprecated. Both at once is bad input.
#[test]
fn robot_flag_and_the_deprecated_positional_urdf_give_the_same_output() {
    let urdf = tk::loader6_urdf();
    let urdf = urdf.to_str().unwrap();
    let note = "the URDF as a positional argument is deprecated: give --robot";
    for command in [
        vec!["inspect", "--json"],
        vec!["fk", "--joints", "0.1,-0.4,0.3,0.2,0.5,-0.1", "--json"],
    ] {
        let with_flag =
            loadplan(&[&command[..1], &["--robot", urdf], &command[1..]].concat()).expect_code(0);
        let positional = loadplan(&[&command[..1], &[urdf], &command[1..]].concat()).expect_code(0);
        assert_eq!(with_flag.stdout, positional.stdout, "{}", command[0]);
        assert!(!with_flag.stderr.contains(note), "{}", with_flag.stderr);
        assert!(positional.stderr.contains(note), "{}", positional.stderr);
        expect_bad_input(
            &[&command[..1], &["--robot", urdf, urdf], &command[1..]].concat(),
            &["cannot be used with"],
        );
    }
}
