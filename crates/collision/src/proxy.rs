//! Proxy spheres: a few spheres per body, built with the world, that together contain
//! the body as modelled, for lower bounds on distances that cost a handful of arithmetic
//! operations, four spheres at a time.
//!
//! A body lies within a radius of convex parts given by their points and edges
//! ([`CollisionGeometry::covering_points`], [`CollisionGeometry::covering_edges`]). The
//! body is cut by planes across its principal axis into slabs about as long as it is
//! thick, at most [`MAX_SPHERES`]. The part of a convex piece in a slab is the convex
//! hull of the piece's points in the slab and of the points where its edges cross the
//! slab's planes (the vertices of a polytope cut by parallel planes), so a sphere that
//! holds those points holds that part; its radius grows by the covering radius to hold
//! the body's part. Every point of the body is in some sphere, so the distance from the
//! spheres to anything never exceeds the body's: proxies can prove a pair apart, never
//! wrongly.
//!
//! Spheres are in the link frame; [`Spheres::placed`] moves them into the world. Metres.
//!
//! [`CollisionGeometry::covering_points`]: loadplan_robot::geometry::CollisionGeometry::covering_points
//! [`CollisionGeometry::covering_edges`]: loadplan_robot::geometry::CollisionGeometry::covering_edges

use loadplan_robot::nalgebra as na;
use parry3d_f64::math::{Matrix, Pose, Vector};
use wide::f64x4;

/// A convex part: its points (link frame, metres) and pairs of them (indices) that
/// include its edges.
pub type Part = (Vec<na::Point3<f64>>, Vec<[usize; 2]>);

/// Most spheres per body: two groups of four SIMD lanes.
pub const MAX_SPHERES: usize = 8;

/// A body's proxy spheres, [`MAX_SPHERES`] of them in structure-of-arrays form (the last
/// one repeated where fewer are needed, which changes no minimum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spheres {
    /// Centres: x, y and z coordinates, metres.
    pub centres: [[f64; MAX_SPHERES]; 3],
    /// Radii, metres.
    pub radii: [f64; MAX_SPHERES],
    /// How many are distinct.
    pub count: usize,
}

fn lanes(values: &[f64; MAX_SPHERES]) -> [f64x4; 2] {
    [
        f64x4::new([values[0], values[1], values[2], values[3]]),
        f64x4::new([values[4], values[5], values[6], values[7]]),
    ]
}

fn lowest(values: f64x4) -> f64 {
    values.to_array().into_iter().fold(f64::INFINITY, f64::min)
}

impl Spheres {
    /// Spheres that together hold every point within `radius` of `parts`: convex
    /// parts (link frame), each given by points and pairs of them that include its edges
    /// (as [`CollisionGeometry::covering_points`] and
    /// [`CollisionGeometry::covering_edges`] give them). At least one point in all.
    ///
    /// [`CollisionGeometry::covering_points`]: loadplan_robot::geometry::CollisionGeometry::covering_points
    /// [`CollisionGeometry::covering_edges`]: loadplan_robot::geometry::CollisionGeometry::covering_edges
    pub fn covering(parts: &[Part], radius: f64) -> Spheres {
        let points: Vec<Vector> = parts
            .iter()
            .flat_map(|(p, _)| p.iter().map(|p| Vector::new(p.x, p.y, p.z)))
            .collect();
        let centroid = points.iter().copied().sum::<Vector>() / points.len() as f64;
        let axis = principal_axis(&points, centroid);
        let along: Vec<f64> = points.iter().map(|p| p.dot(axis)).collect();
        let lo = along.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = along.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let thickness = points
            .iter()
            .map(|&p| {
                let d = p - centroid;
                (d - axis * d.dot(axis)).length()
            })
            .fold(0.0, f64::max);
        let length = hi - lo;
        let count = if length > 0.0 {
            ((length / thickness.max(1e-3 * length)).ceil() as usize).clamp(1, MAX_SPHERES)
        } else {
            1
        };
        let width = length / count as f64;
        let plane = |k: usize| {
            if k == count {
                hi
            } else {
                lo + k as f64 * width
            }
        };
        // The points of each slab: the points within it and the crossings of its planes
        // by the parts' edges (closed slabs: a point on a plane belongs to both sides).
        let mut slabs: Vec<Vec<Vector>> = vec![Vec::new(); count];
        for (p, &s) in points.iter().zip(&along) {
            for (k, slab) in slabs.iter_mut().enumerate() {
                if (k == 0 || s >= plane(k)) && (k + 1 == count || s <= plane(k + 1)) {
                    slab.push(*p);
                }
            }
        }
        let mut first = 0;
        for (part, edges) in parts {
            for &[i, j] in edges {
                let (i, j) = (first + i, first + j);
                let (si, sj) = (along[i], along[j]);
                if si == sj {
                    continue;
                }
                for k in 1..count {
                    let at = plane(k);
                    if at >= si.min(sj) && at <= si.max(sj) {
                        let f = (at - si) / (sj - si);
                        let x = points[i] + f * (points[j] - points[i]);
                        slabs[k - 1].push(x);
                        slabs[k].push(x);
                    }
                }
            }
            first += part.len();
        }
        // Rounding of the crossings and centres, far below any clearance that matters.
        let slack = 1e-12
            * (1.0
                + points
                    .iter()
                    .map(|v| v.abs().max_element())
                    .fold(0.0, f64::max));
        let mut spheres = Spheres {
            centres: [[0.0; MAX_SPHERES]; 3],
            radii: [0.0; MAX_SPHERES],
            count,
        };
        for k in 0..MAX_SPHERES {
            let slab = &slabs[k.min(count - 1)];
            let (mut a, mut b) = (
                Vector::splat(f64::INFINITY),
                Vector::splat(f64::NEG_INFINITY),
            );
            for p in slab {
                a = a.min(*p);
                b = b.max(*p);
            }
            let centre = 0.5 * (a + b);
            let reach = slab
                .iter()
                .map(|p| (*p - centre).length())
                .fold(0.0, f64::max);
            for (axis, c) in spheres.centres.iter_mut().zip(centre.to_array()) {
                axis[k] = c;
            }
            spheres.radii[k] = reach + radius + slack;
        }
        spheres
    }

    /// The spheres moved by `pose` (link frame to world).
    pub fn placed(&self, pose: &Pose) -> Spheres {
        let m = Matrix::from_quat(pose.rotation);
        let t = pose.translation;
        let mut out = *self;
        let [x, y, z] = self.centres.map(|c| lanes(&c));
        for half in 0..2 {
            let rotated = |row: Vector, offset: f64| {
                (x[half] * f64x4::splat(row.x)
                    + y[half] * f64x4::splat(row.y)
                    + z[half] * f64x4::splat(row.z)
                    + f64x4::splat(offset))
                .to_array()
            };
            let rows = [m.row(0), m.row(1), m.row(2)];
            for (axis, (row, offset)) in rows.into_iter().zip(t.to_array()).enumerate() {
                out.centres[axis][4 * half..4 * half + 4].copy_from_slice(&rotated(row, offset));
            }
        }
        out
    }

    /// A lower bound on the distance from the body to the box `[lo, hi]` (world axes;
    /// at most 0 when a sphere reaches into it), from placed spheres.
    pub fn distance_to_box(&self, lo: Vector, hi: Vector) -> f64 {
        let [x, y, z] = self.centres.map(|c| lanes(&c));
        let r = lanes(&self.radii);
        let zero = f64x4::splat(0.0);
        let gap =
            |c: f64x4, lo: f64, hi: f64| (f64x4::splat(lo) - c).max(c - f64x4::splat(hi)).max(zero);
        (0..2)
            .map(|h| {
                let (dx, dy, dz) = (
                    gap(x[h], lo.x, hi.x),
                    gap(y[h], lo.y, hi.y),
                    gap(z[h], lo.z, hi.z),
                );
                lowest((dx * dx + dy * dy + dz * dz).sqrt() - r[h])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A lower bound on the distance between two bodies, from their placed spheres.
    pub fn distance_to(&self, other: &Spheres) -> f64 {
        let [x, y, z] = other.centres.map(|c| lanes(&c));
        let r = lanes(&other.radii);
        let mut best = f64::INFINITY;
        for i in 0..self.count {
            let (cx, cy, cz) = (
                f64x4::splat(self.centres[0][i]),
                f64x4::splat(self.centres[1][i]),
                f64x4::splat(self.centres[2][i]),
            );
            let ri = f64x4::splat(self.radii[i]);
            for h in 0..2 {
                let (dx, dy, dz) = (x[h] - cx, y[h] - cy, z[h] - cz);
                best = best.min(lowest((dx * dx + dy * dy + dz * dz).sqrt() - r[h] - ri));
            }
        }
        best
    }
}

/// The unit direction of the largest spread of `points` about `centroid` (the
/// covariance's leading eigenvector); the x axis for a single point.
fn principal_axis(points: &[Vector], centroid: Vector) -> Vector {
    let mut covariance = na::Matrix3::<f64>::zeros();
    for p in points {
        let d = *p - centroid;
        let d = na::Vector3::new(d.x, d.y, d.z);
        covariance += d * d.transpose();
    }
    let eigen = covariance.symmetric_eigen();
    let (k, _) = eigen
        .eigenvalues
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .expect("three eigenvalues");
    let v = eigen.eigenvectors.column(k);
    let axis = Vector::new(v.x, v.y, v.z);
    if axis.length() > 0.5 {
        axis.normalize()
    } else {
        Vector::X
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CollisionWorld, Scene};
    use loadplan_robot::{LoadOptions, Robot};
    use loadplan_testkit::{self as tk, TempDir};
    use proptest::prelude::*;

    fn inside(spheres: &Spheres, p: Vector) -> bool {
        (0..MAX_SPHERES).any(|k| {
            let c = Vector::new(
                spheres.centres[0][k],
                spheres.centres[1][k],
                spheres.centres[2][k],
            );
            (p - c).length() <= spheres.radii[k]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Points of the hull of one part (convex combinations of three of its points)
        /// moved by up to the radius lie in some sphere; also for flat and collinear
        /// parts.
        #[test]
        fn spheres_hold_the_dilated_hull(
            points in prop::collection::vec((-0.5f64..0.5, -0.1f64..0.1, -0.05f64..0.05), 1..30),
            flat in 0usize..3,
            radius in 0.0f64..0.02,
            mixes in prop::collection::vec((prop::collection::vec(0.0f64..1.0, 3), (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)), 50),
        ) {
            // Flat 0: a solid; 1: a plate; 2: a line.
            let points: Vec<na::Point3<f64>> = points
                .iter()
                .map(|&(x, y, z)| na::Point3::new(x, if flat == 2 { 0.0 } else { y }, if flat == 0 { z } else { 0.0 }))
                .collect();
            let pairs = (0..points.len()).flat_map(|i| (i + 1..points.len()).map(move |j| [i, j])).collect();
            let spheres = Spheres::covering(&[(points.clone(), pairs)], radius);
            prop_assert!((1..=MAX_SPHERES).contains(&spheres.count));
            let v = |i: usize| Vector::new(points[i].x, points[i].y, points[i].z);
            for (i, (weights, (dx, dy, dz))) in mixes.iter().enumerate() {
                // Three of the points, mixed: a point of a triangle of the hull's points.
                let picks = [i % points.len(), (i * 7 + 3) % points.len(), (i * 13 + 5) % points.len()];
                let total: f64 = weights.iter().sum::<f64>().max(1e-12);
                let p = picks.iter().zip(weights).map(|(&k, w)| v(k) * (w / total)).sum::<Vector>();
                let offset = Vector::new(*dx, *dy, *dz);
                let offset = if offset.length() > 1e-9 { offset.normalize() * radius } else { Vector::ZERO };
                prop_assert!(inside(&spheres, p + offset), "{p:?} + {offset:?} outside");
            }
            for i in 0..points.len() {
                prop_assert!(inside(&spheres, v(i)));
            }
        }
    }

    /// A cylinder's and a cone's spheres, built from the prism's edges alone, hold points
    /// all over the shape: on its side, its rims and its end discs.
    #[test]
    fn spheres_hold_cylinders_and_cones_from_their_prism_edges() {
        use loadplan_robot::geometry::{CollisionGeometry, ShapeSpec};
        let origin = loadplan_robot::Isometry::translation(0.1, -0.2, 0.3);
        for spec in [
            ShapeSpec::Cylinder {
                radius: 0.06,
                length: 0.5,
            },
            ShapeSpec::Cylinder {
                radius: 0.15,
                length: 0.04,
            },
            ShapeSpec::Cone {
                radius: 0.1,
                length: 0.3,
            },
        ] {
            let g = CollisionGeometry::primitive(None, origin, spec.clone());
            let (points, radius) = g.covering_points();
            let spheres = Spheres::covering(&[(points, g.covering_edges())], radius);
            let (r, l) = match spec {
                ShapeSpec::Cylinder { radius, length } | ShapeSpec::Cone { radius, length } => {
                    (radius, length)
                }
                _ => unreachable!(),
            };
            for i in 0..=40 {
                let z = -l / 2.0 + l * f64::from(i) / 40.0;
                for k in 0..36 {
                    let a = std::f64::consts::TAU * f64::from(k) / 36.0;
                    for f in [1.0, 0.5, 0.0] {
                        let p = origin * na::Point3::new(f * r * a.cos(), f * r * a.sin(), z);
                        let v = Vector::new(p.x, p.y, p.z);
                        assert!(inside(&spheres, v), "{spec:?}: {v:?} outside");
                    }
                }
            }
        }
    }

    /// On real arms among boxes, at random configurations: every pair's proxy bound is at
    /// most its exact distance (parry's, a second algorithm), and far pairs are proven
    /// apart by it.
    #[test]
    fn proxy_bounds_never_exceed_exact_distances() {
        let mut robots = vec![Robot::load(&tk::loader6_urdf(), &LoadOptions::default()).unwrap()];
        if let Some(dir) = tk::shared_robots() {
            for name in ["ur5/ur5.urdf", "abb_irb2400/abb_irb2400.urdf"] {
                robots.push(Robot::load(&dir.join(name), &LoadOptions::default()).unwrap());
            }
        }
        let dir = TempDir::new("proxy-bounds");
        let mut text = String::new();
        for (i, (x, y, z)) in [(0.8, 0.0, 0.5), (0.0, -0.7, 0.3), (-0.5, 0.5, 1.0)]
            .iter()
            .enumerate()
        {
            text.push_str(&format!(
                "[[obstacle]]\nname = \"box{i}\"\ntype = \"box\"\nsize = [0.3, 0.2, 0.4]\nxyz = [{x}, {y}, {z}]\nrpy = [0.0, 0.0, 0.4]\n"
            ));
        }
        let scene = Scene::load(&dir.write("scene.toml", &text)).unwrap();
        let mut rng = tk::TestRng::new(5);
        for robot in &robots {
            let world = CollisionWorld::new(robot, &scene, &[], None).unwrap();
            let mut ws = world.workspace();
            let (mut proven, mut total) = (0, 0);
            for _ in 0..200 {
                let q: Vec<f64> = robot
                    .active_joints()
                    .map(|j| rng.range(j.limits.lower.max(-3.0), j.limits.upper.min(3.0)))
                    .collect();
                world.set_configuration(&q, &mut ws);
                for pair in 0..world.pair_count() {
                    let bound = world.sphere_bound(pair, &mut ws);
                    // Overlapping pairs measure 0: a bound proves only positive distances.
                    let exact = world.pair_distance(pair, &mut ws, false, false).0.lower;
                    assert!(
                        bound <= exact + 1e-9,
                        "{}: {:?} bound {bound} > exact {exact}",
                        robot.name(),
                        world.pair_names(pair)
                    );
                    total += 1;
                    proven += usize::from(exact > 0.2 && bound > 0.0);
                }
            }
            // Not vacuous: most far pairs are proven apart.
            assert!(proven * 4 > total, "{}: {proven} of {total}", robot.name());
        }
    }
}
