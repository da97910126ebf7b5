//! Time scaling within limits.
//!
//! - [`uniform_scale`]: the same path run `k` times slower, with the smallest `k` that
//!   meets every velocity, acceleration and jerk limit (exact, from the exact peaks).
//! - [`allocate`]: per-segment durations found by a search that refits the curve and
//!   minimises the duration uniform scaling then gives; shorter than uniform scaling
//!   because each part of the motion is as fast as its own limits allow.
//! - [`optimal_duration`]: the time-optimal parameterization of a trajectory's own path
//!   under velocity and acceleration limits (reachability analysis on a grid, as in
//!   TOPP-RA), the yardstick for the two above.

use crate::keypoints::{EndConditions, KeyPoints};
use crate::limits::{self, JointBounds};
use crate::trajectory::Trajectory;
use crate::{Method, TrajectoryError};

/// `trajectory` uniformly rescaled in time so that its tightest limit is just met, and
/// the scale factor `k` (new duration = `k` x old). Unchanged (`k` = 1) when no limit
/// applies.
pub fn uniform_scale(trajectory: &Trajectory, bounds: &[JointBounds]) -> (Trajectory, f64) {
    let k = limits::uniform_scale_needed(trajectory, bounds);
    if k > 0.0 {
        (trajectory.time_scaled(k), k)
    } else {
        (trajectory.clone(), 1.0)
    }
}

/// How [`allocate`] searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AllocationOptions {
    /// Each segment between key points is split into this many parts at equal times, the
    /// new knots taken on the initial curve (which, for B-splines, is the same curve
    /// before any duration changes); more parts let the speed follow the limits more
    /// closely. 1 keeps the key points only.
    pub subdivisions: usize,
    /// Coordinate-descent sweeps over the part durations.
    pub sweeps: usize,
}

impl Default for AllocationOptions {
    fn default() -> Self {
        Self {
            subdivisions: 6,
            sweeps: 3,
        }
    }
}

/// The result of [`allocate`].
#[derive(Clone, Debug)]
pub struct Allocation {
    /// Times of the original key points on the result, seconds (from the first given key
    /// time).
    pub key_times: Vec<f64>,
    /// The fitted trajectory: through every key point at `key_times`, within every limit.
    pub trajectory: Trajectory,
    /// Fits made during the search.
    pub evaluations: usize,
}

/// Per-segment durations for `key` under `method` and `bounds`, shorter than uniform
/// scaling.
///
/// The curve through the key points at their given times is cut into
/// `options.subdivisions` parts per segment (new knots on that curve). The durations of
/// all parts are then chosen to minimise the duration that uniform scaling gives after
/// the refit, `k(h) * sum(h)`, by coordinate descent: each part's duration in turn by a
/// golden-section search over a factor of two either way, `options.sweeps` times. The
/// result is refitted and uniformly scaled, so it meets every limit exactly, and it is
/// never longer than uniform scaling of the original fit (which is returned if the
/// search does not beat it).
pub fn allocate(
    key: &KeyPoints,
    method: Method,
    ends: &EndConditions,
    joint_names: &[String],
    bounds: &[JointBounds],
    options: AllocationOptions,
) -> Result<Allocation, TrajectoryError> {
    let fit = |k: &KeyPoints| crate::fit(k, method, ends, joint_names.to_vec());
    let initial = fit(key)?;
    let parts = options.subdivisions.max(1);
    let mut times = Vec::with_capacity((key.len() - 1) * parts + 1);
    let mut points = Vec::with_capacity(times.capacity());
    for w in key.times().windows(2) {
        for p in 0..parts {
            let t = w[0] + (w[1] - w[0]) * p as f64 / parts as f64;
            times.push(t);
            points.push(
                (0..key.dof())
                    .map(|j| initial.value(j, 0, t))
                    .collect::<Vec<f64>>(),
            );
        }
    }
    times.push(key.times()[key.len() - 1]);
    points.push(key.point(key.len() - 1).to_vec());
    let knots = KeyPoints::new(times.clone(), &points)?;
    let t0 = times[0];
    let times_of = |log_h: &[f64]| {
        let mut t = Vec::with_capacity(log_h.len() + 1);
        t.push(t0);
        for l in log_h {
            t.push(t[t.len() - 1] + l.exp());
        }
        t
    };
    let mut evaluations = 0;
    let mut cost = |log_h: &[f64]| -> Result<f64, TrajectoryError> {
        evaluations += 1;
        let q = fit(&knots.with_times(times_of(log_h))?)?;
        Ok(limits::uniform_scale_needed(&q, bounds) * q.duration())
    };
    let mut log_h: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).ln()).collect();
    let mut best = cost(&log_h)?;
    const GOLDEN: f64 = 0.618_033_988_749_894_9;
    for _ in 0..options.sweeps {
        for i in 0..log_h.len() {
            let centre = log_h[i];
            let mut at = |x: f64, h: &mut Vec<f64>| -> Result<f64, TrajectoryError> {
                h[i] = x;
                let c = cost(h);
                h[i] = centre;
                c
            };
            let (mut a, mut b) = (
                centre - std::f64::consts::LN_2,
                centre + std::f64::consts::LN_2,
            );
            let mut c = b - GOLDEN * (b - a);
            let mut d = a + GOLDEN * (b - a);
            let (mut fc, mut fd) = (at(c, &mut log_h)?, at(d, &mut log_h)?);
            for _ in 0..16 {
                if fc < fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - GOLDEN * (b - a);
                    fc = at(c, &mut log_h)?;
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + GOLDEN * (b - a);
                    fd = at(d, &mut log_h)?;
                }
            }
            let (x, fx) = if fc < fd { (c, fc) } else { (d, fd) };
            if fx < best {
                best = fx;
                log_h[i] = x;
            }
        }
    }
    let (uniform, k_uniform) = uniform_scale(&initial, bounds);
    let all_times = times_of(&log_h);
    let searched = fit(&knots.with_times(all_times.clone())?)?;
    let (trajectory, k) = uniform_scale(&searched, bounds);
    if uniform.duration() <= trajectory.duration() {
        let key_times = key
            .times()
            .iter()
            .map(|t| t0 + k_uniform * (t - t0))
            .collect();
        return Ok(Allocation {
            key_times,
            trajectory: uniform,
            evaluations,
        });
    }
    let key_times = (0..key.len())
        .map(|i| t0 + k * (all_times[i * parts] - t0))
        .collect();
    Ok(Allocation {
        key_times,
        trajectory,
        evaluations,
    })
}

/// The shortest time to traverse the path of `trajectory` (its geometric curve in
/// joint space, in order), starting and ending at rest, with |velocity| and
/// |acceleration| of every joint within `bounds`. The path is cut into `grid` steps of
/// its own time; the speed profile is the largest one that stays controllable
/// (reachability analysis: a backward pass bounds the squared path speed at each grid
/// point, a forward pass accelerates as hard as those bounds allow). Converges to the
/// optimum as `grid` grows (first order).
pub fn optimal_duration(trajectory: &Trajectory, bounds: &[JointBounds], grid: usize) -> f64 {
    *optimal_arrival_times(trajectory, bounds, grid)
        .last()
        .expect("at least two grid points")
}

/// The time-optimal arrival time (from the start, seconds) at each of the `grid + 1`
/// evenly spaced points of the trajectory's own time, on the path of [`optimal_duration`].
pub fn optimal_arrival_times(
    trajectory: &Trajectory,
    bounds: &[JointBounds],
    grid: usize,
) -> Vec<f64> {
    let n = grid.max(2);
    let ds = trajectory.duration() / n as f64;
    let s = |i: usize| trajectory.start() + i as f64 * ds;
    let dof = trajectory.dof();
    let derivs: Vec<(Vec<f64>, Vec<f64>)> = (0..=n)
        .map(|i| {
            let t = s(i);
            (
                (0..dof).map(|j| trajectory.value(j, 1, t)).collect(),
                (0..dof).map(|j| trajectory.value(j, 2, t)).collect(),
            )
        })
        .collect();
    // Bounds on u (path acceleration) as lines in x (squared path speed): lower bounds
    // u >= p + q x and upper bounds u <= r + w x, plus direct bounds x <= cap.
    let constraints = |i: usize| {
        let (qd, qdd) = &derivs[i];
        let mut lower: Vec<(f64, f64)> = Vec::with_capacity(dof + 1);
        let mut upper: Vec<(f64, f64)> = Vec::with_capacity(dof + 1);
        let mut cap = f64::INFINITY;
        for j in 0..dof {
            let b = &bounds[j];
            if b.velocity.is_finite() && qd[j] != 0.0 {
                cap = cap.min(b.velocity * b.velocity / (qd[j] * qd[j]));
            }
            if b.acceleration.is_finite() {
                // -a <= qd u + qdd x <= a
                if qd[j].abs() > 1e-12 {
                    let lo = (-b.acceleration / qd[j], -qdd[j] / qd[j]);
                    let hi = (b.acceleration / qd[j], -qdd[j] / qd[j]);
                    if qd[j] > 0.0 {
                        lower.push(lo);
                        upper.push(hi);
                    } else {
                        lower.push(hi);
                        upper.push(lo);
                    }
                } else if qdd[j] != 0.0 {
                    cap = cap.min(b.acceleration / qdd[j].abs());
                }
            }
        }
        (lower, upper, cap)
    };
    // Largest x at step i such that some u is feasible and x + 2 ds u lands in [0, next].
    let max_controllable = |i: usize, next: f64| {
        let (mut lower, mut upper, cap) = constraints(i);
        lower.push((0.0, -1.0 / (2.0 * ds)));
        upper.push((next / (2.0 * ds), -1.0 / (2.0 * ds)));
        let mut x_hi = cap;
        let mut x_lo: f64 = 0.0;
        for &(p, q) in &lower {
            for &(r, w) in &upper {
                // p + q x <= r + w x  <=>  (q - w) x <= r - p
                let (a, b) = (q - w, r - p);
                if a > 0.0 {
                    x_hi = x_hi.min(b / a);
                } else if a < 0.0 {
                    x_lo = x_lo.max(b / a);
                }
            }
        }
        if x_hi < x_lo { 0.0 } else { x_hi.max(0.0) }
    };
    let mut reach = vec![0.0; n + 1];
    for i in (0..n).rev() {
        reach[i] = max_controllable(i, reach[i + 1]);
    }
    let mut x = 0.0_f64;
    let mut time = 0.0;
    let mut arrivals = Vec::with_capacity(n + 1);
    arrivals.push(0.0);
    for i in 0..n {
        let (lower, upper, _) = constraints(i);
        let mut u = (reach[i + 1] - x) / (2.0 * ds);
        for &(r, w) in &upper {
            u = u.min(r + w * x);
        }
        let floor = lower
            .iter()
            .fold(f64::NEG_INFINITY, |m, &(p, q)| m.max(p + q * x));
        let next = (x + 2.0 * ds * u.max(floor)).clamp(0.0, reach[i + 1]);
        let speed = x.sqrt() + next.sqrt();
        time += if speed > 0.0 {
            2.0 * ds / speed
        } else {
            f64::INFINITY
        };
        arrivals.push(time);
        x = next;
    }
    arrivals
}
