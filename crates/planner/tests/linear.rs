//! The certified deviation of a linear move against what a sampled Cartesian path hides.

use loadplan_ik::opw::{self, OpwSolver};
use loadplan_planner::linear::{self, Line, Tcp};
use loadplan_planner::task::LinearTolerance;
use loadplan_planner::track::track;
use loadplan_robot::nalgebra as na;
use loadplan_robot::{Isometry, Robot};
use loadplan_testkit as tk;
use loadplan_trajectory::{EndConditions, KeyPoints, Method, fit};

/// `T_base_tcp` by the closed-form OPW kinematics of loader6, the TCP `tool_z` along
/// tool0's z axis (independent of the model loadplan builds).
fn opw_tcp(q: &[f64], tool_z: f64) -> Isometry {
    let (p, r) = tk::opw_forward(&tk::loader6_opw(), &[q[0], q[1], q[2], q[3], q[4], q[5]]);
    let rotation = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_row_slice(&r.concat()));
    Isometry::from_parts(
        (na::Vector3::new(p[0], p[1], p[2]) + rotation * na::Vector3::z() * tool_z).into(),
        na::UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

#[test]
fn a_path_sampled_every_10_cm_passes_its_samples_strays_between_them_and_the_bound_says_so() {
    let robot = Robot::load(&tk::loader6_urdf(), &Default::default()).unwrap();
    let solver = OpwSolver::new(&robot, opw::detect(&robot).unwrap());
    let tool = Isometry::translation(0.0, 0.0, 0.56);
    // The example's lift: 0.525 m straight up from the rack slot, the column hanging down.
    let rotation = na::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.8727);
    let line = Line {
        from: Isometry::from_parts(na::Translation3::new(0.675, 0.804, 0.375), rotation),
        to: Isometry::from_parts(na::Translation3::new(0.675, 0.804, 0.9), rotation),
    };
    let start = [0.8727, 1.2, 1.9, 0.0, 0.0, 0.0];
    let mut found = loadplan_ik::Solutions::new(6);
    loadplan_ik::IkSolver::solve(
        &solver,
        &(line.from * tool.inverse()),
        Some(&start),
        &mut found,
    );
    let q0 = found.get(found.nearest(&start, None).unwrap()).to_vec();
    let path = track(&robot, &solver, &Isometry::identity(), &tool, &line, &q0).unwrap();
    // As a Cartesian path sampled every `eef_step` = 10 cm: IK at the samples, a joint
    // spline through them (0.25 s apart), nothing checked in between.
    let mut points = vec![q0.clone()];
    let mut samples = vec![0.0];
    for (s, q) in &path {
        let travelled = s * line.length();
        if travelled + 1e-9 >= 0.1 * samples.len() as f64 || *s == 1.0 {
            points.push(q.clone());
            samples.push(*s);
        }
    }
    let times: Vec<f64> = (0..points.len()).map(|i| 0.25 * i as f64).collect();
    let key = KeyPoints::new(times.clone(), &points).unwrap();
    let names = robot
        .active_joint_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let trajectory = fit(&key, Method::BSplineRest, &EndConditions::default(), names).unwrap();
    let (a, b) = (line.from.translation.vector, line.to.translation.vector);
    let off_line = |p: &na::Vector3<f64>| {
        let d = b - a;
        let s = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (p - (a + d * s)).norm()
    };
    let mut q = vec![0.0; 6];
    // Every sample is on the line (to IK's precision) ...
    for &t in &times {
        trajectory.position_into(t, &mut q);
        assert!(off_line(&opw_tcp(&q, 0.56).translation.vector) < 1e-9);
    }
    // ... but between them the TCP leaves the 1 mm tolerance (every 1 ms, by OPW).
    let end = times[times.len() - 1];
    let (mut worst, mut worst_t) = (0.0, 0.0);
    for i in 0..=(end * 1000.0) as usize {
        let t = i as f64 * 1e-3;
        trajectory.position_into(t, &mut q);
        let e = off_line(&opw_tcp(&q, 0.56).translation.vector);
        if e > worst {
            (worst, worst_t) = (e, t);
        }
    }
    let tolerance = LinearTolerance::default();
    assert!(worst > tolerance.position, "{worst} m");
    // The certificate refuses it, at or above the deviation there is, and says where.
    let mut tcp = Tcp::new(&robot, Isometry::identity(), tool);
    let c = linear::certify(&mut tcp, &trajectory, (0.0, end), &line, &tolerance);
    assert!(!c.within, "{c:?}");
    assert!(c.position.certified >= worst - 1e-12, "{c:?} vs {worst}");
    assert!(c.position.measured > tolerance.position, "{c:?}");
    let [t0, t1] = c.outside.unwrap();
    assert!(
        t0 <= end && t1 >= 0.0 && t1 > t0,
        "{t0} {t1} (worst at {worst_t})"
    );
    // Through every tracked step instead (5 mm apart), the same certificate proves it.
    let mut dense_points = vec![q0];
    dense_points.extend(path.iter().map(|(_, q)| q.clone()));
    let dense_times: Vec<f64> = (0..dense_points.len()).map(|i| 0.02 * i as f64).collect();
    let dense_end = dense_times[dense_times.len() - 1];
    let key = KeyPoints::new(dense_times, &dense_points).unwrap();
    let names = robot
        .active_joint_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let fine = fit(&key, Method::BSplineRest, &EndConditions::default(), names).unwrap();
    let c = linear::certify(&mut tcp, &fine, (0.0, dense_end), &line, &tolerance);
    assert!(c.within, "{c:?}");
    let mut worst_fine: f64 = 0.0;
    for i in 0..=(dense_end * 2000.0) as usize {
        fine.position_into(i as f64 * 5e-4, &mut q);
        worst_fine = worst_fine.max(off_line(&opw_tcp(&q, 0.56).translation.vector));
    }
    assert!(worst_fine <= c.position.certified, "{worst_fine} vs {c:?}");
    assert!(
        c.position.certified <= 2.0 * worst_fine.max(1e-5) + 1e-12,
        "{worst_fine} vs {c:?}"
    );
}
