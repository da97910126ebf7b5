//! Errors of robot loading. Every error names the file and, where it is known, the line
//! and the element, and says what to do about it.

use crate::Location;
use std::path::{Path, PathBuf};

/// What is wrong with an input file other than the robot model (a scene, an SRDF, a
/// task); every message names the file and the element and says what to do. All
/// variants describe bad input (exit code 2 at the command line).
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be parsed.
    #[error("{at}: {message}")]
    Parse {
        /// File and line.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// An element is invalid.
    #[error("{}: {element}: {message}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The element, for example `obstacle 'rack'` or `key 'pick'`.
        element: String,
        /// What is wrong and what to do.
        message: String,
    },
}

impl FileError {
    /// Reads the file at `path` whole, as text.
    pub fn read_text(path: &Path) -> Result<String, FileError> {
        std::fs::read_to_string(path).map_err(|source| FileError::Read {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Parses `text`, the contents of the TOML file at `path`, into a `T`; the error
    /// names the line.
    pub fn parse_toml<T: serde::de::DeserializeOwned>(
        path: &Path,
        text: &str,
    ) -> Result<T, FileError> {
        toml::from_str(text).map_err(|e| FileError::Parse {
            at: Location::at_offset(path, text, e.span().map(|s| s.start)),
            message: e.message().to_string(),
        })
    }
}

/// Everything that can go wrong while loading a robot model. All variants describe bad
/// input (exit code 2 at the command line).
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A file could not be read.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file is not well-formed XML.
    #[error("{at}: malformed XML: {message}")]
    Xml {
        /// Where the parser stopped.
        at: Location,
        /// The parser's message.
        message: String,
    },
    /// An element of the URDF is invalid: a missing or non-finite number, a bad joint
    /// type, a broken tree, and so on.
    #[error("{at}: {element}: {message}")]
    Invalid {
        /// Where the element is.
        at: Location,
        /// The element, for example `<joint name="joint_2">`.
        element: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// A mesh named by a `<mesh>` element is missing or unreadable.
    #[error("{at}: {element}: mesh '{uri}': {message}")]
    Mesh {
        /// Where the `<mesh>` element is.
        at: Location,
        /// The element that holds the mesh, for example `<link name="link_1"> <collision>`.
        element: String,
        /// The `filename` attribute as written.
        uri: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// A `package://NAME/...` URI names a package that none of the search paths holds.
    #[error(
        "{at}: {element}: mesh '{uri}': package '{}' not found; searched: {}. \
         Give the folder that holds it with --package-path DIR or add it to ROS_PACKAGE_PATH",
        .missing.package,
        searched_list(&.missing.searched)
    )]
    Package {
        /// Where the `<mesh>` element is.
        at: Location,
        /// The element that holds the mesh.
        element: String,
        /// The `filename` attribute as written.
        uri: String,
        /// The package and the search paths tried.
        missing: Box<crate::geometry::UnresolvedPackage>,
    },
    /// A link named on the command line or in a file does not exist.
    #[error("{}: no link named '{name}' for the {role}; the links are: {available}", .path.display())]
    UnknownLink {
        /// The URDF.
        path: PathBuf,
        /// What the link was for (`tip`, `base`).
        role: &'static str,
        /// The name given.
        name: String,
        /// The link names of the model, comma separated.
        available: String,
    },
    /// The planning chain cannot be chosen without help.
    #[error("{}: {message}", .path.display())]
    Chain {
        /// The URDF.
        path: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
    /// A xacro description cannot be expanded.
    #[error(transparent)]
    Xacro(#[from] crate::xacro::XacroError),
    /// A joint-limits file is invalid.
    #[error("{at}: {message}")]
    Limits {
        /// The limits file (and line, when known).
        at: Location,
        /// What is wrong and what to do.
        message: String,
    },
}

fn searched_list(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        "no search paths (none given and ROS_PACKAGE_PATH is unset)".to_string()
    } else {
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    }
}
