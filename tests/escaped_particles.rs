//! A particle thrown out of the domain box is removed and counted, and the
//! run goes on: on one rank and on two thread ranks (where its owner
//! removes it, once). The still tank of `cases2d/hydrostatic.ron` with one
//! top-row particle taken out of the water and set 5 mm under the domain's
//! top, moving up at 2 m/s: in free flight it crosses the top within 3 ms,
//! a few steps.

mod common;

use mpsbem::case::Setup;
use mpsbem::parallel::{DecompositionKind, RankedSimulation, ThreadComm};

const CASE: &str = "cases2d/hydrostatic.ron";
const SETS: &[&str] = &["spacing=0.02", "time.end=0.1"];

/// The setup with its highest particle about to leave; returns its id.
fn launched() -> (Setup<2>, u64) {
    let mut s = common::setup2(CASE, SETS);
    let ceiling = s.domain.1[1];
    let p = &mut s.particles;
    let top = (0..p.len())
        .max_by(|&a, &b| p.position[a][1].total_cmp(&p.position[b][1]))
        .expect("particles");
    p.position[top][1] = ceiling - 0.005;
    p.velocity[top][1] = 2.0;
    let id = p.id[top];
    (s, id)
}

/// Steps to run: the launched particle leaves within the first few.
const STEPS: usize = 20;

#[test]
fn a_particle_leaving_the_domain_is_removed_and_the_run_goes_on() {
    let (setup, gone) = launched();
    let n = setup.particles.len();
    let top = setup.domain.1[1];
    let mut sim = mpsbem::sim::Simulation::new(setup);
    let dir = common::tmp::TmpDir::new("escaped_serial");
    let summary = sim.run(&dir, true).expect("the run goes on to its end");
    assert!(sim.steps as usize > STEPS, "{} steps", sim.steps);
    assert_eq!(summary.extra["removed_particles"], 1, "in the summary");
    assert!(
        summary.warnings.iter().any(|w| w.contains("removed")),
        "{:?}",
        summary.warnings
    );
    let p = &sim.state.particles;
    assert_eq!(sim.removed, 1, "one particle removed");
    assert_eq!(p.len(), n - 1);
    assert!(!p.id.contains(&gone), "the launched particle is gone");
    assert!(p.position.iter().all(|x| x[1] <= top));
    let mut ids = p.id.clone();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n - 1, "every other particle once");
}

#[test]
fn on_two_ranks_the_owner_removes_it_once() {
    let n = launched().0.particles.len();
    let out = ThreadComm::run_owned(2, |c| {
        let (setup, gone) = launched();
        let mut sim = RankedSimulation::new(setup, Box::new(c), DecompositionKind::Slabs, None)
            .expect("ranked setup");
        for _ in 0..STEPS {
            sim.step().expect("the run goes on");
        }
        let removed = sim.comm().sum_usize(sim.sim.removed as usize);
        let has_it = sim.owned_ids().contains(&gone);
        (removed, sim.global_count(), has_it)
    });
    for (removed, count, has_it) in out {
        assert_eq!(removed, 1, "one particle removed over the ranks");
        assert_eq!(count, n - 1);
        assert!(!has_it, "no rank owns the launched particle");
    }
}
