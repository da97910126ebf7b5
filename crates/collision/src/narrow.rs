//! The narrow phase: distances and contacts between two placed shapes (without their
//! dilations), by GJK for shapes with support maps, as parry's dispatcher would send them,
//! with warm starts and a hull's support points by climbing.

use crate::world::Placed;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SupportMap;

/// A placed shape's support map: for a hull, the climbing one.
fn support(p: &Placed) -> Option<&dyn SupportMap> {
    match &p.climb {
        Some(c) => Some(c.as_ref()),
        None => p.shape.as_support_map(),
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
    warm: Option<&mut Option<Vector>>,
) -> f64 {
    let (sa, sb) = (a.shape.as_ref(), b.shape.as_ref());
    if sa.as_ball().is_none()
        && sb.as_ball().is_none()
        && let (Some(ga), Some(gb)) = (support(a), support(b))
    {
        return gjk_distance(pa, pb, ga, gb, warm);
    }
    parry3d_f64::query::distance(pa, sa, pb, sb)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// The distance between support maps `g1` at `pa` and `g2` at `pb` by GJK (0 when they
/// overlap), as parry's `distance_support_map_support_map` measures it, but starting
/// from `warm`'s direction (world frame) where it holds one, and leaving there the
/// direction this query ends with (from the first shape toward the second).
fn gjk_distance<G1, G2>(
    pa: &Pose,
    pb: &Pose,
    g1: &G1,
    g2: &G2,
    warm: Option<&mut Option<Vector>>,
) -> f64
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
    let pos12 = pa.inv_mul(pb);
    let start = warm
        .as_ref()
        .and_then(|w| **w)
        .map_or(-pos12.translation, |d| pa.rotation.inverse() * d);
    let dir = if start.length_squared() > f64::EPSILON * f64::EPSILON {
        start.normalize()
    } else {
        Vector::X
    };
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(&pos12, g1, g2, dir));
    match gjk::closest_points(&pos12, g1, g2, f64::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, toward) => {
            if let Some(w) = warm {
                *w = Some(pa.rotation * toward);
            }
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
        && let (Some(ga), Some(gb)) = (support(a), support(b))
    {
        let mut c = parry3d_f64::query::details::contact_support_map_support_map(
            &pa.inv_mul(pb),
            ga,
            gb,
            prediction,
        )?;
        c.transform_by_mut(pa, pb);
        return Some(c);
    }
    parry3d_f64::query::contact(pa, sa, pb, sb, prediction)
        .ok()
        .flatten()
}
