//! Generated clutter problems, as motion-planning benchmark suites build them: shelves of
//! cans, a cage entered through a window in its roof, an open box, a table with objects
//! on and under it. Each is varied at random from its seed (uniform noise on the scene's
//! pose and on every object's position) and written as a scene and a task file; a
//! problem counts when its start and goal poses have collision-free IK solutions that
//! are not proven apart ([`feasible`]).
//!
//! Test support, not the planner's API: the clutter bench (`benches/clutter.rs`) and
//! the clutter test (`tests/clutter.rs`) both include this file; each uses a part of it.
//! The files are written by the `toml` crate.
//!
//! Frames: the robot's root link is at the world origin, z up. A scene stands at
//! `reach * 0.65` from the base along a random bearing; its own frame has x pointing away
//! from the robot, z up. Sizes scale with the arm's reach (the UR5's 0.85 m gives the
//! sizes of public benchmark scenes). The start is a pose beside the robot (a right
//! angle from the scene's bearing) with the tool pointing down; the goal is in front of a target can (shelf, tool pointing into the
//! shelf) or above a target object (the others, tool pointing down).

#![allow(dead_code)]

use loadplan_planner::choose;
use loadplan_planner::{KeyTarget, Task};
use loadplan_robot::nalgebra as na;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The kinds of scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A shelf with three boards and cans on them; the goal is in front of a can.
    Shelf,
    /// A closed cage on a pedestal with a window in its roof; the goal is inside.
    Cage,
    /// An open box with objects in it; the goal is above one.
    Box,
    /// A table with objects on it and under it; the goal is above one on it.
    Table,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 4] = [Kind::Shelf, Kind::Cage, Kind::Box, Kind::Table];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Shelf => "shelf",
            Kind::Cage => "cage",
            Kind::Box => "box",
            Kind::Table => "table",
        }
    }
}

/// The arm a problem is for: its files, what it carries and how far it reaches.
#[derive(Clone, Debug)]
pub struct Arm {
    /// The URDF (absolute path).
    pub urdf: PathBuf,
    /// Its SRDF, if any.
    pub srdf: Option<PathBuf>,
    /// Its limits file, if any.
    pub limits: Option<PathBuf>,
    /// The chain's tip link.
    pub tip: String,
    /// The carried object, fixed to the tip or near it.
    pub attached: Attached,
    /// `T_tip_tcp` as `xyz` along the tip's z, metres: the point key poses place.
    pub tool_z: f64,
    /// The reach that scales the scene, metres.
    pub reach: f64,
}

impl Arm {
    /// loader6 (`loader6.urdf` and `limits.toml` in `folder`, the project's
    /// `robots/loader6`) carrying the example's column, the TCP at its lower end.
    pub fn loader6(folder: &Path) -> Arm {
        Arm {
            urdf: folder.join("loader6.urdf"),
            srdf: None,
            limits: Some(folder.join("limits.toml")),
            tip: "tool0".into(),
            attached: Attached {
                name: "column".into(),
                link: "gripper".into(),
                shape: Shape::cylinder(0.06, 0.5),
                xyz: [0.0, 0.0, 0.31],
                touch_links: vec!["link_6".into()],
            },
            tool_z: 0.56,
            reach: 1.5,
        }
    }

    /// The UR5 (`ur5.urdf` and `ur5.srdf` in `folder`, `../shared/robots/ur5`) with a
    /// gripper box of 8 x 8 x 10 cm on `tool0`, the TCP at its far face.
    pub fn ur5(folder: &Path) -> Arm {
        Arm {
            urdf: folder.join("ur5.urdf"),
            srdf: Some(folder.join("ur5.srdf")),
            limits: None,
            tip: "tool0".into(),
            attached: Attached {
                name: "gripper".into(),
                link: "tool0".into(),
                shape: Shape::cuboid([0.08, 0.08, 0.1]),
                xyz: [0.0, 0.0, 0.05],
                touch_links: vec!["wrist_3_link".into()],
            },
            tool_z: 0.1,
            reach: 0.85,
        }
    }

    /// An arm of `../shared/robots` in `folder` (`<name>.urdf` and, where there is one,
    /// `<name>.srdf`, `<name>` the folder's name) reaching `reach` metres, with the UR5's
    /// gripper box scaled by `reach / 0.85` on `tool0`, the TCP at its far face.
    pub fn shared(folder: &Path, reach: f64) -> Arm {
        let name = folder
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let srdf = folder.join(format!("{name}.srdf"));
        let s = reach / 0.85;
        Arm {
            urdf: folder.join(format!("{name}.urdf")),
            srdf: srdf.exists().then_some(srdf),
            limits: None,
            tip: "tool0".into(),
            attached: Attached {
                name: "gripper".into(),
                link: "tool0".into(),
                shape: Shape::cuboid([0.08 * s, 0.08 * s, 0.1 * s]),
                xyz: [0.0, 0.0, 0.05 * s],
                touch_links: Vec::new(),
            },
            tool_z: 0.1 * s,
            reach,
        }
    }
}

/// A shape of the scene file: a box (`size`, full extents) or a cylinder along z.
#[derive(Clone, Debug, Serialize)]
pub struct Shape {
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    size: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    length: Option<f64>,
}

impl Shape {
    fn cuboid(size: [f64; 3]) -> Shape {
        Shape {
            kind: "box",
            size: Some(size),
            radius: None,
            length: None,
        }
    }

    fn cylinder(radius: f64, length: f64) -> Shape {
        Shape {
            kind: "cylinder",
            size: None,
            radius: Some(radius),
            length: Some(length),
        }
    }
}

/// A task's `[[attached]]` object: its shape at `xyz` in `link`'s frame.
#[derive(Clone, Debug, Serialize)]
pub struct Attached {
    pub name: String,
    pub link: String,
    #[serde(flatten)]
    pub shape: Shape,
    pub xyz: [f64; 3],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub touch_links: Vec<String>,
}

/// A scene's `[[obstacle]]`: a shape at a pose of the world.
#[derive(Serialize)]
struct Obstacle {
    name: String,
    #[serde(flatten)]
    shape: Shape,
    xyz: [f64; 3],
    rpy: [f64; 3],
}

/// The scene file.
#[derive(Serialize)]
struct SceneFile {
    name: String,
    margin: f64,
    obstacle: Vec<Obstacle>,
}

/// A task's pose key.
#[derive(Serialize)]
struct KeyEntry {
    name: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
}

/// The task's tool: `T_tip_tcp`.
#[derive(Serialize)]
struct Tool {
    xyz: [f64; 3],
}

/// The task file.
#[derive(Serialize)]
struct TaskFile {
    name: String,
    robot: PathBuf,
    #[serde(skip_serializing_if = "Option::is_none")]
    srdf: Option<PathBuf>,
    #[serde(skip_serializing_if = "Option::is_none")]
    limits: Option<PathBuf>,
    scene: &'static str,
    tip: String,
    seed: u64,
    tool: Tool,
    attached: Vec<Attached>,
    key: Vec<KeyEntry>,
}

/// A file's TOML, as the `toml` crate writes it.
fn toml_text(value: &impl Serialize) -> String {
    toml::to_string(value).expect("the generated files serialize")
}

/// `x` to the micrometre (microradian): the precision the files give poses.
fn micro(x: f64) -> f64 {
    format!("{x:.6}")
        .parse()
        .expect("a formatted number parses")
}

/// A scene's objects, placed in the world from the scene frame.
struct Cell {
    obstacles: Vec<Obstacle>,
    /// The scene frame: `T_world_scene`.
    frame: na::Isometry3<f64>,
}

impl Cell {
    /// A box of full extents `size` centred at `centre` (scene frame), turned by `yaw`
    /// about the scene's z.
    fn cuboid(&mut self, name: &str, size: [f64; 3], centre: [f64; 3], yaw: f64) {
        self.place(name, Shape::cuboid(size), centre, yaw);
    }

    /// An upright cylinder of `radius` and `height` centred at `centre` (scene frame).
    fn cylinder(&mut self, name: &str, radius: f64, height: f64, centre: [f64; 3]) {
        self.place(name, Shape::cylinder(radius, height), centre, 0.0);
    }

    fn place(&mut self, name: &str, shape: Shape, centre: [f64; 3], yaw: f64) {
        let p = self.frame * na::Point3::from(centre);
        let (_, _, frame_yaw) = self.frame.rotation.euler_angles();
        self.obstacles.push(Obstacle {
            name: format!("{name}{}", self.obstacles.len() + 1),
            shape,
            xyz: [p.x, p.y, p.z].map(micro),
            rpy: [0.0, 0.0, micro(frame_yaw + yaw)],
        });
    }

    /// A point of the scene frame in the world.
    fn world(&self, local: [f64; 3]) -> na::Point3<f64> {
        self.frame * na::Point3::from(local)
    }
}

/// Writes problem `seed` of `kind` for `arm` into `dir` (`scene.toml` and `task.toml`);
/// returns the task file. The same arguments give the same bytes.
pub fn generate(kind: Kind, arm: &Arm, seed: u64, dir: &Path) -> std::io::Result<PathBuf> {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let s = arm.reach / 0.85;
    let mut noise = |amplitude: f64| rng.random_range(-amplitude..=amplitude);
    let bearing = noise(0.5);
    let distance = 0.65 * arm.reach + noise(0.05 * s);
    let frame = na::Isometry3::new(
        na::Vector3::new(
            distance * bearing.cos() + noise(0.05 * s),
            distance * bearing.sin() + noise(0.05 * s),
            0.0,
        ),
        na::Vector3::z() * (bearing + noise(0.15)),
    );
    let mut cell = Cell {
        obstacles: Vec::new(),
        frame,
    };
    let down = |yaw: f64| [std::f64::consts::PI, 0.0, yaw];
    let (goal, goal_rpy) = match kind {
        Kind::Shelf => {
            let (depth, width, board) = (0.3 * s, 0.8 * s, 0.02 * s);
            let heights = [0.25 * s, 0.55 * s, 0.85 * s];
            for z in heights {
                cell.cuboid(
                    "board",
                    [depth, width, board],
                    [0.0, 0.0, z - board / 2.0],
                    0.0,
                );
            }
            for y in [-width / 2.0, width / 2.0] {
                cell.cuboid("side", [depth, board, 1.0 * s], [0.0, y, 0.5 * s], 0.0);
            }
            cell.cuboid(
                "back",
                [board, width, 1.0 * s],
                [depth / 2.0, 0.0, 0.5 * s],
                0.0,
            );
            let (r, h) = (0.03 * s, 0.12 * s);
            let mut target = [0.0; 3];
            for (b, z) in heights.iter().enumerate() {
                for k in 0..3 {
                    let y = (k as f64 - 1.0) * 0.25 * s + noise(0.04 * s);
                    let x = noise(0.04 * s);
                    let centre = [x, y, z + h / 2.0];
                    if b == 1 && k == 1 {
                        target = centre; // the middle can of the middle board: reached
                        continue; // from the front, so nothing stands in front of it
                    }
                    cell.cylinder("can", r, h, centre);
                }
            }
            cell.cylinder("can", r, h, target);
            let reach_from = [target[0] - r - 0.04 * s, target[1], target[2]];
            let (_, _, yaw) = frame.rotation.euler_angles();
            (
                cell.world(reach_from),
                [0.0, std::f64::consts::FRAC_PI_2, yaw],
            )
        }
        Kind::Cage => {
            let (side, height, wall, base) = (0.6 * s, 0.3 * s, 0.01 * s, 0.15 * s);
            let window = 0.4 * s;
            cell.cuboid("pedestal", [side, side, base], [0.0, 0.0, base / 2.0], 0.0);
            let mid = base + height / 2.0;
            for (x, y, sx, sy) in [
                (side / 2.0, 0.0, wall, side),
                (-side / 2.0, 0.0, wall, side),
                (0.0, side / 2.0, side, wall),
                (0.0, -side / 2.0, side, wall),
            ] {
                cell.cuboid("wall", [sx, sy, height], [x, y, mid], 0.0);
            }
            // The roof: four plates around the window.
            let rim = (side - window) / 2.0;
            let top = base + height + wall / 2.0;
            let off = window / 2.0 + rim / 2.0;
            cell.cuboid("roof", [rim, side, wall], [off, 0.0, top], 0.0);
            cell.cuboid("roof", [rim, side, wall], [-off, 0.0, top], 0.0);
            cell.cuboid("roof", [window, rim, wall], [0.0, off, top], 0.0);
            cell.cuboid("roof", [window, rim, wall], [0.0, -off, top], 0.0);
            let size = 0.06 * s;
            let target = [noise(0.05 * s), noise(0.05 * s), base + size / 2.0];
            cell.cuboid("part", [size; 3], target, noise(0.5));
            let yaw = noise(0.5);
            (
                cell.world([target[0], target[1], target[2] + size / 2.0 + 0.2 * s]),
                down(yaw),
            )
        }
        Kind::Box => {
            let (sx, sy, height, wall) = (0.45 * s, 0.35 * s, 0.2 * s, 0.01 * s);
            cell.cuboid("bottom", [sx, sy, wall], [0.0, 0.0, wall / 2.0], 0.0);
            for (x, y, lx, ly) in [
                (sx / 2.0, 0.0, wall, sy),
                (-sx / 2.0, 0.0, wall, sy),
                (0.0, sy / 2.0, sx, wall),
                (0.0, -sy / 2.0, sx, wall),
            ] {
                cell.cuboid("side", [lx, ly, height], [x, y, height / 2.0], 0.0);
            }
            let size = 0.06 * s;
            let target = [noise(0.05 * s), noise(0.05 * s), wall + size / 2.0];
            cell.cuboid("part", [size; 3], target, noise(0.5));
            for k in [-1.0, 1.0] {
                let at = [
                    k * 0.14 * s + noise(0.02 * s),
                    noise(0.08 * s),
                    wall + size / 2.0,
                ];
                cell.cuboid("part", [size; 3], at, noise(0.5));
            }
            (
                cell.world([target[0], target[1], target[2] + size / 2.0 + 0.06 * s]),
                down(noise(0.5)),
            )
        }
        Kind::Table => {
            let (sx, sy, height, top) = (0.6 * s, 0.8 * s, 0.3 * s, 0.03 * s);
            cell.cuboid("top", [sx, sy, top], [0.0, 0.0, height - top / 2.0], 0.0);
            for (x, y) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let leg = 0.04 * s;
                cell.cuboid(
                    "leg",
                    [leg, leg, height - top],
                    [
                        x * (sx / 2.0 - leg),
                        y * (sy / 2.0 - leg),
                        (height - top) / 2.0,
                    ],
                    0.0,
                );
            }
            let mut target = [0.0; 3];
            for k in 0..4 {
                let size = 0.05 * s + noise(0.02 * s).abs();
                let at = [
                    (k as f64 % 2.0 - 0.5) * 0.3 * s + noise(0.04 * s),
                    ((k / 2) as f64 - 0.5) * 0.4 * s + noise(0.04 * s),
                    height + size / 2.0,
                ];
                cell.cuboid("object", [size; 3], at, noise(0.5));
                if k == 0 {
                    target = [at[0], at[1], at[2] + size / 2.0];
                }
            }
            for k in [-1.0, 1.0] {
                let size = 0.12 * s;
                let at = [noise(0.1 * s), k * 0.2 * s + noise(0.04 * s), size / 2.0];
                cell.cuboid("under", [size; 3], at, noise(0.5));
            }
            (
                cell.world([target[0], target[1], target[2] + 0.06 * s]),
                down(noise(0.5)),
            )
        }
    };
    // Beside the robot, a right angle from the scene's bearing.
    let side = bearing - std::f64::consts::FRAC_PI_2;
    let start = [
        0.5 * arm.reach * side.cos() + noise(0.03 * s),
        0.5 * arm.reach * side.sin() + noise(0.03 * s),
        0.55 * arm.reach + noise(0.03 * s),
    ];
    std::fs::create_dir_all(dir)?;
    let comment = format!("# Generated: {} problem, seed {seed}.\n", kind.name());
    let scene = SceneFile {
        name: format!("{} {seed}", kind.name()),
        margin: 0.005,
        obstacle: cell.obstacles,
    };
    let task = TaskFile {
        name: format!("{} {seed}", kind.name()),
        robot: arm.urdf.clone(),
        srdf: arm.srdf.clone(),
        limits: arm.limits.clone(),
        scene: "scene.toml",
        tip: arm.tip.clone(),
        seed,
        tool: Tool {
            xyz: [0.0, 0.0, arm.tool_z],
        },
        attached: vec![arm.attached.clone()],
        key: vec![
            KeyEntry {
                name: "start",
                xyz: start.map(micro),
                rpy: [micro(std::f64::consts::PI), 0.0, 0.0],
            },
            KeyEntry {
                name: "goal",
                xyz: [goal.x, goal.y, goal.z].map(micro),
                rpy: goal_rpy.map(micro),
            },
        ],
    };
    let scene = format!("{comment}{}", toml_text(&scene));
    let task = format!("{comment}{}", toml_text(&task));
    std::fs::write(dir.join("scene.toml"), scene)?;
    let path = dir.join("task.toml");
    std::fs::write(&path, task)?;
    Ok(path)
}

/// True when every pose key of `task` has an IK solution within the joint limits that is
/// clear of the scene by its margin (the planner's own IK stage), and, for two keys, some
/// solution of the first and some of the second are not proven apart by
/// [`first_joint_blocked`] (no planner could join the others).
pub fn feasible(task: &Task) -> bool {
    let world = task.world().expect("a loaded task's world builds");
    let solver = task.ik_solver();
    let mut ws = world.workspace();
    let keys = choose::solve_keys(
        &task.keys,
        &task.robot,
        &world,
        solver.as_ref(),
        &task.scene.robot_pose,
        &task.tool,
        &mut ws,
    );
    let solved = task
        .keys
        .iter()
        .zip(&keys)
        .all(|(k, s)| !matches!(k.target, KeyTarget::Pose(_)) || !s.candidates.is_empty());
    match keys.as_slice() {
        [a, b] if solved && !a.candidates.is_empty() && !b.candidates.is_empty() => {
            a.candidates.iter().any(|a| {
                b.candidates
                    .iter()
                    .any(|b| !first_joint_blocked(task, &world, &a.q, &b.q, &mut ws))
            })
        }
        _ => solved,
    }
}

/// True when every joint-space path from `a` to `b` is proven to collide: the first
/// active joint, a revolute or prismatic joint with limits, takes every value between its
/// two ends on the way, and at one of them (sampled every 5 mrad or 5 mm) a link that this
/// joint alone moves is closer than the margin to an obstacle, whatever the other joints
/// do. False when no sample shows that (a blocked band narrower than the sampling may be
/// missed: the answer errs toward feasible).
pub fn first_joint_blocked(
    task: &Task,
    world: &loadplan_collision::CollisionWorld<'_>,
    a: &[f64],
    b: &[f64],
    ws: &mut loadplan_collision::WorldWorkspace,
) -> bool {
    let robot = &task.robot;
    let first = robot.chain().active[0];
    if robot.joints()[first].kind == loadplan_robot::JointKind::Continuous {
        return false;
    }
    let alone: Vec<&str> = robot
        .links()
        .iter()
        .enumerate()
        .filter(|&(i, _)| {
            let moving: Vec<usize> = robot
                .joints_to_link(i)
                .into_iter()
                .filter(|&j| robot.joints()[j].kind.is_movable())
                .collect();
            moving == [first]
        })
        .map(|(_, l)| l.name.as_str())
        .collect();
    let obstacles: Vec<&str> = task
        .scene
        .obstacles
        .iter()
        .map(|o| o.name.as_str())
        .collect();
    let (lo, hi) = (a[0].min(b[0]), a[0].max(b[0]));
    let samples = ((hi - lo) / 0.005).ceil() as usize;
    let mut q = a.to_vec();
    (1..samples).any(|k| {
        q[0] = lo + (hi - lo) * k as f64 / samples as f64;
        world.clearance(&q, 0.0, ws).colliding.iter().any(|c| {
            let [x, y] = [c.pair[0].as_str(), c.pair[1].as_str()];
            (alone.contains(&x) && obstacles.contains(&y))
                || (alone.contains(&y) && obstacles.contains(&x))
        })
    })
}
