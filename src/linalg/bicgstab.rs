//! Right-preconditioned BiCGSTAB (van der Vorst 1992) for the non-symmetric
//! PPE matrix.
//!
//! Why BiCGSTAB: mirror-particle wall terms make the matrix non-symmetric, so
//! CG is not safe; BiCGSTAB needs short recurrences (no restart memory like
//! GMRES) and two matvecs per iteration. Right preconditioning keeps the
//! monitored residual the true, unpreconditioned `b - A x`, so the stopping
//! test means the same thing for every preconditioner.
//!
//! Every global sum goes through [`reduce`](super::reduce) (deterministic for
//! any thread count) and [`Comm`]; every vector is halo-exchanged before it is
//! multiplied by `A`.

use super::csr::CsrMatrix;
use super::precond::Preconditioner;
use super::reduce::{map_reduce, norm2, par_update, par_update_reduce};
use crate::parallel::Comm;

/// Stopping criteria for a Krylov solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovOptions {
    /// Stop when ||b - A x|| <= rel_tol ||b||.
    pub rel_tol: f64,
    /// Maximum number of (full) iterations; each costs two matvecs and two
    /// preconditioner applications.
    pub max_iter: usize,
}

impl Default for KrylovOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            max_iter: 1000,
        }
    }
}

/// What a solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStats {
    /// Iterations taken (0 if the start vector already satisfied the test).
    pub iterations: usize,
    /// ||b - A x|| / ||b|| of the returned x (the true residual, recomputed at
    /// the end; 0 when b = 0).
    pub relative_residual: f64,
    /// Whether the tolerance was met.
    pub converged: bool,
    /// Whether the iteration broke down (a zero or non-finite inner product
    /// that a restart did not cure). `x` then holds the last finite iterate.
    pub breakdown: bool,
}

/// Restarts allowed after a breakdown or after the recursive residual drifted
/// from the true one. A few suffice: a restart with a fresh shadow vector
/// cures the rare exact breakdown; repeated ones mean the problem is bad.
const MAX_RESTARTS: usize = 3;

/// |rho| below this fraction of ||r0^|| ||r|| counts as a breakdown: the two
/// vectors are numerically orthogonal and the next step would divide by noise.
const BREAKDOWN_RATIO: f64 = 1e-30;

/// Solves A x = b. `x` is the warm start on entry and the solution on exit
/// (length `a.n_rows`); `b` has length `a.n_rows`.
///
/// b = 0 returns x = 0 in 0 iterations; a warm start that already meets the
/// tolerance returns it unchanged in 0 iterations.
pub fn bicgstab(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    pc: &dyn Preconditioner,
    opts: &KrylovOptions,
    comm: &dyn Comm,
) -> SolveStats {
    let n = a.n_rows;
    assert_eq!(b.len(), n, "bicgstab: b has wrong length");
    assert_eq!(x.len(), n, "bicgstab: x has wrong length");
    let mut stats = SolveStats {
        iterations: 0,
        relative_residual: 0.0,
        converged: true,
        breakdown: false,
    };
    let bnorm = norm2(b, comm);
    if bnorm == 0.0 {
        x.fill(0.0);
        return stats;
    }
    if !bnorm.is_finite() {
        stats.relative_residual = f64::INFINITY;
        stats.converged = false;
        stats.breakdown = true;
        return stats;
    }
    let tol = opts.rel_tol * bnorm;
    let m = a.n_cols;
    // Six vectors of the textbook's nine: s overwrites r (r is rebuilt from
    // s), ŝ overwrites p̂ (x takes its α p̂ part as soon as α is known), and
    // the residual reads x itself on one rank without halo columns (`xh` is
    // then empty; with several ranks even a rank without ghosts must take
    // part in every exchange). The PPE vectors are a noticeable part of a
    // step's memory.
    let serial = m == n && comm.size() == 1;
    let mut xh = vec![0.0; if serial { 0 } else { m }];
    let mut z = vec![0.0; m];
    let (mut r, mut r0, mut p, mut v, mut t) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );

    // On several ranks every global sum is a synchronisation point, so the
    // iteration takes two instead of four (see `Sums::Fused`). One rank
    // keeps the sums of the vectors themselves: there they cost nothing,
    // and the serial results stay those of the textbook recurrences.
    let sums = if comm.size() > 1 {
        Sums::Fused
    } else {
        Sums::Direct
    };
    let mut rnorm = true_residual(a, b, x, &mut xh, &mut r, comm);
    // ||r||², carried for the fused recurrences.
    let mut rr = rnorm * rnorm;
    let mut restarts = 0;
    'restart: loop {
        if rnorm <= tol {
            break 'restart;
        }
        if !rnorm.is_finite() || stats.iterations >= opts.max_iter {
            stats.converged = false;
            stats.breakdown |= !rnorm.is_finite();
            break 'restart;
        }
        r0.copy_from_slice(&r);
        let r0norm = rnorm;
        let mut rho = rnorm * rnorm; // (r0, r) with r0 = r
        let (mut alpha, mut omega) = (1.0, 1.0);
        let mut first = true;
        let mut rho_prev = rho;
        while stats.iterations < opts.max_iter {
            if rho.abs() <= BREAKDOWN_RATIO * r0norm * rnorm || !rho.is_finite() {
                break; // breakdown: restart below
            }
            stats.iterations += 1;
            if first {
                p.copy_from_slice(&r);
                first = false;
            } else {
                let beta = (rho / rho_prev) * (alpha / omega);
                par_update(&mut p, |i, pi| *pi = r[i] + beta * (*pi - omega * v[i]));
            }
            rho_prev = rho;
            // z = p̂ = M⁻¹ p
            pc.apply_in(&p, &mut z[..n], comm);
            comm.exchange_halo(&mut z, n);
            a.matvec(&z, &mut v);
            let (r0v, rv_vv) = match sums {
                Sums::Direct => (super::reduce::dot(&r0, &v, comm), None),
                Sums::Fused => {
                    let [r0v, rv, vv] = map_reduce::<3, _>(n, comm, |rg, acc| {
                        for i in rg {
                            acc[0] += r0[i] * v[i];
                            acc[1] += r[i] * v[i];
                            acc[2] += v[i] * v[i];
                        }
                    });
                    (r0v, Some((rv, vv)))
                }
            };
            if r0v == 0.0 || !r0v.is_finite() {
                break;
            }
            alpha = rho / r0v;
            // r becomes s = r − α v.
            let ss = match rv_vv {
                None => par_update_reduce::<1, _>(&mut r, comm, |i, si, acc| {
                    *si -= alpha * v[i];
                    acc[0] += *si * *si;
                })[0],
                Some((rv, vv)) => {
                    par_update(&mut r, |i, si| *si -= alpha * v[i]);
                    expanded_norm2(rr, alpha, rv, vv)
                }
            };
            if !ss.is_finite() {
                break;
            }
            par_update(x, |i, xi| *xi += alpha * z[i]);
            if ss.sqrt() <= tol {
                rnorm = true_residual(a, b, x, &mut xh, &mut r, comm);
                if rnorm <= tol {
                    break 'restart;
                }
                // Recursive residual drifted from the true one: restart.
                break;
            }
            // z = ŝ = M⁻¹ s
            pc.apply_in(&r, &mut z[..n], comm);
            comm.exchange_halo(&mut z, n);
            a.matvec(&z, &mut t);
            let rho_next;
            match sums {
                Sums::Direct => {
                    let [ts, tt] = map_reduce::<2, _>(n, comm, |rg, acc| {
                        for i in rg {
                            acc[0] += t[i] * r[i];
                            acc[1] += t[i] * t[i];
                        }
                    });
                    omega = ts / tt;
                    if omega == 0.0 || !omega.is_finite() {
                        break;
                    }
                    par_update(x, |i, xi| *xi += omega * z[i]);
                    let [rr_next, rho_n] = par_update_reduce::<2, _>(&mut r, comm, |i, ri, acc| {
                        *ri -= omega * t[i];
                        acc[0] += *ri * *ri;
                        acc[1] += r0[i] * *ri;
                    });
                    rr = rr_next;
                    rho_next = rho_n;
                }
                Sums::Fused => {
                    let [ts, tt, ss, r0s, r0t] = map_reduce::<5, _>(n, comm, |rg, acc| {
                        for i in rg {
                            acc[0] += t[i] * r[i];
                            acc[1] += t[i] * t[i];
                            acc[2] += r[i] * r[i];
                            acc[3] += r0[i] * r[i];
                            acc[4] += r0[i] * t[i];
                        }
                    });
                    omega = ts / tt;
                    if omega == 0.0 || !omega.is_finite() {
                        break;
                    }
                    par_update(x, |i, xi| *xi += omega * z[i]);
                    par_update(&mut r, |i, ri| *ri -= omega * t[i]);
                    // ||s − ω t||² and (r0, s − ω t) from the sums of s
                    // and t taken before the update.
                    rr = expanded_norm2(ss, omega, ts, tt);
                    rho_next = r0s - omega * r0t;
                }
            }
            rnorm = rr.sqrt();
            rho = rho_next;
            if rnorm <= tol {
                rnorm = true_residual(a, b, x, &mut xh, &mut r, comm);
                if rnorm <= tol {
                    break 'restart;
                }
                break;
            }
            if !rnorm.is_finite() {
                break;
            }
        }
        // Breakdown, drift or iteration limit: recompute the true residual
        // from the last finite x and decide whether to start over.
        rnorm = true_residual(a, b, x, &mut xh, &mut r, comm);
        rr = rnorm * rnorm;
        if rnorm <= tol || stats.iterations >= opts.max_iter {
            continue 'restart;
        }
        restarts += 1;
        if restarts > MAX_RESTARTS {
            stats.converged = false;
            stats.breakdown = true;
            break 'restart;
        }
    }
    stats.relative_residual = rnorm / bnorm;
    stats.converged = stats.converged && rnorm <= tol;
    stats
}

/// How the iteration takes its global sums.
#[derive(Clone, Copy)]
enum Sums {
    /// Four per iteration, each of the vectors it needs: (r0, v); ||s||²
    /// as s is formed; (t, s) with ||t||²; ||r||² with (r0, r) as the new
    /// r is formed.
    Direct,
    /// Two per iteration: (r0, v) with (r, v) and ||v||², before s exists;
    /// then (t, s), ||t||², ||s||², (r0, s) and (r0, t), before the new r
    /// exists. The norms of s = r − α v and r − ω t and the next ρ follow
    /// by expanding the products (the same numbers in exact arithmetic).
    /// ||s|| only decides the half-step convergence test, which the true
    /// residual confirms before the solve stops.
    Fused,
}

/// ||a − c b||² from ||a||², (a, b) and ||b||², never negative (the
/// expansion cancels as the residual falls; a rounding below zero means
/// the norm is at rounding level). NaN stays NaN, for the breakdown tests.
fn expanded_norm2(aa: f64, c: f64, ab: f64, bb: f64) -> f64 {
    let e = aa - 2.0 * c * ab + c * c * bb;
    if e < 0.0 {
        0.0
    } else {
        e
    }
}

/// r = b - A x (x copied into the halo-sized buffer `xh` first, unless `xh`
/// is empty: one rank, no halo columns); returns ||r||.
fn true_residual(
    a: &CsrMatrix,
    b: &[f64],
    x: &[f64],
    xh: &mut [f64],
    r: &mut [f64],
    comm: &dyn Comm,
) -> f64 {
    let n = x.len();
    if xh.is_empty() {
        a.residual(b, x, r);
    } else {
        xh[..n].copy_from_slice(x);
        comm.exchange_halo(xh, n);
        a.residual(b, xh, r);
    }
    norm2(r, comm)
}
