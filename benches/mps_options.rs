//! Cost of each MPS option per particle-step:
//! `cargo bench --bench mps_options [-- FILTER...] [--steps N]`.
//!
//! The 2D dam break of `cases2d/dam_break.ron` at spacing a/90 (≈ 16k fluid
//! particles) on one thread (a one-thread rayon pool), once per option
//! variant: the base (the case defaults: `Mixed(gamma: 0.01)` source,
//! `MinPressure` gradient, no smoothing, no shifting) and each option
//! changed alone. Each variant builds a fresh simulation (not timed), runs
//! 20 warm-up steps, then times `--steps` steps (default 100, a multiple of
//! the re-sort interval 25 so AMG rebuilds are represented at their real
//! rate).
//!
//! Columns: `Mps/s`, particle-steps per second (N × steps / wall time of
//! the timed steps); `rel`, that against the base row; `PPE it`, mean PPE
//! iterations per step; `expl ms`, `dens ms`, `asm ms`, `corr ms`: time
//! per step in the explicit phase (with the start-of-step walk of
//! `ErrorCompensating`), the density phase (where the source terms' sums
//! are), the PPE assembly and the correction (gradient, smoothing,
//! shifting). On a shared machine the load drifts during the run, so the
//! variants are measured round-robin `--rounds` times (default 2) and each
//! row shows its fastest round. Options differ in
//! their neighbour walks (ErrorCompensating adds one at the start of the
//! step, Symmetric one for the local minima, smoothing one per pass) and in
//! the PPE they produce, which changes the iteration count.
//!
//! FILTER words select rows whose label contains any of them; other
//! `--flags` (cargo's `--bench`) are ignored. A failed variant prints its
//! error in place of the row.

use std::time::Instant;

use anyhow::Result;
use mpsbem::case::load::apply_overrides;
use mpsbem::case::{parse_case, Setup};
use mpsbem::sim::Simulation;

const WARMUP: usize = 20;
const A: f64 = 0.146;

/// Label and the `--set` overrides of each variant.
const VARIANTS: &[(&str, &[&str])] = &[
    ("base (Mixed, MinPressure)", &[]),
    ("source=Density", &["mps.source=Density"]),
    ("source=HigherOrder", &["mps.source=HigherOrder"]),
    (
        "source=ErrorCompensating",
        &["mps.source=ErrorCompensating"],
    ),
    ("gradient=Difference", &["mps.gradient=Difference"]),
    ("gradient=Symmetric", &["mps.gradient=Symmetric"]),
    ("gradient=Corrected", &["mps.gradient=Corrected"]),
    // The corrective matrix's moment summed in the density walk.
    (
        "+ divergence=Corrected",
        &["mps.gradient=Corrected", "mps.divergence=Corrected"],
    ),
    // One more walk at the collision distance for the contact counts.
    (
        "collision=Shared(0.9,e=1)",
        &["mps.collision=Some((distance: 0.9, restitution: 1.0, contacts: Shared))"],
    ),
    (
        "wall_pressure=Hydrostatic",
        &["mps.wall_pressure=Hydrostatic"],
    ),
    (
        "smoothing 1 pass",
        &["mps.pressure_smoothing=(passes: 1, weight: 0.5)"],
    ),
    (
        "smoothing 4 passes",
        &["mps.pressure_smoothing=(passes: 4, weight: 0.5)"],
    ),
    ("shifting=10", &["mps.shifting=10.0"]),
    (
        "+ surface_shifting=10",
        &["mps.shifting=10.0", "mps.surface_shifting=10.0"],
    ),
    // One more neighbour walk per step for the flagged neighbours' offsets.
    ("depth_target", &["mps.depth_target=true"]),
    // The same walks as the predictor: the second drift is a plain loop.
    ("scheme=Midpoint", &["time.scheme=Midpoint"]),
    // A diagnostic, not an option of the flow: the energy ledger's nine
    // sums over the particles per step (any EnergyWork probe turns it on).
    (
        "energy ledger",
        &["output.probes=[EnergyWork(name: \"shift\", by: Shifting)]"],
    ),
    // The standing wave's set (papers/smoothing_damping/), all at once.
    (
        "wave set",
        &[
            "mps.gradient=Corrected",
            "mps.wall_pressure=Hydrostatic",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
            "mps.surface_radius=2.1",
            "mps.surface_shifting=10.0",
            "mps.depth_target=true",
            "mps.source=MixedRelaxation(time: 0.032)",
            "time.scheme=Midpoint",
        ],
    ),
];

struct Row {
    n: usize,
    mps: f64,
    ppe: f64,
    explicit_ms: f64,
    density_ms: f64,
    assembly_ms: f64,
    correction_ms: f64,
}

fn run(sets: &[&str], steps: usize) -> Result<Row> {
    let text = include_str!("../cases2d/dam_break.ron");
    let case = parse_case(text, "cases2d/dam_break.ron")?;
    let mut all = vec![
        format!("spacing={}", A / 90.0),
        "time.end=10.0".to_string(),
        "output.vtk=false".to_string(),
    ];
    all.extend(sets.iter().map(|s| s.to_string()));
    let case = apply_overrides(&case, &all)?;
    let mut sim = Simulation::new(Setup::<2>::from_case(&case)?);
    for _ in 0..WARMUP {
        sim.step()?;
    }
    let (times0, iters0) = (sim.times, sim.solver.total_iterations);
    let start = Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let wall = start.elapsed().as_secs_f64();
    let n = sim.state.particles.len();
    let per_step = |a: f64, b: f64| 1e3 * (a - b) / steps as f64;
    Ok(Row {
        n,
        mps: (n * steps) as f64 / wall / 1e6,
        ppe: (sim.solver.total_iterations - iters0) as f64 / steps as f64,
        explicit_ms: per_step(sim.times.explicit, times0.explicit),
        density_ms: per_step(sim.times.density, times0.density),
        assembly_ms: per_step(sim.times.assembly, times0.assembly),
        correction_ms: per_step(sim.times.correction, times0.correction),
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut steps = 100;
    let mut rounds = 2;
    let mut filters = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--steps" {
            if let Some(v) = it.next() {
                steps = v.parse()?;
            }
        } else if a == "--rounds" {
            if let Some(v) = it.next() {
                rounds = v.parse()?;
            }
        } else if !a.starts_with("--") {
            filters.push(a.clone());
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    println!(
        "2D dam break, a/90, one thread, {steps} timed steps after {WARMUP} warm-up, best of {rounds} rounds"
    );
    let chosen: Vec<_> = VARIANTS
        .iter()
        .filter(|(label, _)| {
            filters.is_empty() || filters.iter().any(|f| label.contains(f.as_str()))
        })
        .collect();
    let mut best: Vec<Option<std::result::Result<Row, String>>> =
        chosen.iter().map(|_| None).collect();
    for _ in 0..rounds {
        for (k, (_, sets)) in chosen.iter().enumerate() {
            let r = pool
                .install(|| run(sets, steps))
                .map_err(|e| format!("{e:#}"));
            let keep = match (&best[k], &r) {
                (Some(Ok(b)), Ok(n)) => n.mps > b.mps,
                (Some(Ok(_)), Err(_)) => false,
                _ => true,
            };
            if keep {
                best[k] = Some(r);
            }
        }
    }
    println!(
        "{:<28} {:>6} {:>7} {:>6} {:>7} {:>8} {:>8} {:>7} {:>8}",
        "variant", "N", "Mps/s", "rel", "PPE it", "expl ms", "dens ms", "asm ms", "corr ms"
    );
    let mut base = None;
    for ((label, _), r) in chosen.iter().zip(best) {
        match r {
            Some(Ok(r)) => {
                let b = *base.get_or_insert(r.mps);
                println!(
                    "{:<28} {:>6} {:>7.3} {:>6.2} {:>7.1} {:>8.2} {:>8.2} {:>7.2} {:>8.2}",
                    label,
                    r.n,
                    r.mps,
                    r.mps / b,
                    r.ppe,
                    r.explicit_ms,
                    r.density_ms,
                    r.assembly_ms,
                    r.correction_ms
                );
            }
            Some(Err(e)) => println!("{label:<28} failed: {e}"),
            None => {}
        }
    }
    Ok(())
}
