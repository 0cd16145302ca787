//! The time scheme's damping of a free-surface wave (`time.scheme`,
//! `mps::params::TimeScheme`), on the standing wave of
//! `cases2d/standing_wave.ron` at L/l0 = 50 and the default Courant number.
//!
//! The predictor scheme solves the pressure with the surface already moved
//! by `Δt u*`; for a wave mode that makes each step shrink the amplitude
//! by `1 − (ωΔt)²/2`, a loss of `2π² Δt / T` per period (2.13 % here,
//! Δt = 1.28 ms). The midpoint scheme (drift–kick–drift) has no such loss.
//! Checks, by the energy fit (`study::fit::fit_energy`, 0.2–4.8 s):
//! - the predictor's decay less the midpoint's is that analytic damping,
//!   within 25 % (measured 2.08 %, −3 %; the two fits' standard errors,
//!   0.18 and 0.04 %, make 25 % about three of them);
//! - the midpoint scheme's wave still decays (a free wave cannot gain
//!   energy), by less than the 1 % per period (measured
//!   0.14 ± 0.04 %).
//!
//! Options: the still-water options with the surface test at 2.1 l0, the
//! surface shift, the relaxed mixed source and the density target by
//! depth, as in `studies/standing_wave_midpoint.ron`.
//!
//! And the 3D slab's surface band, which holds with that scheme and target
//! only with a stiffer density part (`studies/standing_wave_3d_midpoint_stiff.ron`).

mod common;
use mpsbem::study::fit::fit_energy;
use mpsbem::study::metrics::window;

/// The case's own options besides the still-water and surface ones.
const OPTIONS: [&str; 5] = [
    "spacing=0.02",
    "time.end=4.8",
    "mps.source=MixedRelaxation(time: 0.064)",
    "mps.depth_target=true",
    "output.vtk=false",
];

/// The energy fit's decay per period and the run's largest time step.
fn decay(scheme: &str) -> (f64, f64) {
    let dir = common::tmp::TmpDir::new(&format!("time_scheme_{scheme}"));
    let set = format!("time.scheme={scheme}");
    let mut sets: Vec<&str> = OPTIONS.to_vec();
    sets.extend(common::STILL_WATER_OPTIONS);
    sets.extend(common::WAVE_SURFACE_OPTIONS);
    sets.push(&set);
    let mut sim = common::sim2("cases2d/standing_wave.ron", &sets);
    let dt = sim.dt();
    sim.run(&dir, true).expect("the run completes");
    let (t, e) = common::probe_series(&dir, "kinetic");
    let (t, e) = window(&t, &e, 0.2, f64::INFINITY);
    let fit = fit_energy(&t, &e).unwrap();
    println!(
        "{scheme}: dt {:.3} ms, period {:.4} s, decay per period {:.3} ± {:.3} %",
        1e3 * dt,
        fit.period(),
        100.0 * fit.decay_per_period(),
        100.0 * fit.decay_per_period_se()
    );
    (fit.decay_per_period(), dt)
}

#[test]
fn the_midpoint_scheme_removes_the_predictors_wave_damping() {
    let period = 1.1818;
    let (predictor, dt) = decay("Predictor");
    let (midpoint, dt_mid) = decay("Midpoint");
    assert_eq!(dt, dt_mid, "both runs step at the case's largest step");
    let analytic = 2.0 * std::f64::consts::PI.powi(2) * dt / period;
    println!(
        "predictor − midpoint {:.3} % per period, analytic predictor damping {:.3} %",
        100.0 * (predictor - midpoint),
        100.0 * analytic
    );
    assert!(
        ((predictor - midpoint) / analytic - 1.0).abs() < 0.25,
        "predictor {predictor}, midpoint {midpoint}: the difference is not 2π²Δt/T = {analytic} within 25 %"
    );
    assert!(
        midpoint > 0.0 && midpoint < 0.01,
        "midpoint decay per period {midpoint}"
    );
}

/// The 3D slab (`cases3d/standing_wave.ron`, L/l0 = 50) with the midpoint
/// scheme and the density target keeps its surface band when the density
/// part relaxes over 0.032 s (γ = Δt/time = 0.04): the largest speed over
/// 1.5–2.5 s stays within 15 % of the wave's own over its first second
/// (measured 0.060–0.061 m/s throughout 6 s). With the 0.064 s of the 2D
/// runs the slab's top row lifts off the band from 1.2 s and the largest
/// speed leaves the wave's at 1.8 s: 0.076 m/s, then 0.13 at 2.1 s and
/// 0.24 at 2.3 s (`papers/smoothing_damping/`, "The time step's damping").
#[test]
fn the_3d_slab_keeps_its_surface_band_with_the_stiffer_relaxation() {
    let dir = common::tmp::TmpDir::new("time_scheme_3d");
    let mut sets: Vec<&str> = vec![
        "time.end=2.5",
        "time.scheme=Midpoint",
        "mps.source=MixedRelaxation(time: 0.032)",
        "mps.depth_target=true",
        "output.vtk=false",
    ];
    sets.extend(common::STILL_WATER_OPTIONS);
    sets.extend(common::WAVE_SURFACE_OPTIONS);
    let mut sim = common::sim3("cases3d/standing_wave.ron", &sets);
    sim.run(&dir, true).expect("the run completes");
    let (t, speed) = common::probe_series(&dir, "max_speed");
    let largest = |from: f64, to: f64| common::largest_in(&t, &speed, from, to);
    let (wave, late) = (largest(0.0, 1.0), largest(1.5, 2.5));
    println!("largest speed: {wave:.4} m/s over 0–1 s, {late:.4} m/s over 1.5–2.5 s");
    assert!(
        late < 1.15 * wave,
        "the surface band is lost: {late} m/s over 1.5–2.5 s against the wave's {wave}"
    );
}
