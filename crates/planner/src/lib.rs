//! # loadplan-planner
//!
//! The main job of loadplan: a [`Task`] (a robot, a scene, the carried column, key poses
//! in order) becomes a trajectory that passes every key pose, is smooth, respects every
//! joint limit and is certified collision-free for every instant, or a report that says
//! why not ([`plan`]). [`regress`] runs a folder of tasks against their expectations.
//!
//! Frames: key poses place the TCP (the tip link composed with the task's tool offset)
//! in the world (scene) frame; joint vectors are in the robot's active-joint order.
//! Metres, radians, seconds.

pub mod choose;
pub mod effort;
mod error;
pub mod inputs;
pub mod linear;
pub mod pipeline;
pub mod regress;
pub mod rrt;
pub mod task;
pub mod track;

pub use error::TaskError;
pub use pipeline::{Plan, PlanReport, plan};
pub use task::{Key, KeyTarget, Task, Timing};
