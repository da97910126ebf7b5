//! The pipeline: key poses -> every IK solution -> one per key by dynamic programming ->
//! key times from the limits (or as given) -> fit -> exact limit check and time scaling
//! -> certified clearance check -> repair when it collides. Each stage reports what it
//! did and how long it took.
//!
//! Repair, in order: the next-best solution sequences of the dynamic programming; then,
//! for the segment of the first collision, a joint-space RRT-Connect path from its first
//! key point to any solution of its last key (a goal set, when no linear move or via
//! points fix that key; edges certified clear with the margin plus
//! [`REPAIR_CLEARANCE`]), shortcut, whose waypoints are inserted as joint-space via
//! points, refitted and checked again; while that segment still collides, the via
//! points are densified (midpoints of the path's edges). It stops when the trajectory is
//! certified clear, or fails with the segment, the pair and everything tried.

use crate::choose::{self, KeySolutions};
use crate::effort::{self, EffortReport};
use crate::linear::{self, Deviation, Line, LineCertificate, Tcp};
use crate::rrt::{self, RrtOptions, RrtStats};
use crate::task::{KeyTarget, LinearTolerance, Motion, Task, Timing};
use crate::track::TrackFailure;
use loadplan_collision::{CheckOptions, CheckReport, CollisionWorld, WorldWorkspace};
use loadplan_ik::numeric::NumericOptions;
use loadplan_ik::{SolverKind, solver_for};
use loadplan_trajectory::timing::{self, AllocationOptions};
use loadplan_trajectory::{
    EndConditions, JointBounds, KeyPoints, LimitReport, Trajectory, fit, limits,
};
use serde::Serialize;
use std::time::Instant;

/// Clearance beyond the margin that repair paths keep (or half the clearance of the
/// segment's ends, when that is less), so the spline through their waypoints has room to
/// deviate from the straight edges (metres).
pub const REPAIR_CLEARANCE: f64 = 0.03;

/// How many solution sequences are tried before sampling-based repair.
pub const SEQUENCES: usize = 5;

/// Rounds of via-point densification per repaired segment.
const DENSIFY_ROUNDS: usize = 5;

/// The sampling step of the torque peak search, seconds.
pub const EFFORT_STEP: f64 = 0.004;

/// The first spacing of a linear move's via points: the TCP travel (metres) or turn
/// (radians) between them, whichever needs more.
pub const LINEAR_VIA_SPACING: (f64, f64) = (0.025, 0.05);

/// Rounds of halving a linear move's via spacing where the fit leaves its tolerance.
const LINEAR_ROUNDS: usize = 8;

/// Rounds of stretching linear moves' times to meet `tcp_speed` before the rest is met
/// by slowing the whole motion.
const STRETCH_ROUNDS: usize = 3;

/// What one key became.
#[derive(Clone, Debug, Serialize)]
pub struct KeyReport {
    /// Its name.
    pub name: String,
    /// `pose` or `joints`.
    pub kind: &'static str,
    /// IK solutions within the limits.
    pub solutions_found: usize,
    /// Of those, closer than the margin to something.
    pub solutions_in_collision: usize,
    /// The chosen joint vector.
    pub chosen: Option<Vec<f64>>,
    /// Its branch label.
    pub branch: Option<String>,
    /// Its time on the trajectory, seconds.
    pub time: Option<f64>,
    /// Distance from the key pose the trajectory reaches there, metres.
    pub position_error: Option<f64>,
    /// Angle from the key orientation the trajectory reaches there, radians.
    pub orientation_error: Option<f64>,
    /// For a key reached by a linear move: each solution of the previous key that the
    /// line was tracked from, and what became of it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub line_starts: Vec<LineStart>,
}

/// One start of a linear move's tracking.
#[derive(Clone, Debug, Serialize)]
pub struct LineStart {
    /// The start: a solution of the previous key.
    pub start: Vec<f64>,
    /// Its branch label.
    pub branch: String,
    /// Whether the line can be followed from it to its end.
    pub followed: bool,
    /// What stops it, when it cannot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<TrackFailure>,
    /// When it is followed to an end closer than the margin to something: that pair
    /// (the end is then no candidate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_in_collision: Option<[String; 2]>,
}

impl LineStart {
    /// Every start of key `i`'s linear move (none for other keys).
    fn of(keys: &[KeySolutions], i: usize) -> Vec<LineStart> {
        if keys[i].line.is_none() {
            return Vec::new();
        }
        keys[i - 1]
            .candidates
            .iter()
            .enumerate()
            .map(|(p, c)| {
                let failure = keys[i]
                    .track_failures
                    .iter()
                    .find(|(s, _)| *s == p)
                    .map(|(_, f)| f.clone());
                LineStart {
                    start: c.q.clone(),
                    branch: c.branch.to_string(),
                    followed: failure.is_none(),
                    failure,
                    end_in_collision: keys[i]
                        .end_collisions
                        .iter()
                        .find(|(s, _)| *s == p)
                        .map(|(_, pair)| pair.clone()),
                }
            })
            .collect()
    }
}

/// Why planning failed.
#[derive(Clone, Debug, Serialize)]
pub struct Failure {
    /// `ik` (a key has no usable solution), `linear` (a linear move cannot be followed or
    /// fitted within its tolerance), `timing` (the fit failed), `dynamics` (gravity alone
    /// exceeds an effort limit) or `collision` (repair did not succeed).
    pub stage: &'static str,
    /// A sentence saying what went wrong.
    pub message: String,
    /// The key concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    /// The segment concerned, by key names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment: Option<[String; 2]>,
    /// The colliding pair.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pair: Option<[String; 2]>,
}

/// One repair attempt.
#[derive(Clone, Debug, Serialize)]
pub struct RepairStep {
    /// What was tried.
    pub action: String,
    /// What came of it.
    pub result: String,
    /// Joint-space via points inserted, when any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub inserted: Vec<Vec<f64>>,
    /// RRT statistics, when the step searched.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<RrtStats>,
}

/// What one linear move became.
#[derive(Clone, Debug, Serialize)]
pub struct LinearReport {
    /// The key it starts at.
    pub from: String,
    /// The key it ends at.
    pub to: String,
    /// Length of its segment, metres.
    pub length: f64,
    /// Angle between its end orientations, radians.
    pub angle: f64,
    /// Its time interval on the trajectory, seconds.
    pub time: [f64; 2],
    /// Distance of the TCP from the segment, metres: certified bound, largest measured,
    /// tolerance.
    pub position: Deviation,
    /// Angle of the TCP's orientation from the shortest arc, radians.
    pub orientation: Deviation,
    /// An upper bound on the TCP's speed, m/s.
    pub tcp_speed_bound: f64,
    /// The largest TCP speed measured at an instant of the certification, m/s.
    pub tcp_speed_measured: f64,
    /// The task's `tcp_speed`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tcp_speed_limit: Option<f64>,
    /// Joint-space via points fitted inside it (configurations tracked on the line).
    pub via_points: usize,
}

/// Time spent in each stage, milliseconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Inverse kinematics and the collision filter of the solutions.
    pub ik: f64,
    /// Dynamic programming over the solutions.
    pub choose: f64,
    /// Key times, fitting, exact limit checks and time scaling.
    pub timing: f64,
    /// Certifying linear moves (their tracking is part of `ik`).
    pub linear: f64,
    /// Certified clearance checks.
    pub check: f64,
    /// Repair searches.
    pub repair: f64,
    /// Everything after loading.
    pub total: f64,
}

/// Everything the planner did, as written to `report.json`.
#[derive(Clone, Debug, Serialize)]
pub struct PlanReport {
    /// The task file.
    pub task: String,
    /// The task's name.
    pub name: String,
    /// The robot's name.
    pub robot: String,
    /// The IK solver used.
    pub solver: &'static str,
    /// The interpolation method.
    pub method: &'static str,
    /// `clear` or `failed`.
    pub outcome: &'static str,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
    /// The keys.
    pub keys: Vec<KeyReport>,
    /// Times of every point the trajectory passes (keys and via points), seconds.
    pub knot_times: Vec<f64>,
    /// Duration, seconds.
    pub duration: f64,
    /// Exact peaks of the trajectory against every limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitReport>,
    /// The linear moves, certified.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub linear: Vec<LinearReport>,
    /// The clearance certificate of the final trajectory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<CheckReport>,
    /// Joint torques of the final trajectory against the effort limits (when the robot has
    /// mass properties).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort: Option<EffortReport>,
    /// Repair attempts, in order.
    pub repair: Vec<RepairStep>,
    /// Stage timings.
    pub timings_ms: Timings,
    /// Things the user should know (the robot's load notes, changed timings).
    pub notes: Vec<String>,
}

/// A plan: the report and, when it succeeded, the trajectory.
pub struct Plan {
    /// The report.
    pub report: PlanReport,
    /// The certified trajectory (active joints in chain order).
    pub trajectory: Option<Trajectory>,
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// The robot's limits as trajectory bounds, in joint order.
fn bounds(robot: &loadplan_robot::Robot) -> Vec<JointBounds> {
    robot
        .active_joints()
        .map(|j| JointBounds {
            lower: j.limits.lower,
            upper: j.limits.upper,
            velocity: j.limits.velocity,
            acceleration: j.limits.acceleration,
            jerk: j.limits.jerk,
        })
        .collect()
}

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

struct Timed {
    trajectory: Trajectory,
    times: Vec<f64>,
    limits: LimitReport,
}

impl Timed {
    /// Slowed uniformly by `k` (> 1) about its start: the same path, every time after the
    /// start stretched by `k` (the limit report is left for the caller to redo).
    fn slow_down(&mut self, k: f64) {
        let t0 = self.trajectory.start();
        self.trajectory = self.trajectory.time_scaled(k);
        for t in &mut self.times {
            *t = t0 + k * (*t - t0);
        }
    }
}

struct Planner<'t, 'w> {
    task: &'t Task,
    world: &'w CollisionWorld<'t>,
    /// The dynamics with the carried objects and gravity in the root frame, when the
    /// robot has mass.
    dynamics: Option<(
        loadplan_robot::Dynamics<'t>,
        loadplan_robot::nalgebra::Vector3<f64>,
    )>,
    names: Vec<String>,
    bounds: Vec<JointBounds>,
    ws: WorldWorkspace,
    timings: Timings,
    notes: Vec<String>,
}

impl Planner<'_, '_> {
    /// Times for `points` (keys with via points; `key_index[i]` is where key `i` sits;
    /// `groups` as [`guess_durations`] takes them), the fit, and the time scaling within
    /// the limits.
    fn time_and_fit(
        &mut self,
        points: &[Vec<f64>],
        key_index: &[usize],
        groups: &[usize],
    ) -> Result<Timed, String> {
        let start = Instant::now();
        let given: Option<Vec<f64>> = self.task.keys.iter().map(|k| k.time).collect();
        let ends = EndConditions::default();
        let method = self.task.method;
        let result = match given {
            Some(key_times) => {
                // Via points share their segment's time in proportion to joint travel.
                let mut times = vec![0.0; points.len()];
                for (s, w) in key_index.windows(2).enumerate() {
                    // Every knot gets a share, even where the joints do not move.
                    let lengths: Vec<f64> = (w[0]..w[1])
                        .map(|i| rrt::distance(&points[i], &points[i + 1]) + 1e-3)
                        .collect();
                    let total: f64 = lengths.iter().sum();
                    let mut t = key_times[s];
                    times[w[0]] = t;
                    for (i, l) in (w[0]..w[1]).zip(&lengths) {
                        t += (key_times[s + 1] - key_times[s]) * l / total;
                        times[i + 1] = t;
                    }
                }
                self.fit_at(times, points, "the given key times exceed the joint limits")?
            }
            None => {
                let mut times = vec![0.0];
                for h in guess_durations(points, &self.bounds, groups) {
                    times.push(times[times.len() - 1] + h);
                }
                let key = KeyPoints::new(times, points).map_err(|e| e.to_string())?;
                let (trajectory, times) = match self.task.timing {
                    Timing::Allocate => {
                        let options = AllocationOptions {
                            subdivisions: 2,
                            sweeps: 4,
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
                        (a.trajectory, a.key_times)
                    }
                    Timing::Uniform => {
                        let q = fit(&key, method, &ends, self.names.clone())
                            .map_err(|e| e.to_string())?;
                        let (scaled, k) = timing::uniform_scale(&q, &self.bounds);
                        (scaled, key.times().iter().map(|t| k * t).collect())
                    }
                };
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

    /// Adds `note` to the plan's notes, once.
    fn note(&mut self, note: String) {
        if !self.notes.contains(&note) {
            self.notes.push(note);
        }
    }

    /// The fit through `points` at `times`; when it exceeds a limit, slowed uniformly until
    /// it does not, with a note that says so and `why` it did.
    fn fit_at(&mut self, times: Vec<f64>, points: &[Vec<f64>], why: &str) -> Result<Timed, String> {
        let key = KeyPoints::new(times, points).map_err(|e| e.to_string())?;
        let q = fit(
            &key,
            self.task.method,
            &EndConditions::default(),
            self.names.clone(),
        )
        .map_err(|e| e.to_string())?;
        let report = limits::check(&q, &self.bounds, 1e-9);
        if report.within {
            return Ok(Timed {
                times: key.times().to_vec(),
                trajectory: q,
                limits: report,
            });
        }
        let k = limits::uniform_scale_needed(&q, &self.bounds);
        self.note(format!("{why}: the motion was slowed uniformly by {k:.4}"));
        let mut timed = Timed {
            times: key.times().to_vec(),
            trajectory: q,
            limits: report,
        };
        timed.slow_down(k);
        timed.limits = limits::check(&timed.trajectory, &self.bounds, 1e-9);
        Ok(timed)
    }

    /// The certified check; a collision ends the check there (the report names the first
    /// one found), a clear trajectory gets its refined lower bound.
    fn check(&mut self, trajectory: &Trajectory) -> CheckReport {
        let start = Instant::now();
        let options = CheckOptions {
            stop_at_first: true,
            ..CheckOptions::default()
        };
        let report = self.world.check(trajectory, &options, &mut self.ws);
        self.timings.check += ms(start);
        report
    }
}

/// The midpoint of two configurations.
fn midpoint(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
}

/// The configuration of each key in the solution sequence `sequence`.
fn configurations(keys: &[KeySolutions], sequence: &[usize]) -> Vec<Vec<f64>> {
    sequence
        .iter()
        .zip(keys)
        .map(|(&c, k)| k.candidates[c].q.clone())
        .collect()
}

/// The segment (between keys `s` and `s + 1`) containing time `t`.
fn segment_at(key_times: &[f64], t: f64) -> usize {
    (0..key_times.len() - 1)
        .rfind(|&s| key_times[s] <= t)
        .unwrap_or(0)
}

/// A linear move of a solution sequence, and which of its tracked configurations are
/// via points.
struct LinearMove {
    /// The key it ends at (it starts at the key before).
    key: usize,
    line: Line,
    tolerance: LinearTolerance,
    /// Fraction along the line and configuration of each tracked step, from the start
    /// (0) to the key (1).
    path: Vec<(f64, Vec<f64>)>,
    /// Indices into `path` of its knots: 0, the via points, the last.
    knots: Vec<usize>,
}

impl LinearMove {
    /// The linear moves of `sequence`, via points every [`LINEAR_VIA_SPACING`].
    fn of(task: &Task, keys: &[KeySolutions], sequence: &[usize]) -> Vec<LinearMove> {
        let mut moves = Vec::new();
        for (key, k) in task.keys.iter().enumerate() {
            let (Motion::Linear(tolerance), Some(line)) = (k.motion, keys[key].line) else {
                continue;
            };
            let c = &keys[key].candidates[sequence[key]];
            let start = &keys[key - 1].candidates[sequence[key - 1]].q;
            let path: Vec<(f64, Vec<f64>)> = std::iter::once((0.0, start.clone()))
                .chain(c.line.iter().cloned())
                .collect();
            let n = path.len() - 1;
            let parts = (line.length() / LINEAR_VIA_SPACING.0)
                .max(line.angle() / LINEAR_VIA_SPACING.1)
                .ceil()
                .clamp(1.0, n as f64) as usize;
            let mut knots: Vec<usize> = (0..=parts).map(|p| (p * n + parts / 2) / parts).collect();
            knots.dedup();
            moves.push(LinearMove {
                key,
                line,
                tolerance,
                path,
                knots,
            });
        }
        moves
    }

    /// Its via points.
    fn vias(&self) -> Vec<Vec<f64>> {
        self.knots[1..self.knots.len() - 1]
            .iter()
            .map(|&k| self.path[k].1.clone())
            .collect()
    }

    /// Halves the knot spans `split` says need it (given the span's index); false when
    /// none of them can be (their knots are neighbouring tracked steps).
    fn refine(&mut self, mut split: impl FnMut(usize) -> bool) -> bool {
        let added: Vec<usize> = self
            .knots
            .windows(2)
            .enumerate()
            .filter(|&(w, k)| k[1] - k[0] > 1 && split(w))
            .map(|(_, k)| (k[0] + k[1]) / 2)
            .collect();
        self.knots.extend_from_slice(&added);
        self.knots.sort_unstable();
        !added.is_empty()
    }
}

/// The knots of a motion: the key configurations with the via points of each segment
/// (`vias[s]` between keys `s` and `s + 1`; a linear move's own for its segment).
struct Knots {
    points: Vec<Vec<f64>>,
    /// Where each key sits among the points.
    key_index: Vec<usize>,
    /// The timing group of each span between points: its own for a span of a free move,
    /// one for all the spans of a linear move.
    groups: Vec<usize>,
}

impl Knots {
    fn new(keys_q: &[Vec<f64>], vias: &[Vec<Vec<f64>>], moves: &[LinearMove]) -> Self {
        let mut knots = Knots {
            points: Vec::new(),
            key_index: Vec::new(),
            groups: Vec::new(),
        };
        for (i, q) in keys_q.iter().enumerate() {
            knots.key_index.push(knots.points.len());
            knots.points.push(q.clone());
            if i + 1 == keys_q.len() {
                break;
            }
            let group = knots.groups.last().map_or(0, |g| g + 1);
            match moves.iter().find(|m| m.key == i + 1) {
                Some(m) => {
                    knots.points.extend(m.vias());
                    knots
                        .groups
                        .extend(std::iter::repeat_n(group, m.knots.len() - 1));
                }
                None => {
                    let free = vias.get(i).map_or(&[][..], |v| v.as_slice());
                    knots.points.extend(free.iter().cloned());
                    knots.groups.extend(group..=group + free.len());
                }
            }
        }
        knots
    }
}

/// A timed, checked motion.
struct Attempt {
    timed: Timed,
    /// Where each key sits among the knots.
    key_index: Vec<usize>,
    check: CheckReport,
    /// The certificate of each linear move.
    lines: Vec<LineCertificate>,
}

impl Attempt {
    /// The time of each key, seconds.
    fn key_times(&self) -> Vec<f64> {
        self.key_index
            .iter()
            .map(|&i| self.timed.times[i])
            .collect()
    }
}

/// A certified trajectory and where it came from.
struct Found {
    /// Index of the candidate chosen for each key.
    sequence: Vec<usize>,
    attempt: Attempt,
    moves: Vec<LinearMove>,
}

/// What trying the solution sequences gave: a certified trajectory, or the first
/// collision of the best sequence that could be fitted.
enum Tried {
    Clear(Box<Found>),
    /// The best sequence that collided (its rank), the segment and the pair.
    Collided(usize, usize, [String; 2]),
}

impl Planner<'_, '_> {
    /// Times, fits and checks the motion through `keys_q` with the via points `vias` of
    /// free segments and those of the linear moves `moves`, refined until every linear
    /// move is certified within its tolerance (and stretched in time to meet
    /// `tcp_speed`).
    fn attempt(
        &mut self,
        keys_q: &[Vec<f64>],
        vias: &[Vec<Vec<f64>>],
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
        let mut knots = Knots::new(keys_q, vias, moves);
        let mut timed = self
            .time_and_fit(&knots.points, &knots.key_index, &knots.groups)
            .map_err(timing_failure)?;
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
                knots = Knots::new(keys_q, vias, moves);
                timed = self
                    .time_and_fit(&knots.points, &knots.key_index, &knots.groups)
                    .map_err(timing_failure)?;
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
                        &knots.points,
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
        let duration = timed.trajectory.duration();
        let timed = self.meet_effort(timed)?;
        if timed.trajectory.duration() != duration {
            // Slowed for the torques: the same path, slower; certified again.
            lines = self.certify(&timed, &knots.key_index, moves);
        }
        let check = self.check(&timed.trajectory);
        Ok(Attempt {
            timed,
            key_index: knots.key_index,
            check,
            lines,
        })
    }

    /// The certificate of each linear move of `timed`.
    fn certify(
        &mut self,
        timed: &Timed,
        key_index: &[usize],
        moves: &[LinearMove],
    ) -> Vec<LineCertificate> {
        let stage = Instant::now();
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let lines = moves
            .iter()
            .map(|m| {
                let span = (
                    timed.times[key_index[m.key - 1]],
                    timed.times[key_index[m.key]],
                );
                linear::certify(&mut tcp, &timed.trajectory, span, &m.line, &m.tolerance)
            })
            .collect();
        self.timings.linear += ms(stage);
        lines
    }

    /// More via points where the linear moves leave their tolerance: each knot span that
    /// overlaps the interval the certificate could not prove, or whose midpoint strays
    /// more than half the tolerance. False when no span can be split.
    fn refine(
        &mut self,
        timed: &Timed,
        key_index: &[usize],
        moves: &mut [LinearMove],
        lines: &[LineCertificate],
    ) -> bool {
        let stage = Instant::now();
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let mut refined = false;
        for (m, c) in moves.iter_mut().zip(lines) {
            if c.within {
                continue;
            }
            let first = key_index[m.key - 1];
            let times: Vec<f64> = (0..m.knots.len()).map(|k| timed.times[first + k]).collect();
            let outside = c.outside.unwrap_or([times[0], times[times.len() - 1]]);
            let (line, tolerance) = (m.line, m.tolerance);
            refined |= m.refine(|w| {
                let (ta, tb) = (times[w], times[w + 1]);
                let pose = tcp.pose(&timed.trajectory, 0.5 * (ta + tb));
                (tb >= outside[0] && ta <= outside[1])
                    || line.position_error(&pose.translation.vector) > 0.5 * tolerance.position
                    || line.orientation_error(&pose.rotation) > 0.5 * tolerance.orientation
            });
        }
        self.timings.linear += ms(stage);
        refined
    }

    /// The failure of a linear move the fit cannot bring within its tolerance.
    fn linear_failure(
        &self,
        timed: &Timed,
        m: &LinearMove,
        c: &LineCertificate,
        why: &str,
    ) -> Box<Failure> {
        let names = [
            self.task.keys[m.key - 1].name.clone(),
            self.task.keys[m.key].name.clone(),
        ];
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let outside = c.outside.unwrap_or([timed.trajectory.start(); 2]);
        let p = tcp.pose(&timed.trajectory, 0.5 * (outside[0] + outside[1]));
        let along = m.line.fraction_of(&p.translation.vector);
        Box::new(Failure {
            stage: "linear",
            message: format!(
                "the linear move from '{}' to '{}' leaves its tolerance ({} m, {} rad) about {:.0}% along the line: measured {:.5} m and {:.5} rad, certified at most {:.5} m and {:.5} rad, {why}; loosen linear_tolerance or shorten the move",
                names[0],
                names[1],
                m.tolerance.position,
                m.tolerance.orientation,
                100.0 * along,
                c.position.measured,
                c.orientation.measured,
                c.position.certified,
                c.orientation.certified,
            ),
            key: Some(names[1].clone()),
            segment: Some(names),
            pair: None,
        })
    }

    /// `timed` slowed uniformly, when a torque would exceed its effort limit, by the
    /// smallest factor that brings every torque within (sampled, then confirmed with the
    /// refined peaks); a failure naming the joint when gravity alone exceeds a limit.
    fn meet_effort(&mut self, mut timed: Timed) -> Result<Timed, Box<Failure>> {
        let Some((dynamics, gravity)) = &self.dynamics else {
            return Ok(timed);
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
        let mut k =
            effort::time_scale_for_effort(dynamics, *gravity, &timed.trajectory, EFFORT_STEP)
                .map_err(fail)?;
        for _ in 0..5 {
            if k <= 1.0 {
                break;
            }
            timed.slow_down(k);
            total *= k;
            // Between samples a peak may still exceed: slow by the square root of the
            // largest ratio (the inertial part shrinks with the square of the scale).
            let report = effort::check(
                dynamics,
                *gravity,
                self.task.gravity,
                &timed.trajectory,
                EFFORT_STEP,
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
        self.timings.timing += ms(stage);
        Ok(timed)
    }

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
    fn try_sequences(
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
    fn repair(
        &mut self,
        keys: &[KeySolutions],
        sequence: &mut [usize],
        moves: &mut [LinearMove],
        (mut segment, mut pair): (usize, [String; 2]),
        log: &mut Vec<RepairStep>,
    ) -> Result<Attempt, Box<Failure>> {
        let world = self.world;
        let robot = &self.task.robot;
        let key_name = |i: usize| self.task.keys[i].name.clone();
        let mut keys_q = configurations(keys, sequence);
        let keys_q = &mut keys_q;
        let mut vias: Vec<Vec<Vec<f64>>> = vec![Vec::new(); keys_q.len() - 1];
        let mut rounds = vec![0usize; keys_q.len() - 1];
        let (lower, upper): (Vec<f64>, Vec<f64>) = robot
            .active_joints()
            .map(|j| {
                (
                    j.limits.lower.max(-std::f64::consts::PI),
                    j.limits.upper.min(std::f64::consts::PI),
                )
            })
            .unzip();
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
                let stage = Instant::now();
                // Keep REPAIR_CLEARANCE beyond the margin, or half what the segment's ends have.
                let ends = [&keys_q[segment], &keys_q[segment + 1]]
                    .map(|q| world.clearance(q, 0.0, &mut self.ws).min_clearance)
                    .into_iter()
                    .fold(f64::INFINITY, f64::min);
                let extra = REPAIR_CLEARANCE.min(0.5 * (ends - world.margin())).max(0.0);
                let inflated = world.with_margin(world.margin() + extra);
                let options = RrtOptions {
                    seed: self.task.seed.wrapping_add(segment as u64),
                    ..RrtOptions::default()
                };
                let mut ws = inflated.workspace();
                // The goal set: every solution of the segment's last key that keeps the
                // inflated margin, the one in the sequence first, unless a linear move or
                // the via points of the next segment fix that key.
                let end = segment + 1;
                let fixed = moves.iter().any(|m| m.key == end + 1)
                    || vias.get(end).is_some_and(|v| !v.is_empty());
                let mut roots = vec![sequence[end]];
                if !fixed {
                    for (c, candidate) in keys[end].candidates.iter().enumerate() {
                        if c != sequence[end]
                            && inflated.clearance(&candidate.q, 0.0, &mut ws).clear
                        {
                            roots.push(c);
                        }
                    }
                }
                let goals: Vec<Vec<f64>> = roots
                    .iter()
                    .map(|&c| keys[end].candidates[c].q.clone())
                    .collect();
                let (found, stats) = rrt::connect(
                    &inflated,
                    std::slice::from_ref(&keys_q[segment]),
                    &goals,
                    (&lower, &upper),
                    &options,
                    &mut ws,
                );
                self.timings.repair += ms(stage);
                let Some(found) = found else {
                    log.push(RepairStep {
                        action: format!("RRT-Connect {between}"),
                        result: "no path found".into(),
                        inserted: Vec::new(),
                        search: Some(stats),
                    });
                    return Err(self.segment_failure(
                        segment,
                        pair,
                        "no collision-free joint-space path was found",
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
                let action = if goals.len() > 1 {
                    format!(
                        "RRT-Connect {between} (to any of {} solutions), shortcut",
                        goals.len()
                    )
                } else {
                    format!("RRT-Connect {between}, shortcut")
                };
                log.push(RepairStep {
                    action,
                    result,
                    inserted: vias[segment].clone(),
                    search: Some(stats),
                });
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
                let polyline: Vec<&Vec<f64>> = std::iter::once(&keys_q[segment])
                    .chain(&vias[segment])
                    .chain(std::iter::once(&keys_q[segment + 1]))
                    .collect();
                let mut dense = Vec::new();
                for w in polyline.windows(2) {
                    dense.push(midpoint(w[0], w[1]));
                    dense.push(w[1].clone());
                }
                dense.pop();
                let added = dense.len() - vias[segment].len();
                vias[segment] = dense;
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
}

/// Plans `task`. Never panics on a loaded task; failures are reported in the plan.
pub fn plan(task: &Task) -> Plan {
    let start = Instant::now();
    let robot = &task.robot;
    let world = CollisionWorld::new(robot, &task.scene, &task.srdf.0, task.srdf.1.as_deref())
        .expect("Task::load built this world once already");
    let numeric = NumericOptions {
        all: true,
        random_seed: task.seed,
        ..NumericOptions::default()
    };
    let solver =
        solver_for(robot, SolverKind::Auto, numeric).expect("the automatic choice always builds");
    let (dynamics, gravity) = effort::dynamics_of(robot, &task.scene, task.gravity);
    let mut notes = robot.notes().to_vec();
    notes.extend(task.scene.notes.iter().cloned());
    if dynamics.has_mass() {
        notes.extend(dynamics.warnings());
    }
    let mut planner = Planner {
        task,
        world: &world,
        dynamics: dynamics.has_mass().then_some((dynamics, gravity)),
        names: robot
            .active_joint_names()
            .iter()
            .map(|n| n.to_string())
            .collect(),
        bounds: bounds(robot),
        ws: world.workspace(),
        timings: Timings::default(),
        notes,
    };
    let stage = Instant::now();
    let keys = choose::solve_keys(
        &task.keys,
        robot,
        &world,
        solver.as_ref(),
        &task.scene.robot_pose,
        &task.tool,
        &mut planner.ws,
    );
    planner.timings.ik = ms(stage);
    let mut report = PlanReport {
        task: task.path.display().to_string(),
        name: task.name.clone(),
        robot: robot.name().to_string(),
        solver: solver.name(),
        method: task.method.name(),
        outcome: "failed",
        failure: None,
        keys: task
            .keys
            .iter()
            .zip(&keys)
            .enumerate()
            .map(|(i, (k, s))| KeyReport {
                name: k.name.clone(),
                kind: match k.target {
                    KeyTarget::Pose(_) => "pose",
                    KeyTarget::Joints(_) => "joints",
                },
                solutions_found: s.found,
                solutions_in_collision: s.in_collision,
                chosen: None,
                branch: None,
                time: None,
                position_error: None,
                orientation_error: None,
                line_starts: LineStart::of(&keys, i),
            })
            .collect(),
        knot_times: Vec::new(),
        duration: 0.0,
        limits: None,
        linear: Vec::new(),
        clearance: None,
        effort: None,
        repair: Vec::new(),
        timings_ms: Timings::default(),
        notes: Vec::new(),
    };
    let result = (|| -> Result<Found, Box<Failure>> {
        if let Some(failure) = unusable_key(&keys, world.margin()) {
            return Err(Box::new(failure));
        }
        let stage = Instant::now();
        let weights: Vec<f64> = planner
            .bounds
            .iter()
            .map(|b| {
                if b.velocity.is_finite() {
                    1.0 / b.velocity
                } else {
                    1.0
                }
            })
            .collect();
        let sequences = choose::best_sequences(&keys, &weights, SEQUENCES);
        planner.timings.choose = ms(stage);
        match planner.try_sequences(&keys, &sequences, &mut report.repair)? {
            Tried::Clear(found) => Ok(*found),
            Tried::Collided(rank, segment, pair) => {
                let mut sequence = sequences[rank].1.clone();
                let mut moves = LinearMove::of(task, &keys, &sequence);
                let attempt = planner.repair(
                    &keys,
                    &mut sequence,
                    &mut moves,
                    (segment, pair),
                    &mut report.repair,
                )?;
                Ok(Found {
                    sequence,
                    attempt,
                    moves,
                })
            }
        }
    })();
    if let Ok(found) = &result {
        describe_keys(&mut report, &planner, &keys, found);
        if let Some((dynamics, gravity)) = &planner.dynamics {
            let stage = Instant::now();
            report.effort = Some(effort::check(
                dynamics,
                *gravity,
                task.gravity,
                &found.attempt.timed.trajectory,
                EFFORT_STEP,
            ));
            planner.timings.timing += ms(stage);
        }
        report.linear = linear_reports(task, found);
    }
    let mut timings = planner.timings;
    timings.total = ms(start);
    report.timings_ms = timings;
    report.notes = planner.notes;
    match result {
        Ok(found) => {
            let Attempt { timed, check, .. } = found.attempt;
            report.outcome = "clear";
            report.duration = timed.trajectory.duration();
            report.knot_times = timed.times;
            report.limits = Some(timed.limits);
            report.clearance = Some(check);
            Plan {
                report,
                trajectory: Some(timed.trajectory),
            }
        }
        Err(failure) => {
            report.failure = Some(*failure);
            Plan {
                report,
                trajectory: None,
            }
        }
    }
}

/// What became of each linear move of `found`.
fn linear_reports(task: &Task, found: &Found) -> Vec<LinearReport> {
    let times = found.attempt.key_times();
    found
        .moves
        .iter()
        .zip(&found.attempt.lines)
        .map(|(m, c)| LinearReport {
            from: task.keys[m.key - 1].name.clone(),
            to: task.keys[m.key].name.clone(),
            length: m.line.length(),
            angle: m.line.angle(),
            time: [times[m.key - 1], times[m.key]],
            position: c.position,
            orientation: c.orientation,
            tcp_speed_bound: c.tcp_speed_bound,
            tcp_speed_measured: c.tcp_speed_measured,
            tcp_speed_limit: task.tcp_speed,
            via_points: m.knots.len() - 2,
        })
        .collect()
}

/// The first key with no usable solution, as a failure.
fn unusable_key(keys: &[KeySolutions], margin: f64) -> Option<Failure> {
    let i = keys.iter().position(|k| k.candidates.is_empty())?;
    let k = &keys[i];
    if let (0, Some(line)) = (k.found, k.line) {
        return Some(linear_failure(&keys[i - 1], k, &line, margin));
    }
    let message = if k.found == 0 {
        format!(
            "key pose '{}' is unreachable: no IK solution within the joint limits",
            k.name
        )
    } else {
        let nearest = k
            .nearest_rejection
            .as_ref()
            .map(|(p, d)| format!("; the best has {} and {} at {d:.4} m", p[0], p[1]))
            .unwrap_or_default();
        format!(
            "every IK solution of key pose '{}' ({}) is closer than the margin ({margin} m) to something{nearest}",
            k.name, k.found
        )
    };
    Some(Failure {
        stage: "ik",
        message,
        key: Some(k.name.clone()),
        segment: None,
        pair: k.nearest_rejection.as_ref().map(|(p, _)| p.clone()),
    })
}

/// A linear move that no usable solution of its previous key `from` can follow: what
/// stops each (alike ones together), and the solutions dropped before for collision.
fn linear_failure(from: &KeySolutions, k: &KeySolutions, line: &Line, margin: f64) -> Failure {
    let mut groups: Vec<(String, usize)> = Vec::new();
    for (p, f) in &k.track_failures {
        let what = format!(
            "{}: {} {:.1}% along the line ({:.4} m from '{}')",
            from.candidates[*p].branch,
            f.reason,
            100.0 * f.at,
            f.at * line.length(),
            from.name
        );
        match groups.iter_mut().find(|(w, _)| *w == what) {
            Some((_, n)) => *n += 1,
            None => groups.push((what, 1)),
        }
    }
    let starts: Vec<String> = groups
        .into_iter()
        .map(|(what, n)| {
            if n > 1 {
                what.replacen(':', &format!(" ({n} solutions):"), 1)
            } else {
                what
            }
        })
        .collect();
    let dropped = if from.in_collision > 0 {
        let pair = from
            .nearest_rejection
            .as_ref()
            .map(|(p, d)| format!(" (the least deep: {} and {} at {d:.4} m)", p[0], p[1]))
            .unwrap_or_default();
        format!(
            "; {} other solution(s) of '{}' are closer than the margin ({margin} m) to something{pair}",
            from.in_collision, from.name
        )
    } else {
        String::new()
    };
    Failure {
        stage: "linear",
        message: format!(
            "the linear move from '{}' to '{}' cannot be followed from any usable solution of '{}': {}{dropped}",
            from.name,
            k.name,
            from.name,
            starts.join("; ")
        ),
        key: Some(k.name.clone()),
        segment: Some([from.name.clone(), k.name.clone()]),
        pair: None,
    }
}

/// Fills each key's chosen solution, time and the error with which the trajectory
/// reaches its pose (forward kinematics at the key's time).
fn describe_keys(
    report: &mut PlanReport,
    planner: &Planner<'_, '_>,
    keys: &[KeySolutions],
    found: &Found,
) {
    let robot = &planner.task.robot;
    let mut fk = robot.workspace();
    let mut q = vec![0.0; robot.dof()];
    for (i, k) in report.keys.iter_mut().enumerate() {
        let c = &keys[i].candidates[found.sequence[i]];
        let t = found.attempt.timed.times[found.attempt.key_index[i]];
        k.chosen = Some(c.q.clone());
        k.branch = Some(c.branch.to_string());
        k.time = Some(t);
        if let KeyTarget::Pose(tcp) = &planner.task.keys[i].target {
            found.attempt.timed.trajectory.position_into(t, &mut q);
            robot.forward(&q, &mut fk);
            let reached =
                planner.task.scene.robot_pose * fk.link_pose(robot.chain().tip) * planner.task.tool;
            k.position_error = Some((reached.translation.vector - tcp.translation.vector).norm());
            k.orientation_error = Some(reached.rotation.angle_to(&tcp.rotation));
        }
    }
}
