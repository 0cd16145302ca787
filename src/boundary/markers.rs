//! Wall markers: one layer of points on the wall surface, each with the
//! normal pointing into the fluid and the wall area it stands for. Markers
//! only describe the shape; they carry no unknowns.

use crate::dim::Vector;

/// Velocity boundary condition of a wall part, as seen by viscosity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
pub enum Slip {
    /// Mirror velocity has its normal component reversed: no friction.
    #[default]
    FreeSlip,
    /// Mirror velocity fully reversed (relative to the wall): zero velocity
    /// at the wall.
    NoSlip,
}

/// Which side of a marker holds fluid (see `boundary::mirror` for how each
/// kind becomes a mirror plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sides<const D: usize> {
    /// An ordinary wall: fluid on the side the normal points to.
    One,
    /// A thin plate: fluid on both sides; the plane is turned toward the
    /// particle's own side.
    Two,
    /// A thin plate's free edge (end point in 2D, edge or corner of a
    /// rectangle in 3D), with the outward in-plate direction: beyond the
    /// edge the plate ends and the plane turns around it.
    Edge(Vector<D>),
}

/// All wall markers of a case, as a structure of arrays.
#[derive(Debug, Clone, Default)]
pub struct WallMarkers<const D: usize> {
    pub position: Vec<Vector<D>>,
    /// Unit normal pointing into the fluid (for plates: either side).
    pub normal: Vec<Vector<D>>,
    /// Wall length (2D) or area (3D) the marker stands for.
    pub area: Vec<f64>,
    /// Index of the wall part (into the case's `walls` list).
    pub part: Vec<u16>,
    /// Velocity of the wall at the marker; empty while no wall moves (read
    /// through [`velocity_of`](Self::velocity_of)). The motion arrays and
    /// `sides` are left empty in the common case because in 3D there are
    /// more markers than fluid particles near the walls, and these three
    /// arrays were 80 of a marker's 138 bytes.
    pub velocity: Vec<Vector<D>>,
    /// Acceleration of the wall at the marker, empty like `velocity`: the
    /// normal pressure gradient at a moving wall is `ρ (g − a)·n`.
    pub acceleration: Vec<Vector<D>>,
    /// One-sided wall, plate, or plate edge; empty while every marker is
    /// one-sided (read through [`sides_of`](Self::sides_of)).
    pub sides: Vec<Sides<D>>,
    /// Slip condition per part, indexed by `part`.
    pub part_slip: Vec<Slip>,
}

impl<const D: usize> WallMarkers<D> {
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends one marker of part `part` (an ordinary one-sided wall).
    pub fn push(&mut self, position: Vector<D>, normal: Vector<D>, area: f64, part: u16) {
        self.push_with_sides(position, normal, area, part, Sides::One);
    }

    /// Appends one marker with the given sidedness.
    pub fn push_with_sides(
        &mut self,
        position: Vector<D>,
        normal: Vector<D>,
        area: f64,
        part: u16,
        sides: Sides<D>,
    ) {
        if sides != Sides::One || !self.sides.is_empty() {
            self.sides.resize(self.position.len(), Sides::One);
            self.sides.push(sides);
        }
        self.position.push(position);
        self.normal.push(normal.normalize());
        self.area.push(area);
        self.part.push(part);
        if !self.velocity.is_empty() {
            self.velocity.push(Vector::<D>::zeros());
            self.acceleration.push(Vector::<D>::zeros());
        }
    }

    /// Wall velocity at marker `m` (zero for walls at rest).
    #[inline]
    pub fn velocity_of(&self, m: usize) -> Vector<D> {
        self.velocity
            .get(m)
            .copied()
            .unwrap_or_else(Vector::<D>::zeros)
    }

    /// Wall acceleration at marker `m` (zero for walls at rest).
    #[inline]
    pub fn acceleration_of(&self, m: usize) -> Vector<D> {
        self.acceleration
            .get(m)
            .copied()
            .unwrap_or_else(Vector::<D>::zeros)
    }

    /// Sidedness of marker `m`.
    #[inline]
    pub fn sides_of(&self, m: usize) -> Sides<D> {
        self.sides.get(m).copied().unwrap_or(Sides::One)
    }

    /// Gives every marker a (zero) velocity and acceleration entry, before
    /// some of them start to move.
    pub fn enable_motion(&mut self) {
        self.velocity.resize(self.len(), Vector::<D>::zeros());
        self.acceleration.resize(self.len(), Vector::<D>::zeros());
    }

    /// Returns the arrays' growth slack once the walls are built: markers
    /// are pushed one by one, so each array may hold up to twice its length,
    /// and in 3D there are more markers than fluid particles near the walls
    /// (1–2 per particle in the benchmark tanks).
    pub fn shrink_to_fit(&mut self) {
        self.position.shrink_to_fit();
        self.normal.shrink_to_fit();
        self.area.shrink_to_fit();
        self.part.shrink_to_fit();
        self.velocity.shrink_to_fit();
        self.acceleration.shrink_to_fit();
        self.sides.shrink_to_fit();
    }

    /// True when some marker is a thin plate (fluid on both sides).
    pub fn has_plates(&self) -> bool {
        self.sides.iter().any(|s| *s != Sides::One)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_marker_motion_and_sides_are_stored_only_when_needed() {
        let mut m = WallMarkers::<2>::default();
        let (x, n) = (Vector::<2>::zeros(), Vector::<2>::new(0.0, 1.0));
        m.push(x, n, 0.1, 0);
        m.push(x, n, 0.1, 0);
        assert!(m.sides.is_empty() && m.velocity.is_empty());
        assert_eq!(m.sides_of(1), Sides::One);
        assert_eq!(m.velocity_of(1), Vector::<2>::zeros());
        // The first plate marker gives every earlier marker its entry.
        m.push_with_sides(x, n, 0.1, 1, Sides::Two);
        m.push(x, n, 0.1, 0);
        assert_eq!(
            m.sides,
            vec![Sides::One, Sides::One, Sides::Two, Sides::One]
        );
        assert!(m.has_plates());
        m.enable_motion();
        m.push(x, n, 0.1, 0);
        assert_eq!((m.velocity.len(), m.acceleration.len()), (5, 5));
        m.velocity[2] = n;
        assert_eq!(m.velocity_of(2), n);
    }
}
