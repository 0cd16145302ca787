//! Preconditioners for the Krylov solvers: `z ≈ A⁻¹ r`.
//!
//! All of them are used as *right* preconditioners by
//! [`bicgstab`](super::bicgstab::bicgstab), so they need not be symmetric, and
//! an approximate inverse built for an older matrix of the same size is still
//! a valid (if weaker) preconditioner — the basis of hierarchy reuse in
//! [`amg`].

mod aggregation;
pub mod amg;
mod amg_dist;
pub mod ilu0;
pub mod jacobi;
mod rebuild_policy;
mod smoother;

pub use amg::{AmgOptions, AmgPreconditioner, AmgReuse, LevelInfo, SmootherKind};
pub use ilu0::Ilu0;
pub use rebuild_policy::RebuildPolicy;

use crate::parallel::Comm;
pub use jacobi::Jacobi;

/// An approximate inverse of the system matrix, applied to owned entries.
///
/// `Sync` because solvers may share one across rayon tasks; `apply` takes
/// `&self`, so implementations that need scratch space keep it behind a lock.
pub trait Preconditioner: Sync {
    /// z = M⁻¹ r, with `r.len() == z.len() ==` the matrix's `n_rows`.
    fn apply(&self, r: &[f64], z: &mut [f64]);

    /// Like [`apply`](Self::apply), inside a Krylov solve over `comm`
    /// (bound to the system's halo, see
    /// [`HaloComm`](crate::parallel::HaloComm)). Local preconditioners
    /// ignore it; a distributed AMG hierarchy exchanges halos and gathers
    /// its coarse problem through it. Collective for those.
    fn apply_in(&self, r: &[f64], z: &mut [f64], comm: &dyn Comm) {
        let _ = comm;
        self.apply(r, z);
    }
}

/// No preconditioning: z = r.
#[derive(Debug, Default, Clone, Copy)]
pub struct Identity;

impl Preconditioner for Identity {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        z.copy_from_slice(r);
    }
}
