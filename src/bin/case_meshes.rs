//! Writes the STL meshes the 3D cases read (`cases3d/meshes/`), from their
//! definitions in `mpsbem::geometry::case_meshes`: the chamfered LNG tank
//! and the turned square prism, as ASCII STL with outward normals. Run
//! from anywhere: `cargo run --release --bin case_meshes`.

use anyhow::{Context, Result};
use clap::Parser;
use mpsbem::geometry::case_meshes;
use std::process::ExitCode;

/// Regenerates the meshes under cases3d/meshes/ (lng_tank.stl, turned_prism.stl).
///
/// Each is written as ASCII STL with outward normals from its definition
/// in the library. Takes no arguments.
#[derive(Parser)]
struct Cli {}

fn main() -> ExitCode {
    let Cli {} = Cli::parse();
    mpsbem::exit::report(run())
}

fn run() -> Result<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for mesh in case_meshes::all() {
        let path = root.join(mesh.path);
        std::fs::write(&path, mesh.ascii())
            .with_context(|| format!("writing {}", path.display()))?;
        println!("{}: {} triangles", path.display(), mesh.triangles.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    #[test]
    fn takes_no_arguments() {
        Cli::command().debug_assert();
        assert!(Cli::try_parse_from(["case_meshes"]).is_ok());
        assert!(Cli::try_parse_from(["case_meshes", "x"]).is_err());
    }
}
