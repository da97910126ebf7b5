//! A task from MoveIt's `moveit_msgs/MotionPlanRequest` as YAML, as MotionBenchMaker and
//! robowflex save it: `loadplan plan --robot URDF [--srdf SRDF] --scene SCENE --request
//! FILE` plans it as a task of two joint-space keys, `start` and `goal`.
//!
//! Read: `start_state: joint_state:` (`name` and `position`, one value per name) and
//! `goal_constraints`, one set of `joint_constraints` (`joint_name`, `position`), or a
//! pose goal: one `position_constraints` entry (the centre of its `constraint_region`'s
//! one primitive pose, and its `target_point_offset`, which becomes the tool) and one
//! `orientation_constraints` entry (`orientation`) on the same link, which becomes the
//! chain's tip, both in the world frame (`frame_id` `world` or empty); the goal is then
//! a pose key, solved by IK. Joints
//! are matched by name: every active joint of the robot's chain needs a value in both;
//! values of other joints (fixed, off the chain, or not the robot's, as a gripper's) are
//! left out with a note. A joint goal is reached exactly, so it is within any
//! `tolerance_above` and `tolerance_below`. The `group_name` picks the chain's tip where
//! the SRDF defines the group by a `<chain>`.
//!
//! Refused with the line: more than one goal constraint set (a task plans to one goal);
//! visibility constraints; joint constraints beside a pose goal; a pose goal in another
//! frame, on two links, with a mesh region or not one primitive pose, or on another
//! link than the group's tip; path constraints; a `multi_dof_joint_state` other
//! than the identity (a virtual joint that fixes the base, as MotionBenchMaker writes
//! it, is read); any value in a form not read here. Said in a note when present: the
//! planner's name, its time and attempts (loadplan's search is budgeted in work, not
//! time), velocity and acceleration scaling other than 0 or 1 (loadplan plans at the
//! robot's limits).

use super::{JointValues, KeyFields, TaskFile};
use crate::error::TaskError;
use loadplan_collision::scene::PoseFields;
use loadplan_robot::yaml::{self, Yaml, YamlValue};
use loadplan_robot::{FileError, Location};
use std::collections::BTreeMap;
use std::path::Path;

/// The reader's state: the file and what it noticed.
struct Reader<'a> {
    path: &'a Path,
    notes: Vec<String>,
}

impl Reader<'_> {
    fn error(&self, line: u32, message: String) -> TaskError {
        TaskError::File(FileError::Parse {
            at: Location::new(self.path, Some(line)),
            message,
        })
    }

    fn note(&mut self, line: u32, message: &str) {
        self.notes
            .push(format!("{}:{line}: {message}", self.path.display()));
    }

    /// The items of a list entry: none when absent or null.
    fn list<'y>(&self, parent: &'y Yaml, key: &str) -> Result<&'y [Yaml], TaskError> {
        match parent.get(key).map(|y| (&y.value, y.line)) {
            None | Some((YamlValue::Null, _)) => Ok(&[]),
            Some((YamlValue::List(items), _)) => Ok(items),
            Some((_, line)) => Err(self.error(line, format!("'{key}' must be a list"))),
        }
    }

    fn text<'y>(&self, y: &'y Yaml, what: &str) -> Result<&'y str, TaskError> {
        match &y.value {
            YamlValue::Str(s) if !s.is_empty() => Ok(s),
            _ => Err(self.error(y.line, format!("{what} must be a joint name"))),
        }
    }

    fn number(&self, y: &Yaml, what: &str) -> Result<f64, TaskError> {
        y.as_f64()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.error(y.line, format!("{what} must be a finite number")))
    }

    /// The components of `t`'s entry `key` (see [`Yaml::components`]); `absent` when
    /// there is none.
    fn components<const N: usize>(
        &self,
        t: &Yaml,
        key: &str,
        names: [&str; N],
        absent: [f64; N],
    ) -> Result<[f64; N], TaskError> {
        t.get(key).map_or(Ok(absent), |y| {
            y.components(key, names)
                .map_err(|e| self.error(e.line, e.message))
        })
    }

    /// Whether `t` (a `geometry_msgs/Transform`: `translation` and `rotation`) is the
    /// identity, as a virtual joint that fixes a robot's base to the world is written.
    fn identity(&self, t: &Yaml) -> Result<bool, TaskError> {
        let [x, y, z] = self.components(t, "translation", ["x", "y", "z"], [0.0; 3])?;
        let [qx, qy, qz, qw] =
            self.components(t, "rotation", ["x", "y", "z", "w"], [0.0, 0.0, 0.0, 1.0])?;
        Ok([x, y, z, qx, qy, qz].iter().all(|v| *v == 0.0) && qw.abs() == 1.0)
    }

    /// Adds `name = value` to a key's joints, refusing a joint given twice.
    fn insert(
        &self,
        joints: &mut BTreeMap<String, f64>,
        (name, value): (&str, f64),
        line: u32,
        what: &str,
    ) -> Result<(), TaskError> {
        if joints.insert(name.to_string(), value).is_some() {
            return Err(self.error(line, format!("{what}: joint '{name}' is given twice")));
        }
        Ok(())
    }

    /// `start_state`: the joint state's values by name.
    fn start(&mut self, root: &Yaml) -> Result<BTreeMap<String, f64>, TaskError> {
        let state = root.get("start_state").ok_or_else(|| {
            self.error(
                root.line,
                "no start_state: give start_state: joint_state: name: [...] and position: [...]"
                    .into(),
            )
        })?;
        if let Some(m) = state.get("multi_dof_joint_state") {
            for t in self.list(m, "transforms")? {
                if !self.identity(t)? {
                    return Err(self.error(
                        t.line,
                        "multi_dof_joint_state: a transform other than the identity is not read: a loadplan robot's base is fixed where the scene puts it".into(),
                    ));
                }
            }
        }
        let js = state
            .get("joint_state")
            .ok_or_else(|| self.error(state.line, "start_state has no joint_state".into()))?;
        let names = self.list(js, "name")?;
        let positions = self.list(js, "position")?;
        if names.len() != positions.len() {
            return Err(self.error(
                js.line,
                format!(
                    "start_state's joint_state has {} names and {} positions: give one position per name",
                    names.len(),
                    positions.len()
                ),
            ));
        }
        let mut joints = BTreeMap::new();
        for (n, p) in names.iter().zip(positions) {
            let name = self.text(n, "a start_state name")?;
            let value = self.number(p, &format!("the start position of '{name}'"))?;
            self.insert(&mut joints, (name, value), n.line, "start_state")?;
        }
        Ok(joints)
    }

    /// `goal_constraints`: one set of joint constraints, by name, or a pose goal.
    fn goal(&mut self, root: &Yaml) -> Result<Goal, TaskError> {
        let sets = self.list(root, "goal_constraints")?;
        let set = match sets {
            [set] => set,
            [] => {
                return Err(self.error(
                    root.line,
                    "no goal_constraints: give one set of joint_constraints".into(),
                ));
            }
            [_, second, ..] => {
                return Err(self.error(
                    second.line,
                    format!(
                        "{} goal constraint sets: a task plans to one goal; give one",
                        sets.len()
                    ),
                ));
            }
        };
        if let Some(first) = self.list(set, "visibility_constraints")?.first() {
            return Err(self.error(
                first.line,
                "visibility_constraints are not read: give the goal as joint_constraints or a pose"
                    .into(),
            ));
        }
        let positions = self.list(set, "position_constraints")?;
        let orientations = self.list(set, "orientation_constraints")?;
        if !positions.is_empty() || !orientations.is_empty() {
            if let Some(first) = self.list(set, "joint_constraints")?.first() {
                return Err(self.error(
                    first.line,
                    "joint_constraints beside a pose goal are not read: give the goal as one or the other".into(),
                ));
            }
            return self.pose_goal(set, positions, orientations).map(Goal::Pose);
        }
        let mut joints = BTreeMap::new();
        for c in self.list(set, "joint_constraints")? {
            let name = c
                .get("joint_name")
                .ok_or_else(|| self.error(c.line, "a joint constraint needs joint_name".into()))?;
            let name = self.text(name, "joint_name")?;
            let position = c.get("position").ok_or_else(|| {
                self.error(c.line, format!("the constraint on '{name}' needs position"))
            })?;
            let value = self.number(position, &format!("the goal position of '{name}'"))?;
            self.insert(&mut joints, (name, value), c.line, "goal_constraints")?;
        }
        if joints.is_empty() {
            return Err(self.error(
                set.line,
                "the goal constraint set has no joint_constraints (nor a position and an orientation constraint)".into(),
            ));
        }
        Ok(Goal::Joints(joints))
    }

    /// A pose goal: one position constraint (the centre of its region, as MoveIt's
    /// `constructGoalConstraints` writes a pose goal) and one orientation constraint, on
    /// the same link, in the world frame. The pose is reached exactly, so within any
    /// region and tolerance.
    fn pose_goal(
        &self,
        set: &Yaml,
        positions: &[Yaml],
        orientations: &[Yaml],
    ) -> Result<PoseGoal, TaskError> {
        // A missing one is reported at the other's first entry.
        let given = positions
            .first()
            .or(orientations.first())
            .map_or(set.line, |y| y.line);
        let one = |items: &[Yaml], kind: &str| -> Result<usize, TaskError> {
            match items {
                [_] => Ok(0),
                [] => Err(self.error(
                    given,
                    format!("a pose goal needs a position and an orientation constraint: {kind} is missing"),
                )),
                [_, second, ..] => Err(self.error(
                    second.line,
                    format!("{} {kind}: a pose goal has one", items.len()),
                )),
            }
        };
        let (p, o) = (
            &positions[one(positions, "position_constraints")?],
            &orientations[one(orientations, "orientation_constraints")?],
        );
        let link = |c: &Yaml| -> Result<String, TaskError> {
            let name = c
                .get("link_name")
                .ok_or_else(|| self.error(c.line, "the constraint needs link_name".into()))?;
            Ok(self.text(name, "link_name")?.to_string())
        };
        let (link_p, link_o) = (link(p)?, link(o)?);
        if link_p != link_o {
            return Err(self.error(
                o.line,
                format!("the orientation constraint is on '{link_o}', the position constraint on '{link_p}': a pose goal constrains one link"),
            ));
        }
        for c in [p, o] {
            let frame = match c.get("header").and_then(|h| h.get("frame_id")) {
                None => "",
                Some(f) => match &f.value {
                    YamlValue::Str(s) => s.as_str(),
                    YamlValue::Null => "",
                    _ => return Err(self.error(f.line, "frame_id must be a frame's name".into())),
                },
            };
            if !matches!(frame.trim_start_matches('/'), "" | "world") {
                return Err(self.error(
                    c.line,
                    format!("frame_id '{frame}': a pose goal is read in the world frame (\"world\" or empty); give it there"),
                ));
            }
        }
        let region = p.get("constraint_region").ok_or_else(|| {
            self.error(
                p.line,
                "the position constraint needs constraint_region".into(),
            )
        })?;
        if let Some(first) = self.list(region, "meshes")?.first() {
            return Err(self.error(
                first.line,
                "a mesh region is not read: give the region as one primitive".into(),
            ));
        }
        let centre = match self.list(region, "primitive_poses")? {
            [pose] => self.components(pose, "position", ["x", "y", "z"], [0.0; 3])?,
            other => {
                return Err(self.error(
                    region.line,
                    format!(
                        "{} primitive_poses: a pose goal's region has one, at the target",
                        other.len()
                    ),
                ));
            }
        };
        let offset = self.components(p, "target_point_offset", ["x", "y", "z"], [0.0; 3])?;
        let q = o.get("orientation").ok_or_else(|| {
            self.error(
                o.line,
                "the orientation constraint needs orientation".into(),
            )
        })?;
        let quaternion = self.components(o, "orientation", ["x", "y", "z", "w"], [0.0; 4])?;
        if quaternion.iter().all(|v| *v == 0.0) {
            return Err(self.error(
                q.line,
                "the goal orientation is all zero: give a unit quaternion".into(),
            ));
        }
        Ok(PoseGoal {
            link: link_p,
            line: p.line,
            position: centre,
            quaternion,
            offset,
        })
    }

    /// Notes on what is given and not read.
    fn unread(&mut self, root: &Yaml) -> Result<(), TaskError> {
        if let Some(first) = root
            .get("path_constraints")
            .map(|p| -> Result<Option<&Yaml>, TaskError> {
                for kind in [
                    "joint_constraints",
                    "position_constraints",
                    "orientation_constraints",
                    "visibility_constraints",
                ] {
                    if let Some(first) = self.list(p, kind)?.first() {
                        return Ok(Some(first));
                    }
                }
                Ok(None)
            })
            .transpose()?
            .flatten()
        {
            return Err(self.error(
                first.line,
                "path_constraints are not read: a plan could leave them; give the constraint as keys or obstacles".into(),
            ));
        }
        if let Some(line) = [
            "planner_id",
            "allowed_planning_time",
            "num_planning_attempts",
        ]
        .iter()
        .filter_map(|k| root.get(k))
        .map(|y| y.line)
        .min()
        {
            self.note(
                line,
                "planner_id, allowed_planning_time and num_planning_attempts are not read: loadplan's search is its own, budgeted in work",
            );
        }
        for key in [
            "max_velocity_scaling_factor",
            "max_acceleration_scaling_factor",
        ] {
            if let Some(y) = root.get(key) {
                let v = self.number(y, key)?;
                if v != 0.0 && v != 1.0 {
                    self.note(
                        y.line,
                        &format!("{key} {v} is not read: the plan is timed at the robot's limits (lower them in a limits file)"),
                    );
                }
            }
        }
        Ok(())
    }
}

/// A request's goal: joint values by name, or a pose.
enum Goal {
    Joints(BTreeMap<String, f64>),
    Pose(PoseGoal),
}

/// A pose goal: where the point `offset` (metres, in `link`'s frame) goes, `position`
/// (metres, world frame), and `link`'s orientation there (`[x, y, z, w]`).
pub(super) struct PoseGoal {
    link: String,
    /// The line of its position constraint.
    line: u32,
    position: [f64; 3],
    quaternion: [f64; 4],
    offset: [f64; 3],
}

/// What a MotionPlanRequest gives a task.
pub(super) struct Request {
    /// The keys `start` and `goal`: by joint name, the goal possibly a pose.
    pub(super) keys: Vec<KeyFields>,
    /// The pose goal's link, its offset and its line, for a pose goal.
    pub(super) pose_link: Option<(String, [f64; 3], u32)>,
    /// `group_name`, and its line.
    pub(super) group: Option<(String, u32)>,
    /// What reading it noticed and did not use.
    pub(super) notes: Vec<String>,
}

/// Reads the MotionPlanRequest file `path` (its `text`).
pub(super) fn read(path: &Path, text: &str) -> Result<Request, TaskError> {
    let root = yaml::parse(text).map_err(|e| {
        TaskError::File(FileError::Parse {
            at: Location::new(path, Some(e.line)),
            message: e.message,
        })
    })?;
    let mut r = Reader {
        path,
        notes: Vec::new(),
    };
    if !matches!(root.value, YamlValue::Map(_)) {
        return Err(r.error(
            root.line,
            "a MotionPlanRequest is a mapping with start_state and goal_constraints".into(),
        ));
    }
    let start = r.start(&root)?;
    let goal = r.goal(&root)?;
    r.unread(&root)?;
    let key = |name: &str, joints| KeyFields {
        name: Some(name.into()),
        joints: Some(JointValues::Named(joints)),
        ..KeyFields::default()
    };
    let (goal, pose_link) = match goal {
        Goal::Joints(joints) => (key("goal", joints), None),
        Goal::Pose(p) => (
            KeyFields {
                name: Some("goal".into()),
                xyz: Some(p.position),
                quaternion: Some(p.quaternion),
                ..KeyFields::default()
            },
            Some((p.link, p.offset, p.line)),
        ),
    };
    let group = match root.get("group_name").map(|g| (&g.value, g.line)) {
        None | Some((YamlValue::Null, _)) => None,
        Some((YamlValue::Str(g), line)) if !g.is_empty() => Some((g.clone(), line)),
        Some((_, line)) => return Err(r.error(line, "group_name must be a name".into())),
    };
    Ok(Request {
        keys: vec![key("start", start), goal],
        pose_link,
        group,
        notes: r.notes,
    })
}

/// The task file that `plan --request` stands for: `robot`, `srdf` and `scene` (as
/// absolute paths, since a task resolves paths against its own folder) and the keys.
/// The chain's tip is the tip of the request's group where the SRDF defines it by a
/// `<chain>`; otherwise the robot's own (a note says so where a group is named).
pub(super) fn task_file(
    robot: &Path,
    srdf: Option<&Path>,
    scene: &Path,
    request: (&Path, Request),
) -> Result<(TaskFile, Vec<String>), TaskError> {
    let (
        path,
        Request {
            keys,
            pose_link,
            group,
            mut notes,
        },
    ) = request;
    let mut tip = None;
    if let Some((group, line)) = group {
        match srdf
            .map(|s| loadplan_collision::read_group_chain(s, &group))
            .transpose()?
            .flatten()
        {
            Some((_, tip_link)) => tip = Some(tip_link),
            None => notes.push(format!(
                "{}:{line}: group '{group}' is not read (no SRDF defines it by a <chain>): the chain is the robot's own, its joints matched by name",
                path.display()
            )),
        }
    }
    // A pose goal's link is the chain's tip (the group's, where it names one), the point
    // it constrains the tool.
    let mut tool = None;
    if let Some((link, offset, line)) = pose_link {
        match &tip {
            Some(group_tip) if *group_tip != link => {
                return Err(TaskError::File(FileError::Parse {
                    at: Location::new(path, Some(line)),
                    message: format!(
                        "the pose goal constrains '{link}', and the group's tip is '{group_tip}': constrain the tip"
                    ),
                }));
            }
            _ => tip = Some(link),
        }
        tool = Some(PoseFields {
            xyz: offset,
            rpy: None,
            quaternion: None,
        });
    }
    let absolute = |p: &Path| -> Result<String, TaskError> {
        let invalid = |message: String| {
            TaskError::File(FileError::Invalid {
                path: p.to_path_buf(),
                element: "the path".into(),
                message,
            })
        };
        let a = std::path::absolute(p).map_err(|e| invalid(e.to_string()))?;
        a.to_str()
            .map(str::to_string)
            .ok_or_else(|| invalid("is not UTF-8: rename it or the folders above it".into()))
    };
    let file = TaskFile {
        robot: Some(absolute(robot)?),
        srdf: srdf.map(absolute).transpose()?,
        scene: Some(absolute(scene)?),
        tip,
        tool,
        keys,
        ..TaskFile::default()
    };
    Ok((file, notes))
}
