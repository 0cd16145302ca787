//! `papers/wave_maker/`: the piston wave maker of `cases2d/wave_flume.ron`
//! against Biesel's linear transfer function.
//!
//! For each variant (solver options × spacing) the flume is run (or, with
//! `--reuse`, its `probes.csv` re-read) and the elevation η = h − depth at
//! each gauge is fitted at the forcing frequency over a window of whole
//! periods after the front has passed and before the far-wall reflection
//! comes back (`bem::signal::harmonic`, window mean removed first). The wave
//! height is twice the fitted amplitude; the wavenumber is the slope of the
//! fitted phase over the gauges at 1, 1.513 and 2 m from the paddle (the
//! evanescent modes have died there: e^{−k₁x} < 10⁻² for x ≥ 1 m).
//!
//! Runs go to `out/wave_maker_paper/<variant>/`; `README.md`'s table comes
//! from the printed lines, `results.json` and `elevation.png` are written to
//! `papers/wave_maker/`.
//!
//! `cargo run --release --bin wave_maker_paper -- [--reuse] [--only VARIANT ...] [--set path=value ...]`

use anyhow::{anyhow, Context, Result};
use clap::builder::PossibleValuesParser;
use clap::Parser;
use mpsbem::bem::signal::{biesel_piston, harmonic, wavenumber};
use mpsbem::case::load::apply_overrides;
use mpsbem::case::preset::{pinned, Preset};
use mpsbem::case::{parse_case, Case, Setup};
use mpsbem::output::{plot_xy, read_csv, write_json, Series};
use mpsbem::sim::Simulation;
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::ExitCode;

const CASE: &str = "cases2d/wave_flume.ron";
const G: f64 = 9.81;
/// Gauges used for the wavenumber fit (columns `h_<x>` of the case).
const PHASE_GAUGES: [&str; 3] = ["h_1.00", "h_1.513", "h_2.00"];
/// The gauge one wavelength from the paddle.
const GAUGE: &str = "h_1.513";
/// Fit window [s]: whole periods after the front (full amplitude at the
/// one-wavelength gauge by ≈ 2 s ramp + 1.513 m / c_g = 3.8 s) and before
/// anything from the far wall 6 m away returns to the 2 m gauge: its
/// reflection at the group speed (0.855 m/s) after 11.7 s, the ramp's
/// faster low-frequency precursors (≲ 1.1 m/s; with a 4.5 m flume they
/// spoiled the fit from ≈ 6.5 s) after ≈ 9 s.
const WINDOW: (f64, f64) = (4.0, 8.0);

/// The case carries the still-water options (README: corrected gradient,
/// hydrostatic mirror pressure, shifting A = 10, collision distance
/// 0.5 l0); these overrides restore the defaults for comparison.
const DEFAULTS: [&str; 4] = [
    "mps.gradient=MinPressure",
    "mps.wall_pressure=Mirror",
    "mps.shifting=None",
    "mps.collision.distance=0.85",
];

struct Variant {
    name: &'static str,
    label: &'static str,
    spacing: f64,
    still_water: bool,
    /// Drawn in `elevation.png` (the figure shows a few, the table all).
    plotted: bool,
}

const VARIANTS: [Variant; 6] = [
    Variant {
        name: "still_0.05",
        label: "still-water options",
        spacing: 0.05,
        still_water: true,
        plotted: false,
    },
    Variant {
        name: "still_0.025",
        label: "still-water options",
        spacing: 0.025,
        still_water: true,
        plotted: false,
    },
    Variant {
        name: "still_0.02",
        label: "still-water options",
        spacing: 0.02,
        still_water: true,
        plotted: true,
    },
    Variant {
        name: "still_0.0125",
        label: "still-water options",
        spacing: 0.0125,
        still_water: true,
        plotted: true,
    },
    Variant {
        name: "default_0.02",
        label: "defaults",
        spacing: 0.02,
        still_water: false,
        plotted: true,
    },
    Variant {
        name: "default_0.05",
        label: "defaults",
        spacing: 0.05,
        still_water: false,
        plotted: false,
    },
];

/// Regenerates papers/wave_maker/: the piston wave maker of
/// cases2d/wave_flume.ron against Biesel's linear transfer function.
///
/// Runs the flume for each variant (solver options x spacing; minutes each,
/// into out/wave_maker_paper/<variant>/), fits the wave height and
/// wavenumber at the gauges, prints the README table and writes
/// results.json and elevation.png.
#[derive(Parser)]
struct Cli {
    /// Re-analyse only: skip a variant whose summary.json already exists in
    /// out/wave_maker_paper/<variant>/.
    #[arg(long)]
    reuse: bool,
    /// Run only this variant (repeatable; default all). results.json and
    /// elevation.png are written only when all run.
    #[arg(long, value_name = "VARIANT", value_parser = PossibleValuesParser::new(VARIANTS.map(|v| v.name)))]
    only: Vec<String>,
    /// Override a case field for every variant (repeatable), e.g. --set time.end=6.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(sets: &[String]) -> Result<Case> {
    let path = root().join(CASE);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let case = parse_case(&text, &path.display().to_string())?;
    apply_overrides(&case, &pinned(Preset::Classic, sets))
}

/// What one run measured.
struct Measured {
    height: f64,
    phase_at_gauge: f64,
    wavenumber: f64,
    heights: Vec<(f64, f64)>,
    gauge_eta: Vec<(f64, f64)>,
    particles: usize,
    wall_seconds: f64,
}

fn run(cli: Cli) -> Result<()> {
    let Cli {
        reuse,
        only,
        set: extra,
    } = cli;
    let base = load(&extra)?;
    let depth = base
        .fluid_blocks
        .first()
        .and_then(|b| b.max.as_ref())
        .and_then(|m| m.get(1).copied())
        .ok_or_else(|| anyhow!("the flume's first fluid block needs `max: [x, y]`"))?;
    let tr = base
        .motions
        .first()
        .and_then(|m| m.translation.clone())
        .ok_or_else(|| anyhow!("the flume's first motion must be the paddle's translation"))?;
    let stroke = 2.0 * tr.amplitude[0];
    let omega = 2.0 * PI / tr.period;
    let k = wavenumber(omega, G, depth);
    let hs_biesel = biesel_piston(k, depth);
    let gauge_x = gauge_position(GAUGE)?;
    println!(
        "piston flume: h = {depth} m, T = {} s, S = {stroke} m: k h = {:.3}, L = {:.3} m, \
         Biesel H/S = {hs_biesel:.3} (H = {:.4} m); gauge at x = {gauge_x} m, window {:.1}..{:.1} s",
        tr.period,
        k * depth,
        2.0 * PI / k,
        hs_biesel * stroke,
        WINDOW.0,
        WINDOW.1
    );
    println!("| options | l0 [m] | particles | wall [s] | H/S at x = L | vs Biesel | phase − kL [rad] | k_fit/k | H(1 m) [m] | H(2 m) [m] |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let paper = root().join("papers/wave_maker");
    std::fs::create_dir_all(&paper)?;
    let mut results = Vec::new();
    let mut plotted = Vec::new();
    for v in VARIANTS
        .iter()
        .filter(|v| only.is_empty() || only.iter().any(|o| o == v.name))
    {
        let mut sets: Vec<String> = extra.clone();
        sets.push(format!("spacing={}", v.spacing));
        if !v.still_water {
            sets.extend(DEFAULTS.iter().map(|s| s.to_string()));
        }
        let m = measure(v.name, &sets, depth, omega, reuse)?;
        let hs = m.height / stroke;
        let h_at = |x: f64| {
            m.heights
                .iter()
                .find(|p| (p.0 - x).abs() < 1e-9)
                .map_or(f64::NAN, |p| p.1)
        };
        println!(
            "| {} | {} | {} | {:.0} | {hs:.3} | {:+.1} % | {:+.2} | {:.3} | {:.4} | {:.4} |",
            v.label,
            v.spacing,
            m.particles,
            m.wall_seconds,
            100.0 * (hs / hs_biesel - 1.0),
            wrap(m.phase_at_gauge - k * gauge_x),
            m.wavenumber / k,
            h_at(1.0),
            h_at(2.0)
        );
        results.push(json!({
            "variant": v.name, "options": v.label, "spacing": v.spacing,
            "particles": m.particles, "wall_seconds": m.wall_seconds,
            "height": m.height, "h_over_s": hs, "error": hs / hs_biesel - 1.0,
            "phase_at_gauge_rad": m.phase_at_gauge, "wavenumber": m.wavenumber,
            "heights_by_gauge": m.heights,
        }));
        if v.plotted {
            plotted.push((
                format!("MPS, {}, l0 = {} m", v.label, v.spacing),
                m.gauge_eta,
            ));
        }
    }
    // Linear prediction at the gauge: η = (H/2) cos(ω t − k x) for the paddle
    // at (S/2) sin ω t (the progressive mode is in phase with the paddle's
    // velocity), under the paddle's ramp delayed by the group-velocity travel
    // time x / c_g (the front is only approximate; the fit window is after it).
    let cg = 0.5 * omega / k * (1.0 + 2.0 * k * depth / (2.0 * k * depth).sinh());
    let end = base.time.end;
    let linear: Vec<(f64, f64)> = (0..=(end * 200.0) as usize)
        .map(|i| {
            let t = i as f64 / 200.0;
            let env = smooth_step((t - gauge_x / cg) / tr.ramp);
            (
                t,
                0.5 * hs_biesel * stroke * env * (omega * t - k * gauge_x).cos(),
            )
        })
        .collect();
    let mut series: Vec<Series> = plotted
        .into_iter()
        .map(|(label, pts)| Series::line(&label, pts))
        .collect();
    series.push(Series::line(
        "linear: Biesel H, phase cos(wt - kx), ramp delayed by x/c_g",
        linear,
    ));
    if only.is_empty() {
        plot_xy(
            &paper.join("elevation.png"),
            &format!(
                "Piston wave maker, h = {depth} m, T = {} s, S = {stroke} m: elevation at x = {gauge_x} m = L",
                tr.period
            ),
            "t [s]",
            "elevation, MPS less its window mean [m]",
            &series,
        )?;
        write_json(
            &paper.join("results.json"),
            &json!({"depth": depth, "period": tr.period, "stroke": stroke, "kh": k * depth,
                "wavelength": 2.0 * PI / k, "biesel_h_over_s": hs_biesel,
                "gauge_x": gauge_x, "window": [WINDOW.0, WINDOW.1], "runs": results}),
        )?;
    }
    Ok(())
}

/// An angle in (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The motion's smooth ramp `10s³ − 15s⁴ + 6s⁵` on `s ∈ [0, 1]`.
fn smooth_step(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// Gauge position from its column name `h_<x>`.
fn gauge_position(name: &str) -> Result<f64> {
    name.strip_prefix("h_")
        .and_then(|x| x.parse().ok())
        .ok_or_else(|| anyhow!("gauge column `{name}` is not `h_<x>`"))
}

fn measure(name: &str, sets: &[String], depth: f64, omega: f64, reuse: bool) -> Result<Measured> {
    let out = root().join("out/wave_maker_paper").join(name);
    let case = load(sets)?;
    if !(reuse && out.join("summary.json").exists()) {
        eprintln!("{name}: running {CASE} -> {}", out.display());
        let mut sim = Simulation::new(Setup::<2>::from_case(&case)?);
        sim.run(&out, true)?;
    } else {
        eprintln!("{name}: reusing {}", out.display());
    }
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json"))
            .with_context(|| format!("reading {}", out.join("summary.json").display()))?,
    )?;
    let (header, rows) = read_csv(&out.join("probes.csv"))?;
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let mut heights = Vec::new();
    let mut phases = Vec::new();
    let mut gauge = None;
    for (col, h) in header.iter().enumerate().skip(1) {
        let x = gauge_position(h)?;
        let eta: Vec<f64> = rows.iter().map(|r| r[col] - depth).collect();
        let (re, im, mean) = fit(&t, &eta, omega)
            .ok_or_else(|| anyhow!("{name}: gauge {h} has no samples in the window"))?;
        heights.push((x, 2.0 * re.hypot(im)));
        phases.push((h.as_str(), x, im.atan2(re)));
        if h == GAUGE {
            gauge = Some((
                2.0 * re.hypot(im),
                im.atan2(re),
                t.iter()
                    .copied()
                    .zip(eta.iter().map(|e| e - mean))
                    .collect(),
            ));
        }
    }
    let (height, phase_at_gauge, gauge_eta) =
        gauge.ok_or_else(|| anyhow!("{name}: probe column `{GAUGE}` missing"))?;
    Ok(Measured {
        height,
        phase_at_gauge,
        wavenumber: phase_slope(&phases)?,
        heights,
        gauge_eta,
        particles: summary["particles"].as_u64().unwrap_or(0) as usize,
        wall_seconds: summary["wall_seconds"].as_f64().unwrap_or(f64::NAN),
    })
}

/// Complex amplitude at ω over [`WINDOW`] and the window mean, which is
/// removed first (the probe reads the top of the highest particle, a few
/// millimetres below the still-water level): `(re, im, mean)`.
fn fit(t: &[f64], eta: &[f64], omega: f64) -> Option<(f64, f64, f64)> {
    let inside: Vec<f64> = t
        .iter()
        .zip(eta)
        .filter(|(&ti, e)| ti >= WINDOW.0 && ti <= WINDOW.1 && e.is_finite())
        .map(|(_, &e)| e)
        .collect();
    if inside.len() < 10 {
        return None;
    }
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    let centred: Vec<f64> = eta.iter().map(|e| e - mean).collect();
    let (re, im) = harmonic(t, &centred, omega, WINDOW.0, WINDOW.1);
    Some((re, im, mean))
}

/// Wavenumber from the phase of `re cos ωt + im sin ωt` = `a cos(ωt − φ)`:
/// for a progressive wave φ = k x, so k is the least-squares slope of the
/// unwrapped φ over [`PHASE_GAUGES`].
fn phase_slope(phases: &[(&str, f64, f64)]) -> Result<f64> {
    let mut pts: Vec<(f64, f64)> = PHASE_GAUGES
        .iter()
        .map(|g| {
            phases
                .iter()
                .find(|p| p.0 == *g)
                .map(|p| (p.1, p.2))
                .ok_or_else(|| anyhow!("probe column `{g}` missing"))
        })
        .collect::<Result<_>>()?;
    for i in 1..pts.len() {
        while pts[i].1 < pts[i - 1].1 {
            pts[i].1 += 2.0 * PI;
        }
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |s, p| {
        (s.0 + (p.0 - mx) * (p.1 - my), s.1 + (p.0 - mx).powi(2))
    });
    Ok(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    /// The command lines of papers/wave_maker/README.md and the doc comment.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        let cli = Cli::try_parse_from(["wave_maker_paper"]).unwrap();
        assert!(!cli.reuse && cli.only.is_empty() && cli.set.is_empty());
        let cli = Cli::try_parse_from([
            "wave_maker_paper",
            "--reuse",
            "--only",
            "still_0.02",
            "--set",
            "time.end=6",
            "--only",
            "default_0.02",
        ])
        .unwrap();
        assert!(cli.reuse);
        assert_eq!(cli.only, ["still_0.02", "default_0.02"]);
        assert_eq!(cli.set, ["time.end=6"]);
        assert!(Cli::try_parse_from(["wave_maker_paper", "--only", "nope"]).is_err());
    }
}
