//! CSR construction and kernels against dense reference computations.

use mpsbem::linalg::testmat::Lcg;
use mpsbem::linalg::CsrMatrix;

fn dense(a: &CsrMatrix) -> Vec<Vec<f64>> {
    let mut d = vec![vec![0.0; a.n_cols]; a.n_rows];
    for (i, row) in d.iter_mut().enumerate() {
        for (j, x) in a.row_entries(i) {
            row[j as usize] += x;
        }
    }
    d
}

/// Whether `stored` is `exact` rounded once to the matrix's single-precision
/// storage (`|fl(x) − x| ≤ 2⁻²⁴ |x|`), allowing the 1e-12 by which two
/// double-precision summation orders may differ.
fn stored_as(stored: f64, exact: f64) -> bool {
    (stored - exact).abs() <= 0.5 * f64::from(f32::EPSILON) * exact.abs() + 1e-12
}

/// `per_row` random (column < m, value in ±1) entries for each of n rows.
fn random_entries(n: usize, m: usize, per_row: usize, seed: u64) -> Vec<Vec<(u32, f64)>> {
    let mut g = Lcg::new(seed);
    (0..n)
        .map(|_| {
            (0..per_row)
                .map(|_| ((g.next_f64() * m as f64) as u32, g.symmetric()))
                .collect()
        })
        .collect()
}

fn random(n: usize, m: usize, per_row: usize, seed: u64) -> CsrMatrix {
    let entries = random_entries(n, m, per_row, seed);
    CsrMatrix::from_rows(n, m, |i, c, v| {
        for &(j, x) in &entries[i] {
            c.push(j);
            v.push(x);
        }
    })
    .expect("matrix")
}

#[test]
fn from_rows_sorts_and_sums_duplicates() {
    let a = CsrMatrix::from_rows(3, 4, |i, c, v| {
        // Unsorted, with a duplicate column 1 in every row.
        c.extend_from_slice(&[3, 1, 0, 1]);
        v.extend_from_slice(&[i as f64, 1.0, 2.0, 0.5]);
    })
    .expect("matrix");
    a.validate().expect("valid");
    assert_eq!(a.row(2), (&[0u32, 1, 3][..], &[2.0, 1.5, 2.0][..]));
}

#[test]
fn from_rows_rejects_bad_input() {
    let e = CsrMatrix::from_rows(2, 2, |_, c, v| {
        c.push(5);
        v.push(1.0);
    });
    assert!(e.is_err());
    let e = CsrMatrix::from_rows(2, 2, |_, c, _| c.push(0));
    assert!(e.is_err());
}

#[test]
fn from_rows_is_independent_of_thread_count() {
    let build = || random(5000, 5000, 9, 1);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(build);
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool")
        .install(build);
    assert_eq!(one, two);
}

/// Rows are built in waves appended to reused arrays: a dirty storage matrix
/// (other shape, other contents) must not leak into the result, and an
/// error in a row of a later wave must still be reported with its row.
#[test]
fn from_rows_in_reuses_storage_without_changing_the_result() {
    let n = 20_000;
    let entries = random_entries(n, n, 7, 3);
    let row = |_: &mut (), i: usize, c: &mut Vec<u32>, v: &mut Vec<f64>| {
        for &(j, x) in &entries[i] {
            c.push(j);
            v.push(x);
        }
        i as u64
    };
    let (fresh, out) = CsrMatrix::from_rows_with_output(n, n, || (), row).expect("fresh");
    let dirty = random(30_000, 500, 12, 9);
    let (reused, out2) = CsrMatrix::from_rows_in(dirty, n, n, || (), row).expect("reused");
    reused.validate().expect("valid");
    assert_eq!(fresh, reused);
    assert_eq!(out, (0..n as u64).collect::<Vec<_>>());
    assert_eq!(out, out2);
    let bad = CsrMatrix::from_rows_in(
        fresh,
        n,
        n,
        || (),
        |_, i, c, v| {
            c.push(if i == n - 3 { n as u32 } else { i as u32 });
            v.push(1.0);
        },
    );
    let msg = bad.expect_err("column out of range").to_string();
    assert!(msg.contains(&format!("row {}", n - 3)), "{msg}");
}

#[test]
fn matvec_residual_transpose_matmul_match_dense() {
    let a = random(300, 250, 7, 2);
    let b = random(250, 200, 5, 3);
    let (da, db) = (dense(&a), dense(&b));
    let mut g = Lcg::new(4);
    let x: Vec<f64> = (0..250).map(|_| g.symmetric()).collect();
    let mut y = vec![0.0; 300];
    a.matvec(&x, &mut y);
    for i in 0..300 {
        let r: f64 = (0..250).map(|j| da[i][j] * x[j]).sum();
        assert!((y[i] - r).abs() < 1e-12);
    }
    let rhs = vec![1.0; 300];
    let mut res = vec![0.0; 300];
    a.residual(&rhs, &x, &mut res);
    assert!(res
        .iter()
        .zip(&y)
        .all(|(r, y)| (r - (1.0 - y)).abs() < 1e-12));
    let mut acc = vec![1.0; 300];
    a.matvec_add(&x, &mut acc);
    assert!(acc
        .iter()
        .zip(&y)
        .all(|(s, y)| (s - (1.0 + y)).abs() < 1e-12));

    let at = a.transpose();
    at.validate().expect("valid");
    let dat = dense(&at);
    for i in 0..300 {
        for j in 0..250 {
            assert_eq!(da[i][j], dat[j][i]);
        }
    }
    let c = a.matmul(&b).expect("product");
    c.validate().expect("valid");
    let dc = dense(&c);
    for i in 0..300 {
        for k in 0..200 {
            let r: f64 = (0..250).map(|j| da[i][j] * db[j][k]).sum();
            assert!(stored_as(dc[i][k], r), "({i}, {k})");
        }
    }
    assert!(b.matmul(&a).is_err());
}

/// The fused Galerkin product `R A P` against the dense triple product.
#[test]
fn galerkin_matches_the_dense_triple_product() {
    let a = random(120, 120, 9, 5);
    let p = random(120, 30, 3, 6);
    let r = p.transpose();
    let g = CsrMatrix::galerkin(&r, &a, &p).expect("product");
    g.validate().expect("valid");
    let (dr, da, dp, dg) = (dense(&r), dense(&a), dense(&p), dense(&g));
    for row in 0..30 {
        for k in 0..30 {
            let want: f64 = (0..120)
                .map(|i| dr[row][i] * (0..120).map(|j| da[i][j] * dp[j][k]).sum::<f64>())
                .sum();
            assert!(stored_as(dg[row][k], want), "({row}, {k})");
        }
    }
    assert!(CsrMatrix::galerkin(&p, &a, &p).is_err());
}

#[test]
fn diagonal_and_identity() {
    let a = CsrMatrix::from_triplets(3, 3, &[(0, 0, 2.0), (1, 2, 1.0), (2, 2, 5.0), (0, 0, 1.0)])
        .expect("matrix");
    assert_eq!(a.diagonal(), vec![3.0, 0.0, 5.0]);
    let i = CsrMatrix::identity(4);
    i.validate().expect("valid");
    assert_eq!(i.diagonal(), vec![1.0; 4]);
    assert!(CsrMatrix::from_triplets(2, 2, &[(2, 0, 1.0)]).is_err());
}

#[test]
fn retain_rows_matches_the_dense_filter_and_keeps_the_invariants() {
    let n = 3000; // three row blocks, so the per-row outputs cross blocks
    let (mut a, out) = CsrMatrix::from_rows_with_output(
        n,
        n,
        || (),
        |_, i, c, v| {
            // A 1D Laplacian-like row with the diagonal, plus a far column.
            for j in [i.wrapping_sub(1), i, i + 1, (i * 7) % n] {
                if j < n {
                    c.push(j as u32);
                    v.push(if j == i { 4.0 } else { -1.0 - 0.001 * j as f64 });
                }
            }
            i * 3
        },
    )
    .expect("matrix");
    assert_eq!(out, (0..n).map(|i| i * 3).collect::<Vec<_>>());
    let before = dense_rows(&a);
    let unit = |i: usize| i.is_multiple_of(5);
    let drop = |j: usize| j.is_multiple_of(5);
    a.retain_rows(unit, |i, j| i == j || !drop(j))
        .expect("retain");
    a.validate().expect("valid CSR");
    for (i, row) in before.iter().enumerate() {
        let (c, v) = a.row(i);
        let got: Vec<(usize, f64)> = c
            .iter()
            .map(|&j| j as usize)
            .zip(v.iter().map(|&x| f64::from(x)))
            .collect();
        let want: Vec<(usize, f64)> = if unit(i) {
            vec![(i, 1.0)]
        } else {
            row.iter()
                .copied()
                .filter(|&(j, _)| j == i || !drop(j))
                .collect()
        };
        assert_eq!(got, want, "row {i}");
    }
}

fn dense_rows(a: &CsrMatrix) -> Vec<Vec<(usize, f64)>> {
    (0..a.n_rows)
        .map(|i| {
            let (c, v) = a.row(i);
            c.iter()
                .map(|&j| j as usize)
                .zip(v.iter().map(|&x| f64::from(x)))
                .collect()
        })
        .collect()
}

#[test]
fn retain_rows_refuses_to_make_an_empty_row_a_unit_row() {
    let mut a = CsrMatrix::from_rows(3, 3, |i, c, v| {
        if i != 1 {
            c.push(i as u32);
            v.push(2.0);
        }
    })
    .expect("matrix");
    let before = a.clone();
    assert!(a.retain_rows(|i| i == 1, |_, _| true).is_err());
    assert_eq!(a, before, "an error leaves the matrix as it was");
}
