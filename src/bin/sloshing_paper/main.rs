//! `papers/sloshing/`: sloshing cases against what they must show.
//!
//! - `spheric10`: `cases2d/sloshing_spheric10.ron`, pressure history at the
//!   left-wall gauge at the still-water level, the impact of each period
//!   (time of the first rise above ρ g h₀/4 and the peak), minimum pressure.
//! - `baffle`: `cases2d/sloshing_baffle.ron` against the same tank without
//!   the baffle: wall elevation amplitude per period.
//! - `sway`: `cases2d/sloshing_sway.ron` against linear sloshing theory
//!   (`linear.rs`): elevation at the left wall, amplitude at the forcing
//!   frequency by least squares over the window after the ramp, for the
//!   defaults and the still-water options at l0 = 0.01 and 0.005 m
//!   (`SWAY_VARIANTS`; runs `sway`, `sway_still`, `sway_0.005`,
//!   `sway_still_0.005`).
//!
//! Each run writes to `out/sloshing_paper/<name>/`; `--reuse` skips a run
//! whose `summary.json` exists (re-analysis only). Figures, CSVs and
//! `results_<name>.json` go to `papers/sloshing/`.
//!
//! `cargo run --release --bin sloshing_paper -- [spheric10|baffle|sway|all] [--reuse] [--set path=value ...]`

mod linear;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Parser, ValueEnum};
use mpsbem::boundary::motion::Waveform;
use mpsbem::case::load::apply_overrides;
use mpsbem::case::preset::{pinned, Preset};
use mpsbem::case::{parse_case, Case, Setup};
use mpsbem::output::{plot_xy, read_csv, write_json, Series};
use mpsbem::sim::Simulation;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const RHO: f64 = 1000.0;
const G: f64 = 9.81;

/// Regenerates papers/sloshing/: sloshing cases against what they must show.
///
/// spheric10: the SPHERIC benchmark 10 wall-pressure impacts; baffle: wall
/// elevation with and without a baffle; sway: the wall elevation against
/// linear sloshing theory, defaults and still-water options at two
/// spacings. Each run (minutes) writes to out/sloshing_paper/<name>/;
/// figures, CSVs and results_<name>.json go to papers/sloshing/.
#[derive(Parser)]
struct Cli {
    /// Which cases to run, in order (default all).
    #[arg(value_enum, value_name = "CASE")]
    which: Vec<Which>,
    /// Re-analyse only: skip a run whose summary.json already exists in
    /// out/sloshing_paper/<name>/.
    #[arg(long)]
    reuse: bool,
    /// Override a case field for every run (repeatable), e.g. --set time.end=2.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum Which {
    /// SPHERIC benchmark 10: impact pressure at the left wall.
    Spheric10,
    /// The baffled tank against the same tank without the baffle.
    Baffle,
    /// Sway forcing against linear sloshing theory.
    Sway,
    /// spheric10, baffle and sway.
    All,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

struct Opts {
    reuse: bool,
    sets: Vec<String>,
}

fn run(cli: Cli) -> Result<()> {
    let mut which = Vec::new();
    for w in cli.which {
        match w {
            Which::All => which.extend([Which::Spheric10, Which::Baffle, Which::Sway]),
            w => which.push(w),
        }
    }
    if which.is_empty() {
        which.extend([Which::Spheric10, Which::Baffle, Which::Sway]);
    }
    let opts = Opts {
        reuse: cli.reuse,
        sets: cli.set,
    };
    let paper = root().join("papers/sloshing");
    std::fs::create_dir_all(&paper)?;
    for name in which {
        match name {
            Which::Spheric10 => spheric10(&paper, &opts)?,
            Which::Baffle => baffle(&paper, &opts)?,
            // `all` was expanded above.
            Which::Sway | Which::All => sway(&paper, &opts)?,
        }
    }
    Ok(())
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(case_file: &str, sets: &[String]) -> Result<Case> {
    let path = root().join(case_file);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let case = parse_case(&text, &path.display().to_string())?;
    apply_overrides(&case, &pinned(Preset::Classic, sets))
}

/// Runs a case (unless reusing) and returns the columns of its probes.csv.
fn run_case(case_file: &str, out_name: &str, opts: &Opts) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    run_case_with(case_file, out_name, opts, &[])
}

/// As [`run_case`], with `extra` overrides applied after the command line's.
fn run_case_with(
    case_file: &str,
    out_name: &str,
    opts: &Opts,
    extra: &[String],
) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let out = root().join("out/sloshing_paper").join(out_name);
    if !(opts.reuse && out.join("summary.json").exists()) {
        let sets: Vec<String> = opts.sets.iter().chain(extra).cloned().collect();
        let case = load(case_file, &sets)?;
        eprintln!("{out_name}: running {case_file} -> {}", out.display());
        let mut sim = Simulation::new(Setup::<2>::from_case(&case)?);
        let summary = sim.run(&out, true)?;
        eprintln!(
            "{out_name}: {} steps, {:.1} s wall, {} particles",
            summary.steps, summary.wall_seconds, summary.particles
        );
    } else {
        eprintln!("{out_name}: reusing {}", out.display());
    }
    read_csv(&out.join("probes.csv"))
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Result<Vec<(f64, f64)>> {
    let k = header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| anyhow!("probe column `{name}` missing"))?;
    Ok(rows.iter().map(|r| (r[0], r[k])).collect())
}

/// Per-period statistics of a signal over `[k T, (k+1) T)`.
struct Period {
    index: usize,
    first_rise: Option<f64>,
    peak_time: f64,
    peak: f64,
    min: f64,
    max: f64,
}

fn periods(signal: &[(f64, f64)], period: f64, threshold: f64) -> Vec<Period> {
    let end = signal.last().map_or(0.0, |p| p.0);
    let count = (end / period + 1e-9).floor() as usize;
    (0..count)
        .map(|k| {
            let (a, b) = (k as f64 * period, (k + 1) as f64 * period);
            let win: Vec<(f64, f64)> = signal
                .iter()
                .filter(|p| p.0 >= a && p.0 < b && p.1.is_finite())
                .copied()
                .collect();
            let first_rise = win.iter().find(|p| p.1 > threshold).map(|p| p.0);
            let (peak_time, peak) =
                win.iter().fold(
                    (a, f64::NEG_INFINITY),
                    |m, p| if p.1 > m.1 { *p } else { m },
                );
            let min = win.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            Period {
                index: k,
                first_rise,
                peak_time,
                peak,
                min,
                max: peak,
            }
        })
        .collect()
}

/// Top of the first fluid block (a box block on the tank floor at y = 0):
/// the still-water depth.
fn block_top(case: &Case) -> Result<f64> {
    case.fluid_blocks
        .first()
        .and_then(|b| b.max.as_ref())
        .and_then(|m| m.get(1).copied())
        .ok_or_else(|| anyhow!("the case's first fluid block needs `max: [x, y]`"))
}

fn spheric10(paper: &Path, opts: &Opts) -> Result<()> {
    let case = load("cases2d/sloshing_spheric10.ron", &opts.sets)?;
    let period = 1.630;
    let h0 = block_top(&case)?;
    let (header, rows) = run_case("cases2d/sloshing_spheric10.ron", "spheric10", opts)?;
    let p = column(&header, &rows, "left_wall_p")?;
    let threshold = 0.25 * RHO * G * h0;
    let per = periods(&p, period, threshold);
    let min_p = p
        .iter()
        .map(|q| q.1)
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    println!("SPHERIC 10 low filling: gauge on the left wall at y = {h0} m (dry gauge: NaN)");
    println!("period | first rise > {threshold:.0} Pa [s] | t/T | peak [Pa] at [s] | t/T");
    let mut impacts = Vec::new();
    for q in &per {
        let rise = q
            .first_rise
            .map_or("none".to_string(), |t| format!("{t:.3}"));
        let phase = q
            .first_rise
            .map_or(f64::NAN, |t| t / period - q.index as f64);
        println!(
            "{:6} | {rise:>10} | {phase:.3} | {:8.0} at {:.3} | {:.3}",
            q.index + 1,
            q.peak,
            q.peak_time,
            q.peak_time / period - q.index as f64
        );
        impacts.push(json!({"period": q.index + 1, "first_rise_s": q.first_rise,
            "peak_pa": q.peak, "peak_time_s": q.peak_time}));
    }
    println!("minimum gauge pressure {min_p:.1} Pa (negative PPE pressures are clamped to 0: mps.clamp_negative_pressure)");
    let low = column(&header, &rows, "left_wall_low_p")?;
    plot_xy(
        &paper.join("spheric10_pressure.png"),
        "SPHERIC Test 10 low filling (2D, roll 4 deg, T = 1.630 s): left-wall pressure",
        "t [s]",
        "p [Pa]",
        &[
            Series::line(&format!("gauge at still-water level y = {h0} m"), p.clone()),
            Series::line("gauge at y = 0.02 m", low),
        ],
    )?;
    write_series(&paper.join("spheric10_pressure.csv"), &header, &rows)?;
    write_json(
        &paper.join("results_spheric10.json"),
        &json!({"threshold_pa": threshold, "min_pa": min_p, "impacts": impacts}),
    )?;
    Ok(())
}

fn amplitude_per_period(h: &[(f64, f64)], period: f64) -> Vec<f64> {
    periods(h, period, f64::INFINITY)
        .iter()
        .map(|q| 0.5 * (q.max - q.min))
        .collect()
}

fn baffle(paper: &Path, opts: &Opts) -> Result<()> {
    let period = 1.630;
    let (h1, r1) = run_case("cases2d/sloshing_spheric10.ron", "spheric10", opts)?;
    let (h2, r2) = run_case("cases2d/sloshing_baffle.ron", "baffle", opts)?;
    let open = column(&h1, &r1, "left_wall_h")?;
    let baffled = column(&h2, &r2, "left_wall_h")?;
    let a_open = amplitude_per_period(&open, period);
    let a_baffle = amplitude_per_period(&baffled, period);
    println!("left-wall elevation amplitude (max − min)/2 per period [m]:");
    println!("period | no baffle | baffle | ratio");
    for (k, (a, b)) in a_open.iter().zip(&a_baffle).enumerate() {
        println!("{:6} | {a:.4} | {b:.4} | {:.2}", k + 1, b / a);
    }
    let mean = |v: &[f64]| v[1..].iter().sum::<f64>() / (v.len() - 1).max(1) as f64;
    let (mo, mb) = (mean(&a_open), mean(&a_baffle));
    println!(
        "mean over periods 2..: no baffle {mo:.4} m, baffle {mb:.4} m, ratio {:.2}",
        mb / mo
    );
    plot_xy(
        &paper.join("baffle_elevation.png"),
        "Left-wall water height, SPHERIC 10 tank, with and without a mid-length baffle",
        "t [s]",
        "water height at the left wall [m]",
        &[
            Series::line("no baffle", open),
            Series::line("baffle 0.07 m at mid-length", baffled),
        ],
    )?;
    write_json(
        &paper.join("results_baffle.json"),
        &json!({"amplitude_no_baffle": a_open, "amplitude_baffle": a_baffle,
            "mean_no_baffle": mo, "mean_baffle": mb}),
    )?;
    Ok(())
}

/// Least-squares amplitude of `a cos ωt + b sin ωt` (plus the free mode at
/// `omega1` and a constant) over `[from, to]`: `(b, a)`.
fn fit(signal: &[(f64, f64)], omega: f64, omega1: f64, from: f64, to: f64) -> (f64, f64) {
    let basis = |t: f64| {
        [
            (omega * t).sin(),
            (omega * t).cos(),
            (omega1 * t).sin(),
            (omega1 * t).cos(),
            1.0,
        ]
    };
    let mut ata = nalgebra::SMatrix::<f64, 5, 5>::zeros();
    let mut atb = nalgebra::SVector::<f64, 5>::zeros();
    for &(t, y) in signal
        .iter()
        .filter(|p| p.0 >= from && p.0 <= to && p.1.is_finite())
    {
        let b = nalgebra::SVector::<f64, 5>::from(basis(t));
        ata += b * b.transpose();
        atb += b * y;
    }
    let x = ata
        .lu()
        .solve(&atb)
        .unwrap_or_else(nalgebra::SVector::<f64, 5>::zeros);
    (x[0], x[1])
}

/// The still-water options (README): corrected gradient, hydrostatic
/// mirror pressure, shifting A = 10, collision distance 0.5 l0.
const STILL_WATER: [&str; 4] = [
    "mps.gradient=Corrected",
    "mps.wall_pressure=Hydrostatic",
    "mps.shifting=10.0",
    "mps.collision.distance=0.5",
];

/// Sway runs: (output name, label, spacing, still-water options).
const SWAY_VARIANTS: [(&str, &str, f64, bool); 4] = [
    ("sway", "defaults", 0.01, false),
    ("sway_still", "still-water options", 0.01, true),
    ("sway_0.005", "defaults", 0.005, false),
    ("sway_still_0.005", "still-water options", 0.005, true),
];

fn sway(paper: &Path, opts: &Opts) -> Result<()> {
    let case = load("cases2d/sloshing_sway.ron", &opts.sets)?;
    let tank_box = match &case.walls[0] {
        mpsbem::case::schema::WallSpec::Box(b) => b.clone(),
        _ => bail!("sway case: first wall must be the tank box"),
    };
    let length = tank_box.max[0] - tank_box.min[0];
    let depth = block_top(&case)?;
    let tr = case.motions[0]
        .translation
        .clone()
        .ok_or_else(|| anyhow!("sway case needs a translation"))?;
    let omega = 2.0 * std::f64::consts::PI / tr.period;
    let wave = Waveform::Sine {
        amplitude: tr.amplitude[0],
        omega,
        phase: tr.phase_deg.to_radians(),
        ramp: tr.ramp,
    };
    let at = 0.005;
    let tank = linear::Tank {
        length,
        depth,
        g: G,
        max_mode: 61,
    };
    let end = case.time.end;
    let theory = tank.elevation_history(at, |t| wave.eval(t)[2], 1e-4, end);
    let omega1 = tank.omega(1);
    let from = tr.ramp + 0.5;
    let (b_lin, a_lin) = fit(&theory, omega, omega1, from, end);
    let amp_lin = b_lin.hypot(a_lin);
    let steady = tank.steady_amplitude(at, tr.amplitude[0], omega);
    let max_abs = |s: &[(f64, f64)]| {
        s.iter()
            .filter(|p| p.0 >= from)
            .map(|p| p.1.abs())
            .fold(0.0, f64::max)
    };
    println!(
        "forced sway L = {length} m, h = {depth} m, A = {} m, T = {} s (T1 = {:.3} s): \
         elevation at s = {at} m, window {from:.1}..{end:.1} s",
        tr.amplitude[0],
        tr.period,
        2.0 * std::f64::consts::PI / omega1
    );
    println!(
        "linear from rest: amplitude at the forcing frequency {amp_lin:.5} m (steady state {:.5} m), \
         max |η| in the window {:.5} m",
        steady.abs(),
        max_abs(&theory)
    );
    println!("| options | l0 [m] | amplitude MPS [m] | vs linear | max abs(η) in window [m] |");
    println!("|---|---|---|---|---|");
    let mut series = Vec::new();
    let mut runs = Vec::new();
    for (name, label, spacing, still) in SWAY_VARIANTS {
        let mut extra = vec![format!("spacing={spacing}")];
        if still {
            extra.extend(STILL_WATER.iter().map(|s| s.to_string()));
        }
        let (header, rows) = run_case_with("cases2d/sloshing_sway.ron", name, opts, &extra)?;
        let mps: Vec<(f64, f64)> = column(&header, &rows, "left_wall_h")?
            .into_iter()
            .map(|(t, h)| (t, h - depth))
            .collect();
        let (b_mps, a_mps) = fit(&mps, omega, omega1, from, end);
        let amp_mps = b_mps.hypot(a_mps);
        let err = amp_mps / amp_lin - 1.0;
        println!(
            "| {label} | {spacing} | {amp_mps:.5} | {:+.1} % | {:.5} |",
            100.0 * err,
            max_abs(&mps)
        );
        runs.push(
            json!({"options": label, "spacing": spacing, "amplitude_mps": amp_mps,
            "error": err, "max_abs_mps": max_abs(&mps)}),
        );
        series.push(Series::line(
            &format!("MPS, {label}, l0 = {spacing} m"),
            mps,
        ));
    }
    let theory_plot: Vec<(f64, f64)> = theory.iter().step_by(50).copied().collect();
    series.push(Series::line("linear theory (61 modes)", theory_plot));
    plot_xy(
        &paper.join("sway_elevation.png"),
        "Forced sway, elevation at the left wall: MPS vs linear theory from rest",
        "t [s]",
        "elevation [m]",
        &series,
    )?;
    write_json(
        &paper.join("results_sway.json"),
        &json!({"amplitude_linear": amp_lin, "steady_linear": steady,
            "max_abs_linear": max_abs(&theory), "window": [from, end], "runs": runs}),
    )?;
    Ok(())
}

fn write_series(path: &Path, header: &[String], rows: &[Vec<f64>]) -> Result<()> {
    let mut text = header.join(",");
    text.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| format!("{v:.6}")).collect();
        text.push_str(&line.join(","));
        text.push('\n');
    }
    mpsbem::output::write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::{Cli, Which};
    use clap::{CommandFactory, Parser};

    fn names(cli: &Cli) -> Vec<&'static str> {
        cli.which
            .iter()
            .map(|w| match w {
                Which::Spheric10 => "spheric10",
                Which::Baffle => "baffle",
                Which::Sway => "sway",
                Which::All => "all",
            })
            .collect()
    }

    /// The command lines of papers/sloshing/README.md and the doc comment;
    /// cases and flags may come in any order.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        assert!(Cli::try_parse_from(["sloshing_paper"])
            .unwrap()
            .which
            .is_empty());
        for w in ["all", "spheric10", "baffle", "sway"] {
            assert_eq!(
                names(&Cli::try_parse_from(["sloshing_paper", w]).unwrap()),
                [w]
            );
        }
        let cli = Cli::try_parse_from([
            "sloshing_paper",
            "sway",
            "--reuse",
            "--set",
            "time.end=2",
            "baffle",
        ])
        .unwrap();
        assert_eq!(names(&cli), ["sway", "baffle"]);
        assert!(cli.reuse);
        assert_eq!(cli.set, ["time.end=2"]);
        assert!(Cli::try_parse_from(["sloshing_paper", "nope"]).is_err());
    }
}
