//! Mirror particles (METHOD.md §2).
//!
//! For a fluid particle `i`, the nearest wall marker defines a mirror plane
//! (through the marker, with its normal). Every neighbour `j` on the fluid
//! side of that plane, and `i` itself, has a mirror image reflected across
//! the *wall* plane; images inside `i`'s influence radius enter the
//! operators with the real particle's pressure, and a velocity reflected per
//! the wall's slip condition. No unknowns are added.
//!
//! **Concave corners** (inside a tank corner, where two or three walls meet)
//! would leak with one plane: the second wall would have no mirrors, `i`
//! would see a density deficit there and nothing would push it back. So each
//! particle collects up to `D` planes: after the nearest marker, the nearest
//! marker whose normal differs by more than ≈25° and which faces the first
//! plane *concavely* (each marker lies on the fluid side of the other's
//! plane). Images are taken across every non-empty subset of these planes
//! (3 images in a 2D corner, 7 in a 3D corner), which is exact for the
//! right-angle corners of boxes: the image set is then the reflection group
//! of the corner. Markers are placed half a marker spacing away from concave
//! corners, so every marker carries its own face's normal.
//!
//! **Convex corners** (the outside of an obstacle) fail the concavity test,
//! so a particle there keeps one plane, that of its nearest marker; the
//! vertex marker carries the bisector normal, so near the vertex the mirror
//! plane is the tangent plane of a rounded corner and turns with the
//! particle as it passes around.
//!
//! **Thin plates** (`Sides::Two`) are one layer of markers with fluid on
//! both sides. The plane of a plate marker is turned toward the particle's
//! side: the side of its *reference point*, the position at the start of
//! the step (`State::side_reference`), not of its current position, so a
//! particle that jumped through the plate during the step is found behind
//! its plane and put back (`mps::step`), instead of being adopted by the
//! other side. The side test of `mps::neighborhood` then excludes every
//! neighbour across the plate, and mirrors are taken toward the particle's
//! own side. (A plate needs the wall search to reach a full influence
//! radius: see `State::wall_reach`.)
//!
//! **Plate edges** are treated as a convex corner of zero thickness, i.e. a
//! rounded edge of radius zero. Each free edge carries markers
//! (`Sides::Edge`, no area) with the outward in-plate direction `t`. A
//! particle whose nearest marker is an edge marker and which lies *beyond*
//! the edge (`(x − p)·t > 0`) gets the tangent plane of the rounded edge:
//! normal along the part of `x − p` perpendicular to the edge line, so it is
//! always in front of it and the plane turns continuously as the particle
//! goes round, like the bisector marker of a convex polygon vertex but
//! without its fixed direction. Fluid may pass round the edge freely: beyond
//! the edge no side is enforced. A particle beside the plate (not beyond
//! its edge) keeps the plate plane turned toward its reference side, so
//! nothing crosses the plate itself, right up to the edge. Markers of an
//! edge that ends on another wall (a baffle standing on the floor) are
//! harmless: no particle is ever beyond them.

use crate::boundary::markers::{Sides, Slip, WallMarkers};
use crate::dim::Vector;
use crate::neighbors::CellGrid;

/// Two markers belong to different walls when their normals differ by more
/// than this angle (cosine ≈ 0.9, i.e. ≈ 25°): smooth curved walls sampled
/// at the case spacing stay one plane, corners become two.
const DISTINCT_NORMAL_COS: f64 = 0.9;

/// A mirror plane with the wall's velocity condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane<const D: usize> {
    pub point: Vector<D>,
    pub normal: Vector<D>,
    pub velocity: Vector<D>,
    /// Acceleration of the wall (zero for fixed walls).
    pub acceleration: Vector<D>,
    pub slip: Slip,
}

impl<const D: usize> Plane<D> {
    /// Signed distance from the plane, positive on the fluid side.
    #[inline]
    pub fn distance(&self, x: &Vector<D>) -> f64 {
        (x - self.point).dot(&self.normal)
    }

    /// Reflection of a point across the plane.
    #[inline]
    pub fn reflect_point(&self, x: &Vector<D>) -> Vector<D> {
        x - self.normal * (2.0 * self.distance(x))
    }

    /// Velocity of the mirror of a particle moving with `u`.
    #[inline]
    pub fn reflect_velocity(&self, u: &Vector<D>) -> Vector<D> {
        let rel = u - self.velocity;
        let mirrored = match self.slip {
            Slip::FreeSlip => rel - self.normal * (2.0 * rel.dot(&self.normal)),
            Slip::NoSlip => -rel,
        };
        mirrored + self.velocity
    }
}

/// The mirror planes of one near-wall particle (1 to D planes), as stored
/// in [`Frames`].
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a, const D: usize> {
    pub planes: &'a [Plane<D>],
}

impl<const D: usize> Frame<'_, D> {
    /// Number of mirror images: every non-empty subset of the planes.
    #[inline]
    pub fn image_count(&self) -> usize {
        (1usize << self.planes.len()) - 1
    }

    /// Image of a point under subset `mask` (bit k = plane k), applied in
    /// plane order.
    #[inline]
    pub fn image_point(&self, mask: usize, x: &Vector<D>) -> Vector<D> {
        let mut y = *x;
        for (k, plane) in self.planes.iter().enumerate() {
            if mask & (1 << k) != 0 {
                y = plane.reflect_point(&y);
            }
        }
        y
    }

    /// Point whose image under `mask` is `x` (reverse order; equal to
    /// `image_point` for the orthogonal planes of a box corner).
    #[inline]
    pub fn preimage_point(&self, mask: usize, x: &Vector<D>) -> Vector<D> {
        let mut y = *x;
        for (k, plane) in self.planes.iter().enumerate().rev() {
            if mask & (1 << k) != 0 {
                y = plane.reflect_point(&y);
            }
        }
        y
    }

    /// Velocity of the image under `mask` of a particle moving with `u`.
    #[inline]
    pub fn image_velocity(&self, mask: usize, u: &Vector<D>) -> Vector<D> {
        let mut v = *u;
        for (k, plane) in self.planes.iter().enumerate() {
            if mask & (1 << k) != 0 {
                v = plane.reflect_velocity(&v);
            }
        }
        v
    }

    /// True when `x` is on the fluid side of every plane in `mask`: only
    /// such particles have images under `mask`.
    #[inline]
    pub fn on_fluid_side(&self, mask: usize, x: &Vector<D>) -> bool {
        self.planes
            .iter()
            .enumerate()
            .all(|(k, p)| mask & (1 << k) == 0 || p.distance(x) > 0.0)
    }

    /// Pressure of the image under `mask` minus the pressure of the real
    /// particle at `x`, for mirrors consistent with hydrostatics: across
    /// each plane the image sits `2d` deeper along the wall normal. At a
    /// wall moving with acceleration `a` the fluid next to it shares the
    /// wall's normal acceleration, so `∂P/∂n = ρ (g − a)·n` and the image
    /// carries `P − 2 d (ρ g − ρ a)·n` per plane crossed (`rho_g` = ρ g).
    #[inline]
    pub fn pressure_offset(&self, mask: usize, x: &Vector<D>, rho_g: &Vector<D>, rho: f64) -> f64 {
        let mut c = 0.0;
        for (k, p) in self.planes.iter().enumerate() {
            if mask & (1 << k) != 0 {
                c -= 2.0 * p.distance(x) * (rho_g - p.acceleration * rho).dot(&p.normal);
            }
        }
        c
    }

    /// Smallest signed distance of `x` to the planes (negative: behind a wall).
    pub fn min_distance(&self, x: &Vector<D>) -> f64 {
        self.planes
            .iter()
            .map(|p| p.distance(x))
            .fold(f64::INFINITY, f64::min)
    }
}

/// The planes [`frame_at`] found for one particle, before they are stored.
#[derive(Debug, Clone, Copy)]
pub struct FoundFrame<const D: usize> {
    pub planes: [Plane<D>; D],
    pub count: u8,
    /// The nearest marker, whose plane is the first.
    pub nearest: usize,
}

impl<const D: usize> FoundFrame<D> {
    pub fn frame(&self) -> Frame<'_, D> {
        Frame {
            planes: &self.planes[..self.count as usize],
        }
    }

    /// See [`Frame::min_distance`].
    pub fn min_distance(&self, x: &Vector<D>) -> f64 {
        self.frame().min_distance(x)
    }
}

/// Mirror frames of all fluid particles, stored sparsely: only particles
/// within reach of a wall have planes, and each has only as many as it
/// found (one away from corners). A fixed `[Plane; D]` per near-wall
/// particle was 320 B in 3D, where a quarter to a half of the particles of
/// the benchmark tanks are near a wall and almost all have one plane.
#[derive(Debug, Clone, Default)]
pub struct Frames<const D: usize> {
    /// Per particle: [`Frames::NONE`], or the index of its first plane in
    /// `planes` with its plane count minus one in the top two bits (D ≤ 3
    /// planes).
    of_particle: Vec<u32>,
    planes: Vec<Plane<D>>,
    near: usize,
}

impl<const D: usize> Frames<D> {
    pub const NONE: u32 = u32::MAX;
    const INDEX_BITS: u32 = 30;
    const INDEX_MASK: u32 = (1 << Self::INDEX_BITS) - 1;

    /// No particle near a wall.
    pub fn none(particles: usize) -> Self {
        Frames {
            of_particle: vec![Self::NONE; particles],
            planes: Vec::new(),
            near: 0,
        }
    }

    #[inline]
    pub fn get(&self, i: usize) -> Option<Frame<'_, D>> {
        match self.of_particle[i] {
            Self::NONE => None,
            k => {
                let start = (k & Self::INDEX_MASK) as usize;
                let count = (k >> Self::INDEX_BITS) as usize + 1;
                Some(Frame {
                    planes: &self.planes[start..start + count],
                })
            }
        }
    }

    pub fn near_wall_count(&self) -> usize {
        self.near
    }

    /// Replaces every frame: `near` lists the particles that may have one
    /// (ascending), and `found` gives, in the same order and in chunks, the
    /// planes found (concatenated) and each particle's plane count (0: no
    /// frame).
    pub fn rebuild(
        &mut self,
        particles: usize,
        near: &[u32],
        found: Vec<(Vec<Plane<D>>, Vec<u8>)>,
    ) {
        assert!(D <= 3, "frames store at most 3 planes per particle");
        self.of_particle.clear();
        self.of_particle.resize(particles, Self::NONE);
        self.planes.clear();
        // Exactly what is needed (the count barely changes step to step);
        // no doubling slack at the step's later memory peak.
        let total: usize = found.iter().map(|(p, _)| p.len()).sum();
        self.planes.reserve_exact(total);
        self.near = 0;
        let mut who = near.iter();
        for (planes, counts) in found {
            let mut at = self.planes.len();
            for c in counts {
                let i = *who.next().expect("one plane count per near particle") as usize;
                if c > 0 {
                    assert!(
                        at <= Self::INDEX_MASK as usize,
                        "more than 2^30 mirror planes"
                    );
                    self.of_particle[i] = at as u32 | (u32::from(c) - 1) << Self::INDEX_BITS;
                    at += c as usize;
                    self.near += 1;
                }
            }
            self.planes.extend_from_slice(&planes);
        }
        self.planes.shrink_to(total + total / 8);
    }
}

/// The mirror plane of marker `m` as seen by a particle at `x` whose
/// reference point (its position at the start of the step) is `side_ref`:
/// one-sided markers give their own plane; plate markers are turned toward
/// the reference side; plate edges turn round the edge beyond it (see the
/// module doc).
#[inline]
pub fn marker_plane<const D: usize>(
    m: usize,
    x: &Vector<D>,
    side_ref: &Vector<D>,
    markers: &WallMarkers<D>,
) -> Plane<D> {
    let point = markers.position[m];
    let n = markers.normal[m];
    let toward = |y: &Vector<D>| if (y - point).dot(&n) < 0.0 { -n } else { n };
    let normal = match markers.sides_of(m) {
        Sides::One => n,
        Sides::Two => toward(side_ref),
        Sides::Edge(t) => {
            let r = x - point;
            let along = r.dot(&t);
            if along > 0.0 {
                // Beyond the edge: the tangent plane of a rounded edge.
                (t * along + n * r.dot(&n)).normalize()
            } else if (side_ref - point).dot(&t) > 0.0 {
                // Came from beyond the edge: either side is legitimate.
                toward(x)
            } else {
                toward(side_ref)
            }
        }
    };
    Plane {
        point,
        normal,
        velocity: markers.velocity_of(m),
        acceleration: markers.acceleration_of(m),
        slip: markers.part_slip[markers.part[m] as usize],
    }
}

/// Finds the mirror planes of a particle at `x` from markers within `reach`.
/// `side_ref` decides the side of thin plates (pass `x` itself when there
/// is no earlier position).
pub fn frame_at<const D: usize>(
    x: &Vector<D>,
    side_ref: &Vector<D>,
    markers: &WallMarkers<D>,
    grid: &CellGrid<D>,
    reach: f64,
    corner_reach: f64,
) -> Option<FoundFrame<D>> {
    // One walk of the marker grid: the nearest marker within `reach`
    // (ties broken by marker index, for determinism) and every marker
    // within `corner_reach` kept for the corner passes below, which then
    // scan that short list instead of the grid again. The scan over the
    // markers near a particle is the cost of the search (half of a step
    // of a 3D tank from a mesh), so each is looked at once.
    let mut best: Option<(f64, usize)> = None;
    let (reach2, corner2) = (reach * reach, corner_reach * corner_reach);
    CORNER_CANDIDATES.with_borrow_mut(|candidates| {
        candidates.clear();
        grid.for_each_within(x, reach.max(corner_reach), |m, _, d2| {
            if d2 < reach2 && best.is_none_or(|(b, bm)| d2 < b || (d2 == b && m < bm)) {
                best = Some((d2, m));
            }
            if d2 < corner2 {
                candidates.push((d2, m));
            }
        });
        let (_, first) = best?;
        let plane_of = |m: usize| marker_plane(m, x, side_ref, markers);
        let mut planes = [plane_of(first); D];
        let mut count = 1usize;
        // Further planes: nearest marker with a clearly different normal
        // that meets every plane found so far at a concave corner. Searched
        // within `corner_reach` only: on a curved wall, markers farther
        // along the curve differ in normal by more than the corner angle
        // and would be taken for a second wall.
        while count < D {
            let mut next: Option<(f64, usize)> = None;
            // A marker that fails a pass fails every later one (each test
            // is against every plane found, and the set only grows), so it
            // is dropped from the candidates.
            candidates.retain(|&(d2, m)| {
                let distinct = |n: &Vector<D>| {
                    planes[..count]
                        .iter()
                        .all(|p| p.normal.dot(n) < DISTINCT_NORMAL_COS)
                };
                // A one-sided marker's plane has the marker's own normal:
                // most candidates (the same flat wall) are rejected on it
                // before their plane is built.
                if matches!(markers.sides_of(m), Sides::One) && !distinct(&markers.normal[m]) {
                    return false;
                }
                let candidate = plane_of(m);
                if !distinct(&candidate.normal) || candidate.distance(x) <= 0.0 {
                    return false;
                }
                let concave = planes[..count].iter().all(|p| {
                    p.distance(&candidate.point) > 0.0 && candidate.distance(&p.point) > 0.0
                });
                if concave && next.is_none_or(|(b, bm)| d2 < b || (d2 == b && m < bm)) {
                    next = Some((d2, m));
                }
                concave
            });
            match next {
                Some((_, m)) => {
                    planes[count] = plane_of(m);
                    count += 1;
                }
                None => break,
            }
        }
        Some(FoundFrame {
            planes,
            count: count as u8,
            nearest: first,
        })
    })
}

thread_local! {
    /// [`frame_at`]'s markers within the corner reach, kept between calls
    /// so that the search does not allocate.
    static CORNER_CANDIDATES: std::cell::RefCell<Vec<(f64, usize)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}
