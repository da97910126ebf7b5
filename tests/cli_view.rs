//! The 3D view, end to end: the example's page opened in headless Chromium (driven by
//! tests/view_browser.mjs over the DevTools protocol), a colliding trajectory drawn red at
//! its collision, a shared arm's visual meshes, and a page of a large mesh kept small.
//!
//! The browser tests need Node.js and Debian's `chromium`: `.ci/run` installs it; on a
//! developer's machine without them they print one line and return (under `CI=true` they
//! fail).

mod common;

use common::loadplan;
use loadplan_collision::CollisionWorld;
use loadplan_planner::Task;
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir};
use loadplan_trajectory::Trajectory;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The data a page carries (the JSON in its `loadplan-data` script).
fn page_data(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).unwrap();
    let open = "id=\"loadplan-data\">";
    let start = html.find(open).expect("the page has its data") + open.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end].replace("<\\/", "</")).unwrap()
}

/// The key named `name` in a plan's report.
fn key<'a>(report: &'a Value, name: &str) -> &'a Value {
    report["keys"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == name)
        .unwrap_or_else(|| panic!("no key '{name}'"))
}

/// The arguments of `loadplan view` for a robot, a scene, a trajectory and the page.
fn view_args<'a>(
    urdf: &'a Path,
    scene: &'a Path,
    trajectory: &'a Path,
    page: &'a Path,
) -> [&'a str; 9] {
    let text = |p: &'a Path| p.to_str().unwrap();
    [
        "view",
        "--robot",
        text(urdf),
        "--scene",
        text(scene),
        "--trajectory",
        text(trajectory),
        "--out",
        text(page),
    ]
}

/// Node.js's arguments for the driver (`--experimental-websocket` where WebSocket is not
/// global yet), or `None`, after one line, when Node.js or Chromium is missing outside CI.
fn browser_available() -> Option<Vec<&'static str>> {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let has_websocket = |flags: &[&str]| {
        Command::new("node")
            .args(flags)
            .args([
                "-e",
                "process.exit(typeof WebSocket === 'undefined' ? 1 : 0)",
            ])
            .status()
            .is_ok_and(|s| s.success())
    };
    let flags = if has_websocket(&[]) {
        Some(vec![])
    } else if has_websocket(&["--experimental-websocket"]) {
        Some(vec!["--experimental-websocket"])
    } else {
        None
    };
    match flags {
        Some(flags) if Path::new(&chromium).is_file() => Some(flags),
        _ => {
            let what = format!("Node.js with WebSocket and {chromium}");
            let ci = std::env::var("CI").is_ok_and(|v| v == "true");
            assert!(
                !ci,
                "CI=true but {what} is missing: .ci/run installs chromium"
            );
            eprintln!("skipped: {what} not found (install chromium to run the browser tests)");
            None
        }
    }
}

/// Opens `page` at each of `fragments` (`1.5`, or `1.5&show=checked`: what follows `#t=`
/// in its address) in headless Chromium: what the page showed (the driver's
/// `shots/seen.json`).
fn open_in_browser(flags: &[&str], page: &Path, shots: &Path, fragments: &[String]) -> Value {
    let script = tk::workspace_root().join("tests/view_browser.mjs");
    let output = Command::new("node")
        .args(flags)
        .arg(&script)
        .arg(page)
        .arg(shots)
        .args(fragments)
        .output()
        .expect("node runs");
    assert!(
        output.status.success(),
        "the browser driver failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let seen = std::fs::read(shots.join("seen.json")).expect("the driver wrote seen.json");
    serde_json::from_slice(&seen).expect("seen.json is JSON")
}

/// The probe's pixels as RGB triples.
fn pixels(shot: &Value) -> Vec<[f64; 3]> {
    let rgb: Vec<f64> = common::json_as(&shot["probe"]);
    rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// The share of pixels that differ clearly between two shots.
fn changed(a: &Value, b: &Value) -> f64 {
    let (a, b) = (pixels(a), pixels(b));
    a.iter()
        .zip(&b)
        .filter(|(x, y)| (0..3).any(|k| (x[k] - y[k]).abs() > 24.0))
        .count() as f64
        / a.len() as f64
}

/// Pixels that are clearly red (the colour of a link in a collision interval).
fn red_pixels(shot: &Value) -> usize {
    pixels(shot)
        .iter()
        .filter(|[r, g, b]| *r > 120.0 && *r > 2.2 * g && *r > 2.2 * b)
        .count()
}

/// A folder under the target directory that outlives the test, for its screenshots.
fn shots_folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_example_page_plays_in_a_real_browser_and_shows_the_reported_clearance() {
    let tmp = TempDir::new("view-example");
    let out = tmp.path().join("plan");
    let report = loadplan(&["plan", "--out", out.to_str().unwrap(), "--json"])
        .expect_code(0)
        .json();
    let page = out.join("view.html");
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size < 2_000_000, "the example's page is {size} bytes");
    let data = page_data(&page);
    // Every link, the column and every obstacle of the cell are on the page.
    let names: Vec<&str> = data["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["name"].as_str().unwrap())
        .collect();
    for name in [
        "base_link",
        "link_6",
        "gripper",
        "column",
        "fence",
        "rack_table",
    ] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    assert_eq!(data["keys"].as_array().unwrap().len(), 6);

    let Some(flags) = browser_available() else {
        return;
    };
    // The nearest approach the report names, and the key over the fence.
    let clearance = &report["clearance"];
    let t1 = clearance["at_time"].as_f64().unwrap();
    let fence = key(&report, "over the fence");
    let t2 = fence["time"].as_f64().unwrap();
    let shots = shots_folder("cli_view_example");
    let seen = open_in_browser(&flags, &page, &shots, &[t1.to_string(), t2.to_string()]);
    assert_eq!(seen["errors"], Value::Array(vec![]), "console errors");
    let shots = seen["shots"].as_array().unwrap();

    // The readout at the nearest approach is the report's.
    let min = clearance["min_measured"].as_f64().unwrap();
    assert_eq!(shots[0]["state"]["t"].as_f64().unwrap(), t1);
    assert!((shots[0]["value"].as_f64().unwrap() - min).abs() < 1e-12);
    assert_eq!(shots[0]["text"], format!("{:.2} mm", min * 1e3));
    assert_eq!(shots[0]["state"]["pair"], clearance["pair"]);

    // Over the fence, the readout is the clearance of the trajectory's configuration
    // there, computed again from the task.
    let task = Task::load(&tk::workspace_root().join("scenes/loading_task.toml")).unwrap();
    let trajectory =
        Trajectory::from_json(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    let world = CollisionWorld::new(
        &task.robot,
        &task.scene,
        &task.srdf.0,
        task.srdf.1.as_deref(),
    )
    .unwrap();
    let mut q = vec![0.0; trajectory.dof()];
    trajectory.position_into(t2, &mut q);
    let there = world.clearance(&q, 0.0, &mut world.workspace());
    assert!((shots[1]["value"].as_f64().unwrap() - there.min_clearance).abs() < 1e-12);
    assert_eq!(
        shots[1]["state"]["pair"],
        serde_json::json!(there.nearest.unwrap().pair)
    );

    // The canvas is drawn (most of it differs from the background), and the arm's
    // pixels move between the two times.
    let background = [244.0, 245.0, 247.0];
    let drawn = |shot: &Value| {
        let p = pixels(shot);
        p.iter()
            .filter(|c| (0..3).any(|a| (c[a] - background[a]).abs() > 12.0))
            .count() as f64
            / p.len() as f64
    };
    assert!(drawn(&shots[0]) > 0.2, "blank canvas: {}", drawn(&shots[0]));
    let moved = changed(&shots[0], &shots[1]);
    assert!(moved > 0.01, "only {moved} of the pixels changed");
    // Nothing collides, so nothing is in a collision interval.
    for shot in shots {
        assert_eq!(shot["state"]["colliding"], Value::Array(vec![]));
    }
}

#[test]
fn a_colliding_trajectory_is_drawn_red_in_its_collision_interval() {
    let tmp = TempDir::new("view-collision");
    let out = tmp.path().join("plan");
    let report = loadplan(&["plan", "--out", out.to_str().unwrap(), "--json"])
        .expect_code(0)
        .json();
    // A crate where the gripper passes over the fence.
    let robot = Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap();
    let fence = key(&report, "over the fence");
    let q: Vec<f64> = common::json_as(&fence["chosen"]);
    let mut fk = robot.workspace();
    robot.forward(&q, &mut fk);
    let tool0 = fk.link_poses()[robot.link_index("tool0").unwrap()]
        .translation
        .vector;
    let cell =
        std::fs::read_to_string(tk::workspace_root().join("scenes/loading_cell.toml")).unwrap();
    let scene = tmp.write(
        "scene.toml",
        format!(
            "{cell}\n[[obstacle]]\nname = \"crate\"\ntype = \"box\"\nsize = [0.3, 0.3, 0.3]\nxyz = [{}, {}, {}]\n",
            tool0.x, tool0.y, tool0.z
        ),
    );
    let page = tmp.path().join("collision.html");
    let run = loadplan(&view_args(
        &tk::loader6_urdf(),
        &scene,
        &out.join("trajectory.json"),
        &page,
    ))
    .expect_code(1);
    assert!(run.stdout.contains("collision interval"), "{}", run.stdout);
    let data = page_data(&page);
    let intervals = data["check"]["collisions"].as_array().unwrap();
    let hit = intervals
        .iter()
        .find(|c| c["pair"].as_array().unwrap().iter().any(|n| n == "crate"))
        .expect("an interval with the crate");
    let t_hit = hit["at_time"].as_f64().unwrap();
    let t_clear = data["start"].as_f64().unwrap();
    assert!(
        intervals
            .iter()
            .all(|c| c["t_start"].as_f64().unwrap() > t_clear),
        "the start collides"
    );

    let Some(flags) = browser_available() else {
        return;
    };
    let shots = shots_folder("cli_view_collision");
    let seen = open_in_browser(
        &flags,
        &page,
        &shots,
        &[t_clear.to_string(), t_hit.to_string()],
    );
    assert_eq!(seen["errors"], Value::Array(vec![]), "console errors");
    let shots = seen["shots"].as_array().unwrap();
    assert_eq!(shots[0]["state"]["colliding"], Value::Array(vec![]));
    let colliding = shots[1]["state"]["colliding"].as_array().unwrap();
    assert!(
        colliding
            .iter()
            .any(|p| p.as_array().unwrap().iter().any(|n| n == "crate")),
        "{colliding:?}"
    );
    // The crate and the link it meets turn red.
    let (before, during) = (red_pixels(&shots[0]), red_pixels(&shots[1]));
    assert!(
        during > before + 40,
        "red pixels: {before} clear, {during} colliding"
    );
}

#[test]
fn a_shared_arm_shows_its_visual_meshes_its_collision_meshes_and_its_hulls() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let tmp = TempDir::new("view-kuka");
    let urdf = dir.join("kuka_kr6r900_2/kuka_kr6r900_2.urdf");
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let names = robot.active_joint_names().join(",");
    let trajectory = tmp.write(
        "motion.csv",
        format!("t,{names}\n0,0,0,0,0,0,0\n1,0.5,0.2,-0.2,0.4,0.3,0.6\n"),
    );
    let scene = tmp.write("scene.toml", "name = \"empty\"\n");
    let page = tmp.path().join("kuka.html");
    loadplan(&view_args(&urdf, &scene, &trajectory, &page)).expect_code(0);
    let data = page_data(&page);
    // Each link with a <visual> carries it: as many meshes as the URDF has elements.
    for link in robot.links() {
        let body = data["bodies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["name"] == link.name.as_str());
        let count = body.map_or(0, |b| b["visual"].as_array().unwrap().len());
        assert_eq!(count, link.visual.len(), "link {}", link.name);
    }
    assert!(
        robot
            .links()
            .iter()
            .filter(|l| !l.visual.is_empty())
            .count()
            >= 6
    );
    assert_eq!(data["notes"], Value::Array(vec![]));

    let Some(flags) = browser_available() else {
        return;
    };
    let shots = shots_folder("cli_view_kuka");
    let modes = ["0.5", "0.5&show=collision", "0.5&show=checked"].map(String::from);
    let seen = open_in_browser(&flags, &page, &shots, &modes);
    assert_eq!(seen["errors"], Value::Array(vec![]), "console errors");
    let shots = seen["shots"].as_array().unwrap();
    // The three geometries look different: the checked hulls are see-through.
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let share = changed(&shots[a], &shots[b]);
        assert!(share > 0.005, "{} and {}: {share}", modes[a], modes[b]);
    }
}

#[test]
fn a_large_visual_mesh_is_reduced_and_the_page_says_so() {
    let tmp = TempDir::new("view-large");
    // A torus of 400,000 triangles (20 MB of STL), over the page's budget.
    tmp.write("meshes/ring.stl", tk::torus_stl(0.2, 0.05, 500, 400));
    let urdf = tmp.write(
        "ring.urdf",
        r#"<robot name="ring">
  <link name="base"/>
  <link name="arm">
    <visual><geometry><mesh filename="meshes/ring.stl"/></geometry></visual>
    <collision><geometry><sphere radius="0.2"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="0"/>
  </joint>
</robot>
"#,
    );
    let trajectory = tmp.write("motion.csv", "t,j\n0,0\n1,1\n");
    let scene = tmp.write("scene.toml", "name = \"empty\"\n");
    let page = tmp.path().join("ring.html");
    let run = loadplan(&view_args(&urdf, &scene, &trajectory, &page)).expect_code(0);
    assert!(
        run.stderr.contains("visual meshes reduced from "),
        "{}",
        run.stderr
    );
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size < 20_000_000, "{size} bytes");
    let data = page_data(&page);
    let notes = data["notes"].as_array().unwrap();
    assert!(notes[0].as_str().unwrap().contains("reduced"), "{notes:?}");
    // What is left is still the torus: 0.5 x 0.5 x 0.1 m.
    let mesh = &data["bodies"][0]["visual"][0];
    let size: Vec<f64> = common::json_as(&mesh["size"]);
    for (s, expected) in size.iter().zip([0.5, 0.5, 0.1]) {
        assert!(
            (s - expected).abs() < 0.01,
            "the reduced torus spans {size:?} m"
        );
    }
}

#[test]
fn view_rejects_bad_input_and_writes_nothing() {
    let tmp = TempDir::new("view-bad");
    let page = tmp.path().join("page.html");
    common::expect_bad_input(
        &view_args(
            &tk::loader6_urdf(),
            Path::new("scenes/loading_cell.toml"),
            &tmp.path().join("missing.json"),
            &page,
        ),
        &["missing.json"],
    );
    let trajectory = tmp.write("short.csv", "t,joint_1\n0,0\n1,1\n");
    common::expect_bad_input(
        &view_args(
            &tk::loader6_urdf(),
            Path::new("scenes/loading_cell.toml"),
            &trajectory,
            &page,
        ),
        &["short.csv", "joint_2"],
    );
    assert!(!page.exists());
}
