//! PPE source terms built from the time derivative of the number density
//! (Khayyer & Gotoh): the per-particle sums and the right-hand side values.
//!
//! The rate is the exact time derivative of the discrete number density for
//! the current velocities: `w(r) = re/r − 1` is continuous at `re`, so
//! `Dn_i/Dt = Σ_j ∂w/∂r · dr_ij/dt` with `∂w/∂r = −re/r²` and
//! `dr_ij/dt = r_ij·u_ij / r_ij` (`r_ij = x_j − x_i`, `u_ij = u_j − u_i`):
//!
//! `Dn_i/Dt = −re Σ_j r_ij·u_ij / r_ij³`,
//!
//! summed over real and mirror neighbours (a mirror moves with its real
//! particle's reflected velocity, so a particle approaching a wall sees its
//! own image approach and its number density rise).
//!
//! Signs: `ppe::assemble` writes rows as `−∇²P = b`. The projection
//! `∇²P = ρ/Δt ∇·u*` with `∇·u ≈ −(1/n0) Dn/Dt` gives
//! `b = ρ/(n0 Δt) Dn*/Dt`: a compressing neighbourhood (`Dn/Dt > 0`) gets a
//! pressure maximum. The papers print the same term as
//! `∇²P = ρ/(n0 Δt) (Dn/Dt)` with the rate read as the one that restores
//! `n0`; the sign here is fixed by the projection and by the tests below
//! (uniform compression → positive source).
//!
//! Provenance: the HS form matches its restatements (the kernel-derivative
//! rate above); the ECS form is the one commonly restated for Khayyer &
//! Gotoh (2011). Neither paper's own text was available to check equation
//! numbers against, so none are cited; `papers/smoothing_damping/` shows
//! how both behave (they lose volume with the `Corrected` gradient).

use super::neighborhood::Neighborhood;
use crate::dim::Vector;
use crate::kernel::weight;

/// Number density, neighbour count and `Dn_i/Dt` (see the module docs) in
/// one walk of the neighbourhood, within `re`.
#[inline]
pub fn density_and_rate<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    velocity: &[Vector<D>],
) -> (f64, usize, f64) {
    let ui = velocity[i];
    let frame = nb.frame(i);
    let (mut n, mut count, mut rate) = (0.0, 0, 0.0);
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            let uj = q.velocity(frame, velocity);
            let r = q.r2.sqrt();
            n += weight(r, re);
            count += 1;
            rate += rate_term(re, &q.rel, &(uj - ui), q.r2, r);
        },
    );
    (n, count, rate)
}

/// One neighbour's part of `Dn_i/Dt`: `−re r_ij·u_ij / r_ij³` (`r = |r_ij|`,
/// `r2 = r²`); the PPE walk at `x*` (`ppe::density_and_rows`) sums it too.
#[inline(always)]
pub fn rate_term<const D: usize>(re: f64, rel: &Vector<D>, du: &Vector<D>, r2: f64, r: f64) -> f64 {
    -re * rel.dot(du) / (r2 * r)
}

/// Higher-order source (Khayyer & Gotoh 2009, Coastal Eng. 56, "Modified
/// MPS method for the prediction of wave impact pressure": its PPE with the
/// number-density rate from the kernel derivative, the "HS" term),
/// `b = ρ/(n0 Δt) Dn*/Dt` at the predicted positions and velocities.
#[inline]
pub fn higher_order(rho: f64, n0: f64, dt: f64, rate: f64) -> f64 {
    rho / (n0 * dt) * rate
}

/// Error-compensating source terms (Khayyer & Gotoh 2011, J. Comput. Phys.
/// 230, "Enhancement of stability and accuracy of the moving particle
/// semi-implicit method", the "ECS" added to the HS source) from the state
/// at the start of the step (`k`: positions `xⁿ`, velocities `uⁿ`):
///
/// `|n^k − n0|/n0 · ρ/(n0 Δt) (Dn/Dt)^k  +  |Δt/n0 (Dn/Dt)^k| · ρ/Δt² (n^k − n0)/n0`.
///
/// The first part answers a non-zero rate left by the last step, the
/// second a density deviation (the Koshizuka–Oka source); each is weighted
/// by the size of the other error, so both vanish where the flow is
/// incompressible to the discretisation and neither needs a tuned
/// coefficient.
#[inline]
pub fn error_compensation(rho: f64, n0: f64, dt: f64, previous: StartOfStep) -> f64 {
    let dev = previous.deviation;
    let rate = previous.rate;
    dev.abs() * rho / (n0 * dt) * rate + (dt / n0 * rate).abs() * rho / (dt * dt) * dev
}

/// What [`error_compensation`] needs of one particle at the start of the step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StartOfStep {
    /// `(n^k − n0)/n0`.
    pub deviation: f64,
    /// `(Dn/Dt)^k`.
    pub rate: f64,
}

/// [`StartOfStep`] of every particle at the current positions and
/// velocities (the step calls it before moving anything).
pub fn start_of_step<const D: usize>(
    nb: &Neighborhood<D>,
    re: f64,
    n0: f64,
    velocity: &[Vector<D>],
) -> Vec<StartOfStep> {
    use rayon::prelude::*;
    (0..velocity.len())
        .into_par_iter()
        .map(|i| {
            let (n, _, rate) = density_and_rate(nb, i, re, velocity);
            StartOfStep {
                deviation: (n - n0) / n0,
                rate,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Frames;
    use crate::kernel::for_each_lattice_offset;
    use crate::neighbors::CellGrid;

    /// A (2m+1)^D lattice of spacing 1 centred on the origin, its grid and
    /// empty wall frames; particle 0 is at the origin.
    struct Lattice<const D: usize> {
        pos: Vec<Vector<D>>,
        grid: CellGrid<D>,
        frames: Frames<D>,
    }

    impl<const D: usize> Lattice<D> {
        fn new(m: i64, scale: f64) -> Self {
            let mut pos = vec![Vector::<D>::zeros()];
            for_each_lattice_offset::<D>(m, |o| pos.push(o * scale));
            let reach = Vector::<D>::repeat((m as f64 + 1.0) * scale);
            let mut grid = CellGrid::new(-reach, reach, 1.6 * scale);
            grid.rebuild(&pos);
            let frames = Frames::<D>::none(pos.len());
            Lattice { pos, grid, frames }
        }
        fn nb(&self) -> Neighborhood<'_, D> {
            Neighborhood {
                grid: &self.grid,
                pos: &self.pos,
                frames: &self.frames,
            }
        }
    }

    const RE: f64 = 3.1;

    fn rigid_rate<const D: usize>(velocity: impl Fn(&Vector<D>) -> Vector<D>) -> f64 {
        let lat = Lattice::<D>::new(5, 1.0);
        let u: Vec<Vector<D>> = lat.pos.iter().map(velocity).collect();
        let nb = lat.nb();
        // Every particle, the lattice edges (one-sided neighbourhoods) included.
        (0..lat.pos.len())
            .map(|i| density_and_rate(&nb, i, RE, &u).2.abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn rigid_motion_has_zero_rate() {
        // Translation: u_ij = 0. Rotation: r_ij·(ω × r_ij) = 0 pair by pair,
        // so even one-sided neighbourhoods give zero to round-off.
        let shift = rigid_rate::<2>(|_| Vector::<2>::new(0.3, -0.7));
        let spin = rigid_rate::<2>(|x| Vector::<2>::new(-0.8 * x[1], 0.8 * x[0]));
        let spin3 = rigid_rate::<3>(|x| {
            let w = Vector::<3>::new(0.2, -0.5, 0.9);
            w.cross(&(x + Vector::<3>::new(0.3, 0.1, -0.2)))
        });
        assert!(shift == 0.0, "translation {shift}");
        assert!(spin < 1e-13, "rotation 2D {spin}");
        assert!(spin3 < 1e-13, "rotation 3D {spin3}");
    }

    /// Uniform dilation `u = a x` of the lattice: the positions at time t are
    /// the lattice scaled by `1 + a t`, so `Dn/Dt` must equal the time
    /// derivative of the number density of the scaled lattice, analytically
    /// `−a re Σ_j 1/r_j` (and by central differences of `n`).
    fn check_dilation<const D: usize>() {
        let a = -0.05; // compression
        let lat = Lattice::<D>::new(4, 1.0);
        let u: Vec<Vector<D>> = lat.pos.iter().map(|x| x * a).collect();
        let (_, _, rate) = density_and_rate(&lat.nb(), 0, RE, &u);
        let mut analytic = 0.0;
        for_each_lattice_offset::<D>(4, |o| {
            let r = o.norm();
            if r < RE {
                analytic -= a * RE / r;
            }
        });
        let n_at = |t: f64| {
            let l = Lattice::<D>::new(4, 1.0 + a * t);
            crate::mps::operators::number_density(&l.nb(), 0, RE).0
        };
        let h = 1e-4;
        let fd = (n_at(h) - n_at(-h)) / (2.0 * h);
        assert!(rate > 0.0, "compression must raise n: {rate}");
        assert!(
            (rate - analytic).abs() < 1e-12 * analytic.abs(),
            "{rate} vs {analytic}"
        );
        // Central-difference error ~ h² n''' ≈ 1e-8 relative.
        assert!(
            (rate - fd).abs() < 1e-6 * analytic.abs(),
            "{rate} vs fd {fd}"
        );
        // And the HS source is positive: a pressure maximum.
        assert!(higher_order(1000.0, 10.0, 1e-3, rate) > 0.0);
    }

    #[test]
    fn uniform_compression_rate_matches_the_scaled_lattice() {
        check_dilation::<2>();
        check_dilation::<3>();
    }

    #[test]
    fn error_compensation_vanishes_without_error_and_restores_otherwise() {
        let (rho, n0, dt) = (1000.0, 10.0, 1e-3);
        let none = StartOfStep::default();
        assert_eq!(error_compensation(rho, n0, dt, none), 0.0);
        // Only one of the two errors: both terms are weighted by the other's
        // size, so a density deviation with zero rate (or the reverse) adds nothing.
        let dev_only = StartOfStep {
            deviation: 0.01,
            rate: 0.0,
        };
        let rate_only = StartOfStep {
            deviation: 0.0,
            rate: 5.0,
        };
        assert_eq!(error_compensation(rho, n0, dt, dev_only), 0.0);
        assert_eq!(error_compensation(rho, n0, dt, rate_only), 0.0);
        // Compressed and compressing: a positive source (more pressure).
        let both = StartOfStep {
            deviation: 0.01,
            rate: 5.0,
        };
        let expect = 0.01 * rho / (n0 * dt) * 5.0 + (dt / n0 * 5.0) * rho / (dt * dt) * 0.01;
        let got = error_compensation(rho, n0, dt, both);
        assert!((got - expect).abs() < 1e-12 * expect, "{got} vs {expect}");
        // Dilated and expanding: negative.
        let open = StartOfStep {
            deviation: -0.01,
            rate: -5.0,
        };
        assert!((error_compensation(rho, n0, dt, open) + expect).abs() < 1e-12 * expect);
    }
}
