//! Halo (ghost) particles: copies of the neighbours' particles within the
//! largest influence radius of this rank's region, so that every neighbour
//! sum over an owned particle can run locally.
//!
//! Layout: a per-particle array holds the `n_owned` owned entries first,
//! then the ghosts, grouped by the rank that owns them (peers in ascending
//! order), each group in its owner's index order. The PPE matrix uses the
//! same numbering for its columns, so a [`HaloPlan`] is also the halo of
//! the distributed mat-vec (through [`HaloComm`]).
//!
//! Quantities that need neighbours of neighbours (e.g. the gradient of a
//! ghost's pressure) are not computed on ghosts: the owner computes them
//! and the plan re-exchanges them, which keeps the halo one radius wide.

use super::decomposition::Decomposition;
use super::Comm;
use crate::dim::Vector;

/// A value that travels in a halo exchange or a migration, as `u64` words
/// (bit-exact: `f64` by its bits).
pub trait Word: Copy {
    const WORDS: usize;
    fn put_words(&self, out: &mut Vec<u64>);
    fn from_words(w: &[u64]) -> Self;
}

impl Word for f64 {
    const WORDS: usize = 1;
    fn put_words(&self, out: &mut Vec<u64>) {
        out.push(self.to_bits());
    }
    fn from_words(w: &[u64]) -> Self {
        f64::from_bits(w[0])
    }
}

impl Word for u64 {
    const WORDS: usize = 1;
    fn put_words(&self, out: &mut Vec<u64>) {
        out.push(*self);
    }
    fn from_words(w: &[u64]) -> Self {
        w[0]
    }
}

impl Word for u32 {
    const WORDS: usize = 1;
    fn put_words(&self, out: &mut Vec<u64>) {
        out.push(*self as u64);
    }
    fn from_words(w: &[u64]) -> Self {
        w[0] as u32
    }
}

impl Word for bool {
    const WORDS: usize = 1;
    fn put_words(&self, out: &mut Vec<u64>) {
        out.push(*self as u64);
    }
    fn from_words(w: &[u64]) -> Self {
        w[0] != 0
    }
}

impl<const D: usize> Word for Vector<D> {
    const WORDS: usize = D;
    fn put_words(&self, out: &mut Vec<u64>) {
        out.extend(self.iter().map(|x| x.to_bits()));
    }
    fn from_words(w: &[u64]) -> Self {
        Vector::<D>::from_fn(|d, _| f64::from_bits(w[d]))
    }
}

/// Who sends which owned entries to whom, and where the received ghosts go.
#[derive(Debug, Clone, PartialEq)]
pub struct HaloPlan {
    /// Ranks this rank exchanges with, ascending (symmetric relation).
    pub peers: Vec<usize>,
    /// Per peer: owned indices whose values that peer needs, ascending.
    pub send: Vec<Vec<u32>>,
    /// Ghosts received from `peers[k]` sit at
    /// `n_owned + recv_offset[k] .. n_owned + recv_offset[k + 1]`.
    pub recv_offset: Vec<usize>,
    pub n_owned: usize,
}

impl HaloPlan {
    /// No peers, no ghosts (one rank).
    pub fn none(n_owned: usize) -> Self {
        Self {
            peers: Vec::new(),
            send: Vec::new(),
            recv_offset: vec![0],
            n_owned,
        }
    }

    pub fn n_ghost(&self) -> usize {
        *self.recv_offset.last().unwrap_or(&0)
    }

    /// Owned plus ghost entries: the length of a halo-extended array.
    pub fn n_total(&self) -> usize {
        self.n_owned + self.n_ghost()
    }

    /// Collective: a plan from this rank's send lists (one per peer); the
    /// peers learn how many ghosts to expect in one exchange of counts.
    pub fn from_send_lists(
        comm: &dyn Comm,
        n_owned: usize,
        peers: Vec<usize>,
        send: Vec<Vec<u32>>,
    ) -> Self {
        let counts: Vec<Vec<u64>> = send.iter().map(|s| vec![s.len() as u64]).collect();
        let got = comm.exchange(&peers, &counts);
        let mut recv_offset = Vec::with_capacity(peers.len() + 1);
        recv_offset.push(0);
        for g in &got {
            let n = g.first().copied().unwrap_or(0) as usize;
            recv_offset.push(recv_offset.last().copied().unwrap_or(0) + n);
        }
        Self {
            peers,
            send,
            recv_offset,
            n_owned,
        }
    }

    /// Collective: the halo of width `width` (the largest influence radius)
    /// for `layout`, given this rank's owned `positions` — which must all
    /// lie in this rank's region (call after [`migrate`](super::migrate())).
    /// A particle goes to every peer whose region it is
    /// [`near`](Decomposition::near) (slabs: within `width` along the
    /// axis, a superset of those within `width` in space; boxes: within
    /// `width` in space).
    pub fn for_layout<const D: usize>(
        comm: &dyn Comm,
        layout: &impl Decomposition<D>,
        positions: &[Vector<D>],
        width: f64,
    ) -> Self {
        assert_eq!(
            layout.ranks(),
            comm.size(),
            "HaloPlan::for_layout: layout has {} regions for {} ranks",
            layout.ranks(),
            comm.size()
        );
        let peers = layout.peers(comm.rank(), width);
        let send = peers
            .iter()
            .map(|&q| {
                (0..positions.len() as u32)
                    .filter(|&i| layout.near(q, &positions[i as usize], width))
                    .collect()
            })
            .collect();
        Self::from_send_lists(comm, positions.len(), peers, send)
    }

    /// Collective: refreshes the ghost entries of `values` (length
    /// [`n_total`](Self::n_total)) from their owners.
    pub fn exchange<T: Word>(&self, comm: &dyn Comm, values: &mut [T]) {
        assert_eq!(
            values.len(),
            self.n_total(),
            "halo exchange: array of {} for {} owned + {} ghosts",
            values.len(),
            self.n_owned,
            self.n_ghost()
        );
        let msgs: Vec<Vec<u64>> = self
            .send
            .iter()
            .map(|s| {
                let mut m = Vec::with_capacity(s.len() * T::WORDS);
                for &i in s {
                    values[i as usize].put_words(&mut m);
                }
                m
            })
            .collect();
        let got = comm.exchange(&self.peers, &msgs);
        for (k, m) in got.iter().enumerate() {
            let (lo, hi) = (self.recv_offset[k], self.recv_offset[k + 1]);
            assert_eq!(
                m.len(),
                (hi - lo) * T::WORDS,
                "halo exchange: rank {} sent {} words for {} ghosts",
                self.peers[k],
                m.len(),
                hi - lo
            );
            for (g, w) in values[self.n_owned + lo..self.n_owned + hi]
                .iter_mut()
                .zip(m.chunks_exact(T::WORDS))
            {
                *g = T::from_words(w);
            }
        }
    }

    /// Collective: `owned` followed by its ghosts (the first fill of a
    /// halo-extended array).
    pub fn extend<T: Word>(&self, comm: &dyn Comm, owned: &[T]) -> Vec<T> {
        assert_eq!(owned.len(), self.n_owned, "halo extend: wrong owned length");
        let mut v = owned.to_vec();
        if let Some(&fill) = owned.first() {
            v.resize(self.n_total(), fill);
        } else if self.n_ghost() > 0 {
            // Nothing owned to copy as a placeholder: decode zeros.
            v.resize(self.n_total(), T::from_words(&vec![0; T::WORDS]));
        }
        self.exchange(comm, &mut v);
        v
    }
}

/// A communicator bound to a halo plan: its
/// [`exchange_halo`](Comm::exchange_halo) refreshes ghosts through the
/// plan, everything else is the base communicator's. Passing one to
/// [`bicgstab`](crate::linalg::bicgstab()) turns the serial Krylov solver into
/// the distributed one, with no cost on the serial path.
pub struct HaloComm<'a> {
    pub base: &'a dyn Comm,
    pub plan: &'a HaloPlan,
}

impl<'a> HaloComm<'a> {
    pub fn new(base: &'a dyn Comm, plan: &'a HaloPlan) -> Self {
        Self { base, plan }
    }
}

impl Comm for HaloComm<'_> {
    fn rank(&self) -> usize {
        self.base.rank()
    }
    fn size(&self) -> usize {
        self.base.size()
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<u64> {
        self.base.all_gather_u64(local)
    }
    fn exchange(&self, peers: &[usize], send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        self.base.exchange(peers, send)
    }
    fn exchange_halo(&self, values: &mut [f64], owned: usize) {
        assert_eq!(
            owned, self.plan.n_owned,
            "exchange_halo: owned count differs from the plan's"
        );
        self.plan.exchange(self.base, values);
    }
    fn halo_plan(&self) -> Option<&HaloPlan> {
        Some(self.plan)
    }
    fn sum_f64(&self, x: f64) -> f64 {
        self.base.sum_f64(x)
    }
    fn sum_f64_slice(&self, x: &mut [f64]) {
        self.base.sum_f64_slice(x)
    }
    fn max_f64(&self, x: f64) -> f64 {
        self.base.max_f64(x)
    }
    fn min_f64(&self, x: f64) -> f64 {
        self.base.min_f64(x)
    }
    fn sum_usize(&self, x: usize) -> usize {
        self.base.sum_usize(x)
    }
    fn any(&self, flag: bool) -> bool {
        self.base.any(flag)
    }
}
