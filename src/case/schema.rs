//! The case file schema (RON). Every field has a documented default; unknown
//! fields are errors. Vectors are plain lists (`[x, y]` or `[x, y, z]`)
//! checked against `dim` when the case is set up, so one schema serves 2D
//! and 3D.

use crate::boundary::Slip;
use crate::mps::operators::GradientModel;
use crate::mps::params::{Contacts, DivergenceModel};
use serde::{Deserialize, Serialize};

/// A whole case.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Dimension: 2 or 3. Read once; everything below is generic over it.
    pub dim: usize,
    /// Free text, printed by `mpsbem check`.
    #[serde(default)]
    pub title: String,
    /// Initial particle spacing l0 [m]. Required when the case has fluid blocks.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// Fluid properties (default: water at 20 °C).
    #[serde(default)]
    pub fluid: Fluid,
    /// Gravity vector [m/s²] with `dim` components. Default: −9.81 along the
    /// last axis (y in 2D, z in 3D), which is "up" everywhere in mpsbem.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// Wall shapes; each becomes a layer of wall markers.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Prescribed rigid-body motions of walls (moving tanks, paddles).
    /// Default none: every wall is fixed.
    #[serde(default)]
    pub motions: Vec<MotionSpec>,
    /// Regions filled with fluid particles at the case spacing.
    #[serde(default)]
    pub fluid_blocks: Vec<BlockSpec>,
    /// The option set for the fields of `mps` and `time` it governs that
    /// the case does not name (`case::preset`): `Classic` (default,
    /// Koshizuka & Oka's MPS) or `Wave` (the standing wave's set).
    #[serde(default)]
    pub preset: super::preset::Preset,
    /// MPS model options.
    #[serde(default)]
    pub mps: MpsSpec,
    /// Pressure (PPE) solver options.
    #[serde(default)]
    pub solver: crate::linalg::SolverOptions,
    /// Time control.
    pub time: TimeSpec,
    /// Output control.
    #[serde(default)]
    pub output: OutputSpec,
    /// BEM far field (linear potential flow). With no fluid blocks the case
    /// is a pure-BEM wave tank; with fluid blocks it is the MPS–BEM hybrid:
    /// the far field (Wall and Junction parts) lies below the particles,
    /// its Junction part is their lower boundary (`coupling`), tuned by
    /// `far_field.junction: (...)`. 2D and 3D, on one or several ranks.
    #[serde(default)]
    pub far_field: Option<crate::bem::FarFieldConfig>,
    /// Domain box; a particle leaving it is removed from the run (and
    /// counted: the summary's `removed_particles`), or stops it with
    /// `stop_on_exit: true`. Default: the
    /// bounding box of walls and fluid, widened by two influence radii on
    /// every side and by the fluid height above the top.
    #[serde(default)]
    pub domain: Option<DomainSpec>,
    /// Directory of the case file (set by `load_case`, not read from the
    /// file): relative file names in the case are taken from here.
    #[serde(skip)]
    pub source_dir: Option<std::path::PathBuf>,
    /// The preset-governed fields (`case::preset::GOVERNED`) the case names
    /// in its text or by `--set` (set by `parse_case` and
    /// `apply_overrides`): the preset leaves these alone.
    #[serde(skip)]
    pub named: std::collections::BTreeSet<String>,
}

/// Fluid properties.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fluid {
    /// Density ρ [kg/m³]. Default 1000.
    pub density: f64,
    /// Kinematic viscosity ν [m²/s]. Default 1.0e-6 (water).
    pub viscosity: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            density: 1000.0,
            viscosity: 1.0e-6,
        }
    }
}

/// Which side of a wall holds the fluid.
///
/// - Closed shapes (`Box`, `Polygon`, closed `Polyline`, `Circle`,
///   `Sphere`, `Cylinder`, closed `Stl` meshes) take `Inside` (a tank,
///   normals inward; the default) or `Outside` (an obstacle).
/// - Open 2D chains (`Polyline` with `closed: false`, `Arc`) take `Left` or
///   `Right` of the direction of travel (first point to last; an arc from
///   `start` to `end`). An `Arc` also takes `Inside` (the centre side) and
///   `Outside`.
/// - Open `Stl` meshes take `Normals`: the fluid is on the side the
///   triangles' normals point to (counter-clockwise corners seen from the
///   fluid), reversed by `flip_normals`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Side {
    /// A container (tank): fluid inside, normals inward. Default.
    #[default]
    Inside,
    /// An obstacle: fluid outside, normals outward.
    Outside,
    /// Fluid on the left of the direction of travel (open 2D chains).
    Left,
    /// Fluid on the right of the direction of travel (open 2D chains).
    Right,
    /// Fluid on the side the triangle normals point to (open meshes).
    Normals,
}

/// A box face, named by direction. "Top"/"Bottom" are the last axis (y in
/// 2D, z in 3D); "Front"/"Back" are y in 3D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoxFace {
    Left,
    Right,
    Front,
    Back,
    Bottom,
    Top,
}

/// A wall shape.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum WallSpec {
    /// Axis-aligned box `[min, max]` (2D and 3D).
    Box(BoxWall),
    /// Closed polygon (2D only): vertices `[(x, y), ...]`, either orientation.
    Polygon(PolygonWall),
    /// Polyline (2D only): open (fluid `Left`/`Right` of travel) or closed.
    Polyline(PolylineWall),
    /// Circular arc (2D only).
    Arc(ArcWall),
    /// Full circle (2D only).
    Circle(CircleWall),
    /// Triangle mesh from an STL file (3D only).
    Stl(StlWall),
    /// Finite cylinder (3D only).
    Cylinder(CylinderWall),
    /// Sphere (3D only).
    Sphere(SphereWall),
    /// Thin plate with fluid on both sides: a segment (2D) or rectangle (3D).
    Plate(PlateWall),
}

/// A thin plate (baffle): one layer of markers with water on both sides.
/// The plate is `corner + Σ s_k edges[k]`, `0 ≤ s_k ≤ 1`: in 2D one edge
/// vector (a segment from `corner` to `corner + edges[0]`), in 3D two
/// perpendicular edge vectors (a rectangle). Free edges are rounded (see
/// `boundary::mirror`); an edge may rest on another wall.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateWall {
    #[serde(default)]
    pub name: String,
    pub corner: Vec<f64>,
    pub edges: Vec<Vec<f64>>,
    #[serde(default)]
    pub slip: Slip,
    /// Marker spacing in particle spacings. Default 0.5.
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A prescribed rigid-body motion shared by one or more walls. Give a
/// `table`, or `translation` and/or `rotation` (sines, which add). At time
/// t a wall point x₀ moves to `pivot + d(t) + R(θ(t)) (x₀ − pivot)`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Names of the walls that move together as one rigid body.
    pub walls: Vec<String>,
    /// Sinusoidal translation.
    #[serde(default)]
    pub translation: Option<SineTranslation>,
    /// Sinusoidal rotation about `pivot` (and `axis` in 3D).
    #[serde(default)]
    pub rotation: Option<SineRotation>,
    /// Time table of displacement (and angle), interpolated C¹.
    #[serde(default)]
    pub table: Option<MotionTable>,
    /// Centre of rotation [m]. Required with a rotation or an angle column.
    #[serde(default)]
    pub pivot: Option<Vec<f64>>,
    /// Rotation axis (3D only; any length). In 2D rotation is about the
    /// pivot point, counter-clockwise for positive angles.
    #[serde(default)]
    pub axis: Option<Vec<f64>>,
}

/// `d(t) = ramp(t) · amplitude · sin(2π t / period + phase)`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineTranslation {
    /// Amplitude vector [m], `dim` components.
    pub amplitude: Vec<f64>,
    /// Period [s].
    pub period: f64,
    /// Phase [degrees]. Default 0 (starts at zero displacement).
    #[serde(default)]
    pub phase_deg: f64,
    /// Ramp-up time [s]: the amplitude rises smoothly from 0 to 1
    /// (10s³ − 15s⁴ + 6s⁵, s = t/ramp), so the wall starts at rest.
    /// Default 0 (full amplitude at once).
    #[serde(default)]
    pub ramp: f64,
}

/// `θ(t) = ramp(t) · amplitude · sin(2π t / period + phase)`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineRotation {
    /// Amplitude [degrees].
    pub amplitude_deg: f64,
    /// Period [s].
    pub period: f64,
    /// Phase [degrees]. Default 0.
    #[serde(default)]
    pub phase_deg: f64,
    /// Ramp-up time [s]. Default 0.
    #[serde(default)]
    pub ramp: f64,
}

/// A motion history: rows of `time, d_1 .. d_dim[, angle_deg]`, from a CSV
/// `file` (relative to the case file; a first line that is not numbers is
/// a header) or inline `rows`. Before the first time the first row holds;
/// after the last, the last.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionTable {
    #[serde(default)]
    pub file: Option<String>,
    #[serde(default)]
    pub rows: Vec<Vec<f64>>,
}

/// An axis-aligned box wall.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxWall {
    /// Name used in messages and output. Default: "wall N".
    #[serde(default)]
    pub name: String,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Faces without markers (e.g. `[Top]` for an open tank). Default none.
    #[serde(default)]
    pub open: Vec<BoxFace>,
    /// Container (`Inside`, default) or obstacle (`Outside`).
    #[serde(default)]
    pub fluid: Side,
    /// Velocity condition for viscosity. Default `FreeSlip`.
    #[serde(default)]
    pub slip: Slip,
    /// Marker spacing in particle spacings. Default 0.5.
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A closed polygon wall (2D).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonWall {
    #[serde(default)]
    pub name: String,
    pub points: Vec<(f64, f64)>,
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A polyline wall (2D): straight segments through `points`. Markers at
/// most `marker_spacing` apart on every segment; convex vertices (as seen
/// from the fluid) are rounded by one marker, open ends get none.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolylineWall {
    #[serde(default)]
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Join the last point to the first. Default false.
    #[serde(default)]
    pub closed: bool,
    /// Open: `Left` or `Right` of travel (required). Closed: `Inside`
    /// (default) or `Outside`.
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A circular arc wall (2D) from angle `start` to `end` in degrees
/// (counter-clockwise from +x; `end < start` runs clockwise), at most one
/// full turn.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArcWall {
    #[serde(default)]
    pub name: String,
    pub centre: Vec<f64>,
    pub radius: f64,
    pub start: f64,
    pub end: f64,
    /// `Inside` (the centre side, default), `Outside`, or `Left`/`Right`
    /// of travel from `start` to `end`.
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A circle wall (2D): a round tank (`Inside`) or a cylinder in cross-flow
/// (`Outside`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleWall {
    #[serde(default)]
    pub name: String,
    pub centre: Vec<f64>,
    pub radius: f64,
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A triangle-mesh wall (3D) from an STL file, ASCII or binary. Each
/// vertex is mapped `x ↦ scale·x + translate`. `Inside`/`Outside` need a
/// closed, consistently oriented mesh and orient the normals from its
/// enclosed volume (the file's global orientation does not matter); an open
/// mesh takes `fluid: Normals`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StlWall {
    #[serde(default)]
    pub name: String,
    /// Path of the STL file, relative to the case file's directory.
    pub file: String,
    /// Scale factor (e.g. 0.001 for a mesh in millimetres). Default 1.
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Translation [m] after scaling. Default none.
    #[serde(default)]
    pub translate: Option<Vec<f64>>,
    /// Reverse every triangle (for `fluid: Normals`). Default false.
    #[serde(default)]
    pub flip_normals: bool,
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

fn default_scale() -> f64 {
    1.0
}

/// A finite cylinder wall (3D) from `base` along `axis` for `length`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderWall {
    #[serde(default)]
    pub name: String,
    pub base: Vec<f64>,
    /// Direction of the axis (normalised). Default vertical `[0, 0, 1]`.
    #[serde(default)]
    pub axis: Option<Vec<f64>>,
    pub radius: f64,
    pub length: f64,
    /// Ends without markers: `Bottom` (the end at `base`) and/or `Top`.
    /// Default none (both ends closed).
    #[serde(default)]
    pub open: Vec<BoxFace>,
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

/// A sphere wall (3D).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereWall {
    #[serde(default)]
    pub name: String,
    pub centre: Vec<f64>,
    pub radius: f64,
    #[serde(default)]
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    #[serde(default = "default_marker_spacing")]
    pub marker_spacing: f64,
}

fn default_marker_spacing() -> f64 {
    0.5
}

/// A block of fluid: the lattice of the case spacing, aligned with the
/// block's lower corner, filling `[min, max]`.
///
/// With `inside: "name"` the block fills the inside of that closed wall
/// (polygon, closed polyline, circle, sphere, cylinder, closed STL mesh,
/// box), clipped to `[min, max]` when given (either may be left out: the
/// wall's bounding box is used), below `level` when given; lattice points
/// closer than half a spacing to any wall are left out (the clearance a box
/// fill gives a flat wall), as are points inside obstacles. `level` also
/// works without `inside`, as an upper bound on the last coordinate.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSpec {
    /// Lower corner; the lattice is aligned with it. Required without
    /// `inside`.
    #[serde(default)]
    pub min: Option<Vec<f64>>,
    /// Upper corner. Required without `inside`.
    #[serde(default)]
    pub max: Option<Vec<f64>>,
    /// Name of a closed wall whose inside is filled. Default none.
    #[serde(default)]
    pub inside: Option<String>,
    /// Free-surface height: particles fill up to this value of the last
    /// coordinate (y in 2D, z in 3D), with the rounding of `max`. Default none.
    #[serde(default)]
    pub level: Option<f64>,
    /// Initial velocity [m/s]. Default at rest.
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// A top that is not flat: e.g.
    /// `surface: Some(Cosine(amplitude: 0.01, wavelength: 2.0, phase: 0.0))`.
    /// Default none (the flat top `max`).
    #[serde(default)]
    pub surface: Option<SurfaceSpec>,
    /// With `inside`: make the fill conform to the wall (a layer of
    /// particles half a spacing from it, relaxed into the lattice), so a
    /// wall that does not follow the lattice leaves no gaps that read as
    /// free surface (`geometry::wall_layer`). Default false: the plain
    /// lattice cut at half a spacing, which the shipped cases and papers
    /// were run with.
    #[serde(default)]
    pub wall_layer: bool,
}

/// The initial shape of a fluid block's top (see `geometry::surface`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub enum SurfaceSpec {
    /// `η(x) = amplitude · cos(2π x / wavelength + phase)` above the block's
    /// `max` along the vertical axis, `x` the first coordinate (absolute).
    /// The lattice is not cut but displaced by the divergence-free field of
    /// the linear standing wave of that shape, so the number density stays
    /// at n0 to first order in the amplitude and the bottom stays flat. The
    /// horizontal displacement vanishes where `2π x / wavelength + phase`
    /// is a multiple of π: put tank walls there (a crest or a trough).
    ///
    /// `time_phase` (ωt₀, radians, default 0) starts the standing wave at
    /// that point of its cycle: the displacement is scaled by cos ωt₀ and
    /// the particles move with −ω sin ωt₀ times it (the block's `velocity`
    /// added), ω² = g k tanh(k h) with the block's height h. Default 0:
    /// displaced, at rest. `time_phase: 1.5707963` starts from a flat
    /// lattice with the wave's whole energy kinetic, the left end moving
    /// down, so a run can tell the wave from its displaced start.
    Cosine {
        amplitude: f64,
        wavelength: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        time_phase: f64,
    },
}

/// MPS model options. The defaults given below are those of `preset:
/// Classic`; the case's `preset` sets `gradient`, `wall_pressure`,
/// `source`, `compressibility_form`, `shifting`, `surface_shifting`, `collision`,
/// `surface_radius`, `surface_pressure` and `depth_target` (and
/// `time.scheme`) where the case does not name them (`case::preset`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpsSpec {
    /// Influence radius of number density and gradient, in spacings.
    /// Default 3.1: in the 2D hydrostatic tank it cuts the bottom-pressure
    /// noise from ≈15 % to ≈1 % of ρgH against 2.1 (Koshizuka & Oka 1996),
    /// and halves the spurious velocities (see the README's defaults table).
    pub re_density: f64,
    /// Influence radius of the Laplacian (PPE, viscosity), in spacings.
    /// Default 2.1: one radius for every operator keeps a single cell size
    /// and ~13 (2D) / ~33 (3D) PPE entries per row; K&O used 4.0.
    pub re_laplacian: f64,
    /// Free surface when `n* < beta n0`. Default 0.97 (Koshizuka & Oka).
    pub surface_beta: f64,
    /// Radius (in spacings) of the number density the free-surface test
    /// uses. Default none: `re_density`. The second row below a flat
    /// surface has n/n0 = 0.918 (2D) / 0.929 (3D) at 3.1 l0, below β, so
    /// two rows get P = 0 until the surface compresses; at 2.1 l0 it has
    /// 0.992 / 0.997 and only the top row is surface.
    pub surface_radius: Option<f64>,
    /// Neighbour-count criterion: with a value `c`, a particle is also
    /// free surface when it has fewer than `c` times the lattice neighbour
    /// count (mirrors included). The count is an integer, so unlike the
    /// density it does not flicker when a surface particle sinks slightly.
    /// Default none (density criterion only).
    pub surface_count: Option<f64>,
    /// Free-surface pressure at the estimated surface instead of `P = 0` at
    /// the flagged particles' centres (`mps::free_surface`): each flagged
    /// particle's distance to the surface from its density deficit
    /// (averaged over its surface neighbours) and its Dirichlet pressure
    /// extrapolated over that distance with ρ g along the outward normal;
    /// optionally a scan test for particles with water or a wall beyond
    /// them (off: it made the still tanks blow up). Enable with
    /// `surface_pressure: Some((max_depth: 2.0))`, or with the top row's
    /// half spacing for every flagged particle, `Some((fixed_depth:
    /// Some(0.5)))`, which a moving surface needs (the deficit's distance
    /// blows up the standing wave, `tests/surface_pressure_waves.rs`).
    /// Default none (`P = 0` at the centres): it fixes the pressure offset
    /// of the corrected gradient's still tanks, not their spurious flow
    /// (`papers/near_wall_flow/`).
    pub surface_pressure: Option<SurfacePressureSpec>,
    /// Collision model; `None` to switch off. Default distance 0.85
    /// spacings, restitution 0.2: mirrors take part, so a particle closer
    /// than 0.425 l0 to a wall meets its own image. With `MinPressure`, at
    /// 0.5 the dam-break tip skimmed the floor and was thrown out at the
    /// corner impact (a/80). With the `Corrected` gradient use 0.5: at 0.85
    /// it kicks pairs in ordinary disordered water and seeds spurious flow
    /// (see `papers/near_wall_flow/`).
    pub collision: Option<CollisionSpec>,
    /// Pressure-gradient model. Default `MinPressure` (Koshizuka & Oka),
    /// which makes the square fill lattice shear-unstable in still water
    /// (spurious speeds ≈ 0.1 sqrt(gH)). `Corrected` is exact for linear
    /// pressure on any arrangement; with `wall_pressure: Hydrostatic`,
    /// `shifting: Some(10.0)` and a 0.5 collision distance it keeps the 2D
    /// box tank at ≈ 1 % of sqrt(gH) for 10 s, but is not yet the default:
    /// in the 3D box tank the bottom pressure is 9.8 % low, and in the 2D
    /// circular tank the water churns (see the README).
    pub gradient: GradientModel,
    /// The mixed sources' velocity divergence: `Difference` (default) or
    /// `Corrected`, premultiplied by the `Corrected` gradient's
    /// corrective matrix (`mps::params::DivergenceModel`). Needs `Mixed`
    /// or `MixedRelaxation`.
    pub divergence: DivergenceModel,
    /// Set negative PPE pressures to zero. Default true.
    pub clamp_negative_pressure: bool,
    /// Include the mirror of `i` itself in the PPE diagonal (the source
    /// report's printed form). Default false; see `mps::ppe`.
    pub ppe_self_mirror: bool,
    /// PPE source term. Default `Mixed(gamma: 0.01)`. Also
    /// `MixedRelaxation(time: T)` (the mixed source with its density part
    /// relaxing over T seconds, γ = Δt/T: use it to lower the time step
    /// without raising the spurious speed; `MixedRelaxation(time: T,
    /// max_gamma: 0.075)` caps γ for coarse runs), `Density` (Koshizuka & Oka
    /// 1996), `HigherOrder` (Khayyer & Gotoh 2009) and `ErrorCompensating`
    /// (Khayyer & Gotoh 2011); see `mps::params::SourceTerm` for the
    /// equations.
    pub source: crate::mps::params::SourceTerm,
    /// Pressure of mirror images in the gradient: `Mirror` (default, the
    /// real particle's: ∂P/∂n = 0 at walls) or `Hydrostatic` (corrected
    /// to the image's depth, ∂P/∂n = ρ g·n, so the wall rows feel the exact
    /// hydrostatic gradient; the fix for flow along walls in still water).
    pub wall_pressure: crate::mps::params::WallPressure,
    /// Quasi-compressibility α [1/Pa]: `α ρ/Δt²` on the PPE's diagonal
    /// keeps it regular for water cut off from the free surface. Default
    /// 1e-8.
    pub compressibility: f64,
    /// What α multiplies: `Pressure` (Classic; Tanaka & Masunaga 2010, a
    /// compressible fluid: still water compresses by `α P/γ` in number
    /// density, so a column at rest sinks) or `Increment` (the pressure's
    /// change over the step: the same regularity, no compression at rest;
    /// the wave preset's); see `mps::params::CompressibilityForm`.
    pub compressibility_form: crate::mps::params::CompressibilityForm,
    /// Particle shifting coefficient `A` (see `mps::shifting`): after each
    /// step particles move by `−A l0 |u| Δt ∇C` toward uniform spacing
    /// (not at all near the free surface, unless `surface_shifting` is
    /// set; at most 0.1 l0). Default none
    /// (off). With the `Corrected` gradient in the 2D still tank, shifting
    /// scaled by the speed relative to the neighbours with A = 5 keeps the
    /// water quiet for 8 s before disorder grows; A = 10 keeps it under
    /// 1 % of sqrt(gH) for 10 s and the standing wave's decay at 0.18 % per
    /// period. At most 50. Stronger shifting holds off the standing wave's
    /// sub-surface zigzag at L/l0 = 100 (A = 15 or 20: under 0.01 l0 to
    /// 10 s, against 0.12 l0 at 10 s with A = 10; A = 15 delays it by
    /// about 6 s, not for good) but costs decay (0.32 and 0.55 % per
    /// period against 0.20 %, `papers/smoothing_damping/`). With the
    /// standing wave's midpoint set (the depth target, `MixedRelaxation(
    /// time: 0.032)`) it is the other way round: A = 20 keeps the
    /// L/l0 = 160 and 200 waves at their own speed for 12 s, where with
    /// A = 10 they churn from 6–8 s (0.44, 0.15, 0.05 % per period at
    /// L/l0 = 100, 160, 200 over 12 s, but 0.49 and 0.50 at 120 and 140:
    /// a late loss sets in later the finer the run, which is the time
    /// step shrinking with l0: at Courant 0.1 the loss per period is
    /// steady, 0.07–0.19 % at L/l0 = 80 to 160); but with `preset:
    /// Wave` it stirs the still turned square and circle more (0.45
    /// against 0.34 and 0.080 against 0.055 sqrt(gH)).
    pub shifting: Option<f64>,
    /// Tangential shifting of the free-surface particles, coefficient `A_s`
    /// (needs `shifting`): each flagged particle moves along the surface by
    /// `−A_s l0 |u − ū| Δt (I − n̂n̂) ∇C_s`, where `C_s` sums only the
    /// other surface particles (`mps::shifting`). Default none (off: the
    /// surface row is not shifted at all). Without it the surface row of
    /// the standing wave pairs up and churns the water from about 10 s at
    /// L/l0 = 100; with `Some(10.0)` it stays at the wave's own orbital
    /// speed for 20 s (`papers/smoothing_damping/`).
    pub surface_shifting: Option<f64>,
    /// The mixed source's density part restores, under the free surface,
    /// the number density of a particle at its depth below a flat surface
    /// (`f(d) n0`, the depth from the flagged neighbours' positions,
    /// `mps::density_target`) instead of `n0`, so the surface band is not
    /// squeezed. Next to a wall it is kept only as far as the wall is
    /// normal to the surface (`mps::density_target`, "Walls"). Default
    /// false. Needs `Mixed` or `MixedRelaxation`. With
    /// `time.scheme: Midpoint` and `MixedRelaxation(time: 0.032)` the
    /// standing wave decays −0.04, 0.64 and −0.05 % per period at L/l0 =
    /// 50, 100, 200 with its period within 0.25 %, and the 3D slab runs
    /// within 0.7 % of 2D (growing 0.7 % per period); with `time: 0.064`
    /// the 3D slab's surface band lifts off from 1.2 s, and with
    /// `Mixed(gamma: 0.01)` the 2D band at L/l0 = 50 within 2 s
    /// (`papers/smoothing_damping/`).
    pub depth_target: bool,
    /// Spatial smoothing of the PPE pressure before the pressure gradient
    /// (the source report's smoothing, which damps waves: see
    /// `mps::smoothing`), e.g. `pressure_smoothing: (passes: 1, weight:
    /// 0.5)`. Default none (off). Not to be confused with
    /// `output.pressure_average`, which only changes the outputs.
    pub pressure_smoothing: Option<SmoothingSpec>,
    /// Steps between re-sorting particles by cell (memory locality).
    /// Default 25; 0 never sorts.
    pub sort_interval: usize,
}

impl Default for MpsSpec {
    fn default() -> Self {
        MpsSpec {
            re_density: 3.1,
            re_laplacian: 2.1,
            surface_beta: 0.97,
            surface_radius: None,
            surface_count: None,
            surface_pressure: None,
            collision: Some(CollisionSpec::default()),
            gradient: GradientModel::MinPressure,
            divergence: DivergenceModel::Difference,
            clamp_negative_pressure: true,
            ppe_self_mirror: false,
            sort_interval: 25,
            source: crate::mps::params::SourceTerm::Mixed { gamma: 0.01 },
            compressibility: 1e-8,
            compressibility_form: Default::default(),
            wall_pressure: crate::mps::params::WallPressure::Mirror,
            shifting: None,
            surface_shifting: None,
            depth_target: false,
            pressure_smoothing: None,
        }
    }
}

/// The surface pressure condition (`mps.surface_pressure`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfacePressureSpec {
    /// Cap on the estimated distance to the surface, in spacings. Default
    /// 2: with β = 0.97 at re = 3.1 the density test flags particles down
    /// to ≈ 1.9 l0 below a flat surface (2D and 3D half-space profiles),
    /// so the cap only bounds what a poor estimate can impose.
    pub max_depth: f64,
    /// A fixed distance to the surface, in spacings, for every flagged
    /// particle instead of the density deficit's, e.g. `Some(0.5)`: the
    /// top row's half spacing (`mps::free_surface`, "Fixed depth"; use it
    /// with `surface_radius: Some(2.1)`, which flags the top row only).
    /// `max_depth` and `average` then do nothing. Default none: the
    /// deficit's distance, which a moving surface turns into a feedback
    /// (a standing wave blew up).
    pub fixed_depth: Option<f64>,
    /// Scan test (`mps::free_surface`, step 5), e.g. `Some((radius: 3.1,
    /// reach: 1.0, half_angle: 45.0))`. Default none: every particle the
    /// density test flags is surface.
    pub scan: Option<ScanSpec>,
    /// Average each particle's distance to the surface over the surface
    /// points of its surface neighbours (`mps::free_surface::averaged_depth`).
    /// Default true.
    pub average: bool,
}

impl Default for SurfacePressureSpec {
    fn default() -> Self {
        SurfacePressureSpec {
            max_depth: 2.0,
            fixed_depth: None,
            scan: None,
            average: true,
        }
    }
}

/// A flagged particle with a neighbour (real or mirror) within `radius`
/// spacings, within `half_angle` degrees of its outward normal and at least
/// `reach` spacings out along it, is not free surface.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScanSpec {
    pub radius: f64,
    pub reach: f64,
    pub half_angle: f64,
}

impl Default for ScanSpec {
    fn default() -> Self {
        ScanSpec {
            radius: 3.1,
            reach: 1.0,
            half_angle: 45.0,
        }
    }
}

/// Pressure smoothing strength (`mps.pressure_smoothing`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmoothingSpec {
    /// Passes per step. Default 1.
    pub passes: u32,
    /// Weight `s` of the neighbour average in each pass, in (0, 1]: the
    /// new pressure is `(1 − s) P_i + s ⟨P⟩_i`. Default 0.5.
    pub weight: f64,
}

impl Default for SmoothingSpec {
    fn default() -> Self {
        SmoothingSpec {
            passes: 1,
            weight: 0.5,
        }
    }
}

/// Collision model parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionSpec {
    /// Pairs closer than this (in spacings) collide. Default 0.85.
    pub distance: f64,
    /// Restitution coefficient. Default 0.2.
    pub restitution: f64,
    /// How a particle's several contacts in one step add up: `Summed`
    /// (default, every pair's impulse in full) or `Shared` (each divided
    /// by the pair's mean contact count; needed with restitution near 1,
    /// see `mps::params::Contacts`).
    pub contacts: Contacts,
}

impl Default for CollisionSpec {
    fn default() -> Self {
        CollisionSpec {
            distance: 0.85,
            restitution: 0.2,
            contacts: Contacts::Summed,
        }
    }
}

/// Time control.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// End time [s].
    pub end: f64,
    /// Courant number: `dt ≤ courant · l0 / max|u|`. Default 0.2.
    #[serde(default = "default_courant")]
    pub courant: f64,
    /// Largest time step [s]. Default `courant · l0 / sqrt(2 g H)` with H
    /// the fluid height: the free-fall speed scale of the case.
    #[serde(default)]
    pub max_dt: Option<f64>,
    /// Where the step solves the pressure: `Predictor` (Koshizuka & Oka,
    /// at `xⁿ + Δt u*`; default) or `Midpoint` (at `xⁿ + Δt/2 u*`,
    /// drift–kick–drift), which removes the predictor's wave damping of
    /// `2π² Δt / T` per period (`mps::params::TimeScheme`). `Midpoint`
    /// needs `mps.source` `Mixed` or `MixedRelaxation`.
    #[serde(default)]
    pub scheme: crate::mps::params::TimeScheme,
}

fn default_courant() -> f64 {
    0.2
}

/// Output control.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Simulated time between frames and probe rows [s]. Default end/50.
    pub interval: Option<f64>,
    /// Write VTK particle frames. Default true.
    pub vtk: bool,
    /// Probes written to `probes.csv`.
    pub probes: Vec<ProbeSpec>,
    /// Time window [s] over which `Pressure` probes are averaged: each is
    /// then sampled every step and `probes.csv` holds the mean over the
    /// last `pressure_average` seconds (time-weighted, trapezoidal; over a
    /// shorter span at the start). Default none: the instantaneous value
    /// at the output time. This changes what is reported, not the flow;
    /// `mps.pressure_smoothing` changes the flow.
    pub pressure_average: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            interval: None,
            vtk: true,
            probes: Vec::new(),
            pressure_average: None,
        }
    }
}

/// A probe: one column of `probes.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum ProbeSpec {
    /// Pressure at a point [Pa]: the average of fluid particles' pressure
    /// within `radius` spacings (default 2), weighted by `1 − r/radius`.
    ///
    /// With `wall: Some("tank")` the point is carried by that wall's motion
    /// (a gauge fixed to a moving tank).
    Pressure {
        name: String,
        point: Vec<f64>,
        #[serde(default = "default_probe_radius")]
        radius: f64,
        #[serde(default)]
        wall: Option<String>,
    },
    /// Water height [m] at a horizontal position (`dim − 1` coordinates):
    /// the top of the highest fluid particle within one spacing
    /// horizontally (its centre + l0/2).
    /// With `wall: Some("tank")` the position is that of the floor point
    /// `(at, 0)` carried by the wall's motion.
    WaterHeight {
        name: String,
        at: Vec<f64>,
        #[serde(default)]
        wall: Option<String>,
    },
    /// Leading edge along `axis` [m]: the largest coordinate among fluid
    /// particles, + l0/2. With `below`, only particles whose vertical
    /// coordinate is below it count (a surge front along the floor).
    Front {
        name: String,
        #[serde(default)]
        axis: usize,
        #[serde(default)]
        below: Option<f64>,
    },
    /// Largest fluid particle speed [m/s] at the output time: the spurious
    /// motion of water that should be at rest, the sloshing speed of a wave.
    MaxSpeed { name: String },
    /// Kinetic energy of the fluid particles [J; J per metre of depth in
    /// 2D], `Σ ½ ρ l0^D |u_i|²`. A standing or sloshing wave's energy is all
    /// kinetic when its surface is flat, so the decay of this signal's
    /// oscillation measures the wave's damping over the whole fluid, with
    /// no gauge placement in it (the study metric `EnergyDecayFit`).
    KineticEnergy { name: String },
    /// Mechanical energy of the fluid particles [J; J per metre of depth
    /// in 2D], `Σ ρ l0^D (½ |u_i|² − g·x_i)`: kinetic plus potential,
    /// from the origin. Without inflow or moving walls it can only fall
    /// (viscosity and the collision model dissipate), so a rise is energy
    /// the scheme made (`tests/energy.rs`). Particles removed at the
    /// domain's edge take theirs with them (the summary's
    /// `removed_particles`).
    MechanicalEnergy { name: String },
    /// The mechanical energy one part of the step has changed since the
    /// start [J; J per metre of depth in 2D]: `by` is `Viscosity`,
    /// `Gravity` (the gravity kick with the drifts: its time integration
    /// error), `Pressure` (the pressure kick), `Collision`, `Shifting` or
    /// `Walls` (particles put back inside a wall). One probe per part
    /// wanted; together they add up to the change of `MechanicalEnergy`,
    /// so they tell which part damps a wave (`mps::energy_ledger`). Any
    /// of them costs about nine sums over the particles per step.
    EnergyWork {
        name: String,
        by: crate::mps::energy_ledger::Mechanism,
    },
    /// Amplitude [m] of a standing wave's linear mode `mode` (default 1)
    /// along the first axis in a tank spanning `x: [left, right]` with its
    /// floor at `bottom` and still depth `depth`: φ = cos k(x − left)
    /// cosh k(y − bottom), k = mode π / (right − left). The surface's part
    /// a_e comes from where the water is (2 depth × the mean of cos k(x −
    /// left) over the fluid particles), its motion's part a_v from the
    /// particle velocities' projection on ∇φ, as the linear wave's a
    /// sin ωt (ω² = g k tanh k·depth); the probe is √(a_e² + a_v²). For
    /// the linear wave that is its amplitude at every instant, so its
    /// decay per period is read off without crests or a fit of the
    /// oscillation, period by period, and what the wave gives to other
    /// modes or to noise does not count as amplitude. In 3D the mode is
    /// uniform across the other horizontal axis.
    ModeAmplitude {
        name: String,
        x: Vec<f64>,
        bottom: f64,
        depth: f64,
        #[serde(default = "default_mode")]
        mode: u32,
    },
}

fn default_mode() -> u32 {
    1
}

fn default_probe_radius() -> f64 {
    2.0
}

/// An explicit domain box.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Stop the run (an error naming the particle, the last good state
    /// written) when a particle leaves the box, instead of removing it.
    /// Default false.
    #[serde(default)]
    pub stop_on_exit: bool,
}
