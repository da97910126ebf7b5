//! Errors of scene loading and of combining a scene with a robot. All are bad input.

use loadplan_robot::Location;
use std::path::PathBuf;

/// What is wrong with a scene, an SRDF or their combination with the robot; every
/// message names the file and the element and says what to do.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A file could not be read.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be parsed.
    #[error("{at}: {message}")]
    Parse {
        /// Where (file and line).
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// An element is invalid.
    #[error("{}: {element}: {message}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The element, for example `obstacle 'rack'`.
        element: String,
        /// What is wrong and what to do.
        message: String,
    },
}
