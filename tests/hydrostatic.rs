//! Water at rest in a box, 2D and 3D: after settling, particle pressure
//! matches ρ g (depth below the free surface) at the bottom rows, velocities
//! stay small, and no particle ever gets through a wall.
//!
//! Depth is measured from the water's top as filled, `H` = number of rows ×
//! l0 (the particle count and density are conserved, so the column keeps
//! its height): the bottom row, at l0/2, should read ρ g (H − l0/2). The tolerance, 3 % of ρgH for the time-mean error of the bottom
//! two rows, is the acceptance bound; the time window (the second
//! half of the run) averages the PPE's pressure noise, which is reported
//! separately as an RMS.

mod common;
use mpsbem::sim::Simulation;

struct Hydro {
    mean_error: f64,
    rms_noise: f64,
    max_speed_over_sqrt_gh: f64,
    particles_outside: usize,
    wall_corrections: u64,
}

fn measure<const D: usize>(
    sim: &mut Simulation<D>,
    settle: f64,
    end: f64,
    lo: f64,
    hi: f64,
) -> Result<Hydro, String> {
    let l0 = sim.params.spacing;
    let rho = sim.params.density;
    let g = sim.params.gravity.norm();
    let depth0 = sim
        .state
        .particles
        .position
        .iter()
        .map(|p| p[D - 1])
        .fold(0.0, f64::max)
        + 0.5 * l0;
    let scale = rho * g * depth0;
    sim.run_to(settle).map_err(|e| e.to_string())?;
    let (mut sum, mut sum2, mut count) = (0.0, 0.0, 0usize);
    let mut max_speed: f64 = 0.0;
    let mut outside = 0;
    while sim.time < end {
        for _ in 0..5 {
            sim.step().map_err(|e| e.to_string())?;
        }
        let p = &sim.state.particles;
        let interior = |x: &mpsbem::dim::Vector<D>| {
            (0..D - 1).all(|k| x[k] > lo + 3.0 * l0 && x[k] < hi - 3.0 * l0)
        };
        let surface = depth0;
        for (x, &pr) in p.position.iter().zip(&p.pressure) {
            if x[D - 1] < 2.0 * l0 && interior(x) {
                let e = (pr - rho * g * (surface - x[D - 1])) / scale;
                sum += e;
                sum2 += e * e;
                count += 1;
            }
            if (0..D - 1).any(|k| x[k] < lo || x[k] > hi) || x[D - 1] < 0.0 {
                outside += 1;
            }
        }
        for u in &p.velocity {
            max_speed = max_speed.max(u.norm());
        }
    }
    let mean = sum / count as f64;
    Ok(Hydro {
        mean_error: mean,
        rms_noise: (sum2 / count as f64 - mean * mean).max(0.0).sqrt(),
        max_speed_over_sqrt_gh: max_speed / (g * depth0).sqrt(),
        particles_outside: outside,
        wall_corrections: sim.wall_corrections,
    })
}

fn report(label: &str, h: &Hydro) {
    println!(
        "{label}: bottom-row mean error {:+.4} rhogH, noise rms {:.4}, max speed {:.4} sqrt(gH), outside {}, wall corrections {}",
        h.mean_error, h.rms_noise, h.max_speed_over_sqrt_gh, h.particles_outside, h.wall_corrections
    );
}

#[test]
fn hydrostatic_2d_pressure_matches_depth() {
    let mut sim = common::sim2("cases2d/hydrostatic.ron", &[]);
    let h = measure(&mut sim, 1.0, 2.0, 0.0, 0.4).expect("hydrostatic run");
    report("2D", &h);
    assert!(
        h.mean_error.abs() < 0.03,
        "mean error {} ≥ 3 % of ρgH",
        h.mean_error
    );
    assert_eq!(h.particles_outside, 0);
    assert_eq!(
        h.wall_corrections, 0,
        "safety net fired: mirrors let a particle reach a wall"
    );
}

#[test]
/// 7.5 rows deep and churning (max speed ≈ 0.15 sqrt(gH)), so the bottom
/// mean is a time mean of a chaotic flow: over 0.6–1.0 s it moved between
/// −2.50 % and −3.00 % under changes far below the physics (PPE tolerance
/// 1e-6 → 5e-7; single-precision matrix entries). One second of averaging
/// (0.6–1.6 s) is what makes it a measurement of the scheme.
fn hydrostatic_3d_pressure_matches_depth() {
    let mut sim = common::sim3("cases3d/hydrostatic.ron", &["spacing=0.02"]);
    let h = measure(&mut sim, 0.6, 1.6, 0.0, 0.2).expect("hydrostatic run");
    report("3D", &h);
    assert!(
        h.mean_error.abs() < 0.03,
        "mean error {} ≥ 3 % of ρgH",
        h.mean_error
    );
    assert_eq!(h.particles_outside, 0);
    assert_eq!(
        h.wall_corrections, 0,
        "safety net fired: mirrors let a particle reach a wall"
    );
}

/// The 3D box with `preset: Wave` (the standing wave's options, with the
/// surface pressure at the top row's half spacing, `case::preset`): the
/// corrected gradient is exact for hydrostatics, so with `P = 0` at the
/// top row's centres, half a spacing below the surface, the whole column
/// reads ρ g l0/2 low: −1/15 of ρgH at 7.5 rows (measured −6.8 %, the
/// preset with `mps.surface_pressure=None`). With the preset's surface
/// pressure that offset is gone: measured +0.37 %, noise RMS 0.08 %. The
/// bound, 1 %, is a sixth of the offset removed; the run without the
/// surface pressure is checked to miss it by more than 3 %, so the test
/// tells the two apart.
#[test]
fn hydrostatic_3d_with_the_surface_pressure_at_half_a_spacing_is_exact() {
    let run = |extra: Option<&str>, label: &str| {
        let mut all = vec!["spacing=0.02", "preset=Wave"];
        all.extend(extra);
        let mut sim = common::sim3("cases3d/hydrostatic.ron", &all);
        let h = measure(&mut sim, 0.6, 1.6, 0.0, 0.2).expect("hydrostatic run");
        report(label, &h);
        h
    };
    let h = run(None, "3D, preset Wave: surface pressure at l0/2");
    assert!(
        h.mean_error.abs() < 0.01,
        "mean error {} ≥ 1 % of ρgH",
        h.mean_error
    );
    assert_eq!(h.particles_outside, 0);
    assert_eq!(h.wall_corrections, 0, "safety net fired");
    let plain = run(
        Some("mps.surface_pressure=None"),
        "3D, preset Wave with P = 0 at the top centres",
    );
    assert!(
        plain.mean_error < -0.03,
        "P = 0 at the centres no longer reads low ({}): revisit this test",
        plain.mean_error
    );
}

/// Water at rest stays at rest: the largest particle speed over 1–2 s stays
/// under 1 % of sqrt(gH). This failed at ≈ 0.11 sqrt(gH) with the
/// `MinPressure` gradient: every neighbour pushes with `(P_j − P̂_i)`, an
/// isotropic pre-stress under which a square lattice of central pair forces
/// has no shear rigidity (the dynamical matrix has a negative eigenvalue for
/// rows sliding alternately, wave vector (0, π)), and the mode keeps the
/// number density, so the PPE does not resist it. The options that pass
/// (not yet the defaults, see `MpsSpec::gradient`) are the `Corrected` gradient (exact for linear pressure on any
/// arrangement: no force on disorder), hydrostatic mirror pressure (the
/// wall rows feel the exact gradient), mirror frames out to the full
/// influence radius, and particle shifting (A = 10) against slow growth of
/// disorder. The same run with the default `MinPressure` is checked to
/// fail the bound, so the test can tell the two apart.
/// The options are `common::STILL_WATER_OPTIONS` (see `papers/near_wall_flow/`).
/// They keep water still only from the exact lattice equilibrium of this
/// aligned box: a tank turned against the lattice, or a curved one, churns
/// with them (`tests/hydrostatic_curved.rs`).
#[test]
fn hydrostatic_2d_velocities_stay_small() {
    let mut sim = common::sim2("cases2d/hydrostatic.ron", common::STILL_WATER_OPTIONS);
    let h = measure(&mut sim, 1.0, 2.0, 0.0, 0.4).expect("hydrostatic run");
    report("2D", &h);
    assert!(
        h.max_speed_over_sqrt_gh < 0.01,
        "spurious speed {} sqrt(gH)",
        h.max_speed_over_sqrt_gh
    );
    let mut naive = common::sim2("cases2d/hydrostatic.ron", &[]);
    let n = measure(&mut naive, 1.0, 2.0, 0.0, 0.4).expect("hydrostatic run");
    report("2D MinPressure", &n);
    assert!(
        n.max_speed_over_sqrt_gh > 0.03,
        "MinPressure no longer churns ({} sqrt(gH)): revisit the defaults",
        n.max_speed_over_sqrt_gh
    );
}

/// The report's printed PPE diagonal (mirror of `i` itself included) is not
/// hydrostatic: the row then reads as if a zero-pressure particle sat
/// behind the wall, so the wall rows are not held up consistently and the
/// tank never settles (max speeds of 7–54 sqrt(gH) measured). The run is
/// chaotic, so the sign of its bottom-pressure error is not reproducible
/// (−0.18 and +0.16 ρgH in two builds whose default runs agree); what is,
/// is that it misses the 3 % bound on the bottom-row mean error,
/// which the derived form (the default) meets. It must either miss that
/// bound or not survive the settling at all.
#[test]
fn self_mirror_in_ppe_diagonal_breaks_hydrostatics() {
    let mut sim = common::sim2("cases2d/hydrostatic.ron", &["mps.ppe_self_mirror=true"]);
    match measure(&mut sim, 1.0, 2.0, 0.0, 0.4) {
        Err(e) => println!("2D, self mirror in diagonal: run failed: {e}"),
        Ok(h) => {
            report("2D, self mirror in diagonal", &h);
            assert!(
                h.mean_error.abs() > 0.03,
                "the printed diagonal met the 3 % hydrostatic bound: mean error {}",
                h.mean_error
            );
        }
    }
}
