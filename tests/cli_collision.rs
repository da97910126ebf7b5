//! `loadplan check` and `loadplan clearance` end to end.

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::TempDir;

/// The rod robot, a 5 mm plate across its path at 1.01 rad, and a motion at 2 rad/s.
fn plate_case(dir: &TempDir) -> (String, String, String) {
    let urdf = dir.write("rod.urdf", loadplan_testkit::ROD_URDF);
    let a = 1.01_f64;
    let scene = dir.write(
        "plate.toml",
        format!("[[obstacle]]\nname = \"plate\"\ntype = \"box\"\nsize = [0.2, 0.005, 0.2]\nxyz = [{}, {}, 0.0]\nrpy = [0.0, 0.0, {a}]\n", a.cos(), a.sin()),
    );
    let trajectory = dir.write("q.csv", "t,turn.pos,turn.vel\n0,0,2\n1,2,2\n");
    let s = |p: std::path::PathBuf| p.to_str().unwrap().to_string();
    (s(urdf), s(scene), s(trajectory))
}

#[test]
fn check_finds_the_thin_plate_that_sampling_misses() {
    let dir = TempDir::new("cli-plate");
    let (urdf, scene, trajectory) = plate_case(&dir);
    let base = [
        "check",
        "--robot",
        &urdf,
        "--scene",
        &scene,
        "--trajectory",
        &trajectory,
        "--json",
    ];
    let v = loadplan(&base).expect_code(1).json();
    assert_eq!(v["clear"], false);
    assert_eq!(v["certified"], true);
    assert_eq!(v["collisions"][0]["pair"][0], "arm");
    assert_eq!(v["collisions"][0]["pair"][1], "plate");
    let t_start = v["collisions"][0]["t_start"].as_f64().unwrap();
    assert!((t_start - (1.01 - 0.0075) / 2.0).abs() < 1e-3, "{t_start}");
    assert!(v["collisions"][0]["t_end"].as_f64().unwrap() > t_start);
    assert!(v["distance_queries"].as_u64().unwrap() > 0);
    assert!(v["allowed_pairs"].is_array());
    for field in ["min_clearance", "at_time", "pair"] {
        assert!(!v[field].is_null(), "{field}");
    }
    let mut sampled = base.to_vec();
    sampled.extend(["--sampled", "0.01"]);
    let v = loadplan(&sampled).expect_code(0).json();
    assert_eq!(v["clear"], true, "10 ms samples miss the plate");
    assert_eq!(v["certified"], false);
}

#[test]
fn check_reads_the_exact_json_trajectory_of_fit() {
    let dir = TempDir::new("cli-json");
    let (urdf, scene, _) = plate_case(&dir);
    // Rest to rest from 0 to 0.8 rad: never reaches the plate at 1.01 rad - 7.5 mm.
    let points = dir.write("p.csv", "t,turn\n0,0\n1,0.8\n");
    let out = dir.path().join("q.csv");
    let json = dir.path().join("q.json");
    loadplan(&[
        "fit",
        "--points",
        points.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--trajectory",
        json.to_str().unwrap(),
    ])
    .expect_code(0);
    let v = loadplan(&[
        "check",
        "--robot",
        &urdf,
        "--scene",
        &scene,
        "--trajectory",
        json.to_str().unwrap(),
        "--json",
    ])
    .expect_code(0)
    .json();
    assert_eq!(v["clear"], true);
    // The ball stops 0.21 rad (on a 1 m arm) before the plate's mid-plane.
    let truth = 1.0 * (1.01_f64 - 0.8).sin() - 0.0025 - 0.005;
    let bound = v["min_clearance"].as_f64().unwrap();
    assert!(
        bound <= truth + 1e-6 && bound > truth - 2e-3,
        "{bound} vs {truth}"
    );
}

#[test]
fn clearance_at_a_folded_wrist_is_a_collision() {
    let dir = TempDir::new("cli-clearance");
    let scene = dir.write("empty.toml", "");
    let v = loadplan(&[
        "clearance",
        "--robot",
        "robots/loader6/loader6.urdf",
        "--scene",
        scene.to_str().unwrap(),
        "--joints",
        "0,1,1,0,2.2,0",
        "--json",
    ])
    .expect_code(1)
    .json();
    assert_eq!(v["clear"], false);
    assert!(v["min_clearance"].as_f64().unwrap() < 0.0);
    assert!(v["nearest"]["witness"].is_array());
    let straight = loadplan(&[
        "clearance",
        "--robot",
        "robots/loader6/loader6.urdf",
        "--scene",
        scene.to_str().unwrap(),
        "--joints",
        "0,1,1,0,0,0",
    ]);
    straight.expect_code(0);
}

#[test]
fn a_moveit_scene_is_read_by_its_extension() {
    let dir = TempDir::new("cli-scene");
    let (urdf, _, trajectory) = plate_case(&dir);
    // The same plate as a MoveIt object (new format).
    let a = 1.01_f64;
    let (s, c) = ((a / 2.0).sin(), (a / 2.0).cos());
    let scene = dir.write(
        "plate.scene",
        format!("cell\n* plate\n{} {} 0\n0 0 {s} {c}\n1\nbox\n0.2 0.005 0.2\n0 0 0\n0 0 0 1\n0.5 0.5 0.5 1\n0\n.\n", a.cos(), a.sin()),
    );
    let v = loadplan(&[
        "check",
        "--robot",
        &urdf,
        "--scene",
        scene.to_str().unwrap(),
        "--trajectory",
        &trajectory,
        "--json",
    ])
    .expect_code(1)
    .json();
    assert_eq!(v["collisions"][0]["pair"][1], "plate");
}

#[test]
fn a_planning_scene_yaml_is_read_by_its_extension() {
    let dir = TempDir::new("cli-planning-scene");
    let (urdf, toml, trajectory) = plate_case(&dir);
    // The same plate as a PlanningScene message: the object pose carries the turn, the
    // box's pose (its orientation all zero, read as the identity) is relative to it.
    let a = 1.01_f64;
    let (s, c) = ((a / 2.0).sin(), (a / 2.0).cos());
    let yaml = dir.write(
        "plate.yaml",
        format!(
            "world:\n  collision_objects:\n    - id: plate\n      header: {{frame_id: world}}\n      pose:\n        position: {{x: {}, y: {}, z: 0}}\n        orientation: {{x: 0, y: 0, z: {s}, w: {c}}}\n      primitives: [{{type: 1, dimensions: [0.2, 0.005, 0.2]}}]\n      primitive_poses: [{{orientation: {{x: 0, y: 0, z: 0, w: 0}}}}]\n",
            a.cos(),
            a.sin()
        ),
    );
    let check = |scene: &str| {
        loadplan(&[
            "check",
            "--robot",
            &urdf,
            "--scene",
            scene,
            "--trajectory",
            &trajectory,
            "--json",
        ])
        .expect_code(1)
    };
    let from_yaml = check(yaml.to_str().unwrap());
    assert!(
        from_yaml
            .stderr
            .contains("plate.yaml:9: an all-zero quaternion"),
        "{}",
        from_yaml.stderr
    );
    let (y, t) = (from_yaml.json(), check(&toml).json());
    assert_eq!(y["collisions"][0]["pair"][1], "plate");
    for field in ["t_start", "t_end", "min_distance"] {
        let (a, b) = (&y["collisions"][0][field], &t["collisions"][0][field]);
        assert!(
            (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-9,
            "{field}: {a} against {b}"
        );
    }
    let bad = dir.write(
        "bad.yaml",
        "world:\n  collision_objects:\n    - id: p\n      primitives: [{type: 9}]\n      primitive_poses: [{}]\n",
    );
    expect_bad_input(
        &[
            "check",
            "--robot",
            &urdf,
            "--scene",
            bad.to_str().unwrap(),
            "--trajectory",
            &trajectory,
        ],
        &["bad.yaml:4", "object 'p'", "primitive type"],
    );
}

#[test]
fn bad_scenes_and_trajectories_exit_2() {
    let dir = TempDir::new("cli-collision-bad");
    let (urdf, scene, trajectory) = plate_case(&dir);
    let bad_scene = dir.write(
        "bad.scene",
        "cell\n* a\n1\nbox\n1 0.5\n0 0 0\n0 0 0 1\n1 1 1 1\n.\n",
    );
    let check = |scene: &str, trajectory: &str, extra: &[&str], fragments: &[&str]| {
        let mut args = vec![
            "check",
            "--robot",
            &urdf,
            "--scene",
            scene,
            "--trajectory",
            trajectory,
        ];
        args.extend(extra);
        expect_bad_input(&args, fragments);
    };
    check(
        bad_scene.to_str().unwrap(),
        &trajectory,
        &[],
        &["bad.scene:5"],
    );
    let attach = dir.write(
        "attach.toml",
        "[[attached]]\nname = \"c\"\nlink = \"hand\"\ntype = \"sphere\"\nradius = 0.1\n",
    );
    check(attach.to_str().unwrap(), &trajectory, &[], &["link 'hand'"]);
    let no_joint = dir.write("nojoint.csv", "t,spin\n0,0\n1,1\n");
    check(
        &scene,
        no_joint.to_str().unwrap(),
        &[],
        &["no column for joint 'turn'"],
    );
    check(
        &scene,
        &trajectory,
        &["--margin", "-1"],
        &["'-1' for '--margin <M>'", "non-negative"],
    );
    expect_bad_input(
        &[
            "clearance",
            "--robot",
            &urdf,
            "--scene",
            &scene,
            "--joints",
            "0,0",
        ],
        &["2 values for 1 joints"],
    );
}
