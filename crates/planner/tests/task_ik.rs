//! What a task keeps of its robot between plans: its IK solver's setup and its links'
//! collision bodies.

use loadplan_planner::Task;
use loadplan_robot::Robot;
use loadplan_testkit::{self as tk, TempDir};

/// The example task, and loader6 loaded from its URDF with `from` replaced by `to`.
fn example_and_loader6_edited(dir: &TempDir, from: &str, to: &str) -> (Task, Robot) {
    let task = Task::load(&dir.write("task.toml", tk::example_task_text())).unwrap();
    let urdf = std::fs::read_to_string(tk::loader6_urdf())
        .unwrap()
        .replace(from, to);
    assert!(urdf.contains(to), "{from} is in loader6.urdf");
    let robot = Robot::load(&dir.write("edited.urdf", urdf), &Default::default()).unwrap();
    (task, robot)
}

/// A task keeps what loading found for its IK solver (which closed form fits) only while
/// its robot moves as the one loaded: with another robot in its place, the solver is that
/// robot's, and finds a configuration of it again from its pose.
#[test]
fn a_task_whose_robot_is_replaced_solves_for_the_new_robot() {
    let dir = TempDir::new("task-ik");
    let (mut task, longer) = example_and_loader6_edited(
        &dir,
        r#"<origin xyz="0.85 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="0.95 0 0" rpy="0 0 0"/>"#,
    );
    task.robot = longer;
    let q = [0.3, -0.4, 0.5, 0.2, 0.6, -0.3];
    let mut fk = task.robot.workspace();
    task.robot.forward(&q, &mut fk);
    let target = task.robot.tip_pose(&fk);
    let mut found = loadplan_ik::Solutions::new(6);
    task.ik_solver().solve(&target, Some(&q), &mut found);
    assert!(found.contains_near(&q, 1e-6), "{} solutions", found.len());
}

/// A task keeps its links' collision bodies only for the robot it loaded: with a robot
/// whose upper arm is three times as thick in its place, the task's world measures that
/// arm, as a world built afresh for it does.
#[test]
fn a_task_whose_robot_is_replaced_checks_the_new_robots_links() {
    let dir = TempDir::new("task-links");
    let (mut task, thick) = example_and_loader6_edited(
        &dir,
        r#"<box size="0.85 0.20 0.20"/>"#,
        r#"<box size="0.85 0.60 0.60"/>"#,
    );
    let clearance = |world: &loadplan_collision::CollisionWorld<'_>| {
        let mut ws = world.workspace();
        world.clearance(&[0.0; 6], 10.0, &mut ws).min_clearance
    };
    let loaded = clearance(&task.world().unwrap());
    task.robot = thick;
    let fresh = loadplan_collision::CollisionWorld::new(
        &task.robot,
        &task.scene,
        &task.srdf.0,
        task.srdf.1.as_deref(),
    )
    .unwrap();
    let replaced = clearance(&task.world().unwrap());
    assert_eq!(replaced, clearance(&fresh));
    assert!(replaced < loaded - 0.05, "{replaced} against {loaded}");
}
