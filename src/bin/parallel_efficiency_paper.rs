//! `papers/parallel_efficiency/`: strong scaling from 1 to 2 MPI ranks on
//! this machine, ranks × threads against threads alone, and a measured
//! cost model extrapolated to 16, 64 and 256 ranks.
//!
//! Needs the MPI build of `mpsbem` and the message-cost example:
//!
//! ```sh
//! cargo build --release --features mpi --bin mpsbem --example mpi_costs
//! cargo run --release --features mpi --bin parallel_efficiency_paper [-- --reps 2]
//! ```
//!
//! For each case it runs, back to back and `--reps` times in turn (the
//! machine is shared: only ratios of neighbouring runs mean much):
//! 1 rank × 1 thread, 2 ranks × 1 thread, 1 rank × 2 threads. It writes
//! `measured.json`, `model.csv`, `table.md` and `efficiency.png`.
//! `--runs measured.json` reuses the runs of an earlier measurement and
//! measures only the message costs again.

use anyhow::{bail, Context, Result};
use clap::Parser;
use mpsbem::case::preset::{pinned, Preset};
use mpsbem::output::{plot_xy, write_atomic, Series};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// (name, case file, overrides, dimension, particles per unit of the
/// column width a: the column is a × a (× a) × 2a).
struct Case {
    name: &'static str,
    file: &'static str,
    sets: &'static [&'static str],
    dim: usize,
    /// Particles in one lattice plane across the cut (the slabs are
    /// horizontal: the domain, tank plus headroom, is tallest).
    plane: f64,
}

const CASES: [Case; 2] = [
    // a/224: 224 x 449 = 100.6k particles; 37 steps of the collapse.
    Case {
        name: "2D dam break, 100k",
        file: "cases2d/dam_break.ron",
        sets: &["spacing=0.00065", "time.end=0.002"],
        dim: 2,
        plane: 224.0,
    },
    // a/46: 46 x 46 x 92 = 194.7k particles; 15 steps.
    Case {
        name: "3D dam break, 195k",
        file: "cases3d/dam_break.ron",
        sets: &["spacing=0.003174", "time.end=0.004"],
        dim: 3,
        plane: 46.0 * 46.0,
    },
];

/// (ranks, threads per rank).
const CONFIGS: [(usize, usize); 3] = [(1, 1), (2, 1), (1, 2)];

struct Run {
    wall: f64,
    steps: f64,
    particles: f64,
    ppe_iterations: f64,
    solve_share: f64,
    /// Share of the neighbour search (binning, mirror frames): the only
    /// phase that also processes ghosts.
    search_share: Option<f64>,
    ghosts: f64,
    /// Rank 0's seconds inside communication calls (sending and waiting).
    communication: f64,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn mpirun(ranks: usize, threads: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args([
        "--oversubscribe",
        "--bind-to",
        "none",
        "-n",
        &ranks.to_string(),
    ])
    .env("RAYON_NUM_THREADS", threads.to_string())
    .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
    .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    .current_dir(repo());
    c
}

fn run_case(case: &Case, ranks: usize, threads: usize, out: &Path) -> Result<Run> {
    let mut c = mpirun(ranks, threads);
    c.arg(repo().join("target/release/mpsbem"))
        .args(["run", case.file, "--quiet", "--out"])
        .arg(out)
        .args(["--set", "output.vtk=false"]);
    for s in pinned(Preset::Classic, case.sets) {
        c.args(["--set", &s]);
    }
    let status = c.status().context("starting mpirun")?;
    if !status.success() {
        bail!("{}: {ranks} ranks x {threads} threads failed", case.name);
    }
    let text = std::fs::read_to_string(out.join("summary.json"))?;
    let v: Value = serde_json::from_str(&text)?;
    let num = |p: &str| v.pointer(p).and_then(Value::as_f64);
    let got_ranks = num("/extra/ranks").unwrap_or(1.0) as usize;
    if got_ranks != ranks {
        bail!("asked for {ranks} ranks, the run had {got_ranks}: mpirun is not the MPI mpsbem was built with");
    }
    Ok(Run {
        wall: num("/wall_seconds").context("wall_seconds")?,
        steps: num("/steps").context("steps")?,
        particles: num("/particles").context("particles")?,
        ppe_iterations: num("/mean_ppe_iterations").unwrap_or(0.0),
        solve_share: num("/extra/time_shares/ppe_solve").unwrap_or(0.0),
        search_share: num("/extra/time_shares/search"),
        ghosts: num("/extra/mean_ghosts_per_rank").unwrap_or(0.0),
        communication: num("/extra/communication_seconds").unwrap_or(0.0),
    })
}

/// Message costs from `examples/mpi_costs` on 2 ranks: (latency α [s],
/// seconds per byte β, reduction [s]), each the minimum over repetitions
/// (the cost when both ranks hold a core, as on a dedicated node; the
/// medians, which include waits for a rank descheduled by other jobs on
/// this shared machine, go to `measured.json`), and the raw output.
fn message_costs() -> Result<((f64, f64, f64), Value)> {
    let out = mpirun(2, 1)
        .arg(repo().join("target/release/examples/mpi_costs"))
        .output()
        .context("running mpi_costs")?;
    if !out.status.success() {
        bail!("mpi_costs failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let v: Value = serde_json::from_slice(&out.stdout)?;
    let f = |k: &str| v[k].as_f64().with_context(|| format!("mpi_costs: {k}"));
    Ok((
        (
            f("latency_min_s")?,
            f("seconds_per_byte_min")?,
            f("reduction_min_s")?,
        ),
        v,
    ))
}

/// Measured per-case quantities the model needs.
struct Measured {
    name: &'static str,
    dim: usize,
    particles: f64,
    /// Median wall seconds per step of each config.
    t: [f64; 3],
    iterations: [f64; 3],
    solve_share: f64,
    /// See [`Run::search_share`]; `None` for runs stored before it was.
    search_share: Option<f64>,
    /// Ghosts per rank on 2 ranks, and the halo width in spacings it implies.
    ghosts: f64,
    /// Share of the 2-rank wall time rank 0 spent in communication calls.
    comm_share: f64,
    plane: f64,
}

/// The model's prediction of seconds per step on `p` ranks for `n`
/// particles of a case with the compute cost `c` [s per particle-step]
/// (split into the PPE solve share `s` and the rest), iteration growth
/// `iters(p)/iters(1)`, ghost fraction `g`, and message costs.
struct Model {
    dim: usize,
    /// Seconds per particle-step on one rank, one thread.
    c: f64,
    solve_share: f64,
    /// A ghost's cost in particle-steps: the step walks owned particles
    /// only, so a ghost costs its share of the search (binning, frames);
    /// its messages are counted separately.
    ghost_cost: f64,
    iterations_1: f64,
    /// Halo width in spacings (one side).
    width: f64,
    alpha: f64,
    beta: f64,
    reduction: f64,
}

/// Ghost particles per rank: slabs have two faces of the whole cross
/// section; a cubic block of side s = (n/p)^(1/D) particles the whole
/// shell (s + 2w)^D - s^D, edges and corners included. The shell is exact
/// for a block with neighbours on every side; the boxes of the measured
/// dam breaks carry fewer at every rank count (walls and the free surface
/// have no neighbours behind them; `ghosts.md`), so it is an upper bound.
fn ghosts(dim: usize, n: f64, p: f64, width: f64, slabs: bool) -> f64 {
    if p <= 1.0 {
        return 0.0;
    }
    let d = dim as f64;
    if slabs {
        2.0 * width * n.powf((d - 1.0) / d)
    } else {
        let side = (n / p).powf(1.0 / d);
        (side + 2.0 * width).powf(d) - side.powf(d)
    }
}

impl Model {
    /// (seconds per step, efficiency T1 / (p Tp)). `growth`: PPE iterations
    /// on p ranks over one rank's.
    fn predict(&self, n: f64, p: f64, slabs: bool, growth: f64) -> (f64, f64) {
        let t1 = n * self.c;
        let g = ghosts(self.dim, n, p, self.width, slabs);
        let local = n / p + self.ghost_cost * g;
        let compute = local * self.c * ((1.0 - self.solve_share) + self.solve_share * growth);
        // Messages per step: ~12 exchanges and reductions outside the
        // solve, 2 halo exchanges and 4 reductions per BiCGSTAB
        // iteration. A halo message carries one f64 per ghost; the ghost
        // refresh at the end of the step 2D + 4 words per ghost.
        let its = self.iterations_1 * growth;
        // A block exchanges with every block it touches: 3^D - 1 of a
        // cubic grid (faces, edges, corners).
        let peers = if slabs {
            2.0
        } else {
            3f64.powi(self.dim as i32) - 1.0
        };
        let per_peer = g / peers;
        let bytes_halo = 8.0 * per_peer;
        let exchanges = (6.0 + 2.0 * its) * peers * (self.alpha + self.beta * bytes_halo)
            + peers * (self.alpha + self.beta * bytes_halo * (2.0 * self.dim as f64 + 4.0));
        // Reductions gather P partials: a log2 P-round collective.
        let reductions = (6.0 + 4.0 * its) * self.reduction * p.log2().max(1.0);
        let tp = if p <= 1.0 {
            t1
        } else {
            compute + exchanges + reductions
        };
        (tp, t1 / (p * tp))
    }
}

/// A ghost's cost for runs stored without their search share: the search
/// share of the 3D 200k dam break in `benches/mps_throughput` (15 %, 20 Dec
/// 2026).
const GHOST_COST_BENCH: f64 = 0.15;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Regenerates papers/parallel_efficiency/: strong scaling from 1 to 2 MPI
/// ranks, ranks x threads against threads alone, and a measured cost model
/// extrapolated to 16, 64 and 256 ranks.
///
/// Needs `cargo build --release --features mpi --bin mpsbem --example
/// mpi_costs` first. Runs each case through mpirun (minutes) as 1 rank x 1
/// thread, 2 ranks x 1 thread and 1 rank x 2 threads, measures the message
/// costs, and writes measured.json, model.csv, table.md and efficiency.png.
#[derive(Parser)]
struct Cli {
    /// Repetitions of each case's three configurations, back to back.
    #[arg(long, value_name = "N", default_value_t = 2,
          value_parser = clap::value_parser!(u64).range(1..))]
    reps: u64,
    /// Take the runs from an earlier measured.json instead of running them
    /// (only the message costs are measured again).
    #[arg(long, value_name = "FILE")]
    runs: Option<String>,
}

fn main() -> ExitCode {
    mpsbem::exit::report(run(Cli::parse()))
}

fn run(cli: Cli) -> Result<()> {
    let reps = cli.reps;
    let dir = repo().join("papers/parallel_efficiency");
    let scratch = std::env::temp_dir().join("mpsbem_parallel_efficiency");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let ((alpha, beta, reduction), costs) = message_costs()?;
    eprintln!("messages: latency {alpha:.2e} s, {beta:.2e} s/B, reduction {reduction:.2e} s");
    // `--runs FILE`: take the runs from an earlier measured.json (only the
    // message costs are measured again).
    let raw: Vec<Value> = match &cli.runs {
        Some(file) => {
            let v: Value = serde_json::from_str(
                &std::fs::read_to_string(file).with_context(|| format!("reading {file}"))?,
            )?;
            v["runs"].as_array().context("no runs in the file")?.clone()
        }
        None => {
            let mut raw = Vec::new();
            for case in &CASES {
                for rep in 0..reps {
                    for (k, &(ranks, threads)) in CONFIGS.iter().enumerate() {
                        let r = run_case(case, ranks, threads, &scratch.join(format!("{k}")))?;
                        eprintln!(
                            "{} rep {rep}: {ranks} ranks x {threads} threads: {:.2} s, {} steps, {:.1} PPE it",
                            case.name, r.wall, r.steps, r.ppe_iterations
                        );
                        raw.push(serde_json::json!({
                            "case": case.name, "rep": rep, "ranks": ranks, "threads": threads,
                            "wall_seconds": r.wall, "steps": r.steps, "particles": r.particles,
                            "mean_ppe_iterations": r.ppe_iterations, "ppe_solve_share": r.solve_share,
                            "search_share": r.search_share,
                            "mean_ghosts_per_rank": r.ghosts, "communication_seconds": r.communication,
                        }));
                    }
                }
            }
            raw
        }
    };
    let mut measured = Vec::new();
    for case in &CASES {
        let mut t: [Vec<f64>; 3] = Default::default();
        let mut its = [0.0; 3];
        let (mut solve_share, mut ghost, mut particles, mut comm_share) = (0.0, 0.0, 0.0, 0.0);
        let mut search_share = None;
        for r in raw.iter().filter(|r| r["case"] == case.name) {
            let f = |k: &str| r[k].as_f64().unwrap_or(0.0);
            let (ranks, threads) = (f("ranks") as usize, f("threads") as usize);
            let Some(k) = CONFIGS.iter().position(|&c| c == (ranks, threads)) else {
                continue;
            };
            t[k].push(f("wall_seconds") / f("steps"));
            its[k] = f("mean_ppe_iterations");
            particles = f("particles");
            if k == 0 {
                solve_share = f("ppe_solve_share");
                search_share = r["search_share"].as_f64();
            }
            if k == 1 {
                ghost = f("mean_ghosts_per_rank");
                comm_share = f("communication_seconds") / f("wall_seconds");
            }
        }
        if t.iter().any(|v| v.is_empty()) {
            bail!("{}: a configuration has no run", case.name);
        }
        measured.push(Measured {
            name: case.name,
            dim: case.dim,
            particles,
            t: [median(&mut t[0]), median(&mut t[1]), median(&mut t[2])],
            iterations: its,
            solve_share,
            search_share,
            ghosts: ghost,
            comm_share,
            plane: case.plane,
        });
    }
    let json = serde_json::json!({
        "message_costs": costs, "runs": raw,
    });
    write_atomic(
        &dir.join("measured.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;

    let mut table = String::new();
    writeln!(table, "| case | particles | T(1×1) s/step | T(2×1) | T(1×2) | T1/(2 T2) ranks | T1/(2 T2) threads | PPE it 1 / 2 ranks | ghosts per rank | 2 ranks: share in messages + waits |")?;
    writeln!(table, "|---|---|---|---|---|---|---|---|---|---|")?;
    for m in &measured {
        writeln!(
            table,
            "| {} | {:.0} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.1} / {:.1} | {:.0} | {:.2} |",
            m.name,
            m.particles,
            m.t[0],
            m.t[1],
            m.t[2],
            m.t[0] / (2.0 * m.t[1]),
            m.t[0] / (2.0 * m.t[2]),
            m.iterations[0],
            m.iterations[1],
            m.ghosts,
            m.comm_share
        )?;
    }
    // The model from the 3D case (production runs are 3D).
    let m3 = measured
        .iter()
        .find(|m| m.dim == 3)
        .context("no 3D case measured")?;
    // Halo depth in lattice planes: a rank of two has one face.
    let width = m3.ghosts / m3.plane;
    let model = Model {
        dim: 3,
        c: m3.t[0] / m3.particles,
        solve_share: m3.solve_share,
        ghost_cost: m3.search_share.unwrap_or(GHOST_COST_BENCH),
        iterations_1: m3.iterations[0],
        width,
        alpha,
        beta,
        reduction,
    };
    let growth2 = m3.iterations[1] / m3.iterations[0].max(1.0);
    let (_, e2) = model.predict(m3.particles, 2.0, true, growth2);
    writeln!(table)?;
    writeln!(
        table,
        "Check: the model at 2 ranks for the measured 3D case (slabs, measured iteration growth) gives efficiency {e2:.2}, against {:.2} measured; the difference is what the model leaves out (waits for a rank the host descheduled, hierarchy rebuilds after migrations, cache effects of the halved working set).",
        m3.t[0] / (2.0 * m3.t[1])
    )?;
    writeln!(table)?;
    writeln!(table, "Model (3D, from the 195k case): {:.3e} s per particle-step on one thread, PPE solve share {:.2}, {:.1} PPE iterations; halo {:.1} spacings wide (from the 2-rank ghost count), a ghost costing {:.2} particle-steps (the search share: the step walks owned particles only); messages: latency {:.2e} s, {:.2e} s per byte, reduction {:.2e} s (2 ranks, one node). Block-AMG iteration growth measured at 2 ranks: ×{:.2}.", model.c, model.solve_share, model.iterations_1, width, model.ghost_cost, alpha, beta, reduction, growth2)?;
    writeln!(table)?;
    writeln!(table, "| N | P | slabs, global AMG | blocks, global AMG | blocks, block AMG (iterations × √P·{:.2}/√2) |", growth2)?;
    writeln!(table, "|---|---|---|---|---|")?;
    let mut csv = String::from(
        "particles,ranks,decomposition,iterations_growth,seconds_per_step,efficiency\n",
    );
    let mut series = Vec::new();
    for n in [1e7, 1e8] {
        let mut s_slab = Vec::new();
        let mut s_block = Vec::new();
        let mut s_block_amg = Vec::new();
        for p in [2.0f64, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0] {
            // Block AMG without a coarse level: iterations grow like the
            // number of subdomains across the domain, modelled as √P from
            // the 2-rank growth.
            let growth_block = (growth2 * (p / 2.0).sqrt()).max(1.0);
            let (ta, ea) = model.predict(n, p, true, 1.0);
            let (tb, eb) = model.predict(n, p, false, 1.0);
            let (tc, ec) = model.predict(n, p, false, growth_block);
            writeln!(csv, "{n},{p},slabs,1,{ta:.4e},{ea:.4}")?;
            writeln!(csv, "{n},{p},blocks,1,{tb:.4e},{eb:.4}")?;
            writeln!(csv, "{n},{p},blocks,{growth_block:.3},{tc:.4e},{ec:.4}")?;
            if [16.0, 64.0, 256.0].contains(&p) {
                writeln!(
                    table,
                    "| {:.0}M | {p} | {ea:.2} | {eb:.2} | {ec:.2} |",
                    n / 1e6
                )?;
            }
            s_slab.push((p, ea));
            s_block.push((p, eb));
            s_block_amg.push((p, ec));
        }
        let tag = format!("{:.0}M", n / 1e6);
        series.push(Series::line(&format!("{tag}, slabs, global AMG"), s_slab));
        series.push(Series::line(&format!("{tag}, blocks, global AMG"), s_block));
        series.push(Series::line(
            &format!("{tag}, blocks, block AMG"),
            s_block_amg,
        ));
    }
    for m in &measured {
        series.push(Series::markers(
            &format!("measured: {} (2 ranks)", m.name),
            vec![(2.0, m.t[0] / (2.0 * m.t[1]))],
        ));
    }
    write_atomic(&dir.join("model.csv"), csv.as_bytes())?;
    write_atomic(&dir.join("table.md"), table.as_bytes())?;
    plot_xy(
        &dir.join("efficiency.png"),
        "Strong-scaling efficiency T1 / (P TP): measured (2 ranks) and model (3D)",
        "ranks P",
        "efficiency",
        &series,
    )?;
    print!("{table}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    /// The command lines of papers/parallel_efficiency/README.md.
    #[test]
    fn documented_command_lines_parse() {
        Cli::command().debug_assert();
        let cli = Cli::try_parse_from(["parallel_efficiency_paper"]).unwrap();
        assert_eq!((cli.reps, cli.runs), (2, None));
        let cli = Cli::try_parse_from(["parallel_efficiency_paper", "--reps", "1"]).unwrap();
        assert_eq!(cli.reps, 1);
        let file = "papers/parallel_efficiency/measured.json";
        let cli = Cli::try_parse_from(["parallel_efficiency_paper", "--runs", file]).unwrap();
        assert_eq!(cli.runs.as_deref(), Some(file));
    }
}
