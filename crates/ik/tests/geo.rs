//! The closed-form solver by subproblems (`loadplan_ik::geo`): which arms it finds, and
//! per family, on random poses with forward kinematics as the reference: every solution
//! reaches the pose within the limits, the configuration solved from is among them (with
//! its copies a turn apart), the solution sets equal the OPW solver's where both apply,
//! and a dense numeric search finds no solution they lack.

use loadplan_ik::geo::{self, GeoSolver};
use loadplan_ik::numeric::{NumericOptions, NumericSolver};
use loadplan_ik::opw::{self, OpwSolver};
use loadplan_ik::ur::{self, UrSolver};
use loadplan_ik::{IkSolver, Solutions, pose_error};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::chains::{self, TestChain, joint};
use loadplan_testkit::{self as tk, TempDir, TestRng};
use std::f64::consts::{FRAC_PI_2, PI};

fn load(urdf: &std::path::Path) -> Robot {
    Robot::load(urdf, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// A chain read from the tip is a spherical wrist: axes 1, 2 and 3 meet at the shoulder,
/// and axes 4 and 5 are parallel.
fn spherical_shoulder6() -> TestChain {
    let l = [-2.9, 2.9];
    TestChain {
        name: "spherical_shoulder6",
        joints: vec![
            joint([0.0, 0.0, 0.3], [0.0, 0.0, 0.0], l),
            joint([0.0, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], l),
            joint([0.0, 0.0, 0.0], [0.0, FRAC_PI_2, 0.3], l),
            joint([0.05, 0.02, 0.4], [0.0, -FRAC_PI_2, 0.0], l),
            joint([0.35, 0.0, 0.03], [0.0, 0.0, 0.2], l),
            joint([0.1, 0.0, 0.08], [FRAC_PI_2, 0.0, 0.0], l),
        ],
        tool: [0.0, 0.02, 0.1],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![],
    }
}

/// A spherical wrist behind axes 1 and 2 that are parallel (a SCARA-like shoulder).
fn parallel_shoulder6() -> TestChain {
    let l = [-2.9, 2.9];
    TestChain {
        name: "parallel_shoulder6",
        joints: vec![
            joint([0.0, 0.0, 0.3], [0.0, 0.0, 0.0], l),
            joint([0.4, 0.0, 0.1], [0.0, 0.0, 0.5], l),
            joint([0.3, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], l),
            joint([0.25, 0.1, 0.0], [0.0, FRAC_PI_2, 0.0], l),
            joint([0.0, 0.0, 0.2], [0.0, -FRAC_PI_2, 0.0], l),
            joint([0.0, 0.0, 0.0], [0.0, FRAC_PI_2, 0.0], l),
        ],
        tool: [0.0, 0.0, 0.12],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![],
    }
}

/// A spherical wrist behind axes 2 and 3 that meet, with axis 1 apart from both.
fn meeting_elbow6() -> TestChain {
    let l = [-2.9, 2.9];
    TestChain {
        name: "meeting_elbow6",
        joints: vec![
            joint([0.0, 0.0, 0.3], [0.0, 0.0, 0.0], l),
            joint([0.1, 0.05, 0.2], [FRAC_PI_2, 0.0, 0.0], l),
            joint([0.0, 0.0, 0.0], [0.0, FRAC_PI_2, 0.0], l),
            joint([0.45, 0.0, 0.1], [0.0, -FRAC_PI_2, 0.0], l),
            joint([0.0, 0.0, 0.3], [FRAC_PI_2, 0.0, 0.0], l),
            joint([0.0, 0.0, 0.0], [-FRAC_PI_2, 0.0, 0.0], l),
        ],
        tool: [0.0, 0.0, 0.1],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![],
    }
}

/// A chain with no two neighbouring axes meeting or parallel.
fn skew6() -> TestChain {
    let l = [-2.9, 2.9];
    let tilt = [0.4, 0.3, 0.2];
    TestChain {
        name: "skew6",
        joints: (0..6)
            .map(|i| joint([0.1, 0.05, 0.2 + 0.01 * i as f64], tilt, l))
            .collect(),
        tool: [0.0, 0.0, 0.1],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![],
    }
}

/// Every arm the solver must find, with the family it must report: the shared arms with
/// a spherical wrist (the KR 210 among them), loader6, the Jaco-like chain and the test
/// chains above, one per closed form.
fn arms(dir: &TempDir) -> Vec<(std::path::PathBuf, &'static str)> {
    let mut arms = vec![(
        tk::loader6_urdf(),
        "spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel",
    )];
    for (chain, family) in [
        (
            chains::jaco_spherical6(),
            "spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel",
        ),
        (
            spherical_shoulder6(),
            "spherical shoulder (axes 1, 2, 3 meet); axes 4 and 5 parallel",
        ),
        (
            parallel_shoulder6(),
            "spherical wrist (axes 4, 5, 6 meet); axes 1 and 2 parallel",
        ),
        (
            meeting_elbow6(),
            "spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 meet",
        ),
        (
            chains::tilted_wrist6(),
            "1-D search over joint 4 (axes 5 and 6 meet); axes 2 and 3 parallel",
        ),
        (
            chains::offset_wrist6(),
            "1-D search over joint 6 (axes 4 and 5 meet); axes 2 and 3 parallel",
        ),
    ] {
        arms.push((
            dir.write(&format!("{}.urdf", chain.name), chain.urdf()),
            family,
        ));
    }
    arms.push((
        dir.write("parallel_axes6.urdf", chains::parallel_axes6().urdf()),
        "1-D search over joint 4 (axes 5 and 6 meet); axes 2 and 3 parallel",
    ));
    if let Some(shared) = tk::shared_robots() {
        for robot in tk::shared_robot_list(&shared) {
            let family = if robot.name.starts_with("ur") {
                "1-D search over joint 4 (axes 5 and 6 meet); axes 2 and 3 parallel"
            } else {
                "spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel"
            };
            arms.push((robot.urdf, family));
        }
    }
    arms
}

/// A configuration drawn over each joint's whole range (past +-pi where it goes there).
fn draw(limits: &[(f64, f64)], rng: &mut TestRng) -> Vec<f64> {
    limits.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect()
}

fn limits_of(robot: &Robot) -> Vec<(f64, f64)> {
    robot
        .active_joints()
        .map(|j| (j.limits.lower, j.limits.upper))
        .collect()
}

#[test]
fn every_spherical_arm_is_found_with_its_family_whatever_its_frames() {
    let dir = TempDir::new("geo-found");
    for (urdf, family) in arms(&dir) {
        let robot = load(&urdf);
        let model = geo::detect(&robot).unwrap_or_else(|e| panic!("{}: {e}", urdf.display()));
        assert_eq!(model.family(), family, "{}", urdf.display());
    }
    // The Jaco-like chain's frames keep the OPW detector from it; its geometry is found.
    let jaco = load(&dir.write("jaco.urdf", chains::jaco_spherical6().urdf()));
    let refused = opw::detect(&jaco).expect_err("the Jaco-like chain's frames are not OPW's");
    assert!(
        refused.contains("the tip frame's z axis is not along axis 6"),
        "{refused}"
    );
    for (chain, reason) in [
        (skew6(), "axes 5 and 6 do not meet"),
        (chains::panda(), "the chain has 7 active joints"),
    ] {
        let robot = load(&dir.write(&format!("{}.urdf", chain.name), chain.urdf()));
        let error = geo::detect(&robot).expect_err(chain.name);
        assert!(error.contains(reason), "{}: {error}", chain.name);
    }
}

#[test]
fn every_solution_reaches_the_pose_and_the_configuration_is_among_them() {
    let dir = TempDir::new("geo-solve");
    let mut rng = TestRng::new(31);
    for (urdf, _) in arms(&dir) {
        let robot = load(&urdf);
        let solver = GeoSolver::new(&robot, geo::detect(&robot).unwrap());
        let limits = limits_of(&robot);
        let mut ws = robot.workspace();
        let mut found = Solutions::new(6);
        for _ in 0..300 {
            let q = draw(&limits, &mut rng);
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            solver.solve(&target, None, &mut found);
            for s in found.iter() {
                let (dp, dr) = pose_error(&robot, &mut ws, s, &target);
                assert!(dp <= 1e-9 && dr <= 1e-9, "{}: {s:?}", urdf.display());
                assert!(robot.within_limits(s, 0.0), "{}: {s:?}", urdf.display());
            }
            // Every copy a turn apart is listed, so `q` itself is there.
            assert!(
                found.contains_near(&q, 1e-6),
                "{}: {q:?} not among {} solutions",
                urdf.display(),
                found.len()
            );
        }
    }
}

/// Where the OPW solver or the three-parallel-axes solver applies, the solution sets are
/// theirs: a second algorithm on the same poses.
#[test]
fn where_the_opw_or_ur_solver_applies_the_solutions_are_theirs() {
    let dir = TempDir::new("geo-same");
    let mut rng = TestRng::new(8);
    let mut compared = 0;
    for (urdf, _) in arms(&dir) {
        let robot = load(&urdf);
        let other: Box<dyn IkSolver> = if let Ok(model) = opw::detect(&robot) {
            Box::new(OpwSolver::new(&robot, model))
        } else if let Ok(model) = ur::detect(&robot) {
            Box::new(UrSolver::new(&robot, model))
        } else {
            continue;
        };
        let by_geo = GeoSolver::new(&robot, geo::detect(&robot).unwrap());
        let limits = limits_of(&robot);
        let mut ws = robot.workspace();
        let (mut a, mut b) = (Solutions::new(6), Solutions::new(6));
        for _ in 0..200 {
            let q = draw(&limits, &mut rng);
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            other.solve(&target, None, &mut a);
            by_geo.solve(&target, None, &mut b);
            assert_eq!(
                a.len(),
                b.len(),
                "{} ({}) {:?} {:?} {q:?}",
                urdf.display(),
                other.name(),
                shapes(&a, 1e-6),
                shapes(&b, 1e-6)
            );
            for s in a.iter() {
                assert!(b.contains_near(s, 1e-7), "{}: {s:?}", urdf.display());
            }
        }
        compared += 1;
    }
    assert!(compared >= 2, "{compared} arms compared");
}

/// The distinct shapes (solutions modulo a turn per joint) of a solution set.
fn shapes(found: &Solutions, tolerance: f64) -> Vec<Vec<f64>> {
    let mut shapes: Vec<Vec<f64>> = Vec::new();
    for s in found.iter() {
        let p: Vec<f64> = s.iter().map(|&a| wrap(a)).collect();
        if !shapes
            .iter()
            .any(|t| t.iter().zip(&p).all(|(a, b)| wrap(a - b).abs() < tolerance))
        {
            shapes.push(p);
        }
    }
    shapes
}

#[test]
fn a_dense_numeric_search_finds_the_same_shapes() {
    let dir = TempDir::new("geo-numeric");
    let mut rng = TestRng::new(5);
    for (urdf, _) in arms(&dir) {
        let robot = load(&urdf);
        let closed = GeoSolver::new(&robot, geo::detect(&robot).unwrap());
        let numeric = NumericSolver::new(
            &robot,
            NumericOptions {
                all: true,
                attempts: 3000,
                patience: 600,
                ..NumericOptions::default()
            },
        );
        let limits = limits_of(&robot);
        let mut ws = robot.workspace();
        let (mut a, mut b) = (Solutions::new(6), Solutions::new(6));
        for _ in 0..4 {
            let q = draw(&limits, &mut rng);
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            closed.solve(&target, None, &mut a);
            numeric.solve(&target, None, &mut b);
            for s in b.iter() {
                assert!(
                    a.contains_near(s, 2e-2),
                    "{}: the numeric solution {s:?} is not among the {} closed-form ones {:?} of {q:?}",
                    urdf.display(),
                    a.len(),
                    a.iter().collect::<Vec<_>>()
                );
            }
            // The numeric solver stops within 1e-6 m and rad, which near a wrist
            // singularity leaves joints 4 and 6 a few 1e-3 rad off; distinct shapes are
            // further apart (joint 4 by about pi).
            assert_eq!(
                shapes(&a, 2e-2).len(),
                shapes(&b, 2e-2).len(),
                "{}: shapes",
                urdf.display()
            );
        }
    }
}

#[test]
fn poses_at_and_within_1e_7_of_the_wrist_singularity_are_solved_with_the_seed() {
    let dir = TempDir::new("geo-singular");
    let mut rng = TestRng::new(17);
    for (urdf, _) in arms(&dir) {
        let robot = load(&urdf);
        let model = geo::detect(&robot).unwrap();
        if model.reversed || !matches!(model.kind, geo::Family::SphericalWrist { .. }) {
            continue;
        }
        let solver = GeoSolver::new(&robot, model);
        // Joint 5 turns axis 6 onto axis 4 (or against it) at these angles.
        let z = &model.direction;
        let singular = z[4].dot(&z[5].cross(&z[3])).atan2(z[5].dot(&z[3]));
        let limits = limits_of(&robot);
        let (lo, hi) = limits[4];
        let mut ws = robot.workspace();
        let mut found = Solutions::new(6);
        let mut solved = 0;
        for _ in 0..100 {
            let mut q = draw(&limits, &mut rng);
            let base = singular + PI * (rng.unit() < 0.5) as u8 as f64;
            let turns = ((lo - base) / (2.0 * PI)).ceil();
            for near in [0.0, 1e-7, -1e-7] {
                q[4] = base + 2.0 * PI * turns + near;
                if q[4] > hi {
                    continue;
                }
                robot.forward(&q, &mut ws);
                let target = robot.tip_pose(&ws);
                solver.solve(&target, Some(&q), &mut found);
                for s in found.iter() {
                    let (dp, dr) = pose_error(&robot, &mut ws, s, &target);
                    assert!(dp <= 1e-9 && dr <= 1e-9, "{}: {s:?}", urdf.display());
                }
                // Within 1e-7 rad of the singularity joints 4 and 6 are determined only to
                // about 1e-12 / sin(q5) rad (what rounding leaves of the arm's
                // position): the pose is reached to rounding all the same.
                let tolerance = |j: usize| {
                    if near != 0.0 && (j == 3 || j == 5) {
                        1e-3
                    } else {
                        1e-6
                    }
                };
                assert!(
                    found
                        .iter()
                        .any(|s| (0..6).all(|j| (s[j] - q[j]).abs() <= tolerance(j))),
                    "{}: {q:?} (joint 5 {near:e} from the singularity) not among {:?}",
                    urdf.display(),
                    found.iter().collect::<Vec<_>>()
                );
                solved += 1;
            }
        }
        assert!(solved >= 100, "{}: {solved} singular poses", urdf.display());
    }
}

/// Seven-axis arms with a spherical shoulder (the Panda, the iiwa): with joint 7 held at
/// the seed's value every solution reaches the pose and the configuration is among them;
/// the sweep's solutions all reach it, and within half a step of the configuration's joint
/// 7 one is on its branch.
#[test]
fn seven_axis_arms_with_an_end_joint_held() {
    use loadplan_ik::geo::redundant::{self, RedundantSolver};
    let dir = TempDir::new("geo-seven");
    let mut rng = TestRng::new(77);
    for (chain, family) in [
        (
            chains::panda(),
            "joint 7 held (swept for every solution): spherical shoulder (axes 1, 2, 3 meet); axes 5 and 6 meet",
        ),
        (
            chains::iiwa14(),
            "joint 7 held (swept for every solution): spherical shoulder (axes 1, 2, 3 meet); axes 5 and 6 meet",
        ),
    ] {
        let robot = load(&dir.write(&format!("{}.urdf", chain.name), chain.urdf()));
        let model = redundant::detect(&robot).unwrap_or_else(|e| panic!("{}: {e}", chain.name));
        assert_eq!(model.family(), family, "{}", chain.name);
        let solver = RedundantSolver::new(&robot, model);
        let limits = limits_of(&robot);
        let mut ws = robot.workspace();
        let mut found = Solutions::new(7);
        for i in 0..60 {
            let q = draw(&limits, &mut rng);
            robot.forward(&q, &mut ws);
            let target = robot.tip_pose(&ws);
            solver.solve(&target, Some(&q), &mut found);
            assert!(found.contains_near(&q, 1e-6), "{}: {q:?}", chain.name);
            if i % 10 == 0 {
                solver.solve(&target, None, &mut found);
                for s in found.iter() {
                    let (dp, dr) = pose_error(&robot, &mut ws, s, &target);
                    assert!(dp <= 1e-9 && dr <= 1e-9, "{}: {s:?}", chain.name);
                }
                // Within half a step of q's joint 7 the sweep has a solution on q's branch.
                let branch = loadplan_ik::branch_of(&robot, &mut ws, &q);
                assert!(
                    (0..found.len()).any(|k| (found.get(k)[6] - q[6]).abs() <= 0.5f64.to_radians()
                        && found.branch(k) == branch),
                    "{}: no sweep solution on {q:?}'s branch {branch}",
                    chain.name
                );
            }
        }
    }
}

/// A seven-axis arm at or near full stretch (the iiwa with joint 4 at 0, within 1e-7 rad
/// of it, or 0.002-0.01 rad from it): its solutions with joint 7 held lie in a window of
/// joint 7 about as wide as the sweep's step (1 degree) or narrower, down to one value at
/// the stretch, around the configuration's. The sweep finds the window: it returns
/// solutions, each reaching the pose, one with joint 7 within a step of the
/// configuration's. (Without the window search most of these poses had none.)
#[test]
fn a_seven_axis_arm_near_full_stretch_is_solved_by_the_sweep() {
    use loadplan_ik::geo::redundant::{self, RedundantSolver};
    let dir = TempDir::new("geo-stretch");
    let chain = chains::iiwa14();
    let robot = load(&dir.write("iiwa14.urdf", chain.urdf()));
    let solver = RedundantSolver::new(&robot, redundant::detect(&robot).unwrap());
    let limits = limits_of(&robot);
    let mut ws = robot.workspace();
    let mut found = Solutions::new(7);
    let mut rng = TestRng::new(78);
    for i in 0..40 {
        let mut q = draw(&limits, &mut rng);
        let bend = match i % 4 {
            0 => 0.0,
            1 => 1e-7,
            _ => 0.002 + 0.008 * rng.unit(),
        };
        q[3] = if i % 8 < 4 { bend } else { -bend };
        robot.forward(&q, &mut ws);
        let target = robot.tip_pose(&ws);
        solver.solve(&target, None, &mut found);
        assert!(!found.is_empty(), "no solution at {q:?}");
        for s in found.iter() {
            let (dp, dr) = pose_error(&robot, &mut ws, s, &target);
            assert!(dp <= 1e-9 && dr <= 1e-9, "{s:?}");
        }
        assert!(
            found
                .iter()
                .any(|s| (s[6] - q[6]).abs() <= 1f64.to_radians()),
            "no solution within a step of joint 7 of {q:?}"
        );
    }
}
