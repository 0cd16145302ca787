//! The particle state of one rank and the search structures built over it.

use crate::boundary::motion::WallMotion;
use crate::boundary::{frame_at, Frames, WallMarkers};
use crate::dim::Vector;
use crate::neighbors::CellGrid;
use crate::particles::Particles;
use rayon::prelude::*;

/// Near-wall particles per task when finding frames (fixed, so the
/// frames' order never depends on the thread count).
const FRAME_CHUNK: usize = 1024;

/// Fluid particles, wall markers, and the cell grids and mirror frames at
/// the current positions.
pub struct State<const D: usize> {
    pub particles: Particles<D>,
    pub markers: WallMarkers<D>,
    /// Cell grid over fluid particles (rebuilt at every position update).
    pub grid: CellGrid<D>,
    /// Cell grid over wall markers (rebuilt only when walls move).
    pub marker_grid: CellGrid<D>,
    /// Mirror frames at the positions `grid` was built at.
    pub frames: Frames<D>,
    /// Domain box: a particle outside it has escaped, and is removed
    /// ([`State::remove_escaped`]) or, with `stop_on_exit`, stops the run.
    pub domain: (Vector<D>, Vector<D>),
    pub stop_on_exit: bool,
    /// Reach of the wall search: the largest influence radius plus the
    /// largest marker spacing. The image of a neighbour `j` lies at least
    /// `d_i + d_j` from `i` (`d` = distance from the plane), so it can fall
    /// inside `i`'s support whenever `d_i < re`, not only `d_i < re/2`
    /// (where `i`'s own image does); the marker spacing is added so the
    /// nearest marker is always found.
    pub wall_reach: f64,
    /// Reach of the search for a second (corner) plane: half the largest
    /// influence radius plus the marker spacing (see `frame_at`). Corner
    /// particles farther than this from the second wall miss its images.
    pub corner_reach: f64,
    /// Where each particle was at the start of the step: decides which side
    /// of a thin plate it belongs to (`boundary::mirror`). Empty when the
    /// case has no plates.
    pub side_reference: Vec<Vector<D>>,
    /// Prescribed motion of moving wall parts (empty: all walls fixed).
    pub motion: WallMotion<D>,
}

impl<const D: usize> State<D> {
    pub fn new(
        particles: Particles<D>,
        mut markers: WallMarkers<D>,
        domain: (Vector<D>, Vector<D>),
        cell: f64,
        re_max: f64,
    ) -> Self {
        markers.shrink_to_fit();
        let grid = CellGrid::new(domain.0, domain.1, cell);
        let n = particles.len();
        let marker_spacing = markers
            .area
            .iter()
            .map(|a| a.powf(1.0 / (D as f64 - 1.0)))
            .fold(0.0, f64::max);
        let wall_reach = re_max + marker_spacing;
        let corner_reach = 0.5 * re_max + marker_spacing;
        // Marker queries reach `wall_reach`: cells of that size keep a query
        // at 3^D cells and the (mostly empty) cell table at a few bytes per
        // particle, where the fluid grid's half-radius cells cost ~17 B
        // per particle in a 2D tank.
        let mut marker_grid = CellGrid::new(domain.0, domain.1, wall_reach.max(cell));
        marker_grid.rebuild(&markers.position);
        let side_reference = if markers.has_plates() {
            particles.position.clone()
        } else {
            Vec::new()
        };
        let mut s = State {
            particles,
            markers,
            grid,
            marker_grid,
            frames: Frames::none(n),
            domain,
            stop_on_exit: false,
            wall_reach,
            corner_reach,
            side_reference,
            motion: WallMotion::default(),
        };
        s.refresh_search();
        s
    }

    /// Rebuilds the fluid cell grid and the mirror frames at the current
    /// positions.
    pub fn refresh_search(&mut self) {
        self.grid.rebuild(&self.particles.position);
        self.refresh_frames();
    }

    /// Finds the mirror planes of every particle within reach of a wall.
    /// Two passes (who is near, then their frames) so that memory scales
    /// with the near-wall count, not with N.
    fn refresh_frames(&mut self) {
        let pos = &self.particles.position;
        let reach = self.wall_reach;
        let corner_reach = self.corner_reach;
        let mg = &self.marker_grid;
        let near: Vec<u32> = (0..pos.len() as u32)
            .into_par_iter()
            .filter(|&i| mg.any_within(&pos[i as usize], reach))
            .collect();
        let markers = &self.markers;
        let side_ref = if self.side_reference.len() == pos.len() {
            &self.side_reference
        } else {
            pos
        };
        // In chunks, each keeping only the planes it found: a whole
        // `FoundFrame` per near particle would be the step's peak here.
        let found: Vec<(Vec<_>, Vec<u8>)> = near
            .par_chunks(FRAME_CHUNK)
            .map(|chunk| {
                let mut planes = Vec::new();
                let counts = chunk
                    .iter()
                    .map(|&i| {
                        let i = i as usize;
                        match frame_at(&pos[i], &side_ref[i], markers, mg, reach, corner_reach) {
                            Some(f) => {
                                planes.extend_from_slice(&f.planes[..f.count as usize]);
                                f.count
                            }
                            None => 0,
                        }
                    })
                    .collect();
                (planes, counts)
            })
            .collect();
        self.frames.rebuild(pos.len(), &near, found);
    }

    /// Reorders particles by cell so that neighbours are close in memory.
    pub fn sort_by_cell(&mut self) {
        let order = self.grid.cell_order().to_vec();
        self.particles.permute(&order);
        self.begin_step();
        self.refresh_search();
    }

    /// Removes the particles outside the domain box and returns how many.
    /// Call with owned particles only (no ghosts), between steps. A splash
    /// thrown out of an open tank is lost to the run, as spray is: the
    /// run goes on without it instead of stopping, and the count is
    /// reported (`Simulation::removed`, the summary's `removed_particles`).
    pub fn remove_escaped(&mut self) -> usize {
        let (lo, hi) = &self.domain;
        let p = &self.particles;
        let kept: Vec<u32> = (0..p.len())
            .filter(|&i| (0..D).all(|k| p.position[i][k] >= lo[k] && p.position[i][k] <= hi[k]))
            .map(|i| i as u32)
            .collect();
        let removed = p.len() - kept.len();
        if removed > 0 {
            self.particles.permute(&kept);
        }
        removed
    }

    /// Marks the current positions as the start of a step: each particle's
    /// side of any thin plate is where it is now. Call between steps only
    /// (the end of one step is the start of the next: the step's last
    /// search, `StepExchange::settle`, calls it too).
    pub fn begin_step(&mut self) {
        if !self.side_reference.is_empty() {
            self.side_reference.clone_from(&self.particles.position);
        }
    }

    /// Sets the moving bodies (their markers' current state is the
    /// reference) and places them at t = 0.
    pub fn set_motion(&mut self, bodies: Vec<crate::boundary::motion::RigidMotion<D>>) {
        self.motion = WallMotion::new(bodies, &self.markers);
        if !self.motion.is_empty() {
            self.move_walls(0.0);
            self.refresh_search();
        }
    }

    /// Places moving walls at time `t` (positions, normals, velocities,
    /// accelerations) and re-bins the markers. Mirror frames are not
    /// refreshed here: the frames of the current positions stay those of
    /// the walls at the previous time, as the explicit part of the step
    /// expects; the step's next search picks up the new walls.
    pub fn move_walls(&mut self, t: f64) {
        if self.motion.is_empty() {
            return;
        }
        self.motion.apply(t, &mut self.markers);
        self.marker_grid.rebuild(&self.markers.position);
    }

    /// Re-bins the wall markers after their positions were changed from
    /// outside (the hybrid's junction markers).
    pub fn markers_moved(&mut self) {
        self.marker_grid.rebuild(&self.markers.position);
    }

    pub fn neighborhood(&self) -> crate::mps::neighborhood::Neighborhood<'_, D> {
        crate::mps::neighborhood::Neighborhood {
            grid: &self.grid,
            pos: &self.particles.position,
            frames: &self.frames,
        }
    }
}
