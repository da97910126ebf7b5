//! The scene: obstacles in the world frame, the robot's base pose, a safety margin, objects
//! attached to robot links (the carried column), and allowed pairs. Read from TOML or
//! JSON (the same structure), from MoveIt's `.scene` text format ([`crate::moveit`]) or
//! from its PlanningScene message in YAML ([`crate::planning_scene`]).
//!
//! ```toml
//! name = "loading cell"
//! margin = 0.01                     # metres kept free around every checked pair
//!
//! [robot]                           # T_world_root; default identity
//! xyz = [0.0, 0.0, 0.0]
//! rpy = [0.0, 0.0, 0.0]             # or quaternion = [x, y, z, w]
//!
//! [[obstacle]]
//! name = "rack"
//! type = "box"                      # box, cylinder, sphere, capsule, cone, mesh
//! size = [0.6, 0.4, 1.2]            # box: full extents along x, y, z
//! xyz = [1.2, -0.6, 0.6]            # pose of the shape's centre in the world
//! rpy = [0.0, 0.0, 0.0]
//!
//! [[obstacle]]
//! name = "post"
//! type = "cylinder"                 # cylinder, capsule, cone: radius, length along z
//! radius = 0.05
//! length = 1.0
//! xyz = [0.8, 0.4, 0.5]
//!
//! [[obstacle]]
//! name = "fixture"
//! type = "mesh"                     # STL or OBJ, relative to this file
//! file = "fixture.stl"
//! scale = [0.001, 0.001, 0.001]     # optional
//! mesh = "convex-hull"              # or "trimesh" (default convex-hull: it contains the
//!                                   # mesh; a triangle mesh is only its surface, and a body
//!                                   # wholly inside a closed one is not seen)
//!
//! [[attached]]                      # carried with a link
//! name = "column"
//! link = "gripper"
//! type = "cylinder"
//! radius = 0.06
//! length = 0.6
//! xyz = [0.0, 0.0, 0.36]            # pose in the link's frame
//! touch_links = ["gripper"]         # links it may touch (besides its own)
//! density = 7850.0                  # optional, kg/m^3 (steel), or mass = 44.4 (kg): its
//!                                   # inertia then comes from the shape, as a uniform solid
//!
//! [[allow]]                         # a pair never checked
//! a = "link_1"
//! b = "rack"
//! ```

use loadplan_robot::geometry::{self, CollisionGeometry, MeshMode, ShapeSpec};
use loadplan_robot::mass;
use loadplan_robot::{FileError, Isometry, nalgebra as na};
use serde::Deserialize;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// A named object: one or more shapes.
#[derive(Clone, Debug)]
pub struct Object {
    /// Unique name.
    pub name: String,
    /// Its shapes; each `origin` is the shape's pose in the world (obstacles) or in the
    /// link's frame (attached objects).
    pub geometry: Vec<CollisionGeometry>,
}

/// An object carried with a robot link.
#[derive(Clone, Debug)]
pub struct Attached {
    /// The object.
    pub object: Object,
    /// The link it is fixed to.
    pub link: String,
    /// Other links it may touch (never checked against it).
    pub touch_links: Vec<String>,
    /// Its mass properties in the link's frame (a uniform solid of the given mass or
    /// density), when the file gives `mass` or `density`.
    pub inertial: Option<loadplan_robot::Inertial>,
}

/// A scene, ready to be combined with a robot.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it came from.
    pub source: PathBuf,
    /// Its name.
    pub name: String,
    /// Clearance every checked pair must keep, metres (>= 0).
    pub margin: f64,
    /// `T_world_root`: where the robot's root link sits in the world.
    pub robot_pose: Isometry,
    /// Fixed obstacles, in the world frame.
    pub obstacles: Vec<Object>,
    /// Objects fixed to robot links.
    pub attached: Vec<Attached>,
    /// Pairs of names (links, obstacles, attached objects) never checked; a name that is
    /// none of these is refused when the scene meets a robot.
    pub allowed: Vec<(String, String)>,
    /// The allowed pairs of a PlanningScene's allowed collision matrix: never checked
    /// where both names are links of the robot or objects of the scene. A matrix names
    /// whatever its scene had (links of a gripper this robot lacks, objects removed
    /// since), so a pair with another name is left out, as MoveIt leaves out entries
    /// that name nothing, and [`crate::CollisionWorld::new`] names it in a note.
    pub matrix_allowed: Vec<(String, String)>,
    /// `(object, frame)` for obstacles a PlanningScene file placed in a frame it does not
    /// define: the frame must be the robot's root link (checked by
    /// [`crate::CollisionWorld::new`]); their shapes are given relative to it, which
    /// such a file puts at the world origin.
    pub root_frames: Vec<(String, String)>,
    /// What the reader noticed and did not use (each with the file and line).
    pub notes: Vec<String>,
}

impl Object {
    /// True when `other` is this object: the same name and the same geometry in the same
    /// places (the very same shapes, not equal copies).
    fn same(&self, other: &Object) -> bool {
        self.name == other.name
            && self.geometry.len() == other.geometry.len()
            && self
                .geometry
                .iter()
                .zip(&other.geometry)
                .all(|(a, b)| crate::bodies::same_geometry(a, b))
    }
}

impl Scene {
    /// True when a collision world of `other` would be built as one of this scene (its
    /// margin, name and notes aside): the same file, robot pose, obstacles, attached
    /// objects (with their links, touch links and mass) and allowed pairs.
    pub(crate) fn same_objects(&self, other: &Scene) -> bool {
        let objects = |a: &[Object], b: &[Object]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same(y))
        };
        self.source == other.source
            && self.robot_pose == other.robot_pose
            && objects(&self.obstacles, &other.obstacles)
            && self.attached.len() == other.attached.len()
            && self.attached.iter().zip(&other.attached).all(|(a, b)| {
                a.object.same(&b.object)
                    && a.link == b.link
                    && a.touch_links == b.touch_links
                    && a.inertial == b.inertial
            })
            && self.allowed == other.allowed
            && self.matrix_allowed == other.matrix_allowed
            && self.root_frames == other.root_frames
    }
}

/// A scene file's TOML or JSON form, as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    name: Option<String>,
    #[serde(default)]
    margin: f64,
    robot: Option<PoseFields>,
    #[serde(default, rename = "obstacle")]
    obstacles: Vec<ObjectFields>,
    #[serde(default)]
    attached: Vec<ObjectFields>,
    #[serde(default)]
    allow: Vec<AllowFields>,
}

/// A pose as written in scene and task files: `xyz` (metres, default 0) and `rpy`
/// (fixed-axis roll, pitch, yaw, radians) or `quaternion` (`[x, y, z, w]`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseFields {
    /// Position, metres.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation as roll, pitch, yaw about fixed x, y, z.
    pub rpy: Option<[f64; 3]>,
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub quaternion: Option<[f64; 4]>,
}

impl PoseFields {
    /// The pose; `what` builds the error for the element.
    pub fn to_pose<E>(&self, what: &dyn Fn(String) -> E) -> Result<Isometry, E> {
        pose_from(self.xyz, self.rpy, self.quaternion, what)
    }
}

/// One `[[obstacle]]` or `[[attached]]` entry as written (see the module docs); `link`
/// and `touch_links` belong to attached objects only. Task files use the same entries.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFields {
    /// Unique name.
    pub name: String,
    /// Shape type: box, cylinder, sphere, capsule, cone, mesh.
    #[serde(rename = "type")]
    pub kind: String,
    /// Box: full extents, metres.
    pub size: Option<[f64; 3]>,
    /// Cylinder, capsule, cone, sphere: radius, metres.
    pub radius: Option<f64>,
    /// Cylinder, capsule, cone: length along z, metres.
    pub length: Option<f64>,
    /// Mesh: file, relative to the file that names it.
    pub file: Option<String>,
    /// Mesh: per-axis scale.
    pub scale: Option<[f64; 3]>,
    /// Mesh: "convex-hull" (default) or "trimesh" ("convex_hull" is read too).
    pub mesh: Option<String>,
    /// Position, metres.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation as fixed-axis roll, pitch, yaw, radians.
    pub rpy: Option<[f64; 3]>,
    /// Orientation as a unit quaternion [x, y, z, w].
    pub quaternion: Option<[f64; 4]>,
    /// Attached objects: the link that carries it.
    pub link: Option<String>,
    /// Attached objects: links it may touch.
    pub touch_links: Option<Vec<String>>,
    /// Attached objects: mass, kg.
    pub mass: Option<f64>,
    /// Attached objects: density of its material, kg/m^3.
    pub density: Option<f64>,
}

impl ObjectFields {
    /// This entry as an attached object; `path` is the file it came from (messages, and
    /// the folder of mesh files).
    pub fn to_attached(&self, path: &Path) -> Result<Attached, FileError> {
        let link = self.link.clone().ok_or_else(|| FileError::Invalid {
            path: path.to_path_buf(),
            element: format!("attached object '{}'", self.name),
            message: "needs link = \"LINK\", the link that carries it".into(),
        })?;
        let object = object(self, "attached object", path)?;
        let inertial = self.heft(path)?.map(|heft| {
            let g = &object.geometry[0];
            let mesh = match &g.spec {
                ShapeSpec::Mesh { path, scale, .. } => Some(geometry::read_mesh(path, *scale)),
                _ => None,
            }
            .transpose();
            mesh.and_then(|mesh| mass::solid_inertial(&g.spec, mesh.as_ref(), heft))
                .map(|i| i.transformed(&g.origin))
                .map_err(|message| FileError::Invalid {
                    path: path.to_path_buf(),
                    element: format!("attached object '{}'", self.name),
                    message,
                })
        });
        Ok(Attached {
            object,
            link,
            touch_links: self.touch_links.clone().unwrap_or_default(),
            inertial: inertial.transpose()?,
        })
    }

    /// This entry as an obstacle, fixed in the world; `path` is the file it came from
    /// (messages, and the folder of mesh files).
    pub fn to_obstacle(&self, path: &Path) -> Result<Object, FileError> {
        let invalid = |message: &str| FileError::Invalid {
            path: path.to_path_buf(),
            element: format!("obstacle '{}'", self.name),
            message: message.into(),
        };
        if self.link.is_some() || self.touch_links.is_some() {
            return Err(invalid(
                "an obstacle is fixed in the world; an object carried by a link is an [[attached]] entry",
            ));
        }
        if self.mass.is_some() || self.density.is_some() {
            return Err(invalid(
                "mass and density are for carried ([[attached]]) objects; an obstacle does not move",
            ));
        }
        object(self, "obstacle", path)
    }

    /// `mass` or `density`, checked (positive, not both).
    fn heft(&self, path: &Path) -> Result<Option<mass::Heft>, FileError> {
        let bad = |message: String| FileError::Invalid {
            path: path.to_path_buf(),
            element: format!("attached object '{}'", self.name),
            message,
        };
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(format!("{what} must be a positive number, got {v}")))
            }
        };
        match (self.mass, self.density) {
            (Some(_), Some(_)) => Err(bad("give mass or density, not both".into())),
            (Some(m), None) => Ok(Some(mass::Heft::Mass(positive("mass (kg)", m)?))),
            (None, Some(d)) => Ok(Some(mass::Heft::Density(positive("density (kg/m^3)", d)?))),
            (None, None) => Ok(None),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AllowFields {
    a: String,
    b: String,
}

/// A pose from `xyz` and `rpy` (fixed-axis roll, pitch, yaw) or a unit quaternion
/// `[x, y, z, w]` (identity when neither); `what` builds the error for the element.
pub fn pose_from<E>(
    xyz: [f64; 3],
    rpy: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
    what: &dyn Fn(String) -> E,
) -> Result<Isometry, E> {
    if xyz.iter().any(|v| !v.is_finite()) {
        return Err(what("xyz must be finite numbers".into()));
    }
    let rotation = match (rpy, quaternion) {
        (Some(_), Some(_)) => return Err(what("give rpy or quaternion, not both".into())),
        (Some(r), None) => {
            if r.iter().any(|v| !v.is_finite()) {
                return Err(what("rpy must be finite numbers".into()));
            }
            na::UnitQuaternion::from_euler_angles(r[0], r[1], r[2])
        }
        (None, Some([x, y, z, w])) => {
            let norm = (x * x + y * y + z * z + w * w).sqrt();
            if !norm.is_finite() || (norm - 1.0).abs() > 1e-6 {
                return Err(what(format!(
                    "quaternion [{x}, {y}, {z}, {w}] has norm {norm}: give a unit quaternion [x, y, z, w]"
                )));
            }
            na::UnitQuaternion::from_quaternion(na::Quaternion::new(w, x, y, z))
        }
        (None, None) => na::UnitQuaternion::identity(),
    };
    Ok(Isometry::from_parts(
        na::Translation3::new(xyz[0], xyz[1], xyz[2]),
        rotation,
    ))
}

/// A collision element from a shape type and its dimensions. `dir` anchors mesh files;
/// `what` builds the error for this element.
pub(crate) fn shape(
    kind: &str,
    dims: ShapeDims<'_>,
    origin: Isometry,
    dir: &Path,
    what: &dyn Fn(String) -> FileError,
) -> Result<CollisionGeometry, FileError> {
    let positive = |name: &str, v: Option<f64>| -> Result<f64, FileError> {
        match v {
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(x) => Err(what(format!("{name} must be a positive number, got {x}"))),
            None => Err(what(format!("a {kind} needs {name}"))),
        }
    };
    let spec = match kind {
        "box" => {
            let size = dims
                .size
                .ok_or_else(|| what("a box needs size = [x, y, z]".into()))?;
            if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(what(format!("box size must be positive, got {size:?}")));
            }
            ShapeSpec::Box { size }
        }
        "cylinder" => ShapeSpec::Cylinder {
            radius: positive("radius", dims.radius)?,
            length: positive("length", dims.length)?,
        },
        "capsule" => ShapeSpec::Capsule {
            radius: positive("radius", dims.radius)?,
            length: positive("length", dims.length)?,
        },
        "cone" => ShapeSpec::Cone {
            radius: positive("radius", dims.radius)?,
            length: positive("length", dims.length)?,
        },
        "sphere" => ShapeSpec::Sphere {
            radius: positive("radius", dims.radius)?,
        },
        "mesh" => {
            let file = dims
                .file
                .ok_or_else(|| what("a mesh needs file = \"PATH\"".into()))?;
            let scale = dims.scale.unwrap_or([1.0; 3]);
            if scale.iter().any(|s| !s.is_finite() || *s == 0.0) {
                return Err(what(format!(
                    "mesh scale must be finite and non-zero, got {scale:?}"
                )));
            }
            let mode = match dims.mesh.map(MeshMode::from_name) {
                None => MeshMode::ConvexHull,
                Some(Ok(mode @ (MeshMode::ConvexHull | MeshMode::TriMesh))) => mode,
                Some(Ok(MeshMode::Decomposed)) => {
                    return Err(what(
                        "mesh = \"decomposed\": an obstacle's mesh is \"convex-hull\" or \"trimesh\""
                            .into(),
                    ));
                }
                Some(Err(message)) => return Err(what(format!("mesh = {message}"))),
            };
            let path = dir.join(file);
            return geometry::load_mesh(
                None,
                origin,
                file,
                &path,
                scale,
                mode,
                loadplan_robot::hull::DEFAULT_HULL_VERTICES,
            )
            .map_err(what);
        }
        other => {
            return Err(what(format!(
                "unknown shape type '{other}': use box, cylinder, sphere, capsule, cone or mesh"
            )));
        }
    };
    Ok(CollisionGeometry::primitive(None, origin, spec))
}

/// The dimensions a shape may have; which are needed depends on the type.
#[derive(Clone, Copy, Default)]
pub(crate) struct ShapeDims<'a> {
    pub size: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub file: Option<&'a str>,
    pub scale: Option<[f64; 3]>,
    pub mesh: Option<&'a str>,
}

fn object(fields: &ObjectFields, role: &str, path: &Path) -> Result<Object, FileError> {
    let what = |message: String| FileError::Invalid {
        path: path.to_path_buf(),
        element: format!("{role} '{}'", fields.name),
        message,
    };
    let origin = pose_from(fields.xyz, fields.rpy, fields.quaternion, &what)?;
    let dims = ShapeDims {
        size: fields.size,
        radius: fields.radius,
        length: fields.length,
        file: fields.file.as_deref(),
        scale: fields.scale,
        mesh: fields.mesh.as_deref(),
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(Object {
        name: fields.name.clone(),
        geometry: vec![shape(&fields.kind, dims, origin, dir, &what)?],
    })
}

impl Scene {
    /// A scene with nothing in it: the robot at the identity, no margin.
    pub fn empty() -> Scene {
        Scene {
            source: PathBuf::new(),
            name: String::new(),
            margin: 0.0,
            robot_pose: Isometry::identity(),
            obstacles: Vec::new(),
            attached: Vec::new(),
            allowed: Vec::new(),
            matrix_allowed: Vec::new(),
            root_frames: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// A scene from its TOML or JSON form, read from `path` (for messages).
    pub(crate) fn from_file(file: SceneFile, path: &Path) -> Result<Scene, FileError> {
        let invalid = |element: &str, message: String| FileError::Invalid {
            path: path.to_path_buf(),
            element: element.to_string(),
            message,
        };
        if !(file.margin.is_finite() && file.margin >= 0.0) {
            return Err(invalid(
                "margin",
                format!(
                    "must be a non-negative number of metres, got {}",
                    file.margin
                ),
            ));
        }
        let robot_pose = match &file.robot {
            Some(p) => p.to_pose(&|m| invalid("[robot]", m))?,
            None => Isometry::identity(),
        };
        let obstacles = file
            .obstacles
            .iter()
            .map(|o| o.to_obstacle(path))
            .collect::<Result<Vec<_>, _>>()?;
        let attached = file
            .attached
            .iter()
            .map(|a| a.to_attached(path))
            .collect::<Result<Vec<_>, FileError>>()?;
        let scene = Scene {
            source: path.to_path_buf(),
            name: file.name.unwrap_or_else(|| {
                path.file_stem()
                    .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
            }),
            margin: file.margin,
            robot_pose,
            obstacles,
            attached,
            allowed: file.allow.into_iter().map(|a| (a.a, a.b)).collect(),
            matrix_allowed: Vec::new(),
            root_frames: Vec::new(),
            notes: Vec::new(),
        };
        scene.check_names()?;
        Ok(scene)
    }

    /// Adds an entry as a scene file's `[[obstacle]]` (without `link`) or `[[attached]]`
    /// (with `link`) is read, with the same checks and a unique name; `path` names the
    /// caller in messages and anchors relative mesh files. On an error nothing is added.
    pub fn add(&mut self, fields: &ObjectFields, path: &Path) -> Result<(), FileError> {
        if fields.link.is_some() {
            self.attached.push(fields.to_attached(path)?);
        } else {
            self.obstacles.push(fields.to_obstacle(path)?);
        }
        if let Err(e) = self.check_names() {
            if fields.link.is_some() {
                self.attached.pop();
            } else {
                self.obstacles.pop();
            }
            return Err(e);
        }
        Ok(())
    }

    /// Refuses duplicate object names (obstacles and attached objects share one space).
    pub fn check_names(&self) -> Result<(), FileError> {
        let mut seen = HashSet::new();
        for name in self
            .obstacles
            .iter()
            .map(|o| &o.name)
            .chain(self.attached.iter().map(|a| &a.object.name))
        {
            if name.is_empty() {
                return Err(FileError::Invalid {
                    path: self.source.clone(),
                    element: "an object".into(),
                    message: "has an empty name".into(),
                });
            }
            if !seen.insert(name) {
                return Err(FileError::Invalid {
                    path: self.source.clone(),
                    element: format!("object '{name}'"),
                    message: "the name is used twice; names must be unique".into(),
                });
            }
        }
        Ok(())
    }
}
