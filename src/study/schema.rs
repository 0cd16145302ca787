//! The study file schema (RON). Unknown fields are errors, as in case files.

use serde::{Deserialize, Serialize};

/// A parameter study: one base case, its variants, the metrics to collect.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// The base case file, relative to the study file.
    pub case: String,
    /// Free text, the title of the plots.
    #[serde(default)]
    pub title: String,
    /// `path=value` overrides applied to every variant (after `output.vtk=false`,
    /// which studies set to save disk; `"output.vtk=true"` here turns frames on).
    #[serde(default)]
    pub set: Vec<String>,
    /// Swept parameters: `(path, [value, ...])`. The variants are every
    /// combination (the product); the first parameter is the plots' x axis,
    /// and each combination of the others is one line.
    #[serde(default)]
    pub vary: Vec<(String, Vec<String>)>,
    /// Further variants, each a list of `path=value` overrides, run after
    /// the product of `vary`. With neither `vary` nor `variants` the study
    /// runs the base case once.
    #[serde(default)]
    pub variants: Vec<Vec<String>>,
    /// What to measure in each run: one or more columns of `study.csv` each.
    pub metrics: Vec<MetricSpec>,
}

/// A metric. Windows are `[from, to]` in simulated seconds (default the
/// whole run); `probe`/`gauge` name a column of the case's `probes.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum MetricSpec {
    /// Oscillation period [s] of a gauge (zero crossings of the signal minus
    /// its mean). Column `period_<gauge>`; with `target` [s] also
    /// `period_error_<gauge>` = period / target − 1.
    Period {
        gauge: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
        #[serde(default)]
        target: Option<f64>,
    },
    /// Fractional amplitude loss per period of a gauge, `1 − exp(−δ)` with δ
    /// the log decrement of successive crests (troughs separately, averaged).
    /// Column `decay_<gauge>`.
    Decay {
        gauge: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// Period and decay per period, with standard errors, from a
    /// least-squares fit of a damped cosine (plus a bound second harmonic
    /// and a linear level drift) to every sample of the window (see
    /// `study::fit`): steadier than [`MetricSpec::Decay`]'s crest ratios
    /// over a few periods. The signal is the mean of `gauges`, or, with
    /// `opposite`, half the difference of the means of the two groups (the
    /// antisymmetric part of a mode-1 standing wave, free of the level
    /// drift and the second harmonic). Several gauges per group average
    /// across a 3D slab. `name` (default: the first gauge) names the columns
    /// `fit_period_<name>`, `fit_period_se_<name>`, with `target` [s] also
    /// `fit_period_error_<name>` = period / target − 1, then
    /// `fit_decay_<name>` (1 − e^{−δT}) and `fit_decay_se_<name>`.
    DecayFit {
        gauges: Vec<String>,
        #[serde(default)]
        opposite: Vec<String>,
        #[serde(default)]
        name: Option<String>,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
        #[serde(default)]
        target: Option<f64>,
    },
    /// Period and decay per period of a standing or sloshing wave from a
    /// `KineticEnergy` probe: the fit of `study::fit::fit_energy` (the
    /// energy oscillates at twice the wave's frequency, and its decay per
    /// half period equals the amplitude's loss per wave period). The
    /// energy sums every particle, so no gauge's placement or particle
    /// scale noise enters; on a wave whose gauges are clean it agrees with
    /// `DecayFit`. `name` (default: the probe) names the columns
    /// `energy_period_<name>`, `energy_period_se_<name>`, with `target` [s]
    /// also `energy_period_error_<name>`, then `energy_decay_<name>` and
    /// `energy_decay_se_<name>`.
    EnergyDecayFit {
        probe: String,
        #[serde(default)]
        name: Option<String>,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
        #[serde(default)]
        target: Option<f64>,
    },
    /// Decay per period of a `ModeAmplitude` probe: the least-squares
    /// line through ln a(t) in the window gives the rate δ [1/s], reported
    /// as the loss per `period` [s], 1 − e^{−δ·period}, with the line's
    /// standard error (samples taken as independent). The probe holds the
    /// amplitude at every instant, so a window of one period gives that
    /// period's loss. `name` (default: the probe) names the columns
    /// `amplitude_decay_<name>`, `amplitude_decay_se_<name>`, so several
    /// windows of one probe can be tabulated side by side.
    AmplitudeDecay {
        probe: String,
        period: f64,
        #[serde(default)]
        name: Option<String>,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// A `Pressure` probe against hydrostatics, as fractions of ρ g H with H
    /// the fill height (top of the highest fluid block above its lowest
    /// bottom). The reference is ρ g (H − y) averaged with the probe's own
    /// weights over the initial particles: the probe applied to the exact
    /// hydrostatic field, so a probe on the floor (whose particles sit l0/2
    /// and more above it) is compared with the depth it actually samples.
    /// Columns `p_mean_error_<probe>`, `p_rms_error_<probe>` (RMS of the
    /// error), `p_rms_noise_<probe>` (RMS about the time mean).
    Hydrostatic {
        probe: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// Largest value of a `MaxSpeed` probe in the window. Columns
    /// `max_speed_<probe>` [m/s] and `max_speed_sqrt_gh_<probe>` (over
    /// sqrt(g H), H the fill height).
    MaxSpeed {
        probe: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// Time mean of a `MaxSpeed` probe in the window (trapezoidal): the
    /// typical largest speed, where `MaxSpeed` may report one spike.
    /// Columns `mean_max_speed_<probe>` [m/s] and
    /// `mean_max_speed_sqrt_gh_<probe>`.
    MeanSpeed {
        probe: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// Largest rise of a `MechanicalEnergy` probe over its first sample in
    /// the window, as a fraction of the first sample: energy the scheme
    /// made where nothing feeds the flow (0 if it only falls). Column
    /// `energy_rise_<probe>`.
    EnergyRise {
        probe: String,
        #[serde(default)]
        from: f64,
        #[serde(default)]
        to: Option<f64>,
    },
    /// A probe's value at one time, interpolated between its samples
    /// (e.g. a dam-break front, `ValueAt(probe: "front", time: 0.2)`).
    /// Column `<probe>_at_<time>`.
    ValueAt { probe: String, time: f64 },
    /// Wall-clock time of the run [s]. Column `wall_seconds`.
    WallTime,
    /// Time steps taken. Column `steps`.
    Steps,
    /// Particles removed for leaving the domain box (spray out of an open
    /// tank). Column `removed_particles`.
    Removed,
    /// Mean PPE solver iterations per step. Column `mean_ppe_iterations`.
    PpeIterations,
}

/// The columns of a fitted period and decay named `n`:
/// `<prefix>_period_<n>`, `<prefix>_period_se_<n>`, with a target
/// `<prefix>_period_error_<n>`, then `<prefix>_decay_<n>` and
/// `<prefix>_decay_se_<n>`.
fn fit_columns(prefix: &str, n: &str, with_target: bool) -> Vec<String> {
    let mut c = vec![
        format!("{prefix}_period_{n}"),
        format!("{prefix}_period_se_{n}"),
    ];
    if with_target {
        c.push(format!("{prefix}_period_error_{n}"));
    }
    c.push(format!("{prefix}_decay_{n}"));
    c.push(format!("{prefix}_decay_se_{n}"));
    c
}

impl MetricSpec {
    /// The columns this metric fills, in order.
    pub fn columns(&self) -> Vec<String> {
        match self {
            MetricSpec::Period { gauge, target, .. } => {
                let mut c = vec![format!("period_{gauge}")];
                if target.is_some() {
                    c.push(format!("period_error_{gauge}"));
                }
                c
            }
            MetricSpec::Decay { gauge, .. } => vec![format!("decay_{gauge}")],
            MetricSpec::DecayFit { target, .. } => {
                fit_columns("fit", self.fit_name(), target.is_some())
            }
            MetricSpec::EnergyDecayFit {
                probe,
                name,
                target,
                ..
            } => fit_columns("energy", name.as_deref().unwrap_or(probe), target.is_some()),
            MetricSpec::Hydrostatic { probe, .. } => ["p_mean_error", "p_rms_error", "p_rms_noise"]
                .iter()
                .map(|m| format!("{m}_{probe}"))
                .collect(),
            MetricSpec::MaxSpeed { probe, .. } => {
                vec![
                    format!("max_speed_{probe}"),
                    format!("max_speed_sqrt_gh_{probe}"),
                ]
            }
            MetricSpec::MeanSpeed { probe, .. } => {
                vec![
                    format!("mean_max_speed_{probe}"),
                    format!("mean_max_speed_sqrt_gh_{probe}"),
                ]
            }
            MetricSpec::EnergyRise { probe, .. } => vec![format!("energy_rise_{probe}")],
            MetricSpec::AmplitudeDecay { probe, name, .. } => {
                let n = name.as_deref().unwrap_or(probe);
                vec![
                    format!("amplitude_decay_{n}"),
                    format!("amplitude_decay_se_{n}"),
                ]
            }
            MetricSpec::ValueAt { probe, time } => vec![format!("{probe}_at_{time}")],
            MetricSpec::WallTime => vec!["wall_seconds".into()],
            MetricSpec::Steps => vec!["steps".into()],
            MetricSpec::Removed => vec!["removed_particles".into()],
            MetricSpec::PpeIterations => vec!["mean_ppe_iterations".into()],
        }
    }

    /// The probe columns the metric reads (none for run statistics).
    pub fn probes(&self) -> Vec<&str> {
        match self {
            MetricSpec::Period { gauge, .. } | MetricSpec::Decay { gauge, .. } => vec![gauge],
            MetricSpec::DecayFit {
                gauges, opposite, ..
            } => gauges.iter().chain(opposite).map(String::as_str).collect(),
            MetricSpec::Hydrostatic { probe, .. }
            | MetricSpec::MaxSpeed { probe, .. }
            | MetricSpec::MeanSpeed { probe, .. }
            | MetricSpec::EnergyRise { probe, .. }
            | MetricSpec::ValueAt { probe, .. }
            | MetricSpec::AmplitudeDecay { probe, .. }
            | MetricSpec::EnergyDecayFit { probe, .. } => {
                vec![probe]
            }
            _ => Vec::new(),
        }
    }

    /// The column suffix of a `DecayFit` (its `name`, else its first gauge).
    fn fit_name(&self) -> &str {
        match self {
            MetricSpec::DecayFit { name: Some(n), .. } => n,
            MetricSpec::DecayFit { gauges, .. } => gauges.first().map_or("", String::as_str),
            _ => "",
        }
    }

    /// The time window `[from, to]`.
    pub fn window(&self) -> (f64, f64) {
        match self {
            MetricSpec::Period { from, to, .. }
            | MetricSpec::Decay { from, to, .. }
            | MetricSpec::DecayFit { from, to, .. }
            | MetricSpec::EnergyDecayFit { from, to, .. }
            | MetricSpec::Hydrostatic { from, to, .. }
            | MetricSpec::MaxSpeed { from, to, .. }
            | MetricSpec::MeanSpeed { from, to, .. }
            | MetricSpec::EnergyRise { from, to, .. }
            | MetricSpec::AmplitudeDecay { from, to, .. } => (*from, to.unwrap_or(f64::INFINITY)),
            _ => (0.0, f64::INFINITY),
        }
    }
}
