//! The numeric solver for any serial chain: Levenberg-Marquardt on the tip's pose error
//! within the joint limits, with random restarts, budgeted in work (attempts and
//! iterations), never in time: the same pose and seed give the same solutions on any
//! machine, however fast or busy.
//!
//! Attempts start from the seed (the first attempt, when one is given), then from the
//! [`STARTS`] configurations of a library whose tip poses lie nearest the target (the
//! library: [`LIBRARY_SIZE`] configurations drawn once, uniformly within the limits, when
//! the solver is built), then from uniformly random configurations within the limits
//! (continuous joints in `[-pi, pi]`). Each attempt iterates: with the pose error `e` (position, metres; rotation vector of
//! `R_target R^T`, radians, weighted by [`NumericOptions::orientation_weight`]) and the
//! Jacobian `J` (both from the chain-only kinematics, [`Robot::chain_forward`]), the step
//! solves `(J^T J + lambda diag(J^T J) + 1e-12 I) dq = J^T e` (lambda from 0.1); the step is
//! clamped into the limits and kept if the error shrinks (lambda x 0.3), else rejected
//! (lambda x 3). An attempt runs [`NumericOptions::iterations`] iterations and
//! goes on, block by block up to [`NumericOptions::max_iterations`], while each block
//! cuts the squared error a hundredfold: near a singular configuration the convergence
//! is only linear, and such an attempt is on its way, not stuck. An attempt succeeds when
//! the position error is below [`NumericOptions::position_tolerance`] and the
//! orientation error below [`NumericOptions::orientation_tolerance`]; each revolute joint
//! of the solution is then moved by whole turns toward the seed (or 0) where its limits
//! allow, and the solution is confirmed by the full forward kinematics
//! ([`Robot::forward`]).
//!
//! Without [`NumericOptions::all`] the first solution ends the search; with it, the
//! search ends after [`NumericOptions::patience`] attempts in a row that find no new
//! distinct solution, or after [`NumericOptions::attempts`] attempts. An optional
//! wall-clock cap ([`NumericOptions::time_limit`], for interactive use) may cut it
//! shorter; the solutions then say so ([`Solutions::truncated`]).

use crate::{IkSolver, Solutions, branch_of};
use k::nalgebra as na;
use loadplan_robot::{ChainWorkspace, FkWorkspace, Isometry, Robot};
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Configurations in the library of starts.
pub const LIBRARY_SIZE: usize = 512;

/// Starts taken from the library for each pose, nearest first.
pub const STARTS: usize = 4;

/// Metres squared that `1 - |<q_a, q_b>|` of two orientations' unit quaternions counts as,
/// in the distance that ranks the library's poses.
const ORIENTATION_RANK_WEIGHT: f64 = 0.5;

/// Settings of the numeric solver.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericOptions {
    /// Largest position error of a solution, metres (default 1e-6).
    pub position_tolerance: f64,
    /// Largest orientation error of a solution, radians (default 1e-6).
    pub orientation_tolerance: f64,
    /// Most attempts (starts) for one pose (default 400).
    pub attempts: usize,
    /// Iterations in an attempt's first block (default 15: attempts that converge do so
    /// quickly; the others are better abandoned for a fresh start).
    pub iterations: usize,
    /// Most iterations of an attempt that keeps converging (default 90).
    pub max_iterations: usize,
    /// Metres that one radian of orientation error counts as (default 1).
    pub orientation_weight: f64,
    /// Seed of the random restarts (each pose starts from this seed, so a run is
    /// reproducible).
    pub random_seed: u64,
    /// Keep searching for distinct solutions (more than 1e-4 apart on some joint) instead
    /// of returning the first.
    pub all: bool,
    /// With `all`: the search ends after this many attempts in a row that find no new
    /// solution (default 100).
    pub patience: usize,
    /// A wall-clock cap on one pose's search, for interactive use (default none). When it
    /// ends a search early the result depends on the machine's speed, and
    /// [`Solutions::truncated`] says so.
    pub time_limit: Option<Duration>,
}

impl Default for NumericOptions {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-6,
            orientation_tolerance: 1e-6,
            attempts: 400,
            iterations: 15,
            max_iterations: 90,
            orientation_weight: 1.0,
            random_seed: 1,
            all: false,
            patience: 100,
            time_limit: None,
        }
    }
}

/// The numeric solver for one robot.
pub struct NumericSolver<'a> {
    robot: &'a Robot,
    options: NumericOptions,
    lower: Vec<f64>,
    upper: Vec<f64>,
    scratch: RefCell<Scratch>,
    library: Arc<Library>,
    /// The library entries nearest the current target: (distance, index).
    starts: RefCell<Vec<(f64, usize)>>,
}

/// The library of starts: configurations drawn once within the limits (with their tip
/// poses in the base frame), the costly part of building a [`NumericSolver`]. Built once
/// per robot and random seed, it can be shared by the solvers of many threads
/// ([`NumericSolver::with_library`]).
pub struct Library {
    /// The seed it was drawn with ([`NumericOptions::random_seed`]).
    seed: u64,
    /// Row-major, one configuration per row.
    q: Vec<f64>,
    positions: Vec<na::Vector3<f64>>,
    rotations: Vec<na::UnitQuaternion<f64>>,
}

/// The range each joint's starts are drawn from: its limits, `[-pi, pi]` where a limit
/// is infinite.
fn search_bounds(robot: &Robot) -> (Vec<f64>, Vec<f64>) {
    robot
        .active_joints()
        .map(|j| j.limits.sampling_range())
        .unzip()
}

impl Library {
    /// The library of `robot`'s solvers with random seed `seed`.
    pub fn new(robot: &Robot, seed: u64) -> Self {
        let (lower, upper) = search_bounds(robot);
        let n = robot.dof();
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut ws = robot.chain_workspace();
        let mut library = Library {
            seed,
            q: Vec::with_capacity(LIBRARY_SIZE * n),
            positions: Vec::with_capacity(LIBRARY_SIZE),
            rotations: Vec::with_capacity(LIBRARY_SIZE),
        };
        for _ in 0..LIBRARY_SIZE {
            let start = library.q.len();
            library
                .q
                .extend((0..n).map(|i| rng.random_range(lower[i]..=upper[i])));
            robot.chain_forward(&library.q[start..], &mut ws);
            library.positions.push(*ws.tip_translation());
            library.rotations.push(quaternion(&ws));
        }
        library
    }

    /// The indices of the [`STARTS`] entries nearest `target`, nearest first.
    fn nearest(&self, target: &Isometry, out: &mut Vec<(f64, usize)>) {
        out.clear();
        for (i, (p, r)) in self.positions.iter().zip(&self.rotations).enumerate() {
            let d = (p - target.translation.vector).norm_squared()
                + ORIENTATION_RANK_WEIGHT * (1.0 - r.coords.dot(&target.rotation.coords).abs());
            if out.len() < STARTS || d < out[out.len() - 1].0 {
                let at = out.partition_point(|b| b.0 <= d);
                out.insert(at, (d, i));
                out.truncate(STARTS);
            }
        }
    }
}

/// The tip orientation in `ws` as a unit quaternion.
fn quaternion(ws: &ChainWorkspace) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(
        *ws.tip_rotation(),
    ))
}

/// Buffers reused by every solve, so a batch of poses allocates nothing per pose.
struct Scratch {
    ws: ChainWorkspace,
    ws_trial: ChainWorkspace,
    fk: FkWorkspace,
    jacobian: na::Matrix6xX<f64>,
    q: Vec<f64>,
    trial: Vec<f64>,
    normal: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'a> NumericSolver<'a> {
    /// A solver for `robot`.
    pub fn new(robot: &'a Robot, options: NumericOptions) -> Self {
        let library = Arc::new(Library::new(robot, options.random_seed));
        Self::with_library(robot, options, library)
    }

    /// A solver for `robot` with a library built for it ([`Library::new`]); a library
    /// drawn with another seed than `options.random_seed` is replaced by a fresh one.
    pub fn with_library(robot: &'a Robot, options: NumericOptions, library: Arc<Library>) -> Self {
        let library = if library.seed == options.random_seed {
            library
        } else {
            Arc::new(Library::new(robot, options.random_seed))
        };
        let (lower, upper) = search_bounds(robot);
        let n = robot.dof();
        Self {
            robot,
            options,
            lower,
            upper,
            scratch: RefCell::new(Scratch {
                ws: robot.chain_workspace(),
                ws_trial: robot.chain_workspace(),
                fk: robot.workspace(),
                jacobian: na::Matrix6xX::zeros(n),
                q: vec![0.0; n],
                trial: vec![0.0; n],
                normal: vec![0.0; n * n],
                rhs: vec![0.0; n],
            }),
            starts: RefCell::new(Vec::with_capacity(STARTS + 1)),
            library,
        }
    }
}

/// Solves the `n x n` symmetric positive definite system `a x = b` (row-major `a`) by
/// Cholesky in place; false if `a` is not positive definite.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

/// The weighted pose error of the configuration in `ws` and its squared norm, with the
/// unweighted position (m) and orientation (rad) errors.
fn error(ws: &ChainWorkspace, target: &Isometry, weight: f64) -> ([f64; 6], f64, f64, f64) {
    let dp = target.translation.vector - ws.tip_translation();
    let reached = quaternion(ws);
    let dr = (target.rotation * reached.inverse()).scaled_axis();
    let e = [
        dp.x,
        dp.y,
        dp.z,
        weight * dr.x,
        weight * dr.y,
        weight * dr.z,
    ];
    let cost = e.iter().map(|v| v * v).sum();
    (e, cost, dp.norm(), dr.norm())
}

impl NumericSolver<'_> {
    /// One Levenberg-Marquardt attempt from the configuration in `scratch.q`; true when it
    /// converged (the solution is then in `scratch.q`).
    fn attempt(&self, target: &Isometry, scratch: &mut Scratch) -> bool {
        let n = self.robot.dof();
        let o = &self.options;
        let Scratch {
            ws,
            ws_trial,
            jacobian,
            fk: _,
            q,
            trial,
            normal,
            rhs,
        } = scratch;
        self.robot.chain_forward(q, ws);
        let (mut e, mut cost, mut ep, mut er) = error(ws, target, o.orientation_weight);
        let converged =
            |ep: f64, er: f64| ep <= o.position_tolerance && er <= o.orientation_tolerance;
        let mut lambda = 0.1;
        let mut block_start = cost;
        for iteration in 0..o.max_iterations.max(o.iterations) {
            if converged(ep, er) {
                return true;
            }
            if iteration >= o.iterations && iteration % o.iterations.max(1) == 0 {
                // A block is over: go on only while the error keeps falling fast.
                if cost > 1e-2 * block_start {
                    return false;
                }
                block_start = cost;
            }
            self.robot.chain_jacobian(ws, jacobian);
            // The normal equations, from the Jacobian's columns (column-major, six rows).
            let w2 = o.orientation_weight * o.orientation_weight;
            let columns = jacobian.as_slice();
            for i in 0..n {
                let a = &columns[6 * i..6 * i + 6];
                rhs[i] = a[0] * e[0]
                    + a[1] * e[1]
                    + a[2] * e[2]
                    + o.orientation_weight * (a[3] * e[3] + a[4] * e[4] + a[5] * e[5]);
                for j in i..n {
                    let b = &columns[6 * j..6 * j + 6];
                    let v = a[0] * b[0]
                        + a[1] * b[1]
                        + a[2] * b[2]
                        + w2 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]);
                    normal[i * n + j] = v;
                    normal[j * n + i] = v;
                }
            }
            for i in 0..n {
                normal[i * n + i] *= 1.0 + lambda;
                normal[i * n + i] += 1e-12;
            }
            if !cholesky_solve(normal, rhs, n) {
                return false;
            }
            for i in 0..n {
                trial[i] = (q[i] + rhs[i]).clamp(self.lower[i], self.upper[i]);
            }
            self.robot.chain_forward(trial, ws_trial);
            let (e2, cost2, ep2, er2) = error(ws_trial, target, o.orientation_weight);
            if cost2 < cost {
                std::mem::swap(q, trial);
                std::mem::swap(ws, ws_trial);
                (e, cost, ep, er) = (e2, cost2, ep2, er2);
                lambda = (lambda * 0.3).max(1e-9);
            } else {
                lambda *= 3.0;
                if lambda > 1e8 {
                    return false;
                }
            }
        }
        converged(ep, er)
    }
}

impl IkSolver for NumericSolver<'_> {
    fn name(&self) -> &'static str {
        "numeric"
    }

    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        out.clear();
        let clock = self.options.time_limit.map(|limit| (Instant::now(), limit));
        let n = self.robot.dof();
        let o = &self.options;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(o.random_seed);
        let mut scratch = self.scratch.borrow_mut();
        let mut fruitless = 0;
        let mut starts = self.starts.borrow_mut();
        self.library.nearest(target, &mut starts);
        let first_library = usize::from(seed.is_some());
        for attempt in 0..o.attempts {
            if let Some((start, limit)) = clock
                && start.elapsed() >= limit
            {
                out.set_truncated();
                return;
            }
            let q = &mut scratch.q;
            match (attempt, seed) {
                (0, Some(s)) => {
                    for i in 0..n {
                        q[i] = s[i].clamp(self.lower[i], self.upper[i]);
                    }
                }
                (a, _) if a >= first_library && a - first_library < starts.len() => {
                    let e = starts[a - first_library].1;
                    q.copy_from_slice(&self.library.q[e * n..(e + 1) * n]);
                }
                _ => {
                    for i in 0..n {
                        q[i] = rng.random_range(self.lower[i]..=self.upper[i]);
                    }
                }
            }
            fruitless += 1;
            if !self.attempt(target, &mut scratch) {
                if o.all && fruitless >= o.patience {
                    return;
                }
                continue;
            }
            let Scratch { fk, q, .. } = &mut *scratch;
            // Of the angles a turn apart within the limits, the one nearest the seed (or 0).
            for (i, joint) in self.robot.active_joints().enumerate() {
                if joint.kind.is_rotational() {
                    let near = seed.map_or(0.0, |s| s[i]);
                    let shifted = q[i]
                        + ((near - q[i]) / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                    if joint.limits.contains(shifted, 0.0) {
                        q[i] = shifted;
                    }
                }
            }
            let (dp, dr) = crate::pose_error(self.robot, fk, q, target);
            if dp > o.position_tolerance || dr > o.orientation_tolerance {
                continue;
            }
            if !out.contains_near(q, 1e-4) {
                let branch = branch_of(self.robot, fk, q);
                out.push(q, branch);
                if !o.all {
                    return;
                }
                fruitless = 0;
            } else if fruitless >= o.patience {
                return;
            }
        }
    }
}
