//! The hybrid MPS–BEM coupling (METHOD.md §4): particles in a band around
//! the free surface, the linear far field below it, joined at the junction
//! boundary. BEM → MPS: the velocity on the junction (the band's lower
//! boundary moves with it); MPS → BEM: the pressure on the junction (its
//! φ through the linear dynamic condition). See [`junction`] for the step.
//!
//! Files: [`config`] (the case block), [`junction`] (the coupled state and
//! its two half-steps), [`smoothing`] (optional smoothing of the junction
//! pressure, the knob of the report's Fig. 7).

pub mod config;
pub mod junction;
pub mod smoothing;

pub use config::JunctionConfig;
pub use junction::{Junction, JunctionFluid};
