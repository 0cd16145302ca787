//! A built far field: boundary, once-inverted map, and the precomputed
//! tangential-derivative rows on the Dirichlet parts (free surface and
//! junction), where the particle side needs the full velocity.

use super::boundary::Boundary;
use super::dimension::BemDimension;
use super::fit::{tangential_rows, FitRow};
use super::map::{BoundaryMap, BuildTimes};
use crate::dim::{Dim, Vector};

pub struct FarField<const D: usize> {
    pub boundary: Boundary<D>,
    pub map: BoundaryMap,
    pub build_times: BuildTimes,
    /// (panel, row) for every FreeSurface and Junction panel.
    tangential: Vec<(usize, FitRow<D>)>,
}

impl<const D: usize> FarField<D>
where
    Dim<D>: BemDimension<D>,
{
    /// Builds the map once (refusing meshes that would not fit in memory)
    /// and the tangential fits with neighbour radius `fit_radius` panel sizes.
    pub fn new(
        boundary: Boundary<D>,
        memory_limit_gib: Option<f64>,
        fit_radius: f64,
    ) -> anyhow::Result<Self> {
        let (map, build_times) = BoundaryMap::build(&boundary, memory_limit_gib)?;
        let dirichlet: Vec<usize> = (0..boundary.len())
            .filter(|&i| boundary.kind(i).is_dirichlet())
            .collect();
        let rows = tangential_rows(&boundary, &dirichlet, fit_radius)?;
        let tangential = dirichlet.into_iter().zip(rows).collect();
        Ok(Self {
            boundary,
            map,
            build_times,
            tangential,
        })
    }
}

// The per-step operations need no kernel, so no dimension bound: the
// step loop (`sim`) calls them without one.
impl<const D: usize> FarField<D> {
    /// Unknown boundary data from known data (both per panel): one mat-vec.
    pub fn solve(&self, known: &[f64], unknown: &mut [f64]) {
        self.map.apply(known, unknown);
    }

    /// Splits known/unknown per panel into φ and ∂φ/∂n per panel.
    pub fn phi_and_flux(&self, known: &[f64], unknown: &[f64]) -> (Vec<f64>, Vec<f64>) {
        (0..self.boundary.len())
            .map(|i| {
                if self.boundary.kind(i).is_dirichlet() {
                    (known[i], unknown[i])
                } else {
                    (unknown[i], known[i])
                }
            })
            .unzip()
    }

    /// Full velocity ∇φ = (∂φ/∂n) n + tangential gradient (least-squares fit
    /// of φ along the part, smoothed by the fit radius) on every
    /// FreeSurface and Junction panel.
    pub fn dirichlet_velocity(&self, phi: &[f64], flux: &[f64]) -> Vec<(usize, Vector<D>)> {
        self.tangential
            .iter()
            .map(|(i, row)| {
                (
                    *i,
                    self.boundary.nodes[*i].normal * flux[*i] + row.gradient(phi),
                )
            })
            .collect()
    }
}
