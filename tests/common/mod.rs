//! Running the `loadplan` binary from end-to-end tests.

#![allow(dead_code)]

pub mod linear;

use std::process::{Command, Output};

/// The result of one run: exit code, stdout and stderr.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    /// Parses stdout as one JSON value.
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.stdout).unwrap_or_else(|e| {
            panic!(
                "stdout is not JSON ({e}):\n{}\nstderr:\n{}",
                self.stdout, self.stderr
            )
        })
    }

    /// Asserts the exit code, showing the output when it differs.
    pub fn expect_code(self, code: i32) -> Self {
        assert_eq!(
            self.code, code,
            "exit code; stdout:\n{}\nstderr:\n{}",
            self.stdout, self.stderr
        );
        self
    }
}

/// `v` as a `T` (a list of numbers, a list of lists), failing the test when it is not.
pub fn json_as<T: serde::de::DeserializeOwned>(v: &serde_json::Value) -> T {
    serde_json::from_value(v.clone()).unwrap_or_else(|e| panic!("unexpected JSON ({e}): {v}"))
}

/// Runs `loadplan` with `args` from the workspace root.
pub fn loadplan(args: &[&str]) -> Run {
    let output: Output = Command::new(env!("CARGO_BIN_EXE_loadplan"))
        .args(args)
        .current_dir(loadplan_testkit::workspace_root())
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .expect("the binary runs");
    Run {
        code: output.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// Asserts a bad-input run: exit code 2, one `error:` message containing `fragments`,
/// and no panic.
pub fn expect_bad_input(args: &[&str], fragments: &[&str]) {
    let run = loadplan(args).expect_code(2);
    assert!(
        run.stderr.contains("error:"),
        "no error message: {}",
        run.stderr
    );
    assert!(!run.stderr.contains("panicked"), "panic: {}", run.stderr);
    for f in fragments {
        assert!(run.stderr.contains(f), "'{f}' missing from: {}", run.stderr);
    }
}
