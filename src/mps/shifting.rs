//! Particle shifting: a small displacement down the gradient of particle
//! concentration after each step, which keeps the particle distribution
//! regular so that the operators stay accurate (Lind, Xu, Stansby & Rogers
//! 2012, J. Comput. Phys. 231, eq. 7 with the velocity-scaled diffusion
//! coefficient of Skillen, Lind, Stansby & Rogers 2013, CMAME 265, eq. 22):
//!
//! `δr_i = −A l0 |u_i − ū_i| Δt ∇C_i`, `C_i = Σ_j W(r_ij) / C_lattice`.
//!
//! The speed is taken relative to the `W`-weighted mean velocity of the
//! neighbours `ū_i`, not the absolute `|u_i|` of Skillen et al.: shifting
//! must be Galilean invariant. With `|u_i|`, water in a tank accelerating
//! upward at g/2 was shifted as if it flowed at the tank's speed, and its
//! bottom pressure came out 19 % low (`tests/moving_walls.rs`).
//!
//! `C` uses the Wendland C2 kernel with support `2 l0`, normalised by its
//! lattice sum so that `C = 1` on the initial lattice in 2D and 3D alike.
//! The kernel matters: shifting is a descent on `Σ W`, and a square/cubic
//! lattice is stable under it only when the pair Hessian has no negative
//! eigenvalue at any lattice wave vector. For Wendland C2 with support
//! 2 l0 the smallest eigenvalue is 0 (marginal, no growing mode); for the
//! MPS weight `re/r − 1` it is negative (−5.4 at k = (0, π)), so the MPS
//! weight would itself drive the lattice instability shifting is meant to
//! cure.
//!
//! Mirrors enter `C` like real neighbours, so a wall does not look like a
//! void to be filled. Near the free surface the concentration gradient
//! points into the fluid and a shift along it would push particles out
//! through the surface, so there (surface particles, and any particle
//! whose support is truncated, `C < 0.98`) particles are not shifted.
//! Lind et al. (2012, §3.2) keep the part tangential to the surface
//! instead; that needs a surface normal other than `∇C` (the tangential
//! part of `∇C` along itself is zero), and with one (the sum of unit
//! vectors to the neighbours) the tangential part of `∇C` is dominated by
//! the small angle between the two estimates times `|∇C| ~ 1/l0` at a cut
//! support: at A = 10 it churned the standing wave at 0.2–0.7 sqrt(gh)
//! within 2 s (L/l0 = 50), against 0.06 without. The shift is scaled by the particle's speed
//! relative to its neighbours, so water at rest or in rigid motion is left
//! exactly where it is, and capped at
//! 0.1 l0 per step so that a splash with few neighbours is not thrown.

use super::neighborhood::Neighborhood;
use crate::dim::Vector;
use crate::kernel::for_each_lattice_offset;

/// Wendland C2 shape `(1 − q)⁴ (1 + 4q)`, `q = r/support`; any dimension
/// (the normalisation is replaced by the lattice sum).
#[inline(always)]
fn wendland(r: f64, support: f64) -> f64 {
    let q = r / support;
    if q >= 1.0 {
        0.0
    } else {
        let a = 1.0 - q;
        a * a * a * a * (1.0 + 4.0 * q)
    }
}

/// `dW/dr` of [`wendland`].
#[inline(always)]
fn wendland_slope(r: f64, support: f64) -> f64 {
    let q = r / support;
    if q >= 1.0 {
        0.0
    } else {
        let a = 1.0 - q;
        -20.0 * q * a * a * a / support
    }
}

/// Shifting constants for one lattice spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// The coefficient `A` (dimensionless). Skillen et al. use 2.
    pub coefficient: f64,
    /// Kernel support `2 l0`.
    pub support: f64,
    /// `Σ W` over the full lattice of the case's dimension.
    pub lattice_sum: f64,
}

impl Shifting {
    pub fn new<const D: usize>(coefficient: f64, l0: f64) -> Self {
        let support = 2.0 * l0;
        let mut sum = 0.0;
        for_each_lattice_offset::<D>(2, |o| sum += wendland((o * l0).norm(), support));
        Shifting {
            coefficient,
            support,
            lattice_sum: sum,
        }
    }

    /// `(C_i, ∇C_i, |u_i − ū_i|)` over real and mirror neighbours at the
    /// walked positions; `ū_i` is the `W`-weighted mean velocity of the
    /// neighbours (images with their mirrored velocity).
    #[inline]
    pub fn concentration<const D: usize>(
        &self,
        nb: &Neighborhood<D>,
        i: usize,
        velocity: &[Vector<D>],
    ) -> (f64, Vector<D>, f64) {
        let frame = nb.frame(i);
        let mut c = 0.0;
        let mut g = Vector::<D>::zeros();
        let mut mean_u = Vector::<D>::zeros();
        nb.visit(
            i,
            self.support,
            #[inline(always)]
            |q| {
                let r = q.r2.sqrt();
                let w = wendland(r, self.support);
                c += w;
                // ∂W(|x_i − x_j|)/∂x_i = W'(r) (x_i − x_j)/r = −W'(r) rel/r.
                g -= q.rel * (wendland_slope(r, self.support) / r);
                let uj = q.velocity(frame, velocity);
                mean_u += uj * w;
            },
        );
        let relative = if c > 0.0 {
            (velocity[i] - mean_u / c).norm()
        } else {
            0.0
        };
        (c / self.lattice_sum, g / self.lattice_sum, relative)
    }

    /// The shift of particle `i` given its concentration, its gradient and
    /// the particle's speed relative to its neighbours, the time step,
    /// spacing and free-surface flag.
    #[inline]
    pub fn shift<const D: usize>(
        &self,
        (c, grad_c, speed): (f64, Vector<D>, f64),
        dt: f64,
        l0: f64,
        surface: bool,
    ) -> Vector<D> {
        if surface || c < 0.98 {
            return Vector::<D>::zeros();
        }
        let mut d = -grad_c * (self.coefficient * l0 * speed * dt);
        let cap = 0.1 * l0;
        let len = d.norm();
        if len > cap {
            d *= cap / len;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_matches_finite_difference() {
        let s = 0.02;
        for &r in &[0.001, 0.005, 0.01, 0.015, 0.019] {
            let h = 1e-7;
            let fd = (wendland(r + h, s) - wendland(r - h, s)) / (2.0 * h);
            assert!((fd - wendland_slope(r, s)).abs() < 1e-5 * wendland(0.0, s) / s);
        }
    }
}
