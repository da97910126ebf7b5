//! The nearest of a growing set of joint-space points by the Euclidean distance (as VAMP's
//! search measures it): a scan of every point while the set is small, a k-d tree (the
//! `kdtree` crate) once it passes [`TREE_FROM`] points, so that a search stays fast at
//! tens of thousands of nodes.
//!
//! The search measured its nodes and steps by the largest change of any joint before.
//! The Euclidean distance, with the same step of 1, takes 36% (UR5) and 12% (Panda)
//! fewer instructions over all of MotionBenchMaker's cages, and 5% and 8% fewer over
//! every 5th problem (callgrind, the `mbm` bench); the 95th percentile of the UR5's
//! cages fell from about 31 ms to 6-10 ms.
//!
//! Both give the nearest point exactly. Between points at the same distance the scan
//! gives the first added; the tree gives one of them, the same one for the same points
//! added in the same order. Units are those of the joints (rad, m).

use kdtree::KdTree;

/// Points from which on the nearest is found by the k-d tree. Below it the scan (which
/// stops each distance once it passes the best so far) is kept, so small searches, such
/// as MotionBenchMaker's (under 64 nodes), run as before. Measured (`cargo bench -p
/// loadplan-planner --bench nearest`, 6 joints, this 2-core VM): the tree answers in
/// 1.8 µs against the scan's 13 µs at 1,000 points, 3.3 against 80 µs at 10,000, and
/// 24 against 319 µs at 50,000.
pub const TREE_FROM: usize = 512;

/// Points in a leaf of the k-d tree.
const LEAF: usize = 16;

/// Joint-space points, in the order added, and the index that finds the nearest.
#[derive(Clone)]
pub struct Nearest {
    points: Vec<Vec<f64>>,
    tree: Option<KdTree<f64, usize, Vec<f64>>>,
}

impl Nearest {
    /// An empty set.
    pub fn new() -> Nearest {
        Nearest {
            points: Vec::new(),
            tree: None,
        }
    }

    /// Adds `q` (finite joint values); its index, counted from 0 in the order added.
    pub fn push(&mut self, q: Vec<f64>) -> usize {
        let index = self.points.len();
        if let Some(tree) = &mut self.tree {
            tree.add(q.clone(), index)
                .expect("joint values are finite and of one dimension");
        }
        self.points.push(q);
        if self.tree.is_none() && self.points.len() >= TREE_FROM {
            let mut tree = KdTree::with_capacity(self.points[0].len(), LEAF);
            for (i, p) in self.points.iter().enumerate() {
                tree.add(p.clone(), i)
                    .expect("joint values are finite and of one dimension");
            }
            self.tree = Some(tree);
        }
        index
    }

    /// How many points there are.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The point of index `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.points[i]
    }

    /// The index of the point nearest `q` and its [`distance`]; `(0, inf)` when there is
    /// none.
    pub fn nearest(&self, q: &[f64]) -> (usize, f64) {
        match &self.tree {
            Some(tree) => tree
                .nearest(q, 1, &squared)
                .expect("joint values are finite and of the points' dimension")
                .first()
                .map_or((0, f64::INFINITY), |&(d, &i)| (i, d.sqrt())),
            None => scan(&self.points, q),
        }
    }
}

impl Default for Nearest {
    fn default() -> Self {
        Nearest::new()
    }
}

/// The Euclidean distance between the joint-space points `a` and `b`.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    squared(a, b).sqrt()
}

/// The square of [`distance`], its terms summed joint by joint.
fn squared(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The first of the points nearest `q` and its distance, by looking at every point (each
/// sum stops once it passes the best so far).
pub fn scan(points: &[Vec<f64>], q: &[f64]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, node) in points.iter().enumerate() {
        let mut d = 0.0_f64;
        for (x, y) in node.iter().zip(q) {
            d += (x - y) * (x - y);
            if d >= best.1 {
                break;
            }
        }
        if d < best.1 {
            best = (i, d);
        }
    }
    (best.0, best.1.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn points(n: usize, rng: &mut rand::rngs::Xoshiro256PlusPlus) -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| (0..6).map(|_| rng.random_range(-3.0..=3.0)).collect())
            .collect()
    }

    #[test]
    fn the_tree_finds_what_the_scan_finds() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
        let all = points(20_000, &mut rng);
        let mut set = Nearest::new();
        for (k, p) in all.iter().enumerate() {
            assert_eq!(set.push(p.clone()), k);
            // Queries below the tree's size, at it, and well past it.
            if matches!(k + 1, 10 | 511 | 512 | 513 | 2_000 | 20_000) {
                assert_eq!(set.tree.is_some(), k + 1 >= TREE_FROM);
                for q in points(200, &mut rng) {
                    let (i, d) = set.nearest(&q);
                    let (j, e) = scan(&all[..=k], &q);
                    assert_eq!(d, e, "{} points", k + 1);
                    assert_eq!(distance(set.point(i), &q), d);
                    assert_eq!(i, j, "no two points are equally near here");
                }
            }
        }
        assert_eq!(set.len(), 20_000);
    }

    #[test]
    fn the_scan_gives_the_first_of_equals() {
        let mut set = Nearest::new();
        assert_eq!(set.nearest(&[0.0]), (0, f64::INFINITY));
        for x in [2.0, -1.0, 1.0] {
            set.push(vec![x]);
        }
        assert_eq!(set.nearest(&[0.0]), (1, 1.0));
    }
}
