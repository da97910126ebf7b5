//! Rigid-body dynamics: inverse dynamics by the recursive Newton-Euler algorithm
//! ([`Dynamics::inverse_dynamics`], one pass out from the root for velocities and
//! accelerations, one pass back for forces, each link's in its own frame, the links that
//! joints which do not move hold to a moving link merged into its body), the joint-space
//! mass matrix by the composite rigid body algorithm ([`Dynamics::mass_matrix`], a second
//! algorithm that checks the first: `M q'' = tau(q, 0, q'') - tau(q, 0, 0)`, on forward
//! kinematics), and the potential energy.
//!
//! Conventions: inputs and outputs are expressed in the frame of the URDF's root link
//! (the world of the planner when the robot sits at the identity; callers give gravity in
//! that frame, m/s^2). Joint values, velocities and accelerations are per active joint (rad,
//! rad/s, rad/s^2; m... for prismatic joints); torques are per active joint, N m (N for
//! prismatic joints), the effort the joint's motor applies. A mimic joint's torque
//! counts, times its multiplier, toward the joint it follows (virtual work); a held
//! joint does not move. Links without `<inertial>` (or with a mass of 0) are massless;
//! mass properties that no rigid body has are used as given, with
//! [`Dynamics::warnings`]; extra loads (the carried column) are rigid additions to their
//! links. Nothing is allocated per call.

use crate::Isometry;
use crate::fk::FkWorkspace;
use crate::model::{Inertial, JointKind, Robot};
use k::nalgebra as na;

type V3 = na::Vector3<f64>;

/// A rigid body attached to a link (a carried object), its mass properties in the
/// link's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    /// Index of the link in [`Robot::links`].
    pub link: usize,
    /// Mass properties, link frame.
    pub inertial: Inertial,
}

/// The dynamic model: the robot with its loads. Immutable; computations run on a
/// [`DynamicsWorkspace`].
#[derive(Clone, Debug)]
pub struct Dynamics<'r> {
    robot: &'r Robot,
    /// Per link: its mass properties with the loads added (link frame), if any.
    bodies: Vec<Option<Inertial>>,
    /// Per joint: the active joint that drives it and the factor, `None` when it does not
    /// move.
    drive: Vec<Option<(usize, f64)>>,
    /// Per moving joint: the moving joints on the path from the root to it, itself last.
    ancestors: Vec<Vec<usize>>,
    /// The moving joints the Newton-Euler passes take, in topological order (each after
    /// its parent link's joint), with what the passes need of them: those with some mass
    /// at or below their child (the others add exactly nothing to any torque). Links that
    /// joints which do not move hold to a moving link ride with it: their bodies are
    /// merged into its body, their joints' origins into the next moving joints'.
    passes: Vec<Step>,
}

/// A moving joint as the Newton-Euler passes use it.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// The link it hangs from: its parent link, or the moving link that holds that one.
    parent: usize,
    child: usize,
    /// Revolute, continuous or prismatic.
    kind: JointKind,
    /// The axis in the child link's frame.
    axis: V3,
    /// The active joint that drives it and the factor: its value is `factor q[column] +
    /// offset`.
    column: usize,
    factor: f64,
    offset: f64,
    /// The joint's origin in the frame of `parent`: its translation, and its rotation
    /// `R0` split for a turn by `theta` about the axis `s` (Rodrigues):
    /// `R0 Rot(s, theta) = along + cos(theta) across + sin(theta) turn`, with
    /// `along = R0 s s^T`, `across = R0 - along`, `turn = R0 [s]x`.
    translation: V3,
    along: na::Matrix3<f64>,
    across: na::Matrix3<f64>,
    turn: na::Matrix3<f64>,
    /// The child's body with those of the links it holds (its frame), if any has mass.
    body: Option<Inertial>,
    /// When no moving joint carries `parent`: its rotation in the root frame (constant).
    parent_rotation: Option<na::Matrix3<f64>>,
}

/// Scratch space of [`Dynamics`]: forward kinematics and per-link motion and forces.
#[derive(Clone, Debug)]
pub struct DynamicsWorkspace {
    fk: FkWorkspace,
    /// Per link a pass moves: its rotation and origin in the frame of the step's parent.
    joint_rotation: Vec<na::Matrix3<f64>>,
    joint_translation: Vec<V3>,
    /// Per link a pass moves: its motion in its own frame (of its origin).
    angular_velocity: Vec<V3>,
    angular_acceleration: Vec<V3>,
    linear_acceleration: Vec<V3>,
    /// Per link a pass moves: the force and moment (about its origin, its own frame) it
    /// takes from the step's parent.
    force: Vec<V3>,
    moment: Vec<V3>,
    composite: Vec<na::Matrix6<f64>>,
}

impl<'r> Dynamics<'r> {
    /// The dynamics of `robot` carrying `loads`.
    pub fn new(robot: &'r Robot, loads: &[Load]) -> Self {
        let mut bodies: Vec<Option<Inertial>> = robot.links.iter().map(|l| l.inertial).collect();
        for load in loads {
            let body = &mut bodies[load.link];
            *body = Some(match body {
                Some(b) => b.combined(&load.inertial),
                None => load.inertial,
            });
        }
        let motions: Vec<(Option<(usize, f64)>, f64)> = (0..robot.joints.len())
            .map(|j| {
                let (column, factor, offset) =
                    crate::model::drive(&robot.joints, &robot.chain, &robot.held, j);
                (column.map(|c| (c, factor)), offset)
            })
            .collect();
        let drive: Vec<Option<(usize, f64)>> = motions.iter().map(|m| m.0).collect();
        let ancestors = (0..robot.joints.len())
            .map(|j| {
                robot
                    .joints_to_link(robot.joints[j].child)
                    .into_iter()
                    .filter(|&k| drive[k].is_some())
                    .collect()
            })
            .collect();
        let carried_link = |l: usize| robot.joints_to_link(l).iter().any(|&j| drive[j].is_some());
        // Each link's anchor, with the link's pose in the anchor's frame (constant): itself
        // where its joint moves or no moving joint carries it, else its parent's anchor.
        let mut anchor: Vec<(usize, Isometry)> = (0..robot.links.len())
            .map(|l| (l, Isometry::identity()))
            .collect();
        for &j in &robot.joint_order {
            let joint = &robot.joints[j];
            if drive[j].is_none() && carried_link(joint.parent) {
                let (a, pose) = anchor[joint.parent];
                anchor[joint.child] = (a, pose * joint.in_parent(motions[j].1));
            }
        }
        let mut merged: Vec<Option<Inertial>> = vec![None; robot.links.len()];
        for (l, body) in bodies.iter().enumerate() {
            if let Some(b) = body {
                let (a, pose) = &anchor[l];
                let b = b.transformed(pose);
                merged[*a] = Some(merged[*a].map_or(b, |m| m.combined(&b)));
            }
        }
        // Whether some mass sits at or below each link: leaves first.
        let mut mass_below: Vec<bool> = merged.iter().map(Option::is_some).collect();
        for &j in robot.joint_order.iter().rev() {
            let joint = &robot.joints[j];
            mass_below[joint.parent] |= mass_below[joint.child];
        }
        // The links no moving joint carries keep their poses in every configuration.
        let mut fk = robot.workspace();
        robot.forward(&vec![0.0; robot.dof()], &mut fk);
        let passes = robot
            .joint_order
            .iter()
            .filter_map(|&j| {
                let joint = &robot.joints[j];
                let (column, factor) = drive[j]?;
                if !mass_below[joint.child] {
                    return None;
                }
                let (parent, held) = anchor[joint.parent];
                let origin = held * joint.origin;
                let s = joint.axis.into_inner();
                let r0 = *origin.rotation.to_rotation_matrix().matrix();
                let along = r0 * s * s.transpose();
                Some(Step {
                    parent,
                    child: joint.child,
                    kind: joint.kind,
                    axis: s,
                    column,
                    factor,
                    offset: motions[j].1,
                    translation: origin.translation.vector,
                    along,
                    across: r0 - along,
                    turn: r0 * s.cross_matrix(),
                    body: merged[joint.child],
                    parent_rotation: (!carried_link(parent))
                        .then(|| *fk.link_pose(parent).rotation.to_rotation_matrix().matrix()),
                })
            })
            .collect();
        Self {
            robot,
            bodies,
            drive,
            ancestors,
            passes,
        }
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.robot
    }

    /// True when some link (or load) has mass: torques are then more than zero.
    pub fn has_mass(&self) -> bool {
        self.bodies.iter().any(Option::is_some)
    }

    /// Warnings about mass properties that no rigid body has ([`Inertial::doubt`]) on the
    /// links an active joint moves: the torques use them as given (as Pinocchio does),
    /// so they may be wrong. One sentence per link, naming it and what to do.
    pub fn warnings(&self) -> Vec<String> {
        let robot = self.robot;
        robot
            .links
            .iter()
            .enumerate()
            .filter(|&(i, _)| {
                robot
                    .joints_to_link(i)
                    .iter()
                    .any(|&j| self.drive[j].is_some())
            })
            .filter_map(|(_, l)| {
                let doubt = l.inertial?.doubt()?;
                Some(format!(
                    "link '{}': {doubt}; the torques use it as given and may be wrong: correct its <inertial> in {}",
                    l.name,
                    robot.source.display()
                ))
            })
            .collect()
    }

    /// A workspace for this model.
    pub fn workspace(&self) -> DynamicsWorkspace {
        let links = self.robot.links.len();
        DynamicsWorkspace {
            fk: self.robot.workspace(),
            joint_rotation: vec![na::Matrix3::identity(); links],
            joint_translation: vec![V3::zeros(); links],
            angular_velocity: vec![V3::zeros(); links],
            angular_acceleration: vec![V3::zeros(); links],
            linear_acceleration: vec![V3::zeros(); links],
            force: vec![V3::zeros(); links],
            moment: vec![V3::zeros(); links],
            composite: vec![na::Matrix6::zeros(); links],
        }
    }

    /// The joint torques (`tau`, one per active joint) that produce the accelerations
    /// `qdd` at positions `q` and velocities `qd` under `gravity` (root frame, m/s^2; for
    /// example `[0, 0, -9.81]`).
    ///
    /// # Panics
    /// When a vector's length is not [`Robot::dof`].
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: &V3,
        ws: &mut DynamicsWorkspace,
        tau: &mut [f64],
    ) {
        let n = self.robot.dof();
        assert!(qd.len() == n && qdd.len() == n, "vector lengths");
        self.newton_euler(q, Some((qd, qdd)), gravity, ws, tau);
    }

    /// The torques that hold the robot still at `q` under `gravity` (root frame): the
    /// Newton-Euler passes with no motion.
    ///
    /// # Panics
    /// When `q` or `tau` does not have [`Robot::dof`] entries.
    pub fn gravity_torques(
        &self,
        q: &[f64],
        gravity: &V3,
        ws: &mut DynamicsWorkspace,
        tau: &mut [f64],
    ) {
        self.newton_euler(q, None, gravity, ws, tau);
    }

    /// The recursive Newton-Euler passes at `q`, with the joint velocities and
    /// accelerations `rates` (`None`: at rest), each link's motion and forces in its own
    /// frame.
    fn newton_euler(
        &self,
        q: &[f64],
        rates: Option<(&[f64], &[f64])>,
        gravity: &V3,
        ws: &mut DynamicsWorkspace,
        tau: &mut [f64],
    ) {
        let n = self.robot.dof();
        assert!(q.len() == n && tau.len() == n, "vector lengths");
        // Out from the root, each link's motion in its own frame: links no moving joint
        // carries rest with the root, and the base accelerates upward, so gravity acts on
        // every body.
        for step in &self.passes {
            let (p, c) = (step.parent, step.child);
            let value = step.factor * q[step.column] + step.offset;
            let (rate, acceleration) = rates.map_or((0.0, 0.0), |(qd, qdd)| {
                (
                    step.factor * qd[step.column],
                    step.factor * qdd[step.column],
                )
            });
            let (rotation, r) = if step.kind == JointKind::Prismatic {
                let r0 = step.along + step.across;
                (r0, step.translation + r0 * (step.axis * value))
            } else {
                let (sin, cos) = value.sin_cos();
                (
                    step.along + step.across * cos + step.turn * sin,
                    step.translation,
                )
            };
            let (w, dw, a) = match &step.parent_rotation {
                Some(rotation) => (V3::zeros(), V3::zeros(), rotation.tr_mul(&-gravity)),
                None => (
                    ws.angular_velocity[p],
                    ws.angular_acceleration[p],
                    ws.linear_acceleration[p],
                ),
            };
            let a = a + dw.cross(&r) + w.cross(&w.cross(&r));
            let (mut w_c, mut dw_c, mut a_c) = (
                rotation.tr_mul(&w),
                rotation.tr_mul(&dw),
                rotation.tr_mul(&a),
            );
            let s = step.axis;
            if step.kind == JointKind::Prismatic {
                a_c += s * acceleration + 2.0 * w_c.cross(&(s * rate));
            } else {
                dw_c += s * acceleration + w_c.cross(&(s * rate));
                w_c += s * rate;
            }
            // The body's inertial force and moment about the link's origin.
            (ws.force[c], ws.moment[c]) = match &step.body {
                Some(b) => {
                    let k = b.com;
                    let f = b.mass * (a_c + dw_c.cross(&k) + w_c.cross(&w_c.cross(&k)));
                    let m = b.inertia * dw_c + w_c.cross(&(b.inertia * w_c)) + k.cross(&f);
                    (f, m)
                }
                None => (V3::zeros(), V3::zeros()),
            };
            ws.joint_rotation[c] = rotation;
            ws.joint_translation[c] = r;
            ws.angular_velocity[c] = w_c;
            ws.angular_acceleration[c] = dw_c;
            ws.linear_acceleration[c] = a_c;
        }
        // Back from the leaves: each joint's share along its axis, and what its link takes
        // from the parent, turned into the parent's frame.
        tau.fill(0.0);
        for step in self.passes.iter().rev() {
            let (p, c) = (step.parent, step.child);
            let (f, m) = (ws.force[c], ws.moment[c]);
            let effort = if step.kind == JointKind::Prismatic {
                step.axis.dot(&f)
            } else {
                step.axis.dot(&m)
            };
            tau[step.column] += step.factor * effort;
            if step.parent_rotation.is_none() {
                let (rotation, r) = (ws.joint_rotation[c], ws.joint_translation[c]);
                let f_p = rotation * f;
                ws.force[p] += f_p;
                ws.moment[p] += rotation * m + r.cross(&f_p);
            }
        }
    }

    /// The joint-space mass matrix `M(q)` (`out`, dof x dof, symmetric): the kinetic energy
    /// is `q'^T M q' / 2`. Computed by composite rigid bodies, independently of
    /// [`Dynamics::inverse_dynamics`].
    ///
    /// # Panics
    /// When `q` or `out` do not have [`Robot::dof`] entries or columns.
    pub fn mass_matrix(&self, q: &[f64], ws: &mut DynamicsWorkspace, out: &mut na::DMatrix<f64>) {
        let n = self.robot.dof();
        assert!(out.nrows() == n && out.ncols() == n, "a dof x dof matrix");
        let robot = self.robot;
        self.robot.forward(q, &mut ws.fk);
        // Spatial inertia of each body about the root origin, motion vectors (w, v_O).
        for (l, body) in self.bodies.iter().enumerate() {
            ws.composite[l] = match body {
                None => na::Matrix6::zeros(),
                Some(b) => spatial_inertia(&b.transformed(ws.fk.link_pose(l))),
            };
        }
        // Composite inertia of every subtree, leaves first.
        for &j in robot.joint_order.iter().rev() {
            let joint = &robot.joints[j];
            let child = ws.composite[joint.child];
            ws.composite[joint.parent] += child;
        }
        out.fill(0.0);
        for (j, ancestors) in self.ancestors.iter().enumerate() {
            let Some((b, factor_j)) = self.drive[j] else {
                continue;
            };
            let child = robot.joints[j].child;
            let force = ws.composite[child] * self.motion(j, &ws.fk);
            for &i in ancestors {
                let (a, factor_i) = self.drive[i].expect("ancestors move");
                let value = factor_i * factor_j * self.motion(i, &ws.fk).dot(&force);
                out[(a, b)] += value;
                if i != j {
                    out[(b, a)] += value;
                }
            }
        }
    }

    /// The potential energy at `q` under `gravity` (root frame), joules, zero at the root
    /// origin's height: `-sum m g . c`.
    pub fn potential_energy(&self, q: &[f64], gravity: &V3, ws: &mut DynamicsWorkspace) -> f64 {
        self.robot.forward(q, &mut ws.fk);
        self.bodies
            .iter()
            .enumerate()
            .filter_map(|(l, b)| {
                let b = (*b)?;
                let com = ws.fk.link_pose(l) * na::Point3::from(b.com);
                Some(-b.mass * gravity.dot(&com.coords))
            })
            .sum()
    }

    /// The unit motion of moving joint `j` as a spatial vector at the root origin:
    /// `(axis, p x axis)` for rotation about the axis through `p`, `(0, axis)` for a slide.
    fn motion(&self, j: usize, fk: &FkWorkspace) -> na::Vector6<f64> {
        let joint = &self.robot.joints[j];
        let pose = fk.link_pose(joint.child);
        let s = pose.rotation * joint.axis.into_inner();
        let (angular, linear) = if joint.kind == JointKind::Prismatic {
            (V3::zeros(), s)
        } else {
            (s, pose.translation.vector.cross(&s))
        };
        na::Vector6::new(
            angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
        )
    }
}

/// The 6 x 6 spatial inertia about the origin of a body given in that frame (motion
/// vectors `(w, v_O)`, `v_O` the velocity of the body point at the origin): the kinetic
/// energy of motion `V` is `V^T I V / 2`.
fn spatial_inertia(b: &Inertial) -> na::Matrix6<f64> {
    let c = b.com;
    let cross = c.cross_matrix();
    let rotational = b.inertia + b.mass * (na::Matrix3::identity() * c.dot(&c) - c * c.transpose());
    let mut out = na::Matrix6::zeros();
    out.fixed_slice_mut::<3, 3>(0, 0).copy_from(&rotational);
    out.fixed_slice_mut::<3, 3>(0, 3)
        .copy_from(&(b.mass * cross));
    out.fixed_slice_mut::<3, 3>(3, 0)
        .copy_from(&(b.mass * cross.transpose()));
    out.fixed_slice_mut::<3, 3>(3, 3)
        .copy_from(&(b.mass * na::Matrix3::identity()));
    out
}
