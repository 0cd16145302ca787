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
//! whose support is truncated, `C < 0.98`) particles are not shifted
//! along `∇C`.
//!
//! The surface row itself is then regulated by nothing: its particles all
//! carry `P = 0`, so no pressure difference spaces them along the surface,
//! and in the standing wave they pair up (gaps alternating 0.6 and
//! 1.5 l0) and churn the water from about 10 s at L/l0 = 100. Lind et al.
//! (2012, §3.2) keep the part of the shift tangential to the surface.
//! Projecting the full `∇C` does not work: its normal part, `~ 1/l0` at a
//! cut support, leaks into the tangent through any error of the normal
//! estimate (with the sum of unit vectors to the neighbours as normal it
//! churned the wave at 0.2–0.7 sqrt(gh) within 2 s at L/l0 = 50). The
//! optional surface shift (`surface_coefficient`) therefore takes the
//! gradient of a concentration `C_s` that sums only the other surface
//! particles (and their images), normalised by the sum over one lattice
//! row (plane in 3D): along a flat surface row `∇C_s` is tangential
//! already and measures exactly the uneven spacing, so the projection on
//! the plane normal to the row, `n̂` (the least eigenvector of the real
//! surface neighbours' second moment, `row_normal`), removes only the
//! small part from the row's own curvature:
//!
//! `δr_i = −A_s l0 |u_i − ū_i| Δt (I − n̂n̂) ∇C_s,i`.
//!
//! The images space the row's end from a wall through `C_s` but stay out
//! of the moment: at a wall not normal to the surface they fold the row
//! into a V, and where the flagged particles are no row at all (a band
//! two deep) there is no surface shift (`surface_row::ROW_FLATNESS`).
//!
//! What this does not cure (`papers/smoothing_damping/`): a zigzag of the
//! rows just below the surface, neighbours alternating up and down (wave
//! vector (π, 0)/l0, displacement normal to the rows). The Hessian of
//! `Σ W` gives it the eigenvalue 0.156 (normalised by the lattice sum)
//! against 8.85 for the same wave vector displaced along the rows, so the
//! bulk shift barely resists it, and no other support does better.
//!
//! The shift is scaled by the particle's speed relative to its neighbours,
//! so water at rest or in rigid motion is left exactly where it is, and
//! capped at 0.1 l0 per step so that a splash with few neighbours is not
//! thrown.

use super::neighborhood::Neighborhood;
use super::surface_row::{is_row, row_normal, Matrix};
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

/// What the shift of one particle needs from its neighbourhood
/// ([`Shifting::concentration`]).
#[derive(Debug, Clone, Copy)]
pub struct Concentration<const D: usize> {
    /// `C_i`, 1 on the full lattice.
    pub value: f64,
    /// `∇C_i`.
    pub gradient: Vector<D>,
    /// `|u_i − ū_i|`.
    pub relative_speed: f64,
    /// `∇C_s,i` over the surface neighbours only (zero unless `i` is a
    /// surface particle and the surface shift is on).
    pub surface_gradient: Vector<D>,
    /// `Σ W r_ij r_ijᵀ` over the real surface neighbours (no images): its
    /// eigenvector of least eigenvalue is the normal of the surface row
    /// through `i`.
    pub surface_moment: Matrix<D>,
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
    /// The coefficient `A_s` of the free-surface particles' tangential
    /// shift; `None`: they are not shifted.
    pub surface_coefficient: Option<f64>,
    /// `Σ W` over one lattice row (plane in 3D) through a particle: the
    /// normalisation of `C_s`.
    pub row_sum: f64,
}

impl Shifting {
    pub fn new<const D: usize>(
        coefficient: f64,
        surface_coefficient: Option<f64>,
        l0: f64,
    ) -> Self {
        let support = 2.0 * l0;
        let mut sum = 0.0;
        let mut row = 0.0;
        for_each_lattice_offset::<D>(2, |o| {
            let w = wendland((o * l0).norm(), support);
            sum += w;
            if o[D - 1] == 0.0 {
                row += w;
            }
        });
        Shifting {
            coefficient,
            support,
            lattice_sum: sum,
            surface_coefficient,
            row_sum: row,
        }
    }

    /// The [`Concentration`] of particle `i` over real and mirror
    /// neighbours at the walked positions; `ū_i` is the `W`-weighted mean
    /// velocity of the neighbours (images with their mirrored velocity).
    /// The surface parts are summed only for a surface particle with the
    /// surface shift on (else zero), so the bulk walk costs what it did.
    #[inline]
    pub fn concentration<const D: usize>(
        &self,
        nb: &Neighborhood<D>,
        i: usize,
        velocity: &[Vector<D>],
        surface: &[bool],
    ) -> Concentration<D> {
        let frame = nb.frame(i);
        let mut c = 0.0;
        let mut g = Vector::<D>::zeros();
        let mut gs = Vector::<D>::zeros();
        let mut moment = Matrix::<D>::zeros();
        let on_surface = surface[i] && self.surface_coefficient.is_some();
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
                let dg = q.rel * (wendland_slope(r, self.support) / r);
                g -= dg;
                if on_surface && surface[q.j] {
                    gs -= dg;
                    // The row's own shape: images continue the row only
                    // at a wall normal to it; at any other wall they fold
                    // it into a V and tilt the normal toward the wall.
                    if q.image == 0 {
                        moment += q.rel * q.rel.transpose() * w;
                    }
                }
                let uj = q.velocity(frame, velocity);
                mean_u += uj * w;
            },
        );
        let relative = if c > 0.0 {
            (velocity[i] - mean_u / c).norm()
        } else {
            0.0
        };
        Concentration {
            value: c / self.lattice_sum,
            gradient: g / self.lattice_sum,
            relative_speed: relative,
            surface_gradient: gs / self.row_sum,
            surface_moment: moment,
        }
    }

    /// The shift of particle `i` given what [`Self::concentration`]
    /// returned, the time step, spacing and free-surface flag.
    #[inline]
    pub fn shift<const D: usize>(
        &self,
        c: Concentration<D>,
        dt: f64,
        l0: f64,
        surface: bool,
    ) -> Vector<D> {
        let mut d = if surface {
            match self.surface_coefficient {
                Some(a) => {
                    // The gradient `∇C` as the start: near the normal
                    // already. Not `∇C` itself: a particle displaced along
                    // the row by δ tilts its own `∇C` by an angle of order
                    // δ/l0 (40° at 0.3 l0), and the projection would then
                    // turn the row-evening shift into a push through the
                    // surface.
                    let n = row_normal(&c.surface_moment, &c.gradient);
                    if !is_row(&c.surface_moment, &n) {
                        return Vector::<D>::zeros();
                    }
                    let t = c.surface_gradient - n * c.surface_gradient.dot(&n);
                    -t * (a * l0 * c.relative_speed * dt)
                }
                None => return Vector::<D>::zeros(),
            }
        } else if c.value < 0.98 {
            return Vector::<D>::zeros();
        } else {
            -c.gradient * (self.coefficient * l0 * c.relative_speed * dt)
        };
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
    use crate::mps::neighborhood::FreeParticles;

    /// The shift of particle `i` of a 2D half lattice (spacing 1, rows
    /// y = 0, −1, …, −9, the top row flagged surface) turned by `angle`,
    /// with particle `i` moving at unit speed and the rest at rest, after
    /// surface particle `moved` is displaced along the row by `by`; in the
    /// lattice's own axes (x along the row).
    fn shift_in_half_lattice(
        surface_coefficient: Option<f64>,
        angle: f64,
        (moved, by): (i32, f64),
        i: i32,
    ) -> Vector<2> {
        let turn = nalgebra::Rotation2::new(angle.to_radians());
        let index = |a: i32, b: i32| ((a + 12) * 10 + (-b)) as usize;
        let mut pos = Vec::new();
        let mut surface = Vec::new();
        for a in -12..=12 {
            for b in (-9..=0).rev() {
                let along = if b == 0 && a == moved { by } else { 0.0 };
                pos.push(turn * Vector::<2>::new(a as f64 + along, b as f64));
                surface.push(b == 0);
            }
        }
        let mut velocity = vec![Vector::<2>::zeros(); pos.len()];
        velocity[index(i, 0)] = turn * Vector::<2>::new(1.0, 0.0);
        let free = FreeParticles::new(
            pos,
            Vector::<2>::new(-20.0, -20.0),
            Vector::<2>::new(20.0, 20.0),
            2.0,
        );
        let nb = free.neighborhood();
        let shifting = Shifting::new::<2>(10.0, surface_coefficient, 1.0);
        let k = index(i, 0);
        let d = shifting.shift(
            shifting.concentration(&nb, k, &velocity, &surface),
            1e-3,
            1.0,
            surface[k],
        );
        turn.inverse() * d
    }

    /// On a regular surface row the surface shift is zero; with one
    /// surface particle displaced along the row by 0.3 l0 it moves back
    /// (its own shift points against the displacement) and its neighbour
    /// across the narrowed gap is pushed away from it: the shift evens the
    /// row. The shift is along the row to round-off, also when the row is
    /// tilted (20°, the lattice turned with it): the normal comes from the
    /// surface neighbours' second moment, not from the displaced
    /// particle's own `∇C`, which tilts by about 40° here (projecting on
    /// the plane normal to `∇C` gave a vertical part 0.82 of the
    /// horizontal one). Without the option surface particles are not
    /// shifted at all.
    #[test]
    fn the_surface_shift_evens_the_surface_row_along_the_surface() {
        for angle in [0.0, 20.0] {
            let flat = shift_in_half_lattice(Some(10.0), angle, (0, 0.0), 0);
            assert!(flat.norm() < 1e-14, "regular row at {angle}°: {flat:?}");
            let own = shift_in_half_lattice(Some(10.0), angle, (0, 0.3), 0);
            assert!(own[0] < -1e-3, "displaced particle moves back: {own:?}");
            assert!(own[1].abs() < 1e-12, "along the row: {own:?}");
            let next = shift_in_half_lattice(Some(10.0), angle, (0, 0.3), 1);
            assert!(next[0] > 1e-3, "the neighbour moves away: {next:?}");
            assert!(next[1].abs() < 1e-12, "along the row: {next:?}");
            let off = shift_in_half_lattice(None, angle, (0, 0.3), 0);
            assert_eq!(off, Vector::<2>::zeros());
        }
    }

    /// A flat surface row (y = 0, spacing 1) ending at a wall turned 20°
    /// from the vertical, leaning out over the water like the side of a
    /// turned square tank, `gap` spacings from the end particle (at the
    /// origin; the rest of the lattice is cut at half a spacing). Returns
    /// the end particle's shift when it moves at unit speed and the rest
    /// are at rest.
    fn shift_at_leaning_wall(gap: f64) -> Vector<2> {
        let (sin, cos) = 20f64.to_radians().sin_cos();
        // Normal into the water (right of the wall, and up: the wall leans
        // out above the row).
        let normal = Vector::<2>::new(cos, sin);
        let point = Vector::<2>::new(-gap / cos, 0.0);
        let mut pos = Vec::new();
        let mut surface = Vec::new();
        for b in (-9..=0).rev() {
            for a in -12..=12 {
                let x = Vector::<2>::new(a as f64, b as f64);
                if x.norm() == 0.0 || (x - point).dot(&normal) >= 0.5 {
                    pos.push(x);
                    surface.push(b == 0);
                }
            }
        }
        let end = pos
            .iter()
            .position(|x| x.norm() == 0.0)
            .expect("the end particle is kept");
        assert!(
            pos.iter().all(|x| x[1] < 0.0 || x[0] >= 0.0),
            "it ends the row"
        );
        let mut velocity = vec![Vector::<2>::zeros(); pos.len()];
        velocity[end] = Vector::<2>::new(1.0, 0.0);
        let plane = FreeParticles::fixed_wall(point, normal);
        let free = FreeParticles::new(
            pos,
            Vector::<2>::new(-20.0, -20.0),
            Vector::<2>::new(20.0, 20.0),
            2.0,
        )
        .with_wall(plane, 4.0);
        let nb = free.neighborhood();
        let shifting = Shifting::new::<2>(10.0, Some(10.0), 1.0);
        shifting.shift(
            shifting.concentration(&nb, end, &velocity, &surface),
            1e-3,
            1.0,
            true,
        )
    }

    /// At a wall that is not normal to the surface, the images of the
    /// surface row do not continue the row but fold it into a V (here at
    /// 140°); taken into the second moment they tilted the row normal
    /// toward the wall, and the end particle was shifted up out of the
    /// water (in the 20°-turned square tank, by a spacing in 0.02 s while
    /// it fell at 1 m/s). The row's normal comes from the real surface
    /// neighbours only, so the shift stays along the row (horizontal), at
    /// any distance from the wall; the images still space the end particle
    /// from the wall: it is pushed away closer than 0.4 spacings and toward
    /// the wall from 0.5 on (the balance is near 0.48, where the aligned
    /// lattice's half spacing would be 0.5).
    #[test]
    fn the_surface_shift_stays_along_the_row_at_a_leaning_wall() {
        for gap in [0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2] {
            let d = shift_at_leaning_wall(gap);
            assert!(d.norm() > 1e-8, "gap {gap}: some shift {d:?}");
            assert!(
                d[1].abs() < 1e-12 * d.norm(),
                "gap {gap}: along the row {d:?}"
            );
        }
        for close in [0.3, 0.4] {
            assert!(
                shift_at_leaning_wall(close)[0] > 0.0,
                "{close}: away from the wall"
            );
        }
        for far in [0.5, 0.6, 1.0] {
            assert!(
                shift_at_leaning_wall(far)[0] < 0.0,
                "{far}: toward the wall"
            );
        }
    }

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
