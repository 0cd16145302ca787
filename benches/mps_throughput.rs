//! Whole-step MPS throughput: `cargo bench --bench mps_throughput [-- FILTER...] [--threads N] [--steps N] [--repeat N]`.
//!
//! What it measures: for each case and size, the full time step
//! (`Simulation::step`: neighbour search, explicit viscosity/gravity and
//! collisions, number density and free surface, PPE assembly, PPE solve,
//! pressure-gradient correction, plus the periodic re-sort by cell) on
//!
//! - `dam2d`: the 2D dam break of `cases2d/dam_break.ron` (column a = 0.146 m
//!   wide, 2a high, tank 4a × 3a, open top) at spacing a/32, a/90, a/224
//!   and a/316, i.e. ≈ 2k, 16k, 100k and 200k fluid particles;
//! - `dam3d`: a 3D dam break built here (column a × a × 2a in a tank
//!   4a × a × 3a, open top, a = 0.146 m) at spacing a/29 and a/46, i.e.
//!   ≈ 49k and 195k fluid particles;
//! - `prism3d`: `cases3d/hydrostatic_turned_prism.ron` as shipped (3768
//!   particles in a tank from an STL mesh, 16k wall markers): where the
//!   frame search over a mesh's markers shows (`search`).
//!
//! Each case/size runs in a fresh child process (the binary re-executes
//! itself with `--child LABEL`), so the peak resident set (`VmHWM` from
//! `/proc/self/status`) belongs to that case alone. The child builds the
//! simulation (not timed), runs 20 warm-up steps (not counted), then times
//! a fixed number of steps and prints one `RESULT {json}` line that the
//! parent collects into the table. Children run with `RAYON_NUM_THREADS=1`
//! (the targets are stated per core); `--threads 2` adds a second pass on two
//! threads. `--steps N` overrides the number of timed steps (quick checks).
//! `--repeat N` runs every case N times, in N rounds over all cases (so a
//! slow spell of a shared host spreads over the cases instead of hitting
//! one), prints the run of median wall time in the main table and adds a
//! table of the median, best and worst particle-steps per second: on a
//! shared machine single runs of the same build drift by ±20 %.
//! FILTER words select rows whose label contains any of them (`dam2d`,
//! `3d`, `100k`); other `--flags` (such as cargo's `--bench`) are ignored.
//! The full run takes 3–4 minutes (200 s on a shared, loaded 2-core machine).
//!
//! Reading the table (one row per case, size and thread count):
//! - `N`: fluid particles; `steps`: timed steps; `sim ms`: simulated time
//!   covered by them;
//! - `Mps/s`: particle-steps per second (N × steps / wall time of the timed
//!   steps), the headline number; `ms/step` is its per-step form;
//! - `PPE it`: mean BiCGSTAB iterations per step; `AMG`: AMG hierarchies
//!   built during the timed steps (one per re-sort, every 25 steps by default:
//!   timed step counts are multiples of 25 so the rebuilds are represented
//!   at their real rate);
//! - `search … corr`: share of the summed phase times (`Simulation::times`,
//!   differenced over the timed steps) spent in neighbour search, explicit
//!   part (viscosity, gravity, collisions), number density + free surface,
//!   PPE assembly, PPE solve (including AMG set-up and rebuilds after each
//!   re-sort), and the pressure-gradient correction; `other` is the part of
//!   the wall time outside the phases (time-step control, re-sorting);
//! - `peak MB`, `B/part`: the child's peak RSS and that divided by N. It
//!   includes the process baseline (a few MB), which dominates the smallest
//!   case; compare the large sizes.
//!
//! A step error (e.g. the PPE not converging) is reported in place of the
//! row; the other cases still run.

use std::process::Command;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use mpsbem::case::load::{apply_overrides, load_case};
use mpsbem::case::{parse_case, Setup};
use mpsbem::dim::{Dim, Dimension};
use mpsbem::geometry::Generators;
use mpsbem::sim::Simulation;

/// Warm-up steps before timing (AMG hierarchy built, caches and page tables warm).
const WARMUP: usize = 20;

/// Column width of the 2D/3D dam-break water column [m].
const A: f64 = 0.146;

/// One benchmark case at one size.
struct Spec {
    label: &'static str,
    dim: usize,
    /// Spacing a / `k` (the dam breaks).
    k: usize,
    /// A shipped case run at its own spacing instead of a dam break.
    shipped: Option<&'static str>,
    /// Timed steps.
    steps: usize,
}

const SPECS: &[Spec] = &[
    // 600 timed steps end at t ≈ 0.23 s, before the surge hits the right
    // wall (t ≈ 0.258 s, step ≈ 706 at this size): every size is timed in
    // the same phase of the flow (the collapse), so the rows compare. (The
    // impact no longer stalls the run: the whole case to 0.35 s at this
    // spacing takes 1174 steps.)
    Spec {
        label: "dam2d-2k",
        dim: 2,
        k: 32,
        shipped: None,
        steps: 600,
    },
    Spec {
        label: "dam2d-16k",
        dim: 2,
        k: 90,
        shipped: None,
        steps: 200,
    },
    Spec {
        label: "dam2d-100k",
        dim: 2,
        k: 224,
        shipped: None,
        steps: 50,
    },
    Spec {
        // The size of the memory targets (0.5 KB/particle in 2D).
        label: "dam2d-200k",
        dim: 2,
        k: 316,
        shipped: None,
        steps: 25,
    },
    Spec {
        label: "dam3d-50k",
        dim: 3,
        k: 29,
        shipped: None,
        steps: 25,
    },
    Spec {
        label: "dam3d-200k",
        dim: 3,
        k: 46,
        shipped: None,
        steps: 25,
    },
    Spec {
        label: "prism3d-4k",
        dim: 3,
        k: 0,
        shipped: Some("cases3d/hydrostatic_turned_prism.ron"),
        steps: 50,
    },
];

/// The 3D dam break: column a × a × 2a at the left of a tank 4a × a × 3a.
fn case_3d(spacing: f64) -> String {
    let a = A;
    format!(
        "(
    dim: 3,
    title: \"3D dam break, a = {a} m\",
    spacing: {spacing},
    walls: [
        Box(name: \"tank\", min: [0.0, 0.0, 0.0], max: [{l}, {a}, {h}], open: [Top]),
    ],
    fluid_blocks: [
        (min: [0.0, 0.0, 0.0], max: [{a}, {a}, {c}]),
    ],
    time: (end: 10.0),
    output: (vtk: false),
)",
        l = 4.0 * a,
        h = 3.0 * a,
        c = 2.0 * a,
    )
}

/// Peak resident set size of this process [bytes], from `VmHWM`.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The 1-minute load average, to judge whether other work disturbed the run.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

fn run_child<const D: usize>(spec: &Spec, steps: usize) -> Result<serde_json::Value>
where
    Dim<D>: Dimension + Generators<D> + mpsbem::bem::BemDimension<D>,
{
    let mut spacing = A / spec.k.max(1) as f64;
    let mut base_dir = std::path::PathBuf::new();
    let case = if let Some(file) = spec.shipped {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let (case, _) = load_case(&path, &["time.end=10.0".into(), "output.vtk=false".into()])?;
        spacing = case
            .spacing
            .ok_or_else(|| anyhow!("{file} names no spacing"))?;
        base_dir = path.parent().map(|d| d.to_path_buf()).unwrap_or_default();
        case
    } else if D == 2 {
        let text = include_str!("../cases2d/dam_break.ron");
        let case = parse_case(text, "cases2d/dam_break.ron")?;
        apply_overrides(
            &case,
            &[
                format!("spacing={spacing}"),
                "time.end=10.0".into(),
                "output.vtk=false".into(),
            ],
        )?
    } else {
        parse_case(&case_3d(spacing), "mps_throughput 3D case")?
    };
    let t_setup = Instant::now();
    let setup = Setup::<D>::from_case_in(&case, &base_dir)?;
    let mut sim = Simulation::new(setup);
    let setup_s = t_setup.elapsed().as_secs_f64();
    let n = sim.state.particles.len();
    let markers = sim.state.markers.len();
    let base = serde_json::json!({
        "label": spec.label,
        "n": n,
        "markers": markers,
        "threads": rayon::current_num_threads(),
        "spacing": spacing,
        "setup_s": setup_s,
    });

    let fail = |sim: &Simulation<D>, phase: &str, e: &dyn std::fmt::Display| {
        let mut v = base.clone();
        v["error"] = format!(
            "{phase} step {} (t = {:.4} s): {e}",
            sim.steps + 1,
            sim.time
        )
        .into();
        v["peak_rss"] = peak_rss().unwrap_or(0).into();
        v
    };
    for _ in 0..WARMUP {
        if let Err(e) = sim.step() {
            return Ok(fail(&sim, "warm-up", &e));
        }
    }
    let times0 = sim.times;
    let (it0, solves0, builds0, t0) = (
        sim.solver.total_iterations,
        sim.solver.solves,
        sim.solver.hierarchy_builds,
        sim.time,
    );
    let start = Instant::now();
    for done in 0..steps {
        if let Err(e) = sim.step() {
            let mut v = fail(&sim, "timed", &e);
            v["steps_done"] = done.into();
            return Ok(v);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let t = &sim.times;
    let phases = [
        ("search", t.search - times0.search),
        ("explicit", t.explicit - times0.explicit),
        ("density", t.density - times0.density),
        ("assembly", t.assembly - times0.assembly),
        ("solve", t.solve - times0.solve),
        ("correction", t.correction - times0.correction),
    ];
    let phase_sum: f64 = phases.iter().map(|p| p.1).sum();
    let mut v = base;
    v["steps"] = steps.into();
    v["wall_s"] = wall.into();
    v["sim_time_s"] = (sim.time - t0).into();
    v["ppe_iterations"] = (sim.solver.total_iterations - it0).into();
    v["ppe_solves"] = (sim.solver.solves - solves0).into();
    v["amg_builds"] = (sim.solver.hierarchy_builds - builds0).into();
    v["wall_corrections"] = sim.wall_corrections.into();
    for (name, s) in phases {
        v["phase_s"][name] = s.into();
    }
    v["other_s"] = (wall - phase_sum).into();
    v["peak_rss"] = peak_rss().unwrap_or(0).into();
    Ok(v)
}

fn child_main(label: &str, steps: Option<usize>) -> Result<()> {
    let spec = SPECS
        .iter()
        .find(|s| s.label == label)
        .ok_or_else(|| anyhow!("unknown case {label}"))?;
    let steps = steps.unwrap_or(spec.steps);
    // Step on a pool worker, as `Simulation::run` does (see
    // `parallel::run_on_pool`).
    let v = mpsbem::parallel::run_on_pool(|| match spec.dim {
        2 => run_child::<2>(spec, steps),
        3 => run_child::<3>(spec, steps),
        d => Err(anyhow!("dim {d}")),
    })?;
    println!("RESULT {v}");
    Ok(())
}

/// Parsed command line. Unknown `--flags` are ignored (cargo passes `--bench`).
struct Args {
    child: Option<String>,
    threads: Vec<usize>,
    steps: Option<usize>,
    repeat: usize,
    filter: Vec<String>,
}

fn parse_args() -> Args {
    let mut args = Args {
        child: None,
        threads: vec![1],
        steps: None,
        repeat: 1,
        filter: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--child" => args.child = it.next(),
            "--threads" => {
                for t in it.next().unwrap_or_default().split(',') {
                    if let Ok(t) = t.trim().parse::<usize>() {
                        if t > 0 && !args.threads.contains(&t) {
                            args.threads.push(t);
                        }
                    }
                }
            }
            "--steps" => args.steps = it.next().and_then(|s| s.parse().ok()),
            "--repeat" => args.repeat = it.next().and_then(|s| s.parse().ok()).unwrap_or(1).max(1),
            s if s.starts_with("--") => {}
            s => args.filter.push(s.to_lowercase()),
        }
    }
    args
}

fn f64_at(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut node = v;
    for p in path {
        node = &node[*p];
    }
    node.as_f64().unwrap_or(f64::NAN)
}

fn print_header() {
    println!(
        "| case       | thr |       N | steps | sim ms |  Mps/s | ms/step | PPE it | AMG | search | explicit | density | assembly |  solve |  corr | other | peak MB | B/part |"
    );
    println!(
        "|------------|-----|---------|-------|--------|--------|---------|--------|-----|--------|----------|---------|----------|--------|-------|-------|---------|--------|"
    );
}

fn print_row(v: &serde_json::Value) {
    let label = v["label"].as_str().unwrap_or("?");
    let thr = v["threads"].as_u64().unwrap_or(0);
    let n = v["n"].as_u64().unwrap_or(0);
    let rss = v["peak_rss"].as_u64().unwrap_or(0);
    let mb = rss as f64 / (1024.0 * 1024.0);
    let per = rss as f64 / n.max(1) as f64;
    if let Some(err) = v["error"].as_str() {
        println!(
            "| {label:<10} | {thr:>3} | {n:>7} | FAILED: {err} (peak {mb:.0} MB, {per:.0} B/part) |"
        );
        return;
    }
    let steps = v["steps"].as_u64().unwrap_or(0);
    let wall = f64_at(v, &["wall_s"]);
    let sum: f64 = [
        "search",
        "explicit",
        "density",
        "assembly",
        "solve",
        "correction",
    ]
    .iter()
    .map(|p| f64_at(v, &["phase_s", p]))
    .sum();
    let share = |p: &str| 100.0 * f64_at(v, &["phase_s", p]) / sum;
    println!(
        "| {label:<10} | {thr:>3} | {n:>7} | {steps:>5} | {:>6.1} | {:>6.3} | {:>7.2} | {:>6.1} | {:>3} | {:>5.1}% | {:>7.1}% | {:>6.1}% | {:>7.1}% | {:>5.1}% | {:>4.1}% | {:>4.1}% | {mb:>7.1} | {per:>6.0} |",
        1e3 * f64_at(v, &["sim_time_s"]),
        (n * steps) as f64 / wall / 1e6,
        1e3 * wall / steps.max(1) as f64,
        f64_at(v, &["ppe_iterations"]) / steps.max(1) as f64,
        v["amg_builds"].as_u64().unwrap_or(0),
        share("search"),
        share("explicit"),
        share("density"),
        share("assembly"),
        share("solve"),
        share("correction"),
        100.0 * f64_at(v, &["other_s"]) / wall,
    );
}

/// Median, best and worst particle-steps per second over the repetitions.
fn print_spread(runs: &[Vec<serde_json::Value>]) {
    println!("\n| case       | thr | runs | Mps/s median |   best |  worst |");
    println!("|------------|-----|------|--------------|--------|--------|");
    for r in runs {
        let mut rates: Vec<f64> = r
            .iter()
            .filter(|v| v["error"].is_null())
            .map(|v| {
                let ps = (v["n"].as_u64().unwrap_or(0) * v["steps"].as_u64().unwrap_or(0)) as f64;
                ps / f64_at(v, &["wall_s"]) / 1e6
            })
            .collect();
        rates.sort_by(f64::total_cmp);
        let label = r[0]["label"].as_str().unwrap_or("?");
        let thr = r[0]["threads"].as_u64().unwrap_or(0);
        if rates.is_empty() {
            println!("| {label:<10} | {thr:>3} | {:>4} | all failed |", r.len());
            continue;
        }
        let median = rates[(rates.len() - 1) / 2];
        println!(
            "| {label:<10} | {thr:>3} | {:>4} | {median:>12.3} | {:>6.3} | {:>6.3} |",
            rates.len(),
            rates[rates.len() - 1],
            rates[0]
        );
    }
}

/// Runs one case in a child process and returns its result (or an error row).
fn spawn(spec: &Spec, threads: usize, steps: Option<usize>) -> Result<serde_json::Value> {
    let exe = std::env::current_exe().context("current_exe")?;
    let mut cmd = Command::new(exe);
    cmd.args(["--child", spec.label])
        .env("RAYON_NUM_THREADS", threads.to_string());
    if let Some(s) = steps {
        cmd.args(["--steps", &s.to_string()]);
    }
    let out = cmd.output().context("cannot start the child process")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if let Some(line) = stdout.lines().find_map(|l| l.strip_prefix("RESULT ")) {
        return Ok(serde_json::from_str(line)?);
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stderr
        .lines()
        .rfind(|l| !l.trim().is_empty())
        .unwrap_or("no output");
    Ok(serde_json::json!({
        "label": spec.label,
        "threads": threads,
        "n": 0,
        "error": format!("child exited with {}: {last}", out.status),
    }))
}

fn main() -> Result<()> {
    let args = parse_args();
    if let Some(label) = &args.child {
        return child_main(label, args.steps);
    }
    let selected: Vec<&Spec> = SPECS
        .iter()
        .filter(|s| args.filter.is_empty() || args.filter.iter().any(|f| s.label.contains(f)))
        .collect();
    if selected.is_empty() {
        let labels: Vec<&str> = SPECS.iter().map(|s| s.label).collect();
        bail!(
            "no case matches {:?}; cases: {}",
            args.filter,
            labels.join(", ")
        );
    }
    println!(
        "mps_throughput: {} warm-up steps excluded; each case in its own process; default pool here: {} threads",
        WARMUP,
        rayon::current_num_threads()
    );
    let load_before = load_average();
    let started = Instant::now();
    // runs[k]: every repetition of the k-th (threads, case).
    let keys: Vec<(usize, &Spec)> = args
        .threads
        .iter()
        .flat_map(|&t| selected.iter().map(move |s| (t, *s)))
        .collect();
    let mut runs: Vec<Vec<serde_json::Value>> = vec![Vec::new(); keys.len()];
    for round in 0..args.repeat {
        for (k, &(threads, spec)) in keys.iter().enumerate() {
            let t = Instant::now();
            let v = spawn(spec, threads, args.steps)?;
            eprintln!(
                "  {} on {threads} thread(s), run {}: {:.1} s",
                spec.label,
                round + 1,
                t.elapsed().as_secs_f64()
            );
            runs[k].push(v);
        }
    }
    println!();
    print_header();
    for r in &mut runs {
        // Failed runs (no wall time) sort last; the median of the others.
        r.sort_by(|a, b| f64_at(a, &["wall_s"]).total_cmp(&f64_at(b, &["wall_s"])));
        let ok = r.iter().filter(|v| v["error"].is_null()).count();
        print_row(&r[if ok > 0 { (ok - 1) / 2 } else { 0 }]);
    }
    if args.repeat > 1 {
        print_spread(&runs);
    }
    println!(
        "\nthreads per child: {} (RAYON_NUM_THREADS; rayon::current_num_threads() in the child); total {:.0} s",
        args.threads
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        started.elapsed().as_secs_f64()
    );
    println!(
        "load average (1 min) before / after: {load_before} / {} (other work on the machine inflates the times)",
        load_average()
    );
    Ok(())
}
