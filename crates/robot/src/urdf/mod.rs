//! Loading a URDF into a [`Robot`]: [`read`] reads the document (with line numbers, as
//! urdfdom reads it, physics leniently) into urdf-rs's description types, this module
//! builds the model from them, and [`tree`] chooses the planning chain.

mod document;
mod read;
mod tree;

use crate::Isometry;
use crate::Location;
use crate::chain::ChainKinematics;
use crate::error::RobotError;
use crate::geometry::{self, CollisionGeometry, MeshMode, ShapeSpec, Visual, VisualGeometry};
use crate::limits::{self, LimitsFile};
use crate::model::{Joint, JointKind, JointLimits, Link, Mimic, Robot};
use crate::xacro::Expansion;
use k::nalgebra as na;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How to load a robot: which chain to plan for, where to find meshes, how they become
/// collision shapes, which limits to add.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Base link of the planning chain; default: the root link.
    pub base: Option<String>,
    /// Tip link of the planning chain; default: `tool0` when it exists, else the one leaf
    /// link.
    pub tip: Option<String>,
    /// Folders searched for `package://NAME/...` mesh URIs, in order. Callers that follow
    /// ROS build them with [`geometry::package_search_paths`].
    pub package_paths: Vec<PathBuf>,
    /// How meshes become collision shapes.
    pub mesh_mode: MeshMode,
    /// Most vertices of a mesh's convex hull (default
    /// [`DEFAULT_HULL_VERTICES`](crate::hull::DEFAULT_HULL_VERTICES)); the hull is dilated
    /// to hold the whole mesh.
    pub hull_vertices: usize,
    /// A limits file (TOML or MoveIt YAML) with acceleration, jerk and other overrides.
    pub limits: Option<PathBuf>,
    /// Whether a tree whose tip cannot be chosen (no tip given, no `tool0`, several
    /// leaves) is an error (default), or loads with an empty chain (the root alone, no
    /// active joints) and a note: for commands that show the model without planning.
    pub require_chain: bool,
    /// Arguments of a xacro description (`NAME`, `VALUE`), as `NAME:=VALUE` on xacro's
    /// command line.
    pub xacro_args: Vec<(String, String)>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            base: None,
            tip: None,
            package_paths: Vec::new(),
            mesh_mode: MeshMode::default(),
            hull_vertices: crate::hull::DEFAULT_HULL_VERTICES,
            limits: None,
            require_chain: true,
            xacro_args: Vec::new(),
        }
    }
}

/// True when `path` names a xacro file (`.xacro`, or `.urdf.xacro`).
pub fn is_xacro(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

/// The URDF text of the robot description at `path`: the file itself, or its expansion
/// when it is a xacro file (with `options.xacro_args`, packages found in
/// `options.package_paths`), with what the expansion reported.
pub fn read_description(path: &Path, options: &LoadOptions) -> Result<Expansion, RobotError> {
    if is_xacro(path) {
        return Ok(crate::xacro::expand(
            path,
            &options.xacro_args,
            &options.package_paths,
        )?);
    }
    let urdf = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(Expansion {
        urdf,
        warnings: Vec::new(),
    })
}

/// The notes that a robot's description gave as it was read ([`read_description`]), as
/// [`Robot::with_notes`] takes them.
pub fn description_notes(description: &Expansion) -> Vec<String> {
    description
        .warnings
        .iter()
        .map(|w| format!("xacro: {w}"))
        .collect()
}

impl Robot {
    /// Loads the URDF (or xacro description, expanded first) at `path` and builds the
    /// model and its planning chain.
    pub fn load(path: &Path, options: &LoadOptions) -> Result<Robot, RobotError> {
        let description = read_description(path, options)?;
        let limits = options
            .limits
            .as_deref()
            .map(LimitsFile::read)
            .transpose()?;
        Ok(
            Self::from_urdf_str(&description.urdf, path, options, limits.as_ref())?
                .with_notes(description_notes(&description)),
        )
    }

    /// Builds a model from URDF text. `path` names the text in messages and anchors
    /// relative mesh paths; `limits` is an already read limits file (its path is taken
    /// from `options.limits`).
    pub fn from_urdf_str(
        text: &str,
        path: &Path,
        options: &LoadOptions,
        limits_file: Option<&LimitsFile>,
    ) -> Result<Robot, RobotError> {
        let document::Document {
            description: parsed,
            lines,
            mut notes,
        } = document::read(text, path)?;
        let link_index: HashMap<&str, usize> = parsed
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let joint_index: HashMap<&str, usize> = parsed
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();

        let mut joints: Vec<Joint> = parsed
            .joints
            .iter()
            .map(|j| build_joint(j, &link_index, &joint_index))
            .collect();
        let limits_path = options.limits.as_deref();
        limits::apply(
            &mut joints,
            limits_file.map(|f| (limits_path.unwrap_or(Path::new("limits")), f)),
            &mut notes,
        )?;
        note_unknown_efforts(&joints, &mut notes);

        let mut links = build_links(&parsed, &lines, path, options, &mut notes)?;
        note_missing_visuals(&links, &mut notes);
        for (j, joint) in joints.iter().enumerate() {
            links[joint.child].parent_joint = Some(j);
        }
        let root = links
            .iter()
            .position(|l| l.parent_joint.is_none())
            .expect("the document check found exactly one root");
        let joint_order = tree::topological_order(&links, &joints, root);
        let chain = tree::choose_chain(&links, &joints, root, path, options, &mut notes)?;
        let mimic_order = tree::mimic_order(&joints);
        let held = tree::held_positions(&joints, &chain, &mut notes);
        let chain_kinematics = ChainKinematics::new(&joints, &chain, &held);
        Ok(Robot {
            name: parsed.name.clone(),
            source: path.to_path_buf(),
            links,
            joints,
            root,
            joint_order,
            chain,
            held,
            mimic_order,
            chain_kinematics,
            notes,
            description: Arc::new(parsed),
        })
    }
}

/// Notes the movable joints without an effort limit (their torques are not checked).
fn note_unknown_efforts(joints: &[Joint], notes: &mut Vec<String>) {
    let unknown: Vec<&str> = joints
        .iter()
        .filter(|j| j.kind.is_movable() && j.mimic.is_none() && j.limits.effort.is_infinite())
        .map(|j| j.name.as_str())
        .collect();
    if !unknown.is_empty() {
        notes.push(format!(
        "no effort limit for {} (0 or none in the URDF means unknown): torques are not checked against them; give them in a limits file (effort = N m)",
        unknown.join(", ")
    ));
    }
}

/// The links of `parsed` with their collision geometry (meshes loaded as `options` say;
/// where convex pieces could not be shown to hold a mesh, its hull, with a note), visuals
/// and inertials; `lines` places their elements in `path` for messages.
fn build_links(
    parsed: &urdf_rs::Robot,
    lines: &document::SourceLines,
    path: &Path,
    options: &LoadOptions,
    notes: &mut Vec<String>,
) -> Result<Vec<Link>, RobotError> {
    let urdf_dir = path.parent().unwrap_or(Path::new("."));
    let mut links = Vec::with_capacity(parsed.links.len());
    for l in &parsed.links {
        let mut collision = Vec::with_capacity(l.collision.len());
        for (i, c) in l.collision.iter().enumerate() {
            let line = lines
                .collisions
                .get(&l.name)
                .and_then(|v| v.get(i))
                .copied();
            let at = Location::new(path, line);
            let g = build_collision(c, &l.name, at.clone(), urdf_dir, options)?;
            if let ShapeSpec::Mesh {
                representation,
                uri,
                ..
            } = &g.spec
            {
                if *representation != options.mesh_mode {
                    notes.push(format!(
                    "{at}: link '{}': the convex pieces of {uri} could not be shown to hold its surface within {} mm (in the work budget); its convex hull is used",
                    l.name,
                    1e3 * crate::decompose::MAX_DILATION
                ));
                }
            }
            collision.push(g);
        }
        links.push(Link {
            name: l.name.clone(),
            parent_joint: None,
            collision,
            visual: l
                .visual
                .iter()
                .map(|v| build_visual(v, &parsed.materials, urdf_dir, options))
                .collect(),
            inertial: lines
                .massive
                .contains(&l.name)
                .then(|| build_inertial(&l.inertial)),
        });
    }
    Ok(links)
}

/// Notes the links whose visual meshes are missing (viewers draw their collision
/// geometry).
fn note_missing_visuals(links: &[Link], notes: &mut Vec<String>) {
    for link in links {
        let missing: Vec<&str> = link
            .visual
            .iter()
            .filter_map(|v| match &v.geometry {
                VisualGeometry::Mesh { uri, path, .. } => path
                    .as_ref()
                    .map_or(true, |p| !p.is_file())
                    .then_some(uri.as_str()),
                VisualGeometry::Primitive(_) => None,
            })
            .collect();
        if !missing.is_empty() {
            notes.push(format!(
            "link '{}': visual mesh {} not found: viewers draw its collision geometry (kinematics, collision and planning need only the collision meshes)",
            link.name,
            missing.join(", ")
        ));
        }
    }
}

/// `<origin xyz rpy>` as `T_parent_child`; URDF rpy is roll about x, then pitch about y,
/// then yaw about z, all about fixed axes.
fn pose_from_urdf(p: &urdf_rs::Pose) -> Isometry {
    Isometry::from_parts(
        na::Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        na::UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// A URDF velocity or effort limit: 0 (as ROS-Industrial files write efforts, and some
/// files velocities) or none means unknown, infinite.
fn rate(value: f64) -> f64 {
    if value > 0.0 { value } else { f64::INFINITY }
}

/// A link's `<inertial>`, in the link frame: the inertia tensor is given in the frame of
/// the element's `<origin>` (centre of mass at its xyz, axes turned by its rpy).
fn build_inertial(i: &urdf_rs::Inertial) -> crate::model::Inertial {
    let t = &i.inertia;
    let inertia = na::Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    crate::model::Inertial {
        mass: i.mass.value,
        com: na::Vector3::zeros(),
        inertia,
    }
    .transformed(&pose_from_urdf(&i.origin))
}

fn build_joint(
    j: &urdf_rs::Joint,
    link_index: &HashMap<&str, usize>,
    joint_index: &HashMap<&str, usize>,
) -> Joint {
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Fixed,
    };
    let limits = match kind {
        JointKind::Revolute | JointKind::Prismatic => JointLimits {
            lower: j.limit.lower,
            upper: j.limit.upper,
            velocity: rate(j.limit.velocity),
            acceleration: f64::INFINITY,
            jerk: f64::INFINITY,
            effort: rate(j.limit.effort),
        },
        JointKind::Continuous => JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: rate(j.limit.velocity),
            acceleration: f64::INFINITY,
            jerk: f64::INFINITY,
            effort: rate(j.limit.effort),
        },
        JointKind::Fixed => JointLimits {
            lower: 0.0,
            upper: 0.0,
            velocity: 0.0,
            acceleration: 0.0,
            jerk: 0.0,
            effort: 0.0,
        },
    };
    Joint {
        name: j.name.clone(),
        kind,
        parent: link_index[j.parent.link.as_str()],
        child: link_index[j.child.link.as_str()],
        origin: pose_from_urdf(&j.origin),
        axis: na::Unit::new_normalize(na::Vector3::new(
            j.axis.xyz[0],
            j.axis.xyz[1],
            j.axis.xyz[2],
        )),
        limits,
        mimic: j.mimic.as_ref().map(|m| Mimic {
            joint: joint_index[m.joint.as_str()],
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
    }
}

fn build_visual(
    v: &urdf_rs::Visual,
    materials: &[urdf_rs::Material],
    urdf_dir: &Path,
    options: &LoadOptions,
) -> Visual {
    let geometry = match &v.geometry {
        urdf_rs::Geometry::Box { size } => {
            VisualGeometry::Primitive(ShapeSpec::Box { size: size.0 })
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            VisualGeometry::Primitive(ShapeSpec::Cylinder {
                radius: *radius,
                length: *length,
            })
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            VisualGeometry::Primitive(ShapeSpec::Capsule {
                radius: *radius,
                length: *length,
            })
        }
        urdf_rs::Geometry::Sphere { radius } => {
            VisualGeometry::Primitive(ShapeSpec::Sphere { radius: *radius })
        }
        urdf_rs::Geometry::Mesh { filename, scale } => VisualGeometry::Mesh {
            uri: filename.clone(),
            path: geometry::resolve_mesh_uri(filename, urdf_dir, &options.package_paths)
                .map_err(|u| format!("package '{}' not found", u.package)),
            scale: scale.map_or([1.0; 3], |s| s.0),
        },
    };
    let color = v.material.as_ref().and_then(|m| {
        m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
            materials
                .iter()
                .find(|named| named.name == m.name)
                .and_then(|named| named.color.as_ref().map(|c| c.rgba.0))
        })
    });
    Visual {
        origin: pose_from_urdf(&v.origin),
        geometry,
        color,
    }
}

fn build_collision(
    c: &urdf_rs::Collision,
    link: &str,
    at: Location,
    urdf_dir: &Path,
    options: &LoadOptions,
) -> Result<CollisionGeometry, RobotError> {
    let origin = pose_from_urdf(&c.origin);
    let name = c.name.clone();
    let spec = match &c.geometry {
        urdf_rs::Geometry::Box { size } => ShapeSpec::Box { size: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length } => ShapeSpec::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => ShapeSpec::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => ShapeSpec::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let element = format!("<link name=\"{link}\"> <collision>");
            let path = geometry::resolve_mesh_uri(filename, urdf_dir, &options.package_paths)
                .map_err(|u| RobotError::Package {
                    at: at.clone(),
                    element: element.clone(),
                    uri: filename.clone(),
                    missing: Box::new(u),
                })?;
            let scale = scale.map_or([1.0; 3], |s| s.0);
            return geometry::load_mesh(
                name,
                origin,
                filename,
                &path,
                scale,
                options.mesh_mode,
                options.hull_vertices,
            )
            .map_err(|message| RobotError::Mesh {
                at,
                element,
                uri: filename.clone(),
                message,
            });
        }
    };
    Ok(CollisionGeometry::primitive(name, origin, spec))
}
