//! The `mpsbem` command line: `run` a case, `check` it, `study` its variants.
//!
//! The dimension is read from the case here, once, and dispatches to the
//! generic `run::<2>` or `run::<3>`.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use mpsbem::case::{load_case, Case, Source};
use mpsbem::dim::{Dim, Dimension};
use mpsbem::geometry::Generators;
use mpsbem::parallel::DecompositionKind;
use mpsbem::sim::Simulation;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "mpsbem",
    version,
    about = "MPS particle solver with mirror walls and a BEM far field"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case: writes particles.pvd + .vtu frames, probes.csv, summary.json.
    Run {
        /// Case file (RON).
        case: PathBuf,
        /// Output directory. Default: out/<case name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a case field by its path, e.g. --set time.end=0.2 --set spacing=0.005.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// On several MPI ranks: how space is shared. `auto` takes whichever
        /// of slabs and bisection boxes gives fewer ghost particles (slabs
        /// on two ranks). Ignored on one rank.
        #[arg(long, value_enum, default_value_t = DecompositionKind::Auto)]
        decomposition: DecompositionKind,
    },
    /// Run a parameter study: every variant of a base case, then study.csv and plots.
    Study {
        /// Study file (RON).
        study: PathBuf,
        /// Output directory. Default: out/<study name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Variants run at once. Default: the available cores.
        #[arg(long)]
        jobs: Option<usize>,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
        /// Reuse each variant's run that an earlier study into the same
        /// directory finished with exactly the same case (its `case.ron`);
        /// run the rest. Files the case names (meshes, tables) are not
        /// compared.
        #[arg(long)]
        resume: bool,
    },
    /// Validate a case and print particle counts, constants, time step, memory.
    Check {
        case: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // On one rank the MPI handle is held to the end of main (dropping it
    // finalises MPI); on several it moves into the run.
    #[cfg(feature = "mpi")]
    let (ranks, _mpi) = match start_mpi() {
        Ok(c) => c,
        Err(code) => return code,
    };
    #[cfg(not(feature = "mpi"))]
    let ranks: Option<Ranks> = None;
    let (rank, size) = ranks.as_ref().map_or((0, 1), |r| (r.rank(), r.size()));
    match dispatch(cli.command, ranks) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let msg = format!("{e:#}");
            // Rank 0 reports; another rank only for a failure of its own
            // (rank 0 then says the step failed on another rank).
            if rank == 0 {
                eprintln!("error: {msg}");
            } else if !msg.contains("on another rank") {
                eprintln!("error (rank {rank} of {size}): {msg}");
            }
            ExitCode::FAILURE
        }
    }
}

/// The communicator of a run on several ranks.
type Ranks = Box<dyn mpsbem::parallel::Comm>;

/// Starts MPI. One rank: returns the handle to hold (the serial solver
/// runs). Several: returns it as the communicator of a decomposed run.
#[cfg(feature = "mpi")]
fn start_mpi() -> std::result::Result<(Option<Ranks>, Option<mpsbem::parallel::MpiComm>), ExitCode>
{
    use mpsbem::parallel::{Comm, MpiComm};
    let comm = MpiComm::init().map_err(|e| {
        eprintln!("error: starting MPI: {e}");
        ExitCode::FAILURE
    })?;
    if comm.size() > 1 {
        // Timed: the summary splits wall time into compute and messages.
        Ok((Some(Box::new(mpsbem::parallel::TimedComm::new(comm))), None))
    } else {
        Ok((None, Some(comm)))
    }
}

fn dispatch(cmd: Command, ranks: Option<Ranks>) -> Result<()> {
    if let (Some(r), false) = (&ranks, matches!(cmd, Command::Run { .. })) {
        bail!(
            "started on {} MPI ranks: only `mpsbem run` runs on several ranks; \
             run `check` and `study` on one (`mpirun -n 1` or without mpirun)",
            r.size()
        );
    }
    match cmd {
        Command::Run {
            case,
            out,
            quiet,
            set,
            decomposition,
        } => {
            let (c, text) = load_case(&case, &set)?;
            let out = out.unwrap_or_else(|| default_out(&case));
            let src = Source {
                file: &case,
                text: &text,
                set: &set,
            };
            if let Some(ff) = tank_only(&c) {
                if ranks.is_some() {
                    bail!("a pure-BEM wave tank runs on one rank only");
                }
                return run_tank_case(&c, ff, &src, &out, quiet);
            }
            match (c.dim, ranks) {
                (2, None) => run::<2>(&c, &src, &out, quiet),
                (3, None) => run::<3>(&c, &src, &out, quiet),
                (2, Some(r)) => run_ranked::<2>(&c, &src, &out, quiet, r, decomposition),
                (3, Some(r)) => run_ranked::<3>(&c, &src, &out, quiet, r, decomposition),
                (d, _) => bail!("{}: dim: {d} is not supported; use 2 or 3", src.at("dim")),
            }
        }
        Command::Study {
            study,
            out,
            jobs,
            quiet,
            resume,
        } => run_study(&study, out, jobs, quiet, resume),
        Command::Check { case, set } => {
            let (c, text) = load_case(&case, &set)?;
            let src = Source {
                file: &case,
                text: &text,
                set: &set,
            };
            if let Some(ff) = tank_only(&c) {
                return print_stdout(&check_tank_case(&c, ff, &src)?);
            }
            let report = match c.dim {
                2 => check::<2>(&c, &src)?,
                3 => check::<3>(&c, &src)?,
                d => bail!("{}: dim: {d} is not supported; use 2 or 3", src.at("dim")),
            };
            print_stdout(&report)
        }
    }
}

/// `mpsbem study`: runs the variants, writes `study.csv` and the plots.
/// Failed variants are rows with an error, not a failure of the command.
fn run_study(
    file: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
    resume: bool,
) -> Result<()> {
    let study = mpsbem::study::load_study(file)?;
    let out = out.unwrap_or_else(|| default_out(file));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output directory {}", out.display()))?;
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let jobs = jobs.unwrap_or(cores);
    if jobs == 0 {
        bail!("--jobs 0: give at least 1");
    }
    if !quiet {
        eprintln!(
            "{}: {} variant(s) of {}, {} at a time -> {}",
            file.display(),
            study.variants.len(),
            study.case_file.display(),
            jobs.min(study.variants.len()),
            out.display()
        );
    }
    let opts = mpsbem::study::RunOptions {
        out: out.clone(),
        jobs,
        quiet,
        resume,
    };
    let rows = mpsbem::study::run_variants(&study, &opts);
    let reused = rows.iter().filter(|r| r.reused).count();
    let table = mpsbem::study::table::write_table(&study, &rows, &out)?;
    let plots = mpsbem::study::table::write_plots(&study, &rows, &out)?;
    let failed: Vec<String> = study
        .variants
        .iter()
        .zip(&rows)
        .filter_map(|(v, r)| r.error.as_ref().map(|e| format!("  {}: {e}", v.name)))
        .collect();
    if !quiet {
        eprintln!(
            "done: {} variant(s), {} reused, {} with errors; {} and {} plot(s)",
            rows.len(),
            reused,
            failed.len(),
            table.display(),
            plots.len()
        );
        for f in &failed {
            eprintln!("{f}");
        }
    }
    Ok(())
}

/// The far field of a pure-BEM case (far field, no fluid blocks); `None`
/// for particle cases, the MPS–BEM hybrid (both) among them.
fn tank_only(c: &Case) -> Option<&mpsbem::bem::FarFieldConfig> {
    match (&c.far_field, c.fluid_blocks.is_empty()) {
        (Some(ff), true) => Some(ff),
        _ => None,
    }
}

/// Time and fluid settings of a pure-BEM tank, from the case's common fields.
fn tank_run<'a>(
    c: &Case,
    src: &Source,
    out: &'a Path,
    quiet: bool,
) -> Result<mpsbem::bem::TankRun<'a>> {
    let gravity = match &c.gravity {
        Some(g) if g.len() == c.dim => g.iter().map(|x| x * x).sum::<f64>().sqrt(),
        Some(g) => bail!(
            "{}: has {} components; give {}",
            src.at("gravity"),
            g.len(),
            c.dim
        ),
        None => 9.81,
    };
    let Some(max_dt) = c.time.max_dt else {
        bail!(
            "{}: a BEM wave tank needs its time step: set time.max_dt (or far_field.dt), e.g. max_dt: 0.01",
            src.at("time")
        );
    };
    Ok(mpsbem::bem::TankRun {
        gravity,
        density: c.fluid.density,
        end_time: c.time.end,
        max_dt,
        output_interval: c.output.interval.unwrap_or(c.time.end / 50.0),
        out_dir: out,
        quiet,
    })
}

fn run_tank_case(
    c: &Case,
    ff: &mpsbem::bem::FarFieldConfig,
    src: &Source,
    out: &Path,
    quiet: bool,
) -> Result<()> {
    let run = tank_run(c, src, out, quiet)?;
    let summary = match c.dim {
        2 => mpsbem::bem::run_tank::<2>(ff, &run),
        3 => mpsbem::bem::run_tank::<3>(ff, &run),
        d => bail!("{}: dim: {d} is not supported; use 2 or 3", src.at("dim")),
    }
    .map_err(|e| e.context(src.at("far_field")))?;
    if !quiet {
        eprintln!(
            "done: BEM tank, {} panels, {} steps in {:.2} s (assemble {:.3} s, invert {:.3} s, {:.1} us per step) -> {}",
            summary.panels,
            summary.steps,
            summary.wall_s,
            summary.assemble_s,
            summary.factor_s,
            summary.step_s * 1e6,
            out.display()
        );
    }
    Ok(())
}

fn check_tank_case(c: &Case, ff: &mpsbem::bem::FarFieldConfig, src: &Source) -> Result<String> {
    let m = mpsbem::bem::far_field_memory(ff, c.dim).map_err(|e| e.context(src.at("far_field")))?;
    let run = tank_run(c, src, Path::new("."), true)?;
    let mut r = String::new();
    writeln!(
        r,
        "{}: {}D pure-BEM wave tank \"{}\" is valid",
        src.file.display(),
        c.dim,
        c.title
    )?;
    writeln!(r, "  panels              {}", m.panels)?;
    writeln!(
        r,
        "  BEM memory          {:.1} MB kept (once-inverted map, N^2 doubles), {:.1} MB peak while building",
        m.map_bytes as f64 / 1e6,
        m.peak_bytes as f64 / 1e6
    )?;
    writeln!(
        r,
        "  time step           {} s, end {} s",
        ff.dt.unwrap_or(run.max_dt),
        run.end_time
    )?;
    Ok(r)
}

/// Writes to stdout; a closed pipe (`mpsbem check case | head -3`) is not an
/// error.
fn print_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to stdout"),
    }
}

fn default_out(case: &Path) -> PathBuf {
    let stem = case
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "run".into());
    PathBuf::from("out").join(stem)
}

/// Per wall part: marker count, nearest-marker spacing range, and a
/// warning for every part with holes (a marker whose nearest neighbour is
/// farther than one particle spacing: fluid could see through the gap).
fn write_wall_parts<const D: usize>(r: &mut String, s: &mpsbem::case::Setup<D>) -> Result<()> {
    let l0 = s.params.spacing;
    for (k, name) in s.wall_names.iter().enumerate() {
        let sp = mpsbem::geometry::spacing::part_spacing(&s.markers, k as u16, l0);
        if sp.markers < 2 {
            writeln!(r, "    wall {k} `{name}`: {} marker(s)", sp.markers)?;
            continue;
        }
        writeln!(
            r,
            "    wall {k} `{name}`: {} markers, nearest-marker spacing {:.3e} .. {:.3e} m ({:.2} .. {:.2} l0)",
            sp.markers,
            sp.min,
            sp.max,
            sp.min / l0,
            sp.max / l0
        )?;
        if sp.holes > 0 {
            let at = sp
                .worst
                .map(|(m, d)| {
                    format!(
                        "; the widest, {:.2} l0, at marker {m} ({:?})",
                        d / l0,
                        s.markers.position[m].as_slice()
                    )
                })
                .unwrap_or_default();
            writeln!(
                r,
                "  warning: wall {k} `{name}` has {} marker(s) farther than one spacing ({l0} m) from every other marker: \
                 a hole fluid can see through{at}; refine marker_spacing or the mesh",
                sp.holes
            )?;
        }
    }
    Ok(())
}

fn run<const D: usize>(c: &Case, src: &Source, out: &Path, quiet: bool) -> Result<()>
where
    Dim<D>: Dimension + Generators<D> + mpsbem::bem::BemDimension<D>,
{
    let file = src.file;
    let s = src.setup::<D>(c)?;
    if !quiet {
        eprintln!(
            "{}: {} case, {} fluid particles, {} wall markers, end {} s -> {}",
            file.display(),
            Dim::<D>::NAME,
            s.particles.len(),
            s.markers.len(),
            s.end_time,
            out.display()
        );
    }
    let mut sim = Simulation::new(s);
    let summary = sim.run(out, quiet)?;
    if !quiet {
        report_done(&summary, "");
    }
    Ok(())
}

/// The closing line of a run and its warnings (`on` names the ranks, or is empty).
fn report_done(summary: &mpsbem::output::RunSummary, on: &str) {
    eprintln!(
        "done: {} steps in {:.1} s ({:.3} M particle-steps/s{on}), mean PPE iterations {:.1}",
        summary.steps,
        summary.wall_seconds,
        summary.particle_steps_per_second / 1e6,
        summary.mean_ppe_iterations
    );
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
}

/// `run` on several MPI ranks: every rank sets the case up, keeps its
/// region and steps it; rank 0 writes the probes and the summary.
fn run_ranked<const D: usize>(
    c: &Case,
    src: &Source,
    out: &Path,
    quiet: bool,
    comm: Ranks,
    decomposition: DecompositionKind,
) -> Result<()>
where
    Dim<D>: Dimension + Generators<D> + mpsbem::bem::BemDimension<D>,
{
    use mpsbem::parallel::{RankedSimulation, RebalancePolicy};
    let s = src.setup::<D>(c)?;
    let (root, size) = (comm.is_root(), comm.size());
    if root && !quiet {
        eprintln!(
            "{}: {} case, {} fluid particles, {} wall markers, end {} s, {size} MPI ranks -> {}",
            src.file.display(),
            Dim::<D>::NAME,
            s.particles.len(),
            s.markers.len(),
            s.end_time,
            out.display()
        );
    }
    let mut sim = RankedSimulation::new(s, comm, decomposition, Some(RebalancePolicy::default()))?;
    let summary = mpsbem::parallel::run_on_pool(|| sim.run(out, quiet))?;
    if let (Some(summary), false) = (summary, quiet) {
        report_done(&summary, &format!(" on {size} ranks"));
    }
    Ok(())
}

fn check<const D: usize>(c: &Case, src: &Source) -> Result<String>
where
    Dim<D>: Dimension + Generators<D> + mpsbem::bem::BemDimension<D>,
{
    let file = src.file;
    let s = src.setup::<D>(c)?;
    let mut r = String::new();
    let p = &s.params;
    let n = s.particles.len();
    writeln!(
        r,
        "{}: {} case \"{}\" is valid",
        file.display(),
        Dim::<D>::NAME,
        c.title
    )?;
    writeln!(r, "  fluid particles     {n}")?;
    writeln!(
        r,
        "  wall markers        {} in {} wall part(s)",
        s.markers.len(),
        s.wall_names.len()
    )?;
    write_wall_parts(&mut r, &s)?;
    writeln!(r, "  spacing l0          {} m", p.spacing)?;
    if let Some(col) = &p.collision {
        let (pairs, closest) = mpsbem::neighbors::close_pairs(&s.particles.position, col.distance);
        let closest = closest.map_or(String::new(), |d| {
            format!(", the closest {:.2} l0", d / p.spacing)
        });
        writeln!(
            r,
            "  collision           {:.2} l0, restitution {}, contacts {:?}; {pairs} fluid pair(s) start closer{closest}",
            col.distance / p.spacing,
            col.restitution,
            col.contacts,
        )?;
    }
    let named: Vec<&str> = c.named.iter().map(String::as_str).collect();
    writeln!(
        r,
        "  options             preset {:?} ({}); gradient {:?}, source {:?}, divergence {:?}, scheme {:?}",
        c.preset,
        if named.is_empty() {
            "the case names none of its fields".to_string()
        } else {
            format!("the case names {}", named.join(", "))
        },
        p.gradient,
        p.source,
        p.divergence,
        p.scheme
    )?;
    writeln!(
        r,
        "  density/gradient    re = {:.3} m ({} l0), n0 = {:.4}, {} lattice neighbours",
        p.kn.re,
        p.kn.re / p.spacing,
        p.kn.n0,
        p.kn.count0
    )?;
    writeln!(
        r,
        "  Laplacian           re = {:.3} m ({} l0), n0 = {:.4}, lambda = {:.4e} m^2",
        p.kl.re,
        p.kl.re / p.spacing,
        p.kl.n0,
        p.kl.lambda
    )?;
    writeln!(
        r,
        "  time step           max_dt = {:.3e} s, Courant {}, end {} s (>= {} steps)",
        s.max_dt,
        s.courant,
        s.end_time,
        (s.end_time / s.max_dt).ceil()
    )?;
    let total = mpsbem::mps::memory::estimate_bytes_per_particle::<D>(p) * n as f64
        + mpsbem::mps::memory::estimate_bytes_per_marker::<D>() * s.markers.len() as f64;
    writeln!(
        r,
        "  memory estimate     {:.0} B/particle with the wall markers, {:.1} MB in all",
        total / n.max(1) as f64,
        total / 1e6
    )?;
    if let Some(j) = &s.junction {
        let (nodes, t) = (j.far_field_nodes(), j.build_times());
        writeln!(
            r,
            "  far field (hybrid)  {nodes} BEM nodes, {} on the junction; once-inverted map's junction block {:.1} MB, \
             built in {:.2} s (assembly {:.2} s, inversion {:.2} s); then 2 mat-vecs per step",
            j.len(),
            j.map_bytes() as f64 / 1e6,
            t.assemble_s + t.factor_s + t.solve_s,
            t.assemble_s,
            t.factor_s + t.solve_s
        )?;
    }
    writeln!(
        r,
        "  probes              {}",
        s.probes
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    Ok(r)
}
