//! Recursive coordinate bisection (RCB): the particles' region is cut in
//! two across its longest extent, each half gets a share of the ranks in
//! proportion to its load, and the halves are cut again until every rank
//! has a box.
//!
//! Why, next to slabs: a slab's halo is two full cross-sections of the
//! domain whatever the rank count, so its share of ghosts grows like the
//! rank count; a bisection box's halo is its own surface, which shrinks as
//! ranks are added (a square 2D tank on 16 ranks has 15 slab cuts across
//! it against 6 cut lines of 4 × 4 boxes: 2.5× the ghosts). With two ranks
//! both are one cut across the longest extent.
//!
//! Each cut is placed like a slab cut (`decomposition.rs`): a load
//! histogram along the cut axis of the particles inside the box, summed
//! over ranks (every rank takes part in every cut, in the same order, so
//! the tree is the same everywhere), and the cut at the load quantile
//! `⌊n/2⌋ / n` for a box of `n` ranks. The axis is the longest extent of
//! the box's particles (not of the box itself, whose outer faces are
//! unbounded and whose water may fill a corner of it).

use super::decomposition::{add_to_histogram, cuts_from_histogram, Decomposition};
use super::Comm;
use crate::dim::Vector;

/// One cut of the tree: coordinates along `axis` below `cut` go to `below`,
/// the rest to `above` (a cut belongs to the region above it, as for slabs).
#[derive(Debug, Clone, PartialEq)]
struct Cut {
    axis: usize,
    at: f64,
    below: Child,
    above: Child,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Child {
    Cut(usize),
    Rank(usize),
}

/// Boxes from recursive bisection: rank r owns `[lo_r, hi_r)` (unbounded
/// on the outer sides).
#[derive(Debug, Clone, PartialEq)]
pub struct BisectionLayout<const D: usize> {
    cuts: Vec<Cut>,
    root: Child,
    boxes: Vec<(Vector<D>, Vector<D>)>,
}

impl<const D: usize> BisectionLayout<D> {
    /// `[lo, hi)` of rank r's box (infinite on the outer sides).
    pub fn bounds(&self, r: usize) -> (Vector<D>, Vector<D>) {
        self.boxes[r]
    }

    /// The axis of each cut of the tree.
    pub fn cut_axes(&self) -> Vec<usize> {
        self.cuts.iter().map(|c| c.axis).collect()
    }
}

/// Euclidean gap between the boxes `a` and `b` (0 when they touch or
/// overlap). Symmetric by construction.
fn box_gap<const D: usize>(a: &(Vector<D>, Vector<D>), b: &(Vector<D>, Vector<D>)) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let g = (b.0[d] - a.1[d]).max(a.0[d] - b.1[d]).max(0.0);
        s += g * g;
    }
    s.sqrt()
}

/// Euclidean distance from `p` to the closed box `b`.
fn point_gap<const D: usize>(b: &(Vector<D>, Vector<D>), p: &Vector<D>) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let g = (b.0[d] - p[d]).max(p[d] - b.1[d]).max(0.0);
        s += g * g;
    }
    s.sqrt()
}

impl<const D: usize> Decomposition<D> for BisectionLayout<D> {
    fn ranks(&self) -> usize {
        self.boxes.len()
    }

    fn owner_of(&self, p: &Vector<D>) -> usize {
        let mut node = self.root;
        loop {
            match node {
                Child::Rank(r) => return r,
                Child::Cut(k) => {
                    let c = &self.cuts[k];
                    node = if p[c.axis] < c.at { c.below } else { c.above };
                }
            }
        }
    }

    fn near(&self, q: usize, p: &Vector<D>, width: f64) -> bool {
        point_gap(&self.boxes[q], p) <= width
    }

    fn peers(&self, r: usize, width: f64) -> Vec<usize> {
        let own = &self.boxes[r];
        (0..self.ranks())
            .filter(|&q| q != r && box_gap(own, &self.boxes[q]) <= width)
            .collect()
    }
}

/// Collective: the bisection of the particles at `positions` (this rank's
/// share; each particle on exactly one rank) into `comm.size()` boxes of
/// equal load (`weights` per particle, `None` for counts). `l0` sets the
/// histogram resolution: four bins per spacing along each cut, so each
/// box's load is within a quarter lattice plane of its share per cut.
pub fn balanced_bisection<const D: usize>(
    comm: &dyn Comm,
    positions: &[Vector<D>],
    weights: Option<&[f64]>,
    l0: f64,
) -> BisectionLayout<D> {
    let ranks = comm.size();
    let unbounded = (
        Vector::<D>::repeat(f64::NEG_INFINITY),
        Vector::<D>::repeat(f64::INFINITY),
    );
    let mut layout = BisectionLayout {
        cuts: Vec::new(),
        root: Child::Rank(0),
        boxes: vec![unbounded; ranks],
    };
    let all: Vec<u32> = (0..positions.len() as u32).collect();
    let builder = Builder {
        comm,
        positions,
        weights,
        l0,
    };
    layout.root = builder.split(&mut layout, &all, 0, ranks, unbounded);
    layout
}

struct Builder<'a, const D: usize> {
    comm: &'a dyn Comm,
    positions: &'a [Vector<D>],
    weights: Option<&'a [f64]>,
    l0: f64,
}

impl<const D: usize> Builder<'_, D> {
    /// Splits the box `region` (holding this rank's particles `inside`)
    /// among ranks `first..first + n`; returns the subtree's root.
    fn split(
        &self,
        layout: &mut BisectionLayout<D>,
        inside: &[u32],
        first: usize,
        n: usize,
        region: (Vector<D>, Vector<D>),
    ) -> Child {
        if n == 1 {
            layout.boxes[first] = region;
            return Child::Rank(first);
        }
        // Global extent of the box's particles, per axis.
        let mut lo = Vector::<D>::repeat(f64::INFINITY);
        let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
        for &i in inside {
            let p = &self.positions[i as usize];
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        for d in 0..D {
            lo[d] = self.comm.min_f64(lo[d]);
            hi[d] = self.comm.max_f64(hi[d]);
        }
        let below_ranks = n / 2;
        let (axis, at) = if lo.iter().zip(hi.iter()).all(|(l, h)| l <= h) {
            let ext = hi - lo;
            let axis = (0..D).fold(0, |best, d| if ext[d] > ext[best] { d } else { best });
            let bins = ((4.0 * ext[axis] / self.l0).ceil() as usize).clamp(16, 1 << 22);
            let mut hist = vec![0.0; bins];
            let w: Option<Vec<f64>> = self
                .weights
                .map(|w| inside.iter().map(|&i| w[i as usize]).collect());
            add_to_histogram(
                inside.iter().map(|&i| self.positions[i as usize][axis]),
                w.as_deref(),
                lo[axis],
                hi[axis],
                &mut hist,
            );
            self.comm.sum_f64_slice(&mut hist);
            let at = cuts_from_histogram(&hist, lo[axis], hi[axis], n)[below_ranks - 1];
            (axis, at)
        } else {
            // No particles in this box on any rank: cut it anywhere finite
            // (the boxes own nothing until particles arrive, and a rebalance
            // then re-cuts them).
            let axis = 0;
            let at = if region.0[0].is_finite() {
                region.0[0]
            } else if region.1[0].is_finite() {
                region.1[0]
            } else {
                0.0
            };
            (axis, at)
        };
        let (below, above): (Vec<u32>, Vec<u32>) = inside
            .iter()
            .partition(|&&i| self.positions[i as usize][axis] < at);
        let k = layout.cuts.len();
        layout.cuts.push(Cut {
            axis,
            at,
            below: Child::Rank(first),
            above: Child::Rank(first),
        });
        let mut lower = region;
        lower.1[axis] = at;
        let mut upper = region;
        upper.0[axis] = at;
        let b = self.split(layout, &below, first, below_ranks, lower);
        let a = self.split(layout, &above, first + below_ranks, n - below_ranks, upper);
        layout.cuts[k].below = b;
        layout.cuts[k].above = a;
        Child::Cut(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testmat::Lcg;
    use crate::parallel::decomposition::imbalance;
    use crate::parallel::ThreadComm;

    /// The layout of `pts` on `ranks` thread ranks, each holding every
    /// ranks-th point (and its weight); the same on every rank.
    fn layout_of<const D: usize>(
        pts: &[Vector<D>],
        weights: Option<&[f64]>,
        ranks: usize,
        l0: f64,
    ) -> BisectionLayout<D> {
        let out = ThreadComm::run(ranks, |c| {
            let mine: Vec<Vector<D>> = pts.iter().skip(c.rank()).step_by(ranks).copied().collect();
            let w: Option<Vec<f64>> =
                weights.map(|w| w.iter().skip(c.rank()).step_by(ranks).copied().collect());
            balanced_bisection(c, &mine, w.as_deref(), l0)
        });
        assert!(out.windows(2).all(|w| w[0] == w[1]), "ranks disagree");
        out.into_iter().next().expect("rank 0")
    }

    fn loads<const D: usize>(l: &BisectionLayout<D>, pts: &[Vector<D>]) -> Vec<f64> {
        let mut out = vec![0.0; l.ranks()];
        for p in pts {
            out[l.owner_of(p)] += 1.0;
        }
        out
    }

    fn square(n: usize) -> Vec<Vector<2>> {
        (0..n * n)
            .map(|k| Vector::<2>::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * 0.01)
            .collect()
    }

    #[test]
    fn owner_lies_in_its_box_and_loads_balance() {
        let pts = square(120);
        for ranks in [2, 3, 4, 5, 7, 8, 16] {
            let l = layout_of(&pts, None, ranks, 0.01);
            for p in &pts {
                let (lo, hi) = l.bounds(l.owner_of(p));
                assert!(
                    (0..2).all(|d| lo[d] <= p[d] && p[d] < hi[d]),
                    "{p:?} outside its box"
                );
            }
            // Each cut is within one lattice line (120 points) of its
            // quantile; log2(ranks) cuts stack up.
            let ld = loads(&l, &pts);
            let mean = pts.len() as f64 / ranks as f64;
            let depth = (ranks as f64).log2().ceil();
            for v in &ld {
                assert!(
                    (v - mean).abs() <= 120.0 * depth,
                    "ranks {ranks}: loads {ld:?}"
                );
            }
        }
    }

    #[test]
    fn a_square_on_four_ranks_is_cut_into_quadrants() {
        let pts = square(100);
        let l = layout_of(&pts, None, 4, 0.01);
        assert_eq!(loads(&l, &pts), vec![2500.0; 4]);
        for r in 0..4 {
            let (lo, hi) = l.bounds(r);
            // Two finite faces per box, both on the centre lines: between
            // the lattice lines at 0.495 and 0.505.
            let finite: Vec<f64> = (0..2)
                .flat_map(|d| [lo[d], hi[d]])
                .filter(|x| x.is_finite())
                .collect();
            assert_eq!(finite.len(), 2, "box {r}: {lo:?} {hi:?}");
            for x in finite {
                assert!(x > 0.495 && x <= 0.505, "box {r} face at {x}");
            }
            // Each quadrant touches the other three (two faces, one corner).
            assert_eq!(l.peers(r, 0.0).len(), 3);
        }
    }

    #[test]
    fn peers_are_symmetric_and_near_matches_distance() {
        let mut g = Lcg::new(7);
        let pts: Vec<Vector<3>> = (0..20_000)
            .map(|_| Vector::<3>::new(3.0 * g.next_f64(), g.next_f64(), 2.0 * g.next_f64()))
            .collect();
        let l = layout_of(&pts, None, 11, 0.05);
        assert!(imbalance(&loads(&l, &pts)) < 1.05);
        for w in [0.0, 0.1, 0.7] {
            for r in 0..11 {
                for q in l.peers(r, w) {
                    assert!(l.peers(q, w).contains(&r), "w {w}: {q}/{r}");
                }
            }
        }
        // A particle near another box is near it by true distance.
        for p in pts.iter().take(2000) {
            let o = l.owner_of(p);
            for q in 0..11 {
                let (lo, hi) = l.bounds(q);
                let c = p.sup(&lo).inf(&hi);
                let d = (c - p).norm();
                assert_eq!(l.near(q, p, 0.1), d <= 0.1, "{p:?} box {q}");
                if q == o {
                    assert_eq!(d, 0.0);
                }
            }
        }
    }

    #[test]
    fn water_in_a_corner_is_cut_where_the_water_is() {
        // Dam-break column: x in [0, 0.5), y in [0, 1) of a tank 2 × 1.5.
        let pts: Vec<Vector<2>> = (0..50 * 100)
            .map(|k| Vector::<2>::new((k % 50) as f64 + 0.5, (k / 50) as f64 + 0.5) * 0.01)
            .collect();
        let l = layout_of(&pts, None, 4, 0.01);
        assert_eq!(loads(&l, &pts), vec![1250.0; 4]);
    }

    #[test]
    fn weights_move_the_cut() {
        // Left half of a line of points costs 3 each: the cut goes to 1/3.
        let pts: Vec<Vector<2>> = (0..10_000)
            .map(|i| Vector::<2>::new((i as f64 + 0.5) / 10_000.0, 0.0))
            .collect();
        let w: Vec<f64> = pts
            .iter()
            .map(|p| if p[0] < 0.5 { 3.0 } else { 1.0 })
            .collect();
        let l = layout_of(&pts, Some(&w), 2, 0.0025);
        assert!(
            (l.bounds(0).1[0] - 1.0 / 3.0).abs() < 1e-3,
            "{:?}",
            l.bounds(0)
        );
    }
}
