//! Fluid fill: particles on the lattice of spacing `l0` aligned with the
//! block's lower corner, at cell centres `lo + (i + ½) l0`, so a block that
//! touches a wall puts its first row half a spacing from the wall, as the
//! mirror method assumes.
//!
//! A fill of a wall's inside (`fill_region`) keeps the lattice points of the
//! box that lie inside the region and no closer than half a spacing to the
//! wall, measured along the normals of the solver's mirror planes there
//! (the distance they see): the same clearance the box fill gives a flat wall.
//! Where the wall does not follow the lattice that leaves gaps along it;
//! the `wall_layer` option closes them ([`super::wall_layer`]).

use super::wall_layer;
use crate::boundary::{frame_at, WallMarkers};
use crate::dim::Vector;
use crate::geometry::Region;
use crate::neighbors::CellGrid;

/// A block this close to a whole number of spacings holds that number
/// [spacings]: above single precision's relative 6e-8 on extents of up to
/// a few spacings, far below a spacing.
const COUNT_TOLERANCE: f64 = 1e-6;

/// The other walls of a corner are looked for within this fraction of the
/// search reach: a wall within l0/2 matters, and curved walls' farther
/// markers must not be taken for a second wall (`boundary::frame_at`).
const CORNER_REACH: f64 = 0.75;

/// Lattice points of spacing `l0` filling `[lo, hi]` (cell centres).
pub fn fill_block<const D: usize>(lo: &Vector<D>, hi: &Vector<D>, l0: f64) -> Vec<Vector<D>> {
    let mut counts = [0usize; D];
    for k in 0..D {
        // Tolerate round-off: a 0.3 m block at 0.01 m holds exactly 30 rows,
        // and a mesh's bounds are single precision (an STL's 0.04 m reads
        // 0.03999999910593, 3.99999991 spacings at 0.01 m), so a whole
        // lattice column of an STL tank was lost at 1e-9.
        counts[k] = ((hi[k] - lo[k]) / l0 + COUNT_TOLERANCE).floor().max(0.0) as usize;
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

/// Signed distance from the nearest of the solver's mirror planes at `p`
/// (the nearest marker's, and where walls meet at a corner the other
/// walls' too: `boundary::frame_at`), or `None` when no marker is within
/// `reach`. The nearest marker's plane alone is not enough at a corner:
/// a point closer than l0/2 to a side wall whose nearest marker lies on
/// the end cap it stands l0/2 from was kept (0.494 l0 from a cylinder's
/// curved wall, in the end columns only, which the circle drops).
pub(super) fn wall_clearance<const D: usize>(
    p: &Vector<D>,
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
    reach: f64,
) -> Option<f64> {
    let found = frame_at(p, p, markers, grid, reach, CORNER_REACH * reach)?;
    found.planes[..found.count as usize]
        .iter()
        .map(|plane| plane.distance(p))
        .reduce(f64::min)
}

/// Lattice points of `[lo, hi]` (aligned with `lo`) inside `region`, at
/// least `l0/2` from every wall (nearest-marker plane distance), and
/// outside every region of `obstacles`; with `wall_layer`, made to
/// conform to the walls ([`super::wall_layer`]).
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
    wall_layer::conform(lo, hi, l0, lattice, markers, &grid, &keep)
}
