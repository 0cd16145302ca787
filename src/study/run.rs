//! Running a study's variants: a few at a time, each on its own rayon pool,
//! each with a progress bar, a failure kept in its row.

use super::load::LoadedStudy;
use super::schema::MetricSpec;
use super::variants::Variant;
use super::{fit, metrics, resume};
use crate::case::load::apply_overrides;
use crate::case::{Probe, Setup, Source};
use crate::dim::{Dim, Dimension};
use crate::geometry::Generators;
use crate::output::RunSummary;
use crate::sim::{progress_length, Simulation};
use anyhow::{anyhow, bail, Context, Result};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// How to run a study.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Variants run at once. The cores are shared out: each variant gets
    /// `cores / min(jobs, variants)` threads (at least one).
    pub jobs: usize,
    pub quiet: bool,
    /// Reuse each variant's finished run of the same case ([`super::resume`]).
    pub resume: bool,
}

/// One row of `study.csv`: the metric columns (NaN where not measured) and
/// what went wrong, if anything (the run, or single metrics).
#[derive(Debug, Clone)]
pub struct Row {
    pub values: Vec<f64>,
    pub error: Option<String>,
    /// Measured from an earlier finished run (`--resume`), not run again.
    pub reused: bool,
}

/// Runs every variant of the study; never stops at a failed one.
pub fn run_variants(study: &LoadedStudy, opts: &RunOptions) -> Vec<Row> {
    let n = study.variants.len();
    let jobs = opts.jobs.clamp(1, n.max(1));
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let threads = (cores / jobs).max(1);
    let multi = if opts.quiet {
        MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let style = ProgressStyle::with_template("{prefix:<36!} {bar:25} {pos:>5}/{len} ms  {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    let bars: Vec<ProgressBar> = study
        .variants
        .iter()
        .map(|v| {
            let bar = multi.add(ProgressBar::new(1));
            bar.set_style(style.clone());
            bar.set_prefix(v.name.clone());
            bar.set_message("queued");
            bar
        })
        .collect();
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; n]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= n {
                        break;
                    }
                    let v = &study.variants[k];
                    let bar = bars[k].clone();
                    let row = match &pool {
                        Ok(pool) => pool.install(|| guarded(study, v, opts, bar.clone())),
                        Err(e) => Row::failed(study, format!("cannot start a thread pool: {e}")),
                    };
                    match &row.error {
                        None if row.reused => bar.finish_with_message("reused"),
                        None => bar.finish_with_message("done"),
                        Some(e) => bar.abandon_with_message(first_line(e).to_string()),
                    }
                    if let Ok(mut rows) = rows.lock() {
                        rows[k] = Some(row);
                    }
                }
            });
        }
    });
    rows.into_inner()
        .unwrap_or_default()
        .into_iter()
        .map(|r| {
            r.unwrap_or_else(|| Row::failed(study, "internal: the variant did not report".into()))
        })
        .collect()
}

fn first_line(s: &str) -> &str {
    s.lines().next().unwrap_or(s)
}

impl Row {
    fn failed(study: &LoadedStudy, error: String) -> Row {
        Row {
            values: vec![f64::NAN; columns(study).len()],
            error: Some(error),
            reused: false,
        }
    }
}

/// Every metric column, in order.
pub fn columns(study: &LoadedStudy) -> Vec<String> {
    study
        .study
        .metrics
        .iter()
        .flat_map(|m| m.columns())
        .collect()
}

/// A variant's run with panics turned into its row's error, so one broken
/// variant cannot take the others down.
fn guarded(study: &LoadedStudy, v: &Variant, opts: &RunOptions, bar: ProgressBar) -> Row {
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_variant(study, v, opts, bar)
    }));
    match run {
        Ok(Ok(row)) => row,
        Ok(Err(e)) => Row::failed(study, format!("{e:#}")),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Row::failed(study, format!("internal error (panic): {what}"))
        }
    }
}

fn run_variant(
    study: &LoadedStudy,
    v: &Variant,
    opts: &RunOptions,
    bar: ProgressBar,
) -> Result<Row> {
    let case = apply_overrides(&study.base, &v.sets)?;
    let mut all = study.common.clone();
    all.extend(v.sets.iter().cloned());
    let src = Source {
        file: &study.case_file,
        text: &study.case_text,
        set: &all,
    };
    let dir = opts.out.join(&v.name);
    match case.dim {
        2 => run_dim::<2>(study, &case, &src, &dir, opts.resume, bar),
        3 => run_dim::<3>(study, &case, &src, &dir, opts.resume, bar),
        d => bail!("{}: dim: {d} is not supported; use 2 or 3", src.at("dim")),
    }
}

/// What metrics need from the setup before the run consumes it.
struct Reference {
    rho_g: f64,
    g: f64,
    fill_height: f64,
    /// Hydrostatic reference pressure of each `Pressure` probe.
    pressure: HashMap<String, f64>,
}

impl Reference {
    /// ρ g (top − y) on the initial particles, read through each pressure
    /// probe: the probe's own weighted depth (see `MetricSpec::Hydrostatic`).
    fn new<const D: usize>(s: &Setup<D>) -> Reference {
        let g = s.params.gravity.norm();
        let rho_g = s.params.density * g;
        // The water's top as filled: half a spacing above the highest
        // particle (a box block's `max` on the lattice, and the same rule
        // for blocks filling a wall's inside).
        let top = s
            .particles
            .position
            .iter()
            .map(|x| x[D - 1])
            .fold(f64::NEG_INFINITY, f64::max)
            + 0.5 * s.params.spacing;
        let mut still = s.particles.clone();
        for (p, x) in still.pressure.iter_mut().zip(&still.position) {
            *p = rho_g * (top - x[D - 1]);
        }
        let pressure = s
            .probes
            .iter()
            .filter(|p| matches!(p, Probe::Pressure { .. }))
            .map(|p| {
                (
                    p.name().to_string(),
                    crate::output::probes::evaluate(
                        p,
                        &still,
                        &Default::default(),
                        s.params.spacing,
                    ),
                )
            })
            .collect();
        Reference {
            rho_g,
            g,
            fill_height: s.fluid_height,
            pressure,
        }
    }
}

fn run_dim<const D: usize>(
    study: &LoadedStudy,
    case: &crate::case::Case,
    src: &Source,
    dir: &Path,
    resume: bool,
    bar: ProgressBar,
) -> Result<Row>
where
    Dim<D>: Dimension + Generators<D> + crate::bem::BemDimension<D>,
{
    let setup = src.setup::<D>(case)?;
    let reference = Reference::new(&setup);
    let recorded = resume::case_text(case)?;
    let earlier = resume
        .then(|| resume::finished(dir, &recorded, setup.end_time))
        .flatten();
    let reused = earlier.is_some();
    let summary = match earlier {
        Some(summary) => summary,
        None => {
            resume::start(dir, &recorded)?;
            let mut sim = Simulation::new(setup);
            bar.set_length(progress_length(sim.end_time));
            bar.set_message("running");
            sim.run_with_bar(dir, bar)?
        }
    };
    let probes_file = dir.join("probes.csv");
    let (names, rows) = crate::output::read_csv(&probes_file)?;
    let column = |name: &str| -> Result<Vec<f64>> {
        let k = names.iter().position(|n| n == name).ok_or_else(|| {
            anyhow!(
                "{} has no column `{name}` (did an override change the probes?)",
                probes_file.display()
            )
        })?;
        Ok(rows.iter().map(|r| r[k]).collect())
    };
    let time = column("time")?;
    let mut values = Vec::new();
    let mut errors = Vec::new();
    for m in &study.study.metrics {
        let cols = m.columns();
        match measure(m, &time, &column, &summary, &reference) {
            Ok(v) => values.extend(v),
            Err(e) => {
                errors.push(format!("{}: {e:#}", cols.join("/")));
                values.extend(std::iter::repeat_n(f64::NAN, cols.len()));
            }
        }
    }
    Ok(Row {
        values,
        error: (!errors.is_empty()).then(|| errors.join("; ")),
        reused,
    })
}

fn measure(
    m: &MetricSpec,
    time: &[f64],
    column: &dyn Fn(&str) -> Result<Vec<f64>>,
    summary: &RunSummary,
    r: &Reference,
) -> Result<Vec<f64>> {
    let (from, to) = m.window();
    let series = |name: &str| -> Result<(Vec<f64>, Vec<f64>)> {
        Ok(metrics::window(time, &column(name)?, from, to))
    };
    Ok(match m {
        MetricSpec::Period { gauge, target, .. } => {
            let (t, x) = series(gauge)?;
            let p = metrics::period(&t, &x)?;
            let mut v = vec![p];
            if let Some(target) = target {
                v.push(p / target - 1.0);
            }
            v
        }
        MetricSpec::Decay { gauge, .. } => {
            let (t, x) = series(gauge)?;
            vec![metrics::decay_per_period(&t, &x)?]
        }
        MetricSpec::DecayFit {
            gauges,
            opposite,
            target,
            ..
        } => {
            let read = |names: &[String]| -> Result<Vec<Vec<f64>>> {
                names.iter().map(|n| column(n)).collect()
            };
            let signal = fit::gauge_signal(&read(gauges)?, &read(opposite)?)?;
            let (t, x) = metrics::window(time, &signal, from, to);
            fit_values(&fit::fit_oscillation(&t, &x)?, *target)
        }
        MetricSpec::EnergyDecayFit { probe, target, .. } => {
            let (t, k) = series(probe)?;
            fit_values(&fit::fit_energy(&t, &k)?, *target)
        }
        MetricSpec::Hydrostatic { probe, .. } => {
            let (_, p) = series(probe)?;
            let reference = *r
                .pressure
                .get(probe)
                .context("the probe is not a Pressure probe in this variant")?;
            let e = metrics::pressure_error(&p, reference, r.rho_g * r.fill_height)?;
            vec![e.mean_error, e.rms_error, e.rms_noise]
        }
        MetricSpec::MaxSpeed { probe, .. } => {
            let (_, u) = series(probe)?;
            let umax = metrics::maximum(&u)?;
            vec![umax, umax / (r.g * r.fill_height).sqrt()]
        }
        MetricSpec::MeanSpeed { probe, .. } => {
            let (t, u) = series(probe)?;
            let mean = metrics::time_mean(&t, &u)?;
            vec![mean, mean / (r.g * r.fill_height).sqrt()]
        }
        MetricSpec::EnergyRise { probe, .. } => {
            let (_, e) = series(probe)?;
            vec![metrics::largest_rise(&e)?]
        }
        MetricSpec::AmplitudeDecay { probe, period, .. } => {
            let (t, a) = series(probe)?;
            let (rate, se) = metrics::log_rate(&t, &a)?;
            // 1 − e^{−δT}; its error through the derivative T e^{−δT}.
            let decay = 1.0 - (-rate * period).exp();
            vec![decay, se * period * (-rate * period).exp()]
        }
        MetricSpec::ValueAt { probe, time: at } => {
            vec![metrics::value_at(time, &column(probe)?, *at)?]
        }
        MetricSpec::WallTime => vec![summary.wall_seconds],
        MetricSpec::Steps => vec![summary.steps as f64],
        MetricSpec::Removed => vec![summary
            .extra
            .get("removed_particles")
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)],
        MetricSpec::PpeIterations => vec![summary.mean_ppe_iterations],
    })
}

/// A fit's columns in `MetricSpec::fit_columns` order: period and its
/// error, the period error against `target` if given, decay and its error.
fn fit_values(f: &fit::DampedFit, target: Option<f64>) -> Vec<f64> {
    let mut v = vec![f.period(), f.period_se()];
    if let Some(target) = target {
        v.push(f.period() / target - 1.0);
    }
    v.extend([f.decay_per_period(), f.decay_per_period_se()]);
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A run summary and reference of unit scales for metrics that read
    /// neither.
    fn unit_run() -> (RunSummary, Reference) {
        let reference = Reference {
            rho_g: 1.0,
            g: 1.0,
            fill_height: 1.0,
            pressure: HashMap::new(),
        };
        (RunSummary::new(1, 1.0, 1, 1, 8.0), reference)
    }

    /// `DecayFit` reads its gauge groups, takes the antisymmetric part and
    /// fills its columns in the documented order: a wave decaying by 1 %
    /// per period at T = 1.2 s on the left, its mirror image plus a level
    /// drift (symmetric, so cancelled) on the right.
    #[test]
    fn decay_fit_fills_its_columns_from_the_gauge_groups() {
        let (period, loss): (f64, f64) = (1.2, 0.01);
        let delta = -(1.0 - loss).ln() / period;
        let time: Vec<f64> = (0..=800).map(|k| k as f64 * 0.01).collect();
        let wave = |t: f64| 0.01 * (-delta * t).exp() * (2.0 * PI * t / period).cos();
        let column = |name: &str| -> Result<Vec<f64>> {
            let sign = match name {
                "a" | "b" => 1.0,
                "c" => -1.0,
                other => anyhow::bail!("no column {other}"),
            };
            Ok(time
                .iter()
                .map(|&t| 0.5 - 1e-3 * t + sign * wave(t))
                .collect())
        };
        let spec = MetricSpec::DecayFit {
            gauges: vec!["a".into(), "b".into()],
            opposite: vec!["c".into()],
            name: Some("anti".into()),
            from: 0.2,
            to: None,
            target: Some(1.25),
        };
        assert_eq!(
            spec.columns(),
            [
                "fit_period_anti",
                "fit_period_se_anti",
                "fit_period_error_anti",
                "fit_decay_anti",
                "fit_decay_se_anti"
            ]
        );
        let (summary, reference) = unit_run();
        let v = measure(&spec, &time, &column, &summary, &reference).unwrap();
        assert_eq!(v.len(), 5);
        assert!((v[0] - period).abs() < 1e-9, "{v:?}");
        assert!((v[2] - (period / 1.25 - 1.0)).abs() < 1e-9, "{v:?}");
        assert!((v[3] - loss).abs() < 1e-9, "{v:?}");
        assert!(v[1] >= 0.0 && v[4] >= 0.0 && v[4] < 1e-6, "{v:?}");
        // A missing gauge is an error naming it.
        let bad = MetricSpec::DecayFit {
            gauges: vec!["a".into()],
            opposite: vec!["z".into()],
            name: None,
            from: 0.0,
            to: None,
            target: None,
        };
        let e = measure(&bad, &time, &column, &summary, &reference).unwrap_err();
        assert!(e.to_string().contains("no column z"), "{e}");
    }

    /// `AmplitudeDecay` turns the envelope's rate into the loss per the
    /// given period: an envelope losing 1 % per 1.2 s reads 0.01, over a
    /// window that starts late.
    #[test]
    fn amplitude_decay_reports_the_loss_per_period() {
        let (period, loss): (f64, f64) = (1.2, 0.01);
        let delta = -(1.0 - loss).ln() / period;
        let time: Vec<f64> = (0..=800).map(|k| k as f64 * 0.01).collect();
        let column = |_: &str| -> Result<Vec<f64>> {
            Ok(time.iter().map(|&t| 0.01 * (-delta * t).exp()).collect())
        };
        let spec = MetricSpec::AmplitudeDecay {
            probe: "mode1".into(),
            period,
            name: Some("late".into()),
            from: 4.0,
            to: None,
        };
        assert_eq!(
            spec.columns(),
            ["amplitude_decay_late", "amplitude_decay_se_late"]
        );
        let (summary, reference) = unit_run();
        let v = measure(&spec, &time, &column, &summary, &reference).unwrap();
        assert!((v[0] - loss).abs() < 1e-12, "{v:?}");
        assert!(v[1] >= 0.0 && v[1] < 1e-9, "{v:?}");
    }
}
