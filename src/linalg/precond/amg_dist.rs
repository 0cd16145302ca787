//! The inter-rank parts of a distributed smoothed-aggregation hierarchy
//! (see [`amg`](super::amg) for the cycle and the choice of design):
//!
//! - [`level_plan`]: the halo of the finest level, from the communicator;
//! - [`coarsen`]: P, R and the Galerkin product R A P of one level with
//!   the coupling between ranks kept, and the halo of the coarse level;
//! - [`add_to_owners`]: the restriction's reverse halo exchange;
//! - [`GatheredLu`]: the coarsest operator gathered onto every rank and
//!   factorised there, so the coarsest correction is global.
//!
//! Aggregates never cross a rank boundary (each rank aggregates its owned
//! points), but the smoothing of P, the Galerkin products and every
//! residual of the cycle do, so the hierarchy is the serial one up to
//! where the aggregates are cut.

use std::borrow::Cow;

use super::aggregation::{prolongator_with, tentative_values, UNAGGREGATED};
use super::Preconditioner;
use crate::linalg::csr::CsrMatrix;
use crate::linalg::dense_lu::DenseLu;
use crate::linalg::LinalgError;
use crate::parallel::{Comm, HaloPlan};

/// The halo of a level whose rows are `a` (owned rows, columns owned then
/// ghosts): the communicator's plan, or none when `a` has no halo columns
/// and the communicator binds no plan (one rank). A plan is used even when
/// this rank has no ghosts: its peers may still need this rank's values.
pub(super) fn level_plan<'a>(
    comm: &'a dyn Comm,
    a: &CsrMatrix,
) -> Result<Cow<'a, HaloPlan>, LinalgError> {
    match comm.halo_plan() {
        Some(p) if p.n_owned == a.n_rows && p.n_total() == a.n_cols => Ok(Cow::Borrowed(p)),
        Some(p) => Err(LinalgError::Dimension(format!(
            "matrix of {} x {} on a halo of {} owned + {} ghosts",
            a.n_rows,
            a.n_cols,
            p.n_owned,
            p.n_ghost()
        ))),
        None if a.n_cols == a.n_rows => Ok(Cow::Owned(HaloPlan::none(a.n_rows))),
        None => Err(LinalgError::Build(
            "a distributed AMG hierarchy needs the communicator bound to the matrix's halo (HaloComm)"
                .into(),
        )),
    }
}

/// One coarsening step of a distributed level: the prolongator (owned fine
/// rows; columns the coarse level's owned then ghost unknowns), its
/// transpose, the Galerkin operator (owned coarse rows, same columns) and
/// the coarse level's halo.
pub(super) struct Coarsened {
    pub p: CsrMatrix,
    pub r: CsrMatrix,
    pub ac: CsrMatrix,
    pub plan: HaloPlan,
}

/// Collective: coarsens the level `a` (halo `plan`) with this rank's
/// aggregates `agg` (owned points, `n_agg` aggregates) and strength mask
/// `strong` (halo columns included), like the serial level but with the
/// coupling between ranks kept:
///
/// 1. ghosts learn their owners' aggregate and tentative value, so P's
///    smoothing spans the interface (row i reaches the aggregates, on any
///    rank, of its strong neighbours);
/// 2. the rows of P of this rank's ghosts come from their owners, so A P
///    is complete on the owned rows;
/// 3. Pᵀ (A P) gives rows for aggregates of other ranks too: those rows go
///    to their owners, which add them to their own.
///
/// Coarse unknowns are numbered globally by rank order (`offsets`), which
/// is also the order ghosts are stored in, so the columns of every coarse
/// row are the sorted global numbers mapped to local slots.
#[allow(clippy::too_many_arguments)]
pub(super) fn coarsen(
    comm: &dyn Comm,
    plan: &HaloPlan,
    a: &CsrMatrix,
    strong: &[bool],
    agg: &[u32],
    n_agg: usize,
    weight: f64,
    rho: f64,
) -> Result<Coarsened, LinalgError> {
    let (n, nc) = (a.n_rows, n_agg);
    let off = offsets(comm, nc);
    let me = comm.rank();
    let first = off[me] as u64;
    let global_agg: Vec<u64> = agg
        .iter()
        .map(|&g| {
            if g == UNAGGREGATED {
                u64::MAX
            } else {
                first + g as u64
            }
        })
        .collect();
    let agg_all = plan.extend(comm, &global_agg);
    let t_all = plan.extend(comm, &tentative_values(agg, n_agg));
    // Step 1: other ranks' aggregates this rank's P reaches (strong ghost
    // neighbours), sorted, numbered after the owned ones.
    let mut reach: Vec<u64> = Vec::new();
    for (k, &st) in strong.iter().enumerate() {
        let j = a.col_idx[k] as usize;
        if st && j >= n && agg_all[j] != u64::MAX {
            reach.push(agg_all[j]);
        }
    }
    reach.sort_unstable();
    reach.dedup();
    let local_col = |g: u64, ghosts: &[u64]| -> Option<u32> {
        if (first..first + nc as u64).contains(&g) {
            Some((g - first) as u32)
        } else {
            ghosts.binary_search(&g).ok().map(|k| (nc + k) as u32)
        }
    };
    let agg_cols: Vec<u32> = agg_all
        .iter()
        .map(|&g| local_col(g, &reach).unwrap_or(UNAGGREGATED))
        .collect();
    let p1 = prolongator_with(a, strong, &agg_cols, &t_all, nc + reach.len(), weight, rho)?;
    let to_global = |c: u32, ghosts: &[u64]| -> u64 {
        let c = c as usize;
        if c < nc {
            first + c as u64
        } else {
            ghosts[c - nc]
        }
    };
    // Step 2: the ghosts' rows of P, in global coarse numbers.
    let msgs: Vec<Vec<u64>> = plan
        .send
        .iter()
        .map(|s| {
            let mut m = Vec::new();
            for &i in s {
                let (c, _) = p1.row(i as usize);
                m.push(c.len() as u64);
                for (j, x) in p1.row_entries(i as usize) {
                    m.push(to_global(j, &reach));
                    m.push(x.to_bits());
                }
            }
            m
        })
        .collect();
    let got = comm.exchange(&plan.peers, &msgs);
    let n_ghost = plan.n_ghost();
    let mut used = vec![false; n_ghost];
    for &j in &a.col_idx {
        if let Some(u) = (j as usize).checked_sub(n).and_then(|g| used.get_mut(g)) {
            *u = true;
        }
    }
    let mut ghost_rows: Vec<Vec<(u64, f64)>> = vec![Vec::new(); n_ghost];
    for (k, m) in got.iter().enumerate() {
        let mut words = m.iter().copied();
        for g in plan.recv_offset[k]..plan.recv_offset[k + 1] {
            let len = words.next().ok_or_else(|| short_message(plan.peers[k]))? as usize;
            for _ in 0..len {
                let (Some(j), Some(x)) = (words.next(), words.next()) else {
                    return Err(short_message(plan.peers[k]));
                };
                if used[g] {
                    ghost_rows[g].push((j, f64::from_bits(x)));
                }
            }
        }
    }
    // Every coarse unknown the product A P touches: `reach` plus what the
    // ghost rows reach.
    let mut ext = reach.clone();
    for row in &ghost_rows {
        ext.extend(
            row.iter()
                .map(|e| e.0)
                .filter(|g| !(first..first + nc as u64).contains(g)),
        );
    }
    ext.sort_unstable();
    ext.dedup();
    let remap = |c: u32| -> u32 {
        // reach ⊆ ext, both sorted: a slot of p1 maps to its slot in ext.
        local_col(to_global(c, &reach), &ext).unwrap_or(UNAGGREGATED)
    };
    let p_ext = CsrMatrix::from_rows(n + n_ghost, nc + ext.len(), |i, cols, vals| {
        if i < n {
            for (j, x) in p1.row_entries(i) {
                cols.push(remap(j));
                vals.push(x);
            }
        } else {
            for &(g, x) in &ghost_rows[i - n] {
                if let Some(j) = local_col(g, &ext) {
                    cols.push(j);
                    vals.push(x);
                }
            }
        }
    })?;
    let p_own = CsrMatrix::from_rows(n, nc + ext.len(), |i, cols, vals| {
        for (j, x) in p_ext.row_entries(i) {
            cols.push(j);
            vals.push(x);
        }
    })?;
    // Step 3: Pᵀ (A P) over this rank's fine rows; rows past nc belong to
    // other ranks' aggregates.
    // Row by row, without forming A P (see `CsrMatrix::galerkin`).
    let c = CsrMatrix::galerkin(&p_own.transpose(), a, &p_ext)?;
    let size = comm.size();
    let mut out: Vec<Vec<u64>> = vec![Vec::new(); size];
    for (k, &g) in ext.iter().enumerate() {
        let (cols, _) = c.row(nc + k);
        if cols.is_empty() {
            continue;
        }
        let q = owner(&off, g);
        let m = &mut out[q];
        m.push(g - off[q] as u64);
        m.push(cols.len() as u64);
        for (j, x) in c.row_entries(nc + k) {
            m.push(to_global(j, &ext));
            m.push(x.to_bits());
        }
    }
    let received = exchange_any(comm, out)?;
    // Owned coarse rows: this rank's part first, then each other rank's in
    // rank order (a fixed order of summation).
    let mut rows: Vec<Vec<(u64, f64)>> = (0..nc)
        .map(|i| {
            c.row_entries(i)
                .map(|(j, x)| (to_global(j, &ext), x))
                .collect()
        })
        .collect();
    for (q, m) in received.iter().enumerate() {
        let mut words = m.iter().copied();
        while let Some(row) = words.next() {
            let len = words.next().ok_or_else(|| short_message(q))? as usize;
            let dst = rows.get_mut(row as usize).ok_or_else(|| short_message(q))?;
            for _ in 0..len {
                let (Some(j), Some(x)) = (words.next(), words.next()) else {
                    return Err(short_message(q));
                };
                dst.push((j, f64::from_bits(x)));
            }
        }
    }
    // The coarse halo: every column of those rows, and every coarse
    // unknown P maps from (prolongation reads them, restriction adds
    // into them).
    let mut ghosts = ext.clone();
    for row in &rows {
        ghosts.extend(
            row.iter()
                .map(|e| e.0)
                .filter(|g| !(first..first + nc as u64).contains(g)),
        );
    }
    ghosts.sort_unstable();
    ghosts.dedup();
    let coarse_plan = plan_for(comm, &off, nc, &ghosts)?;
    let n_cols = nc + ghosts.len();
    let ac = CsrMatrix::from_rows(nc, n_cols, |i, cols, vals| {
        for &(g, x) in &rows[i] {
            if let Some(j) = local_col(g, &ghosts) {
                cols.push(j);
                vals.push(x);
            }
        }
    })?;
    // P's columns: slots of `ext` become slots of the final halo.
    let p = CsrMatrix::from_rows(n, n_cols, |i, cols, vals| {
        for (j, x) in p_own.row_entries(i) {
            if let Some(l) = local_col(to_global(j, &ext), &ghosts) {
                cols.push(l);
                vals.push(x);
            }
        }
    })?;
    let r = p.transpose();
    Ok(Coarsened {
        p,
        r,
        ac,
        plan: coarse_plan,
    })
}

/// The rank whose range of `offsets` holds global number `g`.
fn owner(offsets: &[usize], g: u64) -> usize {
    // offsets is ascending with offsets[0] = 0; ranks with no unknowns
    // have empty ranges and are skipped by taking the last start <= g.
    offsets[1..].partition_point(|&o| o as u64 <= g)
}

/// Collective: sends `out[q]` to every rank q (empty messages are not
/// sent) and returns what each rank sent here, by rank. The ranks that
/// talk are found by one all-gather of who-sends-to-whom, so the relation
/// handed to [`Comm::exchange`] is symmetric.
fn exchange_any(comm: &dyn Comm, out: Vec<Vec<u64>>) -> Result<Vec<Vec<u64>>, LinalgError> {
    let (me, size) = (comm.rank(), comm.size());
    let flags: Vec<u64> = out.iter().map(|m| !m.is_empty() as u64).collect();
    let all = comm.all_gather_u64(&flags);
    let peers: Vec<usize> = (0..size)
        .filter(|&q| q != me && (all[me * size + q] != 0 || all[q * size + me] != 0))
        .collect();
    debug_assert!(out[me].is_empty(), "a rank sends to itself");
    let msgs: Vec<Vec<u64>> = peers.iter().map(|&q| out[q].clone()).collect();
    let got = comm.exchange(&peers, &msgs);
    let mut by_rank = vec![Vec::new(); size];
    for (q, m) in peers.into_iter().zip(got) {
        by_rank[q] = m;
    }
    Ok(by_rank)
}

/// Collective: the halo plan of a level whose ghost unknowns are the
/// global numbers `ghosts` (sorted, none owned here): each owner is told
/// which of its unknowns this rank reads, which becomes its send list.
fn plan_for(
    comm: &dyn Comm,
    offsets: &[usize],
    n_owned: usize,
    ghosts: &[u64],
) -> Result<HaloPlan, LinalgError> {
    let size = comm.size();
    let mut asks: Vec<Vec<u64>> = vec![Vec::new(); size];
    for &g in ghosts {
        let q = owner(offsets, g);
        asks[q].push(g - offsets[q] as u64);
    }
    let counts: Vec<usize> = asks.iter().map(Vec::len).collect();
    let told = exchange_any(comm, asks)?;
    let me = comm.rank();
    let peers: Vec<usize> = (0..size)
        .filter(|&q| q != me && (counts[q] > 0 || !told[q].is_empty()))
        .collect();
    let mut send = Vec::with_capacity(peers.len());
    let mut recv_offset = vec![0usize];
    for &q in &peers {
        if let Some(&bad) = told[q].iter().find(|&&j| j as usize >= n_owned) {
            return Err(LinalgError::Build(format!(
                "rank {q} asked for coarse unknown {bad} of {n_owned}"
            )));
        }
        send.push(told[q].iter().map(|&j| j as u32).collect());
        recv_offset.push(recv_offset.last().copied().unwrap_or(0) + counts[q]);
    }
    Ok(HaloPlan {
        peers,
        send,
        recv_offset,
        n_owned,
    })
}

/// Collective over `plan`'s peers: the reverse of a halo exchange. The
/// ghost entries of `values` are contributions to their owners' entries,
/// which each owner adds (in peer order, so the sums are reproducible).
/// Ghost entries are left as they were.
pub(super) fn add_to_owners(plan: &HaloPlan, comm: &dyn Comm, values: &mut [f64]) {
    let n = plan.n_owned;
    let msgs: Vec<Vec<u64>> = (0..plan.peers.len())
        .map(|k| {
            values[n + plan.recv_offset[k]..n + plan.recv_offset[k + 1]]
                .iter()
                .map(|v| v.to_bits())
                .collect()
        })
        .collect();
    let got = comm.exchange(&plan.peers, &msgs);
    for (k, m) in got.iter().enumerate() {
        assert_eq!(
            m.len(),
            plan.send[k].len(),
            "restriction: rank {} sent {} values for {} unknowns",
            plan.peers[k],
            m.len(),
            plan.send[k].len()
        );
        for (&i, &w) in plan.send[k].iter().zip(m) {
            values[i as usize] += f64::from_bits(w);
        }
    }
}

fn short_message(peer: usize) -> LinalgError {
    LinalgError::Build(format!(
        "prolongator rows from rank {peer}: message too short"
    ))
}

/// Where every rank's unknowns start in the global numbering (rank order),
/// with the total last.
fn offsets(comm: &dyn Comm, n: usize) -> Vec<usize> {
    let counts = comm.all_gather_u64(&[n as u64]);
    let mut off = vec![0usize];
    for c in counts {
        off.push(off.last().copied().unwrap_or(0) + c as usize);
    }
    off
}

/// `all_gather_u64` of messages of different lengths: each is padded to
/// the longest; returns every rank's message, trimmed, in rank order.
fn gather_ragged(comm: &dyn Comm, mut local: Vec<u64>) -> Vec<Vec<u64>> {
    let lens = comm.all_gather_u64(&[local.len() as u64]);
    let width = lens.iter().copied().max().unwrap_or(0) as usize;
    local.resize(width, 0);
    let all = comm.all_gather_u64(&local);
    lens.iter()
        .enumerate()
        .map(|(q, &l)| all[q * width..q * width + l as usize].to_vec())
        .collect()
}

/// Collective: every rank's rows of a level (`a`, columns numbered as
/// `plan`'s halo-extended arrays) as one matrix in the global numbering
/// (rank order), on every rank; with the global start of every rank's
/// unknowns (total last) and the global number of each of this rank's
/// columns.
fn gather_level(
    comm: &dyn Comm,
    a: &CsrMatrix,
    plan: &HaloPlan,
) -> Result<(CsrMatrix, Vec<usize>, Vec<u64>), LinalgError> {
    let n = a.n_rows;
    let offsets = offsets(comm, n);
    let start = offsets[comm.rank()] as u64;
    let own: Vec<u64> = (0..n as u64).map(|i| start + i).collect();
    // Global index of every column: ghosts learn theirs from the owner.
    let global = plan.extend(comm, &own);
    let mut msg = Vec::new();
    for i in 0..n {
        let (c, _) = a.row(i);
        msg.push(c.len() as u64);
        for (j, x) in a.row_entries(i) {
            msg.push(global[j as usize]);
            msg.push(x.to_bits());
        }
    }
    let ng = offsets.last().copied().unwrap_or(0);
    let mut rows: Vec<Vec<(u32, f64)>> = Vec::with_capacity(ng);
    for (q, m) in gather_ragged(comm, msg).iter().enumerate() {
        let mut words = m.iter().copied();
        for _ in offsets[q]..offsets[q + 1] {
            let len = words.next().ok_or_else(|| short_message(q))? as usize;
            let mut row = Vec::with_capacity(len);
            for _ in 0..len {
                let (Some(j), Some(x)) = (words.next(), words.next()) else {
                    return Err(short_message(q));
                };
                if j as usize >= ng {
                    return Err(LinalgError::Build(format!(
                        "coarse column {j} from rank {q} outside 0..{ng}"
                    )));
                }
                row.push((j as u32, f64::from_bits(x)));
            }
            row.sort_by_key(|e| e.0);
            rows.push(row);
        }
    }
    let m = CsrMatrix::from_rows(ng, ng, |i, cols, vals| {
        for &(j, x) in &rows[i] {
            cols.push(j);
            vals.push(x);
        }
    })?;
    Ok((m, offsets, global))
}

/// The coarsest operator of all ranks, factorised on every rank (the same
/// matrix, so the same factors and the same success everywhere).
#[derive(Debug, Clone)]
pub(super) struct GatheredLu {
    lu: DenseLu,
    /// Global start of each rank's unknowns.
    offsets: Vec<usize>,
    rank: usize,
}

impl GatheredLu {
    /// Collective. `a`: this rank's rows of the coarsest operator, columns
    /// numbered as `plan`'s halo-extended arrays. `Ok(None)` when the
    /// gathered matrix does not factorise (on every rank alike).
    pub(super) fn new(
        comm: &dyn Comm,
        a: &CsrMatrix,
        plan: &HaloPlan,
    ) -> Result<Option<Self>, LinalgError> {
        let (m, offsets, _) = gather_level(comm, a, plan)?;
        let lu = DenseLu::new(&m).ok();
        // The same matrix on every rank gives the same outcome; the vote
        // makes the agreement explicit, so no rank can go on alone.
        if comm.any(lu.is_none()) {
            return Ok(None);
        }
        let rank = comm.rank();
        Ok(lu.map(|lu| Self { lu, offsets, rank }))
    }

    /// Collective: x = A⁻¹ b for the owned parts (`x[..b.len()]` written).
    /// One all-gather: the per-rank counts are known from the setup.
    pub(super) fn solve(&self, comm: &dyn Comm, b: &[f64], x: &mut [f64]) {
        let width = self
            .offsets
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0);
        let mut msg: Vec<u64> = b.iter().map(|v| v.to_bits()).collect();
        msg.resize(width, 0);
        let all = comm.all_gather_u64(&msg);
        let mut bg = Vec::with_capacity(self.offsets.last().copied().unwrap_or(0));
        for (q, w) in self.offsets.windows(2).enumerate() {
            bg.extend(
                all[q * width..q * width + w[1] - w[0]]
                    .iter()
                    .map(|&u| f64::from_bits(u)),
            );
        }
        let mut xg = vec![0.0; bg.len()];
        self.lu.solve(&bg, &mut xg);
        let lo = self.offsets[self.rank];
        x[..b.len()].copy_from_slice(&xg[lo..lo + b.len()]);
    }
}

/// The lower levels of a distributed hierarchy held whole on every rank:
/// from a level small enough (see [`REPLICATE_ROWS`]) the operator of all
/// ranks is gathered once at set-up and every rank builds the same serial
/// hierarchy below it. A cycle then reaches it with one all-gather of the
/// restricted residual and needs no communication below, where each
/// distributed level would cost four exchanges per cycle (two halos, the
/// restriction's contributions to other ranks, the prolongation's ghosts)
/// and the coarsest a gather. Every rank repeats the same (small) work.
#[derive(Debug, Clone)]
pub(super) struct Replicated {
    tail: std::sync::Arc<super::AmgPreconditioner>,
    /// Global number of each entry of this rank's halo-extended vectors of
    /// the level (owned, then ghosts).
    global: Vec<u32>,
    /// Every rank's `global`, in rank order.
    all: Vec<Vec<u32>>,
}

/// A level of at most this many rows (over all ranks) below a distributed
/// one is replicated ([`Replicated`]). Every rank then repeats the work
/// of that level and those below it, in proportion to their entries:
/// measured on PPE-like lattices of the efficiency runs' sizes
/// (`examples/sync_points`), from the third level down 1.8 % (2D, 100k
/// rows; third level 1.2k rows) and 1.2 % (3D, 185k; 0.9k) of the finest
/// level's entries, from the second level down 17 % and 15 % (11k and
/// 13k rows): the first is cheap against the six exchanges per cycle it
/// saves (the third level's four, the second's two around it), the second
/// would add about 15 % to each rank's work per 2-rank cycle. The
/// gathered residual is at most this many values.
pub(super) const REPLICATE_ROWS: usize = 8192;

impl Replicated {
    /// Collective: gathers the level `a` (this rank's rows, halo `plan`)
    /// and builds the serial hierarchy of it with `opts` on every rank
    /// (the same matrix, so the same hierarchy and the same fallbacks
    /// everywhere: no vote needed).
    pub(super) fn new(
        comm: &dyn Comm,
        a: &CsrMatrix,
        plan: &HaloPlan,
        opts: &super::AmgOptions,
    ) -> Result<Self, LinalgError> {
        let (m, _, global) = gather_level(comm, a, plan)?;
        let global: Vec<u32> = global.into_iter().map(|g| g as u32).collect();
        let all = gather_ragged(comm, global.iter().map(|&g| g as u64).collect())
            .into_iter()
            .map(|v| v.into_iter().map(|g| g as u32).collect())
            .collect();
        let tail = super::AmgPreconditioner::build_owned(m, opts)?;
        Ok(Self {
            tail: std::sync::Arc::new(tail),
            global,
            all,
        })
    }

    /// Collective (one all-gather): `b` holds this rank's contributions to
    /// the level's right-hand side at its owned and ghost entries (the
    /// restriction of its fine rows, not yet summed over ranks); `x`
    /// receives the solution at the same entries. Contributions are summed
    /// in rank order, so every rank solves the same right-hand side.
    pub(super) fn solve(&self, comm: &dyn Comm, b: &[f64], x: &mut [f64]) {
        assert_eq!(b.len(), self.global.len(), "replicated level: b length");
        let width = self.all.iter().map(Vec::len).max().unwrap_or(0);
        let mut msg: Vec<u64> = b.iter().map(|v| v.to_bits()).collect();
        msg.resize(width, 0);
        let gathered = comm.all_gather_u64(&msg);
        let mut bg = vec![0.0; self.tail.n()];
        for (q, idx) in self.all.iter().enumerate() {
            for (&g, &w) in idx.iter().zip(&gathered[q * width..]) {
                bg[g as usize] += f64::from_bits(w);
            }
        }
        let mut xg = vec![0.0; bg.len()];
        self.tail.apply(&bg, &mut xg);
        for (xi, &g) in x.iter_mut().zip(&self.global) {
            *xi = xg[g as usize];
        }
    }
}
