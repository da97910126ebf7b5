//! Rigid-body dynamics on the FK workspace: inverse dynamics by the recursive
//! Newton-Euler algorithm ([`Dynamics::inverse_dynamics`], one pass out from the root for
//! velocities and accelerations, one pass back for forces), the joint-space mass matrix
//! by the composite rigid body algorithm ([`Dynamics::mass_matrix`], a second algorithm
//! that checks the first: `M q'' = tau(q, 0, q'') - tau(q, 0, 0)`), and the potential
//! energy.
//!
//! Conventions: everything is expressed in the frame of the URDF's root link (the world
//! of the planner when the robot sits at the identity; callers give gravity in that
//! frame, m/s^2). Joint values, velocities and accelerations are per active joint (rad,
//! rad/s, rad/s^2; m... for prismatic joints); torques are per active joint, N m (N for
//! prismatic joints), the effort the joint's motor applies. A mimic joint's torque
//! counts, times its multiplier, toward the joint it follows (virtual work); a held
//! joint does not move. Links without `<inertial>` (or with a mass of 0) are massless;
//! mass properties that no rigid body has are used as given, with
//! [`Dynamics::warnings`]; extra loads (the carried column) are rigid additions to their
//! links. Nothing is allocated per call.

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
    /// The joints the Newton-Euler passes take, in topological order (each after its
    /// parent link's joint), with what the passes need of them: those with some mass at
    /// or below their child that some moving joint carries (the others add exactly
    /// nothing to any torque).
    passes: Vec<Step>,
    /// The links with mass that some moving joint carries.
    carried: Vec<usize>,
}

/// A joint as the Newton-Euler passes use it.
#[derive(Clone, Copy, Debug)]
struct Step {
    parent: usize,
    child: usize,
    kind: JointKind,
    /// The axis in the child link's frame.
    axis: V3,
    drive: Option<(usize, f64)>,
}

/// Scratch space of [`Dynamics`]: forward kinematics and per-link motion and forces.
#[derive(Clone, Debug)]
pub struct DynamicsWorkspace {
    fk: FkWorkspace,
    /// Per link: its rotation in the root frame, and the axis of the joint above it (root
    /// frame), both of the configuration `placed_at`.
    rotation: Vec<na::Matrix3<f64>>,
    axis: Vec<V3>,
    angular_velocity: Vec<V3>,
    angular_acceleration: Vec<V3>,
    linear_acceleration: Vec<V3>,
    force: Vec<V3>,
    moment: Vec<V3>,
    composite: Vec<na::Matrix6<f64>>,
    /// The configuration `fk` and `rotation` hold (empty: none yet).
    placed_at: Vec<f64>,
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
        let drive: Vec<Option<(usize, f64)>> = (0..robot.joints.len())
            .map(|j| {
                let (column, factor, _) =
                    crate::chain::drive(&robot.joints, &robot.chain, &robot.held, j);
                column.map(|c| (c, factor))
            })
            .collect();
        let ancestors = (0..robot.joints.len())
            .map(|j| {
                robot
                    .joints_to_link(robot.joints[j].child)
                    .into_iter()
                    .filter(|&k| drive[k].is_some())
                    .collect()
            })
            .collect();
        let steps: Vec<Step> = robot
            .joint_order
            .iter()
            .map(|&j| {
                let joint = &robot.joints[j];
                Step {
                    parent: joint.parent,
                    child: joint.child,
                    kind: joint.kind,
                    axis: joint.axis.into_inner(),
                    drive: drive[j],
                }
            })
            .collect();
        let carried_link = |l: usize| robot.joints_to_link(l).iter().any(|&j| drive[j].is_some());
        // Whether some mass sits at or below each link: leaves first.
        let mut mass_below: Vec<bool> = bodies.iter().map(Option::is_some).collect();
        for step in steps.iter().rev() {
            mass_below[step.parent] |= mass_below[step.child];
        }
        let passes = steps
            .into_iter()
            .filter(|step| mass_below[step.child] && carried_link(step.child))
            .collect();
        let carried = (0..robot.links.len())
            .filter(|&l| bodies[l].is_some() && carried_link(l))
            .collect();
        Self {
            robot,
            bodies,
            drive,
            ancestors,
            passes,
            carried,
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
            rotation: vec![na::Matrix3::identity(); links],
            axis: vec![V3::zeros(); links],
            angular_velocity: vec![V3::zeros(); links],
            angular_acceleration: vec![V3::zeros(); links],
            linear_acceleration: vec![V3::zeros(); links],
            force: vec![V3::zeros(); links],
            moment: vec![V3::zeros(); links],
            composite: vec![na::Matrix6::zeros(); links],
            placed_at: Vec::new(),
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
        assert!(
            qd.len() == n && qdd.len() == n && tau.len() == n,
            "vector lengths"
        );
        self.place(q, ws);
        // Links no moving joint carries rest with the root; the base accelerates
        // upward, so gravity acts on every body.
        ws.angular_velocity.fill(V3::zeros());
        ws.angular_acceleration.fill(V3::zeros());
        ws.linear_acceleration.fill(-gravity);
        for step in &self.passes {
            let (p, c) = (step.parent, step.child);
            let r = ws.fk.link_pose(c).translation.vector - ws.fk.link_pose(p).translation.vector;
            let (rate, acceleration) = step.drive.map_or((0.0, 0.0), |(column, factor)| {
                (factor * qd[column], factor * qdd[column])
            });
            let s = ws.axis[c];
            let (w, dw) = (ws.angular_velocity[p], ws.angular_acceleration[p]);
            let mut a = ws.linear_acceleration[p] + dw.cross(&r) + w.cross(&w.cross(&r));
            let (mut w_c, mut dw_c) = (w, dw);
            match step.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    w_c += s * rate;
                    dw_c += s * acceleration + w.cross(&(s * rate));
                }
                JointKind::Prismatic => {
                    a += s * acceleration + 2.0 * w.cross(&(s * rate));
                }
                JointKind::Fixed => {}
            }
            ws.angular_velocity[c] = w_c;
            ws.angular_acceleration[c] = dw_c;
            ws.linear_acceleration[c] = a;
        }
        // Each carried body's inertial force and moment about its link's origin, computed
        // in the link frame (where its inertia is constant) and turned back into the root
        // frame.
        ws.force.fill(V3::zeros());
        ws.moment.fill(V3::zeros());
        for &l in &self.carried {
            let b = self.bodies[l].as_ref().expect("carried links have mass");
            let rt = ws.rotation[l].transpose();
            let w = rt * ws.angular_velocity[l];
            let dw = rt * ws.angular_acceleration[l];
            let a = rt * ws.linear_acceleration[l];
            let c = b.com;
            let f = b.mass * (a + dw.cross(&c) + w.cross(&w.cross(&c)));
            let m = b.inertia * dw + w.cross(&(b.inertia * w)) + c.cross(&f);
            ws.force[l] = ws.rotation[l] * f;
            ws.moment[l] = ws.rotation[l] * m;
        }
        self.backward(ws, tau);
    }

    /// The backward pass: each link's force and moment (root frame, about the link's
    /// origin) summed from the leaves in, and each moving joint's share of them along
    /// its axis into `tau`.
    fn backward(&self, ws: &mut DynamicsWorkspace, tau: &mut [f64]) {
        tau.fill(0.0);
        for step in self.passes.iter().rev() {
            let (p, c) = (step.parent, step.child);
            if let Some((column, factor)) = step.drive {
                let effort = if step.kind == JointKind::Prismatic {
                    ws.axis[c].dot(&ws.force[c])
                } else {
                    ws.axis[c].dot(&ws.moment[c])
                };
                tau[column] += factor * effort;
            }
            let r = ws.fk.link_pose(c).translation.vector - ws.fk.link_pose(p).translation.vector;
            let (f, m) = (ws.force[c], ws.moment[c]);
            ws.force[p] += f;
            ws.moment[p] += m + r.cross(&f);
        }
    }

    /// The link poses, rotations and joint axes of `q` in `ws`, computed unless `ws` holds them
    /// already (the torques and the gravity torques of one state share them).
    fn place(&self, q: &[f64], ws: &mut DynamicsWorkspace) {
        if ws.placed_at.as_slice() == q {
            return;
        }
        self.robot.forward(q, &mut ws.fk);
        for step in &self.passes {
            let rotation = *ws
                .fk
                .link_pose(step.child)
                .rotation
                .to_rotation_matrix()
                .matrix();
            ws.rotation[step.child] = rotation;
            ws.axis[step.child] = rotation * step.axis;
        }
        ws.placed_at.clear();
        ws.placed_at.extend_from_slice(q);
    }

    /// The torques that hold the robot still at `q` under `gravity` (root frame): the
    /// Newton-Euler passes with no motion, where every body's force is its weight held
    /// up, `-m g`, acting at its centre of mass, so only the backward pass remains.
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
        assert_eq!(tau.len(), self.robot.dof(), "vector lengths");
        self.place(q, ws);
        ws.force.fill(V3::zeros());
        ws.moment.fill(V3::zeros());
        for &l in &self.carried {
            let b = self.bodies[l].as_ref().expect("carried links have mass");
            let f = -b.mass * gravity;
            ws.force[l] = f;
            ws.moment[l] = (ws.rotation[l] * b.com).cross(&f);
        }
        self.backward(ws, tau);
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
        self.place(q, ws);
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
        self.place(q, ws);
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
