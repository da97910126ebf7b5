//! B-spline interpolation of key points (the paper's Method 2, and its degree-5
//! extension).
//!
//! A degree-`p` B-spline (p = 3 or 5) with one span per segment: the interior knots are
//! the key times `t_0..t_{n-1}`, and `p` more knots continue the first and last spacing
//! outwards (`t_0 - k (t_1 - t_0)`, `t_{n-1} + k (t_{n-1} - t_{n-2})`). For equal
//! spacing this is the paper's uniform B-spline: segment `i` is shaped by control points
//! `p_i..p_{i+3}` with the basis `F0..F3`. The `n + p - 1` control points solve a banded
//! system: `(p - 1) / 2` derivative conditions at each end (velocity; for p = 5 also
//! acceleration) and interpolation of every key point. The curve is C(p-1) and, on
//! `[t_0, t_{n-1}]`, it is the unique spline of that degree with those end derivatives
//! (for p = 3: the clamped cubic spline), whatever the outer knots.

use crate::TrajectoryError;
use crate::banded::BandedMatrix;
use crate::keypoints::{EndConditions, KeyPoints};
use crate::trajectory::Trajectory;

/// An interpolating B-spline: knots (seconds) and control points (one joint vector
/// each).
#[derive(Clone, Debug, PartialEq)]
pub struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    /// Control points, row-major: `control[i * dof + j]` is joint `j` of point `i`.
    control: Vec<f64>,
    dof: usize,
    /// Index of the knot where the first key point sits (`degree`).
    first_span: usize,
    /// Number of pieces between the first and the last key time.
    segments: usize,
}

impl BSpline {
    /// Interpolates `key` with a B-spline of degree 3 or 5 meeting `ends` (velocities;
    /// for degree 5 also accelerations; zeros where not given).
    pub fn interpolate(
        key: &KeyPoints,
        degree: usize,
        ends: &EndConditions,
    ) -> Result<Self, TrajectoryError> {
        assert!(degree == 3 || degree == 5, "degree 3 or 5");
        if degree == 3 && (ends.start_acceleration.is_some() || ends.end_acceleration.is_some()) {
            return Err(TrajectoryError::Unsupported(
                "the cubic B-spline (the paper's) cannot also fix the end accelerations; use bspline-rest or bspline5"
                    .into(),
            ));
        }
        Self::solve(key, degree, ends, key.times().to_vec())
    }

    /// Interpolates `key` with a cubic B-spline that meets the end velocities and
    /// accelerations of `ends` (default: rest, both zero), so that a motion from rest to
    /// rest has no step in acceleration at either end. Fixing four end values needs two
    /// control points more than the clamped cubic: two knots are added, at the middle of
    /// the first and of the last segment (at the thirds of a single segment). The curve is cubic and C2 throughout; its
    /// pieces are the segments with those two split.
    pub fn interpolate_at_rest(
        key: &KeyPoints,
        ends: &EndConditions,
    ) -> Result<Self, TrajectoryError> {
        let t = key.times();
        let n = t.len();
        let mut breaks = Vec::with_capacity(n + 2);
        if n == 2 {
            // One segment: the two knots at its thirds.
            let h = t[1] - t[0];
            breaks.extend([t[0], t[0] + h / 3.0, t[0] + 2.0 * h / 3.0, t[1]]);
        } else {
            breaks.push(t[0]);
            breaks.push(0.5 * (t[0] + t[1]));
            breaks.extend_from_slice(&t[1..n - 1]);
            breaks.push(0.5 * (t[n - 2] + t[n - 1]));
            breaks.push(t[n - 1]);
        }
        Self::solve(key, 3, ends, breaks)
    }

    /// The B-spline of `degree` whose interior knots are `breaks` (the key times, perhaps
    /// with more), through every key point, with as many end derivatives fixed at each
    /// end as the count of control points allows (velocity, then acceleration).
    fn solve(
        key: &KeyPoints,
        degree: usize,
        ends: &EndConditions,
        breaks: Vec<f64>,
    ) -> Result<Self, TrajectoryError> {
        let [v0, v1, a0, a1] = ends.resolve(key.dof())?;
        let n = key.len();
        let dof = key.dof();
        let p = degree;
        let spans = breaks.len() - 1;
        let count = spans + p;
        // Conditions at each end: all but the n interpolation rows.
        let m = (count - n) / 2;
        let times = key.times();
        let (h_first, h_last) = (breaks[1] - breaks[0], breaks[spans] - breaks[spans - 1]);
        let mut knots = Vec::with_capacity(count + p + 1);
        knots.extend((1..=p).rev().map(|k| breaks[0] - k as f64 * h_first));
        knots.extend_from_slice(&breaks);
        knots.extend((1..=p).map(|k| breaks[spans] + k as f64 * h_last));

        let mut matrix = BandedMatrix::zeros(count, p, p);
        let mut rhs = vec![0.0; count * dof];
        let first = p;
        let last = p + spans - 1;
        let start_values = [&v0, &a0];
        let end_values = [&v1, &a1];
        for d in 1..=m {
            let row = d - 1;
            let ders = basis_derivatives(&knots, first, times[0], p, d);
            for j in 0..=p {
                matrix.set(row, j, ders[d][j]);
            }
            rhs[row * dof..(row + 1) * dof].copy_from_slice(start_values[d - 1]);
            let row = count - d;
            let ders = basis_derivatives(&knots, last, times[n - 1], p, d);
            for j in 0..=p {
                matrix.set(row, last - p + j, ders[d][j]);
            }
            rhs[row * dof..(row + 1) * dof].copy_from_slice(end_values[d - 1]);
        }
        for i in 0..n {
            // The span that starts at the key's time (the last key: the last span).
            let at = breaks.partition_point(|&b| b < times[i]);
            let span = (first + at).min(last);
            let ders = basis_derivatives(&knots, span, times[i], p, 0);
            let row = m + i;
            for j in 0..=p {
                matrix.set(row, span - p + j, ders[0][j]);
            }
            rhs[row * dof..(row + 1) * dof].copy_from_slice(key.point(i));
        }
        matrix.solve(&mut rhs, dof).map_err(|s| {
            TrajectoryError::Unsupported(format!(
                "the interpolation system is singular (column {})",
                s.column
            ))
        })?;
        Ok(Self {
            degree,
            knots,
            control: rhs,
            dof,
            first_span: first,
            segments: spans,
        })
    }

    /// Degree (3 or 5).
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector, seconds.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of control points.
    pub fn control_point_count(&self) -> usize {
        self.control.len() / self.dof
    }

    /// Control point `i` (one value per joint).
    pub fn control_point(&self, i: usize) -> &[f64] {
        &self.control[i * self.dof..(i + 1) * self.dof]
    }

    /// The same curve as a piecewise polynomial (one piece per segment, Taylor
    /// coefficients at each segment's start: exact up to rounding).
    pub fn to_trajectory(
        &self,
        joint_names: Vec<String>,
        label: &str,
    ) -> Result<Trajectory, TrajectoryError> {
        let breaks: Vec<f64> =
            self.knots[self.first_span..=self.first_span + self.segments].to_vec();
        let coefficients = if self.degree == 3 {
            self.cubic_taylor()
        } else {
            self.taylor_from_basis()
        };
        Trajectory::new(joint_names, label, self.degree, breaks, coefficients)
    }

    /// Taylor coefficients of every piece from the basis functions' derivatives at the
    /// piece's start (any degree), laid out as [`Trajectory::new`] takes them.
    fn taylor_from_basis(&self) -> Vec<f64> {
        let stride = self.degree + 1;
        let mut coefficients = Vec::with_capacity(self.segments * self.dof * stride);
        for s in 0..self.segments {
            let span = self.first_span + s;
            let basis = basis_derivatives(
                &self.knots,
                span,
                self.knots[span],
                self.degree,
                self.degree,
            );
            for joint in 0..self.dof {
                let mut factorial = 1.0;
                for (k, row) in basis.iter().enumerate().take(stride) {
                    if k > 0 {
                        factorial *= k as f64;
                    }
                    let derivative: f64 = (0..=self.degree)
                        .map(|j| row[j] * self.control[(span - self.degree + j) * self.dof + joint])
                        .sum();
                    coefficients.push(derivative / factorial);
                }
            }
        }
        coefficients
    }

    /// [`Self::taylor_from_basis`] for a cubic, in closed form. With knots `u` and control
    /// points `P`, the derivative is the quadratic B-spline of `D_i = 3 (P_{i+1} - P_i) /
    /// (u_{i+4} - u_{i+1})` and the second derivative the linear one of `E_i = 2 (D_{i+1} -
    /// D_i) / (u_{i+4} - u_{i+2})`, which is `E_{k-3}` at knot `u_k`. On the span `[u_k,
    /// u_{k+1}]` (length `h_k`) only `P_{k-3}..P_k` act: the value at `u_k` weighs
    /// `P_{k-3}, P_{k-2}, P_{k-1}` by the cubic basis there, the velocity weighs `D_{k-3},
    /// D_{k-2}` by `h_k, h_{k-1}` (over their sum), and the third derivative is `(E_{k-2} -
    /// E_{k-3}) / h_k`.
    fn cubic_taylor(&self) -> Vec<f64> {
        let (u, dof) = (&self.knots, self.dof);
        let mut coefficients = Vec::with_capacity(self.segments * dof * 4);
        for s in 0..self.segments {
            let k = self.first_span + s;
            let (h_before, h) = (u[k] - u[k - 1], u[k + 1] - u[k]);
            let around = u[k + 1] - u[k - 1];
            let first = h * h / ((u[k + 1] - u[k - 2]) * around);
            let third = h_before * h_before / ((u[k + 2] - u[k - 1]) * around);
            let d = [k - 3, k - 2, k - 1].map(|i| 3.0 / (u[i + 4] - u[i + 1]));
            let (e0, e1) = (2.0 / around, 2.0 / (u[k + 2] - u[k]));
            for joint in 0..dof {
                let p = |i: usize| self.control[i * dof + joint];
                let (p0, p1, p2, p3) = (p(k - 3), p(k - 2), p(k - 1), p(k));
                let (d0, d1, d2) = (d[0] * (p1 - p0), d[1] * (p2 - p1), d[2] * (p3 - p2));
                let (m0, m1) = (e0 * (d1 - d0), e1 * (d2 - d1));
                coefficients.extend([
                    first * p0 + (1.0 - first - third) * p1 + third * p2,
                    (h * d0 + h_before * d1) / around,
                    0.5 * m0,
                    (m1 - m0) / (6.0 * h),
                ]);
            }
        }
        coefficients
    }
}

/// Values and derivatives `0..=nd` of the `p + 1` basis functions that are non-zero on
/// span `span` (`knots[span] <= t <= knots[span + 1]`), at `t`: `result[k][j]` is the
/// k-th derivative of `N_{span-p+j}`. Algorithm A2.3 of Piegl and Tiller, *The NURBS
/// Book*.
pub(crate) fn basis_derivatives(
    knots: &[f64],
    span: usize,
    t: f64,
    p: usize,
    nd: usize,
) -> [[f64; 6]; 6] {
    // The degree as a constant, so that the loops over it unroll.
    match p {
        3 => basis_derivatives_of::<3>(knots, span, t, nd),
        5 => basis_derivatives_of::<5>(knots, span, t, nd),
        _ => panic!("degree 3 or 5"),
    }
}

fn basis_derivatives_of<const P: usize>(
    knots: &[f64],
    span: usize,
    t: f64,
    nd: usize,
) -> [[f64; 6]; 6] {
    let p = P;
    let mut ndu = [[0.0; 6]; 6];
    let mut left = [0.0; 6];
    let mut right = [0.0; 6];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0; 6]; 6];
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let mut a = [[0.0; 6]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0, 1);
        a[0][0] = 1.0;
        for k in 1..=nd {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][r - k];
                d = a[s2][0] * ndu[r - k][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let row = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][row];
                d += a[s2][j] * ndu[row][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut factor = p as f64;
    for (k, row) in ders.iter_mut().enumerate().take(nd + 1).skip(1) {
        for value in row.iter_mut().take(p + 1) {
            *value *= factor;
        }
        factor *= (p - k) as f64;
    }
    ders
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_cubic_basis_at_a_knot_is_one_four_one_over_six() {
        let knots: Vec<f64> = (0..10).map(f64::from).collect();
        let d = basis_derivatives(&knots, 4, 4.0, 3, 2);
        for (got, want) in d[0][..4].iter().zip([1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0]) {
            assert!((got - want).abs() < 1e-15);
        }
        for (got, want) in d[1][..4].iter().zip([-0.5, 0.0, 0.5, 0.0]) {
            assert!((got - want).abs() < 1e-15);
        }
        for (got, want) in d[2][..4].iter().zip([1.0, -2.0, 1.0, 0.0]) {
            assert!((got - want).abs() < 1e-14);
        }
    }

    #[test]
    fn cubic_pieces_in_closed_form_equal_those_from_the_basis_derivatives() {
        // Uneven key times (ratios up to 20) and end velocities: the closed form against
        // Piegl and Tiller's algorithm, piece by piece.
        let times = [0.0, 0.05, 0.9, 1.0, 2.5, 2.52, 3.1];
        let points: Vec<Vec<f64>> = (0..times.len())
            .map(|i| {
                vec![
                    (i as f64).sin(),
                    0.3 * i as f64 - 1.0,
                    (1.7 * i as f64).cos(),
                ]
            })
            .collect();
        let key = KeyPoints::new(times.to_vec(), &points).unwrap();
        let ends = EndConditions {
            start_velocity: Some(vec![0.4, -0.2, 1.0]),
            end_velocity: Some(vec![-0.3, 0.0, 0.5]),
            ..EndConditions::default()
        };
        for spline in [
            BSpline::interpolate(&key, 3, &ends).unwrap(),
            BSpline::interpolate_at_rest(&key, &EndConditions::default()).unwrap(),
        ] {
            let (closed, generic) = (spline.cubic_taylor(), spline.taylor_from_basis());
            assert_eq!(closed.len(), generic.len());
            for (i, (a, b)) in closed.iter().zip(&generic).enumerate() {
                assert!((a - b).abs() <= 1e-10 * b.abs().max(1.0), "{i}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn uniform_cubic_basis_matches_the_papers_f0_to_f3() {
        let knots: Vec<f64> = (0..10).map(f64::from).collect();
        let u: f64 = 0.3;
        let d = basis_derivatives(&knots, 4, 4.0 + u, 3, 0);
        let f = [
            (1.0 - u).powi(3) / 6.0,
            (3.0 * u.powi(3) - 6.0 * u * u + 4.0) / 6.0,
            (-3.0 * u.powi(3) + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
            u.powi(3) / 6.0,
        ];
        for (got, want) in d[0][..4].iter().zip(f) {
            assert!((got - want).abs() < 1e-15);
        }
    }
}
