//! Regression runs: every task in a folder against its expectations.
//!
//! A case is a folder holding `task.toml` and `expect.toml`:
//!
//! ```toml
//! outcome = "clear"                          # or "failed"
//! duration = { value = 4.2, tolerance = 0.3 }  # seconds, optional
//! min_clearance = 0.01                       # the certified bound at least this, metres
//! key_tolerance = 1e-6                       # key poses reached within (m and rad); default 1e-6
//! repaired = true                            # optional: repair was (or was not) needed
//! failure_contains = "unreachable"           # optional: text of the failure message
//! ```

use crate::{Task, plan};
use loadplan_robot::FileError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A duration with its tolerance, seconds.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Within {
    /// Expected value.
    pub value: f64,
    /// Allowed difference either way.
    pub tolerance: f64,
}

/// What a case must produce.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// `clear` or `failed`.
    pub outcome: String,
    /// Duration of the trajectory.
    pub duration: Option<Within>,
    /// Lower bound the certified clearance must reach, metres.
    pub min_clearance: Option<f64>,
    /// Largest position (m) and orientation (rad) error at the key poses (default 1e-6).
    pub key_tolerance: Option<f64>,
    /// Whether repair must (true) or must not (false) have been needed.
    pub repaired: Option<bool>,
    /// Text the failure message must contain.
    pub failure_contains: Option<String>,
}

/// The result of one case.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// The case folder's name.
    pub name: String,
    /// True when every expectation held.
    pub passed: bool,
    /// `clear`, `failed`, or `error` (the task did not load).
    pub outcome: String,
    /// Duration of the trajectory, seconds.
    pub duration: Option<f64>,
    /// The certified clearance bound, metres.
    pub min_clearance: Option<f64>,
    /// Every expectation that did not hold (or the load error).
    pub problems: Vec<String>,
    /// Time to load and plan, seconds.
    pub seconds: f64,
}

/// The case folders under `dir` (those with a `task.toml`), sorted by name.
pub fn cases(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: cannot read the folder: {e}", dir.display()))?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("task.toml").is_file())
        .collect();
    found.sort();
    if found.is_empty() {
        return Err(format!(
            "{}: no case folders (each with task.toml and expect.toml)",
            dir.display()
        ));
    }
    Ok(found)
}

/// Reads a case's expectations.
pub fn expectation(case: &Path) -> Result<Expectation, String> {
    let path = case.join("expect.toml");
    let text = FileError::read_text(&path).map_err(|e| e.to_string())?;
    let e: Expectation = FileError::parse_toml(&path, &text).map_err(|e| e.to_string())?;
    if e.outcome != "clear" && e.outcome != "failed" {
        return Err(format!(
            "{}: outcome = \"{}\": use \"clear\" or \"failed\"",
            path.display(),
            e.outcome
        ));
    }
    Ok(e)
}

/// Runs one case.
pub fn run_case(case: &Path) -> CaseResult {
    let start = Instant::now();
    let name = case
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let error = |problem: String| CaseResult {
        name: name.clone(),
        passed: false,
        outcome: "error".into(),
        duration: None,
        min_clearance: None,
        problems: vec![problem],
        seconds: start.elapsed().as_secs_f64(),
    };
    let expect = match expectation(case) {
        Ok(e) => e,
        Err(e) => return error(e),
    };
    let task = match Task::load(&case.join("task.toml")) {
        Ok(t) => t,
        Err(e) => return error(e.to_string()),
    };
    let result = plan(&task);
    let r = &result.report;
    let mut problems = Vec::new();
    if r.outcome != expect.outcome {
        let why = r
            .failure
            .as_ref()
            .map(|f| format!(": {}", f.message))
            .unwrap_or_default();
        problems.push(format!(
            "outcome {} where {} was expected{why}",
            r.outcome, expect.outcome
        ));
    }
    if let Some(d) = &expect.duration
        && r.outcome == "clear"
        && (r.duration - d.value).abs() > d.tolerance
    {
        problems.push(format!(
            "duration {:.4} s, expected {} +- {} s",
            r.duration, d.value, d.tolerance
        ));
    }
    let clearance = r.clearance.as_ref().map(|c| c.min_clearance);
    if let (Some(min), Some(c)) = (expect.min_clearance, clearance)
        && c < min
    {
        problems.push(format!(
            "certified clearance {c:.4} m, expected at least {min} m"
        ));
    }
    if r.outcome == "clear" {
        let tolerance = expect.key_tolerance.unwrap_or(1e-6);
        for k in &r.keys {
            for (what, e) in [
                ("position", k.position_error),
                ("orientation", k.orientation_error),
            ] {
                if let Some(e) = e
                    && e > tolerance
                {
                    problems.push(format!(
                        "key '{}' reached with {what} error {e:.3e}, more than {tolerance:e}",
                        k.name
                    ));
                }
            }
        }
    }
    let was_repaired = !r.repair.is_empty();
    if let Some(repaired) = expect.repaired
        && repaired != was_repaired
    {
        problems.push(if repaired {
            "repair was expected but not needed".into()
        } else {
            format!("repair was needed ({} steps)", r.repair.len())
        });
    }
    if let Some(text) = &expect.failure_contains {
        let message = r.failure.as_ref().map_or("", |f| f.message.as_str());
        if !message.contains(text.as_str()) {
            problems.push(format!(
                "the failure message '{message}' does not contain '{text}'"
            ));
        }
    }
    CaseResult {
        name,
        passed: problems.is_empty(),
        outcome: r.outcome.to_string(),
        duration: (r.outcome == "clear").then_some(r.duration),
        min_clearance: clearance,
        problems,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// A table of the results, one row per case.
pub fn table(results: &[CaseResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<28} {:<6} {:<8} {:>10} {:>13} {:>9}",
        "case", "result", "outcome", "duration", "clearance", "time"
    );
    for r in results {
        let _ = writeln!(
            s,
            "{:<28} {:<6} {:<8} {:>10} {:>13} {:>8.3}s",
            r.name,
            if r.passed { "pass" } else { "FAIL" },
            r.outcome,
            r.duration
                .map_or_else(|| "-".into(), |d| format!("{d:.3} s")),
            r.min_clearance
                .map_or_else(|| "-".into(), |c| format!("{c:.4} m")),
            r.seconds
        );
        for p in &r.problems {
            let _ = writeln!(s, "    {p}");
        }
    }
    let failed = results.iter().filter(|r| !r.passed).count();
    let _ = writeln!(
        s,
        "{} cases, {} passed, {failed} failed",
        results.len(),
        results.len() - failed
    );
    s
}

fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The results as JUnit XML (one `<testsuite>`, one `<testcase>` per case).
pub fn junit(results: &[CaseResult]) -> String {
    let failed = results.iter().filter(|r| !r.passed).count();
    let total: f64 = results.iter().map(|r| r.seconds).sum();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuite name=\"loadplan regress\" tests=\"{}\" failures=\"{failed}\" time=\"{total:.3}\">",
        results.len()
    );
    for r in results {
        let _ = write!(
            s,
            "  <testcase classname=\"loadplan.regress\" name=\"{}\" time=\"{:.3}\"",
            xml_escape(&r.name),
            r.seconds
        );
        if r.passed {
            s.push_str("/>\n");
        } else {
            let message = r.problems.first().map_or("", String::as_str);
            let _ = writeln!(
                s,
                ">\n    <failure message=\"{}\">{}</failure>\n  </testcase>",
                xml_escape(message),
                xml_escape(&r.problems.join("\n"))
            );
        }
    }
    s.push_str("</testsuite>\n");
    s
}
