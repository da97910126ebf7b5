//! Dynamics against independent values: a two-link arm worked by hand (the textbook
//! closed form), the mass matrix of composite rigid bodies against differences of
//! Newton-Euler torques, gravity torques against the gradient of the potential energy,
//! and the power balance `q'^T tau = d(E_kinetic + E_potential)/dt`
//! along trajectories, on loader6, the shared arms with inertials and test chains.

use loadplan_robot::nalgebra as na;
use loadplan_robot::{Dynamics, Inertial, LoadOptions, Robot};
use loadplan_testkit::{self as tk, TempDir, TestRng};

use loadplan_testkit::two_link::{self, G, I2, LC2, M2};

fn gravity() -> na::Vector3<f64> {
    na::Vector3::new(0.0, 0.0, -G)
}

fn load_text(dir: &TempDir, name: &str, text: &str) -> Robot {
    Robot::load(&dir.write(name, text), &LoadOptions::default()).unwrap()
}

#[test]
fn the_two_link_arm_has_the_textbook_torques() {
    let dir = TempDir::new("two-link");
    let robot = load_text(&dir, "two_link.urdf", &two_link::urdf());
    let dynamics = Dynamics::new(&robot, &[]);
    let mut ws = dynamics.workspace();
    let mut rng = TestRng::new(4);
    let mut tau = [0.0; 2];
    for _ in 0..100 {
        let mut draw = |a: f64| [rng.range(-a, a), rng.range(-a, a)];
        let (q, qd, qdd) = (draw(3.0), draw(2.0), draw(5.0));
        dynamics.inverse_dynamics(&q, &qd, &qdd, &gravity(), &mut ws, &mut tau);
        let expected = two_link::torques(q, qd, qdd);
        for k in 0..2 {
            assert!(
                (tau[k] - expected[k]).abs() < 1e-9 * (1.0 + expected[k].abs()),
                "joint {k}: {} against {}",
                tau[k],
                expected[k]
            );
        }
    }
}

/// Robots with mass: loader6, the shared arms that have `<inertial>`, the test chains, a
/// chain with a mimic joint, and one with a prismatic joint and a held one.
fn robots(dir: &TempDir) -> Vec<Robot> {
    let mut robots = vec![Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap()];
    if let Some(shared) = tk::shared_robots() {
        for name in ["ur5", "ur10", "staubli_rx160", "kuka_kr210l150"] {
            let urdf = shared.join(name).join(format!("{name}.urdf"));
            robots.push(Robot::load(&urdf, &LoadOptions::default()).unwrap());
        }
    }
    for chain in tk::chains::test_chains() {
        robots.push(load_text(
            dir,
            &format!("{}.urdf", chain.name),
            &chain.urdf(),
        ));
    }
    // The two-link arm with a third link that turns with the elbow, by mimic.
    let mimic = two_link::urdf().replace(
        "</robot>",
        r#"<link name="hand"><inertial><origin xyz="0.1 0.02 0"/><mass value="2.5"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial></link>
  <joint name="twist" type="revolute"><parent link="fore"/><child link="hand"/>
    <origin xyz="0.7 0 0" rpy="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" velocity="2" effort="0"/><mimic joint="elbow" multiplier="-1.5" offset="0.2"/></joint>
</robot>"#,
    );
    robots.push(load_text(dir, "mimic.urdf", &mimic));
    // The two-link arm with a slanted slide at the end of its forearm, and a clamp on its
    // upper arm on a joint off the chain, held at its lower limit (0.4).
    let slide = two_link::urdf().replace(
        "</robot>",
        r#"<link name="clamp"><inertial><origin xyz="0.1 0.05 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <joint name="clamp" type="revolute"><parent link="upper"/><child link="clamp"/>
    <origin xyz="0.3 0.1 0"/><axis xyz="0 0 1"/>
    <limit lower="0.4" upper="1" velocity="1" effort="10"/></joint>
  <link name="slider"><inertial><origin xyz="0.05 0.01 -0.02" rpy="0.1 0.2 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0.002" ixz="0" iyy="0.015" iyz="0.001" izz="0.02"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="slider"/>
    <origin xyz="0.5 0 0.1" rpy="0.2 -0.4 0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.3" upper="0.3" velocity="1" effort="100"/></joint>
</robot>"#,
    );
    let options = LoadOptions {
        tip: Some("slider".into()),
        ..LoadOptions::default()
    };
    let slide = Robot::load(&dir.write("slide.urdf", &slide), &options).unwrap();
    assert_eq!(slide.dof(), 3, "the slide is in the chain");
    robots.push(slide);
    robots
}

fn random_state(robot: &Robot, rng: &mut TestRng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = robot
        .active_joints()
        .map(|j| rng.range(j.limits.lower.max(-3.0), j.limits.upper.min(3.0)))
        .collect();
    let qd = (0..robot.dof()).map(|_| rng.range(-2.0, 2.0)).collect();
    let qdd = (0..robot.dof()).map(|_| rng.range(-5.0, 5.0)).collect();
    (q, qd, qdd)
}

#[test]
fn the_mass_matrix_of_composite_bodies_agrees_with_newton_euler() {
    let dir = TempDir::new("crba");
    let mut rng = TestRng::new(12);
    for robot in robots(&dir) {
        let dynamics = Dynamics::new(&robot, &[]);
        assert!(dynamics.has_mass(), "{}", robot.name());
        let mut ws = dynamics.workspace();
        let n = robot.dof();
        let mut m = na::DMatrix::zeros(n, n);
        let (mut tau, mut bias) = (vec![0.0; n], vec![0.0; n]);
        let zeros = vec![0.0; n];
        for _ in 0..20 {
            let (q, _, qdd) = random_state(&robot, &mut rng);
            dynamics.mass_matrix(&q, &mut ws, &mut m);
            assert!(
                (&m - m.transpose()).amax() < 1e-12,
                "{}: not symmetric",
                robot.name()
            );
            dynamics.inverse_dynamics(&q, &zeros, &qdd, &gravity(), &mut ws, &mut tau);
            dynamics.gravity_torques(&q, &gravity(), &mut ws, &mut bias);
            let mqdd = &m * na::DVector::from_column_slice(&qdd);
            for k in 0..n {
                let d = tau[k] - bias[k];
                assert!(
                    (mqdd[k] - d).abs() < 1e-9 * (1.0 + d.abs()),
                    "{}: joint {k}: M q'' = {} against {d}",
                    robot.name(),
                    mqdd[k]
                );
            }
            // Positive definite: the kinetic energy of any motion is positive.
            assert!(
                m.clone().cholesky().is_some(),
                "{}: M is not positive definite",
                robot.name()
            );
        }
    }
}

#[test]
fn gravity_torques_are_the_gradient_of_the_potential_energy() {
    let dir = TempDir::new("gravity");
    let mut rng = TestRng::new(47);
    for robot in robots(&dir) {
        let dynamics = Dynamics::new(&robot, &[]);
        let mut ws = dynamics.workspace();
        let n = robot.dof();
        let (mut hold, mut still) = (vec![0.0; n], vec![0.0; n]);
        let zeros = vec![0.0; n];
        for _ in 0..20 {
            let (q, _, _) = random_state(&robot, &mut rng);
            dynamics.gravity_torques(&q, &gravity(), &mut ws, &mut hold);
            dynamics.inverse_dynamics(&q, &zeros, &zeros, &gravity(), &mut ws, &mut still);
            let scale = still.iter().map(|x| x.abs()).sum::<f64>() + 1.0;
            for k in 0..n {
                let h = 1e-6;
                let mut at = |x: f64| {
                    let mut p = q.clone();
                    p[k] += x;
                    dynamics.potential_energy(&p, &gravity(), &mut ws)
                };
                let gradient = (at(h) - at(-h)) / (2.0 * h);
                assert!(
                    (hold[k] - gradient).abs() < 1e-6 * scale,
                    "{}: joint {k}: gravity torque {} against dV/dq {gradient}",
                    robot.name(),
                    hold[k]
                );
                assert!(
                    (hold[k] - still[k]).abs() < 1e-12 * scale,
                    "{}: joint {k}: {} against Newton-Euler at rest {}",
                    robot.name(),
                    hold[k],
                    still[k]
                );
            }
        }
    }
}

#[test]
fn power_equals_the_rate_of_change_of_energy_along_trajectories() {
    let dir = TempDir::new("power");
    let mut rng = TestRng::new(31);
    for robot in robots(&dir) {
        let dynamics = Dynamics::new(&robot, &[]);
        let mut ws = dynamics.workspace();
        let n = robot.dof();
        // q(t) = a + b sin(w t + phase) per joint: smooth, with exact derivatives.
        let (q0, _, _) = random_state(&robot, &mut rng);
        let amp: Vec<f64> = (0..n).map(|_| rng.range(0.1, 0.6)).collect();
        let freq: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
        let at = |t: f64, order: u32| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    let x = freq[k] * t;
                    let base = if order == 0 { q0[k] } else { 0.0 };
                    base + amp[k]
                        * freq[k].powi(order as i32)
                        * match order % 4 {
                            0 => x.sin(),
                            1 => x.cos(),
                            2 => -x.sin(),
                            _ => -x.cos(),
                        }
                })
                .collect()
        };
        let mut m = na::DMatrix::zeros(n, n);
        let mut energy = |t: f64, ws: &mut loadplan_robot::DynamicsWorkspace| {
            let (q, qd) = (at(t, 0), na::DVector::from_column_slice(&at(t, 1)));
            dynamics.mass_matrix(&q, ws, &mut m);
            0.5 * qd.dot(&(&m * &qd)) + dynamics.potential_energy(&q, &gravity(), ws)
        };
        let mut tau = vec![0.0; n];
        for step in 0..10 {
            let t = 0.3 * step as f64;
            dynamics.inverse_dynamics(
                &at(t, 0),
                &at(t, 1),
                &at(t, 2),
                &gravity(),
                &mut ws,
                &mut tau,
            );
            let power: f64 = at(t, 1).iter().zip(&tau).map(|(v, f)| v * f).sum();
            let h = 1e-5;
            let rate = (energy(t + h, &mut ws) - energy(t - h, &mut ws)) / (2.0 * h);
            let scale = tau.iter().map(|x| x.abs()).sum::<f64>() + 1.0;
            assert!(
                (power - rate).abs() < 1e-6 * scale,
                "{} at t = {t}: power {power} W, dE/dt {rate} W",
                robot.name()
            );
        }
    }
}

#[test]
fn a_load_weighs_as_the_same_body_written_into_the_urdf() {
    let dir = TempDir::new("load");
    let bare = load_text(&dir, "two_link.urdf", &two_link::urdf());
    let load = Inertial {
        mass: 5.0,
        com: na::Vector3::new(0.5, 0.0, 0.02),
        inertia: na::Matrix3::from_diagonal(&na::Vector3::new(0.02, 0.05, 0.05)),
    };
    // The forearm with the load added by hand: mass, centre and inertia combined.
    let m = M2 + load.mass;
    let c = (na::Vector3::new(LC2, 0.0, 0.0) * M2 + load.com * load.mass) / m;
    let shift = |mass: f64, at: na::Vector3<f64>| {
        let d = at - c;
        mass * (na::Matrix3::identity() * d.dot(&d) - d * d.transpose())
    };
    let i = na::Matrix3::from_diagonal(&na::Vector3::new(0.03, I2, I2))
        + shift(M2, na::Vector3::new(LC2, 0.0, 0.0))
        + load.inertia
        + shift(load.mass, load.com);
    let combined = two_link::urdf().replace(
        &format!(
            r#"<origin xyz="{LC2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.03" ixy="0" ixz="0" iyy="{I2}" iyz="0" izz="{I2}"/>"#
        ),
        &format!(
            r#"<origin xyz="{} {} {}"/><mass value="{m}"/>
    <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>"#,
            c.x,
            c.y,
            c.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)]
        ),
    );
    let written = load_text(&dir, "combined.urdf", &combined);
    let fore = bare.link_index("fore").unwrap();
    let loaded = Dynamics::new(
        &bare,
        &[loadplan_robot::Load {
            link: fore,
            inertial: load,
        }],
    );
    let reference = Dynamics::new(&written, &[]);
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    let (mut wa, mut wb) = (loaded.workspace(), reference.workspace());
    let mut rng = TestRng::new(8);
    for _ in 0..20 {
        let (q, qd, qdd) = random_state(&bare, &mut rng);
        loaded.inverse_dynamics(&q, &qd, &qdd, &gravity(), &mut wa, &mut a);
        reference.inverse_dynamics(&q, &qd, &qdd, &gravity(), &mut wb, &mut b);
        for k in 0..2 {
            assert!(
                (a[k] - b[k]).abs() < 1e-9 * (1.0 + b[k].abs()),
                "{a:?} {b:?}"
            );
        }
    }
}
