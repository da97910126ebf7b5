//! Fitting, sampling and exact limit checks of 10,000 key points of 6 joints.

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_trajectory::{EndConditions, JointBounds, KeyPoints, Method, ViaRule, fit, limits};
use std::hint::black_box;

fn key_points(n: usize) -> KeyPoints {
    let mut rng = loadplan_testkit::TestRng::new(1);
    let times: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
    let points: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..6).map(|_| rng.range(-2.0, 2.0)).collect())
        .collect();
    KeyPoints::new(times, &points).unwrap()
}

fn bench(c: &mut Criterion) {
    let key = key_points(10_000);
    let names: Vec<String> = (1..=6).map(|i| format!("j{i}")).collect();
    let bounds = vec![
        JointBounds {
            velocity: 2.0,
            acceleration: 4.0,
            jerk: 40.0,
            ..JointBounds::UNLIMITED
        };
        6
    ];
    let mut group = c.benchmark_group("10k_key_points_6_joints");
    group.sample_size(10);
    for method in [
        Method::BSpline,
        Method::BSpline5,
        Method::Quintic(ViaRule::MeanSlope),
    ] {
        let label = match method {
            Method::Quintic(_) => "quintic",
            m => m.name(),
        };
        group.bench_function(format!("fit/{label}"), |b| {
            b.iter(|| {
                black_box(fit(&key, method, &EndConditions::default(), names.clone()).unwrap())
            })
        });
        let q = fit(&key, method, &EndConditions::default(), names.clone()).unwrap();
        group.bench_function(format!("sample_4ms/{label}"), |b| {
            b.iter(|| {
                let mut state = q.state(q.start());
                for t in q.sample_times(0.004) {
                    q.state_into(t, &mut state);
                    black_box(&state);
                }
            })
        });
        group.bench_function(format!("exact_limit_check/{label}"), |b| {
            b.iter(|| black_box(limits::check(&q, &bounds, 0.0)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
