//! The surface pressure condition on a moving surface: the standing wave of
//! `cases2d/standing_wave.ron` at L/l0 = 50 with `preset: Wave` (the
//! still-water and surface options, the depth target,
//! `MixedRelaxation(time: 0.032)`, midpoint steps) and its surface pressure
//! set two ways.
//!
//! With the distance to the surface taken from each particle's density
//! deficit (capped at 2 l0), a particle rising out of the top row loses
//! pressure and is pushed further out: the largest speed over 1.5–2.5 s
//! is 1.23 m/s against the wave's 0.070 over its first second. With the
//! top row's half spacing as a fixed distance (`fixed_depth: Some(0.5)`)
//! there is no such feedback: 0.0588 against 0.0590 m/s. The bound is
//! that of `tests/time_scheme.rs` (within 15 % of the first second's), and
//! the deficit's distance is checked to break it (more than twice), so the
//! test tells the two apart.

mod common;

fn largest_speeds(surface_pressure: &str) -> (f64, f64) {
    let dir =
        common::tmp::TmpDir::new(&format!("surface_pressure_wave_{}", surface_pressure.len()));
    let sets = [
        "spacing=0.02",
        "time.end=2.5",
        "output.vtk=false",
        "preset=Wave",
        surface_pressure,
    ];
    let mut sim = common::sim2("cases2d/standing_wave.ron", &sets);
    sim.run(&dir, true).expect("the run completes");
    let (t, speed) = common::probe_series(&dir, "max_speed");
    let largest = |from: f64, to: f64| common::largest_in(&t, &speed, from, to);
    let (wave, late) = (largest(0.0, 1.0), largest(1.5, 2.5));
    println!(
        "{surface_pressure}: largest speed {wave:.4} m/s over 0–1 s, {late:.4} m/s over 1.5–2.5 s"
    );
    (wave, late)
}

#[test]
fn the_fixed_half_spacing_keeps_the_standing_wave() {
    let (wave, late) = largest_speeds("mps.surface_pressure=Some((fixed_depth: Some(0.5)))");
    assert!(
        late < 1.15 * wave,
        "fixed depth: {late} m/s over 1.5–2.5 s against the wave's {wave}"
    );
    let (wave, late) = largest_speeds("mps.surface_pressure=Some((max_depth: 2.0))");
    assert!(
        late > 2.0 * wave,
        "the deficit's depth no longer breaks the wave ({late} against {wave} m/s): revisit this test"
    );
}
