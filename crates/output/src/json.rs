//! What `check --json` and `clearance --json` print (and the Python package returns):
//! a report with the names of what was checked and the pairs the check skipped.

use loadplan_collision::{AllowedPair, CheckReport, ClearanceReport};
use serde::Serialize;

/// What `check --json` prints: the report, the trajectory's name and duration (s), and
/// the pairs the check skipped.
#[derive(Serialize)]
pub struct CheckJson<'a> {
    /// The check's report.
    #[serde(flatten)]
    pub report: &'a CheckReport,
    /// Where the trajectory came from (its file).
    pub trajectory: String,
    /// Its duration, seconds.
    pub duration: f64,
    /// The pairs never checked (adjacent, rigid, SRDF, attached, scene).
    pub allowed_pairs: &'a [AllowedPair],
}

/// What `clearance --json` prints: the report, the joint vector, and the pairs the
/// check skipped.
#[derive(Serialize)]
pub struct ClearanceJson<'a> {
    /// The clearance report.
    #[serde(flatten)]
    pub report: &'a ClearanceReport,
    /// The configuration, in the robot's active-joint order.
    pub joints: &'a [f64],
    /// The pairs never checked (adjacent, rigid, SRDF, attached, scene).
    pub allowed_pairs: &'a [AllowedPair],
}
