//! Parallel frames (`.pvtu`, VTK XML PUnstructuredGrid): on several ranks
//! each rank writes its particles as one `.vtu` piece and rank 0 writes a
//! `.pvtu` that names the pieces and the arrays they hold, so no rank ever
//! holds the whole frame. ParaView and VTK readers open the `.pvtu` as one
//! dataset; [`pvtu_pieces`] lists the pieces for the crate's own reader
//! ([`read_vtu`](super::read_vtu)).
//!
//! The `.pvtu` goes through [`write_atomic`] like every file here, and is
//! written only after every piece has its final name, so a reader never
//! meets an index naming a missing piece.

use super::atomic::write_atomic;
use super::vtk::{xml_escape, Field, PointCloud};
use super::vtk_read::parse_xml;
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes the `.pvtu` at `path` for `pieces` (file names relative to the
/// `.pvtu`'s directory, as readers resolve them). `template` is any piece's
/// point cloud: only its array names, types and component counts are read,
/// and every piece must hold the same arrays.
pub fn write_pvtu(path: &Path, template: &PointCloud, pieces: &[String]) -> Result<()> {
    if pieces.is_empty() {
        bail!("{}: a parallel frame with no pieces", path.display());
    }
    write_atomic(path, pvtu_xml(template, pieces).as_bytes())
}

fn pvtu_xml(template: &PointCloud, pieces: &[String]) -> String {
    let mut s = String::from(concat!(
        "<?xml version=\"1.0\"?>\n",
        "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        "  <PUnstructuredGrid GhostLevel=\"0\">\n",
        "    <PPointData>\n"
    ));
    for (name, field) in &template.fields {
        p_array(&mut s, &xml_escape(name), field);
    }
    s.push_str("    </PPointData>\n    <PPoints>\n");
    p_array(&mut s, "Points", &Field::Vec3(&[]));
    s.push_str("    </PPoints>\n    <PCells>\n");
    // The cell arrays every piece holds (see `vtk`): one vertex per point.
    p_array(&mut s, "connectivity", &Field::I64(&[]));
    p_array(&mut s, "offsets", &Field::I64(&[]));
    p_array(&mut s, "types", &Field::U8(&[]));
    s.push_str("    </PCells>\n");
    for p in pieces {
        // Writing to a String cannot fail.
        let _ = writeln!(s, "    <Piece Source=\"{}\"/>", xml_escape(p));
    }
    s.push_str("  </PUnstructuredGrid>\n</VTKFile>\n");
    s
}

fn p_array(s: &mut String, escaped_name: &str, field: &Field) {
    let comps = match field.components() {
        1 => String::new(),
        c => format!(" NumberOfComponents=\"{c}\""),
    };
    let _ = writeln!(
        s,
        "      <PDataArray type=\"{}\" Name=\"{escaped_name}\"{comps}/>",
        field.vtk_type()
    );
}

/// The pieces a `.pvtu` names, as paths resolved against its directory,
/// in the order listed.
pub fn pvtu_pieces(path: &Path) -> Result<Vec<PathBuf>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let root = parse_xml(&text).with_context(|| format!("parsing {}", path.display()))?;
    if root.name != "VTKFile" || root.attr("type") != Some("PUnstructuredGrid") {
        bail!(
            "{}: not a VTKFile of type PUnstructuredGrid",
            path.display()
        );
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    root.req_child("PUnstructuredGrid")
        .and_then(|g| {
            g.children_named("Piece")
                .map(|p| Ok(dir.join(p.req_attr("Source")?)))
                .collect()
        })
        .with_context(|| format!("reading the pieces of {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_names_arrays_and_pieces() {
        let pts = [[0.0; 3]; 2];
        let p = [1.0, 2.0];
        let id = [4_i64, 5];
        let cloud = PointCloud::new(&pts)
            .with("pressure", Field::F64(&p))
            .with("id", Field::I64(&id));
        let xml = pvtu_xml(&cloud, &["a_0000.vtu".into(), "a_0001.vtu".into()]);
        let root = parse_xml(&xml).expect("well-formed XML");
        let g = root.req_child("PUnstructuredGrid").expect("grid");
        let names: Vec<&str> = g
            .req_child("PPointData")
            .expect("point data")
            .children_named("PDataArray")
            .filter_map(|a| a.attr("Name"))
            .collect();
        assert_eq!(names, ["pressure", "id"]);
        let sources: Vec<&str> = g
            .children_named("Piece")
            .filter_map(|p| p.attr("Source"))
            .collect();
        assert_eq!(sources, ["a_0000.vtu", "a_0001.vtu"]);
    }
}
