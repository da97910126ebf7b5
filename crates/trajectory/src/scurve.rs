//! A straight joint-space move from rest to rest, as fast as the joint limits allow with a
//! jerk-limited profile (the "S-curve" of industrial point-to-point moves).
//!
//! Along `q(t) = a + s(t) (b - a)` every joint follows the same scalar `s` from 0 to 1, so
//! joint `j`'s velocity, acceleration and jerk are `|b_j - a_j|` times those of `s`, and
//! the limits of `s` are the tightest of the joints': `V = min_j v_j / |b_j - a_j|`, and
//! likewise `A` and `J`. `s` has up to seven phases of constant jerk (`+J`, 0, `-J` while
//! it speeds up, a cruise at 0, then the mirror image), so it is a piecewise cubic: C2,
//! at rest with zero acceleration at both ends, and monotone, so the move never leaves the
//! segment from `a` to `b` (position limits that hold at both ends hold throughout).
//!
//! Speeding up to a velocity `v` takes `T(v) = v / A + A / J` where `v >= A^2 / J` (the
//! acceleration reaches `A`) and `2 sqrt(v / J)` below, over the distance `v T(v) / 2`; the
//! move cruises at `V` where `V T(V) <= 1`, and otherwise peaks at the `v` with
//! `v T(v) = 1`, found in closed form. This is the shortest symmetric jerk-limited move
//! from rest to rest (the classic double-S profile; Biagiotti and Melchiorri,
//! *Trajectory Planning for Automatic Machines and Robots*, 2008, section 3.4).

use crate::{JointBounds, Trajectory, TrajectoryError};

/// Phases shorter than this (seconds) get no piece of their own.
const SHORTEST_PHASE: f64 = 1e-12;

/// The move from `a` to `b` (one value per joint of `joint_names`, radians or metres),
/// from rest at time 0 to rest, as fast as `bounds` (one per joint) allow: velocity,
/// acceleration and jerk limits, each met exactly by the joint that sets it. An infinite
/// limit does not bound the move; a move whose every limit is infinite, or where `a` and
/// `b` are equal, is refused (there is no shortest time).
pub fn straight_move(
    a: &[f64],
    b: &[f64],
    bounds: &[JointBounds],
    joint_names: Vec<String>,
) -> Result<Trajectory, TrajectoryError> {
    if a.len() != joint_names.len() || b.len() != a.len() || bounds.len() != a.len() {
        return Err(TrajectoryError::WrongLength {
            what: "ends and bounds".into(),
            got: a.len().min(b.len()).min(bounds.len()),
            expected: joint_names.len(),
        });
    }
    // The tightest limit of s over the joints that move.
    let tightest = |limit: fn(&JointBounds) -> f64| {
        a.iter()
            .zip(b)
            .zip(bounds)
            .filter(|((x, y), _)| x != y)
            .map(|((x, y), l)| limit(l) / (y - x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let (v, acc, jerk) = (
        tightest(|l| l.velocity),
        tightest(|l| l.acceleration),
        tightest(|l| l.jerk),
    );
    if !(v.is_finite() && acc.is_finite() && jerk.is_finite()) {
        return Err(TrajectoryError::Invalid(
            "a straight move needs a joint that moves, with finite velocity, acceleration and jerk limits"
                .into(),
        ));
    }
    let phases = phases(v, acc, jerk);
    // Integrate s phase by phase: (duration, jerk) -> cubic coefficients of s.
    let (mut s, mut ds, mut dds) = (0.0, 0.0, 0.0);
    let mut breaks = vec![0.0];
    let mut coefficients = Vec::new();
    for (h, j) in phases {
        // A phase too short to be a piece of its own (at a regime's edge, where its
        // length is rounding) is integrated into the state the next one starts from:
        // that leaves steps of at most `j h` in acceleration, a rounding error.
        if h > SHORTEST_PHASE {
            for (x, y) in a.iter().zip(b) {
                let d = y - x;
                coefficients.extend([x + d * s, d * ds, d * dds / 2.0, d * j / 6.0]);
            }
            breaks.push(breaks[breaks.len() - 1] + h);
        }
        s += ds * h + dds * h * h / 2.0 + j * h * h * h / 6.0;
        ds += dds * h + j * h * h / 2.0;
        dds += j * h;
    }
    Trajectory::new(joint_names, "straight", 3, breaks, coefficients)
}

/// The phases (duration, jerk) of the shortest move of `s` from 0 to 1 at rest, under
/// velocity `v`, acceleration `a` and jerk `j` limits.
fn phases(v: f64, a: f64, j: f64) -> [(f64, f64); 7] {
    // Time to speed up to `peak` from rest, and its jerk and constant-acceleration parts.
    let speed_up = |peak: f64| {
        if peak >= a * a / j {
            (a / j, peak / a - a / j)
        } else {
            ((peak / j).sqrt(), 0.0)
        }
    };
    let (tj, ta) = speed_up(v);
    let peak = if v * (2.0 * tj + ta) <= 1.0 {
        v
    } else if 2.0 * (a * a / j).powf(1.5) / j.sqrt() >= 1.0 {
        // The acceleration never reaches a: 2 peak^(3/2) / sqrt(j) = 1.
        (j.sqrt() / 2.0).powf(2.0 / 3.0)
    } else {
        // peak^2 / a + peak a / j = 1.
        a / 2.0 * (-a / j + (a * a / (j * j) + 4.0 / a).sqrt())
    };
    let (tj, ta) = speed_up(peak);
    let cruise = ((1.0 - peak * (2.0 * tj + ta)) / peak).max(0.0);
    [
        (tj, j),
        (ta, 0.0),
        (tj, -j),
        (cruise, 0.0),
        (tj, -j),
        (ta, 0.0),
        (tj, j),
    ]
}
