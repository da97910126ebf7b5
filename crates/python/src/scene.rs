//! `loadplan.Scene`, and the checks of a robot in a scene: `clearance` at one
//! configuration, `check` (certified) over a trajectory.

use crate::convert::{self, json_object};
use crate::robot::PyRobot;
use crate::trajectory::PyTrajectory;
use crate::{InputError, input_error};
use loadplan_collision::scene::ObjectFields;
use loadplan_collision::{CheckOptions, CollisionWorld, Scene};
use loadplan_output::json::{CheckJson, ClearanceJson};
use loadplan_planner::inputs::{apply_margin, read_srdf};
use loadplan_robot::Isometry;
use numpy::PyArray2;
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use std::ffi::CString;
use std::path::PathBuf;
use std::sync::Arc;

/// The cell around a robot: obstacles fixed in the world frame, objects carried by robot
/// links, pairs never checked, the safety margin (metres) and where the robot's root link
/// sits (`robot_pose`, `T_world_root`).
///
/// Built from a file (`Scene.load`) or in code (`Scene()`, then `add_box` and the rest).
/// Poses are 4x4 homogeneous matrices or `[x, y, z, qx, qy, qz, qw]` (metres, a unit
/// quaternion, scalar last): obstacles' in the world frame, carried objects' in their
/// link's frame. Shapes are centred on their pose; cylinders and cones run along its z
/// axis.
#[pyclass(name = "Scene", module = "loadplan")]
pub struct PyScene {
    pub scene: Arc<Scene>,
}

/// Where a scene built in code says it came from, in messages.
const IN_CODE: &str = "<scene built in code>";

/// The fields of a scene file's entry, for one shape at `pose`.
fn fields(name: &str, kind: &str, pose: Option<&Bound<'_, PyAny>>) -> PyResult<ObjectFields> {
    let pose = match pose {
        Some(p) => convert::pose(p, &format!("pose of '{name}'"))?,
        None => Isometry::identity(),
    };
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion().coords; // [x, y, z, w]
    Ok(ObjectFields {
        name: name.into(),
        kind: kind.into(),
        size: None,
        radius: None,
        length: None,
        file: None,
        scale: None,
        mesh: None,
        xyz: [t.x, t.y, t.z],
        rpy: None,
        quaternion: Some([q.x, q.y, q.z, q.w]),
        link: None,
        touch_links: None,
        mass: None,
        density: None,
    })
}

impl PyScene {
    fn add(&mut self, fields: &ObjectFields) -> PyResult<()> {
        let origin = if self.scene.source.as_os_str().is_empty() {
            PathBuf::from(IN_CODE)
        } else {
            self.scene.source.clone()
        };
        Arc::make_mut(&mut self.scene)
            .add(fields, &origin)
            .map_err(input_error)
    }
}

#[pymethods]
impl PyScene {
    /// An empty scene: no obstacles, margin 0, the robot at the world origin.
    #[new]
    fn new() -> Self {
        PyScene {
            scene: Arc::new(Scene::empty()),
        }
    }

    /// Reads a scene file, as the command line does: TOML or JSON (docs/files.md),
    /// or a MoveIt `.scene` file. Raises `InputError` naming the file and line.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(PyScene {
            scene: Arc::new(Scene::load(&path).map_err(input_error)?),
        })
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// The clearance every checked pair must keep, metres.
    #[getter]
    fn margin(&self) -> f64 {
        self.scene.margin
    }

    #[setter]
    fn set_margin(&mut self, margin: f64) -> PyResult<()> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(InputError::new_err(format!(
                "margin={margin}: give a non-negative number of metres"
            )));
        }
        Arc::make_mut(&mut self.scene).margin = margin;
        Ok(())
    }

    /// `T_world_root`, the robot's root link in the world frame: a 4x4 array.
    #[getter]
    fn robot_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::pose_array(py, &self.scene.robot_pose)
    }

    #[setter]
    fn set_robot_pose(&mut self, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        Arc::make_mut(&mut self.scene).robot_pose = convert::pose(pose, "robot_pose")?;
        Ok(())
    }

    /// The obstacles' names, in order.
    #[getter]
    fn obstacles(&self) -> Vec<String> {
        self.scene
            .obstacles
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// The carried objects' names, in order.
    #[getter]
    fn attached(&self) -> Vec<String> {
        self.scene
            .attached
            .iter()
            .map(|a| a.object.name.clone())
            .collect()
    }

    /// The pairs never checked, as given (`allow`, or the file's `[[allow]]`).
    #[getter]
    fn allowed(&self) -> Vec<(String, String)> {
        self.scene.allowed.clone()
    }

    /// Adds a box obstacle: `size` its full extents along its pose's x, y, z (metres).
    #[pyo3(signature = (name, size, pose=None))]
    fn add_box(
        &mut self,
        name: &str,
        size: [f64; 3],
        pose: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let mut f = fields(name, "box", pose)?;
        f.size = Some(size);
        self.add(&f)
    }

    /// Adds a cylinder obstacle of `radius` and `length` (metres), its axis along its
    /// pose's z.
    #[pyo3(signature = (name, radius, length, pose=None))]
    fn add_cylinder(
        &mut self,
        name: &str,
        radius: f64,
        length: f64,
        pose: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let mut f = fields(name, "cylinder", pose)?;
        (f.radius, f.length) = (Some(radius), Some(length));
        self.add(&f)
    }

    /// Adds a sphere obstacle of `radius` (metres).
    #[pyo3(signature = (name, radius, pose=None))]
    fn add_sphere(
        &mut self,
        name: &str,
        radius: f64,
        pose: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let mut f = fields(name, "sphere", pose)?;
        f.radius = Some(radius);
        self.add(&f)
    }

    /// Adds a mesh obstacle from `file` (STL, OBJ or COLLADA), scaled per axis by `scale`;
    /// `mesh` is `"convex-hull"` (its dilated hull, the default) or `"trimesh"`.
    #[pyo3(signature = (name, file, pose=None, scale=(1.0, 1.0, 1.0), mesh="convex-hull"))]
    fn add_mesh(
        &mut self,
        name: &str,
        file: PathBuf,
        pose: Option<&Bound<'_, PyAny>>,
        scale: (f64, f64, f64),
        mesh: &str,
    ) -> PyResult<()> {
        let mut f = fields(name, "mesh", pose)?;
        // A relative path is relative to the working directory, as Python's own are.
        let file = std::path::absolute(&file).unwrap_or(file);
        f.file = Some(file.to_string_lossy().into_owned());
        f.scale = Some([scale.0, scale.1, scale.2]);
        f.mesh = Some(mesh.into());
        self.add(&f)
    }

    /// Attaches an object to robot link `link`: `shape` is `"cylinder"` (the carried
    /// column: `radius`, `length`), `"box"` (`size`), `"sphere"`, `"capsule"` or `"cone"`;
    /// `pose` is in the link's frame. `touch_links` are never checked against it. `mass`
    /// (kg) or `density` (kg/m^3) make it a load of the dynamics.
    #[pyo3(signature = (name, link, shape="cylinder", size=None, radius=None, length=None,
                        pose=None, touch_links=Vec::new(), mass=None, density=None))]
    #[allow(clippy::too_many_arguments)]
    fn attach(
        &mut self,
        name: &str,
        link: &str,
        shape: &str,
        size: Option<[f64; 3]>,
        radius: Option<f64>,
        length: Option<f64>,
        pose: Option<&Bound<'_, PyAny>>,
        touch_links: Vec<String>,
        mass: Option<f64>,
        density: Option<f64>,
    ) -> PyResult<()> {
        let mut f = fields(name, shape, pose)?;
        (f.size, f.radius, f.length) = (size, radius, length);
        (f.link, f.touch_links) = (Some(link.into()), Some(touch_links));
        (f.mass, f.density) = (mass, density);
        self.add(&f)
    }

    /// Never checks the pair `a`, `b` (links, obstacles or carried objects, by name).
    fn allow(&mut self, a: &str, b: &str) {
        Arc::make_mut(&mut self.scene)
            .allowed
            .push((a.into(), b.into()));
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene('{}', {} obstacles, {} attached, margin {} m)",
            self.scene.name,
            self.scene.obstacles.len(),
            self.scene.attached.len(),
            self.scene.margin
        )
    }
}

/// The scene to check: `scene`, with `margin` in place of its own when given.
/// Replacing a margin the scene gave is said as a `UserWarning`.
fn with_margin(py: Python<'_>, scene: &PyScene, margin: Option<f64>) -> PyResult<Arc<Scene>> {
    let mut scene = scene.scene.clone();
    if let Some(m) = margin {
        if !(m.is_finite() && m >= 0.0) {
            return Err(InputError::new_err(format!(
                "margin={m}: give a non-negative number of metres"
            )));
        }
        if let Some(note) = apply_margin(Arc::make_mut(&mut scene), m) {
            PyErr::warn(py, &py.get_type::<PyUserWarning>(), &CString::new(note)?, 1)?;
        }
    }
    Ok(scene)
}

/// The clearance of `robot` in `scene` at configuration `q`: a dict with the fields of
/// `loadplan clearance --json` (`clear`, `min_clearance`, `nearest` with its `pair`,
/// `distance` and `witness` points in the world frame, `colliding`: the pairs within the
/// margin, `close_pairs`: those within `band` metres of the nearest, ...). `margin`
/// replaces the scene's; `srdf` names a file whose `<disable_collisions>` pairs are not
/// checked.
#[pyfunction]
#[pyo3(signature = (robot, scene, q, margin=None, band=0.1, srdf=None))]
pub fn clearance<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    scene: &PyScene,
    q: &Bound<'py, PyAny>,
    margin: Option<f64>,
    band: f64,
    srdf: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let q = convert::vector(q, "q", &robot.robot)?;
    if !(band.is_finite() && band >= 0.0) {
        return Err(InputError::new_err(format!(
            "band={band}: give a non-negative number of metres"
        )));
    }
    let scene = with_margin(py, scene, margin)?;
    let pairs = read_srdf(srdf.as_deref()).map_err(input_error)?;
    let world =
        CollisionWorld::new(&robot.robot, &scene, &pairs, srdf.as_deref()).map_err(input_error)?;
    let mut ws = world.workspace();
    let report = world.clearance(&q, band, &mut ws);
    json_object(
        py,
        &ClearanceJson {
            report: &report,
            joints: &q,
            allowed_pairs: world.allowed_pairs(),
        },
    )
}

/// The certified check of `trajectory` for `robot` in `scene`: every pair (links, carried
/// objects, obstacles) is proven at least the margin apart at every instant, not only at
/// samples. A dict with the fields of `loadplan check --json` (`clear`, `certified`,
/// `min_clearance`, `pair`, `at_time`, `collisions` with their intervals, ...; its
/// `trajectory` names the trajectory's method, where the CLI's names its file). With
/// `sampled` (seconds) it checks samples instead, as sampling checkers do. Runs without
/// the GIL.
#[pyfunction]
#[pyo3(signature = (robot, scene, trajectory, margin=None, srdf=None, sampled=None))]
pub fn check<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    scene: &PyScene,
    trajectory: &PyTrajectory,
    margin: Option<f64>,
    srdf: Option<PathBuf>,
    sampled: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = &robot.robot;
    let trajectory = trajectory
        .trajectory
        .with_joint_order(&robot.active_joint_names())
        .map_err(|e| InputError::new_err(format!("trajectory: {e}")))?;
    if let Some(step) = sampled
        && !(step.is_finite() && step > 0.0)
    {
        return Err(InputError::new_err(format!(
            "sampled={step}: give a positive number of seconds"
        )));
    }
    let scene = with_margin(py, scene, margin)?;
    let pairs = read_srdf(srdf.as_deref()).map_err(input_error)?;
    let world = CollisionWorld::new(robot, &scene, &pairs, srdf.as_deref()).map_err(input_error)?;
    let report = py.detach(|| {
        let mut ws = world.workspace();
        match sampled {
            Some(step) => world.check_sampled(&trajectory, step, &mut ws),
            None => world.check(&trajectory, &CheckOptions::default(), &mut ws),
        }
    });
    json_object(
        py,
        &CheckJson {
            report: &report,
            trajectory: trajectory.label().to_string(),
            duration: trajectory.duration(),
            allowed_pairs: world.allowed_pairs(),
        },
    )
}
