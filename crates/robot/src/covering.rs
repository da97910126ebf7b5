//! What bounds and proxies are built from: each collision shape's covering points (with a
//! radius) and the pairs of them that include the edges of its convex parts, in the link
//! frame, metres.

use crate::geometry::{CollisionGeometry, ShapeSpec};
use k::nalgebra as na;
use parry3d_f64::math::Vector;

/// Sides of the polygon that covers each end of a cylinder or cone.
const SIDES: usize = 16;

impl CollisionGeometry {
    /// Points in the link frame and a radius that together cover the geometry: every
    /// point of the shape lies within `radius` of the convex hull of the points. A convex
    /// function of position (a distance to a point or a line) is therefore largest over
    /// the shape at most `radius` beyond its largest value over the points. Boxes give
    /// their corners; cylinders and cones a circumscribed 16-gon at each end; spheres and
    /// capsules their centres with their radius; meshes their vertices (a hull adds its
    /// [`CollisionGeometry::dilation`]).
    pub fn covering_points(&self) -> (Vec<na::Point3<f64>>, f64) {
        let local: (Vec<na::Point3<f64>>, f64) = match &self.spec {
            ShapeSpec::Box { size } => {
                let h = size.map(|s| s / 2.0);
                let mut corners = Vec::with_capacity(8);
                for x in [-h[0], h[0]] {
                    for y in [-h[1], h[1]] {
                        for z in [-h[2], h[2]] {
                            corners.push(na::Point3::new(x, y, z));
                        }
                    }
                }
                (corners, 0.0)
            }
            ShapeSpec::Cylinder { radius, length } | ShapeSpec::Cone { radius, length } => {
                let circumradius = radius / (std::f64::consts::PI / SIDES as f64).cos();
                let mut points = Vec::with_capacity(2 * SIDES);
                for z in [-length / 2.0, length / 2.0] {
                    for k in 0..SIDES {
                        let a = std::f64::consts::TAU * k as f64 / SIDES as f64;
                        points.push(na::Point3::new(
                            circumradius * a.cos(),
                            circumradius * a.sin(),
                            z,
                        ));
                    }
                }
                (points, 0.0)
            }
            ShapeSpec::Capsule { radius, length } => (
                vec![
                    na::Point3::new(0.0, 0.0, -length / 2.0),
                    na::Point3::new(0.0, 0.0, length / 2.0),
                ],
                *radius,
            ),
            ShapeSpec::Sphere { radius } => (vec![na::Point3::origin()], *radius),
            ShapeSpec::Mesh { .. } => {
                let vertices: Vec<Vector> = if let Some(hull) = self.shape.as_convex_polyhedron() {
                    hull.points().to_vec()
                } else if let Some(mesh) = self.shape.as_trimesh() {
                    mesh.vertices().to_vec()
                } else if let Some(pieces) = self.shape.as_compound() {
                    pieces
                        .shapes()
                        .iter()
                        .flat_map(|(pose, piece)| {
                            let hull = piece
                                .as_convex_polyhedron()
                                .expect("decomposed pieces are convex polyhedra");
                            hull.points().iter().map(|v| pose.transform_point(*v))
                        })
                        .collect()
                } else {
                    unreachable!("meshes are hulls, triangle meshes or convex pieces")
                };
                let points = vertices
                    .iter()
                    .map(|v| na::Point3::new(v.x, v.y, v.z))
                    .collect();
                // Mesh vertices are in the parry shape frame, which is the element frame.
                (points, self.dilation)
            }
        };
        // Cylinder and cone points are written in the element frame (z axis) above;
        // everything is placed by the element's origin.
        (
            local.0.into_iter().map(|p| self.origin * p).collect(),
            local.1,
        )
    }

    /// Pairs of [`CollisionGeometry::covering_points`] (indices) that include every edge
    /// of the convex parts whose union, with the covering radius, holds the shape: the
    /// hull's edges (each piece's for a decomposed mesh, the triangles' for a triangle
    /// mesh), the prism's for a cylinder or cone (both polygons' sides and the sides
    /// joining them), every pair for another primitive (its points are few, and a segment
    /// between two of its points stays in its convex hull). A plane cuts those parts
    /// where these segments cross it, which is how proxy spheres are built to hold the
    /// shape.
    pub fn covering_edges(&self) -> Vec<[usize; 2]> {
        match self.spec {
            ShapeSpec::Cylinder { .. } | ShapeSpec::Cone { .. } => {
                return (0..SIDES)
                    .flat_map(|k| {
                        let next = (k + 1) % SIDES;
                        [[k, next], [SIDES + k, SIDES + next], [k, SIDES + k]]
                    })
                    .collect();
            }
            ShapeSpec::Mesh { .. } => {}
            _ => {
                let n = self.covering_points().0.len();
                return (0..n)
                    .flat_map(|i| (i + 1..n).map(move |j| [i, j]))
                    .collect();
            }
        }
        if let Some(hull) = self.shape.as_convex_polyhedron() {
            hull.edges()
                .iter()
                .map(|e| e.vertices.map(|v| v as usize))
                .collect()
        } else if let Some(mesh) = self.shape.as_trimesh() {
            mesh.indices()
                .iter()
                .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
                .map(|e| e.map(|v| v as usize))
                .collect()
        } else if let Some(pieces) = self.shape.as_compound() {
            // Pieces' points follow one another in covering_points.
            let mut offset = 0;
            let mut edges = Vec::new();
            for (_, piece) in pieces.shapes() {
                let hull = piece
                    .as_convex_polyhedron()
                    .expect("decomposed pieces are convex polyhedra");
                edges.extend(
                    hull.edges()
                        .iter()
                        .map(|e| e.vertices.map(|v| offset + v as usize)),
                );
                offset += hull.points().len();
            }
            edges
        } else {
            unreachable!("meshes are hulls, triangle meshes or convex pieces")
        }
    }
}
