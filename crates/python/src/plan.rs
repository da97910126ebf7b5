//! `loadplan.Task`, `loadplan.plan` and its `Plan`: the main job, as `loadplan plan` runs
//! it.

use crate::convert::json_object;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::trajectory::PyTrajectory;
use crate::{InputError, PlanningFailed, input_error};
use loadplan_planner::{Plan, Task};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// A planning task: a robot, a scene, the carried column and key poses in order, as in a
/// task file (TOML; see docs/files.md). Key poses place the TCP in the world (scene) frame.
/// Immutable: one `Task` may be planned by many threads at once.
#[pyclass(frozen, name = "Task", module = "loadplan")]
pub struct PyTask {
    pub task: Arc<Task>,
}

#[pymethods]
impl PyTask {
    /// Reads and checks a task file, loading the robot, scene and SRDF it names (relative
    /// to the file). Raises `InputError` naming the file and line.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let task = py.detach(|| Task::load(&path)).map_err(input_error)?;
        Ok(PyTask {
            task: Arc::new(task),
        })
    }

    /// A task from a dict with a task file's structure (`{"robot": ..., "scene": ...,
    /// "key": [{"name": ..., "xyz": [...], ...}, ...]}`); relative paths in it are
    /// relative to `base_dir` (default: the working directory). Raises `InputError`.
    #[staticmethod]
    #[pyo3(signature = (task, base_dir=None))]
    fn from_dict(
        py: Python<'_>,
        task: &Bound<'_, PyDict>,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let json: String = py
            .import("json")?
            .call_method1("dumps", (task,))
            .map_err(|e| InputError::new_err(format!("the task dict is not plain data (dicts, lists, numbers, strings, booleans): {e}")))?
            .extract()?;
        let table: toml::Table = serde_json::from_str(&json)
            .map_err(|e| InputError::new_err(format!("the task dict: {e}")))?;
        let text = toml::to_string(&table)
            .map_err(|e| InputError::new_err(format!("the task dict: {e}")))?;
        let dir = match base_dir {
            Some(d) => d,
            None => std::env::current_dir()
                .map_err(|e| InputError::new_err(format!("the working directory: {e}")))?,
        };
        let path = dir.join("<task dict>");
        let task = py
            .detach(|| Task::from_text(&path, &text))
            .map_err(input_error)?;
        Ok(PyTask {
            task: Arc::new(task),
        })
    }

    /// The task's name.
    #[getter]
    fn name(&self) -> &str {
        &self.task.name
    }

    /// The seed of every random choice of the planner.
    #[getter]
    fn seed(&self) -> u64 {
        self.task.seed
    }

    /// The keys' names, in order.
    #[getter]
    fn keys(&self) -> Vec<String> {
        self.task.keys.iter().map(|k| k.name.clone()).collect()
    }

    /// The task's robot (sharing its model).
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot::from_robot(self.task.robot.clone())
    }

    /// The task's scene, with the task's carried objects and margin.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene {
            scene: Arc::new(self.task.scene.clone()),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Task('{}', robot '{}', {} keys)",
            self.task.name,
            self.task.robot.name(),
            self.task.keys.len()
        )
    }
}

/// A successful plan: the certified trajectory and the report.
#[pyclass(frozen, name = "Plan", module = "loadplan")]
pub struct PyPlan {
    task: Arc<Task>,
    plan: Plan,
}

#[pymethods]
impl PyPlan {
    /// The certified trajectory (the task's robot's active joints, in chain order).
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory {
            trajectory: self
                .plan
                .trajectory
                .clone()
                .expect("a Plan is made for successful plans only"),
        }
    }

    /// The report: the same dict as `report.json` (keys with their IK solutions and
    /// branches, limits, linear moves, the clearance certificate, repair, timings).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_object(py, &self.plan.report)
    }

    /// Writes what `loadplan plan --out OUT --dt DT` writes into the folder `out`:
    /// `trajectory.csv` and the plots sampled every `dt` seconds, `trajectory.json`,
    /// `report.json`, `view.html` (all at once, replacing an earlier plan's files there).
    #[pyo3(signature = (out, dt=0.004))]
    fn write(&self, py: Python<'_>, out: PathBuf, dt: f64) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::new_err(format!(
                "dt={dt}: give a positive number of seconds"
            )));
        }
        let (task, plan) = (&self.task, &self.plan);
        let notes = py
            .detach(|| loadplan_output::plan::write_plan(task, plan, &out, dt))
            .map_err(input_error)?;
        for note in notes {
            eprintln!("note: view.html: {note}");
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        let r = &self.plan.report;
        format!(
            "Plan('{}', {}, {:.3} s, {} keys)",
            r.name,
            r.outcome,
            r.duration,
            r.keys.len()
        )
    }
}

/// Plans `task` as `loadplan plan` does: a trajectory that passes every key pose, is smooth
/// (C2), respects every joint limit and is certified collision-free at every instant
/// (repaired when it collides). `seed` replaces the task's. Runs without the GIL. Raises
/// `PlanningFailed` (with `.stage`, `.message` and `.report`) when there is no such
/// trajectory.
#[pyfunction]
#[pyo3(signature = (task, seed=None))]
pub fn plan(py: Python<'_>, task: &PyTask, seed: Option<u64>) -> PyResult<PyPlan> {
    let task = match seed {
        Some(seed) if seed != task.task.seed => {
            let mut changed = (*task.task).clone();
            changed.seed = seed;
            Arc::new(changed)
        }
        _ => task.task.clone(),
    };
    let result = py.detach(|| loadplan_planner::plan(&task));
    if result.trajectory.is_none() {
        let failure = result
            .report
            .failure
            .as_ref()
            .expect("a plan without a trajectory names its failure");
        let (stage, message) = (failure.stage, failure.message.clone());
        let err = PlanningFailed::new_err(format!("{stage}: {message}"));
        let value = err.value(py);
        value.setattr("stage", stage)?;
        value.setattr("message", message)?;
        value.setattr("report", json_object(py, &result.report)?)?;
        return Err(err);
    }
    Ok(PyPlan { task, plan: result })
}
