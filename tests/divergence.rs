//! The mixed sources' velocity divergence (`mps.divergence`): the
//! `Corrected` form is exact for a linear velocity field on a disordered
//! arrangement, in the bulk and in the one-sided rows under the free
//! surface, where the `Difference` form is not (it reads about half the
//! divergence in the top row). That one-sidedness is where the
//! `Corrected` gradient, exact there, outweighed the divergence it answers
//! (`papers/dam_break_2d/`, "Energy").

mod common;

use mpsbem::dim::Vector;
use mpsbem::mps::ppe::VelocityTerm;

/// A deterministic jitter in `[-a, a]`.
fn jitter(k: usize, a: f64) -> f64 {
    let x = ((k as f64 + 1.0) * 12.9898).sin() * 43758.5453;
    (x - x.floor() - 0.5) * 2.0 * a
}

/// Largest |∇·u − tr A| over the particles farther than the radius from
/// the walls, below the top by at most `rows` spacings or any depth, for
/// `u = A x` on the hydrostatic tank's lattice jittered by 0.2 l0.
fn divergence_error(divergence: &str, near_top_only: Option<f64>) -> f64 {
    let mut sim = common::sim2(
        "cases2d/hydrostatic.ron",
        &[
            "spacing=0.02",
            "mps.gradient=Corrected",
            &format!("mps.divergence={divergence}"),
        ],
    );
    let l0 = sim.params.spacing;
    let re = sim.params.kn.re;
    let a = nalgebra::Matrix2::new(0.3, 0.2, -0.1, 0.5);
    let parts = &mut sim.state.particles;
    for (k, x) in parts.position.iter_mut().enumerate() {
        *x += Vector::<2>::new(jitter(2 * k, 0.2 * l0), jitter(2 * k + 1, 0.2 * l0));
    }
    for (u, x) in parts.velocity.iter_mut().zip(&parts.position) {
        *u = a * x;
    }
    sim.state.refresh_search();
    let samples = common::density_samples(&sim, VelocityTerm::Divergence);
    let pos = &sim.state.particles.position;
    let top = pos.iter().map(|x| x[1]).fold(f64::MIN, f64::max);
    let mut worst: f64 = 0.0;
    let mut counted = 0;
    for (x, s) in pos.iter().zip(&samples) {
        let off_walls = x[0] > re && x[0] < 0.4 - re && x[1] > re;
        let depth = top - x[1];
        let in_band = near_top_only.is_none_or(|rows| depth < rows * l0);
        if off_walls && in_band {
            worst = worst.max((s.velocity_term - a.trace()).abs());
            counted += 1;
        }
    }
    assert!(counted > 10, "{counted} particles measured");
    worst / a.trace()
}

#[test]
fn the_corrected_divergence_is_exact_for_linear_velocity() {
    let everywhere = divergence_error("Corrected", None);
    let top = divergence_error("Corrected", Some(1.0));
    println!("Corrected: relative error {everywhere:.2e} (top row {top:.2e})");
    assert!(everywhere < 1e-9, "Corrected: {everywhere}");
    let plain = divergence_error("Difference", None);
    let plain_top = divergence_error("Difference", Some(1.0));
    println!("Difference: relative error {plain:.3} (top row {plain_top:.3})");
    assert!(plain_top > 0.3, "the top row is one-sided: {plain_top}");
}
