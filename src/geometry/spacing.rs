//! Marker spacing of a wall part, for `mpsbem check`: the distance from
//! each marker to its nearest neighbour in the same part. A marker whose
//! nearest neighbour is farther than the hole distance (one particle
//! spacing) marks a gap fluid could see through.

use crate::boundary::WallMarkers;
use crate::dim::Vector;
use crate::neighbors::CellGrid;

/// Nearest-neighbour statistics of one wall part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartSpacing {
    pub markers: usize,
    /// Smallest and largest nearest-neighbour distance [m].
    pub min: f64,
    pub max: f64,
    /// Markers farther than the hole distance from every other marker.
    pub holes: usize,
    /// The marker with the largest gap, and its position.
    pub worst: Option<(usize, f64)>,
}

/// Spacing statistics of part `part`; `hole` is the gap that counts as a hole.
pub fn part_spacing<const D: usize>(markers: &WallMarkers<D>, part: u16, hole: f64) -> PartSpacing {
    let index: Vec<usize> = (0..markers.len())
        .filter(|&m| markers.part[m] == part)
        .collect();
    let pos: Vec<Vector<D>> = index.iter().map(|&m| markers.position[m]).collect();
    let mut out = PartSpacing {
        markers: pos.len(),
        min: f64::INFINITY,
        max: 0.0,
        holes: 0,
        worst: None,
    };
    if pos.len() < 2 {
        return out;
    }
    let mut lo = Vector::<D>::repeat(f64::INFINITY);
    let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
    for p in &pos {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let diag = (hi - lo).norm();
    let mut grid = CellGrid::new(lo, hi, hole.max(diag * 1e-3));
    grid.rebuild(&pos);
    for (i, p) in pos.iter().enumerate() {
        // Widen the search until a neighbour is found.
        let mut radius = hole;
        let nearest = loop {
            let mut best = f64::INFINITY;
            grid.for_each_within(p, radius, |j, _, d2| {
                if j != i {
                    best = best.min(d2);
                }
            });
            if best.is_finite() || radius > 2.0 * diag {
                break best.sqrt();
            }
            radius *= 2.0;
        };
        out.min = out.min.min(nearest);
        if nearest > out.max {
            out.max = nearest;
            out.worst = Some((index[i], nearest));
        }
        // Round-off margin: markers exactly one spacing apart (junction
        // markers on panels of the spacing's length) are not a hole.
        if nearest > hole * (1.0 + 1e-9) {
            out.holes += 1;
        }
    }
    out
}
