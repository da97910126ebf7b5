//! The collision world: a robot, its scene and the pairs to check, immutable once built;
//! queries run on a [`WorldWorkspace`].
//!
//! Bodies are the robot's links that have collision geometry and the attached objects.
//! A pair is checked unless it is allowed: links connected by one joint (adjacent),
//! links with no moving joint between them (rigidly connected), an attached object and
//! its link or its touch links, SRDF `<disable_collisions>` pairs, and the scene's
//! `[[allow]]` pairs. [`CollisionWorld::allowed_pairs`] lists them with the reason.
//!
//! Distances are signed: parry's distance when apart, minus the penetration depth from
//! parry's contact query when overlapping; each shape's dilation
//! ([`CollisionGeometry::dilation`], the radius that makes a bounded mesh hull hold its
//! whole mesh) is subtracted, so a distance never overstates the clearance of the geometry
//! as modelled.
//!
//! [`CollisionGeometry::dilation`]: loadplan_robot::geometry::CollisionGeometry::dilation

use crate::allowed;
use crate::bodies::{Body, LinkBodies, Placed, body};
use crate::narrow::{Gap, Warm, shape_contact, shape_distance};
use crate::pairs::{Obstacle, Other, Pair, checked_pairs, obstacle};
use crate::proxy::Spheres;
use crate::scene::Scene;
use crate::spheres::{RakeLanes, SphereModel};
use crate::srdf::DisabledPair;
use loadplan_robot::bridge::to_parry_pose;
use loadplan_robot::{FileError, FkWorkspace, Isometry, Robot};
use parry3d_f64::math::{Pose, Vector};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock, PoisonError};

/// A pair that is never checked, and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct AllowedPair {
    /// First member (link or object name).
    pub a: String,
    /// Second member.
    pub b: String,
    /// Why: `adjacent`, `rigidly connected`, `attached`, `touch link`, `srdf: REASON`,
    /// `scene` (an `[[allow]]` pair), `scene matrix` (a PlanningScene's allowed collision
    /// matrix).
    pub reason: String,
}

/// A robot in its scene.
#[derive(Clone)]
pub struct CollisionWorld<'r> {
    pub(crate) robot: &'r Robot,
    pub(crate) margin: f64,
    /// Everything else, shared by the world's copies.
    pub(crate) parts: Arc<Parts>,
}

/// What a world is made of besides its robot and margin: shared by its copies
/// ([`CollisionWorld::with_margin`]), and kept by the link bodies it was built with for
/// the next world of the same robot, scene and SRDF ([`CollisionWorld::with_links`]).
pub(crate) struct Parts {
    pub(crate) robot_pose: Isometry,
    pub(crate) bodies: Vec<Body>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) pairs: Vec<Pair>,
    /// The bodies as spheres, for the search's edge check ([`crate::rake`]): built when
    /// first asked for (it does not depend on the margin).
    spheres: OnceLock<SphereModel>,
    allowed: Vec<AllowedPair>,
    notes: Vec<String>,
}

/// The parts of the last world built with a robot's [`LinkBodies`], and what they were
/// built from.
pub(crate) struct Kept {
    robot: Robot,
    scene: Scene,
    srdf: Vec<DisabledPair>,
    srdf_path: Option<PathBuf>,
    parts: Arc<Parts>,
}

impl Kept {
    /// True when a world of `robot` (whose links fit the bodies) in `scene` with the SRDF
    /// pairs `srdf` would be built the same: the same kinematics and link names, the
    /// same objects in the same places ([`Scene::same_objects`]), the same SRDF.
    fn fits(
        &self,
        robot: &Robot,
        scene: &Scene,
        srdf: &[DisabledPair],
        srdf_path: Option<&Path>,
    ) -> bool {
        self.robot.same_kinematics(robot)
            && self
                .robot
                .links()
                .iter()
                .map(|l| &l.name)
                .eq(robot.links().iter().map(|l| &l.name))
            && self.scene.same_objects(scene)
            && self.srdf == srdf
            && self.srdf_path.as_deref() == srdf_path
    }
}

/// Scratch space for queries: forward kinematics and the world pose of every link.
pub struct WorldWorkspace {
    pub(crate) fk: FkWorkspace,
    /// Each link's world pose (parry's types), and the configuration it was placed at:
    /// placed from `fk` when a query first needs it.
    link_poses: Vec<(u64, Pose)>,
    /// Exact (narrow-phase) distance queries made, shape pair by shape pair.
    pub distance_queries: usize,
    /// Bounding-box lower bounds used instead of an exact query.
    pub bound_queries: usize,
    /// Proxy-sphere lower bounds computed.
    pub proxy_queries: usize,
    /// Counts the configurations placed, to place each body's spheres once per
    /// configuration.
    pub(crate) configuration: u64,
    /// The lanes of [`crate::rake`]'s last batch of configurations.
    pub(crate) rake: RakeLanes,
    /// The buffers of the edge checks' search ([`crate::segment`]).
    pub(crate) bisection: crate::segment::Bisection,
    /// Each body's spheres in the world, and the configuration they were placed at.
    spheres: Vec<(u64, Spheres)>,
    /// While set, each exact distance query of a shape pair starts from the direction
    /// and the hull vertices the last one of that pair ended with:
    /// `warm[pair][shape_a * shapes_b + shape_b]`.
    warm_start: bool,
    warm: Vec<Vec<Warm>>,
}

impl WorldWorkspace {
    /// Starts (`on`) or ends a run of queries in which each shape pair's exact distance
    /// starts from the direction and hull vertices its previous query ended with
    /// (successive configurations of a motion: fewer GJK iterations and shorter climbs,
    /// the same distances to GJK's tolerance). Either way what was found so far is
    /// forgotten, so that a query's result depends on the run it is in, not on earlier
    /// ones.
    pub(crate) fn warm_starts(&mut self, on: bool) {
        self.warm_start = on;
        self.warm.iter_mut().for_each(Vec::clear);
    }
}

impl<'r> CollisionWorld<'r> {
    /// Combines `robot` with `scene` and the SRDF's disabled pairs. Fails on an attached
    /// object whose link is unknown and on allowed pairs that name nothing.
    pub fn new(
        robot: &'r Robot,
        scene: &Scene,
        srdf: &[DisabledPair],
        srdf_path: Option<&std::path::Path>,
    ) -> Result<Self, FileError> {
        Self::build(
            robot,
            LinkBodies::new(robot).bodies,
            scene,
            (srdf, srdf_path),
            true,
        )
    }

    /// The robot alone, every pair of its link bodies checked, adjacent and rigidly
    /// connected ones too: for finding which pairs an SRDF may disable
    /// (`loadplan srdf`), not for planning.
    pub fn every_link_pair(robot: &'r Robot) -> Self {
        Self::build(
            robot,
            LinkBodies::new(robot).bodies,
            &Scene::empty(),
            (&[], None),
            false,
        )
        .expect("an empty scene names nothing that could be missing")
    }

    /// [`CollisionWorld::new`] with the link bodies built before: `links`, where they are
    /// `robot`'s ([`LinkBodies::new`] of this robot or of a clone of it), else built anew.
    /// `links` keeps the last world built with them: where the robot's kinematics and
    /// link names, the scene's objects and the SRDF are those it was built from, that
    /// world is returned again (with `scene`'s margin), its sphere model too, without
    /// building anything.
    pub fn with_links(
        robot: &'r Robot,
        links: &LinkBodies,
        scene: &Scene,
        srdf: &[DisabledPair],
        srdf_path: Option<&Path>,
    ) -> Result<Self, FileError> {
        if !links.fits(robot) {
            return Self::build(
                robot,
                LinkBodies::new(robot).bodies,
                scene,
                (srdf, srdf_path),
                true,
            );
        }
        let mut kept = links.kept.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(k) = kept
            .as_ref()
            .filter(|k| k.fits(robot, scene, srdf, srdf_path))
        {
            return Ok(Self {
                robot,
                margin: scene.margin,
                parts: k.parts.clone(),
            });
        }
        let world = Self::build(robot, links.bodies.clone(), scene, (srdf, srdf_path), true)?;
        *kept = Some(Kept {
            robot: robot.clone(),
            scene: scene.clone(),
            srdf: srdf.to_vec(),
            srdf_path: srdf_path.map(Path::to_path_buf),
            parts: world.parts.clone(),
        });
        Ok(world)
    }

    /// The world of `robot` with its link bodies `bodies`: the scene's names checked, the
    /// attached objects added as bodies, the obstacles boxed, the allowed pairs found
    /// ([`crate::allowed`]) and every other pair given its motion bound.
    fn build(
        robot: &'r Robot,
        mut bodies: Vec<Body>,
        scene: &Scene,
        (srdf, srdf_path): (&[DisabledPair], Option<&Path>),
        structural: bool,
    ) -> Result<Self, FileError> {
        check_object_names(robot, scene)?;
        let attached_at = attach(robot, scene, &mut bodies)?;
        let obstacles: Vec<Obstacle> = scene.obstacles.iter().map(obstacle).collect();
        let (allowed, notes) = allowed::allowed_pairs(
            robot,
            scene,
            (srdf, srdf_path),
            &bodies,
            &attached_at,
            structural,
        )?;
        let pairs = checked_pairs(robot, &bodies, &obstacles, &allowed);
        let allowed = allowed
            .into_iter()
            .map(|((a, b), reason)| AllowedPair {
                a: a.to_string(),
                b: b.to_string(),
                reason,
            })
            .collect();
        Ok(Self {
            robot,
            margin: scene.margin,
            parts: Arc::new(Parts {
                robot_pose: scene.robot_pose,
                bodies,
                obstacles,
                pairs,
                spheres: OnceLock::new(),
                allowed,
                notes,
            }),
        })
    }

    /// The bodies as spheres, as [`CollisionWorld::edge_clear`] checks them (built on the
    /// first call).
    pub fn sphere_model(&self) -> &SphereModel {
        self.parts.spheres.get_or_init(|| {
            SphereModel::new(
                self.robot,
                &self.parts.robot_pose,
                &self.parts.bodies,
                &self.parts.obstacles,
                &self.parts.pairs,
            )
        })
    }

    /// What combining the robot with the scene left out (each naming its file).
    pub fn notes(&self) -> &[String] {
        &self.parts.notes
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.robot
    }

    /// The scene's safety margin, metres.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The same world checked against another margin (metres).
    pub fn with_margin(&self, margin: f64) -> CollisionWorld<'r> {
        CollisionWorld {
            margin,
            ..self.clone()
        }
    }

    /// Pairs never checked, with the reason.
    pub fn allowed_pairs(&self) -> &[AllowedPair] {
        &self.parts.allowed
    }

    /// Number of checked pairs.
    pub fn pair_count(&self) -> usize {
        self.parts.pairs.len()
    }

    /// The names of the members of checked pair `pair`.
    pub fn pair_names(&self, pair: usize) -> [String; 2] {
        let p = &self.parts.pairs[pair];
        [
            self.parts.bodies[p.a].name.clone(),
            match p.b {
                Other::Obstacle(k) => self.parts.obstacles[k].name.clone(),
                Other::Body(j) => self.parts.bodies[j].name.clone(),
            },
        ]
    }

    /// A workspace for this world.
    pub fn workspace(&self) -> WorldWorkspace {
        WorldWorkspace {
            fk: self.robot.workspace(),
            link_poses: vec![(0, Pose::IDENTITY); self.robot.links().len()],
            distance_queries: 0,
            bound_queries: 0,
            proxy_queries: 0,
            configuration: 1,
            rake: RakeLanes::default(),
            bisection: Default::default(),
            spheres: self.parts.bodies.iter().map(|b| (0, b.spheres)).collect(),
            warm_start: false,
            warm: vec![Vec::new(); self.parts.pairs.len()],
        }
    }

    /// Places the robot at `q` (one value per active joint): link poses in the world.
    pub fn set_configuration(&self, q: &[f64], ws: &mut WorldWorkspace) {
        self.robot.forward(q, &mut ws.fk);
        ws.configuration += 1;
    }

    /// Link `link`'s world pose at the configuration in `ws` (placed once per
    /// configuration, when first needed).
    pub(crate) fn link_pose(&self, link: usize, ws: &mut WorldWorkspace) -> Pose {
        let (at, pose) = &mut ws.link_poses[link];
        if *at != ws.configuration {
            *pose = to_parry_pose(&(self.parts.robot_pose * ws.fk.link_pose(link)));
            *at = ws.configuration;
        }
        *pose
    }

    /// Body `body`'s proxy spheres at the configuration in `ws` (placed once per
    /// configuration).
    fn placed_spheres(&self, body: usize, ws: &mut WorldWorkspace) -> Spheres {
        if ws.spheres[body].0 != ws.configuration {
            let b = &self.parts.bodies[body];
            let pose = self.link_pose(b.link, ws);
            ws.spheres[body] = (ws.configuration, b.spheres.placed(&pose));
        }
        ws.spheres[body].1
    }

    /// A lower bound on the distance of pair `pair` at the configuration in `ws`, from
    /// the proxy spheres (against an obstacle's bounding box, in its own frame where that
    /// is tighter): tighter than
    /// [`CollisionWorld::box_bound`] for a slanted link, looser than the exact distance.
    pub(crate) fn sphere_bound(&self, pair: usize, ws: &mut WorldWorkspace) -> f64 {
        ws.proxy_queries += 1;
        let p = &self.parts.pairs[pair];
        let a = self.placed_spheres(p.a, ws);
        match p.b {
            Other::Obstacle(k) => {
                let o = &self.parts.obstacles[k];
                let [lo, hi] = o.frame_box;
                match &o.frame_from_world {
                    Some(frame) => a.placed(frame).distance_to_box(lo, hi),
                    None => a.distance_to_box(lo, hi),
                }
            }
            Other::Body(j) => a.distance_to(&self.placed_spheres(j, ws)),
        }
    }

    /// The world-frame bounding box of body `body` at the configuration in `ws`: the
    /// tightest one around its rotated local box (centre moved, half-extents through the
    /// absolute rotation matrix).
    fn body_box(&self, body: usize, ws: &mut WorldWorkspace) -> [Vector; 2] {
        let b = &self.parts.bodies[body];
        let pose = self.link_pose(b.link, ws);
        let [lo, hi] = b.local_box;
        let centre = pose.transform_point(0.5 * (lo + hi));
        let half = 0.5 * (hi - lo);
        let m = parry3d_f64::math::Matrix::from_quat(pose.rotation);
        let extent = m.x_axis.abs() * half.x + m.y_axis.abs() * half.y + m.z_axis.abs() * half.z;
        [centre - extent, centre + extent]
    }

    /// A lower bound on the distance of pair `pair` at the configuration in `ws`, from
    /// axis-aligned boxes (0 when the boxes overlap).
    pub(crate) fn box_bound(&self, pair: usize, ws: &mut WorldWorkspace) -> f64 {
        ws.bound_queries += 1;
        let p = &self.parts.pairs[pair];
        let a = self.body_box(p.a, ws);
        let b = match p.b {
            Other::Obstacle(k) => self.parts.obstacles[k].aabb,
            Other::Body(j) => self.body_box(j, ws),
        };
        let gap = (a[0] - b[1]).max(b[0] - a[1]).max(Vector::ZERO);
        gap.length()
    }

    /// [`CollisionWorld::pair_distance`]'s signed distance measured to GJK's own tolerance
    /// even in a warm-started run (whose warm starts it leaves as they are): for deciding
    /// whether a pair is within a tolerance of the margin.
    pub(crate) fn pair_distance_exact(
        &self,
        pair: usize,
        ws: &mut WorldWorkspace,
        depth: bool,
    ) -> f64 {
        let warm = std::mem::replace(&mut ws.warm_start, false);
        let gap = self.pair_distance(pair, ws, depth, false).0;
        ws.warm_start = warm;
        gap.upper
    }

    /// Bounds on the signed distance of pair `pair` at the configuration in `ws` (metres;
    /// when overlapping, minus the penetration depth if `depth` is set, else 0: then
    /// exact), equal outside a warm-started run ([`crate::narrow::shape_distance`]), and,
    /// when `witness` is set, the closest points of the nearest shapes (in the world).
    pub(crate) fn pair_distance(
        &self,
        pair: usize,
        ws: &mut WorldWorkspace,
        depth: bool,
        witness: bool,
    ) -> (Gap, Option<[Vector; 2]>) {
        let p = &self.parts.pairs[pair];
        let a = &self.parts.bodies[p.a];
        let a_pose = self.link_pose(a.link, ws);
        let (b_shapes, b_pose): (&[Placed], Pose) = match p.b {
            Other::Obstacle(k) => (&self.parts.obstacles[k].shapes, Pose::IDENTITY),
            Other::Body(j) => (
                &self.parts.bodies[j].shapes,
                self.link_pose(self.parts.bodies[j].link, ws),
            ),
        };
        let mut best = Gap::exact(f64::INFINITY);
        let mut nearest = None;
        if ws.warm_start && ws.warm[pair].is_empty() {
            ws.warm[pair].resize(a.shapes.len() * b_shapes.len(), Warm::default());
        }
        for (i, sa) in a.shapes.iter().enumerate() {
            let pa = a_pose * sa.pose;
            for (k, sb) in b_shapes.iter().enumerate() {
                let pb = b_pose * sb.pose;
                ws.distance_queries += 1;
                let warm = if ws.warm_start {
                    Some(&mut ws.warm[pair][i * b_shapes.len() + k])
                } else {
                    None
                };
                let d = shape_distance(&pa, sa, &pb, sb, warm);
                let gap = if d.lower > 0.0 || !depth {
                    d
                } else {
                    Gap::exact(
                        shape_contact(&pa, sa, &pb, sb, 0.0).map_or(0.0, |c| c.dist.min(0.0)),
                    )
                };
                let dilation = sa.dilation + sb.dilation;
                best.upper = best.upper.min(gap.upper - dilation);
                if gap.lower - dilation < best.lower {
                    best.lower = gap.lower - dilation;
                    nearest = Some((sa, pa, sb, pb));
                }
            }
        }
        let points = nearest.filter(|_| witness).and_then(|(sa, pa, sb, pb)| {
            shape_contact(&pa, sa, &pb, sb, best.upper.max(0.0) + 1e-3)
                .map(|c| [c.point1, c.point2])
        });
        (best, points)
    }
}

/// Refuses an object named as a robot link with collision geometry, and an object placed
/// in a frame that is not the robot's root.
fn check_object_names(robot: &Robot, scene: &Scene) -> Result<(), FileError> {
    let invalid = |element: String, message: String| FileError::Invalid {
        path: scene.source.clone(),
        element,
        message,
    };
    // An object may share its name with a link that has no collision geometry (a
    // frame such as ROS-Industrial's `base`, which MotionBenchMaker's cages also
    // name an object): no pair can mean that link, so every name still means one
    // thing.
    let solid = |name: &str| {
        robot
            .link_index(name)
            .is_some_and(|l| !robot.links()[l].collision.is_empty())
    };
    if let Some(clash) = scene
        .obstacles
        .iter()
        .map(|o| &o.name)
        .chain(scene.attached.iter().map(|a| &a.object.name))
        .find(|n| solid(n))
    {
        return Err(invalid(
            format!("object '{clash}'"),
            "has the name of a robot link with collision geometry; rename it".into(),
        ));
    }
    let root = &robot.links()[robot.root()].name;
    if let Some((object, frame)) = scene
        .root_frames
        .iter()
        .find(|(_, f)| f.trim_start_matches('/') != root)
    {
        return Err(invalid(
            format!("object '{object}'"),
            format!(
                "is placed in frame '{frame}', which is neither 'world', a frame of fixed_frame_transforms nor the root link '{root}' of robot '{}'",
                robot.name()
            ),
        ));
    }
    Ok(())
}

/// Adds each attached object as a body of its link; their indices in `bodies`. Refuses an
/// unknown link or touch link.
fn attach(robot: &Robot, scene: &Scene, bodies: &mut Vec<Body>) -> Result<Vec<usize>, FileError> {
    let invalid = |element: String, message: String| FileError::Invalid {
        path: scene.source.clone(),
        element,
        message,
    };
    let link_names: Vec<&str> = robot.links().iter().map(|l| l.name.as_str()).collect();
    let mut attached_at = Vec::new();
    for a in &scene.attached {
        let link = robot.link_index(&a.link).ok_or_else(|| {
            invalid(
                format!("attached object '{}'", a.object.name),
                format!(
                    "link '{}' is not a link of robot '{}' ({})",
                    a.link,
                    robot.name(),
                    link_names.join(", ")
                ),
            )
        })?;
        for t in &a.touch_links {
            if robot.link_index(t).is_none() {
                return Err(invalid(
                    format!("attached object '{}'", a.object.name),
                    format!("touch link '{t}' is not a link of robot '{}'", robot.name()),
                ));
            }
        }
        attached_at.push(bodies.len());
        bodies.push(body(&a.object.name, link, &a.object.geometry));
    }
    Ok(attached_at)
}
