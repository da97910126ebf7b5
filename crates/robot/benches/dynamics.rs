//! Inverse dynamics (recursive Newton-Euler, gravity included) per call on six-axis arms,
//! with forward kinematics alone (which it includes) and the mass matrix (composite rigid
//! bodies) beside it; and the torques of a 4 s trajectory every 4 ms (1,001 states).

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_robot::{Dynamics, LoadOptions, Robot, nalgebra as na};
use std::hint::black_box;

fn states(robot: &Robot, n: usize) -> Vec<[Vec<f64>; 3]> {
    let mut rng = loadplan_testkit::TestRng::new(3);
    (0..n)
        .map(|_| {
            let q = robot
                .active_joints()
                .map(|j| rng.range(j.limits.lower.max(-3.0), j.limits.upper.min(3.0)))
                .collect();
            let qd = (0..robot.dof()).map(|_| rng.range(-2.0, 2.0)).collect();
            let qdd = (0..robot.dof()).map(|_| rng.range(-5.0, 5.0)).collect();
            [q, qd, qdd]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut urdfs = vec![("loader6", loadplan_testkit::loader6_urdf())];
    let shared = loadplan_testkit::workspace_root().join("../shared/robots/ur5/ur5.urdf");
    if shared.is_file() {
        urdfs.push(("ur5", shared));
    }
    let gravity = na::Vector3::new(0.0, 0.0, -9.81);
    for (name, urdf) in urdfs {
        let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
        let dynamics = Dynamics::new(&robot, &[]);
        let mut ws = dynamics.workspace();
        let mut fk = robot.workspace();
        let n = robot.dof();
        let mut tau = vec![0.0; n];
        let mut m = na::DMatrix::zeros(n, n);
        let all = states(&robot, 256);
        let mut group = c.benchmark_group(format!("dynamics/{name}"));
        let mut i = 0;
        group.bench_function("fk_only", |b| {
            b.iter(|| {
                i = (i + 1) % all.len();
                robot.forward(black_box(&all[i][0]), &mut fk);
            })
        });
        group.bench_function("rnea", |b| {
            b.iter(|| {
                i = (i + 1) % all.len();
                let [q, qd, qdd] = &all[i];
                dynamics.inverse_dynamics(black_box(q), qd, qdd, &gravity, &mut ws, &mut tau);
                black_box(tau[0])
            })
        });
        group.bench_function("crba", |b| {
            b.iter(|| {
                i = (i + 1) % all.len();
                dynamics.mass_matrix(black_box(&all[i][0]), &mut ws, &mut m);
                black_box(m[(0, 0)])
            })
        });
        // A 4 s motion, q_j(t) = q0_j + 0.5 sin(w_j t), every 4 ms.
        let q0 = all[0][0].clone();
        group.bench_function("trajectory_4s_at_4ms", |b| {
            b.iter(|| {
                let mut sum = 0.0;
                let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                for k in 0..=1000 {
                    let t = 0.004 * k as f64;
                    for j in 0..n {
                        let w = 0.8 + 0.2 * j as f64;
                        q[j] = q0[j] + 0.5 * (w * t).sin();
                        qd[j] = 0.5 * w * (w * t).cos();
                        qdd[j] = -0.5 * w * w * (w * t).sin();
                    }
                    dynamics.inverse_dynamics(&q, &qd, &qdd, &gravity, &mut ws, &mut tau);
                    sum += tau[1];
                }
                black_box(sum)
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
