//! The narrow phase: distances and contacts between two placed shapes (without their
//! dilations), by GJK for shapes with support maps, as parry's dispatcher would send them,
//! with warm starts and a hull's support points by climbing.

use crate::bodies::Placed;
use loadplan_robot::climb::Climbing;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;
use std::cell::Cell;

/// What one shape pair's last distance query leaves for the next (see [`gjk_distance`]):
/// the direction it ended with (world frame), its final simplex (each point's two
/// shape points, each in its own shape's frame: points of the shapes wherever they are
/// placed next) and, for each hull, the vertex its last support point was.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Warm {
    direction: Option<Vector>,
    simplex: [[Vector; 2]; 4],
    simplex_points: usize,
    vertices: [Option<u32>; 2],
}

/// A hull's climbing support map that starts each climb where the last one ended
/// (successive GJK directions are near, so the climb is short).
struct Hinted<'a> {
    climbing: &'a Climbing,
    last: Cell<Option<u32>>,
}

impl SupportMap for Hinted<'_> {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let (point, vertex) = self.climbing.support_from(dir, self.last.get());
        self.last.set(Some(vertex));
        point
    }
}

/// A placed shape's support map: for a hull, the climbing one, starting from `last`.
enum Support<'a> {
    Hull(Hinted<'a>),
    Other(&'a dyn SupportMap),
}

impl<'a> Support<'a> {
    fn of(p: &'a Placed, last: Option<u32>) -> Option<Self> {
        match &p.climb {
            Some(c) => Some(Support::Hull(Hinted {
                climbing: c,
                last: Cell::new(last),
            })),
            None => p.shape.as_support_map().map(Support::Other),
        }
    }

    fn map(&self) -> &dyn SupportMap {
        match self {
            Support::Hull(h) => h,
            Support::Other(m) => *m,
        }
    }

    /// The hull vertex the last support point was.
    fn last(&self) -> Option<u32> {
        match self {
            Support::Hull(h) => h.last.get(),
            Support::Other(_) => None,
        }
    }
}

/// Bounds on a distance, metres: `lower <= the distance <= upper`, equal where it is
/// measured to GJK's own tolerance (parry's, about 1.5e-7 of the distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Gap {
    pub lower: f64,
    pub upper: f64,
}

impl Gap {
    pub(crate) fn exact(d: f64) -> Self {
        Gap { lower: d, upper: d }
    }
}

/// In a warm-started run GJK stops once its bounds are within this fraction of the
/// distance apart: a motion's steps then come out at most this fraction shorter, for
/// fewer iterations on curved shapes (whose GJK converges only linearly).
pub(crate) const WARM_GAP: f64 = 1e-3;

/// GJK iterations of a warm-started query before it is measured as a cold one.
const GJK_ITERATIONS: usize = 64;

/// The distance between two shapes (0 when they overlap), without their dilations. Two
/// boxes go through GJK, as other convex pairs do: parry's cuboid-cuboid closest points
/// can pick the wrong features and measure a gap too wide (0.36 mm at 0.56 m in
/// `tests/distances.rs`, 7 mm in other rounding of the same poses). Every pair of
/// shapes with support maps but a ball (which parry measures in closed form) goes
/// through GJK, as parry's dispatcher would send it, with a hull's support points found
/// by climbing ([`loadplan_robot::climb`]) rather than by a scan of its vertices. With
/// `warm` (successive queries of one pair along a motion), GJK starts from what the
/// pair's last query ended with and stops at bounds [`WARM_GAP`] apart ([`gjk_bounds`]);
/// without, the distance is measured to GJK's own tolerance.
pub(crate) fn shape_distance(
    pa: &Pose,
    a: &Placed,
    pb: &Pose,
    b: &Placed,
    warm: Option<&mut Warm>,
) -> Gap {
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    if sa.as_ball().is_none() && sb.as_ball().is_none() {
        let [va, vb] = warm.as_ref().map_or([None; 2], |w| w.vertices);
        if let (Some(ga), Some(gb)) = (Support::of(a, va), Support::of(b, vb)) {
            return match warm {
                Some(w) => {
                    let gap = gjk_bounds(pa, pb, ga.map(), gb.map(), w);
                    w.vertices = [ga.last(), gb.last()];
                    gap
                }
                None => Gap::exact(gjk_distance(
                    pa,
                    pb,
                    ga.map(),
                    gb.map(),
                    &mut Warm::default(),
                )),
            };
        }
    }
    Gap::exact(
        parry3d_f64::query::distance(pa, sa, pb, sb)
            .map(|d| d.distance)
            .unwrap_or(0.0),
    )
}

/// GJK's simplex to start from: `warm`'s simplex, its points placed where the shapes are
/// now (points of the shapes, so points of their difference: GJK's start needs no more),
/// else one support point toward `warm`'s direction, else toward the line between the
/// shapes' origins. `pos12` is `T_a_b`.
fn start(
    pa: &Pose,
    pos12: &Pose,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    warm: &Warm,
) -> VoronoiSimplex {
    let mut simplex = VoronoiSimplex::new();
    let placed = |[p1, p2]: [Vector; 2]| CsoPoint::new(p1, pos12.transform_point(p2));
    if warm.simplex_points > 0 {
        simplex.reset(placed(warm.simplex[0]));
        for &p in &warm.simplex[1..warm.simplex_points] {
            simplex.add_point(placed(p));
        }
    } else {
        let start = warm
            .direction
            .map_or(-pos12.translation, |d| pa.rotation.inverse() * d);
        let dir = if start.length_squared() > f64::EPSILON * f64::EPSILON {
            start.normalize()
        } else {
            Vector::X
        };
        simplex.reset(CsoPoint::from_shapes(pos12, g1, g2, dir));
    }
    simplex
}

/// Keeps `simplex` in `warm`, each point's two shape points in their own shapes' frames.
fn keep(simplex: &VoronoiSimplex, pos12: &Pose, warm: &mut Warm) {
    warm.simplex_points = simplex.dimension() + 1;
    for (i, slot) in warm.simplex[..warm.simplex_points].iter_mut().enumerate() {
        let p = simplex.point(i);
        *slot = [p.orig1, pos12.inverse_transform_point(p.orig2)];
    }
}

/// The distance between support maps `g1` at `pa` and `g2` at `pb` by GJK (0 when they
/// overlap), as parry's `distance_support_map_support_map` measures it, but starting
/// from `warm` ([`start`]) and leaving there what this query ends with.
fn gjk_distance(
    pa: &Pose,
    pb: &Pose,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    warm: &mut Warm,
) -> f64 {
    let pos12 = pa.inv_mul(pb);
    let mut simplex = start(pa, &pos12, g1, g2, warm);
    let result = gjk::closest_points(&pos12, g1, g2, f64::MAX, true, &mut simplex);
    keep(&simplex, &pos12, warm);
    match result {
        GJKResult::ClosestPoints(p1, p2, toward) => {
            warm.direction = Some(pa.rotation * toward);
            (p1 - p2).length()
        }
        _ => 0.0,
    }
}

/// Bounds on the distance between support maps `g1` at `pa` and `g2` at `pb` by GJK
/// from `warm` ([`start`]), stopped once they are [`WARM_GAP`] of the distance apart:
/// the upper bound is the distance from the origin to the simplex (its points are points
/// of the shapes' difference, so of the convex difference itself), the lower the best
/// support bound `-dir . s(dir)` (no point `x` of the difference has `|x| < -dir . x`,
/// and `dir . x <= dir . s(dir)` for the support point `s(dir)` toward `dir`). Where the
/// shapes overlap, 0; where GJK ends without separating them (touching, or stalled by
/// rounding) the distance is measured as [`gjk_distance`] does.
fn gjk_bounds(
    pa: &Pose,
    pb: &Pose,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    warm: &mut Warm,
) -> Gap {
    let pos12 = pa.inv_mul(pb);
    let mut simplex = start(pa, &pos12, g1, g2, warm);
    let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut toward = None;
    for _ in 0..GJK_ITERATIONS {
        let projection = simplex.project_origin_and_reduce();
        let distance = projection.length();
        if distance <= gjk::eps_tol() {
            keep(&simplex, &pos12, warm);
            return Gap::exact(0.0);
        }
        if distance >= upper {
            // No progress.
            break;
        }
        upper = distance;
        let dir = -projection / distance;
        toward = Some(dir);
        let point = CsoPoint::from_shapes(&pos12, g1, g2, dir);
        lower = lower.max(-dir.dot(point.point));
        if upper - lower <= WARM_GAP * upper || !simplex.add_point(point) {
            break;
        }
    }
    keep(&simplex, &pos12, warm);
    match toward {
        Some(dir) if lower > 0.0 => {
            warm.direction = Some(pa.rotation * dir);
            Gap { lower, upper }
        }
        _ => Gap::exact(gjk_distance(pa, pb, g1, g2, warm)),
    }
}

/// The contact of two placed shapes within `prediction` metres (world frame; `dist`
/// negative: the penetration depth), without their dilations: for shapes with support
/// maps but a ball, parry's support-map contact (where its dispatcher sends them too),
/// with a hull's support points found by climbing as in [`shape_distance`].
pub(crate) fn shape_contact(
    pa: &Pose,
    a: &Placed,
    pb: &Pose,
    b: &Placed,
    prediction: f64,
) -> Option<parry3d_f64::query::Contact> {
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    if sa.as_ball().is_none()
        && sb.as_ball().is_none()
        && let (Some(ga), Some(gb)) = (Support::of(a, None), Support::of(b, None))
    {
        let mut c = parry3d_f64::query::details::contact_support_map_support_map(
            &pa.inv_mul(pb),
            ga.map(),
            gb.map(),
            prediction,
        )?;
        c.transform_by_mut(pa, pb);
        return Some(c);
    }
    parry3d_f64::query::contact(pa, sa, pb, sb, prediction)
        .ok()
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_robot::bridge::to_parry_pose;
    use loadplan_robot::nalgebra as na;
    use loadplan_testkit::TestRng;
    use parry3d_f64::shape::{ConvexPolyhedron, SharedShape};
    use std::sync::Arc;

    fn hull(rng: &mut TestRng, n: usize) -> Placed {
        let points: Vec<Vector> = (0..n)
            .map(|_| {
                Vector::new(
                    rng.range(-0.2, 0.2),
                    rng.range(-0.05, 0.05),
                    rng.range(0.0, 0.4),
                )
            })
            .collect();
        let polyhedron = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        Placed {
            pose: Pose::IDENTITY,
            climb: Some(Arc::new(Climbing::new(&polyhedron))),
            shape: SharedShape::new(polyhedron),
            dilation: 0.0,
        }
    }

    /// A prism of `sides` sides around parry's cylinder axis (y), its corners at `radius`.
    fn prism(half_height: f64, radius: f64, sides: usize) -> SharedShape {
        let points: Vec<Vector> = (0..sides)
            .flat_map(|k| {
                let a = std::f64::consts::TAU * k as f64 / sides as f64;
                [-half_height, half_height]
                    .map(|y| Vector::new(radius * a.cos(), y, radius * a.sin()))
            })
            .collect();
        SharedShape::convex_hull(&points).unwrap()
    }

    /// Along a motion, the bounds of queries started from the last one's simplex,
    /// direction and hull vertices hold the distance between them, at most `WARM_GAP` of
    /// it apart, and queries without a warm start equal parry's own cold distance (its
    /// support by scanning every vertex), through approach, contact and separation
    /// again, for a hull against a box, another hull and a cylinder (curved: GJK
    /// converges slowly). The cylinder's distance lies between those of the prisms it
    /// holds and that hold it (256 sides: 6 um apart), measured by parry.
    #[test]
    fn warm_started_bounds_hold_the_distance_along_a_motion() {
        let mut rng = TestRng::new(5);
        let a = hull(&mut rng, 300);
        let boxed = Placed {
            pose: Pose::IDENTITY,
            shape: SharedShape::cuboid(0.1, 0.2, 0.05),
            dilation: 0.0,
            climb: None,
        };
        let b = hull(&mut rng, 60);
        let (half_height, radius, sides) = (0.1, 0.08, 256);
        let cylinder = Placed {
            shape: SharedShape::cylinder(half_height, radius),
            ..boxed.clone()
        };
        let outer = prism(
            half_height,
            radius / (std::f64::consts::PI / sides as f64).cos(),
            sides,
        );
        let inner = prism(half_height, radius, sides);
        let cases = [
            (&boxed, boxed.shape.clone(), boxed.shape.clone()),
            (&b, b.shape.clone(), b.shape.clone()),
            (&cylinder, outer, inner),
        ];
        let mut touching = 0;
        for (other, holding, held) in cases {
            let mut warm = Warm::default();
            for k in 0..400 {
                let s = k as f64 / 400.0;
                let pa = to_parry_pose(&na::Isometry3::new(
                    na::Vector3::new(0.6 * (s - 0.5), 0.1 * (6.0 * s).sin(), 0.0),
                    na::Vector3::new(2.0 * s, 0.5 * s, -s),
                ));
                let pb = to_parry_pose(&na::Isometry3::translation(0.0, 0.15, 0.2));
                let cold = |shape: &SharedShape| {
                    parry3d_f64::query::distance(&pa, a.shape.as_ref(), &pb, shape.as_ref())
                        .unwrap()
                        .distance
                };
                let (below, above) = (cold(&holding), cold(&held));
                let gap = shape_distance(&pa, &a, &pb, other, Some(&mut warm));
                // parry's distances are within about 1.5e-7 of the true ones.
                let slack = 1e-12 + 2e-7 * above;
                assert!(
                    gap.lower <= above + slack && below <= gap.upper + slack,
                    "step {k}: {gap:?} warm, the distance in [{below}, {above}]"
                );
                assert!(
                    gap.upper - gap.lower <= WARM_GAP * gap.upper,
                    "step {k}: {gap:?}"
                );
                if other.climb.is_some() || other.shape.as_cuboid().is_some() {
                    let exact = shape_distance(&pa, &a, &pb, other, None);
                    assert_eq!(exact.lower, exact.upper);
                    assert!(
                        (exact.upper - above).abs() <= slack,
                        "step {k}: {exact:?}, {above}"
                    );
                }
                touching += usize::from(above == 0.0);
            }
        }
        // The motion passes through contact, so both branches were taken.
        assert!(touching > 10, "{touching}");
    }
}
