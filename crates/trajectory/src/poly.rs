//! Real polynomials of degree at most 5 in the power basis, `c[0] + c[1] x + ... `, with
//! exact (to rounding) real roots and extrema on an interval.
//!
//! Roots: closed form up to degree 2; above that, every real root on `[a, b]` lies in
//! exactly one of the intervals between consecutive roots of the derivative (found the
//! same way), where the polynomial is monotonic, and is found there by bisection to
//! the last bit. Extrema on `[a, b]` are among the ends and the roots of the derivative.

/// Largest number of coefficients (degree 5).
pub const MAX_COEFFICIENTS: usize = 6;

/// A polynomial `c[0] + c[1] x + ... + c[n-1] x^(n-1)` with `1 <= n <= 6`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly {
    c: [f64; MAX_COEFFICIENTS],
    n: usize,
}

/// Up to five real roots, ascending.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Roots {
    r: [f64; MAX_COEFFICIENTS - 1],
    n: usize,
}

impl Roots {
    /// The roots, ascending.
    pub fn as_slice(&self) -> &[f64] {
        &self.r[..self.n]
    }

    fn push(&mut self, x: f64, tolerance: f64) {
        if self.n > 0 && (x - self.r[self.n - 1]).abs() <= tolerance {
            return;
        }
        self.r[self.n] = x;
        self.n += 1;
    }
}

impl Poly {
    /// The polynomial with coefficients `coefficients` (lowest power first).
    ///
    /// # Panics
    /// When there are no coefficients or more than six.
    pub fn new(coefficients: &[f64]) -> Self {
        assert!(
            (1..=MAX_COEFFICIENTS).contains(&coefficients.len()),
            "1 to 6 coefficients"
        );
        let mut c = [0.0; MAX_COEFFICIENTS];
        c[..coefficients.len()].copy_from_slice(coefficients);
        Self {
            c,
            n: coefficients.len(),
        }
    }

    /// The coefficients, lowest power first.
    pub fn coefficients(&self) -> &[f64] {
        &self.c[..self.n]
    }

    /// Degree, counting trailing zero coefficients (the storage degree).
    pub fn degree(&self) -> usize {
        self.n - 1
    }

    /// Value at `x` (Horner's rule).
    pub fn eval(&self, x: f64) -> f64 {
        self.c[..self.n]
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * x + c)
    }

    /// The value and the first three derivatives at `x`, by one Horner pass that carries
    /// the Taylor coefficients at `x` (`p(x + h) = sum d_k h^k`, so `p^(k)(x) = k! d_k`).
    pub fn eval_with_derivatives(&self, x: f64) -> [f64; 4] {
        let mut d = [0.0; 4];
        for &c in self.c[..self.n].iter().rev() {
            d[3] = d[3] * x + d[2];
            d[2] = d[2] * x + d[1];
            d[1] = d[1] * x + d[0];
            d[0] = d[0] * x + c;
        }
        [d[0], d[1], 2.0 * d[2], 6.0 * d[3]]
    }

    /// The derivative; the derivative of a constant is the zero constant.
    pub fn derivative(&self) -> Poly {
        if self.n == 1 {
            return Poly::new(&[0.0]);
        }
        let mut c = [0.0; MAX_COEFFICIENTS];
        for (k, slot) in c.iter_mut().enumerate().take(self.n - 1) {
            *slot = self.c[k + 1] * (k + 1) as f64;
        }
        Poly { c, n: self.n - 1 }
    }

    /// The real roots in `[a, b]`, ascending; a root of even multiplicity is reported once.
    /// A polynomial that is identically zero has no isolated roots and reports none.
    pub fn roots_in(&self, a: f64, b: f64) -> Roots {
        let mut n = self.n;
        while n > 1 && self.c[n - 1] == 0.0 {
            n -= 1;
        }
        let p = Poly { c: self.c, n };
        let tolerance = 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1.0);
        let mut roots = Roots::default();
        match n {
            1 => {}
            2 => {
                let x = -p.c[0] / p.c[1];
                if (a..=b).contains(&x) {
                    roots.push(x, tolerance);
                }
            }
            3 => {
                let (c0, c1, c2) = (p.c[0], p.c[1], p.c[2]);
                let disc = c1 * c1 - 4.0 * c2 * c0;
                if disc >= 0.0 {
                    // The stable pair: q = -(c1 + sign(c1) sqrt(disc)) / 2; x = q/c2, c0/q.
                    let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
                    let mut xs = [q / c2, if q != 0.0 { c0 / q } else { q / c2 }];
                    xs.sort_by(f64::total_cmp);
                    for x in xs {
                        if (a..=b).contains(&x) {
                            roots.push(x, tolerance);
                        }
                    }
                }
            }
            _ => {
                let critical = p.derivative().roots_in(a, b);
                let mut left = a;
                let mut f_left = p.eval(a);
                if f_left == 0.0 {
                    roots.push(a, tolerance);
                }
                for &right in critical.as_slice().iter().chain(std::iter::once(&b)) {
                    let f_right = p.eval(right);
                    if f_right == 0.0 {
                        roots.push(right, tolerance);
                    } else if f_left != 0.0 && (f_left < 0.0) != (f_right < 0.0) {
                        roots.push(bisect(&p, left, right, f_left), tolerance);
                    } else if critical.as_slice().contains(&right)
                        && f_right.abs() <= tolerance * p.scale()
                    {
                        // A touching (double) root at a critical point.
                        roots.push(right, tolerance);
                    }
                    left = right;
                    f_left = f_right;
                }
            }
        }
        roots
    }

    /// Size of the coefficients, for judging when a value is zero up to rounding.
    fn scale(&self) -> f64 {
        self.c[..self.n].iter().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// `(min, max)` of the polynomial over `[a, b]`.
    pub fn range(&self, a: f64, b: f64) -> (f64, f64) {
        let mut lo = self.eval(a).min(self.eval(b));
        let mut hi = self.eval(a).max(self.eval(b));
        for &x in self.derivative().roots_in(a, b).as_slice() {
            let v = self.eval(x);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo, hi)
    }

    /// The largest `|p(x)|` over `[a, b]` and an `x` where it is attained.
    pub fn max_abs(&self, a: f64, b: f64) -> (f64, f64) {
        let mut best = (self.eval(a).abs(), a);
        let mut consider = |x: f64| {
            let v = self.eval(x).abs();
            if v > best.0 {
                best = (v, x);
            }
        };
        consider(b);
        match self.n {
            // Constant or linear: the ends.
            1 | 2 => {}
            // A parabola: its vertex, the derivative's one root (as `roots_in` finds it).
            3 => {
                if self.c[2] != 0.0 {
                    let x = -self.c[1] / (2.0 * self.c[2]);
                    if (a..=b).contains(&x) {
                        consider(x);
                    }
                }
            }
            _ => {
                for &x in self.derivative().roots_in(a, b).as_slice() {
                    consider(x);
                }
            }
        }
        best
    }

    /// `integral of p(x)^2 dx` over `[a, b]`, exactly (the square expanded).
    pub fn integral_of_square(&self, a: f64, b: f64) -> f64 {
        let mut total = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                let k = (i + j + 1) as i32;
                total += self.c[i] * self.c[j] * (b.powi(k) - a.powi(k)) / f64::from(k);
            }
        }
        total
    }
}

/// The root in `[l, r]`, where `p(l)` (given as `f_l`) and `p(r)` differ in sign and `p`
/// is monotonic: Newton steps while they stay inside the shrinking bracket, bisection
/// otherwise, to full precision.
fn bisect(p: &Poly, mut l: f64, mut r: f64, mut f_l: f64) -> f64 {
    let dp = p.derivative();
    let mut x = 0.5 * (l + r);
    for _ in 0..200 {
        let f_x = p.eval(x);
        if f_x == 0.0 {
            return x;
        }
        if (f_x < 0.0) == (f_l < 0.0) {
            l = x;
            f_l = f_x;
        } else {
            r = x;
        }
        let slope = dp.eval(x);
        let newton = x - f_x / slope;
        if slope != 0.0 && newton > l && newton < r {
            if (newton - x).abs() <= 2.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE) {
                return newton;
            }
            x = newton;
        } else {
            let mid = 0.5 * (l + r);
            if mid <= l || mid >= r {
                return mid;
            }
            x = mid;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (x - 0.1)(x - 0.35)(x - 0.5)(x - 0.9)(x + 2), expanded by hand-checked products.
    fn product(roots: &[f64]) -> Poly {
        let mut c = vec![1.0];
        for &r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (k, &ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= r * ck;
            }
            c = next;
        }
        Poly::new(&c)
    }

    #[test]
    fn derivatives_in_one_pass_equal_the_derivative_polynomials() {
        // x^5 - 2x^4 + 3x^3 - 0.5x^2 + 7x - 1 and its derivatives written out, at x = 1.5:
        // 15.96875, 24.0625 (5x^4 - 8x^3 + 9x^2 - x + 7), 39.5 (20x^3 - 24x^2 + 18x - 1),
        // 81 (60x^2 - 48x + 18).
        let p = Poly::new(&[-1.0, 7.0, -0.5, 3.0, -2.0, 1.0]);
        let expected = [15.96875, 24.0625, 39.5, 81.0];
        for (got, e) in p.eval_with_derivatives(1.5).iter().zip(expected) {
            assert!((got - e).abs() < 1e-12, "{got} vs {e}");
        }
        // And against the derivative polynomials elsewhere, lower degrees included.
        for c in [&[2.0][..], &[1.0, -3.0], &[0.5, 1.0, -2.0, 4.0]] {
            let p = Poly::new(c);
            let (v, a) = (p.derivative(), p.derivative().derivative());
            let want = [
                p.eval(-0.7),
                v.eval(-0.7),
                a.eval(-0.7),
                a.derivative().eval(-0.7),
            ];
            for (got, e) in p.eval_with_derivatives(-0.7).iter().zip(want) {
                assert!((got - e).abs() < 1e-13, "{c:?}: {got} vs {e}");
            }
        }
    }

    #[test]
    fn quintic_roots_are_found_in_order_to_rounding() {
        let p = product(&[0.1, 0.35, 0.5, 0.9, -2.0]);
        let roots = p.roots_in(0.0, 1.0);
        let expected = [0.1, 0.35, 0.5, 0.9];
        assert_eq!(roots.as_slice().len(), 4);
        for (r, e) in roots.as_slice().iter().zip(expected) {
            assert!((r - e).abs() < 1e-14, "{r} vs {e}");
        }
    }

    #[test]
    fn a_double_root_is_reported_once() {
        let p = product(&[0.25, 0.25, 0.75]);
        let roots = p.roots_in(0.0, 1.0);
        assert_eq!(roots.as_slice().len(), 2, "{:?}", roots.as_slice());
        assert!((roots.as_slice()[0] - 0.25).abs() < 1e-7);
        assert!((roots.as_slice()[1] - 0.75).abs() < 1e-14);
    }

    #[test]
    fn quadratic_roots_are_stable_when_one_is_tiny() {
        // x^2 - 1e8 x + 1: roots 1e-8 (to 1e-24) and 1e8.
        let p = Poly::new(&[1.0, -1e8, 1.0]);
        let roots = p.roots_in(0.0, 1.0);
        assert_eq!(roots.as_slice().len(), 1);
        assert!((roots.as_slice()[0] - 1e-8).abs() < 1e-22);
    }

    #[test]
    fn extrema_of_a_cubic_are_exact() {
        // p = x^3 - 3x: max |p| on [-1.5, 1.2] is 2 at x = -1 (p(-1) = 2) and p(1.2) = -1.872.
        let p = Poly::new(&[0.0, -3.0, 0.0, 1.0]);
        let (value, at) = p.max_abs(-1.5, 1.2);
        assert!((value - 2.0).abs() < 1e-15 && (at + 1.0).abs() < 1e-15);
        let (lo, hi) = p.range(-1.5, 1.2);
        assert!((lo + 2.0).abs() < 1e-15 && (hi - 2.0).abs() < 1e-15);
    }

    #[test]
    fn extrema_of_a_parabola_are_its_vertex_or_an_end() {
        // p = 1 - 4x + 2x^2 = 2(x - 1)^2 - 1: vertex -1 at x = 1; p(0.5) = p(1.5) = -0.5,
        // p(3) = 7.
        let p = Poly::new(&[1.0, -4.0, 2.0]);
        assert_eq!(p.max_abs(0.5, 1.5), (1.0, 1.0));
        assert_eq!(p.max_abs(0.0, 3.0), (7.0, 3.0));
        // A storage degree of 2 with a zero leading coefficient is a line: the ends.
        assert_eq!(Poly::new(&[1.0, -4.0, 0.0]).max_abs(0.0, 1.0), (3.0, 1.0));
    }

    #[test]
    fn integral_of_square_matches_the_antiderivative() {
        // (1 + 2x)^2 = 1 + 4x + 4x^2; integral over [0, 1] = 1 + 2 + 4/3.
        let p = Poly::new(&[1.0, 2.0]);
        assert!((p.integral_of_square(0.0, 1.0) - (3.0 + 4.0 / 3.0)).abs() < 1e-15);
    }
}
