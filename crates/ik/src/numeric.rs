//! The numeric solver for any serial chain: Levenberg-Marquardt on the tip's pose error
//! within the joint limits, with random restarts inside a time budget.
//!
//! Each attempt starts from the seed (the first attempt, when one is given) or from a
//! uniformly random configuration within the limits (continuous joints in `[-pi, pi]`),
//! and iterates: with the pose error `e` (position, metres; rotation vector of
//! `R_target R^T`, radians, weighted by [`NumericOptions::orientation_weight`]) and the
//! Jacobian `J`, the step solves `(J^T J + lambda diag(J^T J) + 1e-12 I) dq = J^T e`; the
//! step is clamped into the limits and kept if the error shrinks (lambda / 10), else
//! rejected (lambda x 10). An attempt succeeds when the position error is below
//! [`NumericOptions::position_tolerance`] and the orientation error below
//! [`NumericOptions::orientation_tolerance`]; each revolute joint of the solution is
//! then moved by whole turns toward the seed (or 0) where its limits allow.

use crate::{IkSolver, Solutions, branch_of};
use k::nalgebra as na;
use loadplan_robot::{FkWorkspace, Isometry, Robot};
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;
use std::time::{Duration, Instant};

/// Settings of the numeric solver.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericOptions {
    /// Largest position error of a solution, metres (default 1e-6).
    pub position_tolerance: f64,
    /// Largest orientation error of a solution, radians (default 1e-6).
    pub orientation_tolerance: f64,
    /// Time allowed for one pose, restarts included (default 5 ms).
    pub budget: Duration,
    /// Iterations per attempt before restarting (default 15: attempts that converge do
    /// so quickly; the others are better abandoned for a fresh start).
    pub iterations: usize,
    /// Metres that one radian of orientation error counts as (default 1).
    pub orientation_weight: f64,
    /// Seed of the random restarts (each pose starts from this seed, so a run is
    /// reproducible).
    pub random_seed: u64,
    /// Keep searching for distinct solutions (more than 1e-4 apart on some joint) until
    /// the budget is spent, instead of returning the first.
    pub all: bool,
}

impl Default for NumericOptions {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-6,
            orientation_tolerance: 1e-6,
            budget: Duration::from_millis(5),
            iterations: 15,
            orientation_weight: 1.0,
            random_seed: 1,
            all: false,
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
}

/// Buffers reused by every solve, so a batch of poses allocates nothing per pose.
struct Scratch {
    ws: FkWorkspace,
    ws_trial: FkWorkspace,
    jacobian: na::Matrix6xX<f64>,
    q: Vec<f64>,
    trial: Vec<f64>,
    normal: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'a> NumericSolver<'a> {
    /// A solver for `robot`.
    pub fn new(robot: &'a Robot, options: NumericOptions) -> Self {
        let (lower, upper) = robot
            .active_joints()
            .map(|j| {
                let (lo, hi) = (j.limits.lower, j.limits.upper);
                if lo.is_finite() && hi.is_finite() {
                    (lo, hi)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                }
            })
            .unzip();
        let n = robot.dof();
        Self {
            robot,
            options,
            lower,
            upper,
            scratch: RefCell::new(Scratch {
                ws: robot.workspace(),
                ws_trial: robot.workspace(),
                jacobian: na::Matrix6xX::zeros(n),
                q: vec![0.0; n],
                trial: vec![0.0; n],
                normal: vec![0.0; n * n],
                rhs: vec![0.0; n],
            }),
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

/// The weighted pose error of the configuration in `ws` and its squared norm.
fn error(
    robot: &Robot,
    ws: &loadplan_robot::FkWorkspace,
    target: &Isometry,
    weight: f64,
) -> ([f64; 6], f64, f64, f64) {
    let reached = robot.tip_pose(ws);
    let dp = target.translation.vector - reached.translation.vector;
    let dr = (target.rotation * reached.rotation.inverse()).scaled_axis();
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

impl IkSolver for NumericSolver<'_> {
    fn name(&self) -> &'static str {
        "numeric"
    }

    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        out.clear();
        let start = Instant::now();
        let n = self.robot.dof();
        let o = &self.options;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(o.random_seed);
        let mut scratch = self.scratch.borrow_mut();
        let Scratch {
            ws,
            ws_trial,
            jacobian,
            q,
            trial,
            normal,
            rhs,
        } = &mut *scratch;
        let mut first = true;
        while start.elapsed() < o.budget {
            match (first, seed) {
                (true, Some(s)) => {
                    for i in 0..n {
                        q[i] = s[i].clamp(self.lower[i], self.upper[i]);
                    }
                }
                _ => {
                    for i in 0..n {
                        q[i] = rng.random_range(self.lower[i]..=self.upper[i]);
                    }
                }
            }
            first = false;
            self.robot.forward(q, ws);
            let (mut e, mut cost, mut ep, mut er) =
                error(self.robot, ws, target, o.orientation_weight);
            let mut lambda = 1e-3;
            for _ in 0..o.iterations {
                if ep <= o.position_tolerance && er <= o.orientation_tolerance {
                    break;
                }
                self.robot.jacobian(ws, jacobian);
                for r in 3..6 {
                    for c in 0..n {
                        jacobian[(r, c)] *= o.orientation_weight;
                    }
                }
                for i in 0..n {
                    rhs[i] = (0..6).map(|r| jacobian[(r, i)] * e[r]).sum();
                    for j in 0..n {
                        normal[i * n + j] =
                            (0..6).map(|r| jacobian[(r, i)] * jacobian[(r, j)]).sum();
                    }
                }
                for i in 0..n {
                    normal[i * n + i] *= 1.0 + lambda;
                    normal[i * n + i] += 1e-12;
                }
                if !cholesky_solve(normal, rhs, n) {
                    break;
                }
                for i in 0..n {
                    trial[i] = (q[i] + rhs[i]).clamp(self.lower[i], self.upper[i]);
                }
                self.robot.forward(trial, ws_trial);
                let (e2, cost2, ep2, er2) =
                    error(self.robot, ws_trial, target, o.orientation_weight);
                if cost2 < cost {
                    std::mem::swap(q, trial);
                    std::mem::swap(ws, ws_trial);
                    (e, cost, ep, er) = (e2, cost2, ep2, er2);
                    lambda = (lambda * 0.1).max(1e-9);
                } else {
                    lambda *= 10.0;
                    if lambda > 1e8 {
                        break;
                    }
                }
            }
            if ep > o.position_tolerance || er > o.orientation_tolerance {
                continue;
            }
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
            if !out.contains_near(q, 1e-4) {
                let branch = branch_of(self.robot, ws, q);
                out.push(q, branch);
                if !o.all {
                    return;
                }
            }
        }
    }
}
