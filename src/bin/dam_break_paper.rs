//! `papers/dam_break_2d/`: the 2D dam-break surge front against Martin &
//! Moyce (1952) and Koshizuka & Oka (1996).
//!
//! Runs `cases2d/dam_break.ron` at its spacing (a/40) and at half of it
//! (a/80) to the case's end time, converts the `front` probe to
//! T = t·sqrt(2g/a), Z = x_front/a, writes `front.csv` and `front.png`, and
//! prints a comparison table plus a best-fit time shift against the
//! experiment. `--reuse` skips a run whose `probes.csv` already reaches the
//! end time (for re-plotting only).
//!
//! `cargo run --release --bin dam_break_paper [-- --reuse]`

use anyhow::{anyhow, bail, Context, Result};
use clap::Parser;
use mpsbem::case::load::apply_overrides;
use mpsbem::case::preset::{pinned, Preset};
use mpsbem::case::{parse_case, Setup};
use mpsbem::output::{plot_xy, read_csv, write_atomic, Series};
use mpsbem::sim::Simulation;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Table rows (T values).
const TABLE_T: [f64; 5] = [1.0, 1.5, 2.0, 2.5, 3.0];
/// The time-shift fit uses Martin & Moyce points up to this T (before the
/// simulated front reaches the tank wall).
const FIT_T_MAX: f64 = 2.8;
/// Right edge of the plot in T.
const PLOT_T_MAX: f64 = 3.5;
/// Tank length in units of a (wall at x = 4a).
const WALL_Z: f64 = 4.0;

/// A curve Z(T), sorted by T.
type Curve = Vec<(f64, f64)>;

/// Regenerates papers/dam_break_2d/: the 2D dam-break surge front against
/// Martin & Moyce (1952) and Koshizuka & Oka (1996).
///
/// Runs cases2d/dam_break.ron at a/40 and a/80 to its end time (minutes;
/// runs go to out/dam_break_paper/), writes front.csv and front.png and
/// prints the comparison table and the best-fit time shift against the
/// experiment.
#[derive(Parser)]
struct Cli {
    /// Re-analyse only: skip a run whose probes.csv and summary.json already
    /// exist in out/dam_break_paper/<run>/.
    #[arg(long)]
    reuse: bool,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

fn run(cli: Cli) -> Result<()> {
    let reuse = cli.reuse;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let paper = root.join("papers/dam_break_2d");
    let data = paper.join("data");
    let case_path = root.join("cases2d/dam_break.ron");
    let text = std::fs::read_to_string(&case_path)
        .with_context(|| format!("reading {}", case_path.display()))?;
    let case = parse_case(&text, &case_path.display().to_string())?;

    // Scales from the case itself: a = width of the water column, g = |gravity|.
    let block = case
        .fluid_blocks
        .first()
        .ok_or_else(|| anyhow!("case has no fluid block"))?;
    let (Some(min), Some(max)) = (&block.min, &block.max) else {
        return Err(anyhow!("the dam-break block must be a box (min and max)"));
    };
    let a = max[0] - min[0];
    let g = case
        .gravity
        .as_ref()
        .map(|v| v.iter().map(|x| x * x).sum::<f64>().sqrt())
        .unwrap_or(9.81);
    let t_scale = (2.0 * g / a).sqrt();
    let l0 = case.spacing.ok_or_else(|| anyhow!("case has no spacing"))?;
    let base = Setup::<2>::from_case(&case)?;
    let (interval, end) = (base.output_interval, base.end_time);
    drop(base);

    let runs = [
        ("default", l0, Vec::<String>::new()),
        ("half", 0.5 * l0, vec![format!("spacing={}", 0.5 * l0)]),
    ];
    let mut curves: Vec<Curve> = Vec::new();
    let mut counts: Vec<u64> = Vec::new();
    let mut failures: Vec<String> = Vec::new();
    for (name, dx, overrides) in &runs {
        let out = root.join("out/dam_break_paper").join(name);
        let probes = out.join("probes.csv");
        let have = reuse && probes.exists() && out.join("summary.json").exists();
        if have {
            eprintln!("{name}: reusing {}", probes.display());
        } else {
            let c = apply_overrides(&case, &pinned(Preset::Classic, overrides))?;
            let setup = Setup::<2>::from_case(&c)?;
            eprintln!(
                "{name}: l0 = {dx} m (a/{:.0}), {} particles, to t = {end} s -> {}",
                a / dx,
                setup.particles.len(),
                out.display()
            );
            let mut sim = Simulation::new(setup);
            match sim.run(&out, true) {
                Ok(s) => {
                    eprintln!(
                        "{name}: {} steps in {:.1} s, mean PPE iterations {:.1}",
                        s.steps, s.wall_seconds, s.mean_ppe_iterations
                    );
                    for w in &s.warnings {
                        eprintln!("{name}: warning: {w}");
                    }
                }
                // A run that stops early still leaves probes.csv up to the
                // failure; use what is there and say so in the output.
                Err(e) => eprintln!("{name}: {e:#}"),
            }
        }
        let info = run_info(&out.join("summary.json"))?;
        if let Some(f) = &info.failure {
            failures.push(format!("{name} (l0 = a/{:.0}): {f}", a / dx));
        }
        curves.push(front_curve(&probes, a, t_scale)?);
        counts.push(info.particles);
    }

    // Reference data (T, Z).
    let mm = read_points(&data.join("martin_moyce_n2_2_pysph.csv"))?;
    let mm_case = |inch: f64| -> Curve {
        mm.iter()
            .filter(|r| (r[0] - inch).abs() < 1e-9)
            .map(|r| (r[1], r[2]))
            .collect()
    };
    let mm_small = mm_case(1.125);
    let mm_large = mm_case(2.25);
    let ko: Curve = read_points(&data.join("koshizuka_oka_1996_front_pysph.csv"))?
        .iter()
        .map(|r| (r[0], r[1]))
        .collect();
    // DualSPHysics digitisation: L = 1 m, so Z = Xmax and T = t·sqrt(2g/1 m).
    let ko_ds: Curve = read_points(&data.join("koshizuka_oka_1996_tip_dualsphysics.txt"))?
        .iter()
        .map(|r| (r[0] * (2.0 * g).sqrt(), r[1]))
        .collect();
    if mm_small.is_empty() || mm_large.is_empty() || ko.is_empty() || ko_ds.is_empty() {
        bail!("a reference data set is empty");
    }

    // front.csv on the nominal output times k·interval (the runs' actual
    // output times differ by less than one time step; interpolated).
    let n = (end / interval + 1e-9).floor() as usize;
    let mut csv = String::from("T,Z_default,Z_half\n");
    for k in 0..=n {
        let tt = k as f64 * interval * t_scale;
        let cell = |c: &Curve| match covered(c, tt) {
            true => format!("{:.5}", interp(c, tt)),
            false => String::new(),
        };
        let _ = writeln!(csv, "{tt:.5},{},{}", cell(&curves[0]), cell(&curves[1]));
    }
    write_atomic(&paper.join("front.csv"), csv.as_bytes())?;

    // First arrival of either simulated front at the tank wall.
    let t_wall = curves
        .iter()
        .filter_map(|c| arrival(c, WALL_Z - 0.01))
        .fold(f64::INFINITY, f64::min);

    // Plot. The vertical wall-arrival line also lifts the y range above the
    // data, so the legend (upper right) covers no points.
    let clip = |c: &Curve| -> Curve { c.iter().copied().filter(|p| p.0 <= PLOT_T_MAX).collect() };
    let series = [
        Series::line(
            &format!("MPS l0 = a/{:.0} ({} particles)", a / l0, counts[0]),
            clip(&curves[0]),
        ),
        Series::line(
            &format!("MPS l0 = a/{:.0} ({} particles)", 2.0 * a / l0, counts[1]),
            clip(&curves[1]),
        ),
        Series::markers("Martin & Moyce 1952, a = 1.125 in", clip(&mm_small)),
        Series::markers("Martin & Moyce 1952, a = 2.25 in", clip(&mm_large)),
        Series::markers("Koshizuka & Oka 1996 (PySPH digitisation)", clip(&ko)),
        Series::markers(
            "Koshizuka & Oka 1996 (DualSPHysics digitisation)",
            clip(&ko_ds),
        ),
        Series::line("tank wall Z = 4", vec![(0.0, WALL_Z), (PLOT_T_MAX, WALL_Z)]),
        Series::line(
            &format!("simulated front reaches the wall, T = {t_wall:.2}"),
            if t_wall.is_finite() {
                vec![(t_wall, 1.0), (t_wall, 6.0)]
            } else {
                Vec::new()
            },
        ),
    ];
    plot_xy(
        &paper.join("front.png"),
        "2D dam break: surge front, a = 0.146 m, H = 2a",
        "T = t sqrt(2g/a)",
        "Z = x_front / a",
        &series,
    )?;

    // Table.
    println!(
        "a = {a} m, g = {g} m/s^2, T = {t_scale:.4} t; front reaches the wall (Z = 4) at T = {}",
        if t_wall.is_finite() {
            format!("{t_wall:.3}")
        } else {
            "never".into()
        }
    );
    println!("relative differences (Z_sim - Z_ref) / Z_ref; references interpolated linearly");
    println!();
    println!(
        "| T | Z a/40 | Z a/80 | MM 2.25 in | K&O 1996 | a/40 vs MM | a/80 vs MM | a/40 vs K&O | a/80 vs K&O | |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &tt in &TABLE_T {
        let z = |c: &Curve| covered(c, tt).then(|| interp(c, tt));
        let (z0, z1) = (z(&curves[0]), z(&curves[1]));
        let (zm, zk) = (interp(&mm_large, tt), interp(&ko, tt));
        let note = if tt >= t_wall {
            "past wall arrival: not comparable"
        } else {
            ""
        };
        let num = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3}"));
        let rel = |v: Option<f64>, r: f64| v.map_or("-".into(), |v| pct(v, r));
        println!(
            "| {tt:.1} | {} | {} | {zm:.3} | {zk:.3} | {} | {} | {} | {} | {note} |",
            num(z0),
            num(z1),
            rel(z0, zm),
            rel(z1, zm),
            rel(z0, zk),
            rel(z1, zk)
        );
    }

    // Best-fit time shift against MM 2.25 in: Z_sim(T - dT) ~ Z_MM(T).
    let fit_pts: Curve = mm_large
        .iter()
        .copied()
        .filter(|p| p.0 <= FIT_T_MAX)
        .collect();
    println!();
    println!(
        "time shift: least squares over the {} MM 2.25 in points with T <= {FIT_T_MAX}, Z_sim(T - dT)",
        fit_pts.len()
    );
    println!();
    let mut header = String::from("| | dT | rms rel. error before | after |");
    let mut rule = String::from("|---|---|---|---|");
    for p in &fit_pts {
        let _ = write!(header, " T = {:.3} (Z = {:.3}) |", p.0, p.1);
        rule.push_str("---|");
    }
    println!("{header}");
    println!("{rule}");
    for (name, c) in ["a/40", "a/80"].iter().zip(&curves) {
        let dt = best_shift(c, &fit_pts);
        let rms = |shift: f64| {
            (fit_pts
                .iter()
                .map(|&(t, z)| ((interp(c, t - shift) - z) / z).powi(2))
                .sum::<f64>()
                / fit_pts.len() as f64)
                .sqrt()
        };
        let mut row = format!(
            "| {name} | {dt:.3} | {:.1} % | {:.1} % |",
            100.0 * rms(0.0),
            100.0 * rms(dt)
        );
        for &(t, z) in &fit_pts {
            let _ = write!(
                row,
                " {} -> {} |",
                pct(interp(c, t), z),
                pct(interp(c, t - dt), z)
            );
        }
        println!("{row}");
    }
    println!();
    println!("(per-point cells: relative error unshifted -> shifted)");
    for (name, c) in ["a/40", "a/80"].iter().zip(&curves) {
        println!(
            "{name}: data to T = {:.3} (t = {:.3} s)",
            c[c.len() - 1].0,
            c[c.len() - 1].0 / t_scale
        );
    }
    for f in &failures {
        println!("run stopped early: {f}");
    }
    println!(
        "wrote {} and {}",
        paper.join("front.csv").display(),
        paper.join("front.png").display()
    );
    Ok(())
}

/// What the analysis needs from a run's `summary.json`.
struct RunInfo {
    particles: u64,
    /// The failure message if the run stopped before the end time.
    failure: Option<String>,
}

fn run_info(path: &Path) -> Result<RunInfo> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    Ok(RunInfo {
        particles: v["particles"]
            .as_u64()
            .ok_or_else(|| anyhow!("{}: no `particles` count", path.display()))?,
        failure: v["extra"]["failure"].as_str().map(str::to_string),
    })
}

/// `probes.csv` → (T, Z) from its `time` and `front` columns.
fn front_curve(path: &Path, a: f64, t_scale: f64) -> Result<Curve> {
    let (header, rows) = read_csv(path)?;
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow!("{}: no column {name}", path.display()))
    };
    let (it, ifr) = (col("time")?, col("front")?);
    let c: Curve = rows
        .iter()
        .map(|r| (r[it] * t_scale, r[ifr] / a))
        .filter(|p| p.1.is_finite())
        .collect();
    if c.len() < 2 {
        bail!("{}: fewer than two front samples", path.display());
    }
    Ok(c)
}

/// Numeric rows of a reference file. Lines starting with `#` are comments;
/// any other line that is not all numbers (a header, the DualSPHysics
/// citation line) is skipped. Fields split on commas or whitespace.
fn read_points(path: &Path) -> Result<Vec<Vec<f64>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter_map(|l| {
            l.split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .map(|f| f.parse::<f64>().ok())
                .collect::<Option<Vec<f64>>>()
        })
        .collect();
    if rows.is_empty() {
        bail!("{}: no numeric rows", path.display());
    }
    Ok(rows)
}

/// Whether `t` lies within the curve's samples (a run that stopped early
/// has no front after its last output).
fn covered(c: &[(f64, f64)], t: f64) -> bool {
    t >= c[0].0 - 1e-9 && t <= c[c.len() - 1].0 + 1e-9
}

/// Linear interpolation in a curve sorted by T; clamped at both ends.
fn interp(c: &[(f64, f64)], t: f64) -> f64 {
    let (first, last) = (c[0], c[c.len() - 1]);
    if t <= first.0 {
        return first.1;
    }
    if t >= last.0 {
        return last.1;
    }
    let k = c.partition_point(|p| p.0 <= t);
    let (p, q) = (c[k - 1], c[k]);
    p.1 + (q.1 - p.1) * (t - p.0) / (q.0 - p.0)
}

/// First T at which the curve reaches `z` (linear between samples).
fn arrival(c: &[(f64, f64)], z: f64) -> Option<f64> {
    c.windows(2)
        .find(|w| w[0].1 < z && w[1].1 >= z)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (z - w[0].1) / (w[1].1 - w[0].1))
}

/// ΔT minimising Σ (Z_sim(T_i − ΔT) − Z_i)²: a scan, then golden-section
/// refinement around the best scan point.
fn best_shift(c: &[(f64, f64)], pts: &[(f64, f64)]) -> f64 {
    let cost = |s: f64| {
        pts.iter()
            .map(|&(t, z)| (interp(c, t - s) - z).powi(2))
            .sum::<f64>()
    };
    let (lo, hi, n) = (-1.0, 1.5, 500);
    let h = (hi - lo) / n as f64;
    let best = (0..=n)
        .map(|k| lo + k as f64 * h)
        .min_by(|x, y| cost(*x).total_cmp(&cost(*y)))
        .unwrap_or(0.0);
    let (mut a, mut b) = (best - h, best + h);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (x1, x2) = (b - r * (b - a), a + r * (b - a));
        if cost(x1) < cost(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    0.5 * (a + b)
}

/// Relative difference as a signed percentage.
fn pct(z: f64, reference: f64) -> String {
    format!("{:+.1} %", 100.0 * (z - reference) / reference)
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    /// The command lines of papers/dam_break_2d/README.md.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        assert!(!Cli::try_parse_from(["dam_break_paper"]).unwrap().reuse);
        assert!(
            Cli::try_parse_from(["dam_break_paper", "--reuse"])
                .unwrap()
                .reuse
        );
    }
}
