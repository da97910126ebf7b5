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
//!
//! ```no_run
//! use loadplan_planner::{Task, plan};
//! let task = Task::load("scenes/loading_task.toml".as_ref())?;
//! let result = plan(&task);
//! match &result.trajectory {
//!     Some(q) => println!("{:.3} s, certified clear", q.duration()),
//!     None => println!("failed: {:?}", result.report.failure),
//! }
//! # Ok::<(), loadplan_planner::TaskError>(())
//! ```
//!
//! [`inputs`] is how the command line and the Python package load a robot, its SRDF, a
//! scene and a trajectory file.

pub mod choose;
pub mod effort;
mod error;
pub mod inputs;
pub mod linear;
pub mod nearest;
pub mod pipeline;
pub mod regress;
pub mod rrt;
pub mod self_pairs;
pub mod task;
pub mod track;

pub use error::TaskError;
pub use pipeline::{Plan, PlanReport, plan};
pub use task::{Key, KeyTarget, Task, Timing};
