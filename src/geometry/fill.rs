//! Fluid fill: particles on the lattice of spacing `l0` aligned with the
//! block's lower corner, at cell centres `lo + (i + ½) l0`, so a block that
//! touches a wall puts its first row half a spacing from the wall, as the
//! mirror method assumes.
//!
//! A fill of a wall's inside (`fill_region`) keeps the lattice points of the
//! box that lie inside the region and no closer than half a spacing to the
//! wall, measured along the normal of the nearest marker (the distance the
//! mirror planes see): the same clearance the box fill gives a flat wall.
//!
//! Where the wall does not follow the lattice (a circle, a turned polygon)
//! that leaves a gap: the lattice point next to the wall sits anywhere
//! from `l0/2` to `3 l0/2` from it, and its mirror image twice that, so
//! along a circle of R = 20 l0 nearly the whole wall row starts with
//! `n < 0.85 n0` and is flagged free surface deep in the water (124 of 782
//! particles more than 3 l0 below the top). The water then collapses into
//! the gaps in the first 0.1 s (0.3 sqrt(gH)). With `wall_layer` (a fluid
//! block option, off by default) the fill conforms to the wall instead:
//!
//! 1. a **wall layer**: one particle at `l0/2` along the normal of each
//!    one-sided marker, except where a kept lattice point lies within
//!    [`covered`] of it (the lattice already fills the wall there: an
//!    aligned wall's lattice row is exactly the layer, so nothing is
//!    added) or a layer particle within `LAYER_GAP` (markers may be finer
//!    than `l0`), and none above the lattice's top row. The lattice is
//!    aligned with the region's lower corner, so its top row sits up to a
//!    spacing below `level − l0/2`; in the square tank turned by 20° it is
//!    1.13 l0 below the level, and a layer filled up to `level − l0/2`
//!    stood up to 0.48 l0 above the row at both walls, a step in the
//!    surface at each contact line: the still water churned at 0.15
//!    sqrt(gH) over 1–2 s with the still-water options, 0.049 with the
//!    layer stopped at the row (`papers/near_wall_flow/`, "The layer's
//!    top");
//! 2. the lattice points (filtered as above) that are at least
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
//! Measured in the circle (`tests/fill_conforming.rs`): no gap larger than
//! 0.51 l0 along the wall (1.03 l0 plain), no pair closer than 0.69 l0,
//! and at the first step no particle deeper than 3 l0 flagged (124
//! plain). The relaxed band is over-packed: patches of `n > 1.05 n0`, 328
//! particles in a disc of R = 10 l0 that holds π R²/l0² = 314, ≈ 10 % too
//! many in a sphere; that is why the option is off by default
//! (`papers/near_wall_flow/`). A horizontal cylinder 4 spacings long (the
//! circle extruded, flat end caps) holds 0.989 of the circle's particles
//! per column: its curved wall's layer is a little thinner than the
//! circle's (192 layer particles against 4 × 59), the caps add nothing.

use crate::boundary::{frame_at, Sides, WallMarkers};
use crate::dim::Vector;
use crate::geometry::Region;
use crate::neighbors::CellGrid;
use rayon::prelude::*;

/// Lattice points of spacing `l0` filling `[lo, hi]` (cell centres).
pub fn fill_block<const D: usize>(lo: &Vector<D>, hi: &Vector<D>, l0: f64) -> Vec<Vector<D>> {
    let mut counts = [0usize; D];
    for k in 0..D {
        // Tolerate round-off: a 0.3 m block at 0.01 m holds exactly 30 rows.
        counts[k] = ((hi[k] - lo[k]) / l0 + 1e-9).floor().max(0.0) as usize;
    }
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    for index in 0..total {
        let mut rest = index;
        let mut p = *lo;
        for k in 0..D {
            p[k] += ((rest % counts[k]) as f64 + 0.5) * l0;
            rest /= counts[k];
        }
        out.push(p);
    }
    out
}

/// Signed distance from the nearest marker's plane, or `None` when no
/// marker is within `reach`.
fn wall_clearance<const D: usize>(
    p: &Vector<D>,
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
    reach: f64,
) -> Option<f64> {
    let mut best: Option<(f64, usize)> = None;
    grid.for_each_within(p, reach, |m, _, d2| {
        if best.is_none_or(|(b, bm)| d2 < b || (d2 == b && m < bm)) {
            best = Some((d2, m));
        }
    });
    best.map(|(_, m)| (p - markers.position[m]).dot(&markers.normal[m]))
}

/// A layer particle is not placed where a lattice point lies closer than
/// this [l0] to it: the lattice already fills the wall there. Against a
/// wall aligned with the lattice (its normal along an axis) it is the
/// covering radius of the lattice's wall row, half the diagonal of a cell
/// of the row (0.5 along a 2D row, 0.71 on a 3D plane): every point of the
/// row's plane lies that close to one of its lattice points, wherever the
/// wall's markers happen to be (a disc's or an STL face's markers do not
/// follow the lattice), so nothing is added there. With 0.5 a flat end cap
/// of a 3D cylinder got a second, interleaved layer (865 particles on the
/// two caps of a 4-spacing slab: 4188 particles where 3328 fill it,
/// `tests/fill_conforming.rs`). Against any other wall it is 0.5, the
/// value the 2D circle and turned square were measured with; on a curved
/// 3D wall the lattice points near it form no regular row, and 0.71 there
/// left gaps (a horizontal cylinder's layer half as dense as the circle's).
/// The factor keeps an exact tie covered.
fn covered<const D: usize>(normal: &Vector<D>) -> f64 {
    let aligned = normal.iter().any(|c| c.abs() > 1.0 - 1e-9);
    if aligned {
        0.5 * ((D - 1) as f64).sqrt() * (1.0 + 1e-9)
    } else {
        0.5
    }
}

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

/// Lattice points of `[lo, hi]` (aligned with `lo`) inside `region`, at
/// least `l0/2` from every wall (nearest-marker plane distance), and
/// outside every region of `obstacles`; with `wall_layer`, made to
/// conform to the walls (module doc).
pub fn fill_region<const D: usize>(
    lo: &Vector<D>,
    hi: &Vector<D>,
    l0: f64,
    region: &Region<D>,
    obstacles: &[&Region<D>],
    markers: &WallMarkers<D>,
    wall_layer: bool,
) -> Vec<Vector<D>> {
    let reach = 2.0 * l0;
    let mut grid = CellGrid::new(*lo, *hi, reach);
    grid.rebuild(&markers.position);
    // Round-off in the lattice and in curved marker positions must not drop
    // a row that the box fill would keep at exactly l0/2.
    let min_clearance = 0.5 * l0 * (1.0 - 1e-6);
    // Inside the block (lattice points are by construction; layer points
    // must also stay half a spacing below its top, as the lattice's top
    // row does), inside the region, outside obstacles, clear of the walls.
    let top = hi[D - 1] - min_clearance;
    let keep = |p: &Vector<D>| {
        (0..D).all(|k| p[k] >= lo[k] && p[k] <= hi[k])
            && p[D - 1] <= top
            && region.contains(p)
            && !obstacles.iter().any(|o| o.contains(p))
            && wall_clearance(p, markers, &grid, reach).is_none_or(|d| d >= min_clearance)
    };
    let lattice: Vec<Vector<D>> = fill_block(lo, hi, l0)
        .into_iter()
        .filter(|p| keep(p))
        .collect();
    if !wall_layer {
        return lattice;
    }
    // The layer stops at the lattice's top row: the block's top sits
    // anywhere up to a spacing above it (the lattice is aligned with the
    // region's lower corner, not with the level), and a layer climbing
    // above the row stands at the walls as a step of up to l0 in the
    // surface, whose contact lines pump (module doc).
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
    for m in 0..markers.len() {
        // Plates have water on both sides and are not a region's boundary.
        if !matches!(markers.sides_of(m), Sides::One) {
            continue;
        }
        let c = markers.position[m] + markers.normal[m] * (0.5 * l0);
        if keep_layer(&c)
            && !on_lattice.any_within(&c, covered(&markers.normal[m]) * l0)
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
    relax(
        &mut out,
        markers,
        &grid,
        l0,
        row_top + 0.5 * l0,
        &keep_layer,
    );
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
