//! A banded linear solver: Gaussian elimination with partial pivoting on a matrix with
//! `kl` sub-diagonals and `ku` super-diagonals, in O(n kl (kl + ku)) operations, for
//! several right-hand sides at once (one per joint).

/// A square banded matrix. Row `i` stores columns `i - kl ..= i + ku + kl`; the extra
/// `kl` columns hold the fill-in that row exchanges create.
#[derive(Clone, Debug)]
pub struct BandedMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    a: Vec<f64>,
}

/// The matrix is singular (no pivot in column `column`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular {
    /// The column without a pivot.
    pub column: usize,
}

impl BandedMatrix {
    /// An `n x n` zero matrix with `kl` sub- and `ku` super-diagonals.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            width,
            a: vec![0.0; n * width],
        }
    }

    fn index(&self, i: usize, j: usize) -> usize {
        i * self.width + (j + self.kl - i)
    }

    /// Sets entry `(i, j)`.
    ///
    /// # Panics
    /// When `(i, j)` is outside the band.
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        assert!(
            j + self.kl >= i && j <= i + self.ku,
            "({i}, {j}) is outside the band"
        );
        let k = self.index(i, j);
        self.a[k] = value;
    }

    /// Solves `A X = B` in place: `b` holds `B` row-major with `columns` columns on entry
    /// and `X` on return.
    pub fn solve(mut self, b: &mut [f64], columns: usize) -> Result<(), Singular> {
        let n = self.n;
        assert_eq!(b.len(), n * columns, "right-hand side size");
        let reach = self.ku + self.kl;
        for k in 0..n {
            let last = (k + self.kl).min(n - 1);
            let mut pivot = k;
            for i in k + 1..=last {
                if self.a[self.index(i, k)].abs() > self.a[self.index(pivot, k)].abs() {
                    pivot = i;
                }
            }
            if self.a[self.index(pivot, k)] == 0.0 {
                return Err(Singular { column: k });
            }
            let end = (k + reach).min(n - 1);
            if pivot != k {
                for j in k..=end {
                    let (x, y) = (self.index(k, j), self.index(pivot, j));
                    self.a.swap(x, y);
                }
                for c in 0..columns {
                    b.swap(k * columns + c, pivot * columns + c);
                }
            }
            let diagonal = self.a[self.index(k, k)];
            for i in k + 1..=last {
                let ik = self.index(i, k);
                let factor = self.a[ik] / diagonal;
                if factor == 0.0 {
                    continue;
                }
                self.a[ik] = 0.0;
                for j in k + 1..=end {
                    let (ij, kj) = (self.index(i, j), self.index(k, j));
                    self.a[ij] -= factor * self.a[kj];
                }
                for c in 0..columns {
                    b[i * columns + c] -= factor * b[k * columns + c];
                }
            }
        }
        for k in (0..n).rev() {
            let end = (k + reach).min(n - 1);
            for c in 0..columns {
                let mut s = b[k * columns + c];
                for j in k + 1..=end {
                    s -= self.a[self.index(k, j)] * b[j * columns + c];
                }
                b[k * columns + c] = s / self.a[self.index(k, k)];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_row_exchanges() {
        // [[0, 1, 2], [1, 0, 1], [0, 3, 1]] x = [8, 4, 9] has x = (1, 2, 3); a zero first
        // pivot forces an exchange.
        let mut m = BandedMatrix::zeros(3, 1, 2);
        for (i, j, v) in [
            (0, 1, 1.0),
            (0, 2, 2.0),
            (1, 0, 1.0),
            (1, 2, 1.0),
            (2, 1, 3.0),
            (2, 2, 1.0),
        ] {
            m.set(i, j, v);
        }
        let mut b = vec![8.0, 4.0, 9.0];
        m.solve(&mut b, 1).unwrap();
        for (x, e) in b.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - e).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut m = BandedMatrix::zeros(2, 1, 1);
        m.set(0, 0, 1.0);
        m.set(0, 1, 2.0);
        m.set(1, 0, 2.0);
        m.set(1, 1, 4.0);
        let mut b = vec![1.0, 2.0];
        assert!(m.solve(&mut b, 1).is_err());
    }
}
