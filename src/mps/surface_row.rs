//! The surface row through or above a particle, from a second moment of
//! its flagged neighbours' positions: its normal, and whether they form a
//! row (a plane in 3D) at all. Shared by the surface shift
//! (`shifting`), which needs the row's tangent, and the depth target
//! (`density_target`), which needs to know whether a wall meets the row
//! at a right angle.

use crate::dim::Vector;

pub type Matrix<const D: usize> = nalgebra::SMatrix<f64, D, D>;

/// The points form a row (a plane in 3D) when the least eigenvalue of
/// their second moment is at most this fraction of the mean of the
/// others. A straight row has 0 (tilted or not), a row bent by a wave's
/// slope stays near it; for a top-row particle of a flagged band two rows
/// deep (along a wall that leans over the water, or where a splash lands)
/// the moment about the particle gives 0.57, and there the least
/// eigenvector is no normal at all: shifting along its "tangent" lifted
/// particles out of the water.
pub const ROW_FLATNESS: f64 = 0.2;

/// The unit normal of the row whose second moment is `m`: its eigenvector
/// of least eigenvalue, by power iteration on `tr(m) I − m` (positive
/// semi-definite, the same eigenvectors in reverse order) from `start`
/// (a guess near the normal; straight up along the last axis if zero).
/// In 3D the two eigenvalues of the iteration can be as close as 2 : 1,
/// hence the count.
pub fn row_normal<const D: usize>(m: &Matrix<D>, start: &Vector<D>) -> Vector<D> {
    let flipped = Matrix::<D>::identity() * m.trace() - m;
    let mut n = if start.norm() > 0.0 {
        start.normalize()
    } else {
        let mut e = Vector::<D>::zeros();
        e[D - 1] = 1.0;
        e
    };
    for _ in 0..40 {
        let next = flipped * n;
        let len = next.norm();
        if len == 0.0 {
            break;
        }
        n = next / len;
    }
    n
}

/// Whether the moment `m` with least eigenvector `n` ([`row_normal`]) is
/// that of a row ([`ROW_FLATNESS`]). A zero moment passes: whether too
/// few points make a row is the caller's to say.
pub fn is_row<const D: usize>(m: &Matrix<D>, n: &Vector<D>) -> bool {
    let least = n.dot(&(m * n));
    let others = (m.trace() - least) / (D - 1) as f64;
    least <= ROW_FLATNESS * others
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line tilted by 30° (2D) and on a tilted plane (3D)
    /// give that line's or plane's normal and count as a row; a band two
    /// rows deep about a point of the upper one does not.
    #[test]
    fn the_normal_of_a_straight_row_and_a_band_that_is_none() {
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let mut m = Matrix::<2>::zeros();
        for a in -3..=3 {
            let r = Vector::<2>::new(c, s) * a as f64;
            m += r * r.transpose();
        }
        let n = row_normal(&m, &Vector::<2>::new(0.0, 1.0));
        assert!((n.dot(&Vector::<2>::new(-s, c)).abs() - 1.0).abs() < 1e-12);
        assert!(is_row(&m, &n));

        let normal = Vector::<3>::new(0.2, -0.3, 1.0).normalize();
        let u = normal.cross(&Vector::<3>::x()).normalize();
        let v = normal.cross(&u);
        let mut m3 = Matrix::<3>::zeros();
        for a in -2..=2 {
            for b in -2..=2 {
                let r = u * a as f64 + v * b as f64;
                m3 += r * r.transpose();
            }
        }
        let n3 = row_normal(&m3, &Vector::<3>::z());
        assert!((n3.dot(&normal).abs() - 1.0).abs() < 1e-9, "{n3:?}");
        assert!(is_row(&m3, &n3));

        // A top-row particle of a flagged band two rows deep, with its
        // flagged neighbours within the shift's 2 l0 support.
        let mut band = Matrix::<2>::zeros();
        for a in -1..=1 {
            for b in [0.0, -1.0] {
                let r = Vector::<2>::new(a as f64, b);
                if r.norm() > 0.0 {
                    band += r * r.transpose();
                }
            }
        }
        let nb = row_normal(&band, &Vector::<2>::new(0.0, 1.0));
        assert!(!is_row(&band, &nb));
    }
}
