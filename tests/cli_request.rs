//! `loadplan plan --robot --scene --request`: a MoveIt MotionPlanRequest, as
//! MotionBenchMaker writes it, plans as the task file of the same two joint keys does.

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::TempDir;

/// The rod robot lifted on a slide, with a fixed "finger" joint off its chain; a plate
/// at 1 rad across the ball's path at the slide's bottom.
fn urdf() -> String {
    loadplan_testkit::lifted_rod_urdf(
        [-3.2, 3.2],
        "  <link name=\"finger\"/>\n  <joint name=\"finger_joint\" type=\"fixed\">\n    <parent link=\"arm\"/><child link=\"finger\"/>\n  </joint>\n",
    )
}

/// The scene as MotionBenchMaker writes it: poses as lists, the matrix's rows as lists.
const SCENE: &str = "allowed_collision_matrix:
  entry_names: [base, hub, gripper_link]
  entry_values:
    - [false, true, true]
    - [true, false, false]
    - [true, false, false]
world:
  collision_objects:
    - primitive_poses:
        - orientation: [0, 0, 0.479425538604203, 0.8775825618903728]
          position: [0.5403023058681398, 0.8414709848078965, 0]
      id: plate
      primitives:
        - type: box
          dimensions: [0.2, 0.01, 0.2]
";

/// Names in another order than the chain's, the finger's fixed joint and a joint the
/// robot does not have (a gripper's) in the start state, the virtual joint that fixes
/// the base (the identity) as MotionBenchMaker writes it.
const REQUEST: &str = "max_acceleration_scaling_factor: 0
allowed_planning_time: 60
planner_id: BKPIECEGood
group_name: arm
start_state:
  joint_state:
    name: [lift, finger_joint, turn, gripper_joint]
    position: [0.0, 0.0, 0.0, 0.04]
  multi_dof_joint_state:
    joint_names: [virtual_joint]
    transforms: [{translation: [0, 0, 0], rotation: [0, 0, 0, 1]}]
max_velocity_scaling_factor: 0
goal_constraints:
  - joint_constraints:
      - joint_name: lift
        position: 0.05
        tolerance_above: 0.001
      - position: 2.0
        joint_name: turn
";

/// The same task as a task file: joint keys in chain order (turn, lift).
const TASK: &str = "robot = \"rod.urdf\"\nscene = \"scene.yaml\"\n\n[[key]]\nname = \"start\"\njoints = [0.0, 0.0]\n\n[[key]]\nname = \"goal\"\njoints = { lift = 0.05, turn = 2.0 }\n";

fn files(dir: &TempDir) -> [String; 4] {
    let s = |p: std::path::PathBuf| p.to_str().unwrap().to_string();
    [
        s(dir.write("rod.urdf", urdf())),
        s(dir.write("scene.yaml", SCENE)),
        s(dir.write("request.yaml", REQUEST)),
        s(dir.write("task.toml", TASK)),
    ]
}

#[test]
fn a_request_plans_as_the_task_of_its_joint_keys() {
    let dir = TempDir::new("cli-request");
    let [urdf, scene, request, task] = files(&dir);
    let by_request = dir.path().join("by-request");
    let by_task = dir.path().join("by-task");
    let run = loadplan(&[
        "plan",
        "--robot",
        &urdf,
        "--scene",
        &scene,
        "--request",
        &request,
        "--out",
        by_request.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0);
    let report = run.json();
    // The plate at 1 rad is in the way: the path lifts the ball over it.
    assert!(
        report["repair"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r["action"].as_str().unwrap().starts_with("RRT-Connect")),
        "{report}"
    );
    let notes: Vec<&str> = report["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let has = |f: &str| notes.iter().any(|n| n.contains(f));
    assert!(
        has("request.yaml:2: planner_id, allowed_planning_time"),
        "{notes:?}"
    );
    assert!(
        has("request.yaml:4: group 'arm' is not read (no SRDF defines it by a <chain>)"),
        "{notes:?}"
    );
    assert!(
        has("key 'start': the value(s) of finger_joint are not used: not active joints"),
        "{notes:?}"
    );
    assert!(
        has("the value(s) of gripper_joint are not used: robot 'lifted rod' has no such joint"),
        "{notes:?}"
    );
    assert!(
        has("1 allowed pair(s) of allowed_collision_matrix name something")
            && has("'base' / 'gripper_link'"),
        "{notes:?}"
    );
    loadplan(&["plan", &task, "--out", by_task.to_str().unwrap(), "--json"]).expect_code(0);
    for file in ["trajectory.csv", "trajectory.json"] {
        let a = std::fs::read(by_request.join(file)).unwrap();
        let b = std::fs::read(by_task.join(file)).unwrap();
        assert!(a == b, "{file} differs");
    }
    // The goal is reached exactly, in chain order.
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(by_request.join("report.json")).unwrap()).unwrap();
    let goal = &json["keys"][1]["chosen"];
    assert_eq!(goal, &serde_json::json!([2.0, 0.05]), "{json}");
}

#[test]
fn bad_requests_name_the_file_and_line() {
    let dir = TempDir::new("cli-request-bad");
    let [urdf, scene, _, task] = files(&dir);
    let run = |text: &str, fragments: &[&str]| {
        let request = dir.write("bad.yaml", text);
        expect_bad_input(
            &[
                "plan",
                "--robot",
                &urdf,
                "--scene",
                &scene,
                "--request",
                request.to_str().unwrap(),
            ],
            fragments,
        );
    };
    let goal = "      - joint_name: lift\n        position: 0.05\n        tolerance_above: 0.001\n";
    run(
        &REQUEST.replace(goal, ""),
        &["bad.yaml", "key 'goal'", "no value for joint(s) lift"],
    );
    run(
        &REQUEST.replace(
            "[lift, finger_joint, turn, gripper_joint]",
            "[lift, finger_joint, turn, gripper_joint, elbow]",
        ),
        &["bad.yaml:7", "5 names and 4 positions"],
    );
    run(
        &REQUEST.replace("[0.0, 0.0, 0.0, 0.04]", "[0.0, 0.0, zero, 0.04]"),
        &[
            "bad.yaml:8",
            "the start position of 'turn' must be a finite number",
        ],
    );
    run(
        &REQUEST.replace(
            "name: [lift, finger_joint, turn, gripper_joint]",
            "name: [lift, finger_joint, trun, gripper_joint]",
        ),
        &["bad.yaml", "key 'start'", "no value for joint(s) turn"],
    );
    run(
        &format!("{REQUEST}  - joint_constraints:\n{goal}"),
        &["bad.yaml:20", "2 goal constraint sets"],
    );
    run(
        &REQUEST.replace(
            "  - joint_constraints:",
            "  - position_constraints:\n      - link_name: arm\n    joint_constraints:",
        ),
        &["bad.yaml:15", "position_constraints are not read"],
    );
    run(
        &REQUEST.replace("position: 2.0", "position: 9.0"),
        &["bad.yaml", "key 'goal'", "turn = 9 is outside its limits"],
    );
    run(
        &REQUEST.replace("translation: [0, 0, 0]", "translation: [0, 0, 0.5]"),
        &[
            "bad.yaml:11",
            "a transform other than the identity is not read",
        ],
    );
    run(
        &REQUEST.replace("rotation: [0, 0, 0, 1]", "rotation: {x: 1}"),
        &[
            "bad.yaml:11",
            "a transform other than the identity is not read",
        ],
    );
    run(
        &REQUEST.replace("rotation: [0, 0, 0, 1]", "rotation: {w: 1, q: 0}"),
        &["bad.yaml:11", "'rotation' has no component 'q'"],
    );
    run("- a\n", &["bad.yaml:1", "a MotionPlanRequest is a mapping"]);
    // The two forms exclude each other; a request needs its robot and scene.
    let request = dir.path().join("request.yaml");
    let request = request.to_str().unwrap();
    let refused = loadplan(&["plan", &task, "--request", request]).expect_code(2);
    assert!(
        refused.stderr.contains("cannot be used with"),
        "{}",
        refused.stderr
    );
    let refused = loadplan(&["plan", "--request", request, "--robot", &urdf]).expect_code(2);
    assert!(refused.stderr.contains("--scene"), "{}", refused.stderr);
}

/// The request's group picks the chain's tip from the SRDF's `<chain>`: with a second
/// leaf link (a camera on the hub) the robot alone has no tip to plan for.
#[test]
fn the_requests_group_names_the_tip_through_the_srdf() {
    let dir = TempDir::new("cli-request-group");
    let [_, scene, request, _] = files(&dir);
    let urdf = dir.write(
        "two-leaves.urdf",
        urdf().replace(
            "</robot>",
            "  <link name=\"camera\"/>\n  <joint name=\"camera_mount\" type=\"fixed\"><parent link=\"hub\"/><child link=\"camera\"/></joint>\n</robot>",
        ),
    );
    let urdf = urdf.to_str().unwrap();
    let srdf = dir.write(
        "rod.srdf",
        "<robot name=\"lifted rod\">\n  <group name=\"arm\">\n    <chain base_link=\"base\" tip_link=\"finger\"/>\n  </group>\n</robot>\n",
    );
    let args = [
        "plan",
        "--robot",
        urdf,
        "--scene",
        &scene,
        "--request",
        &request,
    ];
    expect_bad_input(&args, &["two-leaves.urdf", "name the tip"]);
    let out = dir.path().join("out");
    let srdf = srdf.to_str().unwrap();
    let run = loadplan(
        &[
            &args[..],
            &["--srdf", srdf, "--out", out.to_str().unwrap(), "--json"],
        ]
        .concat(),
    )
    .expect_code(0);
    let notes = run.json()["notes"].to_string();
    assert!(!notes.contains("group 'arm'"), "{notes}");
}
