//! Loading a URDF into a [`Robot`].
//!
//! The file is read twice: once with `roxmltree`, which knows line numbers, to check every
//! number, name and reference and to report problems where they are; then with
//! `urdf-rs`, whose structures the model (and the `k` crate, for cross-checks) is built
//! from. `urdf-rs` alone would silently drop an unparsable token inside an `xyz`
//! attribute and panic-free but position-free errors elsewhere.

use crate::chain::ChainKinematics;
use crate::error::{Location, RobotError};
use crate::geometry::{self, CollisionGeometry, MeshMode, ShapeSpec, Visual, VisualGeometry};
use crate::limits::{self, LimitsFile};
use crate::model::{Chain, Isometry, Joint, JointKind, JointLimits, Link, Mimic, Robot};
use k::nalgebra as na;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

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
    /// ROS append [`geometry::ros_package_path`].
    pub package_paths: Vec<PathBuf>,
    /// How meshes become collision shapes.
    pub mesh_mode: MeshMode,
    /// Most vertices of a mesh's convex hull (default
    /// [`DEFAULT_HULL_VERTICES`](crate::hull::DEFAULT_HULL_VERTICES)); the hull is dilated
    /// to hold the whole mesh.
    pub hull_vertices: usize,
    /// A limits file (TOML or MoveIt YAML) with acceleration, jerk and other overrides.
    pub limits: Option<PathBuf>,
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
        }
    }
}

impl Robot {
    /// Loads the URDF at `path` and builds the model and its planning chain.
    pub fn load(path: &Path, options: &LoadOptions) -> Result<Robot, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let limits = options
            .limits
            .as_deref()
            .map(LimitsFile::read)
            .transpose()?;
        Self::from_urdf_str(&text, path, options, limits.as_ref())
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
        let lines = check_document(text, path)?;
        let parsed = urdf_rs::read_from_string(text).map_err(|e| RobotError::Invalid {
            at: Location::new(path, None),
            element: "<robot>".into(),
            message: format!("urdf-rs cannot read it: {e}"),
        })?;
        let mut notes = Vec::new();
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
                collision.push(build_collision(c, &l.name, at, urdf_dir, options)?);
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
                    .inertials
                    .contains(&l.name)
                    .then(|| build_inertial(&l.inertial)),
            });
        }
        for (j, joint) in joints.iter().enumerate() {
            links[joint.child].parent_joint = Some(j);
        }
        let root = links
            .iter()
            .position(|l| l.parent_joint.is_none())
            .expect("the document check found exactly one root");
        let joint_order = topological_order(&links, &joints, root);
        let chain = choose_chain(&links, &joints, root, path, options)?;
        let mimic_order = mimic_order(&joints);
        let held = held_positions(&joints, &chain, &mut notes);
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
        })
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

/// A URDF effort limit: 0 (as ROS-Industrial files write it) means unknown, infinite.
fn effort(value: f64) -> f64 {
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
            velocity: j.limit.velocity,
            acceleration: f64::INFINITY,
            jerk: f64::INFINITY,
            effort: effort(j.limit.effort),
        },
        JointKind::Continuous => JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: if j.limit.velocity > 0.0 {
                j.limit.velocity
            } else {
                f64::INFINITY
            },
            acceleration: f64::INFINITY,
            jerk: f64::INFINITY,
            effort: effort(j.limit.effort),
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

fn topological_order(links: &[Link], joints: &[Joint], root: usize) -> Vec<usize> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (j, joint) in joints.iter().enumerate() {
        children[joint.parent].push(j);
    }
    let mut order = Vec::with_capacity(joints.len());
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        for &j in children[link].iter().rev() {
            order.push(j);
            stack.push(joints[j].child);
        }
    }
    order
}

fn choose_chain(
    links: &[Link],
    joints: &[Joint],
    root: usize,
    path: &Path,
    options: &LoadOptions,
) -> Result<Chain, RobotError> {
    let find = |role: &'static str, name: &str| {
        links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| RobotError::UnknownLink {
                path: path.to_path_buf(),
                role,
                name: name.to_string(),
                available: links
                    .iter()
                    .map(|l| l.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    };
    let base = match &options.base {
        Some(name) => find("base", name)?,
        None => root,
    };
    let tip = match &options.tip {
        Some(name) => find("tip", name)?,
        None => match links.iter().position(|l| l.name == "tool0") {
            Some(t) => t,
            None => {
                let parents: HashSet<usize> = joints.iter().map(|j| j.parent).collect();
                let leaves: Vec<usize> =
                    (0..links.len()).filter(|l| !parents.contains(l)).collect();
                match leaves.as_slice() {
                    [one] => *one,
                    _ => {
                        return Err(RobotError::Chain {
                            path: path.to_path_buf(),
                            message: format!(
                                "there is no 'tool0' link and {} leaf links ({}): name the tip with --tip LINK",
                                leaves.len(),
                                leaves
                                    .iter()
                                    .map(|&l| links[l].name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        });
                    }
                }
            }
        },
    };
    let mut path_joints = Vec::new();
    let mut current = tip;
    while current != base {
        match links[current].parent_joint {
            Some(j) => {
                path_joints.push(j);
                current = joints[j].parent;
            }
            None => {
                return Err(RobotError::Chain {
                    path: path.to_path_buf(),
                    message: format!(
                        "the base link '{}' is not above the tip link '{}' in the tree; choose a base on the \
                         path from the root '{}' to the tip",
                        links[base].name, links[tip].name, links[root].name
                    ),
                });
            }
        }
    }
    path_joints.reverse();
    let active = path_joints
        .iter()
        .copied()
        .filter(|&j| joints[j].kind.is_movable() && joints[j].mimic.is_none())
        .collect();
    Ok(Chain {
        base,
        tip,
        joints: path_joints,
        active,
    })
}

/// Mimic joints ordered so that a mimic of a mimic comes after the joint it follows.
fn mimic_order(joints: &[Joint]) -> Vec<usize> {
    fn visit(j: usize, joints: &[Joint], done: &mut [bool], order: &mut Vec<usize>) {
        if done[j] {
            return;
        }
        done[j] = true;
        if let Some(m) = &joints[j].mimic {
            visit(m.joint, joints, done, order);
            order.push(j);
        }
    }
    let mut done = vec![false; joints.len()];
    let mut order = Vec::new();
    for j in 0..joints.len() {
        visit(j, joints, &mut done, &mut order);
    }
    order
}

/// Positions of movable joints that the chain does not command and that follow no
/// joint: 0, or the nearest limit when 0 is outside the range. Each is noted.
fn held_positions(joints: &[Joint], chain: &Chain, notes: &mut Vec<String>) -> Vec<f64> {
    let mut held = vec![0.0; joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        if !joint.kind.is_movable() || joint.mimic.is_some() || chain.active.contains(&j) {
            continue;
        }
        held[j] = 0.0_f64.clamp(joint.limits.lower, joint.limits.upper);
        notes.push(format!(
            "joint '{}' is not on the planning chain: held at {}",
            joint.name, held[j]
        ));
    }
    held
}

/// Line numbers of the elements the model is built from, for messages after the check.
#[derive(Default)]
struct SourceLines {
    /// Line of each `<collision>` of each link, in file order.
    collisions: HashMap<String, Vec<u32>>,
    /// The links that have an `<inertial>` element.
    inertials: HashSet<String>,
}

/// Checks everything `urdf-rs` would accept silently or report without a position:
/// well-formed XML, the `<robot>` root, names, every number the model uses, joint types
/// and references, limits, and that links and joints form one tree.
fn check_document(text: &str, path: &Path) -> Result<SourceLines, RobotError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| RobotError::Xml {
        at: Location::new(path, Some(e.pos().row)),
        message: e.to_string(),
    })?;
    let checker = Checker { doc: &doc, path };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(checker.invalid(
            root,
            format!(
                "the root element is <{}>, not <robot>: this is not a URDF",
                root.tag_name().name()
            ),
        ));
    }
    if let Some(x) = root.descendants().find(|n| {
        n.is_element()
            && n.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains("xacro"))
    }) {
        return Err(checker.invalid(
            x,
            "this is a xacro file: expand it first (xacro FILE.xacro > FILE.urdf)".into(),
        ));
    }
    let mut lines = SourceLines::default();
    // Link names with their position in the file, for messages in file order.
    let mut link_names: HashMap<String, usize> = HashMap::new();
    for (position, link) in root
        .children()
        .filter(|n| n.has_tag_name("link"))
        .enumerate()
    {
        let name = checker.name(link)?;
        if link_names.insert(name.to_string(), position).is_some() {
            return Err(checker.invalid(link, format!("a second link named '{name}'")));
        }
        let mut collision_lines = Vec::new();
        for element in link
            .children()
            .filter(|n| n.has_tag_name("collision") || n.has_tag_name("visual"))
        {
            checker.origin(element)?;
            if element.has_tag_name("collision") {
                checker.geometry(element)?;
                collision_lines.push(checker.line(element));
            }
        }
        lines.collisions.insert(name.to_string(), collision_lines);
        if let Some(inertial) = link.children().find(|n| n.has_tag_name("inertial")) {
            checker.inertial(inertial)?;
            lines.inertials.insert(name.to_string());
        }
    }
    let mut joint_names: HashMap<String, u32> = HashMap::new();
    let mut parent_of: HashMap<String, (String, String)> = HashMap::new();
    let joint_nodes: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .collect();
    for joint in &joint_nodes {
        let name = checker.name(*joint)?;
        if let Some(first) = joint_names.insert(name.to_string(), checker.line(*joint)) {
            return Err(checker.invalid(
                *joint,
                format!("a second joint named '{name}' (the first is on line {first})"),
            ));
        }
    }
    for &joint in &joint_nodes {
        let name = checker.name(joint)?;
        let kind = joint.attribute("type").unwrap_or("");
        let movable = match kind {
            "revolute" | "prismatic" | "continuous" => true,
            "fixed" => false,
            "floating" | "planar" | "spherical" => {
                return Err(checker.invalid(
                    joint,
                    format!("joint type '{kind}' is not supported: loadplan plans fixed-base serial arms; make it fixed"),
                ));
            }
            "" => return Err(checker.invalid(joint, "has no type attribute".into())),
            other => {
                return Err(checker.invalid(
                    joint,
                    format!(
                        "unknown joint type '{other}': use revolute, continuous, prismatic or fixed"
                    ),
                ));
            }
        };
        checker.origin(joint)?;
        let mut ends = Vec::new();
        for role in ["parent", "child"] {
            let element = checker.child(joint, role)?;
            let link = checker.attribute(element, "link")?;
            if !link_names.contains_key(link) {
                return Err(checker.invalid(element, format!("no link named '{link}'")));
            }
            ends.push(link.to_string());
        }
        if ends[0] == ends[1] {
            return Err(checker.invalid(
                joint,
                format!("parent and child are the same link '{}'", ends[0]),
            ));
        }
        if let Some((other, _)) =
            parent_of.insert(ends[1].clone(), (name.to_string(), ends[0].clone()))
        {
            return Err(checker.invalid(
                joint,
                format!(
                    "link '{}' is already the child of joint '{other}': a link has one parent",
                    ends[1]
                ),
            ));
        }
        if movable {
            if let Some(axis) = joint.children().find(|n| n.has_tag_name("axis")) {
                let xyz = checker
                    .numbers(axis, "xyz", 3)?
                    .unwrap_or_else(|| vec![1.0, 0.0, 0.0]);
                if xyz.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-12 {
                    return Err(checker.invalid(axis, "the axis is the zero vector".into()));
                }
            }
            checker.limit(joint, kind)?;
        }
        if let Some(mimic) = joint.children().find(|n| n.has_tag_name("mimic")) {
            let followed = checker.attribute(mimic, "joint")?;
            if !joint_names.contains_key(followed) {
                return Err(checker.invalid(
                    mimic,
                    format!("mimics '{followed}', which is not a joint of this robot"),
                ));
            }
            if followed == name {
                return Err(checker.invalid(mimic, "a joint cannot mimic itself".into()));
            }
            for attr in ["multiplier", "offset"] {
                checker.numbers(mimic, attr, 1)?;
            }
        }
    }
    check_mimic_cycles(&checker, &joint_nodes)?;
    let roots: Vec<&String> = {
        let mut r: Vec<&String> = link_names
            .keys()
            .filter(|l| !parent_of.contains_key(*l))
            .collect();
        r.sort_by_key(|l| link_names[*l]);
        r
    };
    match roots.len() {
        0 if link_names.is_empty() => {
            return Err(checker.invalid(root, "the robot has no links".into()));
        }
        0 => {
            return Err(checker.invalid(
                root,
                "every link is the child of a joint, so the joints form a cycle: one link must be the root".into(),
            ));
        }
        1 => {}
        _ => {
            return Err(checker.invalid(
                root,
                format!(
                    "{} root links ({}): every link but one must be the child of a joint; connect them",
                    roots.len(),
                    roots.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    let mut reached: HashSet<&str> = HashSet::from([roots[0].as_str()]);
    loop {
        let before = reached.len();
        for (child, (_, parent)) in &parent_of {
            if reached.contains(parent.as_str()) {
                reached.insert(child.as_str());
            }
        }
        if reached.len() == before {
            break;
        }
    }
    if reached.len() != link_names.len() {
        let mut cycle: Vec<&str> = link_names
            .keys()
            .map(String::as_str)
            .filter(|l| !reached.contains(l))
            .collect();
        cycle.sort_by_key(|l| link_names[*l]);
        return Err(checker.invalid(
            root,
            format!(
                "links {} form a cycle of joints, apart from the root '{}'",
                cycle.join(", "),
                roots[0]
            ),
        ));
    }
    Ok(lines)
}

fn check_mimic_cycles(
    checker: &Checker<'_, '_>,
    joints: &[roxmltree::Node<'_, '_>],
) -> Result<(), RobotError> {
    let follows: HashMap<&str, &str> = joints
        .iter()
        .filter_map(|j| {
            let m = j.children().find(|n| n.has_tag_name("mimic"))?;
            Some((j.attribute("name")?, m.attribute("joint")?))
        })
        .collect();
    for node in joints {
        let Some(start) = node.attribute("name").filter(|n| follows.contains_key(n)) else {
            continue;
        };
        let mut seen = HashSet::from([start]);
        let mut current = start;
        while let Some(next) = follows.get(current) {
            if !seen.insert(next) {
                return Err(checker.invalid(
                    *node,
                    format!("mimic joints follow each other in a cycle through '{start}'"),
                ));
            }
            current = next;
        }
    }
    Ok(())
}

struct Checker<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
    path: &'a Path,
}

impl<'a, 'input> Checker<'a, 'input> {
    fn line(&self, node: roxmltree::Node<'_, '_>) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }

    fn describe(node: roxmltree::Node<'_, '_>) -> String {
        let tag = node.tag_name().name();
        match node.attribute("name") {
            Some(name) => format!("<{tag} name=\"{name}\">"),
            None => {
                let owner = node.ancestors().skip(1).find(|a| {
                    a.is_element() && a.attribute("name").is_some() && !a.has_tag_name("robot")
                });
                match owner {
                    Some(o) => format!(
                        "<{} name=\"{}\"> <{tag}>",
                        o.tag_name().name(),
                        o.attribute("name").unwrap_or("")
                    ),
                    None => format!("<{tag}>"),
                }
            }
        }
    }

    fn invalid(&self, node: roxmltree::Node<'_, '_>, message: String) -> RobotError {
        RobotError::Invalid {
            at: Location::new(self.path, Some(self.line(node))),
            element: Self::describe(node),
            message,
        }
    }

    fn name(&self, node: roxmltree::Node<'a, 'input>) -> Result<&'a str, RobotError> {
        match node.attribute("name") {
            Some(n) if !n.trim().is_empty() => Ok(n),
            _ => Err(self.invalid(node, "has no name attribute".into())),
        }
    }

    fn attribute(
        &self,
        node: roxmltree::Node<'a, 'input>,
        attr: &str,
    ) -> Result<&'a str, RobotError> {
        node.attribute(attr)
            .ok_or_else(|| self.invalid(node, format!("the '{attr}' attribute is missing")))
    }

    fn child(
        &self,
        node: roxmltree::Node<'a, 'input>,
        tag: &str,
    ) -> Result<roxmltree::Node<'a, 'input>, RobotError> {
        node.children()
            .find(|n| n.has_tag_name(tag))
            .ok_or_else(|| self.invalid(node, format!("the <{tag}> element is missing")))
    }

    /// The attribute as exactly `count` finite numbers; `None` when it is absent.
    fn numbers(
        &self,
        node: roxmltree::Node<'_, '_>,
        attr: &str,
        count: usize,
    ) -> Result<Option<Vec<f64>>, RobotError> {
        let Some(raw) = node.attribute(attr) else {
            return Ok(None);
        };
        let mut values = Vec::with_capacity(count);
        for token in raw.split_whitespace() {
            match token.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    return Err(self.invalid(
                        node,
                        format!("{attr}=\"{raw}\": '{token}' is not a finite number"),
                    ));
                }
            }
        }
        if values.len() != count {
            return Err(self.invalid(
                node,
                format!(
                    "{attr}=\"{raw}\": expected {count} number(s), found {}",
                    values.len()
                ),
            ));
        }
        Ok(Some(values))
    }

    fn positive(
        &self,
        node: roxmltree::Node<'_, '_>,
        attr: &str,
        count: usize,
    ) -> Result<(), RobotError> {
        let values = self
            .numbers(node, attr, count)?
            .ok_or_else(|| self.invalid(node, format!("the '{attr}' attribute is missing")))?;
        if values.iter().any(|&v| v <= 0.0) {
            return Err(self.invalid(node, format!("{attr} must be positive, got {values:?}")));
        }
        Ok(())
    }

    fn origin(&self, element: roxmltree::Node<'_, '_>) -> Result<(), RobotError> {
        if let Some(origin) = element.children().find(|n| n.has_tag_name("origin")) {
            self.numbers(origin, "xyz", 3)?;
            self.numbers(origin, "rpy", 3)?;
        }
        Ok(())
    }

    fn geometry(&self, collision: roxmltree::Node<'_, '_>) -> Result<(), RobotError> {
        let geometry = self.child(collision, "geometry")?;
        let shapes: Vec<_> = geometry.children().filter(|n| n.is_element()).collect();
        let [shape] = shapes.as_slice() else {
            return Err(self.invalid(
                geometry,
                format!("holds {} shapes; it must hold exactly one of box, cylinder, sphere, capsule, mesh", shapes.len()),
            ));
        };
        match shape.tag_name().name() {
            "box" => self.positive(*shape, "size", 3),
            "cylinder" | "capsule" => {
                self.positive(*shape, "radius", 1)?;
                self.positive(*shape, "length", 1)
            }
            "sphere" => self.positive(*shape, "radius", 1),
            "mesh" => {
                match shape.attribute("filename") {
                    Some(f) if !f.trim().is_empty() => {}
                    _ => {
                        return Err(
                            self.invalid(*shape, "the 'filename' attribute is missing".into())
                        );
                    }
                }
                if let Some(scale) = self.numbers(*shape, "scale", 3)?
                    && scale.contains(&0.0)
                {
                    return Err(self.invalid(*shape, "a scale of 0 flattens the mesh".into()));
                }
                Ok(())
            }
            other => Err(self.invalid(
                *shape,
                format!("unknown shape <{other}>: use box, cylinder, sphere, capsule or mesh"),
            )),
        }
    }

    /// `<inertial>`: a positive mass and a physically possible inertia tensor (positive
    /// definite, its principal moments obeying the triangle inequality, to a relative
    /// 1e-6 for the rounding of files that print six decimals).
    fn inertial(&self, inertial: roxmltree::Node<'_, '_>) -> Result<(), RobotError> {
        self.origin(inertial)?;
        let mass = self.child(inertial, "mass")?;
        let m = self
            .numbers(mass, "value", 1)?
            .ok_or_else(|| self.invalid(mass, "the 'value' attribute is missing".into()))?[0];
        if m <= 0.0 {
            return Err(self.invalid(
                mass,
                format!(
                    "mass must be positive, got {m} kg (remove the <inertial> of a massless link)"
                ),
            ));
        }
        let tensor = self.child(inertial, "inertia")?;
        let mut v = [0.0; 6];
        for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
            .iter()
            .enumerate()
        {
            v[k] = self.numbers(tensor, attr, 1)?.ok_or_else(|| {
                self.invalid(tensor, format!("the '{attr}' attribute is missing"))
            })?[0];
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = v;
        let matrix = na::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let mut moments: Vec<f64> = matrix.symmetric_eigenvalues().iter().copied().collect();
        moments.sort_by(f64::total_cmp);
        let trace = moments.iter().sum::<f64>();
        if moments[0] <= 0.0 {
            return Err(self.invalid(
                tensor,
                format!(
                    "the inertia tensor is not positive definite (principal moments {moments:?} kg m^2)"
                ),
            ));
        }
        if moments[0] + moments[1] < moments[2] - 1e-6 * trace {
            return Err(self.invalid(
                tensor,
                format!(
                    "no rigid body has these principal moments {moments:?} kg m^2: the two smaller must add up to at least the largest"
                ),
            ));
        }
        Ok(())
    }

    fn limit(&self, joint: roxmltree::Node<'_, '_>, kind: &str) -> Result<(), RobotError> {
        let limit = joint.children().find(|n| n.has_tag_name("limit"));
        let Some(limit) = limit else {
            if kind == "continuous" {
                return Ok(());
            }
            return Err(self.invalid(
                joint,
                format!("a {kind} joint needs <limit lower=.. upper=.. velocity=.. effort=..>"),
            ));
        };
        let velocity = self
            .numbers(limit, "velocity", 1)?
            .ok_or_else(|| self.invalid(limit, "the 'velocity' attribute is missing".into()))?[0];
        if velocity <= 0.0 {
            return Err(self.invalid(limit, format!("velocity must be positive, got {velocity}")));
        }
        if let Some([effort]) = self.numbers(limit, "effort", 1)?.as_deref()
            && *effort < 0.0
        {
            return Err(self.invalid(
                limit,
                format!("effort must not be negative, got {effort} (0 means unknown)"),
            ));
        }
        if kind == "continuous" {
            return Ok(());
        }
        let bound = |attr: &str| -> Result<f64, RobotError> {
            self.numbers(limit, attr, 1)?.map(|v| v[0]).ok_or_else(|| {
                self.invalid(
                    limit,
                    format!("the '{attr}' attribute is missing (a {kind} joint needs its range)"),
                )
            })
        };
        let (lower, upper) = (bound("lower")?, bound("upper")?);
        if lower > upper {
            return Err(self.invalid(limit, format!("lower ({lower}) is above upper ({upper})")));
        }
        Ok(())
    }
}
