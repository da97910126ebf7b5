//! Exact limit checks: the peaks of |velocity|, |acceleration| and |jerk| of every joint
//! over the whole trajectory, found per piece from the roots of the next derivative, so
//! "within limits" holds for every t, not only at samples.

use crate::poly::Poly;
use crate::trajectory::Trajectory;
use serde::Serialize;

/// Limits of one joint. Positions in rad (m), velocity rad/s, acceleration rad/s^2, jerk
/// rad/s^3; an infinite value is no limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointBounds {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest |velocity|.
    pub velocity: f64,
    /// Largest |acceleration|.
    pub acceleration: f64,
    /// Largest |jerk|.
    pub jerk: f64,
}

impl JointBounds {
    /// No limits at all.
    pub const UNLIMITED: JointBounds = JointBounds {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        acceleration: f64::INFINITY,
        jerk: f64::INFINITY,
    };
}

/// A peak value and where it is attained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// The largest absolute value.
    pub value: f64,
    /// A time where it is attained, seconds.
    pub t: f64,
    /// The piece attaining it (at a break time, a derivative that jumps there takes the
    /// value from this side).
    pub piece: usize,
}

/// The largest `|d^order q_j / dt^order|` over the whole trajectory (order 1, 2 or 3),
/// exactly, with a time where it is attained.
pub fn peak(trajectory: &Trajectory, joint: usize, order: usize) -> Peak {
    let mut best = Peak {
        value: 0.0,
        t: trajectory.start(),
        piece: 0,
    };
    for i in 0..trajectory.pieces() {
        let mut p = trajectory.piece(i, joint);
        for _ in 0..order {
            p = p.derivative();
        }
        let t0 = trajectory.breaks()[i];
        let (value, at) = p.max_abs(0.0, trajectory.breaks()[i + 1] - t0);
        if value > best.value {
            best = Peak {
                value,
                t: t0 + at,
                piece: i,
            };
        }
    }
    best
}

/// One joint's peaks against its limits. A ratio is peak / limit (0 for no limit); all
/// ratios at most 1 and the position inside its range means within limits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointCheck {
    /// Joint name.
    pub name: String,
    /// Lowest and highest position reached.
    pub position_range: [f64; 2],
    /// Peak |velocity|.
    pub velocity: Peak,
    /// Peak |acceleration|.
    pub acceleration: Peak,
    /// Peak |jerk|.
    pub jerk: Peak,
    /// Peak |velocity| / velocity limit.
    pub velocity_ratio: f64,
    /// Peak |acceleration| / acceleration limit.
    pub acceleration_ratio: f64,
    /// Peak |jerk| / jerk limit.
    pub jerk_ratio: f64,
    /// True when the position stays within `[lower, upper]`.
    pub position_within: bool,
}

/// The limit check of a whole trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitReport {
    /// Per joint, in joint order.
    pub joints: Vec<JointCheck>,
    /// True when every ratio is at most 1 (plus `tolerance`) and every position within
    /// its range.
    pub within: bool,
    /// The smallest uniform time scale `k` that brings every ratio to at most 1: the
    /// trajectory run `k` times slower (k < 1: faster) just meets its tightest limit.
    /// `max over joints of max(velocity ratio, sqrt(acceleration ratio), cbrt(jerk
    /// ratio))`; 0 when nothing is limited.
    pub uniform_scale: f64,
}

/// The smallest uniform time scale that brings every velocity, acceleration and jerk of
/// `trajectory` within `bounds` (see [`LimitReport::uniform_scale`]); computes only the
/// peaks that have a limit.
pub fn uniform_scale_needed(trajectory: &Trajectory, bounds: &[JointBounds]) -> f64 {
    (0..trajectory.pieces())
        .map(|piece| piece_scale_needed(trajectory, bounds, piece))
        .fold(0.0, f64::max)
}

/// [`uniform_scale_needed`] of one piece alone: the smallest uniform time scale that
/// brings the peaks of piece `piece` within `bounds`.
pub fn piece_scale_needed(trajectory: &Trajectory, bounds: &[JointBounds], piece: usize) -> f64 {
    let length = trajectory.breaks()[piece + 1] - trajectory.breaks()[piece];
    // The largest ratio of each order over the joints; the roots are monotone, so their
    // largest is the root of the largest, taken only where it raises the scale.
    let mut largest = [0.0_f64; 3];
    for (j, b) in bounds.iter().enumerate() {
        let p = trajectory.piece(piece, j);
        let peaks = if p.degree() == 3 {
            cubic_peaks(p.coefficients(), length)
        } else {
            peaks_of(p, length)
        };
        for ((r, limit), peak) in largest
            .iter_mut()
            .zip([b.velocity, b.acceleration, b.jerk])
            .zip(peaks)
        {
            if limit.is_finite() {
                *r = r.max(peak / limit);
            }
        }
    }
    let mut scale = largest[0];
    for (order, r) in [(2, largest[1]), (3, largest[2])] {
        if r > scale.powi(order as i32) {
            scale = scale.max(time_scale(r, order));
        }
    }
    scale
}

/// The largest `|p'|`, `|p''|` and `|p'''|` over `[0, length]`.
fn peaks_of(mut p: Poly, length: f64) -> [f64; 3] {
    [0, 1, 2].map(|_| {
        p = p.derivative();
        p.max_abs(0.0, length).0
    })
}

/// [`peaks_of`] a cubic `c` (lowest power first) in closed form, with the same
/// arithmetic, so the same values to the bit: the velocity `d0 + d1 t + d2 t^2` at the
/// ends and its vertex, the acceleration at the ends, the constant jerk.
fn cubic_peaks(c: &[f64], length: f64) -> [f64; 3] {
    let (d0, d1, d2) = (c[1], c[2] * 2.0, c[3] * 3.0);
    let velocity = |t: f64| ((d2 * t + d1) * t + d0).abs();
    let mut peak_velocity = velocity(0.0).max(velocity(length));
    if d2 != 0.0 {
        let vertex = -d1 / (2.0 * d2);
        if (0.0..=length).contains(&vertex) {
            peak_velocity = peak_velocity.max(velocity(vertex));
        }
    }
    let (e0, e1) = (d1, d2 * 2.0);
    [
        peak_velocity,
        (e1 * 0.0 + e0).abs().max((e1 * length + e0).abs()),
        e1.abs(),
    ]
}

/// The time scale that brings a derivative of `order` from `ratio` times its limit to
/// exactly its limit: derivatives of order `n` scale as `1 / k^n`.
fn time_scale(ratio: f64, order: usize) -> f64 {
    match order {
        1 => ratio,
        2 => ratio.sqrt(),
        _ => ratio.cbrt(),
    }
}

fn ratio(peak: f64, limit: f64) -> f64 {
    if limit.is_finite() { peak / limit } else { 0.0 }
}

/// Checks `trajectory` against `bounds` (one per joint), exactly. `tolerance` is the
/// relative slack allowed on the ratios and, in the same units as the positions, on the
/// position range.
pub fn check(trajectory: &Trajectory, bounds: &[JointBounds], tolerance: f64) -> LimitReport {
    assert_eq!(bounds.len(), trajectory.dof(), "one bound per joint");
    let mut joints = Vec::with_capacity(bounds.len());
    let mut within = true;
    let mut scale: f64 = 0.0;
    for (j, b) in bounds.iter().enumerate() {
        let (lo, hi) = trajectory.position_range(j, trajectory.start(), trajectory.end());
        let velocity = peak(trajectory, j, 1);
        let acceleration = peak(trajectory, j, 2);
        let jerk = peak(trajectory, j, 3);
        let check = JointCheck {
            name: trajectory.joint_names()[j].clone(),
            position_range: [lo, hi],
            velocity,
            acceleration,
            jerk,
            velocity_ratio: ratio(velocity.value, b.velocity),
            acceleration_ratio: ratio(acceleration.value, b.acceleration),
            jerk_ratio: ratio(jerk.value, b.jerk),
            position_within: lo >= b.lower - tolerance && hi <= b.upper + tolerance,
        };
        within &= check.position_within
            && check.velocity_ratio <= 1.0 + tolerance
            && check.acceleration_ratio <= 1.0 + tolerance
            && check.jerk_ratio <= 1.0 + tolerance;
        scale = scale
            .max(time_scale(check.velocity_ratio, 1))
            .max(time_scale(check.acceleration_ratio, 2))
            .max(time_scale(check.jerk_ratio, 3));
        joints.push(check);
    }
    LimitReport {
        joints,
        within,
        uniform_scale: scale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_peaks_in_closed_form_are_the_generic_ones_to_the_bit() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut draw = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        for i in 0..10_000 {
            let mut c = [draw(), draw(), draw(), draw()];
            // Now and then a zero leading term (a parabola) or a flat velocity.
            if i % 7 == 0 {
                c[3] = 0.0;
            }
            if i % 11 == 0 {
                c[2] = 0.0;
            }
            let length = 0.01 + draw().abs();
            let generic = peaks_of(Poly::new(&c), length);
            assert_eq!(cubic_peaks(&c, length), generic, "{c:?} over {length}");
        }
    }
}
