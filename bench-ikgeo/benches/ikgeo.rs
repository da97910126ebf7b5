//! loadplan's solver by subproblems (`geo`) beside the `ik-geo` crate (0.1.2, the Rust
//! port of IK-Geo by Elias and Wen), on the same arms and the same reachable poses:
//! median time per pose, the distinct solution shapes each finds (solutions modulo a turn
//! per joint, within the joint limits, confirmed by loadplan's forward kinematics to
//! 1e-6 m and rad), and how often each misses the configuration a pose was made from.
//! `geo` is the whole solve (every solution within the limits, each confirmed by forward
//! kinematics); `geo-raw` the subproblems alone, as ik-geo's time is.
//!
//! Arms: loader6, the shared arms with a spherical wrist and two parallel axes (ik-geo's
//! `spherical_two_parallel`), the UR5 and UR10 (`three_parallel_two_intersecting`), the
//! Jaco-like chain, and the tilted-wrist chain (axes 5 and 6 meet: `two_intersecting`, a
//! 1-D search). ik-geo takes the arm as `h` (axis directions) and `p` (offsets between
//! points of neighbouring axes) at the zero configuration; they are read from loadplan's
//! model of each arm, with the meeting points chosen as ik-geo's families require. Its
//! solutions are in `(-pi, pi]`; loadplan's are every angle within the limits, so both
//! are compared as shapes; the two models' forward kinematics are checked equal first.
//! `cargo bench --manifest-path bench-ikgeo/Cargo.toml` (`LOADPLAN_IK_POSES`, default
//! 2000).

use ik_geo::nalgebra as ng;
use ik_geo::robot::IKSolver;
use loadplan_ik::geo::{self, GeoSolver};
use loadplan_ik::{IkSolver, Solutions, pose_error};
use loadplan_robot::{Isometry, LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir, chains};
use std::f64::consts::PI;
use std::time::Instant;

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// How ik-geo solves an arm.
#[derive(Clone, Copy)]
enum Family {
    SphericalTwoParallel,
    ThreeParallelTwoIntersecting,
    TwoIntersecting,
}

/// ik-geo's robot for loadplan's model of `robot`: its axes at zero, the points on them
/// where ik-geo's family wants them (the wrist centre for joints 4 to 6 of a spherical
/// wrist; the meeting point of axes 5 and 6), and the tip's turn at zero, which ik-geo's
/// kinematics lack (its targets are turned back by it).
fn ikgeo_robot(model: &geo::GeoModel, family: Family) -> (ik_geo::robot::Robot, ng::Matrix3<f64>) {
    let (o, z) = (&model.origin, &model.direction);
    let mut points: [[f64; 3]; 6] = std::array::from_fn(|i| [o[i].x, o[i].y, o[i].z]);
    let w = [model.wrist.x, model.wrist.y, model.wrist.z];
    match family {
        Family::SphericalTwoParallel => points[3..].fill(w),
        Family::ThreeParallelTwoIntersecting | Family::TwoIntersecting => points[4..].fill(w),
    }
    let v = |a: [f64; 3]| ng::Vector3::new(a[0], a[1], a[2]);
    let h = ng::Matrix3x6::from_columns(&std::array::from_fn::<_, 6, _>(|i| {
        ng::Vector3::new(z[i].x, z[i].y, z[i].z)
    }));
    let t = model.tip.translation.vector;
    let mut p = ng::Matrix3x6::zeros().insert_column(6, 0.0);
    p.set_column(0, &v(points[0]));
    for i in 1..6 {
        p.set_column(i, &(v(points[i]) - v(points[i - 1])));
    }
    p.set_column(6, &(ng::Vector3::new(t.x, t.y, t.z) - v(points[5])));
    let m = model.tip.rotation.to_rotation_matrix();
    let tip = ng::Matrix3::from_fn(|r, c| m[(r, c)]);
    let robot = match family {
        Family::SphericalTwoParallel => ik_geo::robot::spherical_two_parallel(h, p),
        Family::ThreeParallelTwoIntersecting => {
            ik_geo::robot::three_parallel_two_intersecting(h, p)
        }
        Family::TwoIntersecting => ik_geo::robot::two_intersecting(h, p),
    };
    (robot, tip)
}

/// The distinct shapes among `solutions` (each wrapped into `(-pi, pi]`), 1e-6 apart.
fn shapes<'a>(solutions: impl IntoIterator<Item = &'a [f64]>) -> Vec<[f64; 6]> {
    let mut out: Vec<[f64; 6]> = Vec::new();
    for s in solutions {
        let p: [f64; 6] = std::array::from_fn(|i| wrap(s[i]));
        if !out
            .iter()
            .any(|t| t.iter().zip(&p).all(|(a, b)| wrap(a - b).abs() < 1e-6))
        {
            out.push(p);
        }
    }
    out
}

fn main() {
    let n: usize = std::env::var("LOADPLAN_IK_POSES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let dir = TempDir::new("ikgeo-bench");
    let mut arms = vec![(
        "loader6".to_string(),
        tk::loader6_urdf(),
        Family::SphericalTwoParallel,
    )];
    if let Some(shared) = tk::shared_robots() {
        for r in tk::shared_robot_list(&shared) {
            let family = if r.name.starts_with("ur") {
                Family::ThreeParallelTwoIntersecting
            } else {
                Family::SphericalTwoParallel
            };
            arms.push((r.name, r.urdf, family));
        }
    }
    for (chain, family) in [
        (chains::jaco_spherical6(), Family::SphericalTwoParallel),
        (chains::tilted_wrist6(), Family::TwoIntersecting),
    ] {
        let urdf = dir.write(&format!("{}.urdf", chain.name), chain.urdf());
        arms.push((chain.name.to_string(), urdf, family));
    }
    println!("\n{n} reachable poses per arm (joint vectors within the limits, fixed seed)");
    println!(
        "{:<20} {:<8} {:>10} {:>10} {:>10} {:>8}",
        "arm", "solver", "median us", "shapes", "missed", "ratio"
    );
    for (name, urdf, family) in arms {
        let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
        let model = geo::detect(&robot).unwrap();
        let ours = GeoSolver::new(&robot, model);
        let (theirs, tip) = ikgeo_robot(&model, family);
        let limits: Vec<(f64, f64)> = robot
            .active_joints()
            .map(|j| (j.limits.lower, j.limits.upper))
            .collect();
        let mut ws = robot.workspace();
        let poses: Vec<(Vec<f64>, Isometry)> = chains::ik_configurations(&limits, &[], n, 2024)
            .into_iter()
            .map(|(q, _)| {
                robot.forward(&q, &mut ws);
                (q, robot.tip_pose(&ws))
            })
            .collect();
        // The two models must be one arm: forward kinematics agree on random configurations.
        let mut worst: f64 = 0.0;
        for (q, target) in poses.iter().take(100) {
            let (r, t) = theirs.fk(&std::array::from_fn(|i| q[i]));
            let m = target.rotation.to_rotation_matrix();
            let rotation = ng::Matrix3::from_fn(|r, c| m[(r, c)]) * tip.transpose();
            let v = target.translation.vector;
            worst = worst
                .max((t - ng::Vector3::new(v.x, v.y, v.z)).norm())
                .max((r - rotation).norm());
        }
        assert!(worst < 1e-9, "{name}: ik-geo's model differs by {worst:e}");
        let mut found = Solutions::new(6);
        let (mut ours_us, mut theirs_us, mut raw_us) = (Vec::new(), Vec::new(), Vec::new());
        let (mut ours_shapes, mut theirs_shapes) = (0usize, 0usize);
        let (mut ours_missed, mut theirs_missed) = (0usize, 0usize);
        let has = |shapes: &[[f64; 6]], q: &[f64]| {
            shapes
                .iter()
                .any(|s| s.iter().zip(q).all(|(a, b)| wrap(a - b).abs() < 1e-6))
        };
        for (q, target) in &poses {
            let start = Instant::now();
            ours.solve(target, None, &mut found);
            ours_us.push(start.elapsed().as_secs_f64() * 1e6);
            let start = Instant::now();
            let raw = geo::inverse(&model, target, &[0.0; 6]);
            raw_us.push(start.elapsed().as_secs_f64() * 1e6);
            std::hint::black_box(raw);
            let mine = shapes(found.iter());
            ours_shapes += mine.len();
            ours_missed += usize::from(!has(&mine, q));

            let m = target.rotation.to_rotation_matrix();
            let rotation = ng::Matrix3::from_fn(|r, c| m[(r, c)]) * tip.transpose();
            let t = target.translation.vector;
            let start = Instant::now();
            let solutions = theirs.ik(rotation, ng::Vector3::new(t.x, t.y, t.z));
            theirs_us.push(start.elapsed().as_secs_f64() * 1e6);
            let exact: Vec<[f64; 6]> = solutions
                .iter()
                .map(|(s, _)| std::array::from_fn(|i| s[i]))
                .filter(|s: &[f64; 6]| {
                    let (dp, dr) = pose_error(&robot, &mut ws, s, target);
                    dp <= 1e-6 && dr <= 1e-6
                })
                .collect();
            let within: Vec<&[f64]> = exact
                .iter()
                .filter(|s| {
                    // A turn within the limits, as loadplan lists them.
                    s.iter().zip(&limits).all(|(&a, &(lo, hi))| {
                        let k = ((lo - a) / (2.0 * PI)).ceil();
                        a + 2.0 * PI * k <= hi
                    })
                })
                .map(|s| s.as_slice())
                .collect();
            let theirs_found = shapes(within);
            theirs_shapes += theirs_found.len();
            theirs_missed += usize::from(!has(&theirs_found, q));
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (a, raw, b) = (
            median(&mut ours_us),
            median(&mut raw_us),
            median(&mut theirs_us),
        );
        println!(
            "{:<20} {:<8} {:>10.2} {:>10} {:>10} {:>7.2}x",
            name,
            "geo-raw",
            raw,
            "",
            "",
            raw / b
        );
        for (solver, us, shapes, missed) in [
            ("geo", a, ours_shapes, ours_missed),
            ("ik-geo", b, theirs_shapes, theirs_missed),
        ] {
            println!(
                "{:<20} {:<8} {:>10.2} {:>10.2} {:>10} {:>7.2}x",
                name,
                solver,
                us,
                shapes as f64 / n as f64,
                missed,
                us / b
            );
        }
    }
    println!();
}
