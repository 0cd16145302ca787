//! The once-inverted boundary map. With constant elements the boundary
//! integral equation at collocation node i reads
//!   ½ φ_i + Σ_j H_ij φ_j = Σ_j G_ij q_j,   q = ∂φ/∂n (n out of the fluid),
//! G_ij = ∫ G N_j, H_ij = ∫ ∂G/∂n_y N_j (N_j: node j's shape function, the
//! indicator of its panel for constant elements). On Dirichlet nodes φ is
//! known and q unknown, on Neumann nodes the reverse; moving unknowns left
//! gives A x = B y with x, y both indexed by node. The boundary never moves, so
//! M = A⁻¹ B is built once (one LU, one multi-right-hand-side solve) and a
//! time step is the mat-vec x = M y.

use super::boundary::Boundary;
use super::dimension::BemDimension;
use super::memory::{check_fits, MemoryEstimate};
use super::panel::Shape;
use crate::dim::Dim;
use faer::prelude::*;
use rayon::prelude::*;

/// Column-major N×N system A (unknowns) and B (knowns).
pub struct System {
    pub n: usize,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

/// Assembles A and B row by row in parallel (row i: the equation at node i;
/// each panel adds its G and ∂G/∂n moments to the columns of its nodes),
/// then transposes both in place to the column-major layout faer and
/// [`BoundaryMap::apply`] use.
pub fn assemble<const D: usize>(boundary: &Boundary<D>) -> System
where
    Dim<D>: BemDimension<D>,
{
    let n = boundary.len();
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n * n];
    let dirichlet: Vec<bool> = (0..n).map(|j| boundary.kind(j).is_dirichlet()).collect();
    // Blocks of R rows: each panel is read once per block (not once per row),
    // which keeps the panel list in cache at large N.
    const R: usize = 32;
    a.par_chunks_mut(n * R)
        .zip(b.par_chunks_mut(n * R))
        .enumerate()
        .for_each(|(blk, (ablk, bblk))| {
            let r0 = blk * R;
            let rows = ablk.len() / n;
            // ablk collects H, bblk collects G; split by column kind afterwards.
            for (p, shape) in boundary.panels.iter().zip(&boundary.shapes) {
                for r in 0..rows {
                    let i = r0 + r;
                    let x = &boundary.nodes[i].position;
                    let (arow, brow) =
                        (&mut ablk[r * n..(r + 1) * n], &mut bblk[r * n..(r + 1) * n]);
                    // A node on a flat panel sees it edge-on: the principal
                    // value of ∂G/∂n is exactly zero. Decided by topology, not
                    // by testing the computed height against a tolerance:
                    // rounding can push a point on the panel just off its
                    // plane, and the atan2 of the angle formulas then jumps
                    // by π (±½ on the diagonal).
                    let on_panel = match *shape {
                        Shape::Constant { node } => node == i,
                        Shape::Linear { nodes, .. } => nodes.contains(&i),
                    };
                    let g = <Dim<D>>::single_layer(x, p);
                    let h = if on_panel {
                        0.0
                    } else {
                        <Dim<D>>::double_layer(x, p)
                    };
                    match *shape {
                        Shape::Constant { node } => {
                            arow[node] += h;
                            brow[node] += g;
                        }
                        Shape::Linear {
                            nodes: [na, nb],
                            s: [sa, sb],
                        } => {
                            let [g1, mut h1] = <Dim<D>>::linear_moments(x, p).unwrap_or([0.0, 0.0]);
                            if on_panel {
                                h1 = 0.0;
                            }
                            let d = sb - sa;
                            arow[na] += (sb * h - h1) / d;
                            arow[nb] += (h1 - sa * h) / d;
                            brow[na] += (sb * g - g1) / d;
                            brow[nb] += (g1 - sa * g) / d;
                        }
                    }
                }
            }
            for r in 0..rows {
                let (arow, brow) = (&mut ablk[r * n..(r + 1) * n], &mut bblk[r * n..(r + 1) * n]);
                // Free term ½: every node is a smooth point (panel interior or
                // a vertex between collinear panels).
                arow[r0 + r] += 0.5;
                for j in 0..n {
                    let (h, g) = (arow[j], brow[j]);
                    (arow[j], brow[j]) = if dirichlet[j] { (-g, -h) } else { (h, g) };
                }
            }
        });
    transpose_in_place(&mut a, n);
    transpose_in_place(&mut b, n);
    System { n, a, b }
}

/// Square in-place transpose (row-major to column-major), in 64×64 tiles so
/// that both tiles of a swapped pair stay in cache (a naive loop misses the
/// cache on every element and costs seconds at N = 8000).
fn transpose_in_place(m: &mut [f64], n: usize) {
    const T: usize = 64;
    for bi in (0..n).step_by(T) {
        for bj in (bi..n).step_by(T) {
            for i in bi..(bi + T).min(n) {
                let j0 = if bi == bj { i + 1 } else { bj };
                for j in j0..(bj + T).min(n) {
                    m.swap(i * n + j, j * n + i);
                }
            }
        }
    }
}

/// M = A⁻¹ B for a fixed boundary: a mat-vec gives every unknown.
pub struct BoundaryMap {
    n: usize,
    /// Column-major map.
    m: Vec<f64>,
}

/// Timings of the one-off build, for reports and the bench.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct BuildTimes {
    pub assemble_s: f64,
    pub factor_s: f64,
    pub solve_s: f64,
}

impl BoundaryMap {
    /// Assembles, factors once and solves for all right-hand sides.
    /// Refuses boundaries that would not fit in memory.
    pub fn build<const D: usize>(
        boundary: &Boundary<D>,
        limit_gib: Option<f64>,
    ) -> anyhow::Result<(Self, BuildTimes)>
    where
        Dim<D>: BemDimension<D>,
    {
        check_fits(&MemoryEstimate::new(boundary.len()), limit_gib)?;
        let t0 = std::time::Instant::now();
        let system = assemble(boundary);
        let assemble_s = t0.elapsed().as_secs_f64();
        let (map, mut times) = Self::from_system(system)?;
        times.assemble_s = assemble_s;
        Ok((map, times))
    }

    /// Factors A once and turns B into M = A⁻¹ B in place (A is dropped
    /// after factoring, so the peak is three N×N matrices).
    pub fn from_system(system: System) -> anyhow::Result<(Self, BuildTimes)> {
        let System { n, a, mut b } = system;
        let t1 = std::time::Instant::now();
        let lu = MatRef::from_column_major_slice(&a, n, n).partial_piv_lu();
        drop(a);
        let t2 = std::time::Instant::now();
        lu.solve_in_place(MatMut::from_column_major_slice_mut(&mut b, n, n));
        let t3 = std::time::Instant::now();
        if b.iter().any(|v| !v.is_finite()) {
            anyhow::bail!("the boundary system is singular (check that the boundary is closed and the normals point out of the fluid)");
        }
        let times = BuildTimes {
            assemble_s: 0.0,
            factor_s: (t2 - t1).as_secs_f64(),
            solve_s: (t3 - t2).as_secs_f64(),
        };
        Ok((Self { n, m: b }, times))
    }

    /// A map of no unknowns: what a far field keeps once its user has
    /// copied out the only block it needs (`restrict`), so the full N²
    /// matrix is not held for the whole run.
    pub fn empty() -> Self {
        BoundaryMap {
            n: 0,
            m: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Bytes held by the map.
    pub fn bytes(&self) -> u64 {
        (self.m.len() * 8) as u64
    }

    /// unknown = M · known, per panel: `known` is φ on Dirichlet panels and
    /// ∂φ/∂n on Neumann panels; `unknown` is the other one. Parallel over
    /// row blocks; columns with zero data (walls) are skipped.
    pub fn apply(&self, known: &[f64], unknown: &mut [f64]) {
        assert_eq!(known.len(), self.n, "known data length");
        assert_eq!(unknown.len(), self.n, "unknown data length");
        const BLOCK: usize = 256;
        let n = self.n;
        unknown
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(blk, out)| {
                let r0 = blk * BLOCK;
                out.iter_mut().for_each(|v| *v = 0.0);
                for (j, &y) in known.iter().enumerate() {
                    if y == 0.0 {
                        continue;
                    }
                    let col = &self.m[j * n + r0..j * n + r0 + out.len()];
                    for (o, c) in out.iter_mut().zip(col) {
                        *o += c * y;
                    }
                }
            });
    }
}

/// The block of M a time step actually needs: the rows of the unknowns it
/// reads (free-surface and junction fluxes) and the columns of the knowns
/// that can be non-zero (free-surface and junction φ, paddle flux); wall
/// rows and columns drop out. Row-major, so each row is one dot product.
pub struct SubMap {
    rows: Vec<usize>,
    cols: Vec<usize>,
    m: Vec<f64>,
}

impl BoundaryMap {
    /// Copies out the block M[rows, cols] (node indices).
    pub fn restrict(&self, rows: &[usize], cols: &[usize]) -> SubMap {
        let n = self.n;
        let mut m = Vec::with_capacity(rows.len() * cols.len());
        for &i in rows {
            m.extend(cols.iter().map(|&j| self.m[j * n + i]));
        }
        SubMap {
            rows: rows.to_vec(),
            cols: cols.to_vec(),
            m,
        }
    }
}

impl SubMap {
    /// unknown[rows] = M[rows, cols] · known[cols] (full per-node vectors;
    /// other entries of `unknown` are left as they are). Parallel over rows.
    pub fn apply(&self, known: &[f64], unknown: &mut [f64]) {
        let y: Vec<f64> = self.cols.iter().map(|&j| known[j]).collect();
        let nc = self.cols.len();
        let out: Vec<f64> = self
            .m
            .par_chunks(nc.max(1))
            .map(|row| row.iter().zip(&y).map(|(a, b)| a * b).sum())
            .collect();
        for (&i, v) in self.rows.iter().zip(out) {
            unknown[i] = v;
        }
    }

    /// Bytes held by the block.
    pub fn bytes(&self) -> u64 {
        (self.m.len() * 8) as u64
    }
}

/// The per-step alternative the map replaces: factor A and solve, every time.
pub fn dense_solve_once(system: &System, known: &[f64]) -> Vec<f64> {
    let n = system.n;
    let lu = MatRef::from_column_major_slice(&system.a, n, n).partial_piv_lu();
    let bmat = MatRef::from_column_major_slice(&system.b, n, n);
    let y = ColRef::from_slice(known);
    let mut rhs = Mat::<f64>::zeros(n, 1);
    rhs.col_mut(0).copy_from(bmat * y);
    lu.solve_in_place(rhs.as_mut());
    (0..n).map(|i| rhs[(i, 0)]).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn tiled_transpose_is_a_transpose() {
        for n in [1, 5, 64, 130] {
            let mut m: Vec<f64> = (0..n * n).map(|k| k as f64).collect();
            super::transpose_in_place(&mut m, n);
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(m[j * n + i], (i * n + j) as f64);
                }
            }
        }
    }
}
