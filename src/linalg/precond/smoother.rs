//! Multigrid smoothers. All are point-parallel (each row updated from the
//! previous iterate only), so they scale with threads and are deterministic;
//! Gauss–Seidel is deliberately absent: it is a sequential recurrence.

use serde::{Deserialize, Serialize};

use super::aggregation::spectral_radius;
use crate::linalg::csr::CsrMatrix;
use crate::linalg::reduce::par_update;

/// Which relaxation the V-cycle uses on every level but the coarsest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SmootherKind {
    /// Damped Jacobi, ω = 4 / (3 ρ(D⁻¹A)) with ρ from power iteration.
    Jacobi,
    /// l1-Jacobi: divide by the row's l1 norm; convergent without any
    /// eigenvalue estimate, but damps more strongly than needed here.
    L1Jacobi,
    /// Chebyshev polynomial in D⁻¹A on [0.3 λ, 1.1 λ], λ ≈ ρ(D⁻¹A): one
    /// "sweep" is `chebyshev_degree` matvecs.
    Chebyshev,
}

/// Per-level smoother data.
#[derive(Debug, Clone)]
pub(crate) struct Smoother {
    kind: SmootherKind,
    /// Jacobi-type: the per-row weight (ω / a_ii, or 1 / l1 norm). Chebyshev:
    /// 1 / a_ii.
    w: Vec<f64>,
    /// Jacobi damping 4 / (3ρ).
    omega: f64,
    /// Chebyshev interval [lo, hi] of D⁻¹A.
    lo: f64,
    hi: f64,
    degree: usize,
}

impl Smoother {
    /// `rho` is an estimate of ρ(D⁻¹A) (see [`jacobi_spectral_radius`]).
    pub(crate) fn new(a: &CsrMatrix, kind: SmootherKind, degree: usize, rho: f64) -> Self {
        let omega = 4.0 / (3.0 * rho.max(1.0));
        // `rho` already carries the power-iteration margin.
        let hi = rho.max(1e-12);
        let mut s = Self {
            kind,
            w: Vec::new(),
            omega,
            lo: 0.3 * hi,
            hi,
            degree: degree.max(1),
        };
        s.rescale(a);
        s
    }

    /// Recomputes the per-row weights for a new matrix of the same size,
    /// keeping the eigenvalue estimate (it barely moves between time steps
    /// and costs 20 matvecs to redo).
    pub(crate) fn rescale(&mut self, a: &CsrMatrix) {
        let n = a.n_rows;
        let inv_d = inverse_diagonal(a);
        // Rows with no off-diagonal entries (Dirichlet points) are solved
        // exactly by w = 1 / a_ii: no reason to damp them.
        let isolated = |i: usize| a.row(i).0.iter().all(|&j| j as usize == i);
        let omega = self.omega;
        self.w = match self.kind {
            SmootherKind::Jacobi => (0..n)
                .map(|i| {
                    if isolated(i) {
                        inv_d[i]
                    } else {
                        omega * inv_d[i]
                    }
                })
                .collect(),
            SmootherKind::L1Jacobi => (0..n)
                .map(|i| {
                    let l1: f64 = a.row(i).1.iter().map(|v| f64::from(v.abs())).sum();
                    if l1 > 0.0 {
                        1.0 / l1
                    } else {
                        0.0
                    }
                })
                .collect(),
            SmootherKind::Chebyshev => inv_d,
        };
    }

    /// Applies `sweeps` smoothing steps to A x = b. `zero_start` says x is 0
    /// on entry (saves the first matvec). `x` is halo-extended (`a.n_cols`
    /// long; only its owned part is updated) and `halo` refreshes its ghost
    /// entries before each residual (a no-op on one rank). `r` and `d` are
    /// scratch of length n_rows.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn smooth(
        &self,
        a: &CsrMatrix,
        b: &[f64],
        x: &mut [f64],
        r: &mut [f64],
        d: &mut [f64],
        sweeps: usize,
        mut zero_start: bool,
        halo: &dyn Fn(&mut [f64]),
    ) {
        let n = a.n_rows;
        for _ in 0..sweeps {
            match self.kind {
                SmootherKind::Jacobi | SmootherKind::L1Jacobi => {
                    let w = &self.w;
                    if zero_start {
                        par_update(&mut x[..n], |i, xi| *xi = w[i] * b[i]);
                    } else {
                        halo(x);
                        a.residual(b, x, r);
                        par_update(&mut x[..n], |i, xi| *xi += w[i] * r[i]);
                    }
                }
                SmootherKind::Chebyshev => self.chebyshev(a, b, x, r, d, zero_start, halo),
            }
            zero_start = false;
        }
    }

    /// One Chebyshev polynomial (Saad, Iterative Methods, Alg. 12.1, with
    /// Jacobi scaling).
    #[allow(clippy::too_many_arguments)]
    fn chebyshev(
        &self,
        a: &CsrMatrix,
        b: &[f64],
        x: &mut [f64],
        r: &mut [f64],
        d: &mut [f64],
        zero_start: bool,
        halo: &dyn Fn(&mut [f64]),
    ) {
        let n = a.n_rows;
        let w = &self.w;
        let theta = 0.5 * (self.hi + self.lo);
        let delta = 0.5 * (self.hi - self.lo);
        let sigma = theta / delta;
        let mut rho = 1.0 / sigma;
        if zero_start {
            // x holds stale data: "zero start" means we define it as 0.
            par_update(&mut x[..n], |_, xi| *xi = 0.0);
            par_update(d, |i, di| *di = w[i] * b[i] / theta);
        } else {
            halo(x);
            a.residual(b, x, r);
            par_update(d, |i, di| *di = w[i] * r[i] / theta);
        }
        for _ in 1..self.degree {
            par_update(&mut x[..n], |i, xi| *xi += d[i]);
            halo(x);
            a.residual(b, x, r);
            let rho_new = 1.0 / (2.0 * sigma - rho);
            let (c1, c2) = (rho_new * rho, 2.0 * rho_new / delta);
            par_update(d, |i, di| *di = c1 * *di + c2 * w[i] * r[i]);
            rho = rho_new;
        }
        par_update(&mut x[..n], |i, xi| *xi += d[i]);
    }
}

/// 1 / a_ii (0 where the diagonal is missing or zero).
pub(crate) fn inverse_diagonal(a: &CsrMatrix) -> Vec<f64> {
    a.diagonal()
        .iter()
        .map(|&d| {
            if d != 0.0 && d.is_finite() {
                1.0 / d
            } else {
                0.0
            }
        })
        .collect()
}

/// Power-iteration estimate of ρ(D⁻¹A), shared by the smoother and the
/// prolongator smoothing of a level (one estimate, not two: 20 matvecs each).
/// Halo columns of a rank's rows are skipped: the estimate is that of the
/// owned block (callers take the largest over ranks), which needs no
/// communication per power step.
pub(crate) fn jacobi_spectral_radius(a: &CsrMatrix) -> f64 {
    let inv_d = inverse_diagonal(a);
    let n = a.n_rows;
    spectral_radius(n, |x, y| {
        par_update(y, |i, yi| {
            let (c, v) = a.row(i);
            let mut s = 0.0;
            for (&j, &aij) in c.iter().zip(v) {
                if (j as usize) < n {
                    s += f64::from(aij) * x[j as usize];
                }
            }
            *yi = s * inv_d[i];
        });
    })
}
