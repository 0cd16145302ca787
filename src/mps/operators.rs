//! MPS operators over real and mirror neighbours (Koshizuka & Oka 1996):
//! number density, gradient and Laplacian. Mirrors carry their real
//! particle's scalar value (`P_k(j) = P_j`) and, for vectors, the velocity
//! reflected per the wall's slip condition.

use super::neighborhood::Neighborhood;
use crate::dim::Vector;
use crate::kernel::{inverse_distance, weight, weight_of_inverse};

/// A `D×D` matrix (the corrective matrix of the `Corrected` gradient).
pub type Matrix<const D: usize> = nalgebra::SMatrix<f64, D, D>;

/// Gradient model for the pressure gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
pub enum GradientModel {
    /// `(φ_j − φ̂_i)` with `φ̂_i` the minimum over the neighbourhood
    /// (Koshizuka & Oka 1996, eq. 12): every term is repulsive, which keeps
    /// particles from clustering at the cost of a first-order error.
    #[default]
    MinPressure,
    /// `(φ_j − φ_i)`: consistent for linear fields on a full lattice, but
    /// attractive where pressure falls (tensile instability).
    Difference,
    /// `(φ_i + φ_j) − (φ̂_i + φ̂_j)` (Khayyer & Gotoh 2008, CMPS): pairwise
    /// antisymmetric, so momentum is conserved, and repulsive like
    /// `MinPressure`.
    Symmetric,
    /// `(φ_j − φ_i)` premultiplied by the corrective matrix
    /// `C_i = [Σ w r_ij⊗r_ij/|r_ij|²]⁻¹` (Randles & Libersky 1996; in MPS,
    /// Khayyer & Gotoh 2011): exact for linear fields on any particle
    /// arrangement, so a hydrostatic field exerts no force on particle
    /// disorder. Falls back to `Difference` where `C_i` is ill-conditioned.
    Corrected,
}

/// Number density `n_i` and the number of neighbours (real + mirror) within `re`.
#[inline]
pub fn number_density<const D: usize>(nb: &Neighborhood<D>, i: usize, re: f64) -> (f64, usize) {
    let mut n = 0.0;
    let mut count = 0;
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            n += weight(q.r2.sqrt(), re);
            count += 1;
        },
    );
    (n, count)
}

/// `φ̂_i`: the minimum of `φ` over `i` and its real neighbours within `re`
/// (mirrors carry their real particle's value, so they cannot lower it);
/// the `Symmetric` gradient needs it for every particle beforehand.
#[inline]
pub fn local_minimum<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    values: &[f64],
) -> f64 {
    let mut m = values[i];
    nb.grid
        .for_each_within(&nb.pos[i], re, |j, _, _| m = m.min(values[j]));
    m
}

/// `∇φ_i = D/n0 Σ c_ij r_ij/|r_ij|² w(r_ij)` over real and mirror
/// neighbours, with `c_ij` per [`GradientModel`]. `minima` holds
/// [`local_minimum`] of every particle, needed by `Symmetric` only. With
/// `mirror_rho_g = Some((ρ g, ρ))`, images carry hydrostatically consistent
/// pressures, moving walls' acceleration included (`Frame::pressure_offset`);
/// with `None`, their real
/// particle's value.
///
/// `MinPressure` takes one walk of the neighbourhood: the sum is linear in
/// `φ̂_i`, `Σ (φ_j − φ̂_i) e_j = Σ φ_j e_j − φ̂_i Σ e_j`, so the minimum (over
/// `i` and its real neighbours) is found during the same walk.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn gradient<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    n0: f64,
    values: &[f64],
    minima: &[f64],
    model: GradientModel,
    mirror_rho_g: Option<(&Vector<D>, f64)>,
) -> Vector<D> {
    let vi = values[i];
    let frame = nb.frame(i);
    let mut weighted = Vector::<D>::zeros(); // Σ c e (or Σ φ_j e for MinPressure)
    let mut directions = Vector::<D>::zeros(); // Σ e, e = r w/|r|²
    let mut min = vi;
    let mut moment = Matrix::<D>::zeros(); // Σ e⊗r
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            let mut vj = values[q.j];
            if q.image == 0 {
                min = min.min(vj);
            } else if let (Some(f), Some((rg, rho))) = (frame, mirror_rho_g) {
                vj += f.pressure_offset(q.image as usize, &nb.pos[q.j], rg, rho);
            }
            let inv_r = inverse_distance(q.r2);
            let e = q.rel * (weight_of_inverse(inv_r, re) * (inv_r * inv_r));
            let c = match model {
                GradientModel::Difference | GradientModel::Corrected => vj - vi,
                GradientModel::MinPressure => vj,
                GradientModel::Symmetric => (vi + vj) - (minima[i] + minima[q.j]),
            };
            weighted += e * c;
            directions += e;
            if model == GradientModel::Corrected {
                moment += e * q.rel.transpose();
            }
        },
    );
    let g = match model {
        GradientModel::MinPressure => weighted - directions * min,
        GradientModel::Corrected => return corrective_inverse(&moment, n0) * weighted,
        _ => weighted,
    };
    g * (D as f64 / n0)
}

/// The matrix the `Corrected` gradient premultiplies its sum `Σ (φ_j − φ_i)
/// e_ij` by, given the moment `Σ e⊗r`: its inverse `C_i`, or `D/n0 I`
/// (the `Difference` gradient) where `C_i` is ill-conditioned. On a full
/// lattice `Σ e⊗r = (n0/D) I`, whose inverse has Frobenius norm
/// `sqrt(D)·D/n0`; the inverse is accepted while it is no more than 5x
/// that (a neighbourhood not too one-sided).
#[inline]
pub fn corrective_inverse<const D: usize>(moment: &Matrix<D>, n0: f64) -> Matrix<D> {
    let full = n0 / D as f64;
    match moment.try_inverse() {
        Some(inv) if inv.norm() * full < 5.0 * (D as f64).sqrt() => inv,
        _ => Matrix::<D>::identity() * (D as f64 / n0),
    }
}

/// `Σ (φ_j − φ_i) w(r_ij)` over real and mirror neighbours: the Laplacian
/// without its factor `2D/(λ n0)`.
#[inline]
pub fn laplacian_sum<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    values: &[f64],
) -> f64 {
    let mut s = 0.0;
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            s += (values[q.j] - values[i]) * weight(q.r2.sqrt(), re);
        },
    );
    s
}

/// `Σ (u_k − u_i) w(r_ik)` for velocities, where a mirror's velocity is its
/// real particle's reflected per the wall's slip condition.
#[inline]
pub fn velocity_laplacian_sum<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    velocity: &[Vector<D>],
) -> Vector<D> {
    let ui = velocity[i];
    let frame = nb.frame(i);
    let mut s = Vector::<D>::zeros();
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            let uj = q.velocity(frame, velocity);
            s += (uj - ui) * weight(q.r2.sqrt(), re);
        },
    );
    s
}
