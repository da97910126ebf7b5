//! The certified trajectory check against the sampled one, on cases built to tell them
//! apart.

use loadplan_collision::{CheckOptions, CollisionWorld, Scene};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};
use loadplan_trajectory::Trajectory;

/// A 1 m arm turning about z with a 5 mm-radius ball at its end.
fn rod(dir: &TempDir) -> Robot {
    let urdf = dir.write("rod.urdf", tk::ROD_URDF);
    Robot::load(&urdf, &LoadOptions::default()).unwrap()
}

fn scene(dir: &TempDir, text: &str) -> Scene {
    Scene::load(&dir.write("scene.toml", text)).unwrap()
}

/// The thin plate: 5 mm thick, standing across the ball's path at 1.01 rad. The ball
/// turns at 2 rad/s, so samples every 10 ms see it at 1.00 and 1.02 rad, 1 cm either side
/// of the plate's mid-plane and 2.5 mm clear of it; between them it passes through.
#[test]
fn a_thin_plate_missed_by_10ms_sampling_is_found_by_the_certified_check() {
    let dir = TempDir::new("plate");
    let robot = rod(&dir);
    let a = 1.01_f64;
    let scene = scene(&dir, &tk::rod_plate_scene(a, 0.005));
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let q = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![2.0]])
        .unwrap();
    let mut ws = world.workspace();
    let sampled = world.check_sampled(&q, 0.01, &mut ws);
    assert!(
        sampled.clear,
        "sampling at 10 ms misses the plate: {sampled:?}"
    );
    let certified = world.check(&q, &CheckOptions::default(), &mut ws);
    assert!(!certified.clear);
    let c = &certified.collisions[0];
    assert_eq!(c.pair, ["arm".to_string(), "plate".to_string()]);
    // The ball (radius 5 mm) meets the plate's near face (2.5 mm off the mid-plane) when
    // its centre is 7.5 mm before it: angle 1.01 - 0.0075 rad (to first order).
    let first_contact = (a - 0.0075) / 2.0;
    assert!((c.t_start - first_contact).abs() < 1e-3, "{}", c.t_start);
    assert!(c.t_end > 0.505 && c.t_end < 0.52, "{}", c.t_end);
    assert!(c.min_distance < 0.0);
    // Sampled finely enough, the baseline finds it too.
    assert!(!world.check_sampled(&q, 0.001, &mut ws).clear);
}

#[test]
fn a_clear_motion_gets_a_certified_lower_bound_close_to_the_true_minimum() {
    let dir = TempDir::new("bound");
    let robot = rod(&dir);
    // A post at distance 1.2 m from the axis: the ball passes 0.2 - 0.05 - 0.005 away.
    let scene = scene(
        &dir,
        "[[obstacle]]\nname = \"post\"\ntype = \"cylinder\"\nradius = 0.05\nlength = 1.0\nxyz = [0.0, 1.2, 0.0]\n",
    );
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let q = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![3.0]])
        .unwrap();
    let mut ws = world.workspace();
    let report = world.check(&q, &CheckOptions::default(), &mut ws);
    assert!(report.clear);
    let truth = 0.2 - 0.05 - 0.005;
    assert!(
        report.min_clearance <= truth + 1e-9,
        "a lower bound: {}",
        report.min_clearance
    );
    assert!(
        report.min_clearance >= truth - 1.1e-3,
        "within the bound tolerance: {}",
        report.min_clearance
    );
    assert!((report.min_measured - truth).abs() < 1e-3);
}

fn loader6() -> Robot {
    Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap()
}

#[test]
fn a_folded_wrist_is_a_self_collision() {
    let dir = TempDir::new("wrist");
    let robot = loader6();
    let world = CollisionWorld::new(&robot, &scene(&dir, ""), &[], None).unwrap();
    let mut ws = world.workspace();
    let folded = [0.0, 1.0, 1.0, 0.0, 2.2, 0.0];
    let report = world.clearance(&folded, 0.05, &mut ws);
    assert!(!report.clear);
    assert!(
        report
            .colliding
            .iter()
            .any(|c| c.pair == ["link_4".to_string(), "link_6".to_string()])
    );
    // Bending the wrist from straight to folded: the certified check finds where it starts.
    let q = Trajectory::from_samples(
        robot
            .active_joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        &[0.0, 2.0],
        &[vec![0.0, 1.0, 1.0, 0.0, 0.0, 0.0], folded.to_vec()],
    )
    .unwrap();
    let check = world.check(&q, &CheckOptions::default(), &mut ws);
    assert!(!check.clear && !check.start_in_collision);
    let first = &check.collisions[0];
    assert_eq!(first.pair, ["link_4".to_string(), "link_6".to_string()]);
    // At the start of the interval the wrist is at 2.2 * t / 2; there the pair is within
    // the tolerance of touching.
    let mut at = first.configuration.clone();
    at[4] = 2.2 * first.t_start / 2.0;
    assert!(world.clearance(&at, 0.0, &mut ws).min_clearance < 1e-4);
}

#[test]
fn the_carried_column_collides_where_the_bare_arm_does_not() {
    let dir = TempDir::new("column");
    let robot = loader6();
    // A wall 0.3 m below tool0 when the arm reaches forward with the tool pointing down.
    let q = [0.0, 0.6, 1.5, 0.0, 0.4707963267948966, 0.0];
    let mut ws = robot.workspace();
    robot.forward(&q, &mut ws);
    let tool = robot.tip_pose(&ws).translation.vector;
    let wall = format!(
        "[[obstacle]]\nname = \"table\"\ntype = \"box\"\nsize = [1.0, 1.0, 0.05]\nxyz = [{}, {}, {}]\n",
        tool.x,
        tool.y,
        tool.z - 0.3 - 0.025
    );
    let column = "[[attached]]\nname = \"column\"\nlink = \"gripper\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.6\nxyz = [0.0, 0.0, 0.36]\ntouch_links = [\"link_6\"]\n";
    let bare = scene(&dir, &wall);
    let carrying = scene(&dir, &format!("{wall}{column}"));
    for (scene, expect_clear) in [(bare, true), (carrying, false)] {
        let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
        let mut ws = world.workspace();
        let report = world.clearance(&q, 0.05, &mut ws);
        assert_eq!(report.clear, expect_clear, "{report:?}");
        if !expect_clear {
            assert!(
                report
                    .colliding
                    .iter()
                    .any(|c| c.pair == ["column".to_string(), "table".to_string()])
            );
        }
    }
}

#[test]
fn a_start_already_in_collision_is_reported_as_such() {
    let dir = TempDir::new("start");
    let robot = rod(&dir);
    let scene = scene(
        &dir,
        "[[obstacle]]\nname = \"block\"\ntype = \"box\"\nsize = [0.1, 0.1, 0.1]\nxyz = [1.0, 0.0, 0.0]\n",
    );
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let q = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![1.0]])
        .unwrap();
    let mut ws = world.workspace();
    let report = world.check(&q, &CheckOptions::default(), &mut ws);
    assert!(report.start_in_collision && !report.clear);
    assert_eq!(report.collisions[0].t_start, 0.0);
    assert!(
        report.collisions[0].t_end < 0.1,
        "the ball leaves the block after about 0.055 rad"
    );
}

#[test]
fn margin_counts_as_collision() {
    let dir = TempDir::new("margin");
    let robot = rod(&dir);
    // The ball passes 0.145 m from the post; a margin of 0.15 m is violated.
    let scene = scene(
        &dir,
        "margin = 0.15\n[[obstacle]]\nname = \"post\"\ntype = \"cylinder\"\nradius = 0.05\nlength = 1.0\nxyz = [0.0, 1.2, 0.0]\n",
    );
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let q = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![3.0]])
        .unwrap();
    let mut ws = world.workspace();
    let report = world.check(&q, &CheckOptions::default(), &mut ws);
    assert!(!report.clear);
    assert!((report.min_clearance - 0.145).abs() < 1e-3);
}

/// Two plates across the ball's path, at 0.5 and 1.5 rad: a check that stops at the
/// first collision names the pair of the world's order, or the one it is asked to check
/// first; both find a collision, a clear motion stays clear, and the full check lists
/// both whatever the order.
#[test]
fn pairs_checked_first_change_which_collision_is_named_not_whether() {
    let dir = TempDir::new("first");
    let robot = rod(&dir);
    let plate = |name: &str, a: f64| {
        format!(
            "[[obstacle]]\nname = \"{name}\"\ntype = \"box\"\nsize = [0.2, 0.005, 0.2]\nxyz = [{}, {}, 0.0]\nrpy = [0.0, 0.0, {a}]\n",
            a.cos(),
            a.sin()
        )
    };
    let scene = scene(&dir, &(plate("near", 0.5) + &plate("far", 1.5)));
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let mut ws = world.workspace();
    let q = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![2.0]])
        .unwrap();
    let named = |first: Vec<[String; 2]>, stop_at_first: bool, ws: &mut _| {
        let o = CheckOptions {
            stop_at_first,
            check_first: first,
            ..CheckOptions::default()
        };
        let report = world.check(&q, &o, ws);
        assert!(!report.clear);
        report
            .collisions
            .iter()
            .map(|c| c.pair[1].clone())
            .collect::<Vec<_>>()
    };
    let far = vec![["far".to_string(), "arm".to_string()]];
    assert_eq!(named(Vec::new(), true, &mut ws), ["near"]);
    assert_eq!(named(far.clone(), true, &mut ws), ["far"]);
    assert_eq!(named(far.clone(), false, &mut ws), ["near", "far"]);
    // Turning only to 0.3 rad meets neither plate.
    let short = Trajectory::from_samples(vec!["turn".into()], &[0.0, 1.0], &[vec![0.0], vec![0.3]])
        .unwrap();
    let o = CheckOptions {
        stop_at_first: true,
        check_first: far,
        ..CheckOptions::default()
    };
    let first = world.check(&short, &o, &mut ws);
    let plain = world.check(&short, &CheckOptions::default(), &mut ws);
    assert!(first.clear && plain.clear);
    assert!((first.min_clearance - plain.min_clearance).abs() < 1e-3);
}
