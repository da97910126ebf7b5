//! Repair: the next-best solution sequences, then a joint-space search for the segment of
//! the first collision, its path inserted as via points and densified.

use super::fitting::Attempt;
use super::lines::LinearMove;
use super::{Failure, Planner, REPAIR_CLEARANCE, RepairStep, configurations, ms};
use crate::choose::KeySolutions;
use crate::rrt::{self, RrtOptions};
use std::time::Instant;

/// Rounds of via-point densification per repaired segment.
const DENSIFY_ROUNDS: usize = 5;

/// The midpoint of two configurations.
fn midpoint(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
}

/// Halves every span of the polyline from `start` through `vias` to `end` (a midpoint
/// in each); how many via points that adds.
fn densify(vias: &mut Vec<Vec<f64>>, start: &[f64], end: &[f64]) -> usize {
    let polyline: Vec<&[f64]> = std::iter::once(start)
        .chain(vias.iter().map(Vec::as_slice))
        .chain(std::iter::once(end))
        .collect();
    let mut dense = Vec::new();
    for w in polyline.windows(2) {
        dense.push(midpoint(w[0], w[1]));
        dense.push(w[1].to_vec());
    }
    dense.pop();
    let added = dense.len() - vias.len();
    *vias = dense;
    added
}

/// The segment (between keys `s` and `s + 1`) containing time `t`.
fn segment_at(key_times: &[f64], t: f64) -> usize {
    (0..key_times.len() - 1)
        .rfind(|&s| key_times[s] <= t)
        .unwrap_or(0)
}

/// What a search that found nothing tried, for its failure's message.
fn tried(stats: &rrt::RrtStats) -> String {
    let closest = stats
        .closest_approach
        .map(|c| format!(", the trees came within {c:.3} rad"))
        .unwrap_or_default();
    let blocked = stats
        .blocked_most
        .as_ref()
        .map(|([a, b], n)| format!("; {a} and {b} blocked the most edges ({n})"))
        .unwrap_or_default();
    format!(
        " (RRT-Connect with the margin alone: {} samples, {} nodes, {} edges checked{closest}{blocked}; a task's [search] samples and step set its budget)",
        stats.samples, stats.nodes, stats.edges_checked
    )
}

/// A certified trajectory and where it came from.
pub(super) struct Found {
    /// Index of the candidate chosen for each key.
    pub(super) sequence: Vec<usize>,
    pub(super) attempt: Attempt,
    pub(super) moves: Vec<LinearMove>,
}

/// What trying the solution sequences gave: a certified trajectory, or the first
/// collision of the best sequence that could be fitted.
pub(super) enum Tried {
    Clear(Box<Found>),
    /// The best sequence that collided (its rank), the segment and the pair.
    Collided(usize, usize, [String; 2]),
}

impl Planner<'_, '_> {
    fn segment_failure(&self, segment: usize, pair: [String; 2], what: &str) -> Box<Failure> {
        let names = [
            self.task.keys[segment].name.clone(),
            self.task.keys[segment + 1].name.clone(),
        ];
        Box::new(Failure {
            stage: "collision",
            message: format!(
                "the segment from '{}' to '{}' collides ({} and {}) and {what}",
                names[0], names[1], pair[0], pair[1]
            ),
            key: None,
            segment: Some(names),
            pair: Some(pair),
        })
    }

    /// The solution sequences in order; the first certified clear, or the first
    /// collision of the best one (its segment and pair). A linear move that cannot be
    /// fitted within its tolerance fails the sequence; when every sequence fails so, the
    /// best one's failure is returned.
    pub(super) fn try_sequences(
        &mut self,
        keys: &[KeySolutions],
        sequences: &[(f64, Vec<usize>)],
        repair: &mut Vec<RepairStep>,
    ) -> Result<Tried, Box<Failure>> {
        let mut first = None;
        let mut linear_failure = None;
        for (rank, (_, seq)) in sequences.iter().enumerate() {
            let keys_q = configurations(keys, seq);
            let mut moves = LinearMove::of(self.task, keys, seq);
            if let Some((pair, s)) = self.straight_path_blocked(&keys_q, &moves) {
                repair.push(RepairStep {
                    action: format!("solution sequence {} of {}", rank + 1, sequences.len()),
                    result: format!(
                        "collision of {} and {} on the straight joint path from '{}' to '{}', {:.0}% of the way (which any fit of two keys follows)",
                        pair[0],
                        pair[1],
                        self.task.keys[0].name,
                        self.task.keys[1].name,
                        100.0 * s
                    ),
                    inserted: Vec::new(),
                    search: None,
                });
                first.get_or_insert((rank, 0, pair));
                continue;
            }
            let attempt = match self.attempt(&keys_q, &[], &mut moves) {
                Err(failure) if failure.stage == "linear" => {
                    repair.push(RepairStep {
                        action: format!("solution sequence {} of {}", rank + 1, sequences.len()),
                        result: failure.message.clone(),
                        inserted: Vec::new(),
                        search: None,
                    });
                    linear_failure.get_or_insert(failure);
                    continue;
                }
                other => other?,
            };
            if attempt.check.clear {
                if rank > 0 {
                    repair.push(RepairStep {
                        action: format!("solution sequence {}", rank + 1),
                        result: "certified clear".into(),
                        inserted: Vec::new(),
                        search: None,
                    });
                }
                return Ok(Tried::Clear(Box::new(Found {
                    sequence: seq.clone(),
                    attempt,
                    moves,
                })));
            }
            let c = &attempt.check.collisions[0];
            let s = segment_at(&attempt.key_times(), c.t_start);
            repair.push(RepairStep {
                action: format!("solution sequence {} of {}", rank + 1, sequences.len()),
                result: format!(
                    "collision of {} and {} at t = {:.3} s, between '{}' and '{}'",
                    c.pair[0],
                    c.pair[1],
                    c.t_start,
                    self.task.keys[s].name,
                    self.task.keys[s + 1].name
                ),
                inserted: Vec::new(),
                search: None,
            });
            first.get_or_insert((rank, s, c.pair.clone()));
        }
        match (first, linear_failure) {
            (Some((rank, segment, pair)), _) => Ok(Tried::Collided(rank, segment, pair)),
            (None, Some(failure)) => Err(failure),
            (None, None) => Err(Box::new(Failure {
                stage: "ik",
                message: "no sequence of key solutions joins the keys".into(),
                key: None,
                segment: None,
                pair: None,
            })),
        }
    }

    /// Sampling-based repair of the solution sequence `sequence` (one candidate of `keys`
    /// per key), starting from a collision in `segment` of `pair`. A search may end at
    /// another solution of the segment's last key (a goal set) where nothing else fixes
    /// that key: `sequence` then says which.
    pub(super) fn repair(
        &mut self,
        keys: &[KeySolutions],
        sequence: &mut [usize],
        moves: &mut [LinearMove],
        (mut segment, mut pair): (usize, [String; 2]),
        log: &mut Vec<RepairStep>,
    ) -> Result<Attempt, Box<Failure>> {
        let key_name = |i: usize| self.task.keys[i].name.clone();
        let mut keys_q = configurations(keys, sequence);
        let keys_q = &mut keys_q;
        let mut vias: Vec<Vec<Vec<f64>>> = vec![Vec::new(); keys_q.len() - 1];
        let mut rounds = vec![0usize; keys_q.len() - 1];
        loop {
            let between = format!(
                "between '{}' and '{}'",
                key_name(segment),
                key_name(segment + 1)
            );
            if moves.iter().any(|m| m.key == segment + 1) {
                return Err(self.segment_failure(
                    segment,
                    pair,
                    "repair does not change linear moves: move its keys, or what is in the way",
                ));
            }
            if vias[segment].is_empty() {
                let end = segment + 1;
                // A linear move from the segment's last key, or the via points of the next
                // segment, fix that key: then it is the only goal.
                let fixed_end = moves.iter().any(|m| m.key == end + 1)
                    || vias.get(end).is_some_and(|v| !v.is_empty());
                let stage = Instant::now();
                let found =
                    self.search_path(keys, sequence, keys_q, segment, fixed_end, &between, log);
                self.timings.repair += ms(stage);
                let Some((found, roots, goals)) = found else {
                    let tried = log
                        .last()
                        .and_then(|step| step.search.as_ref())
                        .map(tried)
                        .unwrap_or_default();
                    return Err(self.segment_failure(
                        segment,
                        pair,
                        &format!("no collision-free joint-space path was found{tried}"),
                    ));
                };
                let path = found.path;
                vias[segment] = path[1..path.len() - 1].to_vec();
                let mut result = format!("a path with {} via point(s)", vias[segment].len());
                if found.goal != 0 {
                    sequence[end] = roots[found.goal];
                    keys_q[end] = goals[found.goal].clone();
                    result.push_str(&format!(
                        ", ending at solution {} of '{}' ({})",
                        sequence[end] + 1,
                        key_name(end),
                        keys[end].candidates[sequence[end]].branch
                    ));
                }
                let last = log.last_mut().expect("the search was logged");
                last.result = result;
                last.inserted = vias[segment].clone();
                if vias[segment].is_empty() {
                    // The straight joint-space segment is clear with room to spare; the
                    // spline strayed from it. Its midpoint pins it down.
                    vias[segment].push(midpoint(&keys_q[segment], &keys_q[segment + 1]));
                }
            } else {
                if rounds[segment] == DENSIFY_ROUNDS {
                    return Err(self.segment_failure(
                        segment,
                        pair,
                        &format!("still does after {DENSIFY_ROUNDS} rounds of via points"),
                    ));
                }
                rounds[segment] += 1;
                let added = densify(&mut vias[segment], &keys_q[segment], &keys_q[segment + 1]);
                log.push(RepairStep {
                    action: format!("densify the via points {between}"),
                    result: format!("{added} midpoint(s) added"),
                    inserted: Vec::new(),
                    search: None,
                });
            }
            let attempt = self.attempt(keys_q, &vias, moves)?;
            let last = log.last_mut().expect("a step was logged");
            if attempt.check.clear {
                last.result.push_str("; certified clear");
                return Ok(attempt);
            }
            let c = &attempt.check.collisions[0];
            let key_times = attempt.key_times();
            segment = segment_at(&key_times, c.t_start);
            pair = c.pair.clone();
            last.result.push_str(&format!(
                "; still collides: {} and {} at t = {:.3} s, between '{}' and '{}'",
                c.pair[0],
                c.pair[1],
                c.t_start,
                key_name(segment),
                key_name(segment + 1)
            ));
        }
    }

    /// Searches a joint-space path for `segment`, from its first key's configuration to
    /// the goal set of its last key (every solution of that key that keeps the inflated
    /// margin, the one in `sequence` first, unless `fixed_end`): with up to
    /// `REPAIR_CLEARANCE` beyond the margin first, then, where that finds no path (a
    /// passage narrower than the extra), with the margin alone. Each search is logged. The
    /// path found, the goal set's candidates and their configurations.
    #[allow(clippy::too_many_arguments)]
    fn search_path(
        &mut self,
        keys: &[KeySolutions],
        sequence: &[usize],
        keys_q: &[Vec<f64>],
        segment: usize,
        fixed_end: bool,
        between: &str,
        log: &mut Vec<RepairStep>,
    ) -> Option<(rrt::Found, Vec<usize>, Vec<Vec<f64>>)> {
        let world = self.world;
        let robot = &self.task.robot;
        // Keep REPAIR_CLEARANCE beyond the margin, or half what the segment's ends have.
        let ends = [&keys_q[segment], &keys_q[segment + 1]]
            .map(|q| world.clearance(q, 0.0, &mut self.ws).min_clearance)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let room = REPAIR_CLEARANCE.min(0.5 * (ends - world.margin())).max(0.0);
        let options = RrtOptions {
            seed: self.task.seed.wrapping_add(segment as u64),
            ..self.task.search.clone()
        };
        let end = segment + 1;
        // With the extra clearance first; where that finds no path (a passage
        // narrower than the extra), again with the margin alone.
        for extra in [room, 0.0] {
            let inflated = world.with_margin(world.margin() + extra);
            let mut ws = inflated.workspace();
            // The goal set: every solution of the segment's last key that keeps the
            // inflated margin, the one in the sequence first, unless a linear move
            // or the via points of the next segment fix that key.
            let mut roots = vec![sequence[end]];
            if !fixed_end {
                for (c, candidate) in keys[end].candidates.iter().enumerate() {
                    if c != sequence[end] && inflated.is_clear(&candidate.q, &mut ws) {
                        roots.push(c);
                    }
                }
            }
            let goals: Vec<Vec<f64>> = roots
                .iter()
                .map(|&c| keys[end].candidates[c].q.clone())
                .collect();
            let starts = std::slice::from_ref(&keys_q[segment]);
            let (lower, upper) = rrt::sampling_bounds(robot, starts, &goals);
            let (path, stats) = rrt::connect(
                &inflated,
                starts,
                &goals,
                (&lower, &upper),
                &options,
                &mut ws,
            );
            let to = match goals.len() {
                1 => String::new(),
                n => format!(" (to any of {n} solutions)"),
            };
            let beyond = if extra > 0.0 {
                format!(", {extra:.4} m beyond the margin")
            } else {
                String::new()
            };
            let action = format!("RRT-Connect {between}{to}{beyond}, shortcut");
            log.push(RepairStep {
                action,
                result: "no path found".into(),
                inserted: Vec::new(),
                search: Some(stats),
            });
            if let Some(path) = path {
                return Some((path, roots, goals));
            }
        }
        None
    }
}
