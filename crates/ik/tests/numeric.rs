//! The numeric solver and the k baseline on arms that are not OPW, and on loader6.

use loadplan_ik::numeric::{NumericOptions, NumericSolver};
use loadplan_ik::{IkSolver, Solutions, kbaseline::KSolver};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TestRng};
use std::f64::consts::PI;

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(urdf, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn reachable(robot: &Robot, rng: &mut TestRng) -> (Vec<f64>, loadplan_robot::Isometry) {
    let q: Vec<f64> = robot
        .active_joints()
        .map(|j| rng.range(j.limits.lower.max(-PI), j.limits.upper.min(PI)))
        .collect();
    let mut ws = robot.workspace();
    robot.forward(&q, &mut ws);
    (q, robot.tip_pose(&ws))
}

fn arms() -> Vec<std::path::PathBuf> {
    let mut urdfs = vec![tk::loader6_urdf()];
    if let Some(dir) = tk::shared_robots() {
        for name in ["ur5", "ur10", "kuka_kr210l150"] {
            urdfs.push(
                tk::shared_robot_list(&dir)
                    .into_iter()
                    .find(|r| r.name == name)
                    .unwrap()
                    .urdf,
            );
        }
    }
    urdfs
}

#[test]
fn numeric_solutions_reproduce_the_pose_within_tolerance_from_random_starts() {
    for urdf in arms() {
        let robot = load(&urdf);
        let solver = NumericSolver::new(&robot, NumericOptions::default());
        let mut rng = TestRng::new(5);
        let mut ws = robot.workspace();
        let mut found = Solutions::new(robot.dof());
        let mut solved = 0;
        let poses = 200;
        for _ in 0..poses {
            let (_, target) = reachable(&robot, &mut rng);
            solver.solve(&target, None, &mut found);
            if found.is_empty() {
                continue;
            }
            solved += 1;
            for s in found.iter() {
                assert!(robot.within_limits(s, 0.0));
                // Without a seed each revolute angle is the one of its turn-apart copies
                // within the limits that lies nearest 0.
                for (joint, &v) in robot.active_joints().zip(s) {
                    for copy in [v - 2.0 * PI, v + 2.0 * PI] {
                        assert!(
                            !(joint.kind.is_rotational()
                                && joint.limits.contains(copy, 0.0)
                                && copy.abs() < v.abs()),
                            "{}: joint {} at {v} rad, {copy} rad is nearer 0",
                            urdf.display(),
                            joint.name
                        );
                    }
                }
                robot.forward(s, &mut ws);
                let reached = robot.tip_pose(&ws);
                assert!((reached.translation.vector - target.translation.vector).norm() <= 1e-6);
                assert!(reached.rotation.angle_to(&target.rotation) <= 1e-6);
            }
        }
        assert!(
            solved >= poses - 1,
            "{}: {solved} of {poses} solved",
            urdf.display()
        );
    }
}

#[test]
fn with_a_seed_the_solution_nearest_it_is_found() {
    for urdf in arms() {
        let robot = load(&urdf);
        let solver = NumericSolver::new(&robot, NumericOptions::default());
        let mut rng = TestRng::new(9);
        let mut found = Solutions::new(robot.dof());
        for _ in 0..50 {
            let (q, target) = reachable(&robot, &mut rng);
            let seed: Vec<f64> = q.iter().map(|v| v + rng.range(-0.05, 0.05)).collect();
            solver.solve(&target, Some(&seed), &mut found);
            assert_eq!(found.len(), 1);
            // The solution near the seed, not another branch (near a singularity the pose
            // tolerance leaves a few milliradians of play along the singular direction).
            let distance = found
                .get(0)
                .iter()
                .zip(&q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                distance < 0.02,
                "{}: {distance} rad from the configuration near the seed",
                urdf.display()
            );
        }
    }
}

#[test]
fn all_mode_finds_several_distinct_solutions() {
    let robot = load(&tk::loader6_urdf());
    let options = NumericOptions {
        all: true,
        budget: std::time::Duration::from_millis(30),
        ..NumericOptions::default()
    };
    let solver = NumericSolver::new(&robot, options);
    let mut ws = robot.workspace();
    robot.forward(&[0.4, 0.5, -0.97, 0.8, 0.9, 0.5], &mut ws);
    let mut found = Solutions::new(6);
    solver.solve(&robot.tip_pose(&ws), None, &mut found);
    // The analytic solver finds eight for this pose; random restarts find most of them.
    assert!(found.len() >= 4 && found.len() <= 8, "{}", found.len());
}

#[test]
fn the_k_baseline_returns_only_verified_solutions() {
    let robot = load(&tk::loader6_urdf());
    let solver = KSolver::new(&robot).unwrap();
    let mut rng = TestRng::new(2);
    let mut found = Solutions::new(6);
    let mut ws = robot.workspace();
    let mut solved = 0;
    for _ in 0..40 {
        let (q, target) = reachable(&robot, &mut rng);
        let seed: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
        solver.solve(&target, Some(&seed), &mut found);
        for s in found.iter() {
            solved += 1;
            robot.forward(s, &mut ws);
            assert!(
                (robot.tip_pose(&ws).translation.vector - target.translation.vector).norm() <= 1e-6
            );
        }
    }
    assert!(
        solved > 20,
        "from a seed 0.05 rad away k converges most of the time: {solved} of 40"
    );
}
