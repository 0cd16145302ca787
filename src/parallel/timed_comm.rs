//! [`TimedComm`]: a communicator that measures the time its ranks spend in
//! communication (sending, and waiting for the other ranks to arrive), so
//! a run can split its wall time into compute and communication, and counts
//! the synchronisation points, so a change to the solver's communication
//! pattern can be checked exactly (times vary, counts do not).

use super::Comm;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Wraps a communicator; every collective passes through the two transport
/// primitives, whose time is summed.
pub struct TimedComm<C: Comm> {
    inner: C,
    nanos: AtomicU64,
    calls: AtomicU64,
    gathers: AtomicU64,
    exchanges: AtomicU64,
}

/// Synchronisation points counted by a [`TimedComm`] on its rank.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SyncCounts {
    /// All-gathers: every rank waits for every other (reductions too).
    /// Not counted on one rank.
    pub gathers: u64,
    /// Point-to-point exchanges with at least one peer: a rank waits for
    /// its neighbours. An exchange with no peers waits for nobody and is
    /// not counted.
    pub exchanges: u64,
}

impl SyncCounts {
    pub fn total(&self) -> u64 {
        self.gathers + self.exchanges
    }
}

impl std::ops::Sub for SyncCounts {
    type Output = SyncCounts;
    fn sub(self, o: SyncCounts) -> SyncCounts {
        SyncCounts {
            gathers: self.gathers - o.gathers,
            exchanges: self.exchanges - o.exchanges,
        }
    }
}

impl<C: Comm> TimedComm<C> {
    pub fn new(inner: C) -> Self {
        Self {
            inner,
            nanos: AtomicU64::new(0),
            calls: AtomicU64::new(0),
            gathers: AtomicU64::new(0),
            exchanges: AtomicU64::new(0),
        }
    }

    /// The synchronisation points so far.
    pub fn sync_counts(&self) -> SyncCounts {
        SyncCounts {
            gathers: self.gathers.load(Ordering::Relaxed),
            exchanges: self.exchanges.load(Ordering::Relaxed),
        }
    }

    fn timed<R>(&self, f: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = f();
        self.nanos
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.calls.fetch_add(1, Ordering::Relaxed);
        r
    }
}

impl<C: Comm> Comm for TimedComm<C> {
    fn rank(&self) -> usize {
        self.inner.rank()
    }
    fn size(&self) -> usize {
        self.inner.size()
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<u64> {
        // On one rank a gather waits for nobody.
        if self.inner.size() > 1 {
            self.gathers.fetch_add(1, Ordering::Relaxed);
        }
        self.timed(|| self.inner.all_gather_u64(local))
    }
    fn exchange(&self, peers: &[usize], send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        if !peers.is_empty() {
            self.exchanges.fetch_add(1, Ordering::Relaxed);
        }
        self.timed(|| self.inner.exchange(peers, send))
    }
    fn communication(&self) -> Option<(f64, u64)> {
        Some((
            self.nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            self.calls.load(Ordering::Relaxed),
        ))
    }
}
