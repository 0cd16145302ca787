//! Sparse linear algebra for the pressure Poisson equation (PPE).
//!
//! The PPE of the MPS method has one unknown per fluid particle; its matrix
//! is an M-matrix-like, nearly symmetric, diagonally dominant particle
//! Laplacian with identity rows at the free surface. Its size is constant
//! over a run while its pattern drifts slowly, which shapes everything here:
//!
//! - [`csr`]: the CSR matrix, a parallel deterministic row builder, matvec;
//! - [`reduce`]: dot products and norms that are bit-identical for any
//!   thread count (so runs are reproducible), reduced through [`Comm`];
//! - [`bicgstab`]: right-preconditioned BiCGSTAB (the matrix is
//!   non-symmetric), with breakdown detection;
//! - [`precond`]: Jacobi, ILU(0), and smoothed-aggregation AMG whose
//!   hierarchy is kept across steps and renewed only when it degrades;
//! - [`dist`]: the distributed mat-vec and BiCGSTAB (rows owned by rank,
//!   halo columns filled by the halo exchange), local preconditioners;
//! - [`direct`]: faer sparse LU, to verify the iterative solvers;
//! - [`options`]: the case-file options; [`solver`]: [`PpeSolver`], which
//!   the time loop keeps from step to step;
//! - [`testmat`]: synthetic PPE-like matrices for tests and benchmarks.
//!
//! [`Comm`]: crate::parallel::Comm

pub mod bicgstab;
pub mod csr;
mod dense_lu;
pub mod direct;
pub mod dist;
pub mod options;
pub mod precond;
pub mod reduce;
pub mod solver;
pub mod testmat;

pub use bicgstab::{bicgstab, KrylovOptions, SolveStats};
pub use csr::{CsrMatrix, Entry, RowForm};
pub use direct::solve_direct;
pub use options::{LinearSolver, PreconditionerKind, SolverOptions};
pub use precond::{
    AmgOptions, AmgPreconditioner, AmgReuse, Identity, Ilu0, Jacobi, Preconditioner, RebuildPolicy,
    SmootherKind,
};
pub use solver::{PpeReport, PpeSolver, Setup};

/// Errors of matrix construction and solver setup.
#[derive(Debug, thiserror::Error)]
pub enum LinalgError {
    #[error("matrix build: {0}")]
    Build(String),
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    #[error("{0} columns do not fit 32-bit column indices")]
    TooLarge(usize),
    #[error("row {0} has a zero or missing diagonal")]
    ZeroDiagonal(usize),
    #[error("zero pivot at row {0}")]
    ZeroPivot(usize),
    #[error("direct solve failed: {0}")]
    Direct(String),
}
