//! The fill of a wall's inside with `wall_layer` (an option,
//! `geometry::wall_layer`): against a circle and a turned square it leaves no
//! particle closer than l0/2 to the wall, no pair closer than l0/2, and no
//! gap along the wall (every point l0/2 from the wall below the top rows
//! has a particle within 0.6 l0; the plain lattice cut leaves gaps of a
//! whole spacing); at the first step no particle deep in the water is
//! flagged free surface; no particle stands above the lattice's top row;
//! against an aligned box it is the plain lattice,
//! in 2D and 3D; a horizontal cylinder and a turned prism hold their 2D
//! section's fill in every column,
//! and a circle and a sphere hold their water's volume.

mod common;

const WALL_LAYER: &str = "fluid_blocks.0.wall_layer=true";
use mpsbem::case::parse_case;
use mpsbem::case::setup::Setup;
use mpsbem::dim::Vector;
use mpsbem::sim::Simulation;

fn setup2(text: &str) -> Setup<2> {
    Setup::<2>::from_case(&parse_case(text, "test").expect("case parses")).expect("case sets up")
}

fn setup3(text: &str) -> Setup<3> {
    Setup::<3>::from_case(&parse_case(text, "test").expect("case parses")).expect("case sets up")
}

/// The particles of fill `a` with none of fill `b` within 1e-9 m.
fn moved<const D: usize>(a: &Setup<D>, b: &Setup<D>) -> Vec<Vector<D>> {
    a.particles
        .position
        .iter()
        .filter(|x| !b.particles.position.iter().any(|y| (*x - y).norm() < 1e-9))
        .copied()
        .collect()
}

struct FillFigures {
    /// Smallest distance of a particle from its nearest marker's plane [l0].
    clearance: f64,
    /// Smallest distance between two particles [l0].
    pair: f64,
    /// Largest distance from a point l0/2 in front of a marker (below the
    /// top two rows) to the nearest particle [l0].
    gap: f64,
}

fn figures(s: &Setup<2>) -> FillFigures {
    let (p, m, l0) = (&s.particles.position, &s.markers, s.params.spacing);
    let mut pair = f64::MAX;
    for i in 0..p.len() {
        for j in 0..i {
            pair = pair.min((p[i] - p[j]).norm());
        }
    }
    let nearest = |x: &Vector<2>| {
        (0..m.len())
            .min_by(|&a, &b| {
                (x - m.position[a])
                    .norm()
                    .total_cmp(&(x - m.position[b]).norm())
            })
            .expect("markers")
    };
    let clearance = p
        .iter()
        .map(|x| {
            let k = nearest(x);
            (x - m.position[k]).dot(&m.normal[k])
        })
        .fold(f64::MAX, f64::min);
    let top = p.iter().map(|x| x[1]).fold(f64::MIN, f64::max);
    let gap = (0..m.len())
        .map(|k| m.position[k] + m.normal[k] * (0.5 * l0))
        .filter(|c| c[1] < top - 2.0 * l0)
        .map(|c| p.iter().map(|x| (x - c).norm()).fold(f64::MAX, f64::min))
        .fold(0.0, f64::max);
    FillFigures {
        clearance: clearance / l0,
        pair: pair / l0,
        gap: gap / l0,
    }
}

/// Particles flagged free surface at the first step more than 3 l0 below
/// the fill's top.
fn deep_flags(s: Setup<2>) -> usize {
    let l0 = s.params.spacing;
    let mut sim = Simulation::new(s);
    let top = common::fluid_top(&sim.state.particles);
    sim.step().expect("step");
    let p = &sim.state.particles;
    p.position
        .iter()
        .zip(&p.free_surface)
        .filter(|(x, &s)| s && top - x[1] > 3.0 * l0)
        .count()
}

#[test]
fn fill_against_a_circle_and_a_turned_square_has_no_gaps() {
    for case in [
        "cases2d/hydrostatic_circle.ron",
        "cases2d/hydrostatic_turned_box.ron",
    ] {
        let f = figures(&common::setup2(case, &[WALL_LAYER]));
        let plain = figures(&common::setup2(case, &[]));
        println!(
            "{case}: clearance {:.3} l0, closest pair {:.3} l0, largest gap {:.3} l0 (plain lattice: {:.3}, {:.3}, {:.3})",
            f.clearance, f.pair, f.gap, plain.clearance, plain.pair, plain.gap
        );
        assert!(
            f.clearance >= 0.5 - 1e-6,
            "{case}: clearance {}",
            f.clearance
        );
        assert!(f.pair >= 0.5, "{case}: closest pair {} l0", f.pair);
        assert!(f.gap < 0.6, "{case}: gap {} l0 along the wall", f.gap);
        // The plain cut does leave the gaps this test is about.
        assert!(plain.gap > 0.9, "{case}: plain gap {}", plain.gap);
    }
}

/// The layer stops at the lattice's top row. The turned square's lattice
/// (aligned with its lower corner) has its top row 1.13 l0 below the
/// level; a layer filled up to l0/2 below the level stood up to 0.48 l0
/// above that row at the walls, a step in the surface at both contact
/// lines, and the still water churned at 0.15 sqrt(gH) over 1–2 s with the
/// still-water options (0.049 with the layer stopped at the row,
/// `papers/near_wall_flow/`, "The layer's top").
#[test]
fn fill_against_a_turned_square_keeps_the_lattice_top() {
    for case in [
        "cases2d/hydrostatic_circle.ron",
        "cases2d/hydrostatic_turned_box.ron",
    ] {
        let top = |sets: &[&str]| {
            let s = common::setup2(case, sets);
            let t = s
                .particles
                .position
                .iter()
                .map(|x| x[1])
                .fold(f64::MIN, f64::max);
            t / s.params.spacing
        };
        let (conforming, plain) = (top(&[WALL_LAYER]), top(&[]));
        println!("{case}: top particle {conforming:.3} l0 (plain lattice {plain:.3} l0)");
        assert!(
            conforming <= plain + 1e-6,
            "{case}: the layer stands {} l0 above the lattice's top row",
            conforming - plain
        );
    }
}

#[test]
fn fill_against_a_circle_flags_no_deep_particle() {
    let case = "cases2d/hydrostatic_circle.ron";
    let conforming = deep_flags(common::setup2(case, &[WALL_LAYER]));
    let plain = deep_flags(common::setup2(case, &[]));
    println!("deep free-surface flags at the first step: {conforming} (plain lattice {plain})");
    assert_eq!(conforming, 0);
    assert!(plain > 50, "plain lattice: {plain}");
}

#[test]
fn fill_against_an_aligned_box_is_the_plain_lattice() {
    let text = |layer: bool| {
        format!(
            "(dim: 2, spacing: 0.01, walls: [Box(name: \"tank\", min: [0.0, 0.0], max: [0.4, 0.5], open: [Top])],
              fluid_blocks: [(inside: \"tank\", level: 0.3, wall_layer: {layer})], time: (end: 0.1))"
        )
    };
    let (a, b) = (setup2(&text(true)), setup2(&text(false)));
    assert_eq!(b.particles.len(), 1200);
    assert_eq!(a.particles.len(), b.particles.len());
    // Every particle of the one fill has one of the other within 1e-9 m.
    let moved = moved(&a, &b);
    println!("moved: {moved:?}");
    assert_eq!(moved.len(), 0, "particles moved");
}

/// The 3D aligned box: its wall rows are the lattice's own, so the
/// conforming fill must add nothing and move nothing, as in 2D.
#[test]
fn fill_against_an_aligned_3d_box_is_the_plain_lattice() {
    let text = |layer: bool| {
        format!(
            "(dim: 3, spacing: 0.02, walls: [Box(name: \"tank\", min: [0.0, 0.0, 0.0], max: [0.2, 0.12, 0.3], open: [Top])],
              fluid_blocks: [(inside: \"tank\", level: 0.16, wall_layer: {layer})], time: (end: 0.1))"
        )
    };
    let (a, b) = (setup3(&text(true)), setup3(&text(false)));
    assert_eq!(b.particles.len(), 10 * 6 * 8);
    assert_eq!(a.particles.len(), b.particles.len());
    assert_eq!(moved(&a, &b).len(), 0, "particles moved");
}

/// A 2D tank extruded 4 spacings between flat end caps holds the 2D
/// tank's fill in every lattice column along the axis, particle for
/// particle in number and none off its column, with and without the wall
/// layer: the circle as a horizontal cylinder (analytic walls) and the
/// turned square as a prism (an STL mesh). Where a side wall meets an end
/// cap the fill once asked only the nearest marker: a point 0.494 l0 from
/// the side whose nearest marker lay on the cap was kept (the cylinder's
/// plain fill 3136 = 4 × 784 where the circle holds 782), and a point outside
/// the side was a layer place through the cap's band (the prism's end
/// columns held 1014 where its section holds 991, and the relaxation then
/// moved 371 particles up to 0.06 l0 off their columns).
#[test]
fn an_extruded_tank_holds_its_sections_fill_in_every_column() {
    let tanks = [
        (
            "cases2d/hydrostatic_circle.ron",
            "cases3d/hydrostatic_cylinder.ron",
            1,
        ),
        (
            "cases2d/hydrostatic_turned_box.ron",
            "cases3d/hydrostatic_turned_prism.ron",
            0,
        ),
    ];
    for (section, extruded, axis) in tanks {
        for sets in [&[][..], &[WALL_LAYER][..]] {
            let flat = common::setup2(section, sets);
            let solid = common::setup3(extruded, sets);
            let l0 = solid.params.spacing;
            let mut per_column = [0usize; 4];
            let mut off_column = 0;
            for x in &solid.particles.position {
                let cells = x[axis] / l0;
                let column = cells.floor();
                per_column[(column as usize).min(3)] += 1;
                if (cells - column - 0.5).abs() > 1e-6 {
                    off_column += 1;
                }
            }
            println!(
                "{extruded} {sets:?}: per column {per_column:?}, section {}, off column {off_column}",
                flat.particles.len()
            );
            assert_eq!(per_column, [flat.particles.len(); 4], "{extruded} {sets:?}");
            assert_eq!(
                off_column, 0,
                "{extruded} {sets:?}: particles off their column"
            );
        }
    }
}

/// Particles in a fill against the volume of water they stand for: the
/// region below the top row's cells (`row + l0/2`), in cells of `l0^D`.
fn count_over_volume<const D: usize>(s: &Setup<D>, volume: impl Fn(f64) -> f64) -> f64 {
    let l0 = s.params.spacing;
    let top = s
        .particles
        .position
        .iter()
        .map(|x| x[D - 1])
        .fold(f64::MIN, f64::max);
    s.particles.len() as f64 * l0.powi(D as i32) / volume(top + 0.5 * l0)
}

/// Water at rest in a circle (R = 20 l0) and a sphere (R = 7.5 l0): the
/// conforming fill holds the volume of its region, within 2 % in the
/// circle and 4 % in the sphere, where three quarters of the water lies in
/// the relaxed band within 3 l0 of the wall. The plain cut is short by
/// 5 % and 19 %; with the layer put in front of each marker the sphere held
/// 10 % too many (1262 particles where 1145 fit).
#[test]
fn conforming_fill_of_a_circle_and_a_sphere_holds_their_volume() {
    // Segment of a circle (centre height c, radius r) below height z.
    let segment = |c: f64, r: f64| {
        move |z: f64| {
            let h = z - (c - r);
            r * r * ((r - h) / r).acos() - (r - h) * (2.0 * r * h - h * h).sqrt()
        }
    };
    // Cap of a sphere below height z.
    let cap = |c: f64, r: f64| {
        move |z: f64| {
            let h = z - (c - r);
            std::f64::consts::PI * h * h * (3.0 * r - h) / 3.0
        }
    };
    let circle = |sets: &[&str]| {
        count_over_volume(
            &common::setup2("cases2d/hydrostatic_circle.ron", sets),
            segment(0.2, 0.2),
        )
    };
    let sphere = |sets: &[&str]| {
        count_over_volume(
            &common::setup3("cases3d/hydrostatic_sphere.ron", sets),
            cap(0.15, 0.15),
        )
    };
    let (c, c_plain) = (circle(&[WALL_LAYER]), circle(&[]));
    let (s, s_plain) = (sphere(&[WALL_LAYER]), sphere(&[]));
    println!("particles over volume: circle {c:.4} (plain {c_plain:.4}), sphere {s:.4} (plain {s_plain:.4})");
    assert!((c - 1.0).abs() < 0.02, "circle: {c}");
    assert!((s - 1.0).abs() < 0.04, "sphere: {s}");
    // The plain cut does leave the gaps this test is about.
    assert!(
        c_plain < 0.96 && s_plain < 0.9,
        "plain: {c_plain}, {s_plain}"
    );
}
