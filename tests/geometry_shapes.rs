//! Wall markers of curved and meshed shapes, and the fill of a wall's
//! inside: geometric truths, no physics.
//!
//! - Normals are unit and point into the fluid (towards the centre of a
//!   tank); marker areas sum to the exact length/area (the samplers work on
//!   the exact surface, so this holds to round-off, not just in the limit).
//! - Coverage: every surface point has a marker within the sampler's bound
//!   (`spacing/√2` for cells no larger than the spacing, ⅔ spacing for
//!   sub-triangles), and no marker's nearest neighbour is farther than the
//!   marker spacing.
//! - STL: ASCII and binary round trips, a binary file whose header begins
//!   with `solid`, and the shipped meshes equal to their generator (the
//!   turned prism's section equal to the 2D turned tank's).
//! - Fill: a circle (sphere) of radius R holds the lattice points of the
//!   disc (ball) of radius R − l0/2, the half-spacing clearance of a box
//!   fill, to within a quarter of one boundary layer.

mod common;
use common::tmp::TmpDir;
use mpsbem::boundary::WallMarkers;
use mpsbem::case::schema::{PolygonWall, WallSpec};
use mpsbem::case::{load_case, parse_case, Setup};
use mpsbem::dim::Vector;
use mpsbem::geometry::mesh::{add_mesh_markers, TriMesh};
use mpsbem::geometry::solids::{add_cylinder_markers, add_sphere_markers, Cylinder};
use mpsbem::geometry::spacing::part_spacing;
use mpsbem::geometry::{arc, case_meshes, prism, stl};
use std::f64::consts::PI;

/// Deterministic points in [0, 1) (a Weyl sequence), for sampling surfaces.
fn weyl(k: usize, a: f64) -> f64 {
    (k as f64 * a).fract()
}

fn nearest<const D: usize>(m: &WallMarkers<D>, p: &Vector<D>) -> f64 {
    m.position
        .iter()
        .map(|q| (q - p).norm())
        .fold(f64::INFINITY, f64::min)
}

fn assert_unit_normals<const D: usize>(m: &WallMarkers<D>) {
    for n in &m.normal {
        assert!((n.norm() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn circle_markers_point_inward_and_sum_to_the_perimeter() {
    for spacing in [0.05, 0.02, 0.01] {
        let c = Vector::<2>::new(0.3, -0.1);
        let mut m = WallMarkers::<2>::default();
        let full = arc::Arc {
            centre: c,
            radius: 0.4,
            start: 0.0,
            end: 2.0 * PI,
        };
        arc::add_arc_markers(&mut m, &full, true, spacing, 0);
        assert_unit_normals(&m);
        for (p, n) in m.position.iter().zip(&m.normal) {
            assert!(((p - c).norm() - 0.4).abs() < 1e-12, "on the circle");
            assert!((c - p).normalize().dot(n) > 1.0 - 1e-12, "inward radial");
        }
        let total: f64 = m.area.iter().sum();
        assert!((total - 2.0 * PI * 0.4).abs() < 1e-12, "perimeter {total}");
        let s = part_spacing(&m, 0, spacing);
        assert!(s.max <= spacing, "gap {} > spacing {spacing}", s.max);
        assert_eq!(s.holes, 0);
    }
}

#[test]
fn sphere_markers_point_inward_sum_to_the_area_and_cover_it() {
    let c = Vector::<3>::new(0.1, 0.2, 0.3);
    let r = 0.25;
    for spacing in [0.05, 0.025] {
        let mut m = WallMarkers::<3>::default();
        add_sphere_markers(&mut m, &c, r, true, spacing, 0);
        assert_unit_normals(&m);
        for (p, n) in m.position.iter().zip(&m.normal) {
            assert!(((p - c).norm() - r).abs() < 1e-12);
            assert!((c - p).normalize().dot(n) > 1.0 - 1e-12);
        }
        let total: f64 = m.area.iter().sum();
        assert!((total - 4.0 * PI * r * r).abs() < 1e-10, "area {total}");
        assert!(part_spacing(&m, 0, spacing).max <= spacing);
        // Uniform random points on the sphere (Archimedes: z uniform).
        let worst = (0..2000)
            .map(|k| {
                let z = 2.0 * weyl(k, 0.754877666) - 1.0;
                let t = 2.0 * PI * weyl(k, 0.569840291);
                let s = (1.0 - z * z).sqrt();
                nearest(&m, &(c + Vector::<3>::new(s * t.cos(), s * t.sin(), z) * r))
            })
            .fold(0.0, f64::max);
        assert!(worst <= spacing / 2f64.sqrt(), "uncovered point {worst}");
    }
}

#[test]
fn cylinder_markers_point_inward_sum_to_the_area_and_cover_it() {
    let spacing = 0.03;
    let cyl = Cylinder {
        base: Vector::<3>::new(0.0, 0.0, 0.1),
        axis: Vector::<3>::new(1.0, 0.0, 1.0).normalize(),
        radius: 0.2,
        length: 0.5,
        caps: [true, true],
    };
    let mut m = WallMarkers::<3>::default();
    add_cylinder_markers(&mut m, &cyl, true, spacing, 0);
    assert_unit_normals(&m);
    let centre = cyl.base + cyl.axis * 0.25;
    for (p, n) in m.position.iter().zip(&m.normal) {
        assert!((centre - p).dot(n) > 0.0, "normal points into the tank");
    }
    let total: f64 = m.area.iter().sum();
    let exact = 2.0 * PI * 0.2 * 0.5 + 2.0 * PI * 0.2 * 0.2;
    assert!((total - exact).abs() < 1e-10, "area {total} vs {exact}");
    assert!(part_spacing(&m, 0, spacing).max <= spacing);
    // Random points on the side and on the caps.
    let e1 = cyl.axis.cross(&Vector::<3>::y()).normalize();
    let e2 = cyl.axis.cross(&e1);
    let worst = (0..3000)
        .map(|k| {
            let t = 2.0 * PI * weyl(k, 0.569840291);
            let u = weyl(k, 0.754877666);
            let dir = e1 * t.cos() + e2 * t.sin();
            let p = match k % 3 {
                0 => cyl.base + cyl.axis * (u * 0.5) + dir * 0.2,
                1 => cyl.base + dir * (0.2 * u.sqrt()),
                _ => cyl.base + cyl.axis * 0.5 + dir * (0.2 * u.sqrt()),
            };
            nearest(&m, &p)
        })
        .fold(0.0, f64::max);
    assert!(worst <= spacing / 2f64.sqrt(), "uncovered point {worst}");
}

fn lng_mesh() -> TriMesh {
    let tris = prism::extrude(&prism::chamfered_rectangle(0.6, 0.6, 0.15), 1.0);
    let soup: Vec<[[f32; 3]; 3]> = tris
        .iter()
        .map(|t| t.map(|v| [v.x as f32, v.y as f32, v.z as f32]))
        .collect();
    TriMesh::from_soup(&soup, 1.0, &Vector::<3>::zeros())
}

#[test]
fn mesh_markers_carry_triangle_normals_area_and_cover_the_mesh() {
    let mesh = lng_mesh();
    let spacing = 0.04;
    let mut m = WallMarkers::<3>::default();
    // A tank: outward volume, so the inward normals are the reversed ones.
    assert!(mesh.signed_volume() > 0.0);
    add_mesh_markers(&mut m, &mesh, -1.0, spacing, 0);
    assert_unit_normals(&m);
    let centre = Vector::<3>::new(0.5, 0.3, 0.3);
    for (p, n) in m.position.iter().zip(&m.normal) {
        assert!((centre - p).dot(n) > 0.0, "normal points into the tank");
    }
    let total: f64 = m.area.iter().sum();
    assert!((total - mesh.area()).abs() < 1e-9 * mesh.area());
    // Points spread over every triangle (uniform barycentric samples).
    let mut worst: f64 = 0.0;
    for i in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(i);
        for k in 0..200 {
            let (mut u, mut v) = (weyl(k, 0.754877666), weyl(k, 0.569840291));
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            worst = worst.max(nearest(&m, &(a + (b - a) * u + (c - a) * v)));
        }
    }
    assert!(worst <= 2.0 / 3.0 * spacing, "uncovered point {worst}");
    assert!(part_spacing(&m, 0, spacing).max <= spacing);
}

#[test]
fn stl_round_trips_ascii_and_binary() {
    let tris = prism::extrude(&prism::chamfered_rectangle(0.6, 0.6, 0.15), 1.0);
    let dir = TmpDir::new("stl_round_trip");
    let mut ascii = Vec::new();
    stl::write_ascii_stl(&mut ascii, "tank", &tris).unwrap();
    let mut binary = Vec::new();
    stl::write_binary_stl(&mut binary, &tris).unwrap();
    // Many exporters start binary headers with `solid`: detected by size.
    let mut solid_binary = binary.clone();
    solid_binary[..12].copy_from_slice(b"solid binary");
    // `solid` with no name is valid ASCII STL too.
    let unnamed = String::from_utf8(ascii.clone())
        .unwrap()
        .replacen("solid tank\n", "solid\n", 1);
    for (name, bytes) in [
        ("ascii.stl", ascii),
        ("binary.stl", binary),
        ("solid_binary.stl", solid_binary),
        ("unnamed.stl", unnamed.into_bytes()),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let soup = stl::read_stl(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(soup.len(), tris.len(), "{name}");
        for (got, want) in soup.iter().zip(&tris) {
            for (g, w) in got.iter().zip(want) {
                for k in 0..3 {
                    // Six decimals in ASCII, single precision in binary.
                    assert!((g[k] as f64 - w[k]).abs() < 1e-6, "{name}: {g:?} vs {w:?}");
                }
            }
        }
        let mesh = TriMesh::from_soup(&soup, 1.0, &Vector::<3>::zeros());
        mesh.check(true).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// Every mesh under `cases3d/meshes/` is its definition's output, closed
/// and consistently wound, and encloses the shape's volume.
#[test]
fn shipped_meshes_are_their_generator_output() {
    for mesh in case_meshes::all() {
        let shipped = std::fs::read_to_string(common::repo(mesh.path))
            .unwrap_or_else(|e| panic!("{}: {e}", mesh.path));
        assert_eq!(
            shipped,
            String::from_utf8(mesh.ascii()).unwrap(),
            "{}: regenerate with `cargo run --release --bin case_meshes`",
            mesh.path
        );
        let soup = stl::read_stl(&common::repo(mesh.path)).unwrap();
        let tri = TriMesh::from_soup(&soup, 1.0, &Vector::<3>::zeros());
        tri.check(true)
            .unwrap_or_else(|e| panic!("{}: {e}", mesh.path));
        // Six decimals in the file.
        assert!(
            (tri.signed_volume() - mesh.volume).abs() < 1e-6,
            "{}: volume {} against {}",
            mesh.path,
            tri.signed_volume(),
            mesh.volume
        );
    }
}

/// The turned prism's section is the 2D turned tank's polygon, so the 3D
/// case is that tank extruded.
#[test]
fn turned_prism_section_is_the_2d_turned_tank() {
    let (case, _) = load_case(&common::repo("cases2d/hydrostatic_turned_box.ron"), &[]).unwrap();
    let Some(WallSpec::Polygon(PolygonWall { points, .. })) = case.walls.first() else {
        panic!("cases2d/hydrostatic_turned_box.ron: its first wall is not a polygon");
    };
    let (centre, side, angle) = case_meshes::TURNED_SECTION;
    let section = prism::turned_square(centre, side, angle);
    assert_eq!(points.len(), section.len());
    for (p, q) in points.iter().zip(&section) {
        // The case file has six decimals.
        assert!(
            (p.0 - q.0).abs() < 1e-6 && (p.1 - q.1).abs() < 1e-6,
            "{p:?} vs {q:?}"
        );
    }
}

/// A box tank read from an STL file fills as the same box does. STL
/// coordinates are single precision: the tank's 0.04 m length reads
/// 0.0399999991 m, and the fill counted 3.99999991 spacings as 3 and lost
/// a whole lattice column (2826 particles in a 4-spacing turned prism
/// where its 2D section holds 942 per column).
#[test]
fn stl_box_tank_fills_as_the_box() {
    let section = [(0.0, 0.0), (0.05, 0.0), (0.05, 0.06), (0.0, 0.06)];
    let tris = prism::extrude(&section, 0.04);
    let dir = TmpDir::new("stl_box_fill");
    let mut ascii = Vec::new();
    stl::write_ascii_stl(&mut ascii, "tank", &tris).unwrap();
    std::fs::write(dir.join("box.stl"), ascii).unwrap();
    let case = parse_case(
        "(dim: 3, spacing: 0.01, walls: [Stl(name: \"tank\", file: \"box.stl\", fluid: Inside)],
          fluid_blocks: [(inside: \"tank\", level: 0.03)], time: (end: 0.1))",
        "test",
    )
    .unwrap();
    let s = Setup::<3>::from_case_in(&case, &dir.join("")).unwrap();
    // 4 × 5 cells in plan, 3 rows below the level.
    assert_eq!(s.particles.len(), 4 * 5 * 3);
}

fn setup2(text: &str) -> Setup<2> {
    Setup::<2>::from_case(&parse_case(text, "test").unwrap()).unwrap()
}

fn setup3(text: &str) -> Setup<3> {
    Setup::<3>::from_case(&parse_case(text, "test").unwrap()).unwrap()
}

/// No fluid particle nearer than l0/2 to a marker's plane, or outside.
fn assert_clear<const D: usize>(s: &Setup<D>, inside: impl Fn(&Vector<D>) -> bool) {
    let l0 = s.params.spacing;
    for p in &s.particles.position {
        assert!(inside(p), "particle {p:?} outside the wall");
        let (d, m) = s
            .markers
            .position
            .iter()
            .enumerate()
            .map(|(m, q)| ((q - p).norm(), m))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        assert!(
            d >= 0.5 * l0 * (1.0 - 1e-6),
            "particle {p:?} {d} from a marker"
        );
        let plane = (p - s.markers.position[m]).dot(&s.markers.normal[m]);
        assert!(
            plane >= 0.5 * l0 * (1.0 - 1e-6),
            "particle {p:?} {plane} from the wall"
        );
    }
}

#[test]
fn circle_fill_holds_the_disc_of_radius_r_minus_half_a_spacing() {
    let l0: f64 = 0.01;
    for r in [0.1f64, 0.155, 0.2, 0.3] {
        let s = setup2(&format!(
            "(dim: 2, spacing: {l0}, walls: [Circle(name: \"tank\", centre: [0.0, 0.0], radius: {r})],
              fluid_blocks: [(inside: \"tank\")], time: (end: 0.1))"
        ));
        let n = s.particles.len() as f64;
        let expected = PI * (r - 0.5 * l0).powi(2) / (l0 * l0);
        let layer = 2.0 * PI * r / l0; // particles in one boundary layer
        println!(
            "circle R = {r}: {n} particles, pi (R - l0/2)^2 / l0^2 = {expected:.1}, pi R^2 / l0^2 = {:.1}",
            PI * r * r / (l0 * l0)
        );
        assert!(
            (n - expected).abs() < 0.25 * layer,
            "R = {r}: {n} vs {expected}"
        );
        assert_clear(&s, |p| p.norm() < r);
    }
}

#[test]
fn sphere_fill_below_a_level_holds_the_clipped_ball() {
    let (l0, r, level): (f64, f64, f64) = (0.02, 0.2, 0.05);
    let s = setup3(&format!(
        "(dim: 3, spacing: {l0}, walls: [Sphere(name: \"tank\", centre: [0.0, 0.0, 0.0], radius: {r})],
          fluid_blocks: [(inside: \"tank\", level: {level})], time: (end: 0.1))"
    ));
    let n = s.particles.len() as f64;
    // The ball of radius ρ = R − l0/2 up to the fluid's top: whole rows
    // from the lattice origin at −R, as a box fill's `max` rounds (the
    // level 0.05 gives 12 rows, top at 0.04). The spherical cap volume.
    let rho = r - 0.5 * l0;
    let top = -r + ((level + r) / l0).floor() * l0;
    let h = rho + top; // height of the part of the ball below the top
    let expected = PI * h * h * (3.0 * rho - h) / 3.0 / l0.powi(3);
    // One boundary layer over the wetted zone (area 2πRh).
    let layer = 2.0 * PI * r * (r + top) / (l0 * l0);
    println!("sphere: {n} particles, expected {expected:.0}, boundary layer {layer:.0}");
    assert!((n - expected).abs() < 0.25 * layer, "{n} vs {expected}");
    assert_clear(&s, |p| p.norm() < r && p.z < level);
    assert!(s.particles.position.iter().all(|p| p.z < level));
}
