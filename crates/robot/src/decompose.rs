//! Meshes as convex pieces ([`crate::MeshMode::Decomposed`]): parry's V-HACD splits a
//! mesh into convex pieces, and [`decomposition_dilation`] finds the radius by which
//! they must be dilated to hold every point of the mesh's surface, so that distances to
//! the pieces stay lower bounds on distances to the mesh.

use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::SharedShape;
use parry3d_f64::transformation::vhacd::VHACDParameters;

/// Most convex pieces of a decomposed mesh.
pub const PIECES: u32 = 16;

/// Most subtriangles [`decomposition_dilation`] splits per mesh before the mesh keeps
/// its convex hull (a work budget: the same on every machine).
pub const WORK: usize = 5000;

/// Voxels along a decomposed mesh's longest side (V-HACD's resolution).
pub const RESOLUTION: u32 = 32;

/// The largest dilation convex pieces may need to hold their mesh, metres; a mesh that
/// needs more (open or inner surfaces the pieces do not follow) keeps its convex hull.
pub const MAX_DILATION: f64 = 0.004;

/// Triangles are split until their edges are shorter than this (metres) where no single
/// piece holds all three corners ([`decomposition_dilation`]).
const STEP: f64 = 0.004;

/// The convex pieces of the mesh of `vertices` (metres) and `triangles` (indices into
/// them): a compound of at most [`PIECES`], and the dilation that
/// makes them hold its surface; `None` when there are none or they would need more than
/// [`MAX_DILATION`] (or more work than [`WORK`]) to hold it.
pub fn pieces(vertices: &[Vector], triangles: &[[u32; 3]]) -> Option<(SharedShape, f64)> {
    let params = VHACDParameters {
        max_convex_hulls: PIECES,
        resolution: RESOLUTION,
        ..VHACDParameters::default()
    };
    let shape = SharedShape::convex_decomposition_with_params(vertices, triangles, &params);
    if shape.as_compound().is_none_or(|c| c.shapes().is_empty()) {
        return None;
    }
    let dilation = decomposition_dilation(vertices, triangles, &shape, MAX_DILATION);
    (dilation <= MAX_DILATION).then_some((shape, dilation))
}

/// The radius by which the pieces of `shape` (a compound of convex pieces) must be
/// dilated so that their union holds every point of the surface of the mesh of `vertices`
/// and `triangles`. A triangle whose
/// three corners lie within `d` of one piece lies wholly within `d` of it (the distance
/// to a convex set is convex); a triangle that no piece holds so is split in four, down
/// to edges of 4 mm, where every point lies within `edge / sqrt(3)`
/// of a corner and so within that much more of the union (distances are 1-Lipschitz).
///
/// The search stops once the radius exceeds `limit`, or after
/// [`WORK`] subtriangles, returning infinity (the pieces will not be used).
pub fn decomposition_dilation(
    vertices: &[Vector],
    triangles: &[[u32; 3]],
    shape: &SharedShape,
    limit: f64,
) -> f64 {
    let Some(compound) = shape.as_compound() else {
        return 0.0;
    };
    let pieces = compound.shapes();
    let boxes: Vec<_> = pieces
        .iter()
        .map(|(pose, piece)| piece.compute_aabb(pose))
        .collect();
    // Each piece's face planes `(normal, offset)` in the compound's frame: a point on
    // the inner side of all of them (within `INSIDE`) is in the piece, without a GJK
    // query; it then counts as `INSIDE` away.
    const INSIDE: f64 = 1e-9;
    let planes: Vec<Vec<(Vector, f64)>> = pieces
        .iter()
        .map(|(pose, piece)| {
            let hull = piece
                .as_convex_polyhedron()
                .expect("decomposed pieces are convex polyhedra");
            hull.faces()
                .iter()
                .map(|f| {
                    let v = hull.points()
                        [hull.vertices_adj_to_face()[f.first_vertex_or_edge as usize] as usize];
                    let n = pose.rotation * f.normal;
                    (n, n.dot(pose.transform_point(v)))
                })
                .collect()
        })
        .collect();
    let to = |k: usize, p: &Vector| {
        if planes[k].iter().all(|(n, o)| n.dot(*p) - o <= INSIDE) {
            INSIDE
        } else {
            pieces[k].1.distance_to_point(&pieces[k].0, *p, true)
        }
    };
    // The nearest piece and its distance, boxes (lower bounds) first.
    let nearest = |p: &Vector| -> (usize, f64) {
        let mut order: Vec<(f64, usize)> = boxes
            .iter()
            .enumerate()
            .map(|(k, b)| (b.distance_to_local_point(*p, true), k))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = (order[0].1, f64::INFINITY);
        for (lower, k) in order {
            if lower >= best.1 {
                break;
            }
            let d = to(k, p);
            if d < best.1 {
                best = (k, d);
            }
        }
        best
    };
    let corners: Vec<(usize, f64)> = vertices.iter().map(nearest).collect();
    let mut worst: f64 = 0.0;
    let mut work = 0;
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let mut stack = vec![(
            [vertices[a], vertices[b], vertices[c]],
            [corners[a], corners[b], corners[c]],
        )];
        while let Some((p, n)) = stack.pop() {
            // No bound can beat the corners' own distances to the union.
            let floor = n.iter().map(|c| c.1).fold(0.0, f64::max);
            // The best of the corners' nearest pieces for the whole (sub)triangle.
            let one = n
                .iter()
                .map(|&(k, _)| {
                    (0..3)
                        .map(|i| if n[i].0 == k { n[i].1 } else { to(k, &p[i]) })
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            let edge = (p[0] - p[1])
                .length()
                .max((p[1] - p[2]).length())
                .max((p[2] - p[0]).length());
            let bound = one.min(floor + edge / 3f64.sqrt());
            if bound <= worst || bound <= floor + 1e-4 || edge <= STEP {
                worst = worst.max(bound);
                if worst > limit {
                    return f64::INFINITY;
                }
                continue;
            }
            work += 1;
            if work > WORK {
                return f64::INFINITY;
            }
            let mid = [
                (p[0] + p[1]) / 2.0,
                (p[1] + p[2]) / 2.0,
                (p[2] + p[0]) / 2.0,
            ];
            let nm = mid.map(|m| nearest(&m));
            stack.push(([p[0], mid[0], mid[2]], [n[0], nm[0], nm[2]]));
            stack.push(([mid[0], p[1], mid[1]], [nm[0], n[1], nm[1]]));
            stack.push(([mid[2], mid[1], p[2]], [nm[2], nm[1], n[2]]));
            stack.push((mid, nm));
        }
    }
    worst
}
