//! Signed distances at one configuration, against values worked out by hand.

use loadplan_collision::{CollisionWorld, DisabledPair, LinkBodies, Scene};
use loadplan_robot::{Isometry, LoadOptions, Robot, nalgebra as na};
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

/// Link bodies built for one robot serve the worlds of that robot and of its clones, and
/// a world of another robot builds its own: a box's face at x = 0.8 is 0.7 m from the
/// cube probe and 0.75 m from a ball probe of radius 0.05.
#[test]
fn link_bodies_serve_the_robot_they_were_built_for_and_no_other() {
    let dir = TempDir::new("d-links");
    let cube = probe_robot(&dir, CUBE);
    let links = LinkBodies::new(&cube);
    let ball = probe_robot(&dir, r#"<geometry><sphere radius="0.05"/></geometry>"#);
    let path = dir.write(
        "scene.toml",
        "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.4, 0.4, 0.4]\nxyz = [1.0, 0.0, 0.0]\n",
    );
    let scene = Scene::load(&path).unwrap();
    for (robot, expected) in [(&cube, 0.7), (&cube.clone(), 0.7), (&ball, 0.75)] {
        let world = CollisionWorld::with_links(robot, &links, &scene, &[], None).unwrap();
        let mut ws = world.workspace();
        let d = world.clearance(&[0.0], 10.0, &mut ws).min_clearance;
        assert!((d - expected).abs() < 1e-9, "{d} for {expected}");
    }
}

/// The link bodies keep the last world built with them and give it again (its sphere
/// model too, with the new scene's margin) for the same robot, scene and SRDF, and a
/// world of its own to a scene whose box moved, to another robot and to an SRDF that
/// allows the pair: the box's face at x = 0.8, then 1.0, is 0.7 m, then 0.9 m, from the
/// cube probe, as a world built anew measures it.
#[test]
fn link_bodies_give_their_last_world_again_only_to_what_it_was_built_from() {
    let dir = TempDir::new("d-kept");
    let cube = probe_robot(&dir, CUBE);
    let links = LinkBodies::new(&cube);
    let path = dir.write(
        "scene.toml",
        "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.4, 0.4, 0.4]\nxyz = [1.0, 0.0, 0.0]\n",
    );
    let scene = Scene::load(&path).unwrap();
    let clearance = |world: &CollisionWorld| {
        let mut ws = world.workspace();
        world.clearance(&[0.0], 10.0, &mut ws).min_clearance
    };
    let first = CollisionWorld::with_links(&cube, &links, &scene, &[], None).unwrap();
    let mut wider = scene.clone();
    wider.margin = 0.05;
    let copy = cube.clone();
    let again = CollisionWorld::with_links(&copy, &links, &wider, &[], None).unwrap();
    assert!(std::ptr::eq(first.sphere_model(), again.sphere_model()));
    assert_eq!((first.margin(), again.margin()), (0.0, 0.05));
    assert!((clearance(&again) - 0.7).abs() < 1e-9);
    let mut moved = scene.clone();
    moved.obstacles[0].geometry[0].origin.translation.x = 1.2;
    let world = CollisionWorld::with_links(&cube, &links, &moved, &[], None).unwrap();
    assert!(!std::ptr::eq(first.sphere_model(), world.sphere_model()));
    let fresh = CollisionWorld::new(&cube, &moved, &[], None).unwrap();
    assert!((clearance(&world) - 0.9).abs() < 1e-9);
    assert!((clearance(&fresh) - 0.9).abs() < 1e-9);
    // The last world built is the one kept: the first scene builds again.
    let back = CollisionWorld::with_links(&cube, &links, &scene, &[], None).unwrap();
    assert!(!std::ptr::eq(first.sphere_model(), back.sphere_model()));
    assert!((clearance(&back) - 0.7).abs() < 1e-9);
    // Another robot (with links of its own) and an SRDF that allows the pair.
    let ball = probe_robot(&dir, r#"<geometry><sphere radius="0.05"/></geometry>"#);
    let world = CollisionWorld::with_links(&ball, &links, &scene, &[], None).unwrap();
    assert!((clearance(&world) - 0.75).abs() < 1e-9);
    let kept = CollisionWorld::with_links(&cube, &links, &scene, &[], None).unwrap();
    let srdf = [DisabledPair {
        link1: "probe".into(),
        link2: "base".into(),
        reason: "Never".into(),
        line: 1,
    }];
    let world = CollisionWorld::with_links(&cube, &links, &scene, &srdf, None).unwrap();
    assert!(!std::ptr::eq(kept.sphere_model(), world.sphere_model()));
    assert!(
        world
            .allowed_pairs()
            .iter()
            .any(|p| p.reason == "srdf: Never")
    );
}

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
fn a_mesh_hull_overlapping_a_box_is_negative_by_the_penetration_depth() {
    let dir = TempDir::new("d-mesh-overlap");
    dir.write("cube.obj", loadplan_testkit::cube_obj(0.1));
    let robot = probe_robot(&dir, r#"<geometry><mesh filename="cube.obj"/></geometry>"#);
    let half = f64::from(0.1f32);
    // Faces overlap along x by (half + 0.1) - 0.15; turned a quarter, the same again.
    let overlapping = "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [0.2, 0.2, 0.2]\nxyz = [0.15, 0.0, 0.0]\n";
    for q in [0.0, std::f64::consts::FRAC_PI_2] {
        let d = distance(&dir, &robot, overlapping, q);
        assert!((d + (half + 0.1 - 0.15)).abs() < 1e-6, "at {q}: {d}");
    }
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

/// The corners of a box of half extents `h` at `pose`, and its 12 edges (corner indices).
fn box_corners(pose: &Isometry, h: [f64; 3]) -> Vec<na::Point3<f64>> {
    (0..8)
        .map(|c| {
            let s = |bit: usize, v: f64| if c & bit == 0 { -v } else { v };
            pose * na::Point3::new(s(1, h[0]), s(2, h[1]), s(4, h[2]))
        })
        .collect()
}

const BOX_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// Distance from `p` to the solid box of half extents `h` at `pose`.
fn point_box(p: &na::Point3<f64>, pose: &Isometry, h: [f64; 3]) -> f64 {
    let local = pose.inverse_transform_point(p);
    (0..3)
        .map(|i| (local[i].abs() - h[i]).max(0.0).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Distance between segments `p0 p1` and `q0 q1`, by minimizing over one parameter with
/// the other's optimum in closed form (golden-section search on the convex function).
fn segment_segment(
    p0: &na::Point3<f64>,
    p1: &na::Point3<f64>,
    q0: &na::Point3<f64>,
    q1: &na::Point3<f64>,
) -> f64 {
    let to_q = |x: na::Point3<f64>| {
        let d = q1 - q0;
        let t = ((x - q0).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (x - (q0 + d * t)).norm()
    };
    let f = |s: f64| to_q(p0 + (p1 - p0) * s);
    let (mut a, mut b) = (0.0, 1.0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) < f(d) { b = d } else { a = c }
    }
    f(0.5 * (a + b)).min(f(0.0)).min(f(1.0))
}

/// The distance between two disjoint boxes: the least of corner-to-box and edge-to-edge
/// distances (closest points of convex polytopes are a vertex and a face, or two edges).
fn box_box(pa: &Isometry, ha: [f64; 3], pb: &Isometry, hb: [f64; 3]) -> f64 {
    let (ca, cb) = (box_corners(pa, ha), box_corners(pb, hb));
    let corners = ca
        .iter()
        .map(|p| point_box(p, pb, hb))
        .chain(cb.iter().map(|p| point_box(p, pa, ha)));
    let edges = BOX_EDGES
        .iter()
        .flat_map(|&(i, j)| BOX_EDGES.iter().map(move |&(k, l)| (i, j, k, l)))
        .map(|(i, j, k, l)| segment_segment(&ca[i], &ca[j], &cb[k], &cb[l]));
    corners.chain(edges).fold(f64::INFINITY, f64::min)
}

/// The distance measured between a probe box (half extents `ha`, at `xyz_a`, `rpy_a`)
/// and an obstacle box, and the exact one.
fn box_pair(
    dir: &TempDir,
    a: ([f64; 3], [f64; 3], [f64; 3]),
    b: ([f64; 3], [f64; 3], [f64; 3]),
) -> (f64, f64) {
    let ((ha, xyz_a, rpy_a), (hb, xyz_b, rpy_b)) = (a, b);
    let robot = probe_robot(
        dir,
        &format!(
            r#"<origin xyz="{} {} {}" rpy="{} {} {}"/><geometry><box size="{} {} {}"/></geometry>"#,
            xyz_a[0],
            xyz_a[1],
            xyz_a[2],
            rpy_a[0],
            rpy_a[1],
            rpy_a[2],
            2.0 * ha[0],
            2.0 * ha[1],
            2.0 * ha[2]
        ),
    );
    let scene = format!(
        "[[obstacle]]\nname = \"b\"\ntype = \"box\"\nsize = [{}, {}, {}]\nxyz = [{}, {}, {}]\nrpy = [{}, {}, {}]\n",
        2.0 * hb[0],
        2.0 * hb[1],
        2.0 * hb[2],
        xyz_b[0],
        xyz_b[1],
        xyz_b[2],
        rpy_b[0],
        rpy_b[1],
        rpy_b[2]
    );
    let pose = |xyz: [f64; 3], r: [f64; 3]| {
        Isometry::from_parts(
            na::Translation3::new(xyz[0], xyz[1], xyz[2]),
            na::UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
        )
    };
    let exact = box_box(&pose(xyz_a, rpy_a), ha, &pose(xyz_b, rpy_b), hb);
    (distance(dir, &robot, &scene, 0.0), exact)
}

#[test]
fn box_to_box_in_general_orientations_equals_the_polytope_distance() {
    let dir = TempDir::new("d-box-general");
    // Found from Python: loader6's upper arm against a crate turned 45 degrees.
    let (measured, exact) = box_pair(
        &dir,
        (
            [0.425, 0.1, 0.1],
            [0.602982854309303, -0.4217068401537244, 0.4084416385544788],
            [0.0, 0.6045265697576301, -0.41516359725205065],
        ),
        (
            [0.2, 0.15, 0.25],
            [1.2, 0.3, 0.25],
            [0.0, 0.0, std::f64::consts::FRAC_PI_4],
        ),
    );
    assert!(
        (measured - exact).abs() < 1e-9,
        "measured {measured}, exact {exact}"
    );
    let mut rng = loadplan_testkit::TestRng::new(17);
    for case in 0..40 {
        let ha = [
            rng.range(0.05, 0.5),
            rng.range(0.05, 0.3),
            rng.range(0.05, 0.3),
        ];
        let hb = [
            rng.range(0.05, 0.3),
            rng.range(0.05, 0.3),
            rng.range(0.05, 0.4),
        ];
        let rpy_a = [
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        ];
        let rpy_b = [
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        ];
        let xyz_b = [
            rng.range(0.6, 1.6),
            rng.range(-0.8, 0.8),
            rng.range(-0.8, 0.8),
        ];
        let (measured, exact) = box_pair(&dir, (ha, [0.0; 3], rpy_a), (hb, xyz_b, rpy_b));
        if exact < 1e-3 {
            continue; // overlapping (or touching): a depth, not a distance
        }
        assert!(
            (measured - exact).abs() < 1e-9,
            "case {case}: measured {measured}, exact {exact}"
        );
    }
}
