//! How BiCGSTAB iteration counts change with the number of ranks when the
//! preconditioner is local (block Jacobi, block ILU(0), block AMG on each
//! rank's owned rows) and for the distributed AMG hierarchy the solver uses
//! (inter-rank coupling on every level, coarsest level solved globally),
//! on the PPE-like test matrices, at the solver's default tolerance 1e-6:
//!
//! ```sh
//! cargo run --release --example dist_krylov_iterations
//! ```
//!
//! Ranks are threads ([`ThreadComm`]), which reduce exactly like MPI ranks,
//! so the counts are those of an MPI run; times are not measured here.

#[path = "../tests/support/parallel_checks.rs"]
mod checks;

use mpsbem::linalg::dist::dist_bicgstab;
use mpsbem::linalg::testmat::{perturbed_lattice, Cloud, PpeParams};
use mpsbem::linalg::{AmgOptions, AmgPreconditioner, Ilu0, Jacobi, KrylovOptions, Preconditioner};
use mpsbem::parallel::{HaloComm, ThreadComm};

fn row<const D: usize>(label: &str, c: &Cloud<D>, pc: &str) {
    let prm = PpeParams::default();
    let a = c.ppe_matrix(&prm).expect("assembly");
    let b = c.rhs(3);
    let opts = KrylovOptions {
        rel_tol: 1e-6,
        max_iter: 5000,
    };
    let mut line = format!("| {label} | {} | {pc} |", a.n_rows);
    for p in [1, 2, 3, 4, 8] {
        let its = ThreadComm::run(p, |comm| {
            let s = checks::distribute(comm, c, &a, &b, prm.re).expect("distribute");
            let pcb: Box<dyn Preconditioner> = match pc {
                "Jacobi" => Box::new(Jacobi::new(&s.a).expect("jacobi")),
                "ILU(0)" => Box::new(Ilu0::new(&s.a).expect("ilu0")),
                "block AMG" => {
                    Box::new(AmgPreconditioner::build(&s.a, &AmgOptions::default()).expect("amg"))
                }
                _ => Box::new(
                    AmgPreconditioner::build_in(
                        &s.a,
                        &AmgOptions::default(),
                        &HaloComm::new(comm, &s.plan),
                    )
                    .expect("amg"),
                ),
            };
            let mut x = vec![0.0; s.b.len()];
            let st = dist_bicgstab(&s.a, &s.plan, &s.b, &mut x, pcb.as_ref(), &opts, comm);
            assert!(st.converged, "{label} {pc} on {p} ranks: {st:?}");
            st.iterations
        });
        line += &format!(" {} |", its[0]);
    }
    println!("{line}");
}

fn main() {
    println!("| matrix | N | preconditioner | 1 rank | 2 | 3 | 4 | 8 |");
    println!("|---|---|---|---|---|---|---|---|");
    let c2s = perturbed_lattice([200, 100], 0.2, 11);
    let c2l = perturbed_lattice([400, 200], 0.2, 11);
    let c3 = perturbed_lattice([50, 25, 25], 0.2, 11);
    for pc in ["Jacobi", "ILU(0)", "block AMG", "AMG"] {
        row("2D 200x100", &c2s, pc);
    }
    for pc in ["ILU(0)", "block AMG", "AMG"] {
        row("2D 400x200", &c2l, pc);
        row("3D 50x25x25", &c3, pc);
    }
}
