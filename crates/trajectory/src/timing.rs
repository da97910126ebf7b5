//! Time scaling within limits.
//!
//! - [`uniform_scale`]: the same path run `k` times slower, with the smallest `k` that
//!   meets every velocity, acceleration and jerk limit (exact, from the exact peaks).
//! - [`allocate`]: per-segment durations found by rounds that rescale each part of the
//!   curve by what its own limits need, then a short coordinate descent, each step a
//!   refit judged by the duration uniform scaling then gives; shorter than uniform
//!   scaling because each part of the motion is as fast as its own limits allow.
//! - [`optimal_duration`]: the time-optimal parameterization of a trajectory's own path
//!   under velocity and acceleration limits (reachability analysis on a grid, as in
//!   TOPP-RA), the yardstick for the two above.

use crate::keypoints::{EndConditions, KeyPoints};
use crate::limits::{self, JointBounds};
use crate::trajectory::Trajectory;
use crate::{Method, TrajectoryError};
use std::f64::consts::LN_2;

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

/// Nodes of the duration profile of a group of segments in [`allocate_grouped`].
pub const GROUP_NODES: usize = 4;

/// The factor either way over which a coordinate-descent sweep of [`allocate`] searches
/// each duration variable.
pub const SWEEP_RANGE: f64 = 1.5;

const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// A round of [`allocate`] that would change no log-duration by more than this (a
/// factor of 1 + 1e-9) is not made, nor any after it.
const SETTLED: f64 = 1e-9;

/// How [`allocate`] searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AllocationOptions {
    /// Each segment between key points is split into this many parts at equal times, the
    /// new knots taken on the initial curve (which, for B-splines, is the same curve
    /// before any duration changes); more parts let the speed follow the limits more
    /// closely. 1 keeps the key points only.
    pub subdivisions: usize,
    /// Rounds of rescaling: each refits the curve once.
    pub rounds: usize,
    /// Coordinate-descent sweeps over the variables after the rounds.
    pub sweeps: usize,
    /// Fits per variable and sweep (a golden-section search; at least 2).
    pub probes: usize,
}

impl Default for AllocationOptions {
    fn default() -> Self {
        Self {
            subdivisions: 6,
            rounds: 8,
            sweeps: 2,
            probes: 8,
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
/// the parts are then chosen to minimise the duration that uniform scaling gives after
/// the refit, `k(h) * sum(h)`, in two phases:
/// - `options.rounds` rounds of rescaling, one refit each: every part needs its own time
///   scale `k_i` to meet its limits (the largest of the exact scales its pieces need),
///   the tightest `k` bounds the whole, and each part's duration is multiplied by
///   `k_i / k` (at least a quarter), so the parts with room speed up at once. A round
///   that does not shorten the result is dropped and the next one steps half as far (in
///   the logarithm); the rounds end once none would change a duration by more than a
///   factor of `1 + SETTLED` (every part needs as much as the tightest, to rounding).
/// - `options.sweeps` sweeps of coordinate descent, because equal needs are not always
///   the shortest motion (the spline couples neighbouring parts): each part's duration in
///   turn by a golden-section search of `options.probes` fits over a factor of
///   [`SWEEP_RANGE`] either way; they end after a sweep that changes nothing (the next
///   would repeat it).
///
/// The result is refitted and uniformly scaled, so it meets every limit exactly, and it is
/// never longer than uniform scaling of the original fit (which is returned if the
/// search does not beat it). The work is at most `1 + rounds + sweeps * probes * parts`
/// fits of the knots.
pub fn allocate(
    key: &KeyPoints,
    method: Method,
    ends: &EndConditions,
    joint_names: &[String],
    bounds: &[JointBounds],
    options: AllocationOptions,
) -> Result<Allocation, TrajectoryError> {
    let groups: Vec<usize> = (0..key.len() - 1).collect();
    allocate_grouped(key, method, ends, joint_names, bounds, options, &groups)
}

/// [`allocate`] with segments in groups: `groups[i]` names the group of the segment from
/// key point `i` to `i + 1` (the segments of a group are consecutive). A segment alone in
/// its group is subdivided and its parts searched as in [`allocate`]; the segments of a
/// larger group (dense key points along one path) keep their knots, and their durations
/// are scaled by a smooth profile along the group: the factor is `exp` of a piecewise
/// linear function of the time along the group, its values at [`GROUP_NODES`] evenly
/// spaced nodes rescaled and searched (fewer for a group of fewer segments; a node is
/// rescaled by the weighted geometric mean of the needs of the segments it weighs), so
/// neighbouring segments' durations never jump.
pub fn allocate_grouped(
    key: &KeyPoints,
    method: Method,
    ends: &EndConditions,
    joint_names: &[String],
    bounds: &[JointBounds],
    options: AllocationOptions,
    groups: &[usize],
) -> Result<Allocation, TrajectoryError> {
    if groups.len() + 1 != key.len() {
        return Err(TrajectoryError::WrongLength {
            what: "segment groups".into(),
            got: groups.len(),
            expected: key.len() - 1,
        });
    }
    let fit = |k: &KeyPoints| crate::fit(k, method, ends, joint_names.to_vec());
    let initial = fit(key)?;
    let Layout {
        times,
        points,
        key_knot,
        variables,
    } = layout(key, groups, options.subdivisions, &initial);
    let knots = KeyPoints::new(times.clone(), &points)?;
    let t0 = times[0];
    let base: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).ln()).collect();
    let times_of = |shift: &[f64]| {
        let mut log_h = base.clone();
        for (v, spans) in variables.iter().enumerate() {
            for &(s, w) in spans {
                log_h[s] += w * shift[v];
            }
        }
        let mut t = Vec::with_capacity(log_h.len() + 1);
        t.push(t0);
        for l in log_h {
            t.push(t[t.len() - 1] + l.exp());
        }
        t
    };
    let spans = times.len() - 1;
    let mut evaluations = 0;
    // The fit at `shift`: its duration after uniform scaling (the cost) and the time
    // scale each span needs on its own (the largest over the pieces it holds).
    let mut evaluate = |shift: &[f64]| -> Result<(f64, Vec<f64>), TrajectoryError> {
        evaluations += 1;
        let at = times_of(shift);
        let q = fit(&knots.with_times(at.clone())?)?;
        let mut need = vec![0.0_f64; spans];
        for piece in 0..q.pieces() {
            let middle = 0.5 * (q.breaks()[piece] + q.breaks()[piece + 1]);
            let span = at.partition_point(|&t| t <= middle).clamp(1, spans) - 1;
            need[span] = need[span].max(limits::piece_scale_needed(&q, bounds, piece));
        }
        let k = need.iter().copied().fold(0.0, f64::max);
        Ok((k * q.duration(), need))
    };
    let (mut best, mut shift) = rescale_rounds(&mut evaluate, &variables, options.rounds)?;
    sweep_coordinates(&mut evaluate, &mut shift, &mut best, options)?;
    let (uniform, k_uniform) = uniform_scale(&initial, bounds);
    let all_times = times_of(&shift);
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
    let key_times = key_knot
        .iter()
        .map(|&i| t0 + k * (all_times[i] - t0))
        .collect();
    Ok(Allocation {
        key_times,
        trajectory,
        evaluations,
    })
}

/// The knots of an allocation and its variables: the key points, with each lone
/// segment cut into `subdivisions` parts (their points on `initial`); where each key
/// point sits among the knots; and the variables, each the knot spans it scales with
/// their weights (a part of a lone segment, or a node of a group's profile).
struct Layout {
    times: Vec<f64>,
    points: Vec<Vec<f64>>,
    key_knot: Vec<usize>,
    variables: Vec<Vec<(usize, f64)>>,
}

fn layout(key: &KeyPoints, groups: &[usize], subdivisions: usize, initial: &Trajectory) -> Layout {
    let mut times = Vec::new();
    let mut points = Vec::new();
    let mut key_knot = Vec::with_capacity(key.len());
    let mut variables: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut first = 0;
    while first < groups.len() {
        let last = (first..groups.len())
            .take_while(|&i| groups[i] == groups[first])
            .last()
            .expect("the group has its first segment");
        let parts = if first == last {
            subdivisions.max(1)
        } else {
            1
        };
        let (start, end) = (key.times()[first], key.times()[last + 1]);
        let nodes = (last + 1 - first).min(GROUP_NODES);
        let node_variables = variables.len();
        if first < last {
            variables.extend((0..nodes).map(|_| Vec::new()));
        }
        for i in first..=last {
            key_knot.push(times.len());
            let (a, b) = (key.times()[i], key.times()[i + 1]);
            for p in 0..parts {
                let t = a + (b - a) * p as f64 / parts as f64;
                if first == last {
                    variables.push(vec![(times.len(), 1.0)]);
                } else {
                    // The hat functions of the nodes at the segment's middle.
                    let x = (0.5 * (a + b) - start) / (end - start) * (nodes - 1) as f64;
                    for (m, v) in variables[node_variables..].iter_mut().enumerate() {
                        let w = 1.0 - (x - m as f64).abs();
                        if w > 0.0 {
                            v.push((times.len(), w));
                        }
                    }
                }
                times.push(t);
                points.push(if p == 0 {
                    key.point(i).to_vec()
                } else {
                    (0..key.dof()).map(|j| initial.value(j, 0, t)).collect()
                });
            }
        }
        first = last + 1;
    }
    key_knot.push(times.len());
    times.push(key.times()[key.len() - 1]);
    points.push(key.point(key.len() - 1).to_vec());
    Layout {
        times,
        points,
        key_knot,
        variables,
    }
}

/// The cost of a shift of the variables (the duration after uniform scaling) and the time
/// scale each knot span needs.
type Evaluate<'a> = dyn FnMut(&[f64]) -> Result<(f64, Vec<f64>), TrajectoryError> + 'a;

/// Rounds that rescale every variable at once by the need of the spans it scales, from no
/// shift; the best cost and its shift.
fn rescale_rounds(
    evaluate: &mut Evaluate<'_>,
    variables: &[Vec<(usize, f64)>],
    rounds: usize,
) -> Result<(f64, Vec<f64>), TrajectoryError> {
    let mut shift = vec![0.0; variables.len()];
    let (mut best, mut need) = evaluate(&shift)?;
    let mut step = 1.0;
    for _ in 0..rounds {
        let k = need.iter().copied().fold(0.0, f64::max);
        if k == 0.0 {
            // Nothing is limited: every timing is as good.
            break;
        }
        let mut trial = shift.clone();
        for (v, weighted) in variables.iter().enumerate() {
            // The need of the spans it scales, a weighted geometric mean: a span that needs
            // less than the tightest is sped up by that ratio, one with no limited motion
            // at all by the most one round allows.
            let (mut log_need, mut weight) = (0.0, 0.0);
            for &(s, w) in weighted {
                log_need += w * (need[s] / k).ln().max(-2.0 * LN_2);
                weight += w;
            }
            trial[v] += step * log_need / weight;
        }
        if trial
            .iter()
            .zip(&shift)
            .all(|(a, b)| (a - b).abs() <= SETTLED)
        {
            // Every part needs as much as the tightest (to rounding): no round moves
            // anything.
            break;
        }
        let (cost, trial_need) = evaluate(&trial)?;
        if cost < best {
            (best, need, shift) = (cost, trial_need, trial);
        } else {
            // Too far: the next round steps half as far from the best so far.
            step *= 0.5;
        }
    }
    Ok((best, shift))
}

/// Coordinate descent from `shift` (golden-section probes of each variable in turn),
/// lowering `best`; a sweep that moves nothing would be repeated exactly by the next, so
/// the sweeps end there.
fn sweep_coordinates(
    evaluate: &mut Evaluate<'_>,
    shift: &mut [f64],
    best: &mut f64,
    options: AllocationOptions,
) -> Result<(), TrajectoryError> {
    for _ in 0..options.sweeps {
        let before = shift.to_vec();
        for v in 0..shift.len() {
            let centre = shift[v];
            let mut probe = |x: f64| -> Result<f64, TrajectoryError> {
                let mut h = shift.to_vec();
                h[v] = x;
                Ok(evaluate(&h)?.0)
            };
            let (mut a, mut b) = (centre - SWEEP_RANGE.ln(), centre + SWEEP_RANGE.ln());
            let mut c = b - GOLDEN * (b - a);
            let mut d = a + GOLDEN * (b - a);
            let (mut fc, mut fd) = (probe(c)?, probe(d)?);
            for _ in 2..options.probes {
                if fc < fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - GOLDEN * (b - a);
                    fc = probe(c)?;
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + GOLDEN * (b - a);
                    fd = probe(d)?;
                }
            }
            let (x, fx) = if fc < fd { (c, fc) } else { (d, fd) };
            if fx < *best {
                *best = fx;
                shift[v] = x;
            }
        }
        if *shift == before[..] {
            break;
        }
    }
    Ok(())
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
