//! `mps.source = MixedRelaxation(time: T)`: the mixed source with its
//! density part relaxing over a fixed time, `γ = Δt/T`, so that a smaller
//! time step does not strengthen the density part's velocity correction
//! (`Δt ∇P/ρ ∝ γ/Δt`). Measured on the L/l0 = 50 standing wave with the
//! still-water options and the free-surface test at 2.1 l0.

mod common;

use mpsbem::sim::Simulation;

const OPTIONS: &[&str] = &[
    "spacing=0.02",
    "mps.gradient=Corrected",
    "mps.wall_pressure=Hydrostatic",
    "mps.shifting=10.0",
    "mps.collision.distance=0.5",
    "mps.surface_radius=2.1",
];

fn wave(sets: &[&str], end: f64) -> Simulation<2> {
    let end = format!("time.end={end}");
    let mut all: Vec<&str> = OPTIONS.to_vec();
    all.extend_from_slice(sets);
    all.push(&end);
    common::sim2("cases2d/standing_wave.ron", &all)
}

fn fastest(sim: &Simulation<2>) -> f64 {
    let u = &sim.state.particles.velocity;
    u.iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// Largest particle speed over [from, end] s of the run, every step.
fn max_speed(sets: &[&str], from: f64, end: f64) -> f64 {
    let mut sim = wave(sets, end);
    let mut m: f64 = 0.0;
    while sim.time < end - 1e-12 {
        sim.step().expect("step");
        if sim.time >= from {
            m = m.max(fastest(&sim));
        }
    }
    m
}

/// At a step where `Δt/T = γ` the two sources are the same equation: the
/// runs agree to rounding (γ differs from 0.01 in its last bit at most).
#[test]
fn relaxation_time_at_its_step_is_the_mixed_source() {
    let step = ["time.max_dt=0.00128"];
    let mut a = wave(&[step[0], "mps.source=Mixed(gamma: 0.01)"], 1.0);
    let mut b = wave(&[step[0], "mps.source=MixedRelaxation(time: 0.128)"], 1.0);
    for _ in 0..50 {
        a.step().expect("Mixed");
        b.step().expect("MixedRelaxation");
    }
    let l0 = 0.02;
    let dx = a
        .state
        .particles
        .position
        .iter()
        .zip(&b.state.particles.position)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    assert!(dx < 1e-9 * l0, "largest position difference {dx:e} m");
}

/// A quarter of the default step (Courant 0.05 on sqrt(2 g h)): with the
/// fixed γ = 0.01 the spurious speed over 0.5-1 s nearly doubles
/// (measured 0.108 against 0.056 m/s in `papers/smoothing_damping/`); with
/// the relaxation time of γ = 0.01 at the default step it stays within
/// 20 % of the default run's (measured 0.062).
#[test]
fn relaxation_time_keeps_the_spurious_speed_when_the_step_shrinks() {
    let (from, end) = (0.5, 1.0);
    let default = max_speed(&["mps.source=Mixed(gamma: 0.01)"], from, end);
    let small = "time.max_dt=0.00032";
    let fixed = max_speed(&[small, "mps.source=Mixed(gamma: 0.01)"], from, end);
    let relaxed = max_speed(
        &[small, "mps.source=MixedRelaxation(time: 0.128)"],
        from,
        end,
    );
    println!("max speed over {from}-{end} s: default step {default:.4}, quarter step: fixed gamma {fixed:.4}, relaxation time {relaxed:.4} m/s");
    assert!(
        fixed > 1.5 * default,
        "fixed gamma at a quarter step: {fixed} m/s against {default} (the effect this option removes is gone?)"
    );
    assert!(
        relaxed < 1.2 * default,
        "relaxation time at a quarter step: {relaxed} m/s against {default} at the default step"
    );
}
