//! `loadplan srdf` end to end, on an arm whose contacts are known in closed form.

mod common;

use common::{Run, expect_bad_input, loadplan};
use loadplan_testkit::TempDir;
use std::path::Path;

/// `loadplan srdf --robot URDF` with `args`.
fn run_srdf(urdf: &Path, args: &[&str]) -> Run {
    let mut all = vec!["srdf", "--robot", urdf.to_str().unwrap()];
    all.extend_from_slice(args);
    loadplan(&all)
}

/// Two joints about the same vertical axis through the origin. `base` holds a 0.1 m cube
/// at the origin and one at (0.5, 0, 0); `arm` (joint 1) a 5 cm ball at (0.5, 0, 0.3)
/// in its frame; `tip` (joint 2, on `arm`) a 5 cm ball at (0.5, 0, 0); `hub` (fixed on
/// `tip`) a 5 cm ball at the origin. So, with `s = q1 + q2`:
/// - `hub` sits inside base's origin cube in every configuration: Always;
/// - `arm`'s ball stays 0.3 m above the plane of the others and 0.5 m from the axis:
///   `arm`/`hub` Never (0.5 m apart at least), `arm`/`base` and `arm`/`tip` Adjacent;
/// - `tip`'s ball touches the outer cube where its centre `(0.5 cos s, 0.5 sin s)` is
///   within 5 cm of the cube, so at the default pose (s = 0) and for |s| up to about
///   0.2 rad, not always: it stays enabled, with a note;
/// - `tip`/`hub`: Adjacent (a fixed joint).
const ARM: &str = r#"<robot name="two_turns">
  <link name="base">
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
    <collision><origin xyz="0.5 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="arm"><collision><origin xyz="0.5 0 0.3"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="hub"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" velocity="1" effort="1"/></joint>
  <joint name="fix" type="fixed"><parent link="tip"/><child link="hub"/></joint>
</robot>
"#;

/// The signed distance of tip's ball from base's outer cube at `q` (closed form: a ball
/// against an axis-aligned box).
fn tip_gap(q: &[f64]) -> f64 {
    let s = q[0] + q[1];
    let (x, y) = (0.5 * s.cos(), 0.5 * s.sin());
    let dx = ((x - 0.5).abs() - 0.05).max(0.0);
    let dy = (y.abs() - 0.05).max(0.0);
    dx.hypot(dy) - 0.05
}

#[test]
fn srdf_disables_adjacent_always_and_never_pairs_and_keeps_default_contacts() {
    let dir = TempDir::new("srdf");
    let urdf = dir.write("arm.urdf", ARM);
    let run = run_srdf(&urdf, &["--samples", "2000"]).expect_code(0);
    let pairs: Vec<(String, String, String)> = roxmltree::Document::parse(&run.stdout)
        .unwrap()
        .descendants()
        .filter(|n| n.has_tag_name("disable_collisions"))
        .map(|n| {
            let a = |k| n.attribute(k).unwrap().to_string();
            (a("link1"), a("link2"), a("reason"))
        })
        .collect();
    let expected: Vec<(String, String, String)> = [
        ("arm", "base", "Adjacent"),
        ("arm", "hub", "Never"),
        ("arm", "tip", "Adjacent"),
        ("base", "hub", "Always"),
        ("hub", "tip", "Adjacent"),
    ]
    .iter()
    .map(|(a, b, r)| (a.to_string(), b.to_string(), r.to_string()))
    .collect();
    assert_eq!(pairs, expected, "{}", run.stdout);
    assert!(
        run.stderr
            .contains("base / tip are in contact at the default pose"),
        "{}",
        run.stderr
    );
    // The same seed gives the same file; --out writes it, and check reads it as any SRDF.
    let again = run_srdf(&urdf, &["--samples", "2000"]);
    assert_eq!(again.stdout, run.stdout);
    let srdf = dir.path().join("arm.srdf");
    run_srdf(
        &urdf,
        &["--samples", "2000", "--out", srdf.to_str().unwrap()],
    )
    .expect_code(0);
    assert_eq!(std::fs::read_to_string(&srdf).unwrap(), run.stdout);
    let scene = dir.write("empty.toml", "name = \"empty\"\n");
    let clear = loadplan(&[
        "clearance",
        "--robot",
        urdf.to_str().unwrap(),
        "--scene",
        scene.to_str().unwrap(),
        "--srdf",
        srdf.to_str().unwrap(),
        "--joints",
        "1.5,1.5",
    ]);
    assert!(clear.stdout.starts_with("clear"), "{}", clear.stdout);
}

#[test]
fn srdf_audit_finds_a_disabled_pair_that_collides_with_a_configuration_where_it_does() {
    let dir = TempDir::new("srdf-audit");
    let urdf = dir.write("arm.urdf", ARM);
    let srdf = dir.write(
        "bad.srdf",
        r#"<robot name="two_turns">
  <disable_collisions link1="arm" link2="hub" reason="Never"/>
  <disable_collisions link1="base" link2="tip" reason="Never"/>
</robot>
"#,
    );
    let run = run_srdf(
        &urdf,
        &["--audit", srdf.to_str().unwrap(), "--samples", "2000"],
    )
    .expect_code(1);
    let findings: Vec<&str> = run
        .stdout
        .lines()
        .filter(|l| l.contains("are in contact ("))
        .collect();
    assert_eq!(findings.len(), 1, "{}", run.stdout);
    assert!(
        findings[0].contains(":3: base / tip (Never)"),
        "{}",
        findings[0]
    );
    // The configuration given is one where the closed form puts the ball on the cube.
    let q: Vec<f64> = findings[0]
        .rsplit(' ')
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(tip_gap(&q) <= 1e-6, "{q:?}: {}", tip_gap(&q));
    assert!(
        run.stdout.contains("1 of 2 disabled pairs"),
        "{}",
        run.stdout
    );
    // An SRDF whose pairs never collide passes.
    let good = dir.write(
        "good.srdf",
        r#"<robot name="two_turns"><disable_collisions link1="arm" link2="hub" reason="Never"/></robot>"#,
    );
    run_srdf(
        &urdf,
        &["--audit", good.to_str().unwrap(), "--samples", "500"],
    )
    .expect_code(0);
    expect_bad_input(
        &["srdf", "--robot", urdf.to_str().unwrap(), "--samples", "0"],
        &["samples"],
    );
}

#[test]
fn a_plan_blocked_by_two_overlapping_links_points_to_srdf_and_plans_with_its_output() {
    let dir = TempDir::new("srdf-plan");
    let urdf = dir.write("arm.urdf", ARM);
    dir.write("empty.toml", "name = \"empty\"\n");
    let task = dir.write(
        "task.toml",
        r#"robot = "arm.urdf"
scene = "empty.toml"

[[key]]
name = "a"
joints = [1.0, 1.0]

[[key]]
name = "b"
joints = [1.5, 1.5]
"#,
    );
    let out = dir.path().join("out");
    let run = loadplan(&[
        "plan",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(1);
    // `hub` sits in base's cube in every configuration.
    assert!(
        run.stdout.contains("base and hub") && run.stdout.contains("loadplan srdf --robot URDF"),
        "{}",
        run.stdout
    );
    // With the pairs `loadplan srdf` disables, the same task plans.
    let srdf = dir.path().join("arm.srdf");
    run_srdf(
        &urdf,
        &["--samples", "2000", "--out", srdf.to_str().unwrap()],
    )
    .expect_code(0);
    let with_srdf = dir.write(
        "with_srdf.toml",
        std::fs::read_to_string(&task).unwrap().replace(
            "scene = \"empty.toml\"\n",
            "scene = \"empty.toml\"\nsrdf = \"arm.srdf\"\n",
        ),
    );
    loadplan(&[
        "plan",
        with_srdf.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
}

/// The shared UR5's SRDF (from its vendor's MoveIt config) marks pairs "Never" in
/// collision that collide on its own collision meshes: an independent sampling of those
/// meshes found four (`base_link_inertia` with `upper_arm_link` and `wrist_1_link`,
/// `shoulder_link` with `wrist_1_link` and `wrist_2_link`). The audit finds the same four,
/// and the SRDF that `loadplan srdf` writes for the arm disables none of them.
#[test]
fn the_shared_ur5s_srdf_audit_finds_its_four_colliding_never_pairs() {
    let Some(shared) = loadplan_testkit::shared_robots() else {
        return;
    };
    let urdf = shared.join("ur5/ur5.urdf");
    let run = run_srdf(
        &urdf,
        &["--audit", shared.join("ur5/ur5.srdf").to_str().unwrap()],
    )
    .expect_code(1);
    let mut flagged: Vec<String> = run
        .stdout
        .lines()
        .filter(|l| l.contains("are in contact ("))
        .map(|l| {
            l.split(": ")
                .nth(1)
                .unwrap()
                .split(" (")
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    flagged.sort();
    let four = [
        "base_link_inertia / upper_arm_link",
        "base_link_inertia / wrist_1_link",
        "shoulder_link / wrist_1_link",
        "shoulder_link / wrist_2_link",
    ];
    assert_eq!(flagged, four, "{}", run.stdout);
    let written = run_srdf(&urdf, &[]).expect_code(0);
    for pair in four {
        let (a, b) = pair.split_once(" / ").unwrap();
        assert!(
            !written
                .stdout
                .contains(&format!("link1=\"{a}\" link2=\"{b}\"")),
            "{pair} is disabled:\n{}",
            written.stdout
        );
    }
}
