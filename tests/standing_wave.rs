//! The mode-1 standing wave of `cases2d/standing_wave.ron` (L = 1 m,
//! h = 0.5 m, a = 0.01 m) at its default spacing: the period at the left
//! wall gauge against linear theory, T = 2π/ω with ω² = g k tanh(k h),
//! k = π/L: 1.1818 s. The tolerance, 1 %, is the acceptance bound;
//! the amplitude is small (a k = 0.03), so the nonlinear correction to the
//! period is far below it.
//!
//! Run with the still-water options (`papers/near_wall_flow/`): with the
//! default `MinPressure` scheme the gauge is noisy from spurious particle
//! motion and the period comes out +2.0 % (decay 6.6 % per period, `mpsbem
//! study studies/still_water_options.ron`); with the options (A = 10)
//! −0.39 % over 4 s (decay 0.18 % per period). 2.6 s simulated here: two periods after
//! the start-up window.
//!
//! The same run's `KineticEnergy` probe: the wave's energy is
//! `ρ g a² L / 4` per metre of tank width (linear theory), all of it
//! kinetic a quarter period after the start, when the surface is flat.
//! The start is subtle: a lattice displaced by a divergence-free linear
//! field keeps its potential energy (Σ m g ξ_y = 0), but the field's
//! Jacobian is `1 + det ∇ξ < 1` at second order, so the surface rows
//! start compressed, and lifting that deficit (a² k L coth(kh) / 2 of
//! area) from where it lies to the surface costs `ρ g a² L / 4` in deep
//! water. The solver's density correction releases it in the first
//! 0.1 s (the kinetic energy spikes to 0.14–0.44 J/m at 0.01 s, then
//! falls); the check is that the wave comes out of that with its linear
//! energy. Measured +2.2 % here, +0.3 % and +0.8 % at L/l0 = 100
//! (Courant 0.05) and 200 with the relaxed source of
//! `studies/standing_wave_energy_steps.ron`; the bound is 3 %. The
//! energy fit's period (`study::fit::fit_energy`) must meet the gauge's 1 %.

mod common;
use mpsbem::study::fit::fit_energy;
use mpsbem::study::metrics::{period, window};

#[test]
fn standing_wave_period_matches_linear_theory() {
    let (g, h, l) = (9.81f64, 0.5f64, 1.0f64);
    let k = std::f64::consts::PI / l;
    let target = 2.0 * std::f64::consts::PI / (g * k * (k * h).tanh()).sqrt();
    assert!((target - 1.1818).abs() < 1e-4, "{target}");
    let dir = common::tmp::TmpDir::new("standing_wave_period");
    let mut sim = common::sim2(
        "cases2d/standing_wave.ron",
        &[
            "time.end=2.6",
            "mps.gradient=Corrected",
            "mps.wall_pressure=Hydrostatic",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
        ],
    );
    sim.run(&dir, true).expect("the run completes");
    let (names, rows) = mpsbem::output::read_csv(&dir.join("probes.csv")).unwrap();
    let gauge = names.iter().position(|n| n == "left_wall").unwrap();
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let x: Vec<f64> = rows.iter().map(|r| r[gauge]).collect();
    let (t, x) = window(&t, &x, 0.2, f64::INFINITY);
    let measured = period(&t, &x).unwrap();
    println!("standing wave period {measured:.4} s, target {target:.4} s");
    assert!(
        (measured / target - 1.0).abs() < 0.01,
        "period {measured} s against {target} s"
    );

    let col = names.iter().position(|n| n == "kinetic").unwrap();
    let e: Vec<f64> = rows.iter().map(|r| r[col]).collect();
    let t_all: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let (a, rho) = (0.01, 1000.0);
    let potential = rho * g * a * a * l / 4.0;
    let (_, first) = window(&t_all, &e, 0.2, 0.45);
    let peak = first.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "kinetic energy at the first flat surface {peak:.5} J/m, initial potential energy {potential:.5} J/m ({:+.2} %)",
        100.0 * (peak / potential - 1.0)
    );
    assert!(
        (peak / potential - 1.0).abs() < 0.03,
        "kinetic energy {peak} J/m against {potential} J/m"
    );
    let (te, ee) = window(&t_all, &e, 0.2, f64::INFINITY);
    let fit = fit_energy(&te, &ee).unwrap();
    println!(
        "energy fit: period {:.4} s, decay per period {:.3} ± {:.3} %",
        fit.period(),
        100.0 * fit.decay_per_period(),
        100.0 * fit.decay_per_period_se()
    );
    assert!(
        (fit.period() / target - 1.0).abs() < 0.01,
        "energy period {} s against {target} s",
        fit.period()
    );
}

/// The same wave started a quarter period later (`time_phase: π/2`): a flat
/// lattice moving with the linear wave's velocity field, run with `preset:
/// Wave` (the standing wave's set). Its kinetic energy
/// at t = 0 is the wave's `ρ g a² L / 4` (a midpoint sum of a smooth field
/// over 100 × 50 cells: the 0.5 % bound is the lattice's quadrature error
/// with margin), and the surface at the walls (the antisymmetric part of
/// the two gauges, free of the level's drift) then reaches its trough, `−a`
/// at the left wall, `T/4` after the start: depth within 3 % (the period
/// test's start-up bound above) and time within 2 % of T.
#[test]
fn a_flat_start_reaches_the_trough_a_quarter_period_later() {
    let (g, h, l, a, rho) = (9.81f64, 0.5f64, 1.0f64, 0.01f64, 1000.0f64);
    let k = std::f64::consts::PI / l;
    let period = 2.0 * std::f64::consts::PI / (g * k * (k * h).tanh()).sqrt();
    let dir = common::tmp::TmpDir::new("standing_wave_flat_start");
    let mut sim = common::sim2(
        "cases2d/standing_wave.ron",
        &[
            "time.end=0.45",
            "preset=Wave",
            "fluid_blocks.0.surface=Cosine(amplitude: 0.01, wavelength: 2.0, time_phase: 1.5707963267948966)",
        ],
    );
    sim.run(&dir, true).expect("the run completes");
    let (names, rows) = mpsbem::output::read_csv(&dir.join("probes.csv")).unwrap();
    let col = |name: &str| names.iter().position(|n| n == name).unwrap();
    let (left, right, kinetic) = (col("left_wall"), col("right_wall"), col("kinetic"));
    // The antisymmetric part, free of the level's drift.
    let anti = |r: &Vec<f64>| 0.5 * (r[left] - r[right]);
    let energy = rho * g * a * a * l / 4.0;
    let start = rows[0][kinetic];
    println!("kinetic energy at the start {start:.5} J/m, the wave's {energy:.5} J/m");
    assert!(
        (start / energy - 1.0).abs() < 0.005,
        "kinetic energy {start} J/m against {energy} J/m"
    );
    assert!(
        (rows[0][left] - h).abs() < 1e-6 && (rows[0][right] - h).abs() < 1e-6,
        "the surface starts flat: {} and {} m",
        rows[0][left],
        rows[0][right]
    );
    let trough = rows
        .iter()
        .min_by(|x, y| anti(x).total_cmp(&anti(y)))
        .unwrap();
    let (t, depth) = (trough[0], -anti(trough));
    println!(
        "left wall trough {depth:.5} m below still water at {t:.3} s (T/4 = {:.3} s)",
        period / 4.0
    );
    assert!(
        (depth / a - 1.0).abs() < 0.03,
        "trough depth {depth} m against {a} m"
    );
    assert!(
        (t - period / 4.0).abs() < 0.02 * period,
        "trough at {t} s against T/4 = {} s",
        period / 4.0
    );
}
