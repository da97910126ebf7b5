//! Support points of a convex polyhedron by hill climbing on its vertex graph, instead of
//! parry's scan of every vertex: what makes an exact distance query between two hulls of
//! hundreds of vertices cost in proportion to a path across them.
//!
//! Two vertices are neighbours when an edge of the hull's triangles joins them (parry's
//! edges, those inside merged coplanar faces included: about six per vertex, where the
//! vertices of a merged face, such as a cylinder's cap, would be dozens). On a convex
//! polyhedron a vertex that does not maximise `v . dir` always has a neighbour along an
//! edge that does better (the linear function rises along some edge of the vertex, as
//! the simplex method climbs), so climbing from any vertex to a better neighbour until
//! none is better ends at a maximiser: the same support value as the scan. Vertices on
//! no edge are never visited; they are not vertices of the hull. The climb starts from
//! the best of the six vertices farthest along the axes, or from where the last climb
//! ended ([`Climbing::support_from`]).

use parry3d_f64::math::Vector;
use parry3d_f64::shape::{ConvexPolyhedron, SupportMap};

/// A convex polyhedron's vertices with their neighbours, for [`SupportMap`] queries.
#[derive(Clone, Debug)]
pub struct Climbing {
    points: Vec<Vector>,
    /// The neighbours of vertex `i` are `neighbours[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The vertices farthest along +x, -x, +y, -y, +z, -z (of those on an edge).
    starts: [u32; 6],
}

impl Climbing {
    /// The climbing support map of `hull` (the same shape, in its own frame).
    pub fn new(hull: &ConvexPolyhedron) -> Self {
        let points = hull.points().to_vec();
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for edge in hull.edges() {
            let [a, b] = edge.vertices;
            if a != b && !lists[a as usize].contains(&b) {
                lists[a as usize].push(b);
                lists[b as usize].push(a);
            }
        }
        let mut offsets = Vec::with_capacity(points.len() + 1);
        let mut neighbours = Vec::new();
        offsets.push(0);
        for list in &lists {
            neighbours.extend_from_slice(list);
            offsets.push(neighbours.len() as u32);
        }
        let on_edge: Vec<u32> = (0..points.len() as u32)
            .filter(|&i| !lists[i as usize].is_empty())
            .collect();
        let farthest = |dir: Vector| {
            *on_edge
                .iter()
                .max_by(|&&a, &&b| {
                    points[a as usize]
                        .dot(dir)
                        .total_cmp(&points[b as usize].dot(dir))
                })
                .expect("a convex polyhedron has edges")
        };
        let starts = [
            Vector::X,
            -Vector::X,
            Vector::Y,
            -Vector::Y,
            Vector::Z,
            -Vector::Z,
        ]
        .map(farthest);
        Self {
            points,
            offsets,
            neighbours,
            starts,
        }
    }
}

impl Climbing {
    /// The support point toward `dir` (this shape's frame) and its vertex index, climbing
    /// from vertex `from` (one an earlier call returned: near the answer when the
    /// directions are near) or, with none, from the best of the six axis extremes. The
    /// support value is the scan's either way; where several vertices tie, which of them
    /// is returned depends on the start.
    pub fn support_from(&self, dir: Vector, from: Option<u32>) -> (Vector, u32) {
        let (mut best, mut best_dot) = match from {
            Some(v) => (v as usize, self.points[v as usize].dot(dir)),
            None => {
                let mut best = self.starts[0] as usize;
                let mut best_dot = self.points[best].dot(dir);
                for &s in &self.starts[1..] {
                    let d = self.points[s as usize].dot(dir);
                    if d > best_dot {
                        (best, best_dot) = (s as usize, d);
                    }
                }
                (best, best_dot)
            }
        };
        loop {
            let mut moved = false;
            let around = self.offsets[best] as usize..self.offsets[best + 1] as usize;
            for &n in &self.neighbours[around] {
                let d = self.points[n as usize].dot(dir);
                if d > best_dot {
                    (best, best_dot, moved) = (n as usize, d, true);
                }
            }
            if !moved {
                return (self.points[best], best as u32);
            }
        }
    }
}

impl SupportMap for Climbing {
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.support_from(dir, None).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_testkit::TestRng;
    use parry3d_f64::utils::point_cloud_support_point;

    /// The climb's support value equals the scan's on every direction drawn.
    fn agrees_with_the_scan(hull: &ConvexPolyhedron, rng: &mut TestRng) {
        let climbing = Climbing::new(hull);
        let mut last = None;
        for _ in 0..2000 {
            let dir = Vector::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let scan = point_cloud_support_point(dir, hull.points()).dot(dir);
            assert_eq!(climbing.local_support_point(dir).dot(dir), scan, "{dir:?}");
            // From the vertex the last direction ended at, as a warm start climbs.
            let (point, vertex) = climbing.support_from(dir, last);
            assert_eq!(point.dot(dir), scan, "{dir:?} from {last:?}");
            last = Some(vertex);
        }
        // The axes and their diagonals, where faces of a box tie.
        for x in [-1.0, 0.0, 1.0] {
            for y in [-1.0, 0.0, 1.0] {
                for z in [-1.0, 0.0, 1.0] {
                    let dir = Vector::new(x, y, z);
                    let scan = point_cloud_support_point(dir, hull.points()).dot(dir);
                    assert_eq!(climbing.local_support_point(dir).dot(dir), scan);
                }
            }
        }
    }

    #[test]
    fn climbing_finds_the_support_of_random_hulls() {
        let mut rng = TestRng::new(11);
        for n in [4, 8, 30, 300, 2000] {
            let points: Vec<Vector> = (0..n)
                .map(|_| {
                    Vector::new(
                        rng.range(-0.3, 0.2),
                        rng.range(-0.1, 0.4),
                        rng.range(0.0, 1.0),
                    )
                })
                .collect();
            let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
            agrees_with_the_scan(&hull, &mut rng);
        }
    }

    #[test]
    fn climbing_finds_the_support_of_a_box_with_points_on_its_faces_and_edges() {
        // A box whose faces are fans around their centres and whose edges are split at
        // their middles: coplanar triangles that parry merges, and vertices inside faces.
        let (a, b, c) = (0.4, 0.25, 0.1);
        let mut points = Vec::new();
        for x in [-a, 0.0, a] {
            for y in [-b, 0.0, b] {
                for z in [-c, 0.0, c] {
                    if [x == 0.0, y == 0.0, z == 0.0]
                        .iter()
                        .filter(|&&m| m)
                        .count()
                        < 3
                    {
                        points.push(Vector::new(x, y, z));
                    }
                }
            }
        }
        let mut rng = TestRng::new(12);
        let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        agrees_with_the_scan(&hull, &mut rng);
    }
}
