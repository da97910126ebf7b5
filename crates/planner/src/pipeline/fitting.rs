//! Timing and fitting a motion through its knots, within the joint, TCP speed and effort
//! limits, then its certified check: one attempt.

use super::lines::LinearMove;
use super::{Failure, Planner, Timed, ms};
use crate::effort;
use crate::linear::LineCertificate;
use crate::task::Timing;
use loadplan_collision::CheckReport;
use loadplan_trajectory::scurve;
use loadplan_trajectory::timing::{self, AllocationOptions};
use loadplan_trajectory::{EndConditions, JointBounds, KeyPoints, Trajectory, fit, limits};
use std::time::Instant;

/// Rounds of halving a linear move's via spacing where the fit leaves its tolerance.
const LINEAR_ROUNDS: usize = 8;

/// Rounds of stretching linear moves' times to meet `tcp_speed` before the rest is met
/// by slowing the whole motion.
const STRETCH_ROUNDS: usize = 3;

/// A first guess of each knot span's duration from the limits (`groups[i]`: the group of
/// the span from knot `i` to `i + 1`, consecutive spans of a linear move sharing one):
/// for each group, the longer of the time at full speed over its joint travel (times
/// 1.5, for the spline's peak over its mean) and the time to cover that travel from rest
/// to rest at full acceleration (`sqrt(6 d / a)`, the cubic's), at least 50 ms, shared
/// among its spans in proportion to their travel at full speed.
fn guess_durations(points: &[Vec<f64>], bounds: &[JointBounds], groups: &[usize]) -> Vec<f64> {
    let at_speed = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .zip(bounds)
            .map(|((x, y), l)| (y - x).abs() / l.velocity)
            .fold(0.0, f64::max)
    };
    let mut out = Vec::with_capacity(groups.len());
    for group in groups.chunk_by(|a, b| a == b) {
        let spans = out.len()..out.len() + group.len();
        let duration = bounds
            .iter()
            .enumerate()
            .map(|(j, l)| {
                let d: f64 = spans
                    .clone()
                    .map(|i| (points[i + 1][j] - points[i][j]).abs())
                    .sum();
                // An infinite limit gives 0 here: it does not bound the time.
                (1.5 * d / l.velocity).max((6.0 * d / l.acceleration).sqrt())
            })
            .fold(0.05, f64::max);
        let shares: Vec<f64> = spans
            .map(|i| at_speed(&points[i], &points[i + 1]) + 1e-9)
            .collect();
        let total: f64 = shares.iter().sum();
        out.extend(shares.iter().map(|w| duration * w / total));
    }
    out
}

/// A segment's certified joint path: the waypoints between its two keys, every edge of
/// the polyline from the first key through them to the second proven clear by the
/// search's edge check.
#[derive(Clone, Debug)]
pub(super) struct Path {
    pub(super) vias: Vec<Vec<f64>>,
    /// The clearance every edge was proven to keep, metres (the margin, or more).
    pub(super) clearance: f64,
}

/// The knots of a motion: the key configurations with the via points of each segment
/// (the waypoints of a segment's certified path, or a linear move's own).
pub(super) struct Knots {
    pub(super) points: Vec<Vec<f64>>,
    /// Where each key sits among the points.
    pub(super) key_index: Vec<usize>,
    /// The timing group of each span between points: its own for a span of a free move,
    /// one for all the spans of a linear move.
    pub(super) groups: Vec<usize>,
    /// The points where the motion comes to rest, in order: the first and the last, and
    /// every point of a segment that runs along its certified path (see [`Knots::pieces`]).
    pub(super) stops: Vec<usize>,
    /// Per segment between keys, the clearance its certified path keeps, where it has one.
    pub(super) proven: Vec<Option<f64>>,
}

impl Knots {
    pub(super) fn new(keys_q: &[Vec<f64>], paths: &[Option<Path>], moves: &[LinearMove]) -> Self {
        let mut knots = Knots {
            points: Vec::new(),
            key_index: Vec::new(),
            groups: Vec::new(),
            stops: vec![0],
            proven: Vec::new(),
        };
        for (i, q) in keys_q.iter().enumerate() {
            knots.key_index.push(knots.points.len());
            knots.points.push(q.clone());
            if i + 1 == keys_q.len() {
                break;
            }
            let group = knots.groups.last().map_or(0, |g| g + 1);
            let path = paths.get(i).and_then(Option::as_ref);
            knots.proven.push(path.map(|p| p.clearance));
            match moves.iter().find(|m| m.key == i + 1) {
                Some(m) => {
                    knots.points.extend(m.vias());
                    knots
                        .groups
                        .extend(std::iter::repeat_n(group, m.knots.len() - 1));
                }
                None => {
                    let vias = path.map_or(&[][..], |p| p.vias.as_slice());
                    let first = knots.points.len() - 1;
                    knots.points.extend(vias.iter().cloned());
                    knots.groups.extend(group..=group + vias.len());
                    if path.is_some() {
                        knots.stops.extend(first..=first + vias.len() + 1);
                    }
                }
            }
        }
        knots.stops.push(knots.points.len() - 1);
        knots.stops.dedup();
        knots
    }

    /// The motion's pieces, each fitted on its own from rest to rest: the points from
    /// one stop to the next. A piece of two points is one edge of a certified path, or a
    /// motion of two keys: every method fits it along the straight joint-space segment
    /// between them (each joint the same linear map of the two values), from one end to
    /// the other without passing either (tested for every method).
    pub(super) fn pieces(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.stops.windows(2).map(|w| w[0]..w[1] + 1)
    }
}

/// A timed, checked motion.
pub(super) struct Attempt {
    pub(super) timed: Timed,
    /// Where each key sits among the knots.
    pub(super) key_index: Vec<usize>,
    pub(super) check: CheckReport,
    /// The segment (between keys `s` and `s + 1`) of the first collision, if any.
    pub(super) collided: Option<usize>,
    /// The certificate of each linear move.
    pub(super) lines: Vec<LineCertificate>,
    /// The torques sampled along the motion, when it is clear and the robot has mass.
    pub(super) torques: Option<effort::Samples>,
}

impl Attempt {
    /// The time of each key, seconds.
    pub(super) fn key_times(&self) -> Vec<f64> {
        self.key_index
            .iter()
            .map(|&i| self.timed.times[i])
            .collect()
    }
}

impl Planner<'_, '_> {
    /// Times for the knots, the fit of each piece ([`Knots::pieces`]) and the time
    /// scaling within the limits: an edge of a certified path is the fastest jerk-limited
    /// move along it, any other piece is timed as the task's timing says. With the keys'
    /// times given, every piece is the method's fit at those times (slowed uniformly where
    /// that exceeds a limit).
    fn time_and_fit(&mut self, knots: &Knots) -> Result<Timed, String> {
        let start = Instant::now();
        let given: Option<Vec<f64>> = self.task.keys.iter().map(|k| k.time).collect();
        let points = &knots.points;
        let result = match given {
            Some(key_times) => {
                // Via points share their segment's time in proportion to joint travel.
                let mut times = vec![0.0; points.len()];
                for (s, w) in knots.key_index.windows(2).enumerate() {
                    // Every knot gets a share, even where the joints do not move.
                    let lengths: Vec<f64> = (w[0]..w[1])
                        .map(|i| largest_change(&points[i], &points[i + 1]) + 1e-3)
                        .collect();
                    let total: f64 = lengths.iter().sum();
                    let mut t = key_times[s];
                    times[w[0]] = t;
                    for (i, l) in (w[0]..w[1]).zip(&lengths) {
                        t += (key_times[s + 1] - key_times[s]) * l / total;
                        times[i + 1] = t;
                    }
                }
                self.fit_at(times, knots, "the given key times exceed the joint limits")?
            }
            None => {
                let (mut parts, mut times) = (Vec::new(), vec![0.0]);
                for piece in knots.pieces() {
                    let (trajectory, piece_times) = self.time_piece(knots, piece)?;
                    let t0 = times[times.len() - 1];
                    times.extend(piece_times[1..].iter().map(|t| t0 + t));
                    parts.push(trajectory);
                }
                let trajectory = Trajectory::concatenate(&parts).map_err(|e| e.to_string())?;
                Timed {
                    limits: limits::check(&trajectory, &self.bounds, 1e-9),
                    trajectory,
                    times,
                }
            }
        };
        self.timings.timing += ms(start);
        Ok(result)
    }

    /// One piece timed from 0: its trajectory and the times of its points.
    fn time_piece(
        &self,
        knots: &Knots,
        piece: std::ops::Range<usize>,
    ) -> Result<(Trajectory, Vec<f64>), String> {
        let ends = EndConditions::default();
        let method = self.task.method;
        let points = &knots.points[piece.clone()];
        let groups = &knots.groups[piece.start..piece.end - 1];
        let mut times = vec![0.0];
        for h in guess_durations(points, &self.bounds, groups) {
            times.push(times[times.len() - 1] + h);
        }
        let key = KeyPoints::new(times, points).map_err(|e| e.to_string())?;
        let uniform = || -> Result<(Trajectory, Vec<f64>), String> {
            let q = fit(&key, method, &ends, self.names.clone()).map_err(|e| e.to_string())?;
            let (scaled, k) = timing::uniform_scale(&q, &self.bounds);
            Ok((scaled, key.times().iter().map(|t| k * t).collect()))
        };
        let segment = knots.key_index.partition_point(|&k| k <= piece.start) - 1;
        if knots.proven.get(segment).is_some_and(Option::is_some) {
            // An edge of a certified path: the fastest jerk-limited move along it (where
            // it moves and its limits are finite; else the method's fit of its two ends,
            // which runs along it too).
            return match scurve::straight_move(
                &points[0],
                &points[1],
                &self.bounds,
                self.names.clone(),
            ) {
                Ok(q) => {
                    let duration = q.duration();
                    Ok((q, vec![0.0, duration]))
                }
                Err(_) => uniform(),
            };
        }
        if matches!(self.task.timing, Timing::Uniform) {
            return uniform();
        }
        let options = AllocationOptions {
            subdivisions: 2,
            rounds: 8,
            sweeps: 2,
            probes: 8,
        };
        let a = timing::allocate_grouped(
            &key,
            method,
            &ends,
            &self.names,
            &self.bounds,
            options,
            groups,
        )
        .map_err(|e| e.to_string())?;
        Ok((a.trajectory, a.key_times))
    }

    /// The fit of each piece of `knots` at `times`, one after another; when that exceeds
    /// a limit, slowed uniformly until it does not, with a note that says so and `why` it
    /// did.
    fn fit_at(&mut self, times: Vec<f64>, knots: &Knots, why: &str) -> Result<Timed, String> {
        let parts = knots
            .pieces()
            .map(|piece| {
                let key = KeyPoints::new(times[piece.clone()].to_vec(), &knots.points[piece])?;
                fit(
                    &key,
                    self.task.method,
                    &EndConditions::default(),
                    self.names.clone(),
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let q = Trajectory::concatenate(&parts).map_err(|e| e.to_string())?;
        let report = limits::check(&q, &self.bounds, 1e-9);
        if report.within {
            return Ok(Timed {
                times,
                trajectory: q,
                limits: report,
            });
        }
        let k = limits::uniform_scale_needed(&q, &self.bounds);
        self.note(format!("{why}: the motion was slowed uniformly by {k:.4}"));
        let mut timed = Timed {
            times,
            trajectory: q,
            limits: report,
        };
        timed.slow_down(k);
        timed.limits = limits::check(&timed.trajectory, &self.bounds, 1e-9);
        Ok(timed)
    }

    /// Times, fits and checks the motion through `keys_q` with the certified `paths` of
    /// free segments and the via points of the linear moves `moves`, refined until every
    /// linear move is certified within its tolerance (and stretched in time to meet
    /// `tcp_speed`).
    pub(super) fn attempt(
        &mut self,
        keys_q: &[Vec<f64>],
        paths: &[Option<Path>],
        moves: &mut [LinearMove],
    ) -> Result<Attempt, Box<Failure>> {
        let timing_failure = |message| {
            Box::new(Failure {
                stage: "timing",
                message,
                key: None,
                segment: None,
                pair: None,
            })
        };
        let mut knots = Knots::new(keys_q, paths, moves);
        let mut timed = self.time_and_fit(&knots).map_err(timing_failure)?;
        let (mut rounds, mut stretches) = (0, 0);
        let mut lines = loop {
            let lines = self.certify(&timed, &knots.key_index, moves);
            if let Some(m) = lines.iter().position(|c| !c.within) {
                if rounds == LINEAR_ROUNDS {
                    let why = format!("after {LINEAR_ROUNDS} rounds of denser via points");
                    return Err(self.linear_failure(&timed, &moves[m], &lines[m], &why));
                }
                if !self.refine(&timed, &knots.key_index, moves, &lines) {
                    let why = "with a via point at every tracked step";
                    return Err(self.linear_failure(&timed, &moves[m], &lines[m], why));
                }
                rounds += 1;
                knots = Knots::new(keys_q, paths, moves);
                timed = self.time_and_fit(&knots).map_err(timing_failure)?;
                continue;
            }
            let Some(limit) = self.task.tcp_speed else {
                break lines;
            };
            let ratios: Vec<f64> = lines.iter().map(|c| c.tcp_speed_bound / limit).collect();
            let worst = ratios.iter().copied().fold(0.0, f64::max);
            if worst <= 1.0 {
                break lines;
            }
            let stage = Instant::now();
            if stretches < STRETCH_ROUNDS {
                // Longer times for the knot spans of the moves that are too fast.
                stretches += 1;
                let mut factor = vec![1.0; knots.points.len() - 1];
                for (m, r) in moves.iter().zip(&ratios) {
                    for f in &mut factor[knots.key_index[m.key - 1]..knots.key_index[m.key]] {
                        *f = if *r > 1.0 { 1.02 * r } else { 1.0 };
                    }
                }
                let mut times = vec![timed.times[0]];
                for (w, f) in timed.times.windows(2).zip(&factor) {
                    times.push(times[times.len() - 1] + f * (w[1] - w[0]));
                }
                timed = self
                    .fit_at(
                        times,
                        &knots,
                        "the linear moves slowed for tcp_speed exceed a joint limit",
                    )
                    .map_err(timing_failure)?;
            } else {
                let k = worst * (1.0 + 1e-6);
                timed.slow_down(k);
                timed.limits = limits::check(&timed.trajectory, &self.bounds, 1e-9);
                self.note(format!(
                    "the motion was slowed uniformly by {k:.4} to keep the TCP within tcp_speed on the linear moves"
                ));
            }
            self.timings.timing += ms(stage);
        };
        let (mut check, mut collided) = self.check_motion(&timed, &knots);
        let mut torques = None;
        if check.clear {
            // The torques only for a motion that can be the answer (a colliding one is
            // repaired first).
            let duration = timed.trajectory.duration();
            (timed, torques) = self.meet_effort(timed)?;
            if timed.trajectory.duration() != duration {
                // Slowed for the torques: the same path, slower; certified again.
                lines = self.certify(&timed, &knots.key_index, moves);
                (check, collided) = self.check_motion(&timed, &knots);
            }
        }
        Ok(Attempt {
            timed,
            key_index: knots.key_index,
            check,
            collided,
            lines,
            torques,
        })
    }

    /// `timed` slowed uniformly, when a torque would exceed its effort limit, by the
    /// smallest factor that brings every torque within (sampled, then confirmed with the
    /// refined peaks), with the torque samples of the result; a failure naming the joint
    /// when gravity alone exceeds a limit.
    fn meet_effort(
        &mut self,
        mut timed: Timed,
    ) -> Result<(Timed, Option<effort::Samples>), Box<Failure>> {
        let Some((dynamics, gravity)) = &self.dynamics else {
            return Ok((timed, None));
        };
        let stage = Instant::now();
        let fail = |e: effort::GravityExceeds| {
            Box::new(Failure {
                stage: "dynamics",
                message: e.to_string(),
                key: None,
                segment: None,
                pair: None,
            })
        };
        let mut total = 1.0;
        let mut samples = effort::sample(
            dynamics,
            *gravity,
            &timed.trajectory,
            effort::Sampling::Pieces,
        );
        let mut k = effort::time_scale_for_effort(dynamics, *gravity, &timed.trajectory, &samples)
            .map_err(fail)?;
        for _ in 0..5 {
            if k <= 1.0 {
                break;
            }
            timed.slow_down(k);
            total *= k;
            // Between samples a peak may still exceed: slow by the square root of the
            // largest ratio (the inertial part shrinks with the square of the scale).
            samples = effort::sample(
                dynamics,
                *gravity,
                &timed.trajectory,
                effort::Sampling::Pieces,
            );
            let report = effort::check(
                dynamics,
                *gravity,
                self.task.gravity,
                &timed.trajectory,
                &samples,
            );
            let worst = report
                .joints
                .iter()
                .filter_map(|j| j.ratio)
                .fold(0.0, f64::max);
            k = if worst > 1.0 {
                worst.sqrt() * 1.0001
            } else {
                1.0
            };
        }
        if total > 1.0 {
            timed.limits = limits::check(&timed.trajectory, &self.bounds, 1e-9);
            self.note(format!(
                "the motion was slowed uniformly by {total:.4} to keep every torque within its effort limit"
            ));
        }
        // Every slowing was followed by new samples: they are the result's.
        self.timings.timing += ms(stage);
        Ok((timed, Some(samples)))
    }
}

/// The largest change of any joint between `a` and `b`, rad (m): the travel that sets a
/// piece's share of its segment's time.
fn largest_change(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |d, (x, y)| d.max((x - y).abs()))
}
