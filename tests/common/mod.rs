//! Shared helpers for the integration tests: load a shipped case with
//! overrides and build its simulation.
#![allow(dead_code)]

pub mod cli;
pub mod tmp;

use mpsbem::case::{load::apply_overrides, parse_case, Case, Setup};
use mpsbem::sim::Simulation;
use std::path::PathBuf;

/// The still-water options: corrected gradient, hydrostatic mirror
/// pressure, shifting A = 10, collision at 0.5 l0 (why each one:
/// `hydrostatic_2d_velocities_stay_small` in `tests/hydrostatic.rs`).
pub const STILL_WATER_OPTIONS: &[&str] = &[
    "mps.gradient=Corrected",
    "mps.wall_pressure=Hydrostatic",
    "mps.shifting=10.0",
    "mps.collision.distance=0.5",
];

/// The standing wave's surface options on top of the still-water ones:
/// the free-surface test at 2.1 l0 and the surface row shifted along the
/// surface (why: `papers/smoothing_damping/`, "The free-surface test at
/// 2.1 l0 keeps the wave" and "The surface row shifted along the surface").
pub const WAVE_SURFACE_OPTIONS: &[&str] = &["mps.surface_radius=2.1", "mps.surface_shifting=10.0"];

/// Path of a file in the repository.
pub fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Parses a shipped case file and applies `--set`-style overrides.
pub fn case(path: &str, sets: &[&str]) -> Case {
    let file = repo(path);
    let dir = file.parent().map(|d| d.to_path_buf());
    let text = std::fs::read_to_string(&file).expect("case file readable");
    let case = parse_case(&text, path).expect("shipped case parses");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let mut case = apply_overrides(&case, &sets).expect("overrides apply");
    case.source_dir = dir;
    case
}

/// Directory of a shipped case (mesh files are relative to it).
fn case_dir(path: &str) -> PathBuf {
    repo(path).parent().map(PathBuf::from).unwrap_or_default()
}

pub fn setup2(path: &str, sets: &[&str]) -> Setup<2> {
    Setup::<2>::from_case_in(&case(path, sets), &case_dir(path)).expect("case sets up")
}

pub fn setup3(path: &str, sets: &[&str]) -> Setup<3> {
    Setup::<3>::from_case_in(&case(path, sets), &case_dir(path)).expect("case sets up")
}

pub fn sim2(path: &str, sets: &[&str]) -> Simulation<2> {
    Simulation::new(setup2(path, sets))
}

pub fn sim3(path: &str, sets: &[&str]) -> Simulation<3> {
    Simulation::new(setup3(path, sets))
}

/// The index of the case's `energy` probe (`MechanicalEnergy`).
pub fn energy_probe<const D: usize>(sim: &Simulation<D>) -> usize {
    sim.probes
        .iter()
        .position(|p| p.name() == "energy")
        .expect("energy probe in the case")
}

/// Steps `sim` to `end`; returns the largest rise of its `energy` probe
/// (`MechanicalEnergy`) above the start, as a fraction of it, and when.
pub fn energy_rise_to<const D: usize>(sim: &mut Simulation<D>, end: f64) -> (f64, f64) {
    let k = energy_probe(sim);
    let e0 = sim.probe_values()[k];
    let (mut rise, mut at) = (0.0f64, 0.0);
    while sim.time < end - 1e-9 {
        if let Err(e) = sim.step() {
            panic!("{D}D step at t = {}: {e}", sim.time);
        }
        let r = sim.probe_values()[k] / e0 - 1.0;
        if r > rise {
            (rise, at) = (r, sim.time);
        }
    }
    (rise, at)
}

/// Height of the highest particle centre (the last coordinate).
pub fn fluid_top<const D: usize>(p: &mpsbem::particles::Particles<D>) -> f64 {
    p.position
        .iter()
        .map(|x| x[D - 1])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A probe's column of `DIR/probes.csv` with the time column: `(t, values)`.
pub fn probe_series(dir: &std::path::Path, probe: &str) -> (Vec<f64>, Vec<f64>) {
    let (names, rows) = mpsbem::output::read_csv(&dir.join("probes.csv")).expect("probes.csv");
    let col = names
        .iter()
        .position(|n| n == probe)
        .unwrap_or_else(|| panic!("no probe {probe} in probes.csv"));
    rows.iter().map(|r| (r[0], r[col])).unzip()
}

/// The largest of `values` at times in `(from, to]` (0 if none).
pub fn largest_in(t: &[f64], values: &[f64], from: f64, to: f64) -> f64 {
    t.iter()
        .zip(values)
        .filter(|(&s, _)| s > from && s <= to)
        .map(|(_, &v)| v)
        .fold(0.0, f64::max)
}

/// The PPE walk's samples (`ppe::density_and_rows`) at the simulation's
/// current positions and velocities, measuring `term`.
pub fn density_samples<const D: usize>(
    sim: &Simulation<D>,
    term: mpsbem::mps::ppe::VelocityTerm,
) -> Vec<mpsbem::mps::ppe::DensitySample> {
    mpsbem::mps::ppe::density_and_rows(
        mpsbem::linalg::csr::CsrMatrix::zeros(0, 0),
        &sim.state.neighborhood(),
        &sim.params,
        &sim.state.particles.velocity,
        term,
        1e-3,
        sim.state.particles.len(),
    )
    .expect("rows")
    .1
}
