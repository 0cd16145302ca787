//! Dam break, 2D and 3D, by the identical generic solver: the run completes,
//! no particle is lost or escapes a wall, ids stay unique, and the surge
//! front moves as the inviscid model predicts. The front bound is physical,
//! not a fit: in the first instants the column's foot accelerates at most
//! like free fall, and the front can never outrun the shallow-water (Ritter)
//! front speed 2 sqrt(g·2a) by more than the start-up; it must also have
//! moved (the column collapses). Nor may the mechanical energy rise above
//! its start (walls at rest, nothing feeds the flow; bound 0.5 %, as in
//! `tests/energy.rs`). The comparison with experiment is in
//! papers/dam_break_2d/.

mod common;
use mpsbem::sim::Simulation;

fn front<const D: usize>(sim: &Simulation<D>) -> f64 {
    let l0 = sim.params.spacing;
    sim.state
        .particles
        .position
        .iter()
        .filter(|p| p[D - 1] < 0.03)
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max)
        + 0.5 * l0
}

fn check<const D: usize>(mut sim: Simulation<D>, end: f64) {
    let a = 0.146;
    let g: f64 = 9.81;
    let n = sim.state.particles.len();
    let (rise, _) = common::energy_rise_to(&mut sim, end);
    let p = &sim.state.particles;
    assert_eq!(p.len(), n, "particle count changed");
    let mut ids = p.id.clone();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n, "duplicate particle ids");
    for x in &p.position {
        assert!(
            x[0] > 0.0 && x[0] < 4.0 * a && x[D - 1] > 0.0,
            "{D}D particle outside the tank: {x:?}"
        );
        for k in 1..D - 1 {
            assert!(
                x[k] > 0.0 && x[k] < a,
                "{D}D particle through a side wall: {x:?}"
            );
        }
    }
    let z = front(&sim) / a;
    let t_star = sim.time * (2.0 * g / a).sqrt();
    // Ritter: Z ≤ 1 + 2 T (T in units of sqrt(a/2g), speed 2 sqrt(2 g a)).
    println!(
        "{D}D: T = {t_star:.3}, front Z = {z:.3} (Ritter bound {:.3}), wall corrections {}, \
         energy rise {:+.4} %",
        1.0 + 2.0 * t_star,
        sim.wall_corrections,
        100.0 * rise
    );
    assert!(
        rise < 0.005,
        "{D}D mechanical energy rose by {rise:.4} E(0)"
    );
    assert!(z > 1.0 + 0.3 * t_star, "{D}D front {z} did not advance");
    assert!(
        z < 1.0 + 2.0 * t_star,
        "{D}D front {z} beyond the shallow-water bound"
    );
}

#[test]
fn dam_break_2d_runs_clean() {
    check(
        common::sim2("cases2d/dam_break.ron", &["spacing=0.0073"]),
        0.2,
    );
}

#[test]
fn dam_break_3d_runs_clean() {
    check(
        common::sim3("cases3d/dam_break.ron", &["spacing=0.0146"]),
        0.15,
    );
}

/// The PPE tolerance is not a physical parameter: the default 1e-6 and a
/// 100x tighter 1e-8 give the same surge front and water column height
/// before the impact on the far wall (t < 0.25 s), to within a tenth of a
/// spacing.
#[test]
fn ppe_tolerance_100x_tighter_changes_nothing_physical() {
    let run = |tol: &str| {
        let mut sim = common::sim2("cases2d/dam_break.ron", &["spacing=0.0073", tol]);
        sim.run_to(0.2).expect("dam break");
        let height = sim
            .state
            .particles
            .position
            .iter()
            .filter(|p| p[0] < 0.0073)
            .map(|p| p[1])
            .fold(0.0, f64::max);
        (front(&sim), height)
    };
    let (f6, h6) = run("solver.rel_tol=1e-6");
    let (f8, h8) = run("solver.rel_tol=1e-8");
    println!("front {f6:.5} vs {f8:.5} m, left-wall height {h6:.5} vs {h8:.5} m");
    assert!((f6 - f8).abs() < 0.1 * 0.0073, "front moved by {}", f6 - f8);
    assert!(
        (h6 - h8).abs() < 0.1 * 0.0073,
        "height moved by {}",
        h6 - h8
    );
}
