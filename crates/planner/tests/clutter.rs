//! Generated clutter problems for loader6 (its column carried), planned and checked
//! independently of the planner's own report: each key pose by forward kinematics at the
//! key's time, the joint limits by sampling the velocity and the position, and the
//! clearance by an exact check every 1 mm of motion.

use loadplan_collision::CollisionWorld;
#[path = "support/clutter.rs"]
mod clutter;

use clutter::{Arm, Kind};
use loadplan_planner::pipeline::SEQUENCES;
use loadplan_planner::{KeyTarget, Task, plan};
use loadplan_testkit::{self as tk, TempDir};
use std::path::Path;

fn loader6() -> Arm {
    Arm::loader6(&tk::workspace_root().join("robots/loader6"))
}

#[test]
fn the_same_seed_writes_the_same_problem() {
    let dir = TempDir::new("clutter-same");
    for kind in Kind::ALL {
        let a = clutter::generate(kind, &loader6(), 3, &dir.path().join("a")).unwrap();
        let text = |p: &std::path::Path| {
            [
                std::fs::read_to_string(p).unwrap(),
                std::fs::read_to_string(p.with_file_name("scene.toml")).unwrap(),
            ]
        };
        let first = text(&a);
        let b = clutter::generate(kind, &loader6(), 3, &dir.path().join("b")).unwrap();
        assert_eq!(first, text(&b), "{}", kind.name());
        let c = clutter::generate(kind, &loader6(), 4, &dir.path().join("c")).unwrap();
        assert_ne!(
            first,
            text(&c),
            "{}: another seed, another problem",
            kind.name()
        );
        Task::load(&a).unwrap();
    }
}

#[test]
fn planned_clutter_problems_hold_up_to_independent_checks() {
    let dir = TempDir::new("clutter-plans");
    let mut planned = 0;
    for (kind, seed) in [
        (Kind::Table, 1),
        (Kind::Table, 2),
        (Kind::Cage, 1),
        (Kind::Box, 1),
        // The straight paths of its five cheapest solution sequences collide; the sixth
        // is clear, and no search is needed.
        (Kind::Cage, 27),
    ] {
        let path = clutter::generate(
            kind,
            &loader6(),
            seed,
            &dir.path().join(format!("{}-{seed}", kind.name())),
        )
        .unwrap();
        let task = Task::load(&path).unwrap();
        assert!(clutter::feasible(&task), "{} {seed}", kind.name());
        let p = plan(&task);
        let Some(q) = p.trajectory else {
            panic!("{} {seed}: {:?}", kind.name(), p.report.failure);
        };
        planned += 1;
        if (kind, seed) == (Kind::Cage, 27) {
            let steps: Vec<(&str, &str)> = p
                .report
                .repair
                .iter()
                .map(|s| (s.action.as_str(), s.result.as_str()))
                .collect();
            assert!(
                p.report.repair.iter().all(|s| s.search.is_none()),
                "{steps:?}"
            );
            assert!(steps.len() > SEQUENCES, "{steps:?}");
            assert!(
                steps[..steps.len() - 1]
                    .iter()
                    .all(|s| s.1.contains("on the straight joint path")),
                "{steps:?}"
            );
            assert_eq!(steps.last().unwrap().1, "certified clear", "{steps:?}");
        }
        let robot = &task.robot;
        let mut fk = robot.workspace();
        let mut at = vec![0.0; robot.dof()];
        for (key, report) in task.keys.iter().zip(&p.report.keys) {
            let KeyTarget::Pose(goal) = &key.target else {
                continue;
            };
            q.position_into(report.time.unwrap(), &mut at);
            robot.forward(&at, &mut fk);
            let reached = task.scene.robot_pose * fk.link_pose(robot.chain().tip) * task.tool;
            assert!((reached.translation.vector - goal.translation.vector).norm() < 1e-6);
            assert!(reached.rotation.angle_to(&goal.rotation) < 1e-6);
        }
        for (j, joint) in robot.active_joints().enumerate() {
            for t in q.sample_times(1e-3) {
                let (x, v) = (q.value(j, 0, t), q.value(j, 1, t));
                assert!(x >= joint.limits.lower - 1e-9 && x <= joint.limits.upper + 1e-9);
                assert!(
                    v.abs() <= joint.limits.velocity * (1.0 + 1e-9),
                    "{} at {t}: {v}",
                    joint.name
                );
            }
        }
        let world = CollisionWorld::new(robot, &task.scene, &task.srdf.0, None).unwrap();
        let step = 1e-3 / world.max_point_speed(&q);
        let dense = world.check_sampled(&q, step, &mut world.workspace());
        assert!(
            dense.clear,
            "{} {seed}: {:?}",
            kind.name(),
            dense.collisions.first()
        );
        assert!(dense.min_clearance >= p.report.clearance.as_ref().unwrap().min_clearance);
        // Repaired segments run along their paths, certified by their edges: the
        // trajectory check (conservative advancement on the exact geometry) finds the
        // motion clear too.
        let exact = world.check(&q, &Default::default(), &mut world.workspace());
        assert!(
            exact.clear,
            "{} {seed}: {:?}",
            kind.name(),
            exact.collisions.first()
        );
    }
    assert_eq!(planned, 5);
}

/// The regression case around a post: the repaired segment stops at each waypoint of
/// its path, and the trajectory check on the exact geometry finds the motion clear.
#[test]
fn a_repaired_segment_stops_at_each_waypoint_of_its_certified_path() {
    let task = Task::load(Path::new("../../tests/regress/loader6_repair/task.toml")).unwrap();
    let p = plan(&task);
    let q = p.trajectory.expect("the case is repaired");
    let vias: Vec<&Vec<f64>> = p.report.repair.iter().flat_map(|s| &s.inserted).collect();
    assert!(!vias.is_empty(), "{:?}", p.report.repair);
    let dof = task.robot.dof();
    for via in vias {
        let at = q
            .breaks()
            .iter()
            .find(|&&t| (0..dof).all(|j| (q.value(j, 0, t) - via[j]).abs() < 1e-12));
        let Some(&t) = at else {
            panic!("no break at the waypoint {via:?}");
        };
        assert!((0..dof).all(|j| q.value(j, 1, t).abs() < 1e-12 && q.value(j, 2, t).abs() < 1e-9));
    }
    let world = task.world().unwrap();
    let exact = world.check(&q, &Default::default(), &mut world.workspace());
    assert!(exact.clear, "{:?}", exact.collisions.first());
    assert!(exact.min_clearance >= world.margin());
}

/// loader6 cage 8: the turret (link_1, moved by the first joint alone) meets the cage's
/// near wall between every start and every goal solution, so no planner can join them and
/// the problem does not count. Checked here apart from the proof: for each pair of
/// solutions, a blocked angle between their first joints, where the turret collides
/// whatever the other joints are.
#[test]
fn a_problem_whose_first_joint_must_pass_a_collision_is_not_feasible() {
    let dir = TempDir::new("clutter-blocked");
    let path = clutter::generate(Kind::Cage, &loader6(), 8, dir.path()).unwrap();
    let task = Task::load(&path).unwrap();
    assert!(!clutter::feasible(&task));
    assert!(plan(&task).trajectory.is_none(), "no planner can join them");
    let world = CollisionWorld::new(&task.robot, &task.scene, &[], None).unwrap();
    let mut ws = world.workspace();
    let solver = loadplan_ik::solver_for(
        &task.robot,
        loadplan_ik::SolverKind::Auto,
        loadplan_ik::numeric::NumericOptions::default(),
    )
    .unwrap();
    let keys = loadplan_planner::choose::solve_keys(
        &task.keys,
        &task.robot,
        &world,
        solver.as_ref(),
        &task.scene.robot_pose,
        &task.tool,
        &mut ws,
    );
    let turret_hits = |q: &[f64], ws: &mut loadplan_collision::WorldWorkspace| {
        world
            .clearance(q, 0.0, ws)
            .colliding
            .iter()
            .any(|c| c.pair.contains(&"link_1".to_string()))
    };
    let mut rng = tk::TestRng::new(8);
    let mut pairs = 0;
    for a in &keys[0].candidates {
        for b in &keys[1].candidates {
            let blocked = (1..1000)
                .map(|k| a.q[0] + (b.q[0] - a.q[0]) * f64::from(k) / 1000.0)
                .find(|&t| {
                    let mut q = a.q.clone();
                    q[0] = t;
                    turret_hits(&q, &mut ws)
                })
                .expect("a blocked angle between the two");
            for _ in 0..20 {
                let mut q: Vec<f64> = task
                    .robot
                    .active_joints()
                    .map(|j| rng.range(j.limits.lower, j.limits.upper))
                    .collect();
                q[0] = blocked;
                assert!(turret_hits(&q, &mut ws), "at {blocked} with {q:?}");
            }
            pairs += 1;
        }
    }
    assert!(pairs >= 2, "{pairs}");
}
