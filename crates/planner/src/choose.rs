//! From key poses to joint vectors: every IK solution of every key, filtered (within
//! limits, clear of collision by more than the margin), then one per key chosen by
//! dynamic programming over the solution graph.
//!
//! The cost of going from one solution to the next is the weighted joint travel
//! `sum_i |dq_i| / v_i` (seconds at full speed, joint by joint) plus
//! [`BRANCH_FLIP_COST`] per changed shoulder, elbow or wrist flag, so a branch flips only
//! when no sequence without the flip exists.
//!
//! Solutions a turn apart (equal modulo 2 pi on every revolute joint: the same arm
//! shape, as an arm whose joints turn more than once has many of) are thinned: of each
//! shape a pose key keeps the solutions nearest each candidate of the previous key (the
//! first key: nearest the middle of the joint ranges), so the choice sees every shape
//! and the short way to it, not every common turn of all keys at once. A key a linear
//! move starts from keeps them all: the line is tracked from each, and turns apart meet
//! the joint limits at different places along it.
//!
//! A key reached by a linear move has one candidate per candidate of the key before it
//! from which the line can be followed ([`crate::track::track`]): the configuration at
//! its end, with the tracked path. Such a candidate can only follow its own source; the
//! others are dropped with what stopped them, so the choice is among the starts that
//! can follow the line.

use crate::linear::{Line, world_from_base};
use crate::task::{Key, KeyTarget, Motion};
use crate::track::{self, TrackFailure};
use loadplan_collision::{CollisionWorld, WorldWorkspace};
use loadplan_ik::{Branch, IkSolver, Solutions, branch_of};
use loadplan_robot::{Isometry, JointKind, Robot};
use serde::Serialize;

/// Cost of one flipped branch flag: more than any travel, so flips come last.
pub const BRANCH_FLIP_COST: f64 = 1e3;

/// A usable joint vector for one key.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// Joint values, rad (m).
    pub q: Vec<f64>,
    /// Branch label.
    pub branch: Branch,
    /// For a key reached by a linear move: the candidate of the previous key it starts
    /// from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<usize>,
    /// For a key reached by a linear move: the tracked path from the source, each step's
    /// fraction along the line and configuration (the last is `q`).
    #[serde(skip)]
    pub line: Vec<(f64, Vec<f64>)>,
}

/// What IK and the collision filter made of one key.
#[derive(Clone, Debug, Serialize)]
pub struct KeySolutions {
    /// The key's name.
    pub name: String,
    /// Solutions IK returned (within limits) and kept.
    pub found: usize,
    /// Solutions IK returned that were left out: a turn apart from a kept one and
    /// farther from every candidate of the previous key.
    pub turns_left_out: usize,
    /// Of those, how many were closer than the margin to something.
    pub in_collision: usize,
    /// The nearest pair of the best rejected solution (the largest clearance, or the
    /// least penetration), and that clearance: measured when all were rejected or a
    /// linear move starts from this key, where a failure can name it.
    pub nearest_rejection: Option<([String; 2], f64)>,
    /// For a linear move: each candidate of the previous key that cannot follow the line
    /// (its index there) and what stops it.
    pub track_failures: Vec<(usize, TrackFailure)>,
    /// For a linear move: each candidate of the previous key from which the line is
    /// followed to an end closer than the margin to something, with that pair.
    pub end_collisions: Vec<(usize, [String; 2])>,
    /// For a linear move: the line, `T_world_tcp` at its ends.
    #[serde(skip)]
    pub line: Option<Line>,
    /// The usable ones.
    #[serde(skip)]
    pub candidates: Vec<Candidate>,
}

/// The linear move `line` tracked from `start` (by `solver` and the world-to-base and
/// tool transforms of `tracking`): where it ends, that configuration's branch, and the
/// path.
#[allow(clippy::type_complexity)]
fn tracked(
    robot: &Robot,
    (solver, base_from_world, tool, line): (&dyn IkSolver, &Isometry, &Isometry, &Line),
    start: &[f64],
    fk: &mut loadplan_robot::FkWorkspace,
) -> Result<(Vec<f64>, Branch, Vec<(f64, Vec<f64>)>), track::TrackFailure> {
    let path = track::track(robot, solver, base_from_world, tool, line, start)?;
    let q = path.last().expect("a tracked path has steps").1.clone();
    let branch = branch_of(robot, fk, &q);
    Ok((q, branch, path))
}

/// For each of `rejected` (solutions in collision that a report can name), the pair
/// nearest it: the pair of the end of a linear move, and the nearest rejection of the key.
fn name_rejections<'c>(
    world: &CollisionWorld<'_>,
    ws: &mut WorldWorkspace,
    rejected: impl Iterator<Item = &'c Candidate>,
    result: &mut KeySolutions,
) {
    for c in rejected {
        let report = world.clearance(&c.q, 0.0, ws);
        if let (Some(source), Some(n)) = (c.source, &report.nearest) {
            result.end_collisions.push((source, n.pair.clone()));
        }
        if let Some(n) = report.nearest
            && result
                .nearest_rejection
                .as_ref()
                .is_none_or(|r| n.distance > r.1)
        {
            result.nearest_rejection = Some((n.pair, n.distance));
        }
    }
}

/// IK and filtering for every key. The seed of each solve is the previous key's first
/// candidate (the first key's: the middle of the joint ranges). A key reached by a linear
/// move is instead tracked along its line from each candidate of the key before it.
pub fn solve_keys(
    keys: &[Key],
    robot: &Robot,
    world: &CollisionWorld<'_>,
    solver: &dyn IkSolver,
    world_from_root: &Isometry,
    tool: &Isometry,
    ws: &mut WorldWorkspace,
) -> Vec<KeySolutions> {
    let mut fk = robot.workspace();
    let base_from_world = world_from_base(robot, world_from_root).inverse();
    let mut found = Solutions::new(robot.dof());
    let middle: Vec<f64> = robot.active_joints().map(|j| j.limits.middle()).collect();
    let mut seed = middle.clone();
    let turning: Vec<bool> = robot
        .active_joints()
        .map(|j| j.kind != JointKind::Prismatic)
        .collect();
    let mut out: Vec<KeySolutions> = Vec::with_capacity(keys.len());
    for (i, key) in keys.iter().enumerate() {
        let mut result = KeySolutions {
            name: key.name.clone(),
            found: 0,
            turns_left_out: 0,
            in_collision: 0,
            nearest_rejection: None,
            track_failures: Vec::new(),
            end_collisions: Vec::new(),
            line: None,
            candidates: Vec::new(),
        };
        // Each configuration reached.
        let mut reached: Vec<Candidate> = Vec::new();
        let candidate = |q: Vec<f64>, branch, source, line| Candidate {
            q,
            branch,
            source,
            line,
        };
        match (&key.target, key.motion) {
            (KeyTarget::Pose(tcp), Motion::Linear(_)) => {
                let previous = &out[i - 1];
                let from = match &keys[i - 1].target {
                    KeyTarget::Pose(p) => *p,
                    KeyTarget::Joints(q) => {
                        robot.forward(q, &mut fk);
                        world_from_root * fk.link_pose(robot.chain().tip) * tool
                    }
                };
                let line = Line { from, to: *tcp };
                result.line = Some(line);
                let tracking = (solver, &base_from_world, tool, &line);
                for (p, c) in previous.candidates.iter().enumerate() {
                    match tracked(robot, tracking, &c.q, &mut fk) {
                        Ok((q, branch, path)) => reached.push(candidate(q, branch, Some(p), path)),
                        Err(failure) => result.track_failures.push((p, failure)),
                    }
                }
            }
            (KeyTarget::Joints(q), _) => {
                let branch = branch_of(robot, &mut fk, q);
                reached.push(candidate(q.clone(), branch, None, Vec::new()));
            }
            (KeyTarget::Pose(tcp), Motion::Free) => {
                let target = base_from_world * tcp * tool.inverse();
                solver.solve(&target, Some(&seed), &mut found);
                let references: Vec<&[f64]> = match out.last() {
                    Some(p) if !p.candidates.is_empty() => {
                        p.candidates.iter().map(|c| c.q.as_slice()).collect()
                    }
                    _ => vec![middle.as_slice()],
                };
                let kept = if matches!(keys.get(i + 1).map(|k| k.motion), Some(Motion::Linear(_))) {
                    (0..found.len()).collect()
                } else {
                    nearest_turns(&found, &turning, &references)
                };
                result.turns_left_out = found.len() - kept.len();
                for s in kept {
                    reached.push(candidate(
                        found.get(s).to_vec(),
                        found.branch(s),
                        None,
                        Vec::new(),
                    ));
                }
            }
        }
        result.found = reached.len();
        let (clear, rejected): (Vec<Candidate>, Vec<Candidate>) =
            reached.into_iter().partition(|c| world.is_clear(&c.q, ws));
        result.candidates = clear;
        result.in_collision = rejected.len();
        // What is nearest to each rejected solution, where a report can name it: the end
        // of a linear move, a key left with no solution, or one a linear move starts from.
        let named = result.candidates.is_empty()
            || matches!(keys.get(i + 1).map(|k| k.motion), Some(Motion::Linear(_)));
        let named_rejections = rejected.iter().filter(|c| named || c.source.is_some());
        name_rejections(world, ws, named_rejections, &mut result);
        if let Some(c) = result.candidates.first() {
            seed.clone_from(&c.q);
        }
        out.push(result);
    }
    out
}

/// The indices (ascending) of the solutions in `found` that are, among those a turn
/// apart from them (equal modulo 2 pi on each joint where `turning` is true, equal
/// elsewhere), the nearest to some reference in joint travel (the first such when
/// several are as near).
fn nearest_turns(found: &Solutions, turning: &[bool], references: &[&[f64]]) -> Vec<usize> {
    let turn = std::f64::consts::TAU;
    let same_shape = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).zip(turning).all(|((x, y), &t)| {
            let d = x - y;
            let d = if t { d - turn * (d / turn).round() } else { d };
            d.abs() < 1e-6
        })
    };
    let mut shapes: Vec<Vec<usize>> = Vec::new();
    for s in 0..found.len() {
        match shapes
            .iter_mut()
            .find(|members| same_shape(found.get(members[0]), found.get(s)))
        {
            Some(members) => members.push(s),
            None => shapes.push(vec![s]),
        }
    }
    let travel =
        |q: &[f64], r: &[f64]| -> f64 { q.iter().zip(r).map(|(a, b)| (a - b).abs()).sum() };
    let mut keep = vec![false; found.len()];
    for members in &shapes {
        for r in references {
            let nearest = members
                .iter()
                .copied()
                .min_by(|&a, &b| travel(found.get(a), r).total_cmp(&travel(found.get(b), r)))
                .expect("a shape has a member");
            keep[nearest] = true;
        }
    }
    (0..found.len()).filter(|&s| keep[s]).collect()
}

fn flips(a: Branch, b: Branch) -> usize {
    usize::from(a.shoulder != b.shoulder)
        + usize::from(a.elbow != b.elbow)
        + usize::from(a.wrist != b.wrist)
}

/// Weighted joint travel from `a` to `b` (along `b`'s tracked path, for a linear move)
/// plus the cost of flipped branch flags.
fn edge_cost(a: &Candidate, b: &Candidate, weights: &[f64]) -> f64 {
    let step = |x: &[f64], y: &[f64]| -> f64 {
        x.iter()
            .zip(y)
            .zip(weights)
            .map(|((x, y), w)| w * (x - y).abs())
            .sum()
    };
    // A tracked path ends at `b.q`; a free move's is empty.
    let mut last = a.q.as_slice();
    let mut travel = 0.0;
    for q in b.line.iter().map(|(_, q)| q.as_slice()) {
        travel += step(last, q);
        last = q;
    }
    travel += step(last, &b.q);
    travel + BRANCH_FLIP_COST * flips(a.branch, b.branch) as f64
}

/// The `k` cheapest sequences (one candidate index per key), cheapest first, by dynamic
/// programming that keeps the `k` best partial sequences at every candidate.
pub fn best_sequences(keys: &[KeySolutions], weights: &[f64], k: usize) -> Vec<(f64, Vec<usize>)> {
    // best[layer][candidate] = up to k (cost, previous candidate, its rank), ascending.
    let mut best: Vec<Vec<Vec<(f64, usize, usize)>>> = Vec::with_capacity(keys.len());
    best.push(
        keys[0]
            .candidates
            .iter()
            .map(|_| vec![(0.0, usize::MAX, 0)])
            .collect(),
    );
    for layer in 1..keys.len() {
        let previous = &best[layer - 1];
        let row = keys[layer]
            .candidates
            .iter()
            .map(|c| {
                let mut options: Vec<(f64, usize, usize)> = Vec::new();
                for (p, entries) in previous.iter().enumerate() {
                    if c.source.is_some_and(|source| source != p) {
                        continue;
                    }
                    let step = edge_cost(&keys[layer - 1].candidates[p], c, weights);
                    for (rank, e) in entries.iter().enumerate() {
                        options.push((e.0 + step, p, rank));
                    }
                }
                options.sort_by(|a, b| a.0.total_cmp(&b.0));
                options.truncate(k);
                options
            })
            .collect();
        best.push(row);
    }
    let last = keys.len() - 1;
    let mut ends: Vec<(f64, usize, usize)> = best[last]
        .iter()
        .enumerate()
        .flat_map(|(c, entries)| {
            entries
                .iter()
                .enumerate()
                .map(move |(rank, e)| (e.0, c, rank))
        })
        .collect();
    ends.sort_by(|a, b| a.0.total_cmp(&b.0));
    ends.truncate(k);
    ends.into_iter()
        .map(|(cost, mut c, mut rank)| {
            let mut seq = vec![0; keys.len()];
            for layer in (0..keys.len()).rev() {
                seq[layer] = c;
                let (_, p, r) = best[layer][c][rank];
                c = p;
                rank = r;
            }
            (cost, seq)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn of_each_shape_the_turn_nearest_each_reference_is_kept() {
        let branch = Branch {
            shoulder: 1,
            elbow: 1,
            wrist: 1,
        };
        // Shape A: (0.5, 1.0) with every turn of each joint in [-2 pi, 2 pi]; shape B:
        // (-0.5, 2.0) alone; the second joint is prismatic in `turning`'s eyes below.
        let mut found = Solutions::new(2);
        for a in [0.5 - TAU, 0.5, 0.5 + TAU] {
            for b in [1.0 - TAU, 1.0] {
                found.push(&[a, b], branch);
            }
        }
        found.push(&[-0.5, 2.0], branch);
        let q = |i: usize| found.get(i).to_vec();
        // Nearest (6, 0): joint by joint 0.5 + 2 pi and 1.0; nearest (0, -5): 0.5, 1 - 2 pi.
        let kept = nearest_turns(&found, &[true, true], &[&[6.0, 0.0], &[0.0, -5.0]]);
        let kept: Vec<Vec<f64>> = kept.into_iter().map(q).collect();
        assert_eq!(
            kept,
            vec![vec![0.5, 1.0 - TAU], vec![0.5 + TAU, 1.0], vec![-0.5, 2.0]]
        );
        // A prismatic second joint: 1.0 and 1.0 - 2 pi are different shapes, both kept.
        let kept = nearest_turns(&found, &[true, false], &[&[6.0, 0.0]]);
        let kept: Vec<Vec<f64>> = kept.into_iter().map(q).collect();
        assert_eq!(
            kept,
            vec![
                vec![0.5 + TAU, 1.0 - TAU],
                vec![0.5 + TAU, 1.0],
                vec![-0.5, 2.0]
            ]
        );
    }
}
