//! Seven-axis arms by the same subproblems: one end joint (the last, else the first) is
//! held at a value, which leaves a six-axis arm of a closed-form family ([`super::Family`]),
//! and is swept for every solution.
//!
//! Holding an end joint keeps the other six axes where they are: with joint 7 at `a`,
//! `T = E_1 ... E_6 (E_7(a) M)`, a six-axis arm whose tip is `E_7(a) M`; with joint 1 at
//! `a`, `E_1(a)^-1 T = E_2 ... E_7 M`. So the family is found once, at `a = 0`, and holds
//! for every `a`. (Holding a middle joint would move the axes after it, and with them the
//! family.) A spherical shoulder (axes 1, 2 and 3 meeting, as on the Franka Panda and the
//! KUKA iiwa) with joint 7 held is a spherical wrist read from the tip.
//!
//! With a seed, the held joint takes the seed's value and every solution there is
//! returned. Without one, it is swept over its range in [`SWEEP_STEPS`] steps or more, at
//! most 1 degree apart, and every solution of every step is returned: every branch, on a
//! grid of the redundant joint.
//!
//! A branch can exist only between two steps: near a singular elbow (the iiwa's joint 4
//! near 0, its arm near full stretch) the values of the held joint that leave the pose in
//! reach shrink to a window narrower than a step. Where a branch's margins at the steps
//! around (how far its position problem is within reach) rise into such an interval and
//! fall after it, the window is sought as the 1-D search seeks a narrow branch, and the
//! solutions there are returned too; at the stretch itself the window is one value, where
//! the margin's peak touches zero to rounding. On the iiwa test chain the `ik` bench (2,000
//! poses) then solved every pose: every random one (8 of 1,800 had none before) and every
//! hard one (joint 4 or 6 at 0 or within 1e-7 rad of it, or a joint at a limit; 126 of
//! 200 before), for 4% more instructions.
//!
//! Frames: the chain's base frame; metres and radians.

use super::{Family, GeoModel, inverse_within_reach, model, reversed};
use crate::analytic::{self, ZeroAxes, limits_of, push_within_limits, revolute_chain, wrap};
use crate::subproblems::screw;
use crate::{IkSolver, Solutions};
use loadplan_robot::{ChainWorkspace, Isometry, Robot};
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;
use std::f64::consts::PI;

/// The fewest steps of a sweep of the held joint (more where its range needs them to keep
/// the steps at most 1 degree apart).
pub const SWEEP_STEPS: usize = 32;

/// A seven-axis arm with one end joint held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RedundantModel {
    /// The held joint (0-based): 6 (the last) or 0 (the first).
    pub held: usize,
    /// The other six axes and the tip at the zero configuration, base frame.
    six: ZeroAxes,
    /// The held joint's axis at the zero configuration: a point and its direction.
    axis: (Vv, Vv),
    /// The six-axis model with the held joint at 0: its family, and whether it is read
    /// from the tip.
    at_zero: GeoModel,
}

type Vv = k::nalgebra::Vector3<f64>;

impl RedundantModel {
    /// The family, in words: the six-axis arm's, with the held joint named.
    pub fn family(&self) -> String {
        // Holding joint 1 leaves the URDF's joints 2 to 7.
        let six = self
            .at_zero
            .family_numbered(if self.held == 0 { 2 } else { 1 });
        format!(
            "joint {} held (swept for every solution): {six}",
            self.held + 1
        )
    }

    /// The six-axis model with the held joint at `a`, and the target it must reach.
    fn at(&self, a: f64, target: &Isometry) -> Option<(GeoModel, Isometry)> {
        let (o, z) = self.axis;
        let mut axes = self.six;
        let target = if self.held == 6 {
            axes.tip = screw(&o, &z, a) * axes.tip;
            *target
        } else {
            screw(&o, &z, -a) * target
        };
        let from_tip = self.at_zero.reversed;
        let axes = if from_tip { reversed(&axes) } else { axes };
        Some((model(&axes, from_tip, self.at_zero.kind).ok()?, target))
    }

    /// Every seven-joint vector (URDF angles; the held joint at `a`, the others in
    /// `(-pi, pi]`) reaching `target`, by the six-axis arm with the held joint at `a`, with
    /// `margins` set to how far within reach each branch of its position problem is
    /// ([`super::inverse_within_reach`]).
    fn solve_at(
        &self,
        a: f64,
        target: &Isometry,
        reference: &[f64; 7],
        margins: &mut [f64; 4],
    ) -> Vec<[f64; 7]> {
        let Some((six, goal)) = self.at(a, target) else {
            return Vec::new();
        };
        let others = |q: &[f64; 7]| -> [f64; 6] {
            std::array::from_fn(|i| if i < self.held { q[i] } else { q[i + 1] })
        };
        inverse_within_reach(&six, &goal, &others(reference).map(wrap), margins)
            .into_iter()
            .map(|q6| {
                std::array::from_fn(|i| match i.cmp(&self.held) {
                    std::cmp::Ordering::Less => q6[i],
                    std::cmp::Ordering::Equal => a,
                    std::cmp::Ordering::Greater => q6[i - 1],
                })
            })
            .collect()
    }
}

/// Whether `robot`'s planning chain is a seven-axis arm with an end joint whose holding
/// leaves a closed-form family, with its model when it is and the reason when it is not.
/// Verified on 32 random configurations `q`: with the held joint at `q`'s value, every
/// solution must reproduce the pose to 1e-9 m and 1e-9 rad, and one must be `q` itself.
pub fn detect(robot: &Robot) -> Result<RedundantModel, String> {
    revolute_chain(robot, 7, "a redundant arm solved by subproblems")?;
    let seven = analytic::zero_axes::<7>(robot);
    let mut reasons = Vec::new();
    for held in [6, 0] {
        let rest: Vec<usize> = (0..7).filter(|&i| i != held).collect();
        let six = ZeroAxes {
            origin: std::array::from_fn(|i| seven.origin[rest[i]]),
            direction: std::array::from_fn(|i| seven.direction[rest[i]]),
            tip: seven.tip,
        };
        let axis = (seven.origin[held], seven.direction[held]);
        for from_tip in [false, true] {
            let kind = Family::SphericalWrist { square: false };
            let zero = if from_tip { reversed(&six) } else { six };
            let found = model(&zero, from_tip, kind).and_then(|at_zero| {
                let candidate = RedundantModel {
                    held,
                    six,
                    axis,
                    at_zero,
                };
                verify(robot, &candidate).map(|()| candidate)
            });
            match found {
                Ok(model) => return Ok(model),
                Err(reason) => reasons.push(format!("joint {} held: {reason}", held + 1)),
            }
        }
    }
    Err(reasons.join("; "))
}

/// The check of [`detect`].
fn verify(robot: &Robot, model: &RedundantModel) -> Result<(), String> {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(0x0b_11_ca_7e);
    let mut ws = robot.workspace();
    for _ in 0..32 {
        let q: [f64; 7] = std::array::from_fn(|_| rng.random_range(-PI..PI));
        robot.forward(&q, &mut ws);
        let target = robot.tip_pose(&ws);
        let mut found_itself = false;
        for solution in model.solve_at(q[model.held], &target, &q, &mut [0.0; 4]) {
            let (dp, dr) = crate::pose_error(robot, &mut ws, &solution, &target);
            if dp.max(dr) > 1e-9 {
                return Err(format!(
                    "the derived model does not reproduce the chain's forward kinematics \
                     (error {:.3e})",
                    dp.max(dr)
                ));
            }
            found_itself |= solution
                .iter()
                .zip(&q)
                .all(|(a, b)| wrap(a - b).abs() < 1e-6);
        }
        if !found_itself {
            return Err("the derived model misses a configuration it was built from".into());
        }
    }
    Ok(())
}

/// The solver for a seven-axis arm with an end joint held (see the module docs).
pub struct RedundantSolver<'a> {
    robot: &'a Robot,
    model: RedundantModel,
    limits: Vec<(f64, f64)>,
    /// Forward kinematics of the chain for the checks, reused by every solve.
    ws: RefCell<ChainWorkspace>,
}

impl<'a> RedundantSolver<'a> {
    /// The solver for `robot` with its detected `model`.
    pub fn new(robot: &'a Robot, model: RedundantModel) -> Self {
        Self {
            robot,
            model,
            limits: limits_of(robot),
            ws: RefCell::new(robot.chain_workspace()),
        }
    }

    /// The values the held joint takes without a seed: its range (a turn, for a joint
    /// without limits) in equal steps at most 1 degree apart, at least [`SWEEP_STEPS`].
    pub fn sweep(&self) -> Vec<f64> {
        let (lo, hi) = self.limits[self.model.held];
        let (lo, hi, closed) = if lo.is_finite() && hi.is_finite() {
            (lo, hi, true)
        } else {
            (-PI, PI, false)
        };
        let steps = (((hi - lo) / 1f64.to_radians()).ceil() as usize).max(SWEEP_STEPS);
        let values = (0..steps).map(|k| lo + (hi - lo) * k as f64 / steps as f64);
        if closed {
            values.chain(std::iter::once(hi)).collect()
        } else {
            values.collect()
        }
    }
}

impl IkSolver for RedundantSolver<'_> {
    fn name(&self) -> &'static str {
        "geo"
    }

    fn family(&self) -> String {
        self.model.family()
    }

    /// With a seed: every solution with the held joint at the seed's value. Without: every
    /// solution at every value of [`RedundantSolver::sweep`], and in each window narrower
    /// than its steps (see the module docs). Each with every angle of the other joints a
    /// turn apart within their limits, confirmed by forward kinematics to 1e-9 m and
    /// 1e-9 rad.
    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions) {
        out.clear();
        let reference: [f64; 7] = match seed {
            Some(s) => std::array::from_fn(|i| s[i]),
            None => [0.0; 7],
        };
        let held = self.model.held;
        let values = match seed {
            Some(s) => vec![s[held]],
            None => self.sweep(),
        };
        let ws = &mut *self.ws.borrow_mut();
        let mut limits = self.limits.clone();
        let mut seen = Vec::with_capacity(8);
        let mut solve = |a: f64, margins: &mut [f64; 4]| {
            let (lo, hi) = self.limits[held];
            if a < lo - crate::LIMIT_TOLERANCE || a > hi + crate::LIMIT_TOLERANCE {
                return;
            }
            // The held joint keeps its value: no copies of it a turn apart.
            limits[held] = (a, a);
            seen.clear();
            for q in self.model.solve_at(a, target, &reference, margins) {
                push_within_limits(self.robot, &limits, ws, &q, target, &mut seen, out);
            }
        };
        let reach: Vec<[f64; 4]> = values
            .iter()
            .map(|&a| {
                let mut margins = [f64::NEG_INFINITY; 4];
                solve(a, &mut margins);
                margins
            })
            .collect();
        if seed.is_some() {
            return;
        }
        // Windows of a branch between two steps where it is out of reach; the two branches
        // of a pair share their margins (`Position::solve`), so one of each is looked at.
        // The first and last intervals have no step beyond them to show a turn, and are
        // not searched.
        let mut windows: Vec<f64> = Vec::new();
        for k in 1..values.len().saturating_sub(2) {
            for b in [0, 2] {
                let m = |i: usize| reach[i][b];
                if m(k) > 0.0 || m(k + 1) > 0.0 {
                    continue;
                }
                let mut probe = |a: f64| {
                    let mut margins = [f64::NEG_INFINITY; 4];
                    self.model.solve_at(a, target, &reference, &mut margins);
                    (margins[b], margins[b] > 0.0)
                };
                let trend = [m(k - 1), m(k), m(k + 1), m(k + 2)];
                let step = values[k + 1] - values[k];
                if let Some(a) = super::search::window(&mut probe, values[k], step, trend)
                    && !windows.contains(&a)
                {
                    windows.push(a);
                }
            }
        }
        for a in windows {
            solve(a, &mut [0.0; 4]);
        }
    }
}
