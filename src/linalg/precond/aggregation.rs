//! Setup kernels of smoothed aggregation: strength of connection, greedy
//! aggregation, and the smoothed prolongator.
//!
//! Everything here is deterministic: aggregation is one sequential sweep in
//! index order (cheap next to the Galerkin products), the prolongator is
//! built row by row in parallel with each row independent.

use rayon::prelude::*;

use crate::linalg::csr::CsrMatrix;
use crate::linalg::reduce::local_dot;
use crate::linalg::LinalgError;

/// Marks a point that belongs to no aggregate (isolated: Dirichlet rows, or
/// rows with only weak couplings). Its tentative prolongator row is zero, so
/// the coarse levels never see it; the smoother handles it.
pub const UNAGGREGATED: u32 = u32::MAX;

/// Strength of connection, one flag per stored entry of `a` (aligned with
/// `a.col_idx`): entry (i, j) is strong when j != i and
/// |a_ij| >= θ sqrt(|a_ii a_jj|), the classical symmetric SA measure (its
/// symmetric scaling gives near-symmetric PPE rows a near-symmetric graph).
/// Computed once per level, rows in parallel; aggregation and prolongator
/// smoothing both read it.
pub fn strength(a: &CsrMatrix, theta: f64) -> Vec<bool> {
    strength_with(a, theta, &[])
}

/// [`strength`] of a rank's rows with halo columns: `ghost_diag` holds
/// a_jj of the ghost columns (their owners' diagonal), so couplings to
/// other ranks are measured like any other (halo columns past it are weak).
pub fn strength_with(a: &CsrMatrix, theta: f64, ghost_diag: &[f64]) -> Vec<bool> {
    let n = a.n_rows;
    let mut sd: Vec<f64> = a.diagonal().iter().map(|d| d.abs().sqrt()).collect();
    sd.extend(ghost_diag.iter().map(|d| d.abs().sqrt()));
    let m = sd.len();
    let mut mask = vec![false; a.nnz()];
    let mut rows: Vec<&mut [bool]> = Vec::with_capacity(n);
    let mut rest = &mut mask[..];
    for i in 0..n {
        let (head, tail) = rest.split_at_mut(a.row_ptr[i + 1] - a.row_ptr[i]);
        rows.push(head);
        rest = tail;
    }
    rows.par_iter_mut().enumerate().for_each(|(i, m_row)| {
        let (c, v) = a.row(i);
        for ((mk, &j), &x) in m_row.iter_mut().zip(c).zip(v) {
            let (j, x) = (j as usize, f64::from(x));
            *mk = j != i && j < m && x != 0.0 && x.abs() >= theta * sd[i] * sd[j];
        }
    });
    mask
}

/// Greedy aggregation (Vaněk, Mandel & Brezina 1996):
/// 1. a point whose strong neighbours are all free seeds an aggregate with
///    them (these are the "root" aggregates, about one per (2·re)^D volume);
/// 2. a free point joins the root aggregate it is most strongly coupled to;
/// 3. what is left (rare) forms new aggregates with its free neighbours.
///
/// Returns (aggregate id per point, number of aggregates).
pub fn aggregate(a: &CsrMatrix, strong: &[bool]) -> (Vec<u32>, usize) {
    let n = a.n_rows;
    let mut agg = vec![UNAGGREGATED; n];
    let mut n_agg = 0u32;
    let neighbours = |i: usize| {
        let (lo, hi) = (a.row_ptr[i], a.row_ptr[i + 1]);
        (lo..hi)
            // Owned neighbours only: aggregates stay on their rank.
            .filter(|&p| strong[p] && (a.col_idx[p] as usize) < n)
            .map(|p| (a.col_idx[p] as usize, f64::from(a.values[p])))
    };
    // Pass 1: root aggregates.
    for i in 0..n {
        if agg[i] != UNAGGREGATED {
            continue;
        }
        let mut any = false;
        let mut all_free = true;
        for (j, _) in neighbours(i) {
            any = true;
            all_free &= agg[j] == UNAGGREGATED;
        }
        if any && all_free {
            agg[i] = n_agg;
            for (j, _) in neighbours(i) {
                agg[j] = n_agg;
            }
            n_agg += 1;
        }
    }
    // Pass 2: attach to the most strongly coupled root aggregate. Decisions
    // read only pass-1 assignments (`root`), so the sweep order cannot chain
    // points into long strings.
    let root = agg.clone();
    for (i, ai) in agg.iter_mut().enumerate() {
        if *ai != UNAGGREGATED {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for (j, x) in neighbours(i) {
            if root[j] != UNAGGREGATED && best.is_none_or(|(b, _)| x.abs() > b) {
                best = Some((x.abs(), root[j]));
            }
        }
        if let Some((_, g)) = best {
            *ai = g;
        }
    }
    // Pass 3: leftovers with strong neighbours form their own aggregates.
    for i in 0..n {
        if agg[i] != UNAGGREGATED {
            continue;
        }
        let mut any = false;
        for (j, _) in neighbours(i) {
            any = true;
            if agg[j] == UNAGGREGATED {
                agg[j] = n_agg;
            }
        }
        if any {
            agg[i] = n_agg;
            n_agg += 1;
        }
    }
    (agg, n_agg as usize)
}

/// Tentative prolongator values: 1/sqrt(|aggregate|) (unit-norm columns, so
/// coarse operators stay scaled like the fine one), 0 for unaggregated points.
pub fn tentative_values(agg: &[u32], n_agg: usize) -> Vec<f64> {
    let mut size = vec![0usize; n_agg];
    for &g in agg {
        if g != UNAGGREGATED {
            size[g as usize] += 1;
        }
    }
    agg.iter()
        .map(|&g| {
            if g == UNAGGREGATED {
                0.0
            } else {
                1.0 / (size[g as usize] as f64).sqrt()
            }
        })
        .collect()
}

/// Smoothed prolongator P = (I - ω D_F⁻¹ A_F) T with A_F the filtered
/// matrix (weak couplings lumped into the diagonal, so smoothing does not
/// spread P along weak directions) and ω = `weight` / ρ. `rho` estimates
/// ρ(D⁻¹A), used for ρ(D_F⁻¹A_F): the two agree for small thresholds, and
/// one power iteration per level is enough setup cost.
///
/// Row i of P: Σ_j (δ_ij - ω a^F_ij / d^F_i) t_j e_{agg(j)}; T has one entry
/// per row, so no general sparse product is needed.
pub fn smoothed_prolongator(
    a: &CsrMatrix,
    strong: &[bool],
    agg: &[u32],
    n_agg: usize,
    weight: f64,
    rho: f64,
) -> Result<CsrMatrix, LinalgError> {
    let t = tentative_values(agg, n_agg);
    prolongator_with(a, strong, agg, &t, n_agg, weight, rho)
}

/// [`smoothed_prolongator`] for rows with halo columns: `agg` and `t` are
/// given for every column of `a` (owned, then ghosts, whose aggregates are
/// numbered among the `n_coarse` output columns by the caller), so P's
/// rows reach the aggregates of other ranks that a row is coupled to.
pub fn prolongator_with(
    a: &CsrMatrix,
    strong: &[bool],
    agg: &[u32],
    t: &[f64],
    n_coarse: usize,
    weight: f64,
    rho: f64,
) -> Result<CsrMatrix, LinalgError> {
    let n = a.n_rows;
    let n_agg = n_coarse;
    let omega = if rho > 0.0 { weight / rho } else { 0.0 };
    CsrMatrix::from_rows_with(
        n,
        n_agg,
        || vec![usize::MAX; n_agg],
        |pos, i, cols, vals| {
            let (lo, hi) = (a.row_ptr[i], a.row_ptr[i + 1]);
            // Filtered diagonal: a_ii plus the weak off-diagonal entries
            // (lumping keeps the row sum, hence the constant near-null space).
            let mut df = 0.0;
            for (&st, &x) in strong[lo..hi].iter().zip(&a.values[lo..hi]) {
                if !st {
                    df += f64::from(x);
                }
            }
            let s = if df != 0.0 { omega / df } else { 0.0 };
            let mut add = |g: u32, x: f64| {
                if g == UNAGGREGATED || x == 0.0 {
                    return;
                }
                let p = &mut pos[g as usize];
                if *p == usize::MAX {
                    *p = cols.len();
                    cols.push(g);
                    vals.push(x);
                } else {
                    vals[*p] += x;
                }
            };
            add(agg[i], t[i] * (1.0 - s * df));
            let row = strong[lo..hi]
                .iter()
                .zip(&a.col_idx[lo..hi])
                .zip(&a.values[lo..hi]);
            for ((&st, &j), &x) in row {
                if st {
                    let j = j as usize;
                    add(agg[j], -s * f64::from(x) * t[j]);
                }
            }
            for &g in cols.iter() {
                pos[g as usize] = usize::MAX;
            }
        },
    )
}

/// Power-iteration steps: 12 give the top of the spectrum to a few percent
/// here (measured against 50 steps); each costs a matvec.
const POWER_STEPS: usize = 15;

/// Power iteration approaches ρ from below; too small a ρ over-smooths P
/// and over-relaxes Jacobi (measured: 12 plain steps cost +30% iterations
/// at 64k unknowns). 15 steps times this margin match 30 plain steps.
const POWER_MARGIN: f64 = 1.1;

/// Power-iteration estimate of the spectral radius of the operator `op`
/// (x -> y). Fixed pseudo-random start and iteration count, sequential sums:
/// deterministic (rows in parallel, sums sequential). The estimate is from below, which is the safe side for prolongator
/// smoothing with ω = 4/(3ρ) (and the smoothers add a margin).
pub fn spectral_radius(n: usize, op: impl Fn(&[f64], &mut [f64])) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut x: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Signed entries: a positive start vector is dominated by the
            // smooth (small-eigenvalue) modes and converges slowly.
            2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect();
    let mut y = vec![0.0; n];
    let mut rho = 0.0;
    for _ in 0..POWER_STEPS {
        let nx = local_dot(&x, &x).sqrt();
        if nx == 0.0 || !nx.is_finite() {
            break;
        }
        x.iter_mut().for_each(|v| *v /= nx);
        op(&x, &mut y);
        rho = local_dot(&y, &y).sqrt();
        std::mem::swap(&mut x, &mut y);
    }
    POWER_MARGIN * rho
}
