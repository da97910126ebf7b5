//! What the planner reports: the plan, its keys, linear moves, repair steps, timings and
//! failures.

use super::repair::Found;
use crate::choose::KeySolutions;
use crate::effort::EffortReport;
use crate::linear::{Deviation, Line};
use crate::rrt::RrtStats;
use crate::task::Task;
use crate::track::TrackFailure;
use loadplan_collision::CheckReport;
use loadplan_trajectory::{LimitReport, Trajectory};
use serde::Serialize;

/// What one key became.
#[derive(Clone, Debug, Serialize)]
pub struct KeyReport {
    /// Its name.
    pub name: String,
    /// `pose` or `joints`.
    pub kind: &'static str,
    /// IK solutions within the limits, kept.
    pub solutions_found: usize,
    /// IK solutions within the limits left out: a turn apart from a kept one and farther
    /// from every candidate of the previous key.
    pub solutions_left_out_a_turn_apart: usize,
    /// Of those, closer than the margin to something.
    pub solutions_in_collision: usize,
    /// The chosen joint vector.
    pub chosen: Option<Vec<f64>>,
    /// Its branch label.
    pub branch: Option<String>,
    /// Its time on the trajectory, seconds.
    pub time: Option<f64>,
    /// Distance from the key pose the trajectory reaches there, metres.
    pub position_error: Option<f64>,
    /// Angle from the key orientation the trajectory reaches there, radians.
    pub orientation_error: Option<f64>,
    /// For a key reached by a linear move: each solution of the previous key that the
    /// line was tracked from, and what became of it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub line_starts: Vec<LineStart>,
}

/// One start of a linear move's tracking.
#[derive(Clone, Debug, Serialize)]
pub struct LineStart {
    /// The start: a solution of the previous key.
    pub start: Vec<f64>,
    /// Its branch label.
    pub branch: String,
    /// Whether the line can be followed from it to its end.
    pub followed: bool,
    /// What stops it, when it cannot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<TrackFailure>,
    /// When it is followed to an end closer than the margin to something: that pair
    /// (the end is then no candidate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_in_collision: Option<[String; 2]>,
}

impl LineStart {
    /// Every start of key `i`'s linear move (none for other keys).
    pub(super) fn of(keys: &[KeySolutions], i: usize) -> Vec<LineStart> {
        if keys[i].line.is_none() {
            return Vec::new();
        }
        keys[i - 1]
            .candidates
            .iter()
            .enumerate()
            .map(|(p, c)| {
                let failure = keys[i]
                    .track_failures
                    .iter()
                    .find(|(s, _)| *s == p)
                    .map(|(_, f)| f.clone());
                LineStart {
                    start: c.q.clone(),
                    branch: c.branch.to_string(),
                    followed: failure.is_none(),
                    failure,
                    end_in_collision: keys[i]
                        .end_collisions
                        .iter()
                        .find(|(s, _)| *s == p)
                        .map(|(_, pair)| pair.clone()),
                }
            })
            .collect()
    }
}

/// Why planning failed.
#[derive(Clone, Debug, Serialize)]
pub struct Failure {
    /// `ik` (a key has no usable solution), `linear` (a linear move cannot be followed or
    /// fitted within its tolerance), `timing` (the fit failed), `dynamics` (gravity alone
    /// exceeds an effort limit) or `collision` (repair did not succeed).
    pub stage: &'static str,
    /// A sentence saying what went wrong.
    pub message: String,
    /// The key concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    /// The segment concerned, by key names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment: Option<[String; 2]>,
    /// The colliding pair.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pair: Option<[String; 2]>,
}

/// One repair attempt.
#[derive(Clone, Debug, Serialize)]
pub struct RepairStep {
    /// What was tried.
    pub action: String,
    /// What came of it.
    pub result: String,
    /// Joint-space via points inserted, when any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub inserted: Vec<Vec<f64>>,
    /// RRT statistics, when the step searched.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<RrtStats>,
}

/// What one linear move became.
#[derive(Clone, Debug, Serialize)]
pub struct LinearReport {
    /// The key it starts at.
    pub from: String,
    /// The key it ends at.
    pub to: String,
    /// Length of its segment, metres.
    pub length: f64,
    /// Angle between its end orientations, radians.
    pub angle: f64,
    /// Its time interval on the trajectory, seconds.
    pub time: [f64; 2],
    /// Distance of the TCP from the segment, metres: certified bound, largest measured,
    /// tolerance.
    pub position: Deviation,
    /// Angle of the TCP's orientation from the shortest arc, radians.
    pub orientation: Deviation,
    /// An upper bound on the TCP's speed, m/s.
    pub tcp_speed_bound: f64,
    /// The largest TCP speed measured at an instant of the certification, m/s.
    pub tcp_speed_measured: f64,
    /// The task's `tcp_speed`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tcp_speed_limit: Option<f64>,
    /// Joint-space via points fitted inside it (configurations tracked on the line).
    pub via_points: usize,
}

/// Time spent in each stage, milliseconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Inverse kinematics and the collision filter of the solutions.
    pub ik: f64,
    /// Dynamic programming over the solutions.
    pub choose: f64,
    /// Key times, fitting, exact limit checks and time scaling.
    pub timing: f64,
    /// Certifying linear moves (their tracking is part of `ik`).
    pub linear: f64,
    /// Certified clearance checks.
    pub check: f64,
    /// Repair searches.
    pub repair: f64,
    /// Everything after loading.
    pub total: f64,
}

/// Everything the planner did, as written to `report.json`.
#[derive(Clone, Debug, Serialize)]
pub struct PlanReport {
    /// The task file.
    pub task: String,
    /// The task's name.
    pub name: String,
    /// The robot's name.
    pub robot: String,
    /// The IK solver used.
    pub solver: &'static str,
    /// The arm's family as the IK solver found it, in words (the solver's name where it
    /// knows none).
    pub solver_family: String,
    /// The interpolation method.
    pub method: &'static str,
    /// `clear` or `failed`.
    pub outcome: &'static str,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
    /// The keys.
    pub keys: Vec<KeyReport>,
    /// Times of every point the trajectory passes (keys and via points), seconds.
    pub knot_times: Vec<f64>,
    /// Duration, seconds.
    pub duration: f64,
    /// Exact peaks of the trajectory against every limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitReport>,
    /// The linear moves, certified.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub linear: Vec<LinearReport>,
    /// The clearance certificate of the final trajectory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<CheckReport>,
    /// Joint torques of the final trajectory against the effort limits (when the robot has
    /// mass properties).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort: Option<EffortReport>,
    /// Repair attempts, in order.
    pub repair: Vec<RepairStep>,
    /// Stage timings.
    pub timings_ms: Timings,
    /// Things the user should know (the robot's load notes, changed timings).
    pub notes: Vec<String>,
}

/// A plan: the report and, when it succeeded, the trajectory.
pub struct Plan {
    /// The report.
    pub report: PlanReport,
    /// The certified trajectory (active joints in chain order).
    pub trajectory: Option<Trajectory>,
}

/// What became of each linear move of `found`.
pub(super) fn linear_reports(task: &Task, found: &Found) -> Vec<LinearReport> {
    let times = found.attempt.key_times();
    found
        .moves
        .iter()
        .zip(&found.attempt.lines)
        .map(|(m, c)| LinearReport {
            from: task.keys[m.key - 1].name.clone(),
            to: task.keys[m.key].name.clone(),
            length: m.line.length(),
            angle: m.line.angle(),
            time: [times[m.key - 1], times[m.key]],
            position: c.position,
            orientation: c.orientation,
            tcp_speed_bound: c.tcp_speed_bound,
            tcp_speed_measured: c.tcp_speed_measured,
            tcp_speed_limit: task.tcp_speed,
            via_points: m.knots.len() - 2,
        })
        .collect()
}

/// The first key with no usable solution, as a failure. Where the least deep collision of
/// its solutions is between two links of `robot`, the message points to `loadplan srdf`:
/// links modelled overlapping collide in every configuration.
pub(super) fn unusable_key(
    keys: &[KeySolutions],
    margin: f64,
    robot: &loadplan_robot::Robot,
) -> Option<Failure> {
    let i = keys.iter().position(|k| k.candidates.is_empty())?;
    let k = &keys[i];
    if let (0, Some(line)) = (k.found, k.line) {
        return Some(linear_failure(&keys[i - 1], k, &line, margin));
    }
    let message = if k.found == 0 {
        format!(
            "key pose '{}' is unreachable: no IK solution within the joint limits",
            k.name
        )
    } else {
        let nearest = k
            .nearest_rejection
            .as_ref()
            .map(|(p, d)| {
                let self_pair = p.iter().all(|l| robot.link_index(l).is_some());
                format!(
                    "; the best has {} and {} at {d:.4} m{}",
                    p[0],
                    p[1],
                    if self_pair {
                        ", two links of the robot: if they touch in every configuration, an SRDF should disable the pair (`loadplan srdf --robot URDF` finds such pairs; `--audit FILE` checks an SRDF)"
                    } else {
                        ""
                    }
                )
            })
            .unwrap_or_default();
        format!(
            "every IK solution of key pose '{}' ({}) is closer than the margin ({margin} m) to something{nearest}",
            k.name, k.found
        )
    };
    Some(Failure {
        stage: "ik",
        message,
        key: Some(k.name.clone()),
        segment: None,
        pair: k.nearest_rejection.as_ref().map(|(p, _)| p.clone()),
    })
}

/// A linear move that no usable solution of its previous key `from` can follow: what
/// stops each (alike ones together), and the solutions dropped before for collision.
pub(super) fn linear_failure(
    from: &KeySolutions,
    k: &KeySolutions,
    line: &Line,
    margin: f64,
) -> Failure {
    let mut groups: Vec<(String, usize)> = Vec::new();
    for (p, f) in &k.track_failures {
        let what = format!(
            "{}: {} {:.1}% along the line ({:.4} m from '{}')",
            from.candidates[*p].branch,
            f.reason,
            100.0 * f.at,
            f.at * line.length(),
            from.name
        );
        match groups.iter_mut().find(|(w, _)| *w == what) {
            Some((_, n)) => *n += 1,
            None => groups.push((what, 1)),
        }
    }
    let starts: Vec<String> = groups
        .into_iter()
        .map(|(what, n)| {
            if n > 1 {
                what.replacen(':', &format!(" ({n} solutions):"), 1)
            } else {
                what
            }
        })
        .collect();
    let dropped = if from.in_collision > 0 {
        let pair = from
            .nearest_rejection
            .as_ref()
            .map(|(p, d)| format!(" (the least deep: {} and {} at {d:.4} m)", p[0], p[1]))
            .unwrap_or_default();
        format!(
            "; {} other solution(s) of '{}' are closer than the margin ({margin} m) to something{pair}",
            from.in_collision, from.name
        )
    } else {
        String::new()
    };
    Failure {
        stage: "linear",
        message: format!(
            "the linear move from '{}' to '{}' cannot be followed from any usable solution of '{}': {}{dropped}",
            from.name,
            k.name,
            from.name,
            starts.join("; ")
        ),
        key: Some(k.name.clone()),
        segment: Some([from.name.clone(), k.name.clone()]),
        pair: None,
    }
}
