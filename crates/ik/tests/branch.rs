//! Branch flags flip exactly at the singularities, on OPW arms with shoulder (a1) and
//! elbow (a2) offsets and a wrist-to-flange offset (c4): each flag's sign agrees with the
//! closed-form quantity whose zero is the singularity (from the published OPW
//! parameters), on random configurations and on both sides of each singular set.
//!
//! With `t` the OPW joint angles, `psi3 = atan2(a2, c3)` and `k = sqrt(a2^2 + c3^2)`:
//! - shoulder: the wrist centre's distance in front of axis 1, `a1 + c2 sin t2 + k sin(t2 +
//!   t3 + psi3)`, is 0 (for `b = 0` the wrist centre is on axis 1);
//! - elbow: `sin(t3 + psi3) = 0`, the arm stretched or folded (the wrist centre's position
//!   Jacobian in t2, t3 loses rank), which is not at `t3 = 0` when `a2 != 0`;
//! - wrist: `sin t5 = 0`.

use loadplan_ik::{Branch, branch_of};
use loadplan_robot::{LoadOptions, Robot};
use loadplan_testkit::{self as tk, OpwReference, TestRng};

/// The closed-form quantities of `t` (OPW angles): shoulder, elbow, wrist.
fn quantities(p: &OpwReference, t: &[f64; 6]) -> [f64; 3] {
    let psi3 = p.a2.atan2(p.c3);
    let k = p.a2.hypot(p.c3);
    [
        p.a1 + p.c2 * t[1].sin() + k * (t[1] + t[2] + psi3).sin(),
        (t[2] + psi3).sin(),
        t[4].sin(),
    ]
}

fn urdf_of(p: &OpwReference, t: &[f64; 6]) -> Vec<f64> {
    (0..6)
        .map(|i| (t[i] + p.offsets[i]) * p.sign_corrections[i])
        .collect()
}

fn flags(b: Branch) -> [i8; 3] {
    [b.shoulder, b.elbow, b.wrist]
}

/// OPW angles within the robot's limits (drawn until they are, widened to +-pi).
fn random_t(robot: &Robot, p: &OpwReference, rng: &mut TestRng) -> [f64; 6] {
    loop {
        let t: [f64; 6] =
            std::array::from_fn(|_| rng.range(-std::f64::consts::PI, std::f64::consts::PI));
        if robot.within_limits(&urdf_of(p, &t), 0.0) {
            return t;
        }
    }
}

fn check_arm(label: &str, robot: &Robot, p: &OpwReference) {
    let mut fk = robot.workspace();
    let mut rng = TestRng::new(7);
    // The sign relating each flag to its quantity, fixed by the URDF's axis directions.
    let mut relation: [Option<i8>; 3] = [None; 3];
    let mut agree = |t: &[f64; 6], what: &str| {
        let f = flags(branch_of(robot, &mut fk, &urdf_of(p, t)));
        let q = quantities(p, t);
        for i in 0..3 {
            let s = if q[i] > 0.0 { 1 } else { -1 };
            assert_ne!(f[i], 0, "{label}: {what}: flag {i} is 0 at {q:?}");
            let r = *relation[i].get_or_insert(f[i] * s);
            assert_eq!(
                f[i] * s,
                r,
                "{label}: {what}: flag {i} against quantity {} at {t:?}",
                q[i]
            );
        }
    };
    for _ in 0..2000 {
        let t = random_t(robot, p, &mut rng);
        if quantities(p, &t).iter().all(|q| q.abs() > 1e-6) {
            agree(&t, "a random configuration");
        }
    }
    // Just either side of each singular set, where a flag defined by joint values alone
    // (t3 = 0 for the elbow, say) would not flip.
    let eps = 1e-5;
    let psi3 = p.a2.atan2(p.c3);
    for _ in 0..200 {
        let mut t = random_t(robot, p, &mut rng);
        for side in [-1.0, 1.0] {
            // Elbow: t3 = -psi3 (+- eps), stretched.
            let mut e = t;
            e[2] = -psi3 + side * eps;
            // Wrist: t5 = +-eps.
            e[4] = if t[4].abs() < 0.5 { side * eps } else { t[4] };
            if robot.within_limits(&urdf_of(p, &e), 0.0) && quantities(p, &e)[0].abs() > 1e-6 {
                agree(&e, "beside the elbow or wrist singularity");
            }
        }
        // Shoulder: t2 such that the wrist centre is on axis 1 (+- eps), for this t3.
        let k = p.a2.hypot(p.c3);
        let (a, b) = (p.c2 + k * (t[2] + psi3).cos(), k * (t[2] + psi3).sin());
        let r = a.hypot(b);
        if p.a1.abs() < r {
            for side in [-1.0, 1.0] {
                t[1] = (-p.a1 / r).asin() - b.atan2(a) + side * eps;
                let q = quantities(p, &t);
                if robot.within_limits(&urdf_of(p, &t), 0.0)
                    && q[1].abs() > 1e-6
                    && q[2].abs() > 1e-6
                {
                    assert!(q[0].abs() < 1e-4, "{label}: the shoulder set: {}", q[0]);
                    agree(&t, "beside the shoulder singularity");
                }
            }
        }
    }
    assert!(
        relation.iter().all(Option::is_some),
        "{label}: every flag was checked"
    );
}

#[test]
fn branch_flags_flip_exactly_at_the_closed_form_singularities_of_opw_arms() {
    check_arm(
        "loader6",
        &Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap(),
        &tk::loader6_opw(),
    );
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let arms = tk::shared_robot_list(&dir);
    for (name, reference) in tk::opw_references(&dir) {
        let urdf = &arms.iter().find(|a| a.name == name).unwrap().urdf;
        let robot = Robot::load(urdf, &LoadOptions::default()).unwrap();
        check_arm(&name, &robot, &reference);
    }
}
