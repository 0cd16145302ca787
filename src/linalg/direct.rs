//! Direct sparse LU solve through faer, for verification of the iterative
//! solvers and for small systems. Not for production PPE sizes: fill-in of a
//! 2D/3D particle Laplacian grows like N^1.5 / N^2.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};

use super::csr::CsrMatrix;
use super::LinalgError;

/// Solves A x = b with faer's sparse LU (partial pivoting). `a` must be
/// square (no halo columns).
pub fn solve_direct(a: &CsrMatrix, b: &[f64]) -> Result<Vec<f64>, LinalgError> {
    let n = a.n_rows;
    if a.n_cols != n || b.len() != n {
        return Err(LinalgError::Dimension(format!(
            "direct solve needs a square matrix and matching rhs: {} x {}, rhs {}",
            a.n_rows,
            a.n_cols,
            b.len()
        )));
    }
    let mut trip = Vec::with_capacity(a.nnz());
    for i in 0..n {
        for (j, x) in a.row_entries(i) {
            trip.push(Triplet::new(i, j as usize, x));
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| LinalgError::Direct(format!("{e:?}")))?;
    let lu = m
        .sp_lu()
        .map_err(|e| LinalgError::Direct(format!("{e:?}")))?;
    let mut x = faer::Col::<f64>::from_fn(n, |i| b[i]);
    lu.solve_in_place(x.as_mat_mut());
    let x: Vec<f64> = (0..n).map(|i| x[i]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(LinalgError::Direct(
            "singular matrix (non-finite solution)".into(),
        ));
    }
    Ok(x)
}
