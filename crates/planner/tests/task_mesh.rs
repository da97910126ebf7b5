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

/// A folded UR5 whose forearm and wrist hulls overlap where the meshes do not: with the
/// default mesh mode, the start is refused with hulls and planned with convex pieces, and
/// a note says so. The meshes themselves (triangle meshes, a second geometry) are apart.
#[test]
fn a_folded_arm_refused_by_its_hulls_is_planned_with_convex_pieces() {
    let Some(shared) = tk::shared_robots() else {
        return;
    };
    let dir = TempDir::new("task-folded");
    let scene = dir.write("empty.toml", "margin = 0.002\n");
    let urdf = shared.join("ur5/ur5.urdf");
    let load = |mode| {
        loadplan_robot::Robot::load(
            &urdf,
            &loadplan_robot::LoadOptions {
                mesh_mode: mode,
                ..loadplan_robot::LoadOptions::default()
            },
        )
        .unwrap()
    };
    let (hulls, meshes) = (
        load(loadplan_robot::MeshMode::ConvexHull),
        load(loadplan_robot::MeshMode::TriMesh),
    );
    let empty = loadplan_collision::Scene::load(&scene).unwrap();
    let clearance = |robot: &loadplan_robot::Robot, q: &[f64]| {
        let world = loadplan_collision::CollisionWorld::new(robot, &empty, &[], None).unwrap();
        world
            .clearance(q, 0.0, &mut world.workspace())
            .min_clearance
    };
    // The elbow folded and the wrist turned back toward the forearm.
    let folded = [2.6, 2.8, 3.0]
        .into_iter()
        .flat_map(|e| [-2.5, -2.0, -1.5, 1.5, 2.0, 2.5].map(|w| vec![0.0, -1.0, e, w, 0.0, 0.0]))
        .find(|q| clearance(&hulls, q) <= 0.0 && clearance(&meshes, q) > 0.01)
        .expect("a folded configuration whose hulls overlap and meshes do not");
    let task_text = format!(
        "robot = \"{}\"\nscene = \"empty.toml\"\ntip = \"tool0\"\n[[key]]\nname = \"folded\"\njoints = {folded:?}\n[[key]]\nname = \"open\"\njoints = [0.5, -1.0, 1.0, 0.0, 0.5, 0.0]\n",
        urdf.display()
    );
    let task = Task::load(&dir.write("folded.toml", task_text)).unwrap();
    let p = loadplan_planner::plan(&task);
    assert_eq!(p.report.outcome, "clear", "{:?}", p.report.failure);
    assert!(
        p.report.notes[0].contains("key 'folded'") && p.report.notes[0].contains("convex pieces"),
        "{:?}",
        p.report.notes
    );
    // A task that names its mesh mode keeps it, and is refused.
    let named = dir.write(
        "named.toml",
        std::fs::read_to_string(dir.path().join("folded.toml"))
            .unwrap()
            .replace(
                "tip = \"tool0\"\n",
                "tip = \"tool0\"\nmesh = \"convex-hull\"\n",
            ),
    );
    let p = loadplan_planner::plan(&Task::load(&named).unwrap());
    assert_eq!(p.report.failure.unwrap().stage, "ik");
}
