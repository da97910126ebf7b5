//! MoveIt PlanningScene YAML: the same scene as MoveIt's `.scene` text (a second reader)
//! gives the same shapes and clearances; frames, attached objects, notes and bad input.

use loadplan_collision::{CollisionWorld, Scene};
use loadplan_robot::nalgebra as na;
use loadplan_robot::{LoadOptions, Robot, ShapeSpec};
use loadplan_testkit::{self as tk, TempDir};

fn loader6() -> Robot {
    Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap()
}

/// As `ros2 topic echo` prints a PlanningScene: `-` alone on its line, quoted strings,
/// numeric primitive types, the object `pose` of newer messages.
const ECHOED: &str = r#"name: "shelf cell"
robot_state:
  joint_state:
    name: []
    position: []
world:
  collision_objects:
    -
      header:
        stamp:
          sec: 0
          nanosec: 0
        frame_id: "world"
      pose:
        position:
          x: 1.0
          y: 2.0
          z: 0.0
        orientation:
          x: 0.0
          y: 0.0
          z: 0.7071067811865476
          w: 0.7071067811865476
      id: "shelf"
      type:
        key: ''
        db: ''
      primitives:
        -
          type: 1
          dimensions: [1.0, 0.5, 0.1]
        -
          type: 3
          dimensions: [1.0, 0.05]
      primitive_poses:
        -
          position: {x: 0.0, y: 0.0, z: 0.5}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        -
          position: {x: 0.4, y: 0.0, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      meshes: []
      mesh_poses: []
      planes: []
      plane_poses: []
      subframe_names: []
      subframe_poses: []
      operation: 0
    - id: plate
      header: {frame_id: world}
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 1, y: 0, z: 0}, {x: 0, y: 1, z: 0}, {x: 0, y: 0, z: 1}]
          triangles:
            - vertex_indices: [0, 1, 2]
            - vertex_indices: [0, 1, 3]
            - vertex_indices: [0, 2, 3]
            - vertex_indices: [1, 2, 3]
      mesh_poses:
        - position: {x: 2.0, y: 0.0, z: 0.0}
          orientation: {x: 0, y: 0, z: 0, w: 1}
  octomap:
    octomap:
      binary: false
      id: ''
      resolution: 0.0
      data: []
"#;

/// The same scene in MoveIt's `.scene` text (radius first for the cylinder).
const SAME_AS_TEXT: &str = "shelf cell\n* shelf\n1 2 0\n0 0 0.7071067811865476 0.7071067811865476\n2\nbox\n1 0.5 0.1\n0 0 0.5\n0 0 0 1\n0 0 0 1\ncylinder\n0.05 1\n0.4 0 0\n0 0 0 1\n0 0 0 1\n0\n* plate\n0 0 0\n0 0 0 1\n1\nmesh\n4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2\n0 1 3\n0 2 3\n1 2 3\n2 0 0\n0 0 0 1\n0 0 0 1\n0\n.\n";

#[test]
fn an_echoed_planning_scene_reads_as_its_scene_text() {
    let dir = TempDir::new("ps-echo");
    let yaml = Scene::load(&dir.write("cell.yaml", ECHOED)).unwrap();
    let text = Scene::load(&dir.write("cell.scene", SAME_AS_TEXT)).unwrap();
    assert_eq!(yaml.name, "shelf cell");
    assert_eq!(yaml.obstacles.len(), 2);
    assert!(yaml.notes.is_empty(), "{:?}", yaml.notes);
    for (a, b) in yaml.obstacles.iter().zip(&text.obstacles) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.geometry.len(), b.geometry.len());
        for (ga, gb) in a.geometry.iter().zip(&b.geometry) {
            // The same shape; a mesh names the file it came from.
            let spec = |g: &loadplan_robot::CollisionGeometry| {
                format!("{:?}", g.spec).replace("cell.yaml", "cell.scene")
            };
            assert_eq!(spec(ga), spec(gb));
            assert!(
                (ga.origin.to_homogeneous() - gb.origin.to_homogeneous()).norm() < 1e-12,
                "{}",
                a.name
            );
        }
    }
    // By hand: the cylinder is [height, radius]; the object turned 90 degrees about z
    // puts the shape offset 0.4 along x at (1, 2.4, 0).
    let shelf = &yaml.obstacles[0];
    assert_eq!(
        shelf.geometry[1].spec,
        ShapeSpec::Cylinder {
            radius: 0.05,
            length: 1.0
        }
    );
    let c = shelf.geometry[1].origin.translation.vector;
    assert!((c - na::Vector3::new(1.0, 2.4, 0.0)).norm() < 1e-12, "{c}");
    // Both readers give the same clearance.
    let robot = loader6();
    let q = vec![0.3, -0.2, 0.4, 0.0, 0.5, 0.0];
    let d = |scene: &Scene| {
        let world = CollisionWorld::new(&robot, scene, &[], None).unwrap();
        world
            .clearance(&q, 0.0, &mut world.workspace())
            .min_clearance
    };
    assert!((d(&yaml) - d(&text)).abs() < 1e-12);
}

#[test]
fn named_primitive_types_frames_append_and_attached_objects() {
    let dir = TempDir::new("ps-frames");
    let text = r#"fixed_frame_transforms:
  - header: {frame_id: world}
    child_frame_id: table
    transform:
      translation: {x: 0.5, y: 0.0, z: 0.7}
      rotation: {x: 0, y: 0, z: 0, w: 1}
  - header: {frame_id: table}
    child_frame_id: tray
    transform:
      translation: {x: 0.0, y: 0.1, z: 0.0}
      rotation: {x: 0, y: 0, z: 0, w: 1}
world:
  collision_objects:
    - id: can
      header: {frame_id: tray}
      primitives: [{type: cylinder, dimensions: [0.12, 0.03]}]
      primitive_poses: [{position: {x: 0.0, y: 0.0, z: 0.06}}]
    - id: can
      operation: 2
      header: {frame_id: /world}
      primitives: [{type: SPHERE, dimensions: [0.02]}]
      primitive_poses: [{position: {x: 0.1, y: 0.2, z: 0.3}, orientation: {x: 0, y: 0, z: 0, w: 0}}]
    - id: floor
      header: {frame_id: base_link}
      primitives: [{type: box, dimensions: [2, 2, 0.01]}]
      primitive_poses: [{position: {z: -0.01}}]
robot_state:
  attached_collision_objects:
    - link_name: gripper
      touch_links: [link_6]
      object:
        id: column
        header: {frame_id: gripper}
        primitives: [{type: 3, dimensions: [0.5, 0.06]}]
        primitive_poses: [{position: {z: 0.25}}]
"#;
    let scene = Scene::load(&dir.write("cell.yml", text)).unwrap();
    let can = &scene.obstacles[0];
    assert_eq!(can.geometry.len(), 2, "APPEND adds to the same object");
    let t = can.geometry[0].origin.translation.vector;
    assert!((t - na::Vector3::new(0.5, 0.1, 0.76)).norm() < 1e-12, "{t}");
    assert_eq!(can.geometry[1].spec, ShapeSpec::Sphere { radius: 0.02 });
    assert!(
        scene.notes.iter().any(|n| n.contains("cell.yml:22")
            && n.contains("all-zero quaternion is read as the identity")),
        "{:?}",
        scene.notes
    );
    assert_eq!(
        scene.root_frames,
        vec![("floor".to_string(), "base_link".to_string())]
    );
    assert_eq!(scene.attached[0].link, "gripper");
    assert_eq!(scene.attached[0].touch_links, vec!["link_6".to_string()]);
    assert_eq!(
        scene.attached[0].object.geometry[0].spec,
        ShapeSpec::Cylinder {
            radius: 0.06,
            length: 0.5
        }
    );
    // base_link is loader6's root link: accepted.
    let robot = loader6();
    CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    // Another frame is not.
    let other = Scene::load(&dir.write("other.yaml", text.replace("base_link", "camera"))).unwrap();
    let e = CollisionWorld::new(&robot, &other, &[], None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("other.yaml")
            && e.contains("object 'floor'")
            && e.contains("frame 'camera'")
            && e.contains("root link 'base_link'"),
        "{e}"
    );
}

#[test]
fn bad_planning_scenes_name_the_line() {
    let dir = TempDir::new("ps-bad");
    let object = |body: &str| format!("world:\n  collision_objects:\n    - id: a\n{body}");
    let cases: Vec<(String, &[&str])> = vec![
        (
            object(
                "      primitives: [{type: 1, dimensions: [1, 2]}]\n      primitive_poses: [{}]\n",
            ),
            &[
                ":4:",
                "object 'a'",
                "a box has 3 dimension(s) [x, y, z], got 2",
            ],
        ),
        (
            object("      primitives: [{type: 7, dimensions: [1]}]\n      primitive_poses: [{}]\n"),
            &[
                ":4:",
                "primitive type 7:",
                "box (1), sphere (2), cylinder (3) or cone (4)",
            ],
        ),
        (
            object("      primitives: [{type: box, dimensions: [1, 1, 1]}]\n"),
            &[":4:", "1 primitives and 0 primitive_poses"],
        ),
        (
            object("      planes: [{coef: [0, 0, 1, 0]}]\n      plane_poses: [{}]\n"),
            &[":4:", "planes are not supported"],
        ),
        (object("      operation: 1\n"), &[":4:", "operation remove"]),
        (
            object(
                "      primitives: [{type: sphere, dimensions: [-1]}]\n      primitive_poses: [{}]\n",
            ),
            &[":4:", "radius must be a positive number"],
        ),
        (
            object(
                "      meshes: [{vertices: [{x: 0}], triangles: [{vertex_indices: [0, 1, 2]}]}]\n      mesh_poses: [{}]\n",
            ),
            &[":4:", "three vertex_indices, each 0..0"],
        ),
        (
            object(
                "      primitive_poses: [{position: {x: one}}]\n      primitives: [{type: sphere, dimensions: [1]}]\n",
            ),
            &[":4:", "'x' must be a finite number"],
        ),
        (
            "world:\n  collision_objects:\n    - header: {frame_id: world}\n".into(),
            &[":3:", "needs an id"],
        ),
        (
            "- a\n- b\n".into(),
            &[":1:", "a PlanningScene is a mapping"],
        ),
        (
            "world:\n  octomap:\n    octomap:\n      data: [1, 2]\n".into(),
            &[":4:", "octomaps are not supported"],
        ),
        // An unclosed flow collection is found where the text ends, as PyYAML finds it.
        (
            "world: {collision_objects: [\n".into(),
            &[":2:", "did not find expected"],
        ),
    ];
    for (i, (text, fragments)) in cases.iter().enumerate() {
        let name = format!("bad{i}.yaml");
        let e = Scene::load(&dir.write(&name, text))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&name), "{e}");
        for f in *fragments {
            assert!(e.contains(f), "case {i}: '{f}' missing from: {e}");
        }
    }
}

#[test]
fn unread_fields_that_matter_are_noted() {
    let dir = TempDir::new("ps-notes");
    let text = "robot_state:\n  joint_state:\n    name: [a]\n    position: [0.5]\nlink_padding:\n  - {link_name: link_1, padding: 0.01}\nlink_scale:\n  - {link_name: link_1, scale: 1.0}\nallowed_collision_matrix:\n  entry_names: [a, b]\n  entry_values:\n    - enabled: [false, true]\n    - enabled: [true, false]\n";
    let scene = Scene::load(&dir.write("s.yaml", text)).unwrap();
    let has = |f: &str| scene.notes.iter().any(|n| n.contains(f));
    assert!(has("s.yaml:4: robot_state's joint positions are not read"));
    assert!(has("s.yaml:6: link_padding is not read"));
    assert!(
        !has("link_scale"),
        "a scale of 1 changes nothing: {:?}",
        scene.notes
    );
    assert_eq!(
        scene.matrix_allowed,
        vec![("a".to_string(), "b".to_string())]
    );
    assert_eq!(scene.notes.len(), 2, "{:?}", scene.notes);
}

#[test]
fn the_matrix_allows_its_pairs_with_objects_and_between_links() {
    let dir = TempDir::new("ps-acm");
    // box_link is no link of loader6 (a matrix names what its own scene had); rows
    // link_2 and link_4 disagree about their pair, and MoveIt reads link_2's.
    let text = "world:\n  collision_objects:\n    - id: floor\n      primitives: [{type: box, dimensions: [2, 2, 0.02]}]\n      primitive_poses: [{position: {z: -0.01}}]\nallowed_collision_matrix:\n  entry_names: [base_link, floor, link_2, link_4, box_link]\n  entry_values:\n    - enabled: [false, true, false, false, true]\n    - enabled: [true, false, false, false, false]\n    - enabled: [false, false, false, true, false]\n    - enabled: [false, false, false, false, false]\n    - enabled: [true, false, false, false, false]\n";
    let scene = Scene::load(&dir.write("cell.yaml", text)).unwrap();
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    assert_eq!(
        scene.matrix_allowed,
        vec![
            pair("base_link", "floor"),
            pair("base_link", "box_link"),
            pair("link_2", "link_4")
        ]
    );
    assert!(scene.allowed.is_empty());
    assert!(
        scene.notes.len() == 1
            && scene.notes[0].contains("cell.yaml:7")
            && scene.notes[0].contains("1 pair(s) have different values in their two rows"),
        "{:?}",
        scene.notes
    );
    let robot = loader6();
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let reason = |a: &str, b: &str| {
        world
            .allowed_pairs()
            .iter()
            .find(|p| p.a == a && p.b == b)
            .map(|p| p.reason.clone())
    };
    assert_eq!(
        reason("base_link", "floor").as_deref(),
        Some("scene matrix")
    );
    assert_eq!(reason("link_2", "link_4").as_deref(), Some("scene matrix"));
    let checked = |a: &str, b: &str| {
        (0..world.pair_count()).any(|p| {
            let names = world.pair_names(p);
            (names[0] == a && names[1] == b) || (names[0] == b && names[1] == a)
        })
    };
    assert!(!checked("link_2", "link_4") && checked("link_2", "link_5"));
    assert!(
        world.notes().len() == 1
            && world.notes()[0].contains("cell.yaml")
            && world.notes()[0].contains("1 allowed pair(s)")
            && world.notes()[0].contains("'base_link' / 'box_link'"),
        "{:?}",
        world.notes()
    );
    // MotionBenchMaker's rows: plain lists.
    let plain = text.replace("- enabled: [", "- [");
    let same = Scene::load(&dir.write("plain.yaml", plain)).unwrap();
    assert_eq!(same.matrix_allowed, scene.matrix_allowed);
    let bad = text.replace("[true, false, false, false, false]\n", "[true, false]\n");
    let e = Scene::load(&dir.write("bad.yaml", bad))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.yaml:10")
            && e.contains("row 'floor'")
            && e.contains("2 values for 5 names"),
        "{e}"
    );
}

/// MotionBenchMaker writes poses as lists (`position: [x, y, z]`, `orientation:
/// [x, y, z, w]`): the same shapes as the message's mappings.
#[test]
fn list_form_poses_read_as_their_mappings() {
    let dir = TempDir::new("ps-lists");
    let mapped = "world:\n  collision_objects:\n    - id: cube\n      pose:\n        position: {x: 0.1, y: -0.2, z: 0.05}\n        orientation: {x: 0, y: 0, z: 0.6380427775893096, w: 0.77000091815927}\n      primitives: [{type: box, dimensions: [0.07, 0.07, 0.07]}]\n      primitive_poses:\n        - position: {x: 0.2087649192765714, y: 0.7522271298442013, z: 0.6171387767074634}\n          orientation: {x: 0.1, y: 0.2, z: 0.3, w: 0.9273618495495703}\n";
    let listed = "world:\n  collision_objects:\n    - id: cube\n      pose:\n        position: [0.1, -0.2, 0.05]\n        orientation: [0, 0, 0.6380427775893096, 0.77000091815927]\n      primitives: [{type: box, dimensions: [0.07, 0.07, 0.07]}]\n      primitive_poses:\n        - orientation: [0.1, 0.2, 0.3, 0.9273618495495703]\n          position: [0.2087649192765714, 0.7522271298442013, 0.6171387767074634]\n";
    let a = Scene::load(&dir.write("mapped.yaml", mapped)).unwrap();
    let b = Scene::load(&dir.write("listed.yaml", listed)).unwrap();
    assert!(b.notes.is_empty(), "{:?}", b.notes);
    let (ga, gb) = (&a.obstacles[0].geometry[0], &b.obstacles[0].geometry[0]);
    assert_eq!(ga.origin, gb.origin);
    // The pose composed by hand: object pose times the shape's.
    let object = na::Isometry3::from_parts(
        na::Translation3::new(0.1, -0.2, 0.05),
        na::UnitQuaternion::from_quaternion(na::Quaternion::new(
            0.77000091815927,
            0.0,
            0.0,
            0.6380427775893096,
        )),
    );
    let shape = na::Isometry3::from_parts(
        na::Translation3::new(0.2087649192765714, 0.7522271298442013, 0.6171387767074634),
        na::UnitQuaternion::from_quaternion(na::Quaternion::new(0.9273618495495703, 0.1, 0.2, 0.3)),
    );
    let expected = object * shape;
    assert!((gb.origin.translation.vector - expected.translation.vector).norm() < 1e-12);
    assert!(gb.origin.rotation.angle_to(&expected.rotation) < 1e-12);
    // What is in neither form is refused with its line, never read as zero.
    for (from, to, fragments) in [
        (
            "position: [0.1, -0.2, 0.05]",
            "position: [0.1, -0.2]",
            &[":5:", "'position' has 2 values", "{x, y, z} or [x, y, z]"][..],
        ),
        (
            "position: [0.1, -0.2, 0.05]",
            "position: 0.1",
            &[":5:", "'position' must be {x, y, z} or [x, y, z]"],
        ),
        (
            "position: [0.1, -0.2, 0.05]",
            "position: {x: 0.1, yy: 2}",
            &[":5:", "'position' has no component 'yy'"],
        ),
        (
            "orientation: [0, 0, 0.6380427775893096, 0.77000091815927]",
            "orientation: [0, 0, 0.6380427775893096]",
            &[":6:", "'orientation' has 3 values", "[x, y, z, w]"],
        ),
        (
            "orientation: [0, 0, 0.6380427775893096, 0.77000091815927]",
            "orientation: [0, 0, zero, 1]",
            &[":6:", "'orientation': z must be a finite number"],
        ),
        (
            "        position: [0.1, -0.2, 0.05]\n",
            "        place: [0.1, -0.2, 0.05]\n",
            &[":5:", "a pose has position and orientation, not 'place'"],
        ),
        (
            "      pose:\n        position: [0.1, -0.2, 0.05]\n        orientation: [0, 0, 0.6380427775893096, 0.77000091815927]\n",
            "      pose: [0.1, -0.2, 0.05]\n",
            &[":4:", "a pose is a mapping with position and orientation"],
        ),
    ] {
        let text = listed.replacen(from, to, 1);
        assert_ne!(text, listed, "{from}");
        let e = Scene::load(&dir.write("bad.yaml", &text))
            .unwrap_err()
            .to_string();
        for f in fragments {
            assert!(
                e.contains("bad.yaml") && e.contains(f),
                "'{f}' missing from: {e}"
            );
        }
    }
}

/// An object may be named as a link without collision geometry (a frame, as
/// MotionBenchMaker's cages name an object `base` and ROS-Industrial's UR5 a frame link),
/// not as a link that has geometry.
#[test]
fn an_object_may_share_a_frame_links_name() {
    let dir = TempDir::new("ps-names");
    let text = |name: &str| {
        format!(
            "world:\n  collision_objects:\n    - id: {name}\n      primitives: [{{type: box, dimensions: [0.1, 0.1, 0.1]}}]\n      primitive_poses: [{{position: [2, 0, 0]}}]\n"
        )
    };
    let robot = loader6();
    let frame = Scene::load(&dir.write("frame.yaml", text("tool0"))).unwrap();
    let world = CollisionWorld::new(&robot, &frame, &[], None).unwrap();
    assert!((0..world.pair_count()).any(|p| world.pair_names(p)[1] == "tool0"));
    let solid = Scene::load(&dir.write("solid.yaml", text("link_2"))).unwrap();
    let e = CollisionWorld::new(&robot, &solid, &[], None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("solid.yaml")
            && e.contains("object 'link_2'")
            && e.contains("the name of a robot link with collision geometry"),
        "{e}"
    );
}
