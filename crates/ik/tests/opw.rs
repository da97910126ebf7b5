//! OPW detection and the analytic solver on the shared arms and loader6.

use loadplan_ik::opw::{self, OpwModel};
use loadplan_ik::{IkSolver, Solutions};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TestRng};
use std::f64::consts::PI;

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(urdf, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

fn assert_same_model(found: &OpwModel, published: &tk::OpwReference, label: &str) {
    let p = found.parameters;
    for (got, want, name) in [
        (p.a1, published.a1, "a1"),
        (p.a2, published.a2, "a2"),
        (p.b, published.b, "b"),
        (p.c1, published.c1, "c1"),
        (p.c2, published.c2, "c2"),
        (p.c3, published.c3, "c3"),
        (p.c4, published.c4, "c4"),
    ] {
        assert!(
            (got - want).abs() < 1e-9,
            "{label}: {name} = {got}, published {want}"
        );
    }
    for i in 0..6 {
        assert_eq!(
            found.sign_corrections[i], published.sign_corrections[i],
            "{label}: sign {i}"
        );
        assert!(
            wrap(found.offsets[i] - published.offsets[i]).abs() < 1e-9,
            "{label}: offset {i} = {}",
            found.offsets[i]
        );
    }
}

#[test]
fn the_six_opw_arms_are_found_with_their_published_parameters() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    for (name, published) in tk::opw_references(&dir) {
        let urdf = tk::shared_robot_list(&dir)
            .into_iter()
            .find(|r| r.name == name)
            .unwrap()
            .urdf;
        let robot = load(&urdf);
        let model = opw::detect(&robot).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_same_model(&model, &published, &name);
    }
}

#[test]
fn loader6_is_found_opw_with_its_documented_parameters() {
    let model = opw::detect(&load(&tk::loader6_urdf())).unwrap();
    assert_same_model(&model, &tk::loader6_opw(), "loader6");
}

#[test]
fn ur_arms_and_the_kr210_are_reported_not_opw_with_the_reason() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    for (name, reason) in [
        ("ur5", "axis 4 is not perpendicular to axis 3"),
        ("ur10", "axis 4 is not perpendicular to axis 3"),
        ("kuka_kr210l150", "off by"),
    ] {
        let urdf = tk::shared_robot_list(&dir)
            .into_iter()
            .find(|r| r.name == name)
            .unwrap()
            .urdf;
        let e = opw::detect(&load(&urdf)).unwrap_err();
        assert!(e.contains(reason), "{name}: {e}");
    }
}

/// Random joint vectors within the limits (joint ranges wider than a turn clipped to
/// +-pi) and the poses they reach.
fn reachable_poses(
    robot: &Robot,
    n: usize,
    seed: u64,
) -> Vec<(Vec<f64>, loadplan_robot::Isometry)> {
    let mut rng = TestRng::new(seed);
    let mut ws = robot.workspace();
    (0..n)
        .map(|_| {
            let q: Vec<f64> = robot
                .active_joints()
                .map(|j| rng.range(j.limits.lower.max(-PI), j.limits.upper.min(PI)))
                .collect();
            robot.forward(&q, &mut ws);
            (q.clone(), robot.tip_pose(&ws))
        })
        .collect()
}

fn opw_arms() -> Vec<std::path::PathBuf> {
    let mut urdfs = vec![tk::loader6_urdf()];
    if let Some(dir) = tk::shared_robots() {
        for name in tk::opw_references(&dir).keys() {
            urdfs.push(
                tk::shared_robot_list(&dir)
                    .into_iter()
                    .find(|r| &r.name == name)
                    .unwrap()
                    .urdf,
            );
        }
    }
    urdfs
}

#[test]
fn every_opw_solution_reproduces_the_pose_and_the_original_is_among_them() {
    for urdf in opw_arms() {
        let robot = load(&urdf);
        let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
        let mut ws = robot.workspace();
        let mut found = Solutions::new(6);
        for (q, target) in reachable_poses(&robot, 300, 17) {
            solver.solve(&target, None, &mut found);
            assert!(
                !found.is_empty(),
                "{}: no solution for {q:?}",
                urdf.display()
            );
            for s in found.iter() {
                assert!(
                    robot.within_limits(s, 1e-12),
                    "{}: {s:?} outside the limits",
                    urdf.display()
                );
                robot.forward(s, &mut ws);
                let reached = robot.tip_pose(&ws);
                let dp = (reached.translation.vector - target.translation.vector).norm();
                let dr = reached.rotation.angle_to(&target.rotation);
                assert!(
                    dp < 1e-9 && dr < 1e-9,
                    "{}: {dp} m, {dr} rad",
                    urdf.display()
                );
            }
            let original = found
                .iter()
                .any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7));
            assert!(
                original,
                "{}: {q:?} not among {} solutions",
                urdf.display(),
                found.len()
            );
        }
    }
}

/// The OPW arms with their published parameters (loader6's documented ones).
fn opw_arms_with_references() -> Vec<(std::path::PathBuf, tk::OpwReference)> {
    let mut arms = vec![(tk::loader6_urdf(), tk::loader6_opw())];
    if let Some(dir) = tk::shared_robots() {
        for (name, reference) in tk::opw_references(&dir) {
            let urdf = tk::shared_robot_list(&dir)
                .into_iter()
                .find(|r| r.name == name)
                .unwrap()
                .urdf;
            arms.push((urdf, reference));
        }
    }
    arms
}

/// The tool pose at `q` by the published closed-form formula (independent of the model).
fn closed_form_pose(reference: &tk::OpwReference, q: &[f64]) -> loadplan_robot::Isometry {
    use loadplan_robot::nalgebra as na;
    let (p, r) = tk::opw_forward(reference, &[q[0], q[1], q[2], q[3], q[4], q[5]]);
    let rotation = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_row_slice(&r.concat()));
    loadplan_robot::Isometry::from_parts(
        na::Translation3::new(p[0], p[1], p[2]),
        na::UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

#[test]
fn poses_at_a_joint_limit_and_at_or_near_the_wrist_singularity_are_all_solved() {
    use tk::chains::{self, PoseKind};
    for (urdf, reference) in opw_arms_with_references() {
        let robot = load(&urdf);
        let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut found = Solutions::new(6);
        let hard = chains::ik_configurations(&limits, &[4], 3000, 31)
            .into_iter()
            .filter(|(_, kind)| *kind != PoseKind::Random);
        for (q, kind) in hard {
            let target = closed_form_pose(&reference, &q);
            solver.solve(&target, None, &mut found);
            assert!(
                !found.is_empty(),
                "{}: {kind:?} pose of {q:?} not solved",
                urdf.display()
            );
            for s in found.iter() {
                // Within the limits exactly: a value a rounding error outside is clamped.
                assert!(robot.within_limits(s, 0.0), "{}: {s:?}", urdf.display());
                let reached = closed_form_pose(&reference, s);
                let dp = (reached.translation.vector - target.translation.vector).norm();
                let dr = reached.rotation.angle_to(&target.rotation);
                assert!(
                    dp < 1e-9 && dr < 1e-9,
                    "{}: {kind:?}: {dp:.2e} m, {dr:.2e} rad",
                    urdf.display()
                );
            }
            if kind == PoseKind::AtLimit {
                assert!(
                    found
                        .iter()
                        .any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7)),
                    "{}: the configuration at its limit, {q:?}, is not among the solutions",
                    urdf.display()
                );
            }
        }
    }
}

/// loader6 at a configuration chosen by hand: the tip pose it reaches.
fn loader6_pose(q: [f64; 6]) -> (Robot, loadplan_robot::Isometry) {
    let robot = load(&tk::loader6_urdf());
    let mut ws = robot.workspace();
    robot.forward(&q, &mut ws);
    let pose = robot.tip_pose(&ws);
    (robot, pose)
}

#[test]
fn a_generic_loader6_pose_has_eight_solutions() {
    // Upper arm 29 degrees up, forearm folded up to nearly vertical: the wrist centre is
    // about 1 m out and 1.9 m up, where the arm reaches it from the front and, leaning
    // back over the top, from behind, elbow up and down, each with both wrist flips, all
    // within the limits. No joint has a second equivalent angle within its range
    // (|q4| and |q4 +- pi| stay below 2 pi - 3.5, q6 spans one turn).
    let (robot, target) = loader6_pose([0.4, 0.5, -0.97, 0.8, 0.9, 0.5]);
    let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
    let mut found = Solutions::new(6);
    solver.solve(&target, None, &mut found);
    assert_eq!(found.len(), 8, "{:?}", found.iter().collect::<Vec<_>>());
    let mut branches: Vec<_> = (0..8).map(|i| found.branch(i)).collect();
    branches.sort_by_key(|b| (b.shoulder, b.elbow, b.wrist));
    branches.dedup();
    assert_eq!(branches.len(), 8, "eight distinct branches");
}

#[test]
fn at_the_wrist_singularity_q4_takes_the_seed_and_the_flips_coincide() {
    // q5 = 0: only q4 + q6 is determined.
    let (robot, target) = loader6_pose([0.4, 1.2, 1.5, 0.6, 0.0, 0.3]);
    let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
    let mut found = Solutions::new(6);
    solver.solve(&target, None, &mut found);
    // The other arm configurations see the tool at another wrist angle; the one that
    // reaches the pose with the given arm is singular.
    let singular: Vec<&[f64]> = found.iter().filter(|s| s[4].abs() < 1e-9).collect();
    assert_eq!(
        singular.len(),
        1,
        "the two wrist flips coincide: {singular:?}"
    );
    assert!(
        singular[0][3].abs() < 1e-12,
        "without a seed q4 is the zero configuration's: {:?}",
        singular[0]
    );
    assert!(
        (singular[0][3] + singular[0][5] - 0.9).abs() < 1e-9,
        "q4 + q6 is determined"
    );
    let seed = [0.4, 1.2, 1.5, 0.6, 0.0, 0.3];
    solver.solve(&target, Some(&seed), &mut found);
    let nearest = found.get(found.nearest(&seed, None).unwrap());
    for (a, b) in nearest.iter().zip(seed) {
        assert!(
            (a - b).abs() < 1e-9,
            "with the seed, the seed itself: {nearest:?}"
        );
    }
}

#[test]
fn at_the_shoulder_singularity_q1_is_zero_or_pi() {
    // Wrist centre on axis 1: a1 + c2 sin(q2) + k sin(q2 + q3 + psi3) = 0 in OPW angles.
    let p = tk::loader6_opw();
    let k = p.a2.hypot(p.c3);
    let psi3 = p.a2.atan2(p.c3);
    let q2 = 0.2_f64; // OPW: tilted forward
    let q23 = (-(p.a1 + p.c2 * q2.sin()) / k).asin() - psi3;
    // URDF: joint_2 = pi/2 - q2, joint_3 = q3.
    let q = [
        0.7,
        std::f64::consts::FRAC_PI_2 - q2,
        q23 - q2,
        0.4,
        0.9,
        0.1,
    ];
    let (robot, target) = loader6_pose(q);
    let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
    let mut found = Solutions::new(6);
    solver.solve(&target, None, &mut found);
    assert!(!found.is_empty());
    for s in found.iter() {
        assert!(
            wrap(s[0]).abs() < 1e-9 || (wrap(s[0]).abs() - PI).abs() < 1e-9,
            "q1 = {}",
            s[0]
        );
    }
}

#[test]
fn an_unreachable_pose_has_no_solution() {
    let (robot, mut target) = loader6_pose([0.0; 6]);
    target.translation.vector.x += 5.0;
    let solver = opw::OpwSolver::new(&robot, opw::detect(&robot).unwrap());
    let mut found = Solutions::new(6);
    solver.solve(&target, None, &mut found);
    assert!(found.is_empty());
}
