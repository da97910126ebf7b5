//! Arms with two neighbouring axes meeting at the far end but no spherical wrist, solved by
//! a 1-D search over one joint, after IK-Geo's search families: every solution, not random
//! restarts.
//!
//! - **Axes 5 and 6 meet** at `w` (joint 4 searched): for a trial `q4`, the point
//!   `E4(q4) w` must go to `g w` under joints 1 to 3, a closed-form position problem
//!   ([`super::position`]) with up to four branches. Joints 5 and 6 must then turn by
//!   `R_r = (R_1 R_2 R_3 R_4)^-1 R_g`, which they can only if `R_r h6` lies at the angle of
//!   `h6` from `h5`: the residual `h5 . R_r h6 - h5 . h6`.
//! - **Axes 4 and 5 meet** at `w` (joint 6 searched): for a trial `q6`, `w` must go to
//!   `g E6(-q6) w` under joints 1 to 3, and joints 4 and 5 must turn by
//!   `R_r = (R_1 R_2 R_3)^-1 R_g R_6^-1`: the residual `h4 . R_r h5 - h4 . h5`.
//!
//! Each branch's residual is a smooth function of the searched angle while the branch
//! exists. It is sampled at [`SAMPLES`] angles over a turn, and:
//!
//! - every sign change is refined by Brent's method to 1e-14 rad;
//! - every interval between samples of one sign, with an end below [`TANGENCY`] and
//!   `|residual|` not monotone across it and its neighbours (one past a sign change
//!   counting as zero), is searched (golden section) for a touch or a close pair of roots;
//! - where a branch ends between two samples (it meets its partner there, at a
//!   singularity of the position problem), its end is found to 1e-13 rad (Brent's method
//!   on its margin, how far its subproblems are within reach), and its arc up to
//!   the end is sampled at [`END_SAMPLES`] points spaced as squares toward the end (the
//!   angles change there as the square root of the distance to it) and searched as above;
//! - a branch that exists only between two samples is found from its margin: where the
//!   margins rise into the interval and fall after it, the maximum is sought (golden
//!   section) and the window's two arcs searched.
//!
//! A root closer than a sample spacing to another on the same branch, where the two show
//! in neither the samples' signs nor their dips, can be missed: on 20,000 random poses per
//! arm, 2 to 9 configurations (at most 0.05%) were not among the solutions returned, each
//! next to an elbow or shoulder singularity of the position problem. The tests count
//! solutions against a dense numeric search. The remaining two joints follow by
//! subproblem 1.
//!
//! Frames: the order solved ([`super::GeoModel`]); metres and radians.

use super::{Family, GeoModel};
use crate::analytic::wrap;
use crate::subproblems::{Turn, angle_taking, rotate, turn};
use k::nalgebra as na;
use loadplan_robot::Isometry;
use std::f64::consts::PI;

type V = na::Vector3<f64>;

/// Samples of the searched angle over a turn.
pub const SAMPLES: usize = 64;

/// Samples of a branch's arc between its end and the nearest sample beyond it.
pub const END_SAMPLES: usize = 8;

/// An interval between samples of one sign with `|residual|` below this at an end is
/// searched for a touch.
pub const TANGENCY: f64 = 0.02;

/// What one trial angle gives: per branch (0 to 3), the residual where the branch exists,
/// and how far within reach it is ([`super::Position::solve`]).
#[derive(Clone, Copy)]
struct Trial {
    branches: [Option<f64>; 4],
    margins: [f64; 4],
}

/// The solutions of `model` (a search family) reaching `target`, in the order solved.
pub(super) fn solve(model: &GeoModel, target: &Isometry, reference: &[f64; 6]) -> Vec<[f64; 6]> {
    let g = target * model.tip.inverse();
    let goal = Goal::new(model, &g);
    let scratch = std::cell::RefCell::new(Vec::with_capacity(4));
    // Every branch at the samples; one branch (`Some(b)`) while one is refined.
    let trial_of = |theta: f64, only: Option<usize>| {
        evaluate(
            model,
            &goal,
            theta,
            reference,
            only,
            &mut scratch.borrow_mut(),
        )
    };
    let trial = |theta: f64| trial_of(theta, None);
    let step = 2.0 * PI / SAMPLES as f64;
    // The turn's samples; the one after the last is the first again.
    let angles: [f64; SAMPLES + 1] = std::array::from_fn(|k| -PI + step * k as f64);
    let samples: [Trial; SAMPLES] = std::array::from_fn(|k| trial(angles[k]));
    let sample = |k: usize| &samples[k % SAMPLES];
    let mut roots: Vec<(u8, f64)> = Vec::new();
    for branch in 0..4u8 {
        let bi = branch as usize;
        let value = |t: &Trial| t.branches[bi];
        let this = |theta: f64| trial_of(theta, Some(bi));
        let mut residual = |theta: f64| value(&this(theta));
        for k in 0..SAMPLES {
            let (a, b) = match (value(sample(k)), value(sample(k + 1))) {
                (Some(a), Some(b)) => (a, b),
                // The branch may exist in a window narrower than the samples, where its
                // margin rises into the interval and falls after it.
                (None, None) => {
                    let margin = |i: usize| sample(i).margins[bi];
                    let trend = [
                        margin(k + SAMPLES - 1),
                        margin(k),
                        margin(k + 1),
                        margin(k + 2),
                    ];
                    let mut reach = |x: f64| {
                        let t = this(x);
                        (t.margins[bi], t.branches[bi].is_some())
                    };
                    let Some(inside) = window(&mut reach, angles[k], step, trend) else {
                        continue;
                    };
                    let Some(e) = residual(inside) else {
                        continue;
                    };
                    for side in [angles[k], angles[k + 1]] {
                        let end = branch_end(&this, bi, inside, side);
                        let found = arc_roots(&mut residual, end, inside, e);
                        roots.extend(found.into_iter().map(|r| (branch, r)));
                    }
                    continue;
                }
                // The branch ends between the samples (where it meets its partner, at a
                // singularity of the position problem): its arc up to the end is searched.
                (Some(a), None) => {
                    let end = branch_end(&this, bi, angles[k], angles[k + 1]);
                    let found = arc_roots(&mut residual, end, angles[k], a);
                    roots.extend(found.into_iter().map(|r| (branch, r)));
                    continue;
                }
                (None, Some(b)) => {
                    let end = branch_end(&this, bi, angles[k + 1], angles[k]);
                    let found = arc_roots(&mut residual, end, angles[k + 1], b);
                    roots.extend(found.into_iter().map(|r| (branch, r)));
                    continue;
                }
            };
            if (a >= 0.0) != (b >= 0.0) {
                if let Some(root) = root_between(&mut residual, angles[k], a, angles[k + 1], b) {
                    roots.push((branch, root));
                }
                continue;
            }
            // A dip toward zero between samples of one sign: a touch, or two close roots.
            let before = value(sample(k + SAMPLES - 1));
            let after = value(sample(k + 2));
            if dips(before, a, b, after) {
                let found = touch(
                    &mut residual,
                    (angles[k], a),
                    (angles[k + 1], b),
                    a.signum(),
                );
                roots.extend(found.into_iter().map(|r| (branch, r)));
            }
        }
    }
    let mut out = Vec::with_capacity(roots.len());
    let mut arms = scratch.into_inner();
    for (branch, theta) in roots {
        evaluate(
            model,
            &goal,
            theta,
            reference,
            Some(branch as usize),
            &mut arms,
        );
        if let Some((_, arm)) = arms.iter().find(|(b, _)| *b == branch) {
            out.push(finish(model, &g, theta, arm.map(|t| t.angle()), reference));
        }
    }
    out
}

/// The goal `g = T M^-1` (base frame) as a rotation matrix and a translation, which cost
/// half a quaternion's arithmetic to apply, and what the searched angle does not change:
/// with joint 4 searched, where `g` puts the wrist point and axis 6's direction.
struct Goal {
    rotation: na::Matrix3<f64>,
    translation: V,
    fixed: Option<(V, V)>,
}

impl Goal {
    fn new(model: &GeoModel, g: &Isometry) -> Self {
        let rotation = g.rotation.to_rotation_matrix().into_inner();
        let translation = g.translation.vector;
        let fixed = (model.kind == Family::SearchJoint4).then(|| {
            (
                rotation * model.wrist + translation,
                rotation * model.direction[5],
            )
        });
        Goal {
            rotation,
            translation,
            fixed,
        }
    }
}

/// The residual of each branch (or `only` the one) at the searched angle `theta`, with
/// joints 1 to 3 of each left in `scratch`. The residual is read as
/// `(R_1 R_2 R_3 [R_4] h_a) . (R_g [R_6^-1] h_b) - h_a . h_b`, each side turned as a
/// vector, which is the residual of the module docs.
fn evaluate(
    model: &GeoModel,
    g: &Goal,
    theta: f64,
    reference: &[f64; 6],
    only: Option<usize>,
    scratch: &mut Vec<(u8, [Turn; 3])>,
) -> Trial {
    let (o, z) = (&model.origin, &model.direction);
    let w = &model.wrist;
    let (a, b) = pair(model);
    let (carried, goal, far, near) = match g.fixed {
        Some((goal, far)) => {
            let q4 = Turn::new(theta);
            (
                o[3] + rotate(&z[3], &q4, &(w - o[3])),
                goal,
                far,
                rotate(&z[3], &q4, &z[a]),
            )
        }
        None => {
            let back6 = Turn::new(-theta);
            let back = o[5] + rotate(&z[5], &back6, &(w - o[5]));
            (
                *w,
                g.rotation * back + g.translation,
                g.rotation * rotate(&z[5], &back6, &z[b]),
                z[a],
            )
        }
    };
    scratch.clear();
    let mut out = Trial {
        branches: [None; 4],
        margins: [0.0; 4],
    };
    model.position.solve(
        o,
        z,
        &carried,
        &goal,
        reference,
        only,
        scratch,
        &mut out.margins,
    );
    let square = z[a].dot(&z[b]);
    for &(branch, arm) in scratch.iter() {
        if only.is_some_and(|b| b != branch as usize) {
            continue;
        }
        let turned = rotate(
            &z[0],
            &arm[0],
            &rotate(&z[1], &arm[1], &rotate(&z[2], &arm[2], &near)),
        );
        out.branches[branch as usize] = Some(turned.dot(&far) - square);
    }
    out
}

/// The two axes that are not searched and not among the first three: (5, 6) when joint 4
/// is searched, (4, 5) when joint 6 is (0-based).
fn pair(model: &GeoModel) -> (usize, usize) {
    match model.kind {
        Family::SearchJoint4 => (4, 5),
        _ => (3, 4),
    }
}

/// The turn the two joints that are not searched must make, for joints 1 to 3 at `arm`
/// and the searched joint at `theta`.
fn remaining(
    model: &GeoModel,
    g: &Isometry,
    theta: f64,
    arm: &[f64; 3],
) -> na::UnitQuaternion<f64> {
    let z = &model.direction;
    let r123 = turn(&z[0], arm[0]) * turn(&z[1], arm[1]) * turn(&z[2], arm[2]);
    match model.kind {
        Family::SearchJoint4 => (r123 * turn(&z[3], theta)).inverse() * g.rotation,
        _ => r123.inverse() * g.rotation * turn(&z[5], -theta),
    }
}

/// The whole solution (order solved) for a root `theta` with joints 1 to 3 at `arm`: the
/// two joints left by subproblem 1 (the first of them `reference`'s where it is free).
fn finish(
    model: &GeoModel,
    g: &Isometry,
    theta: f64,
    arm: [f64; 3],
    reference: &[f64; 6],
) -> [f64; 6] {
    let z = &model.direction;
    let rr = remaining(model, g, theta, &arm);
    // The pair (a, b) with R_a R_b = R_r: a from where h_b must go, b from the rest.
    let (a, b) = pair(model);
    let first = angle_taking(&z[a], &z[b], &(rr * z[b])).map_or(reference[a], |t| t.angle());
    let helper = if z[b].x.abs() < 0.9 { V::x() } else { V::y() };
    let across = z[b].cross(&helper).normalize();
    let rest = turn(&z[a], first).inverse() * rr;
    let second = angle_taking(&z[b], &across, &(rest * across)).map_or(reference[b], |t| t.angle());
    let [q1, q2, q3] = arm;
    let q = match model.kind {
        Family::SearchJoint4 => [q1, q2, q3, theta, first, second],
        _ => [q1, q2, q3, first, second, theta],
    };
    q.map(wrap)
}

/// An angle in `[low, low + step]` where a branch exists, when its margins at the
/// samples around (`trend`: before `low`, at `low`, at `low + step`, after it) rise into
/// the interval and fall after it: then the margin's maximum is sought by golden section
/// until it is reached or passes zero, or to 1e-13 rad, where a maximum within 1e-12 of
/// zero (a touch, to rounding) is taken as a window one point wide. `probe` gives the
/// branch's margin at an angle and whether it exists there.
///
/// The maximum is sought wherever the margins turn, not only where the tangents they give
/// meet above zero: near a singularity a margin's sides curve up toward a narrow peak, and
/// the tangents meet below it. On the two test chains' 40,000 poses the search then found
/// two more branches (2.4% more instructions); with the touches taken too, the iiwa's
/// sweep ([`super::redundant`]) solved all 200 of the `ik` bench's hard poses, against
/// 126.
pub(super) fn window(
    probe: &mut impl FnMut(f64) -> (f64, bool),
    low: f64,
    step: f64,
    trend: [f64; 4],
) -> Option<f64> {
    // A turn by more than rounding: a margin held at a tangency (as an elbow's at full
    // stretch) only jitters.
    let [before, at_low, at_high, after] = trend;
    if !(at_low > before + 1e-12 && at_high > after + 1e-12) {
        return None;
    }
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut z) = (low, low + step);
    let (mut c, mut d) = (z - ratio * (z - a), a + ratio * (z - a));
    let ((mut mc, ec), (mut md, ed)) = (probe(c), probe(d));
    if ec {
        return Some(c);
    }
    if ed {
        return Some(d);
    }
    for _ in 0..60 {
        if z - a < 1e-13 {
            break;
        }
        let x = if mc > md {
            (z, d, md) = (d, c, mc);
            c = z - ratio * (z - a);
            c
        } else {
            (a, c, mc) = (c, d, md);
            d = a + ratio * (z - a);
            d
        };
        let (m, exists) = probe(x);
        if exists {
            return Some(x);
        }
        if x == c {
            mc = m;
        } else {
            md = m;
        }
    }
    // A peak that only touches zero (within rounding) is a window one point wide.
    let (x, m) = if mc > md { (c, mc) } else { (d, md) };
    (m >= -1e-12).then_some(x)
}

/// The end of branch `b` between `there`, where it exists, and `gone`, where it does not:
/// where its margin crosses zero, to 1e-13 rad ([`bracket`] on the margin); the last angle
/// found with the margin above zero is returned. The branch also exists a little past that
/// (its subproblems take a miss within rounding as a touch), but there it has met its
/// partner: the two are one (the subproblem's two angles coincide), so nothing is lost by
/// stopping where the margin is zero. A bracket narrowed by existence instead ends on that
/// side's end at each step (its margin held at zero) and only halves: on the two test
/// chains' 4,000 poses that took 25.3 trials per end, against 7.3.
fn branch_end(trial: &impl Fn(f64) -> Trial, b: usize, there: f64, gone: f64) -> f64 {
    // The margin where the branch exists and it is above zero; below zero elsewhere.
    let mut margin = |x: f64| {
        let t = trial(x);
        let m = t.margins[b];
        Some(if t.branches[b].is_some() && m > 0.0 {
            m
        } else {
            m.min(-1e-300)
        })
    };
    let Some(m_there) = margin(there).filter(|&m| m > 0.0) else {
        return there;
    };
    let m_gone = margin(gone).unwrap_or(-1.0);
    match bracket(&mut margin, (there, m_there), (gone, m_gone), 1e-13) {
        Some([(x, m), (y, _)]) => {
            if m > 0.0 {
                x
            } else {
                y
            }
        }
        None => there,
    }
}

/// The roots of `f` on a branch's arc from its `end` to `far` (where it is `f_far`).
/// Near its end a branch's angles change as the square root of the distance to it, so the
/// arc is sampled at [`END_SAMPLES`] points spaced as squares toward the end; each sign
/// change is refined and each dip toward zero searched, as between the main samples.
fn arc_roots(f: &mut impl FnMut(f64) -> Option<f64>, end: f64, far: f64, f_far: f64) -> Vec<f64> {
    let mut arc = vec![(far, f_far)];
    for i in (0..END_SAMPLES).rev() {
        let s = i as f64 / END_SAMPLES as f64;
        let t = end + (far - end) * s * s;
        let Some(ft) = f(t) else {
            break;
        };
        arc.push((t, ft));
    }
    let mut roots = Vec::new();
    for i in 1..arc.len() {
        let ((t0, f0), (t1, f1)) = (arc[i - 1], arc[i]);
        if (f0 >= 0.0) != (f1 >= 0.0) {
            roots.extend(root_between(f, t1, f1, t0, f0));
        } else if dips(
            i.checked_sub(2).map(|j| arc[j].1),
            f0,
            f1,
            arc.get(i + 1).map(|x| x.1),
        ) {
            roots.extend(touch(f, (t1, f1), (t0, f0), f0.signum()));
        }
    }
    roots
}

/// Whether `f` may dip toward zero between two samples `a` and `b` of one sign, from them
/// and their neighbours (`None` where there is none): one of them is within [`TANGENCY`]
/// of zero, and `|f|` is not monotone across the neighbours and both samples. A
/// neighbour of the other sign counts as smaller than both: `f` has crossed zero on the
/// way to it, so `|f|` falling toward it is the approach to that root, not a dip. (Read
/// as a turn instead, it sent every interval beside a root to the touch search; on the
/// two test chains' 40,000 poses this rule returns the same solutions with 12% fewer
/// instructions.)
fn dips(before: Option<f64>, a: f64, b: f64, after: Option<f64>) -> bool {
    if a.abs().min(b.abs()) >= TANGENCY {
        return false;
    }
    // A neighbour of the other sign lies past a crossing: below both in size.
    let size = |x: f64| {
        if x.signum() == a.signum() {
            x.abs()
        } else {
            0.0
        }
    };
    // Without both neighbours the trend is unknown: search.
    let (Some(before), Some(after)) = (before.map(size), after.map(size)) else {
        return true;
    };
    let sizes = [before, a.abs(), b.abs(), after];
    let rising = sizes.windows(2).all(|w| w[1] > w[0]);
    let falling = sizes.windows(2).all(|w| w[1] < w[0]);
    !(rising || falling)
}

/// The root of `f` between `a` (value `fa`) and `b` (`fb`, of the other sign), to 1e-14
/// rad ([`bracket`]); `None` when the branch ends inside the bracket.
fn root_between(
    f: &mut impl FnMut(f64) -> Option<f64>,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
) -> Option<f64> {
    bracket(f, (a, fa), (b, fb), 1e-14).map(|[(x, _), _]| x)
}

/// Where `f` changes sign between `a` and `b` (given with their values, of opposite signs),
/// by Brent's method (inverse quadratic interpolation, secant and bisection steps): the
/// bracket `[(x, f(x)), (y, f(y))]` left when it is `tolerance` wide (or `f(x)` is 0),
/// `x` the nearer the root. `None` when `f` gives none inside. On the 1-D search's roots
/// this takes a quarter fewer trials than the Illinois method.
fn bracket(
    f: &mut impl FnMut(f64) -> Option<f64>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tolerance: f64,
) -> Option<[(f64, f64); 2]> {
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..100 {
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            (d, e) = (b - a, b - a);
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some([(b, fb), (c, fc)]);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (qa, r) = (fa / fc, fb / fc);
                (
                    s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                (e, d) = (d, p / q);
            } else {
                (d, e) = (m, m);
            }
        } else {
            (d, e) = (m, m);
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
    }
    Some([(b, fb), (c, fc)])
}

/// The roots near a dip of `f` toward zero in `[low, high]`, where `f` has the sign
/// `sign` at both ends (values `f_low`, `f_high`): the least of `sign * f` by golden
/// section; two roots where it crosses zero, one (a touch) where it comes within 1e-12 of
/// it. The search stops early where the least lies at an end (after four steps the
/// inner points are no lower than the lower end).
fn touch(
    f: &mut impl FnMut(f64) -> Option<f64>,
    (low, f_low): (f64, f64),
    (high, f_high): (f64, f64),
    sign: f64,
) -> Vec<f64> {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (g_low, g_high) = (sign * f_low, sign * f_high);
    let (mut a, mut b) = (low, high);
    let mut g = |x: f64| f(x).map(|v| sign * v);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (Some(mut gc), Some(mut gd)) = (g(c), g(d)) else {
        return Vec::new();
    };
    for step in 0..80 {
        if gc.min(gd) <= 0.0 || (b - a) < 1e-13 {
            break;
        }
        if step >= 4 && gc.min(gd) >= g_low.min(g_high) {
            return Vec::new();
        }
        if gc < gd {
            (b, d, gd) = (d, c, gc);
            c = b - ratio * (b - a);
            let Some(v) = g(c) else { return Vec::new() };
            gc = v;
        } else {
            (a, c, gc) = (c, d, gd);
            d = a + ratio * (b - a);
            let Some(v) = g(d) else { return Vec::new() };
            gd = v;
        }
    }
    let (m, gm) = if gc < gd { (c, gc) } else { (d, gd) };
    if gm > 1e-12 {
        return Vec::new();
    }
    if gm > 0.0 {
        return vec![m];
    }
    [
        root_between(&mut g, low, g_low, m, gm),
        root_between(&mut g, m, gm, high, g_high),
    ]
    .into_iter()
    .flatten()
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brent's method on closed forms: Wallis's cubic `x^3 - 2x - 5` (root
    /// 2.0945514815423265...), `cos x - x` (the Dottie number, 0.7390851332151607...), and
    /// a root at a bracket's end; the bracket returned is within the tolerance and holds the
    /// sign change.
    #[test]
    fn bracket_finds_known_roots() {
        // The function, the bracket, the root.
        type Case = (fn(f64) -> f64, f64, f64, f64);
        let cases: [Case; 3] = [
            (
                |x| x * x * x - 2.0 * x - 5.0,
                2.0,
                3.0,
                2.094_551_481_542_326_5,
            ),
            (|x| x.cos() - x, 0.0, 1.0, 0.739_085_133_215_160_7),
            (|x| x - 0.25, 0.25 - 1e-3, 0.5, 0.25),
        ];
        for (g, a, b, root) in cases {
            let mut f = |x: f64| Some(g(x));
            let [(x, fx), (y, fy)] = bracket(&mut f, (a, g(a)), (b, g(b)), 1e-14).unwrap();
            assert!((x - root).abs() < 2e-14, "{x} against {root}");
            assert!(fx == 0.0 || ((fx > 0.0) != (fy > 0.0) && (x - y).abs() <= 2e-14));
        }
        // A branch that ends inside the bracket.
        let mut gone = |x: f64| (x < 0.3).then_some(x - 0.5);
        assert_eq!(bracket(&mut gone, (0.0, -0.5), (1.0, 0.5), 1e-14), None);
    }
}
