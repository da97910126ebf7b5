//! The analytic solver for arms with three parallel axes (Universal Robots'): detection
//! on the shared UR arms and a test chain with turned frames, every solution checked by
//! forward kinematics, and completeness against the numeric solver.

use loadplan_ik::numeric::{NumericOptions, NumericSolver};
use loadplan_ik::ur::{self, UrSolver};
use loadplan_ik::{IkSolver, Solutions};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir, chains};
use std::f64::consts::{PI, TAU};

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(urdf, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// The joints a solution must share with the configuration `q` it was solved from:
/// exactly at the wrist singularity (joint 5 at 0 or a turn from it) joints 2, 3, 4 and 6
/// move together along a family of solutions (as nearly on the UR models, whose axes are
/// parallel to 3e-10 rad), and only joints 1 and 5 are fixed.
fn fixed_at(q: &[f64]) -> &'static [usize] {
    if wrap(q[4]) == 0.0 {
        &[0, 4]
    } else {
        &[0, 1, 2, 3, 4, 5]
    }
}

/// The test chain (written into `dir`) and, with `../shared/robots`, the UR5 and UR10.
fn arms(dir: &TempDir) -> Vec<std::path::PathBuf> {
    let chain = chains::parallel_axes6();
    let mut urdfs = vec![dir.write("parallel_axes6.urdf", chain.urdf())];
    if let Some(shared) = tk::shared_robots() {
        for name in ["ur5", "ur10"] {
            let arm = tk::shared_robot_list(&shared)
                .into_iter()
                .find(|r| r.name == name);
            urdfs.push(
                arm.unwrap_or_else(|| panic!("{name} in ../shared/robots"))
                    .urdf,
            );
        }
    }
    urdfs
}

#[test]
fn every_solution_reproduces_the_pose_and_the_original_is_among_them() {
    let dir = TempDir::new("ur-ik");
    for urdf in arms(&dir) {
        let robot = load(&urdf);
        let name = urdf.file_name().unwrap().to_string_lossy().to_string();
        let model = ur::detect(&robot).unwrap_or_else(|e| panic!("{name}: {e}"));
        let solver = UrSolver::new(&robot, model);
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut ws = robot.workspace();
        let mut found = Solutions::new(6);
        for (i, (q, _)) in chains::ik_configurations(&limits, &[4], 2000, 23)
            .iter()
            .enumerate()
        {
            robot.forward(q, &mut ws);
            let target = robot.tip_pose(&ws);
            // Without a seed too: at the wrist singularity joint 6 is then chosen where
            // the arm reaches.
            solver.solve(&target, None, &mut found);
            assert!(
                !found.is_empty(),
                "{name} pose {i}: no solution without a seed"
            );
            for s in found.iter() {
                let (dp, dr) = loadplan_ik::pose_error(&robot, &mut ws, s, &target);
                assert!(dp < 1e-9 && dr < 1e-9, "{name} pose {i}: {dp} m, {dr} rad");
            }
            solver.solve(&target, Some(q), &mut found);
            for s in found.iter() {
                assert!(
                    robot.within_limits(s, 1e-12),
                    "{name}: {s:?} outside the limits"
                );
                robot.forward(s, &mut ws);
                let reached = robot.tip_pose(&ws);
                let dp = (reached.translation.vector - target.translation.vector).norm();
                let dr = reached.rotation.angle_to(&target.rotation);
                assert!(dp < 1e-9 && dr < 1e-9, "{name} pose {i}: {dp} m, {dr} rad");
            }
            // Near a singularity (the wrist 1e-7 rad from it; a UR elbow folded at its
            // limit of pi) the angles are fixed only to about the square root of rounding.
            let fixed = fixed_at(q);
            let original = found
                .iter()
                .any(|s| fixed.iter().all(|&j| (s[j] - q[j]).abs() < 1e-6));
            assert!(
                original,
                "{name} pose {i}: {q:?} not among {} solutions",
                found.len()
            );
        }
    }
}

#[test]
fn every_numeric_solution_is_among_the_analytic_ones() {
    let dir = TempDir::new("ur-ik-numeric");
    for urdf in arms(&dir) {
        let robot = load(&urdf);
        let name = urdf.file_name().unwrap().to_string_lossy().to_string();
        let analytic = UrSolver::new(&robot, ur::detect(&robot).unwrap());
        let numeric = NumericSolver::new(
            &robot,
            NumericOptions {
                all: true,
                ..NumericOptions::default()
            },
        );
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut ws = robot.workspace();
        let (mut closed, mut searched) = (Solutions::new(6), Solutions::new(6));
        let mut distinct = 0;
        for (q, _) in chains::ik_configurations(&limits, &[], 12, 5) {
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            analytic.solve(&target, None, &mut closed);
            numeric.solve(&target, None, &mut searched);
            assert!(
                !searched.is_empty(),
                "{name}: the numeric solver found nothing"
            );
            // The numeric solver stops within 1e-6 m, so its joints can be 1e-4 rad off
            // near a singularity; distinct solutions are much further apart.
            for s in searched.iter() {
                assert!(
                    closed.contains_near(s, 1e-3),
                    "{name}: the numeric solution {s:?} is not among the {} analytic ones",
                    closed.len()
                );
            }
            let principal = |s: &[f64]| s.iter().map(|&a| wrap(a)).collect::<Vec<f64>>();
            let mut shapes: Vec<Vec<f64>> = Vec::new();
            for s in closed.iter() {
                let p = principal(s);
                if !shapes
                    .iter()
                    .any(|t| t.iter().zip(&p).all(|(a, b)| wrap(a - b).abs() < 1e-6))
                {
                    shapes.push(p);
                }
            }
            assert!(
                shapes.len() <= 8,
                "{name}: {} distinct shapes",
                shapes.len()
            );
            distinct += shapes.len();
        }
        // Random poses of a six-axis arm mostly have eight solutions; none is lost.
        assert!(distinct > 12 * 4, "{name}: {distinct} shapes over 12 poses");
    }
}

#[test]
fn opw_arms_an_offset_wrist_and_degenerate_parallel_axes_are_refused_with_the_reason() {
    let dir = TempDir::new("ur-ik-refused");
    // The test chain with axis 2 turned onto axis 1 (axes 3 and 4 follow it), and with
    // axis 3 moved onto axis 2: three parallel axes where the subproblems degenerate.
    let mut axis_1_along_2 = chains::parallel_axes6();
    axis_1_along_2.joints[1].rpy = [0.0, 0.0, 0.0];
    let mut axes_2_3_one = chains::parallel_axes6();
    axes_2_3_one.joints[2].xyz = [0.0, 0.0, -0.1];
    let mut urdfs = vec![
        (tk::loader6_urdf(), "axis 4 is not parallel to axis 2"),
        (
            dir.write("offset_wrist6.urdf", chains::offset_wrist6().urdf()),
            "axis 4 is not parallel to axis 2",
        ),
        (
            dir.write("panda.urdf", chains::panda().urdf()),
            "the chain has 7 active joints",
        ),
        (
            dir.write("axis_1_along_2.urdf", axis_1_along_2.urdf()),
            "axis 1 is parallel to axis 2",
        ),
        (
            dir.write("axes_2_3_one.urdf", axes_2_3_one.urdf()),
            "axes 2 and 3 coincide",
        ),
    ];
    if let Some(shared) = tk::shared_robots() {
        let arm = tk::shared_robot_list(&shared)
            .into_iter()
            .find(|r| r.name == "abb_irb2400");
        urdfs.push((arm.unwrap().urdf, "axis 4 is not parallel to axis 2"));
    }
    for (urdf, reason) in urdfs {
        let robot = load(&urdf);
        let error = ur::detect(&robot).expect_err("not three parallel axes");
        assert!(error.contains(reason), "{}: {error}", urdf.display());
    }
}

#[test]
fn every_model_of_universal_robots_xacro_description_is_found_and_solved() {
    let Some(robots) = tk::shared_robots() else {
        return;
    };
    let folder = robots.join("../xacro");
    let options = LoadOptions {
        package_paths: vec![folder.clone()],
        ..LoadOptions::default()
    };
    let names = [
        "ur3", "ur3e", "ur5", "ur5e", "ur10", "ur10e", "ur16e", "ur20", "ur30",
    ];
    for name in names {
        let urdf = folder.join(format!("expected/{name}.urdf"));
        let robot = Robot::load(&urdf, &options).unwrap_or_else(|e| panic!("{e}"));
        let solver = UrSolver::new(
            &robot,
            ur::detect(&robot).unwrap_or_else(|e| panic!("{name}: {e}")),
        );
        // Continuous joints (some models' wrist 3) drawn within two turns; their solutions
        // come in (-pi, pi], so the original is looked for a turn apart.
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower.max(-TAU), j.limits.upper.min(TAU)))
            .collect();
        let mut ws = robot.workspace();
        let mut found = Solutions::new(6);
        for (q, _) in chains::ik_configurations(&limits, &[], 50, 9) {
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            solver.solve(&target, None, &mut found);
            for s in found.iter() {
                let (dp, dr) = loadplan_ik::pose_error(&robot, &mut ws, s, &target);
                assert!(dp < 1e-9 && dr < 1e-9, "{name}: {dp} m, {dr} rad");
            }
            let fixed = fixed_at(&q);
            assert!(
                found
                    .iter()
                    .any(|s| fixed.iter().all(|&j| wrap(s[j] - q[j]).abs() < 1e-6)),
                "{name}: {q:?} not among {} solutions",
                found.len()
            );
        }
    }
}
