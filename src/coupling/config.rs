//! `far_field.junction: (...)` of a hybrid case: how the particle pressure
//! on the junction becomes the far field's Dirichlet data.

use serde::{Deserialize, Serialize};

/// Settings of the MPS–BEM junction. Every field has a default, so a hybrid
/// case may leave the whole block out.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JunctionConfig {
    /// Height of the still free surface [m] along the vertical (last) axis:
    /// the origin of z in the linear dynamic condition
    /// `∂φ/∂t = −p/ρ − g z`. Default: the top of the highest fluid block.
    #[serde(default)]
    pub still_level: Option<f64>,
    /// Passes of a neighbour mean over the junction pressure before it
    /// enters `∂φ/∂t` (default 2; the marker's `g z` term is not smoothed,
    /// which leaves panel-scale junction shapes a restoring force). This is
    /// the smoothing whose damping of waves the report shows (its Fig. 7);
    /// here it does not damp (a symmetric filter scales each junction
    /// mode's pressure by a real factor, 0.9995 for the standing wave's mode at two passes), but it
    /// removes panel-scale modes of the exchange: without it the 3D
    /// triangle-centroid junction blows up within 50 steps and the 2D
    /// L/l0 = 200 band comes off the junction at 5.6 s
    /// (papers/smoothing_damping/, "The hybrid").
    #[serde(default = "default_passes")]
    pub smoothing_passes: u32,
    /// Weight of the neighbour mean per pass, in (0, 1] (default 0.5).
    #[serde(default = "default_weight")]
    pub smoothing_weight: f64,
    /// Under-relaxation ω of the pressure term `−P/ρ` of `∂φ/∂t` in time:
    /// each step takes `(1 − ω)` of the last value and `ω` of the new
    /// pressure's (the `g z` and `|u|²/2` terms are not lagged: lagging
    /// `g z` too lost the band at 13.4 s). The explicit exchange maps a
    /// junction acceleration A to `−tanh(k d_below) tanh(k d_above) A` one
    /// step later for a junction mode of wavenumber k: neutral for short modes, unstable once the
    /// discrete operators push the product past 1. Relaxed, the factor is
    /// `1 − ω (1 + that product)`: at ω = 0.5 short modes die in one step.
    /// Default 0.5; 1 is the plain exchange.
    #[serde(default = "default_relaxation")]
    pub relaxation: f64,
    /// Radius, in particle spacings, of the particles whose pressure is
    /// averaged at each junction node (default 3.1, the density radius of
    /// the defaults).
    #[serde(default = "default_radius")]
    pub sampling_radius: f64,
}

fn default_passes() -> u32 {
    2
}

fn default_weight() -> f64 {
    0.5
}

fn default_relaxation() -> f64 {
    0.5
}

fn default_radius() -> f64 {
    3.1
}

impl Default for JunctionConfig {
    fn default() -> Self {
        JunctionConfig {
            still_level: None,
            smoothing_passes: default_passes(),
            smoothing_weight: default_weight(),
            relaxation: default_relaxation(),
            sampling_radius: default_radius(),
        }
    }
}
