//! Reading a study file: parse it with the case files' messages
//! (`file:line:col: field: what is wrong`), load its base case, check the
//! metrics against the case's probes, and list the variants.

use super::schema::{MetricSpec, Study};
use super::variants::{expand, Variant};
use crate::case::load::{apply_overrides, locate, parse_ron};
use crate::case::schema::ProbeSpec;
use crate::case::{parse_case, Case};
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

/// A checked study, its base case and its variants.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    pub file: PathBuf,
    /// The study file's text (for locating fields in messages).
    pub text: String,
    pub study: Study,
    pub case_file: PathBuf,
    pub case_text: String,
    /// The base case with `output.vtk=false` and the study's `set` applied.
    pub base: Case,
    /// Overrides every variant starts from (`output.vtk=false`, then `set`).
    pub common: Vec<String>,
    pub variants: Vec<Variant>,
}

impl LoadedStudy {
    /// `file:line:col` of a dotted path in the study file.
    pub fn at(&self, path: &str) -> String {
        at(&self.file, &self.text, path)
    }
}

fn at(file: &Path, text: &str, path: &str) -> String {
    match locate(text, path) {
        Some((l, c)) => format!("{}:{l}:{c}", file.display()),
        None => file.display().to_string(),
    }
}

/// Reads and checks a study file.
pub fn load_study(file: &Path) -> Result<LoadedStudy> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("cannot read study file {}", file.display()))?;
    let study: Study = parse_ron(&text, &file.display().to_string(), "study")?;
    let here = |path: &str| at(file, &text, path);

    let case_file = file.parent().unwrap_or(Path::new("")).join(&study.case);
    let case_text = std::fs::read_to_string(&case_file).map_err(|e| {
        anyhow!(
            "{}: case: cannot read case file {} (the path is relative to the study file): {e}",
            here("case"),
            case_file.display()
        )
    })?;
    let case = parse_case(&case_text, &case_file.display().to_string())?;

    // Frames off unless the study turns them on: a study is many runs.
    let mut common = vec!["output.vtk=false".to_string()];
    let mut base = apply_overrides(&case, &common).context("internal: output.vtk")?;
    for (k, item) in study.set.iter().enumerate() {
        base = apply_overrides(&base, std::slice::from_ref(item))
            .map_err(|e| anyhow!("{}: set.{k}: {e:#}", here(&format!("set.{k}"))))?;
        common.push(item.clone());
    }

    let variants =
        expand(&study).map_err(|(path, msg)| anyhow!("{}: {path}: {msg}", here(&path)))?;
    check_metrics(&study, &base)
        .map_err(|(path, msg)| anyhow!("{}: {path}: {msg}", here(&path)))?;
    Ok(LoadedStudy {
        file: file.to_path_buf(),
        text,
        study,
        case_file,
        case_text,
        base,
        common,
        variants,
    })
}

/// Each metric names a probe of the right kind, and no two metrics fill the
/// same column.
fn check_metrics(study: &Study, base: &Case) -> Result<(), (String, String)> {
    if study.metrics.is_empty() {
        return Err((
            "metrics".into(),
            "is empty: name at least one metric, e.g. metrics: [Period(gauge: \"left_wall\"), WallTime]".into(),
        ));
    }
    let probes = &base.output.probes;
    let name = |p: &ProbeSpec| match p {
        ProbeSpec::Pressure { name, .. }
        | ProbeSpec::WaterHeight { name, .. }
        | ProbeSpec::Front { name, .. }
        | ProbeSpec::MaxSpeed { name }
        | ProbeSpec::KineticEnergy { name }
        | ProbeSpec::MechanicalEnergy { name }
        | ProbeSpec::EnergyWork { name, .. }
        | ProbeSpec::ModeAmplitude { name, .. } => name.clone(),
    };
    let names: Vec<String> = probes.iter().map(name).collect();
    let mut columns = std::collections::HashSet::new();
    for (k, m) in study.metrics.iter().enumerate() {
        if let MetricSpec::DecayFit { gauges, .. } = m {
            if gauges.is_empty() {
                return Err((
                    format!("metrics.{k}.gauges"),
                    "is empty: name at least one WaterHeight gauge, e.g. gauges: [\"left_wall\"]"
                        .into(),
                ));
            }
        }
        for (g, wanted) in m.probes().into_iter().enumerate() {
            let path = match m {
                MetricSpec::Period { .. } | MetricSpec::Decay { .. } => {
                    format!("metrics.{k}.gauge")
                }
                MetricSpec::DecayFit { gauges, .. } if g < gauges.len() => {
                    format!("metrics.{k}.gauges.{g}")
                }
                MetricSpec::DecayFit { gauges, .. } => {
                    format!("metrics.{k}.opposite.{}", g - gauges.len())
                }
                _ => format!("metrics.{k}.probe"),
            };
            let Some(probe) = probes.iter().find(|p| name(p) == wanted) else {
                return Err((
                    path,
                    format!(
                        "the case has no probe `{wanted}`; its probes are: {}",
                        if names.is_empty() {
                            "(none)".to_string()
                        } else {
                            names.join(", ")
                        }
                    ),
                ));
            };
            let kind_ok = match m {
                MetricSpec::Hydrostatic { .. } => matches!(probe, ProbeSpec::Pressure { .. }),
                MetricSpec::MaxSpeed { .. } | MetricSpec::MeanSpeed { .. } => {
                    matches!(probe, ProbeSpec::MaxSpeed { .. })
                }
                MetricSpec::EnergyDecayFit { .. } => {
                    matches!(probe, ProbeSpec::KineticEnergy { .. })
                }
                MetricSpec::EnergyRise { .. } => {
                    matches!(probe, ProbeSpec::MechanicalEnergy { .. })
                }
                MetricSpec::AmplitudeDecay { .. } => {
                    matches!(probe, ProbeSpec::ModeAmplitude { .. })
                }
                _ => true,
            };
            if !kind_ok {
                let kind = match m {
                    MetricSpec::Hydrostatic { .. } => "Pressure",
                    MetricSpec::EnergyDecayFit { .. } => "KineticEnergy",
                    MetricSpec::EnergyRise { .. } => "MechanicalEnergy",
                    MetricSpec::AmplitudeDecay { .. } => "ModeAmplitude",
                    _ => "MaxSpeed",
                };
                return Err((path, format!("probe `{wanted}` is not a {kind} probe; add one to the case, e.g. {kind}(name: ...)")));
            }
            if let MetricSpec::AmplitudeDecay { period, .. } = m {
                if !(period.is_finite() && *period > 0.0) {
                    return Err((
                        format!("metrics.{k}.period"),
                        format!("{period} is not a period: give the wave's period in seconds, e.g. 1.1818"),
                    ));
                }
            }
            if let MetricSpec::ValueAt { time, .. } = m {
                if !(time.is_finite() && *time >= 0.0) {
                    return Err((
                        format!("metrics.{k}.time"),
                        format!(
                            "{time} is not a time of the run: give a time in seconds, 0 or more"
                        ),
                    ));
                }
            }
            let (from, to) = m.window();
            if !(from.is_finite() && from >= 0.0 && to > from) {
                return Err((
                    format!("metrics.{k}"),
                    format!("the window from {from} to {to} s is empty or negative: give 0 <= from < to"),
                ));
            }
        }
        for c in m.columns() {
            if !columns.insert(c.clone()) {
                return Err((
                    format!("metrics.{k}"),
                    format!("column `{c}` is filled by an earlier metric too"),
                ));
            }
        }
    }
    Ok(())
}
