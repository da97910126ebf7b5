//! Errors of task loading: bad input, exit code 2 at the command line.

use loadplan_robot::{FileError, RobotError};

/// What is wrong with a task file or what it names; every message names the file, the
/// element and what to do.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The task file, the scene or the SRDF is unreadable or invalid.
    #[error(transparent)]
    File(#[from] FileError),
    /// The robot (URDF, meshes, limits) is invalid.
    #[error(transparent)]
    Robot(#[from] RobotError),
}
