//! Writes `cases3d/meshes/lng_tank.stl`: a prismatic LNG-type tank 1.0 m
//! long (x), 0.6 m wide (y) and 0.6 m high (z) with 0.15 m chamfers on its
//! four long edges, as ASCII STL with outward normals. Run from the
//! repository root: `cargo run --release --bin lng_tank_mesh`.

use anyhow::{Context, Result};
use clap::Parser;
use mpsbem::geometry::{prism, stl};
use std::process::ExitCode;

/// The tank's dimensions, shared with the test that checks the shipped file.
pub const LENGTH: f64 = 1.0;
pub const WIDTH: f64 = 0.6;
pub const HEIGHT: f64 = 0.6;
pub const CHAMFER: f64 = 0.15;

/// Regenerates cases3d/meshes/lng_tank.stl: a prismatic LNG-type tank.
///
/// 1.0 m long (x), 0.6 m wide (y) and 0.6 m high (z) with 0.15 m chamfers
/// on its four long edges, as ASCII STL with outward normals. Takes no
/// arguments.
#[derive(Parser)]
struct Cli {}

fn main() -> ExitCode {
    let Cli {} = Cli::parse();
    mpsbem::exit::report(run())
}

fn run() -> Result<()> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases3d/meshes/lng_tank.stl");
    let tris = prism::extrude(&prism::chamfered_rectangle(WIDTH, HEIGHT, CHAMFER), LENGTH);
    let mut text = Vec::new();
    stl::write_ascii_stl(&mut text, "lng_tank", &tris)?;
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    println!("{}: {} triangles", path.display(), tris.len());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    #[test]
    fn takes_no_arguments() {
        Cli::command().debug_assert();
        assert!(Cli::try_parse_from(["lng_tank_mesh"]).is_ok());
        assert!(Cli::try_parse_from(["lng_tank_mesh", "x"]).is_err());
    }
}
