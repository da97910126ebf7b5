//! Linear moves start from a branch that can follow the line, and a refusal names what an
//! independent check finds there. The check follows the line from every IK solution of
//! the start by damped least squares on the closed-form OPW kinematics (a central-
//! difference Jacobian, 400 steps), knowing nothing of the planner's tracker: it finds a
//! joint reaching its limit, or a singularity (the Jacobian's smallest singular value
//! falling, or no convergence, or a joint jump).

mod common;

use common::linear::{check_moves, opw_tcp, pose, read_json};
use common::loadplan;
use loadplan_collision::{CollisionWorld, Scene, read_disabled_pairs};
use loadplan_ik::{Solutions, SolverKind, solver_for};
use loadplan_robot::nalgebra as na;
use loadplan_robot::{Isometry, LoadOptions, Robot};
use loadplan_testkit::{self as tk, OpwReference, TempDir, TestRng};
use std::path::Path;

/// What the independent tracker finds from one start.
#[derive(Clone, Debug, PartialEq)]
enum Verdict {
    /// The whole line, within the limits; `clear` when the arm's links stay 5 mm from
    /// each other (and anything else) all along.
    Follows { clear: bool },
    /// Joint `joint` (active index) leaves its limits at fraction `at`.
    Limit { joint: usize, at: f64 },
    /// A singularity at fraction `at`.
    Singular { at: f64 },
}

/// The pose error of `reached` from `target`: position, then the rotation vector.
fn error(target: &Isometry, reached: &Isometry) -> na::Vector6<f64> {
    let dp = target.translation.vector - reached.translation.vector;
    let dr = (target.rotation * reached.rotation.inverse()).scaled_axis();
    na::Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The geometric Jacobian of the closed-form kinematics by central differences.
fn jacobian(reference: &OpwReference, q: &[f64]) -> na::Matrix6<f64> {
    let h = 1e-6;
    let mut j = na::Matrix6::zeros();
    for i in 0..6 {
        let (mut a, mut b) = (q.to_vec(), q.to_vec());
        a[i] += h;
        b[i] -= h;
        let column = error(&opw_tcp(reference, &a, 0.0), &opw_tcp(reference, &b, 0.0)) / (2.0 * h);
        j.set_column(i, &column);
    }
    j
}

/// The line from `q0` (which reaches `from`, base frame) to `to`, tracked in 400 steps;
/// `clear` says whether a configuration is 5 mm clear.
fn follow(
    reference: &OpwReference,
    limits: &[(f64, f64)],
    q0: &[f64],
    (from, to): (&Isometry, &Isometry),
    clear: &mut dyn FnMut(&[f64]) -> bool,
) -> Verdict {
    let steps = 400;
    let mut q = q0.to_vec();
    let mut all_clear = true;
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let target = Isometry::from_parts(
            from.translation
                .vector
                .lerp(&to.translation.vector, s)
                .into(),
            from.rotation.slerp(&to.rotation, s),
        );
        let previous = q.clone();
        let mut converged = false;
        for _ in 0..60 {
            let e = error(&target, &opw_tcp(reference, &q, 0.0));
            if e.norm() < 1e-10 {
                converged = true;
                break;
            }
            let j = jacobian(reference, &q);
            let damped = j * j.transpose() + na::Matrix6::identity() * 1e-10;
            let dq = j.transpose() * damped.cholesky().unwrap().solve(&e);
            for (x, d) in q.iter_mut().zip(dq.iter()) {
                *x += d;
            }
        }
        let sigma = jacobian(reference, &q).singular_values().min();
        let jump = q
            .iter()
            .zip(&previous)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if !converged || sigma < 1e-3 || jump > 0.25 {
            return Verdict::Singular { at: s };
        }
        if let Some(joint) = (0..6).find(|&i| q[i] < limits[i].0 || q[i] > limits[i].1) {
            return Verdict::Limit { joint, at: s };
        }
        if all_clear && k % 8 == 0 {
            all_clear = clear(&q);
        }
    }
    Verdict::Follows { clear: all_clear }
}

/// A task: a pose key `start` at `q`'s TCP, then a linear move by `offset` in its tool
/// frame, in `cell.toml` (written by the caller), with `extra` lines at the top.
fn task(dir: &TempDir, urdf: &Path, start: &Isometry, offset: &Isometry, extra: &str) -> String {
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.15}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let q = start.rotation.coords;
    let srdf = urdf.with_extension("srdf");
    let srdf = if srdf.is_file() {
        format!("srdf = \"{}\"\n", srdf.display())
    } else {
        String::new()
    };
    dir.write(
        "task.toml",
        format!(
            "name = \"line\"\nrobot = \"{}\"\n{srdf}scene = \"cell.toml\"\ntip = \"tool0\"\n{extra}\n\
             [[key]]\nname = \"start\"\nxyz = [{}]\nquaternion = [{}]\n\n\
             [[key]]\nname = \"end\"\nmotion = \"linear\"\nrelative_to = \"start\"\nxyz = [{}]\nquaternion = [{}]\n",
            urdf.display(),
            list(start.translation.vector.as_slice()),
            list(&[q.x, q.y, q.z, q.w]),
            list(offset.translation.vector.as_slice()),
            list(&{
                let r = offset.rotation.coords;
                [r.x, r.y, r.z, r.w]
            }),
        ),
    )
    .display()
    .to_string()
}

/// Plans `task` into `dir/out`: the exit code and the report.
fn plan(dir: &TempDir, task: &str) -> (i32, serde_json::Value) {
    let out = dir.path().join("out");
    let run = loadplan(&["plan", task, "--out", out.to_str().unwrap(), "--json"]);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    (run.code, run.json())
}

/// Every IK solution of `start` (base frame) that is clear, with the independent verdict
/// of the line from it; `limits` as the task has them.
fn verdicts(
    robot: &Robot,
    world: &CollisionWorld<'_>,
    reference: &OpwReference,
    limits: &[(f64, f64)],
    (start, end): (&Isometry, &Isometry),
) -> Vec<(Vec<f64>, Verdict)> {
    let solver = solver_for(robot, SolverKind::Auto, Default::default()).unwrap();
    let mut found = Solutions::new(6);
    solver.solve(start, None, &mut found);
    let mut ws = world.workspace();
    let starts: Vec<Vec<f64>> = found
        .iter()
        .filter(|q| {
            limits
                .iter()
                .zip(q.iter())
                .all(|((lo, hi), x)| lo <= x && x <= hi)
        })
        .filter(|q| world.clearance(q, 0.0, &mut ws).clear)
        .map(<[f64]>::to_vec)
        .collect();
    starts
        .into_iter()
        .map(|q| {
            let mut clear = |q: &[f64]| world.clearance(q, 0.0, &mut ws).min_clearance > 0.005;
            let verdict = follow(reference, limits, &q, (start, end), &mut clear);
            (q, verdict)
        })
        .collect()
}

/// Asserts that the planner's `line_starts` for the move say what the independent check
/// says of each start: followed or not, and which joint meets its limit where.
fn agree(report: &serde_json::Value, verdicts: &[(Vec<f64>, Verdict)], names: &[&str]) {
    let starts = report["keys"][1]["line_starts"].as_array().unwrap();
    assert_eq!(starts.len(), verdicts.len(), "{report}");
    for s in starts {
        let q: Vec<f64> = common::json_as(&s["start"]);
        let (_, verdict) = verdicts
            .iter()
            .find(|(v, _)| v.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6))
            .unwrap_or_else(|| panic!("start {q:?} is not an IK solution the check found"));
        let failure = &s["failure"];
        match verdict {
            Verdict::Follows { .. } => {
                assert_eq!(s["followed"], true, "{s} against {verdict:?}")
            }
            Verdict::Limit { joint, at } => {
                assert_eq!(failure["obstacle"]["kind"], "joint_limit", "{s}");
                assert_eq!(failure["obstacle"]["joint"], names[*joint], "{s}");
                let planner_at = failure["at"].as_f64().unwrap();
                assert!((planner_at - at).abs() < 0.004, "{s} against {at}");
            }
            Verdict::Singular { .. } => {
                let kind = failure["obstacle"]["kind"].as_str().unwrap();
                assert!(
                    ["singularity", "workspace", "joint_jump"].contains(&kind),
                    "{s} against {verdict:?}"
                );
            }
        }
    }
}

fn empty_cell(dir: &TempDir, allow: &[(&str, &str)]) -> Scene {
    let mut text = "name = \"empty\"\nmargin = 0.0\n".to_string();
    for (a, b) in allow {
        text.push_str(&format!("[[allow]]\na = \"{a}\"\nb = \"{b}\"\n"));
    }
    Scene::load(&dir.write("cell.toml", text)).unwrap()
}

fn limits_of(robot: &Robot) -> Vec<(f64, f64)> {
    robot
        .active_joints()
        .map(|j| (j.limits.lower, j.limits.upper))
        .collect()
}

#[test]
fn the_kr6_line_starts_where_it_can_be_followed_and_names_the_limit_where_not() {
    let Some(shared) = tk::shared_robots() else {
        return;
    };
    let urdf = shared.join("kuka_kr6r900_2/kuka_kr6r900_2.urdf");
    let reference = tk::opw_references(&shared)["kuka_kr6r900_2"].clone();
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let names = robot.active_joint_names();
    let start = Isometry::from_parts(
        na::Translation3::new(0.11073779494131, 0.172901416489361, 0.910395030244715),
        na::UnitQuaternion::from_quaternion(na::Quaternion::new(
            0.448821555979769,
            0.63846483911222,
            0.615076506031338,
            0.11226197857506,
        )),
    );
    let offset = Isometry::translation(0.0, 0.0, 0.250649119498157);
    let end = start * offset;
    let dir = TempDir::new("kr6-line");
    // As the issue gives it: in the empty cell, 14 of the 16 solutions have link_4 and
    // link_6 in contact (their meshes cross, 12 mm at worst, with joint_a5 near 117
    // degrees), and from the remaining two (S+E-W-) joint_a5 meets its lower limit.
    // The independent verdicts in the empty cell with the pairs `allow` allowed.
    let verdicts_allowing = |allow: &[(&str, &str)]| {
        let scene = empty_cell(&dir, allow);
        let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
        verdicts(
            &robot,
            &world,
            &reference,
            &limits_of(&robot),
            (&start, &end),
        )
    };
    let found = verdicts_allowing(&[]);
    assert_eq!(found.len(), 2);
    let (code, report) = plan(&dir, &task(&dir, &urdf, &start, &offset, ""));
    assert_eq!(code, 1, "{report}");
    let message = report["failure"]["message"].as_str().unwrap();
    assert_eq!(report["failure"]["stage"], "linear");
    assert!(
        message.contains("S+E-W- (2 solutions): joint_a5 reaches its lower limit (-2.0944)")
            && message.contains("14 other solution(s) of 'start' are closer than the margin")
            && message.contains("link_4 and link_6"),
        "{message}"
    );
    agree(&report, &found, &names);
    // With that pair allowed (as the IRB 2400's MoveIt SRDF allows its link_4 and link_6),
    // S-E-W+ and S+E+W+ follow the line (and their twins, joint_a6 a turn apart, and the
    // wrist-flipped ones); the plan starts on one of them and holds the tolerance.
    let found = verdicts_allowing(&[("link_4", "link_6")]);
    assert_eq!(found.len(), 16);
    let follows = found
        .iter()
        .filter(|(_, v)| *v == Verdict::Follows { clear: true })
        .count();
    assert_eq!(follows, 8, "{found:?}");
    let (code, report) = plan(&dir, &task(&dir, &urdf, &start, &offset, ""));
    assert_eq!(code, 0, "{report}");
    agree(&report, &found, &names);
    check_moves(
        &dir.path().join("out"),
        &|q| opw_tcp(&reference, q, 0.0),
        &[(start, end)],
    );
}

#[test]
fn a_line_that_meets_a_joint_limit_on_every_branch_fails_naming_the_joint() {
    // loader6 with joint_5 narrowed to +-0.45 rad: three solutions of the start, and
    // straight up from it every one bends joint_5 to its limit.
    let urdf = tk::loader6_urdf();
    let reference = tk::loader6_opw();
    let dir = TempDir::new("limit-line");
    let scene = empty_cell(&dir, &[]);
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let mut limits = limits_of(&robot);
    limits[4] = (-0.45, 0.45);
    let start = opw_tcp(&reference, &[0.3, 1.0, 1.4, 0.2, 0.35, 0.1], 0.0);
    let offset = Isometry::from_parts(
        (start.rotation.inverse() * na::Vector3::new(0.0, 0.0, 0.2)).into(),
        na::UnitQuaternion::identity(),
    );
    let end = start * offset;
    let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
    let found = verdicts(&robot, &world, &reference, &limits, (&start, &end));
    assert_eq!(found.len(), 3);
    assert!(
        found
            .iter()
            .all(|(_, v)| matches!(v, Verdict::Limit { joint: 4, .. })),
        "{found:?}"
    );
    let extra = "[joint_limits.joint_5]\nlower = -0.45\nupper = 0.45\n";
    let (code, report) = plan(&dir, &task(&dir, &urdf, &start, &offset, extra));
    assert_eq!(code, 1, "{report}");
    assert_eq!(report["failure"]["stage"], "linear");
    let message = report["failure"]["message"].as_str().unwrap();
    assert!(
        message.contains("joint_5 reaches its upper limit (0.4500)")
            && message.contains("joint_5 reaches its lower limit (-0.4500)"),
        "{message}"
    );
    agree(&report, &found, &robot.active_joint_names());
}

#[test]
fn random_lines_that_some_branch_can_follow_are_planned_on_every_opw_arm() {
    let mut arms = vec![("loader6".to_string(), tk::loader6_urdf(), tk::loader6_opw())];
    if let Some(shared) = tk::shared_robots() {
        let references = tk::opw_references(&shared);
        for arm in tk::shared_robot_list(&shared) {
            if let Some(reference) = references.get(&arm.name) {
                arms.push((arm.name, arm.urdf, reference.clone()));
            }
        }
    }
    assert!(
        arms.len() == 1 || arms.len() == 7,
        "loader6 and the six shared OPW arms"
    );
    let mut rng = TestRng::new(2026);
    for (name, urdf, reference) in &arms {
        let robot = Robot::load(urdf, &LoadOptions::default()).unwrap();
        let names = robot.active_joint_names();
        let limits = limits_of(&robot);
        let dir = TempDir::new("random-branch-lines");
        let scene = empty_cell(&dir, &[]);
        let srdf = urdf.with_extension("srdf");
        let pairs = if srdf.is_file() {
            read_disabled_pairs(&srdf).unwrap()
        } else {
            Vec::new()
        };
        let world = CollisionWorld::new(&robot, &scene, &pairs, None).unwrap();
        let (mut planned, mut refused) = (0, 0);
        for case in 0..8 {
            let q: Vec<f64> = limits
                .iter()
                .enumerate()
                .map(|(i, &(lo, hi))| {
                    let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
                    let pad = 0.15 * (hi - lo);
                    let x = rng.range(lo + pad, hi - pad);
                    if i == 4 && x.abs() < 0.3 {
                        0.3_f64.copysign(x)
                    } else {
                        x
                    }
                })
                .collect();
            let start = opw_tcp(reference, &q, 0.0);
            let direction = na::Vector3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let length = rng.range(0.05, 0.3);
            let rpy = [
                rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3),
            ];
            let offset = pose((direction.normalize() * length).into(), rpy);
            let end = start * offset;
            let found = verdicts(&robot, &world, reference, &limits, (&start, &end));
            let (code, report) = plan(&dir, &task(&dir, urdf, &start, &offset, ""));
            let label = format!("{name} case {case}: {found:?}\n{report}");
            if found
                .iter()
                .any(|(_, v)| *v == Verdict::Follows { clear: true })
            {
                assert_eq!(code, 0, "a branch follows the line, yet: {label}");
                check_moves(
                    &dir.path().join("out"),
                    &|q| opw_tcp(reference, q, 0.0),
                    &[(start, end)],
                );
                planned += 1;
            } else if found
                .iter()
                .all(|(_, v)| matches!(v, Verdict::Limit { .. } | Verdict::Singular { .. }))
            {
                assert_eq!(code, 1, "no branch follows the line, yet: {label}");
                refused += 1;
            }
            if !found.is_empty() {
                agree(&report, &found, &names);
            }
        }
        assert!(planned >= 2, "{name}: {planned} planned, {refused} refused");
    }
}

#[test]
fn the_failure_of_a_line_through_the_wrist_singularity_names_it() {
    let dir = TempDir::new("wrist-line");
    let run = loadplan(&[
        "plan",
        "tests/regress/loader6_wrist_singularity/task.toml",
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ])
    .expect_code(1);
    assert!(
        run.stdout
            .contains("the arm passes the wrist singularity (axes 4 and 6 in line)")
            && run.stdout.contains("50.0% along the line"),
        "{}",
        run.stdout
    );
    let report = read_json(&dir.path().join("out/report.json"));
    let start = &report["keys"][1]["line_starts"][0];
    assert_eq!(start["failure"]["obstacle"]["kind"], "singularity");
    assert_eq!(start["failure"]["obstacle"]["which"], "wrist");
    assert!(
        start["failure"]["obstacle"]["smallest_singular_value"]
            .as_f64()
            .unwrap()
            < 1e-2
    );
}
