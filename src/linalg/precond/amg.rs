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
//! [`RebuildPolicy`] decides when the old hierarchy has degraded enough.
//!
//! Dirichlet (free-surface) rows have no off-diagonals: they are isolated
//! points, stay out of every aggregate (zero row of P), and the smoother
//! solves them exactly.
//!
//! In a multi-rank run the hierarchy is built on the owned block only
//! (halo columns dropped): block-AMG, still a valid preconditioner.

use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::aggregation::{aggregate, smoothed_prolongator, strength};
use super::smoother::{jacobi_spectral_radius, Smoother};
use super::Preconditioner;
use crate::linalg::csr::CsrMatrix;
use crate::linalg::dense_lu::DenseLu;
use crate::linalg::dist::owned_block;
use crate::linalg::LinalgError;

pub use super::smoother::SmootherKind;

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
    /// Default 1.5 (see [`RebuildPolicy`]).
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
    a: CsrMatrix,
    smoother: Smoother,
    /// Prolongator n x n_coarse and its transpose (restriction), stored
    /// explicitly so both directions are row-parallel matvecs.
    p: CsrMatrix,
    r: CsrMatrix,
    /// Aggregate of each point (kept for [`AmgPreconditioner::refresh`]).
    agg: Vec<u32>,
    n_agg: usize,
}

/// The coarsest level.
#[derive(Debug, Clone)]
enum Coarse {
    Lu(DenseLu),
    /// The LU failed (singular coarse operator, e.g. a fluid island with no
    /// free surface): fall back to smoothing, still a valid preconditioner.
    Smooth(CsrMatrix, Smoother),
}

/// Scratch vectors of one level: r, d of the level's size; bc, xc of the
/// next coarser size.
#[derive(Debug, Default)]
struct Work {
    r: Vec<f64>,
    d: Vec<f64>,
    bc: Vec<f64>,
    xc: Vec<f64>,
}

/// Size and fill of one level, for logs and benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LevelInfo {
    pub n: usize,
    pub nnz: usize,
}

/// A built SA-AMG hierarchy, usable as a [`Preconditioner`].
#[derive(Debug)]
pub struct AmgPreconditioner {
    levels: Vec<Level>,
    coarse: Coarse,
    coarse_n: usize,
    coarse_nnz: usize,
    opts: AmgOptions,
    work: Mutex<Vec<Work>>,
}

impl AmgPreconditioner {
    /// Builds the hierarchy for `a` (owned block if `a` has halo columns).
    pub fn build(a: &CsrMatrix, opts: &AmgOptions) -> Result<Self, LinalgError> {
        Self::build_owned(owned_block(a)?, opts)
    }

    /// Like [`build`](Self::build), taking the matrix: a matrix without
    /// halo columns becomes the finest level as it is, so the PPE matrix is
    /// held once (see [`fine_matrix`](Self::fine_matrix)), not twice.
    pub fn build_owned(a: CsrMatrix, opts: &AmgOptions) -> Result<Self, LinalgError> {
        let mut cur = owned_block_owned(a)?;
        let mut levels = Vec::new();
        while cur.n_rows > opts.max_coarse && levels.len() + 1 < opts.max_levels.max(1) {
            let strong = strength(&cur, opts.strength_threshold);
            let (agg, n_agg) = aggregate(&cur, &strong);
            // Stop when coarsening stalls: a level that barely shrinks costs a
            // full sweep and buys nothing.
            if n_agg == 0 || n_agg * 10 > cur.n_rows * 9 {
                break;
            }
            let rho = jacobi_spectral_radius(&cur);
            let (level, next) = make_level(cur, &strong, agg, n_agg, rho, opts)?;
            levels.push(level);
            cur = next;
        }
        let (coarse, coarse_n, coarse_nnz) = make_coarse(cur, opts);
        Ok(Self {
            levels,
            coarse,
            coarse_n,
            coarse_nnz,
            opts: opts.clone(),
            work: Mutex::new(Vec::new()),
        })
    }

    /// Recomputes prolongators, Galerkin products, smoothers and the coarse
    /// LU for a new matrix of the same size, keeping every level's
    /// aggregates (no strength/aggregation pass).
    pub fn refresh(&mut self, a: &CsrMatrix) -> Result<(), LinalgError> {
        if a.n_rows != self.n() {
            return Err(size_error(self.n(), a.n_rows));
        }
        let mut cur = owned_block(a)?;
        let old = std::mem::take(&mut self.levels);
        for lev in old {
            let rho = jacobi_spectral_radius(&cur);
            let strong = strength(&cur, self.opts.strength_threshold);
            let (level, next) = make_level(cur, &strong, lev.agg, lev.n_agg, rho, &self.opts)?;
            self.levels.push(level);
            cur = next;
        }
        let (coarse, n, nnz) = make_coarse(cur, &self.opts);
        self.coarse = coarse;
        self.coarse_n = n;
        self.coarse_nnz = nnz;
        Ok(())
    }

    /// Cheapest reuse: the fine level takes the new matrix (its residuals and
    /// smoother weights become exact for it) while P and all coarse operators
    /// stay those of the matrix the hierarchy was built for. With a single
    /// level (tiny systems) this refactorises instead.
    /// Like [`update_fine_matrix`](Self::update_fine_matrix), taking the matrix.
    pub fn update_fine_matrix_owned(&mut self, a: CsrMatrix) -> Result<(), LinalgError> {
        if a.n_rows != self.n() {
            return Err(size_error(self.n(), a.n_rows));
        }
        match self.levels.first_mut() {
            Some(l0) => {
                l0.a = owned_block_owned(a)?;
                l0.smoother.rescale(&l0.a);
                Ok(())
            }
            None => {
                *self = Self::build_owned(a, &self.opts)?;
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
    /// for a hierarchy that is a single dense LU).
    pub fn fine_matrix(&self) -> Option<&CsrMatrix> {
        match (self.levels.first(), &self.coarse) {
            (Some(l0), _) => Some(&l0.a),
            (None, Coarse::Smooth(a, _)) => Some(a),
            (None, Coarse::Lu(_)) => None,
        }
    }

    pub fn update_fine_matrix(&mut self, a: &CsrMatrix) -> Result<(), LinalgError> {
        if a.n_rows != self.n() {
            return Err(size_error(self.n(), a.n_rows));
        }
        match self.levels.first_mut() {
            Some(l0) => {
                l0.a = owned_block(a)?;
                l0.smoother.rescale(&l0.a);
                Ok(())
            }
            None => {
                *self = Self::build(a, &self.opts)?;
                Ok(())
            }
        }
    }

    /// Fine-level size.
    pub fn n(&self) -> usize {
        self.levels.first().map_or(self.coarse_n, |l| l.a.n_rows)
    }

    /// Sizes of all levels, finest first.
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

    /// V-cycle on level `l`: x ≈ A_l⁻¹ b (x is overwritten).
    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64], work: &mut [Work]) {
        let Some(lev) = self.levels.get(l) else {
            match &self.coarse {
                Coarse::Lu(lu) => lu.solve(b, x),
                Coarse::Smooth(a, s) => {
                    let w = &mut work[0];
                    s.smooth(a, b, x, &mut w.r, &mut w.d, 4, true);
                }
            }
            return;
        };
        let (w, rest) = work.split_at_mut(1);
        let w = &mut w[0];
        let o = &self.opts;
        if o.pre_sweeps == 0 {
            x.fill(0.0);
        }
        lev.smoother
            .smooth(&lev.a, b, x, &mut w.r, &mut w.d, o.pre_sweeps, true);
        lev.a.residual(b, x, &mut w.r);
        lev.r.matvec(&w.r, &mut w.bc);
        self.cycle(l + 1, &w.bc, &mut w.xc, rest);
        lev.p.matvec_add(&w.xc, x);
        lev.smoother
            .smooth(&lev.a, b, x, &mut w.r, &mut w.d, o.post_sweeps, false);
    }

    /// Scratch sized for this hierarchy (the last entry serves the coarse
    /// smoother fallback).
    fn make_work(&self) -> Vec<Work> {
        // Only Chebyshev reads the direction vector `d`: with Jacobi it
        // would be a dead fine-level vector.
        let d_len = |n: usize| match self.opts.smoother {
            SmootherKind::Chebyshev => n,
            SmootherKind::Jacobi | SmootherKind::L1Jacobi => 0,
        };
        let mut v: Vec<Work> = self
            .levels
            .iter()
            .map(|l| Work {
                r: vec![0.0; l.a.n_rows],
                d: vec![0.0; d_len(l.a.n_rows)],
                bc: vec![0.0; l.n_agg],
                xc: vec![0.0; l.n_agg],
            })
            .collect();
        v.push(Work {
            r: vec![0.0; self.coarse_n],
            d: vec![0.0; d_len(self.coarse_n)],
            ..Default::default()
        });
        v
    }
}

impl Preconditioner for AmgPreconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        // Poisoning only means another apply panicked mid-cycle; the scratch
        // is overwritten before use, so it is still fine to take.
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let sizes_ok = guard.len() == self.levels.len() + 1
            && guard
                .iter()
                .zip(&self.levels)
                .all(|(w, l)| w.r.len() == l.a.n_rows && w.bc.len() == l.n_agg);
        if !sizes_ok {
            *guard = self.make_work();
        }
        self.cycle(0, r, z, &mut guard);
    }
}

/// Builds one level from its matrix and aggregates; returns it with the
/// Galerkin coarse operator R A P.
fn make_level(
    a: CsrMatrix,
    strong: &[bool],
    agg: Vec<u32>,
    n_agg: usize,
    rho: f64,
    opts: &AmgOptions,
) -> Result<(Level, CsrMatrix), LinalgError> {
    let p = smoothed_prolongator(&a, strong, &agg, n_agg, opts.prolongation_weight, rho)?;
    let r = p.transpose();
    let ac = CsrMatrix::galerkin(&r, &a, &p)?;
    let smoother = Smoother::new(&a, opts.smoother, opts.chebyshev_degree, rho);
    Ok((
        Level {
            a,
            smoother,
            p,
            r,
            agg,
            n_agg,
        },
        ac,
    ))
}

/// Coarsest level: dense LU if it factorises, smoothing otherwise.
fn make_coarse(a: CsrMatrix, opts: &AmgOptions) -> (Coarse, usize, usize) {
    let (n, nnz) = (a.n_rows, a.nnz());
    // Dense LU is O(n³) in time and n² in memory: when coarsening stalls
    // early (a nearly diagonal matrix at a tiny time step, or max_levels)
    // the coarsest level can be large, and smoothing is the better
    // coarse "solve" beyond a few times max_coarse.
    let lu = if n <= 4 * opts.max_coarse.max(100) {
        DenseLu::new(&a).ok()
    } else {
        None
    };
    let coarse = match lu {
        Some(lu) => Coarse::Lu(lu),
        None => {
            let rho = jacobi_spectral_radius(&a);
            let s = Smoother::new(&a, opts.smoother, opts.chebyshev_degree, rho);
            Coarse::Smooth(a, s)
        }
    };
    (coarse, n, nnz)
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

/// When to renew a reused hierarchy: after each build (or refresh) the first
/// solve's iteration count becomes the baseline; a later solve needing more
/// than `factor` × baseline (and at least `slack` more) asks for a renewal.
///
/// Why iteration counts: they are the direct measure of preconditioner
/// quality, cost nothing to observe, and a rebuild costs about as much as a
/// few iterations, so renewing only on degradation is the cheap policy.
#[derive(Debug, Clone, PartialEq)]
pub struct RebuildPolicy {
    /// Degradation factor (see [`AmgOptions::rebuild_factor`]).
    pub factor: f64,
    /// Absolute slack in iterations, so that 2 → 4 iterations at tiny sizes
    /// does not trigger rebuilds every step. Default 2.
    pub slack: usize,
    baseline: Option<usize>,
    fresh: bool,
}

impl RebuildPolicy {
    /// A policy with the given factor, slack 2, and no baseline yet (so the
    /// first query asks for a build).
    pub fn new(factor: f64) -> Self {
        Self {
            factor,
            slack: 2,
            baseline: None,
            fresh: false,
        }
    }

    /// Call right after building or refreshing the hierarchy.
    pub fn note_build(&mut self) {
        self.fresh = true;
    }

    /// Call after every solve with its iteration count.
    pub fn observe(&mut self, iterations: usize) {
        if self.fresh || self.baseline.is_none() {
            self.baseline = Some(iterations);
            self.fresh = false;
        }
    }

    /// Iterations of the first solve after the last build, if known.
    pub fn baseline(&self) -> Option<usize> {
        self.baseline
    }

    /// Whether a solve that took `iterations` shows enough degradation to
    /// renew the hierarchy before the next step.
    pub fn degraded(&self, iterations: usize) -> bool {
        match self.baseline {
            None => true,
            Some(b) => iterations > b + self.slack && iterations as f64 > self.factor * b as f64,
        }
    }
}
