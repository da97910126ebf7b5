//! A task's `mesh` key: how the robot's meshes become collision shapes.

use loadplan_planner::Task;
use loadplan_testkit::{self as tk, TempDir};

#[test]
fn a_task_chooses_convex_pieces_or_names_the_choices() {
    let Some(shared) = tk::shared_robots() else {
        return;
    };
    let dir = TempDir::new("task-mesh");
    // The example task on the UR5 (meshes), its key poses left out: loading is enough.
    let text = |mesh: &str| {
        format!(
            "robot = \"{}\"\nscene = \"{}\"\ntip = \"tool0\"\nmesh = \"{mesh}\"\n[[key]]\nname = \"a\"\njoints = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0]\n[[key]]\nname = \"b\"\njoints = [0.5, -1.0, 1.0, 0.0, 0.5, 0.0]\n",
            shared.join("ur5/ur5.urdf").display(),
            tk::workspace_root()
                .join("scenes/loading_cell.toml")
                .display()
        )
    };
    let task = Task::load(&dir.write("pieces.toml", text("decomposed"))).unwrap();
    let forearm = task.robot.link_index("forearm_link").unwrap();
    let shape = &task.robot.links()[forearm].collision[0].shape;
    assert!(shape.as_compound().is_some_and(|c| c.shapes().len() >= 2));
    let e = Task::load(&dir.write("bad.toml", text("cubes")))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("mesh") && e.contains("\"decomposed\""),
        "{e}"
    );
}
