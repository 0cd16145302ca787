//! The junction boundary between the particle band and the BEM far field.
//!
//! On the BEM side the junction is a fixed Dirichlet part of the far field:
//! its map is inverted once, and each step is a mat-vec over the junction
//! rows and columns (walls carry zero data). On the particle side each
//! junction node is one wall marker that moves with the far field's
//! velocity there, so the band's lower boundary follows the flow and no
//! particle crosses it.
//!
//! One step of length Δt, symplectic Euler like the particle step itself:
//!
//! 1. `φⁿ⁺¹ = φⁿ + Δt ∂φ/∂tⁿ` on the junction (`∂φ/∂tⁿ` from the last pressure);
//! 2. marker velocity `uⁿ⁺¹ = ∇φⁿ⁺¹` and acceleration `∇(∂φ/∂tⁿ)` (two
//!    mat-vecs: the map is linear, so the acceleration is the map of
//!    `∂φ/∂t`), marker position `Xⁿ⁺¹ = Xⁿ + Δt uⁿ⁺¹`;
//! 3. the particle step, whose mirrors take the markers' velocity (the
//!    kinematic condition) and, with hydrostatic mirrors, their
//!    acceleration (`∂P/∂n = ρ (g − a)·n`);
//! 4. the junction pressure `Pⁿ⁺¹` at each marker, averaged from the
//!    particles within the sampling radius and carried to the marker along
//!    `∇P = ρ (g − a)` and optionally smoothed along the junction, gives
//!    `∂φ/∂tⁿ⁺¹ = R[−P/ρ] − g z + |u|²/2` at the marker's own height and
//!    speed. R is the under-relaxation in time. This is the Lagrangian form
//!    of the dynamic condition: the marker has moved with the fluid, so its
//!    hydrostatic part is that of where it is.
//!
//! The fluid starts at rest with φ = 0 and `∂φ/∂t` = 0: the first step's
//! junction acceleration is zero, an O(Δt) start-up error in velocity.

use crate::bem::config::{BoundaryKind, FarFieldConfig};
use crate::bem::map::SubMap;
use crate::bem::{BemDimension, Boundary, FarField};
use crate::boundary::WallMarkers;
use crate::dim::{Dim, Vector};
use crate::neighbors::CellGrid;
use crate::parallel::Comm;
use anyhow::{bail, Result};

/// The fluid constants the junction conditions need.
#[derive(Debug, Clone, Copy)]
pub struct JunctionFluid {
    pub density: f64,
    /// |g|; gravity must point down the last axis.
    pub gravity: f64,
    /// Particle spacing l0 [m].
    pub spacing: f64,
    /// Still free-surface height [m] (`JunctionConfig::still_level` resolved).
    pub still_level: f64,
}

pub struct Junction<const D: usize> {
    field: FarField<D>,
    /// BEM node index of each junction node, ascending.
    nodes: Vec<usize>,
    /// Junction node k is wall marker `first_marker + k`.
    first_marker: usize,
    /// φ and ∂φ/∂t per BEM node (zero off the junction).
    phi: Vec<f64>,
    phi_t: Vec<f64>,
    /// Junction rows × junction columns of the once-inverted map.
    map: SubMap,
    flux: Vec<f64>,
    fluid: JunctionFluid,
    /// Absolute sampling radius [m].
    radius: f64,
    /// Under-relaxation of the pressure term of ∂φ/∂t
    /// (`JunctionConfig::relaxation`).
    relaxation: f64,
    smoothing: super::smoothing::JunctionSmoothing,
    /// Junction pressure per node after the last step, as sampled from
    /// the particles and smoothed along the junction.
    pub pressure: Vec<f64>,
    /// `−P/ρ` per junction node, smoothed and under-relaxed in time.
    relaxed: Vec<f64>,
}

impl<const D: usize> Junction<D>
where
    Dim<D>: BemDimension<D>,
{
    /// Builds the far field of `cfg` (its map inverted here, once) and
    /// appends one marker per junction node to `markers` as wall part
    /// `part`, with the node's normal (out of the BEM fluid, i.e. into the
    /// particle band) and weight as its area.
    pub fn new(
        cfg: &FarFieldConfig,
        markers: &mut WallMarkers<D>,
        part: u16,
        fluid: JunctionFluid,
    ) -> Result<Self> {
        for p in &cfg.parts {
            if !matches!(p.bc, BoundaryKind::Wall | BoundaryKind::Junction) {
                bail!(
                    "part `{}` has bc: {:?}; the far field of a hybrid case has Wall and Junction parts only \
                     (a BEM free surface or paddle beside the particles is not coupled yet)",
                    p.name,
                    p.bc
                );
            }
        }
        let jc = &cfg.junction;
        if !(jc.sampling_radius.is_finite() && jc.sampling_radius >= 1.0) {
            bail!(
                "junction.sampling_radius = {} must be at least 1 spacing (default 3.1)",
                jc.sampling_radius
            );
        }
        if !(jc.relaxation > 0.0 && jc.relaxation <= 1.0) {
            bail!(
                "junction.relaxation = {} must be in (0, 1] (default 0.5; 1 is no relaxation)",
                jc.relaxation
            );
        }
        if !(jc.smoothing_weight > 0.0 && jc.smoothing_weight <= 1.0) {
            bail!(
                "junction.smoothing_weight = {} must be in (0, 1] (default 0.5)",
                jc.smoothing_weight
            );
        }
        let boundary = Boundary::<D>::from_config(cfg)?;
        let nodes = boundary.nodes_of(BoundaryKind::Junction);
        if nodes.is_empty() {
            bail!("a hybrid case needs a far_field part with bc: Junction, the boundary the particles sit on");
        }
        let first_marker = markers.len();
        for &i in &nodes {
            let n = &boundary.nodes[i];
            markers.push(n.position, n.normal, n.weight, part);
        }
        markers.enable_motion();
        let smoothing = super::smoothing::JunctionSmoothing::new(&boundary, &nodes, jc);
        let mut field = FarField::new(boundary, cfg.memory_limit_gib, cfg.fit_radius)?;
        // Walls carry zero data and only junction fluxes are read: the
        // junction block is all the run needs; the full map is dropped.
        let map = field.map.restrict(&nodes, &nodes);
        field.map = crate::bem::BoundaryMap::empty();
        let n = field.boundary.len();
        Ok(Junction {
            pressure: vec![0.0; nodes.len()],
            relaxed: vec![0.0; nodes.len()],
            radius: jc.sampling_radius * fluid.spacing,
            relaxation: jc.relaxation,
            field,
            nodes,
            first_marker,
            phi: vec![0.0; n],
            phi_t: vec![0.0; n],
            map,
            flux: vec![0.0; n],
            fluid,
            smoothing,
        })
    }
}

// The per-step half of the junction: no dimension bound (see `FarField`).
impl<const D: usize> Junction<D> {
    /// Number of junction nodes (= junction markers).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The still free-surface height the dynamic condition refers to.
    pub fn still_level(&self) -> f64 {
        self.fluid.still_level
    }

    /// Height of the far field's lowest node (its bottom).
    pub fn lowest(&self) -> f64 {
        self.field
            .boundary
            .nodes
            .iter()
            .map(|n| n.position[D - 1])
            .fold(f64::INFINITY, f64::min)
    }

    /// Wall-marker indices of the junction.
    pub fn markers(&self) -> std::ops::Range<usize> {
        self.first_marker..self.first_marker + self.nodes.len()
    }

    /// Number of far-field nodes (unknowns of the BEM).
    pub fn far_field_nodes(&self) -> usize {
        self.field.boundary.len()
    }

    /// How long the map took to build (assembly, factorisation, inverse).
    pub fn build_times(&self) -> crate::bem::BuildTimes {
        self.field.build_times
    }

    /// Bytes of the junction block of the once-inverted map, the part
    /// the run keeps.
    pub fn map_bytes(&self) -> u64 {
        self.map.bytes()
    }

    /// φ on the junction nodes (in node order).
    pub fn phi(&self) -> Vec<f64> {
        self.nodes.iter().map(|&i| self.phi[i]).collect()
    }

    /// Steps 1–2 of the module doc: advances φ by Δt and places the
    /// junction markers at the step's end, with their velocity and
    /// acceleration.
    pub fn advance_markers(&mut self, markers: &mut WallMarkers<D>, dt: f64) {
        for &i in &self.nodes {
            self.phi[i] += dt * self.phi_t[i];
        }
        let phi = std::mem::take(&mut self.phi);
        let u = self.gradient(&phi);
        self.phi = phi;
        let phi_t = std::mem::take(&mut self.phi_t);
        let a = self.gradient(&phi_t);
        self.phi_t = phi_t;
        for (k, (u, a)) in u.into_iter().zip(a).enumerate() {
            let m = self.first_marker + k;
            markers.position[m] += u * dt;
            markers.velocity[m] = u;
            markers.acceleration[m] = a;
        }
    }

    /// ∇ of a potential given on the junction (zero flux on the walls), at
    /// each junction node in node order: the map gives ∂/∂n, the
    /// tangential fit the rest.
    fn gradient(&mut self, data: &[f64]) -> Vec<Vector<D>> {
        self.map.apply(data, &mut self.flux);
        let by_node = self.field.dirichlet_velocity(data, &self.flux);
        let mut out = vec![Vector::<D>::zeros(); self.nodes.len()];
        for (i, v) in by_node {
            if let Ok(k) = self.nodes.binary_search(&i) {
                out[k] = v;
            }
        }
        out
    }

    /// Step 4 of the module doc: the junction pressure from the particles
    /// (`grid` built over their current positions), then `∂φ/∂t` for the
    /// next step. Collective on several ranks: each sums over its first
    /// `owned` particles (ghosts would count twice), the sums are added
    /// over `comm`, and every rank, holding every marker, takes the same
    /// step. Fails when a junction marker has no particle within the
    /// sampling radius on its fluid side (the band has come off the
    /// junction).
    pub fn take_pressure(
        &mut self,
        pressure: &[f64],
        grid: &CellGrid<D>,
        markers: &WallMarkers<D>,
        owned: usize,
        comm: &dyn Comm,
    ) -> Result<(), String> {
        let f = self.fluid;
        let mut g = Vector::<D>::zeros();
        g[D - 1] = -f.gravity;
        let r = self.radius;
        let n = self.nodes.len();
        // Weighted sums then weights, one slot per node: one reduction.
        let mut sums = vec![0.0; 2 * n];
        for k in 0..n {
            let m = self.first_marker + k;
            let (x, normal, a) = (
                markers.position[m],
                markers.normal[m],
                markers.acceleration[m],
            );
            // ∇P = ρ (g − a): the linear momentum balance, which carries
            // each particle's pressure to the marker.
            let grad = (g - a) * f.density;
            let (mut sum, mut weight) = (0.0, 0.0);
            grid.for_each_within(&x, r, |j, d, d2| {
                if j >= owned || d.dot(&normal) <= 0.0 {
                    return;
                }
                let s = 1.0 - d2.sqrt() / r;
                let w = s * s;
                sum += w * (pressure[j] - d.dot(&grad));
                weight += w;
            });
            sums[k] = sum;
            sums[n + k] = weight;
        }
        comm.sum_f64_slice(&mut sums);
        for k in 0..n {
            let weight = sums[n + k];
            if weight <= 0.0 {
                let x = markers.position[self.first_marker + k];
                return Err(format!(
                    "junction marker at {:?} has no fluid particle within {:.3} m on its fluid side: \
                     the particle band has come off the junction (thicken the band or lower the junction)",
                    x.as_slice(),
                    r
                ));
            }
            self.pressure[k] = sums[k] / weight;
        }
        // Only the pressure term is smoothed and lagged; the marker's own
        // height and speed enter at once. The relaxation is there for the
        // exchange's added-mass loop, which runs through P alone; lagging
        // the `g z` term as well turned the smoothing's panel-scale
        // stiffness (below) into growth: the band came off the junction at
        // 13.4 s (papers/smoothing_damping/, "The hybrid's long-run
        // failure"). Smoothing P but not `g z` leaves a junction bump ζ the
        // restoring `−(1 − S) g ζ` of its panel-scale part, which the 3D
        // junction needs (smoothing the whole of ∂φ/∂t lost it at 2 s).
        self.smoothing.apply(&mut self.pressure);
        for (k, &i) in self.nodes.iter().enumerate() {
            let m = self.first_marker + k;
            let q = &mut self.relaxed[k];
            *q += self.relaxation * (-self.pressure[k] / f.density - *q);
            let z = markers.position[m][D - 1] - f.still_level;
            // Lagrangian Bernoulli: the marker moves with the fluid, so
            // Dφ/Dt = −P/ρ − g z + |u|²/2. Without the kinetic term its
            // mean, cos(2kx)-shaped under a standing wave, drove the
            // junction off its shape by 15 mm in 14 s.
            self.phi_t[i] = *q - f.gravity * z + 0.5 * markers.velocity[m].norm_squared();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::SerialComm;

    const RHO: f64 = 1000.0;
    const G: f64 = 9.81;
    const TOP: f64 = 0.5;

    /// The 2D hybrid tank's far field: a 1 × 0.25 m box, its top the
    /// junction, panels of 0.02 m.
    fn far_field() -> FarFieldConfig {
        ron::from_str(
            r#"(
                panel_size: 0.02,
                parts: [(name: "junction", bc: Junction), (name: "walls", bc: Wall)],
                shapes: [Box(lo: [0.0, 0.0], hi: [1.0, 0.25], part: "walls",
                             faces: [(face: "top", part: "junction")])],
            )"#,
        )
        .expect("far-field RON")
    }

    /// Still water over a junction whose markers have been displaced by
    /// `bump(x)`: a lattice of particles above it, hydrostatic pressure.
    /// Returns (x, ζ, ∂φ/∂t) per junction node once the relaxation has
    /// converged.
    fn exchange_over_bump(bump: impl Fn(f64) -> f64, passes: u32) -> Vec<(f64, f64, f64)> {
        let mut cfg = far_field();
        cfg.junction.smoothing_passes = passes;
        let mut markers = WallMarkers::<2>::default();
        let fluid = JunctionFluid {
            density: RHO,
            gravity: G,
            spacing: 0.02,
            still_level: TOP,
        };
        let mut j = Junction::new(&cfg, &mut markers, 0, fluid).expect("junction");
        for m in j.markers() {
            let x = markers.position[m][0];
            markers.position[m][1] += bump(x);
        }
        let (mut pos, mut p) = (Vec::new(), Vec::new());
        for i in 0..50 {
            for r in 0..12 {
                let x = 0.01 + 0.02 * i as f64;
                let y = 0.25 + 0.01 + 0.02 * r as f64 + bump(x);
                pos.push(Vector::<2>::new(x, y));
                p.push(RHO * G * (TOP - y));
            }
        }
        let mut grid = CellGrid::new(
            Vector::<2>::new(-0.1, 0.1),
            Vector::<2>::new(1.1, 0.6),
            0.062,
        );
        grid.rebuild(&pos);
        // ω = 0.5 halves the gap each time: 60 exchanges converge.
        for _ in 0..60 {
            j.take_pressure(&p, &grid, &markers, pos.len(), &SerialComm)
                .expect("exchange");
        }
        j.markers()
            .zip(&j.nodes)
            .map(|(m, &i)| {
                let x = markers.position[m][0];
                (x, bump(x), j.phi_t[i])
            })
            .collect()
    }

    /// Moving the junction markers in water at rest is a relabelling: the
    /// pressure follows the marker down the hydrostatic gradient and the
    /// `g z` term takes it back, so without smoothing `∂φ/∂t` stays
    /// uniform and the far field at rest. Smoothing acts on P alone, which
    /// leaves a displaced junction the restoring `−(1 − S) g ζ`: the whole
    /// of a panel-scale zigzag, which S removes, and almost nothing of a
    /// long bump, which S keeps (3 % at λ = 25 panels, two passes).
    #[test]
    fn a_displaced_junction_in_still_water_is_restored_at_the_panel_scale_only() {
        let zigzag = |x: f64| {
            0.002
                * if ((x / 0.02) as usize).is_multiple_of(2) {
                    1.0
                } else {
                    -1.0
                }
        };
        let long = |x: f64| 0.002 * (std::f64::consts::PI * 4.0 * x).cos();
        // ∂φ/∂t's deviation from its mean, over g ζ, at each node away
        // from the junction's ends (where the smoothing has one side).
        let restoring = |bump: &dyn Fn(f64) -> f64, passes| {
            let nodes = exchange_over_bump(bump, passes);
            let mean = nodes.iter().map(|n| n.2).sum::<f64>() / nodes.len() as f64;
            nodes
                .iter()
                .filter(|n| n.0 > 0.1 && n.0 < 0.9 && n.1.abs() > 1e-3)
                .map(|n| -(n.2 - mean) / (G * n.1))
                .collect::<Vec<f64>>()
        };
        for (name, bump) in [("zigzag", &zigzag as &dyn Fn(f64) -> f64), ("long", &long)] {
            let r = restoring(bump, 0);
            let worst = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(
                worst < 1e-7,
                "{name}, no smoothing: restoring {worst:.3e} of g ζ"
            );
        }
        let r = restoring(&zigzag, 2);
        assert!(
            r.iter().all(|&v| (v - 1.0).abs() < 1e-6),
            "zigzag, two passes: restoring {:?} of g ζ, expected 1",
            &r[..4]
        );
        let r = restoring(&long, 2);
        assert!(
            r.iter().all(|&v| v > 0.0 && v < 0.05),
            "long bump, two passes: restoring {:?} of g ζ, expected 0.03",
            &r[..4]
        );
    }
}
