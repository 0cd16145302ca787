//! Memory estimate of a run, from what the solver actually stores: per
//! particle, the particle arrays, the last-good-state backup, the cell grid
//! index, the PPE matrix (one entry per Laplacian neighbour, 12 bytes each)
//! and its AMG hierarchy (measured at ≈ 0.6× the fine matrix for these
//! Laplacians), and the per-step work arrays (u*, ∇P, n*, flags); per wall
//! marker, its position, normal, area and part and its place in the marker
//! grid. Not counted: the mirror frames of near-wall particles (up to
//! 24 D² + 8 bytes each, e.g. 224 B in 3D, for the particles within reach
//! of a wall) and the allocator's slack; the benchmark
//! (`benches/mps_throughput.rs`) measures the real peak.

use super::params::MpsParams;

/// Estimated bytes per fluid particle.
pub fn estimate_bytes_per_particle<const D: usize>(p: &MpsParams<D>) -> f64 {
    let vec = (D * 8) as f64;
    let particle = 2.0 * vec + 8.0 + 8.0 + 1.0 + 8.0;
    let backup = particle;
    let grid = 4.0 + vec;
    let matrix_row = (p.kl.count0 as f64 + 1.0) * 12.0 + 8.0;
    let amg = 0.6 * matrix_row;
    let work = 2.0 * vec + 8.0 + 16.0 + 8.0 * 6.0; // u*, ∇P, n*, (n, count), Krylov vectors
    particle + backup + grid + matrix_row + amg + work
}

/// Estimated bytes per wall marker of walls at rest (moving walls add a
/// velocity and an acceleration, plates their sidedness).
pub fn estimate_bytes_per_marker<const D: usize>() -> f64 {
    let vec = (D * 8) as f64;
    // position, normal, area, part; the marker grid's sorted copy and index
    2.0 * vec + 8.0 + 2.0 + vec + 4.0
}
