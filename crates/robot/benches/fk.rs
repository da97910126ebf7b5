//! Forward kinematics: loadplan's workspace FK against the `k` crate's, on the same arm
//! and the same joint vectors, in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_robot::{LoadOptions, Robot};
use std::hint::black_box;

fn configurations(robot: &Robot, n: usize) -> Vec<Vec<f64>> {
    let mut rng = loadplan_testkit::TestRng::new(5);
    (0..n)
        .map(|_| {
            robot
                .active_joints()
                .map(|j| rng.range(j.limits.lower.max(-3.0), j.limits.upper.min(3.0)))
                .collect()
        })
        .collect()
}

fn bench_fk(c: &mut Criterion) {
    let mut urdfs = vec![("loader6", loadplan_testkit::loader6_urdf())];
    let shared = loadplan_testkit::workspace_root()
        .join("../shared/robots/abb_irb6640_185_280/abb_irb6640_185_280.urdf");
    if shared.is_file() {
        urdfs.push(("irb6640", shared));
    }
    for (name, urdf) in urdfs {
        let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
        let qs = configurations(&robot, 256);
        let mut group = c.benchmark_group(format!("fk_all_links/{name}"));
        let mut ws = robot.workspace();
        let mut i = 0;
        group.bench_function("loadplan", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                robot.forward(black_box(&qs[i]), &mut ws);
                black_box(ws.link_pose(robot.chain().tip));
            })
        });
        // The tip alone, as IK and the Python package's fk and fk_many compute it.
        let mut chain_ws = robot.chain_workspace();
        group.bench_function("loadplan_chain_tip", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                robot.chain_forward(black_box(&qs[i]), &mut chain_ws);
                black_box(chain_ws.tip_translation());
            })
        });
        // The batch form, per configuration (256 in a batch).
        let flat = qs.concat();
        let mut tips = vec![0.0; 16 * qs.len()];
        group.throughput(criterion::Throughput::Elements(qs.len() as u64));
        group.bench_function("loadplan_chain_tips_batch", |b| {
            b.iter(|| robot.chain_tips(black_box(&flat), &mut tips))
        });
        group.throughput(criterion::Throughput::Elements(1));
        let chain = k::Chain::<f64>::from_urdf_file(&urdf).unwrap();
        let movable: Vec<_> = robot
            .active_joint_names()
            .iter()
            .map(|n| chain.find(n).unwrap().clone())
            .collect();
        group.bench_function("k", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                for (node, &value) in movable.iter().zip(&qs[i]) {
                    node.set_joint_position(black_box(value)).unwrap();
                }
                black_box(chain.update_transforms());
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);
