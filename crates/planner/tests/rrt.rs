//! RRT-Connect with goal sets, on the rod robot (one revolute joint, a ball 1 m out):
//! a plate at 1 rad blocks every path from 0 to 2 rad within the joint's limits.

use loadplan_collision::{CollisionWorld, Scene, SegmentOptions, SegmentResult};
use loadplan_planner::rrt::{self, RrtOptions};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};

#[test]
fn the_search_ends_at_whichever_goal_of_the_set_it_reaches() {
    let dir = TempDir::new("rrt-goals");
    let robot = Robot::load(
        &dir.write("rod.urdf", tk::ROD_URDF),
        &LoadOptions::default(),
    )
    .unwrap();
    let a = 1.0_f64;
    let scene = Scene::load(&dir.write("plate.toml", tk::rod_plate_scene(a, 0.01))).unwrap();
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
