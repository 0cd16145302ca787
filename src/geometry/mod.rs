//! Shapes → wall markers (position, normal, area) and fluid fill.
//!
//! Generators that exist in one dimension only (polylines, arcs and
//! circles in 2D; meshes, cylinders and spheres in 3D) sit behind
//! [`Generators`], implemented per dimension, so the case setup stays
//! generic.
pub mod arc;
pub mod box_walls;
pub mod case_meshes;
pub mod fill;
pub mod mesh;
pub mod plate;
pub mod polygon;
pub mod polyline;
pub mod prism;
pub mod region;
pub mod solids;
pub mod spacing;
pub mod stl;
pub mod surface;
pub mod wall_layer;

pub use region::Region;

use crate::boundary::WallMarkers;
use crate::dim::{Dim, Vector};
use anyhow::bail;
use mesh::TriMesh;
use nalgebra::SMatrix;
use polyline::Hand;
use std::sync::Arc;

/// Shape generators whose existence depends on the dimension. Each adds
/// the shape's markers and returns its enclosed region (`None` for open
/// shapes).
pub trait Generators<const D: usize> {
    /// The wall shapes (case-file names) that exist in this dimension.
    const SHAPES: &'static [&'static str];

    /// A closed polygon (either orientation); `fluid_inside` for a tank.
    fn polygon(
        markers: &mut WallMarkers<D>,
        points: &[(f64, f64)],
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<D>>;

    /// An open polyline with the fluid on `hand`'s side of travel.
    fn open_polyline(
        markers: &mut WallMarkers<D>,
        points: &[(f64, f64)],
        hand: Hand,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<()>;

    /// A circular arc; `toward_centre` for the fluid on the centre side.
    fn arc(
        markers: &mut WallMarkers<D>,
        arc: &arc::Arc,
        toward_centre: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<()>;

    /// A circle (2D) or sphere (3D) about `centre`.
    fn ball(
        markers: &mut WallMarkers<D>,
        centre: &Vector<D>,
        radius: f64,
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<D>>;

    /// A triangle mesh; `sign` = ±1 keeps or reverses the triangles'
    /// normals. `closed` meshes return their region.
    fn mesh(
        markers: &mut WallMarkers<D>,
        mesh: Arc<TriMesh>,
        sign: f64,
        closed_inside: Option<bool>,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Option<Region<D>>>;

    /// A finite cylinder.
    fn cylinder(
        markers: &mut WallMarkers<D>,
        cylinder: &solids::Cylinder,
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<D>>;

    /// Generator `K` of rotations (`boundary::motion`): in 2D the 90° turn
    /// (rotation about a point; no axis may be given), in 3D the matrix of
    /// `v ↦ â × v` for the given axis.
    fn rotation_generator(axis: Option<&[f64]>) -> anyhow::Result<SMatrix<f64, D, D>>;
}

fn points2(points: &[(f64, f64)]) -> Vec<Vector<2>> {
    points
        .iter()
        .map(|&(x, y)| Vector::<2>::new(x, y))
        .collect()
}

impl Generators<2> for Dim<2> {
    const SHAPES: &'static [&'static str] =
        &["Box", "Polygon", "Polyline", "Arc", "Circle", "Plate"];

    fn polygon(
        markers: &mut WallMarkers<2>,
        points: &[(f64, f64)],
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<2>> {
        let pts = points2(points);
        if polygon::signed_area(&pts).abs() < 1e-12 {
            bail!("the polygon has zero area (collinear or repeated vertices)");
        }
        polygon::add_polygon_markers(markers, &pts, fluid_inside, spacing, part);
        Ok(Region::Polygon {
            points: pts,
            inside: fluid_inside,
        })
    }

    fn open_polyline(
        markers: &mut WallMarkers<2>,
        points: &[(f64, f64)],
        hand: Hand,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<()> {
        polyline::add_chain_markers(markers, &points2(points), false, hand, spacing, part);
        Ok(())
    }

    fn arc(
        markers: &mut WallMarkers<2>,
        a: &arc::Arc,
        toward_centre: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<()> {
        arc::add_arc_markers(markers, a, toward_centre, spacing, part);
        Ok(())
    }

    fn ball(
        markers: &mut WallMarkers<2>,
        centre: &Vector<2>,
        radius: f64,
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<2>> {
        let full = arc::Arc {
            centre: *centre,
            radius,
            start: 0.0,
            end: 2.0 * std::f64::consts::PI,
        };
        arc::add_arc_markers(markers, &full, fluid_inside, spacing, part);
        Ok(Region::Ball {
            centre: *centre,
            radius,
            inside: fluid_inside,
        })
    }

    fn mesh(
        _: &mut WallMarkers<2>,
        _: Arc<TriMesh>,
        _: f64,
        _: Option<bool>,
        _: f64,
        _: u16,
    ) -> anyhow::Result<Option<Region<2>>> {
        bail!("Stl walls are 3D surfaces; a 2D case takes Polygon, Polyline, Arc, Circle and Box walls")
    }

    fn cylinder(
        _: &mut WallMarkers<2>,
        _: &solids::Cylinder,
        _: bool,
        _: f64,
        _: u16,
    ) -> anyhow::Result<Region<2>> {
        bail!("Cylinder walls are 3D; in 2D a circular section is a Circle wall")
    }

    fn rotation_generator(axis: Option<&[f64]>) -> anyhow::Result<SMatrix<f64, 2, 2>> {
        if axis.is_some() {
            anyhow::bail!("a 2D rotation is about the pivot point: remove `axis`");
        }
        Ok(SMatrix::<f64, 2, 2>::new(0.0, -1.0, 1.0, 0.0))
    }
}

impl Generators<3> for Dim<3> {
    const SHAPES: &'static [&'static str] = &["Box", "Stl", "Cylinder", "Sphere", "Plate"];

    fn polygon(
        _: &mut WallMarkers<3>,
        _: &[(f64, f64)],
        _: bool,
        _: f64,
        _: u16,
    ) -> anyhow::Result<Region<3>> {
        bail!("Polygon walls are 2D shapes; a 3D case takes Box, Stl, Cylinder and Sphere walls")
    }

    fn open_polyline(
        _: &mut WallMarkers<3>,
        _: &[(f64, f64)],
        _: Hand,
        _: f64,
        _: u16,
    ) -> anyhow::Result<()> {
        bail!("Polyline walls are 2D shapes; a 3D case takes Box, Stl, Cylinder and Sphere walls")
    }

    fn arc(_: &mut WallMarkers<3>, _: &arc::Arc, _: bool, _: f64, _: u16) -> anyhow::Result<()> {
        bail!("Arc walls are 2D shapes; a 3D case takes Box, Stl, Cylinder and Sphere walls")
    }

    fn ball(
        markers: &mut WallMarkers<3>,
        centre: &Vector<3>,
        radius: f64,
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<3>> {
        solids::add_sphere_markers(markers, centre, radius, fluid_inside, spacing, part);
        Ok(Region::Ball {
            centre: *centre,
            radius,
            inside: fluid_inside,
        })
    }

    fn mesh(
        markers: &mut WallMarkers<3>,
        m: Arc<TriMesh>,
        sign: f64,
        closed_inside: Option<bool>,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Option<Region<3>>> {
        mesh::add_mesh_markers(markers, &m, sign, spacing, part);
        Ok(closed_inside.map(|inside| {
            let (lo, hi) = m.bounds();
            Region::Mesh {
                mesh: m,
                lo,
                hi,
                inside,
            }
        }))
    }

    fn cylinder(
        markers: &mut WallMarkers<3>,
        c: &solids::Cylinder,
        fluid_inside: bool,
        spacing: f64,
        part: u16,
    ) -> anyhow::Result<Region<3>> {
        solids::add_cylinder_markers(markers, c, fluid_inside, spacing, part);
        Ok(Region::Cylinder {
            base: c.base,
            axis: c.axis,
            radius: c.radius,
            length: c.length,
            inside: fluid_inside,
        })
    }

    fn rotation_generator(axis: Option<&[f64]>) -> anyhow::Result<SMatrix<f64, 3, 3>> {
        let Some(a) = axis else {
            anyhow::bail!(
                "a 3D rotation needs `axis`, e.g. axis: [0.0, 1.0, 0.0] for roll about y"
            );
        };
        if a.len() != 3 || !a.iter().all(|v| v.is_finite()) {
            anyhow::bail!("`axis` must be 3 finite numbers");
        }
        let a = Vector::<3>::new(a[0], a[1], a[2]);
        if a.norm() == 0.0 {
            anyhow::bail!("`axis` has zero length");
        }
        let a = a.normalize();
        Ok(SMatrix::<f64, 3, 3>::new(
            0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0,
        ))
    }
}
