//! `loadplan xacro` and xacro descriptions in every command, end to end: the expansion
//! printed as `xacro` prints it, robots and tasks read from xacro files with their
//! arguments, and bad xacro input exiting 2 with its message.

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::{self as tk, TempDir};

#[test]
fn the_ur_description_expands_loads_and_plans_from_its_xacro() {
    let Some(robots) = tk::shared_robots() else {
        return;
    };
    let folder = robots.join("../xacro");
    let xacro = folder.join("ur_description/urdf/ur.urdf.xacro");
    let (xacro, folder) = (xacro.to_str().unwrap(), folder.to_str().unwrap());
    let printed = loadplan(&[
        "xacro",
        xacro,
        "ur_type:=ur10e",
        "name:=ur10e",
        "--package-path",
        folder,
    ])
    .expect_code(0)
    .stdout;
    let expanded = loadplan_robot::xacro::expand(
        xacro.as_ref(),
        &[
            ("ur_type".into(), "ur10e".into()),
            ("name".into(), "ur10e".into()),
        ],
        &[folder.into()],
    )
    .unwrap()
    .urdf;
    assert_eq!(printed, expanded);
    assert!(printed.contains("<robot name=\"ur10e\">"), "{printed}");
    let v = loadplan(&[
        "inspect",
        xacro,
        "--xacro-arg",
        "ur_type:=ur10e",
        "--xacro-arg",
        "name:=ur10e",
        "--package-path",
        folder,
        "--tip",
        "tool0",
        "--json",
    ])
    .expect_code(0)
    .json();
    assert_eq!(v["dof"], 6);
    assert!(
        v["notes"].as_array().unwrap().iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("visual mesh package://ur_description/meshes/ur10e/visual/")),
        "missing visual meshes are a note: {}",
        v["notes"]
    );
    // A task names the xacro and its arguments.
    let dir = TempDir::new("xacro-task");
    dir.write("cell.toml", "name = \"empty\"\nmargin = 0.0\n");
    let task = dir.write(
        "task.toml",
        format!(
            "name = \"ur from xacro\"\nrobot = \"{xacro}\"\nrobot_args = {{ ur_type = \"ur5e\", name = \"ur5e\" }}\n\
             package_paths = [\"{folder}\"]\nscene = \"cell.toml\"\ntip = \"tool0\"\n\
             [[key]]\nname = \"a\"\njoints = [0.0, -1.5, 1.4, -1.4, -1.5, 0.0]\n\
             [[key]]\nname = \"b\"\njoints = [0.8, -1.2, 1.2, -1.6, -1.5, 0.5]\n"
        ),
    );
    let out = dir.path().join("out");
    let run = loadplan(&[
        "plan",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
    assert!(run.stdout.contains("(ur5e, "), "{}", run.stdout);
}

#[test]
fn bad_xacro_input_exits_2_naming_the_file_the_line_and_the_name() {
    let dir = TempDir::new("xacro-bad");
    let head = r#"<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro">"#;
    let cases = [
        (
            "undefined.xacro",
            format!(
                "{head}\n<xacro:property name=\"width\" value=\"1\"/>\n<link name=\"${{widht}}\"/></robot>"
            ),
            vec![
                "undefined.xacro:3",
                "undefined property 'widht'",
                "the nearest defined name is 'width'",
            ],
        ),
        (
            "include.xacro",
            format!("{head}\n<xacro:include filename=\"nothere.xacro\"/></robot>"),
            vec!["include.xacro:2", "cannot include 'nothere.xacro'"],
        ),
        (
            "expression.xacro",
            format!("{head}\n<link name=\"${{1 + * 2}}\"/></robot>"),
            vec!["expression.xacro:2", "in ${1 + * 2}"],
        ),
        (
            "cycle.xacro",
            format!("{head}\n<xacro:include filename=\"cycle.xacro\"/></robot>"),
            vec!["cyclic include"],
        ),
    ];
    for (name, text, fragments) in &cases {
        let file = dir.write(name, text);
        let file = file.to_str().unwrap();
        expect_bad_input(&["xacro", file], fragments);
        // Every command that takes a URDF reads the xacro, and says the same.
        expect_bad_input(&["inspect", file], fragments);
    }
}

/// ros/xacro's `test_broken_input_doesnt_create_empty_output_file` and
/// `test_create_subdirs`, and its warnings on standard error.
#[test]
fn output_files_are_whole_in_created_folders_and_warnings_go_to_stderr() {
    let dir = TempDir::new("xacro-out");
    let ns = r#"xmlns:xacro="http://www.ros.org/wiki/xacro""#;
    let broken = dir.write(
        "broken.xacro",
        format!("<a {ns}><xacro:macro name=\"m\" params=\"x\"/><xacro:m/></a>"),
    );
    let nothing = dir.path().join("should_not_exist");
    expect_bad_input(
        &[
            "xacro",
            broken.to_str().unwrap(),
            "-o",
            nothing.to_str().unwrap(),
        ],
        &["broken.xacro:1", "the parameter 'x' is not given"],
    );
    assert!(!nothing.exists());
    // ros/xacro's test_cli_invalid_remapping.
    expect_bad_input(
        &["xacro", broken.to_str().unwrap(), "a:=b:=c"],
        &["'a:=b:=c' has two ':='"],
    );
    let good = dir.write(
        "good.xacro",
        format!("<a {ns}><xacro:property name=\"pi\" value=\"3\"/><b v=\"${{pi}}\"/></a>"),
    );
    let out = dir.path().join("new/sub/out.urdf");
    let run = loadplan(&[
        "xacro",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
    assert_eq!(run.stdout, "");
    assert!(
        run.stderr
            .contains("warning: redefining global symbol: pi\n  at "),
        "{}",
        run.stderr
    );
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.contains(r#"<b v="3"/>"#), "{written}");
}

/// ros/xacro's `test_set_root_directory`: `--root-dir` resolves the file (and
/// `$(cwd)`) from that folder; `--out` stays relative to the working folder.
#[test]
fn root_dir_resolves_the_file_from_that_folder() {
    let dir = TempDir::new("xacro-root");
    let ns = r#"xmlns:xacro="http://www.ros.org/wiki/xacro""#;
    dir.write(
        "foo.xml.xacro",
        format!(
            "<robot {ns}><xacro:include filename=\"bar.xml.xacro\"/><cwd at=\"$(cwd)\"/></robot>"
        ),
    );
    dir.write(
        "bar.xml.xacro",
        format!("<robot {ns}><link name=\"my_link\"/></robot>"),
    );
    let out = dir.path().join("out.urdf");
    expect_bad_input(&["xacro", "foo.xml.xacro"], &["foo.xml.xacro"]);
    let root = dir.path().to_str().unwrap();
    loadplan(&[
        "xacro",
        "foo.xml.xacro",
        "--root-dir",
        root,
        "-o",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.contains(r#"<link name="my_link"/>"#), "{written}");
    assert!(
        written.contains(&format!(r#"<cwd at="{root}"/>"#)),
        "{written}"
    );
}
