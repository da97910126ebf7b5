//! The xacro processor against ROS's own: Universal Robots' description for every
//! `ur_type`, expanded and compared with the reference expansion in `../shared/xacro`
//! as XML (elements, attributes and numbers; not whitespace or comments), and the forward
//! kinematics of both.

use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, TestRng};
use std::path::{Path, PathBuf};

const TYPES: [&str; 9] = [
    "ur3", "ur3e", "ur5", "ur5e", "ur10", "ur10e", "ur16e", "ur20", "ur30",
];

fn xacro_folder() -> Option<PathBuf> {
    let robots = tk::shared_robots()?;
    Some(robots.join("../xacro"))
}

/// Whether two attribute values are the same: equal text, or the same numbers.
fn same_value(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    let numbers = |s: &str| -> Option<Vec<f64>> {
        s.split_whitespace()
            .map(|t| t.parse::<f64>().ok())
            .collect()
    };
    match (numbers(a), numbers(b)) {
        (Some(x), Some(y)) if x.len() == y.len() && !x.is_empty() => x
            .iter()
            .zip(&y)
            .all(|(p, q)| (p - q).abs() <= 1e-12 * p.abs().max(q.abs()).max(1.0)),
        _ => false,
    }
}

/// The differences between two element trees (element order, names, attributes, text).
fn compare(
    a: roxmltree::Node<'_, '_>,
    b: roxmltree::Node<'_, '_>,
    path: &str,
    out: &mut Vec<String>,
) {
    let here = format!("{path}/{}", a.tag_name().name());
    if a.tag_name().name() != b.tag_name().name() {
        out.push(format!(
            "{here}: <{}> against <{}>",
            a.tag_name().name(),
            b.tag_name().name()
        ));
        return;
    }
    let mut names_a: Vec<&str> = a.attributes().map(|x| x.name()).collect();
    let mut names_b: Vec<&str> = b.attributes().map(|x| x.name()).collect();
    names_a.sort_unstable();
    names_b.sort_unstable();
    if names_a != names_b {
        out.push(format!(
            "{here}: attributes {names_a:?} against {names_b:?}"
        ));
    }
    for attr in a.attributes() {
        if let Some(other) = b.attribute(attr.name())
            && !same_value(attr.value(), other)
        {
            out.push(format!(
                "{here} @{}: '{}' against '{other}'",
                attr.name(),
                attr.value()
            ));
        }
    }
    let text = |n: roxmltree::Node<'_, '_>| -> String {
        n.children()
            .filter(|c| c.is_text())
            .filter_map(|c| c.text())
            .collect::<String>()
            .trim()
            .to_string()
    };
    if !same_value(&text(a), &text(b)) {
        out.push(format!("{here}: text '{}' against '{}'", text(a), text(b)));
    }
    let ca: Vec<_> = a.children().filter(|c| c.is_element()).collect();
    let cb: Vec<_> = b.children().filter(|c| c.is_element()).collect();
    if ca.len() != cb.len() {
        out.push(format!(
            "{here}: {} children against {}",
            ca.len(),
            cb.len()
        ));
    }
    for (x, y) in ca.iter().zip(&cb) {
        let name = x
            .attribute("name")
            .map(|n| format!("[{n}]"))
            .unwrap_or_default();
        compare(*x, *y, &format!("{here}{name}"), out);
    }
}

fn expand(folder: &Path, ur_type: &str) -> String {
    loadplan_robot::xacro::expand(
        &folder.join("ur_description/urdf/ur.urdf.xacro"),
        &[
            ("ur_type".into(), ur_type.into()),
            ("name".into(), ur_type.into()),
        ],
        &[folder.to_path_buf()],
    )
    .unwrap_or_else(|e| panic!("{ur_type}: {e}"))
    .urdf
}

#[test]
fn every_ur_type_expands_to_the_reference_expansion() {
    let Some(folder) = xacro_folder() else {
        return;
    };
    for ur_type in TYPES {
        let ours = expand(&folder, ur_type);
        let reference =
            std::fs::read_to_string(folder.join(format!("expected/{ur_type}.urdf"))).unwrap();
        let (a, b) = (
            roxmltree::Document::parse(&ours).unwrap(),
            roxmltree::Document::parse(&reference).unwrap(),
        );
        let mut differences = Vec::new();
        compare(a.root_element(), b.root_element(), "", &mut differences);
        assert!(
            differences.is_empty(),
            "{ur_type}: {} differences:\n{}",
            differences.len(),
            differences.join("\n")
        );
    }
}

#[test]
fn every_ur_type_has_the_forward_kinematics_of_its_reference_expansion() {
    let Some(folder) = xacro_folder() else {
        return;
    };
    let options = LoadOptions {
        package_paths: vec![folder.clone()],
        tip: Some("tool0".into()),
        ..LoadOptions::default()
    };
    let mut rng = TestRng::new(5);
    for ur_type in TYPES {
        let xacro = folder.join("ur_description/urdf/ur.urdf.xacro");
        let ours = Robot::load(
            &xacro,
            &LoadOptions {
                xacro_args: vec![
                    ("ur_type".into(), ur_type.into()),
                    ("name".into(), ur_type.into()),
                ],
                ..options.clone()
            },
        )
        .unwrap_or_else(|e| panic!("{ur_type}: {e}"));
        let reference = Robot::load(&folder.join(format!("expected/{ur_type}.urdf")), &options)
            .unwrap_or_else(|e| panic!("{ur_type}: {e}"));
        assert_eq!(ours.dof(), 6);
        assert_eq!(ours.active_joint_names(), reference.active_joint_names());
        let (mut wa, mut wb) = (ours.workspace(), reference.workspace());
        for _ in 0..50 {
            let q: Vec<f64> = (0..6).map(|_| rng.range(-3.0, 3.0)).collect();
            ours.forward(&q, &mut wa);
            reference.forward(&q, &mut wb);
            for l in 0..ours.links().len() {
                let (a, b) = (wa.link_pose(l), wb.link_pose(l));
                let dp = (a.translation.vector - b.translation.vector).norm();
                assert!(
                    dp < 1e-12 && a.rotation.angle_to(&b.rotation) < 1e-12,
                    "{ur_type}"
                );
            }
        }
    }
}
