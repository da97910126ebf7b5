//! The geometric subproblems that the closed-form solvers ([`crate::ur`], [`crate::geo`])
//! reduce inverse kinematics to, after Paden and Kahan, in the numbering of IK-Geo (Elias
//! and Wen, "IK-Geo: Unified Robot Inverse Kinematics Using Subproblem Decomposition"):
//!
//! - subproblem 1, [`angle_taking`]: the turn about an axis that takes one vector onto
//!   another;
//! - subproblem 2, [`two_turns`]: the turns about two axes that take two vectors to a
//!   common one;
//! - subproblems 3 and 4, [`turns_meeting`]: the turns about an axis that give a turned
//!   vector a set component along another (subproblem 3, a set distance, is one of these
//!   after the law of cosines).
//!
//! Written by hand: no maintained crate offers them on `k::nalgebra`'s types (the `ik-geo`
//! crate brings its own nalgebra and a C build). Axes are unit vectors; a positive angle
//! turns by the right-hand rule; radians.
//!
//! Angles are found and applied as [`Turn`]s, their cosine and sine: the subproblems give
//! both from their vectors by square roots alone, and a turn applied needs both, so no
//! angle is read (`atan2`) until a solver returns it. On the 1-D search's two test chains
//! this halved a solve's instructions (callgrind, 300 poses each: 633M to 306M), and its
//! median time in the `ik` bench went from 96-102 µs to 37-39 µs.

use k::nalgebra as na;
use loadplan_robot::Isometry;

type V = na::Vector3<f64>;

/// An angle as its cosine and sine (`.angle()` reads it, in `(-pi, pi]`).
pub(crate) type Turn = na::UnitComplex<f64>;

/// The turn by `angle` about the unit vector `axis`.
pub(crate) fn turn(axis: &V, angle: f64) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::from_axis_angle(&na::Unit::new_unchecked(*axis), angle)
}

/// `x` turned by `angle` about the unit vector `k` (Rodrigues' formula).
pub(crate) fn rotate(k: &V, angle: &Turn, x: &V) -> V {
    let (c, s) = (angle.re, angle.im);
    x * c + k.cross(x) * s + k * (k.dot(x) * (1.0 - c))
}

/// The turn whose cosine and sine are proportional to `x` and `y` (not both zero).
fn turn_towards(x: f64, y: f64) -> Turn {
    let r = (x * x + y * y).sqrt();
    Turn::from_cos_sin_unchecked(x / r, y / r)
}

/// The motion turning by `angle` about the line through `origin` along `axis`.
pub(crate) fn screw(origin: &V, axis: &V, angle: f64) -> Isometry {
    let r = turn(axis, angle);
    Isometry::from_parts(na::Translation3::from(origin - r * origin), r)
}

/// Up to two angles, and how far within reach they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Turns {
    angles: [Turn; 2],
    n: usize,
    /// How far the equation is within reach: positive with two angles, zero at a
    /// tangency, negative (by how far it misses) with none; infinite for a free angle.
    pub margin: f64,
}

impl Turns {
    /// One angle, taken where every angle serves.
    pub(crate) fn one(angle: f64) -> Self {
        Self {
            angles: [Turn::new(angle), Turn::identity()],
            n: 1,
            margin: f64::INFINITY,
        }
    }

    /// No angle: the equation misses by `margin` (negative).
    fn none(margin: f64) -> Self {
        Self {
            angles: [Turn::identity(); 2],
            n: 0,
            margin,
        }
    }

    /// Two angles (equal at a tangency).
    fn two(a: Turn, b: Turn, margin: f64) -> Self {
        Self {
            angles: [a, b],
            n: 2,
            margin,
        }
    }
}

impl Turns {
    /// The angles read, radians in `(-pi, pi]`.
    pub(crate) fn angles(self) -> impl Iterator<Item = f64> {
        self.into_iter().map(|t| t.angle())
    }
}

impl IntoIterator for Turns {
    type Item = Turn;
    type IntoIter = std::iter::Take<std::array::IntoIter<Turn, 2>>;
    fn into_iter(self) -> Self::IntoIter {
        self.angles.into_iter().take(self.n)
    }
}

/// The turn whose cosine is `x`, with `x` up to 1e-12 beyond +-1 (rounding at a tangency)
/// read as +-1, and its sine not negative; `None` further out.
fn acos_near(x: f64) -> Option<Turn> {
    if x.abs() > 1.0 + 1e-12 {
        return None;
    }
    let c = x.clamp(-1.0, 1.0);
    Some(Turn::from_cos_sin_unchecked(
        c,
        ((1.0 - c) * (1.0 + c)).sqrt(),
    ))
}

/// Subproblem 4: the angles `a` with `v . R(k, a) x = c` (`k` a unit axis): two (equal
/// at a tangency), none when out of reach, and `None` when every angle does (the parts
/// of `v` and `x` across `k` vanish and `c` is met).
pub(crate) fn turns_meeting(k: &V, x: &V, v: &V, c: f64) -> Option<Turns> {
    // R(k, a) x = (k.x) k + cos a (x - (k.x) k) + sin a (k x x).
    let along = k.dot(x) * k.dot(v);
    let (p, q) = (v.dot(x) - along, v.dot(&k.cross(x)));
    let (r, rhs) = ((p * p + q * q).sqrt(), c - along);
    let margin = r - rhs.abs();
    if r < 1e-12 {
        return (rhs.abs() >= 1e-12).then_some(Turns::none(margin));
    }
    let Some(spread) = acos_near(rhs / r) else {
        return Some(Turns::none(margin));
    };
    let middle = Turn::from_cos_sin_unchecked(p / r, q / r);
    Some(Turns::two(
        middle * spread,
        middle * spread.inverse(),
        margin,
    ))
}

/// Subproblem 1: the angle that turns `u` onto `w` about the unit axis `k` (their parts
/// across `k`), or `None` when either lies along `k` to within 1e-13 (then the angle
/// moves nothing by more than 1e-13 times its size, as at a wrist singularity). A part as
/// small as that still gives an angle whose error moves nothing by more than rounding:
/// the error shrinks as the part grows.
pub(crate) fn angle_taking(k: &V, u: &V, w: &V) -> Option<Turn> {
    let (u, w) = (u - k * k.dot(u), w - k * k.dot(w));
    if u.norm_squared() < 1e-26 || w.norm_squared() < 1e-26 {
        return None;
    }
    Some(turn_towards(u.dot(&w), k.dot(&u.cross(&w))))
}

/// Subproblem 2: the pairs `(a, b)` with `R(k1, a) u = R(k2, b) w` (`k1`, `k2` unit axes,
/// not parallel; `u` and `w` of equal length, as where both are one point's place seen
/// from two sides): none or two (equal at a tangency, within 1e-12), and how far within
/// reach they are (the margin of subproblem 4 below: negative when the cones miss each
/// other). Where `u` lies along its axis any `a` serves: then one, with `free_a`; where `w`
/// lies along its own, `free_b` is taken.
///
/// `a` is found by subproblem 4, as the turn that gives `R(k1, a) u` the component of `w`
/// along `k2`, and `b` then by subproblem 1. The error of that reading scales with the
/// radius of `u`'s circle about `k1`, so it stays exact to rounding where that circle is
/// small: where a joint barely moves the point, as a seven-axis arm's elbow does near full
/// stretch. (Intersecting the two cones through the square of the common vector's part
/// across both axes, which cancels there, missed such poses by 1e-9 m.)
pub(crate) fn two_turns(
    k1: &V,
    u: &V,
    k2: &V,
    w: &V,
    free_a: f64,
    free_b: f64,
) -> ([(Turn, Turn); 2], usize, f64) {
    let mut out = [(Turn::identity(), Turn::identity()); 2];
    let first = turns_meeting(k1, u, k2, k2.dot(w)).unwrap_or_else(|| Turns::one(free_a));
    let mut n = 0;
    for a in first {
        let x = rotate(k1, &a, u);
        let b = angle_taking(k2, w, &x).unwrap_or_else(|| Turn::new(free_b));
        out[n] = (a, b);
        n += 1;
    }
    (out, n, first.margin)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use std::f64::consts::PI;

    /// A random unit vector.
    pub(crate) fn unit(rng: &mut impl rand::Rng) -> V {
        V::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize()
    }

    /// Subproblem 4 finds the angle a vector was turned by, and every angle it returns
    /// meets the equation; a brute-force scan of the circle finds no other.
    #[test]
    fn turns_meeting_finds_every_angle() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(4);
        for _ in 0..500 {
            let (k, x, v) = (unit(&mut rng), unit(&mut rng) * 0.7, unit(&mut rng) * 1.3);
            let a0 = rng.random_range(-PI..PI);
            let c = v.dot(&rotate(&k, &Turn::new(a0), &x));
            let turns = turns_meeting(&k, &x, &v, c).unwrap();
            let angles: Vec<f64> = turns.angles().collect();
            for &a in &angles {
                assert!((v.dot(&rotate(&k, &Turn::new(a), &x)) - c).abs() < 1e-12);
            }
            assert!(
                angles
                    .iter()
                    .any(|a| crate::analytic::wrap(a - a0).abs() < 1e-6)
            );
            // Sign changes of the residual on a fine grid: at most the two found.
            let f = |a: f64| v.dot(&rotate(&k, &Turn::new(a), &x)) - c;
            let changes = (0..3600)
                .filter(|i| {
                    let a = -PI + 2.0 * PI * *i as f64 / 3600.0;
                    f(a).signum() != f(a + 2.0 * PI / 3600.0).signum()
                })
                .count();
            assert!(changes <= 2);
        }
    }

    /// Subproblem 2 finds the pair of turns that made two vectors meet, and each pair it
    /// returns makes them meet.
    #[test]
    fn two_turns_finds_the_pair() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(2);
        for _ in 0..500 {
            let (k1, k2, u) = (unit(&mut rng), unit(&mut rng), unit(&mut rng) * 0.8);
            let (a0, b0) = (rng.random_range(-PI..PI), rng.random_range(-PI..PI));
            // w is chosen so that R(k1, a0) u = R(k2, b0) w.
            let w = rotate(&k2, &Turn::new(-b0), &rotate(&k1, &Turn::new(a0), &u));
            let (pairs, n, _) = two_turns(&k1, &u, &k2, &w, 0.0, 0.0);
            assert!(n >= 1);
            for &(a, b) in &pairs[..n] {
                assert!((rotate(&k1, &a, &u) - rotate(&k2, &b, &w)).norm() < 1e-10);
            }
            assert!(pairs[..n].iter().any(|(a, b)| {
                crate::analytic::wrap(a.angle() - a0).abs() < 1e-6
                    && crate::analytic::wrap(b.angle() - b0).abs() < 1e-6
            }));
        }
        // Out of reach: the cones do not meet.
        let (k1, k2) = (V::z(), V::x());
        let (_, n, margin) = two_turns(&k1, &V::z(), &k2, &V::x(), 0.0, 0.0);
        assert!(margin < 0.0);
        assert_eq!(n, 0);
    }

    /// Subproblem 2 on a small circle: `u` 1e-8 m off its axis (a joint that barely moves
    /// the point, as an elbow near full stretch moves the shoulder about the wrist). The
    /// pairs it returns make the two vectors meet, and the pair that made them is found,
    /// to 1e-11 m: near a tangency the error is the square root of rounding times the
    /// circle's radius, about 1e-12 m here. (Through the cones' common vector, whose part
    /// across both axes cancels here, they missed by up to 1e-9 m.)
    #[test]
    fn two_turns_is_exact_on_a_small_circle() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
        for _ in 0..500 {
            let (k1, k2) = (unit(&mut rng), unit(&mut rng));
            let across = k1.cross(&unit(&mut rng)).normalize();
            let u = k1 * 0.8 + across * 1e-8;
            let (a0, b0) = (rng.random_range(-PI..PI), rng.random_range(-PI..PI));
            let w = rotate(&k2, &Turn::new(-b0), &rotate(&k1, &Turn::new(a0), &u));
            let (pairs, n, _) = two_turns(&k1, &u, &k2, &w, 0.0, 0.0);
            assert!(n >= 1);
            for &(a, b) in &pairs[..n] {
                let miss = (rotate(&k1, &a, &u) - rotate(&k2, &b, &w)).norm();
                assert!(miss < 1e-11, "{miss:e}");
            }
            assert!(pairs[..n].iter().any(|(a, b)| {
                // The angle about k1 moves u by 1e-8 m per radian: compare where it puts u.
                (rotate(&k1, a, &u) - rotate(&k1, &Turn::new(a0), &u)).norm() < 1e-11
                    && crate::analytic::wrap(b.angle() - b0).abs() < 1e-6
            }));
        }
    }

    /// Subproblem 1: the angle that turns one vector onto another, and `None` along the
    /// axis.
    #[test]
    fn angle_taking_turns_one_vector_onto_another() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
        for _ in 0..200 {
            let (k, u) = (unit(&mut rng), unit(&mut rng));
            let a0 = rng.random_range(-PI..PI);
            let a = angle_taking(&k, &u, &rotate(&k, &Turn::new(a0), &u)).unwrap();
            assert!(crate::analytic::wrap(a.angle() - a0).abs() < 1e-9);
        }
        assert_eq!(angle_taking(&V::z(), &V::z(), &V::x()), None);
    }
}
