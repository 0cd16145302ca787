//! Where a standing wave's energy goes (`--budget WAVE:STILL,...`): the
//! energy columns of a wave run (`KineticEnergy`, `MechanicalEnergy` and
//! the `EnergyWork` rows of `mps::energy_ledger`) minus those of its still
//! twin, the same options with a flat surface.
//!
//! Why the twin: the still tank's own rows are far larger than the wave's
//! (at L/l0 = 100 the shift lifts still water by about 0.1–0.25 J/s and
//! the pressure takes it back, against a wave energy of 0.25 J), and the
//! same in both runs, so the difference is the wave's part. Why period
//! means: the wave's energy swings between the rows within each period
//! (the pressure row carries the potential energy of the displaced
//! surface), so each difference is averaged over whole periods and the
//! table gives the change from the first period to the last.

use anyhow::{bail, Context, Result};
use mpsbem::output::{read_csv, write_atomic};
use std::fmt::Write as _;
use std::path::Path;

/// The energy columns a budget reports, in this order when present.
const COLUMNS: [&str; 8] = [
    "mechanical",
    "kinetic",
    "viscosity",
    "gravity",
    "pressure",
    "collision",
    "shifting",
    "walls",
];

/// One run's samples: times and the present energy columns.
struct Run {
    time: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

fn read(path: &Path) -> Result<Run> {
    let (names, data) = read_csv(path)?;
    let time = data.iter().map(|d| d[0]).collect();
    let columns = COLUMNS
        .iter()
        .filter_map(|c| {
            let k = names.iter().position(|n| n == c)?;
            Some((c.to_string(), data.iter().map(|d| d[k]).collect()))
        })
        .collect();
    Ok(Run { time, columns })
}

/// Means of `v` over whole periods `[from + kT, from + (k+1)T)` within
/// the samples, with each window's centre.
pub(crate) fn period_means(t: &[f64], v: &[f64], from: f64, period: f64) -> Vec<(f64, f64)> {
    let end = t.last().copied().unwrap_or(from);
    let mut out = Vec::new();
    let mut a = from;
    while a + period <= end + 1e-9 {
        let b = a + period;
        let (s, n) = t
            .iter()
            .zip(v)
            .filter(|(&ti, _)| ti >= a && ti < b)
            .fold((0.0, 0usize), |(s, n), (_, &x)| (s + x, n + 1));
        if n > 0 {
            out.push((0.5 * (a + b), s / n as f64));
        }
        a = b;
    }
    out
}

/// One pair's row: per column, the change of the period mean of
/// `wave − still` from the first whole period to the last [mJ], and the
/// still run's own change of that column per second [mJ/s].
struct PairRow {
    wave: String,
    span: (f64, f64),
    changes: Vec<(String, f64, f64)>,
}

/// A variant directory of `study` by its full name or by its number
/// (`03` for `03_shifting_5.0`).
fn resolve(study: &Path, name: &str) -> Result<String> {
    if study.join(name).is_dir() {
        return Ok(name.to_string());
    }
    let prefix = format!("{name}_");
    let mut found: Vec<String> = std::fs::read_dir(study)
        .with_context(|| format!("reading {}", study.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&prefix))
        .collect();
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => bail!(
            "--budget: {} has no variant `{name}` (give a variant directory or its number)",
            study.display()
        ),
        _ => bail!("--budget: `{name}` names several variants: {found:?}"),
    }
}

fn pair(study: &Path, wave: &str, still: &str, from: f64, period: f64) -> Result<PairRow> {
    let (wave, still) = (&resolve(study, wave)?, &resolve(study, still)?);
    let w = read(&study.join(wave).join("probes.csv"))?;
    let s = read(&study.join(still).join("probes.csv"))?;
    let n = w.time.len().min(s.time.len());
    if n < 2 || w.time[..n] != s.time[..n] {
        bail!("{wave} and {still} are not sampled at the same times: a budget pairs runs of the same case and output interval");
    }
    let t = &w.time[..n];
    let mut changes = Vec::new();
    let mut span = (f64::NAN, f64::NAN);
    for (name, wv) in &w.columns {
        let Some((_, sv)) = s.columns.iter().find(|(c, _)| c == name) else {
            continue;
        };
        let diff: Vec<f64> = wv[..n].iter().zip(&sv[..n]).map(|(a, b)| a - b).collect();
        let dm = period_means(t, &diff, from, period);
        let sm = period_means(t, &sv[..n], from, period);
        let (Some(first), Some(last)) = (dm.first(), dm.last()) else {
            bail!("{wave}: fewer than one whole period after {from} s");
        };
        if dm.len() < 2 {
            bail!("{wave}: fewer than two whole periods after {from} s");
        }
        span = (first.0, last.0);
        let still_rate = (sm[sm.len() - 1].1 - sm[0].1) / (last.0 - first.0);
        changes.push((name.clone(), 1e3 * (last.1 - first.1), 1e3 * still_rate));
    }
    if changes.is_empty() {
        bail!(
            "{wave}: no energy columns (kinetic, mechanical, EnergyWork rows) shared with {still}"
        );
    }
    Ok(PairRow {
        wave: wave.to_string(),
        span,
        changes,
    })
}

/// `WAVE:STILL,...` → the pairs.
pub fn parse_pairs(spec: &str) -> Result<Vec<(String, String)>> {
    spec.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|p| {
            let (w, s) = p.split_once(':').with_context(|| {
                format!("--budget `{p}`: give WAVE:STILL, two variant directories of the study")
            })?;
            Ok((w.trim().to_string(), s.trim().to_string()))
        })
        .collect()
}

/// Writes `NAME.md`: one table of wave-minus-still changes and one
/// of the still runs' own rates.
pub fn write_budget(
    study: &Path,
    pairs: &[(String, String)],
    from: f64,
    period: f64,
    out: &Path,
    name: &str,
) -> Result<()> {
    let rows = pairs
        .iter()
        .map(|(w, s)| pair(study, w, s, from, period))
        .collect::<Result<Vec<_>>>()?;
    let columns: Vec<String> = rows[0].changes.iter().map(|c| c.0.clone()).collect();
    // One cell per column: the wave-minus-still change (`still: false`) or
    // the still run's own rate.
    let cells = |r: &PairRow, still: bool| -> String {
        columns
            .iter()
            .map(|c| {
                r.changes
                    .iter()
                    .find(|x| &x.0 == c)
                    .map_or("—".into(), |x| {
                        format!("{:+.2}", if still { x.2 } else { x.1 })
                    })
            })
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let mut md = String::new();
    writeln!(
        md,
        "Change of the period mean of (wave − still) from the first whole period after {from} s to the last [mJ]:\n"
    )?;
    writeln!(
        md,
        "| wave run | periods centred | {} |",
        columns.join(" | ")
    )?;
    writeln!(md, "|---|---|{}", "---:|".repeat(columns.len()))?;
    for r in &rows {
        let (a, b) = r.span;
        writeln!(md, "| {} | {a:.2}–{b:.2} s | {} |", r.wave, cells(r, false))?;
    }
    writeln!(md, "\nThe still twins' own change per second [mJ/s]:\n")?;
    writeln!(md, "| still run of | {} |", columns.join(" | "))?;
    writeln!(md, "|---|{}", "---:|".repeat(columns.len()))?;
    for r in &rows {
        writeln!(md, "| {} | {} |", r.wave, cells(r, true))?;
    }
    let path = out.join(format!("{name}.md"));
    write_atomic(&path, md.as_bytes())?;
    println!("wrote {}", path.display());
    print!("{md}");
    Ok(())
}
