//! Metrics of a finished run, computed from its probe time series.
//!
//! Every function takes the samples `(t, x)` of one probe column, restricted
//! to a time window first ([`window`]), and returns a number or an error
//! saying why the signal does not allow it (too short, no oscillation).
//!
//! - [`period`]: from zero crossings of `x − mean(x)`, with hysteresis so
//!   that noise around a crossing is not counted as more crossings;
//! - [`decay_per_period`]: log decrement of successive crests (and,
//!   separately, troughs), as the fractional amplitude loss per period;
//! - [`pressure_error`]: mean error, RMS error and RMS noise of a pressure
//!   signal against a reference, as fractions of a scale (ρ g H);
//! - [`maximum`]: the largest value (spurious speed in still water);
//! - [`time_mean`]: the trapezoidal time mean (the typical spurious speed,
//!   where the largest is one spike);
//! - [`value_at`]: the value at one time, interpolated between samples
//!   (a dam-break front at a given time).

use anyhow::{bail, Result};

/// The samples with `from ≤ t ≤ to` and a finite value (a dry gauge gives
/// NaN, which is skipped).
pub fn window(t: &[f64], x: &[f64], from: f64, to: f64) -> (Vec<f64>, Vec<f64>) {
    t.iter()
        .zip(x)
        .filter(|(&t, &x)| t >= from && t <= to && x.is_finite())
        .map(|(&t, &x)| (t, x))
        .unzip()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Up- and down-crossings of `x` through `level`, as interpolated times.
///
/// The sign only flips once the signal is beyond `±band` of the level: a
/// noisy signal that wanders across the level several times at a crossing
/// gives one crossing, at the last interpolated zero before it left the band.
#[derive(Debug, Default, PartialEq)]
pub struct Crossings {
    pub up: Vec<f64>,
    pub down: Vec<f64>,
}

pub fn crossings(t: &[f64], x: &[f64], level: f64, band: f64) -> Crossings {
    let mut out = Crossings::default();
    let mut state: Option<bool> = None; // above the band (true) or below it
    let mut last_zero = None;
    for k in 0..x.len() {
        let y = x[k] - level;
        if k > 0 {
            let y0 = x[k - 1] - level;
            if (y0 < 0.0) != (y < 0.0) {
                last_zero = Some(t[k - 1] + (t[k] - t[k - 1]) * y0 / (y0 - y));
            }
        }
        let now = if y > band {
            Some(true)
        } else if y < -band {
            Some(false)
        } else {
            continue;
        };
        if let (Some(before), Some(tz)) = (state, last_zero) {
            if before != now.unwrap_or(before) {
                if now == Some(true) {
                    out.up.push(tz);
                } else {
                    out.down.push(tz);
                }
            }
        }
        state = now;
    }
    out
}

/// Fraction of the signal's largest excursion used as the crossing band.
const BAND: f64 = 0.25;

fn level_and_band(x: &[f64]) -> (f64, f64) {
    let level = mean(x);
    let amp = x.iter().map(|v| (v - level).abs()).fold(0.0, f64::max);
    (level, BAND * amp)
}

/// Mean period of an oscillating signal: `(last − first)/(count − 1)` over
/// the up-crossings and over the down-crossings, averaged (an error in the
/// level shifts the two the opposite way, so their mean cancels it to first
/// order).
pub fn period(t: &[f64], x: &[f64]) -> Result<f64> {
    if x.len() < 3 {
        bail!(
            "only {} samples in the window; run longer or start the window earlier",
            x.len()
        );
    }
    let (level, band) = level_and_band(x);
    let c = crossings(t, x, level, band);
    let estimate =
        |z: &[f64]| (z.len() >= 2).then(|| (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64);
    match (estimate(&c.up), estimate(&c.down)) {
        (Some(a), Some(b)) => Ok(0.5 * (a + b)),
        (Some(a), None) | (None, Some(a)) => Ok(a),
        (None, None) => bail!(
            "fewer than two up- or down-crossings of the mean in the window ({} up, {} down): \
             the run covers less than one period, or the signal does not oscillate",
            c.up.len(),
            c.down.len()
        ),
    }
}

/// Extreme of `x − level` in samples `lo..=hi`, refined by a parabola through
/// the extreme sample and its neighbours (the output interval need not hit
/// the crest).
fn extreme(
    t: &[f64],
    x: &[f64],
    lo: usize,
    hi: usize,
    level: f64,
    crest: bool,
) -> Option<(f64, f64)> {
    let sign = if crest { 1.0 } else { -1.0 };
    let k = (lo..=hi).max_by(|&a, &b| (sign * x[a]).total_cmp(&(sign * x[b])))?;
    let (mut tk, mut yk) = (t[k], sign * (x[k] - level));
    if k > 0 && k + 1 < x.len() {
        let (y0, y1, y2) = (sign * x[k - 1], sign * x[k], sign * x[k + 1]);
        let curv = y0 - 2.0 * y1 + y2;
        if curv < 0.0 {
            let shift = 0.5 * (y0 - y2) / curv; // in samples, within ±½
            yk = y1 - 0.25 * (y0 - y2) * shift - sign * level;
            tk += shift * 0.5 * (t[k + 1] - t[k - 1]);
        }
    }
    (yk > 0.0).then_some((tk, yk))
}

/// Slope of the least-squares line through `(x, y)`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Fractional amplitude loss per period, `1 − exp(−δ)`, from the log
/// decrement δ of successive crests: `ln |crest|` against time is fitted by
/// a line, δ = −slope · period; troughs give a second estimate and the two
/// are averaged. Only complete half-cycles (between two crossings) count,
/// so at least two crests or two troughs inside the window are needed.
/// Positive for a decaying signal, negative for a growing one.
pub fn decay_per_period(t: &[f64], x: &[f64]) -> Result<f64> {
    let period = period(t, x)?;
    let (level, band) = level_and_band(x);
    let c = crossings(t, x, level, band);
    let mut events: Vec<(f64, bool)> =
        c.up.iter()
            .map(|&z| (z, true))
            .chain(c.down.iter().map(|&z| (z, false)))
            .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut crests, mut troughs) = (Vec::new(), Vec::new());
    for pair in events.windows(2) {
        let ((t0, up), (t1, _)) = (pair[0], pair[1]);
        let lo = t.partition_point(|&s| s < t0);
        let hi = t.partition_point(|&s| s <= t1);
        if hi <= lo {
            continue;
        }
        if let Some(e) = extreme(t, x, lo, hi - 1, level, up) {
            if up {
                crests.push(e);
            } else {
                troughs.push(e);
            }
        }
    }
    let fit = |peaks: &[(f64, f64)]| {
        (peaks.len() >= 2).then(|| {
            let (tp, lp): (Vec<f64>, Vec<f64>) = peaks.iter().map(|&(t, a)| (t, a.ln())).unzip();
            -slope(&tp, &lp) * period
        })
    };
    let delta = match (fit(&crests), fit(&troughs)) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => bail!(
            "fewer than two complete crests or troughs in the window ({} and {}): run for at least two periods after the window start",
            crests.len(),
            troughs.len()
        ),
    };
    Ok(1.0 - (-delta).exp())
}

/// Pressure against a reference, as fractions of `scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureError {
    /// Time mean of `(p − reference)/scale`.
    pub mean_error: f64,
    /// RMS of `(p − reference)/scale` (mean error and noise together).
    pub rms_error: f64,
    /// RMS of `(p − mean p)/scale`: the noise alone.
    pub rms_noise: f64,
}

pub fn pressure_error(p: &[f64], reference: f64, scale: f64) -> Result<PressureError> {
    if p.is_empty() {
        bail!("no pressure samples in the window (a dry probe, or a window outside the run)");
    }
    let e: Vec<f64> = p.iter().map(|v| (v - reference) / scale).collect();
    let m = mean(&e);
    let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
    let noise = (e.iter().map(|v| (v - m).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
    Ok(PressureError {
        mean_error: m,
        rms_error: rms,
        rms_noise: noise,
    })
}

/// Largest sample.
pub fn maximum(x: &[f64]) -> Result<f64> {
    if x.is_empty() {
        bail!("no samples in the window");
    }
    Ok(x.iter().copied().fold(f64::NEG_INFINITY, f64::max))
}

/// Trapezoidal time mean of `x` over its samples' span: output times drift
/// from the nominal interval by up to a step, and a plain sample mean would
/// weigh the crowded samples more.
pub fn time_mean(t: &[f64], x: &[f64]) -> Result<f64> {
    match (t.first(), t.last()) {
        (Some(&t0), Some(&t1)) if t1 > t0 => {
            let area: f64 = t
                .windows(2)
                .zip(x.windows(2))
                .map(|(t, x)| 0.5 * (x[0] + x[1]) * (t[1] - t[0]))
                .sum();
            Ok(area / (t1 - t0))
        }
        _ => bail!("fewer than two samples in the window: no time mean"),
    }
}

/// Exponential decay rate δ [1/s] of a positive signal and its standard
/// error: the least-squares line ln x = c − δ t (an amplitude envelope,
/// `ModeAmplitude`). A non-positive sample is an error, not skipped: the
/// wave is gone and no rate describes it.
pub fn log_rate(t: &[f64], x: &[f64]) -> Result<(f64, f64)> {
    let n = t.len();
    if n < 3 {
        bail!("{n} sample(s) in the window: a rate and its error need at least 3");
    }
    if let Some(k) = x.iter().position(|&v| v.is_nan() || v <= 0.0) {
        bail!("sample at t = {} is {}: no logarithm", t[k], x[k]);
    }
    let nf = n as f64;
    let tm = t.iter().sum::<f64>() / nf;
    let y: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ym = y.iter().sum::<f64>() / nf;
    let stt: f64 = t.iter().map(|ti| (ti - tm).powi(2)).sum();
    if stt <= 0.0 {
        bail!("every sample at the same time: no rate");
    }
    let slope = t
        .iter()
        .zip(&y)
        .map(|(ti, yi)| (ti - tm) * (yi - ym))
        .sum::<f64>()
        / stt;
    let rss: f64 = t
        .iter()
        .zip(&y)
        .map(|(ti, yi)| (yi - ym - slope * (ti - tm)).powi(2))
        .sum();
    Ok((-slope, (rss / (nf - 2.0) / stt).sqrt()))
}

/// Largest rise of `x` above its first sample, over the first sample's
/// magnitude; 0 when it never rises.
pub fn largest_rise(x: &[f64]) -> Result<f64> {
    let Some(&x0) = x.first() else {
        bail!("no samples in the window");
    };
    if x0 == 0.0 || !x0.is_finite() {
        bail!("the first sample is {x0}: no scale for a relative rise");
    }
    Ok(x.iter().map(|v| (v - x0) / x0.abs()).fold(0.0, f64::max))
}

/// `x` at time `at`, linearly interpolated between the two samples around
/// it (finite samples only, as [`window`] keeps them): output times drift
/// from the nominal ones by up to a step, so the nearest sample would add
/// that drift to the value.
pub fn value_at(t: &[f64], x: &[f64], at: f64) -> Result<f64> {
    let (t, x) = window(t, x, f64::NEG_INFINITY, f64::INFINITY);
    let Some(k) = t.windows(2).position(|w| w[0] <= at && at <= w[1]) else {
        bail!(
            "no samples around t = {at} s (the run's samples span {} to {} s)",
            t.first().map_or(f64::NAN, |v| *v),
            t.last().map_or(f64::NAN, |v| *v)
        );
    };
    let (t0, t1) = (t[k], t[k + 1]);
    let s = if t1 > t0 { (at - t0) / (t1 - t0) } else { 0.0 };
    Ok(x[k] + s * (x[k + 1] - x[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    use crate::study::test_uniform as noise;

    #[test]
    fn time_mean_weighs_samples_by_their_spacing() {
        // x = t on [0, 2], sampled densely on [0, 1] and sparsely after:
        // the time mean is 1, the plain sample mean far below it.
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 2.0];
        let m = time_mean(&t, &t).expect("mean");
        assert!((m - 1.0).abs() < 1e-12, "{m}");
        assert!(mean(&t) < 0.7);
        assert!(time_mean(&[1.0], &[3.0]).is_err());
    }

    #[test]
    fn largest_rise_is_over_the_first_sample() {
        let approx = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(approx(
            largest_rise(&[2.0, 2.1, 1.9, 2.3, 1.0]).unwrap(),
            0.15
        ));
        // Falling only: no rise.
        assert_eq!(largest_rise(&[2.0, 1.9, 1.5]).unwrap(), 0.0);
        // A negative start (potential below the origin) scales by its size.
        assert!(approx(largest_rise(&[-4.0, -3.0]).unwrap(), 0.25));
        assert!(largest_rise(&[]).is_err());
        assert!(largest_rise(&[0.0, 1.0]).is_err());
    }

    /// A decaying cosine `h + a e^{−t/τ} cos(2π t/T)` sampled every `dt`,
    /// plus noise of `eps` (relative to a).
    fn signal(period: f64, loss: f64, eps: f64, dt: f64, end: f64) -> (Vec<f64>, Vec<f64>) {
        // Loss per period 1 − e^{−T/τ}.
        let rate = -(1.0 - loss).ln() / period;
        let n = (end / dt) as usize;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
        let x = t
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                0.5 + 0.01 * ((-rate * t).exp() * (2.0 * PI * t / period).cos() + eps * noise(k))
            })
            .collect();
        (t, x)
    }

    #[test]
    fn period_of_a_clean_and_a_noisy_cosine() {
        let (t, x) = signal(1.1818, 0.0, 0.0, 0.01, 6.0);
        let p = period(&t, &x).unwrap();
        assert!((p / 1.1818 - 1.0).abs() < 1e-4, "clean: {p}");
        // 10 % noise: crossings jitter by ~0.1/(2π) of a period each, and
        // only the first and last enter, over 5 periods: ≲ 0.5 %.
        let (t, x) = signal(1.1818, 0.0, 0.1, 0.01, 6.0);
        let p = period(&t, &x).unwrap();
        assert!((p / 1.1818 - 1.0).abs() < 5e-3, "noisy: {p}");
        // A decaying wave keeps its period.
        let (t, x) = signal(2.0, 0.05, 0.0, 0.01, 9.0);
        let p = period(&t, &x).unwrap();
        assert!((p / 2.0 - 1.0).abs() < 2e-3, "decaying: {p}");
    }

    #[test]
    fn hysteresis_counts_a_noisy_crossing_once() {
        // A slow ramp with a dither across the level: one up-crossing.
        let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                (t - 50.0) * 0.01
                    + if (t as usize).is_multiple_of(2) {
                        0.02
                    } else {
                        -0.02
                    }
            })
            .collect();
        let c = crossings(&t, &x, 0.0, 0.1);
        assert_eq!(c.up.len(), 1, "{c:?}");
        assert!(c.down.is_empty());
        assert!((c.up[0] - 50.0).abs() < 3.0, "{c:?}");
    }

    #[test]
    fn decay_of_a_damped_cosine() {
        for loss in [0.0, 0.01, 0.05, 0.2] {
            let (t, x) = signal(1.1818, loss, 0.0, 0.01, 8.0);
            let d = decay_per_period(&t, &x).unwrap();
            // The mean of a decaying wave is not its level, which biases
            // crests and troughs oppositely; the average cancels most of it.
            assert!((d - loss).abs() < 2e-3, "loss {loss}: measured {d}");
        }
        let (t, x) = signal(1.1818, 0.02, 0.02, 0.01, 8.0);
        let d = decay_per_period(&t, &x).unwrap();
        assert!((d - 0.02).abs() < 5e-3, "noisy: {d}");
    }

    #[test]
    fn too_short_signals_are_errors_not_numbers() {
        let (t, x) = signal(1.0, 0.0, 0.0, 0.01, 0.7);
        assert!(period(&t, &x)
            .unwrap_err()
            .to_string()
            .contains("less than one period"));
        let (t, x) = signal(1.0, 0.0, 0.0, 0.01, 1.6);
        assert!(decay_per_period(&t, &x)
            .unwrap_err()
            .to_string()
            .contains("fewer than two complete"));
        let flat = vec![0.5; 50];
        let t: Vec<f64> = (0..50).map(|k| k as f64).collect();
        assert!(period(&t, &flat).is_err());
    }

    #[test]
    fn pressure_error_splits_mean_and_noise() {
        // p = ref + 0.03 scale + 0.02 scale · sin: mean 0.03, noise 0.02/√2.
        let scale = 2943.0;
        let reference = 2800.0;
        let p: Vec<f64> = (0..1000)
            .map(|k| reference + scale * (0.03 + 0.02 * (2.0 * PI * k as f64 / 100.0).sin()))
            .collect();
        let e = pressure_error(&p, reference, scale).unwrap();
        assert!((e.mean_error - 0.03).abs() < 1e-12, "{e:?}");
        assert!((e.rms_noise - 0.02 / 2f64.sqrt()).abs() < 1e-12, "{e:?}");
        let rms = (0.03f64.powi(2) + 0.02f64.powi(2) / 2.0).sqrt();
        assert!((e.rms_error - rms).abs() < 1e-12, "{e:?}");
        assert!(pressure_error(&[], 1.0, 1.0).is_err());
    }

    #[test]
    fn window_and_maximum() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let x = [9.0, 1.0, f64::NAN, 3.0, 7.0];
        let (tw, xw) = window(&t, &x, 1.0, 3.0);
        assert_eq!(tw, vec![1.0, 3.0]);
        assert_eq!(maximum(&xw).unwrap(), 3.0);
        assert!(maximum(&[]).is_err());
    }

    /// Between samples the value is interpolated (a line is exact), on a
    /// sample it is that sample, a dry (NaN) sample is stepped over, and
    /// outside the samples it is an error.
    #[test]
    fn value_at_interpolates_between_samples() {
        let t = [0.0, 0.1, 0.2, 0.3];
        let x = [1.0, 1.5, f64::NAN, 2.5];
        assert!((value_at(&t, &x, 0.05).unwrap() - 1.25).abs() < 1e-12);
        assert_eq!(value_at(&t, &x, 0.1).unwrap(), 1.5);
        assert!((value_at(&t, &x, 0.2).unwrap() - 2.0).abs() < 1e-12);
        assert!(value_at(&t, &x, 0.31).is_err());
        assert!(value_at(&[], &[], 0.0).is_err());
    }

    /// An envelope losing 0.5 % per second with a 0.1 % ripple at twice a
    /// wave's frequency (what `ModeAmplitude` shows when the run's
    /// frequency is not quite linear theory's): the rate within 1 % of
    /// itself, a standard error that covers the ripple's bias, and errors
    /// for a lost wave and too few samples.
    #[test]
    fn log_rate_reads_an_envelopes_decay() {
        let delta = -(1.0f64 - 0.005).ln();
        let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| 0.01 * (-delta * t).exp() * (1.0 + 1e-3 * (10.6 * t).cos()))
            .collect();
        let (rate, se) = log_rate(&t, &x).unwrap();
        assert!((rate / delta - 1.0).abs() < 0.01, "{rate} vs {delta}");
        assert!(
            se > 0.0 && (rate - delta).abs() < 3.0 * se + 1e-9,
            "{rate} ± {se}"
        );
        let mut gone = x.clone();
        gone[500] = 0.0;
        assert!(log_rate(&t, &gone).is_err());
        assert!(log_rate(&t[..2], &x[..2]).is_err());
    }
}
