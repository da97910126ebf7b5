//! The straight jerk-limited move against the closed forms of the double-S profile, and
//! concatenation.

use loadplan_trajectory::scurve::straight_move;
use loadplan_trajectory::{JointBounds, Trajectory, limits};
use proptest::prelude::*;

fn bounds(velocity: f64, acceleration: f64, jerk: f64) -> JointBounds {
    JointBounds {
        lower: -10.0,
        upper: 10.0,
        velocity,
        acceleration,
        jerk,
    }
}

fn names(dof: usize) -> Vec<String> {
    (0..dof).map(|j| format!("j{j}")).collect()
}

/// The three regimes, one joint, against the textbook durations: with a cruise
/// `D / v + v / a + a / j`; reaching neither speed nor acceleration `4 (D / (2 j))^(1/3)`;
/// reaching the acceleration only, `2 (v / a + a / j)` at the peak `v` solving
/// `v^2 / a + v a / j = D`.
#[test]
fn durations_are_the_closed_forms_of_each_regime() {
    let (v, a, j) = (1.0, 2.0, 10.0);
    let duration = |d: f64| {
        straight_move(&[0.5], &[0.5 + d], &[bounds(v, a, j)], names(1))
            .unwrap()
            .duration()
    };
    let cruise = 5.0;
    assert!((duration(cruise) - (cruise / v + v / a + a / j)).abs() < 1e-12);
    let tiny = 0.01;
    assert!((duration(tiny) - 4.0 * (tiny / (2.0 * j)).cbrt()).abs() < 1e-12);
    // Reaches a = 2 (needs a peak above a^2 / j = 0.4) but not v = 1.
    let mid = 0.5;
    let peak = a / 2.0 * (-a / j + (a * a / (j * j) + 4.0 * mid / a).sqrt());
    assert!(peak > a * a / j && peak < v);
    assert!((duration(mid) - 2.0 * (peak / a + a / j)).abs() < 1e-12);
}

proptest! {
    /// On random moves of up to 6 joints with random limits: every joint on the segment
    /// (the same fraction of its travel at every instant, never past either end), ends
    /// exact and at rest with zero acceleration, C2 at every break, within every limit
    /// and exactly at the tightest one.
    #[test]
    fn moves_stay_on_their_segment_within_every_limit(
        ends in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 1..7),
        limits_in in prop::collection::vec((0.2f64..3.0, 0.5f64..10.0, 2.0f64..100.0), 6),
    ) {
        let dof = ends.len();
        let a: Vec<f64> = ends.iter().map(|e| e.0).collect();
        let b: Vec<f64> = ends.iter().map(|e| e.1).collect();
        let jb: Vec<JointBounds> = limits_in[..dof].iter().map(|&(v, ac, j)| bounds(v, ac, j)).collect();
        let q = straight_move(&a, &b, &jb, names(dof)).unwrap();
        let report = limits::check(&q, &jb, 1e-9);
        prop_assert!(report.within);
        prop_assert!((report.uniform_scale - 1.0).abs() < 1e-9, "scale {}", report.uniform_scale);
        let far = (0..dof).max_by(|&x, &y| (b[x] - a[x]).abs().total_cmp(&(b[y] - a[y]).abs())).unwrap();
        for (j, (x, y)) in a.iter().zip(&b).enumerate() {
            prop_assert!((q.value(j, 0, q.start()) - x).abs() < 1e-12);
            prop_assert!((q.value(j, 0, q.end()) - y).abs() < 1e-12);
            for order in 1..3 {
                prop_assert!(q.value(j, order, q.start()).abs() < 1e-12);
                prop_assert!(q.state_at_piece_end(q.pieces() - 1).velocity[j].abs() < 1e-9);
            }
            let (low, high) = q.position_range(j, q.start(), q.end());
            prop_assert!(low >= x.min(*y) - 1e-12 && high <= x.max(*y) + 1e-12);
        }
        for k in 0..=20 {
            let t = q.start() + q.duration() * k as f64 / 20.0;
            let s = (q.value(far, 0, t) - a[far]) / (b[far] - a[far]);
            for j in 0..dof {
                prop_assert!((q.value(j, 0, t) - (a[j] + s * (b[j] - a[j]))).abs() < 1e-12);
            }
        }
        for piece in 0..q.pieces() - 1 {
            let end = q.state_at_piece_end(piece);
            let next = q.state(q.breaks()[piece + 1]);
            for j in 0..dof {
                prop_assert!((end.velocity[j] - next.velocity[j]).abs() < 1e-9);
                prop_assert!((end.acceleration[j] - next.acceleration[j]).abs() < 1e-9);
            }
        }
    }
}

/// At the edges of the regimes (the peak acceleration just reaching its limit, the peak
/// velocity just reaching its limit) a phase's length is rounding: the move is still
/// valid, within its limits and exact at its ends.
#[test]
fn moves_at_the_edges_of_the_regimes_are_valid() {
    let (v, a, j): (f64, f64, f64) = (1.0, 2.0, 10.0);
    let reaches_a = 2.0 * (a * a / j).powf(1.5) / j.sqrt();
    let reaches_v = v * (v / a + a / j);
    for edge in [reaches_a, reaches_v] {
        for k in -8i32..=8 {
            let d: f64 = edge * (1.0 + f64::from(k) * f64::EPSILON);
            for start in [0.0, 2.5, 1e3] {
                let jb = [JointBounds {
                    lower: -1e4,
                    upper: 1e4,
                    ..bounds(v, a, j)
                }];
                let q = straight_move(&[start], &[start + d], &jb, names(1))
                    .unwrap_or_else(|e| panic!("{d}: {e}"));
                assert!(limits::check(&q, &jb, 1e-9).within, "{d}");
                assert!((q.value(0, 0, q.end()) - (start + d)).abs() < 1e-12);
                let shifted = Trajectory::concatenate(&[
                    Trajectory::from_samples(names(1), &[0.0, 2.5], &[vec![0.0], vec![start]])
                        .unwrap(),
                    q,
                ]);
                assert!(shifted.is_ok(), "{d}");
            }
        }
    }
}

#[test]
fn a_move_that_goes_nowhere_is_refused() {
    assert!(straight_move(&[1.0], &[1.0], &[bounds(1.0, 1.0, 1.0)], names(1)).is_err());
}

/// Parts of degrees 1 and 3 one after another: each part's values on its shifted times.
#[test]
fn concatenation_shifts_times_and_keeps_values() {
    let line = Trajectory::from_samples(names(1), &[2.0, 3.0], &[vec![0.0], vec![1.0]]).unwrap();
    let s = straight_move(&[1.0], &[0.0], &[bounds(1.0, 1.0, 10.0)], names(1)).unwrap();
    let both = Trajectory::concatenate(&[line.clone(), s.clone()]).unwrap();
    assert_eq!(both.degree(), 3);
    assert_eq!(both.start(), 2.0);
    assert!((both.end() - (3.0 + s.duration())).abs() < 1e-12);
    assert!((both.value(0, 0, 2.5) - 0.5).abs() < 1e-15);
    let t = 0.3 * s.duration();
    assert!((both.value(0, 0, 3.0 + t) - s.value(0, 0, t)).abs() < 1e-12);
    let first = both.between_breaks(0, 1);
    assert_eq!(first.breaks(), line.breaks());
    assert!((first.value(0, 0, 2.25) - 0.25).abs() < 1e-15);
    assert!(Trajectory::concatenate(&[]).is_err());
}
