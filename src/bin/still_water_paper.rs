//! `papers/near_wall_flow/`: water at rest in the 2D tank
//! (`cases2d/hydrostatic.ron`) for 10 s, with the naive near-wall gradient
//! and with the fix. For each variant it records the largest particle speed
//! (everywhere, and within three spacings of a wall), and the bottom-row
//! pressure against ρ g (H − y): mean error and RMS noise over 1 s–end.
//!
//! Writes `speed.csv`, `speed.png` and `table.md` in `papers/near_wall_flow/`.
//!
//! `cargo run --release --bin still_water_paper [-- --end 10]`

use anyhow::Result;
use clap::Parser;
use mpsbem::case::load::load_case;
use mpsbem::case::preset::{pinned, Preset};
use mpsbem::case::Setup;
use mpsbem::output::{plot_xy, write_atomic, Series};
use mpsbem::sim::Simulation;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// (label, overrides). The first is the default (Koshizuka & Oka gradient,
/// plain mirrors); the others are the still-water options, with one piece
/// changed to isolate the wall pressure and the source term.
const VARIANTS: [(&str, &[&str]); 4] = [
    ("defaults: MinPressure, plain mirrors, no shifting", &[]),
    (
        "Corrected, plain mirrors, shifting 10",
        &[
            "mps.gradient=Corrected",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
        ],
    ),
    (
        "Corrected, hydrostatic mirrors, shifting 10",
        &[
            "mps.gradient=Corrected",
            "mps.wall_pressure=Hydrostatic",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
        ],
    ),
    (
        "the same with the Density source",
        &[
            "mps.gradient=Corrected",
            "mps.wall_pressure=Hydrostatic",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
            "mps.source=Density",
        ],
    ),
];

/// Samples are taken this often [s]; statistics start after `SETTLE`.
const SAMPLE: f64 = 0.05;
const SETTLE: f64 = 1.0;

struct Outcome {
    label: String,
    /// (t, max speed / sqrt(gH)) per sample.
    speed: Vec<(f64, f64)>,
    max_speed: f64,
    max_near_wall: f64,
    mean_error: f64,
    noise: f64,
    failure: Option<String>,
}

/// Regenerates papers/near_wall_flow/: water at rest in the 2D tank with
/// the naive near-wall gradient and with the fix.
///
/// Runs cases2d/hydrostatic.ron once per variant (minutes), records the
/// largest particle speed (everywhere and near walls) and the bottom-row
/// pressure error and noise against rho g (H - y), and writes speed.csv,
/// speed.png and table.md.
#[derive(Parser)]
struct Cli {
    /// End time of each run [s].
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    end: f64,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

fn run(cli: Cli) -> Result<()> {
    let end = cli.end;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("papers/near_wall_flow");
    let case_path = root.join("cases2d/hydrostatic.ron");
    let mut outcomes = Vec::new();
    for (label, sets) in VARIANTS {
        let mut overrides = pinned(Preset::Classic, sets);
        overrides.push(format!("time.end={end}"));
        let (case, _) = load_case(&case_path, &overrides)?;
        let sim = Simulation::new(Setup::<2>::from_case(&case)?);
        eprintln!(
            "{label}: {} particles, to t = {end} s",
            sim.state.particles.len()
        );
        let o = still_water(sim, label, end);
        eprintln!(
            "{label}: max speed {:.4} sqrt(gH) (near walls {:.4}), bottom error {:+.4}, noise {:.4}{}",
            o.max_speed,
            o.max_near_wall,
            o.mean_error,
            o.noise,
            o.failure.as_deref().map(|f| format!(", FAILED: {f}")).unwrap_or_default()
        );
        outcomes.push(o);
    }
    write_outputs(&out, &outcomes, end)
}

fn still_water(mut sim: Simulation<2>, label: &str, end: f64) -> Outcome {
    let l0 = sim.params.spacing;
    let rho = sim.params.density;
    let g = sim.params.gravity.norm();
    // Tank [0, 0.4] wide; the water's top as filled.
    let (x_lo, x_hi) = (0.0, 0.4);
    let h = sim
        .state
        .particles
        .position
        .iter()
        .map(|p| p[1])
        .fold(0.0, f64::max)
        + 0.5 * l0;
    let scale = (g * h).sqrt();
    let mut o = Outcome {
        label: label.to_string(),
        speed: Vec::new(),
        max_speed: 0.0,
        max_near_wall: 0.0,
        mean_error: f64::NAN,
        noise: f64::NAN,
        failure: None,
    };
    let (mut sum, mut sum2, mut count) = (0.0, 0.0, 0usize);
    let mut next = 0.0;
    while sim.time < end - 1e-12 {
        if let Err(e) = sim.step() {
            o.failure = Some(format!("t = {:.3} s: {e}", sim.time));
            break;
        }
        if sim.time + 1e-12 < next {
            continue;
        }
        next += SAMPLE;
        let p = &sim.state.particles;
        let mut vmax: f64 = 0.0;
        let mut vwall: f64 = 0.0;
        for (x, u) in p.position.iter().zip(&p.velocity) {
            let v = u.norm() / scale;
            vmax = vmax.max(v);
            if x[0] - x_lo < 3.0 * l0 || x_hi - x[0] < 3.0 * l0 || x[1] < 3.0 * l0 {
                vwall = vwall.max(v);
            }
        }
        o.speed.push((sim.time, vmax));
        if sim.time < SETTLE {
            continue;
        }
        o.max_speed = o.max_speed.max(vmax);
        o.max_near_wall = o.max_near_wall.max(vwall);
        for (x, &pr) in p.position.iter().zip(&p.pressure) {
            if x[1] < 2.0 * l0 && x[0] > x_lo + 3.0 * l0 && x[0] < x_hi - 3.0 * l0 {
                let e = (pr - rho * g * (h - x[1])) / (rho * g * h);
                sum += e;
                sum2 += e * e;
                count += 1;
            }
        }
    }
    if count > 0 {
        o.mean_error = sum / count as f64;
        o.noise = (sum2 / count as f64 - o.mean_error * o.mean_error)
            .max(0.0)
            .sqrt();
    }
    o
}

fn write_outputs(out: &std::path::Path, outcomes: &[Outcome], end: f64) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let mut csv = String::from("variant,t,max_speed_over_sqrt_gh\n");
    for o in outcomes {
        for (t, v) in &o.speed {
            writeln!(csv, "\"{}\",{t:.4},{v:.6}", o.label)?;
        }
    }
    write_atomic(&out.join("speed.csv"), csv.as_bytes())?;
    let series: Vec<Series> = outcomes
        .iter()
        .map(|o| Series::line(&o.label, o.speed.clone()))
        .collect();
    plot_xy(
        &out.join("speed.png"),
        "Still water, 2D tank 0.4 m x 0.3 m, l0 = 0.01 m",
        "t [s]",
        "max |u| / sqrt(gH)",
        &series,
    )?;
    let mut md = format!(
        "| variant | max speed / sqrt(gH), {SETTLE}–{end} s | within 3 l0 of a wall | bottom-row mean error / ρgH | noise (RMS) / ρgH |\n|---|---|---|---|---|\n"
    );
    for o in outcomes {
        let fail = o
            .failure
            .as_deref()
            .map(|f| format!(" (stopped: {f})"))
            .unwrap_or_default();
        writeln!(
            md,
            "| {}{fail} | {:.4} | {:.4} | {:+.4} | {:.4} |",
            o.label, o.max_speed, o.max_near_wall, o.mean_error, o.noise
        )?;
    }
    write_atomic(&out.join("table.md"), md.as_bytes())?;
    print!("{md}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    /// The command lines of papers/near_wall_flow/README.md.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        assert_eq!(
            Cli::try_parse_from(["still_water_paper"]).unwrap().end,
            10.0
        );
        let cli = Cli::try_parse_from(["still_water_paper", "--end", "2.5"]).unwrap();
        assert_eq!(cli.end, 2.5);
        assert!(Cli::try_parse_from(["still_water_paper", "--end", "x"]).is_err());
    }
}
