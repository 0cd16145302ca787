//! The V-cycle of [`AmgPreconditioner`] and its scratch space: the
//! serial cycle, with the halo exchanges that make it the distributed one
//! on several ranks (each a no-op on one rank).

use super::SmootherKind;
use super::{AmgPreconditioner, Coarse};
use crate::linalg::precond::amg_dist::add_to_owners;
use crate::linalg::precond::Preconditioner;
use crate::parallel::{Comm, HaloPlan, SerialComm};

/// Scratch vectors of one level: r, d of the level's size; bc and xc of
/// the next coarser level's halo-extended size.
#[derive(Debug, Default)]
pub(super) struct Work {
    r: Vec<f64>,
    d: Vec<f64>,
    bc: Vec<f64>,
    xc: Vec<f64>,
}

/// All scratch of a cycle: per level, and the halo-extended finest iterate
/// (empty when the finest level has no ghosts: the cycle then works in the
/// caller's output).
#[derive(Debug, Default)]
pub(super) struct Scratch {
    levels: Vec<Work>,
    x0: Vec<f64>,
}

impl AmgPreconditioner {
    /// V-cycle on level `l`: x ≈ A_l⁻¹ b (x, halo-extended, is overwritten).
    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64], work: &mut [Work], comm: &dyn Comm) {
        let Some(lev) = self.levels.get(l) else {
            match &self.coarse {
                Coarse::Lu(lu) => lu.solve(b, &mut x[..b.len()]),
                Coarse::Gathered(g) => g.solve(comm, b, x),
                Coarse::Replicated(t) => t.solve(comm, b, x),
                Coarse::Smooth(a, s, plan) => {
                    let w = &mut work[0];
                    let halo = ghost_refresh(plan.as_ref(), comm, a.n_rows);
                    s.smooth(a, b, x, &mut w.r, &mut w.d, 4, true, &halo);
                }
            }
            return;
        };
        let (w, rest) = work.split_at_mut(1);
        let w = &mut w[0];
        let o = &self.opts;
        let n = lev.a.n_rows;
        let halo = ghost_refresh(lev.plan.as_ref(), comm, n);
        if o.pre_sweeps == 0 {
            x.fill(0.0);
        }
        lev.smoother
            .smooth(&lev.a, b, x, &mut w.r, &mut w.d, o.pre_sweeps, true, &halo);
        halo(x);
        lev.a.residual(b, x, &mut w.r);
        lev.r.matvec(&w.r, &mut w.bc);
        // A replicated level below sums the contributions and returns the
        // ghosts itself.
        let whole = l + 1 == self.levels.len() && matches!(self.coarse, Coarse::Replicated(_));
        let nc = if whole { w.bc.len() } else { lev.n_agg };
        let down = (!whole && !lev.down.peers.is_empty()).then_some(&lev.down);
        if let Some(d) = down {
            add_to_owners(d, comm, &mut w.bc);
        }
        self.cycle(l + 1, &w.bc[..nc], &mut w.xc, rest, comm);
        if let Some(d) = down {
            d.exchange(comm, &mut w.xc);
        }
        lev.p.matvec_add(&w.xc, &mut x[..n]);
        lev.smoother.smooth(
            &lev.a,
            b,
            x,
            &mut w.r,
            &mut w.d,
            o.post_sweeps,
            false,
            &halo,
        );
    }

    /// Columns (owned + ghosts) of level `l`'s operator.
    fn cols(&self, l: usize) -> usize {
        self.levels
            .get(l)
            .map_or(self.coarse_cols, |lev| lev.a.n_cols)
    }

    /// Whether `s` fits this hierarchy (the finest halo may change between
    /// steps, so its size is checked too).
    fn fits(&self, s: &Scratch) -> bool {
        let x0 = if self.cols(0) == self.n() {
            0
        } else {
            self.cols(0)
        };
        s.x0.len() == x0
            && s.levels.len() == self.levels.len() + 1
            && s.levels
                .iter()
                .zip(&self.levels)
                .enumerate()
                .all(|(l, (w, lev))| {
                    w.r.len() == lev.a.n_rows
                        && w.bc.len() == self.cols(l + 1)
                        && w.xc.len() == self.cols(l + 1)
                })
    }

    /// Scratch sized for this hierarchy (the last level entry serves the
    /// coarse smoother fallback).
    fn make_work(&self) -> Scratch {
        // Only Chebyshev reads the direction vector `d`: with Jacobi it
        // would be a dead fine-level vector.
        let d_len = |n: usize| match self.opts.smoother {
            SmootherKind::Chebyshev => n,
            SmootherKind::Jacobi | SmootherKind::L1Jacobi => 0,
        };
        let mut v: Vec<Work> = self
            .levels
            .iter()
            .enumerate()
            .map(|(l, lev)| Work {
                r: vec![0.0; lev.a.n_rows],
                d: vec![0.0; d_len(lev.a.n_rows)],
                bc: vec![0.0; self.cols(l + 1)],
                xc: vec![0.0; self.cols(l + 1)],
            })
            .collect();
        v.push(Work {
            r: vec![0.0; self.coarse_n],
            d: vec![0.0; d_len(self.coarse_n)],
            ..Default::default()
        });
        let x0 = if self.cols(0) == self.n() {
            0
        } else {
            self.cols(0)
        };
        Scratch {
            levels: v,
            x0: vec![0.0; x0],
        }
    }
}

/// Refreshes the ghost entries of a level's halo-extended vector: through
/// the solve's communicator on the finest level (`plan` None), through the
/// level's own plan below. A plan with no peers (one rank) costs nothing.
fn ghost_refresh<'a>(
    plan: Option<&'a HaloPlan>,
    comm: &'a dyn Comm,
    n: usize,
) -> impl Fn(&mut [f64]) + 'a {
    move |x: &mut [f64]| match plan {
        None => comm.exchange_halo(x, n),
        Some(p) if p.peers.is_empty() => {}
        Some(p) => p.exchange(comm, x),
    }
}

impl Preconditioner for AmgPreconditioner {
    /// One V-cycle without communication: for a hierarchy on one rank (or
    /// block-Jacobi). A distributed one needs [`apply_in`](Self::apply_in).
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        assert_eq!(
            self.ranks, 1,
            "a distributed AMG hierarchy is applied with apply_in and its communicator"
        );
        self.apply_in(r, z, &SerialComm);
    }

    fn apply_in(&self, r: &[f64], z: &mut [f64], comm: &dyn Comm) {
        // A one-rank hierarchy never communicates, whatever comm is.
        let comm: &dyn Comm = if self.ranks == 1 { &SerialComm } else { comm };
        // Poisoning only means another apply panicked mid-cycle; the scratch
        // is overwritten before use, so it is still fine to take.
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        if !self.fits(&guard) {
            *guard = self.make_work();
        }
        let Scratch { levels, x0 } = &mut *guard;
        if x0.is_empty() {
            self.cycle(0, r, z, levels, comm);
        } else {
            self.cycle(0, r, x0, levels, comm);
            z.copy_from_slice(&x0[..z.len()]);
        }
    }
}
