//! Repair: the next-best solution sequences, then a joint-space search for the segment of
//! the first collision, which then runs along the path found.

use super::fitting::{Attempt, Path};
use super::lines::LinearMove;
use super::{Failure, Planner, REPAIR_CLEARANCE, RepairStep, configurations, ms};
use crate::choose::KeySolutions;
use crate::rrt::{self, RrtOptions};
use loadplan_collision::SegmentResult;
use std::time::Instant;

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
        " (RRT-Connect with the margin alone: {} samples ({} outside the dynamic domain, {} restarts from the roots after {} samples without a node), {} nodes, {} edges checked{closest}{blocked}; a task's [search] samples and step set its budget)",
        stats.samples,
        stats.outside_domain,
        stats.restarts,
        rrt::STALL_SAMPLES,
        stats.nodes,
        stats.edges_checked
    )
}

/// A path a search found for a segment: the goal set's candidates and their
/// configurations, and the clearance its edges were proven to keep (metres).
struct Searched {
    found: rrt::Found,
    roots: Vec<usize>,
    goals: Vec<Vec<f64>>,
    clearance: f64,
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
            let mut paths = Vec::new();
            match self.straight_path(&keys_q, &moves) {
                Some(SegmentResult::Blocked { s, pair }) => {
                    let pair = self.world.pair_names(pair);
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
                Some(SegmentResult::Clear) => paths.push(Some(Path {
                    vias: Vec::new(),
                    clearance: self.world.margin(),
                })),
                Some(SegmentResult::Unproven) | None => {}
            }
            let attempt = match self.attempt(&keys_q, &paths, &mut moves) {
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
            let s = attempt.collided.expect("a collision lies in a segment");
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
        let mut paths: Vec<Option<Path>> = vec![None; keys_q.len() - 1];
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
            let end = segment + 1;
            // A linear move from the segment's last key, or the path of the next segment,
            // fix that key: then it is the only goal.
            let fixed_end = moves.iter().any(|m| m.key == end + 1)
                || paths.get(end).is_some_and(Option::is_some);
            let stage = Instant::now();
            let found = self.search_path(keys, sequence, keys_q, segment, fixed_end, &between, log);
            self.timings.repair += ms(stage);
            let Some(Searched {
                found,
                roots,
                goals,
                clearance,
            }) = found
            else {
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
            let vias = path[1..path.len() - 1].to_vec();
            let mut result = format!(
                "a path with {} via point(s), the motion stopping at each",
                vias.len()
            );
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
            last.inserted = vias.clone();
            paths[segment] = Some(Path { vias, clearance });
            let attempt = self.attempt(keys_q, &paths, moves)?;
            let last = log.last_mut().expect("a step was logged");
            if attempt.check.clear {
                last.result.push_str("; certified clear");
                return Ok(attempt);
            }
            let c = &attempt.check.collisions[0];
            // Only segments without a path are checked on the trajectory, so each round
            // gives one more segment its path.
            segment = attempt.collided.expect("a collision lies in a segment");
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
    /// passage narrower than the extra), with the margin alone. Each search is logged.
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
    ) -> Option<Searched> {
        let world = self.world;
        let robot = &self.task.robot;
        // Keep REPAIR_CLEARANCE beyond the margin, or half what the segment's ends have.
        let ends = [&keys_q[segment], &keys_q[segment + 1]]
            .map(|q| self.key_clearance(q).0)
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
                return Some(Searched {
                    found: path,
                    roots,
                    goals,
                    clearance: inflated.margin(),
                });
            }
        }
        None
    }
}
