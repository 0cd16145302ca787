//! The parallel layer on 1, 2 and 3 ranks as threads (`ThreadComm`), with
//! no MPI library: decomposition + migration keep every id exactly once,
//! halo ghosts equal their owners' values, and the distributed BiCGSTAB
//! solves the serial system within a stated bound. The same checks run
//! under `mpirun` in `examples/mpi_checks.rs` (`.ci/mpi-tests`).

#[path = "support/parallel_checks.rs"]
mod checks;

use checks::{agree, LocalPc};
use mpsbem::linalg::testmat::{perturbed_lattice, Cloud};
use mpsbem::parallel::{Comm, SerialComm, SyncCounts, ThreadComm};

fn on_ranks(p: usize, check: impl Fn(&dyn Comm) -> checks::Check + Sync) {
    let out = ThreadComm::run(p, |c| agree(c, check(c)));
    for (r, o) in out.iter().enumerate() {
        match o {
            Ok(m) if r == 0 => println!("{p} ranks: {m}"),
            Ok(_) => {}
            Err(e) => panic!("{p} ranks, rank {r}: {e}"),
        }
    }
}

#[test]
fn migration_never_loses_or_duplicates_ids() {
    checks::migration_keeps_every_id(&SerialComm).expect("serial");
    for p in [1, 2, 3] {
        on_ranks(p, checks::migration_keeps_every_id);
    }
}

#[test]
fn halo_ghosts_equal_their_owners_values() {
    checks::halo_ghosts_match_owners(&SerialComm).expect("serial");
    for p in [2, 3] {
        on_ranks(p, checks::halo_ghosts_match_owners);
    }
}

/// Distributed BiCGSTAB against serial on a 60 x 20 lattice (1200
/// unknowns), block Jacobi, block ILU(0) and distributed AMG (two levels
/// here: the coarse problem is gathered). Prints iteration counts.
#[test]
fn distributed_bicgstab_matches_serial_within_bound() {
    for kind in [LocalPc::Jacobi, LocalPc::Ilu0, LocalPc::Amg] {
        let serial =
            checks::dist_bicgstab_matches_serial(&SerialComm, 60, 20, kind).expect("serial");
        let mut line = format!("{kind:?}: serial {} its", serial.serial_iterations);
        for p in [1, 2, 3] {
            let out = ThreadComm::run(p, |c| {
                let r = checks::dist_bicgstab_matches_serial(c, 60, 20, kind);
                let ok = agree(c, r.as_ref().map(|_| String::new()).map_err(|e| e.clone()));
                (r, ok)
            });
            for (r, (res, ok)) in out.into_iter().enumerate() {
                if let Err(e) = ok {
                    panic!("{kind:?}, {p} ranks, rank {r}: {e}");
                }
                let s = res.expect("agreed ok");
                if r == 0 {
                    line += &format!(
                        "; {p} ranks {} its, |dx|inf {:.1e} <= {:.1e}",
                        s.iterations, s.max_diff, s.bound
                    );
                }
                if p == 1 {
                    // One thread rank reduces exactly like SerialComm.
                    assert_eq!(s.x, serial.x, "1 thread rank differs from SerialComm");
                }
            }
        }
        println!("{line}");
    }
}

/// The same machinery in 3D (everything is generic over D): after a
/// round-robin deal and a migration every id is held once, in its owner's
/// slab, and the halo holds exactly the owners' positions and every
/// particle within the width.
#[test]
fn three_d_migration_and_halo() {
    use mpsbem::dim::Vector;
    use mpsbem::linalg::testmat::perturbed_lattice;
    use mpsbem::parallel::{balanced_slabs, migrate, Decomposition, HaloPlan};
    use mpsbem::particles::Particles;
    let c = perturbed_lattice([18, 6, 6], 0.25, 5);
    let v = |p: &[f64; 3]| Vector::<3>::new(p[0], p[1], p[2]);
    let h = 2.1;
    for p in [1, 2, 3] {
        let out = ThreadComm::run(p, |comm| -> Result<usize, String> {
            let ids: Vec<u64> = (comm.rank()..c.len())
                .step_by(p)
                .map(|i| i as u64)
                .collect();
            let mut part =
                Particles::at_rest(ids.iter().map(|&i| v(&c.points[i as usize])).collect());
            part.id = ids;
            let lo = Vector::<3>::repeat(-1.0);
            let hi = Vector::<3>::new(18.0, 6.0, 6.0);
            let layout = balanced_slabs(comm, &part.position, None, (&lo, &hi), 80);
            migrate(comm, &layout, &mut part);
            let mut seen = vec![0.0; c.len()];
            for (k, &id) in part.id.iter().enumerate() {
                seen[id as usize] += 1.0;
                if part.position[k] != v(&c.points[id as usize])
                    || layout.owner_of(&part.position[k]) != comm.rank()
                {
                    return Err(format!("id {id} moved or not in its owner's slab"));
                }
            }
            comm.sum_f64_slice(&mut seen);
            if seen.iter().any(|&s| s != 1.0) {
                return Err("an id is lost or duplicated".into());
            }
            let plan = HaloPlan::for_layout(comm, &layout, &part.position, h);
            let gid = plan.extend(comm, &part.id);
            let gpos = plan.extend(comm, &part.position);
            for k in plan.n_owned..plan.n_total() {
                if gpos[k] != v(&c.points[gid[k] as usize]) {
                    return Err(format!("ghost {} has a wrong position", gid[k]));
                }
            }
            for (j, q) in c.points.iter().enumerate() {
                let q = v(q);
                let near = part.position.iter().any(|x| (x - q).norm() <= h);
                if near && layout.owner_of(&q) != comm.rank() && !gid.contains(&(j as u64)) {
                    return Err(format!("particle {j} within {h} is missing from the halo"));
                }
            }
            Ok(comm.sum_usize(plan.n_ghost()))
        });
        for (r, o) in out.iter().enumerate() {
            if let Err(e) = o {
                panic!("3D, {p} ranks, rank {r}: {e}");
            }
        }
        if p > 1 {
            assert!(
                out[0].as_ref().is_ok_and(|&g| g > 0),
                "3D, {p} ranks: no ghosts"
            );
        }
    }
}

/// A solve with one iteration count on every rank (checked), or the
/// failure.
fn solve_on<const D: usize>(p: usize, c: &Cloud<D>, block: bool) -> checks::AmgSolve {
    let out = ThreadComm::run(p, |comm| {
        let its = checks::amg_iterations(comm, c, block);
        // Every rank reduces, failed or not (NaN then fails the check).
        let k = its.as_ref().map_or(f64::NAN, |s| s.iterations as f64);
        let same = comm.max_f64(k) == comm.min_f64(k);
        (its, same)
    });
    let (its, same) = out.into_iter().next().expect("rank 0");
    let its = its.expect("solve");
    assert!(same, "ranks disagree on the iteration count");
    its
}

/// The point of the distributed hierarchy (issue 5): with the coupling
/// between ranks kept on every level and a global coarsest solve, 2 and 3
/// ranks need at most 1.5 times the one-rank iterations (measured: the
/// same counts here, 6 against 5 on a 3D 50x25x25 lattice), where
/// block-Jacobi AMG (printed for comparison) needs 3 to 6 times as many.
/// PPE-like matrices of 20000 (2D) and 16000 (3D) unknowns, tolerance
/// 1e-6. The lower levels are replicated on every rank (one all-gather
/// per cycle reaches them); the gathered solutions must meet the stopping
/// test on the global matrix (checked in `amg_iterations`) and so lie
/// within 2 tol of the one-rank solution in ||A (x_p − x_1)|| / ||b||.
#[test]
fn distributed_amg_iterations_stay_near_one_rank() {
    near_one_rank("2D 200x100", &perturbed_lattice([200, 100], 0.2, 11));
    near_one_rank("3D 40x20x20", &perturbed_lattice([40, 20, 20], 0.2, 11));
}

fn near_one_rank<const D: usize>(name: &str, c: &Cloud<D>) {
    let one = solve_on(1, c, false);
    for p in [2, 3] {
        let dist = solve_on(p, c, false);
        let block = solve_on(p, c, true).iterations;
        let apart = checks::residual_distance(c, &dist.x, &one.x);
        println!(
            "{name}: 1 rank {}, {p} ranks {} (block AMG {block}); |A (x_{p} - x_1)| / |b| = {apart:.1e}",
            one.iterations, dist.iterations
        );
        assert!(
            2 * dist.iterations <= 3 * one.iterations,
            "{name}: {} iterations on {p} ranks, more than 1.5 x {} on one",
            dist.iterations,
            one.iterations
        );
        // Rounding of A (x_p − x_1) is far below 1e-12 of ||b|| here.
        assert!(
            apart <= 2.0 * checks::AMG_TOL + 1e-12,
            "{name}, {p} ranks: solutions {apart:.3e} apart, more than 2 x {:.0e}",
            checks::AMG_TOL
        );
    }
}

#[test]
fn coarse_factorisation_failure_is_the_same_on_every_rank() {
    checks::coarse_lu_failure_agrees(&SerialComm).expect("serial");
    for p in [2, 3] {
        on_ranks(p, checks::coarse_lu_failure_agrees);
    }
}

#[test]
fn preconditioner_setup_failure_is_shared_by_every_rank() {
    for p in [2, 3] {
        on_ranks(p, checks::setup_failure_agrees);
    }
}

#[test]
fn distributed_refresh_repeats_the_build() {
    for p in [1, 2, 3] {
        on_ranks(p, checks::refresh_repeats_build);
    }
}

/// Synchronisation points per BiCGSTAB iteration of the distributed PPE
/// solve with AMG, counted by `TimedComm` (printed, and checked against
/// the design below). On one rank nothing communicates. 2D 20000
/// unknowns: 24 per iteration with four global sums and every level
/// distributed, 10 with two sums and the levels below the finest
/// replicated.
#[test]
fn sync_points_per_iteration() {
    let c = perturbed_lattice([200, 100], 0.2, 11);
    for p in [1, 2, 3] {
        let out = ThreadComm::run(p, |comm| checks::sync_points(comm, &c));
        let s = out.into_iter().next().expect("rank 0").expect("counts");
        println!(
            "{p} ranks, {} levels: per iteration {:?} = {}, per V-cycle {:?} = {}",
            s.levels,
            s.iteration,
            s.iteration.total(),
            s.cycle,
            s.cycle.total()
        );
        if p == 1 {
            assert_eq!(s.iteration.total(), 0, "one rank communicates");
            continue;
        }
        // Besides its two V-cycles an iteration has two halo exchanges and
        // two global sums; a V-cycle has four exchanges per distributed
        // level (halo before the residual, restriction to the owners,
        // prolongation's ghosts, halo before post-smoothing), two fewer at
        // the level above the replicated ones, and one all-gather.
        let distributed = s.levels as u64 - 1;
        assert_eq!(
            s.cycle,
            SyncCounts {
                gathers: 1,
                exchanges: 4 * distributed - 2
            },
            "{p} ranks: V-cycle"
        );
        assert_eq!(
            s.iteration,
            SyncCounts {
                gathers: 2 + 2 * s.cycle.gathers,
                exchanges: 2 + 2 * s.cycle.exchanges
            },
            "{p} ranks: iteration"
        );
    }
}
