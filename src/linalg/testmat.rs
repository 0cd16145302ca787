//! Synthetic PPE matrices for tests and benchmarks: what the MPS assembler
//! will produce, without the rest of the solver.
//!
//! A lattice of particles (spacing 1) in a D-dimensional box, each point
//! moved by a deterministic pseudo-random jitter; kernel weights
//! w(r) = re/r - 1 for neighbours within re; the top layer (last coordinate)
//! is free surface, so those rows are identity rows (Dirichlet P = 0) and
//! their columns are dropped from the other rows; near the wall x = -0.5
//! mirror-particle weights are added to the near-wall rows only, which makes
//! the matrix non-symmetric the way the real wall terms do. Other walls are
//! plain truncation (Neumann-like, zero row sums).

use super::csr::CsrMatrix;
use super::LinalgError;

/// Tiny 64-bit LCG (Knuth's MMIX constants): reproducible without a `rand`
/// dependency; statistical quality is irrelevant for jitter and rhs.
#[derive(Debug, Clone)]
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Self {
        let mut g = Self(seed ^ 0x5DEE_CE66_D1CE_4E5B);
        g.next_f64();
        g
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-1, 1).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

/// Particle positions and their free-surface flags.
#[derive(Debug, Clone)]
pub struct Cloud<const D: usize> {
    pub points: Vec<[f64; D]>,
    pub dirichlet: Vec<bool>,
}

/// How to turn a cloud into a PPE matrix.
#[derive(Debug, Clone, Copy)]
pub struct PpeParams {
    /// Kernel radius in spacings.
    pub re: f64,
    /// Add one-sided mirror weights near the wall x = -0.5 (non-symmetric).
    pub wall_mirror: bool,
    /// Extra positive diagonal (weak compressibility), relative to the
    /// row's weight sum.
    pub compressibility: f64,
}

impl Default for PpeParams {
    fn default() -> Self {
        Self {
            re: 2.1,
            wall_mirror: true,
            compressibility: 0.0,
        }
    }
}

/// Lattice `dims[0] x ... x dims[D-1]`, spacing 1, each coordinate moved by
/// `jitter * U(-1, 1)`. Index order is lexicographic with the first
/// coordinate fastest. The top layer (last coordinate = dims[D-1] - 1) is
/// Dirichlet.
pub fn perturbed_lattice<const D: usize>(dims: [usize; D], jitter: f64, seed: u64) -> Cloud<D> {
    let n: usize = dims.iter().product();
    let mut g = Lcg::new(seed);
    let mut points = Vec::with_capacity(n);
    let mut dirichlet = Vec::with_capacity(n);
    for k in 0..n {
        let mut rest = k;
        let mut p = [0.0; D];
        let mut top = false;
        for d in 0..D {
            let idx = rest % dims[d];
            rest /= dims[d];
            p[d] = idx as f64 + jitter * g.symmetric();
            if d == D - 1 {
                top = idx + 1 == dims[d];
            }
        }
        points.push(p);
        dirichlet.push(top);
    }
    Cloud { points, dirichlet }
}

impl<const D: usize> Cloud<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud is empty.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The same particles moved by `amount * U(-1, 1)` per coordinate (one
    /// "time step" of motion); free-surface flags unchanged.
    pub fn moved(&self, amount: f64, seed: u64) -> Self {
        let mut g = Lcg::new(seed);
        let points = self
            .points
            .iter()
            .map(|p| {
                let mut q = *p;
                for c in q.iter_mut() {
                    *c += amount * g.symmetric();
                }
                q
            })
            .collect();
        Self {
            points,
            dirichlet: self.dirichlet.clone(),
        }
    }

    /// Random right-hand side in [-1, 1) on fluid rows, 0 on Dirichlet rows
    /// (the PPE source term is noisy like this: it is a density deviation).
    pub fn rhs(&self, seed: u64) -> Vec<f64> {
        let mut g = Lcg::new(seed);
        self.dirichlet
            .iter()
            .map(|&d| {
                let v = g.symmetric();
                if d {
                    0.0
                } else {
                    v
                }
            })
            .collect()
    }

    /// Assembles the PPE-like matrix (rows in parallel, in the row-sum form
    /// the real assembler uses: see [`CsrMatrix::from_row_sums`]).
    pub fn ppe_matrix(&self, prm: &PpeParams) -> Result<CsrMatrix, LinalgError> {
        let grid = CellGrid::new(&self.points, prm.re);
        CsrMatrix::from_row_sums(self.len(), self.len(), |i, cols, vals| {
            let row_sum = self.ppe_row(&grid, prm, i, cols, vals);
            cols.push(i as u32);
            vals.push(row_sum);
        })
    }

    /// The same matrix as `(row, column, value)` triplets in double
    /// precision, unrounded: the reference the stored matrix is judged by.
    pub fn ppe_triplets(&self, prm: &PpeParams) -> Vec<(usize, usize, f64)> {
        let grid = CellGrid::new(&self.points, prm.re);
        let mut out = Vec::new();
        let (mut cols, mut vals) = (Vec::new(), Vec::new());
        for i in 0..self.len() {
            cols.clear();
            vals.clear();
            let row_sum = self.ppe_row(&grid, prm, i, &mut cols, &mut vals);
            let off: f64 = vals.iter().sum();
            out.extend(cols.iter().zip(&vals).map(|(&j, &x)| (i, j as usize, x)));
            out.push((i, i, row_sum - off));
        }
        out
    }

    /// Pushes row `i`'s off-diagonal entries and returns what the row sums
    /// to: the weights of Dirichlet neighbours (known zero pressure) and
    /// the compressibility; a Dirichlet row is the unit row.
    fn ppe_row(
        &self,
        grid: &CellGrid<D>,
        prm: &PpeParams,
        i: usize,
        cols: &mut Vec<u32>,
        vals: &mut Vec<f64>,
    ) -> f64 {
        if self.dirichlet[i] {
            return 1.0;
        }
        let (re, wall) = (prm.re, -0.5);
        let xi = &self.points[i];
        let near_wall = prm.wall_mirror && xi[0] - wall < 1.5;
        let mut diag = 0.0;
        let mut dirichlet_weight = 0.0;
        grid.for_neighbours(&self.points, xi, |j| {
            if j == i {
                return;
            }
            let xj = &self.points[j];
            let r = dist(xi, xj, None);
            if r >= re {
                return;
            }
            let mut w = re / r - 1.0;
            if near_wall {
                // Mirror image of j across the wall carries P_j.
                let rm = dist(xi, xj, Some(wall));
                if rm < re {
                    w += re / rm - 1.0;
                }
            }
            diag += w;
            if self.dirichlet[j] {
                dirichlet_weight += w;
            } else {
                cols.push(j as u32);
                vals.push(-w);
            }
        });
        dirichlet_weight + diag * prm.compressibility
    }
}

/// |a - b|, or |a - mirror(b)| with mirror across x_0 = wall.
fn dist<const D: usize>(a: &[f64; D], b: &[f64; D], wall: Option<f64>) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let bd = match (d, wall) {
            (0, Some(w)) => 2.0 * w - b[0],
            _ => b[d],
        };
        s += (a[d] - bd) * (a[d] - bd);
    }
    s.sqrt()
}

/// Uniform cell list with cell size re: neighbours lie in the 3^D cells
/// around a point's cell.
struct CellGrid<const D: usize> {
    lo: [f64; D],
    h: f64,
    n: [usize; D],
    start: Vec<usize>,
    items: Vec<usize>,
}

impl<const D: usize> CellGrid<D> {
    fn new(points: &[[f64; D]], h: f64) -> Self {
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for p in points {
            for d in 0..D {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let mut n = [1usize; D];
        for d in 0..D {
            if points.is_empty() {
                lo[d] = 0.0;
            } else {
                n[d] = ((hi[d] - lo[d]) / h).floor() as usize + 1;
            }
        }
        let mut g = Self {
            lo,
            h,
            n,
            start: Vec::new(),
            items: Vec::new(),
        };
        let n_cells: usize = n.iter().product();
        let cell: Vec<usize> = points.iter().map(|p| g.cell_of(p)).collect();
        let mut start = vec![0usize; n_cells + 1];
        for &c in &cell {
            start[c + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut next = start.clone();
        let mut items = vec![0usize; points.len()];
        for (i, &c) in cell.iter().enumerate() {
            items[next[c]] = i;
            next[c] += 1;
        }
        g.start = start;
        g.items = items;
        g
    }

    fn coord(&self, p: &[f64; D], d: usize) -> usize {
        (((p[d] - self.lo[d]) / self.h).floor().max(0.0) as usize).min(self.n[d] - 1)
    }

    fn cell_of(&self, p: &[f64; D]) -> usize {
        let mut c = 0;
        for d in (0..D).rev() {
            c = c * self.n[d] + self.coord(p, d);
        }
        c
    }

    /// Calls `f(j)` for every point in the cells around `p` (in a fixed
    /// order, so row assembly is deterministic).
    fn for_neighbours(&self, _points: &[[f64; D]], p: &[f64; D], mut f: impl FnMut(usize)) {
        let base: [usize; D] = std::array::from_fn(|d| self.coord(p, d));
        let total = 3usize.pow(D as u32);
        'cells: for code in 0..total {
            let mut rest = code;
            let mut c = 0usize;
            let mut stride = 1usize;
            for (d, &bd) in base.iter().enumerate() {
                let off = rest % 3;
                rest /= 3;
                let k = bd + off;
                if k == 0 || k > self.n[d] {
                    continue 'cells;
                }
                c += (k - 1) * stride;
                stride *= self.n[d];
            }
            for &j in &self.items[self.start[c]..self.start[c + 1]] {
                f(j);
            }
        }
    }
}
