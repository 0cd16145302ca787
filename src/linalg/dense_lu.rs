//! Small dense LU for the coarsest multigrid level.
//!
//! faer's factorisation is called with `Par::Seq` explicitly: the coarse
//! matrix is a few hundred rows, so threads would not pay, and a sequential
//! factorisation is bit-reproducible whatever the rayon pool size (the
//! determinism requirement of the solver).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::{Mat, Par};

use super::csr::CsrMatrix;
use super::LinalgError;

/// P A = L U, packed in one column-major matrix (unit L below the diagonal).
#[derive(Debug, Clone)]
pub struct DenseLu {
    lu: Mat<f64>,
    /// Row permutation: row i of P A is row perm[i] of A.
    perm: Vec<usize>,
}

impl DenseLu {
    /// Factorises the (square) owned block of `a`. Fails if a pivot is zero
    /// or the factors are not finite.
    pub fn new(a: &CsrMatrix) -> Result<Self, LinalgError> {
        let n = a.n_rows;
        let mut m = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for (j, x) in a.row_entries(i) {
                if (j as usize) < n {
                    m[(i, j as usize)] += x;
                }
            }
        }
        let mut perm = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let par = Par::Seq;
        let mut buf = MemBuffer::new(lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        lu_in_place(
            m.as_mut(),
            &mut perm,
            &mut perm_inv,
            par,
            MemStack::new(&mut buf),
            Default::default(),
        );
        for k in 0..n {
            let u = m[(k, k)];
            if u == 0.0 || !u.is_finite() {
                return Err(LinalgError::ZeroPivot(k));
            }
        }
        Ok(Self { lu: m, perm })
    }

    /// Size of the system.
    pub fn n(&self) -> usize {
        self.perm.len()
    }

    /// x = A⁻¹ b.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let n = self.n();
        for i in 0..n {
            x[i] = b[self.perm[i]];
        }
        // Column-oriented sweeps: faer stores columns contiguously.
        for k in 0..n {
            let xk = x[k];
            if xk != 0.0 {
                let col = self.lu.col(k);
                for i in k + 1..n {
                    x[i] -= col[i] * xk;
                }
            }
        }
        for k in (0..n).rev() {
            let col = self.lu.col(k);
            let xk = x[k] / col[k];
            x[k] = xk;
            for i in 0..k {
                x[i] -= col[i] * xk;
            }
        }
    }
}
