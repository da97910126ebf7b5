//! A place in an input file, for messages: the file and, when known, the line.

use std::fmt;
use std::path::{Path, PathBuf};

/// A place in an input file: the file and, when known, the 1-based line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file, as the user named it (or as it was resolved).
    pub path: PathBuf,
    /// 1-based line number, when the element's position is known.
    pub line: Option<u32>,
}

impl Location {
    /// A location in `path` at `line`.
    pub fn new(path: &Path, line: Option<u32>) -> Self {
        Self {
            path: path.to_path_buf(),
            line,
        }
    }

    /// The location in `path` of byte `offset` of `text`, the file's contents; `None`
    /// when the parser gave no position.
    pub fn at_offset(path: &Path, text: &str, offset: Option<usize>) -> Self {
        let line = offset.map(|offset| {
            let upto = &text[..offset.min(text.len())];
            u32::try_from(upto.matches('\n').count() + 1).unwrap_or(u32::MAX)
        });
        Self::new(path, line)
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}", self.path.display()),
            None => write!(f, "{}", self.path.display()),
        }
    }
}
