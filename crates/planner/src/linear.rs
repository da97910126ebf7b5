//! Straight-line moves: the TCP from one key pose to the next along the segment between
//! their positions, its orientation along the shortest arc between theirs (slerp), within
//! a tolerance, and proven so for every instant.
//!
//! - [`crate::track`] follows the line with the joints from a start configuration, on
//!   one branch, or names what stops it.
//! - [`certify`] bounds the deviation of a fitted trajectory from the line: over an
//!   interval `[t, t + h]` the TCP's distance from the segment is at most its distance at
//!   `t` plus `sum c_j travel_j` (the motion bound of the clearance check, for the TCP
//!   point), and its orientation's angle from the arc at most the angle at `t` plus the
//!   summed travel of the revolute joints. Intervals are split, worst first, until every
//!   bound is within the tolerance and within twice the largest deviation measured, or a
//!   deviation beyond the tolerance is measured.
//!
//! Frames: lines and TCP poses in the world (scene) frame; metres, radians, seconds.

use crate::task::LinearTolerance;
use loadplan_collision::point_motion_terms;
use loadplan_robot::{ChainWorkspace, Isometry, Robot, nalgebra as na};
use loadplan_trajectory::{Trajectory, Travel};
use serde::Serialize;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A straight line of the TCP in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// `T_world_tcp` at the start.
    pub from: Isometry,
    /// `T_world_tcp` at the end.
    pub to: Isometry,
}

impl Line {
    /// Length of the segment, metres.
    pub fn length(&self) -> f64 {
        (self.to.translation.vector - self.from.translation.vector).norm()
    }

    /// Angle between the end orientations, radians.
    pub fn angle(&self) -> f64 {
        self.from.rotation.angle_to(&self.to.rotation)
    }

    /// The pose a fraction `s` (0 to 1) along the line.
    pub fn at(&self, s: f64) -> Isometry {
        let p = self
            .from
            .translation
            .vector
            .lerp(&self.to.translation.vector, s);
        let r = self
            .from
            .rotation
            .try_slerp(&self.to.rotation, s, 1e-12)
            .unwrap_or(self.from.rotation);
        Isometry::from_parts(na::Translation3::from(p), r)
    }

    /// The fraction along the segment (0 to 1) of the point of it nearest `p` (world).
    pub fn fraction_of(&self, p: &na::Vector3<f64>) -> f64 {
        let (a, b) = (self.from.translation.vector, self.to.translation.vector);
        let d = b - a;
        if d.norm_squared() > 0.0 {
            ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Distance of `p` (world) from the segment, metres.
    pub fn position_error(&self, p: &na::Vector3<f64>) -> f64 {
        let (a, b) = (self.from.translation.vector, self.to.translation.vector);
        (p - a.lerp(&b, self.fraction_of(p))).norm()
    }

    /// Angle of `r` from the arc of orientations the line passes, radians: the nearest
    /// point of the great-circle arc between the end quaternions (in the plane they span,
    /// the ends' signs chosen for the shorter arc), or the nearer end.
    pub fn orientation_error(&self, r: &na::UnitQuaternion<f64>) -> f64 {
        let a = self.from.rotation.coords;
        let mut b = self.to.rotation.coords;
        if a.dot(&b) < 0.0 {
            b = -b;
        }
        let q = r.coords;
        let angle = |x: &na::Vector4<f64>| 2.0 * q.dot(x).abs().min(1.0).acos();
        let mut best = angle(&a).min(angle(&b));
        // Gram-Schmidt: u, v span the plane of a and b; the arc is a cos + v' sin.
        let along = b - a * a.dot(&b);
        if along.norm() > 1e-12 {
            let v = along.normalize();
            let (x, y) = (q.dot(&a), q.dot(&v));
            let end = a.dot(&b).clamp(-1.0, 1.0).acos();
            for sign in [1.0, -1.0] {
                let phi = (sign * y).atan2(sign * x);
                if (0.0..=end).contains(&phi) {
                    let p = a * phi.cos() + v * phi.sin();
                    best = best.min(angle(&p));
                }
            }
        }
        best
    }
}

/// How the TCP moves with the joints: its pose and velocity, and bounds on its motion.
pub struct Tcp<'r> {
    robot: &'r Robot,
    /// `T_world_base`.
    world_from_base: Isometry,
    /// `T_tip_tcp`.
    tool: Isometry,
    /// Per active joint: the largest distance of the TCP from its axis over every
    /// configuration (metres of TCP travel per unit of joint travel, at most; 1 for a
    /// prismatic joint).
    reach: Vec<f64>,
    /// Per active joint: radians of TCP turn per unit of joint travel (0 for a prismatic
    /// joint; a mimic joint's multiplier adds to the joint it follows).
    turn: Vec<f64>,
    chain: ChainWorkspace,
    /// At the last [`Tcp::state`]: the TCP's linear (rows 0-2) and angular (rows 3-5)
    /// velocity per unit rate of each joint, in the base frame.
    jacobian: na::Matrix6xX<f64>,
    q: Vec<f64>,
    rate: na::DVector<f64>,
}

/// The TCP at an instant.
#[derive(Clone, Copy, Debug)]
pub struct TcpState {
    /// `T_world_tcp`.
    pub pose: Isometry,
    /// Linear velocity, m/s, world frame.
    pub velocity: na::Vector3<f64>,
    /// Angular velocity, rad/s, world frame.
    pub angular: na::Vector3<f64>,
}

/// Bounds over an interval from the state at its start: the TCP's travel (m) and turn
/// (rad) by the joints' travel alone, the largest speed by the joints' rates alone, and
/// how far its velocity (m/s) and angular velocity (rad/s) can drift from their values
/// at the start.
struct Drift {
    moved: f64,
    turned: f64,
    speed: f64,
    velocity: f64,
    angular: f64,
}

impl<'r> Tcp<'r> {
    /// The TCP of `robot` placed at `world_from_root`, `tool` from its tip.
    pub fn new(robot: &'r Robot, world_from_root: Isometry, tool: Isometry) -> Self {
        let n = robot.dof();
        let tip = robot.chain().tip;
        let mut reach = vec![0.0; n];
        for (j, c) in point_motion_terms(robot, tip, na::Point3::from(tool.translation.vector)) {
            reach[j] = c;
        }
        // Each revolute joint on the way turns the TCP by its own travel (times a mimic
        // joint's multiplier); prismatic joints do not turn it.
        let mut turn = vec![0.0; n];
        for j in robot.joints_to_link(tip) {
            if !robot.joints()[j].kind.is_rotational() {
                continue;
            }
            let (mut k, mut factor) = (j, 1.0);
            while let Some(m) = &robot.joints()[k].mimic {
                factor *= m.multiplier.abs();
                k = m.joint;
            }
            if let Some(active) = robot.chain().active.iter().position(|&a| a == k) {
                turn[active] += factor;
            }
        }
        Self {
            robot,
            world_from_base: world_from_base(robot, &world_from_root),
            tool,
            reach,
            turn,
            chain: robot.chain_workspace(),
            jacobian: na::Matrix6xX::zeros(n),
            q: vec![0.0; n],
            rate: na::DVector::zeros(n),
        }
    }

    /// `T_world_tcp` at time `t` of `trajectory`.
    pub fn pose(&mut self, trajectory: &Trajectory, t: f64) -> Isometry {
        trajectory.position_into(t, &mut self.q);
        self.robot.chain_forward(&self.q, &mut self.chain);
        self.world_from_base * self.chain.tip_pose() * self.tool
    }

    /// The TCP at time `t` of `trajectory`.
    pub fn state(&mut self, trajectory: &Trajectory, t: f64) -> TcpState {
        let pose = self.pose(trajectory, t);
        for j in 0..self.rate.len() {
            self.rate[j] = trajectory.value(j, 1, t);
        }
        self.robot.chain_jacobian(&self.chain, &mut self.jacobian);
        let lever = self.chain.tip_pose().rotation * self.tool.translation.vector;
        for mut c in self.jacobian.column_iter_mut() {
            let angular = c.fixed_rows::<3>(3).into_owned();
            let linear = c.fixed_rows::<3>(0) + angular.cross(&lever);
            c.fixed_rows_mut::<3>(0).copy_from(&linear);
        }
        let twist = &self.jacobian * &self.rate;
        let to_world = self.world_from_base.rotation;
        TcpState {
            pose,
            velocity: to_world * twist.fixed_rows::<3>(0).into_owned(),
            angular: to_world * twist.fixed_rows::<3>(3).into_owned(),
        }
    }

    /// The [`Drift`] over `[ta, tb]`, the last [`Tcp::state`] taken at `ta`.
    ///
    /// With `R_j` the largest |rate| of joint `j` over the interval, `D_j` the largest
    /// change of its rate, `u_j` the TCP's velocity per unit rate of joint `j` (at most
    /// `c_j`, its reach, long) and `a_j` its angular velocity per unit rate: `u_j` changes
    /// as its axis turns with the other joints and the TCP moves about it,
    /// `|du_j/dt| <= 2 c_j sum f_i R_i + sum c_k R_k` (`f_i` the turn terms; a prismatic
    /// joint's `u_j` only turns, `sum f_i R_i`), and `a_j` turns at most at
    /// `f_j sum f_i R_i`. So over `h = tb - ta` the velocity drifts by at most
    /// `sum |u_j| D_j + h sum R_j |du_j/dt|`, the angular velocity likewise.
    fn drift(&self, travel: &Travel<'_>, ta: f64, tb: f64) -> Drift {
        let trajectory = travel.trajectory();
        let (mut moved, mut turned, mut speed, mut velocity, mut angular) =
            (0.0, 0.0, 0.0, 0.0, 0.0);
        let n = self.reach.len();
        let mut rate_max = vec![0.0; n];
        let mut rate_change = vec![0.0; n];
        for j in 0..n {
            let (lo, hi) = trajectory.velocity_range(j, ta, tb);
            let at = trajectory.value(j, 1, ta);
            rate_max[j] = lo.abs().max(hi.abs());
            rate_change[j] = (hi - at).max(at - lo);
            let deviation = travel.max_deviation(j, ta, tb);
            moved += self.reach[j] * deviation;
            turned += self.turn[j] * deviation;
            speed += self.reach[j] * rate_max[j];
        }
        let turning: f64 = self.turn.iter().zip(&rate_max).map(|(f, r)| f * r).sum();
        let h = tb - ta;
        for j in 0..n {
            let u = self.jacobian.fixed_slice::<3, 1>(0, j).norm();
            let a = self.jacobian.fixed_slice::<3, 1>(3, j).norm();
            let du = if self.turn[j] > 0.0 {
                2.0 * self.reach[j] * turning + speed
            } else {
                turning
            };
            velocity += u * rate_change[j] + rate_max[j] * du * h;
            angular += a * rate_change[j] + rate_max[j] * self.turn[j] * turning * h;
        }
        Drift {
            moved,
            turned,
            speed,
            velocity,
            angular,
        }
    }
}

/// A bound and the largest value measured.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Deviation {
    /// Certified: no instant exceeds it.
    pub certified: f64,
    /// The largest measured at an instant (the truth lies between the two).
    pub measured: f64,
    /// The tolerance.
    pub tolerance: f64,
}

/// What [`certify`] found for one linear move.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LineCertificate {
    /// Distance of the TCP from the segment, metres.
    pub position: Deviation,
    /// Angle of the TCP's orientation from the shortest arc, radians.
    pub orientation: Deviation,
    /// An upper bound on the TCP's speed along the move, m/s.
    pub tcp_speed_bound: f64,
    /// The largest TCP speed measured at an instant, m/s.
    pub tcp_speed_measured: f64,
    /// Within the tolerance at every instant (proven).
    pub within: bool,
    /// Where not: the time interval whose bound exceeds the tolerance (where it could
    /// not be refined within), seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outside: Option<[f64; 2]>,
}

/// An interval of the refinement with its bounds.
#[derive(Clone, Copy, Debug)]
struct Interval {
    t: f64,
    h: f64,
    position: f64,
    orientation: f64,
    speed: f64,
}

/// An interval and a rank no lower than its current one.
struct Ranked(f64, Interval);

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Splits of intervals [`certify`] may make for one move.
const CERTIFY_BUDGET: usize = 20_000;

/// The deviation bounds are refined until they are within this factor of the largest
/// deviation measured (or under 1% of the tolerance).
const BOUND_FACTOR: f64 = 1.9;

/// The speed bound is refined until it is within this factor of the largest speed
/// measured.
const SPEED_SLACK: f64 = 1.05;

/// The certified deviation of `trajectory` over `[ta, tb]` from `line`, and its speed.
///
/// Over an interval `[t, t + h]`, from the state at `t` (position error `e`, velocity `v`,
/// orientation error `o`, angular velocity `w`) and bounds on how far `v` and `w` can
/// drift over it (`drift_v`, `drift_w`, from the joints' travel, rates and
/// accelerations), each the smaller of two bounds:
///
/// - position: `e + moved`, or `max(e, dist(p + v h)) + h drift_v` (the distance from
///   the segment of the point moving at `v` is convex in time, so its largest is at an
///   end; the TCP strays from that point by at most `h drift_v`);
/// - orientation: `o + turned`, or `o + h (|w| + drift_w)`;
/// - speed: `speed`, or `|v| + drift_v`.
///
/// Intervals are halved, the one whose bound is furthest beyond its goal first, until
/// every bound meets its goal (the position and orientation bounds within the tolerance
/// and within 1.9 times the largest deviation measured, the speed within 5% of
/// the largest measured), a deviation beyond the tolerance is measured, or
/// 20,000 splits are made.
pub fn certify(
    tcp: &mut Tcp<'_>,
    trajectory: &Trajectory,
    (ta, tb): (f64, f64),
    line: &Line,
    tolerance: &LinearTolerance,
) -> LineCertificate {
    // The largest position error, orientation error and speed measured.
    let mut worst = [0.0_f64; 3];
    let travel = Travel::new(trajectory);
    let make = |tcp: &mut Tcp<'_>, t: f64, h: f64, worst: &mut [f64; 3]| {
        let s = tcp.state(trajectory, t);
        let drift = tcp.drift(&travel, t, t + h);
        let p = s.pose.translation.vector;
        let e = line.position_error(&p);
        let o = line.orientation_error(&s.pose.rotation);
        let speed = s.velocity.norm();
        for (w, v) in worst.iter_mut().zip([e, o, speed]) {
            *w = w.max(v);
        }
        let ahead = line.position_error(&(p + s.velocity * h));
        Interval {
            t,
            h,
            position: (e + drift.moved).min(e.max(ahead) + h * drift.velocity),
            orientation: (o + drift.turned).min(o + h * (s.angular.norm() + drift.angular)),
            speed: drift.speed.min(speed + drift.velocity),
        }
    };
    // Goals of BOUND_FACTOR (not 2) times the worst measured keep the bounds within twice
    // the deviation where a finer sampling finds a slightly larger one.
    let rank = |i: &Interval, worst: &[f64; 3]| {
        let goal_p = tolerance
            .position
            .min((BOUND_FACTOR * worst[0]).max(0.01 * tolerance.position));
        let goal_o = tolerance
            .orientation
            .min((BOUND_FACTOR * worst[1]).max(0.01 * tolerance.orientation));
        (i.position / goal_p)
            .max(i.orientation / goal_o)
            .max(i.speed / (SPEED_SLACK * worst[2]).max(1e-9))
    };
    // Start from the trajectory's own pieces over the move.
    let mut cuts: Vec<f64> = std::iter::once(ta)
        .chain(
            trajectory
                .breaks()
                .iter()
                .copied()
                .filter(|&b| b > ta && b < tb),
        )
        .chain(std::iter::once(tb))
        .collect();
    cuts.dedup();
    let mut heap: BinaryHeap<Ranked> = BinaryHeap::with_capacity(2 * cuts.len());
    for w in cuts.windows(2) {
        let i = make(tcp, w[0], w[1] - w[0], &mut worst);
        heap.push(Ranked(f64::INFINITY, i));
    }
    make(tcp, tb, 0.0, &mut worst);
    let mut outside = None;
    let mut splits = 0;
    // The interval furthest beyond its goal first. Ranks only fall as the worst measured
    // grows, so a stored rank bounds the current one: the top is recomputed, and is the
    // furthest when it still ranks above the next stored one.
    while let Some(Ranked(_, top)) = heap.pop() {
        let r = rank(&top, &worst);
        if heap.peek().is_some_and(|next| next.0 > r) {
            heap.push(Ranked(r, top));
            continue;
        }
        if r <= 1.0 || splits == CERTIFY_BUDGET {
            heap.push(Ranked(r, top));
            break;
        }
        if worst[0] > tolerance.position || worst[1] > tolerance.orientation {
            // A measured deviation beyond the tolerance: no refinement can help.
            outside = Some([top.t, top.t + top.h]);
            heap.push(Ranked(r, top));
            break;
        }
        splits += 1;
        let half = 0.5 * top.h;
        for t in [top.t, top.t + half] {
            let i = make(tcp, t, half, &mut worst);
            heap.push(Ranked(rank(&i, &worst), i));
        }
    }
    let intervals: Vec<Interval> = heap.into_iter().map(|r| r.1).collect();
    let bound =
        |f: fn(&Interval) -> f64, measured: f64| intervals.iter().map(f).fold(measured, f64::max);
    let certified_p = bound(|i| i.position, worst[0]);
    let certified_o = bound(|i| i.orientation, worst[1]);
    let within = certified_p <= tolerance.position && certified_o <= tolerance.orientation;
    if !within && outside.is_none() {
        outside = intervals
            .iter()
            .find(|i| i.position > tolerance.position || i.orientation > tolerance.orientation)
            .map(|i| [i.t, i.t + i.h]);
    }
    LineCertificate {
        position: Deviation {
            certified: certified_p,
            measured: worst[0],
            tolerance: tolerance.position,
        },
        orientation: Deviation {
            certified: certified_o,
            measured: worst[1],
            tolerance: tolerance.orientation,
        },
        tcp_speed_bound: bound(|i| i.speed, worst[2]),
        tcp_speed_measured: worst[2],
        within,
        outside,
    }
}

/// `T_world_base`: where the chain's base link sits in the world (the links above the
/// base hold still, so the zero configuration shows it).
pub fn world_from_base(robot: &Robot, world_from_root: &Isometry) -> Isometry {
    let mut ws = robot.workspace();
    robot.forward(&vec![0.0; robot.dof()], &mut ws);
    world_from_root * ws.link_pose(robot.chain().base)
}
