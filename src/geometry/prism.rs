//! Triangulated prisms: a convex section in the (y, z) plane extruded
//! along x, with outward normals. Used to generate tank meshes (the
//! chamfered LNG tank in `cases3d/meshes/`) reproducibly.

use crate::dim::Vector;

/// The octagonal section of a tank `width` × `height` whose four corners
/// are cut by 45° chamfers of leg `chamfer`, counter-clockwise from the
/// bottom-left, with the bottom at z = 0 and the side at y = 0.
pub fn chamfered_rectangle(width: f64, height: f64, chamfer: f64) -> Vec<(f64, f64)> {
    let (w, h, c) = (width, height, chamfer);
    vec![
        (c, 0.0),
        (w - c, 0.0),
        (w, c),
        (w, h - c),
        (w - c, h),
        (c, h),
        (0.0, h - c),
        (0.0, c),
    ]
}

/// The square section of side `side` centred on `centre`, turned
/// counter-clockwise by `angle_deg` against the axes, counter-clockwise
/// from the corner that starts at the bottom-left before the turn. A
/// flat-walled tank whose walls do not follow the fill lattice.
pub fn turned_square(centre: (f64, f64), side: f64, angle_deg: f64) -> Vec<(f64, f64)> {
    let (sin, cos) = angle_deg.to_radians().sin_cos();
    let h = side / 2.0;
    [(-h, -h), (h, -h), (h, h), (-h, h)]
        .iter()
        .map(|&(u, v)| (centre.0 + u * cos - v * sin, centre.1 + u * sin + v * cos))
        .collect()
}

/// Triangles of the prism `section × [0, length]` (section convex and
/// counter-clockwise in (y, z)); every triangle is wound counter-clockwise
/// seen from outside.
pub fn extrude(section: &[(f64, f64)], length: f64) -> Vec<[Vector<3>; 3]> {
    let n = section.len();
    let at = |k: usize, x: f64| Vector::<3>::new(x, section[k % n].0, section[k % n].1);
    let mut tris = Vec::new();
    for k in 0..n {
        // Side quad between section edge k → k+1, x = 0 → length. The
        // outside is to the right of the edge in (y, z) (the section is
        // counter-clockwise, and y × z = x): seen from there,
        // (k,0) → (k+1,0) → (k+1,L) runs counter-clockwise.
        let (a, b, c, d) = (at(k, 0.0), at(k + 1, 0.0), at(k + 1, length), at(k, length));
        tris.push([a, b, c]);
        tris.push([a, c, d]);
    }
    for i in 1..n - 1 {
        // End caps as fans: counter-clockwise (y, z) order has normal +x,
        // outward at x = length; reversed at x = 0.
        tris.push([at(0, 0.0), at(i + 1, 0.0), at(i, 0.0)]);
        tris.push([at(0, length), at(i, length), at(i + 1, length)]);
    }
    tris
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::mesh::TriMesh;

    #[test]
    fn chamfered_prism_is_closed_outward_with_the_right_volume() {
        let section = chamfered_rectangle(0.6, 0.6, 0.15);
        let tris = extrude(&section, 1.0);
        let soup: Vec<[[f32; 3]; 3]> = tris
            .iter()
            .map(|t| t.map(|v| [v.x as f32, v.y as f32, v.z as f32]))
            .collect();
        let mesh = TriMesh::from_soup(&soup, 1.0, &Vector::<3>::zeros());
        mesh.check(true).expect("closed and consistent");
        // Section area 0.36 − 4 · 0.15²/2 = 0.315 m², length 1 m.
        assert!((mesh.signed_volume() - 0.315).abs() < 1e-6);
    }
}
