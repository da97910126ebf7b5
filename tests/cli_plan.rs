//! `loadplan plan` and `loadplan regress` end to end.

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::{self as tk, TempDir};

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `[x, y, z, qx, qy, qz, qw]` from a rotation about fixed x, y, z axes (URDF rpy).
fn quaternion_from_rpy(r: f64, p: f64, y: f64) -> [f64; 4] {
    let (sr, cr) = (r / 2.0).sin_cos();
    let (sp, cp) = (p / 2.0).sin_cos();
    let (sy, cy) = (y / 2.0).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

/// The example's key poses (TCP in the world), as written in scenes/loading_task.toml.
fn example_keys() -> Vec<([f64; 3], [f64; 3])> {
    let pi = std::f64::consts::PI;
    vec![
        ([0.675, 0.804, 0.375], [pi, 0.0, 0.8727]),
        ([0.675, 0.804, 0.9], [pi, 0.0, 0.8727]),
        ([1.05, 0.0, 0.9], [pi, 0.0, 0.0]),
        ([0.675, -0.804, 0.85], [pi, 0.0, -0.8727]),
        ([0.675, -0.804, 0.72], [pi, 0.0, -0.8727]),
        ([0.675, -0.804, 0.4], [pi, 0.0, -0.8727]),
    ]
}

#[test]
fn the_example_plans_certified_clear_and_reaches_every_key_pose() {
    let dir = TempDir::new("plan-example");
    let out = dir.path().join("out");
    let run = loadplan(&["plan", "--out", out.to_str().unwrap()]).expect_code(0);
    assert!(run.stdout.contains("certified clear"), "{}", run.stdout);
    for file in [
        "trajectory.csv",
        "trajectory.json",
        "report.json",
        "position.svg",
        "velocity.svg",
        "acceleration.svg",
        "jerk.svg",
        "clearance.svg",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["outcome"], "clear");
    assert_eq!(report["clearance"]["clear"], true);
    assert_eq!(report["clearance"]["certified"], true);
    assert!(report["clearance"]["min_clearance"].as_f64().unwrap() >= 0.01);
    assert!(report["limits"]["within"].as_bool().unwrap());
    for stage in ["ik", "choose", "timing", "check", "total"] {
        assert!(report["timings_ms"][stage].as_f64().is_some(), "{stage}");
    }
    // Every key pose, by the closed-form OPW kinematics at the key's time on the exact
    // trajectory: tool0 = TCP with the tool offset (0.56 m along z) taken off.
    let trajectory = loadplan_trajectory::Trajectory::from_json(
        &std::fs::read_to_string(out.join("trajectory.json")).unwrap(),
    )
    .unwrap();
    for (key, (xyz, rpy)) in report["keys"]
        .as_array()
        .unwrap()
        .iter()
        .zip(example_keys())
    {
        let t = key["time"].as_f64().unwrap();
        let mut q = [0.0; 6];
        trajectory.position_into(t, &mut q);
        let (p, r) = tk::opw_forward(&tk::loader6_opw(), &q);
        let tcp: Vec<f64> = (0..3).map(|i| p[i] + 0.56 * r[i][2]).collect();
        for i in 0..3 {
            assert!(
                (tcp[i] - xyz[i]).abs() < 1e-6,
                "{}: {tcp:?} vs {xyz:?}",
                key["name"]
            );
        }
        // The tool's z axis points down (roll pi), its x axis along the yaw.
        let [qx, qy, qz, qw] = quaternion_from_rpy(rpy[0], rpy[1], rpy[2]);
        let want_x = [
            1.0 - 2.0 * (qy * qy + qz * qz),
            2.0 * (qx * qy + qw * qz),
            2.0 * (qx * qz - qw * qy),
        ];
        for i in 0..3 {
            assert!(
                (r[i][0] - want_x[i]).abs() < 1e-6,
                "{}: x axis",
                key["name"]
            );
        }
        assert!((r[2][2] + 1.0).abs() < 1e-6, "{}: z axis down", key["name"]);
        assert!(key["position_error"].as_f64().unwrap() < 1e-6);
        assert!(key["orientation_error"].as_f64().unwrap() < 1e-6);
    }
    // The samples in trajectory.csv stay within every limit (loader6's URDF and limits file).
    let robot = loadplan_robot::Robot::load(
        &tk::loader6_urdf(),
        &loadplan_robot::LoadOptions {
            limits: Some(tk::workspace_root().join("robots/loader6/limits.toml")),
            ..Default::default()
        },
    )
    .unwrap();
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for joint in robot.active_joints() {
            let l = &joint.limits;
            let [pos, vel, acc, jerk] =
                ["pos", "vel", "acc", "jerk"].map(|q| v[column(&format!("{}.{q}", joint.name))]);
            assert!(l.contains(pos, 1e-9));
            assert!(
                vel.abs() <= l.velocity * (1.0 + 1e-9)
                    && acc.abs() <= l.acceleration * (1.0 + 1e-9)
                    && jerk.abs() <= l.jerk * (1.0 + 1e-9)
            );
        }
    }
}

/// The example's loading cell as a PlanningScene message: each shape a primitive at its
/// pose, the cell's allowed pair in the allowed collision matrix.
fn loading_cell_as_planning_scene() -> String {
    use loadplan_robot::ShapeSpec;
    let scene =
        loadplan_collision::Scene::load(&tk::workspace_root().join("scenes/loading_cell.toml"))
            .unwrap();
    assert_eq!(scene.robot_pose, loadplan_robot::Isometry::identity());
    let mut text = String::from("name: loading cell\nworld:\n  collision_objects:\n");
    for o in &scene.obstacles {
        text.push_str(&format!(
            "    - id: {}\n      header: {{frame_id: world}}\n      primitives:\n",
            o.name
        ));
        for g in &o.geometry {
            let (kind, dims) = match &g.spec {
                ShapeSpec::Box { size } => ("box", size.to_vec()),
                ShapeSpec::Cylinder { radius, length } => ("cylinder", vec![*length, *radius]),
                other => panic!("{other:?}"),
            };
            text.push_str(&format!(
                "        - {{type: {kind}, dimensions: {dims:?}}}\n"
            ));
        }
        text.push_str("      primitive_poses:\n");
        for g in &o.geometry {
            let (t, q) = (g.origin.translation.vector, g.origin.rotation.coords);
            text.push_str(&format!(
                "        - position: {{x: {:?}, y: {:?}, z: {:?}}}\n          orientation: {{x: {:?}, y: {:?}, z: {:?}, w: {:?}}}\n",
                t.x, t.y, t.z, q.x, q.y, q.z, q.w
            ));
        }
    }
    let names: Vec<&str> = scene
        .allowed
        .iter()
        .flat_map(|(a, b)| [a.as_str(), b.as_str()])
        .collect();
    text.push_str(&format!(
        "allowed_collision_matrix:\n  entry_names: {names:?}\n  entry_values:\n"
    ));
    for i in 0..names.len() {
        let row: Vec<bool> = (0..names.len()).map(|j| i / 2 == j / 2 && i != j).collect();
        text.push_str(&format!("    - enabled: {row:?}\n"));
    }
    text
}

#[test]
fn the_example_plans_the_same_from_its_cell_as_a_planning_scene() {
    let dir = TempDir::new("cli-plan-yaml");
    dir.write("cell.yaml", loading_cell_as_planning_scene());
    // The TOML cell's margin goes into the task: a PlanningScene has none.
    let task = tk::example_task_text().replace(
        &format!(
            "\"{}\"",
            tk::workspace_root()
                .join("scenes/loading_cell.toml")
                .display()
        ),
        "\"cell.yaml\"\nmargin = 0.01",
    );
    assert!(task.contains("cell.yaml"));
    let task = dir.write("task.toml", task);
    let (toml_out, yaml_out) = (dir.path().join("toml"), dir.path().join("yaml"));
    let run = |task: &str, out: &std::path::Path| {
        loadplan(&["plan", task, "--out", out.to_str().unwrap()]).expect_code(0);
    };
    run(
        tk::workspace_root()
            .join("scenes/loading_task.toml")
            .to_str()
            .unwrap(),
        &toml_out,
    );
    run(task.to_str().unwrap(), &yaml_out);
    let bytes = |dir: &std::path::Path| std::fs::read(dir.join("trajectory.json")).unwrap();
    assert_eq!(bytes(&toml_out), bytes(&yaml_out));
    let clearance = |dir: &std::path::Path| {
        read_json(&dir.join("report.json"))["clearance"]["min_clearance"]
            .as_f64()
            .unwrap()
    };
    assert!((clearance(&toml_out) - clearance(&yaml_out)).abs() < 1e-9);
}

#[test]
fn the_straight_joint_space_path_of_the_example_collides() {
    let dir = TempDir::new("plan-straight");
    let out = dir.path().join("out");
    loadplan(&["plan", "--out", out.to_str().unwrap()]).expect_code(0);
    let report = read_json(&out.join("report.json"));
    let keys = report["keys"].as_array().unwrap();
    let first: Vec<String> = keys[0]["chosen"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.to_string())
        .collect();
    let last: Vec<String> = keys.last().unwrap()["chosen"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.to_string())
        .collect();
    let names: Vec<String> = (1..=6).map(|i| format!("joint_{i}")).collect();
    let csv = dir.write(
        "straight.csv",
        format!(
            "t,{}\n0,{}\n2,{}\n",
            names.join(","),
            first.join(","),
            last.join(",")
        ),
    );
    let cell = dir.write(
        "cell_with_column.toml",
        format!(
            "{}\n[[attached]]\nname = \"column\"\nlink = \"gripper\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.5\nxyz = [0.0, 0.0, 0.31]\ntouch_links = [\"link_6\"]\n",
            std::fs::read_to_string(tk::workspace_root().join("scenes/loading_cell.toml")).unwrap()
        ),
    );
    let v = loadplan(&[
        "check",
        "--robot",
        "robots/loader6/loader6.urdf",
        "--scene",
        cell.to_str().unwrap(),
        "--trajectory",
        csv.to_str().unwrap(),
        "--json",
    ])
    .expect_code(1)
    .json();
    let pairs: Vec<String> = v["collisions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["pair"][1].as_str().unwrap().to_string())
        .collect();
    assert!(pairs.iter().any(|p| p == "fence"), "{pairs:?}");
}

#[test]
fn the_repair_case_becomes_clear_and_says_what_it_inserted() {
    let dir = TempDir::new("plan-repair");
    let out = dir.path().join("out");
    let run = loadplan(&[
        "plan",
        "tests/regress/loader6_repair/task.toml",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0);
    let report = run.json();
    assert_eq!(report["outcome"], "clear");
    let steps = report["repair"].as_array().unwrap();
    let rrt = steps
        .iter()
        .find(|s| s["action"].as_str().unwrap().starts_with("RRT-Connect"))
        .unwrap();
    let inserted = rrt["inserted"].as_array().unwrap();
    assert!(!inserted.is_empty());
    assert_eq!(inserted[0].as_array().unwrap().len(), 6);
    assert!(
        steps.last().unwrap()["result"]
            .as_str()
            .unwrap()
            .contains("certified clear")
    );
    // Seeded: a second run finds the same via points.
    let again = loadplan(&[
        "plan",
        "tests/regress/loader6_repair/task.toml",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0)
    .json();
    let steps2 = again["repair"].as_array().unwrap();
    assert_eq!(steps.len(), steps2.len());
    assert_eq!(
        rrt["inserted"],
        steps2
            .iter()
            .find(|s| s["action"].as_str().unwrap().starts_with("RRT-Connect"))
            .unwrap()["inserted"]
    );
}

#[test]
fn an_unreachable_key_pose_fails_with_exit_1_and_names_it() {
    let dir = TempDir::new("plan-unreachable");
    let out = dir.path().join("out");
    let run = loadplan(&[
        "plan",
        "tests/regress/loader6_unreachable/task.toml",
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(1);
    assert!(
        run.stdout.contains("key pose 'far away' is unreachable"),
        "{}",
        run.stdout
    );
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["outcome"], "failed");
    assert_eq!(report["failure"]["key"], "far away");
    assert!(
        !out.join("trajectory.csv").exists(),
        "no trajectory for a failed plan"
    );
}

#[test]
fn bad_task_files_exit_2_and_leave_no_output() {
    let dir = TempDir::new("plan-bad");
    let base = tk::example_task_text();
    let cases: [(&str, String, &[&str]); 15] = [
        (
            "robot.toml",
            base.replace(
                &tk::loader6_urdf().display().to_string(),
                "/no/such/arm.urdf",
            ),
            &["/no/such/arm.urdf", "cannot read"],
        ),
        (
            "tip.toml",
            base.replace("tip = \"tool0\"", "tip = \"hand\""),
            &["no link named 'hand' for the tip"],
        ),
        (
            "nan.toml",
            base.replace("xyz = [1.05, 0.0, 0.9]", "xyz = [1.05, nan, 0.9]"),
            &["key 'over the fence'", "not a finite number"],
        ),
        (
            "times.toml",
            base.replace("name = \"pick\"", "name = \"pick\"\ntime = 0.0")
                .replace("name = \"lift\"", "name = \"lift\"\ntime = 1.0")
                .replace(
                    "name = \"over the fence\"",
                    "name = \"over the fence\"\ntime = 0.5",
                )
                .replace(
                    "name = \"above the port\"",
                    "name = \"above the port\"\ntime = 2.0",
                )
                .replace("name = \"port mouth\"", "name = \"port mouth\"\ntime = 2.5")
                .replace("name = \"insert\"", "name = \"insert\"\ntime = 3.0"),
            &[
                "key 'over the fence'",
                "is not after the previous key's 1 s",
            ],
        ),
        (
            "method.toml",
            base.replace("seed = 1", "seed = 1\nmethod = \"spline9\""),
            &[
                "unknown method 'spline9'",
                "bspline-rest, bspline, bspline5 or quintic",
            ],
        ),
        (
            "missing.toml",
            base.replace("scene = ", "# scene = "),
            &["scene", "missing"],
        ),
        (
            "motion.toml",
            base.replace("motion = \"linear\"\nrelative_to = \"pick\"", "motion = \"straight\"\nrelative_to = \"pick\""),
            &["key 'lift'", "motion = \"straight\"", "\"free\" or \"linear\""],
        ),
        (
            "first-linear.toml",
            base.replace("name = \"pick\"", "name = \"pick\"\nmotion = \"linear\""),
            &["key 'pick'", "first key cannot be reached by a linear move"],
        ),
        (
            "relative-unknown.toml",
            base.replace("relative_to = \"pick\"", "relative_to = \"pik\""),
            &["key 'lift'", "relative_to = \"pik\"", "no key has that name", "pick, lift"],
        ),
        (
            "relative-cycle.toml",
            base.replace(
                "name = \"pick\"                     # in its rack slot, 2.5 cm above the table\nxyz = [0.675, 0.804, 0.375]\nrpy = [3.141592653589793, 0.0, 0.8727]",
                "name = \"pick\"\nrelative_to = \"lift\"\nxyz = [0.0, 0.0, 0.1]",
            ),
            &["leads back to itself"],
        ),
        (
            "frame.toml",
            base.replace("frame = \"world\"\nxyz = [0.0, 0.0, 0.525]", "frame = \"flange\"\nxyz = [0.0, 0.0, 0.525]"),
            &["key 'lift'", "frame = \"flange\"", "\"tool\"", "\"world\""],
        ),
        (
            "tolerance.toml",
            base.replace("seed = 1", "seed = 1\nlinear_tolerance = { position = -0.001 }"),
            &["linear_tolerance", "position (m) = -0.001", "positive"],
        ),
        (
            "tolerance-free.toml",
            base.replace("name = \"over the fence\"", "name = \"over the fence\"\nlinear_tolerance = { orientation = 0.02 }"),
            &["key 'over the fence'", "linear_tolerance applies to motion = \"linear\""],
        ),
        (
            "speed.toml",
            base.replace("seed = 1", "seed = 1\ntcp_speed = 0.0"),
            &["tcp_speed", "positive speed"],
        ),
        (
            "duplicate.toml",
            base.replace("name = \"port mouth\"", "name = \"lift\""),
            &["key 'lift'", "unique names"],
        ),
    ];
    for (name, text, fragments) in cases {
        let task = dir.write(name, text);
        let out = dir.path().join(format!("out-{name}"));
        expect_bad_input(
            &[
                "plan",
                task.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            fragments,
        );
        assert!(!out.exists(), "{name}: no partial output");
    }
}

#[test]
fn regress_runs_the_cases_and_writes_junit() {
    let dir = TempDir::new("regress");
    let junit = dir.path().join("results.xml");
    let mut args = vec!["regress", "--junit", junit.to_str().unwrap()];
    if tk::shared_robots().is_none() {
        args.extend(["--only", "loader6"]);
    }
    let run = loadplan(&args).expect_code(0);
    assert!(
        run.stdout.contains("loader6_example") && run.stdout.contains("0 failed"),
        "{}",
        run.stdout
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.starts_with("<?xml")
            && xml.contains("<testsuite name=\"loadplan regress\"")
            && xml.contains("failures=\"0\"")
    );
    // A case whose expectation does not hold is a regression: exit 1, and JUnit says why.
    let case = dir.path().join("cases/wrong");
    std::fs::create_dir_all(&case).unwrap();
    std::fs::copy(
        tk::workspace_root().join("tests/regress/loader6_unreachable/task.toml"),
        case.join("task.toml"),
    )
    .unwrap();
    let task = std::fs::read_to_string(case.join("task.toml"))
        .unwrap()
        .replace("../../../", &format!("{}/", tk::workspace_root().display()));
    std::fs::write(case.join("task.toml"), task).unwrap();
    std::fs::write(case.join("expect.toml"), "outcome = \"clear\"\n").unwrap();
    let run = loadplan(&[
        "regress",
        dir.path().join("cases").to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ])
    .expect_code(1);
    assert!(
        run.stdout.contains("FAIL")
            && run
                .stdout
                .contains("outcome failed where clear was expected"),
        "{}",
        run.stdout
    );
    assert!(
        std::fs::read_to_string(&junit)
            .unwrap()
            .contains("<failure message=")
    );
}

/// Text with every time taken out: JUnit `time="..."` attributes and the table's last
/// column.
fn without_times(text: &str) -> String {
    text.lines()
        .map(|line| {
            let mut out = String::new();
            let mut rest = line;
            while let Some(at) = rest.find("time=\"") {
                out.push_str(&rest[..at]);
                let after = &rest[at + 6..];
                rest = &after[after.find('"').map_or(after.len(), |e| e + 1)..];
            }
            out.push_str(rest);
            match out.rfind(' ') {
                Some(at)
                    if out.ends_with('s') && out[at + 1..out.len() - 1].parse::<f64>().is_ok() =>
                {
                    out[..at].trim_end().to_string()
                }
                _ => out,
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn regress_in_parallel_and_in_shards_gives_what_a_serial_run_gives() {
    let dir = TempDir::new("regress-parallel");
    let only: &[&str] = if tk::shared_robots().is_none() {
        &["--only", "loader6"]
    } else {
        &[]
    };
    let run = |extra: &[&str], junit: &str| {
        let path = dir.path().join(junit);
        let mut args = vec!["regress", "--junit", path.to_str().unwrap()];
        args.extend_from_slice(only);
        args.extend_from_slice(extra);
        let out = loadplan(&args).expect_code(0);
        (out.stdout, std::fs::read_to_string(path).unwrap())
    };
    let (serial_table, serial_junit) = run(&["--jobs", "1"], "serial.xml");
    let (parallel_table, parallel_junit) = run(&["--jobs", "3"], "parallel.xml");
    assert_eq!(without_times(&parallel_table), without_times(&serial_table));
    assert_eq!(without_times(&parallel_junit), without_times(&serial_junit));
    // Three shards: each case in exactly one, and their JUnit merged is the serial one.
    let mut shards = Vec::new();
    let mut rows = 0;
    for k in 1..=3 {
        let name = format!("shard{k}.xml");
        let (table, _) = run(&["--partition", &format!("{k}/3")], &name);
        rows += table.lines().filter(|l| l.contains(" pass ")).count();
        shards.push(dir.path().join(name));
    }
    assert_eq!(
        rows,
        serial_table
            .lines()
            .filter(|l| l.contains(" pass "))
            .count()
    );
    let merged = dir.path().join("merged.xml");
    let mut args = vec!["regress", "--junit", merged.to_str().unwrap(), "--merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    let out = loadplan(&args).expect_code(0);
    assert!(out.stdout.contains("0 failed"), "{}", out.stdout);
    assert_eq!(
        without_times(&std::fs::read_to_string(&merged).unwrap()),
        without_times(&serial_junit)
    );
    // Overlapping shards are refused.
    let twice = vec![
        "regress",
        "--junit",
        merged.to_str().unwrap(),
        "--merge",
        shards[0].to_str().unwrap(),
        shards[0].to_str().unwrap(),
    ];
    let bad = loadplan(&twice).expect_code(2);
    assert!(bad.stderr.contains("overlap"), "{}", bad.stderr);
    expect_bad_input(&["regress", "--partition", "4/3"], &["K/N"]);
}
