//! What a short `mpsbem run` writes, read back with the library's readers:
//! `particles.pvd` listing every frame in time order, the `.vtu` frames with
//! their point data, `probes.csv`, `summary.json`; and a failing run that
//! stops cleanly with the last good frame written and listed.
//!
//! Cases are 50 particles and a few steps (well under a second in release).

use mpsbem::output::{read_csv, read_vtu, PvdCollection};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::cli::{mpsbem, text};
use common::tmp::TmpDir;

const CASE: &str = r#"(
    dim: 2,
    title: "cli output tank",
    spacing: 0.02,
    walls: [
        Box(name: "tank", min: [0.0, 0.0], max: [0.2, 0.3], open: [Top]),
    ],
    fluid_blocks: [
        (min: [0.0, 0.0], max: [0.2, 0.1]),
    ],
    time: (end: 0.01),
    output: (
        interval: 0.005,
        probes: [
            Pressure(name: "bottom", point: [0.1, 0.0]),
            WaterHeight(name: "level", at: [0.1]),
            Front(name: "front", axis: 0),
        ],
    ),
)
"#;

/// The fluid particle count `mpsbem check` reports.
fn checked_fluid_count(case: &Path, sets: &[&str]) -> usize {
    let mut args = vec!["check", case.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = mpsbem(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("fluid particles"))
        .unwrap_or_else(|| panic!("no fluid count in:\n{stdout}"));
    line.split_whitespace().last().unwrap().parse().unwrap()
}

/// Runs the case into `dir/out`; returns the output directory and the result.
fn run(dir: &TmpDir, sets: &[&str]) -> (PathBuf, PathBuf, Output) {
    let case = dir.0.join("tank.ron");
    std::fs::write(&case, CASE).unwrap();
    let out_dir = dir.0.join("out");
    let mut args = vec![
        "run",
        case.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = mpsbem(&args);
    (case, out_dir, out)
}

fn no_tmp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp"), "leftover {name}");
    }
}

/// The `.pvd` entries; asserts they are in increasing time order and are
/// exactly the `particles_NNNNN.vtu` files in the directory, numbered in order.
fn frames(out_dir: &Path) -> Vec<(f64, PathBuf)> {
    let pvd = PvdCollection::load(out_dir.join("particles.pvd"), f64::INFINITY).unwrap();
    let entries = pvd.entries();
    assert!(!entries.is_empty(), "empty particles.pvd");
    for (k, e) in entries.iter().enumerate() {
        assert_eq!(e.file, format!("particles_{k:05}.vtu"), "frame {k}");
    }
    for w in entries.windows(2) {
        assert!(
            w[1].time > w[0].time,
            "frames out of time order: {} then {} ({} then {})",
            w[0].time,
            w[1].time,
            w[0].file,
            w[1].file
        );
    }
    let mut on_disk: Vec<String> = std::fs::read_dir(out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".vtu"))
        .collect();
    on_disk.sort();
    let listed: Vec<String> = entries.iter().map(|e| e.file.clone()).collect();
    assert_eq!(
        on_disk, listed,
        "every .vtu is listed in the .pvd, and only those"
    );
    entries
        .iter()
        .map(|e| (e.time, out_dir.join(&e.file)))
        .collect()
}

/// Reads a frame and checks its point data; returns the number of fluid points.
fn check_frame(path: &Path) -> usize {
    let f = read_vtu(path).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
    let n = f.num_points;
    assert!(n > 0);
    for name in [
        "pressure",
        "velocity",
        "kind",
        "number_density",
        "free_surface",
        "id",
    ] {
        let a = f
            .array(name)
            .unwrap_or_else(|| panic!("{}: no `{name}`", path.display()));
        assert_eq!(a.values.len(), n * a.components, "{name}");
    }
    assert_eq!(f.array("velocity").unwrap().components, 3);
    let kind = f.values("kind").unwrap();
    assert!(kind.iter().all(|&k| k == 0.0 || k == 1.0), "kind is 0 or 1");
    let surface = f.values("free_surface").unwrap();
    assert!(surface.iter().all(|&s| s == 0.0 || s == 1.0));
    assert!(f.values("pressure").unwrap().iter().all(|p| p.is_finite()));
    let ids = f
        .array("id")
        .unwrap()
        .integers
        .clone()
        .expect("integer ids");
    let unique: HashSet<i64> = ids.iter().copied().collect();
    assert_eq!(unique.len(), ids.len(), "ids are unique");
    let fluid = kind.iter().filter(|&&k| k == 0.0).count();
    assert!(
        kind.iter().filter(|&&k| k == 1.0).count() > 0,
        "wall markers"
    );
    // Fluid points come first.
    assert!(kind[..fluid].iter().all(|&k| k == 0.0));
    fluid
}

#[test]
fn short_run_writes_consistent_output() {
    let dir = TmpDir::new("short");
    let (case, out_dir, out) = run(&dir, &[]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "run failed:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let fluid = checked_fluid_count(&case, &[]);
    assert_eq!(fluid, 50);

    let frames = frames(&out_dir);
    assert!(frames.len() >= 2, "initial frame and at least one more");
    assert_eq!(frames[0].0, 0.0, "first frame at t = 0");
    for (_, f) in &frames {
        assert_eq!(check_frame(f), fluid, "{}", f.display());
    }

    let (header, rows) = read_csv(&out_dir.join("probes.csv")).unwrap();
    assert_eq!(header, ["time", "bottom", "level", "front"]);
    assert_eq!(rows.len(), frames.len(), "one probe row per frame");
    for (row, (t, _)) in rows.iter().zip(&frames) {
        assert_eq!(row.len(), 4);
        assert!(
            (row[0] - t).abs() <= 1e-12 * t.max(1.0),
            "{} vs {t}",
            row[0]
        );
        assert!(row.iter().all(|v| v.is_finite()));
    }

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    for key in [
        "steps",
        "wall_seconds",
        "particles",
        "particle_steps_per_second",
        "mean_ppe_iterations",
        "final_time",
        "warnings",
    ] {
        assert!(
            summary.get(key).is_some(),
            "summary.json lacks `{key}`: {summary}"
        );
    }
    assert!(summary["steps"].as_u64().unwrap() >= 1);
    assert_eq!(summary["particles"].as_u64().unwrap() as usize, fluid);
    assert!(summary["wall_seconds"].as_f64().unwrap() >= 0.0);
    assert!(summary["particle_steps_per_second"].as_f64().unwrap() >= 0.0);
    assert!(summary["mean_ppe_iterations"].as_f64().unwrap() >= 0.0);
    assert!(summary["warnings"].is_array());
    let final_time = summary["final_time"].as_f64().unwrap();
    assert!(final_time >= 0.01 - 1e-12, "final_time {final_time}");
    assert_eq!(
        final_time,
        frames.last().unwrap().0,
        "last frame at the end"
    );
    assert!(summary["extra"].get("failure").is_none());

    no_tmp_files(&out_dir);
}

#[test]
fn run_with_set_overrides() {
    let dir = TmpDir::new("sets");
    let sets = ["spacing=0.025", "time.end=0.006", "mps.source=Density"];
    let (case, out_dir, out) = run(&dir, &sets);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let fluid = checked_fluid_count(&case, &sets);
    assert_eq!(fluid, 32, "8 x 4 at 0.025 m");
    for (_, f) in frames(&out_dir) {
        assert_eq!(check_frame(&f), fluid);
    }
    no_tmp_files(&out_dir);
}

#[test]
fn failing_run_reports_and_keeps_last_good_frame() {
    // The fluid is thrown upwards out of a domain that ends just above it
    // and stops the run when a particle leaves (`stop_on_exit`).
    let dir = TmpDir::new("fail");
    let sets = [
        "domain=(min: [-0.05, -0.05], max: [0.25, 0.095], stop_on_exit: true)",
        "fluid_blocks.0.velocity=[0.0, 1.0]",
        "time.end=0.05",
    ];
    let (_, out_dir, out) = run(&dir, &sets);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr:\n{stderr}");
    for bad in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        assert!(!stderr.contains(bad), "{stderr}");
    }
    for needle in [
        "error: run failed at step ",
        "t = ",
        "particle ",
        "left the domain",
    ] {
        assert!(
            stderr.contains(needle),
            "stderr lacks `{needle}`:\n{stderr}"
        );
    }
    // The message names the particle by id and the frame it wrote.
    let written = stderr
        .split("written to ")
        .nth(1)
        .unwrap_or_else(|| panic!("no frame named:\n{stderr}"))
        .trim();
    let frames = frames(&out_dir);
    let (last_time, last) = frames.last().unwrap();
    assert_eq!(Path::new(written), last.as_path(), "the last listed frame");
    assert_eq!(check_frame(last), 50);
    // Its time is the one the message gives for the last good state.
    assert!(
        stderr.contains(&format!("last good state (t = {last_time:.6} s)")),
        "{stderr}"
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let failure = summary["extra"]["failure"]
        .as_str()
        .unwrap_or_else(|| panic!("summary names the failure: {summary}"));
    assert!(failure.contains("left the domain"), "{failure}");
    no_tmp_files(&out_dir);
}

#[test]
fn run_rejects_bad_case_before_writing() {
    let dir = TmpDir::new("bad");
    let (_, out_dir, out) = run(&dir, &["spacing=-1"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--set spacing=-1"), "{stderr}");
    assert!(stderr.contains("positive"), "{stderr}");
    assert!(!out_dir.exists(), "no output directory for a rejected case");
}

/// A step that fails right after a frame was written (here: the first step,
/// after the t = 0 frame) writes the same state again as a new frame, so the
/// `.pvd` lists two frames with the same time. The fix belongs in
/// `sim.rs` (skip the extra frame when the last good state is already the
/// last frame, and name that frame in the message).
#[test]
fn failure_right_after_a_frame_does_not_duplicate_it() {
    let dir = TmpDir::new("fail_first");
    let sets = [
        "domain=(min: [-0.05, -0.05], max: [0.25, 0.0905], stop_on_exit: true)",
        "fluid_blocks.0.velocity=[0.0, 1.0]",
    ];
    let (_, out_dir, out) = run(&dir, &sets);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr:\n{stderr}");
    assert!(stderr.contains("run failed at step 1,"), "{stderr}");
    frames(&out_dir); // asserts strictly increasing times
}
