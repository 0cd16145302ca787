//! Walls as marker layers and the mirror particles they induce.
pub mod markers;
pub mod mirror;
pub mod motion;

pub use markers::Sides;
pub use markers::{Slip, WallMarkers};
pub use mirror::{frame_at, marker_plane, FoundFrame, Frame, Frames, Plane};
