//! Moving walls, checked by Galilean invariance: a water tank carried at a
//! constant 0.5 m/s (a motion table) with the water moving along with it
//! must behave exactly like the tank at rest, since every MPS operator sees
//! only relative positions and velocities and the mirrors take velocities
//! relative to the wall. Compared with the tank at rest over the same time
//! (before the known lattice instability sets in at ≈ 1 s): the same
//! bottom pressure and the same relative velocities, up to round-off and
//! the ordering of sums; and no particle outside the moving tank, ever.
//! Then analytic checks: tanks accelerating upward (2D and 3D) feel the
//! extra gravity, and a piston paddle makes Biesel's wave.

mod common;
use mpsbem::case::{parse_case, Setup};
use mpsbem::sim::Simulation;

const SPEED: f64 = 0.5;

fn tank(moving: bool, scheme: &str) -> Simulation<2> {
    let (velocity, motions) = if moving {
        (
            format!("velocity: Some([{SPEED}, 0.0])"),
            format!("motions: [(walls: [\"tank\"], table: (rows: [[0.0, 0.0, 0.0], [10.0, {}, 0.0]]))],", 10.0 * SPEED),
        )
    } else {
        ("velocity: None".to_string(), String::new())
    };
    let text = format!(
        "(dim: 2, spacing: 0.01,
          walls: [Box(name: \"tank\", min: [0.0, 0.0], max: [0.4, 0.5], open: [Top])],
          {motions}
          fluid_blocks: [(min: [0.0, 0.0], max: [0.4, 0.3], {velocity})],
          time: (end: 0.8, scheme: {scheme}))"
    );
    let case = parse_case(&text, "moving tank").expect("case parses");
    Simulation::new(Setup::<2>::from_case(&case).expect("case sets up"))
}

struct Run {
    bottom_pressure: f64,
    max_relative_speed: f64,
    outside: usize,
}

fn run(moving: bool, scheme: &str) -> Run {
    let mut sim = tank(moving, scheme);
    let v = if moving { SPEED } else { 0.0 };
    let (mut sum, mut count, mut max_rel, mut outside) = (0.0, 0usize, 0.0f64, 0);
    while sim.time < 0.8 - 1e-12 {
        sim.step().expect("step succeeds");
        let shift = v * sim.time;
        let p = &sim.state.particles;
        for ((x, u), pr) in p.position.iter().zip(&p.velocity).zip(&p.pressure) {
            let rel_x = x.x - shift;
            if !(0.0..=0.4).contains(&rel_x) || x.y < 0.0 {
                outside += 1;
            }
            if sim.time > 0.4 && x.y < 0.02 && rel_x > 0.03 && rel_x < 0.37 {
                sum += pr;
                count += 1;
            }
            max_rel = max_rel.max((u.x - v).hypot(u.y));
        }
        // The markers move with the tank, and are where it is at the end
        // of each step with either scheme (the midpoint scheme solves with
        // them at the step's middle).
        if moving {
            let m = &sim.state.markers;
            assert!(m
                .velocity
                .iter()
                .all(|w| (w.x - SPEED).abs() < 1e-9 && w.y.abs() < 1e-9));
            let left = m.position.iter().map(|q| q.x).fold(f64::INFINITY, f64::min);
            assert!(
                (left - shift).abs() < 1e-9,
                "tank left wall at {left}, expected {shift}"
            );
        }
    }
    Run {
        bottom_pressure: sum / count as f64,
        max_relative_speed: max_rel,
        outside,
    }
}

/// With either time scheme; the midpoint scheme solves with the walls at
/// the step's middle, and without moving them on to its end the markers
/// were half a step behind the water between steps.
#[test]
fn a_tank_carried_at_constant_speed_behaves_like_one_at_rest() {
    for scheme in ["Predictor", "Midpoint"] {
        carried_tank_matches_the_tank_at_rest(scheme);
    }
}

fn carried_tank_matches_the_tank_at_rest(scheme: &str) {
    let rest = run(false, scheme);
    let moving = run(true, scheme);
    let rho_g_h = 1000.0 * 9.81 * 0.3;
    let sqrt_gh = (9.81f64 * 0.3).sqrt();
    eprintln!(
        "{scheme}: bottom pressure (t > 0.4 s mean) at rest {:.2} Pa, moving {:.2} Pa; max relative speed \
         at rest {:.4}, moving {:.4} sqrt(gH); outside {} / {}",
        rest.bottom_pressure,
        moving.bottom_pressure,
        rest.max_relative_speed / sqrt_gh,
        moving.max_relative_speed / sqrt_gh,
        rest.outside,
        moving.outside
    );
    assert_eq!(moving.outside, 0, "particles left the moving tank");
    assert_eq!(rest.outside, 0);
    // Same physics: the time-mean bottom pressure agrees to 0.5 % of ρgH
    // (the noise of single samples is ≈ 3 %), and the spurious relative
    // velocities are of the same size (within 0.01 sqrt(gH)).
    assert!((moving.bottom_pressure - rest.bottom_pressure).abs() < 0.005 * rho_g_h);
    assert!((moving.max_relative_speed - rest.max_relative_speed).abs() < 0.01 * sqrt_gh);
}

/// A rolling table read from a CSV file (header, comments, path relative
/// to the case file) places the markers exactly where the same table given
/// inline does, and a wrong column count is refused with the file named.
#[test]
fn motion_table_from_csv_matches_inline_rows() {
    let dir = common::tmp::TmpDir::new("motion_table");
    dir.write(
        "roll.csv",
        "time, dx, dy, angle_deg\n# a slow roll\n0.0, 0.0, 0.0, 0.0\n1.0, 0.01, 0.0, 2.0\n2.0, 0.0, 0.0, -3.0\n",
    );
    let case_text = |table: &str| {
        format!(
            "(dim: 2, spacing: 0.02,
              walls: [Box(name: \"tank\", min: [0.0, 0.0], max: [0.4, 0.3])],
              motions: [(walls: [\"tank\"], pivot: [0.2, 0.0], table: {table})],
              fluid_blocks: [(min: [0.0, 0.0], max: [0.4, 0.1])],
              time: (end: 2.0))"
        )
    };
    let setup = |table: &str| {
        let mut case = parse_case(&case_text(table), "table case").expect("parses");
        case.source_dir = Some(dir.0.clone());
        Setup::<2>::from_case(&case)
    };
    let from_file = setup("(file: \"roll.csv\")").expect("file table sets up");
    let inline =
        setup("(rows: [[0.0, 0.0, 0.0, 0.0], [1.0, 0.01, 0.0, 2.0], [2.0, 0.0, 0.0, -3.0]])")
            .expect("inline table sets up");
    let mut a = Simulation::new(from_file);
    let mut b = Simulation::new(inline);
    for t in [0.3, 1.0, 1.7] {
        a.state.move_walls(t);
        b.state.move_walls(t);
        assert_eq!(
            a.state.markers.position, b.state.markers.position,
            "t = {t}"
        );
    }
    // At t = 1 every normal is turned by 2° from its position at t = 0.
    a.state.move_walls(0.0);
    let n0 = a.state.markers.normal.clone();
    a.state.move_walls(1.0);
    for (n1, n0) in a.state.markers.normal.iter().zip(&n0) {
        let turned = (n0.x * n1.y - n0.y * n1.x).atan2(n0.dot(n1));
        assert!((turned - 2f64.to_radians()).abs() < 1e-12, "{turned}");
    }
    dir.write("bad.csv", "0.0, 0.0\n1.0, 0.1\n");
    let err = setup("(file: \"bad.csv\")")
        .err()
        .expect("two columns refused")
        .to_string();
    assert!(err.contains("bad.csv") && err.contains("columns"), "{err}");
}

/// A tank accelerating upward at a = g/2 (`cases2d/accelerating_tank.ron`):
/// in its frame gravity is g + a, so the bottom pressure, time-averaged over
/// 0.8–1.5 s (after the start-up), is 1.5 ρ g (H − y) at the probe. The
/// tolerance, 5 %, covers the free-surface condition (P = 0 at the top
/// particles' centres, l0/(2H) = 1.7 % low with a consistent gradient) and
/// the probe's averaging; the static value (a = 0) is 33 % away, so the
/// test fails if the acceleration does not reach the fluid. Both the
/// default scheme and the still-water options (whose mirrors carry
/// ∂P/∂n = ρ (g − a)·n) are run.
#[test]
fn a_tank_accelerating_upward_feels_the_extra_gravity() {
    let expected = 1000.0 * 1.5 * 9.81 * (0.3 - 0.005);
    for (label, sets) in [
        ("defaults", &[][..]),
        (
            "still-water options",
            &[
                "mps.gradient=Corrected",
                "mps.wall_pressure=Hydrostatic",
                "mps.shifting=10.0",
                "mps.collision.distance=0.5",
            ][..],
        ),
    ] {
        let mut sim = common::sim2("cases2d/accelerating_tank.ron", sets);
        let (mut sum, mut n) = (0.0, 0);
        while sim.time < 1.5 - 1e-9 {
            sim.step().expect("step");
            if sim.time > 0.8 {
                sum += sim.probe_values()[0];
                n += 1;
            }
        }
        let ratio = sum / n as f64 / expected;
        println!("{label}: bottom pressure {:.4} of 1.5 rho g (H - y)", ratio);
        assert!((ratio - 1.0).abs() < 0.05, "{label}: ratio {ratio}");
        assert_eq!(sim.wall_corrections, 0, "{label}: safety net fired");
    }
}

/// The 3D twin (`cases3d/accelerating_tank.ron`, l0 = 0.02 m, 800
/// particles): a box 0.2 × 0.2 m with H = 0.16 m of water accelerating
/// upward at g/2. Measured on the particles themselves (the 3D probe's
/// 3 l0 sphere averages over half the depth here): the bottom two rows,
/// three spacings from the side walls, heights taken from the floor
/// markers, time-averaged over 0.8–1.5 s. The mean error
/// `P − 1.5 ρ g (H − z)` in units of `1.5 ρ g H` must stay under 3 %,
/// the acceptance bound of the 3D hydrostatic test at the same spacing:
/// the coarse box's offset (free surface at the top particles' centres,
/// an `l0/(2H)`-type deficit with a consistent gradient) is the same
/// fraction of the pressure whatever the gravity, and it measures −2.5 %
/// of ρ g H at rest (`hydrostatic_3d_pressure_matches_depth`) and −1.6 %
/// here. The 2D twin holds 5 % on its probe. Were the acceleration lost,
/// the error would be −(1/3)(H − z)/H ≈ −30 %.
#[test]
fn a_3d_tank_accelerating_upward_feels_the_extra_gravity() {
    let (rho, g, depth) = (1000.0, 9.81, 0.16);
    let mut sim = common::sim3("cases3d/accelerating_tank.ron", &[]);
    let l0 = sim.params.spacing;
    let (mut sum, mut n) = (0.0, 0usize);
    while sim.time < 1.5 - 1e-9 {
        sim.step().expect("step");
        if sim.time <= 0.8 {
            continue;
        }
        let floor = sim
            .state
            .markers
            .position
            .iter()
            .map(|m| m[2])
            .fold(f64::INFINITY, f64::min);
        let p = &sim.state.particles;
        for (x, &pr) in p.position.iter().zip(&p.pressure) {
            let z = x[2] - floor;
            let interior = (0..2).all(|k| x[k] > 3.0 * l0 && x[k] < 0.2 - 3.0 * l0);
            if z < 2.0 * l0 && interior {
                sum += (pr - 1.5 * rho * g * (depth - z)) / (1.5 * rho * g * depth);
                n += 1;
            }
        }
    }
    let mean = sum / n as f64;
    println!("3D: bottom-row mean error {mean:+.4} of 1.5 rho g H ({n} samples)");
    assert!(n > 0, "no bottom-row particles sampled");
    assert!(mean.abs() < 0.03, "mean error {mean} ≥ 3 % of 1.5 ρ g H");
    assert_eq!(sim.wall_corrections, 0, "safety net fired");
}

/// A piston wave maker (`cases2d/wave_flume.ron` at a coarse l0 = 0.05 m:
/// 10 particle rows over the 0.5 m depth, 30 spacings per wavelength, the
/// wave height ≈ l0; still-water options) makes the wave linear theory
/// predicts: one wavelength from the paddle, the height fitted at the
/// forcing frequency over 4–8 s (after the front, before anything returns
/// from the far wall: `papers/wave_maker/`) is within the 5 % of
/// Biesel's H/S, and the phase advance between the gauges at 1 m and 2 m
/// gives the wavenumber of ω² = g k tanh k h within 5 %. Measured in the
/// paper: H/S −2.8 % and k +0.2 % here, H/S −0.1 % at l0 = 0.02 m; the
/// default options, which damp waves, give −51 % at this spacing. A paddle
/// whose motion did not reach the water, the wrong stroke or the wrong
/// phase speed fails it.
#[test]
fn a_piston_paddle_makes_the_biesel_wave() {
    use mpsbem::bem::signal::{biesel_piston, harmonic, wavenumber};
    let (g, omega) = (9.81, 2.0 * std::f64::consts::PI);
    let path = "cases2d/wave_flume.ron";
    // The case sets the still-water options.
    let case = common::case(path, &["spacing=0.05"]);
    let paddle = case.motions[0].translation.as_ref().expect("paddle sine");
    assert!((paddle.period - 1.0).abs() < 1e-12, "the fit is at T = 1 s");
    let stroke = 2.0 * paddle.amplitude[0];
    let depth = case.fluid_blocks[0].max.as_ref().expect("block top")[1];
    let mut sim = common::sim2(path, &["spacing=0.05"]);
    let gauges: Vec<usize> = ["h_1.00", "h_1.513", "h_2.00"]
        .iter()
        .map(|g| {
            sim.probes
                .iter()
                .position(|p| p.name() == *g)
                .expect("gauge in the case")
        })
        .collect();
    let (mut t, mut eta) = (Vec::new(), vec![Vec::new(); 3]);
    while sim.time < 8.0 - 1e-9 {
        sim.step().expect("step");
        if sim.time >= 4.0 {
            let v = sim.probe_values();
            t.push(sim.time);
            for (e, &k) in eta.iter_mut().zip(&gauges) {
                e.push(v[k] - depth);
            }
        }
    }
    let fit = |e: &[f64]| {
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let centred: Vec<f64> = e.iter().map(|v| v - mean).collect();
        harmonic(&t, &centred, omega, 4.0, 8.0)
    };
    let [at1, at_l, at2] = [fit(&eta[0]), fit(&eta[1]), fit(&eta[2])];
    let k = wavenumber(omega, g, depth);
    let hs = 2.0 * at_l.0.hypot(at_l.1) / stroke / biesel_piston(k, depth);
    // a cos(ωt − φ): φ = atan2(im, re) grows by k per metre.
    let phase = |z: (f64, f64)| z.1.atan2(z.0);
    let advance = (phase(at2) - phase(at1)).rem_euclid(2.0 * std::f64::consts::PI);
    let k_ratio = advance / 1.0 / k;
    println!("H/S at one wavelength {hs:.4} of Biesel; wavenumber {k_ratio:.4} of linear");
    assert!((hs - 1.0).abs() < 0.05, "H/S {hs} of Biesel's");
    assert!(
        (k_ratio - 1.0).abs() < 0.05,
        "wavenumber {k_ratio} of linear"
    );
    assert_eq!(sim.wall_corrections, 0, "safety net fired");
}
