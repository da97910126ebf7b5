//! The shape of the tree: one root reaching every link, no cycle of mimic joints, the
//! order the joints are visited in, the planning chain, mimic joints and the joints held
//! still.

use super::LoadOptions;
use crate::error::RobotError;
use crate::model::{Chain, Joint, Link};
use std::collections::{HashMap, HashSet};
use std::path::Path;

pub(super) fn topological_order(links: &[Link], joints: &[Joint], root: usize) -> Vec<usize> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (j, joint) in joints.iter().enumerate() {
        children[joint.parent].push(j);
    }
    let mut order = Vec::with_capacity(joints.len());
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        for &j in children[link].iter().rev() {
            order.push(j);
            stack.push(joints[j].child);
        }
    }
    order
}

/// The planning chain the options ask for. When no tip is named, there is no `tool0` and
/// the tree has several leaves, it is an error, unless `options.require_chain` is off:
/// then the chain is empty (the root alone) and `notes` says how to choose one.
pub(super) fn choose_chain(
    links: &[Link],
    joints: &[Joint],
    root: usize,
    path: &Path,
    options: &LoadOptions,
    notes: &mut Vec<String>,
) -> Result<Chain, RobotError> {
    let find = |role: &'static str, name: &str| {
        links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| RobotError::UnknownLink {
                path: path.to_path_buf(),
                role,
                name: name.to_string(),
                available: links
                    .iter()
                    .map(|l| l.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    };
    let base = match &options.base {
        Some(name) => find("base", name)?,
        None => root,
    };
    let tip = match &options.tip {
        Some(name) => find("tip", name)?,
        None => match links.iter().position(|l| l.name == "tool0") {
            Some(t) => t,
            None => {
                let parents: HashSet<usize> = joints.iter().map(|j| j.parent).collect();
                let leaves: Vec<usize> =
                    (0..links.len()).filter(|l| !parents.contains(l)).collect();
                match leaves.as_slice() {
                    [one] => *one,
                    _ => {
                        let message = format!(
                            "there is no 'tool0' link and {} leaf links ({}): name the tip with --tip LINK",
                            leaves.len(),
                            leaves
                                .iter()
                                .map(|&l| links[l].name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        );
                        if options.require_chain {
                            return Err(RobotError::Chain {
                                path: path.to_path_buf(),
                                message,
                            });
                        }
                        notes.push(format!("no planning chain chosen: {message}"));
                        return Ok(Chain {
                            base,
                            tip: base,
                            joints: Vec::new(),
                            active: Vec::new(),
                        });
                    }
                }
            }
        },
    };
    let mut path_joints = Vec::new();
    let mut current = tip;
    while current != base {
        match links[current].parent_joint {
            Some(j) => {
                path_joints.push(j);
                current = joints[j].parent;
            }
            None => {
                return Err(RobotError::Chain {
                    path: path.to_path_buf(),
                    message: format!(
                        "the base link '{}' is not above the tip link '{}' in the tree; choose a base on the \
                         path from the root '{}' to the tip",
                        links[base].name, links[tip].name, links[root].name
                    ),
                });
            }
        }
    }
    path_joints.reverse();
    let active = path_joints
        .iter()
        .copied()
        .filter(|&j| joints[j].kind.is_movable() && joints[j].mimic.is_none())
        .collect();
    Ok(Chain {
        base,
        tip,
        joints: path_joints,
        active,
    })
}

/// Mimic joints ordered so that a mimic of a mimic comes after the joint it follows.
pub(super) fn mimic_order(joints: &[Joint]) -> Vec<usize> {
    fn visit(j: usize, joints: &[Joint], done: &mut [bool], order: &mut Vec<usize>) {
        if done[j] {
            return;
        }
        done[j] = true;
        if let Some(m) = &joints[j].mimic {
            visit(m.joint, joints, done, order);
            order.push(j);
        }
    }
    let mut done = vec![false; joints.len()];
    let mut order = Vec::new();
    for j in 0..joints.len() {
        visit(j, joints, &mut done, &mut order);
    }
    order
}

/// Positions of movable joints that the chain does not command and that follow no
/// joint: 0, or the nearest limit when 0 is outside the range. Each is noted.
pub(super) fn held_positions(joints: &[Joint], chain: &Chain, notes: &mut Vec<String>) -> Vec<f64> {
    let mut held = vec![0.0; joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        if !joint.kind.is_movable() || joint.mimic.is_some() || chain.active.contains(&j) {
            continue;
        }
        held[j] = 0.0_f64.clamp(joint.limits.lower, joint.limits.upper);
        notes.push(format!(
            "joint '{}' is not on the planning chain: held at {}",
            joint.name, held[j]
        ));
    }
    held
}

/// One root, and every link reached from it.
pub(super) fn check_tree(
    reader: &super::read::Reader<'_, '_>,
    root: roxmltree::Node<'_, '_>,
    link_names: &HashMap<String, usize>,
    parent_of: &HashMap<String, (String, String)>,
) -> Result<(), RobotError> {
    let mut roots: Vec<&String> = link_names
        .keys()
        .filter(|l| !parent_of.contains_key(*l))
        .collect();
    roots.sort_by_key(|l| link_names[*l]);
    match roots.len() {
        0 if link_names.is_empty() => {
            return Err(reader.invalid(root, "the robot has no links".into()));
        }
        0 => {
            return Err(reader.invalid(
                root,
                "every link is the child of a joint, so the joints form a cycle: one link must be the root".into(),
            ));
        }
        1 => {}
        _ => {
            return Err(reader.invalid(
                root,
                format!(
                    "{} root links ({}): every link but one must be the child of a joint; connect them",
                    roots.len(),
                    roots.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    let mut reached: HashSet<&str> = HashSet::from([roots[0].as_str()]);
    loop {
        let before = reached.len();
        for (child, (_, parent)) in parent_of {
            if reached.contains(parent.as_str()) {
                reached.insert(child.as_str());
            }
        }
        if reached.len() == before {
            break;
        }
    }
    if reached.len() != link_names.len() {
        let mut cycle: Vec<&str> = link_names
            .keys()
            .map(String::as_str)
            .filter(|l| !reached.contains(l))
            .collect();
        cycle.sort_by_key(|l| link_names[*l]);
        return Err(reader.invalid(
            root,
            format!(
                "links {} form a cycle of joints, apart from the root '{}'",
                cycle.join(", "),
                roots[0]
            ),
        ));
    }
    Ok(())
}

pub(super) fn check_mimic_cycles(
    reader: &super::read::Reader<'_, '_>,
    joints: &[roxmltree::Node<'_, '_>],
) -> Result<(), RobotError> {
    let follows: HashMap<&str, &str> = joints
        .iter()
        .filter_map(|j| {
            let m = j.children().find(|n| n.has_tag_name("mimic"))?;
            Some((j.attribute("name")?, m.attribute("joint")?))
        })
        .collect();
    for node in joints {
        let Some(start) = node.attribute("name").filter(|n| follows.contains_key(n)) else {
            continue;
        };
        let mut seen = HashSet::from([start]);
        let mut current = start;
        while let Some(next) = follows.get(current) {
            if !seen.insert(next) {
                return Err(reader.invalid(
                    *node,
                    format!("mimic joints follow each other in a cycle through '{start}'"),
                ));
            }
            current = next;
        }
    }
    Ok(())
}
