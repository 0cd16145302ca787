/// Collective operations over the ranks of one run.
///
/// Implementations must be deterministic: the same inputs on the same number
/// of ranks give bit-identical results, whatever the thread count, and every
/// rank gets the same bits (Krylov control flow branches on reduced values;
/// ranks that disagreed on a convergence test would deadlock).
///
/// A multi-rank implementation provides the two transport primitives
/// ([`all_gather_u64`](Comm::all_gather_u64) and
/// [`exchange`](Comm::exchange)); the reductions then default to
/// "gather every rank's partial, fold in rank order" (see [`fold_sum`]), so
/// they do not depend on the MPI library's reduction tree. Data travel as
/// `u64` words so that `f64` (by its bits), ids and flags pass exactly.
pub trait Comm: Send + Sync {
    /// This rank, in `0..size()`.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;

    /// Every rank's `local` (the same length on every rank), concatenated
    /// in rank order, on every rank.
    fn all_gather_u64(&self, local: &[u64]) -> Vec<u64>;

    /// Point-to-point exchange with a symmetric set of peers: sends
    /// `send[k]` to rank `peers[k]` and returns, in the same order, what
    /// each `peers[k]` sent here. Every rank in `peers` must list this rank
    /// among its own peers and make the call at the same point of the
    /// program; messages may be empty. `peers` never holds this rank.
    fn exchange(&self, peers: &[usize], send: &[Vec<u64>]) -> Vec<Vec<u64>>;

    /// Refreshes halo copies of a per-particle (or per-row) array: the
    /// entries past `owned` are overwritten with their owners' values.
    /// A communicator knows no halo layout by itself; a
    /// [`HaloComm`](super::halo::HaloComm) binds one. Without it there are
    /// no ghost entries, which is checked.
    fn exchange_halo(&self, values: &mut [f64], owned: usize) {
        assert_eq!(
            values.len(),
            owned,
            "exchange_halo: {} ghost entries but no halo plan (wrap the communicator in a HaloComm)",
            values.len().saturating_sub(owned)
        );
    }

    /// The halo layout that [`exchange_halo`](Comm::exchange_halo) fills,
    /// when one is bound ([`HaloComm`](super::halo::HaloComm)). A
    /// distributed multigrid hierarchy reads it to learn, at setup, which
    /// owners its ghost unknowns come from.
    fn halo_plan(&self) -> Option<&super::halo::HaloPlan> {
        None
    }

    /// Sum over ranks (partials folded in rank order).
    fn sum_f64(&self, x: f64) -> f64 {
        let mut v = [x];
        self.sum_f64_slice(&mut v);
        v[0]
    }
    /// Element-wise sum over ranks, in place (partials folded in rank order).
    fn sum_f64_slice(&self, x: &mut [f64]) {
        let local: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        let all = self.all_gather_u64(&local);
        fold_sum(&all, x);
    }
    /// Maximum over ranks; NaN anywhere gives NaN everywhere (as a serial
    /// run would see it), whatever the order.
    fn max_f64(&self, x: f64) -> f64 {
        fold_extreme(&self.all_gather_u64(&[x.to_bits()]), f64::max)
    }
    /// Minimum over ranks; NaN anywhere gives NaN everywhere.
    fn min_f64(&self, x: f64) -> f64 {
        fold_extreme(&self.all_gather_u64(&[x.to_bits()]), f64::min)
    }
    /// Sum of counts over ranks.
    fn sum_usize(&self, x: usize) -> usize {
        let all = self.all_gather_u64(&[x as u64]);
        all.iter().map(|&v| v as usize).sum()
    }
    /// Logical OR over ranks (a failure anywhere stops everyone).
    fn any(&self, flag: bool) -> bool {
        self.all_gather_u64(&[flag as u64]).iter().any(|&v| v != 0)
    }
    /// Seconds spent in communication so far and the number of calls, when
    /// the communicator measures them ([`TimedComm`](super::TimedComm)).
    fn communication(&self) -> Option<(f64, u64)> {
        None
    }
    /// True on the rank that writes shared files (rank 0).
    fn is_root(&self) -> bool {
        self.rank() == 0
    }
}

/// A borrowed communicator is one: wrappers that own their communicator
/// ([`TimedComm`](super::TimedComm)) can then wrap one they are lent, such
/// as a thread rank's. Every method forwards, so the reference behaves
/// exactly like what it points to.
impl<T: Comm + ?Sized> Comm for &T {
    fn rank(&self) -> usize {
        (**self).rank()
    }
    fn size(&self) -> usize {
        (**self).size()
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<u64> {
        (**self).all_gather_u64(local)
    }
    fn exchange(&self, peers: &[usize], send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        (**self).exchange(peers, send)
    }
    fn exchange_halo(&self, values: &mut [f64], owned: usize) {
        (**self).exchange_halo(values, owned)
    }
    fn halo_plan(&self) -> Option<&super::halo::HaloPlan> {
        (**self).halo_plan()
    }
    fn sum_f64(&self, x: f64) -> f64 {
        (**self).sum_f64(x)
    }
    fn sum_f64_slice(&self, x: &mut [f64]) {
        (**self).sum_f64_slice(x)
    }
    fn max_f64(&self, x: f64) -> f64 {
        (**self).max_f64(x)
    }
    fn min_f64(&self, x: f64) -> f64 {
        (**self).min_f64(x)
    }
    fn sum_usize(&self, x: usize) -> usize {
        (**self).sum_usize(x)
    }
    fn any(&self, flag: bool) -> bool {
        (**self).any(flag)
    }
    fn communication(&self) -> Option<(f64, u64)> {
        (**self).communication()
    }
    fn is_root(&self) -> bool {
        (**self).is_root()
    }
}

/// Folds gathered partials (`out.len()` values per rank, ranks in order,
/// as `f64` bits) into `out`, starting from rank 0's value rather than 0.0
/// so that one rank returns its argument bit for bit (−0.0 included).
pub fn fold_sum(gathered: &[u64], out: &mut [f64]) {
    let k = out.len();
    if k == 0 {
        return;
    }
    for (j, o) in out.iter_mut().enumerate() {
        let mut s = f64::from_bits(gathered[j]);
        for r in gathered.chunks_exact(k).skip(1) {
            s += f64::from_bits(r[j]);
        }
        *o = s;
    }
}

/// Min or max of gathered `f64` bits, NaN-propagating.
fn fold_extreme(gathered: &[u64], pick: fn(f64, f64) -> f64) -> f64 {
    let mut vals = gathered.iter().map(|&b| f64::from_bits(b));
    let first = vals.next().unwrap_or(f64::NAN);
    vals.fold(first, |a, b| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            pick(a, b)
        }
    })
}

/// One rank, no communication.
#[derive(Debug, Default, Clone, Copy)]
pub struct SerialComm;

impl Comm for SerialComm {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<u64> {
        local.to_vec()
    }
    fn exchange(&self, peers: &[usize], _send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        assert!(
            peers.is_empty(),
            "SerialComm::exchange: one rank has no peers, got {peers:?}"
        );
        Vec::new()
    }
    // The serial matrix has no halo columns, so there is nothing to refresh.
    fn exchange_halo(&self, _values: &mut [f64], _owned: usize) {}
    fn sum_f64(&self, x: f64) -> f64 {
        x
    }
    fn sum_f64_slice(&self, _x: &mut [f64]) {}
    fn max_f64(&self, x: f64) -> f64 {
        x
    }
    fn min_f64(&self, x: f64) -> f64 {
        x
    }
    fn sum_usize(&self, x: usize) -> usize {
        x
    }
    fn any(&self, flag: bool) -> bool {
        flag
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_sum_adds_ranks_in_order() {
        // Three ranks, two values each: rank-order association is visible in
        // the last bit for these values, so the test pins the order.
        let parts = [[1e16, 1.0], [1.0, 2.0], [-1e16, 3.0]];
        let g: Vec<u64> = parts.iter().flatten().map(|v: &f64| v.to_bits()).collect();
        let mut out = [0.0; 2];
        fold_sum(&g, &mut out);
        assert_eq!(out[0], (1e16 + 1.0) + -1e16);
        assert_eq!(out[1], 6.0);
    }

    #[test]
    fn extremes_propagate_nan() {
        let g: Vec<u64> = [1.0, f64::NAN, 3.0]
            .iter()
            .map(|v: &f64| v.to_bits())
            .collect();
        assert!(fold_extreme(&g, f64::max).is_nan());
        let g: Vec<u64> = [1.0, -2.0, 3.0].iter().map(|v: &f64| v.to_bits()).collect();
        assert_eq!(fold_extreme(&g, f64::max), 3.0);
        assert_eq!(fold_extreme(&g, f64::min), -2.0);
    }
}
