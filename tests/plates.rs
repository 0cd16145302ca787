//! Thin plates in running flows (2D): no particle ever passes through a
//! plate. Every step, each particle's move (tracked by id, since particles
//! are re-sorted) is tested against the plate segment: a move whose path
//! crosses the plate's line below its top edge is a crossing. Going over the
//! free top edge is allowed and, in the dam break, must happen.
//!
//! - `cases2d/plate_two_levels.ron`: a plate divides a tank with 0.3 m of
//!   water on one side and 0.1 m on the other; each side must hold its own
//!   hydrostatic pressure (the plate carries the difference).
//! - `cases2d/dam_break_plate.ron` at a/20: the surge hits a 0.1 m plate,
//!   runs up it and spills over.

mod common;
use mpsbem::sim::Simulation;
use std::collections::HashMap;

/// The plate x = `x_plate`, from the floor to `top`.
struct PlateLine {
    x: f64,
    top: f64,
}

/// Steps to `end`, counting moves through the plate; calls `each` after
/// every step.
fn run_counting(
    sim: &mut Simulation<2>,
    plate: &PlateLine,
    end: f64,
    mut each: impl FnMut(&Simulation<2>),
) -> usize {
    let mut crossings = 0;
    let mut before: HashMap<u64, [f64; 2]> = HashMap::new();
    let snapshot = |sim: &Simulation<2>, map: &mut HashMap<u64, [f64; 2]>| {
        map.clear();
        let p = &sim.state.particles;
        for (id, x) in p.id.iter().zip(&p.position) {
            map.insert(*id, [x.x, x.y]);
        }
    };
    snapshot(sim, &mut before);
    while sim.time < end - 1e-12 {
        sim.step().expect("step succeeds");
        let p = &sim.state.particles;
        for (id, x) in p.id.iter().zip(&p.position) {
            let a = before[id];
            let (da, db) = (a[0] - plate.x, x.x - plate.x);
            if da * db < 0.0 {
                // Height where the straight move meets the plate's line.
                let y = a[1] + (x.y - a[1]) * da / (da - db);
                if y < plate.top {
                    crossings += 1;
                }
            }
        }
        each(sim);
        snapshot(sim, &mut before);
    }
    crossings
}

#[test]
fn two_levels_stay_apart_and_each_side_is_hydrostatic() {
    let mut sim = common::sim2("cases2d/plate_two_levels.ron", &[]);
    let plate = PlateLine { x: 0.2, top: 0.35 };
    let l0 = sim.params.spacing;
    let rho_g = sim.params.density * sim.params.gravity.norm();
    let (h_left, h_right) = (0.3, 0.1);
    // Bottom two rows, three spacings away from the side walls and the plate.
    let (mut err, mut count) = ([0.0; 2], [0usize; 2]);
    let crossings = run_counting(&mut sim, &plate, 1.5, |sim| {
        if sim.time < 0.5 {
            return;
        }
        let p = &sim.state.particles;
        for (x, pr) in p.position.iter().zip(&p.pressure) {
            let side = usize::from(x.x > plate.x);
            let (lo, hi, h) = if side == 0 {
                (0.0, plate.x, h_left)
            } else {
                (plate.x, 0.4, h_right)
            };
            if x.y < 2.0 * l0 && x.x > lo + 3.0 * l0 && x.x < hi - 3.0 * l0 {
                err[side] += (pr - rho_g * (h - x.y)) / (rho_g * h);
                count[side] += 1;
            }
        }
    });
    let mean = [err[0] / count[0] as f64, err[1] / count[1] as f64];
    let left = sim
        .state
        .particles
        .position
        .iter()
        .filter(|x| x.x < plate.x)
        .count();
    eprintln!(
        "two levels: crossings {crossings}, left count {left} of 600, bottom pressure error \
         (time mean, fraction of ρgH of each side) left {:+.4} right {:+.4}, wall corrections {}",
        mean[0], mean[1], sim.wall_corrections
    );
    assert_eq!(crossings, 0, "particles crossed the plate");
    assert_eq!(left, 600, "the left chamber lost or gained particles");
    // The hydrostatic bound (3 % of ρgH), applied per chamber: the
    // plate must carry the full head difference.
    assert!(
        mean[0].abs() < 0.03,
        "left bottom pressure error {}",
        mean[0]
    );
    assert!(
        mean[1].abs() < 0.03,
        "right bottom pressure error {}",
        mean[1]
    );
}

#[test]
fn dam_break_spills_over_a_plate_but_never_through_it() {
    let mut sim = common::sim2("cases2d/dam_break_plate.ron", &["spacing=0.0073"]);
    let plate = PlateLine { x: 0.3, top: 0.1 };
    let mut max_beyond = 0;
    let crossings = run_counting(&mut sim, &plate, 0.6, |sim| {
        let beyond = sim
            .state
            .particles
            .position
            .iter()
            .filter(|x| x.x > plate.x)
            .count();
        max_beyond = max_beyond.max(beyond);
    });
    eprintln!(
        "dam break on a plate: crossings {crossings}, up to {max_beyond} particles past the plate \
         (over its top), wall corrections {}, removed {}",
        sim.wall_corrections, sim.removed
    );
    assert_eq!(crossings, 0, "particles crossed the plate");
    // Spray thrown out of the open tank is removed and counted; it is no
    // error by itself (the default throws 33 of 3200 particles out by
    // 0.6 s at a/40, none here): whether the scheme made the energy it
    // carries is `tests/energy.rs`'s check, on this case too.
    // The surge runs up the plate and spills over the free edge: the edge
    // treatment must let water round it, not act as a wall to the sky.
    assert!(
        max_beyond > 20,
        "only {max_beyond} particles got over the plate"
    );
}
