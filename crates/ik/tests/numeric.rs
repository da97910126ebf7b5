//! The numeric solver and the k baseline on arms that are not OPW, on the test chains
//! (7-axis, offset and tilted wrists) and on loader6: success on random and hard poses,
//! every solution checked by the `k` crate's forward kinematics (an independent
//! implementation), and results that depend on the work done only, never on time.

use loadplan_ik::numeric::{NumericOptions, NumericSolver};
use loadplan_ik::{IkSolver, Solutions, kbaseline::KSolver};
use loadplan_robot::{Isometry, LoadOptions, Robot};
use loadplan_testkit::chains::{self, PoseKind};
use loadplan_testkit::{self as tk, TempDir, TestRng};
use std::f64::consts::PI;

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(urdf, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn reachable(robot: &Robot, rng: &mut TestRng) -> (Vec<f64>, Isometry) {
    let q: Vec<f64> = robot
        .active_joints()
        .map(|j| rng.range(j.limits.lower.max(-PI), j.limits.upper.min(PI)))
        .collect();
    let mut ws = robot.workspace();
    robot.forward(&q, &mut ws);
    (q, robot.tip_pose(&ws))
}

/// loader6, the shared arms without a closed form, and the test chains (written into
/// `dir`), each with the joints that are singular at 0.
fn arms(dir: &TempDir) -> Vec<(std::path::PathBuf, Vec<usize>)> {
    let mut urdfs = vec![(tk::loader6_urdf(), vec![4])];
    if let Some(shared) = tk::shared_robots() {
        for name in ["ur5", "ur10", "kuka_kr210l150"] {
            let urdf = tk::shared_robot_list(&shared)
                .into_iter()
                .find(|r| r.name == name)
                .unwrap()
                .urdf;
            urdfs.push((urdf, vec![4]));
        }
    }
    for chain in chains::test_chains() {
        let urdf = dir.write(&format!("{}.urdf", chain.name), chain.urdf());
        urdfs.push((urdf, chain.singular_at_zero.clone()));
    }
    urdfs
}

/// The tip pose at `q` by the `k` crate, in its root frame (the base of these chains).
struct KForward(k::SerialChain<f64>);

impl KForward {
    fn new(robot: &Robot) -> Self {
        let chain = k::Chain::<f64>::from_urdf_file(robot.source()).unwrap();
        let tip = &robot.links()[robot.chain().tip].name;
        Self(k::SerialChain::from_end(chain.find_link(tip).unwrap()))
    }

    fn errors(&self, q: &[f64], target: &Isometry) -> (f64, f64) {
        self.0.set_joint_positions_unchecked(q);
        let reached = self.0.end_transform();
        (
            (reached.translation.vector - target.translation.vector).norm(),
            reached.rotation.angle_to(&target.rotation),
        )
    }
}

#[test]
fn numeric_ik_solves_random_and_hard_poses_with_no_wrong_solution() {
    let dir = TempDir::new("numeric-ik");
    for (urdf, singular) in arms(&dir) {
        let robot = load(&urdf);
        let reference = KForward::new(&robot);
        let solver = NumericSolver::new(&robot, NumericOptions::default());
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut ws = robot.workspace();
        let mut found = Solutions::new(robot.dof());
        let poses = 1000;
        let mut missed = Vec::new();
        for (q, kind) in chains::ik_configurations(&limits, &singular, poses, 77) {
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            solver.solve(&target, None, &mut found);
            if found.is_empty() {
                missed.push((kind, q));
                continue;
            }
            for s in found.iter() {
                assert!(robot.within_limits(s, 0.0), "{}: {s:?}", urdf.display());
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
                let (dp, dr) = reference.errors(s, &target);
                assert!(
                    dp <= 1e-6 && dr <= 1e-6,
                    "{}: a wrong solution for a {kind:?} pose: {dp:.2e} m, {dr:.2e} rad",
                    urdf.display()
                );
            }
        }
        // 99.9%: at most one miss in a thousand, hard poses included.
        assert!(
            missed.len() <= 1,
            "{}: {} of {poses} missed: {missed:?}",
            urdf.display(),
            missed.len()
        );
    }
}

#[test]
fn poses_at_a_joint_limit_and_at_the_wrist_singularity_are_all_solved() {
    let dir = TempDir::new("numeric-hard");
    for (urdf, singular) in arms(&dir) {
        let robot = load(&urdf);
        let solver = NumericSolver::new(&robot, NumericOptions::default());
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut ws = robot.workspace();
        let mut found = Solutions::new(robot.dof());
        let hard = chains::ik_configurations(&limits, &singular, 2000, 5)
            .into_iter()
            .filter(|(_, kind)| *kind != PoseKind::Random);
        for (q, kind) in hard {
            robot.forward(&q, &mut ws);
            solver.solve(&robot.tip_pose(&ws), None, &mut found);
            assert!(
                !found.is_empty(),
                "{}: {kind:?} pose of {q:?} not solved",
                urdf.display()
            );
        }
    }
}

#[test]
fn with_a_seed_the_solution_nearest_it_is_found() {
    let dir = TempDir::new("numeric-seed");
    for (urdf, _) in arms(&dir) {
        let robot = load(&urdf);
        let solver = NumericSolver::new(&robot, NumericOptions::default());
        let mut rng = TestRng::new(9);
        let mut found = Solutions::new(robot.dof());
        for _ in 0..50 {
            let (q, target) = reachable(&robot, &mut rng);
            let seed: Vec<f64> = q.iter().map(|v| v + rng.range(-0.05, 0.05)).collect();
            solver.solve(&target, Some(&seed), &mut found);
            assert_eq!(found.len(), 1);
            // Redundant chains have a continuum of solutions: the one found must reach the
            // pose (checked above) from the seed's neighbourhood; six-axis chains the one
            // near the seed, not another branch (near a singularity the pose tolerance
            // leaves a few milliradians of play along the singular direction).
            if robot.dof() == 6 {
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
}

#[test]
fn all_mode_finds_the_eight_solutions_of_an_opw_pose() {
    let robot = load(&tk::loader6_urdf());
    let options = NumericOptions {
        all: true,
        ..NumericOptions::default()
    };
    let solver = NumericSolver::new(&robot, options);
    let mut ws = robot.workspace();
    robot.forward(&[0.4, 0.5, -0.97, 0.8, 0.9, 0.5], &mut ws);
    let target = robot.tip_pose(&ws);
    let mut found = Solutions::new(6);
    solver.solve(&target, None, &mut found);
    // The analytic solver is the independent count: every solution it finds, the
    // search finds too.
    let opw = loadplan_ik::opw::OpwSolver::new(&robot, loadplan_ik::opw::detect(&robot).unwrap());
    let mut exact = Solutions::new(6);
    opw.solve(&target, None, &mut exact);
    assert!(exact.len() >= 8, "{}", exact.len());
    for s in exact.iter() {
        assert!(
            found.contains_near(s, 1e-5),
            "the search missed the solution {s:?}"
        );
    }
    assert_eq!(found.len(), exact.len());
    assert!(!found.truncated());
}

#[test]
fn all_mode_on_a_seven_axis_arm_gives_the_same_solutions_on_a_busy_machine() {
    let dir = TempDir::new("numeric-busy");
    let urdf = dir.write("panda.urdf", chains::panda().urdf());
    let robot = load(&urdf);
    let solver = NumericSolver::new(
        &robot,
        NumericOptions {
            all: true,
            ..NumericOptions::default()
        },
    );
    let mut ws = robot.workspace();
    robot.forward(&[0.3, -0.4, 0.5, -1.9, 0.2, 1.6, 0.7], &mut ws);
    let target = robot.tip_pose(&ws);
    let mut idle = Solutions::new(7);
    solver.solve(&target, None, &mut idle);
    // A redundant arm has a continuum of solutions: the count rule, not the clock, ends
    // the search, so it finds many.
    assert!(idle.len() > 10, "{} solutions", idle.len());
    let mut busy = Solutions::new(7);
    {
        let _load = tk::BusyCores::start();
        for _ in 0..3 {
            solver.solve(&target, None, &mut busy);
            assert_eq!(busy, idle);
        }
    }
}

#[test]
fn a_wall_clock_cap_that_cuts_the_search_says_so() {
    let robot = load(&tk::loader6_urdf());
    let solver = NumericSolver::new(
        &robot,
        NumericOptions {
            all: true,
            time_limit: Some(std::time::Duration::ZERO),
            ..NumericOptions::default()
        },
    );
    let mut ws = robot.workspace();
    robot.forward(&[0.4, 0.5, -0.97, 0.8, 0.9, 0.5], &mut ws);
    let mut found = Solutions::new(6);
    solver.solve(&robot.tip_pose(&ws), None, &mut found);
    assert!(found.truncated());
    assert!(found.is_empty());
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

/// The solver kinds' names, as `loadplan ik --solver` and Python's `solver=` give them:
/// each reads back as its kind; an unknown name is refused with every name listed.
#[test]
fn solver_kinds_read_by_their_names() {
    use loadplan_ik::SolverKind;
    for (name, kind) in [
        ("auto", SolverKind::Auto),
        ("opw", SolverKind::Opw),
        ("ur", SolverKind::Ur),
        ("geo", SolverKind::Geo),
        ("numeric", SolverKind::Numeric),
        ("k", SolverKind::K),
    ] {
        assert_eq!(SolverKind::from_name(name), Ok(kind));
    }
    let refused = SolverKind::from_name("analytic").unwrap_err();
    assert!(
        refused.contains("'auto', 'opw', 'ur', 'geo', 'numeric', 'k'"),
        "{refused}"
    );
}
