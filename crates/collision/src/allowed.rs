//! Which pairs a collision world never checks, and why: those the scene allows (its
//! `[[allow]]` entries and a PlanningScene's allowed collision matrix), the SRDF's disabled
//! pairs, an attached object with its link and touch links, and link pairs that cannot
//! move relative to each other or are adjacent. Pairs are keyed by their two names in
//! order; the first reason found is kept.

use crate::bodies::Body;
use crate::scene::Scene;
use crate::srdf::DisabledPair;
use loadplan_robot::{FileError, Robot};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

/// The allowed pairs by name (borrowed from the robot, the scene, the SRDF and the
/// bodies), with their reasons.
pub(crate) type AllowedMap<'a> = BTreeMap<(&'a str, &'a str), String>;

/// The key of the pair `a`, `b`: the two names in order.
pub(crate) fn key<'a>(a: &'a str, b: &'a str) -> (&'a str, &'a str) {
    if a <= b { (a, b) } else { (b, a) }
}

/// The allowed pairs of `robot` (its link bodies and attached objects `bodies`, the
/// attached ones at `attached_at`) in `scene` with the SRDF's pairs `srdf` (and its file),
/// and the notes about allowed-matrix entries that name nothing here. An `[[allow]]` entry
/// or an SRDF pair that names nothing is an error. With `structural`, adjacent and rigidly
/// connected link pairs are allowed too.
pub(crate) fn allowed_pairs<'a>(
    robot: &'a Robot,
    scene: &'a Scene,
    srdf: (&'a [DisabledPair], Option<&Path>),
    bodies: &'a [Body],
    attached_at: &[usize],
    structural: bool,
) -> Result<(AllowedMap<'a>, Vec<String>), FileError> {
    let mut allowed = AllowedMap::new();
    let known: HashSet<&str> = robot
        .links()
        .iter()
        .map(|l| l.name.as_str())
        .chain(scene.obstacles.iter().map(|o| o.name.as_str()))
        .chain(scene.attached.iter().map(|a| a.object.name.as_str()))
        .collect();
    let notes = scene_allowed(robot, scene, &known, &mut allowed)?;
    srdf_allowed(robot, srdf, &mut allowed)?;
    for (k, a) in scene.attached.iter().enumerate() {
        let own = &robot.links()[bodies[attached_at[k]].link].name;
        allowed
            .entry(key(&a.object.name, own))
            .or_insert_with(|| "attached".into());
        for t in &a.touch_links {
            allowed
                .entry(key(&a.object.name, t))
                .or_insert_with(|| "touch link".into());
        }
    }
    if structural {
        structural_allowed(robot, bodies, &mut allowed);
    }
    Ok((allowed, notes))
}

/// The scene's `[[allow]]` pairs (each must name `known` things) and its allowed
/// collision matrix's (those that name something unknown are left out, with a note).
fn scene_allowed<'a>(
    robot: &Robot,
    scene: &'a Scene,
    known: &HashSet<&str>,
    allowed: &mut AllowedMap<'a>,
) -> Result<Vec<String>, FileError> {
    for (a, b) in &scene.allowed {
        for n in [a, b] {
            if !known.contains(n.as_str()) {
                return Err(FileError::Invalid {
                    path: scene.source.clone(),
                    element: format!("[[allow]] {a} / {b}"),
                    message: format!("'{n}' is neither a robot link nor an object of the scene"),
                });
            }
        }
        allowed.entry(key(a, b)).or_insert_with(|| "scene".into());
    }
    let mut notes = Vec::new();
    let (known_pairs, left_out): (Vec<_>, Vec<_>) = scene
        .matrix_allowed
        .iter()
        .partition(|(a, b)| known.contains(a.as_str()) && known.contains(b.as_str()));
    for (a, b) in known_pairs {
        allowed
            .entry(key(a, b))
            .or_insert_with(|| "scene matrix".into());
    }
    if let Some((a, b)) = left_out.first() {
        notes.push(format!(
            "{}: {} allowed pair(s) of allowed_collision_matrix name something that is neither a link of robot '{}' nor an object of the scene (such as '{a}' / '{b}'), and are left out",
            scene.source.display(),
            left_out.len(),
            robot.name()
        ));
    }
    Ok(notes)
}

/// The SRDF's disabled pairs; one that names no link of `robot` is an error.
fn srdf_allowed<'a>(
    robot: &Robot,
    (srdf, srdf_path): (&'a [DisabledPair], Option<&Path>),
    allowed: &mut AllowedMap<'a>,
) -> Result<(), FileError> {
    for p in srdf {
        for n in [&p.link1, &p.link2] {
            if robot.link_index(n).is_none() {
                return Err(FileError::Invalid {
                    path: srdf_path.map(|p| p.to_path_buf()).unwrap_or_default(),
                    element: format!(
                        "line {}: <disable_collisions link1=\"{}\" link2=\"{}\">",
                        p.line, p.link1, p.link2
                    ),
                    message: format!(
                        "'{n}' is not a link of robot '{}': is this the SRDF of another robot?",
                        robot.name()
                    ),
                });
            }
        }
        allowed
            .entry(key(&p.link1, &p.link2))
            .or_insert_with(|| format!("srdf: {}", p.reason));
    }
    Ok(())
}

/// Body pairs with no movable joint between their links ("rigidly connected") and pairs
/// of a link and its parent through one joint ("adjacent").
fn structural_allowed<'a>(robot: &Robot, bodies: &'a [Body], allowed: &mut AllowedMap<'a>) {
    // Each body's joints from the root, found once.
    let paths: Vec<Vec<usize>> = bodies
        .iter()
        .map(|b| robot.joints_to_link(b.link))
        .collect();
    for i in 0..bodies.len() {
        for j in i + 1..bodies.len() {
            let (la, lb) = (bodies[i].link, bodies[j].link);
            // The joints on the tree path between the two links: both ways from their
            // common ancestor.
            let (pa, pb) = (&paths[i], &paths[j]);
            let common = pa.iter().zip(pb).take_while(|(x, y)| x == y).count();
            let between = pa[common..].iter().chain(&pb[common..]);
            let movable = between
                .clone()
                .filter(|&&jt| robot.joints()[jt].kind.is_movable())
                .count();
            let adjacent = robot.links()[la]
                .parent_joint
                .is_some_and(|p| robot.joints()[p].parent == lb)
                || robot.links()[lb]
                    .parent_joint
                    .is_some_and(|p| robot.joints()[p].parent == la);
            let reason = if movable == 0 {
                Some("rigidly connected")
            } else if adjacent && between.count() == 1 {
                Some("adjacent")
            } else {
                None
            };
            if let Some(r) = reason {
                allowed
                    .entry(key(&bodies[i].name, &bodies[j].name))
                    .or_insert_with(|| r.into());
            }
        }
    }
}
