//! Smoothed-aggregation algebraic multigrid (SA-AMG), applied as one V-cycle
//! per preconditioner call.
//!
//! Why AMG: the PPE is a Poisson problem, whose condition number grows like
//! h⁻², so single-level preconditioners (Jacobi, ILU) need ever more
//! iterations as particles are refined; a multigrid cycle removes error at
//! all scales and keeps the iteration count flat.
//!
//! Why smoothed aggregation (not classical Ruge–Stüben): setup is cheap
//! (one greedy sweep, one sparse product per level), the stencils have many
//! neighbours (12–120), which SA coarsens aggressively, and the hierarchy can
//! be kept across time steps because the unknown count is constant.
//!
//! Reuse across steps, cheapest first:
//! - [`AmgPreconditioner::update_fine_matrix`]: swap in the new fine matrix
//!   (smoother and residual), keep P and coarse operators — a clone;
//! - [`AmgPreconditioner::refresh`]: keep the aggregates, recompute P,
//!   Galerkin products, smoothers and the coarse LU;
//! - [`AmgPreconditioner::build`]: everything from scratch.
//!
//! [`RebuildPolicy`](super::RebuildPolicy) decides when the old hierarchy has degraded enough.
//!
//! Dirichlet (free-surface) rows have no off-diagonals: they are isolated
//! points, stay out of every aggregate (zero row of P), and the smoother
//! solves them exactly.
//!
//! ## On several ranks
//!
//! [`AmgPreconditioner::build_in`] builds one hierarchy over all ranks
//! (applied through [`Preconditioner::apply_in`](super::Preconditioner::apply_in), collective). Each rank
//! aggregates only its owned points, so aggregates never cross a rank
//! boundary and aggregation needs no communication; everything else is the
//! serial algorithm on the global matrix (see `amg_dist.rs`):
//! strength of connection reads the owners' diagonal of ghost columns, P is
//! smoothed with the whole rows (a row reaches the aggregates of other
//! ranks it is coupled to), R A P is completed by exchanging P's ghost rows
//! and the coarse rows owned elsewhere, and every residual of the cycle
//! uses the halo-exchanged iterate. When the global coarse size is at most
//! `max_coarse`, the coarsest operator is gathered onto every rank and
//! factorised there (≤ 4 `max_coarse` rows: ≤ 20 MB, one all-gather of
//! that many values per cycle), so the coarse correction is global. If
//! that factorisation fails it fails on every rank alike (same matrix,
//! plus a vote), and every rank falls back to smoothing as one rank does.
//!
//! Why (issue 5; `examples/dist_krylov_iterations`, 2D 400x200 PPE-like
//! matrix, BiCGSTAB to 1e-6, iterations on 1 / 2 / 3 ranks):
//! - block-Jacobi AMG, each rank's hierarchy on its owned block (the
//!   previous design): 6 / 35 / 50;
//! - aggregates and P kept on their rank (interface couplings lumped into
//!   the filtered diagonal), Galerkin coupling and global coarse LU:
//!   6 / 22 / 28 — the basis functions at the interface are then
//!   unsmoothed aggregates, and the whole cycle converges at that rate;
//! - P smoothed across ranks (this design): 6 / 7 / 7, and 7 up to 8 ranks.
//!
//! Not built: a fine-level-only coupling plus a global coarse solve keeps
//! the intermediate levels block-Jacobi, which the second row shows is
//! where the iterations are lost; overlapping Schwarz needs the ghosts'
//! rows of A, which no rank assembles, and a coarse space on top.
//!
//! Cost per cycle and level: two halo exchanges on the level (residual,
//! post-smoothing), one for restriction (contributions to other ranks'
//! aggregates go to their owners) and one for prolongation. On one rank
//! none of it runs: the serial hierarchy is the same code, bit for bit.
//!
//! Below at least one distributed level, a level of at most
//! `amg_dist::REPLICATE_ROWS` rows over all ranks is gathered once at
//! set-up and every rank builds the same serial hierarchy from it
//! (`Coarse::Replicated`): the level above then hands it its unsummed
//! restriction in one all-gather and reads back the solution at its owned
//! and ghost unknowns, so the levels below cost no exchange and the
//! coarsest no gather of its own (2D, 20k unknowns, 2 ranks: 9 → 3
//! synchronisation points per cycle, `tests/parallel_ranks.rs`).

use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::aggregation::{aggregate, smoothed_prolongator, strength, strength_with};
use super::amg_dist::{coarsen, level_plan, GatheredLu, Replicated, REPLICATE_ROWS};
use super::smoother::{jacobi_spectral_radius, Smoother};
use crate::linalg::csr::CsrMatrix;
use crate::linalg::dense_lu::DenseLu;
use crate::linalg::dist::owned_block;
use crate::linalg::LinalgError;
use crate::parallel::{Comm, HaloPlan, SerialComm};

pub use super::smoother::SmootherKind;

mod cycle;

use cycle::Scratch;

/// What [`PpeSolver`](crate::linalg::PpeSolver) does when a reused hierarchy
/// has degraded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AmgReuse {
    /// Rebuild from scratch (new aggregates).
    Rebuild,
    /// Keep the aggregates, recompute the operators.
    Refresh,
}

/// Tuning of the AMG hierarchy and of its reuse. Defaults come from the
/// measurements in `benches/ppe_solvers.rs` on PPE-like matrices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmgOptions {
    /// Strength threshold θ: j is a strong neighbour of i when
    /// |a_ij| >= θ sqrt(a_ii a_jj). Default 0.04: drops the far, tiny kernel
    /// weights (w ≈ 0.05 against a_ii ≈ 6 at r = 2 spacings, re = 2.1) so
    /// aggregates stay compact, keeps the diagonal neighbours. Measured on
    /// 2D 2k/16k/64k: θ = 0.04 gives 8/8/9 iterations, 0.02 gives 9/9/11,
    /// 0.08 gives 8/8/12, 0.25 fails (points left with only weak links).
    pub strength_threshold: f64,
    /// Maximum number of levels, fine included. Default 12 (never reached:
    /// coarsening is ~8× per level in 2D, ~25× in 3D).
    pub max_levels: usize,
    /// A level this small or smaller is solved by dense LU. Default 400: its
    /// LU costs ~10 ms to build and 160k flops per apply, small next to one
    /// fine-level sweep at production sizes.
    pub max_coarse: usize,
    /// Smoother on all but the coarsest level. Default Jacobi (damped,
    /// ω = 4/(3ρ)): point-parallel, and the fastest per solve in the
    /// benchmark (2D 100k, 1 thread, 1e-8: Jacobi 10 iterations 1.85 µs per
    /// unknown, Chebyshev-2 7 iterations but 2 matvecs per sweep, l1-Jacobi
    /// 15 iterations).
    pub smoother: SmootherKind,
    /// Smoothing sweeps before the coarse correction. Default 1 (the first
    /// sweep from x = 0 costs no matvec).
    pub pre_sweeps: usize,
    /// Smoothing sweeps after the coarse correction. Default 1: measured
    /// V(1,1) beats V(1,0), V(0,1) and V(2,0) in time to solution.
    pub post_sweeps: usize,
    /// Polynomial degree of one Chebyshev sweep. Default 2.
    pub chebyshev_degree: usize,
    /// Prolongator smoothing weight ω·ρ: P = (I - weight/ρ D⁻¹A) T.
    /// Default 4/3, the classical SA choice.
    pub prolongation_weight: f64,
    /// A reused hierarchy is renewed when a solve needs more than this
    /// factor times the iterations of the first solve after the last build.
    /// Default 1.5 (see [`RebuildPolicy`](super::RebuildPolicy)).
    pub rebuild_factor: f64,
    /// How to renew a degraded hierarchy. Default Rebuild: a refresh costs
    /// as much as a rebuild (aggregation is the cheap part; the eigenvalue
    /// estimate, prolongator and Galerkin products are not) and is never
    /// better.
    pub reuse: AmgReuse,
}

impl Default for AmgOptions {
    fn default() -> Self {
        Self {
            strength_threshold: 0.04,
            max_levels: 12,
            max_coarse: 400,
            smoother: SmootherKind::Jacobi,
            pre_sweeps: 1,
            post_sweeps: 1,
            chebyshev_degree: 2,
            prolongation_weight: 4.0 / 3.0,
            rebuild_factor: 1.5,
            reuse: AmgReuse::Rebuild,
        }
    }
}

/// One level that has a coarser level below it.
#[derive(Debug, Clone)]
struct Level {
    /// This rank's rows; columns owned then ghosts (`plan`'s layout).
    a: CsrMatrix,
    smoother: Smoother,
    /// Prolongator n x n_coarse (owned by owned: aggregates stay on their
    /// rank) and its transpose (restriction), stored explicitly so both
    /// directions are row-parallel matvecs.
    p: CsrMatrix,
    r: CsrMatrix,
    /// Aggregate of each point (kept for [`AmgPreconditioner::refresh`]).
    agg: Vec<u32>,
    n_agg: usize,
    /// Halo of `a`'s ghost columns; `None` on the finest level, whose halo
    /// is renewed every step and comes with the communicator of the solve.
    plan: Option<HaloPlan>,
    /// Halo of the next coarser level, whose ghost unknowns are columns of
    /// P and rows of R (no peers on one rank).
    down: HaloPlan,
}

/// The coarsest level.
#[derive(Debug, Clone)]
enum Coarse {
    Lu(DenseLu),
    /// Several ranks: the coarsest operator of all of them, factorised on
    /// every rank.
    Gathered(GatheredLu),
    /// Several ranks, below at least one distributed level: this level and
    /// the ones below it, whole on every rank (`amg_dist::Replicated`).
    /// The cycle hands it the unsummed restriction and takes back the
    /// solution at owned and ghost unknowns, so the level above needs no
    /// exchange around it.
    Replicated(Replicated),
    /// The LU failed (singular coarse operator, e.g. a fluid island with no
    /// free surface) or the level is too large for it: fall back to
    /// smoothing, still a valid preconditioner. The plan as in [`Level`].
    Smooth(CsrMatrix, Smoother, Option<HaloPlan>),
}

/// Size and fill of one level, for logs and benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LevelInfo {
    pub n: usize,
    pub nnz: usize,
}

/// A built SA-AMG hierarchy, usable as a [`Preconditioner`](super::Preconditioner).
#[derive(Debug)]
pub struct AmgPreconditioner {
    levels: Vec<Level>,
    coarse: Coarse,
    coarse_n: usize,
    coarse_nnz: usize,
    /// Columns (owned + ghosts) of the coarsest operator.
    coarse_cols: usize,
    /// Ranks the hierarchy spans: 1 for a serial or block-Jacobi one, which
    /// never communicates.
    ranks: usize,
    opts: AmgOptions,
    work: Mutex<Scratch>,
}

impl AmgPreconditioner {
    /// Builds the hierarchy for `a` (owned block if `a` has halo columns:
    /// block-Jacobi AMG, no communication).
    pub fn build(a: &CsrMatrix, opts: &AmgOptions) -> Result<Self, LinalgError> {
        Self::build_owned(owned_block(a)?, opts)
    }

    /// Like [`build`](Self::build), taking the matrix: a matrix without
    /// halo columns becomes the finest level as it is, so the PPE matrix is
    /// held once (see [`fine_matrix`](Self::fine_matrix)), not twice.
    pub fn build_owned(a: CsrMatrix, opts: &AmgOptions) -> Result<Self, LinalgError> {
        Self::assemble(owned_block_owned(a)?, opts, &SerialComm, None)
    }

    /// Collective: the hierarchy of a distributed matrix (this rank's rows,
    /// columns numbered as the halo that `comm` is bound to, see
    /// [`HaloComm`](crate::parallel::HaloComm)), keeping the coupling
    /// between ranks on every level and solving the coarsest globally.
    /// Apply it with [`apply_in`](super::Preconditioner::apply_in) over the same
    /// ranks. On one rank this is [`build`](Self::build).
    pub fn build_in(
        a: &CsrMatrix,
        opts: &AmgOptions,
        comm: &dyn Comm,
    ) -> Result<Self, LinalgError> {
        if comm.size() == 1 {
            return Self::build(a, opts);
        }
        Self::assemble(a.clone(), opts, comm, None)
    }

    /// Like [`build_in`](Self::build_in), taking the matrix (it becomes the
    /// finest level, halo columns included).
    pub fn build_owned_in(
        a: CsrMatrix,
        opts: &AmgOptions,
        comm: &dyn Comm,
    ) -> Result<Self, LinalgError> {
        if comm.size() == 1 {
            return Self::build_owned(a, opts);
        }
        Self::assemble(a, opts, comm, None)
    }

    /// The levels from the finest matrix `a` down; `kept` gives every
    /// level's aggregates (a refresh) instead of aggregating anew. Every
    /// decision that shapes the hierarchy (another level or not) is taken on
    /// global counts, so all ranks build the same number of levels.
    fn assemble(
        a: CsrMatrix,
        opts: &AmgOptions,
        comm: &dyn Comm,
        kept: Option<Vec<(Vec<u32>, usize)>>,
    ) -> Result<Self, LinalgError> {
        let fine_plan = level_plan(comm, &a)?;
        let mut kept = kept.map(Vec::into_iter);
        let mut cur = a;
        let mut plan: Option<HaloPlan> = None;
        let mut levels = Vec::new();
        loop {
            let (strong, agg, n_agg) = match kept.as_mut() {
                Some(it) => match it.next() {
                    Some((agg, n_agg)) => {
                        let here = plan.as_ref().unwrap_or(&fine_plan);
                        (level_strength(&cur, here, opts, comm), agg, n_agg)
                    }
                    None => break,
                },
                None => {
                    let n = comm.sum_usize(cur.n_rows);
                    if n <= opts.max_coarse
                        || levels.len() + 1 >= opts.max_levels.max(1)
                        || replicate(comm, levels.len(), n)
                    {
                        break;
                    }
                    let strong =
                        level_strength(&cur, plan.as_ref().unwrap_or(&fine_plan), opts, comm);
                    let (agg, n_agg) = aggregate(&cur, &strong);
                    // Stop when coarsening stalls: a level that barely
                    // shrinks costs a full sweep and buys nothing.
                    let n_agg_all = comm.sum_usize(n_agg);
                    if n_agg_all == 0 || n_agg_all * 10 > n * 9 {
                        break;
                    }
                    (strong, agg, n_agg)
                }
            };
            let rho = comm.max_f64(jacobi_spectral_radius(&cur));
            let here = plan.as_ref().unwrap_or(&fine_plan);
            let (level, next, next_plan) =
                make_level(cur, here, &strong, agg, n_agg, rho, opts, comm)?;
            levels.push(Level {
                plan: plan.take(),
                ..level
            });
            cur = next;
            plan = Some(next_plan);
        }
        let (coarse_n, coarse_nnz, coarse_cols) = (cur.n_rows, cur.nnz(), cur.n_cols);
        let coarse = make_coarse(cur, plan, &fine_plan, levels.len(), opts, comm)?;
        Ok(Self {
            levels,
            coarse,
            coarse_n,
            coarse_nnz,
            coarse_cols,
            ranks: comm.size(),
            opts: opts.clone(),
            work: Mutex::new(Scratch::default()),
        })
    }

    /// Recomputes prolongators, Galerkin products, smoothers and the coarse
    /// LU for a new matrix of the same size, keeping every level's
    /// aggregates (no strength/aggregation pass).
    pub fn refresh(&mut self, a: &CsrMatrix) -> Result<(), LinalgError> {
        self.refresh_in(a, &SerialComm)
    }

    /// Collective for a distributed hierarchy: [`refresh`](Self::refresh)
    /// over `comm` (bound to the new matrix's halo).
    pub fn refresh_in(&mut self, a: &CsrMatrix, comm: &dyn Comm) -> Result<(), LinalgError> {
        if a.n_rows != self.n() {
            return Err(size_error(self.n(), a.n_rows));
        }
        if self.ranks > 1 {
            self.check_ranks(comm)?;
        }
        let kept = self
            .levels
            .iter_mut()
            .map(|l| (std::mem::take(&mut l.agg), l.n_agg))
            .collect();
        let fresh = if self.ranks == 1 {
            Self::assemble(owned_block(a)?, &self.opts, &SerialComm, Some(kept))?
        } else {
            Self::assemble(a.clone(), &self.opts, comm, Some(kept))?
        };
        *self = fresh;
        Ok(())
    }

    /// A hierarchy over several ranks is used over as many.
    fn check_ranks(&self, comm: &dyn Comm) -> Result<(), LinalgError> {
        if comm.size() == self.ranks {
            Ok(())
        } else {
            Err(LinalgError::Build(format!(
                "AMG hierarchy built over {} ranks used over {}",
                self.ranks,
                comm.size()
            )))
        }
    }

    /// Cheapest reuse: the fine level takes the new matrix (its residuals and
    /// smoother weights become exact for it) while P and all coarse operators
    /// stay those of the matrix the hierarchy was built for. With a single
    /// level (tiny systems) this refactorises instead.
    pub fn update_fine_matrix(&mut self, a: &CsrMatrix) -> Result<(), LinalgError> {
        self.update_fine_matrix_in(a, &SerialComm)
    }

    /// Like [`update_fine_matrix`](Self::update_fine_matrix), taking the matrix.
    pub fn update_fine_matrix_owned(&mut self, a: CsrMatrix) -> Result<(), LinalgError> {
        self.update_fine_matrix_owned_in(a, &SerialComm)
    }

    /// Collective for a distributed hierarchy (a single-level one is
    /// rebuilt): [`update_fine_matrix`](Self::update_fine_matrix) over
    /// `comm`, bound to the new matrix's halo.
    pub fn update_fine_matrix_in(
        &mut self,
        a: &CsrMatrix,
        comm: &dyn Comm,
    ) -> Result<(), LinalgError> {
        if self.ranks == 1 {
            return self.update_fine_matrix_owned_in(owned_block(a)?, &SerialComm);
        }
        self.update_fine_matrix_owned_in(a.clone(), comm)
    }

    /// Like [`update_fine_matrix_in`](Self::update_fine_matrix_in), taking
    /// the matrix.
    pub fn update_fine_matrix_owned_in(
        &mut self,
        a: CsrMatrix,
        comm: &dyn Comm,
    ) -> Result<(), LinalgError> {
        if a.n_rows != self.n() {
            return Err(size_error(self.n(), a.n_rows));
        }
        let a = if self.ranks == 1 {
            owned_block_owned(a)?
        } else {
            self.check_ranks(comm)?;
            a
        };
        match self.levels.first_mut() {
            Some(l0) => {
                l0.a = a;
                l0.smoother.rescale(&l0.a);
                Ok(())
            }
            None => {
                let comm: &dyn Comm = if self.ranks == 1 { &SerialComm } else { comm };
                *self = Self::assemble(a, &self.opts, comm, None)?;
                Ok(())
            }
        }
    }

    /// Frees the finest-level matrix (it becomes the zero matrix of the same
    /// size) and keeps everything else. The time loop calls this before it
    /// builds the next step's matrix, which replaces it through
    /// [`update_fine_matrix_owned`](Self::update_fine_matrix_owned): without
    /// it two PPE matrices are alive at once, the peak memory of the step.
    /// Until that update the hierarchy is not a valid preconditioner.
    /// Returns the released matrix, whose arrays the next one can reuse.
    pub fn release_fine_matrix(&mut self) -> Option<CsrMatrix> {
        let l0 = self.levels.first_mut()?;
        let zero = CsrMatrix::zeros(l0.a.n_rows, l0.a.n_cols);
        Some(std::mem::replace(&mut l0.a, zero))
    }

    /// The finest-level matrix the hierarchy holds, when it holds one (not
    /// for a hierarchy that is a single dense LU). A distributed hierarchy
    /// holds this rank's rows with their halo columns.
    pub fn fine_matrix(&self) -> Option<&CsrMatrix> {
        match (self.levels.first(), &self.coarse) {
            (Some(l0), _) => Some(&l0.a),
            (None, Coarse::Smooth(a, _, _)) => Some(a),
            (None, Coarse::Lu(_) | Coarse::Gathered(_) | Coarse::Replicated(_)) => None,
        }
    }

    /// Fine-level size (this rank's rows).
    pub fn n(&self) -> usize {
        self.levels.first().map_or(self.coarse_n, |l| l.a.n_rows)
    }

    /// Sizes of all levels, finest first (this rank's rows).
    pub fn level_info(&self) -> Vec<LevelInfo> {
        let mut v: Vec<LevelInfo> = self
            .levels
            .iter()
            .map(|l| LevelInfo {
                n: l.a.n_rows,
                nnz: l.a.nnz(),
            })
            .collect();
        v.push(LevelInfo {
            n: self.coarse_n,
            nnz: self.coarse_nnz,
        });
        v
    }

    /// Σ nnz(A_l) / nnz(A_0): the memory and per-cycle cost of the hierarchy
    /// relative to one fine matvec.
    pub fn operator_complexity(&self) -> f64 {
        let info = self.level_info();
        let total: usize = info.iter().map(|l| l.nnz).sum();
        total as f64 / info[0].nnz.max(1) as f64
    }

    /// The options the hierarchy was built with.
    pub fn options(&self) -> &AmgOptions {
        &self.opts
    }
}

/// Strength of connection of a level: with the owners' diagonal of the
/// ghost columns on several ranks, so couplings across ranks count.
fn level_strength(a: &CsrMatrix, plan: &HaloPlan, opts: &AmgOptions, comm: &dyn Comm) -> Vec<bool> {
    if comm.size() == 1 {
        return strength(a, opts.strength_threshold);
    }
    let diag = plan.extend(comm, &a.diagonal());
    strength_with(a, opts.strength_threshold, &diag[a.n_rows..])
}

/// Builds one level from its matrix and aggregates; returns it with the
/// Galerkin coarse operator R A P (on several ranks with the coupling
/// between them, see [`coarsen`]) and the coarse operator's halo. The
/// level's own plan is set by the caller.
#[allow(clippy::too_many_arguments)]
fn make_level(
    a: CsrMatrix,
    plan: &HaloPlan,
    strong: &[bool],
    agg: Vec<u32>,
    n_agg: usize,
    rho: f64,
    opts: &AmgOptions,
    comm: &dyn Comm,
) -> Result<(Level, CsrMatrix, HaloPlan), LinalgError> {
    let w = opts.prolongation_weight;
    let (p, r, ac, down) = if comm.size() == 1 {
        let p = smoothed_prolongator(&a, strong, &agg, n_agg, w, rho)?;
        let r = p.transpose();
        let ac = CsrMatrix::galerkin(&r, &a, &p)?;
        (p, r, ac, HaloPlan::none(n_agg))
    } else {
        let c = coarsen(comm, plan, &a, strong, &agg, n_agg, w, rho)?;
        (c.p, c.r, c.ac, c.plan)
    };
    let smoother = Smoother::new(&a, opts.smoother, opts.chebyshev_degree, rho);
    Ok((
        Level {
            a,
            smoother,
            p,
            r,
            agg,
            n_agg,
            plan: None,
            down: down.clone(),
        },
        ac,
        down,
    ))
}

/// Coarsest level: dense LU if it factorises (of the gathered operator of
/// all ranks when there are several), smoothing otherwise. `plan` is the
/// level's halo (`None`: it is the finest level, whose halo is
/// `fine_plan`).
fn make_coarse(
    a: CsrMatrix,
    plan: Option<HaloPlan>,
    fine_plan: &HaloPlan,
    depth: usize,
    opts: &AmgOptions,
    comm: &dyn Comm,
) -> Result<Coarse, LinalgError> {
    let n = comm.sum_usize(a.n_rows);
    if replicate(comm, depth, n) {
        let here = plan.as_ref().unwrap_or(fine_plan);
        let tail = AmgOptions {
            max_levels: opts.max_levels.saturating_sub(depth).max(1),
            ..opts.clone()
        };
        return Ok(Coarse::Replicated(Replicated::new(comm, &a, here, &tail)?));
    }
    // Dense LU is O(n³) in time and n² in memory: when coarsening stalls
    // early (a nearly diagonal matrix at a tiny time step, or max_levels)
    // the coarsest level can be large, and smoothing is the better
    // coarse "solve" beyond a few times max_coarse.
    let small = n <= 4 * opts.max_coarse.max(100);
    if comm.size() == 1 {
        if let Some(lu) = small.then(|| DenseLu::new(&a).ok()).flatten() {
            return Ok(Coarse::Lu(lu));
        }
    } else if small {
        let here = plan.as_ref().unwrap_or(fine_plan);
        if let Some(g) = GatheredLu::new(comm, &a, here)? {
            return Ok(Coarse::Gathered(g));
        }
    }
    let rho = comm.max_f64(jacobi_spectral_radius(&a));
    let s = Smoother::new(&a, opts.smoother, opts.chebyshev_degree, rho);
    Ok(Coarse::Smooth(a, s, plan))
}

/// Whether the level at `depth` (`n` rows over all ranks) and those below
/// it are held whole on every rank: on several ranks, below a distributed
/// level, when small (the same answer on every rank: global counts).
fn replicate(comm: &dyn Comm, depth: usize, n: usize) -> bool {
    comm.size() > 1 && depth > 0 && n <= REPLICATE_ROWS
}

/// `owned_block` for a matrix given by value: no copy when there are no
/// halo columns.
fn owned_block_owned(a: CsrMatrix) -> Result<CsrMatrix, LinalgError> {
    if a.n_cols == a.n_rows {
        Ok(a)
    } else {
        owned_block(&a)
    }
}

fn size_error(expected: usize, got: usize) -> LinalgError {
    LinalgError::Dimension(format!(
        "hierarchy built for {expected} unknowns, matrix has {got}"
    ))
}
