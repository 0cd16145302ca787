//! Single-precision storage of matrix entries (`linalg::csr`): what it does
//! to the solution of a PPE-like system.
//!
//! The reference is the same system assembled and solved in double
//! precision (faer's sparse LU on the unrounded triplets). The stored
//! matrix is solved exactly too (`solve_direct`), so any difference is the
//! storage's, not an iteration error. The source is uniform (every fluid
//! row compressed alike), whose smooth solution is where a coherent
//! rounding error of the rows adds up most: on an exact lattice every row
//! rounds alike.

use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatRef};
use mpsbem::linalg::testmat::{perturbed_lattice, Cloud, PpeParams};
use mpsbem::linalg::{solve_direct, CsrMatrix};

fn reference(trip: &[(usize, usize, f64)], n: usize, b: &[f64]) -> Vec<f64> {
    let t: Vec<Triplet<usize, usize, f64>> = trip
        .iter()
        .map(|&(i, j, x)| Triplet::new(i, j, x))
        .collect();
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).expect("triplets");
    let lu = m.sp_lu().expect("lu");
    let rhs = MatRef::from_column_major_slice(b, n, 1);
    let x: Mat<f64> = faer::linalg::solvers::Solve::solve(&lu, rhs);
    (0..n).map(|i| x[(i, 0)]).collect()
}

/// max |x − x_ref| / max |x_ref|.
fn relative_error(x: &[f64], x_ref: &[f64]) -> f64 {
    let scale = x_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = x
        .iter()
        .zip(x_ref)
        .fold(0.0f64, |m, (a, r)| m.max((a - r).abs()));
    err / scale
}

/// Errors of the stored matrix and of naively rounded storage (every entry
/// rounded independently, the diagonal too), against the reference.
fn errors(cloud: &Cloud<2>) -> (f64, f64) {
    let prm = PpeParams::default();
    let n = cloud.len();
    let b: Vec<f64> = cloud
        .dirichlet
        .iter()
        .map(|&d| if d { 0.0 } else { 1.0 })
        .collect();
    let trip = cloud.ppe_triplets(&prm);
    let x_ref = reference(&trip, n, &b);

    let stored = cloud.ppe_matrix(&prm).expect("matrix");
    let x = solve_direct(&stored, &b).expect("solve");

    let mut naive = CsrMatrix::from_triplets(n, n, &trip).expect("matrix");
    naive.diag_lo.iter_mut().for_each(|d| *d = 0.0);
    let x_naive = solve_direct(&naive, &b).expect("solve");
    (relative_error(&x, &x_ref), relative_error(&x_naive, &x_ref))
}

/// 100 × 100 particles (depth 100 spacings; the PPE's condition number
/// grows like depth²). Rounding each weight by at most 2⁻²⁴ ≈ 6e-8 while
/// the diagonal stays their exact sum is a Laplacian with other weights:
/// the solution moves by at most that order (bound 1e-7; measured 2e-10
/// on the exact lattice, 8e-10 jittered), far below the PPE tolerance.
/// Rounding the diagonal too leaves each row's sum off by ~6e-8 of the
/// diagonal, coherently on a lattice: a spurious source that the depth²
/// conditioning amplifies by orders of magnitude.
#[test]
fn row_sum_storage_keeps_the_solution_to_single_precision() {
    for (jitter, seed) in [(0.0, 1), (0.2, 2)] {
        let cloud = perturbed_lattice([100, 100], jitter, seed);
        let (stored, naive) = errors(&cloud);
        println!("jitter {jitter}: stored {stored:.2e}, naively rounded {naive:.2e}");
        assert!(
            stored < 1e-7,
            "jitter {jitter}: stored matrix error {stored:.2e}"
        );
        assert!(
            naive > 10.0 * stored,
            "jitter {jitter}: naive rounding {naive:.2e} is not worse than {stored:.2e}"
        );
    }
}
