//! Triangle meshes as 3D walls: welding, checks, orientation, the inside
//! test and sampling into markers.
//!
//! **Sampling.** Each triangle is split into `k²` similar sub-triangles with
//! `k = ⌈longest edge / marker spacing⌉`, and a marker is placed at each
//! sub-triangle's centroid with the triangle's unit normal and the
//! sub-triangle's area (`A/k²`). Every sub-triangle edge is at most the
//! marker spacing, so every point of the surface is within ⅔ of a marker
//! spacing of a marker, and the areas sum to the mesh area exactly.
//! A long thin triangle (CAD exports tessellate a cylinder's side into
//! strips its whole length) would get `k²` slivers as thin as `width / k`:
//! a strip 1 × 0.04 m at 0.01 m got 10,000 markers for 200 s² of area.
//! Where the `k²` split makes more than `MAX_OVERSAMPLING` times the markers
//! the area needs (`A / (√3/4 s²)`, the count of an equilateral triangle's
//! split), the triangle is cut instead into `n` strips parallel to its
//! shortest edge and each strip into quadrilaterals, with a marker at each
//! one's centroid carrying its area: `n = ⌈longest edge / s⌉` and each strip
//! into `⌈its length / s⌉`, so every side is at most `s`, the areas still
//! sum to the triangle's exactly, and the strip above gets 254 markers;
//! every point of it lies within 0.72 s of one (a square of side `s`:
//! 0.71 s; the `k²` split's bound is ⅔ s).
//! A right-angled triangle (a box face or an end cap as two triangles)
//! gets neither: the `k²` split's edges are bounded along the hypotenuse,
//! so its legs are cut into `√2` times more parts than they need and it
//! got 4.2 markers per s² (a prism's two caps took 51k of its 55k
//! markers, and the frame search, which scans the markers near each
//! particle, was 71 % of its step), and strips across it are rhombi whose
//! far corners lie 0.90 s from a marker. Within 6° of a right angle
//! (`CELLS_COS`) the legs set `k = ⌈longest leg / s⌉` instead, and the
//! sub-triangles are merged in pairs into parallelogram cells, a marker
//! at each cell's centroid with the two areas, and one at each single
//! sub-triangle along the hypotenuse: `k(k+1)/2` markers, about one per s²,
//! every point within 0.75 s of one — when that is no more than
//! `MAX_OVERSAMPLING` per s² (a thin right triangle's cells are slivers
//! too, and it goes to strips).
//!
//! **Orientation.** The normal of triangle `(a, b, c)` is `(b−a)×(c−a)`
//! (counter-clockwise seen from where it points). A closed, consistently
//! oriented mesh is oriented outward when its signed volume is positive;
//! markers take the outward normal for `Outside` (an obstacle) and its
//! reverse for `Inside` (a tank), whatever the file's global orientation.
//! An open mesh keeps the file's orientation (`fluid: Normals`), reversed by
//! `flip_normals`.

use crate::boundary::WallMarkers;
use crate::dim::Vector;
use std::collections::HashMap;

/// An indexed triangle mesh (welded vertices).
#[derive(Debug, Clone, Default)]
pub struct TriMesh {
    pub vertices: Vec<Vector<3>>,
    pub triangles: Vec<[usize; 3]>,
}

/// What is wrong with a mesh; each message says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("the mesh has no triangles")]
    Empty,
    #[error(
        "triangle {index} has zero area (corners {a}, {b}, {c}): \
         remove degenerate triangles (most mesh tools: 'remove degenerate faces' / 'merge by distance') and export again"
    )]
    Degenerate {
        index: usize,
        a: Point,
        b: Point,
        c: Point,
    },
    #[error(
        "the mesh is not closed: the edge {a} – {b} of triangle {index} has no neighbour (a hole); \
         fluid: Inside/Outside and filling need a closed surface: close the mesh, or use fluid: Normals for an open wall"
    )]
    Open { index: usize, a: Point, b: Point },
    #[error(
        "the edge {a} – {b} is shared by {count} triangles (first {first}, {second}): \
         the mesh is not a simple surface; split it into separate walls or repair it"
    )]
    NonManifold {
        first: usize,
        second: usize,
        count: usize,
        a: Point,
        b: Point,
    },
    #[error(
        "triangles {first} and {second} are inconsistently oriented: they run through their shared edge \
         {a} – {b} in the same direction, so their normals point to opposite sides; export the mesh with \
         consistent normals (most mesh tools: 'recalculate normals outside'); flip_normals: true reverses every \
         triangle, so it only helps when all of them are reversed"
    )]
    Inconsistent {
        first: usize,
        second: usize,
        a: Point,
        b: Point,
    },
}

/// A point for messages: meshes come in single precision, so print them so.
fn arr(v: &Vector<3>) -> Point {
    Point(*v)
}

/// A mesh point, printed as `(x, y, z)` in single precision.
#[derive(Debug, Clone, Copy)]
pub struct Point(pub Vector<3>);

impl std::fmt::Display for Point {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let v = self.0.map(|x| x as f32);
        write!(f, "({}, {}, {})", v.x, v.y, v.z)
    }
}

impl TriMesh {
    /// Welds triangle soup (as read from STL) into an indexed mesh: corners
    /// with bit-identical coordinates become one vertex. Each vertex is then
    /// mapped by `x ↦ scale·x + translate`.
    pub fn from_soup(soup: &[[[f32; 3]; 3]], scale: f64, translate: &Vector<3>) -> Self {
        let mut index: HashMap<[u32; 3], usize> = HashMap::new();
        let mut mesh = TriMesh::default();
        for tri in soup {
            let mut t = [0usize; 3];
            for (slot, corner) in t.iter_mut().zip(tri) {
                // +0.0 and −0.0 are the same point.
                let key = corner.map(|x| (x + 0.0).to_bits());
                *slot = *index.entry(key).or_insert_with(|| {
                    let p = Vector::<3>::new(corner[0] as f64, corner[1] as f64, corner[2] as f64);
                    mesh.vertices.push(p * scale + translate);
                    mesh.vertices.len() - 1
                });
            }
            mesh.triangles.push(t);
        }
        mesh
    }

    /// The mesh with every triangle's winding reversed.
    pub fn flipped(mut self) -> Self {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
        self
    }

    pub fn corners(&self, i: usize) -> [Vector<3>; 3] {
        self.triangles[i].map(|v| self.vertices[v])
    }

    /// `(b−a)×(c−a)`: twice the area times the unit normal.
    pub fn area_vector(&self, i: usize) -> Vector<3> {
        let [a, b, c] = self.corners(i);
        (b - a).cross(&(c - a))
    }

    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|i| 0.5 * self.area_vector(i).norm())
            .sum()
    }

    /// Bounding box.
    pub fn bounds(&self) -> (Vector<3>, Vector<3>) {
        let mut lo = Vector::<3>::repeat(f64::INFINITY);
        let mut hi = Vector::<3>::repeat(f64::NEG_INFINITY);
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }

    /// Volume enclosed, positive when the normals point outward (closed,
    /// consistently oriented meshes only).
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|i| {
                let [a, b, c] = self.corners(i);
                a.dot(&b.cross(&c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Checks the mesh: no degenerate triangles, each edge shared by at most
    /// two consistently oriented triangles, and (with `closed`) by exactly
    /// two.
    pub fn check(&self, closed: bool) -> Result<(), MeshError> {
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        let (lo, hi) = self.bounds();
        let size2 = (hi - lo).norm_squared();
        for i in 0..self.triangles.len() {
            let [a, b, c] = self.triangles[i];
            // Relative to the mesh size: f32 files round to ~1e-7.
            if a == b || b == c || a == c || self.area_vector(i).norm() <= 1e-12 * size2 {
                let [a, b, c] = self.corners(i);
                return Err(MeshError::Degenerate {
                    index: i,
                    a: arr(&a),
                    b: arr(&b),
                    c: arr(&c),
                });
            }
        }
        // Undirected edge → the triangles using it, with the direction.
        let mut edges: HashMap<(usize, usize), Vec<(usize, bool)>> = HashMap::new();
        for (i, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((i, a < b));
            }
        }
        // Report the problem on the lowest triangle index, deterministically.
        let mut sorted: Vec<_> = edges.into_iter().collect();
        sorted.sort_by_key(|(e, uses)| (uses[0].0, *e));
        let ends = |e: (usize, usize)| (arr(&self.vertices[e.0]), arr(&self.vertices[e.1]));
        for (e, uses) in &sorted {
            let (a, b) = ends(*e);
            match uses.as_slice() {
                [(i, _)] if closed => return Err(MeshError::Open { index: *i, a, b }),
                [_] => {}
                [(i, di), (j, dj)] => {
                    if di == dj {
                        return Err(MeshError::Inconsistent {
                            first: *i,
                            second: *j,
                            a,
                            b,
                        });
                    }
                }
                many => {
                    return Err(MeshError::NonManifold {
                        first: many[0].0,
                        second: many[1].0,
                        count: many.len(),
                        a,
                        b,
                    })
                }
            }
        }
        Ok(())
    }

    /// Generalised winding number at `p` (1 inside a closed outward mesh,
    /// 0 outside; −1 inside an inward one), from the solid angles of the
    /// triangles (Van Oosterom & Strackee 1983).
    pub fn winding_number(&self, p: &Vector<3>) -> f64 {
        let mut total = 0.0;
        for t in &self.triangles {
            let [a, b, c] = t.map(|v| self.vertices[v] - p);
            let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
            let num = a.dot(&b.cross(&c));
            let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
            total += 2.0 * num.atan2(den);
        }
        total / (4.0 * std::f64::consts::PI)
    }
}

/// Markers the `k²` split may give a triangle per marker its area needs
/// (module doc). A well-shaped triangle reads 1–1.7 (an equilateral one
/// `(⌈L/s⌉ s / L)²`); slivers read far more.
const MAX_OVERSAMPLING: f64 = 2.0;

/// How a triangle is sampled (module doc).
enum Split {
    /// `k²` similar sub-triangles.
    Similar(usize),
    /// A right-angled triangle's `k²` sub-triangles merged in pairs into
    /// parallelogram cells (module doc), right angle first.
    Cells(usize),
    /// Strips parallel to the shortest edge, opposite corner first.
    Strips,
}

/// The largest angle's cosine a triangle may have for [`Split::Cells`]:
/// within 6° of a right angle a cell's half long diagonal stays under
/// 0.75 s (0.71 s for a square of side `s`).
const CELLS_COS: f64 = 0.1;

fn split_of(a: &Vector<3>, b: &Vector<3>, c: &Vector<3>, spacing: f64) -> Split {
    let area = 0.5 * (b - a).cross(&(c - a)).norm();
    let [a, b, c] = longest_edge_last(a, b, c);
    let (ab, ac) = (b - a, c - a);
    let legs = ab.norm().max(ac.norm());
    let cells = (legs / spacing).ceil().max(1.0);
    // Cells: k(k+1)/2 markers, against one per s² on a square grid.
    let right = ab.dot(&ac).abs() <= CELLS_COS * ab.norm() * ac.norm();
    if right
        && 0.5 * cells * (cells + 1.0) <= MAX_OVERSAMPLING * (area / (spacing * spacing)).max(1.0)
    {
        return Split::Cells(cells as usize);
    }
    let k = ((c - b).norm() / spacing).ceil().max(1.0);
    let needed = area / (0.25 * 3f64.sqrt() * spacing * spacing);
    if k * k <= MAX_OVERSAMPLING * needed.max(1.0) {
        Split::Similar(k as usize)
    } else {
        Split::Strips
    }
}

/// `(a, b, c)` turned so that `bc` is the longest edge (`a` the largest
/// angle).
fn longest_edge_last(a: &Vector<3>, b: &Vector<3>, c: &Vector<3>) -> [Vector<3>; 3] {
    let (ab, bc, ca) = ((b - a).norm(), (c - b).norm(), (a - c).norm());
    if bc >= ab && bc >= ca {
        [*a, *b, *c]
    } else if ca >= ab {
        [*b, *c, *a]
    } else {
        [*c, *a, *b]
    }
}

/// The cells of [`Split::Cells`] with the right angle at `a`: `f(centroid,
/// area)` for each parallelogram of two sub-triangles and for each single
/// sub-triangle along the hypotenuse `bc`.
fn cells(
    a: &Vector<3>,
    b: &Vector<3>,
    c: &Vector<3>,
    k: usize,
    f: &mut impl FnMut(Vector<3>, f64),
) {
    let area = 0.5 * (b - a).cross(&(c - a)).norm() / (k * k) as f64;
    let (u, v) = ((b - a) / k as f64, (c - a) / k as f64);
    for i in 0..k {
        for j in 0..k - i {
            let (fi, fj) = (i as f64, j as f64);
            if i + j + 1 < k {
                f(a + u * (fi + 0.5) + v * (fj + 0.5), 2.0 * area);
            } else {
                f(a + u * (fi + 1.0 / 3.0) + v * (fj + 1.0 / 3.0), area);
            }
        }
    }
}

/// The strips of `split_of`: corner `a` opposite the shortest edge `bc`;
/// `f(centroid, area)` for each quadrilateral, and its count returned.
fn strips(
    a: &Vector<3>,
    b: &Vector<3>,
    c: &Vector<3>,
    spacing: f64,
    f: &mut impl FnMut(Vector<3>, f64),
) -> usize {
    let n = ((b - a).norm().max((c - a).norm()) / spacing)
        .ceil()
        .max(1.0) as usize;
    let base = (c - b).norm();
    // The point at fraction t from a toward the edge bc, u along it.
    let at = |t: f64, u: f64| a + (b - a + (c - b) * u) * t;
    let mut count = 0;
    for j in 1..=n {
        let (t0, t1) = ((j - 1) as f64 / n as f64, j as f64 / n as f64);
        let m = (t1 * base / spacing).ceil().max(1.0) as usize;
        for i in 0..m {
            let (u0, u1) = (i as f64 / m as f64, (i + 1) as f64 / m as f64);
            let (p, q, r, s) = (at(t0, u0), at(t0, u1), at(t1, u1), at(t1, u0));
            // Two triangles; the first is empty in the strip at `a`.
            let w1 = 0.5 * (q - p).cross(&(r - p)).norm();
            let w2 = 0.5 * (r - p).cross(&(s - p)).norm();
            let centroid = ((p + q + r) * w1 + (p + r + s) * w2) / (3.0 * (w1 + w2));
            f(centroid, w1 + w2);
            count += 1;
        }
    }
    count
}

/// `(a, b, c)` turned so that `bc` is the shortest edge.
fn shortest_edge_last(a: &Vector<3>, b: &Vector<3>, c: &Vector<3>) -> [Vector<3>; 3] {
    let (ab, bc, ca) = ((b - a).norm(), (c - b).norm(), (a - c).norm());
    if bc <= ab && bc <= ca {
        [*a, *b, *c]
    } else if ca <= ab {
        [*b, *c, *a]
    } else {
        [*c, *a, *b]
    }
}

/// Calls `f(centroid, area)` for the markers of triangle `(a, b, c)`
/// (module doc).
pub fn sample_triangle(
    a: &Vector<3>,
    b: &Vector<3>,
    c: &Vector<3>,
    spacing: f64,
    mut f: impl FnMut(Vector<3>, f64),
) {
    match split_of(a, b, c, spacing) {
        Split::Strips => {
            let [a, b, c] = shortest_edge_last(a, b, c);
            strips(&a, &b, &c, spacing, &mut f);
        }
        Split::Cells(k) => {
            let [a, b, c] = longest_edge_last(a, b, c);
            cells(&a, &b, &c, k, &mut f);
        }
        Split::Similar(k) => {
            let area = 0.5 * (b - a).cross(&(c - a)).norm() / (k * k) as f64;
            let (u, v) = ((b - a) / k as f64, (c - a) / k as f64);
            for i in 0..k {
                for j in 0..k - i {
                    // Upward sub-triangle (i, j), (i+1, j), (i, j+1).
                    let (fi, fj) = (i as f64, j as f64);
                    f(a + u * (fi + 1.0 / 3.0) + v * (fj + 1.0 / 3.0), area);
                    // Downward one (i+1, j), (i, j+1), (i+1, j+1), when inside.
                    if i + j + 1 < k {
                        f(a + u * (fi + 2.0 / 3.0) + v * (fj + 2.0 / 3.0), area);
                    }
                }
            }
        }
    }
}

/// Markers `sample_triangle` makes for every triangle of `mesh`, without
/// making them (a case's marker budget is checked before it is built).
pub fn marker_count(mesh: &TriMesh, spacing: f64) -> f64 {
    (0..mesh.triangles.len())
        .map(|i| {
            let [a, b, c] = mesh.corners(i);
            match split_of(&a, &b, &c, spacing) {
                Split::Similar(k) => (k * k) as f64,
                Split::Cells(k) => (k * (k + 1) / 2) as f64,
                Split::Strips => {
                    let [a, b, c] = shortest_edge_last(&a, &b, &c);
                    strips(&a, &b, &c, spacing, &mut |_, _| {}) as f64
                }
            }
        })
        .sum()
}

/// Adds the markers of `mesh`; `sign` = +1 keeps the triangles' normals,
/// −1 reverses them.
pub fn add_mesh_markers(
    markers: &mut WallMarkers<3>,
    mesh: &TriMesh,
    sign: f64,
    spacing: f64,
    part: u16,
) {
    for i in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(i);
        let normal = mesh.area_vector(i).normalize() * sign;
        sample_triangle(&a, &b, &c, spacing, |p, area| {
            markers.push(p, normal, area, part)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube as 12 outward triangles.
    pub fn cube() -> TriMesh {
        let v: Vec<Vector<3>> = (0..8)
            .map(|k| Vector::<3>::new((k & 1) as f64, ((k >> 1) & 1) as f64, (k >> 2) as f64))
            .collect();
        let quads = [
            [0, 2, 3, 1], // z = 0, normal −z
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        TriMesh {
            vertices: v,
            triangles,
        }
    }

    #[test]
    fn cube_is_closed_outward_and_contains_its_centre() {
        let m = cube();
        m.check(true).expect("valid cube");
        assert!((m.signed_volume() - 1.0).abs() < 1e-12);
        assert!((m.area() - 6.0).abs() < 1e-12);
        assert!((m.winding_number(&Vector::<3>::new(0.5, 0.4, 0.3)) - 1.0).abs() < 1e-9);
        assert!(m.winding_number(&Vector::<3>::new(1.5, 0.4, 0.3)).abs() < 1e-9);
        assert!((m.clone().flipped().signed_volume() + 1.0).abs() < 1e-12);
    }

    /// The marker points of one triangle and their total area.
    fn samples(a: &Vector<3>, b: &Vector<3>, c: &Vector<3>, s: f64) -> (Vec<Vector<3>>, f64) {
        let mut pts = Vec::new();
        let mut total = 0.0;
        sample_triangle(a, b, c, s, |p, area| {
            pts.push(p);
            total += area;
        });
        (pts, total)
    }

    #[test]
    fn sampling_conserves_area_and_bounds_spacing() {
        let (a, b, c) = (
            Vector::<3>::zeros(),
            Vector::<3>::new(1.0, 0.0, 0.0),
            Vector::<3>::new(0.3, 0.7, 0.2),
        );
        let (pts, total) = samples(&a, &b, &c, 0.1);
        // Longest edge |b − c| = 1.01: k = 11.
        assert_eq!(pts.len(), 121);
        assert!((total - 0.5 * (b - a).cross(&(c - a)).norm()).abs() < 1e-12);
    }

    /// Half of a strip 1 × 0.04 (a CAD cylinder's side) at spacing 0.01:
    /// 200 s² of area, 462 markers of equilateral triangles; the `k²` split
    /// gave it 101² = 10,201. Cut into strips it gets fewer than the
    /// equilateral count and more than one per s², its areas still sum to
    /// its own, and every point of it is within 0.75 s of a marker (the
    /// half diagonal of a square of side s is 0.71 s).
    #[test]
    fn a_long_thin_triangle_is_not_oversampled() {
        let (a, b, c) = (
            Vector::<3>::zeros(),
            Vector::<3>::new(1.0, 0.0, 0.0),
            Vector::<3>::new(1.0, 0.04, 0.0),
        );
        let s = 0.01;
        let area = 0.02;
        let count = sampled_within_bound(&a, &b, &c, s, area);
        let equilateral = area / (0.25 * 3f64.sqrt() * s * s);
        println!("{count} markers, {equilateral:.0} equilateral ones");
        assert!(count as f64 <= 2.0 * equilateral, "{count} markers");
        assert!(count as f64 >= area / (s * s), "{count} markers");
    }

    /// The markers of triangle `(a, b, c)` of `area` at spacing `s`: their
    /// areas sum to the triangle's, `marker_count` counts them, and every
    /// point of the triangle is within 0.75 s of one. Returns their count.
    fn sampled_within_bound(
        a: &Vector<3>,
        b: &Vector<3>,
        c: &Vector<3>,
        s: f64,
        area: f64,
    ) -> usize {
        let (pts, total) = samples(a, b, c, s);
        assert!((total - area).abs() < 1e-12 * area);
        let mesh = TriMesh {
            vertices: vec![*a, *b, *c],
            triangles: vec![[0, 1, 2]],
        };
        assert_eq!(marker_count(&mesh, s), pts.len() as f64);
        let worst = farthest_from_markers(a, b, c, &pts);
        println!("farthest point {:.3} s from a marker", worst / s);
        assert!(worst <= 0.75 * s, "a point {worst} from every marker");
        pts.len()
    }

    /// The largest distance from a point of triangle `(a, b, c)` (on a fine
    /// grid of its barycentric coordinates) to the nearest of `pts`.
    fn farthest_from_markers(
        a: &Vector<3>,
        b: &Vector<3>,
        c: &Vector<3>,
        pts: &[Vector<3>],
    ) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..=400 {
            for j in 0..=(400 - i) {
                let x = a + (b - a) * (i as f64 / 400.0) + (c - a) * (j as f64 / 400.0);
                let d = pts.iter().map(|p| (p - x).norm()).fold(f64::MAX, f64::min);
                worst = worst.max(d);
            }
        }
        worst
    }

    /// Half of a square (legs 0.2, spacing 0.01: 200 s², a box face or a
    /// prism's end cap as two triangles). Its `k²` split has edges at most
    /// `s` along the hypotenuse, so `k = ⌈0.283/s⌉ = 29` and 841 markers,
    /// 4.2 per s² where a square grid of side `s` has 1: a prism's caps
    /// took 51k of its 55k markers, and the frame search, which scans the
    /// markers near each particle, was 71 % of its step. In cells along its
    /// legs it gets at most twice the square grid's count (210), areas
    /// summing to its own, and every point within 0.75 s of a marker
    /// (0.745 s; strips across it left a point 0.90 s from every marker).
    #[test]
    fn a_right_angled_triangle_is_not_oversampled() {
        let (a, b, c) = (
            Vector::<3>::zeros(),
            Vector::<3>::new(0.2, 0.0, 0.0),
            Vector::<3>::new(0.0, 0.2, 0.0),
        );
        let s = 0.01;
        let area = 0.02;
        let count = sampled_within_bound(&a, &b, &c, s, area);
        println!("{count} markers, {:.0} s²", area / (s * s));
        assert!(count as f64 <= 2.0 * area / (s * s), "{count} markers");
    }

    #[test]
    fn broken_meshes_are_named() {
        let mut open = cube();
        open.triangles.pop();
        assert!(matches!(open.check(true), Err(MeshError::Open { .. })));
        assert!(open.check(false).is_ok(), "an open mesh may be a wall");
        let mut twisted = cube();
        twisted.triangles[3].swap(1, 2);
        assert!(matches!(
            twisted.check(false),
            Err(MeshError::Inconsistent { .. })
        ));
        let mut flat = cube();
        flat.triangles[5] = [0, 1, 1];
        assert!(matches!(
            flat.check(false),
            Err(MeshError::Degenerate { index: 5, .. })
        ));
    }
}
