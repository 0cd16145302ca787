//! Probes: pressure at a point, water height at a horizontal position, a
//! leading edge, the largest particle speed, the kinetic and mechanical
//! energy, the energy each part of the step has changed (read from the
//! run's `EnergyLedger`), and a standing wave's amplitude in one mode.
//! Each other one is a reduction over the fluid particles (brute force:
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
        Partial::Mode(mut s) => {
            comm.sum_f64_slice(&mut s);
            Partial::Mode(s)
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
    /// `ModeAmplitude`: particle count, Σ cos k(x − left), Σ u·∇φ, Σ |∇φ|².
    Mode([f64; 4]),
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
        Probe::ModeAmplitude {
            left, bottom, k, ..
        } => Partial::Mode(
            (0..pos.len())
                .into_par_iter()
                .map(|i| {
                    let (x, y) = (k * (pos[i][0] - left), k * (pos[i][D - 1] - bottom));
                    // ∇φ / k: horizontal along the first axis, vertical last.
                    let (gx, gy) = (-x.sin() * y.cosh(), x.cos() * y.sinh());
                    let u = velocity[i][0] * gx + velocity[i][D - 1] * gy;
                    [1.0, x.cos(), u, gx * gx + gy * gy]
                })
                .reduce(
                    || [0.0; 4],
                    |a, b| [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]],
                ),
        ),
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
        (
            Probe::ModeAmplitude {
                depth, k, omega, ..
            },
            Partial::Mode([n, cos, u, g2]),
        ) => {
            if n == 0.0 || g2 == 0.0 {
                return f64::NAN;
            }
            // ∫ cos k(x − left) over the water is (L/2) a per unit width
            // and the water's volume L·depth, so a = 2 depth × the mean.
            let surface = 2.0 * depth * cos / n;
            // φ = A cosh ky cos kx moves the surface at ȧ = A k sinh(k depth);
            // the projection is A k.
            let motion = (u / g2) * (k * depth).sinh() / omega;
            surface.hypot(motion)
        }
        (_, Partial::Mode(_)) => f64::NAN,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::surface::CosineSurface;

    /// A fluid lattice of `n` columns and `n/2` rows filling the tank
    /// [0, 1] × [0, 0.5] (extruded `across` deep in 3D), started as the
    /// linear standing wave of amplitude 1 cm at `time_phase`.
    fn wave<const D: usize>(n: usize, across: usize, time_phase: f64) -> Particles<D> {
        let d = 1.0 / n as f64;
        let mut pos = Vec::new();
        for i in 0..n {
            for j in 0..n / 2 {
                for c in 0..across {
                    let mut p = Vector::<D>::zeros();
                    p[0] = (i as f64 + 0.5) * d;
                    // The axes across the tank (none in 2D).
                    for a in 1..D - 1 {
                        p[a] = (c as f64 + 0.5) * d;
                    }
                    p[D - 1] = (j as f64 + 0.5) * d;
                    pos.push(p);
                }
            }
        }
        let surface = CosineSurface {
            amplitude: 0.01,
            wavelength: 2.0,
            phase: 0.0,
            time_phase,
        };
        let velocity = surface.start(&mut pos, 0.0, 0.5, 9.81);
        let mut p = Particles::<D>::at_rest(pos);
        p.velocity = velocity;
        p
    }

    fn probe<const D: usize>(mode: u32) -> Probe<D> {
        let k = mode as f64 * std::f64::consts::PI;
        Probe::ModeAmplitude {
            name: "a".into(),
            left: 0.0,
            bottom: 0.0,
            depth: 0.5,
            k,
            omega: (9.81 * k * (0.5 * k).tanh()).sqrt(),
        }
    }

    /// The linear wave's amplitude at every point of its cycle, in 2D and
    /// 3D, within 0.1 % (the fine lattice reads 1.5e-4); in mode 2 only what a
    /// first-order displacement of the lattice leaves at second order,
    /// under k a² (k = π/L: 0.31 mm against the 10 mm wave).
    #[test]
    fn mode_amplitude_reads_the_linear_waves_amplitude_at_any_phase() {
        for phase in [0.0, 0.7, 0.5 * std::f64::consts::PI, 2.5] {
            let a = evaluate(
                &probe::<2>(1),
                &wave::<2>(200, 1, phase),
                &Default::default(),
                0.005,
            );
            assert!((a / 0.01 - 1.0).abs() < 1e-3, "2D, phase {phase}: {a}");
            let b = evaluate(
                &probe::<2>(2),
                &wave::<2>(200, 1, phase),
                &Default::default(),
                0.005,
            );
            assert!(
                b < std::f64::consts::PI * 0.01f64.powi(2),
                "2D mode 2, phase {phase}: {b}"
            );
            let c = evaluate(
                &probe::<3>(1),
                &wave::<3>(80, 3, phase),
                &Default::default(),
                0.0125,
            );
            assert!((c / 0.01 - 1.0).abs() < 1e-3, "3D, phase {phase}: {c}");
        }
    }
}
