//! Robot files with real-world quirks, end to end: every command that does not need the
//! physics a quirk leaves unknown or impossible works, and each command that needs it
//! says so with the documented message (exit 2), or warns and goes on (impossible
//! inertias, used as given).

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::TempDir;
use loadplan_testkit::quirks::{self, QUIRK_ARM};
use std::path::PathBuf;

/// A folder with the quirk arm's package, `NAME.urdf` (the arm with quirk `name`, or
/// without any for `arm`), an empty cell and a short joint-space motion.
struct Cell {
    dir: TempDir,
    urdf: PathBuf,
}

impl Cell {
    fn new(name: &str) -> Cell {
        let dir = TempDir::new(&format!("cli-quirk-{name}"));
        quirks::write_package(&dir);
        let text = match quirks::quirks().into_iter().find(|q| q.name == name) {
            Some(q) => q.text(),
            None => QUIRK_ARM.to_string(),
        };
        let urdf = dir.write(&format!("{name}.urdf"), text);
        dir.write("cell.toml", "name = \"empty\"\nmargin = 0.0\n");
        dir.write(
            "motion.csv",
            "t,j1,j2,j3\n0,0,0,0\n1,0.4,-0.3,-0.5\n2,0.8,-0.6,-1.0\n",
        );
        dir.write(
            "states.csv",
            "t,j1.pos,j1.vel,j1.acc,j2.pos,j2.vel,j2.acc,j3.pos,j3.vel,j3.acc\n\
             0,0,0,1,0,0,-1,0,0,2\n1,0.4,0.5,0,-0.3,-0.2,1,-0.5,-1,0\n",
        );
        Cell { dir, urdf }
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).display().to_string()
    }

    fn urdf(&self) -> &str {
        self.urdf.to_str().unwrap()
    }

    fn package(&self) -> String {
        self.dir.path().display().to_string()
    }

    /// Runs a command whose robot options come after `args`.
    fn run(&self, args: &[&str]) -> common::Run {
        let package = self.package();
        let mut all: Vec<&str> = args.to_vec();
        all.extend(["--package-path", &package]);
        loadplan(&all)
    }

    /// A task planning the motion's three configurations as joint keys.
    fn task(&self) -> PathBuf {
        self.dir.write(
            "task.toml",
            format!(
                "name = \"quirk\"\nrobot = \"{}\"\nscene = \"cell.toml\"\npackage_paths = [\".\"]\n\
                 [[key]]\nname = \"a\"\njoints = [0.0, 0.0, 0.0]\n\
                 [[key]]\nname = \"b\"\njoints = [0.4, -0.3, -0.5]\n\
                 [[key]]\nname = \"c\"\njoints = [0.8, -0.6, -1.0]\n",
                self.urdf.file_name().unwrap().to_str().unwrap()
            ),
        )
    }
}

#[test]
fn an_unknown_velocity_limit_stops_only_what_times_a_motion() {
    for quirk in ["velocity_zero", "limit_without_velocity"] {
        let cell = Cell::new(quirk);
        let inspect = cell.run(&["inspect", cell.urdf()]).expect_code(0);
        assert!(
            inspect.stdout.contains("the velocity limit is unknown"),
            "{}",
            inspect.stdout
        );
        let notes = cell
            .run(&["inspect", cell.urdf(), "--json"])
            .expect_code(0)
            .json()["notes"]
            .clone();
        assert!(
            notes
                .as_array()
                .unwrap()
                .iter()
                .any(|n| n.as_str().unwrap().contains(&format!("{quirk}.urdf:"))),
            "{notes}"
        );
        let fk = cell
            .run(&["fk", cell.urdf(), "--joints", "0.4,-0.3,-0.5", "--json"])
            .expect_code(0)
            .json();
        let pose: Vec<String> = fk["position"]
            .as_array()
            .unwrap()
            .iter()
            .chain(fk["quaternion"].as_array().unwrap())
            .map(|v| v.to_string())
            .collect();
        cell.run(&["ik", cell.urdf(), "--pose", &pose.join(",")])
            .expect_code(0);
        let scene = cell.path("cell.toml");
        let robot = ["--robot", cell.urdf(), "--scene", &scene];
        let joints = ["--joints", "0.4,-0.3,-0.5"];
        cell.run(&[&["clearance"][..], &robot, &joints].concat())
            .expect_code(0);
        let motion = cell.path("motion.csv");
        cell.run(&[&["check"][..], &robot, &["--trajectory", &motion]].concat())
            .expect_code(0);
        let page = cell.path("view.html");
        cell.run(
            &[
                &["view"][..],
                &robot,
                &["--trajectory", &motion, "--out", &page],
            ]
            .concat(),
        )
        .expect_code(0);
        let joint = if quirk == "velocity_zero" { "j2" } else { "j3" };
        expect_bad_input(
            &[
                "plan",
                cell.task().to_str().unwrap(),
                "--out",
                &cell.path("out"),
            ],
            &[
                &format!("no velocity limit for '{joint}'"),
                &format!("[joint_limits.{joint}] velocity = ..."),
                &format!("[joints.{joint}] velocity = ..."),
            ],
        );
        // Given in the task, it plans.
        let task = cell.task();
        let text = std::fs::read_to_string(&task).unwrap();
        std::fs::write(
            &task,
            text.replace(
                "[[key]]\nname = \"a\"",
                &format!("[joint_limits.{joint}]\nvelocity = 2.0\n[[key]]\nname = \"a\""),
            ),
        )
        .unwrap();
        loadplan(&["plan", task.to_str().unwrap(), "--out", &cell.path("out")]).expect_code(0);
    }
}

#[test]
fn time_scaling_without_a_velocity_limit_names_the_column() {
    let cell = Cell::new("arm");
    let limits = cell.dir.write(
        "limits.toml",
        "[joints.j1]\nvelocity = 2.0\n[joints.j2]\nvelocity = 2.0\n[joints.j3]\nacceleration = 4.0\n",
    );
    let points = cell.path("motion.csv");
    let out = cell.path("fitted.csv");
    expect_bad_input(
        &[
            "fit",
            "--points",
            &points,
            "--out",
            &out,
            "--limits",
            limits.to_str().unwrap(),
        ],
        &[
            "limits.toml: no velocity limit for column 'j3'",
            "`velocity = ...` to [joints.j3]",
        ],
    );
    let limits = cell.dir.write(
        "limits.toml",
        "[defaults]\nvelocity = 2.0\nacceleration = 4.0\n",
    );
    loadplan(&[
        "fit",
        "--points",
        &points,
        "--out",
        &out,
        "--limits",
        limits.to_str().unwrap(),
        "--retime",
        "allocate",
    ])
    .expect_code(0);
}

#[test]
fn an_impossible_inertia_is_used_as_given_with_a_warning_naming_the_link() {
    for (quirk, link) in [
        ("inertia_not_positive_definite", "upper_arm"),
        ("inertia_triangle_inequality", "shoulder"),
    ] {
        let cell = Cell::new(quirk);
        let states = cell.path("states.csv");
        let plain = Cell::new("arm");
        let run = cell
            .run(&["dynamics", cell.urdf(), "--trajectory", &states, "--json"])
            .expect_code(0);
        assert!(
            run.stderr.contains(&format!("warning: link '{link}':"))
                && run.stderr.contains("the torques use it as given"),
            "{}",
            run.stderr
        );
        // The torques are those of the tensor as given: they differ from the plain arm's.
        let plain_run = plain
            .run(&[
                "dynamics",
                plain.urdf(),
                "--trajectory",
                &plain.path("states.csv"),
                "--json",
            ])
            .expect_code(0);
        assert!(
            !plain_run.stderr.contains("warning"),
            "{}",
            plain_run.stderr
        );
        assert_ne!(run.stdout, plain_run.stdout);
        // Planning (which checks torques) warns in its report and plans.
        let out = cell.path("out");
        loadplan(&["plan", cell.task().to_str().unwrap(), "--out", &out]).expect_code(0);
        let report: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(cell.dir.path().join("out/report.json")).unwrap(),
        )
        .unwrap();
        assert!(
            report["notes"]
                .as_array()
                .unwrap()
                .iter()
                .any(|n| n.as_str().unwrap().starts_with(&format!("link '{link}':"))),
            "{}",
            report["notes"]
        );
    }
}

#[test]
fn inspect_shows_a_tree_with_many_leaves_without_choosing_a_chain() {
    let cell = Cell::new("arm");
    let text = QUIRK_ARM.replace(
        "</robot>",
        r#"<link name="camera"/><link name="imu"/>
  <joint name="camera_joint" type="fixed"><origin xyz="0 0 0.3"/><parent link="shoulder"/><child link="camera"/></joint>
  <joint name="imu_joint" type="fixed"><parent link="base_link"/><child link="imu"/></joint>
</robot>"#,
    );
    let urdf = cell.dir.write("tree.urdf", text);
    let urdf = urdf.to_str().unwrap();
    let run = cell.run(&["inspect", urdf]).expect_code(0);
    assert!(
        run.stdout.contains("planning chain: none chosen"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains("tree:\n  base_link\n"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout
            .contains("      camera (joint camera_joint, fixed)"),
        "{}",
        run.stdout
    );
    let v = cell.run(&["inspect", urdf, "--json"]).expect_code(0).json();
    assert_eq!(v["dof"], 0);
    assert_eq!(v["joints"].as_array().unwrap().len(), 6);
    // With a tip, the chain; commands that plan or solve still need one.
    let v = cell
        .run(&["inspect", urdf, "--tip", "ee_link", "--json"])
        .expect_code(0)
        .json();
    assert_eq!(v["dof"], 3);
    let package = cell.package();
    expect_bad_input(
        &["fk", urdf, "--joints", "0,0,0", "--package-path", &package],
        &["3 leaf links (ee_link, camera, imu)", "--tip LINK"],
    );
}
