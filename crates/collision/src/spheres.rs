//! The robot as spheres and the obstacles as measured from them: the model the search's
//! edge check ([`crate::rake`]) proves edges on, built once with the world.
//!
//! **Spheres.** A body whose collision geometry is all spheres (a URDF's sphere model,
//! such as VAMP's `ur5_spherized.urdf`) is those spheres, as they are; any other body is
//! its proxy spheres ([`crate::proxy`]), which hold it. Obstacles are measured exactly
//! where they are boxes, spheres, capsules or cylinders (signed distances in closed
//! form), and by their bounding box (which holds them, so the distance to it is a lower
//! bound) otherwise.
//!
//! **Bounds.** Along `q(s) = a + s (b - a)`, `s` in `[0, 1]`, a sphere's centre moves at
//! most `L = sum_j c_j |b_j - a_j|` per unit of `s` (`c_j`: the reach of the centre from
//! joint `j`'s axis over every configuration, see [`crate::CollisionWorld`]'s motion terms; the
//! radius adds nothing, since a clearance is the centre's distance less the radius). For
//! two spheres of the robot only the joints on the path between their links count (a
//! joint that moves both keeps their distance), and the first joint that moves one and
//! not the other counts for less when its axis is fixed relative to the other's centre:
//! a turn about it changes the distance `D` of the centres at most at `r rho / D` (`r`,
//! `rho` the centres' distances from the axis), and `D` is at least the sum of the radii
//! while the pair is clear, so its term is scaled by `rho` over that sum (at most 1). A
//! base sphere under the first joint, as spherized arms have, is then never approached
//! by that joint: on the UR5's cages, such a pair (2.4 mm apart in every configuration)
//! set the step in 93% of the intervals before. A clearance `d` beyond the margin at `s`
//! proves the sphere clear on `[s - d/L, s + d/L]`. Each distance is lowered by
//! [`crate::rake::ROUNDING`] before it proves anything, to absorb the rounding of f64 arithmetic on
//! metre-scale coordinates (about 1e-15 m per operation, a few dozen operations per
//! distance).
//!

use crate::bodies::Body;
use crate::pairs::{Obstacle, Other, Pair, aggregate, motion_terms};
use loadplan_robot::{FrameLanes, LinkKinematics, PathStep, Robot, nalgebra as na};
use parry3d_f64::math::{Matrix, Pose, Vector};
use std::collections::HashSet;

/// A robot sphere: in the frame of one of the model's placed links
/// ([`SphereModel::kinematics`]), and its link for the motion bounds.
#[derive(Clone, Debug)]
pub(crate) struct RobotSphere {
    link: usize,
    pub(crate) frame: usize,
    pub(crate) centre: Vector,
    pub(crate) radius: f64,
}

/// A rigid transform as a rotation matrix and a translation: applied to a point with
/// nine products, where a quaternion takes about thrice as many.
#[derive(Clone, Copy, Debug)]
struct Frame {
    rotation: Matrix,
    translation: Vector,
}

impl Frame {
    fn new(pose: Pose) -> Frame {
        Frame {
            rotation: Matrix::from_quat(pose.rotation),
            translation: pose.translation,
        }
    }

    fn apply(&self, p: Vector) -> Vector {
        self.rotation * p + self.translation
    }
}

/// An obstacle's shape as measured from a sphere's centre.
#[derive(Clone, Debug)]
enum Target {
    /// A box: the world-to-box transform and its half extents.
    Cuboid { from_world: Frame, half: Vector },
    /// A sphere.
    Ball { centre: Vector, radius: f64 },
    /// A capsule: its axis segment and radius.
    Capsule { a: Vector, b: Vector, radius: f64 },
    /// A cylinder along its frame's y axis.
    Cylinder {
        from_world: Frame,
        half_height: f64,
        radius: f64,
    },
}

impl Target {
    /// The signed distance from the point `p` to the shape (negative inside).
    fn distance(&self, p: Vector) -> f64 {
        match self {
            Target::Cuboid { from_world, half } => {
                let q = from_world.apply(p).abs() - *half;
                let outside = q.max(Vector::ZERO).length();
                outside + q.max_element().min(0.0)
            }
            Target::Ball { centre, radius } => (p - *centre).length() - radius,
            Target::Capsule { a, b, radius } => {
                let ab = *b - *a;
                let t =
                    ((p - *a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                (p - (*a + ab * t)).length() - radius
            }
            Target::Cylinder {
                from_world,
                half_height,
                radius,
            } => {
                let l = from_world.apply(p);
                let radial = (l.x * l.x + l.z * l.z).sqrt() - radius;
                let axial = l.y.abs() - half_height;
                let outside = (radial.max(0.0).powi(2) + axial.max(0.0).powi(2)).sqrt();
                outside + radial.max(axial).min(0.0)
            }
        }
    }
}

/// What a sphere is checked against.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Against {
    /// Obstacle `k`'s targets.
    Obstacle(usize),
    /// Another robot sphere.
    Sphere(usize),
}

/// One checked sphere pair: robot sphere `a` against `b`, the world pair it belongs to,
/// and how fast the two approach (per active joint, metres per unit of joint travel).
#[derive(Clone, Debug)]
pub(crate) struct Check {
    pub(crate) a: usize,
    pub(crate) b: Against,
    pub(crate) pair: usize,
    pub(crate) motion: Vec<(usize, f64)>,
}

/// A checked pair of the world as a group of sphere pairs: the pair of its members'
/// bounding spheres (one sphere that holds all of a body's), and its sphere pairs,
/// `checks` of the model. Where the bounding spheres prove a whole interval, none of the
/// group's sphere pairs is measured there.
#[derive(Clone, Debug)]
pub(crate) struct Group {
    pub(crate) bounds: Check,
    pub(crate) checks: std::ops::Range<u32>,
}

/// A world's robot as spheres, its obstacles as measured from them, and the sphere pairs
/// its checked pairs become: built with the world.
#[derive(Clone, Debug)]
pub struct SphereModel {
    /// The links that carry spheres, placed in the world in lanes.
    pub(crate) kinematics: LinkKinematics,
    /// The bodies' spheres, then one bounding sphere per body.
    pub(crate) spheres: Vec<RobotSphere>,
    targets: Vec<Vec<Target>>,
    /// Per obstacle, its dilation (subtracted from every distance to it).
    dilations: Vec<f64>,
    pub(crate) checks: Vec<Check>,
    /// One per checked pair of the world, in its order.
    pub(crate) groups: Vec<Group>,
    exact: bool,
    /// How many bodies (and bounding spheres at the end of `spheres`).
    bodies: usize,
}

/// The motion terms of a sphere's centre (see [`motion_terms`]): per joint (index into
/// [`Robot::joints`]), the most the centre moves per unit of that joint's travel. A
/// sphere's clearance is its centre's distance less its radius, so it changes no faster
/// than the centre moves: the radius adds nothing (a centre on a joint's axis has no
/// term for it).
fn sphere_terms(robot: &Robot, s: &RobotSphere) -> Vec<(usize, f64)> {
    motion_terms(
        robot,
        s.link,
        &(
            vec![na::Point3::new(s.centre.x, s.centre.y, s.centre.z)],
            0.0,
        ),
    )
}

/// For two robot spheres `a` and `b`: `a`'s motion terms as they bear on the distance
/// between the two. Where nothing moves `b` relative to the first joint that moves `a` and
/// not `b` (a revolute joint whose axis is fixed relative to `b`'s centre), that joint
/// changes the distance `D` between the centres at most at `r_a rho_b / D` per unit of
/// its travel: `r_a` the distance of `a`'s centre from the axis (at most its term),
/// `rho_b` that of `b`'s (a constant), since a turn about the axis changes `D` by the
/// axial component of `(p_a - o) x (p_b - o)` over `D`. While the pair is clear, `D` is at
/// least the sum of the radii, so the term is scaled by `rho_b` over that sum (at most
/// 1): a centre on the axis of the joint, such as a base sphere under the first joint,
/// is never approached by it.
fn facing_terms<'m>(
    kinematics: &'m LinkKinematics,
    spheres: &'m [RobotSphere],
    terms: &'m [Vec<(usize, f64)>],
) -> impl Fn(usize, usize) -> Vec<(usize, f64)> + 'm {
    // The movable joints' z frames and the spheres' centres at the zero configuration,
    // and each sphere's path of movable joints.
    let zero = vec![0.0; kinematics.dof()];
    let mut steps = Vec::new();
    let mut frames = vec![FrameLanes::identity(); kinematics.link_count()];
    kinematics.place([&zero, &zero, &zero, &zero], &mut steps, &mut frames);
    let paths: Vec<Vec<PathStep>> = spheres.iter().map(|s| kinematics.path(s.frame)).collect();
    move |a, b| {
        let (pa, pb) = (&paths[a], &paths[b]);
        let shared = |p: &PathStep, other: &[PathStep]| other.iter().any(|q| q.step == p.step);
        let mut out = terms[a].clone();
        let b_moves = pb.iter().any(|p| p.driven && !shared(p, pa));
        let first = pa.iter().find(|p| p.driven && !shared(p, pb));
        let radii = spheres[a].radius + spheres[b].radius;
        if let Some(first) = first.filter(|f| !b_moves && !f.prismatic && radii > 0.0) {
            let (rotation, origin) = steps[first.step].lane(0);
            let (to_world, offset) = frames[spheres[b].frame].lane(0);
            let c = spheres[b].centre;
            let centre = to_world * na::Vector3::new(c.x, c.y, c.z) + offset;
            let rho = (centre - origin).cross(&rotation.column(2)).norm();
            let factor = (rho / radii).min(1.0);
            for t in out.iter_mut().filter(|t| t.0 == first.joint) {
                t.1 *= factor;
            }
        }
        out
    }
}

/// How fast two robot spheres with motion terms `a` and `b` approach each other, per
/// active joint: the joints on the path between their links (a joint that moves both
/// moves them as one).
fn relative(robot: &Robot, a: &[(usize, f64)], b: &[(usize, f64)]) -> Vec<(usize, f64)> {
    let shared: HashSet<usize> = a
        .iter()
        .map(|t| t.0)
        .filter(|j| b.iter().any(|u| u.0 == *j))
        .collect();
    aggregate(
        robot,
        a.iter()
            .chain(b)
            .copied()
            .filter(|t| !shared.contains(&t.0)),
    )
}

/// One sphere (in the same frame) that holds `spheres`.
fn bounding(spheres: &[RobotSphere]) -> RobotSphere {
    let centre = spheres.iter().map(|s| s.centre).sum::<Vector>() / spheres.len() as f64;
    let radius = spheres
        .iter()
        .map(|s| (s.centre - centre).length() + s.radius)
        .fold(0.0, f64::max);
    RobotSphere {
        centre,
        radius,
        ..spheres[0].clone()
    }
}

/// A body's spheres, in its link's frame, and whether they are its geometry.
fn body_spheres(body: &Body, frame: usize) -> (Vec<RobotSphere>, bool) {
    let sphere = |centre, radius| RobotSphere {
        link: body.link,
        frame,
        centre,
        radius,
    };
    let balls: Option<Vec<RobotSphere>> = body
        .shapes
        .iter()
        .map(|s| {
            s.shape
                .as_ball()
                .map(|ball| sphere(s.pose.translation, ball.radius + s.dilation))
        })
        .collect();
    match balls {
        Some(balls) if !balls.is_empty() => (balls, true),
        _ => {
            let p = &body.spheres;
            let proxies = (0..p.count).map(|i| {
                sphere(
                    Vector::new(p.centres[0][i], p.centres[1][i], p.centres[2][i]),
                    p.radii[i],
                )
            });
            (proxies.collect(), false)
        }
    }
}

/// An obstacle's targets and dilation, and whether they are its shapes (otherwise its
/// box, which holds them).
fn obstacle_targets(o: &Obstacle) -> (Vec<Target>, f64, bool) {
    let mut list = Vec::new();
    let mut dilation: f64 = 0.0;
    for s in &o.shapes {
        dilation = dilation.max(s.dilation);
        let target = if let Some(c) = s.shape.as_cuboid() {
            Target::Cuboid {
                from_world: Frame::new(s.pose.inverse()),
                half: c.half_extents,
            }
        } else if let Some(b) = s.shape.as_ball() {
            Target::Ball {
                centre: s.pose.translation,
                radius: b.radius,
            }
        } else if let Some(c) = s.shape.as_capsule() {
            Target::Capsule {
                a: s.pose.transform_point(c.segment.a),
                b: s.pose.transform_point(c.segment.b),
                radius: c.radius,
            }
        } else if let Some(c) = s.shape.as_cylinder() {
            Target::Cylinder {
                from_world: Frame::new(s.pose.inverse()),
                half_height: c.half_height,
                radius: c.radius,
            }
        } else {
            list.clear();
            break;
        };
        list.push(target);
    }
    if !list.is_empty() {
        return (list, dilation, true);
    }
    // The obstacle's box (which holds its dilated shapes): a lower bound.
    let [lo, hi] = o.frame_box;
    let to_frame = o.frame_from_world.unwrap_or(Pose::IDENTITY);
    let centre = 0.5 * (lo + hi);
    let cuboid = Target::Cuboid {
        from_world: Frame::new(Pose::from_translation(-centre) * to_frame),
        half: 0.5 * (hi - lo),
    };
    (vec![cuboid], 0.0, false)
}

impl SphereModel {
    /// The spheres of a world's bodies (the robot's root at `robot_pose` in the world)
    /// and the sphere pairs of its checked pairs.
    pub(crate) fn new(
        robot: &Robot,
        robot_pose: &loadplan_robot::Isometry,
        bodies: &[Body],
        obstacles: &[Obstacle],
        pairs: &[Pair],
    ) -> SphereModel {
        let mut exact = true;
        // The links placed: one frame per body link.
        let mut links: Vec<usize> = bodies.iter().map(|b| b.link).collect();
        links.sort_unstable();
        links.dedup();
        // Per body, the range of its spheres.
        let mut spheres = Vec::new();
        let mut ranges = Vec::new();
        for body in bodies {
            let frame = links
                .binary_search(&body.link)
                .expect("a body's link is placed");
            let (list, geometry) = body_spheres(body, frame);
            exact &= geometry;
            ranges.push(spheres.len()..spheres.len() + list.len());
            spheres.extend(list);
        }
        let bounds: Vec<usize> = ranges
            .iter()
            .map(|r| {
                spheres.push(bounding(&spheres[r.clone()]));
                spheres.len() - 1
            })
            .collect();
        let (mut targets, mut dilations) = (Vec::new(), Vec::new());
        for o in obstacles {
            let (list, dilation, measured) = obstacle_targets(o);
            exact &= measured;
            targets.push(list);
            dilations.push(dilation);
        }
        let terms: Vec<Vec<(usize, f64)>> =
            spheres.iter().map(|s| sphere_terms(robot, s)).collect();
        let kinematics = robot.link_kinematics(robot_pose, &links);
        let (mut checks, mut groups) = (Vec::new(), Vec::new());
        {
            let facing = facing_terms(&kinematics, &spheres, &terms);
            let check = |a: usize, b: Other, pair: usize, map: &dyn Fn(usize) -> usize| match b {
                Other::Obstacle(k) => Check {
                    a,
                    b: Against::Obstacle(k),
                    pair,
                    motion: aggregate(robot, terms[a].iter().copied()),
                },
                Other::Body(j) => {
                    let b = map(j);
                    Check {
                        a,
                        b: Against::Sphere(b),
                        pair,
                        motion: relative(robot, &facing(a, b), &facing(b, a)),
                    }
                }
            };
            for (pair, p) in pairs.iter().enumerate() {
                let first = checks.len() as u32;
                for a in ranges[p.a].clone() {
                    match p.b {
                        Other::Obstacle(_) => checks.push(check(a, p.b, pair, &|_| 0)),
                        Other::Body(j) => {
                            for b in ranges[j].clone() {
                                checks.push(check(a, p.b, pair, &|_| b));
                            }
                        }
                    }
                }
                groups.push(Group {
                    bounds: check(bounds[p.a], p.b, pair, &|j| bounds[j]),
                    checks: first..checks.len() as u32,
                });
            }
        }
        SphereModel {
            kinematics,
            spheres,
            targets,
            dilations,
            checks,
            groups,
            exact,
            bodies: bodies.len(),
        }
    }

    /// True when the spheres are the robot's geometry and every obstacle is measured
    /// exactly: a `Blocked` answer is then final.
    pub fn exact(&self) -> bool {
        self.exact
    }

    /// How many spheres stand for the robot's bodies.
    pub fn sphere_count(&self) -> usize {
        self.spheres.len() - self.bodies
    }

    /// The signed distance from the point `p` to obstacle `k` (its dilation taken off).
    pub(crate) fn obstacle_distance(&self, k: usize, p: Vector) -> f64 {
        self.targets[k]
            .iter()
            .map(|t| t.distance(p))
            .fold(f64::INFINITY, f64::min)
            - self.dilations[k]
    }
}

/// The rake's storage ([`crate::rake`]), kept in a [`crate::WorldWorkspace`]: the lanes of the configurations
/// placed last (one batch), each with the batch it was computed for.
#[derive(Clone, Debug, Default)]
pub(crate) struct RakeLanes {
    /// Counts the batches placed.
    pub(crate) batch: u64,
    /// The kinematics' workspace, and each placed link's frame in the world.
    pub(crate) steps: Vec<FrameLanes>,
    pub(crate) frames: Vec<FrameLanes>,
    /// Each sphere's centre in the world, per lane.
    pub(crate) centres: Vec<(u64, [Vector; FrameLanes::LANES])>,
    /// Each entry's approach rate along the edge (NaN until needed).
    pub(crate) rates: Vec<f64>,
    /// Sphere pairs to measure at one interval.
    pub(crate) pending: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};

    /// A three-joint arm of spheres: on the first joint's axis (base, turret) and off it
    /// (the turret's second sphere, off the second joint's axis too), on the second
    /// joint's axis (upper) and off it, so that every kind of motion term and facing
    /// factor (0, between 0 and 1, 1) is in play.
    const FACING_ARM: &str = r#"<robot name="facing">
  <link name="base"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.12"/></geometry></collision></link>
  <link name="turret">
    <collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.08"/></geometry></collision>
    <collision><origin xyz="0.07 0.1 0.32"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0.35 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.45 0.05 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="turret"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
  <joint name="j2" type="revolute"><parent link="turret"/><child link="upper"/><origin xyz="0 0.1 0.4"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
  <joint name="j3" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.45 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
</robot>"#;

    /// Every sphere pair's rate bounds how fast its clearance changes along random edges
    /// (finite differences at 400 steps an edge, where the pair is clear): the centres'
    /// motion terms and the facing factors are upper bounds, and some step comes within
    /// 10% of its rate. The test fails when the facing factor is dropped (taken as 0).
    #[test]
    fn sphere_pair_rates_bound_how_fast_their_clearances_change() {
        use crate::CollisionWorld;
        use crate::scene::Scene;
        let dir = loadplan_testkit::TempDir::new("rake-rates");
        let robot = Robot::load(
            &dir.write("facing.urdf", FACING_ARM),
            &loadplan_robot::LoadOptions::default(),
        )
        .unwrap();
        let scene = Scene::load(&dir.write("empty.toml", "margin = 0.0\n")).unwrap();
        let world = CollisionWorld::new(&robot, &scene, &[], None).unwrap();
        let model = world.sphere_model();
        let self_checks: Vec<&Check> = model
            .checks
            .iter()
            .filter(|c| matches!(c.b, Against::Sphere(_)))
            .collect();
        assert!(self_checks.len() >= 4, "{} self pairs", self_checks.len());
        let mut steps = Vec::new();
        let mut frames = vec![FrameLanes::identity(); model.kinematics.link_count()];
        let mut centre = |q: &[f64], s: usize| -> Vector {
            model
                .kinematics
                .place([q, q, q, q], &mut steps, &mut frames);
            let c = model.spheres[s].centre;
            let [x, y, z] = frames[model.spheres[s].frame]
                .apply(&[c.x, c.y, c.z])
                .map(|v| v.to_array()[0]);
            Vector::new(x, y, z)
        };
        let mut rng = loadplan_testkit::TestRng::new(23);
        let (mut tight, mut compared) = (0.0_f64, 0);
        for _ in 0..300 {
            let a: Vec<f64> = (0..3).map(|_| rng.range(-3.0, 3.0)).collect();
            let b: Vec<f64> = (0..3).map(|_| rng.range(-3.0, 3.0)).collect();
            let delta: Vec<f64> = a.iter().zip(&b).map(|(x, y)| y - x).collect();
            for c in &self_checks {
                let Against::Sphere(other) = c.b else {
                    continue;
                };
                let rate: f64 = c.motion.iter().map(|&(j, k)| k * delta[j].abs()).sum();
                let radii = model.spheres[c.a].radius + model.spheres[other].radius;
                let mut previous: Option<f64> = None;
                for k in 0..=400 {
                    let s = k as f64 / 400.0;
                    let q: Vec<f64> = a.iter().zip(&delta).map(|(x, d)| x + s * d).collect();
                    let gap = (centre(&q, c.a) - centre(&q, other)).length() - radii;
                    if let Some(before) = previous.filter(|&p| p >= 0.0 && gap >= 0.0) {
                        let change = (gap - before).abs() * 400.0;
                        assert!(
                            change <= rate * (1.0 + 1e-9) + 1e-9,
                            "pair {} / {other}: clearance changes at {change} per unit, rate {rate}",
                            c.a
                        );
                        if rate > 0.0 {
                            tight = tight.max(change / rate);
                        }
                        compared += 1;
                    }
                    previous = Some(gap);
                }
            }
        }
        assert!(compared > 100_000, "{compared} steps compared");
        // The bounds are not loose everywhere: some step comes within 10% of its rate.
        assert!(tight > 0.9, "the closest step reaches {tight} of its rate");
    }

    /// Each closed-form distance equals parry's point projection (signed: negative
    /// inside), from points all around and inside a slanted shape of each kind.
    #[test]
    fn target_distances_equal_parrys_point_projections() {
        let pose = Pose::from_parts(
            Vector::new(0.3, -0.2, 0.5),
            parry3d_f64::math::Rotation::from_scaled_axis(Vector::new(0.4, -0.7, 0.2)),
        );
        let capsule = Capsule::new(
            Vector::new(0.0, -0.2, 0.0),
            Vector::new(0.1, 0.3, 0.0),
            0.07,
        );
        let shapes: Vec<(Box<dyn Shape>, Target)> = vec![
            (
                Box::new(Cuboid::new(Vector::new(0.2, 0.05, 0.3))),
                Target::Cuboid {
                    from_world: Frame::new(pose.inverse()),
                    half: Vector::new(0.2, 0.05, 0.3),
                },
            ),
            (
                Box::new(Ball::new(0.15)),
                Target::Ball {
                    centre: pose.translation,
                    radius: 0.15,
                },
            ),
            (
                Box::new(capsule),
                Target::Capsule {
                    a: pose.transform_point(capsule.segment.a),
                    b: pose.transform_point(capsule.segment.b),
                    radius: 0.07,
                },
            ),
            (
                Box::new(Cylinder::new(0.25, 0.1)),
                Target::Cylinder {
                    from_world: Frame::new(pose.inverse()),
                    half_height: 0.25,
                    radius: 0.1,
                },
            ),
        ];
        let mut rng = loadplan_testkit::TestRng::new(17);
        for (shape, target) in &shapes {
            let (mut inside, mut outside) = (0, 0);
            for _ in 0..2000 {
                let p = pose.translation
                    + Vector::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5) * 0.9;
                let projection = shape.project_point(&pose, p, false);
                let gap = (p - projection.point).length();
                let expected = if projection.is_inside { -gap } else { gap };
                let d = target.distance(p);
                assert!(
                    (d - expected).abs() < 1e-12,
                    "{target:?} at {p}: {d} vs {expected}"
                );
                if projection.is_inside {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
            assert!(
                inside > 20 && outside > 20,
                "{target:?}: {inside} / {outside}"
            );
        }
    }
}
