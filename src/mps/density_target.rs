//! The number density the mixed source's density part restores, by depth.
//!
//! The density part of the mixed source (`Mixed`, `MixedRelaxation`)
//! drives `n*_i` back to `n0`. Within `re` of the free surface the support
//! is cut by the surface, so even the exact lattice reads less: below a
//! flat surface of the aligned 2D lattice at `re = 3.1 l0` the second row
//! has 0.918 n0 and the third 0.998 n0. Restoring `n0` there is a suction
//! that compresses the surface band: in the standing wave the top-to-second
//! row gap settles at 0.85 l0 and the next at 0.95 l0
//! (`papers/smoothing_damping/`), and that band buckles into a zigzag of
//! its rows (wave number π/l0 along the surface) that wrecks long runs.
//!
//! With `mps.depth_target: true` the target is instead the number density of a particle
//! at that depth below a flat continuum surface, `f(d) n0`
//! ([`HalfSpaceProfile`], the particle's own cell left out; it matches the
//! aligned lattice's rows to 0.3–0.6 %). The depth is read from the
//! *positions* of the flagged surface particles, not from `n*_i` (a
//! target taken from the particle's own density would cancel the term):
//!
//! `d_i = l0/2 + |Σ_s w_is r_is| / Σ_s w_is`
//!
//! over the flagged neighbours `s` within `re` (their mirrors included, so
//! a wall is not read as a surface): the distance to their weighted
//! centre, which lies straight above the particle under a flat surface.
//! The `l0/2` is the distance from the top row's centres to the water's
//! edge, where `f` places the surface. A particle with no flagged
//! neighbour within `re` keeps `n0`.
//!
//! The restoring force is unchanged where the band is compressed: the
//! depth shrinks with the band, the target with it, but more slowly than
//! the density grows, so a compressed band reads an excess and is pushed
//! apart.
//!
//! Measured (`papers/smoothing_damping/`, `studies/standing_wave_depth_target.ron`,
//! `studies/standing_wave_midpoint.ron`): the standing wave's band is no
//! longer squeezed, its period comes within 0.2 % of linear theory and the
//! growth of the wave that the squeeze drives is gone: with the midpoint
//! time scheme the decay is 0.15–0.34 % per period at L/l0 = 50–200
//! (relaxation time 0.064 s; −0.05 to 0.66 % with 0.032 s).
//! The level matters at the half-per-cent level: a target from the
//! aligned lattice's own rows (0.3–0.6 % above this profile) turned the
//! L/l0 = 50 wave's decay into a growth of 1.8 % per period, so the small
//! decays are a balance, not a converged property.
//! Known limits, why it is opt-in: with `Mixed(gamma: 0.01)` the surface
//! band lifts off at L/l0 = 50 within 2 s (`MixedRelaxation(time: 0.064)`
//! holds it); the sub-surface zigzag still starts, at about 9.5 s at
//! L/l0 = 100; the turned square tank churns more
//! (`papers/near_wall_flow/`); and with `MixedRelaxation(time: 0.064)`
//! the 3D slab wave fails from about 1.8 s: its top row lifts off the
//! band while the rows below pair up, a mode neither part of the mixed
//! source sees to first order. A stiffer density part (`time: 0.032`)
//! holds the band; the 3D wave then grows 0.7 % per period.

use super::free_surface::HalfSpaceProfile;
use super::neighborhood::Neighborhood;
use crate::kernel::weight;
use rayon::prelude::*;

/// The density part's target `n_i` of the first `owned` particles (module
/// doc); `n0` for flagged particles (their rows are Dirichlet) and for
/// particles out of the surface's reach. `surface` covers ghosts too.
pub fn depth_targets<const D: usize>(
    nb: &Neighborhood<D>,
    re: f64,
    l0: f64,
    n0: f64,
    profile: &HalfSpaceProfile,
    surface: &[bool],
    owned: usize,
) -> Vec<f64> {
    (0..owned)
        .into_par_iter()
        .map(|i| {
            if surface[i] {
                return n0;
            }
            target(nb, i, re, l0, profile, surface).map_or(n0, |f| f * n0)
        })
        .collect()
}

/// `f(d_i)` of particle `i`, or `None` without a flagged neighbour.
fn target<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    l0: f64,
    profile: &HalfSpaceProfile,
    surface: &[bool],
) -> Option<f64> {
    let mut towards = crate::dim::Vector::<D>::zeros();
    let mut weights = 0.0;
    nb.visit(i, re, |q| {
        if surface[q.j] && q.j != i {
            let w = weight(q.r2.sqrt(), re);
            towards += q.rel * w;
            weights += w;
        }
    });
    if weights <= 0.0 {
        return None;
    }
    let depth = 0.5 * l0 + towards.norm() / weights;
    Some(profile.fraction(depth))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::Vector;
    use crate::mps::neighborhood::FreeParticles;

    /// A half lattice of spacing 1 under a flat surface turned by `angle`:
    /// rows `y ≤ 0` in the turned frame, the top row flagged.
    fn half_lattice(angle: f64) -> (FreeParticles<2>, Vec<bool>, Vec<usize>) {
        let (c, s) = (angle.cos(), angle.sin());
        let mut pos = Vec::new();
        let mut flags = Vec::new();
        let mut rows = Vec::new();
        for k in 0..12 {
            for m in -12..=12 {
                let (x, y) = (m as f64, -(k as f64));
                pos.push(Vector::<2>::new(c * x - s * y, s * x + c * y));
                flags.push(k == 0);
                rows.push(k);
            }
        }
        let reach = Vector::<2>::repeat(40.0);
        (FreeParticles::new(pos, -reach, reach, 1.6), flags, rows)
    }

    /// On the exact lattice the target is the lattice's own number density
    /// row by row, to the profile's 0.6 % agreement with the lattice
    /// (module doc), so the density part sees no deficit in the band; and
    /// `n0` from the fourth row down, where the support is whole.
    #[test]
    fn the_target_matches_the_lattice_rows_below_a_flat_surface() {
        let re = 3.1;
        let profile = HalfSpaceProfile::new::<2>(1.0, re).expect("2D profile");
        for angle in [0.0, 0.35] {
            let (fp, flags, rows) = half_lattice(angle);
            let nb = fp.neighborhood();
            let n0 = crate::kernel::KernelConstants::from_lattice::<2>(1.0, re).n0;
            let targets = depth_targets(&nb, re, 1.0, n0, &profile, &flags, flags.len());
            // Centre column, away from the lattice's side and bottom edges.
            for (i, &k) in rows.iter().enumerate() {
                let x = fp.pos[i].dot(&Vector::<2>::new(angle.cos(), angle.sin()));
                if x.abs() > 0.5 || k == 0 || k > 7 {
                    continue;
                }
                let n = crate::mps::operators::number_density(&nb, i, re).0;
                let err = (targets[i] - n).abs() / n0;
                assert!(
                    err < 0.006,
                    "angle {angle} row {k}: target {} n {n}",
                    targets[i]
                );
                if k >= 4 {
                    assert_eq!(targets[i], n0, "row {k} is out of the surface's reach");
                }
            }
        }
    }

    /// The same in 3D, on the cubic lattice under a flat surface (rows
    /// `z ≤ 0`, the top one flagged), at the centre column.
    #[test]
    fn the_target_matches_the_lattice_rows_below_a_flat_surface_in_3d() {
        let re = 3.1;
        let profile = HalfSpaceProfile::new::<3>(1.0, re).expect("3D profile");
        let mut pos = Vec::new();
        let mut flags = Vec::new();
        let mut rows = Vec::new();
        for k in 0..10 {
            for a in -8..=8 {
                for b in -8..=8 {
                    pos.push(Vector::<3>::new(a as f64, b as f64, -(k as f64)));
                    flags.push(k == 0);
                    rows.push((k, a == 0 && b == 0));
                }
            }
        }
        let reach = Vector::<3>::repeat(30.0);
        let fp = FreeParticles::new(pos, -reach, reach, 1.6);
        let nb = fp.neighborhood();
        let n0 = crate::kernel::KernelConstants::from_lattice::<3>(1.0, re).n0;
        let targets = depth_targets(&nb, re, 1.0, n0, &profile, &flags, flags.len());
        for (i, &(k, centre)) in rows.iter().enumerate() {
            if !centre || k == 0 || k > 6 {
                continue;
            }
            let n = crate::mps::operators::number_density(&nb, i, re).0;
            let err = (targets[i] - n).abs() / n0;
            // Measured: 0.60 % in the first row below the top, 0.34 % in
            // the second, exact below.
            assert!(err < 0.0065, "row {k}: target {} n {n}", targets[i]);
        }
    }

    /// The restoring sign: with the top row moved down by 0.1 l0 (a
    /// squeezed band) the second row reads more than its target, so the
    /// density part pushes the rows apart; moved up (a band lifting off) it
    /// reads less, and pulls them together.
    #[test]
    fn a_squeezed_band_reads_an_excess_and_a_lifted_one_a_deficit() {
        let re = 3.1;
        let profile = HalfSpaceProfile::new::<2>(1.0, re).expect("2D profile");
        let n0 = crate::kernel::KernelConstants::from_lattice::<2>(1.0, re).n0;
        for (shift, sign) in [(-0.1, 1.0), (0.1, -1.0)] {
            let (lattice, flags, rows) = half_lattice(0.0);
            let mut pos = lattice.pos;
            for (x, &k) in pos.iter_mut().zip(&rows) {
                if k == 0 {
                    x[1] += shift;
                }
            }
            let reach = Vector::<2>::repeat(40.0);
            let fp = FreeParticles::new(pos, -reach, reach, 1.6);
            let nb = fp.neighborhood();
            let targets = depth_targets(&nb, re, 1.0, n0, &profile, &flags, flags.len());
            let i = (0..rows.len())
                .find(|&i| rows[i] == 1 && fp.pos[i][0].abs() < 0.5)
                .expect("the second row's centre particle");
            let n = crate::mps::operators::number_density(&nb, i, re).0;
            assert!(
                sign * (n - targets[i]) > 1e-3 * n0,
                "top row moved by {shift}: n {n}, target {}",
                targets[i]
            );
        }
    }
}
