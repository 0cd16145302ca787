//! `papers/smoothing_damping/`: the plots and table of the smoothing study
//! (`mpsbem study studies/smoothing_damping.ron`), from its output
//! directory: `decay.png` (decay per period against smoothing passes, one
//! line per PPE source), `period.png` (period error, likewise),
//! `elevation.png` (the left-wall elevation against time for each number
//! of passes with one source: the report's Fig. 7 in the report's form)
//! and `table.md`.
//!
//! Period and decay are measured here on the antisymmetric part of the two
//! wall gauges, `(η_left − η_right)/2`, from 0.2 s to the end (the study's
//! own columns use the left gauge alone): the divergence-only sources lose
//! volume, and the falling mean level of a single gauge hides its
//! oscillation from the mean-crossing detector, while the mode-1 wave is
//! antisymmetric and the level change is not. The level change (the mean
//! of the two gauges, end minus start) is a column of its own.
//!
//! `cargo run --release --bin smoothing_damping_paper -- [--study DIR] [--source NAME] [--out DIR]`
//! (defaults `out/smoothing_damping`, `Mixed(gamma: 0.01)`,
//! `papers/smoothing_damping`).
//!
//! Both are also measured by the least-squares fit of a damped cosine to
//! every sample of the window (`mpsbem::study::fit`), with standard errors;
//! the crest ratios of two or three periods scatter by about ±0.5 % per
//! period, the fit's error bars say how far its numbers can be trusted.
//!
//! With `--table NAME` it only measures every variant of any standing-wave
//! study (the refinement, 3D and strong-smoothing studies) the same way
//! and writes `NAME.md` and `NAME.csv` (window, fitted period error and
//! decay per period with standard errors, crest-ratio decay, level change,
//! residual, wall time, amplitude of each whole period; with a `kinetic`
//! column, the decay from the kinetic energy's fit too,
//! `mpsbem::study::fit::fit_energy`), `NAME_amplitudes.csv`
//! and `NAME_amplitude.png` (those amplitudes against time); with
//! `--x COLUMN` also `NAME.png`, the fitted decay (± one standard error)
//! against that study column.
//!
//! `--gauges L1,L2/R1,R2` picks the gauge columns averaged on each side
//! (default `left_wall/right_wall`; the 3D slab has one gauge per particle
//! column, `left_y1,..,left_y4/right_y1,..,right_y4`), and `--from`/`--to`
//! the window [s] (default 0.2 s to the end).
//!
//! `--table NAME --periods PROBE` writes `NAME.md`, `NAME.csv` and
//! `NAME.png` instead: each variant's loss of a `ModeAmplitude` column
//! from each whole period to the next (`periods.rs`).
//!
//! `--transfer NAME` writes `NAME.md` and `NAME.png` from the 2D and 3D
//! refinement studies' tables kept in `--out` (`transfer.rs`).
//!
//! `--table NAME --budget WAVE:STILL,...` writes `NAME.md` instead: for
//! each wave variant, where its energy went against a still twin (the
//! energy columns of `mps::energy_ledger`, `budget.rs`); variants may be
//! named by their number (`00:01`).

mod budget;
mod measure;
mod periods;
mod transfer;

use anyhow::{bail, Context, Result};
use clap::Parser;
use measure::{measure, Gauges, Measured, TARGET};
use mpsbem::output::csv::split_line;
use mpsbem::output::{plot_xy, write_atomic, Series};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const PASSES: &str = "mps.pressure_smoothing.passes";
const SOURCE: &str = "mps.source";

/// One row of `study.csv`, by column name.
type Row = BTreeMap<String, String>;

fn read_study(path: &Path) -> Result<Vec<Row>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header = split_line(lines.next().context("study.csv is empty")?);
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| header.iter().cloned().zip(split_line(l)).collect())
        .collect())
}

fn number(row: &Row, key: &str) -> Option<f64> {
    row.get(key).and_then(|v| v.parse().ok())
}

/// `L1,L2/R1,R2` → the two gauge groups.
fn parse_gauges(spec: &str) -> Result<(Vec<String>, Vec<String>)> {
    let (l, r) = spec.split_once('/').with_context(|| {
        format!("--gauges `{spec}`: give LEFT/RIGHT, e.g. left_wall/right_wall")
    })?;
    let list = |s: &str| -> Vec<String> {
        s.split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect()
    };
    let (l, r) = (list(l), list(r));
    if l.is_empty() || r.is_empty() {
        bail!("--gauges `{spec}`: both sides need at least one gauge");
    }
    Ok((l, r))
}

fn pct(v: &Result<f64, String>, sign: bool) -> String {
    match v {
        Ok(v) if sign => format!("{:+.2} %", 100.0 * v),
        Ok(v) => format!("{:.2} %", 100.0 * v),
        Err(_) => "no oscillation".into(),
    }
}

/// Fitted period error and decay per period, "± se" in per cent.
fn fit_cells(m: &Measured) -> (String, String) {
    match &m.fit {
        Ok(f) => (
            format!(
                "{:+.2} ± {:.2} %",
                100.0 * (f.period() / TARGET - 1.0),
                100.0 * f.period_se() / TARGET
            ),
            format!(
                "{:.2} ± {:.2} %",
                100.0 * f.decay_per_period(),
                100.0 * f.decay_per_period_se()
            ),
        ),
        Err(e) => (format!("fit failed: {e}"), "—".into()),
    }
}

/// Regenerates papers/smoothing_damping/ from the output directory of a
/// smoothing study (`mpsbem study studies/smoothing_damping.ron`).
///
/// Measures period and decay of every variant on the antisymmetric part of
/// the two wall gauges (crest ratios and a least-squares damped-cosine fit)
/// and writes decay.png, period.png, elevation.png and table.md. With
/// --table NAME it measures any standing-wave study the same way and writes
/// NAME.md, NAME.csv, NAME_amplitudes.csv, NAME_amplitude.png (and NAME.png
/// with --x). It reads existing runs only; it does not run the solver.
#[derive(Parser)]
#[command(args_override_self = true)]
struct Cli {
    /// The study's output directory (holds study.csv and one directory per
    /// variant).
    #[arg(long, value_name = "DIR", default_value = "out/smoothing_damping")]
    study: PathBuf,
    /// Where the figures and tables go.
    #[arg(long, value_name = "DIR", default_value = "papers/smoothing_damping")]
    out: PathBuf,
    /// The PPE source whose elevation against time elevation.png shows.
    #[arg(long, value_name = "NAME", default_value = "Mixed(gamma: 0.01)")]
    source: String,
    /// Only measure every variant and write NAME.md, NAME.csv,
    /// NAME_amplitudes.csv and NAME_amplitude.png.
    #[arg(long, value_name = "NAME")]
    table: Option<String>,
    /// With --table: also NAME.png, the fitted decay against this study.csv
    /// column.
    #[arg(long, value_name = "COLUMN")]
    x: Option<String>,
    /// With --x: one line per value of this study.csv column (another
    /// swept parameter, e.g. spacing), instead of one line through every
    /// variant.
    #[arg(long, value_name = "COLUMN", requires = "x")]
    by: Option<String>,
    /// Gauge columns averaged on each side, LEFT/RIGHT with comma-separated
    /// names (3D slab: left_y1,..,left_y4/right_y1,..,right_y4).
    #[arg(
        long,
        value_name = "L1,L2/R1,R2",
        default_value = "left_wall/right_wall"
    )]
    gauges: String,
    /// Start of the measuring window [s].
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 0.2,
        allow_negative_numbers = true
    )]
    from: f64,
    /// End of the measuring window [s] (default the end of the run).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    to: Option<f64>,
    /// With --table: instead of measuring, write NAME.md, where
    /// each wave variant's energy went against its still twin (variant
    /// directories of --study, WAVE:STILL,...; see `budget.rs`).
    #[arg(long, value_name = "WAVE:STILL,...", requires = "table")]
    budget: Option<String>,
    /// With --table: instead of measuring, write NAME.md, NAME.csv and
    /// NAME.png, the loss per period of this ModeAmplitude column for each
    /// variant (`periods.rs`), periods counted from --from.
    #[arg(
        long,
        value_name = "PROBE",
        requires = "table",
        conflicts_with = "budget"
    )]
    periods: Option<String>,
    /// Instead of measuring, write NAME.md and NAME.png in --out: the 2D
    /// and 3D slab decay over periods 1-3 against L/l0, from the studies'
    /// tables kept there (`transfer.rs`).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["table", "budget", "periods"])]
    transfer: Option<String>,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

fn run(cli: Cli) -> Result<()> {
    let (study, out, shown) = (cli.study, cli.out, cli.source);
    let (table_only, x_column, by) = (cli.table, cli.x, cli.by);
    let (left, right) = parse_gauges(&cli.gauges)?;
    let gauges = Gauges {
        left,
        right,
        from: cli.from,
        to: cli.to.unwrap_or(f64::INFINITY),
    };
    if !(gauges.from >= 0.0 && gauges.to > gauges.from) {
        bail!(
            "the window --from {} --to {} is empty: give 0 <= from < to",
            gauges.from,
            gauges.to
        );
    }
    std::fs::create_dir_all(&out)?;
    if let Some(name) = &cli.transfer {
        return transfer::write_transfer(&out, &out, name);
    }
    if let (Some(spec), Some(name)) = (&cli.budget, &table_only) {
        let pairs = budget::parse_pairs(spec)?;
        return budget::write_budget(&study, &pairs, gauges.from, TARGET, &out, name);
    }
    if let (Some(probe), Some(name)) = (&cli.periods, &table_only) {
        return periods::write_periods(&study, probe, gauges.from, TARGET, &out, name);
    }
    let rows = read_study(&study.join("study.csv"))?;
    let mut measured = Vec::new();
    for r in &rows {
        let name = r
            .get("variant")
            .context("study.csv has no variant column")?;
        measured.push(measure(&study.join(name).join("probes.csv"), &gauges)?);
    }
    if let Some(name) = table_only {
        let x = x_column.as_deref().map(|col| XAxis {
            column: col,
            by: by.as_deref(),
        });
        return write_table(&out, &name, &rows, &measured, &gauges, x);
    }
    write_smoothing(&out, &shown, &rows, &measured)
}

/// `--x COLUMN [--by COLUMN]`: the fitted decay against one study.csv
/// column, one line per value of another.
#[derive(Clone, Copy)]
struct XAxis<'a> {
    column: &'a str,
    by: Option<&'a str>,
}

/// `--table NAME`: `NAME.md`, `NAME.csv`, and with `--x` `NAME.png`.
fn write_table(
    out: &Path,
    name: &str,
    rows: &[Row],
    measured: &[Measured],
    g: &Gauges,
    x_axis: Option<XAxis>,
) -> Result<()> {
    let mut md = String::new();
    writeln!(
        md,
        "Gauges {} / {}, antisymmetric part; window as listed.\n",
        g.left.join(","),
        g.right.join(",")
    )?;
    writeln!(
        md,
        "| variant | window | period error (fit) | decay per period (fit) | decay per period (energy fit) | decay (crest ratios) | level change to window end | residual RMS | wall s | amplitude per period [mm] |"
    )?;
    writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---:|---|")?;
    let mut amp_csv = String::from("variant,t_mid,amplitude\n");
    let mut amp_lines = Vec::new();
    let mut csv = String::from(
        "variant,from,to,fit_period,fit_period_se,fit_period_error,fit_decay,fit_decay_se,\
         fit_amplitude,fit_residual_rms,fit_residual_lag1,crest_period_error,crest_decay,\
         level_change,wall_seconds,steps,energy_period,energy_decay,energy_decay_se\n",
    );
    let plain =
        |r: &Row, k: &str, d: usize| number(r, k).map_or("—".into(), |v| format!("{v:.d$}"));
    let num = |v: Option<f64>| v.map_or("NaN".into(), |v| format!("{v}"));
    let mut points = Vec::new();
    for (r, m) in rows.iter().zip(measured) {
        let variant = r.get("variant").map_or("", |v| v);
        let (pe, de) = fit_cells(m);
        let rms = m
            .fit
            .as_ref()
            .map_or("—".into(), |f| format!("{:.2} mm", 1e3 * f.residual_rms));
        let energy = match &m.energy {
            None => "—".to_string(),
            Some(Ok(f)) => format!(
                "{:.2} ± {:.2} %",
                100.0 * f.decay_per_period(),
                100.0 * f.decay_per_period_se()
            ),
            Some(Err(e)) => format!("fit failed: {e}"),
        };
        writeln!(
            md,
            "| {variant} | {:.1}–{:.1} s | {pe} | {de} | {energy} | {} | {:+.1} mm | {rms} | {} | {} |",
            m.span.0,
            m.span.1,
            pct(&m.decay, false),
            1e3 * m.level_change,
            plain(r, "wall_seconds", 0),
            m.amplitudes
                .iter()
                .map(|(_, a)| format!("{:.2}", 1e3 * a))
                .collect::<Vec<_>>()
                .join(", "),
        )?;
        for (tm, a) in &m.amplitudes {
            writeln!(amp_csv, "{variant},{tm},{a}")?;
        }
        amp_lines.push(Series::line(
            variant,
            m.amplitudes.iter().map(|&(tm, a)| (tm, 1e3 * a)).collect(),
        ));
        let f = m.fit.as_ref().ok();
        let ef = m.energy.as_ref().and_then(|e| e.as_ref().ok());
        let cells = [
            num(Some(m.span.0)),
            num(Some(m.span.1)),
            num(f.map(|f| f.period())),
            num(f.map(|f| f.period_se())),
            num(f.map(|f| f.period() / TARGET - 1.0)),
            num(f.map(|f| f.decay_per_period())),
            num(f.map(|f| f.decay_per_period_se())),
            num(f.map(|f| f.amplitude)),
            num(f.map(|f| f.residual_rms)),
            num(f.map(|f| f.residual_lag1)),
            num(m.period_error.as_ref().ok().copied()),
            num(m.decay.as_ref().ok().copied()),
            num(Some(m.level_change)),
            num(number(r, "wall_seconds")),
            num(number(r, "steps")),
            num(ef.map(|f| f.period())),
            num(ef.map(|f| f.decay_per_period())),
            num(ef.map(|f| f.decay_per_period_se())),
        ];
        writeln!(csv, "{variant},{}", cells.join(","))?;
        if let (Some(ax), Some(f)) = (x_axis, f) {
            if let Some(x) = number(r, ax.column) {
                let group = ax
                    .by
                    .map(|b| format!("{b}={}", r.get(b).map_or("?", |v| v)))
                    .unwrap_or_else(|| "fit".into());
                points.push((group, x, f.decay_per_period(), f.decay_per_period_se()));
            }
        }
    }
    write_atomic(&out.join(format!("{name}.md")), md.as_bytes())?;
    write_atomic(&out.join(format!("{name}.csv")), csv.as_bytes())?;
    write_atomic(
        &out.join(format!("{name}_amplitudes.csv")),
        amp_csv.as_bytes(),
    )?;
    plot_xy(
        &out.join(format!("{name}_amplitude.png")),
        "Standing wave: amplitude of the antisymmetric part, period by period",
        "t [s] (middle of each period)",
        "amplitude [mm]",
        &amp_lines,
    )?;
    if let Some(ax) = x_axis {
        // Groups in the order they first appear.
        let mut groups: Vec<&str> = Vec::new();
        for (g, ..) in &points {
            if !groups.contains(&g.as_str()) {
                groups.push(g);
            }
        }
        let at = |group: &str, k: f64| -> Vec<(f64, f64)> {
            points
                .iter()
                .filter(|(g, ..)| g == group)
                .map(|&(_, x, d, se)| (x, 100.0 * (d + k * se)))
                .collect()
        };
        let mut series = Vec::new();
        for g in &groups {
            series.push(Series::line(g, at(g, 0.0)));
            series.push(Series::markers(&format!("{g} + 1 s.e."), at(g, 1.0)));
            series.push(Series::markers(&format!("{g} − 1 s.e."), at(g, -1.0)));
        }
        plot_xy(
            &out.join(format!("{name}.png")),
            &format!(
                "Standing wave: fitted decay per period against {}",
                ax.column
            ),
            ax.column,
            "decay per period [%] (fit, ± one standard error)",
            &series,
        )?;
    }
    print!("{md}");
    Ok(())
}

/// The smoothing study: `decay.png`, `period.png`, `elevation.png`, `table.md`.
fn write_smoothing(out: &Path, shown: &str, rows: &[Row], measured: &[Measured]) -> Result<()> {
    // Sources in the order they first appear.
    let mut sources: Vec<String> = Vec::new();
    for r in rows {
        let s = r.get(SOURCE).cloned().unwrap_or_default();
        if !sources.contains(&s) {
            sources.push(s);
        }
    }
    let mut decay = Vec::new();
    let mut period = Vec::new();
    for s in &sources {
        let pick = |f: &dyn Fn(&Measured) -> Option<f64>| -> Vec<(f64, f64)> {
            rows.iter()
                .zip(measured)
                .filter(|(r, _)| r.get(SOURCE) == Some(s))
                .filter_map(|(r, m)| Some((number(r, PASSES)?, 100.0 * f(m)?)))
                .collect()
        };
        decay.push(Series::line(
            s,
            pick(&|m| m.fit.as_ref().ok().map(|f| f.decay_per_period())),
        ));
        period.push(Series::line(
            s,
            pick(&|m| m.fit.as_ref().ok().map(|f| f.period() / TARGET - 1.0)),
        ));
    }
    plot_xy(
        &out.join("decay.png"),
        "Standing wave (L/l0 = 100): decay per period (fit) against pressure smoothing",
        "smoothing passes (weight 0.5 each)",
        "decay per period [%]",
        &decay,
    )?;
    plot_xy(
        &out.join("period.png"),
        "Standing wave (L/l0 = 100): period error (fit) against pressure smoothing",
        "smoothing passes (weight 0.5 each)",
        "period error [%] (T / 1.1818 s − 1)",
        &period,
    )?;

    // The left-wall elevation of one source at each number of passes.
    let mut lines = Vec::new();
    for (r, m) in rows.iter().zip(measured) {
        if r.get(SOURCE).map(String::as_str) == Some(shown) {
            let passes = r.get(PASSES).cloned().unwrap_or_default();
            lines.push(Series::line(&format!("{passes} passes"), m.left.clone()));
        }
    }
    plot_xy(
        &out.join("elevation.png"),
        &format!("Left-wall elevation, source {shown}, by smoothing passes"),
        "t [s]",
        "η − h at the left wall [mm]",
        &lines,
    )?;

    let mut md = String::new();
    writeln!(
        md,
        "| source | passes | period error (fit) | decay per period (fit) | decay (crest ratios) | level change | max speed / sqrt(gh) | PPE it | wall s |"
    )?;
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|")?;
    let plain =
        |r: &Row, k: &str, d: usize| number(r, k).map_or("—".into(), |v| format!("{v:.d$}"));
    for s in &sources {
        for (r, m) in rows
            .iter()
            .zip(measured)
            .filter(|(r, _)| r.get(SOURCE) == Some(s))
        {
            let (pe, de) = fit_cells(m);
            writeln!(
                md,
                "| {s} | {} | {pe} | {de} | {} | {:+.1} mm | {} | {} | {} |",
                r.get(PASSES).map_or("", |v| v),
                pct(&m.decay, false),
                1e3 * m.level_change,
                plain(r, "max_speed_sqrt_gh_max_speed", 3),
                plain(r, "mean_ppe_iterations", 1),
                plain(r, "wall_seconds", 0),
            )?;
        }
    }
    write_atomic(&out.join("table.md"), md.as_bytes())?;
    println!(
        "wrote decay.png, period.png, elevation.png, table.md in {}",
        out.display()
    );
    print!("{md}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};
    use std::path::Path;

    fn parse(args: &str) -> Cli {
        Cli::try_parse_from(std::iter::once("smoothing_damping_paper").chain(args.split(' ')))
            .unwrap()
    }

    /// The defaults of the doc comment and the command lines of
    /// papers/smoothing_damping/README.md.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        let cli = Cli::try_parse_from(["smoothing_damping_paper"]).unwrap();
        assert_eq!(cli.study, Path::new("out/smoothing_damping"));
        assert_eq!(cli.out, Path::new("papers/smoothing_damping"));
        assert_eq!(cli.source, "Mixed(gamma: 0.01)");
        assert_eq!(
            (cli.table, cli.x, cli.by, cli.from, cli.to),
            (None, None, None, 0.2, None)
        );
        assert_eq!(cli.gauges, "left_wall/right_wall");
        let cli = parse("--study out/decay3d --table decay_3d_columns_6s --to 6.0 --gauges left_y1,left_y2,left_y3,left_y4/right_y1,right_y2,right_y3,right_y4");
        assert_eq!(cli.study, Path::new("out/decay3d"));
        assert_eq!(cli.table.as_deref(), Some("decay_3d_columns_6s"));
        assert_eq!(cli.to, Some(6.0));
        assert!(cli.gauges.starts_with("left_y1,"));
        let cli =
            parse("--study out/smooth50 --table smoothing_50 --x mps.pressure_smoothing.passes");
        assert_eq!(cli.x.as_deref(), Some("mps.pressure_smoothing.passes"));
        let cli = parse(
            "--study out/shift_strength --table shifting_strength --x mps.shifting --by spacing",
        );
        assert_eq!(cli.by.as_deref(), Some("spacing"));
        // --by needs --x.
        assert!(Cli::try_parse_from(["smoothing_damping_paper", "--by", "spacing"]).is_err());
        // A repeated flag: the last one counts, as before clap.
        assert_eq!(parse("--from 1 --from 0.5").from, 0.5);
        assert_eq!(
            parse("--transfer transfer_3d").transfer.as_deref(),
            Some("transfer_3d")
        );
        assert!(parse_err("--transfer a --table b"));
    }

    fn parse_err(args: &str) -> bool {
        Cli::try_parse_from(std::iter::once("smoothing_damping_paper").chain(args.split(' ')))
            .is_err()
    }
}
