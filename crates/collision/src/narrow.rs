//! The narrow phase: distances and contacts between two placed shapes (without their
//! dilations), by GJK for shapes with support maps, as parry's dispatcher would send them,
//! with warm starts and a hull's support points by climbing.

use crate::world::Placed;
use loadplan_robot::climb::Climbing;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SupportMap;
use std::cell::Cell;

/// What one shape pair's last distance query leaves for the next (see [`gjk_distance`]):
/// the direction it ended with (world frame) and, for each hull, the vertex its last
/// support point was.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Warm {
    direction: Option<Vector>,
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
            let d = gjk_distance(
                pa,
                pb,
                ga.map(),
                gb.map(),
                warm.as_ref().and_then(|w| w.direction),
            );
            if let Some(w) = warm {
                *w = Warm {
                    direction: d.1.or(w.direction),
                    vertices: [ga.last(), gb.last()],
                };
            }
            return d.0;
        }
    }
    parry3d_f64::query::distance(pa, sa, pb, sb)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// The distance between support maps `g1` at `pa` and `g2` at `pb` by GJK (0 when they
/// overlap), as parry's `distance_support_map_support_map` measures it, but starting
/// from direction `warm` (world frame) where given; with the direction this query ends
/// with (world frame, from the first shape toward the second), where it finds one.
fn gjk_distance(
    pa: &Pose,
    pb: &Pose,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    warm: Option<Vector>,
) -> (f64, Option<Vector>) {
    use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
    let pos12 = pa.inv_mul(pb);
    let start = warm.map_or(-pos12.translation, |d| pa.rotation.inverse() * d);
    let dir = if start.length_squared() > f64::EPSILON * f64::EPSILON {
        start.normalize()
    } else {
        Vector::X
    };
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(&pos12, g1, g2, dir));
    match gjk::closest_points(&pos12, g1, g2, f64::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, toward) => {
            ((p1 - p2).length(), Some(pa.rotation * toward))
        }
        _ => (0.0, None),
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
