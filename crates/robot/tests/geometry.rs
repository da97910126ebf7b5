//! URDF geometry conventions, checked against numbers worked out by hand.

use loadplan_robot::{LoadOptions, MeshMode, Robot, bridge};
use loadplan_testkit::TempDir;
use parry3d_f64::math::Vector;

/// One link `a` with the given collision geometry, below a root link through a revolute
/// joint about z placed at `joint_origin`.
fn one_link_robot(dir: &TempDir, joint_origin: &str, collision: &str) -> std::path::PathBuf {
    dir.write(
        "robot.urdf",
        format!(
            r#"<robot name="t">
  <link name="root"/>
  <link name="a"><collision>{collision}</collision></link>
  <joint name="j" type="revolute">
    <origin {joint_origin}/>
    <parent link="root"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="0"/>
  </joint>
</robot>"#
        ),
    )
}

/// Signed distance from a point given in the root frame to the link's only shape.
fn distance_to(robot: &Robot, q: f64, point: [f64; 3]) -> f64 {
    let mut ws = robot.workspace();
    robot.forward(&[q], &mut ws);
    let link = robot.link_index("a").unwrap();
    let geometry = &robot.links()[link].collision[0];
    let pose = bridge::to_parry_pose(&(ws.link_pose(link) * geometry.shape_in_link()));
    let local = pose.inverse_transform_point(Vector::new(point[0], point[1], point[2]));
    let projection = geometry.shape.project_local_point(local, false);
    let d = (projection.point - local).length();
    if projection.is_inside { -d } else { d }
}

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(
        urdf,
        &LoadOptions {
            tip: Some("a".into()),
            ..LoadOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn urdf_cylinders_run_along_the_element_z_axis() {
    let dir = TempDir::new("cylinder");
    let robot = load(&one_link_robot(
        &dir,
        r#"xyz="0 0 0""#,
        r#"<geometry><cylinder radius="0.1" length="1.0"/></geometry>"#,
    ));
    // Length 1 along z: the caps are at z = +-0.5, the side at radius 0.1.
    assert!((distance_to(&robot, 0.0, [0.0, 0.0, 0.8]) - 0.3).abs() < 1e-12);
    assert!((distance_to(&robot, 0.0, [0.3, 0.0, 0.0]) - 0.2).abs() < 1e-12);
    assert!((distance_to(&robot, 0.0, [0.0, 0.3, 0.2]) - 0.2).abs() < 1e-12);
    assert!((distance_to(&robot, 0.0, [0.0, 0.0, 0.45]) + 0.05).abs() < 1e-12);
}

#[test]
fn a_rotated_cylinder_origin_turns_its_axis() {
    let dir = TempDir::new("cylinder-rotated");
    // rpy = (pi/2, 0, 0): rotation about x carries z onto -y.
    let robot = load(&one_link_robot(
        &dir,
        r#"xyz="0 0 0""#,
        r#"<origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
           <geometry><cylinder radius="0.1" length="1.0"/></geometry>"#,
    ));
    assert!((distance_to(&robot, 0.0, [0.0, -0.8, 0.0]) - 0.3).abs() < 1e-12);
    assert!((distance_to(&robot, 0.0, [0.0, 0.0, 0.4]) - 0.3).abs() < 1e-12);
}

#[test]
fn mesh_scale_stretches_each_axis() {
    let dir = TempDir::new("mesh-scale");
    // A unit cube centred on the origin, as OBJ.
    let obj = loadplan_testkit::cube_obj(0.5);
    dir.write("cube.obj", obj);
    let urdf = one_link_robot(
        &dir,
        r#"xyz="0 0 0""#,
        r#"<geometry><mesh filename="cube.obj" scale="2 1 0.5"/></geometry>"#,
    );
    for mode in [MeshMode::ConvexHull, MeshMode::TriMesh] {
        let robot = Robot::load(
            &urdf,
            &LoadOptions {
                tip: Some("a".into()),
                mesh_mode: mode,
                ..LoadOptions::default()
            },
        )
        .unwrap();
        // Scaled extents: x in [-1, 1], y in [-0.5, 0.5], z in [-0.25, 0.25].
        assert!(
            (distance_to(&robot, 0.0, [1.5, 0.0, 0.0]) - 0.5).abs() < 1e-9,
            "{mode:?}"
        );
        assert!(
            (distance_to(&robot, 0.0, [0.0, 0.8, 0.0]) - 0.3).abs() < 1e-9,
            "{mode:?}"
        );
        assert!(
            (distance_to(&robot, 0.0, [0.0, 0.0, 1.0]) - 0.75).abs() < 1e-9,
            "{mode:?}"
        );
    }
}

#[test]
fn joint_and_collision_origins_compose_in_order() {
    let dir = TempDir::new("origins");
    // Joint frame at (1, 0, 0) turned 90 degrees about z; the box centre sits 0.5 along
    // the child's x. At q = 0 the centre is at (1, 0.5, 0); at q = pi/2 the child's x
    // points along -x, so the centre is at (0.5, 0, 0).
    let robot = load(&one_link_robot(
        &dir,
        r#"xyz="1 0 0" rpy="0 0 1.5707963267948966""#,
        r#"<origin xyz="0.5 0 0"/><geometry><box size="0.2 0.2 0.2"/></geometry>"#,
    ));
    assert!((distance_to(&robot, 0.0, [1.0, 0.5, 0.0]) + 0.1).abs() < 1e-12);
    assert!((distance_to(&robot, 0.0, [1.0, 0.5, 1.1]) - 1.0).abs() < 1e-12);
    assert!(
        (distance_to(&robot, std::f64::consts::FRAC_PI_2, [0.5, 0.0, 0.0]) + 0.1).abs() < 1e-12
    );
    assert!(
        (distance_to(&robot, std::f64::consts::FRAC_PI_2, [0.5, 0.0, 2.1]) - 2.0).abs() < 1e-12
    );
}

#[test]
fn package_uris_resolve_against_search_paths() {
    let dir = TempDir::new("package");
    let mesh = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
                facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n\
                facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 1 0 0\nendloop\nendfacet\n\
                facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    // A package found by folder name one level down, and one found by its package.xml.
    dir.write("ws/src/my_arm_support/meshes/t.stl", mesh);
    dir.write(
        "other/renamed/package.xml",
        "<package><name>other_pkg</name></package>",
    );
    dir.write("other/renamed/t.stl", mesh);
    let urdf = one_link_robot(
        &dir,
        r#"xyz="0 0 0""#,
        r#"<geometry><mesh filename="package://my_arm_support/meshes/t.stl"/></geometry></collision>
           <collision><geometry><mesh filename="package://other_pkg/t.stl"/></geometry>"#,
    );
    let robot = Robot::load(
        &urdf,
        &LoadOptions {
            tip: Some("a".into()),
            package_paths: vec![dir.path().join("ws"), dir.path().join("other")],
            ..LoadOptions::default()
        },
    )
    .unwrap();
    let link = &robot.links()[robot.link_index("a").unwrap()];
    assert_eq!(link.collision.len(), 2);
    // The tetrahedron's vertex (1, 0, 0) is on its surface.
    assert!((distance_to(&robot, 0.0, [2.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
}

#[test]
fn covering_points_contain_every_primitive() {
    use loadplan_robot::{CollisionGeometry, ShapeSpec, nalgebra as na};
    let origin = na::Isometry3::from_parts(
        na::Translation3::new(0.3, -0.2, 0.5),
        na::UnitQuaternion::from_euler_angles(0.4, -0.7, 1.1),
    );
    let specs = [
        ShapeSpec::Box {
            size: [0.3, 0.1, 0.5],
        },
        ShapeSpec::Cylinder {
            radius: 0.1,
            length: 0.6,
        },
        ShapeSpec::Cone {
            radius: 0.2,
            length: 0.4,
        },
        ShapeSpec::Capsule {
            radius: 0.05,
            length: 0.3,
        },
        ShapeSpec::Sphere { radius: 0.25 },
    ];
    let mut rng = loadplan_testkit::TestRng::new(4);
    for spec in specs {
        let g = CollisionGeometry::primitive(None, origin, spec.clone());
        let (points, radius) = g.covering_points();
        let pose = bridge::to_parry_pose(&g.shape_in_link());
        let support = g.shape.as_support_map().unwrap();
        for _ in 0..500 {
            let d = na::Vector3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize();
            // Support value of the shape in direction d (link frame) against the points'.
            let local = pose.rotation.inverse() * bridge::to_parry_vector(&d);
            let extreme = pose.transform_point(support.local_support_point(local));
            let shape_value = bridge::from_parry_vector(extreme).dot(&d);
            let cover_value = points
                .iter()
                .map(|p| p.coords.dot(&d))
                .fold(f64::NEG_INFINITY, f64::max)
                + radius;
            assert!(
                shape_value <= cover_value + 1e-12,
                "{spec:?}: {shape_value} > {cover_value}"
            );
        }
    }
}

/// The mesh modes' names, as the command line, task and scene files and Python give them
/// (the spellings the docs give): each reads back as its mode, and an unknown name is
/// refused with every name listed.
#[test]
fn mesh_modes_read_by_the_names_the_docs_give() {
    for (name, mode) in [
        ("convex-hull", MeshMode::ConvexHull),
        ("trimesh", MeshMode::TriMesh),
        ("decomposed", MeshMode::Decomposed),
        ("convex_hull", MeshMode::ConvexHull),
    ] {
        assert_eq!(MeshMode::from_name(name), Ok(mode), "{name}");
    }
    let refused = MeshMode::from_name("hull").unwrap_err();
    for name in ["\"convex-hull\"", "\"trimesh\"", "\"decomposed\""] {
        assert!(refused.contains(name), "{refused}");
    }
}
