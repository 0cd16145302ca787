//! `mps.surface_pressure`: bad values are refused with the field named,
//! good ones set up, and in the aligned still box the flagged surface rows
//! get the pressure of their depth (`ρ g d`), not 0.

mod common;
use mpsbem::case::Setup;

fn setup_error(sets: &[&str]) -> String {
    let case = common::case("cases2d/hydrostatic.ron", sets);
    let dir = common::repo("cases2d");
    match Setup::<2>::from_case_in(&case, &dir) {
        Ok(_) => panic!("{sets:?} set up"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn out_of_range_values_name_their_field() {
    for (set, field) in [
        (
            "mps.surface_pressure=(max_depth: 5.0)",
            "mps.surface_pressure.max_depth",
        ),
        (
            "mps.surface_pressure=(max_depth: -1.0)",
            "mps.surface_pressure.max_depth",
        ),
        (
            "mps.surface_pressure=(scan: Some((radius: 4.0)))",
            "mps.surface_pressure.scan.radius",
        ),
        (
            "mps.surface_pressure=(scan: Some((half_angle: 90.0)))",
            "mps.surface_pressure.scan.half_angle",
        ),
        (
            "mps.surface_pressure=(scan: Some((reach: 3.1)))",
            "mps.surface_pressure.scan.reach",
        ),
    ] {
        let e = setup_error(&[set]);
        assert!(e.contains(field), "{set}: {e}");
    }
}

#[test]
fn defaults_set_up_with_an_absolute_cap() {
    let s = common::setup2(
        "cases2d/hydrostatic.ron",
        &["mps.surface_pressure=(max_depth: 2.0)"],
    );
    let sp = s.params.surface_pressure.expect("enabled");
    assert!((sp.max_depth - 2.0 * s.params.spacing).abs() < 1e-15);
    assert!(sp.scan.is_none() && sp.average);
    let off = common::setup2("cases2d/hydrostatic.ron", &[]);
    assert!(off.params.surface_pressure.is_none());
}

/// The aligned box, still-water options: the surface rows get the
/// pressure of their depth. At re = 3.1 l0 the density test flags the top
/// two rows (the second has n/n0 = 0.918 < 0.97 on the lattice), whose
/// centres sit 0.5 and 1.5 l0 below the filled height; the plain condition
/// gives both exactly 0. The bound ±0.2 ρ g l0 covers the settled rows'
/// compression (the lattice's own depth error is 0.01 l0, unit tests).
#[test]
fn aligned_box_surface_rows_get_their_depth() {
    let mut sets: Vec<&str> = common::STILL_WATER_OPTIONS.to_vec();
    sets.push("mps.surface_pressure=(max_depth: 2.0)");
    let mut sim = common::sim2("cases2d/hydrostatic.ron", &sets);
    sim.run_to(0.3).expect("run");
    let p = &sim.state.particles;
    let l0 = sim.params.spacing;
    let rho_g_l0 = sim.params.density * sim.params.gravity.norm() * l0;
    let top = 0.3;
    for (row, depth) in [(0, 0.5), (1, 1.5)] {
        let (mut n, mut sum) = (0usize, 0.0);
        for i in 0..p.len() {
            let x = p.position[i];
            let in_row = ((top - x[1]) / l0).floor() as i64 == row;
            // Away from the side walls (contact lines).
            if p.free_surface[i] && in_row && x[0] > 0.05 && x[0] < 0.35 {
                n += 1;
                sum += p.pressure[i] / rho_g_l0;
            }
        }
        assert!(n > 10, "row {row}: {n} surface particles");
        let mean = sum / n as f64;
        println!("row {row}: {n} surface particles, mean P = {mean:.3} rho g l0");
        assert!(
            (mean - depth).abs() < 0.2,
            "row {row}: mean P = {mean} rho g l0, depth {depth} l0"
        );
    }
}
