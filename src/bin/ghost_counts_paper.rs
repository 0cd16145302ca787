//! `papers/parallel_efficiency/ghosts.md`: the ghosts per rank that slabs
//! and bisection boxes actually carry for the efficiency paper's two dam
//! breaks, at 2 to 256 ranks, against the cost model's formulas.
//!
//! ```sh
//! cargo run --release --bin ghost_counts_paper            # ~4 min, no MPI needed
//! ```
//!
//! The layouts are the run's own (`parallel::Layout::balanced`), built on
//! thread "ranks" (`ThreadComm`) from the initial particles; a ghost is a
//! particle within the halo width of another rank's region, counted as
//! `DomainExchange` sends it. Nothing is stepped, so the counts are exact
//! and repeatable.

use anyhow::{Context, Result};
use clap::Parser;
use mpsbem::case::{load_case, Setup};
use mpsbem::dim::{Dim, Dimension, Vector};
use mpsbem::geometry::Generators;
use mpsbem::output::write_atomic;
use mpsbem::parallel::{ghosts_per_rank, halo_width, Comm, DecompositionKind, Layout, ThreadComm};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Counts the ghosts per rank of slabs and bisection boxes for the
/// efficiency paper's dam breaks (no MPI, nothing stepped) and writes
/// papers/parallel_efficiency/ghosts.md and ghosts.csv.
#[derive(Parser)]
struct Cli {
    /// Rank counts, comma-separated. Other than the default, the table is
    /// printed and papers/ is left as it is.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_RANKS)]
    ranks: Vec<usize>,
}

/// The rank counts of the paper's table.
const DEFAULT_RANKS: [usize; 8] = [2, 4, 8, 16, 32, 64, 128, 256];

/// The efficiency paper's cases (`parallel_efficiency_paper`'s `CASES`):
/// name, file, spacing override, particles in one lattice plane across the
/// 2-rank cut (the column is 224 wide in 2D, 46 x 46 in 3D).
const CASES: [(&str, &str, &str, f64); 2] = [
    (
        "2D dam break, 100k",
        "cases2d/dam_break.ron",
        "spacing=0.00065",
        224.0,
    ),
    (
        "3D dam break, 184k",
        "cases3d/dam_break.ron",
        "spacing=0.003174",
        2116.0,
    ),
];

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

/// Per-rank ghosts of one layout: (mean, largest).
struct Count {
    mean: f64,
    max: f64,
}

/// Collective: the mean and largest of the ghosts per rank under `layout`.
fn per_rank<const D: usize>(
    comm: &dyn Comm,
    layout: &Layout<D>,
    share: &[Vector<D>],
    width: f64,
) -> Count {
    let got = ghosts_per_rank(comm, layout, share, width);
    Count {
        mean: got.iter().sum::<f64>() / got.len() as f64,
        max: got.iter().copied().fold(0.0, f64::max),
    }
}

/// One case's particle count, halo width in spacings, and per rank count
/// its (ranks, slabs, boxes).
type CaseCounts = (usize, f64, Vec<(usize, Count, Count)>);

/// Counts one case's ghosts at every rank count of `ranks`.
fn count_case<const D: usize>(file: &str, set: &str, ranks: &[usize]) -> Result<CaseCounts>
where
    Dim<D>: Dimension + Generators<D> + mpsbem::bem::BemDimension<D>,
{
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let path = root.join(file);
    let (case, _) = load_case(&path, &[set.to_string()])?;
    let setup = Setup::<D>::from_case_in(&case, path.parent().context("case directory")?)?;
    let width = halo_width(&setup.params);
    let l0 = setup.params.spacing;
    let (lo, hi) = setup.domain;
    let pos = &setup.particles.position;
    let mut rows = Vec::new();
    for &p in ranks {
        let out = ThreadComm::run(p, |c| {
            let share: Vec<Vector<D>> = pos.iter().skip(c.rank()).step_by(p).copied().collect();
            let layout = |kind| Layout::balanced(kind, c, &share, (&lo, &hi), l0, width);
            let s = per_rank(c, &layout(DecompositionKind::Slabs), &share, width);
            let b = per_rank(c, &layout(DecompositionKind::Bisection), &share, width);
            (s, b)
        });
        let (s, b) = out.into_iter().next().context("rank 0")?;
        eprintln!(
            "{file}: {p} ranks: slabs {:.0} ghosts per rank, boxes {:.0}",
            s.mean, b.mean
        );
        rows.push((p, s, b));
    }
    Ok((pos.len(), width / l0, rows))
}

/// Ghosts per rank of a cube of `n/p` particles with a halo `w` lattice
/// planes deep: the cost model's faces only (2D faces, `faces = true`), or
/// the whole shell with edges and corners.
fn cube(dim: usize, n: f64, p: f64, w: f64, faces: bool) -> f64 {
    let d = dim as f64;
    let side = (n / p).powf(1.0 / d);
    if faces {
        2.0 * d * w * side.powf(d - 1.0)
    } else {
        (side + 2.0 * w).powf(d) - side.powf(d)
    }
}

fn run(cli: Cli) -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers/parallel_efficiency");
    let mut md = String::new();
    let mut csv = String::from(
        "case,ranks,owned_per_rank,slabs_mean,slabs_max,boxes_mean,boxes_max,cube_faces,cube_shell\n",
    );
    writeln!(
        md,
        "Ghosts per rank, counted on the run's own layouts for the initial particles \
         (`cargo run --release --bin ghost_counts_paper`). \"cube\": a cube of the same \
         particles per rank with a halo w planes deep on every side, w = the 2-rank slab \
         count over one lattice plane (as the cost model takes it): its faces only (the \
         model's blocks) and its whole shell (with edges and corners).\n"
    )?;
    for (k, (name, file, set, plane)) in CASES.iter().enumerate() {
        let dim = k + 2;
        let (n, halo, rows) = if dim == 2 {
            count_case::<2>(file, set, &cli.ranks)?
        } else {
            count_case::<3>(file, set, &cli.ranks)?
        };
        let n = n as f64;
        // The model's width: the 2-rank slab count over one lattice plane
        // (one face each); the halo in spacings without a 2-rank row.
        let two = rows.iter().find(|r| r.0 == 2).map(|r| r.1.mean);
        let w = two.map_or(halo, |g| g / plane);
        writeln!(
            md,
            "### {name} ({n:.0} particles, halo {halo:.1} l0, model width w = {w:.2} l0)\n"
        )?;
        writeln!(
            md,
            "| ranks | owned per rank | slabs: mean / largest | boxes: mean / largest | boxes / slabs | cube, faces | cube, shell |"
        )?;
        writeln!(md, "|---|---|---|---|---|---|---|")?;
        for (p, s, b) in &rows {
            let pf = *p as f64;
            let (ms, mb) = (cube(dim, n, pf, w, true), cube(dim, n, pf, w, false));
            writeln!(
                md,
                "| {p} | {:.0} | {:.0} / {:.0} | {:.0} / {:.0} | {:.2} | {ms:.0} | {mb:.0} |",
                n / pf,
                s.mean,
                s.max,
                b.mean,
                b.max,
                b.mean / s.mean,
            )?;
            writeln!(
                csv,
                "{name},{p},{:.1},{:.1},{:.0},{:.1},{:.0},{ms:.1},{mb:.1}",
                n / pf,
                s.mean,
                s.max,
                b.mean,
                b.max
            )?;
        }
        writeln!(md)?;
    }
    print!("{md}");
    if cli.ranks == DEFAULT_RANKS {
        write_atomic(&dir.join("ghosts.md"), md.as_bytes())?;
        write_atomic(&dir.join("ghosts.csv"), csv.as_bytes())?;
    } else {
        eprintln!("(rank counts other than the paper's: papers/parallel_efficiency left as it is)");
    }
    Ok(())
}
