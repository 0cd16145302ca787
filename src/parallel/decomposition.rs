//! Slab decomposition: the domain is cut across its longest axis into one
//! slab per rank, with the cuts placed so that every slab carries the same
//! load (particle count, or a per-particle cost), and re-cut during a run
//! when the load drifts (the dam break moves all the water sideways).
//!
//! Why slabs first: a slab has at most two neighbours in the usual case,
//! its halo is two planes, and the cuts are one sorted array, so owner
//! lookup is a binary search. Recursive bisection would shrink the halo
//! once ranks outnumber ~ the aspect ratio; slabs are enough for the 2-core
//! machine and the first cluster runs.
//!
//! The cuts come from a load histogram along the axis: each rank bins its
//! own particles, the histograms are summed over ranks (a fixed-size
//! reduction, no gathering of coordinates), and the cuts are the load
//! quantiles, interpolated inside their bin. Every slab's load is then
//! within one bin's load of the mean.

use super::Comm;
use crate::dim::Vector;

/// Slabs along `axis`: rank r owns coordinates in `[cuts[r-1], cuts[r])`,
/// with −∞ and +∞ at the two ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabLayout {
    pub axis: usize,
    /// `ranks − 1` interior cuts, non-decreasing.
    pub cuts: Vec<f64>,
}

impl SlabLayout {
    /// One rank owning everything.
    pub fn single(axis: usize) -> Self {
        Self {
            axis,
            cuts: Vec::new(),
        }
    }

    pub fn ranks(&self) -> usize {
        self.cuts.len() + 1
    }

    /// The rank owning coordinate `x` along the axis.
    #[inline]
    pub fn owner(&self, x: f64) -> usize {
        self.cuts.partition_point(|&c| c <= x)
    }

    /// `[lo, hi)` of rank r's slab.
    pub fn bounds(&self, r: usize) -> (f64, f64) {
        let lo = if r == 0 {
            f64::NEG_INFINITY
        } else {
            self.cuts[r - 1]
        };
        let hi = self.cuts.get(r).copied().unwrap_or(f64::INFINITY);
        (lo, hi)
    }

    /// Whether coordinate `x` lies within `width` of rank r's slab (the
    /// closed slab: a particle exactly `width` away is included, since
    /// the halo must hold everything a neighbour sum can reach).
    #[inline]
    pub fn within(&self, r: usize, x: f64, width: f64) -> bool {
        let (lo, hi) = self.bounds(r);
        x >= lo - width && x <= hi + width
    }

    /// Ranks other than r whose slab comes within `width` of r's slab.
    /// Symmetric (q is a peer of r iff r is a peer of q), as
    /// [`Comm::exchange`] requires.
    pub fn peers(&self, r: usize, width: f64) -> Vec<usize> {
        let (lo, hi) = self.bounds(r);
        (0..self.ranks())
            .filter(|&q| {
                if q == r {
                    return false;
                }
                let (ql, qh) = self.bounds(q);
                let gap = (ql - hi).max(lo - qh).max(0.0);
                gap <= width
            })
            .collect()
    }
}

/// How ranks share space: who owns a point, and whose region a halo of
/// some width reaches. Implemented by slabs, by bisection boxes and by the
/// run's [`Layout`](super::Layout), which is one of the two.
pub trait Decomposition<const D: usize> {
    fn ranks(&self) -> usize;
    /// The rank owning point `p`.
    fn owner_of(&self, p: &Vector<D>) -> usize;
    /// Whether `p` lies within `width` of rank q's region (closed: a
    /// particle exactly `width` away is included, since the halo must hold
    /// everything a neighbour sum can reach). May be a superset.
    fn near(&self, q: usize, p: &Vector<D>, width: f64) -> bool;
    /// Ranks other than r whose region comes within `width` of r's.
    /// Symmetric (q is a peer of r iff r is a peer of q), as
    /// [`Comm::exchange`] requires.
    fn peers(&self, r: usize, width: f64) -> Vec<usize>;
}

impl<const D: usize> Decomposition<D> for SlabLayout {
    fn ranks(&self) -> usize {
        SlabLayout::ranks(self)
    }
    fn owner_of(&self, p: &Vector<D>) -> usize {
        self.owner(p[self.axis])
    }
    /// Along the axis only: a superset of the points within `width` in space.
    fn near(&self, q: usize, p: &Vector<D>, width: f64) -> bool {
        self.within(q, p[self.axis], width)
    }
    fn peers(&self, r: usize, width: f64) -> Vec<usize> {
        SlabLayout::peers(self, r, width)
    }
}

/// Index of the longest side of the box `[lo, hi]` (the first on ties).
pub fn longest_axis<const D: usize>(lo: &Vector<D>, hi: &Vector<D>) -> usize {
    let ext = hi - lo;
    (0..D).fold(0, |best, d| if ext[d] > ext[best] { d } else { best })
}

/// Adds each coordinate's load to `hist`, a histogram of `hist.len()` equal
/// bins over `[lo, hi]` (values outside go to the end bins). `weights`
/// gives a per-item cost; `None` counts items.
pub fn add_to_histogram(
    coords: impl Iterator<Item = f64>,
    weights: Option<&[f64]>,
    lo: f64,
    hi: f64,
    hist: &mut [f64],
) {
    let bins = hist.len();
    let scale = if hi > lo {
        bins as f64 / (hi - lo)
    } else {
        0.0
    };
    for (i, x) in coords.enumerate() {
        let b = (((x - lo) * scale).floor().max(0.0) as usize).min(bins - 1);
        hist[b] += weights.map_or(1.0, |w| w[i]);
    }
}

/// Cuts that split the load histogram over `[lo, hi]` into `ranks` equal
/// parts: cut k sits where the cumulative load reaches k/ranks of the
/// total, interpolated linearly inside its bin. An empty histogram gives
/// equal-width slabs.
pub fn cuts_from_histogram(hist: &[f64], lo: f64, hi: f64, ranks: usize) -> Vec<f64> {
    let total: f64 = hist.iter().sum();
    let width = (hi - lo) / hist.len() as f64;
    if total <= 0.0 || hist.is_empty() {
        return (1..ranks)
            .map(|k| lo + (hi - lo) * k as f64 / ranks as f64)
            .collect();
    }
    let mut cuts = Vec::with_capacity(ranks.saturating_sub(1));
    let (mut bin, mut below) = (0usize, 0.0);
    for k in 1..ranks {
        let target = total * k as f64 / ranks as f64;
        // Advance to the bin in which the cumulative load reaches target.
        while bin < hist.len() - 1 && below + hist[bin] < target {
            below += hist[bin];
            bin += 1;
        }
        let frac = if hist[bin] > 0.0 {
            ((target - below) / hist[bin]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        cuts.push(lo + (bin as f64 + frac) * width);
    }
    cuts
}

/// Load imbalance max / mean of per-rank loads (1 is perfect; 0 loads give 1).
pub fn imbalance(loads: &[f64]) -> f64 {
    let mean = loads.iter().sum::<f64>() / loads.len() as f64;
    let max = loads.iter().copied().fold(0.0, f64::max);
    if mean > 0.0 {
        max / mean
    } else {
        1.0
    }
}

/// When to re-cut the slabs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RebalancePolicy {
    /// Re-cut when max / mean load exceeds this (e.g. 1.1: the slowest rank
    /// does 10 % more than its share, so the run is ≈ 10 % slower than
    /// balanced; re-cutting costs one migration of the moved particles).
    pub threshold: f64,
}

impl Default for RebalancePolicy {
    fn default() -> Self {
        Self { threshold: 1.1 }
    }
}

impl RebalancePolicy {
    pub fn should_rebalance(&self, imbalance: f64) -> bool {
        imbalance > self.threshold
    }
}

/// Collective: the load imbalance over ranks of `local_load`, the same on
/// every rank.
pub fn load_imbalance(comm: &dyn Comm, local_load: f64) -> f64 {
    let max = comm.max_f64(local_load);
    let mean = comm.sum_f64(local_load) / comm.size() as f64;
    if mean > 0.0 {
        max / mean
    } else {
        1.0
    }
}

/// Collective: balanced slabs for the particles at `positions` (this
/// rank's share; `weights` per particle or `None` for counts), cut along
/// the longest axis of `domain` with `bins` histogram bins over the
/// particles' global extent. Bins set the balance: each slab's load is
/// within one bin's load of the mean, so use a few bins per particle
/// spacing (e.g. 4 × extent / l0).
pub fn balanced_slabs<const D: usize>(
    comm: &dyn Comm,
    positions: &[Vector<D>],
    weights: Option<&[f64]>,
    domain: (&Vector<D>, &Vector<D>),
    bins: usize,
) -> SlabLayout {
    let axis = longest_axis(domain.0, domain.1);
    let ranks = comm.size();
    if ranks == 1 {
        return SlabLayout::single(axis);
    }
    let coords = || positions.iter().map(|p| p[axis]);
    let lo = comm.min_f64(coords().fold(f64::INFINITY, f64::min));
    let hi = comm.max_f64(coords().fold(f64::NEG_INFINITY, f64::max));
    if !(lo.is_finite() && hi.is_finite()) {
        // No particles anywhere: equal slabs of the domain.
        let (dl, dh) = (domain.0[axis], domain.1[axis]);
        return SlabLayout {
            axis,
            cuts: cuts_from_histogram(&[0.0], dl, dh, ranks),
        };
    }
    let mut hist = vec![0.0; bins.max(1)];
    add_to_histogram(coords(), weights, lo, hi, &mut hist);
    comm.sum_f64_slice(&mut hist);
    SlabLayout {
        axis,
        cuts: cuts_from_histogram(&hist, lo, hi, ranks),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testmat::Lcg;

    /// Load of each slab, counted exactly.
    fn loads(layout: &SlabLayout, xs: &[f64], w: Option<&[f64]>) -> Vec<f64> {
        let mut l = vec![0.0; layout.ranks()];
        for (i, &x) in xs.iter().enumerate() {
            l[layout.owner(x)] += w.map_or(1.0, |w| w[i]);
        }
        l
    }

    fn cut(xs: &[f64], w: Option<&[f64]>, ranks: usize, bins: usize) -> SlabLayout {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut h = vec![0.0; bins];
        add_to_histogram(xs.iter().copied(), w, lo, hi, &mut h);
        SlabLayout {
            axis: 0,
            cuts: cuts_from_histogram(&h, lo, hi, ranks),
        }
    }

    #[test]
    fn owner_and_bounds_agree() {
        let l = SlabLayout {
            axis: 0,
            cuts: vec![1.0, 2.0, 2.0, 5.0],
        };
        assert_eq!(l.ranks(), 5);
        assert_eq!(l.owner(-7.0), 0);
        assert_eq!(l.owner(1.0), 1); // a cut belongs to the slab above it
        assert_eq!(l.owner(2.0), 3); // the empty slab 2 = [2, 2) owns nothing
        assert_eq!(l.owner(9.0), 4);
        for x in [-3.0, 0.5, 1.0, 1.5, 2.0, 4.9, 5.0, 8.0] {
            let (lo, hi) = l.bounds(l.owner(x));
            assert!(lo <= x && x < hi, "{x} not in its owner's slab");
        }
    }

    #[test]
    fn peers_are_symmetric_and_reach_past_thin_slabs() {
        let l = SlabLayout {
            axis: 0,
            cuts: vec![1.0, 1.5, 4.0],
        };
        for w in [0.1, 0.6, 3.0] {
            for r in 0..4 {
                for q in l.peers(r, w) {
                    assert!(
                        l.peers(q, w).contains(&r),
                        "w {w}: {q} peer of {r} but not back"
                    );
                }
            }
        }
        assert_eq!(l.peers(0, 0.1), vec![1]);
        // Slab 1 is 0.5 thick: a 0.6 halo from slab 0 reaches slab 2.
        assert_eq!(l.peers(0, 0.6), vec![1, 2]);
    }

    #[test]
    fn uniform_load_gives_equal_counts() {
        let mut g = Lcg::new(1);
        let xs: Vec<f64> = (0..30_000).map(|_| 3.0 * g.next_f64()).collect();
        for ranks in [2, 3, 7] {
            let bins = 600;
            let l = cut(&xs, None, ranks, bins);
            let ld = loads(&l, &xs, None);
            // Bound: one bin's load (≈ N / bins) above the mean at most.
            let mean = xs.len() as f64 / ranks as f64;
            let bin_load = 2.0 * xs.len() as f64 / bins as f64; // 2x: random bins vary
            for v in &ld {
                assert!((v - mean).abs() <= bin_load, "ranks {ranks}: loads {ld:?}");
            }
        }
    }

    #[test]
    fn dam_break_water_on_one_side_is_cut_where_the_water_is() {
        // Lattice of water in x in [0, 1) of a tank [0, 4): equal-width
        // slabs would leave 3 of 4 ranks idle.
        let xs: Vec<f64> = (0..100)
            .flat_map(|i| std::iter::repeat_n(0.005 + 0.01 * i as f64, 50))
            .collect();
        let l = cut(&xs, None, 4, 400);
        assert!(l.cuts.iter().all(|&c| c < 1.0), "cuts {:?}", l.cuts);
        let ld = loads(&l, &xs, None);
        // One lattice column (50 particles) is the granularity: a column is
        // never split, so each slab is within one column of the mean.
        for v in &ld {
            assert!((v - 1250.0).abs() <= 50.0, "loads {ld:?}");
        }
        assert!(imbalance(&ld) <= 1.0 + 50.0 / 1250.0);
    }

    #[test]
    fn costly_particles_get_smaller_slabs() {
        // Left half costs 3 per particle: with 2 ranks the cut moves left so
        // that each side carries half the cost, not half the particles.
        let xs: Vec<f64> = (0..10_000).map(|i| (i as f64 + 0.5) / 10_000.0).collect();
        let w: Vec<f64> = xs
            .iter()
            .map(|&x| if x < 0.5 { 3.0 } else { 1.0 })
            .collect();
        let l = cut(&xs, Some(&w), 2, 1000);
        // Total cost 2.0 (per unit length 3 on the left, 1 on the right):
        // half is reached at x = 1/3.
        assert!((l.cuts[0] - 1.0 / 3.0).abs() < 1e-3, "cut {}", l.cuts[0]);
        let ld = loads(&l, &xs, Some(&w));
        assert!(imbalance(&ld) < 1.0 + 2e-3, "loads {ld:?}");
    }

    #[test]
    fn imbalance_and_rebalance_decision() {
        assert_eq!(imbalance(&[1.0, 1.0, 1.0]), 1.0);
        assert_eq!(imbalance(&[3.0, 1.0, 2.0]), 1.5);
        assert_eq!(imbalance(&[0.0, 0.0]), 1.0);
        let p = RebalancePolicy { threshold: 1.2 };
        assert!(!p.should_rebalance(1.2));
        assert!(p.should_rebalance(1.21));
    }

    #[test]
    fn longest_axis_of_a_box() {
        let lo = Vector::<3>::new(0.0, 0.0, 0.0);
        assert_eq!(longest_axis(&lo, &Vector::<3>::new(1.0, 3.0, 2.0)), 1);
        assert_eq!(longest_axis(&lo, &Vector::<3>::new(2.0, 2.0, 1.0)), 0);
    }

    #[test]
    fn serial_decomposition_is_one_slab() {
        let p = vec![Vector::<2>::new(0.3, 0.1); 5];
        let lo = Vector::<2>::zeros();
        let hi = Vector::<2>::new(1.0, 2.0);
        let l = balanced_slabs(&super::super::SerialComm, &p, None, (&lo, &hi), 10);
        assert_eq!(l, SlabLayout::single(1));
    }
}
