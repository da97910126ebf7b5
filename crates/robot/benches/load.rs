//! Loading robot models with their collision meshes: every shared arm, and a generated
//! gripper of two large meshes (66,000 triangles), with the default bounded hulls
//! (at most `DEFAULT_HULL_VERTICES` vertices, dilated to hold the mesh) against full
//! hulls, in the same run; and Universal Robots' xacro description (UR5) expanded and
//! loaded, against loading the reference expansion. The process-wide mesh cache is
//! cleared before every load, so each load reads and builds everything.

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_robot::geometry::clear_mesh_cache;
use loadplan_robot::{LoadOptions, Robot, ShapeSpec};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

/// A two-finger gripper: two tori of 33,000 triangles each.
fn gripper(dir: &loadplan_testkit::TempDir) -> PathBuf {
    dir.write(
        "finger_a.stl",
        loadplan_testkit::torus_stl(0.05, 0.012, 150, 110),
    );
    dir.write(
        "finger_b.stl",
        loadplan_testkit::torus_stl(0.04, 0.015, 110, 150),
    );
    dir.write(
        "gripper.urdf",
        r#"<robot name="gripper">
  <link name="palm"><collision><geometry><mesh filename="finger_a.stl"/></geometry></collision></link>
  <link name="finger"><collision><geometry><mesh filename="finger_b.stl"/></geometry></collision></link>
  <joint name="slide" type="prismatic"><parent link="palm"/><child link="finger"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.05" velocity="0.1" effort="0"/></joint>
</robot>"#,
    )
}

fn models(dir: &loadplan_testkit::TempDir) -> Vec<(String, PathBuf)> {
    let mut models = Vec::new();
    let shared = loadplan_testkit::workspace_root().join("../shared/robots");
    if shared.is_dir() {
        models.extend(
            loadplan_testkit::shared_robot_list(&shared)
                .into_iter()
                .map(|r| (r.name, r.urdf)),
        );
    }
    models.push(("gripper (66k triangles)".into(), gripper(dir)));
    models
}

fn options(hull_vertices: usize) -> LoadOptions {
    LoadOptions {
        hull_vertices,
        ..LoadOptions::default()
    }
}

/// Convex pieces (`--mesh decomposed`) instead of hulls.
fn decomposed() -> LoadOptions {
    LoadOptions {
        mesh_mode: loadplan_robot::MeshMode::Decomposed,
        ..LoadOptions::default()
    }
}

/// The fastest of `runs` loads, milliseconds, and the last robot.
fn time_load(urdf: &std::path::Path, o: &LoadOptions, runs: usize) -> (f64, Robot) {
    let mut best = f64::INFINITY;
    let mut robot = None;
    for _ in 0..runs {
        clear_mesh_cache();
        let start = Instant::now();
        let r = Robot::load(urdf, o).unwrap();
        best = best.min(start.elapsed().as_secs_f64() * 1e3);
        robot = Some(r);
    }
    (best, robot.unwrap())
}

fn summary(dir: &loadplan_testkit::TempDir) {
    let bound = loadplan_robot::hull::DEFAULT_HULL_VERTICES;
    println!(
        "\nLoad times (URDF + collision meshes as convex hulls, fastest of 5; as convex pieces, one load)"
    );
    println!(
        "{:<24} {:>7} {:>9} {:>11} {:>13} {:>12} {:>14} {:>15}",
        "model",
        "meshes",
        "triangles",
        "hull verts",
        "checked verts",
        "bounded ms",
        "full hulls ms",
        "decomposed ms"
    );
    for (name, urdf) in models(dir) {
        let (bounded_ms, robot) = time_load(&urdf, &options(bound), 5);
        let (full_ms, _) = time_load(&urdf, &options(usize::MAX), 5);
        let (pieces_ms, pieces) = time_load(&urdf, &decomposed(), 1);
        let (mut count, mut pieces_dilation) = (0, 0.0_f64);
        for g in pieces.links().iter().flat_map(|l| &l.collision) {
            if let Some(c) = g.shape.as_compound() {
                count += c.shapes().len();
                pieces_dilation = pieces_dilation.max(g.dilation);
            }
        }
        let (mut meshes, mut triangles, mut hull, mut checked, mut dilation) =
            (0, 0, 0, 0, 0.0_f64);
        for g in robot.links().iter().flat_map(|l| &l.collision) {
            if let ShapeSpec::Mesh {
                triangles: t,
                hull: Some(h),
                ..
            } = &g.spec
            {
                meshes += 1;
                triangles += t;
                hull += h.hull_vertices;
                checked += h.checked_vertices;
                dilation = dilation.max(g.dilation);
            }
        }
        println!(
            "{name:<24} {meshes:>7} {triangles:>9} {hull:>11} {checked:>13} {bounded_ms:>12.1} {full_ms:>14.1} {pieces_ms:>15.1}   largest dilation {:.2} mm; {count} pieces, largest dilation {:.2} mm",
            1e3 * dilation,
            1e3 * pieces_dilation
        );
    }
    println!();
}

fn bench(c: &mut Criterion) {
    let dir = loadplan_testkit::TempDir::new("bench-load");
    summary(&dir);
    let mut group = c.benchmark_group("load");
    group.sample_size(10);
    for (name, urdf) in models(&dir) {
        let o = options(loadplan_robot::hull::DEFAULT_HULL_VERTICES);
        group.bench_function(name.replace(' ', "_"), |b| {
            b.iter(|| {
                clear_mesh_cache();
                black_box(Robot::load(&urdf, &o).unwrap())
            })
        });
    }
    group.finish();
    let xacro = loadplan_testkit::workspace_root().join("../shared/xacro");
    if xacro.is_dir() {
        let file = xacro.join("ur_description/urdf/ur.urdf.xacro");
        let args = vec![
            ("ur_type".to_string(), "ur5".to_string()),
            ("name".to_string(), "ur5".to_string()),
        ];
        let o = LoadOptions {
            package_paths: vec![xacro.clone()],
            tip: Some("tool0".into()),
            xacro_args: args.clone(),
            ..LoadOptions::default()
        };
        let mut group = c.benchmark_group("xacro");
        group.sample_size(20);
        group.bench_function("expand_ur5", |b| {
            b.iter(|| {
                black_box(
                    loadplan_robot::xacro::expand(&file, &args, &o.package_paths)
                        .unwrap()
                        .urdf,
                )
            })
        });
        group.bench_function("expand_and_load_ur5", |b| {
            b.iter(|| {
                clear_mesh_cache();
                black_box(Robot::load(&file, &o).unwrap())
            })
        });
        let expansion = xacro.join("expected/ur5.urdf");
        group.bench_function("load_reference_expansion_ur5", |b| {
            b.iter(|| {
                clear_mesh_cache();
                black_box(Robot::load(&expansion, &o).unwrap())
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
