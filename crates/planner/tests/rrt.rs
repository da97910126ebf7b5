//! RRT-Connect with goal sets, on the rod robot (one revolute joint, a ball 1 m out):
//! a plate at 1 rad blocks every path from 0 to 2 rad within the joint's limits.

use loadplan_collision::{CollisionWorld, Scene, SegmentOptions, SegmentResult};
use loadplan_planner::Task;
use loadplan_planner::rrt::{self, RrtOptions};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};

/// The robot `urdf` and the scene `scene` (TOML), written to `dir` and loaded.
fn load_in(dir: &TempDir, urdf: &str, scene: &str) -> (Robot, Scene) {
    let robot = Robot::load(&dir.write("rod.urdf", urdf), &LoadOptions::default()).unwrap();
    (robot, Scene::load(&dir.write("scene.toml", scene)).unwrap())
}

#[test]
fn the_search_ends_at_whichever_goal_of_the_set_it_reaches() {
    let dir = TempDir::new("rrt-goals");
    let a = 1.0_f64;
    let (robot, scene) = load_in(&dir, tk::ROD_URDF, &tk::rod_plate_scene(a, 0.01));
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    let bounds: (&[f64], &[f64]) = (&[-3.2], &[3.2]);
    let start = vec![vec![0.0]];
    let options = RrtOptions::default();
    // The straight segment is blocked where it crosses the plate, at its middle.
    match world.segment_clear(&[0.0], &[2.0], &SegmentOptions::default(), &mut ws) {
        SegmentResult::Blocked { s, .. } => assert!((s - 0.5).abs() < 0.006, "{s}"),
        other => panic!("{other:?}"),
    }
    // 2 rad alone cannot be reached: the plate is in the way on one side, the joint
    // limit on the other.
    let (none, stats) = rrt::connect(&world, &start, &[vec![2.0]], bounds, &options, &mut ws);
    assert!(none.is_none());
    assert_eq!(stats.samples, options.samples);
    // Once extensions toward the plate fail, the nodes there get a finite domain: the
    // samples beyond it (on the goal's side, for the start tree's nodes) cost no edge.
    assert!(stats.outside_domain > 0, "{stats:?}");
    // With -1.5 rad in the set the search ends there, second of the set.
    let goals = [vec![2.0], vec![-1.5]];
    let (found, _) = rrt::connect(&world, &start, &goals, bounds, &options, &mut ws);
    let found = found.expect("-1.5 rad is reachable");
    assert_eq!((found.start, found.goal), (0, 1));
    assert_eq!(found.path.first(), Some(&start[0]));
    assert_eq!(found.path.last(), Some(&goals[1]));
    // Every edge is certified clear, and none passes the plate's angle.
    for w in found.path.windows(2) {
        assert!(
            world
                .segment_clear(&w[0], &w[1], &SegmentOptions::default(), &mut ws)
                .is_clear()
        );
        assert!(w[0][0] < a && w[1][0] < a);
    }
}

/// A search whose trees gain no node in [`rrt::STALL_SAMPLES`] samples starts again from
/// its roots, as often as its budget allows: the rod robot's start and goal inside two
/// plates (at 0 and 2 rad), so that every edge is blocked and no node is ever added; 12,000
/// samples restart after the 5,000th and the 10,000th.
#[test]
fn a_search_that_adds_no_node_starts_again_from_its_roots() {
    let dir = TempDir::new("rrt-restarts");
    let plates = format!(
        "{}{}",
        tk::rod_plate_scene(0.0, 0.01),
        tk::rod_plate_scene(2.0, 0.01).replace("\"plate\"", "\"plate2\"")
    );
    let (robot, scene) = load_in(&dir, tk::ROD_URDF, &plates);
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    let options = RrtOptions {
        samples: 12_000,
        ..RrtOptions::default()
    };
    let bounds: (&[f64], &[f64]) = (&[-3.2], &[3.2]);
    let (none, stats) = rrt::connect(
        &world,
        &[vec![0.0]],
        &[vec![2.0]],
        bounds,
        &options,
        &mut ws,
    );
    assert!(none.is_none());
    assert_eq!(
        (stats.samples, stats.restarts, stats.nodes),
        (12_000, 2, 2),
        "{stats:?}"
    );
}

/// A joint whose whole range lies past pi: the rod robot's joint limited to [3.3, 6.2]
/// rad, with a slide that lifts the ball by up to 0.3 m. A plate at 4.7 rad stands in
/// the way at the ball's height, so the plan from 3.5 to 6.0 rad must search, and only
/// over the range past pi, lifting the ball over the plate.
/// The rod robot on a slide, `turn` limited to [3.3, 6.2] rad (a range past pi).
fn lifted_rod() -> String {
    tk::lifted_rod_urdf([3.3, 6.2], "")
}

#[test]
fn repair_searches_a_joint_range_that_lies_past_pi() {
    let dir = TempDir::new("rrt-past-pi");
    dir.write("rod.urdf", lifted_rod());
    dir.write("plate.toml", tk::rod_plate_scene(4.7, 0.01));
    let task = "robot = \"rod.urdf\"\nscene = \"plate.toml\"\ntip = \"arm\"\n\n[[key]]\nname = \"start\"\njoints = [3.5, 0.0]\n\n[[key]]\nname = \"goal\"\njoints = [6.0, 0.0]\n";
    let task = Task::load(&dir.write("task.toml", task)).unwrap();
    let plan = loadplan_planner::plan(&task);
    let trajectory = plan
        .trajectory
        .unwrap_or_else(|| panic!("{:?}", plan.report.failure));
    assert!(
        plan.report
            .repair
            .iter()
            .any(|r| r.action.starts_with("RRT-Connect")),
        "{:?}",
        plan.report.repair
    );
    // Every instant within the range, and over the plate (0.1 m high, at z = 0) where
    // the ball passes its angle.
    let (start, end) = (trajectory.start(), trajectory.end());
    let mut passed = false;
    let mut q = [0.0; 2];
    for i in 0..=4000 {
        trajectory.position_into(start + (end - start) * i as f64 / 4000.0, &mut q);
        assert!((3.3 - 1e-9..=6.2 + 1e-9).contains(&q[0]), "{q:?}");
        if (q[0] - 4.7).abs() < 0.01 {
            passed = true;
            assert!(q[1] > 0.1, "{q:?}");
        }
    }
    assert!(passed);
}

/// Smoothing after shortcutting only shortens the path (its joint-space length), and
/// keeps every edge certified clear: the lifted rod over the plate at 4.7 rad, the same
/// search with and without it.
#[test]
fn smoothing_shortens_the_path_and_keeps_it_clear() {
    let dir = TempDir::new("rrt-smooth");
    let (robot, scene) = load_in(&dir, &lifted_rod(), &tk::rod_plate_scene(4.7, 0.01));
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    // Euclidean in joint space (pulling a waypoint toward its neighbours' middle
    // shortens its two edges in any norm).
    let length = |path: &[Vec<f64>]| -> f64 {
        path.windows(2)
            .map(|w| {
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum()
    };
    let (starts, goals) = (vec![vec![3.5, 0.0]], vec![vec![6.0, 0.0]]);
    let bounds: (&[f64], &[f64]) = (&[3.3, 0.0], &[6.2, 0.3]);
    let mut shorter = 0;
    for seed in 1..=8 {
        let plain = RrtOptions {
            smoothing: 0,
            seed,
            ..RrtOptions::default()
        };
        let smoothed = RrtOptions {
            smoothing: 5,
            ..plain.clone()
        };
        let (a, _) = rrt::connect(&world, &starts, &goals, bounds, &plain, &mut ws);
        let (b, _) = rrt::connect(&world, &starts, &goals, bounds, &smoothed, &mut ws);
        let (a, b) = (a.unwrap().path, b.unwrap().path);
        assert_eq!(a.len(), b.len());
        assert_eq!((a.first(), a.last()), (b.first(), b.last()));
        assert!(
            length(&b) <= length(&a) + 1e-12,
            "seed {seed}: {b:?} longer than {a:?}"
        );
        shorter += usize::from(length(&b) < length(&a) - 1e-3);
        for w in b.windows(2) {
            assert!(
                world
                    .segment_clear(&w[0], &w[1], &SegmentOptions::default(), &mut ws)
                    .is_clear(),
                "seed {seed}: {w:?}"
            );
        }
    }
    assert!(shorter > 0, "smoothing never shortened a path");
}
