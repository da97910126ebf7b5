//! Property: wherever the certified check (of a trajectory, or of one straight segment)
//! says clear, sampling so dense that no point moves more than 0.1 mm between samples
//! finds no collision either; and the yes/no test of one configuration agrees with its
//! clearance.

use loadplan_collision::{CheckOptions, CollisionWorld, Scene, SegmentOptions, SegmentResult};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};
use loadplan_trajectory::{EndConditions, KeyPoints, Method, Trajectory, fit};
use proptest::prelude::*;

/// loader6, and the IRB 2400 (convex hulls of its meshes) with its SRDF's disabled pairs.
fn arms() -> Vec<(Robot, Vec<loadplan_collision::DisabledPair>)> {
    let mut arms = vec![(
        Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap(),
        Vec::new(),
    )];
    if let Some(dir) = tk::shared_robots() {
        let urdf = dir.join("abb_irb2400/abb_irb2400.urdf");
        let srdf =
            loadplan_collision::read_disabled_pairs(&dir.join("abb_irb2400/abb_irb2400.srdf"))
                .unwrap();
        arms.push((Robot::load(&urdf, &LoadOptions::default()).unwrap(), srdf));
    }
    arms
}

#[derive(Debug, Clone)]
struct Case {
    /// Three joint vectors as fractions of each joint's range around its middle.
    keys: Vec<Vec<f64>>,
    /// Boxes: centre (cylindrical r, angle, z) and half sizes.
    boxes: Vec<[f64; 6]>,
}

/// The case's boxes as a scene (after `head`).
fn scene_of(c: &Case, dir: &TempDir, head: &str) -> Scene {
    let mut text = head.to_string();
    for (i, b) in c.boxes.iter().enumerate() {
        text.push_str(&format!(
            "[[obstacle]]\nname = \"box{i}\"\ntype = \"box\"\nsize = [{}, {}, {}]\nxyz = [{}, {}, {}]\nrpy = [0.0, 0.0, {}]\n",
            2.0 * b[3], 2.0 * b[4], 2.0 * b[5], b[0] * b[1].cos(), b[0] * b[1].sin(), b[2], b[1]
        ));
    }
    Scene::load(&dir.write("scene.toml", &text)).unwrap()
}

/// The case's keys as joint vectors of `robot`.
fn configurations(robot: &Robot, c: &Case) -> Vec<Vec<f64>> {
    c.keys
        .iter()
        .map(|k| {
            robot
                .active_joints()
                .zip(k)
                .map(|(j, f)| {
                    let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
                    0.5 * (lo + hi) + f * (hi - lo)
                })
                .collect()
        })
        .collect()
}

/// The cubic B-spline through the case's keys at 0, 0.6 and 1.2 s.
fn motion(robot: &Robot, c: &Case) -> Trajectory {
    let key = KeyPoints::new(vec![0.0, 0.6, 1.2], &configurations(robot, c)).unwrap();
    let names = robot
        .active_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    fit(&key, Method::BSpline, &EndConditions::default(), names).unwrap()
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(prop::collection::vec(-0.35f64..0.35, 6), 3),
        prop::collection::vec(
            (
                0.5f64..1.6,
                -3.1f64..3.1,
                0.0f64..2.0,
                0.02f64..0.2,
                0.02f64..0.2,
                0.02f64..0.3,
            ),
            2..7,
        ),
    )
        .prop_map(|(keys, boxes)| Case {
            keys,
            boxes: boxes
                .into_iter()
                .map(|(r, a, z, x, y, h)| [r, a, z, x, y, h])
                .collect(),
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn certified_clear_is_never_contradicted_by_dense_sampling(c in case()) {
        let dir = TempDir::new("never-misses");
        let scene = scene_of(&c, &dir, "");
        for (robot, srdf) in arms() {
            let world = CollisionWorld::new(&robot, &scene, &srdf, None).unwrap();
            let q = motion(&robot, &c);
            let mut ws = world.workspace();
            let certified = world.check(&q, &CheckOptions::default(), &mut ws);
            if certified.clear {
                let step = 1e-4 / world.max_point_speed(&q);
                let dense = world.check_sampled(&q, step, &mut ws);
                prop_assert!(dense.clear, "{}: certified clear, dense sampling finds {:?}", robot.name(), dense.collisions.first());
                prop_assert!(certified.min_clearance <= certified.min_measured + 1e-12);
                // The certificate bounds every clearance along the motion from below.
                prop_assert!(
                    certified.min_clearance <= dense.min_measured + 1e-12,
                    "{}: certified {} above a sampled {}", robot.name(), certified.min_clearance, dense.min_measured
                );
            }
        }
    }

    /// The yes/no test of one configuration answers as the clearance does, at the keys
    /// and along the motion between them (some clear, some not).
    #[test]
    fn the_clear_test_agrees_with_the_clearance(c in case()) {
        let dir = TempDir::new("is-clear");
        let scene = scene_of(&c, &dir, "");
        for (robot, srdf) in arms() {
            let world = CollisionWorld::new(&robot, &scene, &srdf, None).unwrap();
            let q = motion(&robot, &c);
            let mut ws = world.workspace();
            let mut at = vec![0.0; robot.dof()];
            for k in 0..=24 {
                q.position_into(0.05 * k as f64, &mut at);
                let clearance = world.clearance(&at, 0.0, &mut ws);
                prop_assert_eq!(world.is_clear(&at, &mut ws), clearance.clear, "{} at {:?}: {:?}", robot.name(), at, clearance.nearest);
            }
        }
    }
}

proptest! {
    // Fewer cases: the dense sampling of a whole segment is the costly part.
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn a_clear_segment_is_never_contradicted_by_dense_sampling(c in case()) {
        let dir = TempDir::new("segment-never-misses");
        let scene = scene_of(&c, &dir, "margin = 0.01\n");
        for (robot, srdf) in arms() {
            let world = CollisionWorld::new(&robot, &scene, &srdf, None).unwrap();
            let points = configurations(&robot, &c);
            let (a, b) = (&points[0], &points[1]);
            let names = robot.active_joint_names().iter().map(|s| s.to_string()).collect();
            // The same segment as a trajectory of straight pieces, for the other checks.
            let line = Trajectory::from_samples(names, &[0.0, 1.0], &[a.clone(), b.clone()]).unwrap();
            let mut ws = world.workspace();
            let segment = world.segment_clear(a, b, &SegmentOptions::default(), &mut ws);
            let dense = world.check_sampled(&line, 1e-4 / world.max_point_speed(&line), &mut ws);
            let certified = world.check(&line, &CheckOptions::default(), &mut ws);
            match segment {
                SegmentResult::Clear => prop_assert!(dense.clear, "{}: segment clear, dense sampling finds {:?}", robot.name(), dense.collisions.first()),
                SegmentResult::Blocked { s, pair } => {
                    let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect();
                    let report = world.clearance(&q, f64::INFINITY, &mut ws);
                    let d = report.min_clearance;
                    prop_assert!(d <= world.margin() + 1e-5, "{}: blocked at s = {s}, where the clearance is {d}", robot.name());
                    // The pair named is one within the margin there.
                    let named = world.pair_names(pair);
                    let pair_d = report.close_pairs.iter().find(|p| p.pair == named).map(|p| p.distance);
                    prop_assert!(pair_d.is_some_and(|d| d <= world.margin() + 1e-5), "{}: {named:?} at {pair_d:?}", robot.name());
                }
                SegmentResult::Unproven => {}
            }
            // The trajectory check, a second algorithm, agrees wherever it has room.
            if certified.clear && certified.min_clearance > world.margin() + 1e-3 {
                prop_assert_eq!(segment, SegmentResult::Clear, "{}", robot.name());
            }
            if !dense.clear {
                prop_assert!(!segment.is_clear());
            }
        }
    }
}
