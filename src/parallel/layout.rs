//! The decomposition a run uses: slabs or bisection boxes, chosen by the
//! user or, by default, by which of the two gives the smaller halo for the
//! particles as they are.
//!
//! Why measure instead of a rule: which one pays depends on the water's
//! shape as well as the rank count (a long flume stays a row of slabs on
//! many ranks, a square tank prefers boxes from four ranks on), and the
//! count is cheap: every particle checks the regions near its owner's, once
//! per (re)decomposition, and a global sum gives the ghosts each layout
//! would carry. Both layouts balance the same load, so fewer ghosts is
//! less work and fewer bytes per exchange. Boxes are taken only when they
//! save at least [`BISECTION_GAIN`] of the slabs' ghosts: a box has more
//! peers than a slab's two (up to 8 in 2D, 26 in 3D), so each of the
//! step's ~110 exchanges sends more, smaller messages, and a few ghosts
//! fewer do not pay for that latency. A bisection that cuts only across
//! the slabs' axis (a long flume) is slabs with other rounding: its count
//! differs only by where each cut falls between two lattice lines (one
//! line per cut, 11 % in the flume of the tests), so slabs are kept.

use super::bisection::{balanced_bisection, BisectionLayout};
use super::decomposition::{balanced_slabs, longest_axis, Decomposition, SlabLayout};
use super::Comm;
use crate::dim::Vector;
use serde::{Deserialize, Serialize};

/// The share of the slabs' ghosts that bisection must save to be chosen.
pub const BISECTION_GAIN: f64 = 0.1;

/// Which decomposition to use on several ranks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum DecompositionKind {
    /// Bisection when it carries at least 10 % fewer ghosts than slabs,
    /// else slabs (module docs).
    #[default]
    Auto,
    /// Slabs across the domain's longest axis.
    Slabs,
    /// Recursive coordinate bisection into boxes.
    Bisection,
}

/// The decomposition of a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Layout<const D: usize> {
    Slabs(SlabLayout),
    Bisection(BisectionLayout<D>),
}

impl<const D: usize> Layout<D> {
    /// "slabs" or "bisection", for the summary.
    pub fn name(&self) -> &'static str {
        match self {
            Layout::Slabs(_) => "slabs",
            Layout::Bisection(_) => "bisection",
        }
    }

    /// Collective: a balanced layout of `kind` for the particles at
    /// `positions` (this rank's share, each particle on one rank), with
    /// slabs across the longest axis of `domain`, four histogram bins per
    /// spacing `l0`, and `width` the halo width that `Auto` compares at.
    pub fn balanced(
        kind: DecompositionKind,
        comm: &dyn Comm,
        positions: &[Vector<D>],
        domain: (&Vector<D>, &Vector<D>),
        l0: f64,
        width: f64,
    ) -> Self {
        let slabs = || {
            let axis = longest_axis(domain.0, domain.1);
            let extent = domain.1[axis] - domain.0[axis];
            let bins = ((4.0 * extent / l0).ceil() as usize).clamp(16, 1 << 22);
            Layout::Slabs(balanced_slabs(comm, positions, None, domain, bins))
        };
        let boxes = || Layout::Bisection(balanced_bisection(comm, positions, None, l0));
        match kind {
            DecompositionKind::Slabs => slabs(),
            DecompositionKind::Bisection if comm.size() > 1 => boxes(),
            DecompositionKind::Bisection => slabs(),
            DecompositionKind::Auto if comm.size() <= 2 => slabs(),
            DecompositionKind::Auto => {
                let (s, b) = (slabs(), boxes());
                let axis = longest_axis(domain.0, domain.1);
                if let Layout::Bisection(boxes) = &b {
                    if boxes.cut_axes().iter().all(|&a| a == axis) {
                        return s;
                    }
                }
                let (gb, gs) = (
                    ghost_count(comm, &b, positions, width),
                    ghost_count(comm, &s, positions, width),
                );
                if (gb as f64) < (1.0 - BISECTION_GAIN) * gs as f64 {
                    b
                } else {
                    s
                }
            }
        }
    }
}

impl<const D: usize> Decomposition<D> for Layout<D> {
    fn ranks(&self) -> usize {
        match self {
            Layout::Slabs(s) => Decomposition::<D>::ranks(s),
            Layout::Bisection(b) => b.ranks(),
        }
    }
    fn owner_of(&self, p: &Vector<D>) -> usize {
        match self {
            Layout::Slabs(s) => s.owner_of(p),
            Layout::Bisection(b) => b.owner_of(p),
        }
    }
    fn near(&self, q: usize, p: &Vector<D>, width: f64) -> bool {
        match self {
            Layout::Slabs(s) => s.near(q, p, width),
            Layout::Bisection(b) => b.near(q, p, width),
        }
    }
    fn peers(&self, r: usize, width: f64) -> Vec<usize> {
        match self {
            Layout::Slabs(s) => Decomposition::<D>::peers(s, r, width),
            Layout::Bisection(b) => b.peers(r, width),
        }
    }
}

/// Collective: the ghosts `layout` would carry in total over all ranks
/// for a halo of `width`, counted from this rank's share `positions`
/// (each particle is a ghost on every other region it is near).
pub fn ghost_count<const D: usize>(
    comm: &dyn Comm,
    layout: &impl Decomposition<D>,
    positions: &[Vector<D>],
    width: f64,
) -> usize {
    ghosts_per_rank(comm, layout, positions, width)
        .iter()
        .sum::<f64>() as usize
}

/// Collective: the ghosts each rank would receive under `layout` for a
/// halo of `width`, counted from this rank's share `positions`; the same
/// on every rank.
pub fn ghosts_per_rank<const D: usize>(
    comm: &dyn Comm,
    layout: &impl Decomposition<D>,
    positions: &[Vector<D>],
    width: f64,
) -> Vec<f64> {
    let p = layout.ranks();
    let peers: Vec<Vec<usize>> = (0..p).map(|r| layout.peers(r, width)).collect();
    let mut got = vec![0.0; p];
    for x in positions {
        for &q in &peers[layout.owner_of(x)] {
            if layout.near(q, x, width) {
                got[q] += 1.0;
            }
        }
    }
    comm.sum_f64_slice(&mut got);
    got
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::ThreadComm;

    /// Positions of a square lattice of n × n particles of spacing 0.01,
    /// dealt round-robin to the ranks.
    fn share(n: usize, rank: usize, size: usize) -> Vec<Vector<2>> {
        (0..n * n)
            .skip(rank)
            .step_by(size)
            .map(|k| Vector::<2>::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * 0.01)
            .collect()
    }

    /// (kind chosen, ghosts of slabs, ghosts of boxes) on `size` thread ranks.
    fn choose(n: usize, size: usize, domain: Vector<2>) -> (&'static str, usize, usize) {
        let lo = Vector::<2>::zeros();
        let out = ThreadComm::run(size, move |c| {
            let mine = share(n, c.rank(), c.size());
            let dom = (&lo, &domain);
            let s = Layout::balanced(DecompositionKind::Slabs, c, &mine, dom, 0.01, 0.041);
            let b = Layout::balanced(DecompositionKind::Bisection, c, &mine, dom, 0.01, 0.041);
            let a = Layout::balanced(DecompositionKind::Auto, c, &mine, dom, 0.01, 0.041);
            (
                a.name(),
                ghost_count(c, &s, &mine, 0.041),
                ghost_count(c, &b, &mine, 0.041),
            )
        });
        assert!(
            out.windows(2).all(|w| w[0] == w[1]),
            "ranks disagree: {out:?}"
        );
        out[0]
    }

    #[test]
    fn boxes_beat_slabs_in_a_square_from_four_ranks() {
        let d = Vector::<2>::new(1.0, 1.0);
        // 100 × 100 particles, halo 4.1 spacings: each side of a cut sends
        // its 4 or 5 nearest lattice lines (which, depends on where the cut
        // falls between two lines), 100 particles each. Slabs on 4 ranks
        // have 3 cuts across the square, boxes 2 (one across, two halves
        // across the other way) plus the corners: 2/3 of the slabs' ghosts.
        let (kind, slabs, boxes) = choose(100, 4, d);
        assert_eq!(kind, "bisection");
        assert!(
            (3 * 2 * 4 * 100..=3 * 2 * 5 * 100).contains(&slabs),
            "slabs {slabs}"
        );
        assert!(boxes < slabs * 9 / 10, "boxes {boxes} slabs {slabs}");
        // 16 ranks: 15 slab cuts against 6 box cut lines (4 × 4 boxes).
        let (kind, slabs, boxes) = choose(100, 16, d);
        assert_eq!(kind, "bisection");
        assert!(2 * boxes < slabs, "boxes {boxes} slabs {slabs}");
        // Two ranks: one cut either way; auto keeps slabs.
        let (kind, _, _) = choose(100, 2, d);
        assert_eq!(kind, "slabs");
    }

    #[test]
    fn a_long_flume_stays_in_slabs() {
        // 400 × 20 particles in a 4 × 0.2 flume on four ranks: bisection
        // cuts across the long axis too (its longest extent every time).
        let lo = Vector::<2>::zeros();
        let hi = Vector::<2>::new(4.0, 0.2);
        let out = ThreadComm::run(4, move |c| {
            let mine: Vec<Vector<2>> = (0..8000)
                .skip(c.rank())
                .step_by(c.size())
                .map(|k| Vector::<2>::new((k % 400) as f64 + 0.5, (k / 400) as f64 + 0.5) * 0.01)
                .collect();
            let a = Layout::balanced(DecompositionKind::Auto, c, &mine, (&lo, &hi), 0.01, 0.041);
            a.name()
        });
        assert_eq!(out, vec!["slabs"; 4]);
    }
}
