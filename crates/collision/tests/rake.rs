//! The search's edge check on spheres ([`CollisionWorld::edge_clear`]) against the exact
//! distances at dense samples of each edge, and against the exact segment check, on a
//! sphere-model arm among boxes, spheres, capsules and cylinders (and a cone, measured
//! by its box), and on loader6's meshes (proxy spheres).

use loadplan_collision::{CollisionWorld, Scene, SegmentOptions, SegmentResult};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};

/// Three revolute joints (z, then y, then y), every link's geometry spheres, as a
/// spherized URDF writes them; the last link's spheres can reach the base's.
const BALL_ARM: &str = r#"<robot name="ball arm">
  <link name="base"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.12"/></geometry></collision></link>
  <link name="turret"><collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.08"/></geometry></collision></link>
  <link name="upper">
    <collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0.35 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0.55 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="turret"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
  <joint name="j2" type="revolute"><parent link="turret"/><child link="upper"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="2" effort="0"/></joint>
  <joint name="j3" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.6 0 0"/><axis xyz="0 1 0"/><limit lower="-2.8" upper="2.8" velocity="2" effort="0"/></joint>
</robot>"#;

const SHAPES: &str = r#"margin = 0.01
[[obstacle]]
name = "crate"
type = "box"
size = [0.3, 0.4, 0.3]
xyz = [0.6, 0.3, 0.3]
rpy = [0.2, 0.0, 0.5]
[[obstacle]]
name = "globe"
type = "sphere"
radius = 0.12
xyz = [-0.4, 0.5, 0.7]
[[obstacle]]
name = "rail"
type = "capsule"
radius = 0.04
length = 0.8
xyz = [0.0, -0.6, 0.6]
rpy = [0.0, 1.3, 0.0]
[[obstacle]]
name = "post"
type = "cylinder"
radius = 0.06
length = 1.2
xyz = [-0.5, -0.3, 0.6]
"#;

const CONE: &str = "[[obstacle]]\nname = \"cone\"\ntype = \"cone\"\nradius = 0.15\nlength = 0.3\nxyz = [0.5, -0.4, 0.9]\n";

/// Random edges within the joint limits: each edge's verdict on spheres, checked against
/// the exact clearance at 400 instants along it and against the exact segment check.
/// Returns how many were clear and how many blocked.
fn compare(world: &CollisionWorld<'_>, edges: usize, seed: u64) -> (usize, usize) {
    let robot = world.robot();
    let mut rng = tk::TestRng::new(seed);
    let mut ws = world.workspace();
    let options = SegmentOptions::default();
    let (mut clear, mut blocked) = (0, 0);
    let random = |rng: &mut tk::TestRng| -> Vec<f64> {
        robot
            .active_joints()
            .map(|j| rng.range(j.limits.lower, j.limits.upper))
            .collect()
    };
    for _ in 0..edges {
        let a = random(&mut rng);
        // Short and long edges alike.
        let far = random(&mut rng);
        let f = rng.range(0.05, 1.0);
        let b: Vec<f64> = a.iter().zip(&far).map(|(x, y)| x + f * (y - x)).collect();
        let at = |s: f64| -> Vec<f64> { a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect() };
        let verdict = world.edge_clear(&a, &b, &options, &mut ws);
        let exact = world.segment_clear(&a, &b, &options, &mut ws);
        match verdict {
            SegmentResult::Clear => {
                clear += 1;
                for i in 0..=400 {
                    let c = world.clearance(&at(i as f64 / 400.0), 1.0, &mut ws);
                    assert!(
                        c.min_clearance > world.margin() - 1e-9,
                        "proven clear, but {} at s = {}: {a:?} -> {b:?}",
                        c.min_clearance,
                        i as f64 / 400.0
                    );
                }
                assert!(
                    !matches!(exact, SegmentResult::Blocked { .. }),
                    "clear on spheres, blocked exactly: {a:?} -> {b:?}"
                );
            }
            SegmentResult::Blocked { s, .. } => {
                blocked += 1;
                let c = world.clearance(&at(s), 1.0, &mut ws);
                assert!(
                    c.min_clearance <= world.margin() + options.tolerance + 1e-9,
                    "blocked at s = {s} with {} of clearance: {a:?} -> {b:?}",
                    c.min_clearance
                );
                assert!(
                    !exact.is_clear(),
                    "blocked on spheres, clear exactly: {a:?} -> {b:?}"
                );
            }
            SegmentResult::Unproven => {}
        }
    }
    (clear, blocked)
}

#[test]
fn sphere_model_edges_agree_with_dense_exact_distances() {
    let dir = TempDir::new("rake-balls");
    let robot = Robot::load(&dir.write("arm.urdf", BALL_ARM), &LoadOptions::default()).unwrap();
    let exact_scene = Scene::load(&dir.write("shapes.toml", SHAPES)).unwrap();
    let world = CollisionWorld::new(&robot, &exact_scene, &[], None).unwrap();
    assert!(world.sphere_model().exact());
    assert_eq!(world.sphere_model().sphere_count(), 8);
    let (clear, blocked) = compare(&world, 300, 3);
    assert!(
        clear > 30 && blocked > 30,
        "{clear} clear, {blocked} blocked"
    );
    // A cone is measured by its box: no longer exact, and a blocked edge is decided by
    // the exact check.
    let coned = Scene::load(&dir.write("cone.toml", format!("{SHAPES}{CONE}"))).unwrap();
    let world = CollisionWorld::new(&robot, &coned, &[], None).unwrap();
    assert!(!world.sphere_model().exact());
    let (clear, blocked) = compare(&world, 300, 4);
    assert!(
        clear > 30 && blocked > 30,
        "{clear} clear, {blocked} blocked"
    );
}

#[test]
fn mesh_robot_edges_agree_with_dense_exact_distances() {
    let robot = Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap();
    let scene = Scene::load(&tk::workspace_root().join("scenes/loading_cell.toml")).unwrap();
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    assert!(!world.sphere_model().exact());
    let (clear, blocked) = compare(&world, 120, 5);
    assert!(
        clear > 10 && blocked > 10,
        "{clear} clear, {blocked} blocked"
    );
}
