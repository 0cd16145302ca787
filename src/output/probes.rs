//! Probes: pressure at a point, water height at a horizontal position, a
//! leading edge, the largest particle speed, the kinetic and mechanical
//! energy, and the energy each part of the step has changed (read from the
//! run's `EnergyLedger`). Each other one is a reduction over the fluid
//! particles (brute force:
//! probes are evaluated only at output times, so O(N) per probe is cheap and
//! needs no limit on the probe radius). On several ranks each rank reduces
//! its owned particles and the partial results are combined
//! ([`evaluate_in`]): sums add, largest values take the largest.

use crate::case::Probe;
use crate::dim::Vector;
use crate::mps::energy_ledger::EnergyLedger;
use crate::parallel::Comm;
use crate::particles::Particles;
use rayon::prelude::*;

/// Evaluates one probe. NaN when no particle is in reach (a dry gauge).
/// `ledger`: the energy charged so far (`EnergyWork` probes).
pub fn evaluate<const D: usize>(
    probe: &Probe<D>,
    particles: &Particles<D>,
    ledger: &EnergyLedger,
    l0: f64,
) -> f64 {
    let part = partial(
        probe,
        &particles.position,
        &particles.pressure,
        &particles.velocity,
        ledger,
        l0,
    );
    finish(probe, part, l0)
}

/// Collective: a probe over the particles of all ranks, each rank giving
/// its owned ones (`pos`, `pressure`, `velocity` of equal length). The same
/// value on every rank; equal to [`evaluate`] over all particles up to the
/// order of the weighted sums' additions. `ledger`: this rank's.
pub fn evaluate_in<const D: usize>(
    probe: &Probe<D>,
    pos: &[Vector<D>],
    pressure: &[f64],
    velocity: &[Vector<D>],
    ledger: &EnergyLedger,
    l0: f64,
    comm: &dyn Comm,
) -> f64 {
    let part = match partial(probe, pos, pressure, velocity, ledger, l0) {
        Partial::Weighted(sw, swp) => {
            let mut s = [sw, swp];
            comm.sum_f64_slice(&mut s);
            Partial::Weighted(s[0], s[1])
        }
        Partial::Largest(m) => Partial::Largest(comm.max_f64(m)),
        Partial::Sum(e) => {
            let mut s = [e];
            comm.sum_f64_slice(&mut s);
            Partial::Sum(s[0])
        }
    };
    finish(probe, part, l0)
}

/// What a set of particles gives a probe before it is finished: weighted
/// sums (pressure), a plain sum (kinetic energy) or a largest value (the
/// others), all of which combine over ranks.
#[derive(Debug, Clone, Copy)]
enum Partial {
    /// Σ w and Σ w p.
    Weighted(f64, f64),
    /// −∞ when no particle counts (0 for a speed).
    Largest(f64),
    /// A plain sum over the particles (0 without particles).
    Sum(f64),
}

fn partial<const D: usize>(
    probe: &Probe<D>,
    pos: &[Vector<D>],
    pressure: &[f64],
    velocity: &[Vector<D>],
    ledger: &EnergyLedger,
    l0: f64,
) -> Partial {
    match probe {
        Probe::Pressure { point, radius, .. } => {
            // Weight 1 − r/R: smooth, positive, zero at the edge.
            let (sw, swp) = (0..pos.len())
                .into_par_iter()
                .map(|i| {
                    let r = (pos[i] - point).norm();
                    if r < *radius {
                        let w = 1.0 - r / radius;
                        (w, w * pressure[i])
                    } else {
                        (0.0, 0.0)
                    }
                })
                .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
            Partial::Weighted(sw, swp)
        }
        Probe::WaterHeight { at, .. } => Partial::Largest(
            pos.par_iter()
                .filter(|p| horizontal_distance(p, at) < l0)
                .map(|p| p[D - 1])
                .reduce(|| f64::NEG_INFINITY, f64::max),
        ),
        Probe::MaxSpeed { .. } => Partial::Largest(
            velocity
                .par_iter()
                .map(|u| u.norm())
                .reduce(|| 0.0, f64::max),
        ),
        Probe::KineticEnergy { particle_mass, .. } => Partial::Sum(
            0.5 * particle_mass * velocity.par_iter().map(|u| u.norm_squared()).sum::<f64>(),
        ),
        Probe::MechanicalEnergy {
            particle_mass,
            gravity,
            ..
        } => Partial::Sum(
            particle_mass
                * (0..pos.len())
                    .into_par_iter()
                    .map(|i| 0.5 * velocity[i].norm_squared() - gravity.dot(&pos[i]))
                    .sum::<f64>(),
        ),
        Probe::EnergyWork {
            particle_mass, by, ..
        } => Partial::Sum(particle_mass * ledger.get(*by)),
        Probe::Front { axis, below, .. } => {
            let lim = below.unwrap_or(f64::INFINITY);
            Partial::Largest(
                pos.par_iter()
                    .filter(|p| p[D - 1] < lim)
                    .map(|p| p[*axis])
                    .reduce(|| f64::NEG_INFINITY, f64::max),
            )
        }
    }
}

fn finish<const D: usize>(probe: &Probe<D>, part: Partial, l0: f64) -> f64 {
    match (probe, part) {
        (_, Partial::Weighted(sw, swp)) => {
            if sw > 0.0 {
                swp / sw
            } else {
                f64::NAN
            }
        }
        (_, Partial::Sum(e)) => e,
        // A speed is its largest value itself (0 without particles).
        (Probe::MaxSpeed { .. }, Partial::Largest(m)) => m,
        (_, Partial::Largest(top)) => {
            if top.is_finite() {
                top + 0.5 * l0
            } else {
                f64::NAN
            }
        }
    }
}

fn horizontal_distance<const D: usize>(p: &Vector<D>, at: &[f64]) -> f64 {
    (0..D - 1)
        .map(|k| (p[k] - at[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}
