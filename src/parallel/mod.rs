//! Communication between ranks. Every reduction the solver makes (Krylov dot
//! products, time-step limits, probe sums) goes through [`Comm`], so that the
//! serial build and an MPI build run the same code. The serial implementation
//! costs nothing: every call returns its argument.
//!
//! - [`decomposition`]: slabs along the longest axis, cut to balance load;
//! - [`bisection`](mod@bisection): boxes by recursive coordinate bisection;
//! - [`Layout`]: the run's choice of the two (by default the smaller halo);
//! - [`halo`]: ghost copies of the neighbours' particles, [`HaloComm`];
//! - [`migrate`](mod@migrate): particles that left the slab move to their owner;
//! - [`StepExchange`]: the few points where the time step talks to other
//!   ranks ([`NoExchange`] in serial, [`DomainExchange`] on several);
//! - [`RankedSimulation`]: a run on one rank of several;
//! - [`ThreadComm`]: P ranks as threads, for tests without MPI;
//! - `MpiComm` (feature `mpi`): the MPI communicator.

pub mod bisection;
mod comm;
pub mod decomposition;
mod domain_exchange;
mod exchange;
pub mod halo;
mod layout;
pub mod migrate;
#[cfg(feature = "mpi")]
mod mpi_comm;
mod ranked;
mod thread_comm;
mod timed_comm;

pub use bisection::{balanced_bisection, BisectionLayout};
pub use comm::{fold_sum, Comm, SerialComm};
pub use decomposition::{
    balanced_slabs, load_imbalance, Decomposition, RebalancePolicy, SlabLayout,
};
pub use domain_exchange::{halo_width, DomainExchange, ExchangeCounters};
pub use exchange::{NoExchange, StepExchange};
pub use halo::{HaloComm, HaloPlan, Word};
pub use layout::{ghost_count, ghosts_per_rank, DecompositionKind, Layout};
pub use migrate::{migrate, Migratable, MigrationStats};
#[cfg(feature = "mpi")]
pub use mpi_comm::{MpiComm, MpiInitError};
pub use ranked::RankedSimulation;
pub use thread_comm::ThreadComm;
pub use timed_comm::{SyncCounts, TimedComm};

/// Runs `f` on a worker of rayon's global pool (inline when already on one).
///
/// The step loop is full of small parallel loops (Krylov vector updates,
/// AMG levels). Started from a thread outside the pool, each of them has to
/// wake a worker and wait for it, which cost ≈ 20 % of a 16k-particle step
/// in kernel time; started on a worker, they run inline when the pool has
/// one thread and split without a hand-off otherwise (measured: 0.36 →
/// 0.60 M particle-steps/s on one thread for the 2D dam break at 16k).
pub fn run_on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        rayon::join(f, || ()).0
    }
}
