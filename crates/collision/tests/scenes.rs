//! Scene files: TOML, JSON, MoveIt's .scene text and SRDF pairs; bad input.

use loadplan_collision::{CollisionWorld, Scene, read_disabled_pairs};
use loadplan_robot::{LoadOptions, Robot, ShapeSpec};
use loadplan_testkit::{self as tk, TempDir};

fn loader6() -> Robot {
    Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap()
}

#[test]
fn toml_and_json_scenes_read_the_same() {
    let dir = TempDir::new("toml-json");
    let toml = dir.write(
        "cell.toml",
        "name = \"cell\"\nmargin = 0.01\n[robot]\nxyz = [0.0, 0.0, 0.5]\n[[obstacle]]\nname = \"rack\"\ntype = \"box\"\nsize = [0.6, 0.4, 1.2]\nxyz = [1.2, -0.6, 0.6]\nquaternion = [0.0, 0.0, 0.0, 1.0]\n",
    );
    let json = dir.write(
        "cell.json",
        r#"{"name": "cell", "margin": 0.01, "robot": {"xyz": [0, 0, 0.5]},
            "obstacle": [{"name": "rack", "type": "box", "size": [0.6, 0.4, 1.2], "xyz": [1.2, -0.6, 0.6], "quaternion": [0, 0, 0, 1]}]}"#,
    );
    let (a, b) = (Scene::load(&toml).unwrap(), Scene::load(&json).unwrap());
    assert_eq!(a.name, b.name);
    assert_eq!(a.margin, 0.01);
    assert_eq!(a.robot_pose, b.robot_pose);
    assert_eq!(
        a.obstacles[0].geometry[0].spec,
        ShapeSpec::Box {
            size: [0.6, 0.4, 1.2]
        }
    );
    assert_eq!(
        a.obstacles[0].geometry[0].origin,
        b.obstacles[0].geometry[0].origin
    );
}

const NEW_FORMAT: &str = "cell\n* table top\n1 2 0\n0 0 0 1\n2\nbox\n1 0.5 0.1\n0 0 0.5\n0 0 0 1\n0.5 0.5 0.5 1\ncylinder\n0.05 1\n0.4 0 0\n0 0 0 1\n1 0 0 1\n1\ntip\n0 0 1\n0 0 0 1\n* ball\n0 0 1\n0 0 0 1\n1\nsphere\n0.1\n0 0 0\n0 0 0 1\n0 0 1 1\n0\n.\n";

#[test]
fn moveit_scene_new_format_places_shapes_relative_to_their_object() {
    let dir = TempDir::new("scene-new");
    let scene = Scene::load(&dir.write("cell.scene", NEW_FORMAT)).unwrap();
    assert_eq!(scene.name, "cell");
    assert_eq!(scene.obstacles.len(), 2);
    let table = &scene.obstacles[0];
    assert_eq!(table.name, "table top");
    assert_eq!(table.geometry.len(), 2);
    assert_eq!(
        table.geometry[0].spec,
        ShapeSpec::Box {
            size: [1.0, 0.5, 0.1]
        }
    );
    // Object at (1, 2, 0), box 0.5 above it, cylinder 0.4 along x.
    let t = table.geometry[0].origin.translation.vector;
    assert!((t - loadplan_robot::nalgebra::Vector3::new(1.0, 2.0, 0.5)).norm() < 1e-12);
    let c = table.geometry[1].origin.translation.vector;
    assert!((c - loadplan_robot::nalgebra::Vector3::new(1.4, 2.0, 0.0)).norm() < 1e-12);
    assert_eq!(
        table.geometry[1].spec,
        ShapeSpec::Cylinder {
            radius: 0.05,
            length: 1.0
        }
    );
}

#[test]
fn moveit_scene_old_format_has_no_object_pose() {
    let dir = TempDir::new("scene-old");
    let text = "old\n* cone\n1\ncone\n0.2 0.5\n1 0 0\n0 0 0 1\n0 1 0 1\n* mesh\n1\nmesh\n4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2\n0 1 3\n0 2 3\n1 2 3\n2 0 0\n0 0 0 1\n0 0 0 1\n.\n";
    let scene = Scene::load(&dir.write("old.scene", text)).unwrap();
    assert_eq!(
        scene.obstacles[0].geometry[0].spec,
        ShapeSpec::Cone {
            radius: 0.2,
            length: 0.5
        }
    );
    assert!((scene.obstacles[0].geometry[0].origin.translation.vector.x - 1.0).abs() < 1e-12);
    assert!(matches!(
        scene.obstacles[1].geometry[0].spec,
        ShapeSpec::Mesh {
            vertices: 4,
            triangles: 4,
            ..
        }
    ));
}

fn error(dir: &TempDir, name: &str, text: &str) -> String {
    let path = dir.write(name, text);
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(e.contains(name), "no file name in: {e}");
    e
}

#[test]
fn bad_scenes_name_the_file_the_element_and_the_problem() {
    let dir = TempDir::new("scene-bad");
    let cases: [(&str, &str, &[&str]); 10] = [
        (
            "shape.toml",
            "[[obstacle]]\nname = \"w\"\ntype = \"pyramid\"\n",
            &["obstacle 'w'", "unknown shape type 'pyramid'"],
        ),
        (
            "size.toml",
            "[[obstacle]]\nname = \"w\"\ntype = \"box\"\nsize = [1.0, -0.1, 1.0]\n",
            &["obstacle 'w'", "box size must be positive"],
        ),
        (
            "zero.toml",
            "[[obstacle]]\nname = \"p\"\ntype = \"cylinder\"\nradius = 0.0\nlength = 1.0\n",
            &["obstacle 'p'", "radius must be a positive number"],
        ),
        (
            "mesh.toml",
            "[[obstacle]]\nname = \"m\"\ntype = \"mesh\"\nfile = \"nowhere.stl\"\n",
            &["obstacle 'm'", "nowhere.stl", "file not found"],
        ),
        (
            "dup.toml",
            "[[obstacle]]\nname = \"a\"\ntype = \"sphere\"\nradius = 1.0\n[[obstacle]]\nname = \"a\"\ntype = \"sphere\"\nradius = 1.0\n",
            &["object 'a'", "used twice"],
        ),
        (
            "key.toml",
            "[[obstacle]]\nname = \"a\"\ntype = \"sphere\"\nradius = 1.0\ncolour = \"red\"\n",
            &["key.toml:5", "unknown field `colour`"],
        ),
        (
            "quat.toml",
            "[[obstacle]]\nname = \"a\"\ntype = \"sphere\"\nradius = 1.0\nquaternion = [0.0, 0.0, 0.0, 2.0]\n",
            &["obstacle 'a'", "unit quaternion"],
        ),
        (
            "bad.scene",
            "cell\n* a\n1\nbox\n1 0.5\n0 0 0\n0 0 0 1\n1 1 1 1\n.\n",
            &["bad.scene:5", "box dimensions"],
        ),
        // Found by fuzzing: a shape count of four billion allocated before reading any.
        (
            "huge.scene",
            "cell\n* tabler\n04444444044",
            &["huge.scene", "ends"],
        ),
        (
            "huge_mesh.scene",
            "cell\n* m\n1\nmesh\n4000000000 4000000000\n0 0 0\n",
            &["huge_mesh.scene"],
        ),
    ];
    for (name, text, fragments) in cases {
        let e = error(&dir, name, text);
        for f in fragments {
            assert!(e.contains(f), "'{f}' missing from: {e}");
        }
    }
    let e = error(&dir, "unknown.scene", "cell\n* a\n1\ntorus\n.\n");
    assert!(
        e.contains("unknown.scene:4") && e.contains("unknown shape type 'torus'"),
        "{e}"
    );
}

#[test]
fn attaching_to_an_unknown_link_is_refused() {
    let dir = TempDir::new("attach-bad");
    let scene = Scene::load(&dir.write(
        "s.toml",
        "[[attached]]\nname = \"column\"\nlink = \"hand\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.5\n",
    ))
    .unwrap();
    let e = CollisionWorld::new(&loader6(), &scene, &[], None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("s.toml") && e.contains("attached object 'column'") && e.contains("link 'hand'"),
        "{e}"
    );
}

#[test]
fn allowed_pairs_say_why() {
    let dir = TempDir::new("allowed");
    let scene = Scene::load(&dir.write(
        "s.toml",
        "[[obstacle]]\nname = \"rack\"\ntype = \"box\"\nsize = [0.1, 0.1, 0.1]\nxyz = [3.0, 0.0, 0.0]\n[[allow]]\na = \"rack\"\nb = \"link_1\"\n\
         [[attached]]\nname = \"column\"\nlink = \"gripper\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.5\ntouch_links = [\"link_6\"]\n",
    ))
    .unwrap();
    let robot = loader6();
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let reason = |a: &str, b: &str| {
        world
            .allowed_pairs()
            .iter()
            .find(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
            .map(|p| p.reason.clone())
    };
    assert_eq!(reason("link_1", "link_2").as_deref(), Some("adjacent"));
    assert_eq!(
        reason("gripper", "link_6").as_deref(),
        Some("rigidly connected")
    );
    assert_eq!(reason("column", "gripper").as_deref(), Some("attached"));
    assert_eq!(reason("column", "link_6").as_deref(), Some("touch link"));
    assert_eq!(reason("link_1", "rack").as_deref(), Some("scene"));
    assert_eq!(
        reason("link_2", "link_4"),
        None,
        "two joints apart: checked"
    );
}

#[test]
fn srdf_pairs_are_allowed_with_their_reason() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let robot = Robot::load(
        &dir.join("abb_irb2400/abb_irb2400.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let srdf = read_disabled_pairs(&dir.join("abb_irb2400/abb_irb2400.srdf")).unwrap();
    assert!(!srdf.is_empty());
    let empty = TempDir::new("srdf");
    let scene = Scene::load(&empty.write("e.toml", "")).unwrap();
    let world = CollisionWorld::new(&robot, &scene, &srdf, None).unwrap();
    let never = srdf.iter().find(|p| p.reason == "Never").unwrap();
    assert!(world.allowed_pairs().iter().any(|p| {
        ((p.a == never.link1 && p.b == never.link2) || (p.a == never.link2 && p.b == never.link1))
            && (p.reason == "srdf: Never"
                || p.reason == "adjacent"
                || p.reason == "rigidly connected")
    }));
}

#[test]
fn a_flat_moveit_mesh_blocks_as_a_flat_hull() {
    // A square plate of two triangles at x = 1, facing the rod robot's ball.
    let dir = TempDir::new("scene-flat");
    let text = "plate\n* plate\n1\nmesh\n4 2\n1 -0.1 -0.1\n1 0.1 -0.1\n1 0.1 0.1\n1 -0.1 0.1\n0 1 2\n0 2 3\n0 0 0\n0 0 0 1\n1 1 1 1\n.\n";
    let scene = Scene::load(&dir.write("plate.scene", text)).unwrap();
    let urdf = dir.write("rod.urdf", tk::ROD_URDF);
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    // The ball (radius 5 mm) centred on the plate at (1, 0, 0) touches it; turned by
    // 0.3 rad it is clear of the plate's edge at (1, 0.1, 0).
    assert!(!world.clearance(&[0.0], 0.0, &mut ws).clear);
    let apart = world.clearance(&[0.3], 0.0, &mut ws).min_clearance;
    let expected = (1.0 - 0.3f64.cos()).hypot(0.3f64.sin() - 0.1) - 0.005;
    assert!((apart - expected).abs() < 1e-9, "{apart} vs {expected}");
}
