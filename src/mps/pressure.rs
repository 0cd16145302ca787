//! The PPE solve for the time step: the case's solver (default BiCGSTAB with
//! a reused AMG hierarchy, see `linalg::PpeSolver`), warm-started from the
//! previous pressure, with run totals for the summary.

use super::step::StepFailure;
use crate::linalg::{CsrMatrix, PpeSolver, SolveStats, SolverOptions};
use crate::parallel::Comm;

/// The PPE solver kept across steps, and its iteration totals.
pub struct PressureSolver {
    inner: PpeSolver,
    pub total_iterations: u64,
    pub solves: u64,
    pub hierarchy_builds: u64,
}

impl PressureSolver {
    pub fn new(options: SolverOptions) -> Self {
        PressureSolver {
            inner: PpeSolver::new(options),
            total_iterations: 0,
            solves: 0,
            hierarchy_builds: 0,
        }
    }

    pub fn options(&self) -> &SolverOptions {
        self.inner.options()
    }

    /// Forgets preconditioner state tied to the particle order (call after
    /// particles are reordered).
    pub fn invalidate(&mut self) {
        self.inner.invalidate();
    }

    /// Frees the solver's copy of the last step's matrix before the next is
    /// built, so that one PPE matrix is alive at a time, and returns it for
    /// its arrays to be reused.
    pub fn release_matrix(&mut self) -> CsrMatrix {
        self.inner.release_matrix()
    }

    /// Solves `A p = b`, `p` holding the warm start on entry. Takes the
    /// matrix, so the AMG hierarchy can keep it as its finest level.
    pub fn solve(
        &mut self,
        a: CsrMatrix,
        b: &[f64],
        p: &mut [f64],
        comm: &dyn Comm,
    ) -> Result<SolveStats, StepFailure> {
        let report = self
            .inner
            .solve_owned(a, b, p, comm)
            .map_err(|e| StepFailure::Matrix(e.to_string()))?;
        let stats = report.stats;
        self.total_iterations += stats.iterations as u64;
        self.solves += 1;
        if report.setup == crate::linalg::Setup::Built {
            self.hierarchy_builds += 1;
        }
        if !stats.converged {
            return Err(StepFailure::SolverFailed {
                iterations: stats.iterations,
                residual: stats.relative_residual,
            });
        }
        Ok(stats)
    }
}
