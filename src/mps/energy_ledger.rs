//! Where the fluid's mechanical energy goes, step by step: each part of
//! the step is charged with the change of `Σ (½ |u_i|² − g·x_i)` it makes
//! (per unit particle mass, over the owned particles), so that a wave's
//! numerical damping can be traced to the part that causes it.
//!
//! The parts, in the order of `mps::step`:
//! - **viscosity**: the explicit viscous term's share of `u*`;
//! - **gravity**: the gravity kick's kinetic energy and the potential
//!   energy of every drift `x += Δt u` (both scheme halves, and the
//!   Predictor's `Δt δu`). Gravity's work and the drift's loss of height
//!   cancel in exact time integration, so this row is the time integration
//!   error of that exchange;
//! - **pressure**: the pressure kick's kinetic energy. In the continuum
//!   it is `∫ p ∇·u`, zero for incompressible flow between rigid walls
//!   under a surface at zero pressure, so its trend is what the discrete
//!   projection and the density correction take or give;
//! - **collision**, **shifting** (the shift's change of height; its
//!   velocities are not carried) and **walls** (particles put back inside
//!   their mirror planes, `keep_inside_walls`).
//!
//! The rows add up to the change of the mechanical energy (the
//! `MechanicalEnergy` probe) except for particles removed at the domain's
//! edge, which are not charged. The sums cost about nine reductions over
//! the particles per step, so they run only when a probe asks for them.

use crate::dim::Vector;
use crate::particles::Particles;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A part of the step that changes the mechanical energy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mechanism {
    Viscosity,
    Gravity,
    Pressure,
    Collision,
    Shifting,
    Walls,
}

impl Mechanism {
    pub const ALL: [Mechanism; 6] = [
        Mechanism::Viscosity,
        Mechanism::Gravity,
        Mechanism::Pressure,
        Mechanism::Collision,
        Mechanism::Shifting,
        Mechanism::Walls,
    ];
}

/// Energy change per unit particle mass [m²/s²] charged to each
/// mechanism (this rank's owned particles).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyLedger {
    amounts: [f64; 6],
}

impl EnergyLedger {
    pub fn get(&self, m: Mechanism) -> f64 {
        self.amounts[m as usize]
    }

    pub fn add(&mut self, other: &EnergyLedger) {
        for (a, b) in self.amounts.iter_mut().zip(&other.amounts) {
            *a += b;
        }
    }

    /// Every mechanism's amount summed.
    pub fn total(&self) -> f64 {
        self.amounts.iter().sum()
    }

    fn charge(&mut self, m: Mechanism, amount: f64) {
        self.amounts[m as usize] += amount;
    }
}

/// The kinetic and potential energy per unit mass of the first `owned`
/// particles.
fn energies<const D: usize>(parts: &Particles<D>, owned: usize, g: &Vector<D>) -> (f64, f64) {
    (0..owned)
        .into_par_iter()
        .map(|i| {
            (
                0.5 * parts.velocity[i].norm_squared(),
                -g.dot(&parts.position[i]),
            )
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// The running account of one step: the energies after the last charge.
/// When off, every charge is a no-op, so the step calls it unconditionally.
pub struct LedgerClock<const D: usize> {
    on: bool,
    gravity: Vector<D>,
    owned: usize,
    kinetic: f64,
    potential: f64,
    pub ledger: EnergyLedger,
}

impl<const D: usize> LedgerClock<D> {
    pub fn start(on: bool, parts: &Particles<D>, owned: usize, gravity: Vector<D>) -> Self {
        let (kinetic, potential) = if on {
            energies(parts, owned, &gravity)
        } else {
            (0.0, 0.0)
        };
        LedgerClock {
            on,
            gravity,
            owned,
            kinetic,
            potential,
            ledger: EnergyLedger::default(),
        }
    }

    /// Charges the change since the last charge to `m`.
    pub fn charge(&mut self, m: Mechanism, parts: &Particles<D>) {
        if !self.on {
            return;
        }
        let (k, p) = energies(parts, self.owned, &self.gravity);
        self.ledger.charge(m, k - self.kinetic + p - self.potential);
        self.kinetic = k;
        self.potential = p;
    }

    /// Charges a velocity update to `m`'s kinetic energy and its position
    /// change (a drift with the updated velocity) to gravity.
    pub fn charge_kick(&mut self, m: Mechanism, parts: &Particles<D>) {
        if !self.on {
            return;
        }
        let (k, p) = energies(parts, self.owned, &self.gravity);
        self.ledger.charge(m, k - self.kinetic);
        self.ledger.charge(Mechanism::Gravity, p - self.potential);
        self.kinetic = k;
        self.potential = p;
    }

    /// Charges the explicit update `u* = u + Δt (ν ∇²u + g)` (positions
    /// not yet moved): gravity's part of the kinetic energy change,
    /// `Σ ½|v + gΔt|² − ½|v|²` with `v = u* − gΔt`, that is
    /// `Σ u*·g Δt − ½ |g Δt|²` per particle, and the rest to viscosity.
    pub fn charge_explicit(&mut self, parts: &Particles<D>, dt: f64) {
        if !self.on {
            return;
        }
        let g = self.gravity;
        let along: f64 = (0..self.owned)
            .into_par_iter()
            .map(|i| parts.velocity[i].dot(&g))
            .sum();
        let by_gravity = along * dt - 0.5 * self.owned as f64 * g.norm_squared() * dt * dt;
        self.charge(Mechanism::Viscosity, parts);
        self.ledger.charge(Mechanism::Viscosity, -by_gravity);
        self.ledger.charge(Mechanism::Gravity, by_gravity);
    }
}
