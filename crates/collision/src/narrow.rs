//! The narrow phase: distances and contacts between two placed shapes (without their
//! dilations), by GJK for shapes with support maps, as parry's dispatcher would send them,
//! with warm starts and a hull's support points by climbing.

use crate::world::Placed;
use loadplan_robot::climb::Climbing;
use parry3d_f64::math::{Pose, Vector};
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

/// The distance between two shapes (0 when they overlap), without their dilations. Two
/// boxes go through GJK, as other convex pairs do: parry's cuboid-cuboid closest points
/// can pick the wrong features and measure a gap too wide (0.36 mm at 0.56 m in
/// `tests/distances.rs`, 7 mm in other rounding of the same poses). Every pair of
/// shapes with support maps but a ball (which parry measures in closed form) goes
/// through GJK, as parry's dispatcher would send it, here with a warm start
/// ([`gjk_distance`]) and a hull's support points found by climbing
/// ([`loadplan_robot::climb`]) rather than by a scan of its vertices.
pub(crate) fn shape_distance(
    pa: &Pose,
    a: &Placed,
    pb: &Pose,
    b: &Placed,
    warm: Option<&mut Warm>,
) -> f64 {
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    if sa.as_ball().is_none() && sb.as_ball().is_none() {
        let [va, vb] = warm.as_ref().map_or([None; 2], |w| w.vertices);
        if let (Some(ga), Some(gb)) = (Support::of(a, va), Support::of(b, vb)) {
            let mut fresh = Warm::default();
            let w = warm.unwrap_or(&mut fresh);
            let d = gjk_distance(pa, pb, ga.map(), gb.map(), w);
            w.vertices = [ga.last(), gb.last()];
            return d;
        }
    }
    parry3d_f64::query::distance(pa, sa, pb, sb)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// The distance between support maps `g1` at `pa` and `g2` at `pb` by GJK (0 when they
/// overlap), as parry's `distance_support_map_support_map` measures it, but starting
/// from `warm`: the simplex its last query ended with, its points placed where the
/// shapes are now (points of the shapes, so points of their difference: GJK's start
/// needs no more), else its direction, else the line between the shapes' origins; and
/// leaving there what this query ends with.
fn gjk_distance(
    pa: &Pose,
    pb: &Pose,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    warm: &mut Warm,
) -> f64 {
    use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
    let pos12 = pa.inv_mul(pb);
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
        simplex.reset(CsoPoint::from_shapes(&pos12, g1, g2, dir));
    }
    let result = gjk::closest_points(&pos12, g1, g2, f64::MAX, true, &mut simplex);
    warm.simplex_points = simplex.dimension() + 1;
    for (i, slot) in warm.simplex[..warm.simplex_points].iter_mut().enumerate() {
        let p = simplex.point(i);
        *slot = [p.orig1, pos12.inverse_transform_point(p.orig2)];
    }
    match result {
        GJKResult::ClosestPoints(p1, p2, toward) => {
            warm.direction = Some(pa.rotation * toward);
            (p1 - p2).length()
        }
        _ => 0.0,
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

    /// Along a motion, distances started from the last query's simplex, direction and
    /// hull vertices equal parry's own cold queries (its support by scanning every
    /// vertex), through approach, contact and separation again, for hulls against a box
    /// and against each other.
    #[test]
    fn warm_started_distances_equal_cold_ones_along_a_motion() {
        let mut rng = TestRng::new(5);
        let a = hull(&mut rng, 300);
        let boxed = Placed {
            pose: Pose::IDENTITY,
            shape: SharedShape::cuboid(0.1, 0.2, 0.05),
            dilation: 0.0,
            climb: None,
        };
        let b = hull(&mut rng, 60);
        let mut touching = 0;
        for other in [&boxed, &b] {
            let mut warm = Warm::default();
            for k in 0..400 {
                let s = k as f64 / 400.0;
                let pa = to_parry_pose(&na::Isometry3::new(
                    na::Vector3::new(0.6 * (s - 0.5), 0.1 * (6.0 * s).sin(), 0.0),
                    na::Vector3::new(2.0 * s, 0.5 * s, -s),
                ));
                let pb = to_parry_pose(&na::Isometry3::translation(0.0, 0.15, 0.2));
                let warm_distance = shape_distance(&pa, &a, &pb, other, Some(&mut warm));
                let cold =
                    parry3d_f64::query::distance(&pa, a.shape.as_ref(), &pb, other.shape.as_ref())
                        .unwrap()
                        .distance;
                assert!(
                    (warm_distance - cold).abs() <= 1e-9 + 1e-6 * cold,
                    "step {k}: {warm_distance} warm, {cold} cold"
                );
                touching += usize::from(cold == 0.0);
            }
        }
        // The motion passes through contact, so both branches were taken.
        assert!(touching > 10, "{touching}");
    }
}
