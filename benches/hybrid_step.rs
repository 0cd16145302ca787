//! What the far field saves: `cargo bench --bench hybrid_step [-- --steps N] [--rounds R]`.
//!
//! The standing wave at L/l0 = 100 on one thread, as the all-particle tank
//! (`cases2d/standing_wave.ron`, 5000 particles over the 0.5 m depth) and
//! as the hybrid (`cases2d/hybrid_standing_wave.ron`, 2500 particles over
//! the upper 0.25 m, the far field below), both with the hybrid case's
//! options (the still-water options, the surface test at 2.1 l0) and the
//! same time step. Each builds a fresh simulation (not timed; the hybrid's
//! includes the one-off BEM inversion, printed), runs 20 warm-up steps and
//! times `--steps` steps (default 200); the two are measured round-robin
//! `--rounds` times (default 3) and each shows its fastest round, because
//! the load of a shared machine drifts.
//!
//! Columns: particles, ms per step, particle-steps per second, and for the
//! hybrid the junction's share of the step (its two mat-vecs with the
//! junction block of the once-inverted map, the marker motion and the
//! pressure sampling). `ratio` is the all-particle step time over the
//! hybrid's: the wall-clock gain per step of covering the deep water with
//! the far field.

use std::time::Instant;

use anyhow::Result;
use mpsbem::case::load::apply_overrides;
use mpsbem::case::{parse_case, Setup};
use mpsbem::sim::Simulation;

const WARMUP: usize = 20;

/// The hybrid case's band options, applied to the all-particle tank too.
const OPTIONS: &[&str] = &[
    "mps.gradient=Corrected",
    "mps.wall_pressure=Hydrostatic",
    "mps.shifting=10.0",
    "mps.collision.distance=0.5",
    "mps.surface_radius=2.1",
    "output.vtk=false",
    "time.end=100.0",
];

struct Row {
    n: usize,
    ms_per_step: f64,
    junction_share: Option<f64>,
    build_s: Option<f64>,
}

fn run(text: &str, origin: &str, steps: usize) -> Result<Row> {
    let case = parse_case(text, origin)?;
    let sets: Vec<String> = OPTIONS.iter().map(|s| s.to_string()).collect();
    let case = apply_overrides(&case, &sets)?;
    let mut sim = Simulation::new(Setup::<2>::from_case(&case)?);
    let build_s = sim.junction.as_ref().map(|j| {
        let t = j.build_times();
        t.assemble_s + t.factor_s + t.solve_s
    });
    for _ in 0..WARMUP {
        sim.step()?;
    }
    let j0 = sim.junction_seconds;
    let start = Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let wall = start.elapsed().as_secs_f64();
    Ok(Row {
        n: sim.state.particles.len(),
        ms_per_step: 1e3 * wall / steps as f64,
        junction_share: sim
            .junction
            .as_ref()
            .map(|_| (sim.junction_seconds - j0) / wall),
        build_s,
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut steps, mut rounds) = (200, 3);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--steps" => steps = it.next().map(|v| v.parse()).transpose()?.unwrap_or(steps),
            "--rounds" => rounds = it.next().map(|v| v.parse()).transpose()?.unwrap_or(rounds),
            _ => {}
        }
    }
    let cases = [
        (
            "all-particle",
            include_str!("../cases2d/standing_wave.ron"),
            "cases2d/standing_wave.ron",
        ),
        (
            "hybrid",
            include_str!("../cases2d/hybrid_standing_wave.ron"),
            "cases2d/hybrid_standing_wave.ron",
        ),
    ];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    println!(
        "2D standing wave, L/l0 = 100, one thread, {steps} timed steps after {WARMUP} warm-up, best of {rounds} rounds"
    );
    let mut best: Vec<Option<Row>> = vec![None, None];
    for _ in 0..rounds {
        for (k, (_, text, origin)) in cases.iter().enumerate() {
            let r = pool.install(|| run(text, origin, steps))?;
            if best[k]
                .as_ref()
                .is_none_or(|b| r.ms_per_step < b.ms_per_step)
            {
                best[k] = Some(r);
            }
        }
    }
    println!(
        "{:<14} {:>6} {:>9} {:>8} {:>15} {:>12}",
        "run", "N", "ms/step", "Mps/s", "junction share", "BEM build s"
    );
    for ((label, _, _), r) in cases.iter().zip(&best) {
        let Some(r) = r else { continue };
        println!(
            "{:<14} {:>6} {:>9.2} {:>8.3} {:>15} {:>12}",
            label,
            r.n,
            r.ms_per_step,
            r.n as f64 / r.ms_per_step / 1e3,
            r.junction_share
                .map_or("—".into(), |s| format!("{:.1} %", 100.0 * s)),
            r.build_s.map_or("—".into(), |s| format!("{s:.3}")),
        );
    }
    if let (Some(a), Some(h)) = (&best[0], &best[1]) {
        println!(
            "ratio (all-particle ms/step over hybrid ms/step): {:.2}",
            a.ms_per_step / h.ms_per_step
        );
    }
    Ok(())
}
