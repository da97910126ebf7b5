//! Properties of every method on random key points and times.

use loadplan_trajectory::timing::{self, AllocationOptions};
use loadplan_trajectory::{
    EndConditions, JointBounds, KeyPoints, Method, Trajectory, Travel, ViaRule, fit, limits,
    metrics,
};
use proptest::prelude::*;

/// Random key points: 2 to 9 of them, 1 to 3 joints, gaps of 0.1 to 3 s, values in
/// [-3, 3].
fn key_points() -> impl Strategy<Value = KeyPoints> {
    (2usize..10, 1usize..4).prop_flat_map(|(n, dof)| {
        (
            prop::collection::vec(0.1f64..3.0, n - 1),
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, dof), n),
            -5.0f64..5.0,
        )
            .prop_map(|(gaps, points, t0)| {
                let mut times = vec![t0];
                for g in gaps {
                    times.push(times[times.len() - 1] + g);
                }
                KeyPoints::new(times, &points).unwrap()
            })
    })
}

fn names(dof: usize) -> Vec<String> {
    (0..dof).map(|j| format!("j{j}")).collect()
}

/// The continuity each method promises: the number of derivatives without jumps.
fn continuous_derivatives(method: Method) -> usize {
    match method {
        Method::BSpline | Method::BSplineRest | Method::Quintic(ViaRule::MeanSlope) => 2,
        Method::BSpline5 | Method::Quintic(ViaRule::Spline) => 3,
    }
}

const METHODS: [Method; 5] = [
    Method::BSpline,
    Method::BSplineRest,
    Method::BSpline5,
    Method::Quintic(ViaRule::MeanSlope),
    Method::Quintic(ViaRule::Spline),
];

fn scale_of(q: &Trajectory, order: usize) -> f64 {
    (0..q.dof())
        .map(|j| limits::peak(q, j, order).value)
        .fold(1.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn key_points_are_passed_and_promised_derivatives_are_continuous(key in key_points()) {
        for method in METHODS {
            let q = fit(&key, method, &EndConditions::default(), names(key.dof())).unwrap();
            let m = metrics::measure(&q, Some(&key));
            for j in &m.joints {
                prop_assert!(j.key_point_error < 1e-9, "{method:?}: key error {}", j.key_point_error);
                let jumps = [j.max_jump.position, j.max_jump.velocity, j.max_jump.acceleration, j.max_jump.jerk];
                for (order, jump) in jumps.iter().enumerate().take(continuous_derivatives(method) + 1) {
                    let tolerance = 1e-9 * scale_of(&q, order.max(1)).max(1.0);
                    prop_assert!(*jump < tolerance, "{method:?}: derivative {order} jumps by {jump}");
                }
            }
        }
    }

    /// Two key points, at rest at both ends: every method moves each joint by the same
    /// fraction of its travel at every instant, never past either end, so the motion
    /// runs along the straight segment between them (what the planner's certificate of
    /// that segment relies on).
    #[test]
    fn two_key_points_are_joined_along_their_segment(
        ends in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 1..7),
        gap in 0.1f64..5.0,
    ) {
        let a: Vec<f64> = ends.iter().map(|e| e.0).collect();
        let b: Vec<f64> = ends.iter().map(|e| e.1).collect();
        let key = KeyPoints::new(vec![1.0, 1.0 + gap], &[a.clone(), b.clone()]).unwrap();
        let far = (0..a.len()).max_by(|&x, &y| (b[x] - a[x]).abs().total_cmp(&(b[y] - a[y]).abs())).unwrap();
        for method in METHODS {
            let q = fit(&key, method, &EndConditions::default(), names(a.len())).unwrap();
            for (j, (x, y)) in a.iter().zip(&b).enumerate() {
                let (low, high) = q.position_range(j, q.start(), q.end());
                prop_assert!(low >= x.min(*y) - 1e-12 && high <= x.max(*y) + 1e-12, "{method:?}");
            }
            for k in 0..=40 {
                let t = q.start() + q.duration() * k as f64 / 40.0;
                let s = (q.value(far, 0, t) - a[far]) / (b[far] - a[far]);
                for j in 0..a.len() {
                    prop_assert!((q.value(j, 0, t) - (a[j] + s * (b[j] - a[j]))).abs() < 1e-12, "{method:?}");
                }
            }
        }
    }

    #[test]
    fn every_method_starts_and_ends_at_rest(key in key_points()) {
        for method in METHODS {
            let q = fit(&key, method, &EndConditions::default(), names(key.dof())).unwrap();
            for j in 0..key.dof() {
                for t in [q.start(), q.end()] {
                    prop_assert!(q.value(j, 1, t).abs() < 1e-9 * scale_of(&q, 1));
                    if method != Method::BSpline {
                        prop_assert!(q.value(j, 2, t).abs() < 1e-9 * scale_of(&q, 2), "{method:?}: acceleration at {t}");
                    }
                }
            }
        }
    }

    #[test]
    fn exact_peaks_bound_the_sampled_peaks_and_are_attained(key in key_points()) {
        for method in METHODS {
            let q = fit(&key, method, &EndConditions::default(), names(key.dof())).unwrap();
            for j in 0..key.dof() {
                for order in 1..=3 {
                    let peak = limits::peak(&q, j, order);
                    let sampled = (0..=2000)
                        .map(|k| q.value(j, order, q.start() + q.duration() * f64::from(k) / 2000.0).abs())
                        .fold(0.0, f64::max);
                    let tolerance = 1e-12 * peak.value.max(1.0);
                    prop_assert!(peak.value + tolerance >= sampled, "{method:?} order {order}: {} < sampled {sampled}", peak.value);
                    let mut p = q.piece(peak.piece, j);
                    for _ in 0..order {
                        p = p.derivative();
                    }
                    let attained = p.eval(peak.t - q.breaks()[peak.piece]).abs();
                    prop_assert!((attained - peak.value).abs() <= tolerance, "{method:?}: peak not attained");
                }
            }
        }
    }

    #[test]
    fn max_deviation_bounds_sampled_travel(key in key_points(), a in 0.0f64..1.0, b in 0.0f64..1.0) {
        let q = fit(&key, Method::BSpline, &EndConditions::default(), names(key.dof())).unwrap();
        let (lo, hi) = (a.min(b), a.max(b));
        let (ta, tb) = (q.start() + lo * q.duration(), q.start() + hi * q.duration());
        for j in 0..key.dof() {
            let bound = q.max_deviation(j, ta, tb);
            let start = q.value(j, 0, ta);
            let mut sampled: f64 = 0.0;
            for k in 0..=500 {
                let t = ta + (tb - ta) * f64::from(k) / 500.0;
                sampled = sampled.max((q.value(j, 0, t) - start).abs());
            }
            prop_assert!(bound + 1e-12 >= sampled);
            prop_assert!(bound <= sampled + 1e-3 * (tb - ta).max(1e-9) * scale_of(&q, 1) + 1e-12);
            // From the cached piece ranges and critical points: the same.
            let cached = Travel::new(&q).max_deviation(j, ta, tb);
            prop_assert!((cached - bound).abs() <= 1e-12 * (1.0 + bound), "{cached} against {bound}");
        }
    }

    #[test]
    fn longest_step_is_within_budget_and_longest_to_a_sixteenth(
        key in key_points(),
        a in 0.0f64..1.0,
        budget in 1e-3f64..2.0,
    ) {
        let q = fit(&key, Method::BSplineRest, &EndConditions::default(), names(key.dof())).unwrap();
        let travel = Travel::new(&q);
        let weights: Vec<(usize, f64)> = (0..key.dof()).map(|j| (j, 0.5 + j as f64)).collect();
        // The motion bound of a step from max_deviation, joint by joint.
        let motion = |t: f64, h: f64| -> f64 {
            weights.iter().map(|&(j, c)| c * q.max_deviation(j, t, t + h)).sum()
        };
        let t = q.start() + a * q.duration();
        let rest = q.end() - t;
        prop_assume!(rest > 1e-6);
        let floor = 1e-9_f64.min(rest);
        let (h, m) = travel.longest_step(&weights, t, q.end(), budget, floor);
        prop_assert!(h >= floor && h <= rest);
        prop_assert!((m - motion(t, h)).abs() <= 1e-12 * (1.0 + m));
        prop_assert!(m <= budget * (1.0 + 1e-12));
        if h < rest {
            // A sixteenth longer is over the budget: the step is the longest to that.
            prop_assert!(motion(t, (h * (1.0 + 1.0 / 16.0)).min(rest)) > budget, "{h} {m}");
        }
    }

    #[test]
    fn a_timed_fit_of_two_points_runs_along_their_segment(
        a in prop::collection::vec(-3.0f64..3.0, 2..5),
        b in prop::collection::vec(-3.0f64..3.0, 2..5),
    ) {
        // The planner's screen of two-key motions rests on this: each joint is the same
        // linear map of its values at the knots, so the fit is a + s(t) (b - a).
        let dof = a.len().min(b.len());
        let (a, b) = (a[..dof].to_vec(), b[..dof].to_vec());
        let far = (0..dof).max_by(|&i, &j| (b[i] - a[i]).abs().total_cmp(&(b[j] - a[j]).abs())).unwrap();
        prop_assume!((b[far] - a[far]).abs() > 0.1);
        let key = KeyPoints::new(vec![0.0, 1.0], &[a.clone(), b.clone()]).unwrap();
        let bounds = vec![JointBounds { velocity: 1.0, acceleration: 2.0, jerk: 10.0, ..JointBounds::UNLIMITED }; dof];
        let options = AllocationOptions { subdivisions: 2, rounds: 8, sweeps: 2, probes: 8 };
        for method in METHODS {
            let allocated = timing::allocate_grouped(&key, method, &EndConditions::default(), &names(dof), &bounds, options, &[0]).unwrap();
            let q = allocated.trajectory;
            for k in 0..=200 {
                let t = q.start() + q.duration() * f64::from(k) / 200.0;
                let s = (q.value(far, 0, t) - a[far]) / (b[far] - a[far]);
                for j in 0..dof {
                    let on_line = a[j] + s * (b[j] - a[j]);
                    prop_assert!((q.value(j, 0, t) - on_line).abs() < 1e-9, "{method:?}: joint {j} at {t} is off the segment");
                }
            }
        }
    }

    #[test]
    fn json_round_trip_is_exact(key in key_points()) {
        let q = fit(&key, Method::BSpline5, &EndConditions::default(), names(key.dof())).unwrap();
        let back = Trajectory::from_json(&q.to_json()).unwrap();
        prop_assert_eq!(back, q);
    }

    #[test]
    fn time_scaling_divides_each_derivative_by_the_matching_power(key in key_points(), k in 0.3f64..3.0) {
        let q = fit(&key, Method::BSpline, &EndConditions::default(), names(key.dof())).unwrap();
        let s = q.time_scaled(k);
        prop_assert!((s.duration() - k * q.duration()).abs() < 1e-12 * q.duration().max(1.0));
        let t = q.start() + 0.37 * q.duration();
        let ts = q.start() + k * (t - q.start());
        for order in 0..=3 {
            let expected = q.value(0, order, t) / k.powi(order as i32);
            prop_assert!((s.value(0, order, ts) - expected).abs() < 1e-9 * expected.abs().max(1.0));
        }
    }
}

#[test]
fn fewer_than_two_points_non_increasing_times_and_nan_are_refused() {
    assert!(
        KeyPoints::new(vec![0.0], &[vec![1.0]])
            .unwrap_err()
            .to_string()
            .contains("at least two")
    );
    let e = KeyPoints::new(vec![0.0, 1.0, 1.0], &[vec![1.0], vec![2.0], vec![3.0]]).unwrap_err();
    assert!(
        e.to_string()
            .contains("key time 2 (1) is not after the previous one (1)"),
        "{e}"
    );
    let e = KeyPoints::new(vec![0.0, 1.0], &[vec![1.0], vec![f64::NAN]]).unwrap_err();
    assert!(
        e.to_string()
            .contains("key point 1, joint 0 is not a finite number"),
        "{e}"
    );
    let e = KeyPoints::new(vec![0.0, 1.0], &[vec![1.0, 2.0], vec![3.0]]).unwrap_err();
    assert!(
        e.to_string()
            .contains("key point 1: 1 values where 2 are needed"),
        "{e}"
    );
}

#[test]
fn samples_become_straight_segments() {
    let q = Trajectory::from_samples(
        vec!["a".into()],
        &[0.0, 1.0, 3.0],
        &[vec![0.0], vec![2.0], vec![1.0]],
    )
    .unwrap();
    assert_eq!(q.degree(), 1);
    assert!((q.value(0, 0, 0.5) - 1.0).abs() < 1e-15);
    assert!((q.value(0, 0, 2.0) - 1.5).abs() < 1e-15);
    assert!((q.value(0, 1, 2.0) + 0.5).abs() < 1e-15);
    assert!((q.max_deviation(0, 0.0, 3.0) - 2.0).abs() < 1e-15);
}
