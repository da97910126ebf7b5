//! What a task keeps of its robot for IK between plans.

use loadplan_planner::Task;
use loadplan_testkit::{self as tk, TempDir};

/// A task keeps what loading found for its IK solver (which closed form fits) only while
/// its robot moves as the one loaded: with another robot in its place, the solver is that
/// robot's, and finds a configuration of it again from its pose.
#[test]
fn a_task_whose_robot_is_replaced_solves_for_the_new_robot() {
    let dir = TempDir::new("task-ik");
    let mut task = Task::load(&dir.write("task.toml", tk::example_task_text())).unwrap();
    let urdf = std::fs::read_to_string(tk::loader6_urdf())
        .unwrap()
        .replace(
            r#"<origin xyz="0.85 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="0.95 0 0" rpy="0 0 0"/>"#,
        );
    let longer = dir.write("longer.urdf", urdf);
    task.robot = loadplan_robot::Robot::load(&longer, &Default::default()).unwrap();
    let q = [0.3, -0.4, 0.5, 0.2, 0.6, -0.3];
    let mut fk = task.robot.workspace();
    task.robot.forward(&q, &mut fk);
    let target = task.robot.tip_pose(&fk);
    let mut found = loadplan_ik::Solutions::new(6);
    task.ik_solver().solve(&target, Some(&q), &mut found);
    assert!(found.contains_near(&q, 1e-6), "{} solutions", found.len());
}
