//! `loadplan.Robot`: a loaded arm, its forward and inverse kinematics and its dynamics.

use crate::convert::{self, pose_array, rows_array};
use crate::{InputError, input_error};
use loadplan_ik::numeric::NumericOptions;
use loadplan_ik::{IkSolver, Solutions, SolverKind, SolverSetup};
use loadplan_planner::inputs::Inputs;
use loadplan_robot::{Dynamics, LoadOptions, MeshMode, Robot, nalgebra as na};
use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A robot arm loaded from a URDF (or xacro) file, with its planning chain from `base` to
/// `tip`. Immutable: one `Robot` may be used by many threads at once.
///
/// Joint vectors are in the chain's active-joint order (`joint_names`), radians (metres
/// for prismatic joints). Poses are 4x4 homogeneous matrices `T_a_b` mapping frame `b` to
/// frame `a`; where a pose is given, seven numbers `[x, y, z, qx, qy, qz, qw]` (metres, a
/// unit quaternion, scalar last) are accepted too.
#[pyclass(frozen, name = "Robot", module = "loadplan")]
pub struct PyRobot {
    pub robot: Robot,
    /// Whether the chain is OPW, and the numeric solver's library: found once, so that
    /// each `ik` call builds its solver in microseconds.
    setup: SolverSetup,
}

/// The solver kind named `name` (`auto`, `opw`, `ur`, `geo`, `numeric`, `k`, as `loadplan ik
/// --solver` names them).
fn solver_kind(name: &str) -> PyResult<SolverKind> {
    SolverKind::from_name(name).map_err(|m| InputError::new_err(format!("solver={m}")))
}

/// The solutions of one pose, as `loadplan ik` chooses them (all of them with `all`,
/// else the one nearest `reference`): their values row after row, and how many.
fn chosen(found: &Solutions, reference: &[f64], all: bool) -> (Vec<f64>, usize) {
    let picked: Vec<usize> = if all {
        (0..found.len()).collect()
    } else {
        found.nearest(reference, None).into_iter().collect()
    };
    let values = picked
        .iter()
        .flat_map(|&i| found.get(i).iter().copied())
        .collect();
    (values, picked.len())
}

impl PyRobot {
    /// `robot` for Python, with its solvers' setup.
    pub fn from_robot(robot: Robot) -> Self {
        PyRobot {
            setup: SolverSetup::new(),
            robot,
        }
    }

    fn q(&self, value: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        convert::vector(value, what, &self.robot)
    }

    /// The solver `name` for this robot, finding all solutions or the first.
    fn solver(&self, name: &str, all: bool) -> PyResult<Box<dyn IkSolver + '_>> {
        let numeric = NumericOptions {
            all,
            ..NumericOptions::default()
        };
        self.setup
            .solver(&self.robot, solver_kind(name)?, numeric)
            .map_err(|e| InputError::new_err(format!("{}: {e}", self.robot.source().display())))
    }

    /// The seed as given, else the middle of each joint's range (the CLI's reference).
    fn reference(&self, seed: Option<&Bound<'_, PyAny>>) -> PyResult<(Option<Vec<f64>>, Vec<f64>)> {
        let seed = seed.map(|s| self.q(s, "seed")).transpose()?;
        let reference = seed.clone().unwrap_or_else(|| {
            self.robot
                .active_joints()
                .map(|j| j.limits.middle())
                .collect()
        });
        Ok((seed, reference))
    }
}

#[pymethods]
impl PyRobot {
    /// Loads `urdf` (a `.urdf` file, or a `.xacro` file expanded with `xacro_args`).
    /// `tip` and `base` pick the planning chain (default: `tool0` when it exists, else the
    /// one leaf; the URDF's root). `package_paths` are searched for `package://` meshes
    /// before `ROS_PACKAGE_PATH`. `limits` is a limits file (TOML, or MoveIt's
    /// joint_limits.yaml). `mesh` is `"convex-hull"`, `"trimesh"` or `"decomposed"`; `hull_vertices` caps
    /// each dilated hull. Raises `InputError` naming the file and line.
    #[new]
    #[pyo3(signature = (urdf, tip=None, base=None, package_paths=Vec::new(), limits=None,
                        hull_vertices=loadplan_robot::hull::DEFAULT_HULL_VERTICES,
                        mesh="convex-hull", xacro_args=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        urdf: PathBuf,
        tip: Option<String>,
        base: Option<String>,
        package_paths: Vec<PathBuf>,
        limits: Option<PathBuf>,
        hull_vertices: usize,
        mesh: &str,
        xacro_args: Option<std::collections::BTreeMap<String, String>>,
    ) -> PyResult<Self> {
        let options = LoadOptions {
            base,
            tip,
            package_paths: loadplan_robot::geometry::package_search_paths(package_paths),
            mesh_mode: MeshMode::from_name(mesh)
                .map_err(|m| InputError::new_err(format!("mesh={m}")))?,
            hull_vertices: loadplan_robot::hull::vertex_cap(hull_vertices)
                .map_err(|m| InputError::new_err(format!("hull_vertices={m}")))?,
            limits,
            require_chain: true,
            xacro_args: xacro_args.unwrap_or_default().into_iter().collect(),
        };
        py.detach(|| Inputs::robot(urdf, options).load())
            .map(|loaded| PyRobot::from_robot(loaded.robot))
            .map_err(input_error)
    }

    /// The robot's name (the URDF's `<robot name>`).
    #[getter]
    fn name(&self) -> &str {
        self.robot.name()
    }

    /// The active joints of the planning chain, in the order of every joint vector.
    #[getter]
    fn joint_names(&self) -> Vec<&str> {
        self.robot.active_joint_names()
    }

    /// The planning chain's tip link (the frame `fk` and `ik` place).
    #[getter]
    fn tip(&self) -> &str {
        &self.robot.links()[self.robot.chain().tip].name
    }

    /// The link whose frame poses are given in (`fk`, `ik`).
    #[getter]
    fn base(&self) -> &str {
        &self.robot.links()[self.robot.chain().base].name
    }

    /// Each active joint's limits: `{name: {"lower", "upper", "velocity",
    /// "acceleration", "jerk", "effort"}}` in rad, rad/s, rad/s^2, rad/s^3 and N m (m and N
    /// for prismatic joints); a limit given nowhere is `inf`.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for j in self.robot.active_joints() {
            let l = &j.limits;
            let entry = PyDict::new(py);
            for (key, value) in [
                ("lower", l.lower),
                ("upper", l.upper),
                ("velocity", l.velocity),
                ("acceleration", l.acceleration),
                ("jerk", l.jerk),
                ("effort", l.effort),
            ] {
                entry.set_item(key, value)?;
            }
            out.set_item(&j.name, entry)?;
        }
        Ok(out)
    }

    /// What loading noticed (doubtful masses, unknown limits), one sentence each, with
    /// the file and line.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.robot.notes().to_vec()
    }

    /// `T_base_tip` at `q`: the tip link's pose in the base link's frame, a 4x4 array.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q, "q")?;
        let mut ws = self.robot.chain_workspace();
        self.robot.chain_forward(&q, &mut ws);
        let (r, t) = (ws.tip_rotation(), ws.tip_translation());
        Ok(convert::matrix_array(
            py,
            std::array::from_fn(|k| match (k / 4, k % 4) {
                (3, c) => f64::from(c == 3),
                (row, 3) => t[row],
                (row, c) => r[(row, c)],
            }),
        ))
    }

    /// `T_base_tip` for each row of `Q` (an `(N, n)` array): an `(N, 4, 4)` array, computed
    /// in Rust without the GIL, four rows at a time in SIMD lanes (so it agrees with `fk`
    /// to rounding, about 1e-15; threads of the caller's own can run batches side by
    /// side).
    fn fk_many<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (values, rows) = convert::matrix(q, "Q", &self.robot)?;
        let robot = &self.robot;
        let tips = py.detach(|| {
            let mut tips = vec![0.0; 16 * rows];
            robot.chain_tips(&values, &mut tips);
            tips
        });
        Ok(Array3::from_shape_vec((rows, 4, 4), tips)
            .expect("16 values a row")
            .into_pyarray(py))
    }

    /// `T_root_link` of every link at `q`, in the frame of the URDF's root link: a dict of
    /// 4x4 arrays by link name.
    fn fk_links<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = self.q(q, "q")?;
        let mut ws = self.robot.workspace();
        self.robot.forward(&q, &mut ws);
        let out = PyDict::new(py);
        for (i, link) in self.robot.links().iter().enumerate() {
            out.set_item(&link.name, pose_array(py, ws.link_pose(i)))?;
        }
        Ok(out)
    }

    /// The geometric Jacobian of the tip at `q` in the base frame, a `(6, n)` array: column
    /// `i` is the tip origin's linear velocity (rows 0-2, m/s) and the angular velocity
    /// (rows 3-5, rad/s) when joint `i` moves at unit speed.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q, "q")?;
        let mut ws = self.robot.chain_workspace();
        self.robot.chain_forward(&q, &mut ws);
        let mut jacobian = na::Matrix6xX::zeros(self.robot.dof());
        self.robot.chain_jacobian(&ws, &mut jacobian);
        let n = self.robot.dof();
        let values = (0..6)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|rc| jacobian[rc])
            .collect();
        Ok(rows_array(py, values, 6, n))
    }

    /// The joint vectors that put the tip at `pose` (`T_base_tip`): an `(k, n)` array, one
    /// row per solution, `k = 0` when the pose is unreachable within the limits. With
    /// `all`, every solution (all branches, and every angle a turn apart within limits);
    /// else the one nearest `seed` (default: the middle of each joint's range). `solver`:
    /// `auto` (OPW when the chain is OPW, else `ur` when it has three parallel axes, else
    /// `geo` when a subproblem family fits, else numeric), `opw`, `ur`, `geo`, `numeric`,
    /// or `k` (the k crate's solver). The numeric
    /// search is budgeted in attempts: the same result on any machine.
    #[pyo3(signature = (pose, seed=None, all=false, solver="auto"))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        all: bool,
        solver: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let target = convert::pose(pose, "pose")?;
        let (seed, reference) = self.reference(seed)?;
        let solver = self.solver(solver, all)?;
        let mut found = Solutions::new(self.robot.dof());
        solver.solve(&target, seed.as_deref(), &mut found);
        let (values, rows) = chosen(&found, &reference, all);
        Ok(rows_array(py, values, rows, self.robot.dof()))
    }

    /// `ik` for each of `poses` (an `(N, 4, 4)` or `(N, 7)` array), in one loop in Rust
    /// without the GIL: a list of `(k, n)` arrays.
    #[pyo3(signature = (poses, seed=None, all=false, solver="auto"))]
    fn ik_many<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        all: bool,
        solver: &str,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let targets = convert::poses(poses, "poses")?;
        let (seed, reference) = self.reference(seed)?;
        let robot = &self.robot;
        // The solver is built where it works, without the GIL (it keeps scratch space in
        // cells, so it stays on one thread).
        let solved = py.detach(|| {
            let solver = self.solver(solver, all)?;
            let mut found = Solutions::new(robot.dof());
            Ok::<_, PyErr>(
                targets
                    .iter()
                    .map(|target| {
                        solver.solve(target, seed.as_deref(), &mut found);
                        chosen(&found, &reference, all)
                    })
                    .collect::<Vec<_>>(),
            )
        })?;
        Ok(solved
            .into_iter()
            .map(|(values, rows)| rows_array(py, values, rows, robot.dof()))
            .collect())
    }

    /// The joint torques (N m; N for prismatic joints) that give accelerations `qdd` at
    /// positions `q` and velocities `qd` under `gravity` (m/s^2, in the root link's frame),
    /// by recursive Newton-Euler on the URDF's inertias (massless links count as such).
    #[pyo3(signature = (q, qd, qdd, gravity=(0.0, 0.0, -9.81)))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        gravity: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (self.q(q, "q")?, self.q(qd, "qd")?, self.q(qdd, "qdd")?);
        let dynamics = Dynamics::new(&self.robot, &[]);
        let mut ws = dynamics.workspace();
        let mut tau = vec![0.0; self.robot.dof()];
        let g = na::Vector3::new(gravity.0, gravity.1, gravity.2);
        dynamics.inverse_dynamics(&q, &qd, &qdd, &g, &mut ws, &mut tau);
        Ok(Array1::from(tau).into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', {} joints, base '{}', tip '{}')",
            self.robot.name(),
            self.robot.dof(),
            self.base(),
            self.tip()
        )
    }
}
