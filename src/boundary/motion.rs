//! Prescribed rigid-body motion of wall parts (moving tanks, wave paddles).
//!
//! A moving body is a set of markers that keep their reference positions,
//! normals and plate-edge directions; at time `t` each is placed by
//!
//! `x = c + d(t) + R(θ(t)) (x₀ − c)`,  `n = R n₀`,
//!
//! with `d` the translation, `c` the pivot and `R` the rotation by `θ` about
//! a fixed axis through the pivot. The rotation is written once for 2D and
//! 3D through its generator `K` (the matrix of `v ↦ a × v`, or of the 90°
//! turn in 2D): `R = I + sin θ K + (1 − cos θ) K²` (Rodrigues; in 2D
//! `K² = −I`, so it is the plain rotation matrix). With `r = x − c − d`,
//! velocity and acceleration are exact derivatives:
//!
//! `u = ḋ + θ̇ K r`,  `a = d̈ + θ̈ K r + θ̇² K² r`.
//!
//! Each scalar history (`θ` and the components of `d`) is a [`Waveform`]:
//! a ramped sine or a table interpolated by C¹ cubic Hermite segments.

use crate::boundary::markers::{Sides, WallMarkers};
use crate::dim::Vector;
use nalgebra::SMatrix;

/// A scalar function of time with its first two derivatives.
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    Zero,
    /// `ramp(t) · amplitude · sin(ω t + phase)`; the ramp rises smoothly
    /// from 0 to 1 over `ramp` seconds (none when 0), so the motion starts
    /// with zero displacement, velocity and acceleration.
    Sine {
        amplitude: f64,
        omega: f64,
        phase: f64,
        ramp: f64,
    },
    /// Values at increasing times; before the first time the first value
    /// holds, after the last the last (at rest).
    Table(HermiteTable),
}

impl Waveform {
    /// `(f, f', f'')` at `t`.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        match self {
            Waveform::Zero => [0.0; 3],
            Waveform::Sine {
                amplitude,
                omega,
                phase,
                ramp,
            } => {
                let arg = omega * t + phase;
                let s = [
                    amplitude * arg.sin(),
                    amplitude * omega * arg.cos(),
                    -amplitude * omega * omega * arg.sin(),
                ];
                let r = ramp_factor(t, *ramp);
                [
                    r[0] * s[0],
                    r[1] * s[0] + r[0] * s[1],
                    r[2] * s[0] + 2.0 * r[1] * s[1] + r[0] * s[2],
                ]
            }
            Waveform::Table(h) => h.eval(t),
        }
    }
}

/// `(r, r', r'')` of the start-up ramp: the quintic smoothstep
/// `10s³ − 15s⁴ + 6s⁵`, `s = t/ramp`, whose first two derivatives vanish at
/// both ends, so velocity and acceleration start from zero and join the
/// sine without a jump.
fn ramp_factor(t: f64, ramp: f64) -> [f64; 3] {
    if t < 0.0 {
        return [0.0; 3];
    }
    if ramp <= 0.0 || t >= ramp {
        return [1.0, 0.0, 0.0];
    }
    let s = t / ramp;
    [
        s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
        30.0 * s * s * (1.0 - s) * (1.0 - s) / ramp,
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (ramp * ramp),
    ]
}

/// Piecewise cubic Hermite interpolation with three-point slopes: the
/// value and velocity are continuous, the acceleration piecewise linear.
#[derive(Debug, Clone, PartialEq)]
pub struct HermiteTable {
    time: Vec<f64>,
    value: Vec<f64>,
    slope: Vec<f64>,
}

impl HermiteTable {
    /// `time` strictly increasing, at least two points (checked by the
    /// caller, which knows the file and line).
    pub fn new(time: Vec<f64>, value: Vec<f64>) -> Self {
        let n = time.len();
        let mut slope = vec![0.0; n];
        for k in 0..n {
            slope[k] = if k == 0 {
                (value[1] - value[0]) / (time[1] - time[0])
            } else if k == n - 1 {
                (value[k] - value[k - 1]) / (time[k] - time[k - 1])
            } else {
                // Derivative of the parabola through three points.
                let (h0, h1) = (time[k] - time[k - 1], time[k + 1] - time[k]);
                let (s0, s1) = (
                    (value[k] - value[k - 1]) / h0,
                    (value[k + 1] - value[k]) / h1,
                );
                (s0 * h1 + s1 * h0) / (h0 + h1)
            };
        }
        HermiteTable { time, value, slope }
    }

    pub fn eval(&self, t: f64) -> [f64; 3] {
        let n = self.time.len();
        if t <= self.time[0] {
            return [self.value[0], 0.0, 0.0];
        }
        if t >= self.time[n - 1] {
            return [self.value[n - 1], 0.0, 0.0];
        }
        let k = self.time.partition_point(|&x| x <= t) - 1;
        let h = self.time[k + 1] - self.time[k];
        let s = (t - self.time[k]) / h;
        let (y0, y1) = (self.value[k], self.value[k + 1]);
        let (m0, m1) = (self.slope[k] * h, self.slope[k + 1] * h);
        // Hermite basis and its s-derivatives.
        let (s2, s3) = (s * s, s * s * s);
        let f = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * y1
            + (s3 - s2) * m1;
        let df = (6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * m1;
        let ddf = (12.0 * s - 6.0) * y0
            + (6.0 * s - 4.0) * m0
            + (-12.0 * s + 6.0) * y1
            + (6.0 * s - 2.0) * m1;
        [f, df / h, ddf / (h * h)]
    }
}

/// One rigid body: the markers it moves and its motion.
#[derive(Debug, Clone)]
pub struct RigidMotion<const D: usize> {
    /// Indices of the markers of this body.
    pub markers: Vec<u32>,
    pub pivot: Vector<D>,
    /// Rotation generator `K` (see the module doc); zero for no rotation.
    pub generator: SMatrix<f64, D, D>,
    pub angle: Waveform,
    /// One waveform per component of the translation.
    pub translation: Vec<Waveform>,
}

/// Position, normal, velocity and acceleration of one body at one time.
pub struct Kinematics<const D: usize> {
    rotation: SMatrix<f64, D, D>,
    displacement: Vector<D>,
    velocity: Vector<D>,
    acceleration: Vector<D>,
    /// θ̇ K and θ̈ K + θ̇² K².
    spin: SMatrix<f64, D, D>,
    spin_rate: SMatrix<f64, D, D>,
    pivot: Vector<D>,
}

impl<const D: usize> Kinematics<D> {
    /// Where a reference point is now, and its velocity and acceleration.
    pub fn point(&self, x0: &Vector<D>) -> [Vector<D>; 3] {
        let r = self.rotation * (x0 - self.pivot);
        [
            self.pivot + self.displacement + r,
            self.velocity + self.spin * r,
            self.acceleration + self.spin_rate * r,
        ]
    }

    /// A reference direction turned with the body.
    pub fn direction(&self, v0: &Vector<D>) -> Vector<D> {
        self.rotation * v0
    }
}

impl<const D: usize> RigidMotion<D> {
    pub fn at(&self, t: f64) -> Kinematics<D> {
        let [theta, omega, alpha] = self.angle.eval(t);
        let k = self.generator;
        let k2 = k * k;
        let eye = SMatrix::<f64, D, D>::identity();
        let mut d = [Vector::<D>::zeros(); 3];
        for (c, w) in self.translation.iter().enumerate() {
            let v = w.eval(t);
            for (dk, vk) in d.iter_mut().zip(v) {
                dk[c] = vk;
            }
        }
        Kinematics {
            rotation: eye + k * theta.sin() + k2 * (1.0 - theta.cos()),
            displacement: d[0],
            velocity: d[1],
            acceleration: d[2],
            spin: k * omega,
            spin_rate: k * alpha + k2 * (omega * omega),
            pivot: self.pivot,
        }
    }
}

/// Every moving body of a case, with the reference state of its markers.
#[derive(Debug, Clone, Default)]
pub struct WallMotion<const D: usize> {
    pub bodies: Vec<RigidMotion<D>>,
    /// Per body, the reference state of its markers in the order of
    /// `RigidMotion::markers`. Only moving markers are kept: a copy of
    /// every marker was 48 B per marker in 3D (1.5–2.5 markers per fluid
    /// particle in the benchmark tanks) for walls that never move.
    reference: Vec<Vec<MarkerReference<D>>>,
}

/// A moving marker at zero motion.
#[derive(Debug, Clone, Copy)]
struct MarkerReference<const D: usize> {
    position: Vector<D>,
    normal: Vector<D>,
    /// The edge tangent of a plate-edge marker.
    edge: Option<Vector<D>>,
}

impl<const D: usize> WallMotion<D> {
    /// Takes the markers' current state as the reference (zero motion).
    pub fn new(bodies: Vec<RigidMotion<D>>, markers: &WallMarkers<D>) -> Self {
        let reference = bodies
            .iter()
            .map(|body| {
                body.markers
                    .iter()
                    .map(|&m| {
                        let m = m as usize;
                        MarkerReference {
                            position: markers.position[m],
                            normal: markers.normal[m],
                            edge: match markers.sides.get(m) {
                                Some(&Sides::Edge(t0)) => Some(t0),
                                _ => None,
                            },
                        }
                    })
                    .collect()
            })
            .collect();
        WallMotion { bodies, reference }
    }

    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Places the markers of every moving body at time `t` and sets their
    /// velocity and acceleration.
    pub fn apply(&self, t: f64, markers: &mut WallMarkers<D>) {
        if !self.bodies.is_empty() && markers.velocity.len() != markers.len() {
            markers.enable_motion();
        }
        for (body, reference) in self.bodies.iter().zip(&self.reference) {
            let kin = body.at(t);
            for (&m, r) in body.markers.iter().zip(reference) {
                let m = m as usize;
                let [x, u, a] = kin.point(&r.position);
                markers.position[m] = x;
                markers.velocity[m] = u;
                markers.acceleration[m] = a;
                markers.normal[m] = kin.direction(&r.normal);
                if let Some(t0) = r.edge {
                    markers.sides[m] = Sides::Edge(kin.direction(&t0));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn central_differences(w: &Waveform, t: f64) -> [f64; 2] {
        let h = 1e-5;
        let (a, b, c) = (w.eval(t - h)[0], w.eval(t)[0], w.eval(t + h)[0]);
        [(c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h)]
    }

    #[test]
    fn ramped_sine_derivatives_match_finite_differences() {
        let w = Waveform::Sine {
            amplitude: 0.3,
            omega: 4.0,
            phase: 0.7,
            ramp: 1.5,
        };
        for t in [0.1, 0.9, 1.49, 2.0, 3.3] {
            let [_, d1, d2] = w.eval(t);
            let [f1, f2] = central_differences(&w, t);
            assert!((d1 - f1).abs() < 1e-6, "t {t}: {d1} vs {f1}");
            assert!((d2 - f2).abs() < 1e-3, "t {t}: {d2} vs {f2}");
        }
        // Starts at rest: value, velocity and acceleration vanish at t = 0.
        assert!(w.eval(0.0).iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn hermite_table_interpolates_and_is_exact_for_quadratics() {
        // The three-point slope is exact for a parabola, so interior
        // segments reproduce it and its derivatives exactly.
        let time: Vec<f64> = (0..9)
            .map(|k| 0.25 * k as f64 + 0.1 * (k % 2) as f64)
            .collect();
        let f = |t: f64| 1.0 + 2.0 * t - 0.5 * t * t;
        let table = HermiteTable::new(time.clone(), time.iter().map(|&t| f(t)).collect());
        for (k, &t) in time.iter().enumerate() {
            assert!((table.eval(t)[0] - f(t)).abs() < 1e-12, "node {k}");
        }
        for t in [0.6, 1.0, 1.4] {
            let [v, d1, d2] = table.eval(t);
            assert!((v - f(t)).abs() < 1e-12);
            assert!((d1 - (2.0 - t)).abs() < 1e-12);
            assert!((d2 + 1.0).abs() < 1e-9);
        }
        assert_eq!(table.eval(-1.0), [f(time[0]), 0.0, 0.0]);
    }

    fn roll_2d() -> RigidMotion<2> {
        RigidMotion {
            markers: vec![0],
            pivot: Vector::<2>::new(0.45, 0.0),
            generator: SMatrix::<f64, 2, 2>::new(0.0, -1.0, 1.0, 0.0),
            angle: Waveform::Sine {
                amplitude: 0.2,
                omega: 3.0,
                phase: 0.3,
                ramp: 0.0,
            },
            translation: vec![
                Waveform::Sine {
                    amplitude: 0.05,
                    omega: 2.0,
                    phase: 0.0,
                    ramp: 0.0,
                },
                Waveform::Zero,
            ],
        }
    }

    #[test]
    fn rigid_motion_keeps_distances_and_its_velocity_is_the_derivative() {
        let body = roll_2d();
        let (p, q) = (Vector::<2>::new(0.0, 0.0), Vector::<2>::new(0.9, 0.5));
        let h = 1e-5;
        for t in [0.05, 0.4, 1.3] {
            let k = body.at(t);
            let [xp, up, ap] = k.point(&p);
            let [xq, _, _] = k.point(&q);
            assert!(((xp - xq).norm() - (p - q).norm()).abs() < 1e-12);
            let (before, after) = (body.at(t - h).point(&p)[0], body.at(t + h).point(&p)[0]);
            assert!((up - (after - before) / (2.0 * h)).norm() < 1e-6);
            let accel = (after - 2.0 * xp + before) / (h * h);
            assert!((ap - accel).norm() < 1e-3, "{ap:?} vs {accel:?}");
            // Angle between the turned x axis and the x axis is θ.
            let n = k.direction(&Vector::<2>::new(1.0, 0.0));
            let theta = body.angle.eval(t)[0];
            assert!((n.y.atan2(n.x) - theta).abs() < 1e-12);
        }
    }

    #[test]
    fn rotation_in_3d_turns_about_the_axis() {
        // Axis z through the origin: the 3D generator turns x into y.
        let a = Vector::<3>::new(0.0, 0.0, 1.0);
        let k = SMatrix::<f64, 3, 3>::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
        let body = RigidMotion {
            markers: vec![],
            pivot: Vector::<3>::zeros(),
            generator: k,
            angle: Waveform::Table(HermiteTable::new(vec![0.0, 1.0], vec![0.0, PI / 2.0])),
            translation: vec![Waveform::Zero; 3],
        };
        let [x, _, _] = body.at(1.0).point(&Vector::<3>::new(1.0, 0.0, 2.0));
        assert!((x - Vector::<3>::new(0.0, 1.0, 2.0)).norm() < 1e-12);
    }
}
