//! [`PpeSolver`]: the object the time loop keeps from step to step. It
//! turns [`SolverOptions`] into a solve and owns the preconditioner between
//! steps, so that an AMG hierarchy is renewed only when it has degraded.

use super::bicgstab::{bicgstab, SolveStats};
use super::csr::CsrMatrix;
use super::direct::solve_direct;
use super::options::{LinearSolver, PreconditionerKind, SolverOptions};
use super::precond::{AmgPreconditioner, AmgReuse, Identity, Ilu0, Jacobi, RebuildPolicy};
use super::reduce::norm2;
use super::LinalgError;
use crate::parallel::Comm;

/// What the last [`PpeSolver::solve`] did to the preconditioner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setup {
    /// Built from scratch (first step, degraded, or size change).
    Built,
    /// Aggregates kept, operators recomputed.
    Refreshed,
    /// Old hierarchy reused with the new fine matrix.
    Reused,
    /// No persistent preconditioner (Jacobi/ILU are rebuilt every step, the
    /// direct solver has none).
    PerStep,
}

/// A solve's statistics plus what happened to the preconditioner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpeReport {
    pub stats: SolveStats,
    pub setup: Setup,
    /// A reused hierarchy failed to converge and the step was solved again
    /// with a fresh one.
    pub retried: bool,
}

/// Pressure solver kept across time steps.
#[derive(Debug)]
pub struct PpeSolver {
    opts: SolverOptions,
    amg: Option<AmgPreconditioner>,
    policy: RebuildPolicy,
    renew: bool,
}

impl PpeSolver {
    pub fn new(opts: SolverOptions) -> Self {
        let policy = RebuildPolicy::new(opts.amg.rebuild_factor);
        Self {
            opts,
            amg: None,
            policy,
            renew: false,
        }
    }

    pub fn options(&self) -> &SolverOptions {
        &self.opts
    }

    /// Drops the kept hierarchy (e.g. after the particle count changed).
    pub fn invalidate(&mut self) {
        self.amg = None;
    }

    /// Frees the kept hierarchy's copy of the last matrix (see
    /// [`AmgPreconditioner::release_fine_matrix`]): call before building the
    /// next matrix, which [`solve_owned`](Self::solve_owned) then installs.
    /// A later [`solve`](Self::solve) with a borrowed matrix installs it too.
    /// Returns the released matrix (an empty one when none was kept), whose
    /// arrays the next matrix reuses ([`CsrMatrix::from_rows_in`]).
    pub fn release_matrix(&mut self) -> CsrMatrix {
        self.amg
            .as_mut()
            .and_then(|h| h.release_fine_matrix())
            .unwrap_or_else(|| CsrMatrix::zeros(0, 0))
    }

    /// Solves A x = b; `x` is the warm start (last step's pressure) on entry.
    /// Errors are setup failures (zero pivot, singular direct solve); a
    /// Krylov solve that does not converge is reported in the stats.
    pub fn solve(
        &mut self,
        a: &CsrMatrix,
        b: &[f64],
        x: &mut [f64],
        comm: &dyn Comm,
    ) -> Result<PpeReport, LinalgError> {
        let k = self.opts.krylov();
        let per_step = |stats| PpeReport {
            stats,
            setup: Setup::PerStep,
            retried: false,
        };
        if self.opts.solver == LinearSolver::Direct {
            let sol = solve_direct(a, b)?;
            x.copy_from_slice(&sol);
            let mut r = vec![0.0; a.n_rows];
            a.residual(b, x, &mut r);
            let bn = norm2(b, comm);
            let rel = if bn > 0.0 { norm2(&r, comm) / bn } else { 0.0 };
            return Ok(per_step(SolveStats {
                iterations: 0,
                relative_residual: rel,
                converged: rel <= self.opts.rel_tol,
                breakdown: false,
            }));
        }
        match self.opts.preconditioner {
            PreconditionerKind::None => Ok(per_step(bicgstab(a, b, x, &Identity, &k, comm))),
            PreconditionerKind::Jacobi => {
                let pc = agreed(comm, Jacobi::new(a))?;
                Ok(per_step(bicgstab(a, b, x, &pc, &k, comm)))
            }
            PreconditionerKind::Ilu0 => {
                let pc = agreed(comm, Ilu0::new(a))?;
                Ok(per_step(bicgstab(a, b, x, &pc, &k, comm)))
            }
            PreconditionerKind::Amg => self.solve_amg(Fine::Borrowed(a), b, x, comm),
        }
    }

    /// Like [`solve`](Self::solve), taking the matrix. With AMG the matrix
    /// moves into the hierarchy's finest level and BiCGSTAB multiplies by
    /// that copy, so the PPE matrix is held once: the memory of one fine
    /// matrix per particle (≈ 160 B in 2D, ≈ 400 B in 3D) is saved.
    pub fn solve_owned(
        &mut self,
        a: CsrMatrix,
        b: &[f64],
        x: &mut [f64],
        comm: &dyn Comm,
    ) -> Result<PpeReport, LinalgError> {
        // A hierarchy that is one dense LU holds no fine matrix to multiply
        // by, so small systems keep theirs. (A rank's rows of a distributed
        // matrix stay whole, halo columns included, in the hierarchy.)
        let small = a.n_rows <= 4 * self.opts.amg.max_coarse.max(100);
        if self.opts.solver == LinearSolver::Direct
            || self.opts.preconditioner != PreconditionerKind::Amg
            || small
        {
            return self.solve(&a, b, x, comm);
        }
        self.solve_amg(Fine::Owned(a), b, x, comm)
    }

    fn solve_amg(
        &mut self,
        a: Fine,
        b: &[f64],
        x: &mut [f64],
        comm: &dyn Comm,
    ) -> Result<PpeReport, LinalgError> {
        let k = self.opts.krylov();
        let n = a.rows();
        // Building a distributed hierarchy is collective, so whether to keep
        // the old one is decided by all ranks together, and a setup error on
        // one rank is an error on all (none goes on into a solve alone).
        let fits = !comm.any(self.amg.as_ref().is_none_or(|h| h.n() != n));
        let res = agreed(comm, self.set_up(a, fits, comm));
        let (setup, borrowed) = match res {
            Ok(v) => v,
            Err(e) => {
                self.amg = None;
                return Err(e);
            }
        };
        if setup != Setup::Reused {
            self.policy.note_build();
        }
        let Some(h) = self.amg.as_ref() else {
            return Err(LinalgError::Build("no AMG hierarchy".into()));
        };
        // The matrix to multiply by: the caller's, or the hierarchy's copy.
        let Some(m) = borrowed.or_else(|| h.fine_matrix()) else {
            return Err(LinalgError::Build(
                "AMG hierarchy holds no fine matrix".into(),
            ));
        };
        let mut stats = bicgstab(m, b, x, h, &k, comm);
        let mut retried = false;
        if !stats.converged && setup == Setup::Reused {
            // The stale hierarchy failed: rebuild and continue from the
            // current x (at least as good a warm start as the old one).
            let fresh = agreed(comm, AmgPreconditioner::build_in(m, &self.opts.amg, comm))?;
            let again = bicgstab(m, b, x, &fresh, &k, comm);
            self.amg = Some(fresh);
            self.policy.note_build();
            stats = SolveStats {
                iterations: stats.iterations + again.iterations,
                ..again
            };
            retried = true;
        }
        self.policy.observe(stats.iterations);
        self.renew = self.policy.degraded(stats.iterations);
        Ok(PpeReport {
            stats,
            setup,
            retried,
        })
    }

    /// Installs the step's matrix in the kept hierarchy, or renews it.
    /// Returns what was done and the caller's matrix if it was borrowed.
    fn set_up<'a>(
        &mut self,
        a: Fine<'a>,
        fits: bool,
        comm: &dyn Comm,
    ) -> Result<(Setup, Option<&'a CsrMatrix>), LinalgError> {
        let refresh = self.opts.amg.reuse == AmgReuse::Refresh;
        Ok(match (self.amg.as_mut(), a) {
            (Some(h), Fine::Borrowed(a)) if fits && !self.renew => {
                h.update_fine_matrix_in(a, comm)?;
                (Setup::Reused, Some(a))
            }
            (Some(h), Fine::Owned(a)) if fits && !self.renew => {
                h.update_fine_matrix_owned_in(a, comm)?;
                (Setup::Reused, None)
            }
            (Some(h), a) if fits && refresh => {
                h.refresh_in(a.as_ref(), comm)?;
                (Setup::Refreshed, a.borrowed())
            }
            // A renewed hierarchy replaces the old one: drop that first, so
            // the two are never alive together.
            (_, Fine::Borrowed(a)) => {
                self.amg = None;
                self.amg = Some(AmgPreconditioner::build_in(a, &self.opts.amg, comm)?);
                (Setup::Built, Some(a))
            }
            (_, Fine::Owned(a)) => {
                self.amg = None;
                self.amg = Some(AmgPreconditioner::build_owned_in(a, &self.opts.amg, comm)?);
                (Setup::Built, None)
            }
        })
    }
}

/// A setup result that every rank shares: an error on any rank is an error
/// on all (its own message where it happened), so no rank goes on alone
/// into the collective Krylov solve while another has stopped.
fn agreed<T>(comm: &dyn Comm, r: Result<T, LinalgError>) -> Result<T, LinalgError> {
    match (comm.any(r.is_err()), r) {
        (false, r) | (true, r @ Err(_)) => r,
        (true, Ok(_)) => Err(LinalgError::Build(
            "preconditioner setup failed on another rank".into(),
        )),
    }
}

/// The system matrix as the caller hands it over: kept by the caller, or
/// given to the hierarchy.
enum Fine<'a> {
    Borrowed(&'a CsrMatrix),
    Owned(CsrMatrix),
}

impl<'a> Fine<'a> {
    fn rows(&self) -> usize {
        self.as_ref().n_rows
    }

    fn as_ref(&self) -> &CsrMatrix {
        match self {
            Fine::Borrowed(a) => a,
            Fine::Owned(a) => a,
        }
    }

    fn borrowed(&self) -> Option<&'a CsrMatrix> {
        match self {
            Fine::Borrowed(a) => Some(a),
            Fine::Owned(_) => None,
        }
    }
}
