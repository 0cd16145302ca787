//! The MPS–BEM hybrid (`coupling`): particles in the upper half of the
//! standing-wave tank, the linear far field below, joined at the junction
//! (`cases2d/hybrid_standing_wave.ron`, L/l0 = 50 here for speed).

mod common;

use mpsbem::sim::Simulation;
use mpsbem::study::fit::fit_damped;

const CASE: &str = "cases2d/hybrid_standing_wave.ron";

fn hybrid(sets: &[&str]) -> Simulation<2> {
    let mut all = vec!["spacing=0.02", "far_field.panel_size=0.02"];
    all.extend_from_slice(sets);
    common::sim2(CASE, &all)
}

/// Still water: the band's pressure at the junction is hydrostatic, so the
/// far field gets `∂φ/∂t` = const and stays at rest: the junction markers
/// do not move and the water stays still.
#[test]
fn hybrid_still_water_stays_still() {
    let mut sim = hybrid(&["fluid_blocks.0.surface=None", "time.end=2.0"]);
    let top = common::fluid_top(&sim.state.particles);
    let (mut marker_speed, mut particle_speed): (f64, f64) = (0.0, 0.0);
    let (mut p_sum, mut p_n) = (0.0, 0);
    while sim.time < 2.0 - 1e-12 {
        sim.step().expect("step");
        let j = sim.junction.as_ref().expect("hybrid case has a junction");
        let m = &sim.state.markers;
        for k in j.markers() {
            marker_speed = marker_speed.max(m.velocity[k].norm());
        }
        if sim.time > 1.0 {
            for u in &sim.state.particles.velocity {
                particle_speed = particle_speed.max(u.norm());
            }
            p_sum += j.pressure.iter().sum::<f64>() / j.len() as f64;
            p_n += 1;
        }
    }
    // sqrt(g H) of the whole 0.5 m depth.
    let scale = (9.81f64 * 0.5).sqrt();
    let p_mean = p_sum / p_n as f64;
    // Where P = 0 sits: on the top particles' centres (here 0.48 m: 12
    // rows of 0.02 m fill the 0.25 m band), or, with the surface pressure
    // at a fixed depth (`preset: Wave`), that far above them.
    let lift = sim
        .params
        .surface_pressure
        .as_ref()
        .and_then(|s| s.fixed_depth)
        .unwrap_or(0.0);
    let p_expected = 1000.0 * 9.81 * (top + lift - 0.25);
    println!(
        "largest junction speed {:.2e} sqrt(gH), particle speed over 1-2 s {:.2e} sqrt(gH), \
         junction pressure {p_mean:.1} Pa against {p_expected:.1} ({:+.2} %)",
        marker_speed / scale,
        particle_speed / scale,
        100.0 * (p_mean / p_expected - 1.0)
    );
    assert!(
        marker_speed < 0.01 * scale,
        "junction moved at {marker_speed:.3e} m/s"
    );
    assert!(
        particle_speed < 0.01 * scale,
        "still water moved at {particle_speed:.3e} m/s"
    );
    // The still-water options' hydrostatic mean error in the box tank is
    // −2.4 % (tests/hydrostatic.rs); the junction reads the same pressure.
    assert!(
        (p_mean / p_expected - 1.0).abs() < 0.03,
        "junction pressure {p_mean:.1} Pa, hydrostatic {p_expected:.1} Pa"
    );
}

/// Runs `sim` to `end` and fits the damped oscillation of the
/// antisymmetric wall signal `(η_left − η_right)/2` over 0.2 s to the end;
/// `left`/`right` are the probe columns averaged on each side. `on_step`
/// sees the simulation after every step.
fn fitted_wave<const D: usize>(
    sim: &mut Simulation<D>,
    end: f64,
    left: std::ops::Range<usize>,
    right: std::ops::Range<usize>,
    label: &str,
    mut on_step: impl FnMut(&Simulation<D>),
) -> mpsbem::study::fit::DampedFit {
    let (mut t, mut s) = (Vec::new(), Vec::new());
    let mean =
        |v: &[f64], r: &std::ops::Range<usize>| v[r.clone()].iter().sum::<f64>() / r.len() as f64;
    while sim.time < end - 1e-12 {
        sim.step()
            .unwrap_or_else(|e| panic!("{label}: step failed at t = {:.3} s: {e}", sim.time));
        on_step(sim);
        if sim.time >= 0.2 && sim.steps.is_multiple_of(8) {
            let v = sim.probe_values();
            t.push(sim.time);
            s.push(0.5 * (mean(&v, &left) - mean(&v, &right)));
        }
    }
    let fit = fit_damped(&t, &s, 1.1818).expect("fit");
    println!(
        "{label}: period {:.4} s ({:+.2} % from linear theory), decay {:.2} ± {:.2} % per period, amplitude {:.2} mm",
        fit.period(),
        100.0 * (fit.period() / 1.1818 - 1.0),
        100.0 * fit.decay_per_period(),
        100.0 * fit.decay_per_period_se(),
        1000.0 * fit.amplitude
    );
    fit
}

/// The standing wave through the junction: period within 1 % of linear
/// theory for the whole depth (T = 1.1818 s, h = 0.5 m, of which the
/// particles hold 0.25 m) and amplitude kept within 1 % per period.
#[test]
fn hybrid_standing_wave_has_the_linear_period() {
    let mut sim = hybrid(&["time.end=3.6"]);
    let fit = fitted_wave(&mut sim, 3.6, 0..1, 1..2, "hybrid 2D, L/l0 = 50", |_| {});
    let period_error = fit.period() / 1.1818 - 1.0;
    assert!(period_error.abs() < 0.01, "period error {period_error:+.4}");
    assert!(
        fit.decay_per_period().abs() < 0.01,
        "decay {:.4} per period",
        fit.decay_per_period()
    );
    // The wave is the one set up (10 mm), not lost to spurious motion.
    assert!(
        (fit.amplitude - 0.01).abs() < 0.002,
        "amplitude {}",
        fit.amplitude
    );
}

/// The same code in 3D: the slab of `cases3d/hybrid_standing_wave.ron`
/// (L/l0 = 50, 4 spacings wide, the far field a box of triangles) against
/// the 2D hybrid at the same spacing, over the same 3 s: period and decay
/// per period within 1 % (absolute) of 2D, the check that 2D studies of
/// the hybrid transfer.
#[test]
fn hybrid_3d_slab_matches_2d() {
    let mut s2 = hybrid(&["time.end=3.0"]);
    let f2 = fitted_wave(&mut s2, 3.0, 0..1, 1..2, "hybrid 2D, L/l0 = 50", |_| {});
    let mut s3 = common::sim3("cases3d/hybrid_standing_wave.ron", &["time.end=3.0"]);
    let f3 = fitted_wave(
        &mut s3,
        3.0,
        0..4,
        4..8,
        "hybrid 3D slab, L/l0 = 50",
        |_| {},
    );
    let dp = f3.period() / f2.period() - 1.0;
    let dd = f3.decay_per_period() - f2.decay_per_period();
    println!(
        "3D − 2D: period {:+.2} %, decay {:+.2} % per period",
        100.0 * dp,
        100.0 * dd
    );
    assert!(dp.abs() < 0.01, "period differs by {dp:+.4}");
    assert!(dd.abs() < 0.01, "decay differs by {dd:+.4}");
}

/// Over 17 periods (20 s) the junction keeps its shape: its cos(2πx/L)
/// component, which second-order theory puts at 0.01 mm here (the 2ω part
/// of the standing wave, decayed to the junction's depth), stays under
/// 1 mm (a tenth of the wave) and the run is not lost. Before the junction
/// smoothed `∂φ/∂t` rather than the pressure, a panel-scale junction
/// shape grew until the band came off the junction at 13.4 s; without the
/// Bernoulli condition's kinetic term the mean of `|u|²/2` drove this
/// component to 15 mm by 14 s (papers/smoothing_damping/, "The hybrid's
/// long-run failure").
#[test]
fn hybrid_junction_keeps_its_shape_over_seventeen_periods() {
    let mut sim = hybrid(&["time.end=20.0"]);
    let markers = sim.junction.as_ref().expect("junction").markers();
    let start: Vec<_> = markers
        .clone()
        .map(|m| sim.state.markers.position[m])
        .collect();
    let mut worst: f64 = 0.0;
    let fit = fitted_wave(&mut sim, 20.0, 0..1, 1..2, "hybrid 2D over 20 s", |sim| {
        let n = start.len() as f64;
        let mode2: f64 = markers
            .clone()
            .zip(&start)
            .map(|(m, x0)| {
                let dz = sim.state.markers.position[m][1] - x0[1];
                dz * (2.0 * std::f64::consts::PI * x0[0]).cos()
            })
            .sum::<f64>()
            * 2.0
            / n;
        worst = worst.max(mode2.abs());
    });
    println!(
        "largest cos(2πx) component of the junction's displacement: {:.3} mm",
        1000.0 * worst
    );
    assert!(
        worst < 1e-3,
        "junction mode 2 reached {:.3} mm",
        1000.0 * worst
    );
    assert!(
        fit.decay_per_period().abs() < 0.01,
        "decay {:.4} per period",
        fit.decay_per_period()
    );
}
