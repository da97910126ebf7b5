//! IK on 10,000 reachable poses per arm (forward kinematics of joint vectors within the
//! limits, fixed seed; one in ten hard: a singular wrist, exactly or within 1e-7 rad, or a
//! joint exactly at a limit): success rate (every returned solution verified by forward
//! kinematics), on the hard poses too, mean solutions per pose, median and
//! 99th-percentile time per pose, and the ratio to the `k` crate's solver in the same run.
//! The numeric search for every solution (`numeric-all`) runs on a tenth of the poses.
//! Arms: loader6, the shared arms, and the test chains of `loadplan_testkit::chains`
//! (7-axis, offset and tilted wrists, a Jaco-like spherical wrist). Then criterion timings
//! per solver.
//!
//! `LOADPLAN_IK_POSES` changes the number of poses (default 10000).

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_ik::numeric::NumericOptions;
use loadplan_ik::{IkSolver, Solutions, SolverKind, solver_for};
use loadplan_robot::{Isometry, LoadOptions, Robot};
use loadplan_testkit::chains::{self, PoseKind};
use std::hint::black_box;
use std::time::Instant;

/// Every arm: name, URDF, and the joints that are singular at 0. The test chains are
/// written into `dir`.
fn arms(dir: &loadplan_testkit::TempDir) -> Vec<(String, std::path::PathBuf, Vec<usize>)> {
    let mut arms = vec![(
        "loader6".to_string(),
        loadplan_testkit::loader6_urdf(),
        vec![4],
    )];
    let shared = loadplan_testkit::workspace_root().join("../shared/robots");
    if shared.is_dir() {
        arms.extend(
            loadplan_testkit::shared_robot_list(&shared)
                .into_iter()
                .map(|r| (r.name, r.urdf, vec![4])),
        );
    }
    for chain in chains::test_chains() {
        let urdf = dir.write(&format!("{}.urdf", chain.name), chain.urdf());
        arms.push((chain.name.to_string(), urdf, chain.singular_at_zero.clone()));
    }
    arms
}

fn poses(robot: &Robot, singular: &[usize], n: usize) -> Vec<(Isometry, PoseKind)> {
    let limits: Vec<(f64, f64)> = robot
        .active_joints()
        .map(|j| (j.limits.lower, j.limits.upper))
        .collect();
    let mut ws = robot.workspace();
    chains::ik_configurations(&limits, singular, n, 2024)
        .into_iter()
        .map(|(q, kind)| {
            robot.forward(&q, &mut ws);
            (robot.tip_pose(&ws), kind)
        })
        .collect()
}

struct Row {
    success: f64,
    /// Mean solutions per pose.
    solutions: f64,
    hard_solved: usize,
    hard: usize,
    median_us: f64,
    p99_us: f64,
}

fn measure(
    robot: &Robot,
    solver: &dyn IkSolver,
    targets: &[(Isometry, PoseKind)],
    tolerance: f64,
) -> Row {
    let mut found = Solutions::new(robot.dof());
    let mut ws = robot.workspace();
    let mut times = Vec::with_capacity(targets.len());
    let (mut ok, mut hard, mut hard_solved) = (0usize, 0usize, 0usize);
    let mut solutions = 0usize;
    for (target, kind) in targets {
        let start = Instant::now();
        solver.solve(target, None, &mut found);
        times.push(start.elapsed().as_secs_f64() * 1e6);
        let verified = found.iter().all(|s| {
            let (dp, dr) = loadplan_ik::pose_error(robot, &mut ws, s, target);
            dp <= tolerance && dr <= tolerance && robot.within_limits(s, 0.0)
        });
        let solved = !found.is_empty() && verified;
        solutions += found.len();
        ok += usize::from(solved);
        if *kind != PoseKind::Random {
            hard += 1;
            hard_solved += usize::from(solved);
        }
    }
    times.sort_by(f64::total_cmp);
    Row {
        success: ok as f64 / targets.len() as f64,
        solutions: solutions as f64 / targets.len() as f64,
        hard_solved,
        hard,
        median_us: times[times.len() / 2],
        p99_us: times[(times.len() * 99) / 100],
    }
}

fn summary(n: usize, dir: &loadplan_testkit::TempDir) {
    println!(
        "\nIK on {n} reachable poses per arm, one in ten hard (success: solutions returned and all verified by FK)"
    );
    println!(
        "{:<22} {:<11} {:>9} {:>11} {:>9} {:>11} {:>11} {:>13}",
        "arm", "solver", "success", "hard", "sol/pose", "median us", "p99 us", "k / solver"
    );
    for (name, urdf, singular) in arms(dir) {
        let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
        let targets = poses(&robot, &singular, n);
        let k = solver_for(&robot, SolverKind::K, Default::default()).unwrap();
        let k_row = measure(&robot, k.as_ref(), &targets, 1e-6);
        let mut rows = Vec::new();
        if let Ok(opw) = solver_for(&robot, SolverKind::Opw, Default::default()) {
            rows.push(("opw", measure(&robot, opw.as_ref(), &targets, 1e-9)));
        }
        if let Ok(ur) = solver_for(&robot, SolverKind::Ur, Default::default()) {
            rows.push(("ur", measure(&robot, ur.as_ref(), &targets, 1e-9)));
        }
        if let Ok(geo) = solver_for(&robot, SolverKind::Geo, Default::default()) {
            rows.push(("geo", measure(&robot, geo.as_ref(), &targets, 1e-9)));
        }
        let numeric = solver_for(&robot, SolverKind::Numeric, Default::default()).unwrap();
        rows.push(("numeric", measure(&robot, numeric.as_ref(), &targets, 1e-6)));
        // Every solution by the numeric search, on a tenth of the poses (it is slow).
        let all = NumericOptions {
            all: true,
            ..NumericOptions::default()
        };
        let numeric_all = solver_for(&robot, SolverKind::Numeric, all).unwrap();
        let some = &targets[..targets.len().div_ceil(10)];
        rows.push((
            "numeric-all",
            measure(&robot, numeric_all.as_ref(), some, 1e-6),
        ));
        rows.push(("k", k_row));
        let k_median = rows.last().unwrap().1.median_us;
        for (solver, r) in rows {
            println!(
                "{:<22} {:<11} {:>8.2}% {:>5}/{:<5} {:>9.2} {:>11.2} {:>11.2} {:>12.1}x",
                name,
                solver,
                100.0 * r.success,
                r.hard_solved,
                r.hard,
                r.solutions,
                r.median_us,
                r.p99_us,
                k_median / r.median_us
            );
        }
    }
    println!();
}

fn bench(c: &mut Criterion) {
    let n = std::env::var("LOADPLAN_IK_POSES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let dir = loadplan_testkit::TempDir::new("ik-bench");
    summary(n, &dir);
    for (name, urdf, singular) in arms(&dir) {
        let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
        let targets: Vec<Isometry> = poses(&robot, &singular, 256)
            .into_iter()
            .map(|(t, _)| t)
            .collect();
        let mut group = c.benchmark_group(format!("ik/{name}"));
        let mut kinds = vec![(SolverKind::Numeric, "numeric"), (SolverKind::K, "k")];
        for (kind, label) in [
            (SolverKind::Geo, "geo"),
            (SolverKind::Ur, "ur"),
            (SolverKind::Opw, "opw"),
        ] {
            if solver_for(&robot, kind, Default::default()).is_ok() {
                kinds.insert(0, (kind, label));
            }
        }
        for (kind, label) in kinds {
            let solver = solver_for(&robot, kind, Default::default()).unwrap();
            let mut found = Solutions::new(robot.dof());
            let mut i = 0;
            group.bench_function(label, |b| {
                b.iter(|| {
                    i = (i + 1) % targets.len();
                    solver.solve(black_box(&targets[i]), None, &mut found);
                    black_box(found.len())
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
