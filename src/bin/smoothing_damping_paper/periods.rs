//! The decay period by period (`--table NAME --periods PROBE`): each
//! variant's `ModeAmplitude` column averaged over whole periods from
//! `--from`, and the loss from each period to the next. Why period means:
//! the probe is the amplitude at every instant, but a run whose frequency
//! is not quite linear theory's shows it with a small ripple at twice the
//! wave's frequency, which a whole period's mean removes.

use super::budget::period_means;
use super::{read_study, Row};
use anyhow::{bail, Context, Result};
use mpsbem::output::{plot_xy, read_csv, write_atomic, Series};
use std::fmt::Write as _;
use std::path::Path;

/// One variant's period means [m] and the loss into each next period.
struct Periods {
    variant: String,
    means: Vec<(f64, f64)>,
}

impl Periods {
    /// `(centre of the later period [s], 1 − mean_k+1 / mean_k)`.
    fn losses(&self) -> Vec<(f64, f64)> {
        self.means
            .windows(2)
            .map(|w| (w[1].0, 1.0 - w[1].1 / w[0].1))
            .collect()
    }
}

fn read(dir: &Path, variant: &str, probe: &str, from: f64, period: f64) -> Result<Periods> {
    let file = dir.join(variant).join("probes.csv");
    let (names, data) = read_csv(&file)?;
    let k = names.iter().position(|n| n == probe).with_context(|| {
        format!(
            "{} has no column `{probe}` (a ModeAmplitude probe)",
            file.display()
        )
    })?;
    let t: Vec<f64> = data.iter().map(|d| d[0]).collect();
    let a: Vec<f64> = data.iter().map(|d| d[k]).collect();
    Ok(Periods {
        variant: variant.to_string(),
        means: period_means(&t, &a, from, period),
    })
}

/// Writes `NAME.md` (the loss into each period, per cent, one row per
/// variant, with the first and last period means), `NAME.csv` (variant,
/// period centre, mean amplitude, loss) and `NAME.png` (loss against time).
pub fn write_periods(
    study: &Path,
    probe: &str,
    from: f64,
    period: f64,
    out: &Path,
    name: &str,
) -> Result<()> {
    let rows: Vec<Row> = read_study(&study.join("study.csv"))?;
    let mut runs = Vec::new();
    for r in &rows {
        let v = r
            .get("variant")
            .context("study.csv has no variant column")?;
        if r.get("error").is_some_and(|e| !e.is_empty()) {
            continue;
        }
        runs.push(read(study, v, probe, from, period)?);
    }
    if runs.is_empty() {
        bail!("no variant of {} ran without an error", study.display());
    }
    let most = runs.iter().map(|r| r.means.len()).max().unwrap_or(0);
    let mut md = String::new();
    writeln!(
        md,
        "Mode amplitude `{probe}` averaged over whole periods of {period} s from {from} s; loss from each period into the next [%].\n"
    )?;
    write!(md, "| variant | first [mm] | last [mm] |")?;
    for k in 2..=most {
        write!(md, " {k} |")?;
    }
    writeln!(md)?;
    writeln!(
        md,
        "|---|---:|---:|{}",
        "---:|".repeat(most.saturating_sub(1))
    )?;
    let mut csv = String::from("variant,time,amplitude,loss\n");
    let mut series = Vec::new();
    for r in &runs {
        let first = r.means.first().map_or(f64::NAN, |m| m.1);
        let last = r.means.last().map_or(f64::NAN, |m| m.1);
        write!(
            md,
            "| {} | {:.3} | {:.3} |",
            r.variant,
            1e3 * first,
            1e3 * last
        )?;
        let losses = r.losses();
        for (_, l) in &losses {
            write!(md, " {:.2} |", 100.0 * l)?;
        }
        for _ in losses.len() + 1..most {
            write!(md, " |")?;
        }
        writeln!(md)?;
        for (k, (t, a)) in r.means.iter().enumerate() {
            let loss = if k == 0 { f64::NAN } else { losses[k - 1].1 };
            writeln!(csv, "{},{t:.4},{a:.6e},{loss:.6e}", r.variant)?;
        }
        series.push(Series::line(
            &r.variant,
            losses.iter().map(|&(t, l)| (t, 100.0 * l)).collect(),
        ));
    }
    write_atomic(&out.join(format!("{name}.md")), md.as_bytes())?;
    write_atomic(&out.join(format!("{name}.csv")), csv.as_bytes())?;
    let title = Path::new(name)
        .file_name()
        .map_or(name.into(), |n| n.to_string_lossy());
    plot_xy(
        &out.join(format!("{name}.png")),
        &format!("{title}: mode amplitude lost per period"),
        "time [s] (centre of the period)",
        "loss into the period [%]",
        &series,
    )
}
