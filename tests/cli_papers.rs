//! The paper binaries' command lines: `--help` prints usage and exits 0
//! (it used to start a run of minutes that rewrote files in papers/ for
//! some of them), an unknown flag is a clean error naming it, with a
//! non-zero exit and no backtrace. Nothing here runs a simulation: each
//! call is killed and fails the test if it is still going after a few
//! seconds.

use std::io::Read;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// (binary, its path, the words its `--help` must show: flags, positional
/// values and what it regenerates).
const PAPERS: [(&str, &str, &[&str]); 9] = [
    (
        "dam_break_paper",
        env!("CARGO_BIN_EXE_dam_break_paper"),
        &["papers/dam_break_2d", "--reuse"],
    ),
    (
        "still_water_paper",
        env!("CARGO_BIN_EXE_still_water_paper"),
        &["papers/near_wall_flow", "--end", "[default: 10]"],
    ),
    (
        "wave_maker_paper",
        env!("CARGO_BIN_EXE_wave_maker_paper"),
        &[
            "papers/wave_maker",
            "--reuse",
            "--only",
            "--set",
            "still_0.02",
        ],
    ),
    (
        "parallel_efficiency_paper",
        env!("CARGO_BIN_EXE_parallel_efficiency_paper"),
        &["papers/parallel_efficiency", "--reps", "--runs"],
    ),
    (
        "ghost_counts_paper",
        env!("CARGO_BIN_EXE_ghost_counts_paper"),
        &["papers/parallel_efficiency/ghosts.md", "--ranks"],
    ),
    (
        "bem_report",
        env!("CARGO_BIN_EXE_bem_report"),
        &["papers/bem", "Usage: bem_report"],
    ),
    (
        "case_meshes",
        env!("CARGO_BIN_EXE_case_meshes"),
        &["cases3d/meshes/", "turned_prism.stl", "Usage: case_meshes"],
    ),
    (
        "sloshing_paper",
        env!("CARGO_BIN_EXE_sloshing_paper"),
        &[
            "papers/sloshing",
            "spheric10",
            "baffle",
            "sway",
            "all",
            "--reuse",
            "--set",
        ],
    ),
    (
        "smoothing_damping_paper",
        env!("CARGO_BIN_EXE_smoothing_damping_paper"),
        &[
            "papers/smoothing_damping",
            "--study",
            "--out",
            "--source",
            "--table",
            "--x",
            "--gauges",
            "--from",
            "--to",
        ],
    ),
];

/// Runs `exe` with `args` and `RUST_BACKTRACE=1` (so a backtrace would
/// show); kills it and panics if it has not finished within the deadline.
fn run(name: &str, exe: &str, args: &[&str]) -> Output {
    let mut child = Command::new(exe)
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("starting {name}: {e}"));
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{name} {args:?} still running after 20 s: it started a run");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let (mut stdout, mut stderr) = (Vec::new(), Vec::new());
    child
        .stdout
        .take()
        .unwrap()
        .read_to_end(&mut stdout)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_end(&mut stderr)
        .unwrap();
    Output {
        status,
        stdout,
        stderr,
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn help_prints_usage_and_exits_0() {
    for (name, exe, words) in PAPERS {
        let out = run(name, exe, &["--help"]);
        let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
        assert!(
            out.status.success(),
            "{name} --help: {}\nstdout:\n{stdout}\nstderr:\n{stderr}",
            out.status
        );
        assert!(stdout.contains("Usage:"), "{name} --help:\n{stdout}");
        for w in words {
            assert!(stdout.contains(w), "{name} --help lacks `{w}`:\n{stdout}");
        }
        assert!(
            stderr.is_empty(),
            "{name} --help wrote to stderr:\n{stderr}"
        );
    }
}

#[test]
fn unknown_flag_is_a_clean_error() {
    for (name, exe, _) in PAPERS {
        let out = run(name, exe, &["--no-such-flag"]);
        let err = text(&out.stderr);
        assert!(
            !out.status.success() && out.status.code().is_some(),
            "{name} --no-such-flag: {}\nstderr:\n{err}",
            out.status
        );
        assert!(err.starts_with("error: "), "{name}:\n{err}");
        assert!(err.contains("--no-such-flag"), "{name}:\n{err}");
        assert!(err.contains("Usage:"), "{name}:\n{err}");
        for bad in ["stack backtrace", "panicked", "RUST_BACKTRACE"] {
            assert!(!err.contains(bad), "{name} stderr has `{bad}`:\n{err}");
        }
        assert!(out.stdout.is_empty(), "{name}: {}", text(&out.stdout));
    }
}
