//! The `k` crate's Jacobian solver (`k::JacobianIkSolver`), through the same interface,
//! so benchmarks compare against it in the same run. One attempt per pose, from the seed
//! or from a random configuration within the limits, with loadplan's tolerances (1e-6 m,
//! 1e-6 rad) and up to 100 iterations.

use crate::{IkSolver, LIMIT_TOLERANCE, Solutions, branch_of, pose_error};
use k::InverseKinematicsSolver;
use loadplan_robot::{Isometry, Robot};
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;

/// The `k` baseline for one robot. Not thread-safe (the `k` chain is not).
pub struct KSolver<'a> {
    robot: &'a Robot,
    arm: k::SerialChain<f64>,
    solver: k::JacobianIkSolver<f64>,
    rng: RefCell<rand::rngs::Xoshiro256PlusPlus>,
}

impl<'a> KSolver<'a> {
    /// The baseline for `robot`, built by `k` from the same URDF description.
    pub fn new(robot: &'a Robot) -> Result<Self, String> {
        let chain = k::Chain::<f64>::from(robot.description());
        let tip = &robot.links()[robot.chain().tip].name;
        let end = chain
            .find_link(tip)
            .ok_or_else(|| format!("k finds no link '{tip}'"))?;
        let arm = k::SerialChain::from_end(end);
        if arm.dof() != robot.dof() {
            return Err(format!(
                "k sees {} joints on the chain, loadplan {}",
                arm.dof(),
                robot.dof()
            ));
        }
        Ok(Self {
            robot,
            arm,
            solver: k::JacobianIkSolver::new(1e-6, 1e-6, 0.5, 100),
            rng: RefCell::new(rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1)),
        })
    }
}

impl IkSolver for KSolver<'_> {
    fn name(&self) -> &'static str {
        "k"
    }

    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        out.clear();
        let start: Vec<f64> = match seed {
            Some(s) => s.to_vec(),
            None => {
                let mut rng = self.rng.borrow_mut();
                self.robot
                    .active_joints()
                    .map(|j| {
                        let (lo, hi) = (
                            j.limits.lower.max(-std::f64::consts::PI),
                            j.limits.upper.min(std::f64::consts::PI),
                        );
                        rng.random_range(lo..=hi)
                    })
                    .collect()
            }
        };
        self.arm.set_joint_positions_clamped(&start);
        let mut ws = self.robot.workspace();
        self.robot.forward(&start, &mut ws);
        // k works in its root frame; the target is in the chain's base frame.
        let base = *ws.link_pose(self.robot.chain().base);
        if self.solver.solve(&self.arm, &(base * target)).is_err() {
            return;
        }
        let mut q = self.arm.joint_positions();
        if !self.robot.within_limits(&q, LIMIT_TOLERANCE) {
            return;
        }
        for (v, j) in q.iter_mut().zip(self.robot.active_joints()) {
            *v = v.clamp(j.limits.lower, j.limits.upper);
        }
        let (dp, dr) = pose_error(self.robot, &mut ws, &q, target);
        if dp <= 1e-6 && dr <= 1e-6 {
            let branch = branch_of(self.robot, &mut ws, &q);
            out.push(&q, branch);
        }
    }
}
