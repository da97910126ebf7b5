//! The shape of the tree, once the document is checked ([`super::document`]): the order
//! the joints are visited in, the planning chain, the order of mimic joints and the joints
//! held still.

use super::LoadOptions;
use crate::error::RobotError;
use crate::model::{Chain, Joint, Link};
use std::collections::HashSet;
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
