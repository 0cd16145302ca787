//! `output.pressure_average`: a pressure probe written as its running time
//! average. The hydrostatic tank is run twice, deterministically, with a
//! probe row after every step: once instantaneous, once averaged over a
//! 0.05 s window. Each averaged row must be the trapezoidal mean of the
//! instantaneous rows over the trailing window (the flow itself must not
//! change: the level gauge agrees exactly), and the averaged series must be
//! smoother than the instantaneous one (its step-to-step changes smaller).
//! On 2 and 3 thread ranks the averaged probes must be the serial ones.

mod common;

fn run(extra: &[&str], name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = common::tmp::TmpDir::new(name);
    let mut sets = vec!["time.end=0.2", "output.interval=1e-6", "output.vtk=false"];
    sets.extend_from_slice(extra);
    let mut sim = common::sim2("cases2d/hydrostatic.ron", &sets);
    sim.run(&dir, true).expect("the run completes");
    mpsbem::output::read_csv(&dir.join("probes.csv")).unwrap()
}

/// Mean of the piecewise-linear signal through `(t, x)` over `[a, b]`.
fn window_mean(t: &[f64], x: &[f64], a: f64, b: f64) -> f64 {
    let mut integral = 0.0;
    for k in 1..t.len() {
        let (lo, hi) = (t[k - 1].max(a), t[k].min(b));
        if hi > lo {
            let at = |s: f64| x[k - 1] + (x[k] - x[k - 1]) * (s - t[k - 1]) / (t[k] - t[k - 1]);
            integral += 0.5 * (at(lo) + at(hi)) * (hi - lo);
        }
    }
    integral / (b - a)
}

#[test]
fn averaged_pressure_probe_is_the_trailing_window_mean() {
    let window = 0.05;
    let (names, plain) = run(&[], "pressure_average_plain");
    let (_, avg) = run(&["output.pressure_average=0.05"], "pressure_average_window");
    assert_eq!(plain.len(), avg.len(), "same steps");
    assert!(plain.len() > 100, "{} rows", plain.len());
    let p = names.iter().position(|n| n == "bottom_centre").unwrap();
    let level = names.iter().position(|n| n == "level_centre").unwrap();
    // Samples are taken after each step: rows 1.. of the plain run.
    let t: Vec<f64> = plain[1..].iter().map(|r| r[0]).collect();
    let x: Vec<f64> = plain[1..].iter().map(|r| r[p]).collect();
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut checked = 0;
    for (row, same) in avg[1..].iter().zip(&plain[1..]) {
        assert_eq!(row[0], same[0]);
        assert_eq!(
            row[level], same[level],
            "the averaging must not change the flow"
        );
        let (a, b) = (row[0] - window, row[0]);
        if a > t[0] {
            let expect = window_mean(&t, &x, a, b);
            assert!(
                (row[p] - expect).abs() < 1e-9 * scale,
                "t = {b}: averaged {} vs window mean {expect}",
                row[p]
            );
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked} rows checked");
    let roughness = |v: &[f64]| v.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    let late = |rows: &[Vec<f64>]| -> Vec<f64> {
        rows.iter().filter(|r| r[0] > 0.1).map(|r| r[p]).collect()
    };
    let (rough_plain, rough_avg) = (roughness(&late(&plain)), roughness(&late(&avg)));
    println!(
        "step-to-step variation after 0.1 s: plain {rough_plain:.1} Pa, averaged {rough_avg:.1} Pa"
    );
    assert!(rough_avg < 0.5 * rough_plain);
}

/// On several ranks each sample of the window mean is reduced over the
/// ranks' particles before it enters the mean, so the averaged probe of a
/// 2- and a 3-rank run is the serial one: the same rows, the level gauge
/// and the averaged bottom pressure equal to 1e-6 of their scales (the PPE
/// solved to 1e-10 on both; `tests/parallel_steps.rs` bounds the fields'
/// difference far below that).
#[test]
fn averaged_probe_on_several_ranks_is_the_serial_one() {
    use mpsbem::parallel::{DecompositionKind, RankedSimulation, ThreadComm};
    let sets = [
        "time.end=0.1",
        "output.interval=0.002",
        "output.vtk=false",
        "output.pressure_average=0.05",
        "solver.rel_tol=1e-10",
        "solver.max_iter=2000",
        // Near the top, in the last slab: rank 0, which writes the probes,
        // neither owns nor holds as ghosts the particles around it.
        "output.probes.1.point=[0.2, 0.27]",
    ];
    let serial_dir = common::tmp::TmpDir::new("pressure_average_serial");
    let mut sim = common::sim2("cases2d/hydrostatic.ron", &sets);
    sim.run(&serial_dir, true).expect("serial run");
    let (names, serial) = mpsbem::output::read_csv(&serial_dir.join("probes.csv")).unwrap();
    let column = |name: &str| names.iter().position(|n| n == name).unwrap();
    let (p, top, level) = (
        column("bottom_centre"),
        column("mid_depth"),
        column("level_centre"),
    );
    let scale = |k: usize| serial.iter().fold(0.0f64, |m, r| m.max(r[k].abs()));
    let (scale_p, scale_top, scale_level) = (scale(p), scale(top), scale(level));
    assert!(
        scale_top > 100.0,
        "the top probe reads {scale_top} Pa: not in the water"
    );
    for ranks in [2, 3] {
        let dir = common::tmp::TmpDir::new(&format!("pressure_average_{ranks}_ranks"));
        ThreadComm::run_owned(ranks, |c| {
            let s = common::setup2("cases2d/hydrostatic.ron", &sets);
            let mut sim = RankedSimulation::new(s, Box::new(c), DecompositionKind::Slabs, None)
                .expect("ranked setup");
            sim.run(&dir, true).expect("ranked run");
        });
        let (_, rows) = mpsbem::output::read_csv(&dir.join("probes.csv")).unwrap();
        assert_eq!(rows.len(), serial.len(), "{ranks} ranks: same rows");
        let (mut dp, mut dt, mut dl) = (0.0f64, 0.0f64, 0.0f64);
        for (a, b) in rows.iter().zip(&serial) {
            assert_eq!(a[0], b[0], "{ranks} ranks: same output times");
            // NaN (a probe with no particle) fails the comparison below.
            let diff = |k: usize, s: f64| {
                let d = (a[k] - b[k]).abs() / s;
                if d.is_nan() {
                    f64::INFINITY
                } else {
                    d
                }
            };
            dp = dp.max(diff(p, scale_p));
            dt = dt.max(diff(top, scale_top));
            dl = dl.max(diff(level, scale_level));
        }
        println!(
            "{ranks} ranks: averaged pressure within {dp:.1e} (bottom) and {dt:.1e} (top), level within {dl:.1e} of scale"
        );
        assert!(
            dp < 1e-6 && dt < 1e-6 && dl < 1e-6,
            "{ranks} ranks: {dp:.1e} / {dt:.1e} / {dl:.1e}"
        );
    }
}
