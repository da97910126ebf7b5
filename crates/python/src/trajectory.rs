//! `loadplan.Trajectory`: a piecewise-polynomial joint trajectory, exact (the JSON file
//! `plan` writes), sampled or handed to ROS as a `JointTrajectory`.

use crate::convert::rows_array;
use crate::{InputError, input_error};
use loadplan_trajectory::Trajectory;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// Most samples one call makes (`sample`, `to_joint_trajectory`): a step that would make
/// more is refused rather than filling the memory.
const MAX_SAMPLES: f64 = 1e7;

/// A joint trajectory: one polynomial per joint on each piece between break times; time in
/// seconds, positions in rad (m for prismatic joints), in the order of `joint_names`.
/// Immutable.
#[pyclass(frozen, name = "Trajectory", module = "loadplan")]
pub struct PyTrajectory {
    pub trajectory: Trajectory,
}

impl PyTrajectory {
    /// The sample times for step `dt`, checked.
    fn times(&self, dt: f64) -> PyResult<Vec<f64>> {
        let t = &self.trajectory;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::new_err(format!(
                "dt={dt}: give a positive number of seconds"
            )));
        }
        if t.duration() / dt > MAX_SAMPLES {
            return Err(InputError::new_err(format!(
                "dt={dt}: {:.0} samples over {:.3} s; give a step of at least {:.1e} s",
                t.duration() / dt,
                t.duration(),
                t.duration() / MAX_SAMPLES
            )));
        }
        Ok(t.sample_times(dt))
    }
}

#[pymethods]
impl PyTrajectory {
    /// Reads loadplan's trajectory JSON (`trajectory.json` of `plan`, `fit --trajectory`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            InputError::new_err(format!("{}: cannot read the file: {e}", path.display()))
        })?;
        let trajectory = Trajectory::from_json(&text)
            .map_err(|e| InputError::new_err(format!("{}: {e}", path.display())))?;
        Ok(PyTrajectory { trajectory })
    }

    /// Writes the trajectory as loadplan's JSON, atomically (a temporary file in the same
    /// folder, then a rename): the same bytes as `plan`'s `trajectory.json`.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        loadplan_output::files::write_atomic(&path, self.trajectory.to_json().as_bytes())
            .map_err(input_error)
    }

    /// The joints, in the order of every position vector.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.trajectory.joint_names().to_vec()
    }

    /// The method that made it (`bspline-rest`, `quintic`, ...).
    #[getter]
    fn method(&self) -> &str {
        self.trajectory.label()
    }

    /// Start time, seconds.
    #[getter]
    fn start(&self) -> f64 {
        self.trajectory.start()
    }

    /// End time, seconds.
    #[getter]
    fn end(&self) -> f64 {
        self.trajectory.end()
    }

    /// Duration, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.trajectory.duration()
    }

    /// The break times between pieces, seconds.
    #[getter]
    fn breaks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.trajectory.breaks().to_vec()).into_pyarray(py)
    }

    /// Position, velocity and acceleration at time `t` (seconds; before `start` and after
    /// `end`, the end's position at rest): three arrays of one value per joint.
    #[allow(clippy::type_complexity)]
    fn at<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        if !t.is_finite() {
            return Err(InputError::new_err(format!("t={t}: give a finite time")));
        }
        let state = self.trajectory.state(t);
        Ok((
            Array1::from(state.position).into_pyarray(py),
            Array1::from(state.velocity).into_pyarray(py),
            Array1::from(state.acceleration).into_pyarray(py),
        ))
    }

    /// Samples every `dt` seconds from start to end (the end always included, once, as in
    /// `trajectory.csv`): `(t, position, velocity, acceleration)`, `t` of shape `(N,)`, the
    /// others `(N, n)`.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        dt: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let times = self.times(dt)?;
        let n = self.trajectory.dof();
        let mut state = self.trajectory.state(self.trajectory.start());
        let (mut p, mut v, mut a) = (Vec::new(), Vec::new(), Vec::new());
        for &t in &times {
            self.trajectory.state_into(t, &mut state);
            p.extend_from_slice(&state.position);
            v.extend_from_slice(&state.velocity);
            a.extend_from_slice(&state.acceleration);
        }
        let rows = times.len();
        Ok((
            Array1::from(times).into_pyarray(py),
            rows_array(py, p, rows, n),
            rows_array(py, v, rows, n),
            rows_array(py, a, rows, n),
        ))
    }

    /// The trajectory sampled every `dt` seconds as a dict in the layout of ROS's
    /// `trajectory_msgs/JointTrajectory`: `joint_names`, and `points`, each with
    /// `positions`, `velocities`, `accelerations` (lists) and `time_from_start` as
    /// `{"sec", "nanosec"}` (from the trajectory's start).
    #[pyo3(signature = (dt=0.01))]
    fn to_joint_trajectory<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyDict>> {
        let times = self.times(dt)?;
        let points = PyList::empty(py);
        for &t in &times {
            let s = self.trajectory.state(t);
            let point = PyDict::new(py);
            point.set_item("positions", s.position)?;
            point.set_item("velocities", s.velocity)?;
            point.set_item("accelerations", s.acceleration)?;
            let (sec, nanosec) = sec_nanosec(t - self.trajectory.start());
            let stamp = PyDict::new(py);
            stamp.set_item("sec", sec)?;
            stamp.set_item("nanosec", nanosec)?;
            point.set_item("time_from_start", stamp)?;
            points.append(point)?;
        }
        let out = PyDict::new(py);
        out.set_item("joint_names", self.trajectory.joint_names().to_vec())?;
        out.set_item("points", points)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        let t = &self.trajectory;
        format!(
            "Trajectory({}, {} joints, {} pieces, {:.3} s)",
            t.label(),
            t.dof(),
            t.pieces(),
            t.duration()
        )
    }
}

/// A non-negative duration (s) as ROS's `builtin_interfaces/Duration`: whole seconds and
/// nanoseconds below 1e9 (rounded to the nearest nanosecond).
fn sec_nanosec(seconds: f64) -> (i64, u32) {
    let total = (seconds * 1e9).round() as i64;
    (
        total.div_euclid(1_000_000_000),
        total.rem_euclid(1_000_000_000) as u32,
    )
}
