//! A fluid block whose initial top is not flat.
//!
//! Cutting the lattice at `max + η(x)` would keep only whole rows, so a wave
//! smaller than a spacing would vanish and a larger one would become a
//! staircase. Instead the block's lattice is moved by the particle
//! displacement of the linear standing wave with that surface:
//!
//! ```text
//! ξ_x = −a sin(θ) cosh(k ζ) / sinh(k h)
//! ξ_z =  a cos(θ) sinh(k ζ) / sinh(k h)      θ = k x + φ,  k = 2π/λ
//! ```
//!
//! with `ζ` the height above the block's bottom and `h` its height. The field
//! is divergence-free (`∂ξ_x/∂x + ∂ξ_z/∂z = 0`), so the particle number
//! density stays at n0 to first order in `a k`; `ξ_z` is `a cos θ` at the top
//! and zero at the bottom; `ξ_x` vanishes at crests and troughs, where tank
//! walls go. `x` is the first axis and `z` the last, so the same code fills
//! a 2D tank and a 3D one (uniform along y).

use crate::dim::Vector;

/// A cosine surface `η = amplitude · cos(2π x / wavelength + phase)`,
/// reached at the time phase `time_phase` (ωt₀) of the standing wave's cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineSurface {
    pub amplitude: f64,
    pub wavelength: f64,
    pub phase: f64,
    pub time_phase: f64,
}

impl CosineSurface {
    /// Moves `points` of a block with bottom `bottom` and height `height`
    /// (vertical = last axis) by the standing wave's displacement at its
    /// time phase, and returns their velocities under gravity of magnitude
    /// `g` (ω² = g k tanh(k h)). The linear wave's particle paths are
    /// `ξ(x) cos(ωt + ωt₀)`, so both follow from the one field ξ at the
    /// lattice point.
    pub fn start<const D: usize>(
        &self,
        points: &mut [Vector<D>],
        bottom: f64,
        height: f64,
        g: f64,
    ) -> Vec<Vector<D>> {
        let k = 2.0 * std::f64::consts::PI / self.wavelength;
        let omega = (g * k * (k * height).tanh()).sqrt();
        let (shift, speed) = (self.time_phase.cos(), -omega * self.time_phase.sin());
        let last = D - 1;
        // cosh(kζ)/sinh(kh) and sinh(kζ)/sinh(kh) in a form that does not
        // overflow for deep blocks (kh of hundreds).
        let denom = 1.0 - (-2.0 * k * height).exp();
        points
            .iter_mut()
            .map(|p| {
                let zeta = (p[last] - bottom).clamp(0.0, height);
                let up = (k * (zeta - height)).exp();
                let down = (-k * (zeta + height)).exp();
                let (ch, sh) = ((up + down) / denom, (up - down) / denom);
                let theta = k * p[0] + self.phase;
                let mut xi = Vector::<D>::zeros();
                xi[0] = -self.amplitude * theta.sin() * ch;
                xi[last] = self.amplitude * theta.cos() * sh;
                *p += xi * shift;
                xi * speed
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::Vector;

    fn wave() -> CosineSurface {
        CosineSurface {
            amplitude: 0.01,
            wavelength: 2.0,
            phase: 0.0,
            time_phase: 0.0,
        }
    }

    #[test]
    fn top_follows_the_cosine_and_bottom_stays_flat() {
        let w = wave();
        let mut pts: Vec<Vector<2>> = (0..=10)
            .flat_map(|i| {
                [
                    Vector::<2>::new(0.1 * i as f64, 0.5),
                    Vector::<2>::new(0.1 * i as f64, 0.0),
                ]
            })
            .collect();
        w.start(&mut pts, 0.0, 0.5, 9.81);
        for pair in pts.chunks(2) {
            let x0 = pair[1][0]; // bottom points move only horizontally
            let eta = 0.01 * (std::f64::consts::PI * x0).cos();
            assert!((pair[1][1]).abs() < 1e-15, "bottom moved: {:?}", pair[1]);
            // The top point started at the same x; its height is a cos(kx).
            let x_top = 0.1 * (pair[0][0] / 0.1).round();
            let eta_top = 0.01 * (std::f64::consts::PI * x_top).cos();
            assert!((pair[0][1] - 0.5 - eta_top).abs() < 1e-12, "{pair:?} {eta}");
        }
    }

    #[test]
    fn walls_at_crests_do_not_move_and_volume_is_kept() {
        let w = wave();
        // Points on the walls x = 0 and x = L = λ/2 stay on them.
        let mut wall: Vec<Vector<2>> = (0..6)
            .flat_map(|j| {
                [
                    Vector::<2>::new(0.0, 0.1 * j as f64),
                    Vector::<2>::new(1.0, 0.1 * j as f64),
                ]
            })
            .collect();
        w.start(&mut wall, 0.0, 0.5, 9.81);
        for p in &wall {
            assert!(p[0].abs() < 1e-15 || (p[0] - 1.0).abs() < 1e-15, "{p:?}");
        }
        // Divergence-free: a small square's area changes only at O((ak)²).
        let corners = |x: f64, z: f64, d: f64| {
            vec![
                Vector::<2>::new(x, z),
                Vector::<2>::new(x + d, z),
                Vector::<2>::new(x + d, z + d),
                Vector::<2>::new(x, z + d),
            ]
        };
        for (x, z) in [(0.1, 0.1), (0.4, 0.45), (0.8, 0.3)] {
            let d = 1e-3;
            let mut q = corners(x, z, d);
            w.start(&mut q, 0.0, 0.5, 9.81);
            let area = 0.5
                * (0..4)
                    .map(|i| {
                        let (a, b) = (q[i], q[(i + 1) % 4]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum::<f64>();
            let ak = 0.01 * std::f64::consts::PI;
            assert!(
                ((area / (d * d)) - 1.0).abs() < 2.0 * ak * ak,
                "area ratio {}",
                area / (d * d)
            );
        }
    }

    #[test]
    fn a_flat_start_holds_the_displaced_starts_energy_as_kinetic_energy() {
        // Linear theory: a standing wave's energy is ½ ρ g a² L/2 per unit
        // width, all potential at a crest and all kinetic a quarter period
        // later. A midpoint-rule sum of ½ |v|² over a fine lattice of the
        // tank (L = 1, h = 0.5) must give ½ g a² L/2 per unit density.
        let w = CosineSurface {
            time_phase: 0.5 * std::f64::consts::PI,
            ..wave()
        };
        let (nx, nz) = (200, 100);
        let d = 1.0 / nx as f64;
        let lattice: Vec<Vector<2>> = (0..nx)
            .flat_map(|i| {
                (0..nz).map(move |j| Vector::<2>::new((i as f64 + 0.5) * d, (j as f64 + 0.5) * d))
            })
            .collect();
        let mut pts = lattice.clone();
        let v = w.start(&mut pts, 0.0, 0.5, 9.81);
        for (p, q) in pts.iter().zip(&lattice) {
            assert!((p - q).norm() < 1e-15, "a flat start moved {q:?} to {p:?}");
        }
        let kinetic: f64 = v.iter().map(|v| 0.5 * v.norm_squared() * d * d).sum();
        let potential = 0.5 * 9.81 * 0.01f64.powi(2) * 0.5;
        assert!(
            (kinetic / potential - 1.0).abs() < 1e-3,
            "kinetic {kinetic} against {potential}"
        );
        // The left end (the crest of η) moves down first.
        let top_left = v[nz - 1];
        assert!(top_left[1] < 0.0, "{top_left:?}");
    }
}
