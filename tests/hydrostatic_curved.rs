//! Water at rest in curved tanks: a circle (2D) and a sphere (3D), filled
//! from the wall's inside below a level. After settling, the time-mean
//! pressure in each depth band matches ρ g (depth) within 3 % of ρgH (the
//! issue's bound, as in `tests/hydrostatic.rs`), no particle is ever
//! outside the wall, and the wall safety net never fires.
//!
//! Depth is measured from the water's top at the time of the sample: the
//! mean over the central columns (width l0) of the highest particle, +
//! l0/2, the definition `tests/hydrostatic.rs` uses once at the start. In a
//! box the top does not move; in a curved tank it sinks by ≈ 1 l0 while the
//! water settles into the lattice's gaps along the wall (the fill keeps
//! every particle at least l0/2 from the wall, so next to a curve most are
//! farther), and measuring from the filled top would report that sinking
//! (5 % of ρgH at R = 20 l0) as a pressure error. Particles within 2 l0 of
//! the top are left out: free-surface particles are set to P = 0 by the
//! method, not by hydrostatics. The water below is cut into four depth
//! bands, each compared on its own, so a curved-wall error near the bottom
//! cannot hide in an average (2D). Both cases are also judged by a
//! least-squares fit of P against depth: dP/dz within 3 % of ρg and the
//! fitted surface within one spacing of the measured top.
//!
//! The max spurious speed is asserted only by the ignored tests at the end:
//! water at rest churns at ≈ 0.1 sqrt(gH) in these tanks. Not because the
//! wall is curved: tangent-plane mirrors of a circle of R = 20 l0 miss
//! 1.4 % of n0 at l0/2 from the wall (continuum integral, re = 3.1 l0),
//! which the PPE absorbs by packing the wall row (settled n/n0 = 1.005
//! there), and exact images (reflected through the circle's centre) left
//! the speed within run-to-run scatter (0.099 against 0.105 sqrt(gH) with
//! the corrected gradient and hydrostatic mirrors). What matters is the
//! arrangement: the scheme holds still only the aligned square lattice, an
//! exact equilibrium it is never driven away from (`tests/hydrostatic.rs`),
//! and a fill cut by a curved wall cannot start from it or settle into it.
//! A square tank turned by 20° against the lattice, flat walls and all,
//! churns as much. The measured trigger is the free-surface condition:
//! P = 0 sits at the centres of the flagged particles, and away from the
//! aligned box those sit at different depths (a staircase surface, contact
//! lines on a curved wall, fill gaps along the wall flagged several
//! spacings down), so it puts sideways pressure steps of up to ρ g l0 per
//! spacing into the water (`papers/near_wall_flow/` has the measurements).

mod common;
use mpsbem::dim::Vector;
use mpsbem::sim::Simulation;

const BANDS: usize = 4;

/// Depth of the free-surface layer, in spacings: the rows the density test
/// flags and the two below them.
const SURFACE_LAYER: f64 = 3.0;

struct Curved {
    /// Time-mean error per depth band (shallow to deep), in ρgH.
    band_error: [f64; BANDS],
    band_samples: [usize; BANDS],
    max_speed_over_sqrt_gh: f64,
    /// The same over the particles more than [`SURFACE_LAYER`] below the
    /// top: the water along the curved wall and in the bulk, without the
    /// free surface and its contact lines with the wall.
    max_speed_below_surface_layer: f64,
    particles_outside: usize,
    wall_corrections: u64,
    depth: f64,
    /// Least-squares fit P = ρg (slope · depth + head) over the samples:
    /// slope 1 and head 0 is hydrostatics from the measured top.
    slope: f64,
    head: f64,
    /// How far the top sank from the fill to the end of the run [m].
    top_drop: f64,
}

/// The water's top: mean over the columns (l0 wide) that `central` admits
/// of the highest particle, + l0/2.
fn water_top<const D: usize>(
    pos: &[Vector<D>],
    l0: f64,
    central: &impl Fn(&Vector<D>) -> bool,
) -> f64 {
    let mut columns: std::collections::HashMap<Vec<i64>, f64> = Default::default();
    for p in pos {
        let key: Vec<i64> = (0..D - 1).map(|k| (p[k] / l0).floor() as i64).collect();
        // A column is central by its centre, not by the particle: a
        // particle of the wall layer low down at the edge of the central
        // disc (3D) would otherwise count as its column's top.
        let mut centre = *p;
        for k in 0..D - 1 {
            centre[k] = (key[k] as f64 + 0.5) * l0;
        }
        if !central(&centre) {
            continue;
        }
        let top = columns.entry(key).or_insert(f64::MIN);
        *top = top.max(p[D - 1]);
    }
    columns.values().sum::<f64>() / columns.len() as f64 + 0.5 * l0
}

fn measure<const D: usize>(
    sim: &mut Simulation<D>,
    settle: f64,
    end: f64,
    outside: impl Fn(&Vector<D>) -> bool,
    central: impl Fn(&Vector<D>) -> bool,
) -> Result<Curved, String> {
    let l0 = sim.params.spacing;
    let rho = sim.params.density;
    let g = sim.params.gravity.norm();
    let pos = &sim.state.particles.position;
    let top0 = water_top(pos, l0, &central);
    let mut top = top0;
    let bottom = pos.iter().map(|p| p[D - 1]).fold(f64::MAX, f64::min) - 0.5 * l0;
    let depth = top0 - bottom;
    let scale = rho * g * depth;
    let mut outside_count = pos.iter().filter(|p| outside(p)).count();
    sim.run_to(settle).map_err(|e| e.to_string())?;
    let (mut sum, mut count) = ([0.0; BANDS], [0usize; BANDS]);
    let mut max_speed: f64 = 0.0;
    let mut max_below: f64 = 0.0;
    // Sums for the fit of P/(ρg) against depth.
    let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    // Bands cover depths from 2 l0 below the top down to the bottom, as
    // settled.
    let shallowest = 2.0 * l0;
    let settled = water_top(&sim.state.particles.position, l0, &central) - bottom;
    let band_width = (settled - shallowest) / BANDS as f64;
    while sim.time < end {
        for _ in 0..5 {
            sim.step().map_err(|e| e.to_string())?;
        }
        let p = &sim.state.particles;
        top = water_top(&p.position, l0, &central);
        for (x, &pr) in p.position.iter().zip(&p.pressure) {
            let d = top - x[D - 1];
            if d >= shallowest {
                let band = (((d - shallowest) / band_width) as usize).min(BANDS - 1);
                sum[band] += (pr - rho * g * d) / scale;
                count[band] += 1;
                let y = pr / (rho * g);
                n += 1.0;
                sx += d;
                sy += y;
                sxx += d * d;
                sxy += d * y;
            }
            if outside(x) {
                outside_count += 1;
            }
        }
        for (u, x) in p.velocity.iter().zip(&p.position) {
            max_speed = max_speed.max(u.norm());
            if top - x[D - 1] > SURFACE_LAYER * l0 {
                max_below = max_below.max(u.norm());
            }
        }
    }
    let mut band_error = [0.0; BANDS];
    for b in 0..BANDS {
        band_error[b] = sum[b] / count[b].max(1) as f64;
    }
    let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    Ok(Curved {
        slope,
        head: (sy - slope * sx) / n,
        band_error,
        band_samples: count,
        max_speed_over_sqrt_gh: max_speed / (g * depth).sqrt(),
        max_speed_below_surface_layer: max_below / (g * depth).sqrt(),
        particles_outside: outside_count,
        wall_corrections: sim.wall_corrections,
        depth,
        top_drop: top0 - top,
    })
}

fn report(label: &str, h: &Curved, l0: f64) {
    println!(
        "{label}: H = {:.3} m, top sank {:.2} l0; mean pressure error per depth band (shallow → deep) {:?} rhogH \
         (samples {:?}); fit: dP/dz = {:.4} rho g, head at the top {:+.2} l0; max speed {:.4} sqrt(gH) ({:.4} below the surface layer); outside {}; wall corrections {}",
        h.depth,
        h.top_drop / l0,
        h.band_error.map(|e| (e * 1e4).round() / 1e4),
        h.band_samples,
        h.slope,
        h.head / l0,
        h.max_speed_over_sqrt_gh,
        h.max_speed_below_surface_layer,
        h.particles_outside,
        h.wall_corrections
    );
}

/// Fitted hydrostatics: dP/dz within 3 % of ρg, and the fitted surface
/// within one spacing of the measured top (the top is known only to about
/// a spacing: it is a particle centre + l0/2, and in 3D the highest particle
/// of an l0-wide column of a disordered surface sits lower than the mean).
fn check_fit(label: &str, h: &Curved, l0: f64) {
    assert!(
        (h.slope - 1.0).abs() < 0.03,
        "{label}: dP/dz = {} rho g, not within 3 %",
        h.slope
    );
    assert!(
        h.head.abs() < l0,
        "{label}: the fitted surface is {} l0 from the measured top",
        h.head / l0
    );
    check_containment(label, h);
}

/// Every depth band within 3 % of ρgH of ρ g (depth).
fn check_bands(label: &str, h: &Curved) {
    for (b, e) in h.band_error.iter().enumerate() {
        assert!(h.band_samples[b] > 0, "{label}: depth band {b} is empty");
        assert!(
            e.abs() < 0.03,
            "{label}: band {b} mean error {e} ≥ 3 % of ρgH"
        );
    }
}

fn check_containment(label: &str, h: &Curved) {
    assert_eq!(
        h.particles_outside, 0,
        "{label}: particles outside the wall"
    );
    assert_eq!(
        h.wall_corrections, 0,
        "{label}: safety net fired: mirrors let a particle reach the wall"
    );
}

/// The circular tank with the given overrides, settled over 1 s and
/// measured over the next; and its spacing.
fn circle_2d(sets: &[&str]) -> (Curved, f64) {
    let mut sim = common::sim2("cases2d/hydrostatic_circle.ron", sets);
    let c = Vector::<2>::new(0.2, 0.2);
    let h = measure(
        &mut sim,
        1.0,
        2.0,
        |x| (x - c).norm() >= 0.2,
        |x| (x[0] - c[0]).abs() < 0.1,
    )
    .expect("run");
    (h, sim.params.spacing)
}

/// The circular tank with the given overrides, settled over 1 s and
/// measured over the next: band means and the fit against depth.
fn check_circle_2d(label: &str, sets: &[&str]) {
    let (h, l0) = circle_2d(sets);
    report(label, &h, l0);
    check_bands(label, &h);
    check_fit(label, &h, l0);
}

#[test]
fn hydrostatic_circle_2d_pressure_matches_depth() {
    check_circle_2d("2D circle", &[]);
}

#[test]
fn hydrostatic_sphere_3d_pressure_matches_depth() {
    let mut sim = common::sim3("cases3d/hydrostatic_sphere.ron", &[]);
    let c = Vector::<3>::new(0.15, 0.15, 0.15);
    let h = measure(
        &mut sim,
        0.6,
        1.0,
        |x| (x - c).norm() >= 0.15,
        |x| (x.xy() - c.xy()).norm() < 0.07,
    )
    .expect("run");
    let l0 = sim.params.spacing;
    report("3D sphere", &h, l0);
    // The band means carry the top's measurement bias (+0.5 l0 of head,
    // 5 % of ρgH at H = 9 l0), so 3D is judged by the fit.
    check_fit("3D sphere", &h, l0);
}

/// The still-water options with the free-surface pressure extrapolated to
/// the estimated surface (`mps.surface_pressure`, `mps::free_surface`), on
/// the fill conforming to the wall (`WALL_LAYER`): every band +0.9…+1.4 %
/// of ρgH and dP/dz = 0.998–1.001 ρg over PPE tolerances 5e-7…2e-6; with
/// the still-water options and the layer but P = 0 at the centres, every
/// band reads −2.0 % (`hydrostatic_circle_2d_velocities_stay_small`).
/// Without the layer the water sinks 0.5–1 l0 into the fill's gaps along
/// the wall and churns, and the same measurement is chaotic: dP/dz from
/// 0.960 to 1.053 ρg as the tolerance goes from 1e-6 to 5e-7 or 2e-6, so
/// it could not be a test of the surface condition. The bound is the
/// module's 3 %, and the fit's: the pressure must follow depth from the
/// measured top.
#[test]
fn hydrostatic_circle_2d_surface_pressure_matches_depth() {
    let mut sets: Vec<&str> = common::STILL_WATER_OPTIONS.to_vec();
    sets.push(SURFACE_PRESSURE);
    sets.push(WALL_LAYER);
    check_circle_2d("2D circle, surface pressure", &sets);
}

/// The surface condition at the estimated surface, without the scan test
/// (which made these tanks blow up: `papers/near_wall_flow/`).
const SURFACE_PRESSURE: &str = "mps.surface_pressure=(max_depth: 2.0, scan: None)";

/// The fill conforming to the wall (`geometry::wall_layer`): no gaps along the
/// wall flagged free surface at the start.
const WALL_LAYER: &str = "fluid_blocks.0.wall_layer=true";

/// The free-surface test's threshold for the circle, `n* < 0.93 n0`
/// instead of the default 0.97. With 0.97, second-row particles next to
/// the wall at the contact lines sit at n/n0 ≈ 0.93–0.97 and are flagged
/// in and out (0.66 changes per 0.02 s frame over 1–2 s), each time
/// switching between `P = 0` and about ρ g l0: that is the contact lines'
/// churn (0.034 sqrt(gH) there). At 0.93 none is flagged below the top
/// row and the largest speed over 1–2 s drops to 0.012 sqrt(gH)
/// (`papers/near_wall_flow/`). Keeping a flag until n/n0 > 0.97 once it
/// was set (hysteresis) made it worse (0.068): it is the flagging of
/// those particles, not its flicker alone. Not in
/// `common::STILL_WATER_OPTIONS`: the second row of a 3D lattice reads
/// 0.929 at re = 3.1 l0, at the threshold, and the turned square is not
/// helped (0.19 against 0.16).
const SURFACE_BETA: &str = "mps.surface_beta=0.93";

/// The circle with the best measured options (the still-water options,
/// the wall layer and the surface threshold 0.93, P = 0 at the centres),
/// settled over 1 s and measured over the next; and its spacing.
fn circle_with_still_water_options() -> (Curved, f64) {
    let mut sets: Vec<&str> = common::STILL_WATER_OPTIONS.to_vec();
    sets.push(WALL_LAYER);
    sets.push(SURFACE_BETA);
    circle_2d(&sets)
}

/// Below the free-surface layer (more than 3 l0 under the top) the water
/// along the curved wall and in the bulk stays under the 1 % of
/// sqrt(gH) over 1–2 s with the still-water options, the wall layer and
/// the surface threshold 0.93 (0.0057 here, sampled every fifth step;
/// 0.0085 with the default threshold 0.97, the layer at the markers),
/// while the surface layer and
/// its contact lines with the wall reach 0.012 (the ignored test below;
/// 0.035 with 0.97). With 0.97 the motion started at the contact lines
/// and spread down later (below the layer 0.014 over 2–3.5 s, 0.03 over
/// 3.5–5 s), so this bounds the first second after settling, not a
/// steady state. Below the layer the defaults
/// reach 0.11 sqrt(gH) and the still-water options with the surface
/// pressure 0.16 (the other tests here print it), so the bound is not one
/// any scheme meets.
#[test]
fn hydrostatic_circle_2d_still_below_the_surface_layer() {
    let (h, l0) = circle_with_still_water_options();
    report("2D circle, below the surface layer", &h, l0);
    check_containment("2D circle", &h);
    assert!(
        h.max_speed_below_surface_layer < 0.01,
        "spurious speed below the surface layer {} sqrt(gH)",
        h.max_speed_below_surface_layer
    );
}

/// The bound on spurious flow in the curved tank (1 % of sqrt(gH)).
/// Not met: 0.07–0.14 sqrt(gH) over 1–2 s with the defaults; 0.10 with the
/// corrected gradient and hydrostatic mirrors, slowly decaying (≈ 0.04 by
/// 6 s); 0.32 with all the still-water options, whose shifting drives a
/// steady flow up the wall next to the contact lines (time mean 0.09
/// sqrt(gH)). The turned square below fails the same way, so the cause is
/// the particle arrangement, not the curvature (module doc). With the
/// surface pressure at the estimated surface (run here): 0.111 against
/// 0.141 without it, with the defaults; 0.284 against 0.283 with the
/// still-water options. With the fill conforming to the wall as well
/// (`WALL_LAYER`): 0.140 against 0.126 without it, with the defaults; the
/// wall rows no longer collapse into the fill's gaps (0.05 sqrt(gH) at
/// 0.1 s against 0.32), but the defaults' own churn (0.11 in the aligned
/// box) remains. With the still-water options, the wall layer and P = 0
/// at the centres: 0.035 sqrt(gH) (every depth band −2.0 % of ρgH, the
/// centres' −l0/(2H) offset, dP/dz = 1.000 ρg); adding the surface
/// pressure: 0.33; the surface test at 2.1 l0 instead: 0.058; the
/// still-water options without the layer: 0.26. The best measured, run
/// here: the same with the surface threshold β = 0.93 (`SURFACE_BETA`),
/// 0.0124 (0.0119 with the layer in front of the markers; the same bands
/// and fit); what is left is a steady pump in the
/// second row, also in the aligned box (`papers/near_wall_flow/`).
#[test]
#[ignore = "known failure: still water moves at 0.012 sqrt(gH) in the circle with the still-water options, the wall layer and surface_beta 0.93 (0.035 with 0.97, 0.14 with the defaults)"]
fn hydrostatic_circle_2d_velocities_stay_small() {
    let (h, l0) = circle_with_still_water_options();
    report("2D circle", &h, l0);
    assert!(
        h.max_speed_over_sqrt_gh < 0.01,
        "spurious speed {} sqrt(gH)",
        h.max_speed_over_sqrt_gh
    );
}

/// The same bound in a square tank turned by 20° against the fill lattice,
/// with the still-water options that meet it in the aligned box
/// (`tests/hydrostatic.rs`). The walls are flat, so the tangent-plane
/// mirrors are exact, and the water still churns (0.24 sqrt(gH), time mean
/// 0.09; 0.43 in this test at the commit that added the surface pressure):
/// a flat-walled reproducer of the circle's failure. With the surface
/// pressure at the estimated surface: 0.34; with the fill conforming to
/// the wall as well: 0.24; with the wall layer and without the surface
/// pressure (run here): 0.15, while the layer stood up to 0.48 l0 above
/// the lattice's top row at the walls; with the layer stopped at that row
/// (`tests/fill_conforming.rs`): 0.049 (0.036 below the surface layer),
/// and with the surface threshold 0.93 as well 0.019 (0.013 below it);
/// with the layer's places taken from the lattice instead of the markers
/// (`geometry::wall_layer`): 0.027 (0.0058 below the surface layer), and
/// 0.011 over 1–2 s with the threshold 0.93 (`papers/near_wall_flow/`,
/// "The layer from the lattice"). The fastest particles are in the
/// surface layer and at the contact lines, not along the walls below.
#[test]
#[ignore = "known failure: still water moves at 0.027 sqrt(gH) in the turned square with the still-water options and the wall layer (0.011 with surface_beta 0.93)"]
fn hydrostatic_turned_box_2d_velocities_stay_small() {
    let mut sets: Vec<&str> = common::STILL_WATER_OPTIONS.to_vec();
    sets.push(WALL_LAYER);
    let mut sim = common::sim2("cases2d/hydrostatic_turned_box.ron", &sets);
    let c = Vector::<2>::new(0.3, 0.3);
    let (sin, cos) = 20f64.to_radians().sin_cos();
    // Outside the square: beyond a half side along either turned axis.
    let outside = move |x: &Vector<2>| {
        let r = x - c;
        let (u, v) = (r[0] * cos + r[1] * sin, r[1] * cos - r[0] * sin);
        u.abs() >= 0.2 || v.abs() >= 0.2
    };
    let h = measure(&mut sim, 1.0, 2.0, outside, |x| (x[0] - c[0]).abs() < 0.1).expect("run");
    report("2D turned box", &h, sim.params.spacing);
    check_containment("2D turned box", &h);
    assert!(
        h.max_speed_over_sqrt_gh < 0.01,
        "spurious speed {} sqrt(gH)",
        h.max_speed_over_sqrt_gh
    );
}
