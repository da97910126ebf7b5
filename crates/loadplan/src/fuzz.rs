//! Entry points for fuzzing the parsers of user input. Each takes arbitrary bytes, hands
//! them to one parser as the file a user would give (written into a scratch folder of
//! this process and thread), and returns. The property: any input gives a value or an
//! error, never a panic, an abort, a hang or unbounded memory.
//!
//! The coverage-guided targets in `fuzz/` (cargo-fuzz, libFuzzer) call these, and
//! `tests/fuzz_corpora.rs` replays every corpus in `fuzz/corpus/`, and the repository's
//! files that seed it ([`TARGETS`]), through them on stable Rust, as an ordinary test.

use crate::commands::{fk, ik};
use crate::io;
use loadplan_collision::{Scene, read_disabled_pairs};
use loadplan_robot::geometry::{MeshMode, mesh_shape, read_mesh};
use loadplan_robot::{LimitsFile, LoadOptions, Robot};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fuzz entry point: the bytes of one input.
pub type Target = fn(&[u8]);

/// Every target: its name (that of its fuzz target and of its corpus folder,
/// `fuzz/corpus/NAME`, which holds what the repository does not: crash inputs and small
/// synthetic files), the entry point, and the repository's folders whose files seed it
/// (read recursively; files of other kinds among them only give errors). Fuzz with the
/// corpus folder first and the seed folders after it, as read-only inputs.
pub const TARGETS: &[(&str, Target, &[&str])] = &[
    ("urdf", urdf, &["robots"]),
    ("xacro", xacro, &["crates/xacro/tests/ros_xacro_files"]),
    ("srdf", srdf, &[]),
    ("scene_toml", scene_toml, &["scenes", "tests/regress"]),
    ("scene_json", scene_json, &[]),
    ("moveit_scene", moveit_scene, &[]),
    ("planning_scene", planning_scene, &[]),
    ("task", task, &["scenes", "tests/regress"]),
    ("expect", expect, &["tests/regress"]),
    ("limits_toml", limits_toml, &["robots", "docs"]),
    ("limits_yaml", limits_yaml, &[]),
    ("trajectory_json", trajectory_json, &[]),
    ("trajectory_csv", trajectory_csv, &[]),
    ("key_points", key_points, &["docs"]),
    ("joints", joints, &[]),
    ("poses", poses, &[]),
    ("mesh_stl", mesh_stl, &[]),
    ("mesh_obj", mesh_obj, &[]),
    ("mesh_dae", mesh_dae, &[]),
];

/// The project's folder, where the example task's robot and scene are.
fn project() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// This thread's scratch folder (created once).
fn scratch() -> PathBuf {
    static THREADS: AtomicUsize = AtomicUsize::new(0);
    thread_local! {
        static DIR: PathBuf = {
            let dir = std::env::temp_dir().join(format!(
                "loadplan-fuzz-{}-{}",
                std::process::id(),
                THREADS.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).expect("the scratch folder can be created");
            dir
        };
    }
    DIR.with(Clone::clone)
}

/// Writes `data` to `name` in the scratch folder and returns the path. (Also makes the
/// panic hook let the mesh reader's contained panics pass, as the tool does.)
fn file(name: &str, data: &[u8]) -> PathBuf {
    loadplan_robot::geometry::quiet_mesh_reader_panics();
    let path = scratch().join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).expect("the scratch folder can be created");
    }
    std::fs::write(&path, data).expect("the scratch file can be written");
    path
}

/// The project's own arm, loaded once: the robot that trajectories and joint lists are
/// read for.
fn loader6() -> &'static Robot {
    static ROBOT: OnceLock<Robot> = OnceLock::new();
    ROBOT.get_or_init(|| {
        Robot::load(
            &project().join("robots/loader6/loader6.urdf"),
            &LoadOptions::default(),
        )
        .expect("loader6 loads")
    })
}

/// A URDF (meshes resolved beside it, in the scratch folder).
pub fn urdf(data: &[u8]) {
    let _ = Robot::load(&file("robot.urdf", data), &LoadOptions::default());
}

/// A xacro description expanded (packages and includes in the scratch folder), and the
/// expansion loaded as a URDF.
pub fn xacro(data: &[u8]) {
    let path = file("robot.urdf.xacro", data);
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    if let Ok(x) = loadplan_robot::xacro::expand(&path, &[], &[folder]) {
        let _ = Robot::from_urdf_str(&x.urdf, &path, &LoadOptions::default(), None);
    }
}

/// An SRDF's disabled pairs.
pub fn srdf(data: &[u8]) {
    let _ = read_disabled_pairs(&file("arm.srdf", data));
}

/// A TOML scene.
pub fn scene_toml(data: &[u8]) {
    let _ = Scene::load(&file("cell.toml", data));
}

/// A JSON scene.
pub fn scene_json(data: &[u8]) {
    let _ = Scene::load(&file("cell.json", data));
}

/// A MoveIt `.scene` file.
pub fn moveit_scene(data: &[u8]) {
    let _ = Scene::load(&file("cell.scene", data));
}

/// A MoveIt PlanningScene YAML file.
pub fn planning_scene(data: &[u8]) {
    let _ = Scene::load(&file("cell.yaml", data));
}

/// A task file, in a folder laid out as the project's `scenes/` (the example's robot and
/// cell beside it), so that a task like the example resolves its robot and scene.
pub fn task(data: &[u8]) {
    let dir = scratch();
    let robots = dir.join("robots");
    if !robots.exists() {
        copy_folder(&project().join("robots"), &robots);
        std::fs::create_dir_all(dir.join("scenes")).expect("the scratch folder can be made");
        std::fs::copy(
            project().join("scenes/loading_cell.toml"),
            dir.join("scenes/loading_cell.toml"),
        )
        .expect("the example cell can be copied");
    }
    let _ = loadplan_planner::Task::load(&file("scenes/task.toml", data));
}

fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("the scratch folder can be made");
    for entry in std::fs::read_dir(from).expect("the project folder can be read") {
        let entry = entry.expect("the project folder can be read");
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_folder(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).expect("a project file can be copied");
        }
    }
}

/// A regression case's `expect.toml`.
pub fn expect(data: &[u8]) {
    let path = file("case/expect.toml", data);
    let _ = loadplan_planner::regress::expectation(path.parent().expect("a folder"));
}

/// A TOML limits file.
pub fn limits_toml(data: &[u8]) {
    let _ = LimitsFile::read(&file("limits.toml", data));
}

/// A MoveIt `joint_limits.yaml`.
pub fn limits_yaml(data: &[u8]) {
    let _ = LimitsFile::read(&file("joint_limits.yaml", data));
}

/// A trajectory JSON file, read for loader6 as `check` reads it.
pub fn trajectory_json(data: &[u8]) {
    let _ = loadplan_planner::inputs::read_trajectory(&file("trajectory.json", data), loader6());
}

/// A trajectory CSV file (samples), read for loader6 as `check` reads it.
pub fn trajectory_csv(data: &[u8]) {
    let _ = loadplan_planner::inputs::read_trajectory(&file("trajectory.csv", data), loader6());
}

/// Key points for `fit` and `compare`.
pub fn key_points(data: &[u8]) {
    let _ = io::read_key_points(&file("points.csv", data));
}

/// Joint vectors: a `--joints` list, and a `--joints-file` CSV, for loader6.
pub fn joints(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(q) = io::parse_numbers(text, "--joints")
    {
        let _ = crate::args::check_joint_vector(loader6(), &q, "--joints");
    }
    let _ = fk::read_joint_rows(loader6(), &file("joints.csv", data));
}

/// Poses: a `--pose` value, and a `--poses` CSV.
pub fn poses(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = ik::parse_pose(text, "--pose");
    }
    let _ = ik::read_poses(&file("poses.csv", data));
}

/// A mesh file of the extension `extension`, read and made into a bounded hull and a
/// triangle mesh.
fn mesh(data: &[u8], extension: &str) {
    let Ok(mesh) = read_mesh(&file(&format!("mesh.{extension}"), data), [1.0; 3]) else {
        return;
    };
    for mode in [MeshMode::ConvexHull, MeshMode::TriMesh] {
        let _ = mesh_shape(&mesh, mode, 16, "the mesh");
    }
}

/// An STL mesh.
pub fn mesh_stl(data: &[u8]) {
    mesh(data, "stl");
}

/// An OBJ mesh.
pub fn mesh_obj(data: &[u8]) {
    mesh(data, "obj");
}

/// A COLLADA mesh.
pub fn mesh_dae(data: &[u8]) {
    mesh(data, "dae");
}
