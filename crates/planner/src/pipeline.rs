//! The pipeline: key poses -> every IK solution -> one per key by dynamic programming ->
//! key times from the limits (or as given) -> fit -> exact limit check and time scaling
//! -> certified clearance check -> repair when it collides. Each stage reports what it
//! did and how long it took.
//!
//! Repair, in order: the next-best solution sequences of the dynamic programming; then,
//! for the segment of the first collision, a joint-space RRT-Connect path between its
//! key points (edges certified clear with the margin plus [`REPAIR_CLEARANCE`]),
//! shortcut, whose waypoints are inserted as joint-space via points, refitted and checked
//! again; while that segment still collides, the via points are densified (midpoints of
//! the path's edges). It stops when the trajectory is certified clear, or fails with the
//! segment, the pair and everything tried.

use crate::choose::{self, KeySolutions};
use crate::effort::{self, EffortReport};
use crate::rrt::{self, RrtOptions, RrtStats};
use crate::task::{KeyTarget, Task, Timing};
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
}

/// Why planning failed.
#[derive(Clone, Debug, Serialize)]
pub struct Failure {
    /// `ik` (a key has no usable solution), `timing` (the fit failed), `dynamics` (gravity
    /// alone exceeds an effort limit) or `collision` (repair did not succeed).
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

/// Time spent in each stage, milliseconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Inverse kinematics and the collision filter of the solutions.
    pub ik: f64,
    /// Dynamic programming over the solutions.
    pub choose: f64,
    /// Key times, fitting, exact limit checks and time scaling.
    pub timing: f64,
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

/// A first guess of each segment's duration from the limits: the longer of the time at
/// full speed (times 1.5, for the spline's peak over its mean) and the time to cover the
/// distance from rest to rest at full acceleration (`sqrt(6 d / a)`, the cubic's); at
/// least 50 ms.
fn guess_durations(points: &[Vec<f64>], bounds: &[JointBounds]) -> Vec<f64> {
    points
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .zip(bounds)
                .map(|((a, b), l)| {
                    let d = (b - a).abs();
                    let by_speed = if l.velocity.is_finite() {
                        1.5 * d / l.velocity
                    } else {
                        0.0
                    };
                    let by_acceleration = if l.acceleration.is_finite() {
                        (6.0 * d / l.acceleration).sqrt()
                    } else {
                        0.0
                    };
                    by_speed.max(by_acceleration)
                })
                .fold(0.05, f64::max)
        })
        .collect()
}

struct Timed {
    trajectory: Trajectory,
    times: Vec<f64>,
    limits: LimitReport,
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
    /// Times for `points` (keys with via points; `key_index[i]` is where key `i` sits),
    /// the fit, and the time scaling within the limits.
    fn time_and_fit(&mut self, points: &[Vec<f64>], key_index: &[usize]) -> Result<Timed, String> {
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
                let key = KeyPoints::new(times, points).map_err(|e| e.to_string())?;
                let q = fit(&key, method, &ends, self.names.clone()).map_err(|e| e.to_string())?;
                let report = limits::check(&q, &self.bounds, 1e-9);
                if report.within {
                    Timed {
                        times: key.times().to_vec(),
                        trajectory: q,
                        limits: report,
                    }
                } else {
                    let (scaled, k) = timing::uniform_scale(&q, &self.bounds);
                    let note = format!(
                        "the given key times exceed the joint limits: the motion was slowed uniformly by {k:.4}"
                    );
                    if !self.notes.contains(&note) {
                        self.notes.push(note);
                    }
                    let t0 = key.times()[0];
                    Timed {
                        times: key.times().iter().map(|t| t0 + k * (t - t0)).collect(),
                        limits: limits::check(&scaled, &self.bounds, 1e-9),
                        trajectory: scaled,
                    }
                }
            }
            None => {
                let mut times = vec![0.0];
                for h in guess_durations(points, &self.bounds) {
                    times.push(times[times.len() - 1] + h);
                }
                let key = KeyPoints::new(times, points).map_err(|e| e.to_string())?;
                let (trajectory, times) = match self.task.timing {
                    Timing::Allocate => {
                        let options = AllocationOptions {
                            subdivisions: 2,
                            sweeps: 2,
                        };
                        let a = timing::allocate(
                            &key,
                            method,
                            &ends,
                            &self.names,
                            &self.bounds,
                            options,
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

/// A certified trajectory and where it came from.
struct Found {
    /// Index of the candidate chosen for each key.
    sequence: Vec<usize>,
    /// Where each key sits among the knots.
    key_index: Vec<usize>,
    timed: Timed,
    check: CheckReport,
}

/// What trying the solution sequences gave: a certified trajectory, or the first
/// collision of the best sequence (its segment and pair).
enum Tried {
    Clear(Box<Found>),
    Collided(usize, [String; 2]),
}

impl Planner<'_, '_> {
    /// Times, fits and checks `points` (`key_index[i]`: where key `i` sits).
    fn attempt(
        &mut self,
        points: &[Vec<f64>],
        key_index: &[usize],
    ) -> Result<(Timed, CheckReport), Box<Failure>> {
        let timed = self.time_and_fit(points, key_index).map_err(|message| {
            Box::new(Failure {
                stage: "timing",
                message,
                key: None,
                segment: None,
                pair: None,
            })
        })?;
        let timed = self.meet_effort(timed)?;
        let check = self.check(&timed.trajectory);
        Ok((timed, check))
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
            let t0 = timed.trajectory.start();
            timed.trajectory = timed.trajectory.time_scaled(k);
            timed.times = timed.times.iter().map(|t| t0 + k * (t - t0)).collect();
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
            let note = format!(
                "the motion was slowed uniformly by {total:.4} to keep every torque within its effort limit"
            );
            if !self.notes.contains(&note) {
                self.notes.push(note);
            }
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
    /// collision of the best one (its segment and pair).
    fn try_sequences(
        &mut self,
        keys: &[KeySolutions],
        sequences: &[(f64, Vec<usize>)],
        repair: &mut Vec<RepairStep>,
    ) -> Result<Tried, Box<Failure>> {
        let mut first = None;
        for (rank, (_, seq)) in sequences.iter().enumerate() {
            let points = configurations(keys, seq);
            let key_index: Vec<usize> = (0..points.len()).collect();
            let (timed, check) = self.attempt(&points, &key_index)?;
            if check.clear {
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
                    key_index,
                    timed,
                    check,
                })));
            }
            let c = &check.collisions[0];
            let s = segment_at(&timed.times, c.t_start);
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
            first.get_or_insert((s, c.pair.clone()));
        }
        let (segment, pair) = first.expect("at least one sequence was tried");
        Ok(Tried::Collided(segment, pair))
    }

    /// Sampling-based repair of the key configurations `keys_q`, starting from a
    /// collision in `segment` of `pair`.
    fn repair(
        &mut self,
        keys_q: &[Vec<f64>],
        (mut segment, mut pair): (usize, [String; 2]),
        log: &mut Vec<RepairStep>,
    ) -> Result<(Vec<usize>, Timed, CheckReport), Box<Failure>> {
        let world = self.world;
        let robot = &self.task.robot;
        let key_name = |i: usize| self.task.keys[i].name.clone();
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
                let (path, stats) = rrt::connect(
                    &inflated,
                    &keys_q[segment],
                    &keys_q[segment + 1],
                    (&lower, &upper),
                    &options,
                    &mut ws,
                );
                self.timings.repair += ms(stage);
                let Some(path) = path else {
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
                vias[segment] = path[1..path.len() - 1].to_vec();
                log.push(RepairStep {
                    action: format!("RRT-Connect {between}, shortcut"),
                    result: format!("a path with {} via point(s)", vias[segment].len()),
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
            let mut points = Vec::new();
            let mut key_index = Vec::new();
            for (i, q) in keys_q.iter().enumerate() {
                key_index.push(points.len());
                points.push(q.clone());
                if let Some(v) = vias.get(i) {
                    points.extend(v.iter().cloned());
                }
            }
            let (timed, check) = self.attempt(&points, &key_index)?;
            let last = log.last_mut().expect("a step was logged");
            if check.clear {
                last.result.push_str("; certified clear");
                return Ok((key_index, timed, check));
            }
            let c = &check.collisions[0];
            let key_times: Vec<f64> = key_index.iter().map(|&i| timed.times[i]).collect();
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
        notes: robot.notes().to_vec(),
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
            .map(|(k, s)| KeyReport {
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
            })
            .collect(),
        knot_times: Vec::new(),
        duration: 0.0,
        limits: None,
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
            Tried::Collided(segment, pair) => {
                let sequence = sequences[0].1.clone();
                let keys_q = configurations(&keys, &sequence);
                let (key_index, timed, check) =
                    planner.repair(&keys_q, (segment, pair), &mut report.repair)?;
                Ok(Found {
                    sequence,
                    key_index,
                    timed,
                    check,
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
                &found.timed.trajectory,
                EFFORT_STEP,
            ));
            planner.timings.timing += ms(stage);
        }
    }
    let mut timings = planner.timings;
    timings.total = ms(start);
    report.timings_ms = timings;
    report.notes = planner.notes;
    match result {
        Ok(found) => {
            report.outcome = "clear";
            report.duration = found.timed.trajectory.duration();
            report.knot_times = found.timed.times;
            report.limits = Some(found.timed.limits);
            report.clearance = Some(found.check);
            Plan {
                report,
                trajectory: Some(found.timed.trajectory),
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

/// The first key with no usable solution, as a failure.
fn unusable_key(keys: &[KeySolutions], margin: f64) -> Option<Failure> {
    let k = keys.iter().find(|k| k.candidates.is_empty())?;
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
        let t = found.timed.times[found.key_index[i]];
        k.chosen = Some(c.q.clone());
        k.branch = Some(c.branch.to_string());
        k.time = Some(t);
        if let KeyTarget::Pose(tcp) = &planner.task.keys[i].target {
            found.timed.trajectory.position_into(t, &mut q);
            robot.forward(&q, &mut fk);
            let reached =
                planner.task.scene.robot_pose * fk.link_pose(robot.chain().tip) * planner.task.tool;
            k.position_error = Some((reached.translation.vector - tcp.translation.vector).norm());
            k.orientation_error = Some(reached.rotation.angle_to(&tcp.rotation));
        }
    }
}
