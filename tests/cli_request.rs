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
        &[
            "bad.yaml:17",
            "joint_constraints beside a pose goal are not read",
        ],
    );
    run(
        &REQUEST.replace(
            "  - joint_constraints:",
            "  - position_constraints:\n      - link_name: arm\n    unused:",
        ),
        &["bad.yaml:15", "orientation_constraints is missing"],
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

/// A pose goal as MoveIt writes one (a position constraint whose region is centred on
/// the target, with a point offset on the link, and an orientation constraint on the same
/// link) plans to that pose: loader6 from its zero configuration in an empty scene, the
/// pose from `loadplan fk` of a configuration, the point 0.1 m along the tip's z axis.
/// The configuration reached is checked by `loadplan fk` again.
#[test]
fn a_pose_goal_plans_to_its_pose_through_ik() {
    let dir = TempDir::new("cli-request-pose");
    let urdf = loadplan_testkit::loader6_urdf();
    let urdf = urdf.to_str().unwrap();
    let fk = |q: &str| {
        let run = loadplan(&["fk", "--robot", urdf, "--joints", q, "--json"]).expect_code(0);
        let v = run.json();
        let numbers = |key: &str| -> Vec<f64> {
            v[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        (numbers("position"), numbers("quaternion"))
    };
    // The point `offset` on a link at position `p`, orientation `r` ([x, y, z, w]).
    let point = |p: &[f64], r: &[f64], offset: [f64; 3]| -> Vec<f64> {
        let (u, w) = ([r[0], r[1], r[2]], r[3]);
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let t = cross(u, offset).map(|x| 2.0 * x);
        let ut = cross(u, t);
        (0..3)
            .map(|i| p[i] + offset[i] + w * t[i] + ut[i])
            .collect()
    };
    let (p, r) = fk("0.3,0.4,0.5,0.2,0.6,-0.3");
    let target = point(&p, &r, [0.0, 0.0, 0.1]);
    let scene = dir.write("scene.yaml", "world:\n  collision_objects: []\n");
    let request = |link_o: &str, frame: &str| {
        format!(
            "group_name: manipulator
start_state:
  joint_state:
    name: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
    position: [0, 0, 0, 0, 0, 0]
goal_constraints:
  - joint_constraints: []
    position_constraints:
      - header: {{frame_id: {frame}}}
        link_name: tool0
        target_point_offset: {{x: 0, y: 0, z: 0.1}}
        constraint_region:
          primitives: [{{type: 2, dimensions: [0.001]}}]
          primitive_poses:
            - position: {{x: {}, y: {}, z: {}}}
              orientation: {{x: 0, y: 0, z: 0, w: 1}}
        weight: 1.0
    orientation_constraints:
      - header: {{frame_id: ''}}
        link_name: {link_o}
        orientation: {{x: {}, y: {}, z: {}, w: {}}}
        absolute_x_axis_tolerance: 0.001
        absolute_y_axis_tolerance: 0.001
        absolute_z_axis_tolerance: 0.001
        weight: 1.0
",
            target[0], target[1], target[2], r[0], r[1], r[2], r[3]
        )
    };
    let good = dir.write("pose.yaml", request("tool0", "world"));
    let out = dir.path().join("out");
    let scene = scene.to_str().unwrap();
    let plan = |request: &std::path::Path| {
        [
            "plan".to_string(),
            "--robot".into(),
            urdf.into(),
            "--scene".into(),
            scene.into(),
            "--request".into(),
            request.to_str().unwrap().into(),
        ]
    };
    let args = plan(&good);
    let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
    args.extend(["--out", out.to_str().unwrap(), "--json"]);
    let run = loadplan(&args).expect_code(0);
    let report = run.json();
    let goal = &report["keys"][1];
    assert_eq!(goal["kind"], "pose", "{goal}");
    assert!(goal["position_error"].as_f64().unwrap() < 1e-6, "{goal}");
    assert!(goal["orientation_error"].as_f64().unwrap() < 1e-6, "{goal}");
    let chosen: Vec<String> = goal["chosen"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.to_string())
        .collect();
    let (p2, r2) = fk(&chosen.join(","));
    let reached = point(&p2, &r2, [0.0, 0.0, 0.1]);
    for i in 0..3 {
        assert!(
            (reached[i] - target[i]).abs() < 1e-6,
            "{reached:?} against {target:?}"
        );
    }
    let dot: f64 = (0..4).map(|i| r[i] * r2[i]).sum();
    assert!(dot.abs() > 1.0 - 1e-9, "{r:?} against {r2:?}");
    for (name, text, fragment) in [
        (
            "frame.yaml",
            request("tool0", "base_link"),
            "frame_id 'base_link'",
        ),
        (
            "links.yaml",
            request("link_6", "world"),
            "a pose goal constrains one link",
        ),
    ] {
        let args = plan(&dir.write(name, text));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        expect_bad_input(&args, &[name, fragment]);
    }
}
