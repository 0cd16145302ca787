//! Tangential shifting of the free-surface row (`mps.surface_shifting`,
//! `mps::shifting`) in the standing wave of `cases2d/standing_wave.ron` at
//! L/l0 = 50, with the options of the long decay runs (still-water
//! options, surface test at 2.1 l0).
//!
//! Without it the surface row is spaced by nothing (its particles all
//! carry P = 0, and the bulk shift skips them): the row pairs up and from
//! about 10 s the largest particle speed climbs above the wave's own
//! orbital speed (measured, this run without the option and with probes
//! every 0.01 s: 0.061 m/s over 0.5–5 s, 0.113 m/s over 10–14 s, a ratio
//! of 1.85). The bound below
//! lets the spurious motion add at most a quarter to the wave's own speed
//! (measured with the option: 0.064 against 0.061, ratio 1.05).

mod common;

#[test]
fn the_surface_row_stays_ordered_for_twelve_periods() {
    let dir = common::tmp::TmpDir::new("surface_shifting");
    let mut sim = common::sim2(
        "cases2d/standing_wave.ron",
        &[
            "spacing=0.02",
            "time.end=14.0",
            "output.interval=0.02",
            "mps.gradient=Corrected",
            "mps.wall_pressure=Hydrostatic",
            "mps.shifting=10.0",
            "mps.collision.distance=0.5",
            "mps.surface_radius=2.1",
            "mps.surface_shifting=10.0",
        ],
    );
    sim.run(&dir, true).expect("the run completes");
    let (t, speed) = common::probe_series(&dir, "max_speed");
    let largest = |from: f64, to: f64| common::largest_in(&t, &speed, from, to);
    let (wave, late) = (largest(0.5, 5.0), largest(10.0, 14.0));
    println!("largest speed: {wave:.4} m/s over 0.5-5 s, {late:.4} m/s over 10-14 s");
    // The wave's own orbital speed at the surface, a ω coth(k h) ≈ 0.058
    // m/s for a = 0.01 m: the early window must show it, not noise.
    assert!(wave > 0.045 && wave < 0.075, "early speed {wave}");
    assert!(
        late < 1.25 * wave,
        "the surface churns: {late} m/s over 10-14 s against {wave} m/s at the start"
    );
}
