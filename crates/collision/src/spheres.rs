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
use crate::pairs::{Obstacle, Other, Pair, aggregate, motion_terms, relative};
use crate::targets::{PointLanes, Target, obstacle_targets};
use loadplan_robot::{FrameLanes, LinkKinematics, PathStep, Robot, nalgebra as na};
use parry3d_f64::math::Vector;
use wide::f64x4;

/// A robot sphere: in the frame of one of the model's placed links
/// ([`SphereModel::kinematics`]), and its link for the motion bounds.
#[derive(Clone, Debug)]
pub(crate) struct RobotSphere {
    link: usize,
    pub(crate) frame: usize,
    pub(crate) centre: Vector,
    pub(crate) radius: f64,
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
/// and how fast the two approach (per active joint, metres per unit of joint travel):
/// against an obstacle as fast as `a` moves (`None`: [`SphereModel::motions`] of `a`,
/// shared by all its checks), against another sphere by their relative motion terms.
#[derive(Clone, Debug)]
pub(crate) struct Check {
    pub(crate) a: usize,
    pub(crate) b: Against,
    pub(crate) pair: usize,
    pub(crate) relative: Option<Vec<(usize, f64)>>,
}

/// An entry the rake measures: robot sphere `a`'s centre against `b` (obstacle `k`'s
/// targets, or another sphere's centre), `offset` taken off the distance: `a`'s radius
/// and `k`'s dilation or the other sphere's radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub(crate) a: usize,
    pub(crate) b: Against,
    pub(crate) offset: f64,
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
    /// Per sphere, its centre in the frame that carries it
    /// ([`LinkKinematics::in_step`]).
    pub(crate) in_steps: Vec<(Option<usize>, [f64; 3])>,
    /// Every obstacle's targets, obstacle `k`'s at `target_ranges[k]`.
    targets: Vec<Target>,
    target_ranges: Vec<std::ops::Range<usize>>,
    /// The groups' bounding pairs, then `checks`, flat for the rake's measures.
    pub(crate) entries: Vec<Entry>,
    pub(crate) checks: Vec<Check>,
    /// Per sphere, how fast its centre moves (per active joint, metres per unit of joint
    /// travel): the motion of its checks against obstacles.
    pub(crate) motions: Vec<Vec<(usize, f64)>>,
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
        let (mut targets, mut target_ranges, mut dilations) = (Vec::new(), Vec::new(), Vec::new());
        for o in obstacles {
            let (list, dilation, measured) = obstacle_targets(o);
            exact &= measured;
            target_ranges.push(targets.len()..targets.len() + list.len());
            targets.extend(list);
            dilations.push(dilation);
        }
        let terms: Vec<Vec<(usize, f64)>> =
            spheres.iter().map(|s| sphere_terms(robot, s)).collect();
        let kinematics = robot.link_kinematics(robot_pose, &links);
        let motions = terms
            .iter()
            .map(|t| aggregate(robot, t.iter().copied()))
            .collect();
        let (mut checks, mut groups) = (Vec::new(), Vec::new());
        {
            let facing = facing_terms(&kinematics, &spheres, &terms);
            let check = |a: usize, b: Other, pair: usize, map: &dyn Fn(usize) -> usize| match b {
                Other::Obstacle(k) => Check {
                    a,
                    b: Against::Obstacle(k),
                    pair,
                    relative: None,
                },
                Other::Body(j) => {
                    let b = map(j);
                    Check {
                        a,
                        b: Against::Sphere(b),
                        pair,
                        relative: Some(relative(robot, &facing(a, b), &facing(b, a))),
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
        let entries = groups
            .iter()
            .map(|g| &g.bounds)
            .chain(&checks)
            .map(|c| Entry {
                a: c.a,
                b: c.b,
                offset: spheres[c.a].radius
                    + match c.b {
                        Against::Obstacle(k) => dilations[k],
                        Against::Sphere(s) => spheres[s].radius,
                    },
            })
            .collect();
        let in_steps = spheres
            .iter()
            .map(|s| kinematics.in_step(s.frame, &s.centre.to_array()))
            .collect();
        SphereModel {
            kinematics,
            spheres,
            in_steps,
            targets,
            target_ranges,
            entries,
            checks,
            motions,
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

    /// [`SphereModel::obstacle_distance`] at four points at once.
    pub(crate) fn obstacle_distance_lanes(&self, k: usize, p: &PointLanes) -> f64x4 {
        self.targets[self.target_ranges[k].clone()]
            .iter()
            .map(|t| t.distance_lanes(p))
            .fold(f64x4::splat(f64::INFINITY), f64x4::min)
    }

    /// The signed distance from the point `p` to obstacle `k`'s targets (its dilation
    /// not taken off: see [`Entry::offset`]).
    pub(crate) fn obstacle_distance(&self, k: usize, p: Vector) -> f64 {
        self.targets[self.target_ranges[k].clone()]
            .iter()
            .map(|t| t.distance(p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// The rake's storage ([`crate::rake`]), kept in a [`crate::WorldWorkspace`]: the lanes of the configurations
/// placed last (one batch).
#[derive(Clone, Debug, Default)]
pub(crate) struct RakeLanes {
    /// The movable joints' z frames in the world ([`LinkKinematics::place_steps`]).
    pub(crate) steps: Vec<FrameLanes>,
    /// Each sphere's centre in the world: x, y and z, per lane, as of batch `placed`
    /// (placed when first needed: most edges are blocked, or proven by the bodies'
    /// bounding spheres, before most spheres are measured).
    pub(crate) centres: Vec<[[f64; FrameLanes::LANES]; 3]>,
    /// Per sphere, the batch its centre was last placed in (0: none yet).
    pub(crate) placed: Vec<u64>,
    /// How many batches the rake has placed (from 1): the stamp of the centres.
    pub(crate) batch: u64,
    /// Each sphere's speed along the edge (the rate of its checks against obstacles),
    /// NaN until needed.
    pub(crate) sphere_rates: Vec<f64>,
    /// Each entry's approach rate along the edge (NaN until needed).
    pub(crate) rates: Vec<f64>,
    /// The groups in the order each edge measures them: the one that blocked the last
    /// blocked edge first (see [`crate::rake`]).
    pub(crate) order: Vec<u32>,
    /// The entry (a sphere pair's slot) that blocked the last blocked edge.
    pub(crate) last: Option<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;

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
                let rate: f64 = c
                    .relative
                    .as_deref()
                    .unwrap_or(&model.motions[c.a])
                    .iter()
                    .map(|&(j, k)| k * delta[j].abs())
                    .sum();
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
}
