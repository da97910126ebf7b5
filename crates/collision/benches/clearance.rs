//! The certified check against the sampled check that gives the same guarantee (no point
//! moves more than 1 mm between samples): a four-second trajectory of the ABB IRB 2400
//! and of the FANUC M-20iA (the largest hulls of the shared arms; convex hulls of their
//! meshes, their SRDFs' disabled pairs) carrying a column, each in a cell of 20 obstacles
//! (boxes, cylinders, spheres and meshes) placed near its path; and the certified check
//! with the default bounded hulls against full hulls (every vertex of every hull), in the
//! same run. Without `../shared/robots` it runs on loader6 with primitive obstacles only.

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_collision::{CheckOptions, CollisionWorld, DisabledPair, Scene, read_disabled_pairs};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_trajectory::{EndConditions, KeyPoints, Method, Trajectory, fit};
use std::hint::black_box;
use std::time::Instant;

struct Setup {
    name: &'static str,
    urdf: std::path::PathBuf,
    srdf: Vec<DisabledPair>,
    column_link: &'static str,
    column_xyz: [f64; 3],
    meshes: Vec<std::path::PathBuf>,
    keys: Vec<Vec<f64>>,
}

fn setups() -> Vec<Setup> {
    let shared = loadplan_testkit::workspace_root().join("../shared/robots");
    if !shared.is_dir() {
        return vec![Setup {
            name: "loader6",
            urdf: loadplan_testkit::loader6_urdf(),
            srdf: Vec::new(),
            column_link: "gripper",
            column_xyz: [0.0, 0.0, 0.31],
            meshes: Vec::new(),
            keys: vec![
                vec![-1.2, 1.2, 1.6, 0.0, 0.6, 0.0],
                vec![-0.4, 1.0, 1.4, 0.8, 0.9, 1.0],
                vec![0.5, 1.3, 1.8, -0.6, 1.1, 0.4],
                vec![1.3, 1.1, 1.5, 0.3, 0.5, -0.8],
            ],
        }];
    }
    let keys = vec![
        vec![-1.2, 0.3, -0.2, 0.0, 0.6, 0.0],
        vec![-0.4, 0.6, -0.5, 0.8, 0.9, 1.0],
        vec![0.5, 0.2, 0.1, -0.6, 1.1, 0.4],
        vec![1.3, 0.5, -0.3, 0.3, 0.5, -0.8],
    ];
    [("abb_irb2400", "irb2400"), ("fanuc_m20ia", "m20ia")]
        .into_iter()
        .map(|(name, meshes)| {
            let dir = shared.join(name);
            Setup {
                name,
                urdf: dir.join(format!("{name}.urdf")),
                srdf: read_disabled_pairs(&dir.join(format!("{name}.srdf"))).unwrap(),
                column_link: "tool0",
                column_xyz: [0.0, 0.0, 0.3],
                meshes: ["link_3.stl", "link_5.stl", "base_link.stl"]
                    .iter()
                    .map(|m| dir.join("meshes").join(meshes).join("collision").join(m))
                    .collect(),
                keys: keys.clone(),
            }
        })
        .collect()
}

fn obstacle(
    i: usize,
    rng: &mut loadplan_testkit::TestRng,
    meshes: &[std::path::PathBuf],
) -> String {
    let (r, a, z) = (
        rng.range(0.6, 1.6),
        rng.range(-3.1, 3.1),
        rng.range(0.0, 1.8),
    );
    let place = format!(
        "xyz = [{}, {}, {z}]\nrpy = [0.0, 0.0, {a}]\n",
        r * a.cos(),
        r * a.sin()
    );
    let kind = if !meshes.is_empty() && i % 5 == 4 {
        3
    } else {
        i % 3
    };
    let shape = match kind {
        0 => format!(
            "type = \"box\"\nsize = [{}, {}, {}]\n",
            rng.range(0.05, 0.4),
            rng.range(0.05, 0.4),
            rng.range(0.05, 0.6)
        ),
        1 => format!(
            "type = \"cylinder\"\nradius = {}\nlength = {}\n",
            rng.range(0.03, 0.15),
            rng.range(0.2, 1.0)
        ),
        2 => format!("type = \"sphere\"\nradius = {}\n", rng.range(0.05, 0.2)),
        _ => format!(
            "type = \"mesh\"\nfile = \"{}\"\n",
            meshes[i % meshes.len()].display()
        ),
    };
    format!("[[obstacle]]\nname = \"o{i}\"\n{shape}{place}")
}

/// The trajectory through the setup's keys and a cell of 20 obstacles around it.
fn cell(s: &Setup, robot: &Robot, dir: &loadplan_testkit::TempDir) -> (Trajectory, Scene) {
    let names = robot
        .active_joint_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let key = KeyPoints::new(vec![0.0, 4.0 / 3.0, 8.0 / 3.0, 4.0], &s.keys).unwrap();
    let trajectory: Trajectory =
        fit(&key, Method::BSpline, &EndConditions::default(), names).unwrap();
    let column = format!(
        "[[attached]]\nname = \"column\"\nlink = \"{}\"\ntype = \"cylinder\"\nradius = 0.06\nlength = 0.5\nxyz = {:?}\ntouch_links = [\"link_6\"]\n",
        s.column_link, s.column_xyz
    );
    // Obstacles are proposed at random and kept when the motion stays 2 cm clear of them
    // (or as clear as the arm stays of itself, when that is less), until there are 20: a
    // cell the motion threads through.
    let clearance = |text: &str| {
        let scene = Scene::load(&dir.write("cell.toml", text)).unwrap();
        let world = CollisionWorld::new(robot, &scene, &s.srdf, None).unwrap();
        let mut ws = world.workspace();
        let report = world.check(&trajectory, &CheckOptions::default(), &mut ws);
        if report.clear {
            report.min_clearance
        } else {
            f64::NEG_INFINITY
        }
    };
    let needed = clearance(&column).min(0.02);
    let mut rng = loadplan_testkit::TestRng::new(7);
    let mut kept = String::new();
    let mut count = 0;
    let mut i = 0;
    while count < 20 {
        let candidate = obstacle(i, &mut rng, &s.meshes);
        i += 1;
        if clearance(&format!("{column}{kept}{candidate}")) >= needed {
            kept.push_str(&candidate);
            count += 1;
        }
        assert!(i < 2000, "could not place 20 obstacles");
    }
    let scene = Scene::load(&dir.write("cell.toml", format!("{column}{kept}"))).unwrap();
    (trajectory, scene)
}

fn bench(c: &mut Criterion) {
    for s in setups() {
        let robot = Robot::load(&s.urdf, &LoadOptions::default()).unwrap();
        let dir = loadplan_testkit::TempDir::new("bench-cell");
        let (trajectory, scene) = cell(&s, &robot, &dir);
        let world = CollisionWorld::new(&robot, &scene, &s.srdf, None).unwrap();
        let mut ws = world.workspace();
        let start = Instant::now();
        let certified = world.check(&trajectory, &CheckOptions::default(), &mut ws);
        let certified_time = start.elapsed();
        let step = 1e-3 / world.max_point_speed(&trajectory);
        let start = Instant::now();
        let sampled = world.check_sampled(&trajectory, step, &mut ws);
        let sampled_time = start.elapsed();
        // The same robot with every vertex of every hull (no bound): what each query
        // costs without bounding, and the clearance the dilation gives up.
        let full = Robot::load(
            &s.urdf,
            &LoadOptions {
                hull_vertices: usize::MAX,
                ..LoadOptions::default()
            },
        )
        .unwrap();
        let full_world = CollisionWorld::new(&full, &scene, &s.srdf, None).unwrap();
        let mut full_ws = full_world.workspace();
        let start = Instant::now();
        let exact = full_world.check(&trajectory, &CheckOptions::default(), &mut full_ws);
        let full_time = start.elapsed();
        // Convex pieces (`--mesh decomposed`): tighter bodies, more shape pairs.
        let pieces = Robot::load(
            &s.urdf,
            &LoadOptions {
                mesh_mode: loadplan_robot::MeshMode::Decomposed,
                ..LoadOptions::default()
            },
        )
        .unwrap();
        let pieces_world = CollisionWorld::new(&pieces, &scene, &s.srdf, None).unwrap();
        let mut pieces_ws = pieces_world.workspace();
        let start = Instant::now();
        let decomposed = pieces_world.check(&trajectory, &CheckOptions::default(), &mut pieces_ws);
        let pieces_time = start.elapsed();
        println!(
            "\n{}: {} checked pairs, 20 obstacles, 4 s trajectory\n  certified: clear {}, lower bound {:.4} m (measured {:.4} m), {} distance queries (+{} box bounds), {:.2} ms\n  sampled every {:.3} ms (1 mm point motion): clear {}, {} samples, {} distance queries (+{} box bounds), {:.2} ms\n  ratio: {:.1}x fewer distance queries, {:.1}x less time\n  full hulls: clear {}, lower bound {:.4} m, {} distance queries, {:.2} ms ({:.1}x the bounded hulls' time)\n",
            s.name,
            world.pair_count(),
            certified.clear,
            certified.min_clearance,
            certified.min_measured,
            certified.distance_queries,
            certified.bound_queries,
            certified_time.as_secs_f64() * 1e3,
            step * 1e3,
            sampled.clear,
            trajectory.sample_times(step).len(),
            sampled.distance_queries,
            sampled.bound_queries,
            sampled_time.as_secs_f64() * 1e3,
            sampled.distance_queries as f64 / certified.distance_queries as f64,
            sampled_time.as_secs_f64() / certified_time.as_secs_f64(),
            exact.clear,
            exact.min_clearance,
            exact.distance_queries,
            full_time.as_secs_f64() * 1e3,
            full_time.as_secs_f64() / certified_time.as_secs_f64()
        );
        println!(
            "  convex pieces: clear {}, lower bound {:.4} m, {} distance queries, {:.2} ms ({:.1}x the hulls' time)",
            decomposed.clear,
            decomposed.min_clearance,
            decomposed.distance_queries,
            pieces_time.as_secs_f64() * 1e3,
            pieces_time.as_secs_f64() / certified_time.as_secs_f64()
        );
        let mut group = c.benchmark_group(format!("check_4s/{}", s.name));
        group.sample_size(10);
        group.bench_function("certified", |b| {
            b.iter(|| black_box(world.check(&trajectory, &CheckOptions::default(), &mut ws)))
        });
        group.bench_function("certified_full_hulls", |b| {
            b.iter(|| {
                black_box(full_world.check(&trajectory, &CheckOptions::default(), &mut full_ws))
            })
        });
        group.bench_function("certified_decomposed", |b| {
            b.iter(|| {
                black_box(pieces_world.check(&trajectory, &CheckOptions::default(), &mut pieces_ws))
            })
        });
        group.bench_function("sampled_1mm", |b| {
            b.iter(|| black_box(world.check_sampled(&trajectory, step, &mut ws)))
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
