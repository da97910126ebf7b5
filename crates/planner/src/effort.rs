//! Joint torques along a trajectory, against the effort limits.
//!
//! Torques come from the robot's inverse dynamics ([`Dynamics`]) with the carried objects
//! and gravity. Unlike the kinematic limits, which are checked exactly from the
//! polynomials, torque peaks are found by sampling ([`Sampling`]) and refining the local
//! maxima by Brent's method between their neighbouring samples (to a bracket
//! under 1 µs), highest first, skipping those that cannot reach the best found (their
//! sample plus twice their second difference, a generous bound for a smooth torque):
//! close, not exact, and the report says so.
//!
//! The samples only need to part the peaks. By default ([`Sampling::Pieces`]) they
//! follow the trajectory's pieces, on which the position, velocity and acceleration are
//! each one polynomial: every break is a sample (where an acceleration phase of a
//! jerk-limited move ends, its torque peaks), each piece is cut into at least
//! [`PIECE_INTERVALS`] equal intervals, and into more where a joint would otherwise move
//! more than [`SAMPLE_TRAVEL`] between samples (the configuration's share of a torque,
//! gravity's, changes with the sines and cosines of the angles). A slow motion is so
//! sampled as finely along its path as a fast one, with far fewer samples than at a fixed
//! step: on MotionBenchMaker's UR5 motions (10-17 s) about 230 against 1,000.
//!
//! Torque steps (where the acceleration jumps: at the start and end of a motion from
//! rest, and at any break where the curve is not C2) are exact, from the two one-sided
//! states.
//!
//! Slowing a motion uniformly by `k` divides the inertial and velocity terms by `k^2`;
//! the gravity term stays. [`time_scale_for_effort`] finds the smallest `k >= 1` that
//! brings every sampled torque within its limit, or, where slowing is needed, names the
//! joint and time where gravity alone exceeds it.

use loadplan_collision::Scene;
use loadplan_robot::{Dynamics, DynamicsWorkspace, Load, Robot, nalgebra as na};
use loadplan_trajectory::{State, Trajectory};
use serde::Serialize;

/// How the sampled peaks are refined, as the report states it (after the sampling).
const PEAK_REFINEMENT: &str = "each local maximum that can still be the peak (its sample plus twice its second difference at least the best found) refined by Brent's method (parabolic steps, golden-section steps where they fail) between its neighbouring samples to a bracket under 1 microsecond, highest first: close to the true peak, not exact";

/// The fewest equal intervals a piece of the trajectory is sampled in
/// ([`Sampling::Pieces`]).
pub const PIECE_INTERVALS: usize = 4;

/// The most any joint moves between two neighbouring samples of a piece, rad (m)
/// ([`Sampling::Pieces`]).
pub const SAMPLE_TRAVEL: f64 = 0.05;

/// Where torques are sampled along a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// At every break, and within each piece at equal intervals, at least
    /// [`PIECE_INTERVALS`] of them and as many more as keep every joint's travel between
    /// neighbouring samples within [`SAMPLE_TRAVEL`] (the piece's exact position range).
    Pieces,
    /// Every `dt` seconds from the start, and at the end ([`Trajectory::sample_times`]).
    Every(f64),
}

impl Sampling {
    /// The sample times of `trajectory`, in order, its start and end included.
    pub fn times(self, trajectory: &Trajectory) -> Vec<f64> {
        match self {
            Sampling::Pieces => piece_times(trajectory),
            Sampling::Every(dt) => trajectory.sample_times(dt),
        }
    }

    /// How the samples were placed, as the report states it.
    fn describe(self) -> String {
        match self {
            Sampling::Pieces => format!(
                "sampled at every break of the trajectory and at equal intervals within each piece, at least {PIECE_INTERVALS} and no joint moving more than {SAMPLE_TRAVEL} rad (m) between samples"
            ),
            Sampling::Every(dt) => format!("sampled every {dt} s"),
        }
    }
}

/// The times of [`Sampling::Pieces`].
fn piece_times(trajectory: &Trajectory) -> Vec<f64> {
    let breaks = trajectory.breaks();
    let mut times = vec![breaks[0]];
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let travel = (0..trajectory.dof())
            .map(|j| {
                let (low, high) = trajectory.position_range(j, a, b);
                high - low
            })
            .fold(0.0, f64::max);
        let n = PIECE_INTERVALS.max((travel / SAMPLE_TRAVEL).ceil() as usize);
        times.extend((1..n).map(|k| a + (b - a) * k as f64 / n as f64));
        times.push(b);
    }
    times
}

/// The refinement of a torque peak stops once its best point lies within a bracket this
/// short, seconds: a smooth torque then differs from its peak by about
/// `|tau''| (1e-6)^2 / 2`.
const PEAK_BRACKET: f64 = 1e-6;

/// The dynamics of `robot` carrying the scene's attached objects that have a mass, and
/// gravity in the robot's root frame (from `gravity_world`, m/s^2, in the scene's world
/// frame).
pub fn dynamics_of<'r>(
    robot: &'r Robot,
    scene: &Scene,
    gravity_world: [f64; 3],
) -> (Dynamics<'r>, na::Vector3<f64>) {
    let loads: Vec<Load> = scene
        .attached
        .iter()
        .filter_map(|a| {
            Some(Load {
                link: robot.link_index(&a.link)?,
                inertial: a.inertial?,
            })
        })
        .collect();
    let g = na::Vector3::from(gravity_world);
    (
        Dynamics::new(robot, &loads),
        scene.robot_pose.rotation.inverse() * g,
    )
}

/// The torques along a trajectory: evaluates states and inverse dynamics, reusing its
/// buffers.
pub struct Torques<'a, 'r> {
    dynamics: &'a Dynamics<'r>,
    gravity: na::Vector3<f64>,
    ws: DynamicsWorkspace,
    state: State,
}

impl<'a, 'r> Torques<'a, 'r> {
    /// Torques of the robot's active joints under `gravity` (root frame).
    pub fn new(dynamics: &'a Dynamics<'r>, gravity: na::Vector3<f64>) -> Self {
        let zeros = vec![0.0; dynamics.robot().dof()];
        Self {
            ws: dynamics.workspace(),
            state: State {
                t: 0.0,
                position: zeros.clone(),
                velocity: zeros.clone(),
                acceleration: zeros.clone(),
                jerk: zeros,
            },
            dynamics,
            gravity,
        }
    }

    /// The torques at time `t` into `tau`.
    pub fn at(&mut self, trajectory: &Trajectory, t: f64, tau: &mut [f64]) {
        trajectory.state_into(t, &mut self.state);
        self.dynamics.inverse_dynamics(
            &self.state.position,
            &self.state.velocity,
            &self.state.acceleration,
            &self.gravity,
            &mut self.ws,
            tau,
        );
    }

    /// The torques of the state `state` (position, velocity, acceleration) into `tau`.
    pub fn of(&mut self, state: &State, tau: &mut [f64]) {
        self.dynamics.inverse_dynamics(
            &state.position,
            &state.velocity,
            &state.acceleration,
            &self.gravity,
            &mut self.ws,
            tau,
        );
    }

    /// The torques that hold still the configuration at time `t` (gravity alone).
    pub fn gravity_at(&mut self, trajectory: &Trajectory, t: f64, tau: &mut [f64]) {
        trajectory.position_into(
            t.clamp(trajectory.start(), trajectory.end()),
            &mut self.state.position,
        );
        self.dynamics
            .gravity_torques(&self.state.position, &self.gravity, &mut self.ws, tau);
    }
}

/// One joint's torque against its limit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointEffort {
    /// Joint name.
    pub name: String,
    /// Largest |torque| found, N m (N for prismatic joints).
    pub peak: f64,
    /// When, seconds.
    pub at_time: f64,
    /// The effort limit, N m; `None` when the URDF gives none (0 means unknown).
    pub limit: Option<f64>,
    /// `peak / limit`, when there is a limit.
    pub ratio: Option<f64>,
    /// The largest jump of the torque at an instant (from rest at the start, to rest at
    /// the end, and at breaks where the acceleration is not continuous), N m; `None` for
    /// states given one by one (no trajectory joins them).
    pub largest_step: Option<f64>,
    /// When, seconds.
    pub step_at: Option<f64>,
}

/// The torques of a trajectory against the effort limits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffortReport {
    /// Gravity, m/s^2, in the world frame.
    pub gravity: [f64; 3],
    /// How the peaks were found.
    pub method: String,
    /// The longest interval between two samples of the peak search, seconds (none for
    /// states given one by one).
    pub sample_step: Option<f64>,
    /// Per active joint, in order.
    pub joints: Vec<JointEffort>,
    /// True when every peak is within its limit (joints without a limit count as within).
    pub within: bool,
}

/// Torques sampled along a trajectory, shared by the time scale for the limits and the
/// peak search.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    /// How they were placed.
    pub sampling: Sampling,
    /// The sample times, seconds, in order.
    pub times: Vec<f64>,
    /// Per sample, the torque of each active joint, N m (N for prismatic joints).
    pub torques: Vec<Vec<f64>>,
}

/// The torques of `trajectory` at the times of `sampling` under `gravity_root` (root
/// frame).
pub fn sample(
    dynamics: &Dynamics<'_>,
    gravity_root: na::Vector3<f64>,
    trajectory: &Trajectory,
    sampling: Sampling,
) -> Samples {
    let mut torques = Torques::new(dynamics, gravity_root);
    let times = sampling.times(trajectory);
    let full = times
        .iter()
        .map(|&t| {
            let mut tau = vec![0.0; trajectory.dof()];
            torques.at(trajectory, t, &mut tau);
            tau
        })
        .collect();
    Samples {
        sampling,
        times,
        torques: full,
    }
}

/// Torque peaks, per joint, from `samples` of `trajectory`, refined.
fn peaks(
    torques: &mut Torques<'_, '_>,
    trajectory: &Trajectory,
    samples: &Samples,
) -> Vec<(f64, f64)> {
    let n = trajectory.dof();
    let times = &samples.times;
    let samples = &samples.torques;
    (0..n)
        .map(|j| {
            let value = |k: usize| samples[k][j].abs();
            let last = samples.len() - 1;
            // The local maxima, highest first, each with what refining it could reach: the
            // sample plus twice its second difference (between samples a smooth torque
            // rises above its samples by about an eighth of that).
            let mut maxima: Vec<(usize, f64)> = (0..samples.len())
                .filter(|&k| {
                    (k == 0 || value(k) >= value(k - 1)) && (k == last || value(k) >= value(k + 1))
                })
                .map(|k| {
                    let (a, b) = (k.saturating_sub(1), (k + 1).min(last));
                    let curvature = (samples[a][j] - 2.0 * samples[k][j] + samples[b][j]).abs();
                    (k, value(k) + 2.0 * curvature)
                })
                .collect();
            maxima.sort_by(|x, y| value(y.0).total_cmp(&value(x.0)));
            let mut best = (0.0_f64, trajectory.start());
            for (k, reach) in maxima {
                if reach < best.0 {
                    continue;
                }
                // Refine between its neighbours.
                let (lo, hi) = (times[k.saturating_sub(1)], times[(k + 1).min(last)]);
                let (t, v) = refine(torques, trajectory, j, lo, hi, (times[k], value(k)));
                if v > best.0 {
                    best = (v, t);
                }
            }
            best
        })
        .collect()
}

/// The largest |torque| of joint `j` in `[lo, hi]`, from the sample `start` (time and
/// value) inside it, by Brent's method (Brent, "Algorithms for Minimization without
/// Derivatives", 1973, ch. 5): a parabola through the best three points where it steps
/// inside the bracket and by less than half the step before last, a golden-section step
/// otherwise, until the best point lies within [`PEAK_BRACKET`] of the peak's bracket.
/// A smooth peak takes a few parabolic steps; a kink (at a break, where the acceleration
/// turns) takes golden-section steps, as before.
fn refine(
    torques: &mut Torques<'_, '_>,
    trajectory: &Trajectory,
    j: usize,
    lo: f64,
    hi: f64,
    start: (f64, f64),
) -> (f64, f64) {
    /// The golden section's smaller part, `(3 - sqrt 5) / 2`.
    const SHORT: f64 = 0.381_966_011_250_105_2;
    let mut tau = vec![0.0; trajectory.dof()];
    // Minimizes the negated |torque|.
    let mut g = |t: f64| {
        torques.at(trajectory, t, &mut tau);
        -tau[j].abs()
    };
    let tol = 0.25 * PEAK_BRACKET;
    let (mut a, mut b) = (lo, hi);
    // The best point, the second best, and the one before it, with their values.
    let (mut x, mut w, mut v) = (start.0, start.0, start.0);
    let (mut gx, mut gw, mut gv) = (-start.1, -start.1, -start.1);
    // The last step, and the one before it.
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    loop {
        let middle = 0.5 * (a + b);
        if (x - middle).abs() <= 2.0 * tol - 0.5 * (b - a) {
            return (x, -gx);
        }
        let mut parabolic = false;
        if e.abs() > tol {
            let r = (x - w) * (gx - gv);
            let q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let before = e;
            e = d;
            if p.abs() < (0.5 * q * before).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = tol.copysign(middle - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= middle { a - x } else { b - x };
            d = SHORT * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let gu = g(u);
        if gu <= gx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, gv, w, gw, x, gx) = (w, gw, x, gx, u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv, w, gw) = (w, gw, u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
}

/// The largest torque step of each joint and when: the jump between the one-sided
/// states at every break, and from and to rest at the ends.
fn steps(torques: &mut Torques<'_, '_>, trajectory: &Trajectory) -> Vec<(f64, f64)> {
    let n = trajectory.dof();
    let breaks = trajectory.breaks();
    let (mut before, mut after) = (vec![0.0; n], vec![0.0; n]);
    let mut largest = vec![(0.0_f64, trajectory.start()); n];
    for (i, &t) in breaks.iter().enumerate() {
        // Before the first break and after the last the robot rests: gravity alone.
        match i {
            0 => torques.gravity_at(trajectory, t, &mut before),
            _ => torques.of(&trajectory.state_at_piece_end(i - 1), &mut before),
        }
        if i + 1 == breaks.len() {
            torques.gravity_at(trajectory, t, &mut after);
        } else {
            torques.at(trajectory, t, &mut after);
        }
        for j in 0..n {
            let jump = (after[j] - before[j]).abs();
            if jump > largest[j].0 {
                largest[j] = (jump, t);
            }
        }
    }
    largest
}

/// The torques of `trajectory` against the robot's effort limits, from its `samples`.
pub fn check(
    dynamics: &Dynamics<'_>,
    gravity_root: na::Vector3<f64>,
    gravity_world: [f64; 3],
    trajectory: &Trajectory,
    samples: &Samples,
) -> EffortReport {
    let mut torques = Torques::new(dynamics, gravity_root);
    let peaks = peaks(&mut torques, trajectory, samples);
    let steps = steps(&mut torques, trajectory);
    let steps: Vec<Option<(f64, f64)>> = steps.into_iter().map(Some).collect();
    let longest = samples
        .times
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0, f64::max);
    report(
        dynamics,
        gravity_world,
        format!("{}, {PEAK_REFINEMENT}", samples.sampling.describe()),
        Some(longest),
        &peaks,
        &steps,
    )
}

/// The report of `peaks` (|torque| and time per joint) and `steps` against the limits.
pub fn report(
    dynamics: &Dynamics<'_>,
    gravity_world: [f64; 3],
    method: String,
    sample_step: Option<f64>,
    peaks: &[(f64, f64)],
    steps: &[Option<(f64, f64)>],
) -> EffortReport {
    let joints: Vec<JointEffort> = dynamics
        .robot()
        .active_joints()
        .zip(peaks.iter().zip(steps))
        .map(|(joint, (&(peak, at_time), step))| {
            let limit = joint
                .limits
                .effort
                .is_finite()
                .then_some(joint.limits.effort);
            JointEffort {
                name: joint.name.clone(),
                peak,
                at_time,
                limit,
                ratio: limit.map(|l| peak / l),
                largest_step: step.map(|s| s.0),
                step_at: step.map(|s| s.1),
            }
        })
        .collect();
    EffortReport {
        gravity: gravity_world,
        method,
        sample_step,
        within: joints.iter().all(|j| j.ratio.is_none_or(|r| r <= 1.0)),
        joints,
    }
}

/// Why no time scale can bring the torques within their limits.
#[derive(Clone, Debug, PartialEq)]
pub struct GravityExceeds {
    /// The joint.
    pub joint: String,
    /// When, seconds.
    pub at_time: f64,
    /// The torque gravity alone needs there, N m.
    pub gravity_torque: f64,
    /// The limit, N m.
    pub limit: f64,
}

impl std::fmt::Display for GravityExceeds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "joint '{}' cannot hold the load against gravity at t = {:.3} s: {:.1} N m needed, the limit is {:.1} N m; no slower motion helps (lighten the load or change the key poses)",
            self.joint, self.at_time, self.gravity_torque, self.limit
        )
    }
}

/// The smallest uniform time scale `k >= 1` (new duration = `k` x old) under which every
/// torque of `samples` (of `trajectory`, under `gravity_root`) is within its limit: with
/// `D` the inertial and velocity part of a torque and `G` its gravity part, `D / k^2 + G`
/// must lie within the limit. Where every sampled torque is within its limit that is 1;
/// otherwise the gravity part of every sample is computed, and one that alone reaches
/// a limit is the error (a slower motion comes ever nearer to it).
pub fn time_scale_for_effort(
    dynamics: &Dynamics<'_>,
    gravity_root: na::Vector3<f64>,
    trajectory: &Trajectory,
    samples: &Samples,
) -> Result<f64, GravityExceeds> {
    let limits: Vec<f64> = dynamics
        .robot()
        .active_joints()
        .map(|j| j.limits.effort)
        .collect();
    let within = |tau: &Vec<f64>| tau.iter().zip(&limits).all(|(x, l)| x.abs() <= *l);
    if samples.torques.iter().all(within) {
        return Ok(1.0);
    }
    let mut torques = Torques::new(dynamics, gravity_root);
    let mut gravity = vec![0.0; limits.len()];
    let mut k2: f64 = 1.0;
    for (&t, tau) in samples.times.iter().zip(&samples.torques) {
        torques.gravity_at(trajectory, t, &mut gravity);
        for (j, (&limit, (&full, &g))) in limits.iter().zip(tau.iter().zip(&gravity)).enumerate() {
            if limit.is_infinite() {
                continue;
            }
            if g.abs() >= limit {
                return Err(GravityExceeds {
                    joint: dynamics.robot().active_joint_names()[j].to_string(),
                    at_time: t,
                    gravity_torque: g,
                    limit,
                });
            }
            let d = full - g;
            let room = if d > 0.0 { limit - g } else { limit + g };
            k2 = k2.max(d.abs() / room);
        }
    }
    Ok(k2.sqrt())
}
