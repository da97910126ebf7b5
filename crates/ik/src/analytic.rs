//! What the closed-form solvers ([`crate::opw`], [`crate::ur`], [`crate::geo`]) share: the
//! check that a chain has plain revolute joints, the joint axes at the URDF's zero
//! configuration, and the step from one closed-form solution to every joint vector within
//! the limits.
//!
//! Frames: everything in the planning chain's base frame; metres and radians.

use crate::{IkSolver, LIMIT_TOLERANCE, Solutions, pose_error};
use k::nalgebra as na;
use loadplan_robot::{ChainWorkspace, Isometry, JointKind, Robot};
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;
use std::f64::consts::PI;

/// Why `robot`'s planning chain is not `n` revolute joints without mimics, if it is not;
/// `arm` names the family in the message ("an OPW arm").
pub(crate) fn revolute_chain(robot: &Robot, n: usize, arm: &str) -> Result<(), String> {
    if robot.dof() != n {
        return Err(format!(
            "the chain has {} active joints; {arm} has {n}",
            robot.dof()
        ));
    }
    for &j in &robot.chain().joints {
        let joint = &robot.joints()[j];
        if joint.kind == JointKind::Prismatic {
            return Err(format!(
                "joint '{}' is prismatic; {arm} has revolute joints only",
                joint.name
            ));
        }
        if joint.mimic.is_some() {
            return Err(format!(
                "joint '{}' on the chain mimics another",
                joint.name
            ));
        }
    }
    Ok(())
}

/// The joint axes at the zero configuration (`N` of them: six but for redundant arms), in
/// the chain's base frame: axis `i` passes through `origin[i]` along the unit vector
/// `direction[i]` (a positive angle turns the child about it by the right-hand rule), and
/// the tip's pose there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ZeroAxes<const N: usize = 6> {
    pub origin: [na::Vector3<f64>; N],
    pub direction: [na::Vector3<f64>; N],
    pub tip: Isometry,
}

/// [`ZeroAxes`] of a chain of `N` joints.
///
/// # Panics
/// When the chain has not `N` active joints.
pub(crate) fn zero_axes<const N: usize>(robot: &Robot) -> ZeroAxes<N> {
    assert_eq!(robot.dof(), N, "active joints");
    let chain = robot.chain();
    let mut ws = robot.workspace();
    robot.forward(&[0.0; N], &mut ws);
    let base_inv = ws.link_pose(chain.base).inverse();
    let mut origin = [na::Vector3::zeros(); N];
    let mut direction = [na::Vector3::zeros(); N];
    for (i, &j) in chain.active.iter().enumerate() {
        let joint = &robot.joints()[j];
        let frame = base_inv * ws.link_pose(joint.child);
        origin[i] = frame.translation.vector;
        direction[i] = frame.rotation * joint.axis.into_inner();
    }
    ZeroAxes {
        origin,
        direction,
        tip: robot.tip_pose(&ws),
    }
}

/// Closest points of the lines `p1 + t d1` and `p2 + s d2` (unit directions) and their
/// distance; for parallel lines, the foot of `p1` on the second line.
pub(crate) fn closest_points(
    p1: na::Vector3<f64>,
    d1: na::Vector3<f64>,
    p2: na::Vector3<f64>,
    d2: na::Vector3<f64>,
) -> (na::Vector3<f64>, na::Vector3<f64>, f64) {
    let w = p1 - p2;
    let b = d1.dot(&d2);
    let den = 1.0 - b * b;
    let (t, s) = if den < 1e-12 {
        (0.0, w.dot(&d2))
    } else {
        (
            (b * d2.dot(&w) - d1.dot(&w)) / den,
            (d2.dot(&w) - b * d1.dot(&w)) / den,
        )
    };
    let (a, c) = (p1 + d1 * t, p2 + d2 * s);
    (a, c, (a - c).norm())
}

/// An angle wrapped into `(-pi, pi]`.
pub(crate) fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// A closed-form model of a six-axis chain ([`crate::opw::OpwModel`],
/// [`crate::ur::UrModel`], [`crate::geo::GeoModel`]): the joint vectors that reach a pose.
pub trait ClosedForm {
    /// The solver's name (`opw`, `ur`, `geo`).
    const NAME: &'static str;

    /// The arm's family in words; the name where there is no more to say.
    fn family(&self) -> String {
        Self::NAME.to_string()
    }

    /// The closed-form joint vectors (URDF angles) reaching `target` (`T_base_tip`);
    /// where an angle is free (at a singularity), `reference`'s (URDF angles in
    /// `(-pi, pi]`).
    fn solutions(&self, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]>;
}

/// The solver of a closed-form model `M` for one robot.
pub struct AnalyticSolver<'a, M> {
    robot: &'a Robot,
    model: M,
    limits: Vec<(f64, f64)>,
    /// Forward kinematics of the chain for the checks, reused by every solve.
    ws: RefCell<ChainWorkspace>,
}

impl<'a, M: ClosedForm> AnalyticSolver<'a, M> {
    /// The solver for `robot` with its detected `model`.
    pub fn new(robot: &'a Robot, model: M) -> Self {
        Self {
            robot,
            model,
            limits: limits_of(robot),
            ws: RefCell::new(robot.chain_workspace()),
        }
    }

    /// The model in use.
    pub fn model(&self) -> &M {
        &self.model
    }
}

impl<M: ClosedForm> IkSolver for AnalyticSolver<'_, M> {
    fn name(&self) -> &'static str {
        M::NAME
    }

    fn family(&self) -> String {
        self.model.family()
    }

    /// Every solution within the limits: each closed-form solution with every angle equal
    /// to it modulo 2 pi within its joint's limits (a continuous joint: the one in
    /// `(-pi, pi]`), confirmed by forward kinematics to 1e-9 m and 1e-9 rad (a solution
    /// a little off is polished first). The seed, wrapped, gives the free angles.
    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        let reference: [f64; 6] = match seed {
            Some(s) => std::array::from_fn(|i| wrap(s[i])),
            None => [0.0; 6],
        };
        let solutions = self.model.solutions(target, &reference);
        let ws = &mut *self.ws.borrow_mut();
        solutions_within_limits(self.robot, &self.limits, ws, solutions, target, out);
    }
}

/// Replaces the contents of `out` with every joint vector equal to one of the
/// closed-form `solutions` (URDF angles) modulo 2 pi joint by joint that lies within
/// `limits`; a solution that forward kinematics of the chain ([`Robot::chain_forward`])
/// does not confirm to 1e-9 m and 1e-9 rad is dropped, and one equal to an earlier one (within 1e-9 per joint, modulo 2 pi, as
/// at a singularity) is taken once.
pub(crate) fn solutions_within_limits<const N: usize>(
    robot: &Robot,
    limits: &[(f64, f64)],
    ws: &mut ChainWorkspace,
    solutions: impl IntoIterator<Item = [f64; N]>,
    target: &Isometry,
    out: &mut Solutions,
) {
    out.clear();
    let mut seen = Vec::with_capacity(8);
    for q in solutions {
        push_within_limits(robot, limits, ws, &q, target, &mut seen, out);
    }
}

/// Adds to `out` every joint vector equal to the closed-form solution `q` (URDF angles)
/// modulo 2 pi joint by joint that lies within `limits` (a joint without limits: the
/// angle in `(-pi, pi]`); an angle within [`LIMIT_TOLERANCE`] outside a limit (rounding,
/// for a configuration exactly at the limit) is clamped onto it. A `q` that misses the
/// target by between 1e-9 and 1e-6 is first polished ([`polish`]). Nothing is added when
/// forward kinematics does not confirm `q` to 1e-9 m and 1e-9 rad, or when `q` equals
/// (within 1e-9 per joint, modulo 2 pi) one of the solutions in `seen`, where it goes
/// otherwise: the joint vectors added are then new, and are added without a search of
/// `out`.
pub(crate) fn push_within_limits<const N: usize>(
    robot: &Robot,
    limits: &[(f64, f64)],
    ws: &mut ChainWorkspace,
    q: &[f64; N],
    target: &Isometry,
    seen: &mut Vec<[f64; N]>,
    out: &mut Solutions,
) {
    if seen
        .iter()
        .any(|s| s.iter().zip(q).all(|(a, b)| wrap(a - b).abs() <= 1e-9))
    {
        return;
    }
    let mut options: [[f64; 4]; N] = [[0.0; 4]; N];
    let mut counts = [0usize; N];
    for i in 0..N {
        let (lo, hi) = limits[i];
        let principal = wrap(q[i]);
        if lo.is_infinite() && hi.is_infinite() {
            options[i][0] = principal;
            counts[i] = 1;
            continue;
        }
        let mut k = ((lo - LIMIT_TOLERANCE - principal) / (2.0 * PI)).ceil() as i64;
        while counts[i] < 4 {
            let v = principal + 2.0 * PI * k as f64;
            if v > hi + LIMIT_TOLERANCE {
                break;
            }
            options[i][counts[i]] = v.clamp(lo, hi);
            counts[i] += 1;
            k += 1;
        }
    }
    if counts.contains(&0) {
        return;
    }
    // Angles a turn apart reach the same pose and lie on the same branch: one forward
    // kinematics check serves them all.
    let mut first: [f64; N] = std::array::from_fn(|i| options[i][0]);
    let (dp, dr) = pose_error_of(robot, ws, &first, target);
    if dp.max(dr) > 1e-6 {
        return;
    }
    if dp.max(dr) > 1e-9 {
        let raw = first;
        if !polish(robot, ws, &mut first, target) {
            return;
        }
        for i in 0..N {
            let (lo, hi) = limits[i];
            for option in &mut options[i][..counts[i]] {
                *option += first[i] - raw[i];
                if *option < lo - LIMIT_TOLERANCE || *option > hi + LIMIT_TOLERANCE {
                    return;
                }
                *option = option.clamp(lo, hi);
            }
        }
        robot.chain_forward(&first, ws);
    }
    seen.push(*q);
    let branch = crate::branch::chain_branch(ws);
    let mut index = [0usize; N];
    loop {
        let candidate: [f64; N] = std::array::from_fn(|i| options[i][index[i]]);
        out.push_new(&candidate, branch);
        let mut i = 0;
        while i < N {
            index[i] += 1;
            if index[i] < counts[i] {
                break;
            }
            index[i] = 0;
            i += 1;
        }
        if i == N {
            return;
        }
    }
}

/// The position error (m) and orientation error (rad) of the tip at `q` against `target`,
/// by the chain's own kinematics (left in `ws`).
fn pose_error_of(
    robot: &Robot,
    ws: &mut ChainWorkspace,
    q: &[f64],
    target: &Isometry,
) -> (f64, f64) {
    robot.chain_forward(q, ws);
    let reached = ws.tip_pose();
    (
        (reached.translation.vector - target.translation.vector).norm(),
        reached.rotation.angle_to(&target.rotation),
    )
}

/// Polishes a closed-form solution `q` that misses `target` by between 1e-9 and 1e-6 (m and
/// rad), as next to a tangency of a subproblem, whose square root leaves the square root of
/// the rounding (1.5e-8): up to three Gauss-Newton steps on the chain's Jacobian (damped by
/// 1e-12, so that a singular configuration still takes the least step). True when `q` then
/// reaches `target` to 1e-9 m and 1e-9 rad.
fn polish(robot: &Robot, ws: &mut ChainWorkspace, q: &mut [f64], target: &Isometry) -> bool {
    let n = q.len();
    let mut jacobian = na::Matrix6xX::zeros(n);
    for _ in 0..3 {
        robot.chain_forward(q, ws);
        let reached = ws.tip_pose();
        let linear = target.translation.vector - reached.translation.vector;
        let angular = (target.rotation * reached.rotation.inverse()).scaled_axis();
        if linear.norm().max(angular.norm()) <= 1e-9 {
            return true;
        }
        robot.chain_jacobian(ws, &mut jacobian);
        let error = na::Vector6::new(
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        );
        let normal = jacobian.transpose() * &jacobian + na::DMatrix::identity(n, n) * 1e-12;
        let Some(step) = normal
            .cholesky()
            .map(|c| c.solve(&(jacobian.transpose() * error)))
        else {
            return false;
        };
        for (v, d) in q.iter_mut().zip(step.iter()) {
            *v += d;
        }
    }
    let (dp, dr) = pose_error_of(robot, ws, q, target);
    dp.max(dr) <= 1e-9
}

/// The position limits of the chain's six joints.
pub(crate) fn limits_of(robot: &Robot) -> Vec<(f64, f64)> {
    robot
        .active_joints()
        .map(|j| (j.limits.lower, j.limits.upper))
        .collect()
}

/// Checks a closed-form model of `robot` (of the `family` named in the message) against
/// the robot's own forward kinematics: on 32 random configurations `q` (each joint in
/// `(-pi, pi)`), every joint vector `solve(T(q), q)` returns must reproduce `T(q)` to
/// 1e-9 m and 1e-9 rad, and one of them must be `q` itself (modulo 2 pi).
pub(crate) fn verify(
    robot: &Robot,
    family: &str,
    solve: impl Fn(&Isometry, &[f64; 6]) -> Vec<[f64; 6]>,
) -> Result<(), String> {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(0x0b_11_ca_7e);
    let mut ws = robot.workspace();
    let mut worst: f64 = 0.0;
    for _ in 0..32 {
        let q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-PI..PI));
        robot.forward(&q, &mut ws);
        let target = robot.tip_pose(&ws);
        let mut found_itself = false;
        for solution in solve(&target, &q) {
            let (dp, dr) = pose_error(robot, &mut ws, &solution, &target);
            worst = worst.max(dp).max(dr);
            found_itself |= solution
                .iter()
                .zip(&q)
                .all(|(a, b)| wrap(a - b).abs() < 1e-6);
        }
        if !found_itself || worst > 1e-9 {
            return Err(format!(
                "the derived {family} model does not reproduce the chain's forward kinematics (error {worst:.3e})"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_robot::LoadOptions;

    /// A closed-form solution a little off its pose (as next to a tangency) is polished onto
    /// it; one far off is dropped.
    #[test]
    fn a_solution_slightly_off_its_pose_is_polished_and_one_far_off_dropped() {
        let robot =
            Robot::load(&loadplan_testkit::loader6_urdf(), &LoadOptions::default()).unwrap();
        let limits = limits_of(&robot);
        let mut ws = robot.chain_workspace();
        let mut full = robot.workspace();
        let q = [0.3, 1.2, 1.9, 0.1, 0.8, -0.2];
        robot.forward(&q, &mut full);
        let target = robot.tip_pose(&full);
        let mut out = Solutions::new(6);
        let off = |d: f64| -> [f64; 6] { std::array::from_fn(|i| q[i] + d * (i as f64 - 2.5)) };
        let (dp, _) = crate::pose_error(&robot, &mut full, &off(3e-8), &target);
        assert!(dp > 1e-9, "the test's offset must miss the pose ({dp:e})");
        solutions_within_limits(&robot, &limits, &mut ws, [off(3e-8)], &target, &mut out);
        assert_eq!(out.len(), 1);
        assert!(out.contains_near(&q, 1e-7), "{:?}", out.get(0));
        let (dp, dr) = crate::pose_error(&robot, &mut full, out.get(0), &target);
        assert!(dp <= 1e-9 && dr <= 1e-9);
        solutions_within_limits(&robot, &limits, &mut ws, [off(1e-3)], &target, &mut out);
        assert!(out.is_empty());
    }
}
