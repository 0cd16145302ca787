//! The few points where a time step on several ranks talks to the other
//! ranks, as one small trait the step calls: [`StepExchange`].
//!
//! A rank's particle arrays hold its owned particles first, then ghost
//! copies of the neighbours' particles (see [`halo`](super::halo)). A
//! ghost's own neighbourhood is cut off by the halo's edge, so the step's
//! neighbour walks run over the owned entries only, and after each walk
//! whose result a later neighbour sum reads, the step hands the array to
//! the exchange, which gives the ghosts their owners' values (the PPE rows
//! of ghosts are not built at all: the solve takes owned rows). That is
//! how quantities that need neighbours of neighbours stay exact with a
//! halo one radius wide, without walking the halo (a tenth of a 3D rank's
//! particles at two ranks).
//!
//! The serial implementation, [`NoExchange`], does nothing at every point
//! (and the end-of-step search is the plain one), so the serial step is the
//! same code with the same bits as before the trait existed.

use super::Comm;
use crate::dim::Vector;
use crate::linalg::CsrMatrix;
use crate::linalg::SolveStats;
use crate::mps::pressure::PressureSolver;
use crate::mps::state::State;
use crate::mps::step::StepFailure;

/// What the time step asks of the other ranks.
pub trait StepExchange<const D: usize> {
    /// How many of the `total` local entries are owned (the rest are
    /// ghosts). Counts and checks that must not see a particle twice use
    /// the owned prefix.
    fn owned(&self, total: usize) -> usize;

    /// Overwrites the ghost entries of a per-particle array with their
    /// owners' values.
    fn vectors(&mut self, comm: &dyn Comm, values: &mut [Vector<D>]);
    /// As [`vectors`](Self::vectors), for scalars.
    fn scalars(&mut self, comm: &dyn Comm, values: &mut [f64]);
    /// As [`vectors`](Self::vectors), for flags.
    fn flags(&mut self, comm: &dyn Comm, values: &mut [bool]);

    /// Solves the PPE `a p = b` assembled over owned and ghost rows; `p`
    /// (owned and ghosts) holds the warm start on entry and the pressure,
    /// ghosts included, on exit.
    fn solve_pressure(
        &mut self,
        comm: &dyn Comm,
        solver: &mut PressureSolver,
        a: CsrMatrix,
        b: &[f64],
        p: &mut [f64],
    ) -> Result<SolveStats, StepFailure>;

    /// Whether the end-of-step check failed on any rank (`here`: on this
    /// one), so that every rank stops at the same step.
    fn failed_anywhere(&mut self, comm: &dyn Comm, here: bool) -> bool;

    /// End of the step, positions final: rebuild the search structures
    /// (on several ranks: after migrating particles and renewing the halo).
    /// Particles outside the domain box are removed first
    /// (`State::remove_escaped`); returns how many this rank removed.
    fn settle(&mut self, comm: &dyn Comm, state: &mut State<D>) -> usize;

    /// Reorders particles by cell (memory locality), between steps.
    fn sort_by_cell(&mut self, comm: &dyn Comm, state: &mut State<D>);
}

/// One rank: nothing to exchange.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoExchange;

impl<const D: usize> StepExchange<D> for NoExchange {
    fn owned(&self, total: usize) -> usize {
        total
    }
    fn vectors(&mut self, _: &dyn Comm, _: &mut [Vector<D>]) {}
    fn scalars(&mut self, _: &dyn Comm, _: &mut [f64]) {}
    fn flags(&mut self, _: &dyn Comm, _: &mut [bool]) {}
    fn solve_pressure(
        &mut self,
        comm: &dyn Comm,
        solver: &mut PressureSolver,
        a: CsrMatrix,
        b: &[f64],
        p: &mut [f64],
    ) -> Result<SolveStats, StepFailure> {
        solver.solve(a, b, p, comm)
    }
    fn failed_anywhere(&mut self, _: &dyn Comm, here: bool) -> bool {
        here
    }
    fn settle(&mut self, _: &dyn Comm, state: &mut State<D>) -> usize {
        let removed = state.remove_escaped();
        // The frames found here serve the next step (its explicit part at
        // these positions), so they take these positions as the plate
        // sides, as that step's `begin_step` will (see `State::begin_step`).
        state.begin_step();
        state.refresh_search();
        removed
    }
    fn sort_by_cell(&mut self, _: &dyn Comm, state: &mut State<D>) {
        state.sort_by_cell();
    }
}
