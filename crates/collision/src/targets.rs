//! Obstacles as the rake measures them from a sphere's centre: boxes, spheres, capsules
//! and cylinders by their signed distances in closed form, one point at a time or four
//! (the lanes of [`crate::rake`], IEEE double arithmetic per lane, the same operations
//! as one at a time, so the two agree to the last few bits); any other shape by its
//! obstacle's bounding box, which holds it.

use crate::pairs::Obstacle;
use parry3d_f64::math::{Matrix, Pose, Vector};
use wide::f64x4;

/// Four points, x, y and z in lanes.
pub(crate) type PointLanes = [f64x4; 3];

/// A rigid transform as a rotation matrix and a translation: applied to a point with
/// nine products, where a quaternion takes about thrice as many.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    rotation: Matrix,
    translation: Vector,
}

impl Frame {
    pub(crate) fn new(pose: Pose) -> Frame {
        Frame {
            rotation: Matrix::from_quat(pose.rotation),
            translation: pose.translation,
        }
    }

    fn apply(&self, p: Vector) -> Vector {
        self.rotation * p + self.translation
    }

    /// [`Frame::apply`] in lanes, with the same products and sums in the same order.
    fn apply_lanes(&self, [x, y, z]: &PointLanes) -> PointLanes {
        let (r, t) = (&self.rotation, self.translation);
        let row = |c: usize| {
            let s = f64x4::splat;
            s(r.x_axis[c]) * *x + s(r.y_axis[c]) * *y + s(r.z_axis[c]) * *z + s(t[c])
        };
        [row(0), row(1), row(2)]
    }
}

/// An obstacle's shape as measured from a sphere's centre.
#[derive(Clone, Debug)]
pub(crate) enum Target {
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
    pub(crate) fn distance(&self, p: Vector) -> f64 {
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

impl Target {
    /// [`Target::distance`] at four points at once.
    pub(crate) fn distance_lanes(&self, p: &PointLanes) -> f64x4 {
        let s = f64x4::splat;
        let zero = s(0.0);
        let length = |[x, y, z]: PointLanes| (x * x + y * y + z * z).sqrt();
        let minus = |p: &PointLanes, c: Vector| [p[0] - s(c.x), p[1] - s(c.y), p[2] - s(c.z)];
        match self {
            Target::Cuboid { from_world, half } => {
                let l = from_world.apply_lanes(p);
                let q = [
                    l[0].abs() - s(half.x),
                    l[1].abs() - s(half.y),
                    l[2].abs() - s(half.z),
                ];
                let outside = length(q.map(|c| c.max(zero)));
                outside + q[0].max(q[1]).max(q[2]).min(zero)
            }
            Target::Ball { centre, radius } => length(minus(p, *centre)) - s(*radius),
            Target::Capsule { a, b, radius } => {
                let ab = *b - *a;
                let pa = minus(p, *a);
                let dot = pa[0] * s(ab.x) + pa[1] * s(ab.y) + pa[2] * s(ab.z);
                let t = (dot / s(ab.length_squared().max(f64::MIN_POSITIVE)))
                    .max(zero)
                    .min(s(1.0));
                let foot = [
                    s(a.x) + s(ab.x) * t,
                    s(a.y) + s(ab.y) * t,
                    s(a.z) + s(ab.z) * t,
                ];
                length([p[0] - foot[0], p[1] - foot[1], p[2] - foot[2]]) - s(*radius)
            }
            Target::Cylinder {
                from_world,
                half_height,
                radius,
            } => {
                let l = from_world.apply_lanes(p);
                let radial = (l[0] * l[0] + l[2] * l[2]).sqrt() - s(*radius);
                let axial = l[1].abs() - s(*half_height);
                let (r, a) = (radial.max(zero), axial.max(zero));
                (r * r + a * a).sqrt() + radial.max(axial).min(zero)
            }
        }
    }
}

/// An obstacle's targets and dilation, and whether they are its shapes (otherwise its
/// box, which holds them).
pub(crate) fn obstacle_targets(o: &Obstacle) -> (Vec<Target>, f64, bool) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};

    /// Each closed-form distance equals parry's point projection (signed: negative
    /// inside), from points all around and inside a slanted shape of each kind; in lanes,
    /// the same to 1e-15 m.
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
                let lanes = [p.x, p.y, p.z].map(|c| f64x4::new([c, c + 0.01, c - 0.02, c]));
                let in_lanes = target.distance_lanes(&lanes).to_array();
                assert!(
                    (in_lanes[0] - d).abs() < 1e-15 && in_lanes[0] == in_lanes[3],
                    "{target:?} at {p}: {in_lanes:?} in lanes vs {d}"
                );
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
