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
        let (n, kl, width) = (self.n, self.kl, self.width);
        assert_eq!(b.len(), n * columns, "right-hand side size");
        let reach = self.ku + kl;
        // Row `i` holds column `j` at offset `j + kl - i` of its stored part.
        for k in 0..n {
            let last = (k + kl).min(n - 1);
            let end = (k + reach).min(n - 1);
            let mut pivot = k;
            for i in k + 1..=last {
                if self.a[i * width + kl + k - i].abs()
                    > self.a[pivot * width + kl + k - pivot].abs()
                {
                    pivot = i;
                }
            }
            if self.a[pivot * width + kl + k - pivot] == 0.0 {
                return Err(Singular { column: k });
            }
            if pivot != k {
                // Columns k..=end of both rows: contiguous in each.
                let (upper, lower) = self.a.split_at_mut(pivot * width);
                let row_k = &mut upper[k * width + kl..=k * width + kl + end - k];
                let row_p = &mut lower[kl + k - pivot..=kl + end - pivot];
                row_k.swap_with_slice(row_p);
                let (upper, lower) = b.split_at_mut(pivot * columns);
                upper[k * columns..(k + 1) * columns].swap_with_slice(&mut lower[..columns]);
            }
            let (upper, lower) = self.a.split_at_mut((k + 1) * width);
            let row_k = &upper[k * width..];
            let diagonal = row_k[kl];
            let (b_upper, b_lower) = b.split_at_mut((k + 1) * columns);
            let b_k = &b_upper[k * columns..];
            for i in k + 1..=last {
                let row_i = &mut lower[(i - k - 1) * width..(i - k) * width];
                let factor = row_i[kl + k - i] / diagonal;
                if factor == 0.0 {
                    continue;
                }
                row_i[kl + k - i] = 0.0;
                let targets = &mut row_i[kl + k + 1 - i..=kl + end - i];
                for (x, &y) in targets.iter_mut().zip(&row_k[kl + 1..=kl + end - k]) {
                    *x -= factor * y;
                }
                let b_i = &mut b_lower[(i - k - 1) * columns..(i - k) * columns];
                for (x, &y) in b_i.iter_mut().zip(b_k) {
                    *x -= factor * y;
                }
            }
        }
        for k in (0..n).rev() {
            let end = (k + reach).min(n - 1);
            let row_k = &self.a[k * width + kl..=k * width + kl + end - k];
            let (b_upper, b_lower) = b.split_at_mut((k + 1) * columns);
            let b_k = &mut b_upper[k * columns..];
            for (c, slot) in b_k.iter_mut().enumerate() {
                let mut s = *slot;
                for (j, &a) in row_k[1..].iter().enumerate() {
                    s -= a * b_lower[j * columns + c];
                }
                *slot = s / row_k[0];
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
