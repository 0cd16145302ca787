//! ILU(0): incomplete LU on the sparsity pattern of A.
//!
//! A strong single-level preconditioner for diagonally dominant M-matrices,
//! but both the factorisation and the triangular solves are sequential
//! recurrences, so it uses one core whatever the thread count, and its
//! iteration count still grows with N. Kept as a reference point for AMG.
//! Halo columns (>= n_rows) are ignored: across ranks this is block-Jacobi ILU.
//! The factors live in the matrix's single-precision storage and are
//! eliminated in it: a preconditioner's rounding changes its quality, never
//! the solution BiCGSTAB converges to.

use super::Preconditioner;
use crate::linalg::csr::CsrMatrix;
use crate::linalg::LinalgError;

/// L (unit lower, strictly below the diagonal) and U (diagonal and above)
/// stored together in the pattern of the owned block of A.
#[derive(Debug, Clone)]
pub struct Ilu0 {
    lu: CsrMatrix,
    /// Position of the diagonal entry in each row of `lu`.
    diag: Vec<usize>,
}

impl Ilu0 {
    /// Factorises; fails on a missing or zero pivot.
    pub fn new(a: &CsrMatrix) -> Result<Self, LinalgError> {
        let n = a.n_rows;
        let mut lu = a.clone();
        let mut diag = Vec::with_capacity(n);
        for i in 0..n {
            let (c, _) = lu.row(i);
            let k = c
                .binary_search(&(i as u32))
                .map_err(|_| LinalgError::ZeroDiagonal(i))?;
            diag.push(lu.row_ptr[i] + k);
        }
        // pos[j] = slot of column j in the current row i, or MAX.
        let mut pos = vec![usize::MAX; n];
        for i in 0..n {
            let (lo, hi) = (lu.row_ptr[i], lu.row_ptr[i + 1]);
            for p in lo..hi {
                let j = lu.col_idx[p] as usize;
                if j < n {
                    pos[j] = p;
                }
            }
            for p in lo..diag[i] {
                let k = lu.col_idx[p] as usize;
                let l = lu.values[p] / lu.values[diag[k]];
                lu.values[p] = l;
                for q in diag[k] + 1..lu.row_ptr[k + 1] {
                    let j = lu.col_idx[q] as usize;
                    if j < n && pos[j] != usize::MAX {
                        lu.values[pos[j]] -= l * lu.values[q];
                    }
                }
            }
            let u = lu.values[diag[i]];
            if u == 0.0 || !u.is_finite() {
                return Err(LinalgError::ZeroPivot(i));
            }
            for p in lo..hi {
                let j = lu.col_idx[p] as usize;
                if j < n {
                    pos[j] = usize::MAX;
                }
            }
        }
        Ok(Self { lu, diag })
    }
}

impl Preconditioner for Ilu0 {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = self.diag.len();
        let lu = &self.lu;
        // Forward: L y = r (unit diagonal), y stored in z.
        for i in 0..n {
            let mut s = r[i];
            for p in lu.row_ptr[i]..self.diag[i] {
                s -= f64::from(lu.values[p]) * z[lu.col_idx[p] as usize];
            }
            z[i] = s;
        }
        // Backward: U z = y.
        for i in (0..n).rev() {
            let mut s = z[i];
            for p in self.diag[i] + 1..lu.row_ptr[i + 1] {
                let j = lu.col_idx[p] as usize;
                if j < n {
                    s -= f64::from(lu.values[p]) * z[j];
                }
            }
            z[i] = s / f64::from(lu.values[self.diag[i]]);
        }
    }
}
