//! Least-squares fit of a damped oscillation: period and decay per period
//! with standard errors, from every sample of a window rather than from a
//! few crests.
//!
//! The model, with `τ = t − t_0` (`t_0` the window's first sample):
//!
//! ```text
//! s(τ) = e^{−δτ} (a cos ωτ + b sin ωτ)          fundamental
//!      + e^{−2δτ} (c cos 2ωτ + d sin 2ωτ)       bound second harmonic
//!      + m_0 + m_1 τ                            mean level and its drift
//! ```
//!
//! A steep wave carries a second harmonic locked to the fundamental (its
//! amplitude goes as the square of the fundamental's, hence `e^{−2δτ}`),
//! and a solver that loses volume lets the mean level drift; both would
//! otherwise leak into δ. The model is linear in `(a, b, c, d, m_0, m_1)`
//! once `(ω, δ)` are fixed, so the fit starts from a grid over `(ω, δ)`
//! with the linear parameters solved exactly at each node (variable
//! projection), and then polishes all eight parameters together by
//! Levenberg–Marquardt.
//!
//! The standard errors come from the parameter covariance `σ² (JᵀJ)⁻¹`,
//! `σ²` the residual variance. Particle-scale noise on a gauge is not white
//! at the output interval (a particle stays on top for several samples), so
//! the covariance is scaled by `(1 + ρ)/(1 − ρ)`, ρ the lag-one
//! autocorrelation of the residuals: the variance inflation of a mean of an
//! AR(1) series, i.e. the samples count as `n (1 − ρ)/(1 + ρ)` independent
//! ones.

use anyhow::{bail, Context, Result};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// What [`fit_damped`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedFit {
    /// Angular frequency ω [rad/s] and its standard error.
    pub omega: f64,
    pub omega_se: f64,
    /// Amplitude decay rate δ [1/s] (positive: decaying) and its standard error.
    pub delta: f64,
    pub delta_se: f64,
    /// Amplitude of the fundamental at the window start, `sqrt(a² + b²)`.
    pub amplitude: f64,
    /// Amplitude of the second harmonic at the window start.
    pub harmonic: f64,
    /// RMS of the residual.
    pub residual_rms: f64,
    /// Lag-one autocorrelation of the residual (see the module doc).
    pub residual_lag1: f64,
}

impl DampedFit {
    /// Period `2π/ω` [s].
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    pub fn period_se(&self) -> f64 {
        self.period() * self.omega_se / self.omega
    }

    /// Fractional amplitude loss per period, `1 − e^{−δT}`, T = 2π/ω.
    pub fn decay_per_period(&self) -> f64 {
        1.0 - (-self.delta * self.period()).exp()
    }

    /// Standard error of [`DampedFit::decay_per_period`], to first order
    /// in δ's error: `δT` is ω-dependent too, but the error of ω enters
    /// multiplied by δ, which is small, so δ's error dominates.
    pub fn decay_per_period_se(&self) -> f64 {
        let tp = self.period();
        let e = (-self.delta * tp).exp();
        // d(1 − e^{−δT}) = e^{−δT} (T dδ + δ dT), dT = −T dω/ω.
        let d_delta = e * tp * self.delta_se;
        let d_omega = e * self.delta * tp * self.omega_se / self.omega;
        d_delta.hypot(d_omega)
    }
}

/// Number of parameters of the model.
const NP: usize = 8;
/// Indices of the nonlinear parameters in the parameter vector.
const W: usize = 6;
const DL: usize = 7;

/// What the two level parameters `(m0, m1)` of the model are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// `m0 + m1 τ`: a gauge's mean level and its drift (volume loss).
    Drift,
    /// `m0 + m1 (1 − e^{−δτ})/δ`: a mean that decays at the oscillation's
    /// rate over a constant floor. A wave's kinetic energy
    /// `E e^{−2δt} sin²(ωt)` is `(E/2) e^{−2δt} (1 − cos 2ωt)`: its mean
    /// decays with its oscillation, and a spurious motion of the particles
    /// adds a floor. The basis `{1, (1 − e^{−δτ})/δ}` spans `{1, e^{−δτ}}`
    /// but stays independent as δ → 0 (it tends to `{1, τ}`), where
    /// `{1, e^{−δτ}}` would make the two parameters one.
    Decaying,
}

/// `(1 − e^{−δτ})/δ` and its derivative in δ, by their series where
/// `δτ` is small (both are smooth through δ = 0).
fn decaying_level(dl: f64, tau: f64, e1: f64) -> (f64, f64) {
    let x = dl * tau;
    if x.abs() < 1e-4 {
        (
            tau * (1.0 - x / 2.0 + x * x / 6.0),
            tau * tau * (-0.5 + x / 3.0 - x * x / 8.0),
        )
    } else {
        ((1.0 - e1) / dl, (tau * e1 * dl - (1.0 - e1)) / (dl * dl))
    }
}

/// Model value and its gradient in `(a, b, c, d, m0, m1, ω, δ)` at τ.
fn model(p: &[f64; NP], tau: f64, level: Level) -> (f64, [f64; NP]) {
    let [a, b, c, d, m0, m1, w, dl] = *p;
    let e1 = (-dl * tau).exp();
    let e2 = e1 * e1;
    let (s1, c1) = (w * tau).sin_cos();
    let (s2, c2) = (2.0 * w * tau).sin_cos();
    let f1 = e1 * (a * c1 + b * s1);
    let f2 = e2 * (c * c2 + d * s2);
    // The level's basis function of m1 and the level's derivative in δ.
    let (g1, level_dl) = match level {
        Level::Drift => (tau, 0.0),
        Level::Decaying => {
            let (g, dg) = decaying_level(dl, tau, e1);
            (g, m1 * dg)
        }
    };
    let value = f1 + f2 + m0 + m1 * g1;
    let grad = [
        e1 * c1,
        e1 * s1,
        e2 * c2,
        e2 * s2,
        1.0,
        g1,
        tau * (e1 * (b * c1 - a * s1) + 2.0 * e2 * (d * c2 - c * s2)),
        -tau * (f1 + 2.0 * f2) + level_dl,
    ];
    (value, grad)
}

/// The linear parameters that fit best for a given `(ω, δ)`, and the
/// residual sum of squares; `None` if the normal equations are singular.
fn linear_solve(tau: &[f64], x: &[f64], w: f64, dl: f64, level: Level) -> Option<([f64; NP], f64)> {
    let mut ata = DMatrix::<f64>::zeros(6, 6);
    let mut atb = DVector::<f64>::zeros(6);
    let probe = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w, dl];
    for (&t, &v) in tau.iter().zip(x) {
        let (_, g) = model(&probe, t, level);
        for i in 0..6 {
            atb[i] += g[i] * v;
            for j in 0..6 {
                ata[(i, j)] += g[i] * g[j];
            }
        }
    }
    let sol = ata.cholesky()?.solve(&atb);
    let mut p = probe;
    p[..6].copy_from_slice(sol.as_slice());
    Some((p, rss(&p, tau, x, level)))
}

fn rss(p: &[f64; NP], tau: &[f64], x: &[f64], level: Level) -> f64 {
    tau.iter()
        .zip(x)
        .map(|(&t, &v)| (model(p, t, level).0 - v).powi(2))
        .sum()
}

/// Fits the damped oscillation of the module doc to `(t, x)` (one window of
/// a gauge signal), starting from a guess of the period `period_guess` [s]
/// (the zero-crossing period will do; the grid searches ±15 % around it).
pub fn fit_damped(t: &[f64], x: &[f64], period_guess: f64) -> Result<DampedFit> {
    fit_damped_level(t, x, period_guess, Level::Drift)
}

/// [`fit_damped`] with the level terms of `level`.
pub fn fit_damped_level(
    t: &[f64],
    x: &[f64],
    period_guess: f64,
    level: Level,
) -> Result<DampedFit> {
    let n = x.len();
    if t.len() != n {
        bail!("{} times but {} values", t.len(), n);
    }
    let t0 = *t.first().context("no samples in the window")?;
    let span = t[n - 1] - t0;
    if !(period_guess.is_finite() && period_guess > 0.0) {
        bail!("the period guess {period_guess} s is not a positive number");
    }
    // Below ~1.5 periods the decay and the drift terms are not separable.
    if span < 1.5 * period_guess || n < 4 * NP {
        bail!(
            "the window holds {n} samples over {span:.3} s, less than 1.5 periods of {period_guess:.4} s \
             (or fewer than {} samples): run longer or start the window earlier",
            4 * NP
        );
    }
    let tau: Vec<f64> = t.iter().map(|&v| v - t0).collect();

    // Grid: ω within ±15 % of the guess, loss per period within ±40 %.
    let w0 = 2.0 * PI / period_guess;
    let mut best: Option<([f64; NP], f64)> = None;
    for i in 0..=60 {
        let w = w0 * (0.85 + 0.3 * i as f64 / 60.0);
        for j in 0..=16 {
            // δT from −0.4 to +0.4.
            let dl = (-0.4 + 0.05 * j as f64) * w / (2.0 * PI);
            if let Some((p, r)) = linear_solve(&tau, x, w, dl, level) {
                if best.as_ref().is_none_or(|b| r < b.1) {
                    best = Some((p, r));
                }
            }
        }
    }
    let (mut p, mut r) =
        best.context("the fit is singular at every grid point (a constant signal?)")?;

    // Levenberg–Marquardt with Marquardt's diagonal scaling.
    let normal = |p: &[f64; NP]| {
        let mut jtj = DMatrix::<f64>::zeros(NP, NP);
        let mut jtr = DVector::<f64>::zeros(NP);
        for (&t, &v) in tau.iter().zip(x) {
            let (m, g) = model(p, t, level);
            let res = m - v;
            for i in 0..NP {
                jtr[i] += g[i] * res;
                for j in 0..NP {
                    jtj[(i, j)] += g[i] * g[j];
                }
            }
        }
        (jtj, jtr)
    };
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let (jtj, jtr) = normal(&p);
        let mut lhs = jtj.clone();
        for i in 0..NP {
            lhs[(i, i)] += lambda * jtj[(i, i)].max(f64::MIN_POSITIVE);
        }
        let Some(step) = lhs.lu().solve(&(-jtr)) else {
            lambda *= 10.0;
            continue;
        };
        let mut trial = p;
        for i in 0..NP {
            trial[i] += step[i];
        }
        let rt = rss(&trial, &tau, x, level);
        if rt <= r {
            let converged = r - rt <= 1e-14 * r.max(f64::MIN_POSITIVE);
            p = trial;
            r = rt;
            lambda = (lambda / 3.0).max(1e-12);
            if converged {
                break;
            }
        } else {
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
    }

    let residuals: Vec<f64> = tau
        .iter()
        .zip(x)
        .map(|(&t, &v)| v - model(&p, t, level).0)
        .collect();
    let sum_sq: f64 = residuals.iter().map(|v| v * v).sum();
    let lag1 = if sum_sq > 0.0 {
        residuals.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / sum_sq
    } else {
        0.0
    };
    // A negatively correlated residual is not credited with extra samples.
    let rho = lag1.clamp(0.0, 0.99);
    let sigma2 = sum_sq / (n - NP) as f64 * (1.0 + rho) / (1.0 - rho);
    let (jtj, _) = normal(&p);
    let cov = jtj
        .try_inverse()
        .context("the fitted parameters are not determined (singular JᵀJ)")?;
    Ok(DampedFit {
        omega: p[W],
        omega_se: (sigma2 * cov[(W, W)]).sqrt(),
        delta: p[DL],
        delta_se: (sigma2 * cov[(DL, DL)]).sqrt(),
        amplitude: p[0].hypot(p[1]),
        harmonic: p[2].hypot(p[3]),
        residual_rms: (sum_sq / n as f64).sqrt(),
        residual_lag1: lag1,
    })
}

/// [`fit_damped`] started from the zero-crossing period of the signal.
pub fn fit_oscillation(t: &[f64], x: &[f64]) -> Result<DampedFit> {
    let guess = super::metrics::period(t, x)
        .context("no period to start the fit from (zero crossings of the mean)")?;
    fit_damped(t, x, guess)
}

/// Period and decay per period of a standing wave from its kinetic energy
/// `K(t)` (module doc of [`Level::Decaying`]): the energy oscillates at
/// twice the wave's frequency and decays at twice its amplitude's rate, so
/// the fit at `(2ω, 2δ)` returns, as [`DampedFit::period`], half the wave's
/// period, and as [`DampedFit::decay_per_period`] `1 − e^{−2δ T/2}`, which
/// is the wave's amplitude loss per wave period `1 − e^{−δT}` itself. The
/// returned fit is converted to the wave: `omega`, `delta` and their errors
/// halved, `amplitude` the energy's oscillation amplitude.
pub fn fit_energy(t: &[f64], k: &[f64]) -> Result<DampedFit> {
    let guess = super::metrics::period(t, k)
        .context("no period to start the fit from (zero crossings of the mean energy)")?;
    let f = fit_damped_level(t, k, guess, Level::Decaying)?;
    Ok(DampedFit {
        omega: 0.5 * f.omega,
        omega_se: 0.5 * f.omega_se,
        delta: 0.5 * f.delta,
        delta_se: 0.5 * f.delta_se,
        ..f
    })
}

/// Amplitude of the oscillation at angular frequency `omega` in each whole
/// period from the window start: `(mid time, sqrt(a² + b²))` of the
/// least-squares `a cos ωt + b sin ωt + c + e (t − t_mid) + f cos 2ωt +
/// g sin 2ωt` over that period. A free phase, level and level slope per
/// period make it blind to slow phase and level drifts (a ramp within a
/// period is not orthogonal to the sine, whence the slope term, nor to the
/// second harmonic, whence that): it
/// shows whether the amplitude decays exponentially, as the fit assumes,
/// or, e.g., drops at the start and then stays.
pub fn period_amplitudes(t: &[f64], x: &[f64], omega: f64) -> Vec<(f64, f64)> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    let period = 2.0 * PI / omega;
    let mut out = Vec::new();
    let mut start = t0;
    while start + period <= t1 + 1e-9 * period {
        let lo = t.partition_point(|&v| v < start);
        let hi = t.partition_point(|&v| v < start + period);
        let mid = start + 0.5 * period;
        let mut ata = nalgebra::Matrix6::<f64>::zeros();
        let mut atb = nalgebra::Vector6::<f64>::zeros();
        for k in lo..hi {
            let (sn, cs) = (omega * t[k]).sin_cos();
            let (sn2, cs2) = (2.0 * omega * t[k]).sin_cos();
            let g = nalgebra::Vector6::new(cs, sn, 1.0, t[k] - mid, cs2, sn2);
            ata += g * g.transpose();
            atb += g * x[k];
        }
        if let Some(c) = ata.cholesky().map(|ch| ch.solve(&atb)) {
            out.push((mid, c[0].hypot(c[1])));
        }
        start += period;
    }
    out
}

/// The signal a fit reads from gauge columns: the sample-wise mean of
/// `gauges`, or, with `opposite` non-empty, half the difference of the two
/// groups' means (the antisymmetric part of a standing wave between
/// opposite walls). A NaN sample (a dry gauge) stays NaN, and the window
/// drops it.
pub fn gauge_signal(gauges: &[Vec<f64>], opposite: &[Vec<f64>]) -> Result<Vec<f64>> {
    let mean = |group: &[Vec<f64>]| -> Result<Vec<f64>> {
        let n = group.first().context("no gauge in the group")?.len();
        if group.iter().any(|g| g.len() != n) {
            bail!("the gauge columns differ in length");
        }
        Ok((0..n)
            .map(|k| group.iter().map(|g| g[k]).sum::<f64>() / group.len() as f64)
            .collect())
    };
    let a = mean(gauges)?;
    if opposite.is_empty() {
        return Ok(a);
    }
    let b = mean(opposite)?;
    if a.len() != b.len() {
        bail!("the gauge columns differ in length");
    }
    Ok(a.iter().zip(&b).map(|(a, b)| 0.5 * (a - b)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::study::test_uniform as uniform;

    const T: f64 = 1.1818;
    const A: f64 = 0.01;

    /// A wave like the standing-wave gauges: `a` = 1 cm decaying by `loss`
    /// per period, a 10 % second harmonic, a level drift of −0.5 mm/s, and
    /// noise `noise(k)`; sampled every 0.01 s from 0.2 s to `end`.
    fn wave(loss: f64, end: f64, noise: &dyn Fn(usize) -> f64) -> (Vec<f64>, Vec<f64>, f64) {
        let w = 2.0 * PI / T;
        let delta = -(1.0 - loss).ln() / T;
        let t: Vec<f64> = (20..=(end * 100.0).round() as usize)
            .map(|k| k as f64 * 0.01)
            .collect();
        let x = t
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let e = (-delta * t).exp();
                0.5 + A * e * (w * t + 0.3).cos() + 0.1 * A * e * e * (2.0 * w * t).cos() - 5e-4 * t
                    + noise(k)
            })
            .collect();
        (t, x, delta)
    }

    #[test]
    fn a_clean_signal_is_recovered_to_round_off() {
        for loss in [0.0, 0.005, 0.05] {
            let (t, x, delta) = wave(loss, 7.0, &|_| 0.0);
            let f = fit_damped(&t, &x, 1.1 * T).unwrap();
            assert!((f.period() / T - 1.0).abs() < 1e-9, "{f:?}");
            assert!((f.delta - delta).abs() < 1e-9, "{f:?}");
            assert!((f.decay_per_period() - loss).abs() < 1e-9, "{f:?}");
            assert!(
                (f.amplitude - A * (-delta * 0.2).exp()).abs() < 1e-10,
                "{f:?}"
            );
            assert!(f.residual_rms < 1e-12, "{f:?}");
        }
    }

    /// Cramér–Rao bound for white noise σ on `A e^{−δτ} cos(ωτ + φ)` with
    /// small δ over n samples spanning W: δ and ω are the slopes, in τ, of
    /// the log-amplitude and of the phase, each seen with noise σ/A·√2
    /// per sample, so var = 2σ²/(A² Σ(τ − τ̄)²) = 24σ²/(A² n W²).
    fn bound(sigma: f64, n: usize, span: f64) -> f64 {
        (24.0 * sigma * sigma / (A * A * n as f64 * span * span)).sqrt()
    }

    #[test]
    fn white_noise_gives_errors_at_the_cramer_rao_bound() {
        // Uniform noise of ±1 mm (σ = 0.58 mm, 6 % of the amplitude).
        let sigma = 1e-3 / 3f64.sqrt();
        let (t, x, delta) = wave(0.005, 7.0, &|k| 1e-3 * uniform(k));
        let f = fit_damped(&t, &x, T).unwrap();
        let b = bound(sigma, t.len(), t[t.len() - 1] - t[0]);
        // The reported errors are the bound (to the 30 % that the small-δ
        // approximation, the drift and harmonic terms and the sample
        // estimate of σ allow) ...
        for se in [f.delta_se, f.omega_se] {
            assert!(se > 0.7 * b && se < 1.3 * b, "se {se} vs bound {b}: {f:?}");
        }
        // ... and the estimates fall within 3 of them of the truth.
        assert!(
            (f.delta - delta).abs() < 3.0 * f.delta_se,
            "{f:?} vs δ {delta}"
        );
        assert!((f.omega - 2.0 * PI / T).abs() < 3.0 * f.omega_se, "{f:?}");
        // The decay per period carries δ's error times T (±0.2 % here).
        assert!((f.decay_per_period() - 0.005).abs() < 3.0 * f.decay_per_period_se());
        let se = f.decay_per_period_se();
        assert!(se > 0.7 * T * b && se < 1.3 * T * b, "{se} vs {}", T * b);
        assert!((f.harmonic - 0.1 * A).abs() < 0.1 * 0.1 * A, "{f:?}");
    }

    #[test]
    fn correlated_noise_widens_the_errors() {
        // The same noise averaged over 8 samples: σ smaller by √8, but
        // correlated over 0.08 s. Without the AR(1) correction the error
        // bars would shrink with σ while the estimates scatter about as
        // much as with fewer, independent samples.
        let smooth = |k: usize| (0..8).map(|j| 1e-3 * uniform(k + j)).sum::<f64>() / 8.0;
        let (t, x, delta) = wave(0.005, 7.0, &smooth);
        let f = fit_damped(&t, &x, T).unwrap();
        assert!(f.residual_lag1 > 0.7, "{f:?}");
        let sigma = 1e-3 / 3f64.sqrt() / 8f64.sqrt();
        let white = bound(sigma, t.len(), t[t.len() - 1] - t[0]);
        assert!(
            f.delta_se > 2.5 * white,
            "{} vs white-noise {white}",
            f.delta_se
        );
        assert!(
            (f.delta - delta).abs() < 3.0 * f.delta_se,
            "{f:?} vs δ {delta}"
        );
    }

    #[test]
    fn the_antisymmetric_signal_cancels_level_and_symmetric_parts() {
        // Two gauges per wall; the level (0.5) and a symmetric part (+s on
        // both walls) cancel, the antisymmetric part ±a survives.
        let left = vec![vec![0.51, 0.49], vec![0.53, 0.47]];
        let right = vec![
            vec![0.49 + 0.02, 0.51 - 0.02],
            vec![0.47 + 0.02, 0.53 - 0.02],
        ];
        let s = gauge_signal(&left, &right).unwrap();
        for (v, want) in s.iter().zip([0.01, -0.01]) {
            assert!((v - want).abs() < 1e-12, "{s:?}");
        }
        assert_eq!(gauge_signal(&left, &[]).unwrap()[1], 0.48);
        assert!(gauge_signal(&[], &[]).is_err());
    }

    #[test]
    fn period_amplitudes_follow_the_envelope() {
        let (t, x, delta) = wave(0.02, 7.0, &|_| 0.0);
        let amps = period_amplitudes(&t, &x, 2.0 * PI / T);
        // 5 whole periods in 6.8 s; every term of the wave is in the
        // per-period model but the envelope's change within the period
        // (±1 %, even about the middle, so it biases the amplitude by
        // ~(δT)²/24): 1e-3 of A.
        assert_eq!(amps.len(), 5, "{amps:?}");
        for (tm, a) in amps {
            let want = A * (-delta * tm).exp();
            assert!((a - want).abs() < 1e-3 * A, "at {tm}: {a} vs {want}");
        }
    }

    /// A wave's kinetic energy `E e^{−2δt} sin²(ωt + φ)` over a floor of
    /// spurious motion: `fit_energy` returns the wave's own period and
    /// amplitude loss per period, to round-off also when the loss is
    /// strong; a mean drifting linearly (the gauges' level model) leaves a
    /// residual of 3 % of the oscillation there.
    #[test]
    fn the_energy_fit_gives_the_wave_period_and_amplitude_decay() {
        for loss in [0.0, 0.002, 0.066] {
            let delta = -(1.0f64 - loss).ln() / T;
            let w = 2.0 * PI / T;
            let t: Vec<f64> = (20..=1000).map(|k| k as f64 * 0.01).collect();
            let k: Vec<f64> = t
                .iter()
                .map(|&t| 0.245 * (-2.0 * delta * t).exp() * (w * t + 0.4).sin().powi(2) + 2e-4)
                .collect();
            let f = fit_energy(&t, &k).unwrap();
            assert!((f.period() / T - 1.0).abs() < 1e-9, "{loss}: {f:?}");
            assert!((f.decay_per_period() - loss).abs() < 1e-9, "{loss}: {f:?}");
            assert!(f.residual_rms < 1e-10, "{loss}: {f:?}");
            let g = fit_damped(&t, &k, 0.5 * T).unwrap();
            if loss > 0.05 {
                assert!(g.residual_rms > 0.02 * g.amplitude, "{g:?}");
            }
        }
        // No decay at all, under noise: the grid's δ = 0 node is where a
        // level basis `{1, e^{−δτ}}` would be singular; the errors must
        // stay finite and cover the truth.
        let w = 2.0 * PI / T;
        let t: Vec<f64> = (20..=1000).map(|k| k as f64 * 0.01).collect();
        let k: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(j, &t)| 0.245 * (w * t).sin().powi(2) + 2e-4 + 2e-3 * uniform(j))
            .collect();
        let f = fit_energy(&t, &k).unwrap();
        let se = f.decay_per_period_se();
        assert!(se.is_finite() && se > 0.0, "{f:?}");
        assert!(f.decay_per_period().abs() < 3.0 * se, "{f:?}");
    }

    #[test]
    fn short_or_flat_windows_are_errors() {
        let (t, x, _) = wave(0.0, 1.5, &|_| 0.0);
        let e = fit_damped(&t, &x, T).unwrap_err().to_string();
        assert!(e.contains("less than 1.5 periods"), "{e}");
        let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.01).collect();
        assert!(fit_damped(&t, &vec![0.5; 500], T).is_err());
        assert!(fit_damped(&t, &vec![0.5; 500], f64::NAN).is_err());
    }
}
