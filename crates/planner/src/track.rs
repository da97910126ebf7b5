//! Following a straight line of the TCP with the joints, from one start configuration:
//! continuation by Newton steps on the chain's Jacobian, in steps of at most 5 mm and
//! 0.01 rad, each started from the last configuration moved on by the last step (from the
//! last configuration itself where that does not converge) and unconstrained by the
//! joint limits, so it stays on the start's branch and sees what stops it rather than
//! jumping to another solution:
//!
//! - a joint reaching a position limit (the joint, the limit, and where along the line,
//!   placed by bisection);
//! - a true singularity: a branch flag's defining quantity ([`SingularityMeasures`])
//!   passing through zero, or the steps no longer converging where a measure or the
//!   Jacobian's smallest singular value is near zero;
//! - the edge of the workspace: the steps no longer converge and the inverse kinematics
//!   solver finds no solution at all just beyond (with the arm stretched or folded, or
//!   nothing singular there);
//! - a joint jump: a step that moves a joint by more than [`MAX_JOINT_STEP`].
//!
//! Frames: `line` in the world frame; targets of the chain in its base frame. Metres,
//! radians.

use crate::linear::Line;
use loadplan_ik::{IkSolver, SingularityMeasures, Solutions, singularity_measures};
use loadplan_robot::{ChainWorkspace, FkWorkspace, Isometry, Robot, nalgebra as na};
use serde::Serialize;

/// The largest TCP step of the tracking, metres, and the largest turn, radians.
pub const TRACK_STEP: (f64, f64) = (0.005, 0.01);

/// The largest change of any joint between two tracking steps, radians (metres): more is
/// a jump to another solution, near a singularity.
pub const MAX_JOINT_STEP: f64 = 0.25;

/// Newton iterations of one step.
const ITERATIONS: usize = 30;

/// A step's target counts as reached within this position (m) and angle (rad) error.
const REACHED: f64 = 1e-10;

/// Bisections that place a limit crossing, or the last point that can be reached.
const BISECTIONS: usize = 24;

/// Below these a singularity measure (shoulder: metres; elbow and wrist: sines) is near
/// its singularity, for naming what stops a line.
const NEAR_SINGULAR: (f64, f64, f64) = (0.02, 0.02, 0.02);

/// Below this the Jacobian's smallest singular value (m or rad per unit joint motion)
/// makes the chain singular.
const SINGULAR_VALUE: f64 = 1e-3;

/// What stops a line.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Obstacle {
    /// A joint reaches a position limit.
    JointLimit {
        /// The joint.
        joint: String,
        /// `lower` or `upper`.
        side: &'static str,
        /// The limit, rad (m).
        limit: f64,
    },
    /// The arm reaches a singularity.
    Singularity {
        /// `shoulder`, `elbow`, `wrist`, or `chain` (the Jacobian alone).
        which: &'static str,
        /// The Jacobian's smallest singular value there.
        smallest_singular_value: f64,
    },
    /// No configuration reaches the line beyond this point: the edge of the workspace.
    Workspace,
    /// A joint would change by more than [`MAX_JOINT_STEP`] in one step.
    JointJump {
        /// The joint.
        joint: String,
        /// Its change, rad (m).
        change: f64,
    },
}

/// Why a line cannot be followed from one start.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackFailure {
    /// The fraction along the line (0 to 1) where it stops.
    pub at: f64,
    /// What stops it.
    pub obstacle: Obstacle,
    /// A sentence saying so.
    pub reason: String,
}

/// Newton continuation on one robot's chain, with its scratch space.
struct Newton<'r> {
    robot: &'r Robot,
    chain: ChainWorkspace,
    fk: FkWorkspace,
    jacobian: na::Matrix6xX<f64>,
}

impl<'r> Newton<'r> {
    fn new(robot: &'r Robot) -> Self {
        Self {
            robot,
            chain: robot.chain_workspace(),
            fk: robot.workspace(),
            jacobian: na::Matrix6xX::zeros(robot.dof()),
        }
    }

    /// Damped Newton (Levenberg-Marquardt) steps from `q` to `target`, least-norm, so a
    /// redundant chain moves least and a singular one moves only where it can; the
    /// configuration when the target is reached. A step that would move a joint by more
    /// than a radian is no continuation (a singularity is near) and is damped instead.
    fn reach(&mut self, q: &[f64], target: &Isometry) -> Option<Vec<f64>> {
        let reached = |e: &na::Vector6<f64>| {
            e.fixed_rows::<3>(0).norm() <= REACHED && e.fixed_rows::<3>(3).norm() <= REACHED
        };
        let mut q = q.to_vec();
        let mut trial = q.clone();
        let mut e = pose_error(self.robot, &mut self.chain, &q, target);
        let mut damping = 1e-12;
        for _ in 0..ITERATIONS {
            if reached(&e) {
                return Some(q);
            }
            self.robot.chain_jacobian(&self.chain, &mut self.jacobian);
            let j = &self.jacobian;
            // J J^T, by hand: nalgebra's products of dynamically sized matrices allocate.
            let mut product = na::Matrix6::<f64>::zeros();
            for a in 0..6 {
                for b in a..6 {
                    let s = j.row(a).dot(&j.row(b));
                    product[(a, b)] = s;
                    product[(b, a)] = s;
                }
            }
            let mut accepted = false;
            while damping < 1.0 {
                let mut normal = product;
                for d in 0..6 {
                    normal[(d, d)] += damping;
                }
                let y = normal.cholesky()?.solve(&e);
                // The step J^T y, joint by joint.
                let mut largest: f64 = 0.0;
                for ((t, x), column) in trial.iter_mut().zip(&q).zip(j.column_iter()) {
                    let d = column.dot(&y);
                    largest = largest.max(d.abs());
                    *t = x + d;
                }
                if largest <= 1.0 {
                    let next = pose_error(self.robot, &mut self.chain, &trial, target);
                    if next.norm() < e.norm() {
                        std::mem::swap(&mut q, &mut trial);
                        e = next;
                        damping = (damping * 0.1).max(1e-12);
                        accepted = true;
                        break;
                    }
                }
                damping *= 10.0;
            }
            if !accepted {
                return None;
            }
            // The chain workspace now holds the accepted configuration (its error was the
            // last one computed), as the next Jacobian needs.
        }
        reached(&e).then_some(q)
    }

    fn measures(&mut self, q: &[f64]) -> Option<SingularityMeasures> {
        self.robot.forward(q, &mut self.fk);
        singularity_measures(self.robot, &self.fk)
    }

    fn smallest_singular_value(&mut self, q: &[f64]) -> f64 {
        self.robot.chain_forward(q, &mut self.chain);
        self.robot.chain_jacobian(&self.chain, &mut self.jacobian);
        self.jacobian
            .clone()
            .singular_values()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

/// The pose error of `q` from `target` (`T_base_tip`): position (m), then the rotation
/// vector (rad) that turns the tip onto the target; `chain` is left at `q`.
fn pose_error(
    robot: &Robot,
    chain: &mut ChainWorkspace,
    q: &[f64],
    target: &Isometry,
) -> na::Vector6<f64> {
    robot.chain_forward(q, chain);
    let dp = target.translation.vector - chain.tip_translation();
    let reached = na::UnitQuaternion::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(
        *chain.tip_rotation(),
    ));
    let dr = (target.rotation * reached.inverse()).scaled_axis();
    na::Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The singularity nearest `m`, if one is near: its name.
fn near_singularity(m: &SingularityMeasures) -> Option<&'static str> {
    let (s, e, w) = NEAR_SINGULAR;
    [
        (m.wrist.abs() / w, "wrist"),
        (m.elbow.abs() / e, "elbow"),
        (m.shoulder.abs() / s, "shoulder"),
    ]
    .into_iter()
    .filter(|(x, _)| *x < 1.0)
    .min_by(|a, b| a.0.total_cmp(&b.0))
    .map(|(_, name)| name)
}

/// What each singularity means, for messages.
fn singularity_sentence(which: &str) -> &'static str {
    match which {
        "wrist" => "the wrist singularity (axes 4 and 6 in line)",
        "elbow" => "the elbow singularity (the arm stretched or folded: the edge of its reach)",
        "shoulder" => "the shoulder singularity (the wrist centre over axis 1)",
        _ => "a singularity of the chain",
    }
}

/// The signs of the measures, wrist, elbow, shoulder (0 within 1e-9 of the singularity,
/// as the branch flags count it).
fn signs(m: &SingularityMeasures) -> [i8; 3] {
    let b = m.branch();
    [b.wrist, b.elbow, b.shoulder]
}

/// The first flag whose measure has the sign opposite to `last` (the last nonzero sign
/// seen of each, 0 for none yet): the line has passed through its singularity.
fn crossed(last: &[i8; 3], now: &[i8; 3]) -> Option<&'static str> {
    ["wrist", "elbow", "shoulder"]
        .into_iter()
        .zip(last.iter().zip(now))
        .find(|(_, (a, b))| **a * **b < 0)
        .map(|(name, _)| name)
}

/// The joint configurations along `line` from `start` (which reaches `line.from`): the
/// fraction along the line and the configuration of each step, the last at the end.
/// `base_from_world` and `tool` (`T_tip_tcp`) turn TCP poses into the chain's targets;
/// `solver` tells, where the steps stop converging, whether any solution lies beyond.
pub fn track(
    robot: &Robot,
    solver: &dyn IkSolver,
    base_from_world: &Isometry,
    tool: &Isometry,
    line: &Line,
    start: &[f64],
) -> Result<Vec<(f64, Vec<f64>)>, TrackFailure> {
    let steps = ((line.length() / TRACK_STEP.0).ceil() as usize)
        .max((line.angle() / TRACK_STEP.1).ceil() as usize)
        .max(4);
    let names = robot.active_joint_names();
    let tool_inverse = tool.inverse();
    let target = |s: f64| base_from_world * line.at(s) * tool_inverse;
    let mut newton = Newton::new(robot);
    let mut previous = (0.0, start.to_vec());
    // The last nonzero sign of each measure.
    let mut last_signs = newton.measures(start).map(|m| signs(&m));
    let mut out: Vec<(f64, Vec<f64>)> = Vec::with_capacity(steps);
    let mut guess = start.to_vec();
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        // The steps are equal, so the last three predict this one (the parabola through
        // them, its error third order in the step; the line through the last two before
        // there are three): Newton starts there, and from the last configuration only if
        // it does not converge.
        predict(&mut guess, &out, &previous.1);
        let Some(q) = newton
            .reach(&guess, &target(s))
            .or_else(|| newton.reach(&previous.1, &target(s)))
        else {
            return Err(stuck(&mut newton, solver, &target, &previous, s));
        };
        // A joint beyond its limit: where along the line it gets there.
        if let Some(beyond) = beyond_limit(robot, &q) {
            let at = limit_reached(robot, &mut newton, &target, &previous, s);
            let (joint, side, limit) = beyond;
            return Err(TrackFailure {
                at,
                obstacle: Obstacle::JointLimit {
                    joint: names[joint].to_string(),
                    side,
                    limit,
                },
                reason: format!("{} reaches its {side} limit ({limit:.4})", names[joint]),
            });
        }
        let (change, joint) = q
            .iter()
            .zip(&previous.1)
            .enumerate()
            .map(|(j, (a, b))| ((a - b).abs(), j))
            .fold((0.0, 0), |m, x| if x.0 > m.0 { x } else { m });
        if change > MAX_JOINT_STEP {
            let near = newton
                .measures(&q)
                .and_then(|m| near_singularity(&m))
                .map(|w| format!(", near {}", singularity_sentence(w)))
                .unwrap_or_default();
            return Err(TrackFailure {
                at: s,
                obstacle: Obstacle::JointJump {
                    joint: names[joint].to_string(),
                    change,
                },
                reason: format!(
                    "{} would change by {change:.3} in one {:.1} mm step{near}",
                    names[joint],
                    1e3 * line.length() / steps as f64
                ),
            });
        }
        let now = newton.measures(&q).map(|m| signs(&m));
        if let (Some(last), Some(now)) = (&mut last_signs, now) {
            if let Some(which) = crossed(last, &now) {
                return Err(TrackFailure {
                    at: s,
                    obstacle: Obstacle::Singularity {
                        which,
                        smallest_singular_value: newton.smallest_singular_value(&q),
                    },
                    reason: format!(
                        "the arm passes {}: its {which} flag changes there",
                        singularity_sentence(which)
                    ),
                });
            }
            for (l, n) in last.iter_mut().zip(now) {
                if n != 0 {
                    *l = n;
                }
            }
        }
        out.push((s, q.clone()));
        previous = (s, q);
    }
    Ok(out)
}

/// The first active joint of `q` beyond a position limit (1e-9 allowed), with the side
/// and the limit.
fn beyond_limit(robot: &Robot, q: &[f64]) -> Option<(usize, &'static str, f64)> {
    robot
        .active_joints()
        .zip(q)
        .enumerate()
        .find_map(|(j, (joint, &x))| {
            let l = &joint.limits;
            if x < l.lower - 1e-9 {
                Some((j, "lower", l.lower))
            } else if x > l.upper + 1e-9 {
                Some((j, "upper", l.upper))
            } else {
                None
            }
        })
}

/// The guess for the next step's configuration from the configurations so far (`out`,
/// the last of them `last`): the parabola through the last three (its error third order
/// in the step), the line through the last two before there are three, else the last.
fn predict(guess: &mut [f64], out: &[(f64, Vec<f64>)], last: &[f64]) {
    match out.len() {
        n if n >= 3 => {
            let (b, c) = (&out[n - 2].1, &out[n - 3].1);
            for (((g, q), b), c) in guess.iter_mut().zip(last).zip(b).zip(c) {
                *g = 3.0 * (q - b) + c;
            }
        }
        2 => {
            for ((g, q), b) in guess.iter_mut().zip(last).zip(&out[0].1) {
                *g = 2.0 * q - b;
            }
        }
        _ => guess.copy_from_slice(last),
    }
}

/// Where along the line, between `previous` (within limits) and `s` (beyond one), a joint
/// reaches its limit: bisected, each probe reached by Newton from the last one within
/// limits.
fn limit_reached(
    robot: &Robot,
    newton: &mut Newton<'_>,
    target: &dyn Fn(f64) -> Isometry,
    previous: &(f64, Vec<f64>),
    s: f64,
) -> f64 {
    let (mut lo, mut hi) = (previous.0, s);
    let mut from = previous.1.clone();
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        match newton.reach(&from, &target(mid)) {
            Some(m) if beyond_limit(robot, &m).is_none() => {
                lo = mid;
                from = m;
            }
            _ => hi = mid,
        }
    }
    lo
}

/// Why the step from `previous` (its fraction along the line and configuration) to `s`
/// does not converge: the last point that can be reached is found by bisection, and what
/// is there named: the edge of the workspace when `solver` finds no solution just beyond
/// (and the arm is stretched or folded there, or nothing is singular), else the
/// singularity a measure or the Jacobian shows.
fn stuck(
    newton: &mut Newton<'_>,
    solver: &dyn IkSolver,
    target: &dyn Fn(f64) -> Isometry,
    previous: &(f64, Vec<f64>),
    s: f64,
) -> TrackFailure {
    let (mut lo, mut hi) = (previous.0, s);
    let mut last = previous.1.clone();
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        match newton.reach(&last, &target(mid)) {
            Some(q) => {
                lo = mid;
                last = q;
            }
            None => hi = mid,
        }
    }
    let sigma = newton.smallest_singular_value(&last);
    let near = newton.measures(&last).and_then(|m| near_singularity(&m));
    let mut beyond = Solutions::new(newton.robot.dof());
    solver.solve(&target(hi), Some(&last), &mut beyond);
    let singularity = |which: &'static str, reason: String| TrackFailure {
        at: lo,
        obstacle: Obstacle::Singularity {
            which,
            smallest_singular_value: sigma,
        },
        reason,
    };
    match near {
        _ if beyond.is_empty() && near.is_none_or(|w| w == "elbow") => TrackFailure {
            at: lo,
            obstacle: Obstacle::Workspace,
            reason: "no inverse kinematics solution beyond this point: the edge of the workspace"
                .into(),
        },
        Some(which) => singularity(
            which,
            format!(
                "the arm reaches {} (the Jacobian's smallest singular value falls to {sigma:.1e})",
                singularity_sentence(which)
            ),
        ),
        None if sigma < SINGULAR_VALUE => singularity(
            "chain",
            format!(
                "the arm reaches a singularity (the Jacobian's smallest singular value falls to {sigma:.1e})"
            ),
        ),
        None => TrackFailure {
            at: lo,
            obstacle: Obstacle::Workspace,
            reason: "no configuration on this branch reaches the line beyond this point".into(),
        },
    }
}
