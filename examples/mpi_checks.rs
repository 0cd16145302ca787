//! The parallel layer's checks on real MPI ranks (feature `mpi`):
//!
//! ```sh
//! cargo build --release --features mpi --example mpi_checks
//! mpirun --oversubscribe -n 3 target/release/examples/mpi_checks --ranks 3
//! ```
//!
//! `--ranks N` is the world size the launcher must have made: a launcher
//! from another MPI runs N separate one-rank programs, which would all
//! "pass" on one rank, so a size mismatch is a failure. Rank 0 prints one
//! `test NAME ... ok|FAILED` line per check and a libtest-style
//! `test result:` line (counted by `.ci/run`); the exit code is non-zero
//! on every rank if any check failed on any rank.

#[path = "../tests/support/parallel_checks.rs"]
mod checks;

use std::process::ExitCode;

use checks::{agree, Check, LocalPc};
use mpsbem::parallel::{Comm, MpiComm, ThreadComm};

fn main() -> ExitCode {
    let expected = match parse_ranks() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let comm = match MpiComm::init() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: starting MPI: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut results: Vec<(String, Check)> = Vec::new();
    let size_ok = if comm.size() == expected {
        Ok(format!("{expected} ranks"))
    } else {
        Err(format!(
            "world size {} but --ranks {expected}: the launcher is not this MPI's (it started separate one-rank jobs)",
            comm.size()
        ))
    };
    let size_failed = size_ok.is_err();
    results.push(("mpi_world_size".into(), size_ok));
    // With a wrong world the collective checks would only mislead.
    if !size_failed {
        results.push(("mpi_reductions".into(), agree(&comm, reductions(&comm))));
        results.push((
            "mpi_migration_keeps_every_id".into(),
            agree(&comm, checks::migration_keeps_every_id(&comm)),
        ));
        results.push((
            "mpi_halo_ghosts_match_owners".into(),
            agree(&comm, checks::halo_ghosts_match_owners(&comm)),
        ));
        for kind in [LocalPc::Jacobi, LocalPc::Ilu0, LocalPc::Amg] {
            let name = format!("mpi_dist_bicgstab_{kind:?}_matches_serial").to_lowercase();
            results.push((name, agree(&comm, dist_solve(&comm, kind))));
        }
        results.push((
            "mpi_coarse_lu_failure_agrees".into(),
            agree(&comm, checks::coarse_lu_failure_agrees(&comm)),
        ));
        results.push((
            "mpi_setup_failure_agrees".into(),
            agree(&comm, checks::setup_failure_agrees(&comm)),
        ));
    }
    report(&comm, &results)
}

fn parse_ranks() -> Result<usize, String> {
    let args: Vec<String> = std::env::args().collect();
    match args.iter().position(|a| a == "--ranks") {
        Some(k) => args
            .get(k + 1)
            .and_then(|v| v.parse().ok())
            .filter(|&n| n >= 1)
            .ok_or_else(|| "--ranks needs a positive integer".to_string()),
        None => Err("usage: mpi_checks --ranks N (the expected MPI world size)".into()),
    }
}

/// Reductions with known answers, and the same bits on every rank.
fn reductions(c: &MpiComm) -> Check {
    let (r, p) = (c.rank() as f64, c.size() as f64);
    let sum = c.sum_f64(r + 0.5);
    let mut v = [r, 1.0 / (r + 3.0)];
    c.sum_f64_slice(&mut v);
    let got = [sum, v[0], v[1], c.max_f64(-r), c.min_f64(-r)];
    // Folded in rank order, as the reduction promises to.
    let mut exact_sum_v1 = 1.0 / 3.0;
    for q in 1..c.size() {
        exact_sum_v1 += 1.0 / (q as f64 + 3.0);
    }
    let want = [
        p * p / 2.0,
        p * (p - 1.0) / 2.0,
        exact_sum_v1,
        0.0,
        -(p - 1.0),
    ];
    if got != want {
        return Err(format!("reductions {got:?}, expected {want:?}"));
    }
    if c.sum_usize(c.rank() + 1) != c.size() * (c.size() + 1) / 2
        || !c.any(c.rank() + 1 == c.size())
        || c.any(false)
    {
        return Err("integer/logical reductions wrong".into());
    }
    // Same bits everywhere: gather each rank's results and compare.
    let bits: Vec<u64> = got.iter().map(|x| x.to_bits()).collect();
    let all = c.all_gather_u64(&bits);
    if all.chunks_exact(bits.len()).any(|b| b != bits.as_slice()) {
        return Err("ranks hold different bits for the same reduction".into());
    }
    Ok("sum/min/max/any exact and identical on every rank".into())
}

/// Distributed BiCGSTAB on MPI: within the bound of the serial solution,
/// and bit-identical to the same solve on as many thread ranks (the two
/// transports fold reductions in the same rank order).
fn dist_solve(c: &MpiComm, kind: LocalPc) -> Check {
    let (nx, ny) = (60, 20);
    let s = checks::dist_bicgstab_matches_serial(c, nx, ny, kind)?;
    let p = c.size();
    let threads = ThreadComm::run(p, |t| {
        checks::dist_bicgstab_matches_serial(t, nx, ny, kind).map(|s| s.x)
    });
    let tx = threads.into_iter().next().ok_or("no thread ranks")??;
    if tx != s.x {
        return Err("MPI solution differs from the thread-rank solution".into());
    }
    Ok(format!(
        "{} its (serial {}), |x - x_serial|inf {:.1e} <= bound {:.1e}; bit-identical to {p} thread ranks",
        s.iterations, s.serial_iterations, s.max_diff, s.bound
    ))
}

fn report(c: &MpiComm, results: &[(String, Check)]) -> ExitCode {
    let failed = results.iter().filter(|(_, r)| r.is_err()).count();
    if c.is_root() {
        println!(
            "\nrunning {} MPI checks on {} ranks",
            results.len(),
            c.size()
        );
        for (name, r) in results {
            match r {
                Ok(m) => println!("test {name} ... ok ({m})"),
                Err(e) => println!("test {name} ... FAILED: {e}"),
            }
        }
        println!(
            "\ntest result: {}. {} passed; {failed} failed; 0 ignored; 0 measured; 0 filtered out (mpirun -n {})",
            if failed == 0 { "ok" } else { "FAILED" },
            results.len() - failed,
            c.size()
        );
    }
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
