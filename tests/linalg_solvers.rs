//! Every solver and preconditioner against the faer direct solution on
//! PPE-like matrices, plus the edge cases of BiCGSTAB.

use mpsbem::linalg::testmat::{perturbed_lattice, PpeParams};
use mpsbem::linalg::{
    bicgstab, solve_direct, AmgOptions, AmgPreconditioner, CsrMatrix, Identity, Ilu0, Jacobi,
    KrylovOptions, Preconditioner, SmootherKind,
};
use mpsbem::parallel::SerialComm;

const TOL: f64 = 1e-8;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn rel_err(x: &[f64], y: &[f64]) -> f64 {
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    norm(&d) / norm(y)
}

/// Estimate of cond_2(A): ||A||_2 <= sqrt(||A||_1 ||A||_inf), and
/// ||A⁻¹||_2 from 15 steps of inverse power iteration with the direct
/// solver (a lower bound, tight for these near-symmetric matrices).
fn cond_estimate(a: &CsrMatrix) -> f64 {
    let n = a.n_rows;
    let mut row_max: f64 = 0.0;
    let mut col = vec![0.0; n];
    for i in 0..n {
        row_max = row_max.max(a.row_entries(i).map(|(_, x)| x.abs()).sum());
        for (j, x) in a.row_entries(i) {
            col[j as usize] += x.abs();
        }
    }
    let col_max = col.iter().cloned().fold(0.0, f64::max);
    let a_norm = (row_max * col_max).sqrt();
    let mut v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
    let mut inv_norm = 0.0;
    for _ in 0..15 {
        let nv = norm(&v);
        v.iter_mut().for_each(|x| *x /= nv);
        v = solve_direct(a, &v).expect("direct solve");
        inv_norm = norm(&v);
    }
    a_norm * inv_norm
}

/// Solves with `pc` and checks against the direct solution. The bound:
/// ||x - x*|| / ||x*|| <= cond(A) ||b - Ax|| / ||b|| <= cond(A) TOL; the
/// factor 10 covers the cond estimate being a lower bound.
fn check(a: &CsrMatrix, b: &[f64], xd: &[f64], cond: f64, pc: &dyn Preconditioner, name: &str) {
    let mut x = vec![0.0; a.n_rows];
    let opts = KrylovOptions {
        rel_tol: TOL,
        max_iter: 2000,
    };
    let st = bicgstab(a, b, &mut x, pc, &opts, &SerialComm);
    assert!(st.converged, "{name}: not converged: {st:?}");
    assert!(st.relative_residual <= TOL, "{name}: {st:?}");
    let err = rel_err(&x, xd);
    let bound = 10.0 * cond * TOL;
    eprintln!(
        "{name}: {} iterations, relres {:.2e}, err {err:.2e}, bound {bound:.2e}",
        st.iterations, st.relative_residual
    );
    assert!(err <= bound, "{name}: error {err:e} above {bound:e}");
}

fn check_all(a: &CsrMatrix, b: &[f64]) {
    let xd = solve_direct(a, b).expect("direct solve");
    let cond = cond_estimate(a);
    eprintln!("n = {}, nnz = {}, cond ≈ {cond:.3e}", a.n_rows, a.nnz());
    check(a, b, &xd, cond, &Identity, "none");
    check(a, b, &xd, cond, &Jacobi::new(a).expect("jacobi"), "jacobi");
    check(a, b, &xd, cond, &Ilu0::new(a).expect("ilu0"), "ilu0");
    for sm in [
        SmootherKind::Jacobi,
        SmootherKind::L1Jacobi,
        SmootherKind::Chebyshev,
    ] {
        let o = AmgOptions {
            smoother: sm,
            ..Default::default()
        };
        let amg = AmgPreconditioner::build(a, &o).expect("amg");
        check(a, b, &xd, cond, &amg, &format!("amg/{sm:?}"));
    }
}

#[test]
fn all_preconditioners_match_direct_2d() {
    let cloud = perturbed_lattice([48, 40], 0.2, 1);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    let b = cloud.rhs(2);
    check_all(&a, &b);
}

#[test]
fn all_preconditioners_match_direct_3d() {
    let cloud = perturbed_lattice([14, 12, 12], 0.2, 3);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    let b = cloud.rhs(4);
    check_all(&a, &b);
}

#[test]
fn matrix_is_nonsymmetric_with_dirichlet_rows() {
    let cloud = perturbed_lattice([20, 20], 0.2, 5);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    a.validate().expect("valid");
    let at = a.transpose();
    let asym: f64 = a
        .values
        .iter()
        .zip(&at.values)
        .map(|(x, y)| f64::from((x - y).abs()))
        .sum();
    assert!(
        a.row_ptr == at.row_ptr && asym > 0.0,
        "pattern symmetric, values not"
    );
    for i in 0..a.n_rows {
        let (c, v) = a.row(i);
        if cloud.dirichlet[i] {
            assert_eq!((c, v), (&[i as u32][..], &[1.0][..]));
        } else {
            // The stored row sums, in double precision (diagonal remainder
            // included): weakly dominant rows stay so after rounding.
            let s: f64 = a.row_entries(i).map(|(_, x)| x).sum();
            assert!(s >= -1e-12, "row sum {s} < 0");
            assert!(v.iter().zip(c).all(|(&x, &j)| j as usize == i || x <= 0.0));
        }
    }
}

#[test]
fn zero_rhs_gives_zero_solution_in_zero_iterations() {
    let cloud = perturbed_lattice([30, 30], 0.2, 6);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    let b = vec![0.0; a.n_rows];
    let mut x = vec![1.0; a.n_rows];
    let amg = AmgPreconditioner::build(&a, &AmgOptions::default()).expect("amg");
    let st = bicgstab(&a, &b, &mut x, &amg, &KrylovOptions::default(), &SerialComm);
    assert_eq!(st.iterations, 0);
    assert!(st.converged);
    assert!(x.iter().all(|&v| v == 0.0));
}

#[test]
fn warm_start_at_solution_gives_zero_iterations() {
    let cloud = perturbed_lattice([30, 30], 0.2, 7);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    let b = cloud.rhs(8);
    let mut x = solve_direct(&a, &b).expect("direct");
    let x0 = x.clone();
    let pc = Jacobi::new(&a).expect("jacobi");
    let st = bicgstab(&a, &b, &mut x, &pc, &KrylovOptions::default(), &SerialComm);
    assert_eq!(st.iterations, 0, "{st:?}");
    assert!(st.converged);
    assert_eq!(x, x0);
}

#[test]
fn breakdown_is_reported_not_nan() {
    // [[0, 1], [1, 0]] with b = e1: (r0, A p) = 0 at the first step, and a
    // restart reproduces the same vectors.
    let a = CsrMatrix::from_triplets(2, 2, &[(0, 1, 1.0), (1, 0, 1.0)]).expect("matrix");
    let b = [1.0, 0.0];
    let mut x = [0.0, 0.0];
    let st = bicgstab(
        &a,
        &b,
        &mut x,
        &Identity,
        &KrylovOptions::default(),
        &SerialComm,
    );
    assert!(!st.converged && st.breakdown, "{st:?}");
    assert!(x.iter().all(|v| v.is_finite()));
    assert!(st.relative_residual.is_finite());
}

#[test]
fn max_iter_is_respected() {
    let cloud = perturbed_lattice([40, 40], 0.2, 9);
    let a = cloud.ppe_matrix(&PpeParams::default()).expect("matrix");
    let b = cloud.rhs(10);
    let mut x = vec![0.0; a.n_rows];
    let opts = KrylovOptions {
        rel_tol: 1e-12,
        max_iter: 3,
    };
    let st = bicgstab(&a, &b, &mut x, &Identity, &opts, &SerialComm);
    assert_eq!(st.iterations, 3);
    assert!(!st.converged && !st.breakdown);
}
