//! Checks of the parallel layer written against `&dyn Comm`, so the same
//! code runs on thread ranks in the default suite (`tests/parallel_ranks.rs`)
//! and on MPI ranks under `mpirun` (`examples/mpi_checks.rs`). Each returns
//! `Err(what is wrong)` on the rank that found it; callers reduce the
//! outcome over ranks so that every rank agrees on pass/fail.
//!
//! Every rank builds the same global cloud from a seed, so each rank can
//! compute what it *should* hold and compare with what the exchange gave.

#![allow(dead_code)]

use mpsbem::dim::Vector;
use mpsbem::linalg::dist::{dist_bicgstab, local_rows};
use mpsbem::linalg::testmat::{perturbed_lattice, Cloud, Lcg, PpeParams};
use mpsbem::linalg::{
    bicgstab, AmgOptions, AmgPreconditioner, CsrMatrix, Ilu0, Jacobi, KrylovOptions, PpeSolver,
    Preconditioner, PreconditionerKind, SolverOptions,
};
use mpsbem::parallel::{
    balanced_slabs, migrate, Comm, Decomposition, HaloComm, HaloPlan, SerialComm, SlabLayout,
};
use mpsbem::particles::Particles;

pub type Check = Result<String, String>;

/// Fails every rank if any rank failed (so a driver on rank 0 reports a
/// failure found on rank 2), keeping the first rank's own message.
pub fn agree(comm: &dyn Comm, local: Check) -> Check {
    let bad = comm.any(local.is_err());
    match (local, bad) {
        (Ok(m), false) => Ok(m),
        (Ok(_), true) => Err("failed on another rank".into()),
        (Err(e), _) => Err(e),
    }
}

/// The global test cloud: a jittered 2D lattice, spacing 1, in a box
/// wider than tall (so slabs cut along x).
fn cloud(nx: usize, ny: usize) -> Cloud<2> {
    perturbed_lattice([nx, ny], 0.25, 7)
}

fn vec2(p: &[f64; 2]) -> Vector<2> {
    Vector::<2>::new(p[0], p[1])
}

/// Per-particle fields that are functions of the id, so any rank can tell
/// whether a copy carries its owner's values.
fn velocity_of(id: u64) -> Vector<2> {
    Vector::<2>::new((id as f64).sin(), 1.0 / (1.0 + id as f64))
}
fn pressure_of(id: u64) -> f64 {
    (id as f64 * 0.37).cos() * 1e3
}

/// Particles of the global cloud dealt round-robin (rank r holds ids
/// r, r + P, ...): a start where almost every particle is on a wrong rank.
fn dealt(comm: &dyn Comm, c: &Cloud<2>) -> Particles<2> {
    let (r, p) = (comm.rank(), comm.size());
    let ids: Vec<u64> = (r..c.len()).step_by(p).map(|i| i as u64).collect();
    let mut part = Particles::at_rest(ids.iter().map(|&i| vec2(&c.points[i as usize])).collect());
    part.id = ids.clone();
    part.velocity = ids.iter().map(|&i| velocity_of(i)).collect();
    part.pressure = ids.iter().map(|&i| pressure_of(i)).collect();
    part.number_density = ids.iter().map(|&i| i as f64 * 0.5).collect();
    part.free_surface = ids.iter().map(|&i| c.dirichlet[i as usize]).collect();
    part
}

fn domain(c: &Cloud<2>) -> (Vector<2>, Vector<2>) {
    let mut lo = Vector::<2>::repeat(f64::INFINITY);
    let mut hi = Vector::<2>::repeat(f64::NEG_INFINITY);
    for p in &c.points {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// Every id of `0..n` held exactly once over all ranks, every particle in
/// its owner's slab, and its fields still those of its id.
fn ownership_is_exact(
    comm: &dyn Comm,
    layout: &SlabLayout,
    part: &Particles<2>,
    c: &Cloud<2>,
    pos: impl Fn(u64) -> Vector<2>,
) -> Result<(), String> {
    let n = c.len();
    let total = comm.sum_usize(part.len());
    if total != n {
        return Err(format!("{total} particles over all ranks, expected {n}"));
    }
    let mut seen = vec![0.0; n];
    for &id in &part.id {
        seen[id as usize] += 1.0;
    }
    comm.sum_f64_slice(&mut seen);
    if let Some(id) = seen.iter().position(|&s| s != 1.0) {
        return Err(format!("id {id} held {} times over all ranks", seen[id]));
    }
    for i in 0..part.len() {
        let id = part.id[i];
        if layout.owner_of(&part.position[i]) != comm.rank() {
            return Err(format!(
                "id {id} at {:?} is not in rank {}'s slab",
                part.position[i],
                comm.rank()
            ));
        }
        let ok = part.position[i] == pos(id)
            && part.velocity[i] == velocity_of(id)
            && part.pressure[i] == pressure_of(id)
            && part.number_density[i] == id as f64 * 0.5
            && part.free_surface[i] == c.dirichlet[id as usize];
        if !ok {
            return Err(format!("id {id}: fields changed in migration"));
        }
    }
    Ok(())
}

/// Migration from a round-robin deal, then after every particle moved by
/// up to 0.8 spacings, then after a re-cut of the slabs (particles travel
/// past the adjacent slabs): no id lost or duplicated, fields intact.
pub fn migration_keeps_every_id(comm: &dyn Comm) -> Check {
    let c = cloud(48, 12);
    let (lo, hi) = domain(&c);
    let mut part = dealt(comm, &c);
    let layout = balanced_slabs(comm, &part.position, None, (&lo, &hi), 4 * 48);
    let first = migrate(comm, &layout, &mut part);
    let at = |id: u64| vec2(&c.points[id as usize]);
    ownership_is_exact(comm, &layout, &part, &c, at).map_err(|e| format!("after the deal: {e}"))?;

    // One "step": each particle moves by a deterministic pseudo-random
    // amount of up to 0.8 spacings, the same on every rank.
    let shift = |id: u64| {
        let mut g = Lcg::new(1000 + id);
        Vector::<2>::new(0.8 * g.symmetric(), 0.8 * g.symmetric())
    };
    for i in 0..part.len() {
        part.position[i] += shift(part.id[i]);
    }
    let step = migrate(comm, &layout, &mut part);
    let moved = |id: u64| at(id) + shift(id);
    ownership_is_exact(comm, &layout, &part, &c, moved)
        .map_err(|e| format!("after a step: {e}"))?;

    // Re-cut with a far heavier right end: slabs shift by many spacings.
    let w: Vec<f64> = part
        .position
        .iter()
        .map(|p| 1.0 + (p[0] / 8.0).powi(3))
        .collect();
    let recut = balanced_slabs(comm, &part.position, Some(&w), (&lo, &hi), 4 * 48);
    let after = migrate(comm, &recut, &mut part);
    ownership_is_exact(comm, &recut, &part, &c, moved)
        .map_err(|e| format!("after a re-cut: {e}"))?;
    let sent = comm.sum_usize(first.sent + step.sent + after.sent);
    if comm.size() > 1 && sent == 0 {
        return Err("nothing migrated on more than one rank: the check tested nothing".into());
    }
    Ok(format!(
        "{} particles on {} ranks, {sent} migrations (re-cut all-to-all: {})",
        c.len(),
        comm.size(),
        after.all_to_all
    ))
}

/// Halo of width h after migration: ghosts carry exactly their owners'
/// positions and fields, none is owned here or duplicated, and every
/// particle of another rank within h (in space) of an owned particle is
/// among the ghosts.
pub fn halo_ghosts_match_owners(comm: &dyn Comm) -> Check {
    let h = 2.1;
    let c = cloud(40, 10);
    let (lo, hi) = domain(&c);
    let mut part = dealt(comm, &c);
    let layout = balanced_slabs(comm, &part.position, None, (&lo, &hi), 160);
    migrate(comm, &layout, &mut part);
    let plan = HaloPlan::for_layout(comm, &layout, &part.position, h);
    let ids = plan.extend(comm, &part.id);
    let pos = plan.extend(comm, &part.position);
    let vel = plan.extend(comm, &part.velocity);
    let prs = plan.extend(comm, &part.pressure);
    let fs = plan.extend(comm, &part.free_surface);
    let n = plan.n_owned;
    let mut seen = std::collections::HashSet::new();
    for k in 0..plan.n_total() {
        let id = ids[k];
        if !seen.insert(id) {
            return Err(format!("id {id} appears twice among owned + ghosts"));
        }
        if k < n {
            continue;
        }
        let ok = pos[k] == vec2(&c.points[id as usize])
            && vel[k] == velocity_of(id)
            && prs[k] == pressure_of(id)
            && fs[k] == c.dirichlet[id as usize];
        if !ok {
            return Err(format!("ghost {id} differs from its owner's values"));
        }
    }
    // Completeness against the global cloud.
    let mut needed = 0;
    for (j, q) in c.points.iter().enumerate() {
        let q = vec2(q);
        if layout.owner_of(&q) == comm.rank() {
            continue;
        }
        if part.position.iter().any(|p| (p - q).norm() <= h) {
            needed += 1;
            if !seen.contains(&(j as u64)) {
                return Err(format!(
                    "particle {j} is within {h} of an owned particle but not a ghost"
                ));
            }
        }
    }
    // A second exchange after the owners change a field refreshes ghosts.
    let mut p2 = prs.clone();
    for v in &mut p2[..n] {
        *v = -*v;
    }
    plan.exchange(comm, &mut p2);
    if let Some(k) = (n..plan.n_total()).find(|&k| p2[k] != -pressure_of(ids[k])) {
        return Err(format!(
            "ghost {} not refreshed by the second exchange",
            ids[k]
        ));
    }
    let ghosts = comm.sum_usize(plan.n_ghost());
    let needed = comm.sum_usize(needed);
    if comm.size() > 1 && needed == 0 {
        return Err("no particle needed a ghost: the check tested nothing".into());
    }
    Ok(format!(
        "{ghosts} ghosts over all ranks ({needed} strictly needed within {h})"
    ))
}

/// What a distributed solve produced, gathered into global order.
pub struct DistSolve {
    pub x: Vec<f64>,
    pub iterations: usize,
    pub serial_iterations: usize,
    pub max_diff: f64,
    pub bound: f64,
}

/// `||A⁻¹||_∞` of a small matrix: A X = I solved with faer's sparse LU
/// (one factorisation, n right-hand sides), times 1.01 for the rounding
/// of X itself (relative error ≈ cond · ε ≪ 1 %). Cached per matrix size
/// and process: every rank of a check uses the same global matrix.
fn inverse_inf_norm(a: &CsrMatrix) -> f64 {
    use faer::linalg::solvers::Solve;
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<(usize, usize), f64>>> = OnceLock::new();
    let key = (a.n_rows, a.nnz());
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(&v) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return v;
    }
    let n = a.n_rows;
    let mut trip = Vec::with_capacity(a.nnz());
    for i in 0..n {
        for (j, x) in a.row_entries(i) {
            trip.push(faer::sparse::Triplet::new(i, j as usize, x));
        }
    }
    let m = faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .expect("valid pattern");
    let lu = m.sp_lu().expect("test matrix is regular");
    let mut x = faer::Mat::<f64>::identity(n, n);
    lu.solve_in_place(x.as_mut());
    let norm = (0..n)
        .map(|i| (0..n).map(|j| x[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let v = 1.01 * norm;
    cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, v);
    v
}

/// r = b − A x and the rounding bound of that computation per entry,
/// γ Σ_j |a_ij x_j| with γ = (row length + 1) ε.
fn residual_with_rounding(a: &CsrMatrix, b: &[f64], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut r = vec![0.0; a.n_rows];
    a.residual(b, x, &mut r);
    let round = (0..a.n_rows)
        .map(|i| {
            let (c, v) = a.row(i);
            let s: f64 = c
                .iter()
                .zip(v)
                .map(|(&j, &aij)| (f64::from(aij) * x[j as usize]).abs())
                .sum();
            (c.len() + 1) as f64 * f64::EPSILON * (s + b[i].abs())
        })
        .collect();
    (r, round)
}

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}
fn two(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Which preconditioner a distributed solve uses: a local one (block
/// Jacobi, block ILU(0)) or the distributed AMG hierarchy of the PPE
/// solver (coupled across ranks, coarsest level solved globally).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LocalPc {
    Jacobi,
    Ilu0,
    Amg,
}

/// `comm` is bound to the halo of `a` (or serial): AMG's setup is
/// collective.
fn make_pc(a: &CsrMatrix, kind: LocalPc, comm: &dyn Comm) -> Box<dyn Preconditioner> {
    match kind {
        LocalPc::Jacobi => Box::new(Jacobi::new(a).expect("PPE diagonal is positive")),
        LocalPc::Ilu0 => Box::new(Ilu0::new(a).expect("PPE pivots are positive")),
        LocalPc::Amg => Box::new(
            AmgPreconditioner::build_in(a, &AmgOptions::default(), comm)
                .expect("AMG setup of a PPE matrix"),
        ),
    }
}

/// One rank's share of a global system: rows of the particles in its slab
/// (slabs balanced by count along the longest axis), halo one kernel
/// radius wide, columns renumbered owned-then-ghosts.
pub struct Share {
    pub owned: Vec<usize>,
    pub plan: HaloPlan,
    pub a: CsrMatrix,
    pub b: Vec<f64>,
}

pub fn distribute<const D: usize>(
    comm: &dyn Comm,
    c: &Cloud<D>,
    a: &CsrMatrix,
    b: &[f64],
    re: f64,
) -> Result<Share, String> {
    let v = |p: &[f64; D]| Vector::<D>::from_fn(|k, _| p[k]);
    let mut lo = Vector::<D>::repeat(f64::INFINITY);
    let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
    for p in &c.points {
        lo = lo.inf(&v(p));
        hi = hi.sup(&v(p));
    }
    let mine: Vec<Vector<D>> = c
        .points
        .iter()
        .skip(comm.rank())
        .step_by(comm.size())
        .map(v)
        .collect();
    let bins = 4 * (hi - lo).max().ceil() as usize + 1;
    let layout = balanced_slabs(comm, &mine, None, (&lo, &hi), bins);
    let owned: Vec<usize> = (0..c.len())
        .filter(|&i| layout.owner_of(&v(&c.points[i])) == comm.rank())
        .collect();
    let owned_pos: Vec<Vector<D>> = owned.iter().map(|&i| v(&c.points[i])).collect();
    let plan = HaloPlan::for_layout(comm, &layout, &owned_pos, re);
    let owned_ids: Vec<u64> = owned.iter().map(|&i| i as u64).collect();
    let local_ids: Vec<usize> = plan
        .extend(comm, &owned_ids)
        .into_iter()
        .map(|g| g as usize)
        .collect();
    let a_loc =
        local_rows(a, &local_ids, owned.len()).map_err(|e| format!("rank {}: {e}", comm.rank()))?;
    let b_loc = owned.iter().map(|&i| b[i]).collect();
    Ok(Share {
        owned,
        plan,
        a: a_loc,
        b: b_loc,
    })
}

/// The 2D PPE-like test matrix (mirror-wall rows included, so
/// non-symmetric) on a `nx × ny` lattice, rows owned by slab, solved by the
/// distributed BiCGSTAB with a local preconditioner; compared with the
/// serial solve of the same system with the same preconditioner type.
///
/// Bound: both solutions satisfy their stopping test ‖b − A x‖₂ ≤ tol ‖b‖₂,
/// and x_p − x_s = A⁻¹ (r_s − r_p) exactly, so
/// ‖x_p − x_s‖∞ ≤ ‖A⁻¹‖∞ (‖r_p‖∞ + ‖r_s‖∞ + rounding of the two residuals).
/// Checked with the residuals recomputed here on the global matrix, which
/// also checks that the gathered x_p meets the serial stopping test.
pub fn dist_bicgstab_matches_serial(
    comm: &dyn Comm,
    nx: usize,
    ny: usize,
    kind: LocalPc,
) -> Result<DistSolve, String> {
    let tol = 1e-8;
    let opts = KrylovOptions {
        rel_tol: tol,
        max_iter: 2000,
    };
    let c = cloud(nx, ny);
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    let b = c.rhs(3);
    let n = a.n_rows;

    let d = distribute(comm, &c, &a, &b, prm.re)?;
    let (owned, plan, a_loc, b_loc) = (d.owned, d.plan, d.a, d.b);
    let mut x_loc = vec![0.0; owned.len()];
    let pc = make_pc(&a_loc, kind, &HaloComm::new(comm, &plan));
    let st = dist_bicgstab(&a_loc, &plan, &b_loc, &mut x_loc, pc.as_ref(), &opts, comm);
    if !st.converged {
        return Err(format!("distributed solve did not converge: {st:?}"));
    }
    let its = st.iterations as f64;
    if comm.max_f64(its) != its || comm.min_f64(its) != its {
        return Err("ranks disagree on the iteration count".into());
    }

    // Gather x into global order (one contribution per entry: exact).
    let mut x = vec![0.0; n];
    for (k, &i) in owned.iter().enumerate() {
        x[i] = x_loc[k];
    }
    comm.sum_f64_slice(&mut x);

    let mut xs = vec![0.0; n];
    let pcs = make_pc(&a, kind, &SerialComm);
    let ss = bicgstab(&a, &b, &mut xs, pcs.as_ref(), &opts, &SerialComm);
    if !ss.converged {
        return Err(format!("serial solve did not converge: {ss:?}"));
    }
    let (rp, ep) = residual_with_rounding(&a, &b, &x);
    let (rs, es) = residual_with_rounding(&a, &b, &xs);
    let bn = two(&b);
    if two(&rp) > tol * bn + two(&ep) {
        return Err(format!(
            "gathered solution misses the stopping test: {:.3e} > {:.3e}",
            two(&rp) / bn,
            tol
        ));
    }
    let bound = inverse_inf_norm(&a) * (inf(&rp) + inf(&rs) + inf(&ep) + inf(&es));
    let diff: Vec<f64> = x.iter().zip(&xs).map(|(p, s)| p - s).collect();
    let max_diff = inf(&diff);
    if max_diff > bound {
        return Err(format!(
            "|x_dist - x_serial|_inf = {max_diff:.3e} exceeds the bound {bound:.3e}"
        ));
    }
    Ok(DistSolve {
        x,
        iterations: st.iterations,
        serial_iterations: ss.iterations,
        max_diff,
        bound,
    })
}

/// A distributed AMG solve of [`amg_iterations`]: its iteration count and
/// the solution gathered into global order (on every rank).
pub struct AmgSolve {
    pub iterations: usize,
    pub x: Vec<f64>,
}

/// Tolerance of [`amg_iterations`]' solves (the solver's default).
pub const AMG_TOL: f64 = 1e-6;

/// BiCGSTAB iterations to 1e-6 (the solver's default) on the PPE-like
/// matrix of `c`, its rows dealt to the ranks of `comm` by slab, with the
/// distributed AMG hierarchy (`block`: false) or block-Jacobi AMG (each
/// rank's hierarchy on its owned block, `block`: true). Every rank returns
/// the same count, and the gathered solution, which must meet the stopping
/// test on the global matrix (checked here).
pub fn amg_iterations<const D: usize>(
    comm: &dyn Comm,
    c: &Cloud<D>,
    block: bool,
) -> Result<AmgSolve, String> {
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    let b = c.rhs(3);
    let s = distribute(comm, c, &a, &b, prm.re)?;
    let halo = HaloComm::new(comm, &s.plan);
    let opts = AmgOptions::default();
    let pc = if block {
        AmgPreconditioner::build(&s.a, &opts)
    } else {
        AmgPreconditioner::build_in(&s.a, &opts, &halo)
    }
    .map_err(|e| format!("AMG setup: {e}"))?;
    let mut x = vec![0.0; s.b.len()];
    let k = KrylovOptions {
        rel_tol: AMG_TOL,
        max_iter: 1000,
    };
    let st = dist_bicgstab(&s.a, &s.plan, &s.b, &mut x, &pc, &k, comm);
    if !st.converged {
        return Err(format!("did not converge: {st:?}"));
    }
    // One contribution per entry: the gather is exact.
    let mut xg = vec![0.0; a.n_rows];
    for (k, &i) in s.owned.iter().enumerate() {
        xg[i] = x[k];
    }
    comm.sum_f64_slice(&mut xg);
    let (r, round) = residual_with_rounding(&a, &b, &xg);
    if two(&r) > AMG_TOL * two(&b) + two(&round) {
        return Err(format!(
            "gathered solution misses the stopping test: {:.3e} > {AMG_TOL:.0e}",
            two(&r) / two(&b)
        ));
    }
    Ok(AmgSolve {
        iterations: st.iterations,
        x: xg,
    })
}

/// ||A (x − y)||₂ / ||b||₂ for the PPE-like matrix of `c`: two solutions
/// that each meet ||b − A x|| <= tol ||b|| are at most 2 tol apart in this
/// measure (triangle inequality), whatever the preconditioner.
pub fn residual_distance<const D: usize>(c: &Cloud<D>, x: &[f64], y: &[f64]) -> f64 {
    let a = c.ppe_matrix(&PpeParams::default()).expect("assembly");
    let b = c.rhs(3);
    let d: Vec<f64> = x.iter().zip(y).map(|(p, q)| p - q).collect();
    let mut ad = vec![0.0; d.len()];
    a.matvec(&d, &mut ad);
    two(&ad) / two(&b)
}

/// A coarsest operator that cannot be factorised (a 200-unknown system,
/// small enough to be the coarsest level itself, with one row emptied, so
/// elimination meets an exact zero pivot): every rank must take the same
/// fallback (smoothing, which keeps the matrix) as one rank does, and the
/// intact system must be factorised on every rank. A rank that decided
/// alone would leave the others waiting in a collective.
pub fn coarse_lu_failure_agrees(comm: &dyn Comm) -> Check {
    let c = cloud(20, 10);
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    let emptied = CsrMatrix::from_rows(a.n_rows, a.n_cols, |i, cols, vals| {
        if i != 37 {
            for (j, x) in a.row_entries(i) {
                cols.push(j);
                vals.push(x);
            }
        }
    })
    .map_err(|e| format!("{e}"))?;
    let b = c.rhs(3);
    for (m, want_lu) in [(&a, true), (&emptied, false)] {
        let s = distribute(comm, &c, m, &b, prm.re)?;
        let halo = HaloComm::new(comm, &s.plan);
        let h = AmgPreconditioner::build_in(&s.a, &AmgOptions::default(), &halo)
            .map_err(|e| format!("setup: {e}"))?;
        if h.level_info().len() != 1 {
            return Err(format!("{} levels for 200 unknowns", h.level_info().len()));
        }
        // Only the LU drops the matrix; the smoothing fallback keeps it.
        let lu = h.fine_matrix().is_none();
        let (some_lu, some_smooth) = (comm.any(lu), comm.any(!lu));
        if some_lu && some_smooth {
            return Err("ranks took different coarse solvers".into());
        }
        if lu != want_lu {
            return Err(format!("coarse LU used: {lu}, expected {want_lu}"));
        }
    }
    Ok("intact coarse level factorised, singular one smoothed, on every rank".into())
}

/// A preconditioner setup that fails on one rank only (a row without its
/// diagonal, so block Jacobi cannot be built there) must fail the PPE
/// solve on every rank, each returning an error rather than one rank
/// stopping while the others wait in the Krylov solve's reductions.
pub fn setup_failure_agrees(comm: &dyn Comm) -> Check {
    let c = cloud(30, 10);
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    // The last point is in the last rank's slab.
    let bad = a.n_rows - 1;
    let broken = CsrMatrix::from_rows(a.n_rows, a.n_cols, |i, cols, vals| {
        for (j, x) in a.row_entries(i) {
            if !(i == bad && j as usize == bad) {
                cols.push(j);
                vals.push(x);
            }
        }
    })
    .map_err(|e| format!("{e}"))?;
    let b = c.rhs(3);
    let s = distribute(comm, &c, &broken, &b, prm.re)?;
    let halo = HaloComm::new(comm, &s.plan);
    let opts = SolverOptions {
        preconditioner: PreconditionerKind::Jacobi,
        ..SolverOptions::default()
    };
    let mut x = vec![0.0; s.b.len()];
    let r = PpeSolver::new(opts).solve(&s.a, &s.b, &mut x, &halo);
    // Reduced on every rank before deciding (a short-circuit would skip the
    // collective on some ranks only).
    let all_failed = !comm.any(r.is_ok());
    if !all_failed {
        return Err(format!(
            "setup failure not shared by every rank: here {r:?}"
        ));
    }
    Ok("a zero diagonal on one rank fails the solve on every rank".into())
}

/// A distributed hierarchy refreshed with the matrix it was built for
/// keeps its aggregates, so it must be the same hierarchy: the solve with
/// it repeats the solve with the fresh one bit for bit.
pub fn refresh_repeats_build(comm: &dyn Comm) -> Check {
    let c = cloud(60, 20);
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    let b = c.rhs(3);
    let s = distribute(comm, &c, &a, &b, prm.re)?;
    let halo = HaloComm::new(comm, &s.plan);
    let opts = AmgOptions::default();
    let fresh = AmgPreconditioner::build_in(&s.a, &opts, &halo).map_err(|e| format!("{e}"))?;
    let mut kept = AmgPreconditioner::build_in(&s.a, &opts, &halo).map_err(|e| format!("{e}"))?;
    kept.refresh_in(&s.a, &halo)
        .map_err(|e| format!("refresh: {e}"))?;
    let k = KrylovOptions {
        rel_tol: 1e-8,
        max_iter: 200,
    };
    let mut x1 = vec![0.0; s.b.len()];
    let mut x2 = vec![0.0; s.b.len()];
    let s1 = dist_bicgstab(&s.a, &s.plan, &s.b, &mut x1, &fresh, &k, comm);
    let s2 = dist_bicgstab(&s.a, &s.plan, &s.b, &mut x2, &kept, &k, comm);
    if !s1.converged || s1 != s2 || x1 != x2 {
        return Err(format!(
            "fresh {s1:?} vs refreshed {s2:?}, solutions equal: {}",
            x1 == x2
        ));
    }
    Ok(format!("{} iterations with either", s1.iterations))
}

/// Synchronisation points of the distributed PPE solve, counted on this
/// rank: per BiCGSTAB iteration (the difference of two solves capped at
/// different iteration counts, so the set-up and the final residual
/// cancel) and per V-cycle of the AMG preconditioner. Exact counts, the
/// same on every run.
pub struct SyncPerIteration {
    pub iteration: mpsbem::parallel::SyncCounts,
    pub cycle: mpsbem::parallel::SyncCounts,
    pub levels: usize,
}

pub fn sync_points<const D: usize>(
    comm: &dyn Comm,
    c: &Cloud<D>,
) -> Result<SyncPerIteration, String> {
    use mpsbem::parallel::TimedComm;
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).map_err(|e| format!("assembly: {e}"))?;
    let b = c.rhs(3);
    let s = distribute(comm, c, &a, &b, prm.re)?;
    let pc =
        AmgPreconditioner::build_in(&s.a, &AmgOptions::default(), &HaloComm::new(comm, &s.plan))
            .map_err(|e| format!("AMG setup: {e}"))?;
    let timed = TimedComm::new(comm);
    let counted = |k: usize| -> Result<mpsbem::parallel::SyncCounts, String> {
        let before = timed.sync_counts();
        let mut x = vec![0.0; s.b.len()];
        // A tolerance no solve meets: every capped solve runs all k
        // iterations.
        let opts = KrylovOptions {
            rel_tol: 1e-300,
            max_iter: k,
        };
        let st = dist_bicgstab(&s.a, &s.plan, &s.b, &mut x, &pc, &opts, &timed);
        if st.iterations != k {
            return Err(format!("capped at {k}, ran {st:?}"));
        }
        Ok(timed.sync_counts() - before)
    };
    let (c2, c4) = (counted(2)?, counted(4)?);
    let d = c4 - c2;
    let iteration = mpsbem::parallel::SyncCounts {
        gathers: d.gathers / 2,
        exchanges: d.exchanges / 2,
    };
    if iteration.gathers * 2 != d.gathers || iteration.exchanges * 2 != d.exchanges {
        return Err(format!("iterations 3 and 4 differ in their counts: {d:?}"));
    }
    let before = timed.sync_counts();
    let mut z = vec![0.0; s.b.len()];
    pc.apply_in(&s.b, &mut z, &HaloComm::new(&timed, &s.plan));
    let cycle = timed.sync_counts() - before;
    Ok(SyncPerIteration {
        iteration,
        cycle,
        levels: pc.level_info().len(),
    })
}
