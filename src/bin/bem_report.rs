//! Regenerates the numbers and plots of papers/bem/:
//! `cargo run --release --bin bem_report` (about half a minute).
//! Writes papers/bem/results.json and three PNGs.

use clap::Parser;
use mpsbem::bem::checks::{dtn_box, dtn_box_with, sphere_added_mass, wavemaker};
use mpsbem::bem::{signal, Elements, FarFieldConfig, Tank};
use mpsbem::output;
use std::f64::consts::PI;
use std::path::Path;
use std::process::ExitCode;

type Series = (String, Vec<(f64, f64)>, bool);

/// (label, points, markers?) to the crate's PNG plotter.
fn plot(path: &Path, title: &str, xl: &str, yl: &str, series: &[Series]) -> anyhow::Result<()> {
    let s: Vec<output::Series> = series
        .iter()
        .map(|(l, p, m)| {
            if *m {
                output::Series::markers(l, p.clone())
            } else {
                output::Series::line(l, p.clone())
            }
        })
        .collect();
    output::plot_xy(path, title, xl, yl, &s)
}

fn parse(ron: &str) -> anyhow::Result<FarFieldConfig> {
    Ok(ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(ron)?)
}

/// Regenerates papers/bem/: the numbers and plots of the BEM far-field
/// checks.
///
/// Runs the DtN convergence checks (2D and 3D), sphere added mass, a 2D
/// standing wave and the wave maker (about a minute), prints the tables and
/// writes results.json and the PNGs in papers/bem/. Takes no arguments.
#[derive(Parser)]
struct Cli {}

fn main() -> ExitCode {
    let Cli {} = Cli::parse();
    mpsbem::exit::report(run())
}

fn run() -> anyhow::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("papers/bem");
    std::fs::create_dir_all(&dir)?;
    let mut results = serde_json::Map::new();

    // DtN convergence, 2D and 3D.
    let d2: Vec<_> = [8.0, 16.0, 32.0, 64.0, 128.0, 256.0]
        .iter()
        .map(|n| dtn_box::<2>(&[1.0], 0.5, 1.0 / n))
        .collect::<Result<_, _>>()?;
    let d2l: Vec<_> = [8.0, 16.0, 32.0, 64.0, 128.0, 256.0]
        .iter()
        .map(|n| dtn_box_with::<2>(Elements::Linear, &[1.0], 0.5, 1.0 / n))
        .collect::<Result<_, _>>()?;
    let d3: Vec<_> = [4.0, 8.0, 12.0, 16.0, 24.0]
        .iter()
        .map(|n| dtn_box::<3>(&[1.0, 1.0], 0.5, 1.0 / n))
        .collect::<Result<_, _>>()?;
    for c in d2.iter().chain(&d2l).chain(&d3) {
        println!("DtN {:>5} panels h {:.5}: ratio {:.6} exact {:.6} err {:.3e} corner {:.3e} other {:.3e}", c.panels, c.panel_size, c.ratio, c.exact, c.rel_error, c.corner_error, c.interior_error);
    }
    let lg = |v: &[mpsbem::bem::checks::DtnCheck]| {
        v.iter()
            .map(|c| (c.panel_size.log10(), c.rel_error.log10()))
            .collect::<Vec<_>>()
    };
    let slope = |v: &[mpsbem::bem::checks::DtnCheck], p: f64| {
        let (h0, e0) = (v[0].panel_size, v[0].rel_error);
        v.iter()
            .map(|c| {
                (
                    c.panel_size.log10(),
                    (e0 * (c.panel_size / h0).powf(p)).log10(),
                )
            })
            .collect::<Vec<_>>()
    };
    plot(
        &dir.join("dtn_convergence.png"),
        "DtN check: relative error of projected flux/potential vs k tanh(kh)",
        "log10 panel size [m]",
        "log10 relative error",
        &[
            ("2D constant elements".into(), lg(&d2), true),
            ("2D linear elements".into(), lg(&d2l), true),
            ("3D flat triangles".into(), lg(&d3), true),
            (
                "slope 1.5 (from 2D coarsest)".into(),
                slope(&d2, 1.5),
                false,
            ),
            (
                "slope 1.5 (from 3D coarsest)".into(),
                slope(&d3, 1.5),
                false,
            ),
        ],
    )?;
    results.insert("dtn_2d".into(), serde_json::to_value(&d2)?);
    results.insert("dtn_2d_linear".into(), serde_json::to_value(&d2l)?);
    let corner = |v: &[mpsbem::bem::checks::DtnCheck]| {
        v.iter()
            .map(|c| (c.panel_size.log10(), c.corner_error.log10()))
            .collect::<Vec<_>>()
    };
    plot(
        &dir.join("dtn_corner_flux.png"),
        "DtN check 2D: pointwise flux error at the free-surface/wall corner unknown",
        "log10 panel size [m]",
        "log10 |q - q_exact| / max q",
        &[
            ("constant elements (corner panel)".into(), corner(&d2), true),
            (
                "linear elements (inset corner node)".into(),
                corner(&d2l),
                true,
            ),
        ],
    )?;
    results.insert("dtn_3d".into(), serde_json::to_value(&d3)?);

    // Sphere added mass.
    let sph: Vec<(usize, f64)> = [0.6, 0.3, 0.15, 0.075]
        .iter()
        .map(|s| sphere_added_mass(1.0, *s))
        .collect::<Result<_, _>>()?;
    for (n, r) in &sph {
        println!("sphere {n} panels: m/m_exact {r:.5}");
    }
    results.insert("sphere".into(), serde_json::to_value(&sph)?);

    // Standing wave 2D.
    let cfg = parse(
        r#"(panel_size: 0.015625, elements: Linear,
            parts: [(name: "fs", bc: FreeSurface), (name: "walls", bc: Wall)],
            shapes: [Box(lo: [0.0, -0.5], hi: [1.0, 0.0], part: "walls", faces: [(face: "top", part: "fs")])],
            standing_wave: (amplitude: 0.001),
            gauges: [(name: "left", position: [0.0])])"#,
    )?;
    let mut tank = Tank::<2>::new(&cfg, 9.81)?;
    let w = (9.81 * PI * (PI * 0.5f64).tanh()).sqrt();
    let tp = 2.0 * PI / w;
    let (mut t, mut y) = (vec![0.0], vec![tank.gauge_values()[0]]);
    while tank.time < 21.25 * tp {
        tank.step(0.01);
        t.push(tank.time);
        y.push(tank.gauge_values()[0]);
    }
    let p = signal::mean_period(&t, &y).unwrap_or(f64::NAN);
    let pk = signal::peaks(&t, &y);
    let change = (pk[pk.len() - 1].1 - pk[0].1) / pk[0].1;
    println!("standing wave: period {p:.5} vs {tp:.5}, amplitude change {change:+.3e}");
    results.insert("standing_wave_2d".into(), serde_json::json!({"period": p, "analytic": tp, "period_error": (p - tp) / tp, "amplitude_change": change, "periods": pk.len() - 1}));
    let last: Vec<(f64, f64)> = t
        .iter()
        .zip(&y)
        .filter(|(ti, _)| **ti > 16.0 * tp)
        .map(|(a, b)| (*a, 1e3 * b))
        .collect();
    let exact: Vec<(f64, f64)> = last.iter().map(|(ti, _)| (*ti, (w * ti).cos())).collect();
    plot(
        &dir.join("standing_wave_gauge.png"),
        "Standing wave 2D, gauge at x = 0, periods 16-21",
        "t [s]",
        "eta [mm]",
        &[
            (
                "BEM (linear elements, 196 nodes, RK4 dt = 0.01 s)".into(),
                last,
                false,
            ),
            ("A cos(wt), w^2 = g k tanh kh".into(), exact, false),
        ],
    )?;

    // Wave maker.
    let wm = |beach: bool| {
        let b = if beach {
            "beach: (start: 6.0, length: 4.0, strength: 6.0),"
        } else {
            ""
        };
        parse(&format!(
            r#"(panel_size: 0.05, elements: Linear,
                parts: [(name: "fs", bc: FreeSurface), (name: "walls", bc: Wall), (name: "paddle", bc: Paddle)],
                shapes: [Box(lo: [0.0, -0.5], hi: [10.0, 0.0], part: "walls", faces: [(face: "top", part: "fs"), (face: "x-", part: "paddle")])],
                paddle: (kind: Piston, stroke: 0.01, period: 1.0),
                {b})"#
        ))
    };
    let r = wavemaker(&wm(true)?, 9.81, 0.02, (1.0, 5.0), (22.0, 30.0))?;
    let nob = wavemaker(&wm(false)?, 9.81, 0.02, (1.0, 5.0), (22.0, 30.0))?;
    println!("wavemaker {:?}\nno beach {:?}", r, nob);
    results.insert("wavemaker".into(), serde_json::to_value(&r)?);
    results.insert("wavemaker_no_beach".into(), serde_json::to_value(&nob)?);
    // Snapshot of the free surface and the envelope along the tank.
    let mut tank = Tank::<2>::new(&wm(true)?, 9.81)?;
    let pts = tank.surface_points();
    let mut env = vec![0.0f64; pts.len()];
    while tank.time < 30.0 {
        tank.step(0.02);
        if tank.time > 25.0 {
            for (e, v) in env.iter_mut().zip(&tank.eta) {
                *e = e.max(v.abs());
            }
        }
    }
    let mut snap: Vec<(f64, f64)> = pts
        .iter()
        .zip(&tank.eta)
        .map(|(p, e)| (p.x, 1e3 * e))
        .collect();
    snap.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut envp: Vec<(f64, f64)> = pts.iter().zip(&env).map(|(p, e)| (p.x, 1e3 * e)).collect();
    envp.sort_by(|a, b| a.0.total_cmp(&b.0));
    let biesel = vec![
        (0.0, 1e3 * 0.5 * r.biesel * 0.01),
        (10.0, 1e3 * 0.5 * r.biesel * 0.01),
    ];
    plot(
        &dir.join("wavemaker_surface.png"),
        "Piston wave maker, h = 0.5 m, T = 1 s, S = 1 cm; beach from x = 6 m",
        "x [m]",
        "eta [mm]",
        &[
            ("eta at t = 30 s".into(), snap, false),
            ("max |eta|, t in [25, 30] s".into(), envp, false),
            ("Biesel H/2".into(), biesel, false),
        ],
    )?;

    std::fs::write(
        dir.join("results.json"),
        serde_json::to_string_pretty(&results)?,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    #[test]
    fn takes_no_arguments() {
        Cli::command().debug_assert();
        assert!(Cli::try_parse_from(["bem_report"]).is_ok());
        assert!(Cli::try_parse_from(["bem_report", "x"]).is_err());
    }
}
