//! Signed distances at one configuration, against values worked out by hand.

use loadplan_collision::{CollisionWorld, Scene};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::TempDir;

/// A robot whose one moving link `probe` carries `geometry` (URDF collision body) and
/// turns about z at the origin.
fn probe_robot(dir: &TempDir, geometry: &str) -> Robot {
    let urdf = dir.write(
        "probe.urdf",
        format!(
            r#"<robot name="probe">
  <link name="base"/>
  <link name="probe"><collision>{geometry}</collision></link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="probe"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="2" effort="0"/>
  </joint>
</robot>"#
        ),
    );
    Robot::load(&urdf, &LoadOptions::default()).unwrap()
}

fn distance(dir: &TempDir, robot: &Robot, scene: &str, q: f64) -> f64 {
    let path = dir.write("scene.toml", scene);
    let scene = Scene::load(&path).unwrap();
    let world = CollisionWorld::new(robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    world.clearance(&[q], 10.0, &mut ws).min_clearance
}

const CUBE: &str = r#"<geometry><box size="0.2 0.2 0.2"/></geometry>"#;

#[test]
fn box_to_box() {
    let dir = TempDir::new("d-box");
    let robot = probe_robot(&dir, CUBE);
    // Faces at x = 0.1 and x = 1 - 0.2.
    let straight = "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.4, 0.4, 0.4]\nxyz = [1.0, 0.0, 0.0]\n";
    assert!((distance(&dir, &robot, straight, 0.0) - 0.7).abs() < 1e-9);
    // Turned 45 degrees about z, its edge at x = 1 - 0.2 sqrt(2) faces the cube.
    let turned = format!(
        "{straight}rpy = [0.0, 0.0, {}]\n",
        std::f64::consts::FRAC_PI_4
    );
    assert!((distance(&dir, &robot, &turned, 0.0) - (0.9 - 0.2 * 2f64.sqrt())).abs() < 1e-9);
    // The probe turned by 45 degrees shows its own edge at 0.1 sqrt(2) instead.
    assert!(
        (distance(&dir, &robot, straight, std::f64::consts::FRAC_PI_4) - (0.8 - 0.1 * 2f64.sqrt()))
            .abs()
            < 1e-9
    );
}

#[test]
fn cylinder_to_box_with_the_cylinder_rotated() {
    let dir = TempDir::new("d-cyl");
    let robot = probe_robot(&dir, CUBE);
    // Axis along y (rpy about x): its side faces the cube at x = 0.5 - 0.1.
    let across = "[[obstacle]]\nname = \"c\"\ntype = \"cylinder\"\nradius = 0.1\nlength = 1.0\nxyz = [0.5, 0.0, 0.0]\nrpy = [1.5707963267948966, 0.0, 0.0]\n";
    assert!((distance(&dir, &robot, across, 0.0) - 0.3).abs() < 1e-9);
    // Axis along x (rpy about y): its cap faces the cube at x = 1.0 - 0.5.
    let along = "[[obstacle]]\nname = \"c\"\ntype = \"cylinder\"\nradius = 0.1\nlength = 1.0\nxyz = [1.0, 0.0, 0.0]\nrpy = [0.0, 1.5707963267948966, 0.0]\n";
    assert!((distance(&dir, &robot, along, 0.0) - 0.4).abs() < 1e-9);
}

#[test]
fn sphere_to_mesh() {
    let dir = TempDir::new("d-mesh");
    // A cube of side 0.2 as an OBJ mesh on the probe; a sphere of radius 0.1 above it.
    let obj = loadplan_testkit::cube_obj(0.1);
    dir.write("cube.obj", obj);
    let robot = probe_robot(&dir, r#"<geometry><mesh filename="cube.obj"/></geometry>"#);
    let sphere =
        "[[obstacle]]\nname = \"s\"\ntype = \"sphere\"\nradius = 0.1\nxyz = [0.0, 0.0, 1.0]\n";
    // Mesh files hold single-precision vertices: the cube's half side is 0.1 as f32.
    let half = f64::from(0.1f32);
    let d = distance(&dir, &robot, sphere, 0.0);
    assert!((d - (0.9 - half)).abs() < 1e-9, "{d}");
    // Diagonally above a corner: |(0.5, 0.5, 0.5) - (0.1, 0.1, 0.1)| - 0.1.
    let corner =
        "[[obstacle]]\nname = \"s\"\ntype = \"sphere\"\nradius = 0.1\nxyz = [0.5, 0.5, 0.5]\n";
    assert!(
        (distance(&dir, &robot, corner, 0.0) - ((0.5 - half) * 3f64.sqrt() - 0.1)).abs() < 1e-9
    );
}

#[test]
fn overlap_is_negative_by_the_penetration_depth() {
    let dir = TempDir::new("d-overlap");
    let robot = probe_robot(&dir, CUBE);
    // Box faces overlap by 0.05 along x.
    let overlapping = "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.2, 0.2, 0.2]\nxyz = [0.15, 0.0, 0.0]\n";
    assert!((distance(&dir, &robot, overlapping, 0.0) + 0.05).abs() < 1e-9);
}

#[test]
fn the_nearest_pair_has_witness_points_on_both_shapes() {
    let dir = TempDir::new("d-witness");
    let robot = probe_robot(&dir, CUBE);
    let path = dir.write("scene.toml", "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.4, 0.4, 0.4]\nxyz = [1.0, 0.0, 0.0]\n");
    let scene = Scene::load(&path).unwrap();
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    let report = world.clearance(&[0.0], 1.0, &mut ws);
    let nearest = report.nearest.unwrap();
    assert_eq!(nearest.pair, ["probe".to_string(), "b".to_string()]);
    let [a, b] = nearest.witness.unwrap();
    assert!(
        (a[0] - 0.1).abs() < 1e-9 && (b[0] - 0.8).abs() < 1e-9,
        "{a:?} {b:?}"
    );
}
