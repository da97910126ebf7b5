//! Interpolation against independent formulations and published figures.

use loadplan_trajectory::{
    BSpline, EndConditions, JointBounds, KeyPoints, Method, ViaRule, fit, limits, metrics, timing,
};

fn key(times: &[f64], values: &[f64]) -> KeyPoints {
    KeyPoints::new(
        times.to_vec(),
        &values.iter().map(|&v| vec![v]).collect::<Vec<_>>(),
    )
    .unwrap()
}

/// The second derivatives M_i at the knots of the clamped cubic spline (the classic
/// "moments" formulation: a tridiagonal system, by the Thomas algorithm).
fn moments(t: &[f64], y: &[f64], v0: f64, vn: f64) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let (mut a, mut b, mut c, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = 6.0 * ((y[1] - y[0]) / h[0] - v0);
    for i in 1..n - 1 {
        a[i] = h[i - 1];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i];
        d[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    a[n - 1] = h[n - 2];
    b[n - 1] = 2.0 * h[n - 2];
    d[n - 1] = 6.0 * (vn - (y[n - 1] - y[n - 2]) / h[n - 2]);
    for i in 1..n {
        let m = a[i] / b[i - 1];
        b[i] -= m * c[i - 1];
        d[i] -= m * d[i - 1];
    }
    let mut moments = vec![0.0; n];
    moments[n - 1] = d[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        moments[i] = (d[i] - c[i] * moments[i + 1]) / b[i];
    }
    moments
}

/// The clamped cubic spline through `y` at `t` with end slopes `v0`, `vn`, by the moments
/// formulation: the closed form on each interval. Returns a function of t.
fn moments_spline(t: &[f64], y: &[f64], v0: f64, vn: f64) -> impl Fn(f64) -> f64 {
    let moments = moments(t, y, v0, vn);
    let (t, y) = (t.to_vec(), y.to_vec());
    move |x: f64| {
        let i = (0..t.len() - 1).rfind(|&i| t[i] <= x).unwrap_or(0);
        let h = t[i + 1] - t[i];
        let (l, r) = (t[i + 1] - x, x - t[i]);
        moments[i] * l.powi(3) / (6.0 * h)
            + moments[i + 1] * r.powi(3) / (6.0 * h)
            + (y[i] / h - moments[i] * h / 6.0) * l
            + (y[i + 1] / h - moments[i + 1] * h / 6.0) * r
    }
}

#[test]
fn cubic_bspline_equals_the_clamped_spline_of_the_moments_formulation() {
    let values = [0.3, -1.2, 0.8, 2.0, 1.1, -0.4];
    for times in [
        [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
        [0.0, 0.7, 1.9, 2.4, 4.0, 5.5],
    ] {
        for (v0, vn) in [(0.0, 0.0), (0.5, -1.5)] {
            let ends = EndConditions {
                start_velocity: Some(vec![v0]),
                end_velocity: Some(vec![vn]),
                ..EndConditions::default()
            };
            let q = fit(
                &key(&times, &values),
                Method::BSpline,
                &ends,
                vec!["a".into()],
            )
            .unwrap();
            let reference = moments_spline(&times, &values, v0, vn);
            for k in 0..=500 {
                let t = times[5] * f64::from(k) / 500.0;
                assert!((q.value(0, 0, t) - reference(t)).abs() < 1e-12, "t = {t}");
            }
        }
    }
}

#[test]
fn the_cubic_bspline_at_rest_is_the_clamped_spline_with_zero_end_accelerations() {
    // The reference: the clamped cubic spline (moments formulation) through the key
    // points and two more knots, at the middle of the first and last segments (the thirds
    // of a single one), whose two values are those that make both end accelerations 0.
    for (times, values) in [
        (
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            vec![0.3, -1.2, 0.8, 2.0, 1.1, -0.4],
        ),
        (
            vec![0.0, 0.7, 1.9, 2.4, 4.0],
            vec![0.0, 1.5, 1.0, -0.5, 0.2],
        ),
        (vec![0.0, 1.3], vec![0.4, -0.9]),
    ] {
        let n = times.len();
        let mut knots = times.clone();
        let (first, last) = if n == 2 {
            knots.insert(1, 1.3 / 3.0);
            knots.insert(2, 2.6 / 3.0);
            (1, 2)
        } else {
            knots.insert(1, 0.5 * (times[0] + times[1]));
            knots.insert(n, 0.5 * (times[n - 2] + times[n - 1]));
            (1, n)
        };
        let with = |e: [f64; 2]| {
            let mut y = values.clone();
            y.insert(first, e[0]);
            y.insert(last, e[1]);
            y
        };
        let end_moments = |e: [f64; 2]| {
            let m = moments(&knots, &with(e), 0.0, 0.0);
            [m[0], m[m.len() - 1]]
        };
        let base = end_moments([0.0, 0.0]);
        let (c1, c2) = (end_moments([1.0, 0.0]), end_moments([0.0, 1.0]));
        let a = [
            [c1[0] - base[0], c2[0] - base[0]],
            [c1[1] - base[1], c2[1] - base[1]],
        ];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let e = [
            (-base[0] * a[1][1] + base[1] * a[0][1]) / det,
            (-base[1] * a[0][0] + base[0] * a[1][0]) / det,
        ];
        let y = with(e);
        let reference = moments_spline(&knots, &y, 0.0, 0.0);
        let q = fit(
            &key(&times, &values),
            Method::BSplineRest,
            &EndConditions::default(),
            vec!["a".into()],
        )
        .unwrap();
        let end = times[n - 1];
        for k in 0..=500 {
            let t = end * f64::from(k) / 500.0;
            assert!((q.value(0, 0, t) - reference(t)).abs() < 1e-11, "t = {t}");
        }
        for t in [0.0, end] {
            assert!(q.value(0, 1, t).abs() < 1e-12 && q.value(0, 2, t).abs() < 1e-10);
        }
        // C2 at every break, the added knots included.
        let jumps = &metrics::measure(&q, None).joints[0].max_jump;
        assert!(
            jumps.acceleration < 1e-9 && jumps.velocity < 1e-12,
            "{jumps:?}"
        );
    }
}

/// Dense Gaussian elimination with partial pivoting (the test's own solver).
fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        let pivot_row = a[k].clone();
        for i in k + 1..n {
            let f = a[i][k] / pivot_row[k];
            for (x, p) in a[i][k..].iter_mut().zip(&pivot_row[k..]) {
                *x -= f * p;
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        x[k] = (b[k] - (k + 1..n).map(|j| a[k][j] * x[j]).sum::<f64>()) / a[k][k];
    }
    x
}

#[test]
fn equal_spacing_gives_the_control_points_of_the_papers_banded_system() {
    // Table 1, theta3 and theta5, at t = 0..4 s.
    for values in [
        [2.114, 2.669, 2.583, 2.259, 1.779],
        [0.691, 1.707, 0.768, 2.070, 1.571],
    ] {
        let n = values.len();
        // The paper's system, literally: (1/6) [-3 0 3 ...; 1 4 1 ...; ...; ... -3 0 3].
        let mut a = vec![vec![0.0; n + 2]; n + 2];
        a[0][0] = -3.0 / 6.0;
        a[0][2] = 3.0 / 6.0;
        for i in 0..n {
            a[i + 1][i] = 1.0 / 6.0;
            a[i + 1][i + 1] = 4.0 / 6.0;
            a[i + 1][i + 2] = 1.0 / 6.0;
        }
        a[n + 1][n - 1] = -3.0 / 6.0;
        a[n + 1][n + 1] = 3.0 / 6.0;
        let mut b = vec![0.0; n + 2];
        b[1..=n].copy_from_slice(&values);
        let expected = dense_solve(a, b);
        let spline = BSpline::interpolate(
            &key(&[0.0, 1.0, 2.0, 3.0, 4.0], &values),
            3,
            &EndConditions::default(),
        )
        .unwrap();
        assert_eq!(spline.control_point_count(), n + 2);
        for (i, e) in expected.iter().enumerate() {
            assert!(
                (spline.control_point(i)[0] - e).abs() < 1e-13,
                "p_{i}: {} vs {e}",
                spline.control_point(i)[0]
            );
        }
    }
}

#[test]
fn degree5_bspline_is_the_c4_quintic_spline_at_rest_at_both_ends() {
    // The C4 quintic spline with zero end velocity and acceleration is unique; these
    // properties characterise it independently of how it was computed.
    let times = [0.0, 0.7, 1.9, 2.4, 4.0, 5.5];
    let values = [0.3, -1.2, 0.8, 2.0, 1.1, -0.4];
    let q = fit(
        &key(&times, &values),
        Method::BSpline5,
        &EndConditions::default(),
        vec!["a".into()],
    )
    .unwrap();
    let m = metrics::measure(&q, Some(&key(&times, &values)));
    let j = &m.joints[0];
    assert!(j.key_point_error < 1e-13);
    assert!(
        j.max_jump.position < 1e-13
            && j.max_jump.velocity < 1e-12
            && j.max_jump.acceleration < 1e-11
    );
    assert!(
        j.max_jump.jerk < 1e-10,
        "jerk continuous: {}",
        j.max_jump.jerk
    );
    for i in 1..times.len() - 1 {
        let snap = |piece: usize, tau: f64| {
            q.piece(piece, 0)
                .derivative()
                .derivative()
                .derivative()
                .derivative()
                .eval(tau)
        };
        assert!(
            (snap(i - 1, times[i] - times[i - 1]) - snap(i, 0.0)).abs() < 1e-9,
            "snap continuous at {i}"
        );
    }
    for t in [0.0, 5.5] {
        assert!(q.value(0, 1, t).abs() < 1e-12 && q.value(0, 2, t).abs() < 1e-12);
    }
    // The quintic segments with the "spline" via rule are the same curve.
    let s = fit(
        &key(&times, &values),
        Method::Quintic(ViaRule::Spline),
        &EndConditions::default(),
        vec!["a".into()],
    )
    .unwrap();
    for k in 0..=100 {
        let t = 5.5 * f64::from(k) / 100.0;
        assert!((s.value(0, 0, t) - q.value(0, 0, t)).abs() < 1e-12);
    }
}

fn table1() -> KeyPoints {
    let rows = [
        [0.880, 0.995, 2.114, 0.000, 0.691, 1.571],
        [1.435, 1.334, 2.669, 1.119, 1.707, 1.571],
        [2.374, 2.244, 2.583, 1.335, 0.768, 0.000],
        [2.642, 1.931, 2.259, 0.339, 2.070, 0.000],
        [2.867, 1.390, 1.779, 1.182, 1.571, 0.275],
    ];
    KeyPoints::new(vec![0.0, 1.0, 2.0, 3.0, 4.0], &rows.map(|r| r.to_vec())).unwrap()
}

fn names() -> Vec<String> {
    (1..=6).map(|i| format!("theta{i}")).collect()
}

fn two_and_four() -> Vec<JointBounds> {
    vec![
        JointBounds {
            velocity: 2.0,
            acceleration: 4.0,
            ..JointBounds::UNLIMITED
        };
        6
    ]
}

#[test]
fn table1_uniform_scaling_and_the_optimum_match_the_published_figures() {
    // The figures: uniform scaling of Table 1's cubic B-spline at 2 rad/s and
    // 4 rad/s^2 takes 4.97 s, 1.26 x the 3.96 s optimum.
    let q = fit(
        &table1(),
        Method::BSpline,
        &EndConditions::default(),
        names(),
    )
    .unwrap();
    let (scaled, _) = timing::uniform_scale(&q, &two_and_four());
    assert!(
        (scaled.duration() - 4.97).abs() < 0.005,
        "{}",
        scaled.duration()
    );
    let report = limits::check(&scaled, &two_and_four(), 1e-12);
    assert!(report.within);
    let optimum = timing::optimal_duration(&scaled, &two_and_four(), 8000);
    assert!((optimum - 3.96).abs() < 0.015, "{optimum}");
    assert!((scaled.duration() / optimum - 1.26).abs() < 0.01);
}

#[test]
fn a_group_of_segments_is_timed_by_a_smooth_profile() {
    // Dense points along one path (13 points, 12 segments), timed as one group: every
    // duration changes by exp of a piecewise linear function of the time along the group
    // with GROUP_NODES nodes, so within a node interval the log ratios are collinear.
    let n = 12;
    let given: Vec<f64> = (0..=n).map(|i| i as f64 * 0.25).collect();
    let rows: Vec<Vec<f64>> = given
        .iter()
        .map(|&t| (0..6).map(|j| (t + j as f64).sin()).collect())
        .collect();
    let key = KeyPoints::new(given.clone(), &rows).unwrap();
    let ends = EndConditions::default();
    let a = timing::allocate_grouped(
        &key,
        Method::BSpline,
        &ends,
        &names(),
        &two_and_four(),
        Default::default(),
        &vec![0; n],
    )
    .unwrap();
    let (uniform, _) = timing::uniform_scale(
        &fit(&key, Method::BSpline, &ends, names()).unwrap(),
        &two_and_four(),
    );
    assert!(a.trajectory.duration() < uniform.duration());
    assert!(limits::check(&a.trajectory, &two_and_four(), 1e-9).within);
    for (i, &t) in a.key_times.iter().enumerate() {
        for j in 0..6 {
            assert!((a.trajectory.value(j, 0, t) - key.point(i)[j]).abs() < 1e-9);
        }
    }
    // (x, log ratio) per segment: x the given middle in node units.
    let nodes = timing::GROUP_NODES as f64;
    let points: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let x = (0.5 * (given[i] + given[i + 1]) / given[n]) * (nodes - 1.0);
            let ratio = (a.key_times[i + 1] - a.key_times[i]) / (given[i + 1] - given[i]);
            (x, ratio.ln())
        })
        .collect();
    let mut checked = 0;
    for w in points.windows(3) {
        if w[0].0.floor() == w[2].0.floor() {
            let slope = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
            let predicted = w[1].1 + slope * (w[2].0 - w[1].0);
            assert!((predicted - w[2].1).abs() < 1e-9, "{points:?}");
            checked += 1;
        }
    }
    assert!(checked >= 3, "{checked}");
    // Not all equal: the profile did change the shape (the ends start and stop).
    let spread = points.iter().map(|p| p.1).fold(f64::MIN, f64::max)
        - points.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert!(spread > 0.05, "{points:?}");
}

#[test]
fn a_search_that_finds_nothing_better_ends_early_with_the_same_result() {
    // One rest-to-rest move of every joint by the same amount, split into two parts: by
    // symmetry both parts need the same time scale, so no round of rescaling moves
    // anything, and a sweep of coordinate descent that finds nothing would be repeated
    // exactly by the next. The search is then the first fit and one sweep, and gives
    // what a search of one sweep gives.
    let key = KeyPoints::new(vec![0.0, 1.0], &[vec![0.0; 6], vec![1.0; 6]]).unwrap();
    let options = timing::AllocationOptions {
        subdivisions: 2,
        rounds: 8,
        sweeps: 2,
        probes: 8,
    };
    let allocate = |options| {
        timing::allocate(
            &key,
            Method::BSplineRest,
            &EndConditions::default(),
            &names(),
            &two_and_four(),
            options,
        )
        .unwrap()
    };
    let a = allocate(options);
    assert_eq!(a.evaluations, 1 + options.probes * options.subdivisions);
    let once = allocate(timing::AllocationOptions {
        sweeps: 1,
        ..options
    });
    assert_eq!(a.trajectory, once.trajectory);
    assert_eq!(a.key_times, once.key_times);
    assert!(limits::check(&a.trajectory, &two_and_four(), 1e-9).within);
}

#[test]
fn allocated_durations_come_within_ten_percent_of_the_optimum_of_their_own_path() {
    for method in [Method::BSpline, Method::BSplineRest, Method::BSpline5] {
        let a = timing::allocate(
            &table1(),
            method,
            &EndConditions::default(),
            &names(),
            &two_and_four(),
            Default::default(),
        )
        .unwrap();
        assert!(limits::check(&a.trajectory, &two_and_four(), 1e-9).within);
        let optimum = timing::optimal_duration(&a.trajectory, &two_and_four(), 8000);
        let ratio = a.trajectory.duration() / optimum;
        assert!(
            ratio < 1.10,
            "{method:?}: {} s is {ratio} x the optimum {optimum} s",
            a.trajectory.duration()
        );
        let (uniform, _) = timing::uniform_scale(
            &fit(&table1(), method, &EndConditions::default(), names()).unwrap(),
            &two_and_four(),
        );
        assert!(a.trajectory.duration() < uniform.duration());
        // Every key point is still passed, at the allocated key times.
        for (i, &t) in a.key_times.iter().enumerate() {
            for j in 0..6 {
                assert!((a.trajectory.value(j, 0, t) - table1().point(i)[j]).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn optimal_duration_of_a_straight_move_is_bang_coast_bang() {
    // One joint from 0 to 3 rad at 1 rad/s and 2 rad/s^2: accelerate 0.5 s, cruise
    // 2.5 s, decelerate 0.5 s: 3.5 s. A shorter move (0.2 rad) never reaches full speed:
    // 2 sqrt(0.2 / 2) = 0.632 s.
    for (distance, expected) in [(3.0, 3.5), (0.2, 2.0 * (0.2_f64 / 2.0).sqrt())] {
        let q = loadplan_trajectory::Trajectory::from_samples(
            vec!["a".into()],
            &[0.0, 1.0],
            &[vec![0.0], vec![distance]],
        )
        .unwrap();
        let bounds = [JointBounds {
            velocity: 1.0,
            acceleration: 2.0,
            ..JointBounds::UNLIMITED
        }];
        let t = timing::optimal_duration(&q, &bounds, 20000);
        assert!((t - expected).abs() < 2e-3 * expected, "{t} vs {expected}");
    }
}
