//! The scheme makes no energy: in a dam break (walls at rest, no inflow)
//! the fluid's mechanical energy, kinetic plus potential
//! (`MechanicalEnergy` probe), can only fall: viscosity and the collision
//! model dissipate, and nothing feeds it. Particles removed at the
//! domain's edge take their energy with them, which can only lower the
//! sum, so the bound below stays a fair check with removals.
//!
//! Bound: 0.5 % of the initial energy above it at any output time. The
//! default options peak at +0.00 % (a/20) and +0.03 % (a/40, at 0.07 s) in
//! both cases below; `preset: Wave` at +0.13 % (plain and plate, a/20).
//! With its collision at 0.5 l0 and restitution 0.2 (the still-water
//! options' collision) it made 4.7 % during the column's collapse, before
//! any impact, and peaked at +9.8 % (plain, in the surge along the floor) /
//! +13.6 % (plate) at a/20 (`papers/dam_break_2d/`, "Energy"): the
//! corrected gradient has no pair repulsion, the particles cluster, and
//! the pressure step makes energy on the clustered pairs.

mod common;

/// Largest `E(t)/E(0)` of the case's `energy` probe to `end`.
fn energy_peak(case: &str, sets: &[&str], end: f64) -> (f64, f64) {
    let mut all = vec!["spacing=0.0073"];
    all.extend_from_slice(sets);
    let mut sim = common::sim2(case, &all);
    let (rise, at) = common::energy_rise_to(&mut sim, end);
    let peak = 1.0 + rise;
    println!(
        "{case}: E/E0 peaks at {peak:.5} at t = {at:.3} s; {} removed",
        sim.removed
    );
    (peak, at)
}

fn assert_no_energy_made(sets: &[&str]) {
    let mut all = vec!["time.end=0.6"];
    all.extend_from_slice(sets);
    for case in ["cases2d/dam_break.ron", "cases2d/dam_break_plate.ron"] {
        let (peak, at) = energy_peak(case, &all, 0.6);
        assert!(
            peak < 1.005,
            "{case} {sets:?}: mechanical energy rose to {peak:.4} E(0) at {at:.3} s"
        );
    }
}

#[test]
fn the_dam_break_makes_no_energy() {
    assert_no_energy_made(&[]);
}

#[test]
fn the_wave_preset_makes_no_energy_in_the_dam_break() {
    assert_no_energy_made(&["preset=Wave"]);
}

/// The energy ledger (`EnergyWork` probes, `mps::energy_ledger`) charges
/// every change of the mechanical energy to one part of the step: its rows
/// add up to the `MechanicalEnergy` probe's change to the roundoff of the
/// sums (1e-9 of the energy: a few thousand differences of sums of about a
/// thousand terms each). Both schemes, with viscosity, collisions (Classic)
/// and shifting (Wave) acting; the viscous row can only take energy.
#[test]
fn the_energy_ledger_adds_up_to_the_mechanical_energy_change() {
    use mpsbem::case::Probe;
    use mpsbem::mps::energy_ledger::Mechanism;
    for preset in ["preset=Classic", "preset=Wave"] {
        let mut setup = common::setup2(
            "cases2d/dam_break.ron",
            &["spacing=0.0073", "fluid.viscosity=1e-4", preset],
        );
        // The mechanical energy probe's own particle mass, so the rows
        // are in its units.
        let mass = setup
            .probes
            .iter()
            .find_map(|p| match p {
                Probe::MechanicalEnergy { particle_mass, .. } => Some(*particle_mass),
                _ => None,
            })
            .expect("energy probe in the case");
        for by in Mechanism::ALL {
            setup.probes.push(Probe::EnergyWork {
                name: format!("{by:?}"),
                particle_mass: mass,
                by,
            });
        }
        setup.params.energy_ledger = true;
        let mut sim = mpsbem::sim::Simulation::new(setup);
        let k = common::energy_probe(&sim);
        let e0 = sim.probe_values()[k];
        while sim.time < 0.3 - 1e-9 {
            if let Err(e) = sim.step() {
                panic!("{preset}: step at t = {}: {e}", sim.time);
            }
        }
        assert_eq!(
            sim.removed, 0,
            "{preset}: a removed particle is not charged"
        );
        let v = sim.probe_values();
        let rows = &v[v.len() - Mechanism::ALL.len()..];
        let change = v[k] - e0;
        let charged: f64 = rows.iter().sum();
        println!("{preset}: ΔE = {change:.6} J, rows {rows:?}");
        assert!(
            (charged - change).abs() < 1e-9 * e0,
            "{preset}: rows add up to {charged:.9} J, the energy changed by {change:.9} J"
        );
        let row = |m: Mechanism| rows[Mechanism::ALL.iter().position(|&x| x == m).unwrap()];
        assert!(
            row(Mechanism::Viscosity) < 0.0,
            "{preset}: viscosity made energy"
        );
        let acting = if preset.ends_with("Wave") {
            Mechanism::Shifting
        } else {
            Mechanism::Collision
        };
        assert!(row(acting) != 0.0, "{preset}: {acting:?} charged nothing");
    }
}
