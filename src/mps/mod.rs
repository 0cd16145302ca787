//! The MPS solver: operators over real and mirror neighbours, the PPE, and
//! the semi-implicit time step.
pub mod collision;
pub mod density_target;
pub mod energy_ledger;
pub mod free_surface;
pub mod memory;
pub mod neighborhood;
pub mod operators;
pub mod params;
pub mod ppe;
pub mod pressure;
pub mod shifting;
pub mod smoothing;
pub mod sources;
pub mod state;
pub mod step;
pub mod surface_row;
