//! Real-world quirks load: each quirk of `testkit::quirks` added to the quirk-free arm
//! gives a model whose forward kinematics of every link equals the quirk-free one's, and
//! the loader notes what it read leniently, with the file, line and element.

use loadplan_robot::{Isometry, JointKind, LoadOptions, Robot, ShapeSpec};
use loadplan_testkit::quirks::{self, QUIRK_ARM};
use loadplan_testkit::{TempDir, TestRng};

fn load(dir: &TempDir, name: &str, text: &str) -> Robot {
    let urdf = dir.write(name, text);
    let options = LoadOptions {
        package_paths: vec![dir.path().to_path_buf()],
        ..LoadOptions::default()
    };
    Robot::load(&urdf, &options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every link's pose at `q`, in the root frame.
fn link_poses(robot: &Robot, q: &[f64]) -> Vec<Isometry> {
    let mut ws = robot.workspace();
    robot.forward(q, &mut ws);
    (0..robot.links().len()).map(|l| *ws.link_pose(l)).collect()
}

#[test]
fn every_quirk_loads_with_the_forward_kinematics_of_the_arm_without_it() {
    let dir = TempDir::new("quirks");
    quirks::write_package(&dir);
    let plain = load(&dir, "arm.urdf", QUIRK_ARM);
    assert_eq!(plain.dof(), 3);
    assert!(
        !plain.notes().iter().any(|n| n.contains("arm.urdf:")),
        "the quirk-free arm has no notes with a line: {:?}",
        plain.notes()
    );
    let mut rng = TestRng::new(17);
    let configurations: Vec<Vec<f64>> = (0..40)
        .map(|_| (0..3).map(|_| rng.range(-2.0, 2.0)).collect())
        .collect();
    for quirk in quirks::quirks() {
        let file = format!("{}.urdf", quirk.name);
        let robot = load(&dir, &file, &quirk.text());
        assert_eq!(robot.dof(), 3, "{}", quirk.name);
        assert_eq!(robot.active_joint_names(), plain.active_joint_names());
        for q in &configurations {
            for (a, b) in link_poses(&plain, q).iter().zip(link_poses(&robot, q)) {
                let dp = (a.translation.vector - b.translation.vector).norm();
                let da = a.rotation.angle_to(&b.rotation);
                assert!(dp < 1e-12 && da < 1e-12, "{}: {dp} m, {da} rad", quirk.name);
            }
        }
        match quirk.note {
            Some(fragment) => assert!(
                robot
                    .notes()
                    .iter()
                    .any(|n| n.contains(&format!("{file}:")) && n.contains(fragment)),
                "{}: no note with '{fragment}' and the file: {:?}",
                quirk.name,
                robot.notes()
            ),
            None => assert_eq!(robot.notes(), plain.notes(), "{}", quirk.name),
        }
    }
}

#[test]
fn each_quirk_means_what_urdfdom_and_pinocchio_read_it_as() {
    let dir = TempDir::new("quirk-meaning");
    quirks::write_package(&dir);
    let plain = load(&dir, "arm.urdf", QUIRK_ARM);
    let variant = |name: &str| {
        let quirk = quirks::quirks()
            .into_iter()
            .find(|q| q.name == name)
            .unwrap();
        load(&dir, &format!("{name}.urdf"), &quirk.text())
    };
    let link = |robot: &Robot, name: &str| robot.links()[robot.link_index(name).unwrap()].clone();
    let joint =
        |robot: &Robot, name: &str| robot.joints()[robot.joint_index(name).unwrap()].clone();

    // A zero mass is a massless frame, its inertia ignored.
    assert!(
        link(&variant("zero_mass_frame"), "ee_link")
            .inertial
            .is_none()
    );
    // A tensor whose smallest moment is -4.4e-16 is rounding of zero: nothing to say.
    let rounded = link(&variant("inertia_rounding_of_zero"), "upper_arm")
        .inertial
        .unwrap();
    assert_eq!(rounded.inertia[(0, 0)], -4.4e-16);
    assert!(rounded.doubt().is_none());
    // Impossible tensors are kept as given.
    for (name, l, mass) in [
        ("inertia_not_positive_definite", "upper_arm", 2.0),
        ("inertia_triangle_inequality", "shoulder", 3.0),
    ] {
        let body = link(&variant(name), l).inertial.unwrap();
        assert!(body.doubt().is_some(), "{name}");
        assert_eq!(body.mass, mass);
    }
    // An unknown velocity is infinite, and so are the acceleration and jerk defaulted
    // from it; the other joints keep theirs.
    for (name, j) in [("velocity_zero", "j2"), ("limit_without_velocity", "j3")] {
        let robot = variant(name);
        let l = &joint(&robot, j).limits;
        assert!(
            l.velocity.is_infinite() && l.acceleration.is_infinite(),
            "{name}"
        );
        assert_eq!(joint(&robot, "j1").limits, joint(&plain, "j1").limits);
    }
    // A point mass: the mass, no rotational inertia.
    let point = link(&variant("mass_without_inertia"), "forearm")
        .inertial
        .unwrap();
    assert_eq!(point.mass, 1.0);
    assert_eq!(point.inertia, loadplan_robot::nalgebra::Matrix3::zeros());
    // No <origin> in <inertial>: the centre of mass at the link origin.
    let centred = link(&variant("inertial_without_origin"), "base_link")
        .inertial
        .unwrap();
    assert_eq!(centred.com.norm(), 0.0);
    // The same mesh whatever its header, its extension's case or its unit.
    let mesh = |robot: &Robot, l: &str| {
        let geometry = &link(robot, l).collision[0];
        let ShapeSpec::Mesh {
            vertices,
            triangles,
            ..
        } = &geometry.spec
        else {
            panic!("{l} has a mesh");
        };
        (*vertices, *triangles, geometry.covering_points())
    };
    for (name, l) in [
        ("binary_stl_with_solid_header", "upper_arm"),
        ("upper_case_mesh_extensions", "upper_arm"),
        ("upper_case_mesh_extensions", "forearm"),
        ("mesh_with_scale", "forearm"),
    ] {
        let (v, t, (points, radius)) = mesh(&variant(name), l);
        let (v0, t0, (points0, radius0)) = mesh(&plain, l);
        assert_eq!((v, t), (v0, t0), "{name}: {l}");
        assert_eq!((v, t), (8, 12), "{name}: {l}: a box");
        assert!((radius - radius0).abs() < 1e-12, "{name}");
        assert_eq!(points.len(), points0.len(), "{name}: {l}");
        for p in &points {
            let nearest = points0
                .iter()
                .map(|p0| (p - p0).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-6,
                "{name}: {l}: {p} is {nearest} m from the plain mesh"
            );
        }
    }
    // A material defined once at robot level gives its colour where it is named.
    let colour = |robot: &Robot| link(robot, "base_link").visual[0].color;
    assert_eq!(colour(&plain), Some([0.5, 0.5, 0.5, 1.0]));
    assert_eq!(
        colour(&variant("material_defined_once_used_by_name")),
        colour(&plain)
    );
    // Several collision elements: all of them.
    assert_eq!(
        link(&variant("several_collision_elements"), "shoulder")
            .collision
            .len(),
        3
    );
    // A floating joint is held at its origin.
    assert_eq!(
        joint(&variant("floating_frame_joint"), "ee_joint").kind,
        JointKind::Fixed
    );
    // A missing lower limit is 0, as urdfdom reads it.
    assert_eq!(
        joint(&variant("limit_without_lower"), "j3").limits.lower,
        0.0
    );
}

#[test]
fn a_tree_with_several_leaves_loads_without_a_chain_when_none_is_required() {
    let dir = TempDir::new("quirk-tree");
    quirks::write_package(&dir);
    let text = QUIRK_ARM.replace(
        "</robot>",
        r#"<link name="camera"/>
  <joint name="camera_joint" type="fixed"><origin xyz="0 0 0.3"/><parent link="shoulder"/><child link="camera"/></joint>
</robot>"#,
    );
    let urdf = dir.write("tree.urdf", &text);
    let mut options = LoadOptions {
        package_paths: vec![dir.path().to_path_buf()],
        ..LoadOptions::default()
    };
    let e = Robot::load(&urdf, &options).unwrap_err().to_string();
    assert!(
        e.contains("2 leaf links (ee_link, camera)") && e.contains("--tip"),
        "{e}"
    );
    options.require_chain = false;
    let robot = Robot::load(&urdf, &options).unwrap();
    assert_eq!(robot.dof(), 0);
    assert_eq!(robot.chain().tip, robot.chain().base);
    assert!(
        robot
            .notes()
            .iter()
            .any(|n| n.starts_with("no planning chain chosen")),
        "{:?}",
        robot.notes()
    );
    // Forward kinematics still places every link (the joints held at 0).
    let mut ws = robot.workspace();
    robot.forward(&[], &mut ws);
    let camera = ws.link_pose(robot.link_index("camera").unwrap());
    assert!((camera.translation.vector.z - 0.4).abs() < 1e-15);
}
