//! # loadplan-robot
//!
//! The robot model of loadplan: a URDF (with its collision meshes and an optional limits
//! file) becomes an immutable [`Robot`] with joints, limits, collision geometry and a
//! planning chain from a base link to a tip link. Forward kinematics runs on a reusable
//! [`FkWorkspace`], so hot loops (inverse kinematics, clearance checks) allocate nothing;
//! solvers that need only the tip and its Jacobian use the faster chain-only
//! [`Robot::chain_forward`] on a [`ChainWorkspace`]. [`Dynamics`] adds the links' mass
//! properties (and carried loads): joint torques by recursive Newton-Euler, the mass
//! matrix by composite rigid bodies.
//!
//! Conventions: lengths in metres, angles in radians, time in seconds. A pose `T_a_b`
//! ([`Isometry`]) maps coordinates in frame `b` to frame `a`; link poses from
//! [`Robot::forward`] are `T_root_link`, in the frame of the URDF's root link.
//!
//! ```no_run
//! use loadplan_robot::{LoadOptions, Robot};
//! let robot = Robot::load("robots/loader6/loader6.urdf".as_ref(), &LoadOptions::default())?;
//! let mut ws = robot.workspace();
//! robot.forward(&[0.0; 6], &mut ws);
//! let tool_in_base = robot.tip_pose(&ws);
//! println!("tool0 at {}", tool_in_base.translation.vector);
//! # Ok::<(), loadplan_robot::RobotError>(())
//! ```

pub mod bridge;
mod chain;
pub mod climb;
mod covering;
pub mod decompose;
pub mod dynamics;
mod error;
mod fk;
pub mod geometry;
pub mod hull;
mod lanes;
pub mod limits;
pub mod mass;
mod model;
mod urdf;
pub use loadplan_xacro as xacro;
pub use loadplan_xacro::yaml;

pub use chain::ChainWorkspace;
pub use dynamics::{Dynamics, DynamicsWorkspace, Load};
pub use error::{FileError, RobotError};
pub use fk::FkWorkspace;
pub use geometry::{CollisionGeometry, MeshMode, ShapeSpec, Visual, VisualGeometry};
pub use k::nalgebra;
pub use lanes::{FrameLanes, LinkKinematics, PathStep};
pub use limits::LimitsFile;
pub use loadplan_xacro::Location;
pub use model::{Chain, Inertial, Joint, JointKind, JointLimits, Link, Mimic, Robot};

/// A rigid transform `T_a_b` (rotation and translation, metres): it maps coordinates in
/// frame `b` to coordinates in frame `a`.
pub type Isometry = nalgebra::Isometry3<f64>;

pub use urdf::{LoadOptions, description_notes, is_xacro, read_description};
pub use urdf_rs;
