//! The nearest of n joint-space points (6 joints, uniform in [-pi, pi]) by the search's
//! index ([`loadplan_planner::nearest::Nearest`]: a scan below 512 points, a k-d tree
//! from there) against a scan of every point, in the same run, for n from 100 to 50,000.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use loadplan_planner::nearest::{Nearest, scan};
use rand::{RngExt, SeedableRng};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
    let pi = std::f64::consts::PI;
    let mut point = || -> Vec<f64> { (0..6).map(|_| rng.random_range(-pi..=pi)).collect() };
    let queries: Vec<Vec<f64>> = (0..256).map(|_| point()).collect();
    let mut group = c.benchmark_group("nearest");
    for n in [100, 1_000, 10_000, 50_000] {
        let points: Vec<Vec<f64>> = (0..n).map(|_| point()).collect();
        let mut index = Nearest::new();
        for p in &points {
            index.push(p.clone());
        }
        let mut i = 0;
        group.bench_with_input(BenchmarkId::new("index", n), &n, |b, _| {
            b.iter(|| {
                i = (i + 1) % queries.len();
                black_box(index.nearest(black_box(&queries[i])))
            })
        });
        group.bench_with_input(BenchmarkId::new("scan", n), &n, |b, _| {
            b.iter(|| {
                i = (i + 1) % queries.len();
                black_box(scan(&points, black_box(&queries[i])))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
