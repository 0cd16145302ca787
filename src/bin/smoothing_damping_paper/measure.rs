//! What the paper binary measures on one variant's `probes.csv`: the
//! antisymmetric part of the wall gauges, `(η_left − η_right)/2` (each side
//! the mean of its gauges), by the crest-ratio metrics and by the
//! least-squares fit of `mpsbem::study::fit`, over one window.

use anyhow::{Context, Result};
use mpsbem::output::read_csv;
use mpsbem::study::fit::{fit_energy, fit_oscillation, gauge_signal, period_amplitudes, DampedFit};
use mpsbem::study::metrics::{decay_per_period, period, window};
use std::path::Path;

/// Target period of linear theory [s] (see `cases2d/standing_wave.ron`).
pub const TARGET: f64 = 1.1818;

/// The gauges and the window a measurement uses.
#[derive(Debug, Clone)]
pub struct Gauges {
    pub left: Vec<String>,
    pub right: Vec<String>,
    pub from: f64,
    pub to: f64,
}

/// Measurements of one run.
pub struct Measured {
    /// Period / TARGET − 1 and decay per period of the antisymmetric part
    /// by zero crossings and crest ratios.
    pub period_error: Result<f64, String>,
    pub decay: Result<f64, String>,
    /// The least-squares fit of the antisymmetric part.
    pub fit: Result<DampedFit, String>,
    /// The fit of the `kinetic` column (`KineticEnergy` probe) over the
    /// same window, converted to the wave (`fit::fit_energy`); `None` when
    /// the run has no such column.
    pub energy: Option<Result<DampedFit, String>>,
    /// Amplitude [m] of each whole period of the window at the fitted
    /// frequency, `(mid time, amplitude)` (empty if the fit failed).
    pub amplitudes: Vec<(f64, f64)>,
    /// The window actually covered, [first, last] sample time [s].
    pub span: (f64, f64),
    /// Mean level change [m] (mean of all gauges) from the start of the run
    /// to the end of the window.
    pub level_change: f64,
    /// (t, left elevation − h [mm]).
    pub left: Vec<(f64, f64)>,
}

pub fn measure(probes: &Path, g: &Gauges) -> Result<Measured> {
    let (names, data) = read_csv(probes)?;
    let column = |name: &String| -> Result<Vec<f64>> {
        let k = names
            .iter()
            .position(|n| n == name)
            .with_context(|| format!("{} has no {name} column", probes.display()))?;
        Ok(data.iter().map(|d| d[k]).collect())
    };
    let read = |names: &[String]| names.iter().map(column).collect::<Result<Vec<_>>>();
    let (left, right) = (read(&g.left)?, read(&g.right)?);
    let t: Vec<f64> = data.iter().map(|d| d[0]).collect();
    let anti = gauge_signal(&left, &right)?;
    let (tw, xw) = window(&t, &anti, g.from, g.to);
    let left_mean = gauge_signal(&left, &[])?;
    let level = gauge_signal(&[left_mean.clone(), gauge_signal(&right, &[])?], &[])?;
    // From the first sample of the run (the level as filled) to the
    // window's end, so that a short window still shows the loss so far.
    let (_, lw) = window(&t, &level, 0.0, g.to);
    let level_change = match (lw.first(), lw.last()) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    let fit = fit_oscillation(&tw, &xw).map_err(|e| format!("{e:#}"));
    let energy = names.iter().position(|n| n == "kinetic").map(|k| {
        let e: Vec<f64> = data.iter().map(|d| d[k]).collect();
        let (te, ew) = window(&t, &e, g.from, g.to);
        fit_energy(&te, &ew).map_err(|e| format!("{e:#}"))
    });
    let amplitudes = fit
        .as_ref()
        .map_or(Vec::new(), |f| period_amplitudes(&tw, &xw, f.omega));
    Ok(Measured {
        period_error: period(&tw, &xw)
            .map(|p| p / TARGET - 1.0)
            .map_err(|e| e.to_string()),
        decay: decay_per_period(&tw, &xw).map_err(|e| e.to_string()),
        fit,
        energy,
        amplitudes,
        span: (
            tw.first().copied().unwrap_or(f64::NAN),
            tw.last().copied().unwrap_or(f64::NAN),
        ),
        level_change,
        left: t
            .iter()
            .zip(&left_mean)
            .map(|(&t, &h)| (t, (h - 0.5) * 1e3))
            .collect(),
    })
}
