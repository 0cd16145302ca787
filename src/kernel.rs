//! MPS weight function and the reference constants `n0` and `λ`.
//!
//! Both constants are measured on the initial full-support lattice of the
//! case's dimension (a square/cubic lattice of spacing `l0`), exactly as the
//! number density of an interior particle would be at rest. That keeps the PPE
//! source `(n* − n0)/n0` zero for an undisturbed interior particle, whatever
//! radius the case chooses.

use crate::dim::Vector;

/// Koshizuka–Oka weight `w(r) = re/r − 1` for `0 < r < re`, else 0.
#[inline(always)]
pub fn weight(r: f64, re: f64) -> f64 {
    if r < re && r > 0.0 {
        re / r - 1.0
    } else {
        0.0
    }
}

/// `1/r` from `r²` (0 at `r = 0`, where [`weight_of_inverse`] then gives 0
/// like [`weight`]).
#[inline(always)]
pub fn inverse_distance(r2: f64) -> f64 {
    if r2 > 0.0 {
        1.0 / r2.sqrt()
    } else {
        0.0
    }
}

/// [`weight`] from `1/r`: `re/r − 1` inside `re`, else 0. A neighbour sum
/// that needs several weights or the `r/|r|²` factor takes one square root
/// and one division per pair this way, instead of one division per weight
/// (the walks at `x*` were bound by those divisions).
#[inline(always)]
pub fn weight_of_inverse(inv_r: f64, re: f64) -> f64 {
    (re * inv_r - 1.0).max(0.0)
}

/// Reference constants for one influence radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelConstants {
    /// Influence radius (absolute, not in spacings).
    pub re: f64,
    /// Full-support number density Σ w(r_ij) on the lattice.
    pub n0: f64,
    /// Laplacian constant λ = Σ r² w / Σ w on the lattice.
    pub lambda: f64,
    /// Number of lattice neighbours inside `re` (for the neighbour-count
    /// free-surface criterion).
    pub count0: usize,
}

impl KernelConstants {
    /// Measures n0, λ and the neighbour count on the D-dimensional lattice of
    /// spacing `l0` around a particle at the origin.
    pub fn from_lattice<const D: usize>(l0: f64, re: f64) -> Self {
        let reach = (re / l0).ceil() as i64;
        let mut n0 = 0.0;
        let mut r2w = 0.0;
        let mut count0 = 0;
        for_each_lattice_offset::<D>(reach, |offset| {
            let r = (offset * l0).norm();
            let w = weight(r, re);
            if w > 0.0 {
                n0 += w;
                r2w += r * r * w;
                count0 += 1;
            }
        });
        KernelConstants {
            re,
            n0,
            lambda: r2w / n0,
            count0,
        }
    }
}

/// Calls `f` with every integer offset in `[-reach, reach]^D` except zero.
pub fn for_each_lattice_offset<const D: usize>(reach: i64, mut f: impl FnMut(Vector<D>)) {
    let side = (2 * reach + 1) as usize;
    let total = side.pow(D as u32);
    for index in 0..total {
        let mut rest = index;
        let mut offset = Vector::<D>::zeros();
        for k in 0..D {
            offset[k] = (rest % side) as f64 - reach as f64;
            rest /= side;
        }
        if offset != Vector::<D>::zeros() {
            f(offset);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn lattice_constants_2d_re_2_1() {
        // Hand count for re = 2.1 l0 in 2D: 4 neighbours at 1, 4 at √2, 4 at 2.
        let k = KernelConstants::from_lattice::<2>(1.0, 2.1);
        let expect = 4.0 * (2.1 - 1.0) + 4.0 * (2.1 / 2f64.sqrt() - 1.0) + 4.0 * (2.1 / 2.0 - 1.0);
        assert_relative_eq!(k.n0, expect, epsilon = 1e-12);
        assert_eq!(k.count0, 12);
    }

    #[test]
    fn constants_scale_with_spacing() {
        let a = KernelConstants::from_lattice::<3>(1.0, 2.1);
        let b = KernelConstants::from_lattice::<3>(0.01, 0.021);
        assert_relative_eq!(a.n0, b.n0, epsilon = 1e-10);
        assert_relative_eq!(a.lambda * 1e-4, b.lambda, epsilon = 1e-14);
    }
}
