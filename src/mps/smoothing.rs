//! Spatial smoothing of the pressure field, the damping knob of the source
//! report (METHOD.md §3): there the particle pressure handed to the far
//! field across the junction was smoothed, and stronger smoothing damped
//! the waves faster (its Fig. 7). Without the coupling, the pressure that
//! acts on the flow is the one the gradient sees, so that is what is
//! smoothed here: after the PPE solve, before the correction, and it is
//! also the pressure written to the outputs.
//!
//! One pass replaces each non-surface particle's pressure by
//! `(1 − s) P_i + s Σ_j w_ij P_j / Σ_j w_ij` over real and mirror
//! neighbours within the number-density radius (mirrors carry the same
//! values as in the gradient: `P_j`, or `P_j` corrected to the image's
//! depth with `wall_pressure: Hydrostatic`). Free-surface particles keep
//! `P = 0`. The weights are those of the number density; on a full
//! symmetric neighbourhood `Σ_j w_ij r_ij = 0`, so a linear (hydrostatic)
//! field is left unchanged and only curvature and noise are removed.
//!
//! This is not the time average of pressure for outputs
//! (`output.pressure_average`), which changes what is reported but not
//! the flow.

use super::neighborhood::Neighborhood;
use crate::dim::Vector;
use crate::kernel::weight;
use rayon::prelude::*;

/// Smoothing strength: `passes` applications with weight `weight` each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureSmoothing {
    pub passes: u32,
    /// `s` in `(0, 1]`: 1 replaces the pressure by the neighbour average.
    pub weight: f64,
}

impl PressureSmoothing {
    /// Smooths `pressure` in place (`surface` particles are left alone).
    /// `mirror_rho_g = Some((ρ g, ρ))` gives images hydrostatically
    /// consistent pressures (see `operators::gradient`). Only the first
    /// `owned` entries are smoothed; `refresh` is called after every pass
    /// to give the others (ghosts on a rank of several) their owners'
    /// values before the next pass reads them.
    #[allow(clippy::too_many_arguments)]
    pub fn apply<const D: usize>(
        &self,
        nb: &Neighborhood<D>,
        re: f64,
        pressure: &mut Vec<f64>,
        surface: &[bool],
        mirror_rho_g: Option<(&Vector<D>, f64)>,
        owned: usize,
        mut refresh: impl FnMut(&mut [f64]),
    ) {
        for _ in 0..self.passes {
            let old = &*pressure;
            let mut new: Vec<f64> = (0..owned)
                .into_par_iter()
                .map(|i| {
                    if surface[i] {
                        return old[i];
                    }
                    let avg = neighbour_average(nb, i, re, old, mirror_rho_g);
                    match avg {
                        Some(a) => (1.0 - self.weight) * old[i] + self.weight * a,
                        None => old[i],
                    }
                })
                .collect();
            new.extend_from_slice(&old[owned..]);
            refresh(&mut new);
            *pressure = new;
        }
    }
}

/// `Σ_j w_ij P_j / Σ_j w_ij` over real and mirror neighbours, `None` for
/// a particle without neighbours.
#[inline]
pub fn neighbour_average<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    values: &[f64],
    mirror_rho_g: Option<(&Vector<D>, f64)>,
) -> Option<f64> {
    let frame = nb.frame(i);
    let (mut sw, mut swp) = (0.0, 0.0);
    nb.visit(
        i,
        re,
        #[inline(always)]
        |q| {
            let mut v = values[q.j];
            if q.image != 0 {
                if let (Some(f), Some((rg, rho))) = (frame, mirror_rho_g) {
                    v += f.pressure_offset(q.image as usize, &nb.pos[q.j], rg, rho);
                }
            }
            let w = weight(q.r2.sqrt(), re);
            sw += w;
            swp += w * v;
        },
    );
    (sw > 0.0).then(|| swp / sw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mps::neighborhood::FreeParticles;

    /// A hydrostatic field `P = ρ g (H − y)` (plus a horizontal slope, any
    /// linear field) on a 2D square lattice: particles farther than the
    /// radius from the lattice edge have full symmetric neighbourhoods, so
    /// several passes at full weight leave them unchanged to round-off;
    /// the top rows are free surface and keep their value.
    #[test]
    fn linear_field_is_unchanged_away_from_the_surface() {
        let (nx, ny) = (30usize, 30usize);
        let l0 = 0.01;
        let re = 3.1 * l0;
        let mut pos = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                pos.push(Vector::<2>::new(
                    (i as f64 + 0.5) * l0,
                    (j as f64 + 0.5) * l0,
                ));
            }
        }
        let h = ny as f64 * l0;
        let field = |x: &Vector<2>| 1000.0 * 9.81 * (h - x[1]) + 250.0 * x[0];
        let mut p: Vec<f64> = pos.iter().map(field).collect();
        let surface: Vec<bool> = pos.iter().map(|x| x[1] > h - 2.0 * l0).collect();
        let free = FreeParticles::new(
            pos,
            Vector::<2>::zeros(),
            Vector::<2>::new(0.3, 0.3),
            re / 2.0,
        );
        let (pos, nb) = (&free.pos, free.neighborhood());
        // Three passes reach 3 radii in: check particles beyond that.
        let smoothing = PressureSmoothing {
            passes: 3,
            weight: 1.0,
        };
        smoothing.apply(&nb, re, &mut p, &surface, None, pos.len(), |_| {});
        let inner = 3.0 * re + l0;
        let mut worst = 0.0f64;
        let scale = 1000.0 * 9.81 * h;
        for (k, x) in pos.iter().enumerate() {
            let interior = x[0] > inner && x[0] < 0.3 - inner && x[1] > inner;
            if interior && x[1] < h - inner {
                worst = worst.max((p[k] - field(x)).abs() / scale);
            }
            if surface[k] {
                assert_eq!(p[k], field(x), "surface particles are left alone");
            }
        }
        assert!(worst < 1e-12, "relative change {worst}");
        // And a field with curvature is changed (the test can fail).
        let mut q: Vec<f64> = pos.iter().map(|x| (x[0] * 40.0).sin() * 1e3).collect();
        let before = q.clone();
        smoothing.apply(&nb, re, &mut q, &surface, None, pos.len(), |_| {});
        let changed = q.iter().zip(&before).any(|(a, b)| (a - b).abs() > 1.0);
        assert!(changed);
    }
}
