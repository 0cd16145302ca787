//! Distributed Krylov solves: each rank holds the rows of its owned
//! unknowns, with columns numbered like its halo-extended particle arrays
//! (owned first, then ghosts; see [`HaloPlan`]). The mat-vec fills the halo
//! entries through the plan before multiplying; dot products reduce over
//! ranks through [`Comm`].
//!
//! There is no second BiCGSTAB: [`bicgstab`] already multiplies only
//! halo-extended vectors after `comm.exchange_halo`, and takes every sum
//! through `comm`, so binding the plan to the communicator
//! ([`HaloComm`]) makes it the distributed solver, and the serial path is
//! the same code as before (no extra indirection, nothing to measure away).
//!
//! [`Jacobi`](super::Jacobi) and [`Ilu0`](super::Ilu0) are local: they
//! skip halo columns (block Jacobi, block-Jacobi ILU(0)).
//! [`AmgPreconditioner::build`](super::AmgPreconditioner::build) is local
//! too (block-Jacobi AMG on [`owned_block`]), while
//! [`build_in`](super::AmgPreconditioner::build_in), which the PPE solver
//! uses, builds one hierarchy coupled across ranks, whose iteration count
//! stays that of one rank.

use std::collections::HashMap;

use super::bicgstab::{bicgstab, KrylovOptions, SolveStats};
use super::csr::CsrMatrix;
use super::precond::Preconditioner;
use super::LinalgError;
use crate::parallel::halo::{HaloComm, HaloPlan};
use crate::parallel::Comm;

/// The rows `local_ids[..n_owned]` of a matrix numbered by global index,
/// with columns renumbered to positions in `local_ids` (owned then ghosts).
/// A column that is not in `local_ids` means the halo is too narrow for the
/// matrix, which is an error naming the row and column.
pub fn local_rows(
    global: &CsrMatrix,
    local_ids: &[usize],
    n_owned: usize,
) -> Result<CsrMatrix, LinalgError> {
    let local_of: HashMap<usize, u32> = local_ids
        .iter()
        .enumerate()
        .map(|(k, &g)| (g, k as u32))
        .collect();
    let missing = std::sync::Mutex::new(None);
    let m = CsrMatrix::from_rows(n_owned, local_ids.len(), |i, cols, vals| {
        for (j, x) in global.row_entries(local_ids[i]) {
            match local_of.get(&(j as usize)) {
                Some(&l) => {
                    cols.push(l);
                    vals.push(x);
                }
                None => {
                    let mut g = missing.lock().unwrap_or_else(|e| e.into_inner());
                    g.get_or_insert((local_ids[i], j));
                }
            }
        }
    })?;
    if let Some((row, col)) = missing.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(LinalgError::Build(format!(
            "row {row} couples to column {col}, which is neither owned nor a ghost here: the halo is narrower than the matrix stencil"
        )));
    }
    Ok(m)
}

/// The square owned-by-owned block (halo columns dropped; a plain clone
/// in serial): what a local preconditioner sees.
pub fn owned_block(a: &CsrMatrix) -> Result<CsrMatrix, LinalgError> {
    let n = a.n_rows;
    if a.n_cols == n {
        return Ok(a.clone());
    }
    CsrMatrix::from_rows(n, n, |i, cols, vals| {
        for (j, x) in a.row_entries(i) {
            if (j as usize) < n {
                cols.push(j);
                vals.push(x);
            }
        }
    })
}

/// Collective: y = A x for a distributed matrix. `x` is halo-extended
/// (`plan.n_total()` long); its ghost entries are refreshed here.
pub fn dist_matvec(a: &CsrMatrix, plan: &HaloPlan, comm: &dyn Comm, x: &mut [f64], y: &mut [f64]) {
    plan.exchange(comm, x);
    a.matvec(x, y);
}

/// Collective: BiCGSTAB on a distributed matrix (`a`: owned rows, columns
/// numbered as `plan`'s halo-extended arrays). `b` and `x` hold the owned
/// entries. Every rank returns the same stats.
pub fn dist_bicgstab(
    a: &CsrMatrix,
    plan: &HaloPlan,
    b: &[f64],
    x: &mut [f64],
    pc: &dyn Preconditioner,
    opts: &KrylovOptions,
    comm: &dyn Comm,
) -> SolveStats {
    assert_eq!(
        a.n_rows, plan.n_owned,
        "dist_bicgstab: rows differ from owned count"
    );
    assert_eq!(
        a.n_cols,
        plan.n_total(),
        "dist_bicgstab: columns differ from owned + ghosts"
    );
    bicgstab(a, b, x, pc, opts, &HaloComm::new(comm, plan))
}
