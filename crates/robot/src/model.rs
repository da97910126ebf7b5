//! The immutable robot model: links, joints, limits, collision geometry and the planning
//! chain. Built once by [`Robot::load`](crate::Robot::load); algorithms read it and
//! write only to their own workspaces.

use crate::Isometry;
use crate::geometry::{CollisionGeometry, Visual};
use k::nalgebra as na;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The kind of a joint, as in URDF. Floating and planar joints are refused at load time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about the axis, position limits in radians.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis, position limits in metres.
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// True for the kinds that move (revolute, continuous, prismatic).
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// True for rotation (revolute and continuous).
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }

    /// The URDF name of the kind.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// A joint that follows another: `value = multiplier * value(joint) + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// Index of the followed joint in [`Robot::joints`].
    pub joint: usize,
    /// Multiplier (URDF default 1).
    pub multiplier: f64,
    /// Offset in radians or metres (URDF default 0).
    pub offset: f64,
}

/// Limits of one joint. Positions in rad (m for prismatic joints), velocity in rad/s
/// (m/s), acceleration in rad/s^2 (m/s^2), jerk in rad/s^3 (m/s^3), effort in N m (N). A
/// continuous joint has infinite position limits; a limit that is not given anywhere is
/// infinite (an effort of 0 in a URDF, as ROS-Industrial files write it, means unknown:
/// infinite).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointLimits {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest |velocity|.
    pub velocity: f64,
    /// Largest |acceleration|.
    pub acceleration: f64,
    /// Largest |jerk|.
    pub jerk: f64,
    /// Largest |torque| (|force| for prismatic joints).
    pub effort: f64,
}

impl JointLimits {
    /// True when `position` is within `[lower, upper]`, allowing `tolerance` either side.
    pub fn contains(&self, position: f64, tolerance: f64) -> bool {
        position >= self.lower - tolerance && position <= self.upper + tolerance
    }

    /// The middle of the position range; 0 when either end is unlimited.
    pub fn middle(&self) -> f64 {
        if self.lower.is_finite() && self.upper.is_finite() {
            0.5 * (self.lower + self.upper)
        } else {
            0.0
        }
    }

    /// The range to draw positions from: `[lower, upper]`, or one turn about 0 (`[-pi,
    /// pi]`) when either end is unlimited (a continuous joint).
    pub fn sampling_range(&self) -> (f64, f64) {
        if self.lower.is_finite() && self.upper.is_finite() {
            (self.lower, self.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        }
    }
}

/// One joint of the model, connecting a parent link to a child link.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name from the URDF.
    pub name: String,
    /// Kind from the URDF.
    pub kind: JointKind,
    /// Index of the parent link in [`Robot::links`].
    pub parent: usize,
    /// Index of the child link in [`Robot::links`].
    pub child: usize,
    /// `T_parent_joint`: the joint frame in the parent link's frame, from `<origin>`. At
    /// position 0 the child link's frame is the joint frame.
    pub origin: Isometry,
    /// Unit axis of motion in the joint frame (URDF default x).
    pub axis: na::Unit<na::Vector3<f64>>,
    /// Position, velocity, acceleration and jerk limits.
    pub limits: JointLimits,
    /// Set when the joint follows another joint.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// `T_parent_child` with the joint at `value` (radians, or metres for a prismatic
    /// joint; ignored by a fixed one): the origin, then the turn about or the slide along
    /// the axis.
    #[inline]
    pub fn in_parent(&self, value: f64) -> Isometry {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Isometry::from_parts(
                self.origin.translation,
                self.origin.rotation * na::UnitQuaternion::from_axis_angle(&self.axis, value),
            ),
            JointKind::Prismatic => {
                self.origin * na::Translation3::from(self.axis.into_inner() * value)
            }
            JointKind::Fixed => self.origin,
        }
    }
}

/// The mass properties of a rigid body: its mass (kg), its centre of mass and its
/// rotational inertia about the centre of mass (kg m^2), both in the body's link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass, kg (positive for a real body; see [`Inertial::doubt`]).
    pub mass: f64,
    /// The centre of mass in the link frame, metres.
    pub com: na::Vector3<f64>,
    /// The inertia tensor about the centre of mass, axes of the link frame, kg m^2
    /// (symmetric; for a real body positive semi-definite, its principal moments obeying
    /// the triangle inequality: see [`Inertial::doubt`]).
    pub inertia: na::Matrix3<f64>,
}

/// Principal moments below `-MOMENT_TOLERANCE` times the largest are rounding of zero
/// (files print their tensors with a few decimals).
const MOMENT_TOLERANCE: f64 = 1e-9;

/// How far the principal moments may break the triangle inequality, relative to their
/// sum (for files printed with six decimals).
const TRIANGLE_TOLERANCE: f64 = 1e-6;

impl Inertial {
    /// What no rigid body has about these mass properties, if anything: a negative mass,
    /// an inertia tensor that is not positive semi-definite (a principal moment below
    /// -1e-9 times the largest: less is rounding of zero), or principal moments that break
    /// the triangle inequality (the two smaller adding up to less than the largest, by
    /// more than 1e-6 of their sum). A sentence, or `None` when they are possible.
    pub fn doubt(&self) -> Option<String> {
        if self.mass < 0.0 {
            return Some(format!("the mass is negative ({} kg)", self.mass));
        }
        let mut moments: Vec<f64> = self
            .inertia
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        moments.sort_by(f64::total_cmp);
        let largest = moments[2].abs().max(moments[0].abs());
        if moments[0] < -MOMENT_TOLERANCE * largest {
            return Some(format!(
                "the inertia tensor is not positive definite (principal moments {moments:?} kg m^2)"
            ));
        }
        let sum: f64 = moments.iter().map(|m| m.max(0.0)).sum();
        if moments[0] + moments[1] < moments[2] - TRIANGLE_TOLERANCE * sum {
            return Some(format!(
                "no rigid body has the principal moments {moments:?} kg m^2: the two smaller must add up to at least the largest"
            ));
        }
        None
    }

    /// The same body with `other` rigidly added (masses summed, centre of mass averaged,
    /// inertias moved to the common centre by the parallel axis theorem).
    pub fn combined(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shifted = |b: &Inertial| {
            let d = b.com - com;
            b.inertia + b.mass * (na::Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Inertial {
            mass,
            com,
            inertia: shifted(self) + shifted(other),
        }
    }

    /// The same body expressed in a frame placed at `T_new_old` (`pose` maps coordinates
    /// in the body's frame to the new frame).
    pub fn transformed(&self, pose: &Isometry) -> Inertial {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        Inertial {
            mass: self.mass,
            com: (pose * na::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// One link of the model.
#[derive(Clone, Debug)]
pub struct Link {
    /// Name from the URDF.
    pub name: String,
    /// Index of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Collision geometry, one entry per `<collision>` element, in file order.
    pub collision: Vec<CollisionGeometry>,
    /// What viewers draw, one entry per `<visual>` element, in file order (never checked
    /// for collision; meshes are not read until a viewer asks).
    pub visual: Vec<Visual>,
    /// Mass properties from `<inertial>`, when the link has them; `None` for a massless
    /// link (no `<inertial>`, or a mass of 0).
    pub inertial: Option<Inertial>,
}

/// The planning chain: the joints from a base link down to a tip link.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// Index of the base link; poses of the tip are expressed in its frame.
    pub base: usize,
    /// Index of the tip link.
    pub tip: usize,
    /// Every joint on the path from base to tip, base first.
    pub joints: Vec<usize>,
    /// The joints the planner commands, base first: the movable, non-mimic joints of
    /// [`Chain::joints`]. A joint vector `q` has one entry per active joint, in this order.
    pub active: Vec<usize>,
}

/// A loaded robot. Immutable: kinematics run on a [`FkWorkspace`](crate::FkWorkspace).
#[derive(Clone, Debug)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) source: PathBuf,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) root: usize,
    /// Joint indices such that every joint comes after the joint of its parent link.
    pub(crate) joint_order: Vec<usize>,
    pub(crate) chain: Chain,
    /// Positions of the joints that are neither active nor mimic (held still), by joint
    /// index; 0 for all others.
    pub(crate) held: Vec<f64>,
    /// Mimic joints, each after the joint it follows when that is a mimic too.
    pub(crate) mimic_order: Vec<usize>,
    /// The chain alone, for [`Robot::chain_forward`](crate::Robot::chain_forward).
    pub(crate) chain_kinematics: crate::chain::ChainKinematics,
    pub(crate) notes: Vec<String>,
    /// The document as read, in urdf-rs's types (shared by clones).
    pub(crate) description: std::sync::Arc<urdf_rs::Robot>,
}

impl Robot {
    /// The `name` attribute of `<robot>`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF file the model came from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// All links, in file order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// True when `other` moves as this robot does: the same joints (kinds, frames, axes,
    /// limits, mimics), root, planning chain and held positions, which is all that forward
    /// and inverse kinematics read (names of links and geometry aside).
    pub fn same_kinematics(&self, other: &Robot) -> bool {
        self.root == other.root
            && self.joints == other.joints
            && self.chain == other.chain
            && self.held == other.held
    }

    /// All joints, in file order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Index of the root link (the one link that is no joint's child).
    pub fn root(&self) -> usize {
        self.root
    }

    /// The planning chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Number of active joints of the planning chain.
    pub fn dof(&self) -> usize {
        self.chain.active.len()
    }

    /// Names of the active joints, in joint-vector order.
    pub fn active_joint_names(&self) -> Vec<&str> {
        self.chain
            .active
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// The active joints, in joint-vector order.
    pub fn active_joints(&self) -> impl ExactSizeIterator<Item = &Joint> + '_ {
        self.chain.active.iter().map(|&j| &self.joints[j])
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Things the loader decided that the user should know: joints held still, limits
    /// taken from defaults, limits overridden by a limits file, and what is doubtful
    /// about the file's physics (massless links, impossible inertias, unknown velocity
    /// limits), each with its file, line and element.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The model with `notes` added to its [`Robot::notes`]: what reading its
    /// description reported (xacro's warnings, for an expanded description).
    pub fn with_notes(mut self, notes: impl IntoIterator<Item = String>) -> Robot {
        self.notes.extend(notes);
        self
    }

    /// The URDF as read, in urdf-rs's types (what the `k` crate builds its chain from).
    pub fn description(&self) -> &urdf_rs::Robot {
        &self.description
    }

    /// The joints on the path from the root link down to `link`, root first.
    pub fn joints_to_link(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut current = link;
        while let Some(j) = self.links[current].parent_joint {
            path.push(j);
            current = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// True when every entry of `q` is within its joint's position limits (with
    /// `tolerance`). `q` must have [`Robot::dof`] entries.
    pub fn within_limits(&self, q: &[f64], tolerance: f64) -> bool {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        self.active_joints()
            .zip(q)
            .all(|(j, &x)| j.limits.contains(x, tolerance))
    }
}

/// Which active joint drives joint `j`, times what, plus what: an active joint drives
/// itself; a mimic joint follows its joint; any other joint holds its value.
pub(crate) fn drive(
    joints: &[Joint],
    chain: &Chain,
    held: &[f64],
    j: usize,
) -> (Option<usize>, f64, f64) {
    if let Some(column) = chain.active.iter().position(|&a| a == j) {
        return (Some(column), 1.0, 0.0);
    }
    match &joints[j].mimic {
        Some(m) => {
            let (column, a, b) = drive(joints, chain, held, m.joint);
            (column, m.multiplier * a, m.multiplier * b + m.offset)
        }
        None => (None, 0.0, held[j]),
    }
}
