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
//! **Walls.** `f` is the profile of a half-space, and near a wall the
//! support is the water plus its mirror image. That is a half-space only
//! where the wall is normal to the surface (a vertical tank side under a
//! level surface); where it leans by an angle α the water and its image
//! form a wedge of 180° ± 2α at the contact line, which holds more or less
//! than `f` says. In the square tank turned by 20° (α = 20°, one wall
//! leaning over the water, one away from it) the target there drove the
//! contact lines until the tank churned at about sqrt(gH)
//! (`papers/smoothing_damping/`, "The standing wave's set on other
//! cases"). So next to a wall the target is kept only as far as the wall
//! is normal to the surface row above the particle: the row's normal
//! `n̂_s` is the least eigenvector of the weighted spread of the *real*
//! flagged neighbours about their centre (`surface_row`), and with
//! `t = max |n̂_s · n̂_w|` over the particle's wall planes `w` that cut the
//! row (within 45° of normal to it: a floor under a shallow layer does
//! not), the target is `(1 + s (f(d) − 1)) n0` with the share `s` 1 up to
//! `t = 0.10` (5.7°), 0 from `t = 0.20` (11.5°), linear between. Where
//! the real flagged neighbours are fewer than `D` or no row, `s = 0`.
//! Away from walls, and at walls within 5.7° of normal to the surface, the
//! target is as above (the standing wave's tables are unchanged). The
//! price: where a wall meets the surface at an angle, the band there is
//! squeezed as with `n0`; in the circular tank (contact line 14.5° from
//! vertical) the wave set's largest spurious speed went from 0.023 to
//! 0.055 sqrt(gH). A partial share there (bounds 0.2 and 0.3) was worse in
//! both tanks, and keeping the target only where the wall leans over the
//! water (signed test) kept the circle and not the square.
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
use super::surface_row::{is_row, row_normal, Matrix};
use crate::boundary::Frame;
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

/// The wall test's bounds on `|n̂_s · n̂_w|`, the sine of the angle by
/// which a wall plane of the particle's frame departs from normal to the
/// surface row above it (module doc): up to the first, the depth target
/// in full; from the second, `n0`; linear between, so that the target
/// does not jump as the row tilts. A 1 %-of-L standing wave's slope at its
/// walls is at most 1.8° (sine 0.03); the leaning walls of the turned
/// square tank are 20° (0.34).
const WALL_NORMAL_FULL: f64 = 0.10;
const WALL_NORMAL_NONE: f64 = 0.20;

/// Only planes within 45° of normal to the row are tested: a floor under
/// a shallow layer is parallel to the surface and cuts no row.
const WALL_CUTS_SURFACE: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// `f(d_i)` of particle `i` (blended toward 1 at a wall that is not normal
/// to the surface), or `None` without a flagged neighbour.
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
    // The row's moments only matter next to a wall: away from walls they
    // are not summed.
    let frame = nb.frame(i);
    let mut row = RealRow::<D>::default();
    nb.visit(i, re, |q| {
        if surface[q.j] && q.j != i {
            let w = weight(q.r2.sqrt(), re);
            towards += q.rel * w;
            weights += w;
            if frame.is_some() && q.image == 0 {
                row.add(q.rel, w);
            }
        }
    });
    if weights <= 0.0 {
        return None;
    }
    let depth = 0.5 * l0 + towards.norm() / weights;
    let f = profile.fraction(depth);
    let share = match frame {
        Some(frame) => row.wall_share(&frame),
        None => 1.0,
    };
    Some(1.0 + share * (f - 1.0))
}

/// The real flagged neighbours of a particle, as weighted moments of
/// their positions relative to it.
struct RealRow<const D: usize> {
    count: usize,
    weight: f64,
    first: crate::dim::Vector<D>,
    second: Matrix<D>,
}

impl<const D: usize> Default for RealRow<D> {
    fn default() -> Self {
        RealRow {
            count: 0,
            weight: 0.0,
            first: crate::dim::Vector::<D>::zeros(),
            second: Matrix::<D>::zeros(),
        }
    }
}

impl<const D: usize> RealRow<D> {
    fn add(&mut self, rel: crate::dim::Vector<D>, w: f64) {
        self.count += 1;
        self.weight += w;
        self.first += rel * w;
        self.second += rel * rel.transpose() * w;
    }

    /// How much of the depth target to keep next to the wall planes of
    /// `frame` (module doc): 1 where every plane that cuts the row
    /// ([`WALL_CUTS_SURFACE`]) is normal to it within [`WALL_NORMAL_FULL`],
    /// 0 from [`WALL_NORMAL_NONE`]; and 0 when the real flagged neighbours
    /// are too few (fewer than `D`) or too scattered ([`is_row`]) to give
    /// the row's normal, so that it is not known what the walls cut.
    fn wall_share(&self, frame: &Frame<'_, D>) -> f64 {
        if self.count < D || self.weight <= 0.0 {
            return 0.0;
        }
        let centre = self.first / self.weight;
        let spread = self.second / self.weight - centre * centre.transpose();
        let normal = row_normal(&spread, &centre);
        if !is_row(&spread, &normal) {
            return 0.0;
        }
        let tilt = frame
            .planes
            .iter()
            .map(|plane| normal.dot(&plane.normal).abs())
            .filter(|&t| t < WALL_CUTS_SURFACE)
            .fold(0.0, f64::max);
        ((WALL_NORMAL_NONE - tilt) / (WALL_NORMAL_NONE - WALL_NORMAL_FULL)).clamp(0.0, 1.0)
    }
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

    /// The targets of every particle of `fp` (spacing 1, `re` = 3.1).
    fn targets_over(fp: &FreeParticles<2>, profile: &HalfSpaceProfile, flags: &[bool]) -> Vec<f64> {
        let n0 = crate::kernel::KernelConstants::from_lattice::<2>(1.0, 3.1).n0;
        depth_targets(
            &fp.neighborhood(),
            3.1,
            1.0,
            n0,
            profile,
            flags,
            flags.len(),
        )
    }

    /// A half lattice of spacing 1 (rows `y ≤ 0`, the top one flagged,
    /// `rows` of them) cut by a wall through `(−0.5, 0)` whose inward
    /// normal is turned by `tilt` degrees from +x (0: a vertical wall),
    /// particles kept at least 0.5 from it; the targets with the wall's
    /// mirrors, with positions and row numbers.
    fn targets_at_a_wall(tilt: f64, rows: i32) -> (Vec<Vector<2>>, Vec<i32>, Vec<f64>, f64) {
        let re = 3.1;
        let profile = HalfSpaceProfile::new::<2>(1.0, re).expect("2D profile");
        let n0 = crate::kernel::KernelConstants::from_lattice::<2>(1.0, re).n0;
        let t = tilt.to_radians();
        let normal = Vector::<2>::new(t.cos(), t.sin());
        let point = Vector::<2>::new(-0.5, 0.0);
        let (mut pos, mut flags, mut row) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..rows {
            for m in -4..=14 {
                let x = Vector::<2>::new(m as f64, -(k as f64));
                if (x - point).dot(&normal) >= 0.5 - 1e-9 {
                    pos.push(x);
                    flags.push(k == 0);
                    row.push(k);
                }
            }
        }
        let plane = FreeParticles::fixed_wall(point, normal);
        let reach = Vector::<2>::repeat(30.0);
        let fp = FreeParticles::new(pos.clone(), -reach, reach, 1.6).with_wall(plane, 4.1);
        let targets = targets_over(&fp, &profile, &flags);
        (pos, row, targets, n0)
    }

    /// At a wall normal to the surface its mirrors continue the half
    /// lattice, and the target next to it is the open water's, row by row;
    /// at a wall 20° from normal (the turned square tank's sides) the
    /// particles within its reach that see the surface get `n0`.
    #[test]
    fn the_target_is_kept_at_a_wall_normal_to_the_surface_only() {
        let (pos, row, targets, n0) = targets_at_a_wall(0.0, 12);
        let open = |k: i32| {
            let i = (0..pos.len())
                .find(|&i| row[i] == k && pos[i][0] == 10.0)
                .expect("an open-water particle of row k");
            targets[i]
        };
        for (i, x) in pos.iter().enumerate() {
            if x[0] <= 3.0 && (1..=3).contains(&row[i]) {
                assert!(
                    (targets[i] - open(row[i])).abs() < 1e-12 * n0,
                    "row {} at x {}: {} against {}",
                    row[i],
                    x[0],
                    targets[i],
                    open(row[i])
                );
                assert!(targets[i] < 0.999 * n0 || row[i] == 3);
            }
        }
        for tilt in [-20.0, 20.0] {
            let (pos, row, targets, n0) = targets_at_a_wall(tilt, 12);
            let t = f64::to_radians(tilt);
            let normal = Vector::<2>::new(t.cos(), t.sin());
            for (i, x) in pos.iter().enumerate() {
                let from_wall = (x - Vector::<2>::new(-0.5, 0.0)).dot(&normal);
                if from_wall < 3.0 && (1..=2).contains(&row[i]) {
                    assert_eq!(targets[i], n0, "tilt {tilt}: row {} at x {}", row[i], x[0]);
                }
                if x[0] == 10.0 && row[i] == 1 {
                    assert!(targets[i] < 0.95 * n0, "open water keeps its target");
                }
            }
        }
    }

    /// A floor under a shallow layer is parallel to the surface: it cuts no
    /// row, so the target of a particle whose frame holds only the floor
    /// is the open water's (here three rows over a floor 0.5 below the
    /// third).
    #[test]
    fn a_floor_under_a_shallow_layer_keeps_the_target() {
        let re = 3.1;
        let profile = HalfSpaceProfile::new::<2>(1.0, re).expect("2D profile");
        let n0 = crate::kernel::KernelConstants::from_lattice::<2>(1.0, re).n0;
        let (lattice, flags, rows) = half_lattice(0.0);
        let keep: Vec<usize> = (0..rows.len()).filter(|&i| rows[i] < 3).collect();
        let pos: Vec<Vector<2>> = keep.iter().map(|&i| lattice.pos[i]).collect();
        let flags: Vec<bool> = keep.iter().map(|&i| flags[i]).collect();
        let floor =
            FreeParticles::fixed_wall(Vector::<2>::new(0.0, -2.5), Vector::<2>::new(0.0, 1.0));
        let reach = Vector::<2>::repeat(40.0);
        let open = FreeParticles::new(pos.clone(), -reach, reach, 1.6);
        let walled = FreeParticles::new(pos.clone(), -reach, reach, 1.6).with_wall(floor, 4.1);
        let t_open = targets_over(&open, &profile, &flags);
        let t_wall = targets_over(&walled, &profile, &flags);
        for (i, x) in pos.iter().enumerate() {
            // Row 1 (y = −1): the floor's images of the top row lie 4 below,
            // beyond re, so the sums are the open water's.
            if x[1] == -1.0 && x[0].abs() < 6.0 {
                assert!(t_open[i] < 0.95 * n0);
                assert!((t_wall[i] - t_open[i]).abs() < 1e-12 * n0, "x {}", x[0]);
            }
        }
    }
}
