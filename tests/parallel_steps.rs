//! The time step on 1, 2 and 3 ranks (threads through `ThreadComm`, no MPI
//! needed) against the serial step: same particles, same fields within a
//! bound set by the PPE tolerance, every global id exactly once after every
//! step's migration, and rebalancing (slabs re-cut as the dam break moves
//! the water sideways) changing nothing beyond that bound; then the same
//! on four ranks cut into bisection boxes, and with a thin plate.
//!
//! The bound. Each PPE solve stops at a relative residual below `tol`
//! (1e-10 here, set by the tests); the serial global AMG and the per-rank
//! block AMG stop at different iterates, so two pressures of the same
//! system differ by at most ε = 2 tol κ(A) relative to the pressure scale
//! ρgH. κ of the PPE matrix grows as (2 H/(π l0))²: ≈ 3·10³ for the
//! 80-particle-high 2D column, so ε ≈ 6·10⁻⁷. A pressure deviation ε
//! changes a velocity by ≲ ε sqrt(gH) per step (Δt sqrt(gH)/l0 ≲ 1 under
//! the Courant limit) and a position by ≲ ε l0, and later steps carry these
//! on, so after N steps the fields may differ by N ε of their scales
//! (l0, sqrt(gH), ρgH) when the differences add up without growing: 10⁻⁴
//! for N = 150 (the longest run here), the bound asserted. Neighbour sums in another order add
//! round-off (1e-16 relative) on top. A genuine error (a missed ghost, a
//! stale halo value, a lost particle) shows as 1e-3..1 of the scales: one
//! neighbour missing changes a number density by ≈ 1/n0 ≈ 5 %. The
//! measured differences are printed (≈ 1e-11: the solves agree far better
//! than the worst case).

mod common;

use mpsbem::case::Setup;
use mpsbem::parallel::{Comm, DecompositionKind, RankedSimulation, RebalancePolicy, ThreadComm};
use mpsbem::particles::Particles;
use mpsbem::sim::Simulation;
use std::collections::HashMap;

/// Particle fields by id: position, velocity, pressure.
type Fields<const D: usize> = HashMap<u64, ([f64; D], [f64; D], f64)>;

fn fields<const D: usize>(p: &Particles<D>) -> Fields<D> {
    (0..p.len())
        .map(|i| {
            let x: [f64; D] = std::array::from_fn(|k| p.position[i][k]);
            let u: [f64; D] = std::array::from_fn(|k| p.velocity[i][k]);
            (p.id[i], (x, u, p.pressure[i]))
        })
        .collect()
}

/// Largest differences (position, velocity, pressure) between two runs.
fn differences<const D: usize>(a: &Fields<D>, b: &Fields<D>) -> (f64, f64, f64) {
    assert_eq!(a.len(), b.len(), "particle counts differ");
    let mut d = (0.0f64, 0.0f64, 0.0f64);
    for (id, (xa, ua, pa)) in a {
        let (xb, ub, pb) = b.get(id).unwrap_or_else(|| panic!("id {id} missing"));
        for k in 0..D {
            d.0 = d.0.max((xa[k] - xb[k]).abs());
            d.1 = d.1.max((ua[k] - ub[k]).abs());
        }
        d.2 = d.2.max((pa - pb).abs());
    }
    d
}

/// [`differences`] in units of `scales` (spacing, sqrt(g H), ρ g H), printed
/// after `label`.
fn scaled_differences<const D: usize>(
    label: &str,
    a: &Fields<D>,
    b: &Fields<D>,
    (l0, u0, p0): (f64, f64, f64),
) -> (f64, f64, f64) {
    let (dx, du, dp) = differences(a, b);
    let d = (dx / l0, du / u0, dp / p0);
    println!(
        "{label}: |dx| {:.2e} l0, |du| {:.2e} sqrt(gH), |dp| {:.2e} rho g H",
        d.0, d.1, d.2
    );
    d
}

/// Checks on rank 0 that the owned ids of all ranks are `0..n`, each once.
fn check_ids(comm: &dyn Comm, ids: &[u64], n: usize, step: u64) {
    let counts = comm.all_gather_u64(&[ids.len() as u64]);
    let longest = counts.iter().copied().max().unwrap_or(0) as usize;
    let mut mine = ids.to_vec();
    mine.resize(longest, u64::MAX);
    let all = comm.all_gather_u64(&mine);
    if comm.is_root() {
        let mut seen = vec![false; n];
        for (r, chunk) in all.chunks(longest.max(1)).enumerate() {
            for &id in &chunk[..counts[r] as usize] {
                assert!(
                    (id as usize) < n,
                    "step {step}: unknown id {id} on rank {r}"
                );
                assert!(!seen[id as usize], "step {step}: id {id} twice");
                seen[id as usize] = true;
            }
        }
        let lost = seen.iter().filter(|&&s| !s).count();
        assert_eq!(lost, 0, "step {step}: {lost} ids lost");
    }
}

/// Runs `steps` steps on `ranks` thread ranks cut into slabs; returns rank
/// 0's gathered fields and the summed migration / rebalance counts.
fn ranked<const D: usize>(
    setup: impl Fn() -> Setup<D> + Sync,
    ranks: usize,
    steps: usize,
    rebalance: Option<RebalancePolicy>,
) -> (Fields<D>, u64, u64, u64) {
    ranked_as(setup, ranks, DecompositionKind::Slabs, steps, rebalance)
}

/// [`ranked`] with the decomposition `kind`, which the run must use (a
/// bisection run that fell back to slabs would show nothing new).
fn ranked_as<const D: usize>(
    setup: impl Fn() -> Setup<D> + Sync,
    ranks: usize,
    kind: DecompositionKind,
    steps: usize,
    rebalance: Option<RebalancePolicy>,
) -> (Fields<D>, u64, u64, u64) {
    let out = ThreadComm::run_owned(ranks, |c| {
        let s = setup();
        let n = s.particles.len();
        let mut sim = RankedSimulation::new(s, Box::new(c), kind, rebalance).expect("ranked setup");
        let expected = match kind {
            DecompositionKind::Bisection => "bisection",
            _ => "slabs",
        };
        assert_eq!(sim.ex.layout.name(), expected);
        check_ids(sim.comm(), sim.owned_ids(), n, 0);
        for k in 0..steps {
            sim.step().expect("step");
            check_ids(sim.comm(), sim.owned_ids(), n, k as u64 + 1);
        }
        assert_eq!(sim.global_count(), n);
        let c = sim.counters();
        let moved = sim.comm().sum_usize(c.sent as usize) as u64;
        let exceeded = sim.comm().sum_usize(c.margin_exceeded as usize) as u64;
        (sim.gather(), moved, c.rebalances, exceeded)
    });
    let mut it = out.into_iter();
    let (root, moved, rebalances, exceeded) = it.next().expect("rank 0");
    (
        fields(&root.expect("rank 0 gathers")),
        moved,
        rebalances,
        exceeded,
    )
}

fn serial<const D: usize>(sim: &mut Simulation<D>, steps: usize) -> Fields<D> {
    for _ in 0..steps {
        sim.step().expect("serial step");
    }
    fields(&sim.state.particles)
}

const DAM_2D: &str = "cases2d/dam_break.ron";
const SETS_2D: &[&str] = &["solver.rel_tol=1e-10", "solver.max_iter=2000"];

#[test]
fn one_rank_repeats_the_serial_step_bit_for_bit() {
    // 60 steps include two re-sorts (every 25) and AMG rebuilds: the
    // ranked path with one rank must be the serial code path exactly.
    let steps = 60;
    let a = serial(&mut common::sim2(DAM_2D, &[]), steps);
    let (b, moved, _, _) = ranked(|| common::setup2(DAM_2D, &[]), 1, steps, None);
    assert_eq!(moved, 0);
    assert_eq!(a.len(), b.len());
    for (id, (x, u, p)) in &a {
        let (y, v, q) = &b[id];
        let bits = |s: &[f64], t: &[f64]| s.iter().zip(t).all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(
            bits(x, y) && bits(u, v) && p.to_bits() == q.to_bits(),
            "id {id} differs"
        );
    }
}

/// Scales of the 2D dam break: spacing, sqrt(g H), ρ g H.
fn scales_2d() -> (f64, f64, f64) {
    let h: f64 = 0.292;
    (0.00365, (9.81 * h).sqrt(), 1000.0 * 9.81 * h)
}

/// Runs `setup` on each of `ranks` thread ranks cut as `kind` says (and
/// re-cut under `policy`, which must then happen), and compares the fields
/// after `steps` steps with `reference` (the serial run), in units of
/// `scales` (spacing, sqrt(g H), ρ g H).
fn ranks_match_serial<const D: usize>(
    label: &str,
    reference: &Fields<D>,
    setup: impl Fn() -> Setup<D> + Sync + Copy,
    (kind, ranks, policy): (DecompositionKind, &[usize], Option<RebalancePolicy>),
    steps: usize,
    scales: (f64, f64, f64),
) {
    for &ranks in ranks {
        let (f, moved, rebalances, exceeded) = ranked_as(setup, ranks, kind, steps, policy);
        let what = format!(
            "{label}, {ranks} ranks ({kind:?}, {rebalances} re-cuts), {steps} steps, {moved} migrations"
        );
        let d = scaled_differences(&what, reference, &f, scales);
        assert_eq!(exceeded, 0, "halo margin exceeded");
        assert!(
            moved > 0,
            "{ranks} ranks: no particle crossed a region boundary: the test shows nothing"
        );
        if policy.is_some() {
            assert!(
                rebalances > 0,
                "{ranks} ranks: never re-cut: the test shows nothing"
            );
        }
        within_bound(ranks, d);
    }
}

/// Slabs on 2 and 3 ranks, kept where they were first cut.
const SLABS: (DecompositionKind, &[usize], Option<RebalancePolicy>) =
    (DecompositionKind::Slabs, &[2, 3], None);

#[test]
fn dam_break_2d_on_two_and_three_ranks_matches_serial() {
    let steps = 150;
    let reference = serial(&mut common::sim2(DAM_2D, SETS_2D), steps);
    let setup = || common::setup2(DAM_2D, SETS_2D);
    ranks_match_serial("2D", &reference, setup, SLABS, steps, scales_2d());
}

/// The options whose ghost values a rank must take from their owners by
/// other routes than the default step's: pressure smoothing (a ghost's
/// smoothed pressure averages a neighbourhood cut at the halo's edge, and
/// the next pass and the gradient read it), shifting, the symmetric
/// gradient's local minima, the surface condition at the estimated surface
/// (surface points and pressures), the collision model at the corrected
/// gradient's distance, and the free-surface test at its own radius.
///
/// A stale ghost here is diluted by averaging (one missed exchange of the
/// smoothed pressure moved the fields by 1e-5 of their scales), below the
/// default test's 1e-4, so this one solves to 1e-13: ε = 2 · 1e-13 · 3·10³
/// per step (module docs), 6e-8 after 100 steps, the bound asserted.
#[test]
fn dam_break_2d_options_on_two_and_three_ranks_match_serial() {
    const SETS: &[&str] = &[
        "solver.rel_tol=1e-13",
        "solver.max_iter=2000",
        "mps.pressure_smoothing=Some((passes: 2, weight: 0.5))",
        "mps.shifting=Some(5.0)",
        "mps.gradient=Symmetric",
        "mps.surface_pressure=Some((max_depth: 2.0))",
        "mps.collision=Some((distance: 0.5, restitution: 0.2))",
        "mps.surface_radius=Some(2.1)",
    ];
    let steps = 100;
    let (l0, u0, p0) = scales_2d();
    let reference = serial(&mut common::sim2(DAM_2D, SETS), steps);
    for ranks in [2, 3] {
        let (f, moved, _, exceeded) = ranked(|| common::setup2(DAM_2D, SETS), ranks, steps, None);
        let (dx, du, dp) = differences(&reference, &f);
        let (dx, du, dp) = (dx / l0, du / u0, dp / p0);
        println!(
            "2D options, {ranks} ranks, {steps} steps: |dx| {dx:.2e} l0, |du| {du:.2e} sqrt(gH), |dp| {dp:.2e} rho g H; {moved} migrations"
        );
        assert_eq!(exceeded, 0, "halo margin exceeded");
        assert!(
            moved > 0,
            "{ranks} ranks: no migration: the test shows nothing"
        );
        let bound = 6e-8;
        assert!(
            dx < bound && du < bound && dp < bound,
            "{ranks} ranks: fields differ by {dx:.2e} l0, {du:.2e} sqrt(gH), {dp:.2e} rho g H (bound {bound:.0e})"
        );
    }
}

/// N ε for N = 150 steps (see the module docs).
const BOUND: f64 = 1e-4;

fn within_bound(ranks: usize, (dx, du, dp): (f64, f64, f64)) {
    assert!(dx < BOUND, "{ranks} ranks: position differs by {dx:.2e} l0");
    assert!(
        du < BOUND,
        "{ranks} ranks: velocity differs by {du:.2e} sqrt(gH)"
    );
    assert!(
        dp < BOUND,
        "{ranks} ranks: pressure differs by {dp:.2e} rho g H"
    );
}

#[test]
fn rebalanced_slabs_give_the_same_result() {
    // The column collapses to the right: with a 1 % threshold the cuts
    // move several times in 150 steps.
    let steps = 150;
    let reference = serial(&mut common::sim2(DAM_2D, SETS_2D), steps);
    let policy = Some(RebalancePolicy { threshold: 1.01 });
    let setup = || common::setup2(DAM_2D, SETS_2D);
    let slabs = (DecompositionKind::Slabs, &[2][..], policy);
    ranks_match_serial(
        "2D rebalanced",
        &reference,
        setup,
        slabs,
        steps,
        scales_2d(),
    );
}

const DAM_3D: &str = "cases3d/dam_break.ron";
/// a/8: 8 x 8 x 16 = 1024 particles.
const SETS_3D: &[&str] = &[
    "spacing=0.01825",
    "solver.rel_tol=1e-10",
    "solver.max_iter=2000",
];

#[test]
fn dam_break_3d_on_two_and_three_ranks_matches_serial() {
    // The 3D column is 16 particles high: κ ≈ 100, so the bound of the 2D
    // test (which assumed κ ≈ 3·10³) holds with room to spare.
    let steps = 60;
    let h: f64 = 0.292;
    let (l0, u0, p0) = (0.01825, (9.81 * h).sqrt(), 1000.0 * 9.81 * h);
    let reference = serial(&mut common::sim3(DAM_3D, SETS_3D), steps);
    let setup = || common::setup3(DAM_3D, SETS_3D);
    ranks_match_serial("3D", &reference, setup, SLABS, steps, (l0, u0, p0));
}

/// Bisection boxes: four ranks cut the 2D column into quadrants (one cut
/// across its height, then one across each half's width), so every box
/// has two face neighbours and one corner neighbour, and particles cross
/// both kinds of boundary; the 3D column likewise on four ranks. Same
/// bound as slabs (module docs): the layout changes which rank sums which
/// neighbour, not what is summed. With rebalancing at 1 %, the boxes are
/// re-cut as the column collapses.
#[test]
fn bisection_boxes_on_four_ranks_match_serial() {
    let boxes = |policy| (DecompositionKind::Bisection, &[4][..], policy);
    let steps = 150;
    let reference = serial(&mut common::sim2(DAM_2D, SETS_2D), steps);
    let setup = || common::setup2(DAM_2D, SETS_2D);
    for policy in [None, Some(RebalancePolicy { threshold: 1.01 })] {
        ranks_match_serial("2D", &reference, setup, boxes(policy), steps, scales_2d());
    }
    let h: f64 = 0.292;
    let steps = 60;
    let scales = (0.01825, (9.81 * h).sqrt(), 1000.0 * 9.81 * h);
    let reference = serial(&mut common::sim3(DAM_3D, SETS_3D), steps);
    let setup = || common::setup3(DAM_3D, SETS_3D);
    ranks_match_serial("3D", &reference, setup, boxes(None), steps, scales);
}

/// Ids of a `.vtu` frame, exactly (the `id` array is Int64).
fn frame_ids(path: &std::path::Path) -> Vec<i64> {
    let f = mpsbem::output::read_vtu(path).expect("frame reads");
    f.array("id")
        .and_then(|a| a.integers.clone())
        .expect("integer id array")
}

/// Runs the 2D dam break to `end` on `ranks` thread ranks with output into
/// `out`; returns the frames the `.pvd` lists.
fn run_with_output(ranks: usize, out: &std::path::Path, sets: &[&str]) -> Vec<String> {
    ThreadComm::run_owned(ranks, |c| {
        let s = common::setup2(DAM_2D, sets);
        let mut sim = RankedSimulation::new(s, Box::new(c), DecompositionKind::Slabs, None)
            .expect("ranked setup");
        sim.run(out, true).expect("run with output");
    });
    let pvd = mpsbem::output::PvdCollection::load(out.join("particles.pvd"), f64::INFINITY)
        .expect("pvd reads");
    pvd.entries().iter().map(|e| e.file.clone()).collect()
}

/// Output on two ranks: every frame is a `.pvtu` naming one `.vtu` piece
/// per rank, and the pieces together hold exactly the particles (fluid ids
/// and wall markers) of the same frame written by one rank, which writes
/// plain `.vtu` frames as a serial run does. Both ranks' pieces hold fluid
/// particles (the decomposition shows), and no temporary file is left.
#[test]
fn two_rank_frames_are_pieces_holding_the_one_rank_particles() {
    let sets = [
        "time.end=0.02",
        "output.interval=0.01",
        "solver.rel_tol=1e-10",
        "solver.max_iter=2000",
    ];
    let (d1, d2) = (
        common::tmp::tmpdir("pieces_n1"),
        common::tmp::tmpdir("pieces_n2"),
    );
    let one = run_with_output(1, &d1, &sets);
    let two = run_with_output(2, &d2, &sets);
    assert!(one.len() >= 3, "frames at 0, 0.01, 0.02: {one:?}");
    assert_eq!(one.len(), two.len(), "frame counts differ");
    for (f1, f2) in one.iter().zip(&two) {
        assert!(f1.ends_with(".vtu"), "one rank writes plain frames: {f1}");
        assert!(f2.ends_with(".pvtu"), "two ranks write an index: {f2}");
        let mut ids1 = frame_ids(&d1.join(f1));
        let pieces = mpsbem::output::pvtu_pieces(&d2.join(f2)).expect("pvtu reads");
        assert_eq!(pieces.len(), 2, "{f2}: one piece per rank");
        let mut ids2 = Vec::new();
        for p in &pieces {
            let ids = frame_ids(p);
            assert!(
                ids.iter().any(|&i| i >= 0),
                "{}: a rank's piece without fluid particles",
                p.display()
            );
            ids2.extend(ids);
        }
        ids1.sort_unstable();
        ids2.sort_unstable();
        assert_eq!(ids1, ids2, "{f2}: pieces hold other particles than {f1}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&*d2)
        .expect("output dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// The dam break against a thin plate 2.1 l0 from the column's face (so
/// the plate is inside the face particles' neighbourhoods from the first
/// step), 0.1 m high: the foot of the column runs into it and up it. The
/// viscosity is raised to 0.01 m²/s so that the viscous term, the one sum
/// that reads the frames found at the end of the previous step (after the
/// migration on several ranks), moves the particles measurably.
const PLATE_X: f64 = 0.152;
const PLATE_TOP: f64 = 0.1;
const PLATE_SETS: &[&str] = &[
    "solver.rel_tol=1e-10",
    "solver.max_iter=2000",
    "walls.1.corner=[0.152, 0.0]",
    "fluid.viscosity=0.01",
];

/// Moves, from `before` to `after` (by id), that pass through the plate's
/// line below its top edge (going over the free edge is allowed).
fn plate_crossings(before: &Fields<2>, after: &Fields<2>) -> usize {
    after
        .iter()
        .filter(|(id, (x, _, _))| {
            let a = before[*id].0;
            let (da, db) = (a[0] - PLATE_X, x[0] - PLATE_X);
            da * db < 0.0 && a[1] + (x[1] - a[1]) * da / (da - db) < PLATE_TOP
        })
        .count()
}

/// Thin plates on several ranks: every particle keeps its side of a plate
/// as its position at the start of the step, so nothing about the side
/// travels with a migrating particle or a ghost; the ranks must then see
/// the plate exactly as one rank does. Slabs on 2 and 3 ranks (the
/// horizontal cuts cross the plate, on 3 ranks just below its top edge)
/// and bisection boxes on 4: the same fields as the serial run within the
/// module's bound, and no particle through the plate on any step (rank 0
/// gathers the particles after every step and counts).
#[test]
fn thin_plate_on_several_ranks_matches_serial_and_is_never_crossed() {
    const CASE: &str = "cases2d/dam_break_plate.ron";
    let steps = 150;
    let mut sim = common::sim2(CASE, PLATE_SETS);
    let mut before = fields(&sim.state.particles);
    let mut serial_crossings = 0;
    for _ in 0..steps {
        sim.step().expect("serial step");
        let after = fields(&sim.state.particles);
        serial_crossings += plate_crossings(&before, &after);
        before = after;
    }
    // The test shows something only if water is pressed against the plate.
    let serial_near = before
        .values()
        .filter(|(x, _, _)| (x[0] - PLATE_X).abs() < 0.00365 && x[1] < PLATE_TOP)
        .count();
    assert_eq!(serial_crossings, 0, "serial: particles crossed the plate");
    assert!(
        serial_near > 20,
        "only {serial_near} particles within l0 of the plate: the test shows nothing"
    );
    let reference = before;
    for (kind, ranks) in [
        (DecompositionKind::Slabs, 2),
        (DecompositionKind::Slabs, 3),
        (DecompositionKind::Bisection, 4),
    ] {
        let out = ThreadComm::run_owned(ranks, |c| {
            let s = common::setup2(CASE, PLATE_SETS);
            let n = s.particles.len();
            let mut sim = RankedSimulation::new(s, Box::new(c), kind, None).expect("ranked setup");
            let mut before = sim.gather().map(|p| fields(&p));
            let mut crossings = 0;
            for k in 0..steps {
                sim.step().expect("step");
                check_ids(sim.comm(), sim.owned_ids(), n, k as u64 + 1);
                let after = sim.gather().map(|p| fields(&p));
                if let (Some(b), Some(a)) = (&before, &after) {
                    crossings += plate_crossings(b, a);
                }
                before = after;
            }
            let moved = sim.comm().sum_usize(sim.counters().sent as usize);
            (before, crossings, moved)
        });
        let (root, crossings, moved) = out.into_iter().next().expect("rank 0");
        let f = root.expect("rank 0 gathers");
        let what = format!(
            "plate, {ranks} ranks ({kind:?}), {steps} steps, {moved} migrations, {crossings} crossings"
        );
        let d = scaled_differences(&what, &reference, &f, scales_2d());
        assert_eq!(crossings, 0, "{ranks} ranks: particles crossed the plate");
        assert!(
            moved > 0,
            "{ranks} ranks: no migration: the test shows nothing"
        );
        within_bound(ranks, d);
    }
}

/// A run that fails on one or two ranks stops as a serial one does: the
/// reason with the step and time, the state before the failed step written
/// as a last frame (a `.vtu` on one rank, pieces on two, holding every
/// particle once, listed last in the `.pvd`, at the time the message gives)
/// and the failure in the summary. The column is thrown upward out of a
/// domain that ends 8 mm above it, set to stop the run (`stop_on_exit`).
#[test]
fn failing_ranked_run_keeps_the_last_good_frame() {
    let sets = [
        "domain=(min: [-0.05, -0.05], max: [0.65, 0.30], stop_on_exit: true)",
        "fluid_blocks.0.velocity=[0.0, 1.0]",
        "time.end=0.05",
        "output.interval=0.002",
    ];
    let n = common::setup2(DAM_2D, &sets).particles.len();
    for ranks in [1, 2] {
        let dir = common::tmp::tmpdir(&format!("failing_{ranks}_ranks"));
        let errors = ThreadComm::run_owned(ranks, |c| {
            let s = common::setup2(DAM_2D, &sets);
            let mut sim = RankedSimulation::new(s, Box::new(c), DecompositionKind::Slabs, None)
                .expect("ranked setup");
            let err = sim
                .run(&dir, true)
                .expect_err("the water leaves the domain");
            format!("{err:#}")
        });
        let msg = &errors[0];
        println!("{ranks} ranks: {msg}");
        for needle in ["step ", "left the domain", "last good state (t = "] {
            assert!(
                msg.contains(needle),
                "{ranks} ranks: rank 0's error lacks `{needle}`: {msg}"
            );
        }
        let written = msg
            .split("written to ")
            .nth(1)
            .unwrap_or_else(|| panic!("no frame named: {msg}"))
            .trim();
        let pvd = mpsbem::output::PvdCollection::load(dir.join("particles.pvd"), f64::INFINITY)
            .expect("pvd reads");
        let last = pvd.entries().last().expect("frames listed");
        assert_eq!(last.file, written, "the last good frame is listed last");
        assert!(
            msg.contains(&format!("last good state (t = {:.6} s)", last.time)),
            "{msg}"
        );
        let pieces = if ranks == 1 {
            vec![dir.join(written)]
        } else {
            mpsbem::output::pvtu_pieces(&dir.join(written)).expect("pvtu reads")
        };
        let mut ids: Vec<i64> = pieces
            .iter()
            .flat_map(|p| frame_ids(p))
            .filter(|&i| i >= 0)
            .collect();
        ids.sort_unstable();
        assert_eq!(
            ids,
            (0..n as i64).collect::<Vec<_>>(),
            "{ranks} ranks: every particle once"
        );
        let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary written");
        assert!(summary.contains("left the domain"), "{summary}");
    }
}

/// The MPS–BEM hybrid on two and three ranks: each rank sums the junction
/// pressure over its owned particles and the sums are reduced, so every
/// rank advances the same far field. Particle fields within the module's
/// bound of the serial run after 150 steps (PPE to 1e-10), and the
/// junction's φ within the same bound of its own scale (its largest value).
#[test]
fn hybrid_on_two_and_three_ranks_matches_serial() {
    const CASE: &str = "cases2d/hybrid_standing_wave.ron";
    const SETS: &[&str] = &[
        "spacing=0.02",
        "far_field.panel_size=0.02",
        "solver.rel_tol=1e-10",
        "solver.max_iter=2000",
    ];
    let steps = 150;
    let mut sim = common::sim2(CASE, SETS);
    let reference = serial(&mut sim, steps);
    let phi_ref = sim.junction.as_ref().expect("hybrid").phi();
    let phi_scale = phi_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        phi_scale > 0.0,
        "the far field never moved: the test shows nothing"
    );
    let h: f64 = 0.5;
    let scales = (0.02, (9.81 * h).sqrt(), 1000.0 * 9.81 * h);
    for ranks in [2, 3] {
        let out = ThreadComm::run_owned(ranks, |c| {
            let s = common::setup2(CASE, SETS);
            let mut sim = RankedSimulation::new(s, Box::new(c), DecompositionKind::Slabs, None)
                .expect("ranked setup");
            for _ in 0..steps {
                sim.step().expect("step");
            }
            let phi = sim.sim.junction.as_ref().expect("hybrid").phi();
            (sim.gather(), phi)
        });
        let (root, phi) = out.into_iter().next().expect("rank 0");
        let f = fields(&root.expect("rank 0 gathers"));
        let label = format!("hybrid, {ranks} ranks, {steps} steps");
        within_bound(ranks, scaled_differences(&label, &reference, &f, scales));
        let dphi = phi
            .iter()
            .zip(&phi_ref)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / phi_scale;
        println!("{label}: junction |dphi| {dphi:.2e} of its largest value");
        assert!(
            dphi < BOUND,
            "{ranks} ranks: junction phi differs by {dphi:.2e}"
        );
    }
}
