//! Compressed sparse row matrix: the one storage format of the PPE.
//!
//! Rows are owned unknowns; columns past `n_rows` are halo copies (MPI build).
//! Column indices are `u32` because the matrix streams through memory once per
//! matvec and the index array is a third of that traffic; 4 billion columns per
//! rank is far beyond any particle count we run.
//!
//! Off-diagonal entries are **stored in single precision** ([`Entry`] =
//! `f32`), diagonal entries to double precision (a single-precision value
//! plus a single-precision remainder, `diag_lo`), and every product is
//! computed in double precision. Why the split:
//! - The PPE's off-diagonal entries are kernel weights of particle
//!   distances. Rounding them (relative 6e-8) gives the Laplacian of an
//!   arrangement with slightly different weights, a change far below what
//!   one time step makes, and the solver solves that stored matrix to its
//!   tolerance, so the rounding is not an iteration error.
//! - The diagonal must stay consistent with them: a PPE row sums to zero
//!   (the Laplacian of a constant) plus small extra terms, and an error ε in
//!   the diagonal alone acts as a spurious source ε·d·P. On a particle
//!   lattice every row rounds alike, so that error is coherent and grows with
//!   the PPE's conditioning, ~ε (H/l0)²: 1 % of the pressure at 400 rows of
//!   depth in f32. Builders of such rows use [`RowForm::RowSum`], which
//!   stores the diagonal as the exact (f64) negative sum of the *stored*
//!   off-diagonal entries plus the row's own extra terms.
//!
//! `tests/linalg_entry_precision.rs` checks both claims on a PPE-like
//! matrix. The values were the largest array of the step (8 of the 12 bytes
//! per stored entry); in f32 a 2D particle costs ≈ 65 B less at the peak, a
//! 3D particle ≈ 175 B.

use rayon::prelude::*;

use super::LinalgError;

/// Rows handled by one rayon task. Large enough that task overhead is small
/// next to the work, small enough that 2 threads still balance on N = 2k.
pub(crate) const ROW_BLOCK: usize = 1024;

/// Storage type of matrix entries (see the module doc). Builders push `f64`
/// values and get them rounded once, on storage.
pub type Entry = f32;

/// What a row builder's `(i, i)` value means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowForm {
    /// The diagonal entry as pushed (to double precision).
    AsPushed,
    /// The pushed `(i, i)` value is the row's sum: the stored diagonal is
    /// that minus the sum of the stored (rounded) off-diagonal entries, so
    /// the stored row sums exactly to it. Every row must push an `(i, i)`.
    RowSum,
}

/// Blocks per thread in one wave of [`CsrMatrix::from_rows_in`]: enough for
/// rayon to balance uneven rows, few enough that a wave is a small part of
/// the matrix.
const WAVE_BLOCKS_PER_THREAD: usize = 4;

/// Square-ish sparse matrix in CSR form. Invariants (checked by
/// [`CsrMatrix::validate`], kept by every constructor here): `row_ptr` has
/// `n_rows + 1` non-decreasing entries starting at 0, columns in a row are
/// strictly increasing and `< n_cols`, `values.len() == col_idx.len()`,
/// `diag_lo.len() == n_rows`.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    pub n_rows: usize,
    pub n_cols: usize,
    pub row_ptr: Vec<usize>,
    pub col_idx: Vec<u32>,
    pub values: Vec<Entry>,
    /// Per row, what the stored `(i, i)` value misses of the diagonal
    /// entry (0 where the row stores none): `a_ii = values[..] + diag_lo[i]`
    /// to double precision. Products read it (through `row_dot` and
    /// [`CsrMatrix::row_entries`]); the aggregation and smoother set-up of
    /// the multigrid preconditioner read `values` alone.
    pub diag_lo: Vec<Entry>,
}

/// Output of one block of rows, concatenated in block order afterwards so the
/// result does not depend on which thread built which block.
struct Block<T> {
    lens: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<Entry>,
    lo: Vec<Entry>,
    /// What the row calls returned, in row order.
    out: Vec<T>,
}

impl CsrMatrix {
    /// Builds a matrix row by row in parallel. `row(i, cols, vals)` pushes the
    /// entries of row `i` (any order, duplicates allowed: they are summed). The
    /// result is deterministic: each row depends only on its closure call, and
    /// blocks are joined in row order whatever the thread count.
    ///
    /// Returns an error if a column index is `>= n_cols` or the two pushed
    /// vectors differ in length.
    pub fn from_rows<F>(n_rows: usize, n_cols: usize, row: F) -> Result<Self, LinalgError>
    where
        F: Fn(usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
    {
        Self::from_rows_with(n_rows, n_cols, || (), |_: &mut (), i, c, v| row(i, c, v))
    }

    /// Like [`CsrMatrix::from_rows`] with a per-task scratch state `S` (made by
    /// `init`), for row builders that need a work array, e.g. sparse products.
    pub fn from_rows_with<S, I, F>(
        n_rows: usize,
        n_cols: usize,
        init: I,
        row: F,
    ) -> Result<Self, LinalgError>
    where
        I: Fn() -> S + Sync,
        F: Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
    {
        Self::from_rows_with_output(n_rows, n_cols, init, row).map(|(a, _)| a)
    }

    /// Like [`CsrMatrix::from_rows_with`], collecting what each row call
    /// returns as well (in row order): a caller whose row walk also computes
    /// per-row quantities (the PPE rows and the number density come from one
    /// neighbour walk) gets both without a second walk.
    pub fn from_rows_with_output<S, T, I, F>(
        n_rows: usize,
        n_cols: usize,
        init: I,
        row: F,
    ) -> Result<(Self, Vec<T>), LinalgError>
    where
        T: Send,
        I: Fn() -> S + Sync,
        F: Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) -> T + Sync,
    {
        Self::from_rows_in(Self::zeros(0, 0), n_rows, n_cols, init, row)
    }

    /// [`CsrMatrix::from_rows`] for rows in [`RowForm::RowSum`] form.
    pub fn from_row_sums<F>(n_rows: usize, n_cols: usize, row: F) -> Result<Self, LinalgError>
    where
        F: Fn(usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
    {
        Self::build(
            Self::zeros(0, 0),
            n_rows,
            n_cols,
            RowForm::RowSum,
            || (),
            |_: &mut (), i, c, v| row(i, c, v),
        )
        .map(|(a, _)| a)
    }

    /// [`CsrMatrix::from_rows_with_output`] writing into the arrays of
    /// `storage` (its contents are discarded, its capacity reused): a time
    /// loop hands back the previous step's matrix, so the largest arrays of
    /// the step are neither freed nor allocated again.
    ///
    /// Rows are built in waves of a few blocks per thread and each wave is
    /// appended before the next starts, so besides the result only one
    /// wave's rows exist at a time. (Joining all blocks at the end held the
    /// matrix twice, the step's memory peak.)
    pub fn from_rows_in<S, T, I, F>(
        storage: CsrMatrix,
        n_rows: usize,
        n_cols: usize,
        init: I,
        row: F,
    ) -> Result<(Self, Vec<T>), LinalgError>
    where
        T: Send,
        I: Fn() -> S + Sync,
        F: Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) -> T + Sync,
    {
        Self::build(storage, n_rows, n_cols, RowForm::AsPushed, init, row)
    }

    /// [`CsrMatrix::from_rows_in`] with rows in the given [`RowForm`].
    pub fn build<S, T, I, F>(
        storage: CsrMatrix,
        n_rows: usize,
        n_cols: usize,
        form: RowForm,
        init: I,
        row: F,
    ) -> Result<(Self, Vec<T>), LinalgError>
    where
        T: Send,
        I: Fn() -> S + Sync,
        F: Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) -> T + Sync,
    {
        if n_cols > u32::MAX as usize {
            return Err(LinalgError::TooLarge(n_cols));
        }
        let CsrMatrix {
            n_rows: stored_rows,
            mut row_ptr,
            mut col_idx,
            mut values,
            mut diag_lo,
            ..
        } = storage;
        // Entries per row of the reused matrix (the previous step's): each
        // block's buffers start at that size instead of growing by
        // doubling, which copied every block's entries about twice more.
        let per_row = col_idx.capacity().div_ceil(stored_rows.max(1));
        row_ptr.clear();
        col_idx.clear();
        values.clear();
        diag_lo.clear();
        row_ptr.reserve(n_rows + 1);
        diag_lo.reserve(n_rows);
        row_ptr.push(0);
        let mut out = Vec::with_capacity(n_rows);
        let n_blocks = n_rows.div_ceil(ROW_BLOCK);
        let wave = WAVE_BLOCKS_PER_THREAD * rayon::current_num_threads();
        let build_block = |(state, pairs): &mut (S, Vec<(u32, f64)>), b: usize| {
            let lo = b * ROW_BLOCK;
            let hi = (lo + ROW_BLOCK).min(n_rows);
            let mut blk = Block {
                lens: Vec::with_capacity(hi - lo),
                cols: Vec::with_capacity((hi - lo) * per_row),
                vals: Vec::with_capacity((hi - lo) * per_row),
                lo: Vec::with_capacity(hi - lo),
                out: Vec::with_capacity(hi - lo),
            };
            let (mut c, mut v) = (Vec::new(), Vec::new());
            for i in lo..hi {
                c.clear();
                v.clear();
                blk.out.push(row(state, i, &mut c, &mut v));
                if c.len() != v.len() {
                    return Err(LinalgError::Build(format!(
                        "row {i}: {} columns but {} values",
                        c.len(),
                        v.len()
                    )));
                }
                let before = blk.cols.len();
                let diag = push_sorted_row(i, &c, &v, pairs, &mut blk.cols, &mut blk.vals);
                let lo_i = match (diag, form) {
                    (None, RowForm::AsPushed) => 0.0,
                    (None, RowForm::RowSum) => {
                        return Err(LinalgError::Build(format!(
                            "row {i}: a row-sum row needs its (i, i) entry"
                        )));
                    }
                    (Some((k, exact)), _) => {
                        let exact = match form {
                            RowForm::AsPushed => exact,
                            RowForm::RowSum => {
                                let off: f64 = blk.vals[before..]
                                    .iter()
                                    .enumerate()
                                    .filter(|&(m, _)| before + m != k)
                                    .map(|(_, &x)| f64::from(x))
                                    .sum();
                                exact - off
                            }
                        };
                        let hi32 = exact as Entry;
                        blk.vals[k] = hi32;
                        (exact - f64::from(hi32)) as Entry
                    }
                };
                blk.lo.push(lo_i);
                if let Some(&last) = blk.cols.last() {
                    if blk.cols.len() > before && last as usize >= n_cols {
                        return Err(LinalgError::Build(format!(
                            "row {i}: column {last} out of range (n_cols = {n_cols})"
                        )));
                    }
                }
                blk.lens.push(blk.cols.len() - before);
            }
            Ok(blk)
        };
        let mut first = 0;
        while first < n_blocks {
            let last = (first + wave).min(n_blocks);
            let blocks: Vec<Result<Block<T>, LinalgError>> = (first..last)
                .into_par_iter()
                .map_init(|| (init(), Vec::<(u32, f64)>::new()), build_block)
                .collect();
            for b in blocks {
                let b = b?;
                let mut nnz = col_idx.len();
                for l in &b.lens {
                    nnz += l;
                    row_ptr.push(nnz);
                }
                col_idx.extend_from_slice(&b.cols);
                values.extend_from_slice(&b.vals);
                diag_lo.extend_from_slice(&b.lo);
                out.extend(b.out);
            }
            first = last;
        }
        Ok((
            Self {
                n_rows,
                n_cols,
                row_ptr,
                col_idx,
                values,
                diag_lo,
            },
            out,
        ))
    }

    /// Keeps, in place, the entries `(i, j)` for which `keep(i, j)` holds
    /// and replaces row `i` by the unit row `e_i` where `unit(i)` holds
    /// One sequential pass over the entries, no second matrix; a unit row
    /// needs at least one stored entry to overwrite (an error otherwise).
    pub fn retain_rows(
        &mut self,
        unit: impl Fn(usize) -> bool,
        keep: impl Fn(usize, usize) -> bool,
    ) -> Result<(), LinalgError> {
        // Checked before anything moves, so an error leaves the matrix intact.
        if let Some(i) =
            (0..self.n_rows).find(|&i| unit(i) && self.row_ptr[i + 1] == self.row_ptr[i])
        {
            return Err(LinalgError::Build(format!(
                "row {i}: an empty row cannot become a unit row in place"
            )));
        }
        let mut w = 0;
        let mut start = 0;
        for i in 0..self.n_rows {
            let end = self.row_ptr[i + 1];
            if unit(i) {
                self.col_idx[w] = i as u32;
                self.values[w] = 1.0;
                self.diag_lo[i] = 0.0;
                w += 1;
            } else {
                for k in start..end {
                    let j = self.col_idx[k] as usize;
                    if keep(i, j) {
                        self.col_idx[w] = j as u32;
                        self.values[w] = self.values[k];
                        w += 1;
                    } else if j == i {
                        self.diag_lo[i] = 0.0;
                    }
                }
            }
            start = end;
            self.row_ptr[i + 1] = w;
        }
        self.col_idx.truncate(w);
        self.values.truncate(w);
        Ok(())
    }

    /// Builds from (row, col, value) triplets; duplicates are summed.
    pub fn from_triplets(
        n_rows: usize,
        n_cols: usize,
        triplets: &[(usize, usize, f64)],
    ) -> Result<Self, LinalgError> {
        let mut per_row: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n_rows];
        for &(i, j, v) in triplets {
            if i >= n_rows || j >= n_cols {
                return Err(LinalgError::Build(format!(
                    "triplet ({i}, {j}) outside {n_rows} x {n_cols}"
                )));
            }
            per_row[i].push((j as u32, v));
        }
        Self::from_rows(n_rows, n_cols, |i, c, v| {
            for &(j, x) in &per_row[i] {
                c.push(j);
                v.push(x);
            }
        })
    }

    /// The zero matrix: no stored entries.
    pub fn zeros(n_rows: usize, n_cols: usize) -> Self {
        Self {
            n_rows,
            n_cols,
            row_ptr: vec![0; n_rows + 1],
            col_idx: Vec::new(),
            values: Vec::new(),
            diag_lo: vec![0.0; n_rows],
        }
    }

    /// Identity matrix of size n.
    pub fn identity(n: usize) -> Self {
        Self {
            n_rows: n,
            n_cols: n,
            row_ptr: (0..=n).collect(),
            col_idx: (0..n as u32).collect(),
            values: vec![1.0; n],
            diag_lo: vec![0.0; n],
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.col_idx.len()
    }

    /// Row `i`'s entries in double precision (the diagonal entry with its
    /// remainder): what a copy of the matrix into another layout must take.
    pub fn row_entries(&self, i: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let (c, v) = self.row(i);
        let lo = f64::from(self.diag_lo[i]);
        c.iter().zip(v).map(move |(&j, &x)| {
            let x = f64::from(x);
            (j, if j as usize == i { x + lo } else { x })
        })
    }

    /// The first `n` rows (columns kept), in place.
    pub fn truncate_rows(&mut self, n: usize) {
        let n = n.min(self.n_rows);
        self.row_ptr.truncate(n + 1);
        let nnz = self.row_ptr[n];
        self.col_idx.truncate(nnz);
        self.values.truncate(nnz);
        self.diag_lo.truncate(n);
        self.n_rows = n;
    }

    /// Columns and stored values of row `i` (the diagonal without its
    /// remainder `diag_lo[i]`; see [`CsrMatrix::row_entries`]).
    #[inline]
    pub fn row(&self, i: usize) -> (&[u32], &[Entry]) {
        let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
        (&self.col_idx[lo..hi], &self.values[lo..hi])
    }

    /// Checks the structural invariants (for matrices assembled by hand).
    pub fn validate(&self) -> Result<(), LinalgError> {
        let bad = |m: String| Err(LinalgError::Build(m));
        if self.row_ptr.len() != self.n_rows + 1 || self.row_ptr.first() != Some(&0) {
            return bad("row_ptr must have n_rows + 1 entries starting at 0".into());
        }
        if self.col_idx.len() != self.values.len() || self.row_ptr[self.n_rows] != self.nnz() {
            return bad("row_ptr, col_idx and values disagree on nnz".into());
        }
        if self.diag_lo.len() != self.n_rows {
            return bad("diag_lo must have n_rows entries".into());
        }
        for i in 0..self.n_rows {
            if self.row_ptr[i] > self.row_ptr[i + 1] {
                return bad(format!("row_ptr decreases at row {i}"));
            }
            let (c, _) = self.row(i);
            if c.windows(2).any(|w| w[0] >= w[1]) {
                return bad(format!("row {i}: columns not strictly increasing"));
            }
            if c.last().is_some_and(|&j| j as usize >= self.n_cols) {
                return bad(format!("row {i}: column out of range"));
            }
        }
        Ok(())
    }

    /// y = A x. `x` has `n_cols` entries (owned then halo), `y` has `n_rows`.
    /// Each row is an independent, sequential sum, so the result does not
    /// depend on the thread count.
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.n_cols, "matvec: x has wrong length");
        assert_eq!(y.len(), self.n_rows, "matvec: y has wrong length");
        y.par_chunks_mut(ROW_BLOCK).enumerate().for_each(|(b, yb)| {
            let lo = b * ROW_BLOCK;
            for (k, yi) in yb.iter_mut().enumerate() {
                *yi = self.row_dot(lo + k, x);
            }
        });
    }

    /// y += A x (the multigrid prolongation-and-correct step).
    pub fn matvec_add(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.n_cols, "matvec_add: x has wrong length");
        assert_eq!(y.len(), self.n_rows, "matvec_add: y has wrong length");
        y.par_chunks_mut(ROW_BLOCK).enumerate().for_each(|(b, yb)| {
            let lo = b * ROW_BLOCK;
            for (k, yi) in yb.iter_mut().enumerate() {
                *yi += self.row_dot(lo + k, x);
            }
        });
    }

    /// r = b - A x, fused so the matrix and vectors stream through once.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        assert_eq!(x.len(), self.n_cols, "residual: x has wrong length");
        assert_eq!(b.len(), self.n_rows, "residual: b has wrong length");
        assert_eq!(r.len(), self.n_rows, "residual: r has wrong length");
        r.par_chunks_mut(ROW_BLOCK)
            .enumerate()
            .for_each(|(blk, rb)| {
                let lo = blk * ROW_BLOCK;
                for (k, ri) in rb.iter_mut().enumerate() {
                    *ri = b[lo + k] - self.row_dot(lo + k, x);
                }
            });
    }

    /// Row `i` times `x`.
    #[inline(always)]
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (c, v) = self.row(i);
        // Four independent partial sums: one running sum makes every
        // multiply-add wait for the previous add (a 4-cycle latency chain),
        // which was the whole cost of the PPE mat-vec (rows of 10–30
        // entries). The summation order is fixed per row, so results stay
        // identical across thread counts. Inlined into the row loops: rows
        // are so short that a call per row and its set-up were a third of
        // the mat-vec.
        let mut s = [0.0; 4];
        let mut cs = c.chunks_exact(4);
        let mut vs = v.chunks_exact(4);
        for (cj, va) in (&mut cs).zip(&mut vs) {
            for k in 0..4 {
                s[k] += f64::from(va[k]) * x[cj[k] as usize];
            }
        }
        for (&j, &a) in cs.remainder().iter().zip(vs.remainder()) {
            s[0] += f64::from(a) * x[j as usize];
        }
        // The diagonal's remainder (0 in rectangular matrices, whose x may
        // be shorter than the row count).
        let lo = self.diag_lo[i];
        if lo != 0.0 {
            s[1] += f64::from(lo) * x[i];
        }
        (s[0] + s[1]) + (s[2] + s[3])
    }

    /// The diagonal (0 where a row stores none).
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n_rows)
            .into_par_iter()
            .with_min_len(ROW_BLOCK)
            .map(|i| self.diag_entry(i).unwrap_or(0.0))
            .collect()
    }

    /// The stored diagonal entry of row `i`, if any (binary search: rows are
    /// sorted).
    #[inline]
    pub fn diag_entry(&self, i: usize) -> Option<f64> {
        let (c, v) = self.row(i);
        c.binary_search(&(i as u32))
            .ok()
            .map(|k| f64::from(v[k]) + f64::from(self.diag_lo[i]))
    }

    /// Transpose (n_cols x n_rows). Sequential counting sort: O(nnz), and the
    /// entries of each output row come out in increasing column order.
    pub fn transpose(&self) -> Self {
        let mut counts = vec![0usize; self.n_cols + 1];
        for &j in &self.col_idx {
            counts[j as usize + 1] += 1;
        }
        for k in 0..self.n_cols {
            counts[k + 1] += counts[k];
        }
        let row_ptr = counts.clone();
        let mut next = counts;
        let mut col_idx = vec![0u32; self.nnz()];
        let mut values: Vec<Entry> = vec![0.0; self.nnz()];
        // (i, i) stays (i, i): its remainder carries over.
        let mut diag_lo = vec![0.0; self.n_cols];
        let m = self.n_rows.min(self.n_cols);
        diag_lo[..m].copy_from_slice(&self.diag_lo[..m]);
        for i in 0..self.n_rows {
            let (c, v) = self.row(i);
            for (&j, &a) in c.iter().zip(v) {
                let p = next[j as usize];
                col_idx[p] = i as u32;
                values[p] = a;
                next[j as usize] += 1;
            }
        }
        Self {
            n_rows: self.n_cols,
            n_cols: self.n_rows,
            row_ptr,
            col_idx,
            values,
            diag_lo,
        }
    }

    /// Sparse product `self * other` (Gustavson, rows in parallel; each output
    /// row sums in a fixed order, so the product is deterministic).
    pub fn matmul(&self, other: &CsrMatrix) -> Result<Self, LinalgError> {
        if self.n_cols != other.n_rows {
            return Err(LinalgError::Dimension(format!(
                "matmul: {} x {} times {} x {}",
                self.n_rows, self.n_cols, other.n_rows, other.n_cols
            )));
        }
        let m = other.n_cols;
        Self::from_rows_with(
            self.n_rows,
            m,
            || RowAccumulator::new(m),
            |acc, i, cols, vals| {
                for (k, a) in self.row_entries(i) {
                    for (j, b) in other.row_entries(k as usize) {
                        acc.add(cols, j, a * b);
                    }
                }
                acc.emit_sorted(cols, vals);
            },
        )
    }

    /// The Galerkin product `R A P`, one output row at a time straight from
    /// the three factors (`Σ_i Σ_j r_Ii a_ij p_jK`). Forming `A P` first
    /// and then `R (A P)` does fewer multiplications, but `A P` has as many
    /// rows as `A` and more entries: it was the memory peak of the time step
    /// at every AMG rebuild.
    pub fn galerkin(r: &CsrMatrix, a: &CsrMatrix, p: &CsrMatrix) -> Result<Self, LinalgError> {
        if r.n_cols != a.n_rows || a.n_cols != p.n_rows {
            return Err(LinalgError::Dimension(format!(
                "galerkin: {} x {} times {} x {} times {} x {}",
                r.n_rows, r.n_cols, a.n_rows, a.n_cols, p.n_rows, p.n_cols
            )));
        }
        let m = p.n_cols;
        Self::from_rows_with(
            r.n_rows,
            m,
            || RowAccumulator::new(m),
            |acc, row, cols, vals| {
                for (i, r_i) in r.row_entries(row) {
                    for (j, a_ij) in a.row_entries(i as usize) {
                        let w = r_i * a_ij;
                        for (k, p_jk) in p.row_entries(j as usize) {
                            acc.add(cols, k, w * p_jk);
                        }
                    }
                }
                acc.emit_sorted(cols, vals);
            },
        )
    }
}

/// Sums the entries of one output row of a sparse product by column: a
/// dense slot table over the output columns (reset after each row, so its
/// cost is the row's entries, not its width) and the sums.
struct RowAccumulator {
    /// `slot[j]` = position of column j in this row's sums, or `usize::MAX`.
    slot: Vec<usize>,
    sums: Vec<f64>,
}

impl RowAccumulator {
    fn new(n_cols: usize) -> Self {
        Self {
            slot: vec![usize::MAX; n_cols],
            sums: Vec::new(),
        }
    }

    /// Adds `x` to column `j`, recording a new column in `cols`.
    #[inline]
    fn add(&mut self, cols: &mut Vec<u32>, j: u32, x: f64) {
        let s = &mut self.slot[j as usize];
        if *s == usize::MAX {
            *s = cols.len();
            cols.push(j);
            self.sums.push(x);
        } else {
            self.sums[*s] += x;
        }
    }

    /// Sorts the row's columns and pushes their sums in that order (so the
    /// builder skips its own sort), leaving the accumulator empty.
    fn emit_sorted(&mut self, cols: &mut [u32], vals: &mut Vec<f64>) {
        cols.sort_unstable();
        for &j in cols.iter() {
            let s = &mut self.slot[j as usize];
            vals.push(self.sums[*s]);
            *s = usize::MAX;
        }
        self.sums.clear();
    }
}

/// Sorts one row by column, sums duplicates and appends it. Rows are short
/// (tens of entries), so a small sort per row is cheap.
/// Duplicates are summed in f64 and rounded once. Returns where row `i`'s
/// `(i, i)` entry went and its unrounded value, if the row has one.
fn push_sorted_row(
    i: usize,
    c: &[u32],
    v: &[f64],
    pairs: &mut Vec<(u32, f64)>,
    out_c: &mut Vec<u32>,
    out_v: &mut Vec<Entry>,
) -> Option<(usize, f64)> {
    let mut diag = None;
    if c.windows(2).all(|w| w[0] < w[1]) {
        let start = out_c.len();
        out_c.extend_from_slice(c);
        out_v.extend(v.iter().map(|&x| x as Entry));
        if let Ok(k) = c.binary_search(&(i as u32)) {
            diag = Some((start + k, v[k]));
        }
        return diag;
    }
    // Sorted but for the last entry, which is new: how the PPE rows come
    // (neighbours in cell order, which after a re-sort by cell is index
    // order, and the diagonal pushed last). Inserting it is what the sort
    // below would produce, without sorting.
    if let Some((&last, head)) = c.split_last() {
        if head.windows(2).all(|w| w[0] < w[1]) {
            if let Err(k) = head.binary_search(&last) {
                let start = out_c.len();
                let (vh, vl) = (&v[..head.len()], v[head.len()]);
                out_c.extend_from_slice(&head[..k]);
                out_c.push(last);
                out_c.extend_from_slice(&head[k..]);
                out_v.extend(vh[..k].iter().map(|&x| x as Entry));
                out_v.push(vl as Entry);
                out_v.extend(vh[k..].iter().map(|&x| x as Entry));
                let col = i as u32;
                if last == col {
                    diag = Some((start + k, vl));
                } else if let Ok(m) = head.binary_search(&col) {
                    let at = if m < k { m } else { m + 1 };
                    diag = Some((start + at, vh[m]));
                }
                return diag;
            }
        }
    }
    push_row_by_sort(i, c, v, pairs, out_c, out_v)
}

/// [`push_sorted_row`] by a stable sort of the entries: any order,
/// duplicates summed.
fn push_row_by_sort(
    i: usize,
    c: &[u32],
    v: &[f64],
    pairs: &mut Vec<(u32, f64)>,
    out_c: &mut Vec<u32>,
    out_v: &mut Vec<Entry>,
) -> Option<(usize, f64)> {
    let mut diag = None;
    pairs.clear();
    pairs.extend(c.iter().copied().zip(v.iter().copied()));
    // Stable sort: duplicates are then summed in push order, deterministically.
    pairs.sort_by_key(|p| p.0);
    let start = out_c.len();
    let mut sum = 0.0;
    let mut close = |out_c: &[u32], out_v: &mut Vec<Entry>, sum: f64| {
        if out_c.len() > out_v.len() {
            if out_c.last() == Some(&(i as u32)) {
                diag = Some((out_v.len(), sum));
            }
            out_v.push(sum as Entry);
        }
    };
    for &(j, x) in pairs.iter() {
        if out_c.len() > start && out_c.last() == Some(&j) {
            sum += x;
        } else {
            close(out_c, out_v, sum);
            out_c.push(j);
            sum = x;
        }
    }
    close(out_c, out_v, sum);
    diag
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcuts of `push_sorted_row` (sorted rows, rows sorted but for
    /// a new last entry) give what sorting gives, bit for bit, diagonal
    /// position included; rows with duplicates or other disorder take the
    /// sort itself.
    #[test]
    fn row_shortcuts_match_the_sort() {
        let mut seed = 7u64;
        let mut next = |m: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % m
        };
        let mut pairs = Vec::new();
        for trial in 0..4000 {
            let len = 1 + next(20) as usize;
            let i = next(40) as usize;
            let mut c: Vec<u32> = (0..len).map(|_| next(40) as u32).collect();
            match trial % 4 {
                // Sorted, unique.
                0 => {
                    c.sort_unstable();
                    c.dedup();
                }
                // Sorted, unique, then the diagonal (the PPE rows).
                1 => {
                    c.sort_unstable();
                    c.dedup();
                    c.retain(|&j| j as usize != i);
                    c.push(i as u32);
                }
                // Sorted head, last entry a duplicate of one in it.
                2 => {
                    c.sort_unstable();
                    c.dedup();
                    let d = c[next(c.len() as u64) as usize];
                    c.push(d);
                }
                // Anything.
                _ => {}
            }
            let v: Vec<f64> = c.iter().map(|_| next(1000) as f64 * 0.001 - 0.4).collect();
            let (mut fc, mut fv) = (Vec::new(), Vec::new());
            let (mut sc, mut sv) = (Vec::new(), Vec::new());
            let fd = push_sorted_row(i, &c, &v, &mut pairs, &mut fc, &mut fv);
            let sd = push_row_by_sort(i, &c, &v, &mut pairs, &mut sc, &mut sv);
            assert_eq!(fc, sc, "row {c:?}");
            let bits = |x: &[Entry]| x.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fv), bits(&sv), "row {c:?}");
            assert_eq!(
                fd.map(|(k, x)| (k, x.to_bits())),
                sd.map(|(k, x)| (k, x.to_bits())),
                "row {c:?}, diagonal {i}"
            );
        }
    }
}
