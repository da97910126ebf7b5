//! The search's edge check on spheres: each robot body as spheres that hold it, each
//! sphere proven clear over the part of a straight joint-space edge its own clearance
//! and speed allow.
//!
//! **Spheres.** A body whose collision geometry is all spheres (a URDF's sphere model,
//! such as VAMP's `ur5_spherized.urdf`) is those spheres, as they are; any other body is
//! its proxy spheres ([`crate::proxy`]), which hold it. Obstacles are measured exactly
//! where they are boxes, spheres, capsules or cylinders (signed distances in closed
//! form), and by their bounding box (which holds them, so the distance to it is a lower
//! bound) otherwise.
//!
//! **Bounds.** Along `q(s) = a + s (b - a)`, `s` in `[0, 1]`, a sphere's centre moves at
//! most `L = sum_j c_j |b_j - a_j|` per unit of `s` (`c_j`: the reach of the sphere from
//! joint `j`'s axis over every configuration, the same bound the body checks use, see
//! [`CollisionWorld`]'s motion terms; for two spheres of the robot, the joints on the path
//! between their links only). A clearance `d` beyond the margin at `s` proves the sphere
//! clear on `[s - d/L, s + d/L]`. Each distance is lowered by [`ROUNDING`] before it proves
//! anything, to absorb the rounding of f64 arithmetic on metre-scale coordinates (about
//! 1e-15 m per operation, a few dozen operations per distance).
//!
//! **Order.** Intervals are taken breadth first from the whole edge: the middle first,
//! then what is left on either side, so the edge is checked coarse to fine and a blocked
//! edge is found early. Each checked pair of the world is first a group: one sphere that
//! holds all of a body's against the obstacle (or the other body's such sphere), proven
//! by the same bound; only where that does not prove the whole interval are its sphere
//! pairs measured. At each configuration only what is still open on that interval is
//! measured; what its clearance proves over the whole interval is closed for all of it,
//! and each side left open keeps only what its own clearance does not prove over that
//! whole side. Free space needs a handful of configurations per edge; only the part near
//! contact gets dense (the UR5's cages: about 18 configurations an edge, 10 groups and
//! 35 sphere pairs measured at each).
//!
//! **Answers.** `Clear` is proven for the spheres, so for the bodies they hold.
//! `Blocked` is final only where the spheres are the geometry and every obstacle was
//! measured exactly ([`SphereModel::exact`]); elsewhere [`CollisionWorld::edge_clear`]
//! asks the exact segment check ([`CollisionWorld::segment_clear`]) before it says so.

use crate::bodies::Body;
use crate::segment::{SegmentOptions, SegmentResult};
use crate::world::{
    CollisionWorld, Obstacle, Other, Pair, WorldWorkspace, aggregate, motion_terms,
};
use loadplan_robot::{Robot, nalgebra as na};
use parry3d_f64::math::{Matrix, Pose, Vector};
use std::collections::HashSet;

/// Metres taken off every sphere distance before it proves an interval: covers the
/// rounding of the f64 arithmetic behind it.
pub const ROUNDING: f64 = 1e-9;

/// A sphere of a robot body, in its link's frame.
#[derive(Clone, Debug)]
struct RobotSphere {
    link: usize,
    centre: Vector,
    radius: f64,
}

/// A rigid transform as a rotation matrix and a translation: applied to a point with
/// nine products, where a quaternion takes about thrice as many.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    rotation: Matrix,
    translation: Vector,
}

impl Frame {
    pub(crate) const IDENTITY: Frame = Frame {
        rotation: Matrix::IDENTITY,
        translation: Vector::ZERO,
    };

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
enum Against {
    /// Obstacle `k`'s targets.
    Obstacle(usize),
    /// Another robot sphere.
    Sphere(usize),
}

/// One checked sphere pair: robot sphere `a` against `b`, the world pair it belongs to,
/// and how fast the two approach (per active joint, metres per unit of joint travel).
#[derive(Clone, Debug)]
struct Check {
    a: usize,
    b: Against,
    pair: usize,
    motion: Vec<(usize, f64)>,
}

/// A checked pair of the world as a group of sphere pairs: the bounding spheres of its
/// members (one sphere that holds all of a body's), and its sphere pairs, `checks` of
/// the model. Where the bounding spheres prove a whole interval, none of the group's
/// sphere pairs is measured there.
#[derive(Clone, Debug)]
struct Group {
    a: RobotSphere,
    b: GroupOther,
    motion: Vec<(usize, f64)>,
    checks: std::ops::Range<u32>,
}

/// What a group's first bounding sphere is checked against.
#[derive(Clone, Debug)]
enum GroupOther {
    /// Obstacle `k`.
    Obstacle(usize),
    /// The other body's bounding sphere.
    Sphere(RobotSphere),
}

/// A world's robot as spheres, its obstacles as measured from them, and the sphere pairs
/// its checked pairs become: built with the world.
#[derive(Clone, Debug)]
pub struct SphereModel {
    spheres: Vec<RobotSphere>,
    targets: Vec<Vec<Target>>,
    /// Per obstacle, its dilation (subtracted from every distance to it).
    dilations: Vec<f64>,
    checks: Vec<Check>,
    /// One per checked pair of the world, in its order.
    groups: Vec<Group>,
    exact: bool,
}

/// The motion terms of a sphere (see [`motion_terms`]): per joint (index into
/// [`Robot::joints`]), the most its points move per unit of that joint's travel.
fn sphere_terms(robot: &Robot, s: &RobotSphere) -> Vec<(usize, f64)> {
    motion_terms(
        robot,
        s.link,
        &(
            vec![na::Point3::new(s.centre.x, s.centre.y, s.centre.z)],
            s.radius,
        ),
    )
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

/// One sphere (in the link frame) that holds `spheres`.
fn bounding(spheres: &[RobotSphere]) -> RobotSphere {
    let centre = spheres.iter().map(|s| s.centre).sum::<Vector>() / spheres.len() as f64;
    let radius = spheres
        .iter()
        .map(|s| (s.centre - centre).length() + s.radius)
        .fold(0.0, f64::max);
    RobotSphere {
        link: spheres[0].link,
        centre,
        radius,
    }
}

impl SphereModel {
    /// The spheres of a world's bodies and the sphere pairs of its checked pairs.
    pub(crate) fn new(
        robot: &Robot,
        bodies: &[Body],
        obstacles: &[Obstacle],
        pairs: &[Pair],
    ) -> SphereModel {
        let mut exact = true;
        // Per body, the range of its spheres.
        let mut spheres = Vec::new();
        let mut ranges = Vec::new();
        for body in bodies {
            let start = spheres.len();
            let balls: Option<Vec<RobotSphere>> = body
                .shapes
                .iter()
                .map(|s| {
                    s.shape.as_ball().map(|ball| RobotSphere {
                        link: body.link,
                        centre: s.pose.translation,
                        radius: ball.radius + s.dilation,
                    })
                })
                .collect();
            match balls {
                Some(balls) if !balls.is_empty() => spheres.extend(balls),
                _ => {
                    exact = false;
                    let p = &body.spheres;
                    spheres.extend((0..p.count).map(|i| RobotSphere {
                        link: body.link,
                        centre: Vector::new(p.centres[0][i], p.centres[1][i], p.centres[2][i]),
                        radius: p.radii[i],
                    }));
                }
            }
            ranges.push(start..spheres.len());
        }
        let mut targets = Vec::new();
        let mut dilations = Vec::new();
        for o in obstacles {
            let mut list = Vec::new();
            let mut dilation: f64 = 0.0;
            let mut whole_box = false;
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
                    whole_box = true;
                    break;
                };
                list.push(target);
            }
            if whole_box || list.is_empty() {
                // The obstacle's box (which holds its dilated shapes): a lower bound.
                exact = false;
                dilation = 0.0;
                let [lo, hi] = o.frame_box;
                let to_frame = o.frame_from_world.unwrap_or(Pose::IDENTITY);
                let centre = 0.5 * (lo + hi);
                list = vec![Target::Cuboid {
                    from_world: Frame::new(Pose::from_translation(-centre) * to_frame),
                    half: 0.5 * (hi - lo),
                }];
            }
            targets.push(list);
            dilations.push(dilation);
        }
        let terms: Vec<Vec<(usize, f64)>> =
            spheres.iter().map(|s| sphere_terms(robot, s)).collect();
        let bounds: Vec<RobotSphere> = ranges
            .iter()
            .map(|r| bounding(&spheres[r.clone()]))
            .collect();
        let bound_terms: Vec<Vec<(usize, f64)>> =
            bounds.iter().map(|s| sphere_terms(robot, s)).collect();
        let mut checks = Vec::new();
        let mut groups = Vec::new();
        for (pair, p) in pairs.iter().enumerate() {
            let first = checks.len() as u32;
            for a in ranges[p.a].clone() {
                match p.b {
                    Other::Obstacle(k) => checks.push(Check {
                        a,
                        b: Against::Obstacle(k),
                        pair,
                        motion: aggregate(robot, terms[a].iter().copied()),
                    }),
                    Other::Body(j) => {
                        for b in ranges[j].clone() {
                            checks.push(Check {
                                a,
                                b: Against::Sphere(b),
                                pair,
                                motion: relative(robot, &terms[a], &terms[b]),
                            });
                        }
                    }
                }
            }
            let (b, motion) = match p.b {
                Other::Obstacle(k) => (
                    GroupOther::Obstacle(k),
                    aggregate(robot, bound_terms[p.a].iter().copied()),
                ),
                Other::Body(j) => (
                    GroupOther::Sphere(bounds[j].clone()),
                    relative(robot, &bound_terms[p.a], &bound_terms[j]),
                ),
            };
            groups.push(Group {
                a: bounds[p.a].clone(),
                b,
                motion,
                checks: first..checks.len() as u32,
            });
        }
        SphereModel {
            spheres,
            targets,
            dilations,
            checks,
            groups,
            exact,
        }
    }

    /// True when the spheres are the robot's geometry and every obstacle is measured
    /// exactly: a `Blocked` answer is then final.
    pub fn exact(&self) -> bool {
        self.exact
    }

    /// The signed distance from the point `p` to obstacle `k` (its dilation taken off).
    fn obstacle_distance(&self, k: usize, p: Vector) -> f64 {
        self.targets[k]
            .iter()
            .map(|t| t.distance(p))
            .fold(f64::INFINITY, f64::min)
            - self.dilations[k]
    }

    /// How many spheres stand for the robot's bodies.
    pub fn sphere_count(&self) -> usize {
        self.spheres.len()
    }
}

impl CollisionWorld<'_> {
    /// The certified check of the straight joint-space edge from `a` to `b` for a search:
    /// on the spheres first (see the [module docs](crate::rake)), then, where they do not
    /// prove it clear and are not the exact geometry, by the exact segment check. Clear
    /// only when every instant is proven clear of the margin.
    pub fn edge_clear(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        match self.rake(a, b, o, ws) {
            SegmentResult::Clear => SegmentResult::Clear,
            other if self.sphere_model().exact() => other,
            _ => self.segment_clear(a, b, o, ws),
        }
    }

    /// The edge check on the spheres alone: `Clear` proven, `Blocked` where a sphere
    /// pair's clearance is within `o.tolerance` of the margin, `Unproven` after
    /// `o.budget` configurations.
    pub fn rake(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        let model = self.sphere_model();
        // Open entries: groups (`id < groups`) and sphere pairs (`groups + check`).
        let groups = model.groups.len();
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let rate = |motion: &[(usize, f64)]| -> f64 {
            motion.iter().map(|&(j, k)| k * delta[j].abs()).sum()
        };
        // The groups' rates now; a sphere pair's when its group first opens (NaN before).
        let mut rates = std::mem::take(&mut ws.rates);
        rates.clear();
        rates.extend(model.groups.iter().map(|g| rate(&g.motion)));
        rates.resize(groups + model.checks.len(), f64::NAN);
        ws.centres.resize(model.spheres.len(), (0, Vector::ZERO));
        ws.link_frames
            .resize(self.robot.links().len(), (0, Frame::IDENTITY));
        let first = (0..groups as u32).collect();
        let mut pending: Vec<u32> = Vec::new();
        let result = self.bisect(
            a,
            b,
            o.budget,
            ws,
            first,
            &mut |ws, half, entries, still| {
                pending.clear();
                for &id in entries {
                    let id = id as usize;
                    if id < groups {
                        let g = &model.groups[id];
                        if self.group_clearance(model, g, ws) < rates[id] * half {
                            for c in g.checks.clone() {
                                let slot = groups + c as usize;
                                if rates[slot].is_nan() {
                                    rates[slot] = rate(&model.checks[c as usize].motion);
                                }
                                pending.push(slot as u32);
                            }
                        }
                    } else {
                        pending.push(id as u32);
                    }
                }
                for &id in &pending {
                    let c = &model.checks[id as usize - groups];
                    let d = self.check_clearance(model, c, ws);
                    if d <= o.tolerance {
                        return Err(c.pair);
                    }
                    let rate = rates[id as usize];
                    if d < rate * half {
                        still.push((id, d / rate));
                    }
                }
                Ok(())
            },
        );
        ws.rates = rates;
        result
    }

    /// A sphere pair's clearance beyond the margin at the configuration in `ws`, less
    /// [`ROUNDING`].
    fn check_clearance(&self, model: &SphereModel, c: &Check, ws: &mut WorldWorkspace) -> f64 {
        let centre = self.sphere_centre(model, c.a, ws);
        let distance = match c.b {
            Against::Obstacle(k) => model.obstacle_distance(k, centre),
            Against::Sphere(s) => {
                (centre - self.sphere_centre(model, s, ws)).length() - model.spheres[s].radius
            }
        };
        distance - model.spheres[c.a].radius - self.margin - ROUNDING
    }

    /// A lower bound on the clearance beyond the margin of every sphere pair of `g`,
    /// from its bounding spheres, less [`ROUNDING`].
    fn group_clearance(&self, model: &SphereModel, g: &Group, ws: &mut WorldWorkspace) -> f64 {
        let place =
            |s: &RobotSphere, ws: &mut WorldWorkspace| self.link_frame(s.link, ws).apply(s.centre);
        let centre = place(&g.a, ws);
        let distance = match &g.b {
            GroupOther::Obstacle(k) => model.obstacle_distance(*k, centre),
            GroupOther::Sphere(b) => (centre - place(b, ws)).length() - b.radius,
        };
        distance - g.a.radius - self.margin - ROUNDING
    }

    /// Robot sphere `s`'s centre in the world at the configuration in `ws` (placed once
    /// per configuration).
    fn sphere_centre(&self, model: &SphereModel, s: usize, ws: &mut WorldWorkspace) -> Vector {
        if ws.centres[s].0 != ws.configuration {
            let sphere = &model.spheres[s];
            let centre = self.link_frame(sphere.link, ws).apply(sphere.centre);
            ws.centres[s] = (ws.configuration, centre);
        }
        ws.centres[s].1
    }

    /// Link `link`'s world pose at the configuration in `ws`, as a [`Frame`] (made once
    /// per configuration).
    fn link_frame(&self, link: usize, ws: &mut WorldWorkspace) -> Frame {
        if ws.link_frames[link].0 != ws.configuration {
            ws.link_frames[link] = (ws.configuration, Frame::new(self.link_pose(link, ws)));
        }
        ws.link_frames[link].1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};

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
