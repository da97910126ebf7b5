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
//! linear_moves = 2                           # optional: linear moves certified within tolerance
//! ```
//!
//! [`run_cases`] runs cases on several threads with results in case order, exactly as a
//! serial run gives them; [`Partition`] picks one shard of a library of cases for a CI
//! matrix, and [`merge_junit`] joins the shards' JUnit files into one.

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
    /// How many linear moves must be certified within their tolerance.
    pub linear_moves: Option<usize>,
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
    if let Some(n) = expect.linear_moves {
        let within = r
            .linear
            .iter()
            .filter(|l| {
                l.position.certified <= l.position.tolerance
                    && l.orientation.certified <= l.orientation.tolerance
            })
            .count();
        if within != n {
            problems.push(format!(
                "{within} linear move(s) certified within tolerance, expected {n}"
            ));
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

/// Runs `cases` on `jobs` threads (at least one; a rayon pool of its own). The results
/// are in the order of `cases`, the same as a serial run's: each case is planned on its
/// own, and a plan depends on nothing but its task (meshes that several cases share are
/// built once, by the process-wide mesh cache). An error when the threads cannot be
/// started.
pub fn run_cases(cases: &[PathBuf], jobs: usize) -> Result<Vec<CaseResult>, String> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| format!("cannot start {jobs} threads ({e}): give fewer --jobs"))?;
    Ok(pool.install(|| cases.par_iter().map(|case| run_case(case)).collect()))
}

/// One shard of a partition of the cases, `K/N` (as cargo-nextest's count partitions):
/// the cases whose position in name order, counted from 0, leaves the remainder `K - 1`
/// divided by `N`. The `N` shards together hold every case once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Partition {
    /// The shard, from 1.
    pub index: usize,
    /// The number of shards.
    pub total: usize,
}

impl std::str::FromStr for Partition {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("'{text}': give K/N, the K-th of N shards (1 <= K <= N)");
        let (k, n) = text
            .strip_prefix("count:")
            .unwrap_or(text)
            .split_once('/')
            .ok_or_else(bad)?;
        let (index, total) = (
            k.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index == 0 || index > total {
            return Err(bad());
        }
        Ok(Self { index, total })
    }
}

impl Partition {
    /// The cases of this shard, in their order.
    pub fn select(&self, cases: &[PathBuf]) -> Vec<PathBuf> {
        cases
            .iter()
            .enumerate()
            .filter(|(i, _)| i % self.total == self.index - 1)
            .map(|(_, c)| c.clone())
            .collect()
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

/// One `<testcase>` of a JUnit file: the case, its time and, when it failed, its
/// problems (one a line).
#[derive(Clone, Debug, PartialEq)]
pub struct JunitCase {
    /// The case folder's name.
    pub name: String,
    /// Seconds it took.
    pub seconds: f64,
    /// What did not hold; empty when it passed.
    pub problems: Vec<String>,
}

impl From<&CaseResult> for JunitCase {
    fn from(r: &CaseResult) -> Self {
        Self {
            name: r.name.clone(),
            seconds: r.seconds,
            problems: if r.passed {
                Vec::new()
            } else {
                r.problems.clone()
            },
        }
    }
}

/// The results as JUnit XML (one `<testsuite>`, one `<testcase>` per case).
pub fn junit(results: &[CaseResult]) -> String {
    junit_of(&results.iter().map(JunitCase::from).collect::<Vec<_>>())
}

/// The JUnit document of `cases`, written by `quick-junit`: a `<testsuites>` holding one
/// `<testsuite>`, both named "loadplan regress"; a failed case's `<failure>` has its first
/// problem as the message and every problem, one a line, as its text.
fn junit_of(cases: &[JunitCase]) -> String {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    use std::time::Duration;
    let mut suite = TestSuite::new("loadplan regress");
    for c in cases {
        let status = match c.problems.first() {
            None => TestCaseStatus::success(),
            Some(first) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
                status
                    .set_message(first.as_str())
                    .set_description(c.problems.join("\n"));
                status
            }
        };
        let mut case = TestCase::new(c.name.as_str(), status);
        case.set_classname("loadplan.regress")
            .set_time(Duration::from_secs_f64(c.seconds));
        suite.add_test_case(case);
    }
    let total = Duration::from_secs_f64(cases.iter().map(|c| c.seconds).sum());
    suite.set_time(total);
    let mut report = Report::new("loadplan regress");
    report.add_test_suite(suite).set_time(total);
    report
        .to_string()
        .expect("a report of names, times and messages serializes")
}

/// Joins JUnit files written by `regress --junit` (the shards of a partition) into one,
/// its cases in name order, as one run over every case would write it. `files` are
/// (path, text); a case in two files is an error (shards do not overlap), as is a file
/// that is not `regress` JUnit.
pub fn merge_junit(files: &[(PathBuf, String)]) -> Result<(String, Vec<JunitCase>), String> {
    let mut cases: Vec<JunitCase> = Vec::new();
    for (path, text) in files {
        let doc = roxmltree::Document::parse(text)
            .map_err(|e| format!("{}:{}: not XML: {e}", path.display(), e.pos().row))?;
        let root = doc.root_element();
        if !root.has_tag_name("testsuites") && !root.has_tag_name("testsuite") {
            return Err(format!(
                "{}: the root element is <{}>, not the <testsuites> that regress --junit writes",
                path.display(),
                root.tag_name().name()
            ));
        }
        // Earlier versions wrote a lone <testsuite>; the cases are read from either.
        let suites = root.descendants().filter(|n| n.has_tag_name("testsuite"));
        for case in suites.flat_map(|s| s.children().filter(|n| n.has_tag_name("testcase"))) {
            let line = doc.text_pos_at(case.range().start).row;
            let name = case
                .attribute("name")
                .ok_or_else(|| format!("{}:{line}: a <testcase> without a name", path.display()))?;
            let seconds = case
                .attribute("time")
                .map_or(Ok(0.0), |t| t.parse::<f64>())
                .map_err(|_| format!("{}:{line}: time is not a number", path.display()))?;
            let problems = case
                .children()
                .find(|n| n.has_tag_name("failure"))
                .map(|f| {
                    f.text()
                        .unwrap_or("failed")
                        .lines()
                        .map(str::to_string)
                        .collect()
                })
                .unwrap_or_default();
            if cases.iter().any(|c| c.name == name) {
                return Err(format!(
                    "{}:{line}: case '{name}' is in two files: the shards overlap",
                    path.display()
                ));
            }
            cases.push(JunitCase {
                name: name.to_string(),
                seconds,
                problems,
            });
        }
    }
    cases.sort_by(|a, b| a.name.cmp(&b.name));
    Ok((junit_of(&cases), cases))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shard written by an earlier version (a lone `<testsuite>`, as its JUnit was
    /// written by hand) merges with one written now (`quick-junit`'s `<testsuites>`): both
    /// cases, in name order, the failure's problems one a line, and read back the same
    /// from the merged file.
    #[test]
    fn shards_of_either_layout_merge_into_one() {
        let earlier = r#"<?xml version="1.0" encoding="UTF-8"?>
<testsuite name="loadplan regress" tests="1" failures="1" time="0.250">
  <testcase classname="loadplan.regress" name="b_case" time="0.250">
    <failure message="outcome failed">outcome failed
duration 3 s</failure>
  </testcase>
</testsuite>
"#;
        let now = junit_of(&[JunitCase {
            name: "a_case".into(),
            seconds: 1.5,
            problems: Vec::new(),
        }]);
        let files = [
            (PathBuf::from("old.xml"), earlier.to_string()),
            (PathBuf::from("new.xml"), now),
        ];
        let (merged, cases) = merge_junit(&files).unwrap();
        let expected = vec![
            JunitCase {
                name: "a_case".into(),
                seconds: 1.5,
                problems: Vec::new(),
            },
            JunitCase {
                name: "b_case".into(),
                seconds: 0.25,
                problems: vec!["outcome failed".into(), "duration 3 s".into()],
            },
        ];
        assert_eq!(cases, expected);
        let (_, again) = merge_junit(&[(PathBuf::from("merged.xml"), merged.clone())]).unwrap();
        assert_eq!(again, expected);
        assert!(
            merged.contains(r#"<failure message="outcome failed">"#)
                && merged.contains(r#"failures="1""#),
            "{merged}"
        );
    }
}
