//! Convex hulls of meshes for collision queries: bounded in size, and dilated so that
//! they contain the whole mesh by construction.
//!
//! A distance query against a convex polyhedron costs time in proportion to its vertex
//! count (the support function scans them), and a vendor mesh's hull can have thousands.
//! [`bounded_hull`] keeps at most `max_vertices` of them, chosen greedily (each round
//! adds, for every face of the current hull, the vertex of the full hull farthest above
//! it, farthest first: quickhull stopped early), and measures the dilation: the largest
//! distance of any mesh vertex outside the kept hull `S`, exactly (point-to-triangle
//! distances to `S`'s faces for every vertex that is not strictly inside all of `S`'s face
//! planes). The collision body is `S` dilated by that distance (a round convex shape, the
//! Minkowski sum of `S` and a ball): every mesh vertex lies in it, so, being convex, it
//! holds the whole mesh, and a distance to it is the distance to `S` minus the dilation.
//!
//! Metres throughout; points in the mesh's own frame.

use parry3d_f64::math::Vector;

/// How many vertices a collision hull keeps at most, unless told otherwise: distance
/// queries stay fast, and on the shared arms' meshes the dilation stays near a
/// millimetre (see the benchmark `load`).
pub const DEFAULT_HULL_VERTICES: usize = 256;

/// `vertices` as a hull's vertex cap, when it is one (at least 4, the fewest of a solid),
/// else a message saying so.
pub fn vertex_cap(vertices: usize) -> Result<usize, String> {
    if vertices >= 4 {
        Ok(vertices)
    } else {
        Err(format!("{vertices}: a hull needs at least 4 vertices"))
    }
}

/// How far above a face plane (metres) a point must be to count as outside it: far more
/// than the rounding of the plane evaluation for coordinates of a few metres.
const PLANE_TOLERANCE: f64 = 1e-12;

/// A convex hull for collision queries.
#[derive(Clone, Debug)]
pub struct BoundedHull {
    /// The kept vertices: a subset of the full hull's.
    pub points: Vec<Vector>,
    /// Their hull's triangles, wound counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Vertices of the full convex hull of the mesh.
    pub full_vertices: usize,
    /// The largest distance of a mesh vertex outside the kept hull, metres (0 when none
    /// is outside): the radius the hull is dilated by.
    pub dilation: f64,
}

/// The convex hull of `vertices` reduced to at most `max_vertices` (at least 4) of its
/// own vertices, with its dilation; `None` when the vertices span no area.
pub fn bounded_hull(vertices: &[Vector], max_vertices: usize) -> Option<BoundedHull> {
    let max_vertices = max_vertices.max(4);
    let scale = vertices
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let built = quickhull(vertices, 1e-10 * (1.0 + scale), max_vertices)
        .or_else(|| parry_hull(vertices, max_vertices))?;
    let full_vertices = built.full.0.len();
    let (points, triangles) = built.bounded.unwrap_or(built.full);
    let dilation = dilation(vertices, &points, &triangles);
    Some(BoundedHull {
        points,
        triangles,
        full_vertices,
        dilation,
    })
}

/// The fallback where [`quickhull`] gives up (flat or otherwise degenerate input):
/// parry's hull (a flat hull for a plate), bounded by keeping the extreme points along
/// `max_vertices` directions spread over the sphere. `None` when the points span no area.
fn parry_hull(vertices: &[Vector], max_vertices: usize) -> Option<Built> {
    let area = |(points, triangles): &Mesh| {
        triangles.iter().any(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            (b - a).cross(c - a).length() > 0.0
        })
    };
    let full = parry3d_f64::transformation::try_convex_hull(vertices).ok()?;
    if !area(&full) {
        return None;
    }
    if full.0.len() <= max_vertices {
        return Some(Built {
            full,
            bounded: None,
        });
    }
    // Directions on a Fibonacci sphere; each one's extreme point is a hull vertex.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut kept: Vec<Vector> = Vec::with_capacity(max_vertices.min(full.0.len()));
    for k in 0..max_vertices {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / max_vertices as f64;
        let r = (1.0 - z * z).sqrt();
        let a = golden * k as f64;
        let d = Vector::new(r * a.cos(), r * a.sin(), z);
        let best = full
            .0
            .iter()
            .copied()
            .max_by(|p, q| p.dot(d).total_cmp(&q.dot(d)))?;
        if !kept.contains(&best) {
            kept.push(best);
        }
    }
    let bounded = parry3d_f64::transformation::try_convex_hull(&kept).ok()?;
    Some(Built {
        bounded: area(&bounded).then_some(bounded),
        full,
    })
}

/// A face plane: unit outward normal and offset, `height(p) = n . p - d`.
#[derive(Clone, Copy, Debug)]
struct Plane {
    normal: Vector,
    offset: f64,
}

impl Plane {
    /// The plane of triangle `t` of `points` (counter-clockwise seen from outside); `None`
    /// for a degenerate triangle.
    fn of(points: &[Vector], t: &[u32; 3]) -> Option<Plane> {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = (b - a).cross(c - a);
        let length = n.length();
        if length <= 0.0 || !length.is_finite() {
            return None;
        }
        let normal = n / length;
        Some(Plane {
            normal,
            offset: normal.dot(a),
        })
    }

    fn height(&self, p: Vector) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// A hull as its own points and triangles (indices into them).
type Mesh = (Vec<Vector>, Vec<[u32; 3]>);

/// What [`quickhull`] built: the full hull, and the hull when it first had the bounded
/// number of vertices (`None` when the full hull has no more).
struct Built {
    full: Mesh,
    bounded: Option<Mesh>,
}

/// A face of the hull under construction: corners (counter-clockwise seen from outside),
/// the face across each edge `(v[i], v[i + 1])`, the plane, and the points above it.
struct Face {
    v: [u32; 3],
    across: [usize; 3],
    plane: Plane,
    /// The first of the points above this face (the rest follow in [`Outside::next`]).
    outside: u32,
    /// The point farthest above the plane, and its height.
    top: Option<(f64, u32)>,
    alive: bool,
}

/// No point: the end of a list of outside points.
const NONE: u32 = u32::MAX;

/// The points above each face, as linked lists through the points (each point is above
/// at most one face at a time), so assigning them allocates nothing.
struct Outside {
    next: Vec<u32>,
}

impl Face {
    fn new(points: &[Vector], v: [u32; 3], across: [usize; 3]) -> Option<Face> {
        Some(Face {
            v,
            across,
            plane: Plane::of(points, &v)?,
            outside: NONE,
            top: None,
            alive: true,
        })
    }
}

/// A horizon edge: `(a, b)` of a visible face, and the hidden face across it with the
/// index of the edge there.
struct Horizon {
    a: u32,
    b: u32,
    hidden: usize,
    edge: usize,
}

/// Quickhull (Barber, Dobkin and Huhdanpaa, 1996) that always adds the point farthest
/// above any face next, so that stopping after `bound` vertices leaves a good small hull:
/// the full hull of `points`, and the hull at `bound` vertices when the full one has
/// more. Points within `eps` above a face are not added (the dilation accounts for
/// them), so every added point stands clear of the faces it replaces. `None` when the
/// points span no volume or the construction meets a configuration it cannot resolve.
fn quickhull(points: &[Vector], eps: f64, bound: usize) -> Option<Built> {
    let simplex = initial_simplex(points, eps)?;
    let mut faces: Vec<Face> = Vec::new();
    let [a, b, c, d] = simplex;
    for v in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
        faces.push(Face::new(points, v, [usize::MAX; 3])?);
    }
    link_initial(&mut faces);
    let all: Vec<u32> = (0..points.len() as u32)
        .filter(|i| !simplex.contains(i))
        .collect();
    let mut outside = Outside {
        next: vec![NONE; points.len()],
    };
    assign(points, &all, &mut faces, 0..4, &mut outside, eps);
    let mut queue = std::collections::BinaryHeap::new();
    for (f, face) in faces.iter().enumerate() {
        if let Some((h, _)) = face.top {
            queue.push(Ranked(h, f));
        }
    }
    let mut vertices = 4;
    let mut bounded = None;
    let mut visible = Vec::new();
    let mut horizon = Vec::new();
    let mut orphans = Vec::new();
    while let Some(Ranked(_, f)) = queue.pop() {
        let Some((_, apex)) = faces[f].top.filter(|_| faces[f].alive) else {
            continue;
        };
        let p = points[apex as usize];
        if vertices == bound && bounded.is_none() {
            bounded = Some(collect(points, &faces));
        }
        visible.clear();
        horizon.clear();
        find_horizon(&mut faces, f, p, 1e-3 * eps, &mut visible, &mut horizon);
        // The horizon must be one closed loop.
        let loop_ok = horizon.len() >= 3
            && (0..horizon.len()).all(|i| horizon[i].b == horizon[(i + 1) % horizon.len()].a);
        if !loop_ok {
            return None;
        }
        let first = faces.len();
        for h in &horizon {
            faces.push(Face::new(
                points,
                [h.a, h.b, apex],
                [h.hidden, usize::MAX, usize::MAX],
            )?);
        }
        let count = horizon.len();
        for (k, h) in horizon.iter().enumerate() {
            let face = first + k;
            faces[h.hidden].across[h.edge] = face;
            faces[face].across[1] = first + (k + 1) % count;
            faces[face].across[2] = first + (k + count - 1) % count;
        }
        orphans.clear();
        for &v in &visible {
            let mut i = faces[v].outside;
            while i != NONE {
                if i != apex {
                    orphans.push(i);
                }
                i = outside.next[i as usize];
            }
        }
        let new_faces = first..faces.len();
        assign(
            points,
            &orphans,
            &mut faces,
            new_faces.clone(),
            &mut outside,
            eps,
        );
        for nf in new_faces {
            if let Some((h, _)) = faces[nf].top {
                queue.push(Ranked(h, nf));
            }
        }
        vertices += 1;
    }
    if !closed(&faces) {
        return None;
    }
    let full = collect(points, &faces);
    Some(Built {
        bounded: bounded.filter(|_| full.0.len() > bound),
        full,
    })
}

/// A face index ranked by the height of its farthest outside point (ties: lower index).
struct Ranked(f64, usize);

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(other.1.cmp(&self.1))
    }
}

/// Four points spanning a tetrahedron of some volume: the two farthest apart along an
/// axis, the one farthest from their line, the one farthest from their plane; ordered so
/// that the fourth lies below the plane of the first three (counter-clockwise).
fn initial_simplex(points: &[Vector], eps: f64) -> Option<[u32; 4]> {
    let extreme = |d: Vector, sign: f64| {
        (0..points.len())
            .max_by(|&i, &j| (sign * points[i].dot(d)).total_cmp(&(sign * points[j].dot(d))))
    };
    let (i0, i1) = [Vector::X, Vector::Y, Vector::Z]
        .iter()
        .filter_map(|&axis| Some((extreme(axis, -1.0)?, extreme(axis, 1.0)?)))
        .max_by(|a, b| {
            let length = |&(i, j): &(usize, usize)| (points[j] - points[i]).length();
            length(a).total_cmp(&length(b))
        })?;
    let (p0, p1) = (points[i0], points[i1]);
    let line = (p1 - p0).try_normalize()?;
    let off_line = |q: Vector| {
        let w = q - p0;
        (w - line * w.dot(line)).length()
    };
    let i2 =
        (0..points.len()).max_by(|&i, &j| off_line(points[i]).total_cmp(&off_line(points[j])))?;
    if off_line(points[i2]) <= eps {
        return None;
    }
    let normal = (p1 - p0).cross(points[i2] - p0).normalize();
    let off_plane = |q: Vector| normal.dot(q - p0);
    let i3 = (0..points.len()).max_by(|&i, &j| {
        off_plane(points[i])
            .abs()
            .total_cmp(&off_plane(points[j]).abs())
    })?;
    let height = off_plane(points[i3]);
    if height.abs() <= eps {
        return None;
    }
    let ids = [i0, i1, i2, i3].map(|i| i as u32);
    Some(if height < 0.0 {
        ids
    } else {
        [ids[0], ids[2], ids[1], ids[3]]
    })
}

/// Links the four faces of the initial tetrahedron across their shared edges.
fn link_initial(faces: &mut [Face]) {
    for f in 0..faces.len() {
        for e in 0..3 {
            let (a, b) = (faces[f].v[e], faces[f].v[(e + 1) % 3]);
            for g in 0..faces.len() {
                for k in 0..3 {
                    if faces[g].v[k] == b && faces[g].v[(k + 1) % 3] == a {
                        faces[f].across[e] = g;
                    }
                }
            }
        }
    }
}

/// Gives each of `candidates` to the face of `among` it is farthest above (by more than
/// `eps`); the others are inside and dropped.
fn assign(
    points: &[Vector],
    candidates: &[u32],
    faces: &mut [Face],
    among: std::ops::Range<usize>,
    outside: &mut Outside,
    eps: f64,
) {
    for &i in candidates {
        let p = points[i as usize];
        let mut best = (eps, usize::MAX);
        for f in among.clone() {
            let h = faces[f].plane.height(p);
            if h > best.0 {
                best = (h, f);
            }
        }
        if best.1 != usize::MAX {
            let face = &mut faces[best.1];
            outside.next[i as usize] = face.outside;
            face.outside = i;
            if face.top.is_none_or(|(h, _)| best.0 > h) {
                face.top = Some((best.0, i));
            }
        }
    }
}

/// The faces visible from `p` (connected to `face`, with `p` above their plane by more
/// than `rounding`) and the horizon: the edges between visible and hidden faces, in counter-clockwise order
/// around the visible region (the depth-first walk of Gregorius, "Implementing
/// Quickhull", 2014, with an explicit stack). Visible faces are marked dead.
fn find_horizon(
    faces: &mut [Face],
    face: usize,
    p: Vector,
    rounding: f64,
    visible: &mut Vec<usize>,
    horizon: &mut Vec<Horizon>,
) {
    // Each entry: a visible face, the edge it was entered by, and how many of its other
    // edges are done.
    let mut stack: Vec<(usize, Option<usize>, usize)> = vec![(face, None, 0)];
    faces[face].alive = false;
    visible.push(face);
    while let Some(top) = stack.last_mut() {
        let (f, entered_by, done) = *top;
        let edges = if entered_by.is_some() { 2 } else { 3 };
        if done == edges {
            stack.pop();
            continue;
        }
        top.2 += 1;
        let e = entered_by.map_or(done, |entry| (entry + 1 + done) % 3);
        let next = faces[f].across[e];
        if !faces[next].alive {
            continue; // visible already
        }
        let Some(edge_there) = (0..3).find(|&k| faces[next].across[k] == f) else {
            continue;
        };
        // Visible when `p` is above the plane by more than rounding: a face left standing
        // with `p` clearly above it would make a reflex edge with the new faces, one
        // decided by rounding noise (a coplanar neighbour) could split the visible region.
        if faces[next].plane.height(p) > rounding {
            faces[next].alive = false;
            visible.push(next);
            stack.push((next, Some(edge_there), 0));
        } else {
            horizon.push(Horizon {
                a: faces[f].v[e],
                b: faces[f].v[(e + 1) % 3],
                hidden: next,
                edge: edge_there,
            });
        }
    }
}

/// The live faces as a compact mesh: the points they use and their triangles.
fn collect(points: &[Vector], faces: &[Face]) -> Mesh {
    let mut index = vec![u32::MAX; points.len()];
    let mut used = Vec::new();
    let mut triangles = Vec::new();
    for face in faces.iter().filter(|f| f.alive) {
        triangles.push(face.v.map(|i| {
            if index[i as usize] == u32::MAX {
                index[i as usize] = used.len() as u32;
                used.push(points[i as usize]);
            }
            index[i as usize]
        }));
    }
    (used, triangles)
}

/// True when every live face's neighbour across each edge is live and has that edge the
/// other way round: the faces form a closed surface.
fn closed(faces: &[Face]) -> bool {
    faces.iter().filter(|f| f.alive).all(|f| {
        (0..3).all(|e| {
            let g = &faces[f.across[e]];
            let (a, b) = (f.v[e], f.v[(e + 1) % 3]);
            g.alive && (0..3).any(|k| g.v[k] == b && g.v[(k + 1) % 3] == a)
        })
    })
}

/// The largest distance of any of `vertices` outside the convex polyhedron with the
/// counter-clockwise `triangles` of `points` (0 when all are inside).
pub fn dilation(vertices: &[Vector], points: &[Vector], triangles: &[[u32; 3]]) -> f64 {
    // Each triangle with its plane (degenerate ones bound nothing and are left out); the
    // planes also as columns, for a quick test that vectorises.
    let faces: Vec<(Plane, [Vector; 3])> = triangles
        .iter()
        .filter_map(|t| Some((Plane::of(points, t)?, t.map(|i| points[i as usize]))))
        .collect();
    let column = |f: fn(&Plane) -> f64| -> Vec<f64> { faces.iter().map(|(p, _)| f(p)).collect() };
    let (nx, ny, nz, offset) = (
        column(|p| p.normal.x),
        column(|p| p.normal.y),
        column(|p| p.normal.z),
        column(|p| p.offset),
    );
    let mut worst: f64 = 0.0;
    let mut heights = vec![0.0; faces.len()];
    for &v in vertices {
        // A point strictly inside every face plane is inside the polyhedron. (No early
        // exit: the whole loop vectorises, and most points are inside.)
        let mut above = false;
        for k in 0..faces.len() {
            heights[k] = nx[k] * v.x + ny[k] * v.y + nz[k] * v.z - offset[k];
            above |= heights[k] > -PLANE_TOLERANCE;
        }
        if !above {
            continue;
        }
        // Otherwise its nearest point lies on a face whose plane it is not strictly inside
        // (the direction to it is in the cone of the normals of the faces there), so the
        // minimum over those faces is its distance. (For a point inside but within the
        // tolerance of a plane this is at most the tolerance beyond the truth: still
        // conservative.)
        let mut d = f64::INFINITY;
        for (k, h) in heights.iter().enumerate() {
            if *h > -PLANE_TOLERANCE {
                let [a, b, c] = faces[k].1;
                d = d.min(point_triangle_distance(v, a, b, c));
            }
        }
        if d.is_finite() {
            worst = worst.max(d);
        }
    }
    worst
}

/// The distance from `p` to the triangle `a b c` (Ericson, *Real-Time Collision
/// Detection*, 5.1.5: the closest point by Voronoi regions).
pub fn point_triangle_distance(p: Vector, a: Vector, b: Vector, c: Vector) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return (p - (a + ab * t)).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return (p - (a + ac * t)).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * t)).length();
    }
    let denominator = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denominator, vc * denominator);
    (p - (a + ab * v + ac * w)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_triangle_distance_matches_hand_worked_regions() {
        let (a, b, c) = (
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
        );
        // Above the interior: the height.
        assert!((point_triangle_distance(Vector::new(0.2, 0.2, 0.5), a, b, c) - 0.5).abs() < 1e-15);
        // Beyond vertex a.
        let d = point_triangle_distance(Vector::new(-1.0, -1.0, 0.0), a, b, c);
        assert!((d - 2f64.sqrt()).abs() < 1e-15);
        // Beside edge bc: distance to the line x + y = 1.
        let d = point_triangle_distance(Vector::new(1.0, 1.0, 0.0), a, b, c);
        assert!((d - 0.5f64.sqrt()).abs() < 1e-15);
        // Below edge ab, raised.
        let d = point_triangle_distance(Vector::new(0.5, -0.3, 0.4), a, b, c);
        assert!((d - 0.5).abs() < 1e-15);
    }

    /// Points on a sphere of radius 1 (a UV grid).
    fn sphere(rings: usize, sectors: usize) -> Vec<Vector> {
        let mut points = vec![Vector::new(0.0, 0.0, 1.0), Vector::new(0.0, 0.0, -1.0)];
        for i in 1..rings {
            let theta = std::f64::consts::PI * i as f64 / rings as f64;
            for j in 0..sectors {
                let phi = std::f64::consts::TAU * j as f64 / sectors as f64;
                points.push(Vector::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
            }
        }
        points
    }

    /// Checks a hull of `points`: closed, at most `bound` vertices, and every point within
    /// the dilation by parry's point query (to its GJK's accuracy, a few 1e-7 m).
    fn check(points: &[Vector], bound: usize) -> BoundedHull {
        use parry3d_f64::query::PointQuery;
        let hull = bounded_hull(points, bound).unwrap();
        assert!(hull.points.len() <= bound.max(4));
        let shape = parry3d_f64::shape::ConvexPolyhedron::from_convex_mesh(
            hull.points.clone(),
            &hull.triangles,
        )
        .expect("a closed convex mesh");
        for p in points {
            let d = shape.distance_to_local_point(*p, true);
            assert!(d <= hull.dilation + 1e-6, "{d} > {}", hull.dilation);
        }
        hull
    }

    #[test]
    fn coplanar_and_cocircular_points_give_a_valid_hull() {
        // A cube's surface sampled on a grid: every point but the corners is coplanar
        // with a face; the hull is the eight corners.
        let mut cube = Vec::new();
        for i in 0..=20 {
            for j in 0..=20 {
                let (a, b) = (i as f64 / 10.0 - 1.0, j as f64 / 10.0 - 1.0);
                for c in [-1.0, 1.0] {
                    cube.push(Vector::new(a, b, c));
                    cube.push(Vector::new(a, c, b));
                    cube.push(Vector::new(c, a, b));
                }
            }
        }
        let hull = check(&cube, 1000);
        assert_eq!(hull.full_vertices, 8);
        assert!(hull.dilation < 1e-9);
        // A cylinder: rings of cocircular points, flat caps with their centres.
        let mut cylinder = vec![Vector::new(0.0, 0.0, 0.0), Vector::new(0.0, 0.0, 0.5)];
        for k in 0..=10 {
            for j in 0..64 {
                let a = std::f64::consts::TAU * j as f64 / 64.0;
                cylinder.push(Vector::new(0.06 * a.cos(), 0.06 * a.sin(), 0.05 * k as f64));
            }
        }
        let hull = check(&cylinder, 1000);
        // The two rings at the ends; a point of a middle ring may be kept where it lay on
        // the hull as it grew (it is on the final hull's surface, so the hull is the same).
        assert!(
            (128..=200).contains(&hull.full_vertices),
            "{}",
            hull.full_vertices
        );
        assert!(hull.dilation < 1e-9);
        let bounded = check(&cylinder, 32);
        assert!(bounded.dilation > 0.0 && bounded.dilation < 0.01);
    }

    #[test]
    fn a_flat_plate_has_a_flat_hull() {
        let plate: Vec<Vector> = (0..50)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 50.0;
                Vector::new(0.3 * a.cos(), 0.2 * a.sin(), 0.0)
            })
            .collect();
        let hull = bounded_hull(&plate, 128).unwrap();
        assert!(hull.dilation < 1e-9, "{}", hull.dilation);
        assert!(bounded_hull(&[Vector::ZERO, Vector::X, Vector::X * 2.0], 8).is_none());
    }

    #[test]
    fn random_clouds_give_closed_hulls_that_hold_every_point() {
        let mut seed = 7u64;
        let mut unit = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [10, 100, 3000] {
            let cloud: Vec<Vector> = (0..n)
                .map(|_| Vector::new(unit() - 0.5, 2.0 * unit() - 1.0, 0.1 * unit()))
                .collect();
            let full = check(&cloud, usize::MAX);
            assert!(full.dilation < 1e-9, "{n}: {}", full.dilation);
            check(&cloud, 16);
        }
    }

    #[test]
    fn a_small_hull_is_kept_whole_with_no_dilation() {
        let cube: Vec<Vector> = (0..8)
            .map(|k| {
                Vector::new(
                    if k & 1 == 0 { -1.0 } else { 1.0 },
                    if k & 2 == 0 { -1.0 } else { 1.0 },
                    if k & 4 == 0 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let mut points = cube.clone();
        points.push(Vector::new(0.1, 0.2, 0.3)); // inside
        let hull = bounded_hull(&points, 64).unwrap();
        assert_eq!(hull.full_vertices, 8);
        assert_eq!(hull.points.len(), 8);
        assert!(hull.dilation < 1e-12, "{}", hull.dilation);
    }

    #[test]
    fn a_bounded_sphere_hull_keeps_at_most_n_vertices_and_covers_every_point() {
        let points = sphere(40, 80);
        let hull = bounded_hull(&points, 64).unwrap();
        assert_eq!(hull.full_vertices, points.len());
        assert!(hull.points.len() <= 64);
        // Every point within the dilation of the kept hull: by its own measure, and by
        // parry's distance to the convex polyhedron (a second algorithm).
        let shape = parry3d_f64::shape::ConvexPolyhedron::from_convex_mesh(
            hull.points.clone(),
            &hull.triangles,
        )
        .unwrap();
        use parry3d_f64::query::PointQuery;
        let mut largest: f64 = 0.0;
        for p in &points {
            let d = shape.distance_to_local_point(*p, true);
            assert!(d <= hull.dilation + 1e-9, "{d} > {}", hull.dilation);
            largest = largest.max(d);
        }
        // The dilation is the largest distance itself, not a loose bound.
        assert!(
            hull.dilation - largest < 1e-9,
            "{} vs {largest}",
            hull.dilation
        );
        // A 64-vertex hull of a unit sphere comes within a few centimetres of it: the
        // inscribed polytope's sagitta, 1 - cos(angle to the nearest kept vertex).
        assert!(
            hull.dilation > 0.005 && hull.dilation < 0.08,
            "{}",
            hull.dilation
        );
    }
}
