//! Joint-space RRT-Connect (Kuffner and LaValle, 2000) with a dynamic domain (Yershova,
//! Jaillet, Simeon and LaValle, 2005) and balanced trees, as VAMP runs it, then
//! shortcutting and smoothing, for repair. Nearest nodes come from [`crate::nearest`].
//! Edges are straight lines in joint space, each proven clear by the certified edge check
//! ([`CollisionWorld::edge_clear`]: the bodies' spheres, then the exact geometry where
//! they do not prove it); every random draw comes from a generator seeded by the task.

use crate::nearest::{Nearest, distance};
use loadplan_collision::{CollisionWorld, SegmentOptions, SegmentResult, WorldWorkspace};
use loadplan_robot::Robot;
use rand::{RngExt, SeedableRng};

/// Settings of [`connect`]: a work budget, so the same input gives the same path on any
/// machine. The defaults solve MotionBenchMaker's cages (see the `mbm` bench).
#[derive(Clone, Debug, PartialEq)]
pub struct RrtOptions {
    /// The longest extension: its Euclidean length in joint space, rad (m), as VAMP's
    /// range (see [`crate::nearest`]).
    pub step: f64,
    /// Samples before giving up.
    pub samples: usize,
    /// Shortcut attempts on the path found.
    pub shortcuts: usize,
    /// Rounds of smoothing after shortcutting (see [`connect`]).
    pub smoothing: usize,
    /// Seed of the random draws.
    pub seed: u64,
}

impl Default for RrtOptions {
    fn default() -> Self {
        Self {
            step: 1.0,
            samples: 20_000,
            shortcuts: 80,
            smoothing: 5,
            seed: 1,
        }
    }
}

/// What the search did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RrtStats {
    /// Random samples drawn.
    pub samples: usize,
    /// Samples skipped by the dynamic domain: farther from their nearest node than its
    /// radius, so that no edge was checked for them.
    pub outside_domain: usize,
    /// Times the search started again from its roots after [`STALL_SAMPLES`] samples
    /// that added no node.
    pub restarts: usize,
    /// Nodes in both trees.
    pub nodes: usize,
    /// Edges checked.
    pub edges_checked: usize,
    /// Waypoints removed by shortcutting.
    pub removed_by_shortcuts: usize,
    /// How close the two trees came, rad (m): the joint-space [`distance`] between the
    /// nearest nodes of a connection that was blocked (0 once they connect; none
    /// when no connection was tried).
    pub closest_approach: Option<f64>,
    /// The checked pair that blocked the most edges, and how many.
    pub blocked_most: Option<([String; 2], usize)>,
}

struct Edges<'a, 'r> {
    world: &'a CollisionWorld<'r>,
    ws: &'a mut WorldWorkspace,
    checked: usize,
    options: SegmentOptions,
    /// Per checked pair of the world, the edges it blocked.
    blocked: Vec<usize>,
}

impl Edges<'_, '_> {
    /// True when the straight joint-space segment from `a` to `b` is certified clear.
    fn clear(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.checked += 1;
        match self.world.edge_clear(a, b, &self.options, self.ws) {
            SegmentResult::Clear => true,
            SegmentResult::Blocked { pair, .. } => {
                self.blocked[pair] += 1;
                false
            }
            SegmentResult::Unproven => false,
        }
    }

    /// The pair that blocked the most edges, and how many (the first such pair).
    fn blocked_most(&self) -> Option<([String; 2], usize)> {
        let (pair, &n) = self
            .blocked
            .iter()
            .enumerate()
            .rev()
            .max_by_key(|(_, n)| **n)?;
        (n > 0).then(|| (self.world.pair_names(pair), n))
    }
}

/// The box that [`connect`] samples, as (lower, upper) per active joint of `robot`: each
/// joint's whole range, wherever it lies (past +-pi, or wider than a turn); a joint
/// without limits (continuous) over the values of `starts` and `goals` widened by half a
/// turn on either side, so that every angle is sampled and every root lies inside.
pub fn sampling_bounds(
    robot: &Robot,
    starts: &[Vec<f64>],
    goals: &[Vec<f64>],
) -> (Vec<f64>, Vec<f64>) {
    let half_turn = std::f64::consts::PI;
    robot
        .active_joints()
        .enumerate()
        .map(|(j, joint)| {
            let roots = starts.iter().chain(goals).map(|q| q[j]);
            let low = roots.clone().fold(f64::INFINITY, f64::min);
            let high = roots.fold(f64::NEG_INFINITY, f64::max);
            let (lower, upper) = (joint.limits.lower, joint.limits.upper);
            (
                if lower.is_finite() {
                    lower
                } else {
                    low - half_turn
                },
                if upper.is_finite() {
                    upper
                } else {
                    high + half_turn
                },
            )
        })
        .unzip()
}

/// Moves from `from` toward `to` by a joint-space [`distance`] of at most `step`.
fn toward(from: &[f64], to: &[f64], step: f64) -> Vec<f64> {
    let d = distance(from, to);
    if d <= step {
        return to.to_vec();
    }
    let f = step / d;
    from.iter().zip(to).map(|(a, b)| a + f * (b - a)).collect()
}

/// Dynamic domain (Yershova et al., ICRA 2005, as VAMP sets it): the radius, in steps,
/// that a node gets when an extension from it first fails; a sample farther than its
/// nearest node's radius is skipped.
const DOMAIN_RADIUS: f64 = 4.0;
/// The smallest radius, in steps.
const DOMAIN_MIN_RADIUS: f64 = 1.0;
/// How much a radius widens after a success and narrows after a failure.
const DOMAIN_ALPHA: f64 = 1e-4;

/// A search whose trees gain no node in this many samples in a row starts again from its
/// roots, with fresh trees and dynamic domains (the random draws go on): trees stuck at
/// a root in near contact, where nearly every extension is blocked and the domain has
/// shrunk to its least, rarely get out, while a fresh start often does.
pub const STALL_SAMPLES: usize = 5_000;

/// A forest: every root is its own parent. Each node has a dynamic-domain radius
/// (infinite until an extension from it fails). Its nodes are found by [`Nearest`].
struct Tree {
    nodes: Nearest,
    parents: Vec<usize>,
    radii: Vec<f64>,
}

impl Tree {
    fn rooted_at(roots: &[Vec<f64>]) -> Tree {
        let mut nodes = Nearest::new();
        for root in roots {
            nodes.push(root.clone());
        }
        Tree {
            nodes,
            parents: (0..roots.len()).collect(),
            radii: vec![f64::INFINITY; roots.len()],
        }
    }

    fn push(&mut self, q: Vec<f64>, parent: usize) -> usize {
        self.parents.push(parent);
        self.radii.push(f64::INFINITY);
        self.nodes.push(q)
    }

    /// The node nearest `q` and its joint-space [`distance`].
    fn nearest(&self, q: &[f64]) -> (usize, f64) {
        self.nodes.nearest(q)
    }

    fn node(&self, i: usize) -> &[f64] {
        self.nodes.point(i)
    }

    /// After an extension from `node`: a success widens a finite radius by
    /// [`DOMAIN_ALPHA`]; a failure sets an infinite one to [`DOMAIN_RADIUS`] steps, or
    /// narrows it by that fraction, to at least [`DOMAIN_MIN_RADIUS`] steps.
    fn adapt(&mut self, node: usize, clear: bool, step: f64) {
        let r = &mut self.radii[node];
        *r = match (clear, r.is_finite()) {
            (true, true) => *r * (1.0 + DOMAIN_ALPHA),
            (true, false) => f64::INFINITY,
            (false, false) => DOMAIN_RADIUS * step,
            (false, true) => (*r * (1.0 - DOMAIN_ALPHA)).max(DOMAIN_MIN_RADIUS * step),
        };
    }

    /// The path from `node` to its root, and the root's index.
    fn path_to_root(&self, mut node: usize) -> (Vec<Vec<f64>>, usize) {
        let mut path = vec![self.node(node).to_vec()];
        while self.parents[node] != node {
            node = self.parents[node];
            path.push(self.node(node).to_vec());
        }
        (path, node)
    }
}

/// A path found: its configurations, from a start root to a goal root (both included),
/// and the indices of those roots.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    /// The configurations, in order.
    pub path: Vec<Vec<f64>>,
    /// Which of the start roots it begins at.
    pub start: usize,
    /// Which of the goal roots it ends at.
    pub goal: usize,
}

/// A collision-free joint-space path from one of `starts` to one of `goals` (the roots
/// of the two trees: a goal set, such as every IK solution of a pose), every edge
/// certified clear in `world`, shortcut, then smoothed (its inner waypoints pulled toward
/// their neighbours' middle); or `None` after `options.samples` samples.
/// The direct edges from the first start to each goal are tried first. `bounds` (lower,
/// upper per joint) bound the sampled joint values.
pub fn connect(
    world: &CollisionWorld<'_>,
    starts: &[Vec<f64>],
    goals: &[Vec<f64>],
    bounds: (&[f64], &[f64]),
    options: &RrtOptions,
    ws: &mut WorldWorkspace,
) -> (Option<Found>, RrtStats) {
    let mut stats = RrtStats::default();
    let mut edges = Edges {
        world,
        ws,
        checked: 0,
        options: SegmentOptions::default(),
        blocked: vec![0; world.pair_count()],
    };
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(options.seed);
    let result = search(
        starts, goals, bounds, options, &mut edges, &mut rng, &mut stats,
    )
    .map(|found| {
        let before = found.path.len();
        let path = shortcut(found.path, options.shortcuts, &mut edges, &mut rng);
        stats.removed_by_shortcuts = before - path.len();
        let path = smooth(path, options.smoothing, &mut edges);
        Found { path, ..found }
    });
    stats.edges_checked = edges.checked;
    stats.blocked_most = edges.blocked_most();
    if result.is_some() {
        stats.closest_approach = Some(0.0);
    }
    (result, stats)
}

fn search(
    starts: &[Vec<f64>],
    goals: &[Vec<f64>],
    (lower, upper): (&[f64], &[f64]),
    options: &RrtOptions,
    edges: &mut Edges<'_, '_>,
    rng: &mut rand::rngs::Xoshiro256PlusPlus,
    stats: &mut RrtStats,
) -> Option<Found> {
    for (g, goal) in goals.iter().enumerate() {
        if edges.clear(&starts[0], goal) {
            return Some(Found {
                path: vec![starts[0].clone(), goal.clone()],
                start: 0,
                goal: g,
            });
        }
    }
    let mut a = Tree::rooted_at(starts);
    let mut b = Tree::rooted_at(goals);
    // `a` is the tree extended toward each sample; `a_is_start` says which it is.
    let mut a_is_start = true;
    let step = options.step;
    let mut stalled = 0;
    for _ in 0..options.samples {
        if stalled == STALL_SAMPLES {
            stats.restarts += 1;
            stalled = 0;
            (a, b, a_is_start) = (Tree::rooted_at(starts), Tree::rooted_at(goals), true);
        }
        stalled += 1;
        // Balanced trees: grow the other tree unless this one has fewer than half its
        // nodes.
        if 2 * a.nodes.len() >= b.nodes.len() {
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        stats.samples += 1;
        let sample: Vec<f64> = lower
            .iter()
            .zip(upper)
            .map(|(lo, hi)| rng.random_range(*lo..=*hi))
            .collect();
        let (near, d) = a.nearest(&sample);
        if d > a.radii[near] {
            // Dynamic domain: the sample lies beyond the reach of its nearest node.
            stats.outside_domain += 1;
            continue;
        }
        let new = toward(a.node(near), &sample, step);
        let clear = edges.clear(a.node(near), &new);
        a.adapt(near, clear, step);
        if !clear {
            continue;
        }
        let new = a.push(new, near);
        stalled = 0;
        // Connect: from b's nearest node toward the new one, in equal steps of at most
        // `step`, until it is reached or an edge is blocked.
        let target = a.node(new).to_vec();
        let (mut from, gap) = b.nearest(&target);
        let n = (gap / step).ceil().max(1.0) as usize;
        let origin = b.node(from).to_vec();
        let mut connected = true;
        for i in 1..=n {
            let next: Vec<f64> = if i == n {
                target.clone()
            } else {
                let f = i as f64 / n as f64;
                origin
                    .iter()
                    .zip(&target)
                    .map(|(o, t)| o + f * (t - o))
                    .collect()
            };
            if !edges.clear(b.node(from), &next) {
                let left = distance(b.node(from), &target);
                stats.closest_approach =
                    Some(stats.closest_approach.map_or(left, |c: f64| c.min(left)));
                connected = false;
                break;
            }
            from = b.push(next, from);
            stalled = 0;
        }
        if connected {
            stats.nodes = a.nodes.len() + b.nodes.len();
            let ((from_a, root_a), (from_b, root_b)) = (a.path_to_root(new), b.path_to_root(from));
            let mut path: Vec<Vec<f64>> = from_a.into_iter().rev().collect();
            path.extend(from_b.into_iter().skip(1));
            let (start, goal) = if a_is_start {
                (root_a, root_b)
            } else {
                path.reverse();
                (root_b, root_a)
            };
            return Some(Found { path, start, goal });
        }
    }
    stats.nodes = a.nodes.len() + b.nodes.len();
    None
}

/// Smoothing: each round pulls every inner waypoint halfway toward the middle of its
/// neighbours wherever both new edges are certified clear; the path only gets shorter (a
/// waypoint moved toward the middle of its neighbours shortens the two edges it joins,
/// by the triangle inequality in any norm). It stops after `rounds`, or at a round that
/// moves nothing by a joint-space distance of more than 1e-3 rad (m). (Trying a quarter
/// of the way where half fails shortened few more paths for 1.6% more instructions on
/// the clutter bench.)
fn smooth(mut path: Vec<Vec<f64>>, rounds: usize, edges: &mut Edges<'_, '_>) -> Vec<Vec<f64>> {
    for _ in 0..rounds {
        let mut moved = false;
        for i in 1..path.len().saturating_sub(1) {
            let middle: Vec<f64> = path[i - 1]
                .iter()
                .zip(&path[i + 1])
                .map(|(a, b)| 0.5 * (a + b))
                .collect();
            if distance(&path[i], &middle) <= 1e-3 {
                continue;
            }
            let pulled: Vec<f64> = path[i]
                .iter()
                .zip(&middle)
                .map(|(w, m)| w + 0.5 * (m - w))
                .collect();
            if edges.clear(&path[i - 1], &pulled) && edges.clear(&pulled, &path[i + 1]) {
                path[i] = pulled;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    path
}

/// Random shortcutting: join two waypoints directly whenever that edge is clear. The
/// path changes only when a join succeeds, so until then a join drawn again is known to
/// fail and is not checked again, and once every join of the path has failed the rest
/// of the attempts would change nothing.
fn shortcut(
    mut path: Vec<Vec<f64>>,
    attempts: usize,
    edges: &mut Edges<'_, '_>,
    rng: &mut rand::rngs::Xoshiro256PlusPlus,
) -> Vec<Vec<f64>> {
    let mut failed = std::collections::BTreeSet::new();
    for _ in 0..attempts {
        let n = path.len();
        if n <= 2 || failed.len() == (n - 1) * (n - 2) / 2 {
            break;
        }
        let i = rng.random_range(0..n - 2);
        let j = rng.random_range(i + 2..n);
        if failed.contains(&(i, j)) {
            continue;
        }
        if edges.clear(&path[i], &path[j]) {
            path.drain(i + 1..j);
            failed.clear();
        } else {
            failed.insert((i, j));
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_collision::Scene;
    use loadplan_robot::{LoadOptions, Robot};
    use loadplan_testkit::{self as tk, TempDir};

    /// Shortcutting that does not remember its failures finds the same path with more
    /// checks: the rod robot (a ball 1 m out on one joint) and a plate at 1 rad, on a
    /// path that zigzags across the plate's angle from one side to the other (only the
    /// joins that do not cross it are clear).
    #[test]
    fn shortcutting_checks_no_join_twice_and_finds_what_checking_every_draw_finds() {
        let dir = TempDir::new("rrt-shortcut");
        let robot = Robot::load(
            &dir.write("rod.urdf", tk::ROD_URDF),
            &LoadOptions::default(),
        )
        .unwrap();
        let scene = Scene::load(&dir.write("plate.toml", tk::rod_plate_scene(1.0, 0.01))).unwrap();
        let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
        let mut ws = world.workspace();
        let path: Vec<Vec<f64>> = [
            0.0, 0.5, 2.0, 0.7, 2.5, 0.3, 1.8, 0.2, 1.5, 0.6, 2.1, 0.4, 1.3, 0.8, 2.4, 1.6,
        ]
        .iter()
        .map(|&q| vec![q])
        .collect();
        let options = SegmentOptions::default();
        // Every draw checked, as without the memory.
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
        let (mut every, mut every_checks) = (path.clone(), 0);
        for _ in 0..80 {
            if every.len() <= 2 {
                break;
            }
            let i = rng.random_range(0..every.len() - 2);
            let j = rng.random_range(i + 2..every.len());
            every_checks += 1;
            if world
                .segment_clear(&every[i], &every[j], &options, &mut ws)
                .is_clear()
            {
                every.drain(i + 1..j);
            }
        }
        let mut edges = Edges {
            world: &world,
            ws: &mut ws,
            checked: 0,
            options,
            blocked: vec![0; world.pair_count()],
        };
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
        let shortened = shortcut(path.clone(), 80, &mut edges, &mut rng);
        assert_eq!(shortened, every);
        // As short as joins allow: one crossing is left, an edge of the path given.
        assert_eq!(shortened, [vec![0.0], vec![0.6], vec![2.1], vec![1.6]]);
        assert!(
            edges.checked < every_checks,
            "{} checks against {every_checks}",
            edges.checked
        );
    }
}
