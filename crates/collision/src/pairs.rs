//! The pairs a collision world checks, and how fast each pair's distance can change:
//! the obstacles with their boxes, each pair not allowed, and the motion terms of a body
//! (per movable joint above it, the largest distance of the body from that joint's axis,
//! metres per radian; 1 per metre for a prismatic joint) and of a pair (the terms of the
//! joints that move one member and not the other).

use crate::allowed::{AllowedMap, key};
use crate::bodies::{Body, Placed, placed};
use loadplan_robot::{Isometry, JointKind, Robot, nalgebra as na};
use parry3d_f64::math::{Pose, Vector};

/// A fixed obstacle, placed in the world.
#[derive(Clone)]
pub(crate) struct Obstacle {
    pub name: String,
    pub shapes: Vec<Placed>,
    /// A world-axes box that holds the (dilated) obstacle.
    pub aabb: [Vector; 2],
    /// The tighter of that box and one in the frame of the obstacle's first shape
    /// (`frame_from_world`, `None` for the world's axes), by volume: for the proxy
    /// spheres' bound.
    pub frame_from_world: Option<Pose>,
    pub frame_box: [Vector; 2],
}

/// The second member of a checked pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Other {
    Obstacle(usize),
    Body(usize),
}

/// A checked pair, with the bound on how fast its members approach each other: over any
/// interval, no point of one moves relative to the other by more than
/// `sum(coefficient * travel of active joint)`.
#[derive(Clone, Debug)]
pub(crate) struct Pair {
    pub a: usize,
    pub b: Other,
    pub motion: Vec<(usize, f64)>,
}

/// The largest distance from the line through `origin` along `axis` to the covering
/// points (plus their radius).
fn max_distance_to_axis(
    points: &[na::Point3<f64>],
    radius: f64,
    origin: &na::Point3<f64>,
    axis: &na::Vector3<f64>,
) -> f64 {
    points
        .iter()
        .map(|p| {
            let d = p - origin;
            (d - axis * d.dot(axis)).norm()
        })
        .fold(0.0, f64::max)
        + radius
}

/// An obstacle with its boxes: in the world frame, and in its first shape's frame where
/// that box is smaller.
pub(crate) fn obstacle(o: &crate::scene::Object) -> Obstacle {
    let shapes: Vec<Placed> = o.geometry.iter().map(placed).collect();
    let mut lo = Vector::splat(f64::INFINITY);
    let mut hi = Vector::splat(f64::NEG_INFINITY);
    for s in &shapes {
        // The box holds the dilated shape, so box distances stay lower bounds.
        let aabb = s.shape.compute_aabb(&s.pose);
        lo = lo.min(aabb.mins - Vector::splat(s.dilation));
        hi = hi.max(aabb.maxs + Vector::splat(s.dilation));
    }
    // The box in the first shape's frame: a slanted plate's is thin where its
    // world box is not.
    let frame_from_world = shapes.first().map_or(Pose::IDENTITY, |s| s.pose.inverse());
    let (mut flo, mut fhi) = (
        Vector::splat(f64::INFINITY),
        Vector::splat(f64::NEG_INFINITY),
    );
    for s in &shapes {
        let aabb = s.shape.compute_aabb(&(frame_from_world * s.pose));
        flo = flo.min(aabb.mins - Vector::splat(s.dilation));
        fhi = fhi.max(aabb.maxs + Vector::splat(s.dilation));
    }
    let volume = |[lo, hi]: [Vector; 2]| (hi - lo).element_product();
    let (frame_from_world, frame_box) = if volume([flo, fhi]) < volume([lo, hi]) {
        (Some(frame_from_world), [flo, fhi])
    } else {
        (None, [lo, hi])
    };
    Obstacle {
        name: o.name.clone(),
        shapes,
        aabb: [lo, hi],
        frame_from_world,
        frame_box,
    }
}

/// Every pair that is not allowed, with the bound on how fast its distance changes: each
/// body against each obstacle, and body against body with the joints that move both left
/// out.
pub(crate) fn checked_pairs(
    robot: &Robot,
    bodies: &[Body],
    obstacles: &[Obstacle],
    allowed: &AllowedMap,
) -> Vec<Pair> {
    let terms: Vec<Vec<(usize, f64)>> = bodies
        .iter()
        .map(|b| motion_terms(robot, b.link, &b.covering))
        .collect();
    let mut pairs = Vec::new();
    for (i, bi) in bodies.iter().enumerate() {
        let motion = aggregate(robot, terms[i].iter().copied());
        for (k, o) in obstacles.iter().enumerate() {
            if !allowed.contains_key(&key(&bi.name, &o.name)) {
                pairs.push(Pair {
                    a: i,
                    b: Other::Obstacle(k),
                    motion: motion.clone(),
                });
            }
        }
        for (j, bj) in bodies.iter().enumerate().skip(i + 1) {
            if !allowed.contains_key(&key(&bi.name, &bj.name)) {
                pairs.push(Pair {
                    a: i,
                    b: Other::Body(j),
                    motion: relative(robot, &terms[i], &terms[j]),
                });
            }
        }
    }
    pairs
}

/// How fast two members of the robot with motion terms `a` and `b` (by joint, as
/// [`motion_terms`] gives them) approach each other, per active joint: the joints on the
/// path between their links (a joint that moves both moves them as one).
pub(crate) fn relative(robot: &Robot, a: &[(usize, f64)], b: &[(usize, f64)]) -> Vec<(usize, f64)> {
    let shared = |j: usize| a.iter().any(|t| t.0 == j) && b.iter().any(|t| t.0 == j);
    aggregate(robot, a.iter().chain(b).copied().filter(|t| !shared(t.0)))
}

/// For a body, each movable joint between the root and its link with the largest
/// distance (metres) from that joint's axis to any point of the body, over every
/// configuration of the joints further down (for a prismatic joint: 1, its travel moves
/// every point by as much). Joint indices into [`Robot::joints`].
pub(crate) fn motion_terms(
    robot: &Robot,
    link: usize,
    covering: &(Vec<na::Point3<f64>>, f64),
) -> Vec<(usize, f64)> {
    let path = robot.joints_to_link(link);
    let (points, radius) = covering;
    let joints = robot.joints();
    let mut terms = Vec::new();
    for (n, &j) in path.iter().enumerate() {
        let joint = &joints[j];
        if !joint.kind.is_movable() {
            continue;
        }
        if joint.kind == JointKind::Prismatic {
            terms.push((j, 1.0));
            continue;
        }
        // Walk down from joint j's child frame, composing fixed joints exactly, until the
        // next movable joint; from there on, bound distances by the triangle inequality.
        let axis = joint.axis.into_inner();
        let mut to_child = Isometry::identity(); // T_(child of j)_(current link)
        let mut reach = 0.0; // bound on |p - o| beyond the first moving joint
        let mut anchor: Option<na::Point3<f64>> = None; // first moving joint's origin, in j's child frame
        for &k in &path[n + 1..] {
            let next = &joints[k];
            match anchor {
                None => {
                    if next.kind.is_movable() {
                        anchor = Some(to_child * na::Point3::from(next.origin.translation.vector));
                        reach += prismatic_reach(next);
                    } else {
                        to_child *= next.origin;
                    }
                }
                Some(_) => {
                    reach += next.origin.translation.vector.norm() + prismatic_reach(next);
                }
            }
        }
        let r = match anchor {
            None => {
                let in_child: Vec<na::Point3<f64>> = points.iter().map(|p| to_child * p).collect();
                max_distance_to_axis(&in_child, *radius, &na::Point3::origin(), &axis)
            }
            Some(o) => {
                let to_axis = {
                    let d = o.coords;
                    (d - axis * d.dot(&axis)).norm()
                };
                let farthest = points.iter().map(|p| p.coords.norm()).fold(0.0, f64::max) + radius;
                to_axis + reach + farthest
            }
        };
        terms.push((j, r));
    }
    terms
}

/// The bound on how far a point fixed in link `link` (at `point`, link frame) can move as
/// the joints move: over any interval it moves by at most `sum c * travel` of the active
/// joints `(index in joint-vector order, c)` returned (metres per unit of joint travel;
/// the same bound the certified check uses for bodies).
pub fn point_motion_terms(robot: &Robot, link: usize, point: na::Point3<f64>) -> Vec<(usize, f64)> {
    aggregate(
        robot,
        motion_terms(robot, link, &(vec![point], 0.0)).into_iter(),
    )
}

fn prismatic_reach(joint: &loadplan_robot::Joint) -> f64 {
    if joint.kind == JointKind::Prismatic {
        joint.limits.lower.abs().max(joint.limits.upper.abs())
    } else {
        0.0
    }
}

/// Motion terms by joint, summed per active joint (a mimic joint counts with its
/// multiplier toward the joint it follows; held joints do not move).
pub(crate) fn aggregate(
    robot: &Robot,
    terms: impl Iterator<Item = (usize, f64)>,
) -> Vec<(usize, f64)> {
    let active = &robot.chain().active;
    let mut by_active: Vec<Option<f64>> = vec![None; active.len()];
    for (j, c) in terms {
        let mut joint = j;
        let mut factor = 1.0;
        while let Some(m) = &robot.joints()[joint].mimic {
            factor *= m.multiplier.abs();
            joint = m.joint;
        }
        if let Some(a) = active.iter().position(|&a| a == joint) {
            *by_active[a].get_or_insert(0.0) += factor * c;
        }
    }
    by_active
        .into_iter()
        .enumerate()
        .filter_map(|(a, sum)| Some((a, sum?)))
        .collect()
}
