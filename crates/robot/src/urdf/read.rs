//! Reading a URDF document into urdf-rs's description types, with line numbers.
//!
//! The reader accepts what urdfdom (and so ROS, MoveIt and Pinocchio) accepts, and checks
//! a value only where loadplan uses it: kinematics and collision geometry are checked
//! strictly (every number, name, reference and the tree), physics that only the dynamics
//! or the timing use is read leniently and what is doubtful about it becomes a note with
//! its file, line and element:
//!
//! - `<mass value="0">` is a massless link (as Pinocchio reads it): its inertia is
//!   ignored;
//! - a `<mass>` without `<inertia>` is a point mass;
//! - a negative mass, or an inertia tensor that no rigid body has (see
//!   [`Inertial::doubt`]), is kept as given: the dynamics uses it and warns;
//! - `<limit velocity="0">`, or none, is an unknown velocity limit (infinite): planning
//!   asks for it; a missing `effort` is 0, unknown, as before; a missing `lower` or
//!   `upper` is 0, as urdfdom reads it;
//! - a `<mimic>` of a joint that does not exist leaves the joint independent, as Pinocchio
//!   reads it;
//! - `floating` and `planar` joints are held at their origin (loadplan plans fixed-base
//!   arms);
//! - `<dynamics>`, `<safety_controller>`, `<calibration>`, `<gazebo>`, `<transmission>`
//!   and any other element are not read;
//! - `<origin quat_xyzw>` is read in files of URDF version 1.1 and later.
//!
//! urdf-rs's own parser is not used: it refuses some of these (a `<limit>` without
//! `velocity`, a `<mass>` without `<inertia>`) and reports other errors without a
//! position.

use crate::Location;
use crate::error::RobotError;
use crate::model::Inertial;
use k::nalgebra as na;
use std::collections::HashMap;
use std::path::Path;

/// Reads the elements of one URDF document (`doc`, the file `path`), with what it notices.
pub(super) struct Reader<'a, 'input> {
    pub(super) doc: &'a roxmltree::Document<'input>,
    pub(super) path: &'a Path,
    /// Whether `<origin quat_xyzw>` is read (URDF 1.1 and later).
    pub(super) quaternions: bool,
    pub(super) notes: Vec<String>,
}

impl<'a, 'input> Reader<'a, 'input> {
    pub(super) fn line(&self, node: roxmltree::Node<'_, '_>) -> u32 {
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

    /// `file:line: <element>`, for errors and notes.
    fn at(&self, node: roxmltree::Node<'_, '_>) -> String {
        format!(
            "{}: {}",
            Location::new(self.path, Some(self.line(node))),
            Self::describe(node)
        )
    }

    pub(super) fn invalid(&self, node: roxmltree::Node<'_, '_>, message: String) -> RobotError {
        RobotError::Invalid {
            at: Location::new(self.path, Some(self.line(node))),
            element: Self::describe(node),
            message,
        }
    }

    fn note(&mut self, node: roxmltree::Node<'_, '_>, message: &str) {
        let note = format!("{}: {message}", self.at(node));
        self.notes.push(note);
    }

    pub(super) fn name(&self, node: roxmltree::Node<'a, 'input>) -> Result<&'a str, RobotError> {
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

    /// One number; `None` when the attribute is absent.
    fn number(&self, node: roxmltree::Node<'_, '_>, attr: &str) -> Result<Option<f64>, RobotError> {
        Ok(self.numbers(node, attr, 1)?.map(|v| v[0]))
    }

    /// One number that must be there.
    fn required(&self, node: roxmltree::Node<'_, '_>, attr: &str) -> Result<f64, RobotError> {
        self.number(node, attr)?
            .ok_or_else(|| self.invalid(node, format!("the '{attr}' attribute is missing")))
    }

    fn vec3(
        &self,
        node: roxmltree::Node<'_, '_>,
        attr: &str,
    ) -> Result<Option<[f64; 3]>, RobotError> {
        Ok(self.numbers(node, attr, 3)?.map(|v| [v[0], v[1], v[2]]))
    }

    /// `count` numbers that must be there and, for a collision shape (`strict`), be
    /// positive: the collision check uses them, and a flat or empty shape is a mistake.
    fn dimensions(
        &self,
        node: roxmltree::Node<'_, '_>,
        attr: &str,
        count: usize,
        strict: bool,
    ) -> Result<Vec<f64>, RobotError> {
        let values = self
            .numbers(node, attr, count)?
            .ok_or_else(|| self.invalid(node, format!("the '{attr}' attribute is missing")))?;
        if strict && values.iter().any(|&v| v <= 0.0) {
            return Err(self.invalid(node, format!("{attr} must be positive, got {values:?}")));
        }
        Ok(values)
    }

    /// The `<origin>` of `element` as `T_parent_element` (xyz and rpy, or `quat_xyzw` in
    /// URDF 1.1); identity when it has none.
    pub(super) fn origin(
        &self,
        element: roxmltree::Node<'_, '_>,
    ) -> Result<urdf_rs::Pose, RobotError> {
        let Some(origin) = element.children().find(|n| n.has_tag_name("origin")) else {
            return Ok(urdf_rs::Pose::default());
        };
        let xyz = self.vec3(origin, "xyz")?.unwrap_or_default();
        let mut rpy = self.vec3(origin, "rpy")?.unwrap_or_default();
        if self.quaternions
            && let Some(q) = self.numbers(origin, "quat_xyzw", 4)?
        {
            if origin.attribute("rpy").is_some() {
                return Err(self.invalid(
                    origin,
                    "gives both rpy and quat_xyzw: give one orientation".into(),
                ));
            }
            let q = na::Quaternion::new(q[3], q[0], q[1], q[2]);
            if q.norm() < 1e-12 {
                return Err(self.invalid(origin, "quat_xyzw is the zero quaternion".into()));
            }
            let (r, p, y) = na::UnitQuaternion::from_quaternion(q).euler_angles();
            rpy = [r, p, y];
        }
        Ok(urdf_rs::Pose {
            xyz: urdf_rs::Vec3(xyz),
            rpy: urdf_rs::Vec3(rpy),
        })
    }

    /// The one shape of `element`'s `<geometry>`. Collision shapes (`strict`) need
    /// positive dimensions; a visual's need only be numbers.
    pub(super) fn geometry(
        &mut self,
        element: roxmltree::Node<'_, '_>,
        strict: bool,
    ) -> Result<urdf_rs::Geometry, RobotError> {
        let geometry = self.child(element, "geometry")?;
        let shapes: Vec<_> = geometry.children().filter(|n| n.is_element()).collect();
        let Some(&shape) = shapes.first() else {
            return Err(self.invalid(
                geometry,
                "holds no shape; it must hold one of box, cylinder, sphere, capsule, mesh".into(),
            ));
        };
        if shapes.len() > 1 {
            self.note(
                geometry,
                &format!(
                    "holds {} shapes: the first, <{}>, is used, as urdfdom reads it",
                    shapes.len(),
                    shape.tag_name().name()
                ),
            );
        }
        let round = |reader: &Self| -> Result<(f64, f64), RobotError> {
            let radius = reader.dimensions(shape, "radius", 1, strict)?[0];
            let length = reader.dimensions(shape, "length", 1, strict)?[0];
            Ok((radius, length))
        };
        Ok(match shape.tag_name().name() {
            "box" => {
                let s = self.dimensions(shape, "size", 3, strict)?;
                urdf_rs::Geometry::Box {
                    size: urdf_rs::Vec3([s[0], s[1], s[2]]),
                }
            }
            "cylinder" => {
                let (radius, length) = round(self)?;
                urdf_rs::Geometry::Cylinder { radius, length }
            }
            "capsule" => {
                let (radius, length) = round(self)?;
                urdf_rs::Geometry::Capsule { radius, length }
            }
            "sphere" => urdf_rs::Geometry::Sphere {
                radius: self.dimensions(shape, "radius", 1, strict)?[0],
            },
            "mesh" => {
                let filename = match shape.attribute("filename") {
                    Some(f) if !f.trim().is_empty() => f.trim().to_string(),
                    _ => {
                        return Err(
                            self.invalid(shape, "the 'filename' attribute is missing".into())
                        );
                    }
                };
                let scale = self.vec3(shape, "scale")?;
                if scale.is_some_and(|s| s.contains(&0.0)) {
                    return Err(self.invalid(shape, "a scale of 0 flattens the mesh".into()));
                }
                urdf_rs::Geometry::Mesh {
                    filename,
                    scale: scale.map(urdf_rs::Vec3),
                }
            }
            other => {
                return Err(self.invalid(
                    shape,
                    format!("unknown shape <{other}>: use box, cylinder, sphere, capsule or mesh"),
                ));
            }
        })
    }

    /// A `<material>`: its name, and its colour and texture when given. A colour that is
    /// not four numbers is dropped with a note (only viewers use it).
    pub(super) fn material(
        &mut self,
        node: roxmltree::Node<'_, '_>,
    ) -> Result<urdf_rs::Material, RobotError> {
        let color = match node.children().find(|n| n.has_tag_name("color")) {
            None => None,
            Some(c) => match self.numbers(c, "rgba", 4) {
                Ok(Some(v)) => Some(urdf_rs::Color {
                    rgba: urdf_rs::Vec4([v[0], v[1], v[2], v[3]]),
                }),
                Ok(None) => None,
                Err(e) => {
                    self.notes.push(format!("{e}: the colour is not used"));
                    None
                }
            },
        };
        Ok(urdf_rs::Material {
            name: node.attribute("name").unwrap_or("").to_string(),
            color,
            texture: node
                .children()
                .find(|n| n.has_tag_name("texture"))
                .and_then(|t| t.attribute("filename"))
                .map(|f| urdf_rs::Texture {
                    filename: f.to_string(),
                }),
        })
    }

    /// `<inertial>`: its origin, a mass (required, as urdfdom requires it) and the
    /// inertia tensor (a point mass when the `<inertia>` element is missing). What no
    /// rigid body has is kept, with a note.
    pub(super) fn inertial(
        &mut self,
        element: roxmltree::Node<'_, '_>,
    ) -> Result<urdf_rs::Inertial, RobotError> {
        let origin = self.origin(element)?;
        let mass_node = self.child(element, "mass")?;
        let mass = self.required(mass_node, "value")?;
        let inertia = match element.children().find(|n| n.has_tag_name("inertia")) {
            Some(tensor) => {
                let mut v = [0.0; 6];
                for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                    .iter()
                    .enumerate()
                {
                    v[k] = self.required(tensor, attr)?;
                }
                let [ixx, ixy, ixz, iyy, iyz, izz] = v;
                urdf_rs::Inertia {
                    ixx,
                    ixy,
                    ixz,
                    iyy,
                    iyz,
                    izz,
                }
            }
            None => {
                if mass != 0.0 {
                    self.note(element, "has a <mass> but no <inertia>: a point mass");
                }
                urdf_rs::Inertia::default()
            }
        };
        let t = &inertia;
        let body = Inertial {
            mass,
            com: na::Vector3::zeros(),
            inertia: na::Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            ),
        };
        if mass != 0.0
            && let Some(doubt) = body.doubt()
        {
            self.note(
                element,
                &format!("{doubt}: kinematics and collision do not use it; the dynamics uses it as given and warns"),
            );
        }
        Ok(urdf_rs::Inertial {
            origin,
            mass: urdf_rs::Mass { value: mass },
            inertia,
        })
    }

    /// A `<joint>`, with the line of its `<limit>`. Records its child's parent in
    /// `parent_of` (child -> (joint, parent)) to check the tree.
    pub(super) fn joint(
        &mut self,
        joint: roxmltree::Node<'_, '_>,
        link_names: &HashMap<String, usize>,
        joint_names: &HashMap<String, u32>,
        parent_of: &mut HashMap<String, (String, String)>,
    ) -> Result<(urdf_rs::Joint, u32), RobotError> {
        let name = self.name(joint)?.to_string();
        let kind = joint.attribute("type").unwrap_or("");
        let joint_type = match kind {
            "revolute" => urdf_rs::JointType::Revolute,
            "continuous" => urdf_rs::JointType::Continuous,
            "prismatic" => urdf_rs::JointType::Prismatic,
            "fixed" => urdf_rs::JointType::Fixed,
            "floating" | "planar" => {
                self.note(
                    joint,
                    &format!("a {kind} joint: held at its origin (loadplan plans fixed-base arms)"),
                );
                if kind == "floating" {
                    urdf_rs::JointType::Floating
                } else {
                    urdf_rs::JointType::Planar
                }
            }
            "" => return Err(self.invalid(joint, "has no type attribute".into())),
            other => {
                return Err(self.invalid(
                    joint,
                    format!(
                        "unknown joint type '{other}': use revolute, continuous, prismatic, fixed, floating or planar"
                    ),
                ));
            }
        };
        let movable = matches!(kind, "revolute" | "continuous" | "prismatic");
        let origin = self.origin(joint)?;
        let mut ends = Vec::new();
        for role in ["parent", "child"] {
            let element = self.child(joint, role)?;
            let link = self.attribute(element, "link")?;
            if !link_names.contains_key(link) {
                return Err(self.invalid(element, format!("no link named '{link}'")));
            }
            ends.push(link.to_string());
        }
        if ends[0] == ends[1] {
            return Err(self.invalid(
                joint,
                format!("parent and child are the same link '{}'", ends[0]),
            ));
        }
        if let Some((other, _)) = parent_of.insert(ends[1].clone(), (name.clone(), ends[0].clone()))
        {
            return Err(self.invalid(
                joint,
                format!(
                    "link '{}' is already the child of joint '{other}': a link has one parent",
                    ends[1]
                ),
            ));
        }
        let mut axis = urdf_rs::Axis::default();
        if movable && let Some(element) = joint.children().find(|n| n.has_tag_name("axis")) {
            let xyz = self.vec3(element, "xyz")?.unwrap_or([1.0, 0.0, 0.0]);
            if xyz.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-12 {
                return Err(self.invalid(element, "the axis is the zero vector".into()));
            }
            axis.xyz = urdf_rs::Vec3(xyz);
        }
        let (limit, limit_line) = if movable {
            self.limit(joint, kind)?
        } else {
            (urdf_rs::JointLimit::default(), self.line(joint))
        };
        let mimic = self.mimic(joint, &name, joint_names)?;
        Ok((
            urdf_rs::Joint {
                name,
                joint_type,
                origin,
                parent: urdf_rs::LinkName {
                    link: ends[0].clone(),
                },
                child: urdf_rs::LinkName {
                    link: ends[1].clone(),
                },
                axis,
                limit,
                calibration: None,
                dynamics: None,
                mimic,
                safety_controller: None,
            },
            limit_line,
        ))
    }

    /// The `<mimic>` of the joint element `joint` (named `name`), if any; one of a joint
    /// that does not exist leaves the joint independent, with a note.
    fn mimic(
        &mut self,
        joint: roxmltree::Node<'_, '_>,
        name: &str,
        joint_names: &HashMap<String, u32>,
    ) -> Result<Option<urdf_rs::Mimic>, RobotError> {
        Ok(match joint.children().find(|n| n.has_tag_name("mimic")) {
            None => None,
            Some(mimic) => {
                let followed = self.attribute(mimic, "joint")?;
                if followed == name {
                    return Err(self.invalid(mimic, "a joint cannot mimic itself".into()));
                }
                if joint_names.contains_key(followed) {
                    Some(urdf_rs::Mimic {
                        joint: followed.to_string(),
                        multiplier: self.number(mimic, "multiplier")?,
                        offset: self.number(mimic, "offset")?,
                    })
                } else {
                    // As Pinocchio reads it: the joint moves on its own.
                    self.note(
                        mimic,
                        &format!(
                            "mimics '{followed}', which is not a joint of this robot: it is read as an independent joint"
                        ),
                    );
                    None
                }
            }
        })
    }

    /// `<limit>` of a movable joint (required for revolute and prismatic joints, as
    /// urdfdom requires it), and its line. Velocity 0 or none: unknown (infinite), noted.
    fn limit(
        &mut self,
        joint: roxmltree::Node<'_, '_>,
        kind: &str,
    ) -> Result<(urdf_rs::JointLimit, u32), RobotError> {
        let Some(limit) = joint.children().find(|n| n.has_tag_name("limit")) else {
            if kind == "continuous" {
                return Ok((urdf_rs::JointLimit::default(), self.line(joint)));
            }
            return Err(self.invalid(
                joint,
                format!("a {kind} joint needs <limit lower=.. upper=.. velocity=.. effort=..>"),
            ));
        };
        let velocity = match self.number(limit, "velocity")? {
            Some(v) if v < 0.0 => {
                return Err(self.invalid(
                    limit,
                    format!("velocity must not be negative, got {v} (0 means unknown)"),
                ));
            }
            Some(v) if v > 0.0 => v,
            given => {
                self.note(
                    limit,
                    &format!(
                        "{}: the velocity limit is unknown; planning and time scaling need one (give it in a limits file)",
                        if given.is_some() {
                            "velocity=\"0\""
                        } else {
                            "no velocity attribute"
                        }
                    ),
                );
                0.0
            }
        };
        let effort = self.number(limit, "effort")?.unwrap_or(0.0);
        if effort < 0.0 {
            return Err(self.invalid(
                limit,
                format!("effort must not be negative, got {effort} (0 means unknown)"),
            ));
        }
        let mut bound = |attr: &str| -> Result<f64, RobotError> {
            if kind == "continuous" {
                return Ok(0.0);
            }
            Ok(match self.number(limit, attr)? {
                Some(v) => v,
                None => {
                    self.note(
                        limit,
                        &format!("no '{attr}' attribute: 0, as urdfdom reads it"),
                    );
                    0.0
                }
            })
        };
        let (lower, upper) = (bound("lower")?, bound("upper")?);
        if lower > upper {
            return Err(self.invalid(limit, format!("lower ({lower}) is above upper ({upper})")));
        }
        Ok((
            urdf_rs::JointLimit {
                lower,
                upper,
                effort,
                velocity,
            },
            self.line(limit),
        ))
    }
}
