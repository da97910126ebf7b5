//! A URDF document as a whole: its root, its links and joints read in file order by a
//! [`Reader`], the names checked unique, and the tree checked (one root reaching every
//! link, no cycle of mimic joints), all with the lines of the elements.

use super::read::Reader;
use crate::Location;
use crate::error::RobotError;
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// A URDF as read: the description in urdf-rs's types (the model, and the `k` crate's
/// chain for the baseline solver, are built from it), the lines of its elements, and
/// notes on what was read leniently.
pub(crate) struct Document {
    pub description: urdf_rs::Robot,
    pub lines: SourceLines,
    pub notes: Vec<String>,
}

/// Line numbers of the elements the model is built from, for messages after reading.
#[derive(Default)]
pub(crate) struct SourceLines {
    /// Line of each `<collision>` of each link, in file order.
    pub collisions: HashMap<String, Vec<u32>>,
    /// The links whose `<inertial>` gives them mass (a mass other than 0).
    pub massive: HashSet<String>,
    /// Line of each joint's `<limit>` (or of the joint, when it has none).
    pub limits: HashMap<String, u32>,
}

/// Reads the URDF `text` (the contents of `path`, which messages name).
pub(crate) fn read(text: &str, path: &Path) -> Result<Document, RobotError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| RobotError::Xml {
        at: Location::new(path, Some(e.pos().row)),
        message: e.to_string(),
    })?;
    let root = doc.root_element();
    let mut reader = Reader {
        doc: &doc,
        path,
        quaternions: false,
        notes: Vec::new(),
    };
    if root.tag_name().name() != "robot" {
        return Err(reader.invalid(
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
        return Err(reader.invalid(
            x,
            "this is a xacro file: name it FILE.xacro (or FILE.urdf.xacro) and loadplan expands it, or expand it first (loadplan xacro FILE > FILE.urdf)".into(),
        ));
    }
    reader.quaternions = root
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?))
        })
        .is_some_and(|version| version >= (1, 1));
    let mut lines = SourceLines::default();
    let mut massless = Vec::new();
    let mut links = Vec::new();
    // Link names with their position in the file, for messages in file order.
    let mut link_names: HashMap<String, usize> = HashMap::new();
    for link in root.children().filter(|n| n.has_tag_name("link")) {
        let name = reader.name(link)?;
        if link_names.insert(name.to_string(), links.len()).is_some() {
            return Err(reader.invalid(link, format!("a second link named '{name}'")));
        }
        links.push(read_link(
            &mut reader,
            link,
            name,
            &mut lines,
            &mut massless,
        )?);
    }
    if !massless.is_empty() {
        reader.notes.push(format!(
            "{}: <mass value=\"0\"> makes a link massless, its inertia ignored: {}",
            path.display(),
            massless.join(", ")
        ));
    }
    let joint_nodes: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .collect();
    let mut joint_names: HashMap<String, u32> = HashMap::new();
    for joint in &joint_nodes {
        let name = reader.name(*joint)?;
        if let Some(first) = joint_names.insert(name.to_string(), reader.line(*joint)) {
            return Err(reader.invalid(
                *joint,
                format!("a second joint named '{name}' (the first is on line {first})"),
            ));
        }
    }
    let mut joints = Vec::with_capacity(joint_nodes.len());
    let mut parent_of: HashMap<String, (String, String)> = HashMap::new();
    for &joint in &joint_nodes {
        let (description, limit_line) =
            reader.joint(joint, &link_names, &joint_names, &mut parent_of)?;
        lines.limits.insert(description.name.clone(), limit_line);
        joints.push(description);
    }
    check_mimic_cycles(&reader, &joint_nodes)?;
    check_tree(&reader, root, &link_names, &parent_of)?;
    let materials = root
        .children()
        .filter(|n| n.has_tag_name("material"))
        .map(|m| reader.material(m))
        .collect::<Result<_, _>>()?;
    Ok(Document {
        description: urdf_rs::Robot {
            name: root.attribute("name").unwrap_or("").to_string(),
            links,
            joints,
            materials,
        },
        lines,
        notes: reader.notes,
    })
}

/// One root, and every link reached from it.
pub(super) fn check_tree(
    reader: &Reader<'_, '_>,
    root: roxmltree::Node<'_, '_>,
    link_names: &HashMap<String, usize>,
    parent_of: &HashMap<String, (String, String)>,
) -> Result<(), RobotError> {
    let mut roots: Vec<&String> = link_names
        .keys()
        .filter(|l| !parent_of.contains_key(*l))
        .collect();
    roots.sort_by_key(|l| link_names[*l]);
    match roots.len() {
        0 if link_names.is_empty() => {
            return Err(reader.invalid(root, "the robot has no links".into()));
        }
        0 => {
            return Err(reader.invalid(
                root,
                "every link is the child of a joint, so the joints form a cycle: one link must be the root".into(),
            ));
        }
        1 => {}
        _ => {
            return Err(reader.invalid(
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
        for (child, (_, parent)) in parent_of {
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
        return Err(reader.invalid(
            root,
            format!(
                "links {} form a cycle of joints, apart from the root '{}'",
                cycle.join(", "),
                roots[0]
            ),
        ));
    }
    Ok(())
}

pub(super) fn check_mimic_cycles(
    reader: &Reader<'_, '_>,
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
                return Err(reader.invalid(
                    *node,
                    format!("mimic joints follow each other in a cycle through '{start}'"),
                ));
            }
            current = next;
        }
    }
    Ok(())
}

/// The `<link>` element `link` named `name`: its collision and visual elements (their
/// lines kept in `lines`) and its inertial (a massless one named in `massless`).
fn read_link(
    reader: &mut Reader<'_, '_>,
    link: roxmltree::Node<'_, '_>,
    name: &str,
    lines: &mut SourceLines,
    massless: &mut Vec<String>,
) -> Result<urdf_rs::Link, RobotError> {
    let mut collision = Vec::new();
    let mut collision_lines = Vec::new();
    let mut visual = Vec::new();
    for element in link.children().filter(|n| n.is_element()) {
        match element.tag_name().name() {
            "collision" => {
                collision.push(urdf_rs::Collision {
                    name: element.attribute("name").map(str::to_string),
                    origin: reader.origin(element)?,
                    geometry: reader.geometry(element, true)?,
                });
                collision_lines.push(reader.line(element));
            }
            "visual" => visual.push(urdf_rs::Visual {
                name: element.attribute("name").map(str::to_string),
                origin: reader.origin(element)?,
                geometry: reader.geometry(element, false)?,
                material: element
                    .children()
                    .find(|n| n.has_tag_name("material"))
                    .map(|m| reader.material(m))
                    .transpose()?,
            }),
            _ => {}
        }
    }
    lines.collisions.insert(name.to_string(), collision_lines);
    let inertial = match link.children().find(|n| n.has_tag_name("inertial")) {
        Some(element) => {
            let inertial = reader.inertial(element)?;
            if inertial.mass.value == 0.0 {
                massless.push(format!("{name} (line {})", reader.line(element)));
            } else {
                lines.massive.insert(name.to_string());
            }
            inertial
        }
        None => urdf_rs::Inertial::default(),
    };
    Ok(urdf_rs::Link {
        name: name.to_string(),
        inertial,
        visual,
        collision,
    })
}
