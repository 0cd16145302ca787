//! Migration: particles that left this rank's region move, with every field,
//! to the rank that owns their new position. Global ids travel with them,
//! so a particle keeps its id for the whole run.
//!
//! Order after a migration: the particles that stayed, in their old order,
//! then the arrivals by ascending source rank, each in its sender's order.
//! Deterministic, so a run on P ranks repeats itself bit for bit.

use super::decomposition::Decomposition;
use super::halo::Word;
use super::Comm;
use crate::dim::Vector;
use crate::particles::Particles;

/// A structure of arrays that can send its items between ranks.
pub trait Migratable<const D: usize> {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Position of item `i` (decides its owner).
    fn position(&self, i: usize) -> Vector<D>;
    /// Words per item (fixed for a given type and dimension).
    fn words(&self) -> usize;
    /// Appends item `i`'s words.
    fn pack(&self, i: usize, out: &mut Vec<u64>);
    /// Keeps only the items `kept` (ascending), in that order.
    fn keep(&mut self, kept: &[u32]);
    /// Appends one item decoded from `w` (`words()` long).
    fn push_packed(&mut self, w: &[u64]);
}

impl<const D: usize> Migratable<D> for Particles<D> {
    fn len(&self) -> usize {
        self.position.len()
    }
    fn position(&self, i: usize) -> Vector<D> {
        self.position[i]
    }
    fn words(&self) -> usize {
        2 * D + 4
    }
    fn pack(&self, i: usize, out: &mut Vec<u64>) {
        // Destructured so that a new field is a compile error here, not a
        // field silently reset on migration.
        let Particles {
            position,
            velocity,
            pressure,
            number_density,
            free_surface,
            id,
        } = self;
        position[i].put_words(out);
        velocity[i].put_words(out);
        pressure[i].put_words(out);
        number_density[i].put_words(out);
        free_surface[i].put_words(out);
        id[i].put_words(out);
    }
    fn keep(&mut self, kept: &[u32]) {
        self.permute(kept);
    }
    fn push_packed(&mut self, w: &[u64]) {
        let Particles {
            position,
            velocity,
            pressure,
            number_density,
            free_surface,
            id,
        } = self;
        position.push(Vector::<D>::from_words(&w[..D]));
        velocity.push(Vector::<D>::from_words(&w[D..2 * D]));
        pressure.push(f64::from_words(&w[2 * D..]));
        number_density.push(f64::from_words(&w[2 * D + 1..]));
        free_surface.push(bool::from_words(&w[2 * D + 2..]));
        id.push(u64::from_words(&w[2 * D + 3..]));
    }
}

/// What a migration moved on this rank.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MigrationStats {
    pub sent: usize,
    pub received: usize,
    /// Some particle went beyond the regions touching its rank's (after a
    /// re-cut, or a region thinner than one step's motion), so every rank
    /// exchanged with every other rank this time.
    pub all_to_all: bool,
}

/// Collective: moves every item of `items` whose position lies outside
/// this rank's region to its owner. Usually only the touching regions receive
/// (particles move less than a spacing per step); when any rank has an
/// item for a farther rank, all ranks switch to an exchange with everyone,
/// decided together so the peer sets stay symmetric.
pub fn migrate<const D: usize, T: Migratable<D>>(
    comm: &dyn Comm,
    layout: &impl Decomposition<D>,
    items: &mut T,
) -> MigrationStats {
    let (rank, size) = (comm.rank(), comm.size());
    assert_eq!(
        layout.ranks(),
        size,
        "migrate: layout has {} slabs for {size} ranks",
        layout.ranks()
    );
    if size == 1 {
        return MigrationStats::default();
    }
    let dest: Vec<usize> = (0..items.len())
        .map(|i| layout.owner_of(&items.position(i)))
        .collect();
    // The regions touching this rank's (a symmetric relation).
    let touching = layout.peers(rank, 0.0);
    let adjacent = |q: usize| touching.binary_search(&q).is_ok();
    let far = dest.iter().any(|&q| q != rank && !adjacent(q));
    let all_to_all = comm.any(far);
    let peers: Vec<usize> = (0..size)
        .filter(|&q| q != rank && (all_to_all || adjacent(q)))
        .collect();
    let mut msgs = vec![Vec::new(); peers.len()];
    let mut kept = Vec::with_capacity(items.len());
    let mut sent = 0;
    for (i, &q) in dest.iter().enumerate() {
        if q == rank {
            kept.push(i as u32);
        } else {
            // `peers` is ascending and holds q (adjacent, or all ranks).
            let k = peers.partition_point(|&p| p < q);
            items.pack(i, &mut msgs[k]);
            sent += 1;
        }
    }
    let got = comm.exchange(&peers, &msgs);
    items.keep(&kept);
    let w = items.words();
    let mut received = 0;
    for m in &got {
        assert_eq!(
            m.len() % w,
            0,
            "migrate: message of {} words, {w} per item",
            m.len()
        );
        for item in m.chunks_exact(w) {
            items.push_packed(item);
            received += 1;
        }
    }
    MigrationStats {
        sent,
        received,
        all_to_all,
    }
}
