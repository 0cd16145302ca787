//! Free-surface pressure at the surface instead of at the particle centre.
//!
//! The plain condition sets `P = 0` at the centres of the particles the
//! density test flags. Those centres sit at uneven depths below the water's
//! real surface (a staircase where the surface crosses the lattice, contact
//! lines on curved walls, gaps in the fill along a wall flagged several
//! spacings down), so `P = 0` there is a sideways pressure step of up to
//! `ρ g l0` per spacing, which drives flow in water that should be at rest
//! (`papers/near_wall_flow/`). This module moves the zero to the surface:
//!
//! 1. **Distance to the surface** from the density deficit. A particle at
//!    depth `d` below a flat surface of a continuum half-space has the
//!    number density `f(d) n0`, with `f` the fraction of the kernel's
//!    integral over the support that lies below the plane at height `d`
//!    ([`HalfSpaceProfile`]; `f(0) = 1/2`, `f(re) = 1`). The particle's
//!    own cell (a ball of volume `l0^D` around it) is left out of both
//!    integrals, as the particle is left out of its own sum: with it, the
//!    kernel's `1/r` peak makes the continuum profile 0.76 at the aligned
//!    top row (2D, re = 3.1 l0) where the lattice has 0.64; without it,
//!    0.645. Inverting `f` at `n*_i/n0` gives `d_i`. Mirrors are in `n*_i`,
//!    so a wall does not read as a surface. A continuum profile, not one
//!    tabulated from an aligned lattice, because surfaces cross the
//!    lattice at any angle and offset (unit tests: aligned and turned).
//! 2. **Outward normal** `n̂_i = −M_i/|M_i|`, `M_i = Σ_j w_ij r_ij` over real
//!    and mirror neighbours (it vanishes on a full support).
//! 3. **Dirichlet value** `P_i = max(0, −ρ g·n̂_i) d_i`: at a free surface
//!    `P = 0` along it, so `∇P` is normal to it and hydrostatics gives
//!    `∂P/∂n = ρ (g − a)·n̂`. The particle acceleration `a` is taken as zero:
//!    a splash in free fall (`a ≈ g`) then gets `ρ g d` instead of 0, but a
//!    splash is thin, so its `n*` is below the half-space's `n0/2` and `d`
//!    is 0 (the plain condition) — and a falling sheet thick enough to have
//!    a depth errs by at most `ρ g d ≤ ρ g max_depth`, the same order as the
//!    plain condition's error everywhere. A downward normal (the underside
//!    of an overhang) gives 0. `d_i` is capped at `max_depth`.
//! 4. **Distance averaged** over the surface points `x_j + d_j n̂_j` of
//!    the surface neighbours ([`averaged_depth`]): one particle's density
//!    places the surface only to within the gap between its neighbours'
//!    heights, and the error depends on its offset against the lattice.
//! 5. **Scan test**, optional and off by default (in the spirit of Marrone
//!    et al. 2010, "Fast free-surface detection and level-set function
//!    definition in SPH solvers", J. Comput. Phys. 229): a flagged particle
//!    with a neighbour (real or mirror) inside the cone of half-angle
//!    `half_angle` around `n̂_i`, within `radius` and at least `reach` out
//!    along `n̂_i`, is covered: water or a wall lies beyond it, as for the
//!    fill's gaps along a wall. A covered particle keeps a Dirichlet row,
//!    with the hydrostatic continuation of its unflagged neighbours'
//!    pressures at the start of the step ([`covered_pressure`]). Measured
//!    in the still tanks of `tests/hydrostatic_curved.rs`, this blew up
//!    (as did unflagging covered particles with their density deficit cut
//!    from the source): where the surface crosses the lattice, most of the
//!    top layer is covered by its own layer, and the surface condition
//!    then lags the solution (`papers/near_wall_flow/`).
//!
//! **Fixed depth** (`fixed_depth`, in place of steps 1 and 4): every
//! flagged particle is taken to lie the same distance below the surface,
//! half a spacing for the top row of the fill, which is what the surface
//! test at `surface_radius` 2.1 flags. The density deficit's distance
//! falls as a particle rises out of its row, so its Dirichlet pressure
//! falls and the pressure below pushes it further out: a feedback that a
//! still tank does not excite but a wave does (measured with the standing
//! wave of `papers/smoothing_damping/`: the largest speed from the wave's
//! 0.05 m/s to 0.49 m/s by 2 s at L/l0 = 50 with the deficit's distance
//! capped at 2 l0; with a fixed half spacing the wave's period, decay and
//! largest speed are those of `P = 0` at the centres to three digits).
//! The top row of a moving surface is still the top row, so its half
//! spacing holds wherever the surface is one particle thick or more.
//!
//! Measured (`papers/near_wall_flow/`): the hydrostatic pressure of the
//! circular tank with the still-water options on the fill with the wall
//! layer goes from every depth band −2.0 % of ρgH (`P = 0` at the
//! centres) to +0.9…+1.4 %, dP/dz = 0.998–1.001 ρg (1.053 → 0.989 on the
//! plain fill, where the measurement is chaotic); the spurious flow is not reduced much (the deep flagged
//! particles in the fill's gaps get a normal pointing at the wall, so
//! their `−ρ g·n̂ d` is near zero, as with `P = 0`).

use super::neighborhood::Neighborhood;
use crate::dim::Vector;
use crate::kernel::weight;
use crate::linalg::CsrMatrix;
use rayon::prelude::*;

/// The number-density fraction `f(d)` of a particle at depth `d` below the
/// flat surface of a continuum half-space, tabulated on `[0, re]`.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfSpaceProfile {
    /// `f` at `d = k · step`, `k = 0 ..= SAMPLES`; increasing.
    table: Vec<f64>,
    step: f64,
}

const SAMPLES: usize = 256;

impl HalfSpaceProfile {
    /// The profile for spacing `l0` and radius `re` in `D` dimensions;
    /// `None` for a dimension other than 2 or 3.
    pub fn new<const D: usize>(l0: f64, re: f64) -> Option<Self> {
        if D != 2 && D != 3 {
            return None;
        }
        let step = re / SAMPLES as f64;
        // The particle's own cell: a ball of volume l0^D.
        let own = match D {
            2 => l0 / std::f64::consts::PI.sqrt(),
            _ => l0 * (3.0 / (4.0 * std::f64::consts::PI)).cbrt(),
        };
        let (all, mine) = (ball::<D>(re, re), ball::<D>(own, re));
        let table = (0..=SAMPLES)
            .map(|k| {
                let d = k as f64 * step;
                let below = all - cap::<D>(d, re, re) - (mine - cap::<D>(d, own, re));
                below / (all - mine)
            })
            .collect();
        Some(HalfSpaceProfile { table, step })
    }

    /// `f(d)`, linear between samples; 1/2 at or above the surface side,
    /// 1 from `re` down.
    pub fn fraction(&self, d: f64) -> f64 {
        let x = (d / self.step).clamp(0.0, SAMPLES as f64);
        let k = (x.floor() as usize).min(SAMPLES - 1);
        let t = x - k as f64;
        self.table[k] * (1.0 - t) + self.table[k + 1] * t
    }

    /// The depth whose fraction is `ratio` (`n*/n0`): 0 at or below 1/2,
    /// `re` at or above 1.
    pub fn depth(&self, ratio: f64) -> f64 {
        if ratio <= self.table[0] {
            return 0.0;
        }
        // First sample at or above the ratio (the table increases).
        let k = self.table.partition_point(|&f| f < ratio);
        if k > SAMPLES {
            return SAMPLES as f64 * self.step;
        }
        let (lo, hi) = (self.table[k - 1], self.table[k]);
        let t = if hi > lo {
            (ratio - lo) / (hi - lo)
        } else {
            0.0
        };
        ((k - 1) as f64 + t) * self.step
    }
}

/// The kernel `w = re/r − 1` integrated over the ball of radius `r ≤ re`.
fn ball<const D: usize>(r: f64, re: f64) -> f64 {
    use std::f64::consts::PI;
    match D {
        2 => 2.0 * PI * (re * r - 0.5 * r * r),
        _ => 4.0 * PI * (0.5 * re * r * r - r * r * r / 3.0),
    }
}

/// The kernel integrated over the plane (line in 2D) at height `y` inside
/// the ball of radius `r ≤ re`: in 2D `2 [re ln((r + X)/|y|) − X]`,
/// `X = √(r² − y²)` (logarithmically singular at `y = 0`); in 3D
/// `2π [re (r − |y|) − (r² − y²)/2]`.
fn slice<const D: usize>(y: f64, r: f64, re: f64) -> f64 {
    let y = y.abs();
    if y >= r {
        return 0.0;
    }
    let x = (r * r - y * y).sqrt();
    match D {
        2 => 2.0 * (re * ((r + x) / y).ln() - x),
        _ => 2.0 * std::f64::consts::PI * (re * (r - y) - 0.5 * x * x),
    }
}

/// The kernel over the cap `y > d` of the ball of radius `r`, by Simpson's
/// rule after `y = d + (r − d) s²`, which removes the 2D singularity at
/// `d = 0` and clusters nodes where the slices change fastest. The cap at
/// `d = 0` is half the ball by symmetry (exact).
fn cap<const D: usize>(d: f64, r: f64, re: f64) -> f64 {
    if d >= r {
        return 0.0;
    }
    if d <= 0.0 {
        return 0.5 * ball::<D>(r, re);
    }
    let n = 400; // even
    let h = 1.0 / n as f64;
    let mut sum = 0.0;
    for k in 1..=n {
        let s = k as f64 * h;
        let v = slice::<D>(d + (r - d) * s * s, r, re) * 2.0 * (r - d) * s;
        let c = if k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += c * v;
    }
    sum * h / 3.0
}

/// The scan test's cone (step 4 of the module doc), absolute units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    pub radius: f64,
    /// Only neighbours at least this far out along the normal count [m]:
    /// where a surface crosses the lattice, the top layer's particles sit
    /// at any depth within one spacing, so a neighbour less than a spacing
    /// out is the same layer, not water beyond the particle.
    pub reach: f64,
    /// Cosine of the cone's half-angle.
    pub cos_half_angle: f64,
}

/// The surface condition's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfacePressure {
    /// `f(d)` at the number-density radius.
    pub profile: HalfSpaceProfile,
    /// Cap on the distance to the surface [m].
    pub max_depth: f64,
    /// A fixed distance to the surface [m] for every flagged particle, in
    /// place of the density deficit's (module doc, "Fixed depth").
    pub fixed_depth: Option<f64>,
    pub scan: Option<Scan>,
    /// Average the distance over the surface neighbours
    /// ([`averaged_depth`]).
    pub average: bool,
}

/// What the surface condition found for one flagged particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision<const D: usize> {
    /// Free surface: outward normal (`None` on a symmetric neighbourhood,
    /// which gets `P = 0`) and the distance to the surface from its own
    /// density.
    Surface(Option<Vector<D>>, f64),
    /// Covered by the scan test: not free surface after all.
    Covered,
}

/// `n̂_i = −M_i/|M_i|` (module doc, step 2), or `None` on a symmetric
/// neighbourhood.
pub fn outward_normal<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
) -> Option<Vector<D>> {
    let mut m = Vector::<D>::zeros();
    nb.visit(i, re, |q| m += q.rel * weight(q.r2.sqrt(), re));
    let len = m.norm();
    // Against the scale of one neighbour at one spacing of a lattice with
    // re = 3 l0 (w ≈ 2): below 1e-9 of it the direction is round-off.
    (len > 1e-9 * re).then(|| -m / len)
}

/// Whether a neighbour (real or mirror) lies in the scan cone of `i`.
pub fn covered<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    normal: &Vector<D>,
    scan: &Scan,
) -> bool {
    let mut hit = false;
    nb.visit(i, scan.radius, |q| {
        // r·n ≥ cos θ |r|, squared (both sides non-negative).
        let along = q.rel.dot(normal);
        if along >= scan.reach && along * along >= scan.cos_half_angle.powi(2) * q.r2 {
            hit = true;
        }
    });
    hit
}

impl SurfacePressure {
    /// Steps 1, 2 and 4 of the module doc for a particle the density test
    /// flagged: `n_ratio = n*_i/n0` at radius `re`.
    pub fn decide<const D: usize>(
        &self,
        nb: &Neighborhood<D>,
        i: usize,
        re: f64,
        n_ratio: f64,
    ) -> Decision<D> {
        let Some(normal) = outward_normal(nb, i, re) else {
            return Decision::Surface(None, 0.0);
        };
        if let Some(scan) = &self.scan {
            if covered(nb, i, &normal, scan) {
                return Decision::Covered;
            }
        }
        let depth = match self.fixed_depth {
            Some(d) => d,
            None => self.profile.depth(n_ratio),
        };
        Decision::Surface(Some(normal), depth)
    }

    /// The Dirichlet pressure (step 3) of a surface particle at distance
    /// `depth` from the surface along `normal`, `rho_g` = ρ g.
    pub fn pressure<const D: usize>(
        &self,
        normal: &Vector<D>,
        depth: f64,
        rho_g: &Vector<D>,
    ) -> f64 {
        let depth = match self.fixed_depth {
            Some(d) => d,
            None => depth.clamp(0.0, self.max_depth),
        };
        (-rho_g.dot(normal)).max(0.0) * depth
    }
}

/// The distance from `x_i` to the surface along `normal_i`, averaged over
/// the surface points `x_j + d_j n̂_j` of the surface particles `j` within
/// `re` (real neighbours and `i` itself; `points[j]` is `None` off the
/// surface). One particle's density deficit places the surface only to
/// within the gap between its neighbours' heights (≈ 0.25 l0 where a
/// surface crosses the lattice at 20°, unit tests): the step error of
/// each particle depends on its offset against the lattice, so it
/// averages out along the surface.
pub fn averaged_depth<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    normal_i: &Vector<D>,
    points: &[Option<Vector<D>>],
) -> f64 {
    let xi = nb.pos[i];
    let (mut sum, mut count) = (0.0, 0usize);
    let mut add = |j: usize| {
        if let Some(s) = points[j] {
            sum += (s - xi).dot(normal_i);
            count += 1;
        }
    };
    add(i);
    nb.grid.for_each_within(&xi, re, |j, _, _| {
        if j != i {
            add(j)
        }
    });
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// The Dirichlet pressure of a flagged particle the scan found covered:
/// the hydrostatic continuation `P_j + ρ g·(x_i − x_j)` of its unflagged
/// real neighbours' pressures at the start of the step, weighted by the
/// kernel (0 without such neighbours, and at least 0).
pub fn covered_pressure<const D: usize>(
    nb: &Neighborhood<D>,
    i: usize,
    re: f64,
    previous: &[f64],
    surface: &[bool],
    rho_g: &Vector<D>,
) -> f64 {
    let (mut sum, mut weights) = (0.0, 0.0);
    nb.grid.for_each_within(&nb.pos[i], re, |j, rel, r2| {
        if j != i && !surface[j] {
            // rel = x_j − x_i.
            let w = weight(r2.sqrt(), re);
            sum += w * (previous[j] - rho_g.dot(&rel));
            weights += w;
        }
    });
    if weights > 0.0 {
        (sum / weights).max(0.0)
    } else {
        0.0
    }
}

/// Moves the known surface pressures to the right-hand side, before
/// `ppe::apply_surface` drops the surface columns: `b_i −= Σ_j a_ij P_j`
/// over surface `j` for the other rows, and `b_i = P_i` for surface rows.
/// `values` is zero off the surface.
pub fn fold_dirichlet(a: &CsrMatrix, surface: &[bool], values: &[f64], b: &mut [f64]) {
    // Entries past the matrix's rows (ghosts on a rank of several) are
    // dropped by the solve.
    let rows = a.n_rows.min(b.len());
    b[..rows].par_iter_mut().enumerate().for_each(|(i, bi)| {
        if surface[i] {
            *bi = values[i];
        } else {
            *bi -= a.row_dot(i, values);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mps::neighborhood::FreeParticles;

    #[test]
    fn profile_ends_and_inverse() {
        for (p, re) in [
            (HalfSpaceProfile::new::<2>(1.0, 3.1), 3.1),
            (HalfSpaceProfile::new::<3>(1.0, 3.1), 3.1),
        ] {
            let p = p.expect("2D and 3D have a profile");
            assert_eq!(p.fraction(0.0), 0.5);
            assert!((p.fraction(re) - 1.0).abs() < 1e-12);
            // The 2D quadrature near the singular line approaches 1/2.
            assert!((p.fraction(1e-3) - 0.5).abs() < 2e-3);
            for d in [0.3, 0.5, 1.0, 1.5, 2.5] {
                assert!((p.depth(p.fraction(d)) - d).abs() < 1e-9);
            }
            assert_eq!(p.depth(0.3), 0.0);
            assert_eq!(p.depth(1.2), re);
        }
        assert!(HalfSpaceProfile::new::<1>(1.0, 3.1).is_none());
    }

    /// The quadrature against a fine midpoint sum of the kernel over the
    /// support below the plane, the own cell left out (independent of the
    /// slices' closed forms), in 2D and 3D.
    #[test]
    fn profile_matches_brute_force_integral() {
        let re = 3.1;
        let p2 = HalfSpaceProfile::new::<2>(1.0, re).expect("2D");
        let p3 = HalfSpaceProfile::new::<3>(1.0, re).expect("3D");
        let own2 = 1.0 / std::f64::consts::PI.sqrt();
        let own3 = (3.0 / (4.0 * std::f64::consts::PI)).cbrt();
        for d in [0.3, 0.5, 1.5] {
            // Cells along the last axis have a face on the plane `y = d`,
            // so no cell straddles it.
            let n = 1200;
            let h = 2.0 * re / n as f64;
            let at = |a: usize| -re + (a as f64 + 0.5) * h;
            let height = |b: usize| d + (b as f64 - n as f64 + 0.5) * h;
            let (mut below, mut all) = (0.0, 0.0);
            for a in 0..n {
                for b in 0..2 * n {
                    let r = (at(a).powi(2) + height(b).powi(2)).sqrt();
                    if r > own2 {
                        let w = weight(r, re);
                        all += w;
                        below += if b < n { w } else { 0.0 };
                    }
                }
            }
            let brute = below / all;
            assert!(
                (p2.fraction(d) - brute).abs() < 2e-3,
                "2D d = {d}: {} against {brute}",
                p2.fraction(d)
            );
            let n = 160;
            let h = 2.0 * re / n as f64;
            let at = |a: usize| -re + (a as f64 + 0.5) * h;
            let height = |b: usize| d + (b as f64 - n as f64 + 0.5) * h;
            let (mut below, mut all) = (0.0, 0.0);
            for a in 0..n {
                for b in 0..n {
                    for c in 0..2 * n {
                        let r = (at(a).powi(2) + at(b).powi(2) + height(c).powi(2)).sqrt();
                        if r > own3 {
                            let w = weight(r, re);
                            all += w;
                            below += if c < n { w } else { 0.0 };
                        }
                    }
                }
            }
            let brute = below / all;
            assert!(
                (p3.fraction(d) - brute).abs() < 3e-3,
                "3D d = {d}: {} against {brute}",
                p3.fraction(d)
            );
        }
    }

    /// A 2D lattice of spacing 1 turned by `angle`, cut by the plane
    /// `y < h`, and its neighbourhoods (no walls).
    fn half_space(angle: f64, h: f64) -> FreeParticles<2> {
        let (s, c) = angle.to_radians().sin_cos();
        let mut pos = Vec::new();
        for a in -40..=40 {
            for b in -40..=40 {
                let (u, v) = (a as f64 + 0.25, b as f64 + 0.5);
                let x = Vector::<2>::new(c * u - s * v, s * u + c * v);
                if x[1] < h && x[1] > -25.0 && x[0].abs() < 25.0 {
                    pos.push(x);
                }
            }
        }
        free_particles(pos)
    }

    fn free_particles(pos: Vec<Vector<2>>) -> FreeParticles<2> {
        FreeParticles::new(
            pos,
            Vector::<2>::new(-30.0, -30.0),
            Vector::<2>::new(30.0, 30.0),
            1.6,
        )
    }

    /// On a lattice, the particles whose centres lie below the cut `y = h`
    /// fill the region below `h` on average (each stands for one cell), so
    /// `h − y_i` is the exact distance to the surface. The aligned lattice
    /// has its top row at `h − 1/2`; turned by 20°, the top layer sits at
    /// every depth in `(0, 1)`. A particle's density only changes when the
    /// cut passes one of its neighbours, so from its own density the depth
    /// is known only to within the gap between its neighbours' heights
    /// (0.25 l0 in the turned lattice at re = 3.1 l0, e.g. none between
    /// 0.68 and 0.94 l0 above a particle); averaging over the surface
    /// neighbours' points (`averaged_depth`) samples other offsets.
    /// Measured: aligned 0.010 l0 per particle, 0.003 averaged; turned
    /// 0.26 l0 per particle, 0.16 averaged. Bounds: 0.02 aligned (the
    /// continuum profile against the lattice sum), 0.3 per particle turned
    /// (the neighbour-height gap), and 0.2 averaged (the average must do
    /// better than one particle's gap). The normal must be the
    /// surface's within 10° (the staircase tilts it locally).
    #[test]
    fn depth_and_normal_of_a_flat_surface() {
        let re = 3.1;
        let sp = SurfacePressure {
            profile: HalfSpaceProfile::new::<2>(1.0, re).expect("2D"),
            max_depth: re,
            fixed_depth: None,
            scan: None,
            average: true,
        };
        let lattice = KernelN0::n0(re);
        for (angle, h, own_tol, avg_tol) in [(0.0, 0.0, 0.02, 0.02), (20.0, 0.3, 0.3, 0.2)] {
            let free = half_space(angle, h);
            let (pos, nb) = (&free.pos, free.neighborhood());
            let up = Vector::<2>::new(0.0, 1.0);
            let mut normals = vec![None; pos.len()];
            let mut points = vec![None; pos.len()];
            for (i, x) in pos.iter().enumerate() {
                let n = {
                    let mut n = 0.0;
                    nb.visit(i, re, |q| n += weight(q.r2.sqrt(), re));
                    n
                };
                // The layer the density test would flag (β = 0.97).
                if n / lattice < 0.97 {
                    if let Decision::Surface(Some(m), d) = sp.decide(&nb, i, re, n / lattice) {
                        normals[i] = Some(m);
                        points[i] = Some(x + m * d);
                    }
                }
            }
            let (mut own, mut avg, mut top_layer): (f64, f64, usize) = (0.0, 0.0, 0);
            for (i, x) in pos.iter().enumerate() {
                let depth = h - x[1];
                if x[0].abs() > 15.0 || depth > 1.0 {
                    continue;
                }
                top_layer += 1;
                let (Some(normal), Some(s)) = (normals[i], points[i]) else {
                    panic!("angle {angle}: top-layer particle at {x:?} has no surface point");
                };
                assert!(
                    normal.dot(&up) > 10f64.to_radians().cos(),
                    "angle {angle}: normal {normal:?} at depth {depth}"
                );
                own = own.max(((s - x).dot(&normal) - depth).abs());
                let d = averaged_depth(&nb, i, re, &normal, &points);
                avg = avg.max((d - depth).abs());
                // P = ρ g d with ρ g = 1, along the normal.
                let p = sp.pressure(&normal, d, &Vector::<2>::new(0.0, -1.0));
                assert!((p - d * normal[1]).abs() < 1e-12);
            }
            println!("angle {angle}: depth error {own:.4} l0 per particle, {avg:.4} l0 averaged");
            assert!(top_layer > 20);
            assert!(
                own < own_tol,
                "angle {angle}: depth error {own} l0 per particle"
            );
            assert!(
                avg < avg_tol,
                "angle {angle}: depth error {avg} l0 averaged"
            );
        }
    }

    /// n0 of the 2D unit lattice at radius `re`.
    struct KernelN0;
    impl KernelN0 {
        fn n0(re: f64) -> f64 {
            crate::kernel::KernelConstants::from_lattice::<2>(1.0, re).n0
        }
    }

    /// The scan test: the aligned top row is uncovered, the row under it
    /// and a particle beside a one-particle hole deep in the water are
    /// covered (the hole lowers its density, but there is water beyond).
    #[test]
    fn scan_tells_a_hole_from_a_surface() {
        let re = 3.1;
        let mut pos = half_space(0.0, 0.0).pos;
        let hole = Vector::<2>::new(0.25, -10.5);
        pos.retain(|x| (x - hole).norm() > 1e-6);
        let free = free_particles(pos);
        let (pos, nb) = (&free.pos, free.neighborhood());
        let scan = Scan {
            radius: re,
            reach: 1.0,
            cos_half_angle: std::f64::consts::FRAC_1_SQRT_2,
        };
        let find = |p: Vector<2>| {
            pos.iter()
                .position(|x| (x - p).norm() < 1e-6)
                .expect("lattice point")
        };
        let is_covered = |p: Vector<2>| {
            let i = find(p);
            let normal = outward_normal(&nb, i, re).expect("one-sided");
            covered(&nb, i, &normal, &scan)
        };
        assert!(!is_covered(Vector::<2>::new(0.25, -0.5)));
        assert!(is_covered(Vector::<2>::new(0.25, -1.5)));
        // Beside the hole: the normal points into the hole, and the water
        // beyond it is in the cone.
        let i = find(Vector::<2>::new(1.25, -10.5));
        let normal = outward_normal(&nb, i, re).expect("one-sided");
        assert!(normal[0] < -0.99, "normal {normal:?} points into the hole");
        assert!(covered(&nb, i, &normal, &scan));
    }

    #[test]
    fn fold_moves_known_pressures_to_the_right_hand_side() {
        // Rows: 0 is surface with P = 2; 1 couples to 0 with −1.
        let a = CsrMatrix::from_triplets(2, 2, &[(0, 0, 1.0), (1, 0, -1.0), (1, 1, 3.0)])
            .expect("matrix");
        let mut b = vec![0.0, 5.0];
        fold_dirichlet(&a, &[true, false], &[2.0, 0.0], &mut b);
        assert_eq!(b, vec![2.0, 7.0]);
    }
}
