//! Bad URDF input: every error names the file, the element (or line) and what is wrong.

use loadplan_robot::{LoadOptions, Robot, RobotError};
use loadplan_testkit::TempDir;

const GOOD_JOINT: &str = r#"<joint name="j1" type="revolute">
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="0"/>
  </joint>"#;

const TWO_LINKS: &str = r#"<link name="base"/><link name="arm"/>"#;

/// The robot of [`TWO_LINKS`] and [`GOOD_JOINT`] with `from` in the joint replaced by `to`.
fn with_joint_edit(from: &str, to: &str) -> String {
    let joint = GOOD_JOINT.replace(from, to);
    assert_ne!(joint, GOOD_JOINT, "'{from}' is not in the joint");
    robot_with(TWO_LINKS, &joint)
}

fn robot_with(links: &str, joints: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  {links}\n  {joints}\n</robot>\n")
}

fn two_links(collision: &str) -> String {
    robot_with(
        &format!(
            r#"<link name="base"/><link name="arm"><collision>{collision}</collision></link>"#
        ),
        GOOD_JOINT,
    )
}

fn load_text(text: &str) -> (TempDir, Result<Robot, RobotError>) {
    let dir = TempDir::new("bad-input");
    let urdf = dir.write("robot.urdf", text);
    let result = Robot::load(&urdf, &LoadOptions::default());
    (dir, result)
}

/// The error message, which must name the file and contain every `expected` fragment.
fn error_of(text: &str, expected: &[&str]) -> String {
    let (_dir, result) = load_text(text);
    let message = result.expect_err("the input is invalid").to_string();
    assert!(message.contains("robot.urdf"), "no file name in: {message}");
    for fragment in expected {
        assert!(
            message.contains(fragment),
            "'{fragment}' missing from: {message}"
        );
    }
    message
}

#[test]
fn a_missing_file_is_named() {
    let e = Robot::load("/nonexistent/arm.urdf".as_ref(), &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("/nonexistent/arm.urdf: cannot read"),
        "{e}"
    );
}

#[test]
fn malformed_xml_names_the_line() {
    error_of(
        "<robot name=\"t\">\n<link name=\"a\">\n</robot>\n",
        &["robot.urdf:3", "malformed XML"],
    );
}

#[test]
fn a_non_finite_number_names_the_element() {
    let text = with_joint_edit("0 0 0.5", "0 nan 0.5");
    error_of(
        &text,
        &[
            "robot.urdf:5",
            "<joint name=\"j1\"> <origin>",
            "'nan' is not a finite number",
        ],
    );
}

#[test]
fn a_missing_number_names_the_element() {
    let text = with_joint_edit("0 0 0.5", "0 0.5");
    error_of(
        &text,
        &[
            "<joint name=\"j1\"> <origin>",
            "expected 3 number(s), found 2",
        ],
    );
}

#[test]
fn an_unparsable_token_is_not_skipped() {
    let text = with_joint_edit("0 0 0.5", "0 0 x 0.5");
    error_of(&text, &["'x' is not a finite number"]);
}

#[test]
fn a_missing_position_limit_is_zero_as_urdfdom_reads_it_with_a_note() {
    let (_dir, robot) = load_text(&with_joint_edit(r#"lower="-1" "#, ""));
    let robot = robot.expect("urdfdom reads a missing lower as 0");
    assert_eq!(robot.joints()[0].limits.lower, 0.0);
    assert!(
        robot.notes().iter().any(|n| n.contains("robot.urdf:")
            && n.contains("<joint name=\"j1\"> <limit>")
            && n.contains("no 'lower' attribute: 0")),
        "{:?}",
        robot.notes()
    );
}

#[test]
fn a_lower_limit_above_the_upper_is_refused() {
    let text = with_joint_edit(r#"lower="-1""#, r#"lower="2""#);
    error_of(
        &text,
        &[
            "<joint name=\"j1\"> <limit>",
            "lower (2) is above upper (1)",
        ],
    );
}

#[test]
fn a_missing_mesh_is_named_with_its_link() {
    let text = two_links(r#"<geometry><mesh filename="meshes/arm.stl"/></geometry>"#);
    error_of(
        &text,
        &[
            "<link name=\"arm\"> <collision>",
            "meshes/arm.stl",
            "file not found",
        ],
    );
}

#[test]
fn an_unreadable_mesh_is_named() {
    let dir = TempDir::new("bad-mesh");
    dir.write("arm.stl", b"\x00\x01 this is not a mesh");
    let urdf = dir.write(
        "robot.urdf",
        two_links(r#"<geometry><mesh filename="arm.stl"/></geometry>"#),
    );
    let e = Robot::load(&urdf, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robot.urdf")
            && e.contains("<link name=\"arm\"> <collision>")
            && e.contains("arm.stl"),
        "{e}"
    );
}

/// A cube in COLLADA, its positions' accessor edited as given (inputs found by fuzzing).
fn collada_cube(accessor: &str, triangles: &str) -> String {
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_geometries><geometry id="cube"><mesh>
    <source id="pos"><float_array id="pos-array" count="24">-0.5 -0.5 -0.5 -0.5 -0.5 0.5 -0.5 0.5 -0.5 -0.5 0.5 0.5 0.5 -0.5 -0.5 0.5 -0.5 0.5 0.5 0.5 -0.5 0.5 0.5 0.5</float_array>
      <technique_common><accessor source="#pos-array" {accessor} stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles {triangles}><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 3 0 3 1 4 5 7 4 7 6 0 1 5 0 5 4 2 6 7 2 7 3 0 4 6 0 6 2 1 3 7 1 7 5</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##
    )
}

#[test]
fn malformed_collada_is_an_error_naming_the_file_not_a_panic() {
    let dir = TempDir::new("bad-collada");
    let urdf = dir.write(
        "robot.urdf",
        two_links(r#"<geometry><mesh filename="arm.dae"/></geometry>"#),
    );
    // Found by fuzzing: indices past the accessor's 4 positions (the reader panicked), and
    // counts no file of this size could hold (the reader would have allocated them).
    for (accessor, triangles, expected) in [
        ("count=\"4\"", "count=\"12\"", "malformed"),
        (
            "count=\"8\"",
            "count=\"4000000000\"",
            "count=\"4000000000\"",
        ),
        ("count=\"8\"", "count=\"12\" offset=\"99\"", "offset=\"99\""),
    ] {
        dir.write("arm.dae", collada_cube(accessor, triangles));
        let e = Robot::load(&urdf, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("arm.dae") && e.contains(expected), "{e}");
    }
    // The cube itself reads.
    dir.write("arm.dae", collada_cube("count=\"8\"", "count=\"12\""));
    assert!(Robot::load(&urdf, &LoadOptions::default()).is_ok());
}

#[test]
fn an_unknown_package_lists_the_search_paths() {
    let dir = TempDir::new("bad-package");
    let urdf = dir.write(
        "robot.urdf",
        two_links(r#"<geometry><mesh filename="package://nowhere_support/m.stl"/></geometry>"#),
    );
    let options = LoadOptions {
        package_paths: vec![dir.path().join("first"), dir.path().join("second")],
        ..LoadOptions::default()
    };
    let e = Robot::load(&urdf, &options).unwrap_err().to_string();
    assert!(e.contains("package 'nowhere_support' not found"), "{e}");
    assert!(
        e.contains("first") && e.contains("second") && e.contains("--package-path"),
        "{e}"
    );
}

#[test]
fn two_roots_are_named() {
    let text = robot_with(
        r#"<link name="base"/><link name="arm"/><link name="stray"/>"#,
        GOOD_JOINT,
    );
    error_of(&text, &["2 root links (base, stray)"]);
}

#[test]
fn a_cycle_is_refused() {
    let back = r#"<joint name="j2" type="fixed"><parent link="arm"/><child link="base"/></joint>"#;
    let text = robot_with(
        r#"<link name="base"/><link name="arm"/>"#,
        &format!("{GOOD_JOINT}{back}"),
    );
    error_of(&text, &["cycle"]);
}

#[test]
fn an_unknown_tip_lists_the_links() {
    let dir = TempDir::new("bad-tip");
    let urdf = dir.write("robot.urdf", robot_with(TWO_LINKS, GOOD_JOINT));
    let options = LoadOptions {
        tip: Some("flange".into()),
        ..LoadOptions::default()
    };
    let e = Robot::load(&urdf, &options).unwrap_err().to_string();
    assert!(
        e.contains("no link named 'flange' for the tip") && e.contains("base, arm"),
        "{e}"
    );
}

#[test]
fn an_unknown_joint_type_is_named() {
    let text = with_joint_edit("revolute", "hinge");
    error_of(
        &text,
        &["<joint name=\"j1\">", "unknown joint type 'hinge'"],
    );
}

#[test]
fn a_joint_to_an_unknown_link_is_named() {
    let text = with_joint_edit(r#"child link="arm""#, r#"child link="arn""#);
    error_of(
        &text,
        &["<joint name=\"j1\"> <child>", "no link named 'arn'"],
    );
}

#[test]
fn a_shape_with_a_zero_size_is_refused() {
    error_of(
        &two_links(r#"<geometry><box size="0.1 0 0.1"/></geometry>"#),
        &["<link name=\"arm\"> <box>", "size must be positive"],
    );
}

#[test]
fn a_xacro_file_is_recognised() {
    let text = "<robot name=\"t\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:macro name=\"m\"/></robot>";
    error_of(text, &["xacro"]);
}

#[test]
fn a_limits_file_naming_an_unknown_joint_is_refused() {
    let dir = TempDir::new("bad-limits");
    let urdf = dir.write("robot.urdf", robot_with(TWO_LINKS, GOOD_JOINT));
    let limits = dir.write("limits.toml", "[joints.j9]\nacceleration = 2.0\n");
    let options = LoadOptions {
        limits: Some(limits),
        ..LoadOptions::default()
    };
    let e = Robot::load(&urdf, &options).unwrap_err().to_string();
    assert!(
        e.contains("limits.toml") && e.contains("[joints.j9]") && e.contains("no joint named 'j9'"),
        "{e}"
    );
}

#[test]
fn a_limits_file_with_a_negative_value_is_refused() {
    let dir = TempDir::new("bad-limits-value");
    let limits = dir.write("limits.toml", "[joints.j1]\nacceleration = -2.0\n");
    let e = loadplan_robot::LimitsFile::read(&limits)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("limits.toml") && e.contains("acceleration must be a positive"),
        "{e}"
    );
}

#[test]
fn limits_come_from_the_urdf_the_file_and_the_defaults() {
    let dir = TempDir::new("limits");
    let urdf = dir.write("robot.urdf", robot_with(TWO_LINKS, GOOD_JOINT));
    let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
    let l = &robot.joints()[0].limits;
    assert_eq!((l.lower, l.upper, l.velocity), (-1.0, 1.0, 1.0));
    assert_eq!(
        (l.acceleration, l.jerk),
        (2.0, 20.0),
        "documented defaults: 2 x velocity, 10 x acceleration"
    );
    assert!(robot.notes().iter().any(|n| n.contains("defaults used")));
    let limits = dir.write("limits.toml", "[joints.j1]\nvelocity = 0.5\njerk = 7.0\n");
    let robot = Robot::load(
        &urdf,
        &LoadOptions {
            limits: Some(limits),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    let l = &robot.joints()[0].limits;
    assert_eq!((l.velocity, l.acceleration, l.jerk), (0.5, 1.0, 7.0));
    assert!(
        robot
            .notes()
            .iter()
            .any(|n| n.contains("velocity 0.5") && n.contains("replaces the URDF's 1"))
    );
}

/// The two-link robot with `inertial` inside its arm link.
fn with_inertial(inertial: &str) -> String {
    robot_with(
        &format!(r#"<link name="base"/><link name="arm">{inertial}</link>"#),
        GOOD_JOINT,
    )
}

#[test]
fn impossible_mass_properties_load_with_a_note_naming_the_element_and_line() {
    for (inertial, expected) in [
        (
            r#"<inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#,
            "the mass is negative",
        ),
        (
            r#"<inertial><mass value="2"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#,
            "not positive definite",
        ),
        (
            r#"<inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial>"#,
            "the two smaller must add up to at least the largest",
        ),
    ] {
        let (_dir, robot) = load_text(&with_inertial(inertial));
        let robot = robot.expect("kinematics never stop on mass properties");
        assert!(
            robot.notes().iter().any(|n| n.contains("robot.urdf:3:")
                && n.contains("<link name=\"arm\"> <inertial>")
                && n.contains(expected)),
            "'{expected}' not among {:?}",
            robot.notes()
        );
        assert!(robot.links()[1].inertial.is_some(), "kept as given");
    }
    // Malformed (not merely impossible) mass properties are still errors, as in urdfdom.
    for (inertial, expected) in [
        (
            r#"<inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0"/></inertial>"#,
            "'izz' attribute is missing",
        ),
        (
            r#"<inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#,
            "<mass> element is missing",
        ),
        (
            r#"<inertial><mass value="heavy"/></inertial>"#,
            "'heavy' is not a finite number",
        ),
    ] {
        let e = error_of(&with_inertial(inertial), &[expected]);
        assert!(e.contains("robot.urdf:"), "{e}");
    }
    // A zero principal moment (an ideal thin rod) and rounding of zero are possible.
    for tensor in [
        r#"ixx="0" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5""#,
        r#"ixx="-4.4e-16" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5""#,
    ] {
        let (_dir, robot) = load_text(&with_inertial(&format!(
            r#"<inertial><mass value="2"/><inertia {tensor}/></inertial>"#
        )));
        let robot = robot.unwrap();
        assert!(
            robot.links()[1].inertial.unwrap().doubt().is_none(),
            "{tensor}"
        );
        assert!(
            !robot.notes().iter().any(|n| n.contains("<inertial>")),
            "{:?}",
            robot.notes()
        );
    }
    // A valid one, its tensor given in a turned frame at the centre of mass.
    let (_dir, robot) = load_text(&with_inertial(
        r#"<inertial><origin xyz="0.1 0 0" rpy="0 0.5 0"/><mass value="2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial>"#,
    ));
    let robot = robot.unwrap();
    let inertial = robot.links()[1].inertial.unwrap();
    assert_eq!(inertial.mass, 2.0);
    assert!((inertial.com.x - 0.1).abs() < 1e-15);
}

#[test]
fn a_negative_effort_is_refused_and_an_effort_of_zero_means_unknown() {
    error_of(
        &with_joint_edit("effort=\"0\"", "effort=\"-5\""),
        &["effort must not be negative"],
    );
    let (_dir, robot) = load_text(&robot_with(TWO_LINKS, GOOD_JOINT));
    let robot = robot.unwrap();
    assert!(robot.joints()[0].limits.effort.is_infinite());
    assert!(
        robot
            .notes()
            .iter()
            .any(|n| n.contains("no effort limit for j1")),
        "{:?}",
        robot.notes()
    );
    let (_dir, robot) = load_text(&with_joint_edit("effort=\"0\"", "effort=\"120\""));
    assert_eq!(robot.unwrap().joints()[0].limits.effort, 120.0);
}
