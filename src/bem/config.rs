//! `far_field: (...)` of a case file. Every optional field has a documented
//! default; unknown fields are an error so typos do not pass silently.

use serde::{Deserialize, Serialize};

/// The far field: boundary geometry, boundary conditions, and (for a pure
/// BEM wave tank) initial condition, wave maker, beach and gauges.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FarFieldConfig {
    /// Target panel length (2D) or edge length (3D) in metres.
    pub panel_size: f64,
    /// Named parts, each with its boundary condition.
    pub parts: Vec<PartConfig>,
    /// Shapes that generate panels, each assigned to parts by name.
    pub shapes: Vec<ShapeConfig>,
    /// Element type (default `Constant`; `Linear` is 2D only).
    #[serde(default)]
    pub elements: Elements,
    /// Initial free-surface elevation as a standing-wave mode (default: flat).
    #[serde(default)]
    pub standing_wave: Option<StandingWaveConfig>,
    /// Motion of the `Paddle` parts (default: none, paddles stay still).
    #[serde(default)]
    pub paddle: Option<PaddleConfig>,
    /// Damping zone on the free surface (default: none).
    #[serde(default)]
    pub beach: Option<BeachConfig>,
    /// Free-surface elevation probes written to `gauges.csv` (default: none).
    #[serde(default)]
    pub gauges: Vec<GaugeConfig>,
    /// Tank time step in seconds (default: `time.max_dt` of the case).
    #[serde(default)]
    pub dt: Option<f64>,
    /// Refuse meshes whose matrices need more than this many GiB
    /// (default: 80 % of the memory the OS reports as available).
    #[serde(default)]
    pub memory_limit_gib: Option<f64>,
    /// Write the free surface as VTK every output interval (default: true).
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Neighbour radius, in node spacings, of the least-squares fits that
    /// give tangential derivatives (quadratic) and gauge values (linear);
    /// larger smooths more. Default 1.6: nearest neighbours (a central
    /// difference on a uniform 2D line); grown by 1.5× automatically until
    /// the fit is determined (part ends; the 6-term quadratic in 3D).
    #[serde(default = "default_fit_radius")]
    pub fit_radius: f64,
    /// Hybrid cases (with fluid blocks): how the particle pressure on the
    /// `Junction` parts becomes their φ (`coupling::JunctionConfig`; every
    /// field has a default). Ignored by a pure-BEM tank.
    #[serde(default)]
    pub junction: crate::coupling::JunctionConfig,
}

fn yes() -> bool {
    true
}
fn default_fit_radius() -> f64 {
    1.6
}

/// Boundary element type.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Elements {
    /// One value per panel at its centroid (2D and 3D).
    #[default]
    Constant,
    /// 2D only: values at panel ends, linear in between; the end nodes of each
    /// straight side are inset, so corners carry no node.
    Linear,
}

/// Boundary condition type of a part.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoundaryKind {
    /// Neumann, ∂φ/∂n = 0 (bottom, tank walls, fixed bodies).
    Wall,
    /// Neumann with the wave maker's prescribed normal velocity.
    Paddle,
    /// Dirichlet φ, advanced by the linear free-surface conditions.
    FreeSurface,
    /// Dirichlet φ supplied from outside (the particle region).
    Junction,
}

impl BoundaryKind {
    /// Dirichlet parts have φ known and ∂φ/∂n unknown.
    pub fn is_dirichlet(self) -> bool {
        matches!(self, Self::FreeSurface | Self::Junction)
    }
}

/// A named part.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartConfig {
    pub name: String,
    pub bc: BoundaryKind,
}

/// Which part a box face belongs to. Faces: `"top"`, `"bottom"` (last axis,
/// the vertical), `"x-"`, `"x+"`, `"y-"`, `"y+"`, `"z-"`, `"z+"`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FacePart {
    pub face: String,
    pub part: String,
}

/// Panel generators. Normals always point out of the fluid.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ShapeConfig {
    /// Fluid inside the box [lo, hi]; faces not listed in `faces` go to `part`.
    Box {
        lo: Vec<f64>,
        hi: Vec<f64>,
        part: String,
        #[serde(default)]
        faces: Vec<FacePart>,
    },
    /// 2D only: fluid on the left walking along `points`.
    Polyline { points: Vec<Vec<f64>>, part: String },
    /// 3D only: triangles counter-clockwise seen from outside the fluid.
    Mesh {
        vertices: Vec<[f64; 3]>,
        triangles: Vec<[usize; 3]>,
        part: String,
    },
    /// Circle (2D) or icosphere (3D); `fluid_outside` (default true) makes it a body.
    Sphere {
        center: Vec<f64>,
        radius: f64,
        part: String,
        #[serde(default = "yes")]
        fluid_outside: bool,
    },
}

/// η(x, 0) = amplitude · Π cos(mode_i π (x_i - min_i) / length_i) over the
/// free surface's horizontal extent; φ(x, 0) = 0.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandingWaveConfig {
    pub amplitude: f64,
    /// One mode number per horizontal axis (default: mode 1 along x, 0 elsewhere).
    #[serde(default)]
    pub mode: Vec<u32>,
}

/// Wave-maker type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaddleKind {
    /// Uniform horizontal velocity over the depth.
    Piston,
    /// Rotation about the paddle's lowest point: velocity grows linearly to the top.
    Flap,
}

/// Paddle displacement X(t) = (stroke/2) · ramp(t) · sin(2π t / period), into the fluid.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaddleConfig {
    pub kind: PaddleKind,
    /// Full stroke S (peak to peak at the free surface), metres.
    pub stroke: f64,
    pub period: f64,
    /// Half-cosine ramp length in periods (default 3).
    #[serde(default = "default_ramp")]
    pub ramp_periods: f64,
}

fn default_ramp() -> f64 {
    3.0
}

/// Damping zone along the x axis: both free-surface equations get
/// `- ν(x) η` and `- ν(x) φ`, ν = strength · ((x - start)/length)² on
/// [start, start + length], zero before it.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeachConfig {
    pub start: f64,
    pub length: f64,
    /// Peak damping rate ν at the end of the zone, 1/s (a good value is about ω).
    pub strength: f64,
}

/// A free-surface elevation probe at a horizontal position (D-1 numbers).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeConfig {
    pub name: String,
    pub position: Vec<f64>,
}
