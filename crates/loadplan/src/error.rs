//! The command-line error: bad input, exit code 2. Failed plans and checks are results,
//! not errors; commands return exit code 1 for them.

use std::fmt;
use std::process::ExitCode;

/// Bad input: a file that cannot be read or parsed, an argument out of range. Printed as
/// `error: MESSAGE`, exit code 2.
#[derive(Debug)]
pub struct CliError(pub String);

impl CliError {
    /// The exit code for bad input.
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(2)
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Every library error is bad input here (the libraries' errors name the file, the line
/// or element, and what to do): one conversion for all of them. `CliError` is not itself a
/// `std::error::Error`, which keeps this from overlapping `From<T> for T`.
impl<E: std::error::Error> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError(e.to_string())
    }
}

/// What a command returns: its exit code, or bad input.
pub type CliResult = Result<ExitCode, CliError>;
