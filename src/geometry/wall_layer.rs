//! The conforming fill (`wall_layer`, a fluid block option, off by
//! default): a fill of a wall's inside that follows the wall where the
//! wall does not follow the lattice.
//!
//! The plain fill ([`super::fill`]) keeps the lattice points at least
//! `l0/2` from the wall. Against a circle or a turned polygon the point
//! next to the wall then sits anywhere from `l0/2` to `3 l0/2` from it, and
//! its mirror image twice that, so along a circle of R = 20 l0 nearly the
//! whole wall row starts with `n < 0.85 n0` and is flagged free surface
//! deep in the water (124 of 782 particles more than 3 l0 below the top);
//! the water then collapses into the gaps in the first 0.1 s (0.3
//! sqrt(gH)). The conforming fill is:
//!
//! 1. a **wall layer** at `l0/2` from the wall, whose places come from the
//!    lattice. Every lattice point of the box whose nearest marker is
//!    one-sided (plates have water on both sides and bound no region) and
//!    that lies within `−l0/2 … l0` of a plane of the solver's frame there
//!    (the nearest marker's, and the other walls' of a corner), and no
//!    farther than `l0/2` beyond any of them, is moved along each such
//!    plane's normal to `l0/2` from it, and then out to `l0/2` from every
//!    plane of the frame where it lands. These places are taken in order,
//!    corners first (moved off two walls), then by how far they moved,
//!    and a particle is put at each unless a kept lattice point lies
//!    within `COVERED` of it (the lattice already fills the wall there: against an aligned
//!    wall every place is a lattice point or within a move of less than
//!    `l0/2` of one, so nothing is added), a placed one within
//!    `LAYER_GAP`, or it stands above the lattice's top row;
//! 2. the lattice points (filtered as the plain fill) that are at least
//!    `LATTICE_GAP` from every layer particle;
//! 3. a **relaxation** of the particles within `RELAX_BAND` of a wall (and
//!    more than `RELAX_TOP_FREEZE` below the fill's top, whose open side
//!    would make them drift up): each step moves a particle by
//!    `RELAX_STEP · Σ (1 − r/rc)² r̂` over its real neighbours and their
//!    mirror images within `rc = RELAX_RADIUS` (the solver's frames,
//!    corners included), then puts it back to `l0/2` from each of its
//!    planes if it came closer. On the square lattice and on an aligned
//!    wall row with its images the sum vanishes by symmetry, so an aligned
//!    fill does not move (`tests/fill_conforming.rs`); where the layer and
//!    the lattice meet it spreads the overlap into the gaps.
//!
//! **Why the layer's places come from the lattice.** A layer put at `l0/2`
//! in front of each marker had the markers' density, not the lattice's:
//! in the circle at marker spacing 0.8 and 0.9 l0 the still water churned
//! at 0.16 and 0.25 sqrt(gH) (0.015 at 0.5 and 1.0 l0), a horizontal
//! cylinder's curved wall got 192 layer particles where the circle's 4
//! columns have 4 × 59, and a sphere held 10 % more particles than its
//! volume. Projected from the lattice, the circle reads 0.014–0.019 at
//! every marker spacing, the cylinder holds exactly 4 times the circle's
//! particles, and the sphere 2.4 % more than its volume
//! (`papers/near_wall_flow/`, "The layer from the lattice").
//!
//! **Why corners first.** Ordered by move alone, the turned square's
//! lowest corner got its first layer particle 0.94 l0 along the wall; the
//! relaxation pulled it into the empty corner and left a hole of 1.44 l0
//! in the layer (a point l0/2 from the wall 0.65 l0 from every particle).
//!
//! **Why the layer stops at the lattice's top row.** The lattice is
//! aligned with the region's lower corner, so its top row sits up to a
//! spacing below `level − l0/2`; in the square tank turned by 20° it is
//! 1.13 l0 below the level, and a layer filled up to `level − l0/2` stood
//! up to 0.48 l0 above the row at both walls, a step in the surface at
//! each contact line: the still water churned at 0.15 sqrt(gH) over 1–2 s
//! with the still-water options, 0.049 with the layer stopped at the row
//! (`papers/near_wall_flow/`, "The layer's top").
//!
//! Measured (`tests/fill_conforming.rs`): against the circle and the
//! turned square no point `l0/2` from the wall farther than 0.6 l0 from a
//! particle (1.03 and 1.43 l0 plain), no pair closer than l0/2, no deep
//! particle flagged at the first step in the circle; a horizontal cylinder
//! holds the circle's particles per column and a sphere its volume.

use super::fill::{fill_block, wall_clearance};
use crate::boundary::{frame_at, Sides, WallMarkers};
use crate::dim::Vector;
use crate::neighbors::CellGrid;
use rayon::prelude::*;

/// A layer place is not used where a kept lattice point lies closer than
/// this [l0]: the lattice already fills the wall there. Every place is a
/// lattice point moved along the wall normal, so the lattice point it came
/// from covers it when it moved less than this (the point was kept and
/// already stands near `l0/2`).
const COVERED: f64 = 0.5;
/// Lattice points this far behind (−) or in front of their nearest wall
/// plane give the layer's places [l0]: a band 1.5 spacings wide holds at
/// least one lattice point on every line along a wall normal.
const BAND: (f64, f64) = (-0.5, 1.0);

/// Layer particles closer than this to one already placed are skipped [l0].
const LAYER_GAP: f64 = 0.9;
/// Lattice points closer than this to a layer particle are dropped [l0]:
/// the relaxation spreads the overlap (module doc).
const LATTICE_GAP: f64 = 0.5;
/// Relaxation: steps, step factor, pair radius, band near the walls and
/// frozen depth below the top [l0].
const RELAX_STEPS: usize = 300;
const RELAX_STEP: f64 = 0.05;
const RELAX_RADIUS: f64 = 1.5;
const RELAX_BAND: f64 = 3.0;
const RELAX_TOP_FREEZE: f64 = 1.5;

/// A move shorter than this [l0] does not count toward a corner.
const CORNER_MOVE: f64 = 0.01;

/// Two moves make a corner when their directions differ by more than
/// about 8° (a curved wall's normal turns less than that over the
/// few spacings between the two frames' markers).
const DISTINCT_MOVE_COS: f64 = 0.99;

/// A place for a layer particle: where, whether it sits in a corner, and
/// how far its lattice point moved to get there.
struct Place<const D: usize> {
    at: Vector<D>,
    corner: bool,
    moved: f64,
}

/// The layer's places from the lattice of `[lo, hi]`, in the order they
/// are taken (module doc, step 1).
fn places<const D: usize>(
    lo: &Vector<D>,
    hi: &Vector<D>,
    l0: f64,
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
) -> Vec<Place<D>> {
    let reach = 2.0 * l0;
    let half = 0.5 * l0;
    let mut out: Vec<Place<D>> = fill_block(lo, hi, l0)
        .into_par_iter()
        .filter_map(|p| {
            // Every plane of the solver's frame at the lattice point, not
            // only the nearest marker's: where two walls meet (a side and
            // an end cap), which marker is nearest depends on how each
            // wall was sampled, and a point projected onto one wall only
            // would not be on the other's layer.
            let found = frame_at(&p, &p, markers, grid, reach, 1.5 * l0)?;
            if !matches!(markers.sides_of(found.nearest), Sides::One) {
                return None;
            }
            let mut at = p;
            let mut moved = None;
            // A corner is where the point had to move off two walls. A
            // wall it already stood at l0/2 from (an end cap the lattice
            // is aligned with) does not make one: counted, it put every
            // place of a prism's end columns first and gave those columns
            // another layer than the middle ones.
            // At most D planes in each of the two frames.
            let mut moved_along = [Vector::<D>::zeros(); 6];
            let mut moves = 0;
            let mut note = |n: &Vector<D>, step: f64| {
                if step.abs() > CORNER_MOVE * l0 {
                    moved_along[moves] = *n;
                    moves += 1;
                }
            };
            for plane in &found.planes[..found.count as usize] {
                let d = plane.distance(&at);
                // Beyond any wall by more than the band: not a place (an
                // end cap's band must not admit points outside the sides).
                if d <= BAND.0 * l0 {
                    return None;
                }
                if d < BAND.1 * l0 {
                    at += plane.normal * (half - d);
                    note(&plane.normal, half - d);
                    moved = Some(moved.unwrap_or(0.0) + (d - half).abs());
                }
            }
            let moved = moved?;
            if let Some(found) = frame_at(&at, &at, markers, grid, reach, 1.5 * l0) {
                for plane in &found.planes[..found.count as usize] {
                    let e = plane.distance(&at);
                    if e < half {
                        at += plane.normal * (half - e);
                        note(&plane.normal, half - e);
                    }
                }
            }
            let moved_along = &moved_along[..moves];
            let corner = moved_along.iter().enumerate().any(|(k, a)| {
                moved_along[k + 1..]
                    .iter()
                    .any(|b| a.dot(b) < DISTINCT_MOVE_COS)
            });
            Some(Place { at, corner, moved })
        })
        .collect();
    // Stable: equal places keep the lattice's order, so fills repeat.
    out.sort_by(|a, b| b.corner.cmp(&a.corner).then(a.moved.total_cmp(&b.moved)));
    out
}

/// The conforming fill (module doc) from the plain fill's `lattice` of
/// `[lo, hi]`; `keep` is the plain fill's filter, `grid` holds the markers.
pub(super) fn conform<const D: usize>(
    lo: &Vector<D>,
    hi: &Vector<D>,
    l0: f64,
    lattice: Vec<Vector<D>>,
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
    keep: &impl Fn(&Vector<D>) -> bool,
) -> Vec<Vector<D>> {
    // The layer stops at the lattice's top row (module doc).
    let row_top = lattice
        .iter()
        .map(|p| p[D - 1])
        .reduce(f64::max)
        .unwrap_or(hi[D - 1] - 0.5 * l0);
    let keep_layer = |p: &Vector<D>| p[D - 1] <= row_top + 1e-6 * l0 && keep(p);
    let mut on_lattice = PointSet::new(l0);
    for p in &lattice {
        on_lattice.insert(*p);
    }
    let mut layer = PointSet::new(l0);
    for place in places(lo, hi, l0, markers, grid) {
        let c = place.at;
        if keep_layer(&c)
            && !on_lattice.any_within(&c, COVERED * l0)
            && !layer.any_within(&c, LAYER_GAP * l0)
        {
            layer.insert(c);
        }
    }
    let mut out = layer.points.clone();
    out.extend(
        lattice
            .into_iter()
            .filter(|p| !layer.any_within(p, LATTICE_GAP * l0)),
    );
    relax(&mut out, markers, grid, l0, row_top + 0.5 * l0, &keep_layer);
    out
}

/// The relaxation of step 3 (module doc). `keep` is the fill's filter: a
/// move that would leave the fill's region (or go above its top) is not
/// made.
fn relax<const D: usize>(
    pts: &mut [Vector<D>],
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
    l0: f64,
    top: f64,
    keep: &impl Fn(&Vector<D>) -> bool,
) {
    if pts.is_empty() {
        return;
    }
    let reach = 2.0 * l0;
    let rc = RELAX_RADIUS * l0;
    let min_clearance = 0.5 * l0;
    // The solver's mirror planes (corners included), so that what is
    // relaxed is what the solver will see.
    let frame = |x: &Vector<D>| frame_at(x, x, markers, grid, reach, 0.5 * rc + l0);
    let movable: Vec<bool> = pts
        .iter()
        .map(|p| {
            top - p[D - 1] > RELAX_TOP_FREEZE * l0
                && wall_clearance(p, markers, grid, reach).is_some_and(|d| d < RELAX_BAND * l0)
        })
        .collect();
    let lo = pts.iter().fold(pts[0], |a, p| a.inf(p)) - Vector::<D>::repeat(rc);
    let hi = pts.iter().fold(pts[0], |a, p| a.sup(p)) + Vector::<D>::repeat(rc);
    let mut neighbours = CellGrid::new(lo, hi, rc);
    for _ in 0..RELAX_STEPS {
        neighbours.rebuild(pts);
        let moves: Vec<Vector<D>> = (0..pts.len())
            .into_par_iter()
            .map(|i| {
                if !movable[i] {
                    return Vector::<D>::zeros();
                }
                let x = pts[i];
                let mut f = Vector::<D>::zeros();
                let mut push = |r: Vector<D>| {
                    let d = r.norm();
                    if d < rc && d > 1e-12 * l0 {
                        let s = 1.0 - d / rc;
                        f += r * (s * s / d);
                    }
                };
                neighbours.for_each_within(&x, rc, |j, rel, _| {
                    if j != i {
                        push(-rel);
                    }
                });
                // Images: y's image is within rc of x exactly when y is
                // within rc of x's preimage (reflections are isometries).
                if let Some(found) = frame(&x) {
                    let fr = found.frame();
                    for mask in 1..=fr.image_count() {
                        let pre = fr.preimage_point(mask, &x);
                        neighbours.for_each_within(&pre, rc, |_, rel, _| {
                            push(x - fr.image_point(mask, &(pre + rel)))
                        });
                    }
                }
                f * (RELAX_STEP * l0)
            })
            .collect();
        for ((p, d), _) in pts.iter_mut().zip(&moves).zip(&movable).filter(|(_, &m)| m) {
            let mut q = *p + d;
            if let Some(fr) = frame(&q) {
                for plane in &fr.planes[..fr.count as usize] {
                    let c = plane.distance(&q);
                    if c < min_clearance {
                        q += plane.normal * (min_clearance - c);
                    }
                }
            }
            if keep(&q) {
                *p = q;
            }
        }
    }
}

/// Points binned in cells of side `cell`, for "is any point closer than r"
/// queries (r ≤ cell) while the set grows.
struct PointSet<const D: usize> {
    cell: f64,
    points: Vec<Vector<D>>,
    bins: std::collections::HashMap<[i64; D], Vec<usize>>,
}

impl<const D: usize> PointSet<D> {
    fn new(cell: f64) -> Self {
        PointSet {
            cell,
            points: Vec::new(),
            bins: Default::default(),
        }
    }

    fn key(&self, p: &Vector<D>) -> [i64; D] {
        let mut k = [0i64; D];
        for (a, ka) in k.iter_mut().enumerate() {
            *ka = (p[a] / self.cell).floor() as i64;
        }
        k
    }

    fn insert(&mut self, p: Vector<D>) {
        let k = self.key(&p);
        self.bins.entry(k).or_default().push(self.points.len());
        self.points.push(p);
    }

    fn any_within(&self, p: &Vector<D>, r: f64) -> bool {
        let k = self.key(p);
        let r2 = r * r;
        (0..3usize.pow(D as u32)).any(|mut code| {
            let mut c = k;
            for ca in c.iter_mut() {
                *ca += (code % 3) as i64 - 1;
                code /= 3;
            }
            self.bins.get(&c).is_some_and(|idx| {
                idx.iter()
                    .any(|&j| (self.points[j] - p).norm_squared() < r2)
            })
        })
    }
}
