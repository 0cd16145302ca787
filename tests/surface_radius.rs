//! The free-surface test's own radius (`mps.surface_radius`): its number
//! density is summed inside the density walk (`ppe::density_and_rows`), and
//! it decides how many rows below a flat surface are flagged.

mod common;

use mpsbem::mps::operators::number_density;
use mpsbem::mps::ppe::{surface_radius_in_walk, DensitySample, VelocityTerm};
use mpsbem::sim::Simulation;

/// The density walk's samples on the initial arrangement.
fn samples_at_start(sim: &Simulation<2>) -> Vec<DensitySample> {
    common::density_samples(sim, VelocityTerm::None)
}

/// The walk's surface density equals a separate walk at that radius, on
/// the initial lattice of the hydrostatic tank (walls, corners, surface):
/// only the single-precision storage differs.
#[test]
fn surface_density_in_the_walk_matches_a_separate_walk() {
    let sim = common::sim2(
        "cases2d/hydrostatic.ron",
        &["spacing=0.02", "mps.surface_radius=2.1"],
    );
    let ks = sim.params.surface_kernel.as_ref().expect("surface kernel");
    assert!(surface_radius_in_walk(&sim.params).is_some());
    let nb = sim.state.neighborhood();
    let samples = samples_at_start(&sim);
    for (i, s) in samples.iter().enumerate() {
        let separate = number_density(&nb, i, ks.re).0;
        assert!(
            (s.n_surface as f64 - separate).abs() <= 1e-6 * ks.n0,
            "particle {i}: walk {} separate {separate}",
            s.n_surface
        );
    }
}

/// At the default 3.1 l0 the second row below a flat surface has
/// n/n0 ≈ 0.92 < β = 0.97 and is flagged with the top row; at 2.1 l0 it
/// has ≈ 0.99 and only the top row is surface. Counted on the initial
/// lattice, away from the side walls' corners.
#[test]
fn surface_radius_decides_how_many_rows_are_surface() {
    for (sets, rows) in [
        (&["spacing=0.02"][..], 2),
        (&["spacing=0.02", "mps.surface_radius=2.1"][..], 1),
    ] {
        let sim = common::sim2("cases2d/hydrostatic.ron", sets);
        let samples = samples_at_start(&sim);
        let beta = sim.params.surface_beta;
        let pos = &sim.state.particles.position;
        let top = pos.iter().map(|x| x[1]).fold(f64::MIN, f64::max);
        let l0 = sim.params.spacing;
        let mut flagged_rows = std::collections::BTreeSet::new();
        for (i, s) in samples.iter().enumerate() {
            let x = pos[i];
            if x[0] < 0.1 || x[0] > 0.3 {
                continue;
            }
            let low = match &sim.params.surface_kernel {
                None => s.n < beta * sim.params.kn.n0,
                Some(ks) => (s.n_surface as f64) < beta * ks.n0,
            };
            if low {
                flagged_rows.insert(((top - x[1]) / l0).round() as i64);
            }
        }
        let expected: std::collections::BTreeSet<i64> = (0..rows).collect();
        assert_eq!(flagged_rows, expected, "{sets:?}");
    }
}
