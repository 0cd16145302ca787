//! The neighbourhood of a fluid particle: real neighbours plus the mirror
//! images its wall frame induces. Every MPS operator is a sum over this set,
//! so it is walked in one place and the operators only say what to add.

use crate::boundary::{Frame, Frames};
use crate::dim::Vector;
use crate::neighbors::CellGrid;

/// One member of a particle's neighbourhood.
#[derive(Debug, Clone, Copy)]
pub struct Neighbor<const D: usize> {
    /// The real particle (for an image, the particle it mirrors; may be `i`).
    pub j: usize,
    /// Position of the neighbour (or image) relative to `i`.
    pub rel: Vector<D>,
    /// `|rel|²`.
    pub r2: f64,
    /// 0 for a real neighbour, else the subset of frame planes it is
    /// reflected across (see `Frame::image_point`).
    pub image: u8,
}

impl<const D: usize> Neighbor<D> {
    /// This member's velocity as `i` sees it: an image carries its
    /// particle's velocity reflected across the planes it is mirrored in
    /// (`frame` is `i`'s).
    #[inline(always)]
    pub fn velocity(&self, frame: Option<Frame<'_, D>>, velocity: &[Vector<D>]) -> Vector<D> {
        match (self.image, frame) {
            (0, _) | (_, None) => velocity[self.j],
            (mask, Some(f)) => f.image_velocity(mask as usize, &velocity[self.j]),
        }
    }
}

/// Everything needed to walk neighbourhoods at one set of positions.
#[derive(Clone, Copy)]
pub struct Neighborhood<'a, const D: usize> {
    pub grid: &'a CellGrid<D>,
    pub pos: &'a [Vector<D>],
    pub frames: &'a Frames<D>,
}

impl<'a, const D: usize> Neighborhood<'a, D> {
    /// The mirror frame of particle `i`, if it is near a wall.
    #[inline]
    pub fn frame(&self, i: usize) -> Option<Frame<'a, D>> {
        self.frames.get(i)
    }

    /// Calls `f` for every real neighbour `j ≠ i` within `re` on `i`'s side
    /// of its wall planes, then for every mirror image (of those neighbours
    /// and of `i` itself) within `re`.
    #[inline]
    pub fn visit(&self, i: usize, re: f64, mut f: impl FnMut(Neighbor<D>)) {
        let xi = self.pos[i];
        let frame = self.frame(i);
        self.grid.for_each_within(
            &xi,
            re,
            #[inline(always)]
            |j, rel, r2| {
                // Side test: a particle behind one of i's wall planes is on the
                // other side of the wall (a thin plate, or a leak) and is not
                // i's neighbour.
                let behind = frame.is_some_and(|fr| fr.min_distance(&self.pos[j]) < 0.0);
                if j != i && !behind {
                    f(Neighbor {
                        j,
                        rel,
                        r2,
                        image: 0,
                    });
                }
            },
        );
        if let Some(frame) = frame {
            for mask in 1..=frame.image_count() {
                // |T(x_j) − x_i| = |x_j − T⁻¹(x_i)|: query around the preimage.
                let y = frame.preimage_point(mask, &xi);
                self.grid.for_each_within(
                    &y,
                    re,
                    #[inline(always)]
                    |j, _, _| {
                        let xj = self.pos[j];
                        if frame.on_fluid_side(mask, &xj) {
                            let rel = frame.image_point(mask, &xj) - xi;
                            let r2 = rel.norm_squared();
                            if r2 < re * re && r2 > 0.0 {
                                f(Neighbor {
                                    j,
                                    rel,
                                    r2,
                                    image: mask as u8,
                                });
                            }
                        }
                    },
                );
            }
        }
    }
}

/// Neighbourhoods of particles away from any wall, for unit tests: owns
/// the positions, their cell grid and empty mirror frames.
#[cfg(test)]
pub(crate) struct FreeParticles<const D: usize> {
    pub pos: Vec<Vector<D>>,
    grid: CellGrid<D>,
    frames: Frames<D>,
}

#[cfg(test)]
impl<const D: usize> FreeParticles<D> {
    /// `pos` must lie inside the box `lo`–`hi`; `cell` at least half the
    /// largest radius walked.
    pub fn new(pos: Vec<Vector<D>>, lo: Vector<D>, hi: Vector<D>, cell: f64) -> Self {
        let mut grid = CellGrid::new(lo, hi, cell);
        grid.rebuild(&pos);
        let frames = Frames::<D>::none(pos.len());
        FreeParticles { pos, grid, frames }
    }

    /// Gives every particle within `reach` of `plane` (on either side)
    /// that plane as its one mirror frame: a straight wall.
    pub fn with_wall(mut self, plane: crate::boundary::Plane<D>, reach: f64) -> Self {
        let near: Vec<u32> = (0..self.pos.len() as u32).collect();
        let counts: Vec<u8> = self
            .pos
            .iter()
            .map(|x| u8::from(plane.distance(x).abs() < reach))
            .collect();
        let planes = vec![plane; counts.iter().filter(|&&c| c == 1).count()];
        self.frames
            .rebuild(self.pos.len(), &near, vec![(planes, counts)]);
        self
    }

    /// A fixed free-slip wall plane through `point` with the unit
    /// `normal` pointing into the water, for [`Self::with_wall`].
    pub fn fixed_wall(point: Vector<D>, normal: Vector<D>) -> crate::boundary::Plane<D> {
        crate::boundary::Plane {
            point,
            normal,
            velocity: Vector::<D>::zeros(),
            acceleration: Vector::<D>::zeros(),
            slip: crate::boundary::Slip::FreeSlip,
        }
    }

    pub fn neighborhood(&self) -> Neighborhood<'_, D> {
        Neighborhood {
            grid: &self.grid,
            pos: &self.pos,
            frames: &self.frames,
        }
    }
}
