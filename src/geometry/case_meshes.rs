//! The STL meshes the repository's 3D cases read (`cases3d/meshes/`),
//! defined here so they are regenerated reproducibly
//! (`cargo run --release --bin case_meshes`) and a test can check that the
//! shipped files are this output.

use super::prism;
use super::stl;
use crate::dim::Vector;

/// One shipped mesh: where it lives, its STL solid name and its triangles.
pub struct CaseMesh {
    /// Path from the repository root.
    pub path: &'static str,
    pub solid: &'static str,
    pub triangles: Vec<[Vector<3>; 3]>,
    /// The enclosed volume [m³], from the shape's dimensions.
    pub volume: f64,
}

impl CaseMesh {
    /// The mesh as ASCII STL text, as shipped.
    pub fn ascii(&self) -> Vec<u8> {
        let mut text = Vec::new();
        stl::write_ascii_stl(&mut text, self.solid, &self.triangles)
            .expect("writing to memory cannot fail");
        text
    }
}

/// The LNG tank's section: 0.6 m wide (y), 0.6 m high (z), 0.15 m chamfers.
pub const LNG_SECTION: (f64, f64, f64) = (0.6, 0.6, 0.15);
/// The LNG tank's length along x [m].
pub const LNG_LENGTH: f64 = 1.0;

/// The turned square prism's section: centre (y, z), side, turn in degrees,
/// those of `cases2d/hydrostatic_turned_box.ron`.
pub const TURNED_SECTION: ((f64, f64), f64, f64) = ((0.3, 0.3), 0.4, 20.0);
/// The turned prism's length along x [m]: 4 spacings of its case, like the
/// horizontal cylinder's.
pub const TURNED_LENGTH: f64 = 0.04;

/// Every mesh under `cases3d/meshes/`.
pub fn all() -> Vec<CaseMesh> {
    let (w, h, c) = LNG_SECTION;
    let (centre, side, angle) = TURNED_SECTION;
    vec![
        CaseMesh {
            path: "cases3d/meshes/lng_tank.stl",
            solid: "lng_tank",
            triangles: prism::extrude(&prism::chamfered_rectangle(w, h, c), LNG_LENGTH),
            volume: LNG_LENGTH * (w * h - 2.0 * c * c),
        },
        CaseMesh {
            path: "cases3d/meshes/turned_prism.stl",
            solid: "turned_prism",
            triangles: prism::extrude(&prism::turned_square(centre, side, angle), TURNED_LENGTH),
            volume: TURNED_LENGTH * side * side,
        },
    ]
}
