//! Case fluid blocks → particle positions and velocities: plain boxes
//! (`min`/`max`), or the inside of a named closed wall (`inside`), either
//! one clipped below a free-surface `level`.

use super::schema::BlockSpec;
use super::setup::{field_err, not_too_many, vector};
use super::walls::Walls;
use crate::dim::{Dim, Dimension, Vector};
use crate::geometry::fill::{fill_block, fill_region};
use crate::geometry::Region;
use anyhow::Result;

/// The particles of all blocks.
pub struct Fluid<const D: usize> {
    pub positions: Vec<Vector<D>>,
    pub velocities: Vec<Vector<D>>,
    /// Lowest and highest extent of the fluid along the last axis.
    pub bottom: f64,
    pub top: f64,
}

/// The wall a block's `inside` names, and its region.
fn named_region<'a, const D: usize>(
    walls: &'a Walls<D>,
    name: &str,
    path: &str,
) -> Result<&'a Region<D>> {
    let matches: Vec<usize> = (0..walls.names.len())
        .filter(|&w| walls.names[w] == name)
        .collect();
    let w = match matches.as_slice() {
        [w] => *w,
        [] => {
            return field_err(
                path,
                format!(
                    "no wall is named `{name}`; the walls are: {}",
                    walls
                        .names
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        }
        many => {
            return field_err(
                path,
                format!(
                    "`{name}` names {} walls: give them distinct names",
                    many.len()
                ),
            )
        }
    };
    match &walls.regions[w] {
        None => field_err(
            path,
            format!("wall `{name}` is open (an open polyline, an arc or an open mesh) and has no inside to fill; name a closed wall"),
        ),
        Some(r) if !r.inside() => field_err(
            path,
            format!("wall `{name}` is an obstacle (fluid: Outside): fill the tank around it, not its inside"),
        ),
        Some(r) => Ok(r),
    }
}

/// A block's particles, their velocities (the block's `velocity` plus a
/// standing wave's), and the fluid's bottom and top.
struct Block<const D: usize> {
    points: Vec<Vector<D>>,
    velocities: Vec<Vector<D>>,
    bottom: f64,
    top: f64,
}

fn one_block<const D: usize>(
    block: &BlockSpec,
    path: &str,
    l0: f64,
    walls: &Walls<D>,
    g: f64,
) -> Result<Block<D>>
where
    Dim<D>: Dimension,
{
    let corner = |v: &Option<Vec<f64>>, field: &str| -> Result<Option<Vector<D>>> {
        v.as_ref()
            .map(|v| vector::<D>(v, &format!("{path}.{field}")))
            .transpose()
    };
    let (min, max) = (corner(&block.min, "min")?, corner(&block.max, "max")?);
    let region = match &block.inside {
        Some(name) => Some(named_region(walls, name, &format!("{path}.inside"))?),
        None => None,
    };
    let (lo, mut hi) = match (region, min, max) {
        (None, Some(lo), Some(hi)) => (lo, hi),
        (None, _, _) => {
            return field_err(
                path,
                "give min and max (a box of fluid), or inside: \"wall name\" (the inside of a closed wall)",
            )
        }
        (Some(r), lo, hi) => {
            let (rlo, rhi) = r.bounds();
            (lo.unwrap_or(rlo), hi.unwrap_or(rhi))
        }
    };
    if let Some(level) = block.level {
        if !level.is_finite() {
            return field_err(format!("{path}.level"), "is not a finite number");
        }
        hi[D - 1] = hi[D - 1].min(level);
        if hi[D - 1] <= lo[D - 1] {
            return field_err(
                format!("{path}.level"),
                format!(
                    "{level} is at or below the bottom of the block ({}): no fluid",
                    lo[D - 1]
                ),
            );
        }
    }
    let count: f64 = (0..D)
        .map(|k| ((hi[k] - lo[k]) / l0 + 1e-9).floor().max(0.0))
        .product();
    not_too_many(count, "fluid particles", path)?;
    let obstacles: Vec<&Region<D>> = walls
        .regions
        .iter()
        .flatten()
        .filter(|r| !r.inside())
        .collect();
    let mut pts = match region {
        // The lattice starts at the box's corner: for a circle without
        // `min`, its bounding box, so the lattice is symmetric about the centre.
        Some(r) => fill_region(
            &lo,
            &hi,
            l0,
            r,
            &obstacles,
            &walls.markers,
            block.wall_layer,
        ),
        None => fill_block(&lo, &hi, l0),
    };
    let uniform = match &block.velocity {
        Some(v) => vector::<D>(v, &format!("{path}.velocity"))?,
        None => Vector::<D>::zeros(),
    };
    let velocities = match &block.surface {
        Some(surface) => {
            let height = hi[D - 1] - lo[D - 1];
            let wave = super::setup::surface_wave(surface, height, &format!("{path}.surface"))?;
            let wave_velocity = wave.start(&mut pts, lo[D - 1], height, g);
            wave_velocity.into_iter().map(|v| v + uniform).collect()
        }
        None => vec![uniform; pts.len()],
    };
    if pts.is_empty() {
        return field_err(
            path,
            format!("produces no particles: each side must be at least one spacing ({l0} m) long, and the fill must reach half a spacing away from the walls"),
        );
    }
    for p in &pts {
        // A particle nearly on a plate would meet its own mirror image at
        // almost zero distance (a singular weight).
        if let Some((_, _, w)) = walls
            .plates
            .iter()
            .find(|(c, e, _)| crate::geometry::plate::distance_to_plate(p, c, e) < 0.25 * l0)
        {
            return field_err(
                path,
                format!(
                    "has a particle at {:?} closer than l0/4 to plate `{}`: put the plate on a lattice line (lo + k·l0) between particle rows",
                    p.as_slice(),
                    walls.names[*w]
                ),
            );
        }
    }
    if region.is_none() {
        check_box_block(&pts, path, walls)?;
        return Ok(Block {
            points: pts,
            velocities,
            bottom: lo[D - 1],
            top: hi[D - 1],
        });
    }
    // A region's fluid extends half a spacing beyond its outer particles.
    let (bottom, top) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(b, t), p| {
            (b.min(p[D - 1] - 0.5 * l0), t.max(p[D - 1] + 0.5 * l0))
        });
    Ok(Block {
        points: pts,
        velocities,
        bottom,
        top,
    })
}

/// A box block must stay out of obstacles and, when there are tanks, inside one.
fn check_box_block<const D: usize>(pts: &[Vector<D>], path: &str, walls: &Walls<D>) -> Result<()> {
    let has_container = walls.regions.iter().flatten().any(|r| r.inside());
    for p in pts {
        if let Some(bad) = walls
            .regions
            .iter()
            .position(|r| r.as_ref().is_some_and(|r| !r.inside() && r.contains(p)))
        {
            return field_err(
                path,
                format!(
                    "has a particle at {:?} inside obstacle `{}`: fluid must stay outside obstacles",
                    p.as_slice(),
                    walls.names[bad]
                ),
            );
        }
        if has_container
            && !walls
                .regions
                .iter()
                .flatten()
                .any(|r| r.inside() && r.contains(p))
        {
            return field_err(
                path,
                format!(
                    "has a particle at {:?} outside every wall: move the block inside the tank",
                    p.as_slice()
                ),
            );
        }
    }
    Ok(())
}

/// Fills every block of the case; `g` is the magnitude of gravity (a
/// standing-wave surface's frequency).
pub fn fill_blocks<const D: usize>(
    blocks: &[BlockSpec],
    l0: f64,
    walls: &Walls<D>,
    g: f64,
) -> Result<Fluid<D>>
where
    Dim<D>: Dimension,
{
    let mut fluid = Fluid {
        positions: Vec::new(),
        velocities: Vec::new(),
        bottom: f64::INFINITY,
        top: f64::NEG_INFINITY,
    };
    for (b, block) in blocks.iter().enumerate() {
        let path = format!("fluid_blocks.{b}");
        let block = one_block(block, &path, l0, walls, g)?;
        fluid.bottom = fluid.bottom.min(block.bottom);
        fluid.top = fluid.top.max(block.top);
        fluid.velocities.extend(block.velocities);
        fluid.positions.extend(block.points);
    }
    Ok(fluid)
}
