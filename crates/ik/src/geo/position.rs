//! Where three joints put one point, in closed form: the joint angles `(q1, q2, q3)` with
//! `E1(q1) E2(q2) E3(q3) w = p`, where `E_i` turns about joint `i`'s axis line (through
//! `origin[i]` along `direction[i]`) and `w` is a point the three joints carry (the wrist
//! centre of a spherical wrist). Four arrangements of the axes have a closed form by
//! subproblems ([`crate::subproblems`]), each with up to four solutions:
//!
//! - axes 2 and 3 parallel: the component of `w` along them is kept by joints 2 and 3,
//!   which gives `q1` (subproblem 4); the distance from axis 2 then gives `q3`
//!   (subproblem 3) and the direction `q2` (subproblem 1);
//! - axes 1 and 2 meeting at `c`: joints 1 and 2 keep the distance from `c`, which gives
//!   `q3`; then `q1` and `q2` by subproblem 2;
//! - axes 2 and 3 meeting at `c`: likewise `q1` from the distance from `c`, then `q2` and
//!   `q3` by subproblem 2;
//! - axes 1 and 2 parallel: the component along them gives `q3`, the distance from axis 1
//!   gives `q2`, the direction `q1`.
//!
//! Frames: the chain's base frame; metres and radians.

use crate::analytic::closest_points;
use crate::subproblems::{Turn, Turns, angle_taking, rotate, turns_meeting, two_turns};
use k::nalgebra as na;

type V = na::Vector3<f64>;

/// How the first three axes lie, which chooses the closed form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Position {
    /// Axes 2 and 3 parallel (and apart).
    Parallel23,
    /// Axes 1 and 2 meet at this point (base frame, metres).
    Meet12(V),
    /// Axes 2 and 3 meet at this point (base frame, metres).
    Meet23(V),
    /// Axes 1 and 2 parallel (and apart).
    Parallel12,
}

impl Position {
    /// The arrangement of the axes `origin[0..3]`, `direction[0..3]` that carry `w`, to
    /// `tolerance` (metres; radians for directions), or why none of the four fits: every
    /// closed form needs the subproblems it uses not to degenerate (the point on an axis it
    /// turns about, two axes in one line).
    pub fn detect(origin: &[V], direction: &[V], w: &V, tolerance: f64) -> Result<Self, String> {
        let (o, z) = (origin, direction);
        let parallel = |a: usize, b: usize| z[a].cross(&z[b]).norm() <= tolerance;
        let across = |k: &V, x: V| (x - k * k.dot(&x)).norm();
        let meet = |a: usize, b: usize| {
            let (c, _, d) = closest_points(o[a], z[a], o[b], z[b]);
            (!parallel(a, b) && d <= tolerance).then_some(c)
        };
        // Joint 3 must move `w`, and no two of the axes may coincide.
        if across(&z[2], w - o[2]) <= tolerance {
            return Err("the point the first three joints carry is on axis 3".into());
        }
        if parallel(1, 2) && !parallel(0, 1) && across(&z[1], o[2] - o[1]) > tolerance {
            return Ok(Position::Parallel23);
        }
        if let Some(c) = meet(0, 1)
            && across(&z[2], c - o[2]) > tolerance
        {
            return Ok(Position::Meet12(c));
        }
        if let Some(c) = meet(1, 2)
            && across(&z[0], c - o[0]) > tolerance
        {
            return Ok(Position::Meet23(c));
        }
        if parallel(0, 1) && !parallel(1, 2) && across(&z[0], o[1] - o[0]) > tolerance {
            return Ok(Position::Parallel12);
        }
        Err("no two of axes 1, 2, 3 are parallel or meet".into())
    }

    /// What the arrangement is, in words, with the joints named by `names` (1-based
    /// numbers of the chain's joints 1, 2, 3).
    pub fn describe(&self, names: [usize; 3]) -> String {
        let pair = |a: usize, b: usize| (names[a].min(names[b]), names[a].max(names[b]));
        let ((a, b), how) = match self {
            Position::Parallel23 => (pair(1, 2), "parallel"),
            Position::Meet12(_) => (pair(0, 1), "meet"),
            Position::Meet23(_) => (pair(1, 2), "meet"),
            Position::Parallel12 => (pair(0, 1), "parallel"),
        };
        format!("axes {a} and {b} {how}")
    }

    /// Adds to `out` every `(q1, q2, q3)` (as turns: cosine and sine) with
    /// `E1(q1) E2(q2) E3(q3) w = p` (up to four), each with its branch (0 to 3: twice the
    /// index of the first angle found plus that of the second, so that a branch follows
    /// one continuous family of solutions as `w` and `p` move). Where an angle is free (a
    /// point on the axis it would be found from), `reference`'s is taken. `margins` gets,
    /// per branch, how far within reach it is: positive where it exists, negative (by how
    /// far its subproblems miss) where it does not; continuous while the first subproblem
    /// is within reach. With `only`, that branch is the only one added to `out`, and the
    /// margins of it and its partner (the branch sharing its first angle) the only ones
    /// set.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        o: &[V],
        z: &[V],
        w: &V,
        p: &V,
        reference: &[f64],
        only: Option<usize>,
        out: &mut Vec<(u8, [Turn; 3])>,
        margins: &mut [f64; 4],
    ) {
        let skip = |i: usize| only.is_some_and(|b| b / 2 != i);
        let left_out = |branch: usize| only.is_some_and(|b| b != branch);
        let law_of_cosines =
            |a: &V, b: &V, d: &V| 0.5 * (d.norm_squared() - a.norm_squared() - b.norm_squared());
        // Each branch is within reach as far as both of its subproblems are (a free angle's
        // margin is infinite: then only its first branch exists).
        let mut record = |i: usize, outer: f64, inner: f64| {
            margins[2 * i] = outer.min(inner);
            margins[2 * i + 1] = outer.min(inner);
        };
        match *self {
            Position::Parallel23 => {
                let across = |x: V| x - z[1] * x.dot(&z[1]);
                // h2 . E1(q1)^-1 p = h2 . w, with E1^-1 p - o1 = R(h1, -q1) (p - o1).
                let first = turns_meeting(&z[0], &(p - o[0]), &z[1], z[1].dot(&(w - o[0])))
                    .unwrap_or_else(|| Turns::one(-reference[0]));
                let (a, b) = (across(o[2] - o[1]), across(w - o[2]));
                record(0, first.margin, f64::INFINITY);
                record(1, first.margin, f64::INFINITY);
                for (i, minus_q1) in first.into_iter().enumerate() {
                    if skip(i) {
                        continue;
                    }
                    let p1 = o[0] + rotate(&z[0], &minus_q1, &(p - o[0]));
                    let d = across(p1 - o[1]);
                    let third = turns_meeting(&z[2], &b, &a, law_of_cosines(&a, &b, &d))
                        .unwrap_or_else(|| Turns::one(reference[2]));
                    record(i, first.margin, third.margin);
                    for (j, q3) in third.into_iter().enumerate() {
                        if left_out(2 * i + j) {
                            continue;
                        }
                        let elbow = a + rotate(&z[2], &q3, &b);
                        let q2 = angle_taking(&z[1], &elbow, &d)
                            .unwrap_or_else(|| Turn::new(reference[1]));
                        out.push(((2 * i + j) as u8, [minus_q1.inverse(), q2, q3]));
                    }
                }
            }
            Position::Meet12(c) => {
                let (a, b, d) = (o[2] - c, w - o[2], p - c);
                let third = turns_meeting(&z[2], &b, &a, law_of_cosines(&a, &b, &d))
                    .unwrap_or_else(|| Turns::one(reference[2]));
                record(0, third.margin, f64::INFINITY);
                record(1, third.margin, f64::INFINITY);
                for (i, q3) in third.into_iter().enumerate() {
                    if skip(i) {
                        continue;
                    }
                    // R(h1, q1) R(h2, q2) v = d, so R(h2, q2) v = R(h1, -q1) d.
                    let v = a + rotate(&z[2], &q3, &b);
                    let (pairs, n, margin) =
                        two_turns(&z[1], &v, &z[0], &d, reference[1], -reference[0]);
                    record(i, third.margin, margin);
                    for (j, &(q2, minus_q1)) in pairs[..n].iter().enumerate() {
                        if left_out(2 * i + j) {
                            continue;
                        }
                        out.push(((2 * i + j) as u8, [minus_q1.inverse(), q2, q3]));
                    }
                }
            }
            Position::Meet23(c) => {
                // |E1(q1)^-1 p - c| = |w - c|.
                let (a, b) = (o[0] - c, p - o[0]);
                let first = turns_meeting(&z[0], &b, &a, law_of_cosines(&a, &b, &(w - c)))
                    .unwrap_or_else(|| Turns::one(-reference[0]));
                record(0, first.margin, f64::INFINITY);
                record(1, first.margin, f64::INFINITY);
                for (i, minus_q1) in first.into_iter().enumerate() {
                    if skip(i) {
                        continue;
                    }
                    let d = a + rotate(&z[0], &minus_q1, &b);
                    // R(h2, q2) R(h3, q3) (w - c) = d.
                    let (pairs, n, margin) =
                        two_turns(&z[2], &(w - c), &z[1], &d, reference[2], -reference[1]);
                    record(i, first.margin, margin);
                    for (j, &(q3, minus_q2)) in pairs[..n].iter().enumerate() {
                        if left_out(2 * i + j) {
                            continue;
                        }
                        let arm = [minus_q1.inverse(), minus_q2.inverse(), q3];
                        out.push(((2 * i + j) as u8, arm));
                    }
                }
            }
            Position::Parallel12 => {
                let across = |x: V| x - z[0] * x.dot(&z[0]);
                // h1 . E3(q3) w = h1 . p: joints 1 and 2 keep the component along h1.
                let third = turns_meeting(&z[2], &(w - o[2]), &z[0], z[0].dot(&(p - o[2])))
                    .unwrap_or_else(|| Turns::one(reference[2]));
                let (a, d) = (across(o[1] - o[0]), across(p - o[0]));
                record(0, third.margin, f64::INFINITY);
                record(1, third.margin, f64::INFINITY);
                for (i, q3) in third.into_iter().enumerate() {
                    if skip(i) {
                        continue;
                    }
                    let v = o[2] + rotate(&z[2], &q3, &(w - o[2]));
                    let b = across(v - o[1]);
                    let second = turns_meeting(&z[1], &b, &a, law_of_cosines(&a, &b, &d))
                        .unwrap_or_else(|| Turns::one(reference[1]));
                    record(i, third.margin, second.margin);
                    for (j, q2) in second.into_iter().enumerate() {
                        if left_out(2 * i + j) {
                            continue;
                        }
                        let e = a + rotate(&z[1], &q2, &b);
                        let q1 =
                            angle_taking(&z[0], &e, &d).unwrap_or_else(|| Turn::new(reference[0]));
                        out.push(((2 * i + j) as u8, [q1, q2, q3]));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subproblems::screw;
    use crate::subproblems::tests::unit;
    use rand::{RngExt, SeedableRng};
    use std::f64::consts::PI;

    fn point(rng: &mut impl rand::Rng) -> V {
        unit(rng) * rng.random_range(0.1..0.8)
    }

    /// Three axes of each arrangement, at random: each solution found puts `w` on `p`,
    /// the angles that made `p` are among them, and each arrangement is detected as
    /// itself.
    #[test]
    fn each_arrangement_puts_the_point_where_it_must_be() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        for case in 0..4 {
            for _ in 0..200 {
                let mut z = [unit(&mut rng), unit(&mut rng), unit(&mut rng)];
                let mut o = [point(&mut rng), point(&mut rng), point(&mut rng)];
                match case {
                    0 => z[2] = -z[1],
                    1 => o[1] = o[0] + z[0] * 0.3,
                    2 => o[2] = o[1] + z[1] * 0.2,
                    _ => z[1] = z[0],
                }
                let w = point(&mut rng) + V::new(0.5, 0.0, 0.0);
                let kind = Position::detect(&o, &z, &w, 1e-9).unwrap();
                let expected = ["Parallel23", "Meet12", "Meet23", "Parallel12"][case];
                assert!(format!("{kind:?}").starts_with(expected), "{kind:?}");
                let q0: [f64; 3] = std::array::from_fn(|_| rng.random_range(-PI..PI));
                let place = |q: &[f64; 3]| {
                    (screw(&o[0], &z[0], q[0])
                        * screw(&o[1], &z[1], q[1])
                        * screw(&o[2], &z[2], q[2]))
                    .transform_point(&na::Point3::from(w))
                    .coords
                };
                let p = place(&q0);
                let mut found = Vec::new();
                kind.solve(&o, &z, &w, &p, &[0.0; 3], None, &mut found, &mut [0.0; 4]);
                assert!(found.len() <= 4);
                let found: Vec<(u8, [f64; 3])> = found
                    .iter()
                    .map(|(b, q)| (*b, q.map(|t| t.angle())))
                    .collect();
                for (_, q) in &found {
                    assert!(
                        (place(q) - p).norm() < 1e-9,
                        "{kind:?}: {}",
                        (place(q) - p).norm()
                    );
                }
                assert!(
                    found.iter().any(|(_, q)| q
                        .iter()
                        .zip(&q0)
                        .all(|(a, b)| crate::analytic::wrap(a - b).abs() < 1e-6)),
                    "{kind:?}: {q0:?} not among {found:?}"
                );
            }
        }
    }
}
