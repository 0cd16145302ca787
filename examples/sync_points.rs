//! Synchronisation points per BiCGSTAB iteration of the distributed PPE
//! solve (AMG-preconditioned) on 2 and 3 ranks, counted by `TimedComm`,
//! on PPE-like lattices of the sizes of the efficiency runs
//! (`papers/parallel_efficiency/`: 2D 100k, 3D 184k particles):
//!
//! ```sh
//! cargo run --release --example sync_points
//! ```
//!
//! Ranks are threads ([`ThreadComm`]), which make the same calls as MPI
//! ranks, so the counts are those of an MPI run. Also prints the levels
//! of the one-rank hierarchy: with every level distributed and the
//! coarsest gathered (the design before replication) an iteration cost
//! 6 + 2 (4 (L − 1) + 1) points for L levels.

#[path = "../tests/support/parallel_checks.rs"]
mod checks;

use mpsbem::linalg::testmat::{perturbed_lattice, Cloud, PpeParams};
use mpsbem::linalg::{AmgOptions, AmgPreconditioner};
use mpsbem::parallel::ThreadComm;

fn row<const D: usize>(label: &str, c: &Cloud<D>) {
    let a = c.ppe_matrix(&PpeParams::default()).expect("assembly");
    let serial = AmgPreconditioner::build(&a, &AmgOptions::default()).expect("amg");
    let info = serial.level_info();
    let levels: Vec<usize> = info.iter().map(|l| l.n).collect();
    // Entries of each level below the finest relative to the finest: what
    // a rank repeats per cycle when that level and those below it are
    // replicated.
    let below: Vec<String> = (1..info.len())
        .map(|k| {
            let nnz: usize = info[k..].iter().map(|l| l.nnz).sum();
            format!("{:.3}", nnz as f64 / info[0].nnz as f64)
        })
        .collect();
    println!("{label}: entries from level k down / finest level's: {below:?}");
    let l = levels.len() as u64;
    let old = 6 + 2 * (4 * (l - 1) + 1);
    for p in [2, 3] {
        let out = ThreadComm::run(p, |comm| checks::sync_points(comm, c));
        let s = out.into_iter().next().expect("rank 0").expect("counts");
        println!(
            "| {label} | {} | {p} | {levels:?} | {old} | {} ({} gathers, {} exchanges) | {} |",
            a.n_rows,
            s.iteration.total(),
            s.iteration.gathers,
            s.iteration.exchanges,
            s.cycle.total()
        );
    }
}

fn main() {
    println!("| matrix | N | ranks | one-rank levels | per iteration, all levels distributed | per iteration now | per V-cycle now |");
    println!("|---|---|---|---|---|---|---|");
    row("2D 448x224", &perturbed_lattice([448, 224], 0.2, 11));
    row("3D 57x57x57", &perturbed_lattice([57, 57, 57], 0.2, 11));
}
