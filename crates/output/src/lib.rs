//! # loadplan-output
//!
//! What loadplan writes: a plan's folder (`trajectory.csv`, `trajectory.json`,
//! `report.json`, the SVG plots and `view.html`, the motion in 3D with three.js inline),
//! the JSON forms of the checks, and the file writing behind them, which never leaves a
//! half-written file: each file goes to a temporary file beside its target and is
//! renamed over it, and an output folder replaces the previous one in one step. The
//! command-line tool and the Python package both write through it.
//!
//! Units are those of the rest of loadplan: metres, radians, seconds; torques in N m
//! (N for a prismatic joint).
//!
//! ```no_run
//! use loadplan_planner::{Task, plan};
//! let task = Task::load("scenes/loading_task.toml".as_ref())?;
//! let result = plan(&task);
//! for note in loadplan_output::plan::write_plan(&task, &result, "out/plan".as_ref(), 0.004)? {
//!     eprintln!("note: view.html: {note}");
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod files;
pub mod json;
pub mod plan;
pub mod plot;
pub mod view;

/// A file or folder that could not be written (or a plot that could not be drawn): the
/// message names the path and the cause.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct OutputError(pub String);
