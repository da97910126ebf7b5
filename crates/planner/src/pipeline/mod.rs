//! The pipeline: key poses -> every IK solution -> one per key by dynamic programming ->
//! key times from the limits (or as given) -> fit -> exact limit check and time scaling
//! -> certified clearance check -> repair when it collides -> the torques of a clear motion
//! (slowed uniformly where they exceed, then checked again). Each stage reports what it
//! did and how long it took.
//!
//! Repair, in order: the next-best solution sequences of the dynamic programming
//! ([`SEQUENCES`]; [`SCREENED_SEQUENCES`] for two keys joined by a free move, each
//! screened by its straight joint path first); then, for the segment of the first
//! collision, a joint-space RRT-Connect path from its first key point to any solution of
//! its last key (a goal set, when no linear move or next segment's path fixes that key;
//! edges certified clear with the margin plus [`REPAIR_CLEARANCE`], then with the margin
//! alone where that finds no path: a passage narrower than the extra), shortcut and
//! smoothed. The segment then runs along that path, edge by edge, each a straight
//! jerk-limited move from rest to rest ([`loadplan_trajectory::scurve`]), so the edges'
//! certificate covers it; the rest of the motion is fitted in pieces between the keys at
//! rest and checked on the trajectory, and a collision there is repaired the same way.
//! It stops when the trajectory is certified clear, or fails with the segment, the pair
//! and everything tried.

mod fitting;
mod lines;
mod repair;
mod report;

pub use report::{
    Failure, KeyReport, LineStart, LinearReport, Plan, PlanReport, RepairStep, Timings,
};

use crate::choose::{self, KeySolutions};
use crate::effort;
use crate::task::{KeyTarget, Motion, Task};
use fitting::{Attempt, Knots};
use lines::LinearMove;
use loadplan_collision::{
    CheckOptions, CheckReport, CollisionWorld, SegmentOptions, SegmentResult, WorldWorkspace,
};
use loadplan_ik::IkSolver;
use loadplan_trajectory::{JointBounds, LimitReport, Trajectory};
use repair::{Found, Tried};
use report::{linear_reports, unusable_key};
use std::time::Instant;

/// Clearance beyond the margin that repair paths keep where they can (or half the
/// clearance of the segment's ends, when that is less), metres: the certified clearance
/// of a repaired segment.
pub const REPAIR_CLEARANCE: f64 = 0.03;

/// How many solution sequences are tried before sampling-based repair.
pub const SEQUENCES: usize = 5;

/// How many solution sequences are tried before sampling-based repair for a motion of two
/// keys joined by a free move, whose sequences are screened by their straight joint path
/// (a segment check instead of a fit and a trajectory check): every pair of two keys'
/// solutions, for arms with up to eight each.
pub const SCREENED_SEQUENCES: usize = 64;

/// The first spacing of a linear move's via points: the TCP travel (metres) or turn
/// (radians) between them, whichever needs more.
pub const LINEAR_VIA_SPACING: (f64, f64) = (0.025, 0.05);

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
    /// The pair of the last collision the check found.
    last_collision: Option<[String; 2]>,
    /// The clearances measured at key configurations: the configuration, the smallest
    /// distance (metres) and its pair (see [`Planner::key_clearance`]).
    key_clearances: Vec<(Vec<f64>, f64, [String; 2])>,
}

impl Planner<'_, '_> {
    /// Adds `note` to the plan's notes, once.
    fn note(&mut self, note: String) {
        if !self.notes.contains(&note) {
            self.notes.push(note);
        }
    }

    /// The smallest distance of any checked pair at the key configuration `q` (metres)
    /// and that pair, measured once per configuration (the search and the report of a
    /// segment both ask for its keys').
    fn key_clearance(&mut self, q: &[f64]) -> (f64, [String; 2]) {
        if let Some((_, d, pair)) = self.key_clearances.iter().find(|(k, ..)| k == q) {
            return (*d, pair.clone());
        }
        let c = self.world.clearance(q, 0.0, &mut self.ws);
        let pair = c.nearest.map(|p| p.pair).unwrap_or_default();
        self.key_clearances
            .push((q.to_vec(), c.min_clearance, pair.clone()));
        (c.min_clearance, pair)
    }

    /// The certified check of a timed motion: a segment that runs along its certified
    /// path (`knots.proven`) is covered by its edges' proof, and its keys' clearances are
    /// measured for the report; each run of other segments is checked on the trajectory. A collision ends the check there (the report names
    /// the first one found, the pair of the last collision checked first; with the
    /// segment it lies in); a clear motion gets the lowest of its segments' certified
    /// lower bounds.
    fn check_motion(&mut self, timed: &Timed, knots: &Knots) -> (CheckReport, Option<usize>) {
        let start = Instant::now();
        let options = CheckOptions {
            stop_at_first: true,
            check_first: self.last_collision.iter().cloned().collect(),
            ..CheckOptions::default()
        };
        let trajectory = &timed.trajectory;
        let margin = self.world.margin();
        let mut report = CheckReport {
            clear: true,
            certified: true,
            min_clearance: f64::INFINITY,
            min_measured: f64::INFINITY,
            at_time: trajectory.start(),
            pair: [String::new(), String::new()],
            margin,
            distance_queries: 0,
            bound_queries: 0,
            collisions: Vec::new(),
            start_in_collision: false,
            pairs_checked: self.world.pair_count(),
        };
        let mut measured_keys = Vec::new();
        let mut s = 0;
        while s < knots.proven.len() {
            if let Some(clearance) = knots.proven[s] {
                report.min_clearance = report.min_clearance.min(clearance);
                measured_keys.extend([knots.key_index[s], knots.key_index[s + 1]]);
                s += 1;
                continue;
            }
            // The run of segments without a path from `s`, checked as one.
            let end = (s..knots.proven.len())
                .find(|&e| knots.proven[e].is_some())
                .unwrap_or(knots.proven.len());
            let key_time = |k: usize| timed.times[knots.key_index[k]];
            let window = trajectory.between_breaks(
                break_at(trajectory, key_time(s)),
                break_at(trajectory, key_time(end)),
            );
            let part = self.world.check(&window, &options, &mut self.ws);
            if !part.clear {
                // The first collision, on the trajectory's own times, and its segment.
                let t = part.collisions.first().map_or(key_time(s), |c| c.t_start);
                let segment = (s..end).rfind(|&k| key_time(k) <= t).unwrap_or(s);
                self.last_collision = part.collisions.first().map(|c| c.pair.clone());
                self.timings.check += ms(start);
                return (part, Some(segment));
            }
            report.min_clearance = report.min_clearance.min(part.min_clearance);
            if part.min_measured < report.min_measured {
                report.min_measured = part.min_measured;
                report.at_time = part.at_time;
                report.pair = part.pair;
            }
            report.distance_queries += part.distance_queries;
            report.bound_queries += part.bound_queries;
            s = end;
        }
        measured_keys.dedup();
        for k in measured_keys {
            let (distance, pair) = self.key_clearance(&knots.points[k]);
            if distance < report.min_measured {
                report.min_measured = distance;
                report.at_time = timed.times[k];
                report.pair = pair;
            }
        }
        self.timings.check += ms(start);
        (report, None)
    }

    /// For a motion of two keys joined by a free move (`keys_q`, no linear move), the
    /// certified segment check of the straight joint-space segment between them. Every
    /// method fits two key points along that segment from one end to the other (each
    /// joint by the same linear map of its two values), so where the segment is clear the
    /// motion is certified by it, and where a pair comes closer than the margin there
    /// (`Blocked`, with `s` in `[0, 1]`) the motion passes there too. `None` for other
    /// motions.
    fn straight_path(
        &mut self,
        keys_q: &[Vec<f64>],
        moves: &[LinearMove],
    ) -> Option<SegmentResult> {
        if keys_q.len() != 2 || !moves.is_empty() {
            return None;
        }
        let start = Instant::now();
        let options = SegmentOptions {
            tolerance: 0.0,
            ..SegmentOptions::default()
        };
        let result = self
            .world
            .edge_clear(&keys_q[0], &keys_q[1], &options, &mut self.ws);
        self.timings.check += ms(start);
        if let SegmentResult::Blocked { pair, .. } = result {
            self.last_collision = Some(self.world.pair_names(pair));
        }
        Some(result)
    }
}

/// The index of the break of `trajectory` at time `t` (a knot's time: the fit puts a
/// break there; the nearest break is taken, as a time and its break may differ in the
/// last bit after scaling).
fn break_at(trajectory: &Trajectory, t: f64) -> usize {
    let breaks = trajectory.breaks();
    let i = breaks.partition_point(|&b| b < t).min(breaks.len() - 1);
    if i > 0 && (t - breaks[i - 1]).abs() < (breaks[i] - t).abs() {
        i - 1
    } else {
        i
    }
}

/// A fitted trajectory timed within the limits: the trajectory, the time of each knot and
/// the report of its limit check (shared by the fitting and the linear moves).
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

/// The configuration of each key in the solution sequence `sequence`.
fn configurations(keys: &[KeySolutions], sequence: &[usize]) -> Vec<Vec<f64>> {
    sequence
        .iter()
        .zip(keys)
        .map(|(&c, k)| k.candidates[c].q.clone())
        .collect()
}

/// Plans `task`. Never panics on a loaded task; failures are reported in the plan.
///
/// Where every solution of a key is refused because two of the robot's own links come
/// closer than the margin, one of them with a mesh, and the task leaves the mesh mode to the default (convex
/// hulls, which a folded arm's links can overlap where their meshes do not), the task is
/// planned again with the meshes in convex pieces ([`Task::with_decomposed_meshes`]); a
/// note says so, and the time includes the first attempt and the loading.
pub fn plan(task: &Task) -> Plan {
    let first = plan_once(task);
    let refused = first.report.failure.as_ref().and_then(|f| {
        let pair = f.pair.as_ref()?;
        let links: Vec<usize> = pair
            .iter()
            .filter_map(|n| task.robot.link_index(n))
            .collect();
        // Only meshes have hulls that pieces can tighten.
        let meshes = links.iter().any(|&l| {
            task.robot.links()[l]
                .collision
                .iter()
                .any(|g| matches!(g.spec, loadplan_robot::geometry::ShapeSpec::Mesh { .. }))
        });
        (f.stage == "ik" && links.len() == 2 && meshes)
            .then(|| (f.key.clone().unwrap_or_default(), pair.clone()))
    });
    let Some((key, [a, b])) = refused else {
        return first;
    };
    let stage = Instant::now();
    let Some(pieces) = task.with_decomposed_meshes() else {
        return first;
    };
    let mut again = match pieces {
        Ok(pieces) => plan_once(&pieces),
        Err(e) => {
            let mut first = first;
            first.report.notes.push(format!(
                "the meshes in convex pieces, to plan again, did not load: {e}"
            ));
            return first;
        }
    };
    again.report.notes.insert(
        0,
        format!(
            "every solution of key '{key}' was refused with one convex hull per mesh ({a} and {b} closer than the margin); planned again with the meshes in convex pieces (mesh = \"decomposed\")"
        ),
    );
    again.report.timings_ms.total = first.report.timings_ms.total + ms(stage);
    again
}

/// [`plan`] with the task's geometry as it is.
fn plan_once(task: &Task) -> Plan {
    let start = Instant::now();
    let robot = &task.robot;
    let world = task
        .world()
        .expect("Task::load built this world once already");
    let solver = task.ik_solver();
    let (dynamics, gravity) = effort::dynamics_of(robot, &task.scene, task.gravity);
    let mut notes = robot.notes().to_vec();
    notes.extend(task.notes.iter().cloned());
    notes.extend(task.scene.notes.iter().cloned());
    notes.extend(world.notes().iter().cloned());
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
        last_collision: None,
        key_clearances: Vec::new(),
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
    let mut report = initial_report(task, solver.as_ref(), &keys);
    let result = planner.find(&keys, &mut report.repair);
    if let Ok(found) = &result {
        describe_keys(&mut report, &planner, &keys, found);
        if let (Some((dynamics, gravity)), Some(samples)) =
            (&planner.dynamics, &found.attempt.torques)
        {
            let stage = Instant::now();
            report.effort = Some(effort::check(
                dynamics,
                *gravity,
                task.gravity,
                &found.attempt.timed.trajectory,
                samples,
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

impl Planner<'_, '_> {
    /// A certified trajectory for `keys` (their IK solutions): the best solution
    /// sequences by weighted joint travel first, then repair of the best one that
    /// collided; each step tried goes into `log`.
    fn find(
        &mut self,
        keys: &[KeySolutions],
        log: &mut Vec<RepairStep>,
    ) -> Result<Found, Box<Failure>> {
        if let Some(failure) = unusable_key(keys, self.world.margin(), &self.task.robot) {
            return Err(Box::new(failure));
        }
        let stage = Instant::now();
        let weights: Vec<f64> = self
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
        let screened =
            self.task.keys.len() == 2 && !matches!(self.task.keys[1].motion, Motion::Linear(_));
        let count = if screened {
            SCREENED_SEQUENCES
        } else {
            SEQUENCES
        };
        let sequences = choose::best_sequences(keys, &weights, count);
        self.timings.choose = ms(stage);
        match self.try_sequences(keys, &sequences, log)? {
            Tried::Clear(found) => Ok(*found),
            Tried::Collided(rank, segment, pair) => {
                let mut sequence = sequences[rank].1.clone();
                let mut moves = LinearMove::of(self.task, keys, &sequence);
                let attempt = self.repair(keys, &mut sequence, &mut moves, (segment, pair), log)?;
                Ok(Found {
                    sequence,
                    attempt,
                    moves,
                })
            }
        }
    }
}

/// The report of a plan before it is made: the task, the robot and each key's IK
/// solutions.
fn initial_report(task: &Task, solver: &dyn IkSolver, keys: &[KeySolutions]) -> PlanReport {
    PlanReport {
        task: task.path.display().to_string(),
        name: task.name.clone(),
        robot: task.robot.name().to_string(),
        solver: solver.name(),
        solver_family: solver.family(),
        method: task.method.name(),
        outcome: "failed",
        failure: None,
        keys: task
            .keys
            .iter()
            .zip(keys)
            .enumerate()
            .map(|(i, (k, s))| KeyReport {
                name: k.name.clone(),
                kind: match k.target {
                    KeyTarget::Pose(_) => "pose",
                    KeyTarget::Joints(_) => "joints",
                },
                solutions_found: s.found,
                solutions_left_out_a_turn_apart: s.turns_left_out,
                solutions_in_collision: s.in_collision,
                chosen: None,
                branch: None,
                time: None,
                position_error: None,
                orientation_error: None,
                line_starts: LineStart::of(keys, i),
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
