//! # loadplan-python
//!
//! The Python package `loadplan`: the library crates behind PyO3, with numpy arrays in and
//! out. Nothing is implemented twice: each call is the Rust call the command line makes,
//! with its checks and messages. This crate builds the extension module
//! `loadplan._loadplan`; `python/loadplan/` is the package around it (re-exports, type
//! stubs).
//!
//! ```python
//! import loadplan
//! task = loadplan.Task.load("scenes/loading_task.toml")
//! plan = loadplan.plan(task)
//! print(plan.report["outcome"], plan.trajectory.duration)
//! plan.write("out/python")
//! ```
//!
//! Conventions, as everywhere in loadplan: metres, radians, seconds; a pose is a 4x4
//! homogeneous matrix `T_a_b` (frame `b` in frame `a`) or `[x, y, z, qx, qy, qz, qw]`
//! (scalar last); joint vectors in the robot's active-joint order.
//!
//! Threads: models (`Robot`, `Task`, `Trajectory`) are immutable and shared; every call
//! makes its own workspace, and the long ones (`plan`, `check`, `fk_many`, `ik_many`,
//! loading) release the GIL. A Rust panic becomes a Python exception (`PanicException`).

mod convert;
mod plan;
mod robot;
mod scene;
mod trajectory;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    loadplan,
    InputError,
    PyValueError,
    "Bad input: a file, an element or an argument that cannot be used. The message names \
     the file and line (or the argument) and what to do; the command line exits 2 on it."
);

create_exception!(
    loadplan,
    PlanningFailed,
    PyRuntimeError,
    "No trajectory meets the task: `.stage` (ik, linear, timing, dynamics or collision), \
     `.message` (what went wrong) and `.report` (the report.json dict); the command line \
     exits 1 on it."
);

/// `e` (bad input of a library call) as `InputError`, with the library's message.
fn input_error(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

#[pymodule]
fn _loadplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    loadplan_robot::geometry::quiet_mesh_reader_panics();
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("PlanningFailed", py.get_type::<PlanningFailed>())?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<trajectory::PyTrajectory>()?;
    m.add_class::<plan::PyTask>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_function(wrap_pyfunction!(scene::clearance, m)?)?;
    m.add_function(wrap_pyfunction!(scene::check, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    Ok(())
}
