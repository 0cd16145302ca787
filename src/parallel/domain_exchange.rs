//! [`DomainExchange`]: the [`StepExchange`] of a run cut into one region
//! per rank (slabs or bisection boxes, see [`Layout`]). It owns the
//! decomposition (the layout, the halo plan) and does the
//! step's communication: ghost refreshes, the distributed PPE solve, and at
//! the end of each step migration, rebalancing and a new halo.
//!
//! Halo width: every neighbour sum of the step (number density, Laplacian,
//! gradient, free-surface test, shifting, collisions) reaches at most `r`
//! = the largest of their radii. Ghosts are chosen once per step, at its
//! start, but particles move during the step: an owned particle and a
//! particle that was just outside the halo can each move up to one step's
//! displacement towards each other before the last neighbour sum. The
//! Courant limit (0.2 l0 per step at the default courant number) plus the
//! shifting cap (0.1 l0) bound each displacement by about 0.3 l0, so the
//! halo is `r + l0` wide, and the migration check at the end of the step
//! counts the steps where some particle moved more than `l0/2` (its half
//! of the margin; `ExchangeCounters::margin_exceeded`, zero in the tests).
//!
//! Wall markers are replicated on every rank (they are few: a surface
//! against a volume), so mirror frames of ghosts are computed locally and
//! equal their owners'.

use super::decomposition::{load_imbalance, RebalancePolicy};
use super::halo::{HaloComm, HaloPlan};
use super::layout::{DecompositionKind, Layout};
use super::migrate::{migrate, Migratable};
use super::{Comm, Decomposition, StepExchange};
use crate::dim::Vector;
use crate::linalg::{CsrMatrix, SolveStats};
use crate::mps::params::MpsParams;
use crate::mps::pressure::PressureSolver;
use crate::mps::state::State;
use crate::mps::step::StepFailure;
use crate::particles::Particles;

/// Totals over a run, on this rank.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExchangeCounters {
    /// Particles sent to / received from other ranks by migration.
    pub sent: u64,
    pub received: u64,
    /// Re-cuts of the layout.
    pub rebalances: u64,
    /// Ghost entries summed over steps (mean halo = ghost_steps / steps).
    pub ghost_steps: u64,
    pub steps: u64,
    /// Largest displacement of a particle over one step [m], and the steps
    /// where it exceeded the halo margin's share (`l0/2`): a neighbour sum
    /// may then have missed a particle, so results are suspect (lower the
    /// Courant number).
    pub largest_move: f64,
    pub margin_exceeded: u64,
}

/// The decomposition of one rank and the step's communication.
pub struct DomainExchange<const D: usize> {
    pub layout: Layout<D>,
    /// What the user asked for (`Auto` re-chooses at every re-cut).
    pub kind: DecompositionKind,
    pub plan: HaloPlan,
    /// Halo width (see the module docs).
    pub width: f64,
    /// `None`: the cuts stay where they were first put.
    pub rebalance: Option<RebalancePolicy>,
    pub counters: ExchangeCounters,
    /// The case's domain (slabs cut across its longest axis).
    domain: (Vector<D>, Vector<D>),
    /// The lattice spacing (histogram bins are a quarter of it).
    spacing: f64,
    /// Largest displacement of an owned particle over one step that the
    /// halo margin allows.
    max_move: f64,
    sort_next: bool,
    /// Particles left, arrived or were reordered since the last solve: a
    /// kept AMG hierarchy no longer matches the unknowns.
    renumbered: bool,
    /// Positions at the start of the step (owned), for the displacement check.
    start: Vec<Vector<D>>,
}

/// Halo width for a case: the largest radius any neighbour sum of the step
/// uses, plus one spacing of margin for the motion during a step.
pub fn halo_width<const D: usize>(params: &MpsParams<D>) -> f64 {
    let mut r = params.re_max();
    if let Some(k) = &params.surface_kernel {
        r = r.max(k.re);
    }
    if let Some(s) = &params.shifting {
        r = r.max(s.support);
    }
    if let Some(c) = &params.collision {
        r = r.max(c.distance);
    }
    r + params.spacing
}

impl<const D: usize> DomainExchange<D> {
    /// Collective: a balanced layout of `kind` for `particles` (the whole
    /// case, the same on every rank), keeping only this rank's share in
    /// `particles`.
    pub fn split(
        comm: &dyn Comm,
        particles: &mut Particles<D>,
        params: &MpsParams<D>,
        domain: (Vector<D>, Vector<D>),
        kind: DecompositionKind,
        rebalance: Option<RebalancePolicy>,
    ) -> Self {
        let (rank, size) = (comm.rank(), comm.size());
        let width = halo_width(params);
        // Each rank takes every size-th particle, so that the collective
        // histograms and counts see each particle once.
        let share: Vec<Vector<D>> = particles
            .position
            .iter()
            .skip(rank)
            .step_by(size)
            .copied()
            .collect();
        let layout = Layout::balanced(
            kind,
            comm,
            &share,
            (&domain.0, &domain.1),
            params.spacing,
            width,
        );
        let kept: Vec<u32> = (0..particles.len() as u32)
            .filter(|&i| layout.owner_of(&particles.position[i as usize]) == rank)
            .collect();
        particles.permute(&kept);
        let n = particles.len();
        DomainExchange {
            layout,
            kind,
            plan: HaloPlan::none(n),
            width,
            rebalance,
            counters: ExchangeCounters::default(),
            domain,
            spacing: params.spacing,
            max_move: 0.5 * params.spacing,
            sort_next: false,
            renumbered: true,
            start: Vec::new(),
        }
    }

    /// Owned particle count.
    pub fn n_owned(&self) -> usize {
        self.plan.n_owned
    }

    /// Collective: drops the ghosts, migrates, re-cuts if the load drifted,
    /// sorts if asked, and appends fresh ghosts; then rebuilds the search.
    /// Also the first halo of a run (no ghosts yet).
    pub fn renew(&mut self, comm: &dyn Comm, state: &mut State<D>) -> usize {
        truncate(&mut state.particles, self.plan.n_owned);
        let p = &state.particles;
        if self.start.len() == p.len() {
            let moved = p
                .position
                .iter()
                .zip(&self.start)
                .map(|(x, s)| (x - s).norm())
                .fold(0.0, f64::max);
            let moved = comm.max_f64(moved);
            self.counters.largest_move = self.counters.largest_move.max(moved);
            if moved > self.max_move {
                self.counters.margin_exceeded += 1;
            }
        }
        // Owned particles only now, so each is removed by its owner once.
        let removed = state.remove_escaped();
        let p = &mut state.particles;
        let m = migrate(comm, &self.layout, p);
        let mut renumbered = removed > 0 || m.sent + m.received > 0;
        self.counters.sent += m.sent as u64;
        self.counters.received += m.received as u64;
        if let Some(policy) = self.rebalance {
            let imbalance = load_imbalance(comm, p.len() as f64);
            if policy.should_rebalance(imbalance) {
                self.layout = Layout::balanced(
                    self.kind,
                    comm,
                    &p.position,
                    (&self.domain.0, &self.domain.1),
                    self.spacing,
                    self.width,
                );
                let m = migrate(comm, &self.layout, p);
                renumbered |= m.sent + m.received > 0;
                self.counters.sent += m.sent as u64;
                self.counters.received += m.received as u64;
                self.counters.rebalances += 1;
            }
        }
        let sorted = std::mem::take(&mut self.sort_next);
        if sorted {
            state.grid.rebuild(&state.particles.position);
            let order = state.grid.cell_order().to_vec();
            state.particles.permute(&order);
            renumbered = true;
        }
        self.renumbered |= renumbered;
        let p = &mut state.particles;
        self.start.clone_from(&p.position);
        self.plan = HaloPlan::for_layout(comm, &self.layout, &p.position, self.width);
        append_ghosts(comm, &self.plan, p);
        self.counters.ghost_steps += self.plan.n_ghost() as u64;
        self.counters.steps += 1;
        // Plate sides are the positions as they are now, owned and ghosts
        // alike, as in the serial `settle`: every particle was put back on
        // its own side during the step, so nothing about a side has to
        // travel with a migrating particle or a ghost.
        state.begin_step();
        state.refresh_search();
        removed
    }
}

/// Keeps the first `n` particles.
fn truncate<const D: usize>(p: &mut Particles<D>, n: usize) {
    // Destructured so that a new field cannot be forgotten here.
    let Particles {
        position,
        velocity,
        pressure,
        number_density,
        free_surface,
        id,
    } = p;
    position.truncate(n);
    velocity.truncate(n);
    pressure.truncate(n);
    number_density.truncate(n);
    free_surface.truncate(n);
    id.truncate(n);
}

/// Collective: appends the ghosts of `plan` (every field, one message per
/// peer) after the owned particles.
fn append_ghosts<const D: usize>(comm: &dyn Comm, plan: &HaloPlan, p: &mut Particles<D>) {
    debug_assert_eq!(p.len(), plan.n_owned);
    let msgs: Vec<Vec<u64>> = plan
        .send
        .iter()
        .map(|s| {
            let mut m = Vec::with_capacity(s.len() * p.words());
            for &i in s {
                p.pack(i as usize, &mut m);
            }
            m
        })
        .collect();
    let got = comm.exchange(&plan.peers, &msgs);
    let w = p.words();
    for (k, m) in got.iter().enumerate() {
        assert_eq!(
            m.len(),
            (plan.recv_offset[k + 1] - plan.recv_offset[k]) * w,
            "ghosts from rank {}: wrong message length",
            plan.peers[k]
        );
        for item in m.chunks_exact(w) {
            p.push_packed(item);
        }
    }
}

/// The first `n` rows of `a` (columns kept: owned then ghosts).
fn leading_rows(mut a: CsrMatrix, n: usize) -> CsrMatrix {
    a.truncate_rows(n);
    a
}

impl<const D: usize> StepExchange<D> for DomainExchange<D> {
    fn owned(&self, total: usize) -> usize {
        debug_assert_eq!(total, self.plan.n_total());
        self.plan.n_owned
    }
    fn vectors(&mut self, comm: &dyn Comm, values: &mut [Vector<D>]) {
        self.plan.exchange(comm, values);
    }
    fn scalars(&mut self, comm: &dyn Comm, values: &mut [f64]) {
        self.plan.exchange(comm, values);
    }
    fn flags(&mut self, comm: &dyn Comm, values: &mut [bool]) {
        self.plan.exchange(comm, values);
    }
    fn solve_pressure(
        &mut self,
        comm: &dyn Comm,
        solver: &mut PressureSolver,
        a: CsrMatrix,
        b: &[f64],
        p: &mut [f64],
    ) -> Result<SolveStats, StepFailure> {
        let n = self.plan.n_owned;
        // Every rank must make the same choice about the kept hierarchy:
        // a reused one may retry the solve (a second collective Krylov
        // run), so a rank that rebuilt while another reused would deadlock.
        if comm.any(std::mem::take(&mut self.renumbered)) {
            solver.invalidate();
        }
        let a = leading_rows(a, n);
        let halo = HaloComm::new(comm, &self.plan);
        let stats = solver.solve(a, &b[..n], &mut p[..n], &halo)?;
        self.plan.exchange(comm, p);
        Ok(stats)
    }
    fn failed_anywhere(&mut self, comm: &dyn Comm, here: bool) -> bool {
        comm.any(here)
    }
    fn settle(&mut self, comm: &dyn Comm, state: &mut State<D>) -> usize {
        self.renew(comm, state)
    }
    fn sort_by_cell(&mut self, comm: &dyn Comm, state: &mut State<D>) {
        // Owned particles sorted, then a fresh halo in the new order
        // (nobody has moved since the last renewal, so nothing migrates).
        self.sort_next = true;
        self.renew(comm, state);
    }
}
