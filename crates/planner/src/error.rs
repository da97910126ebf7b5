//! Errors of task loading: bad input, exit code 2 at the command line.

use loadplan_robot::Location;
use std::path::PathBuf;

/// What is wrong with a task file or what it names; every message names the file, the
/// element and what to do.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The task file could not be read.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The task file is not valid TOML for a task.
    #[error("{at}: {message}")]
    Parse {
        /// File and line.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// An element of the task is invalid.
    #[error("{}: {element}: {message}", .path.display())]
    Invalid {
        /// The task file.
        path: PathBuf,
        /// The element, for example `key 'pick'`.
        element: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// The robot (URDF, meshes, limits) is invalid.
    #[error(transparent)]
    Robot(#[from] loadplan_robot::RobotError),
    /// The scene or SRDF is invalid.
    #[error(transparent)]
    Scene(#[from] loadplan_collision::SceneError),
}
