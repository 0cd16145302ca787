//! The `mpsbem` binary on bad input: every error names the file, line and
//! column (or the `--set` text), the field and what is allowed; exit code 1;
//! never a panic. Also `check` output and the `--set` paths scripts use.
//!
//! Each test writes a small case (50 particles) to its own temp directory
//! and runs the release binary on it; none runs physics.

use mpsbem::case::load::apply_overrides;
use mpsbem::case::parse_case;
use mpsbem::mps::params::SourceTerm;
use std::path::Path;
use std::process::{Command, Stdio};

mod common;
use common::cli::{assert_fails, mpsbem, text};
use common::tmp::TmpDir;

/// A 2D tank, 50 fluid particles. Line numbers matter to the tests:
/// 2 dim, 4 spacing, 6 the Box wall, 9 the fluid block, 11 time, 15 and 16
/// the probes.
const BASE: &str = r#"(
    dim: 2,
    title: "cli test tank",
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
        ],
    ),
)
"#;

/// `BASE` with one exact replacement (the pattern must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "test bug: `{from}` not in BASE");
    BASE.replacen(from, to, 1)
}

/// Writes `case_text` as `name.ron`, runs `check` on it, expects failure.
fn check_fails(name: &str, case_text: &str, needles: &[&str]) -> String {
    let dir = TmpDir::new(name);
    let file = dir.write(&format!("{name}.ron"), case_text);
    assert_fails(&mpsbem(&["check", file.to_str().unwrap()]), needles)
}

/// Runs `check` on `BASE` with overrides, expects failure.
fn set_fails(name: &str, sets: &[&str], needles: &[&str]) -> String {
    let dir = TmpDir::new(name);
    let file = dir.write("base.ron", BASE);
    let mut args = vec!["check", file.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    assert_fails(&mpsbem(&args), needles)
}

/// Runs `check` on `BASE` with overrides, expects success; returns stdout.
fn set_ok(name: &str, sets: &[&str]) -> String {
    let dir = TmpDir::new(name);
    let file = dir.write("base.ron", BASE);
    let mut args = vec!["check", file.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = mpsbem(&args);
    assert!(
        out.status.success(),
        "check {sets:?} failed:\n{}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

// ---- RON syntax and schema -------------------------------------------------

#[test]
fn syntax_error_names_line_and_column() {
    // Missing comma after `dim: 2`: RON notices at the next field.
    check_fails(
        "syntax",
        &edit("dim: 2,", "dim: 2"),
        &["syntax.ron:3:5:", "comma"],
    );
    // Unclosed list.
    check_fails(
        "unclosed",
        &edit("max: [0.2, 0.1])", "max: [0.2, 0.1)"),
        &["unclosed.ron:9:"],
    );
    check_fails("empty", "", &["empty.ron:1:1:"]);
}

#[test]
fn unknown_top_level_field_lists_allowed_fields() {
    check_fails(
        "unknown_top",
        &edit(
            "    spacing: 0.02,\n",
            "    spacing: 0.02,\n    colour: 3,\n",
        ),
        &[
            "unknown_top.ron:5:",
            "unknown field `colour`",
            "spacing",
            "fluid_blocks",
        ],
    );
}

#[test]
fn unknown_nested_fields_name_their_parent() {
    check_fails(
        "unknown_time",
        &edit("time: (end: 0.01)", "time: (end: 0.01, ned: 3.0)"),
        &[
            "unknown_time.ron:11:",
            "time.ned",
            "unknown field `ned`",
            "end, courant, max_dt",
        ],
    );
    check_fails(
        "unknown_box",
        &edit("open: [Top])", "open: [Top], colour: 3)"),
        &[
            "unknown_box.ron:6:",
            "walls.0",
            "unknown field `colour`",
            "marker_spacing",
        ],
    );
    check_fails(
        "unknown_block",
        &edit("max: [0.2, 0.1])", "max: [0.2, 0.1], speed: [0.0, 0.0])"),
        &[
            "unknown_block.ron:9:",
            "fluid_blocks.0",
            "`speed`",
            "velocity",
        ],
    );
    check_fails(
        "unknown_mps",
        &edit("    time:", "    mps: (re: 2.1),\n    time:"),
        &["unknown_mps.ron:11:", "mps.re", "re_laplacian"],
    );
}

#[test]
fn wrong_types_name_the_field_and_the_type() {
    check_fails(
        "type_spacing",
        &edit("spacing: 0.02", "spacing: \"fine\""),
        &["type_spacing.ron:4:14:", "spacing", "expected a number"],
    );
    check_fails(
        "type_title",
        &edit("title: \"cli test tank\"", "title: 3"),
        &["type_title.ron:3:", "title", "string"],
    );
    check_fails(
        "type_dim",
        &edit("dim: 2", "dim: \"two\""),
        &["type_dim.ron:2:", "dim", "whole number"],
    );
    check_fails(
        "type_open",
        &edit("open: [Top]", "open: Top"),
        &["type_open.ron:6:", "walls.0.open", "list"],
    );
}

#[test]
fn missing_required_field_points_at_its_parent() {
    check_fails(
        "no_time",
        &edit("    time: (end: 0.01),\n", ""),
        &["no_time.ron:1:1:", "missing required field `time`"],
    );
    check_fails(
        "no_probe_name",
        &edit("Pressure(name: \"bottom\", ", "Pressure("),
        &["no_probe_name.ron:15:", "output.probes.0", "`name`"],
    );
}

#[test]
fn negative_or_zero_spacing() {
    for (name, v) in [("neg", "-0.02"), ("zero", "0.0"), ("zero_int", "0")] {
        check_fails(
            name,
            &edit("spacing: 0.02", &format!("spacing: {v}")),
            &[&format!("{name}.ron:4:5:"), "spacing", "positive"],
        );
    }
}

#[test]
fn absurdly_small_spacing_is_refused_before_allocating() {
    // 2e10 particles would abort on allocation; it must be a clean error.
    check_fails(
        "tiny",
        &edit("spacing: 0.02", "spacing: 1e-6"),
        &["tiny.ron:9:", "fluid_blocks.0", "limit"],
    );
    check_fails(
        "tiny_markers",
        &edit("open: [Top])", "open: [Top], marker_spacing: 1e-9)"),
        &["tiny_markers.ron:6:", "walls.0", "wall markers", "limit"],
    );
}

#[test]
fn unsupported_dimension() {
    check_fails(
        "dim4",
        &edit("dim: 2", "dim: 4"),
        &["dim4.ron:2:5:", "dim: 4", "2 or 3"],
    );
}

#[test]
fn vector_length_must_match_dim() {
    check_fails(
        "vec_block",
        &edit("max: [0.2, 0.1])", "max: [0.2, 0.1, 0.3])"),
        &[
            "vec_block.ron:9:",
            "fluid_blocks.0.max",
            "3 components",
            "give 2",
        ],
    );
    check_fails(
        "vec_gravity",
        &edit(
            "    spacing:",
            "    gravity: [0.0, 0.0, -9.81],\n    spacing:",
        ),
        &["vec_gravity.ron:4:", "gravity", "give 2"],
    );
    check_fails(
        "vec_probe",
        &edit("point: [0.1, 0.0]", "point: [0.1]"),
        &["vec_probe.ron:15:", "output.probes.0.point", "give 2"],
    );
    // A 3D case given 2D vectors.
    check_fails(
        "vec_3d",
        &edit("dim: 2", "dim: 3"),
        &["vec_3d.ron:6:", "walls.0.min", "3D", "give 3"],
    );
}

#[test]
fn fluid_outside_every_wall() {
    check_fails(
        "outside",
        &edit(
            "(min: [0.0, 0.0], max: [0.2, 0.1])",
            "(min: [1.0, 0.0], max: [1.2, 0.1])",
        ),
        &["outside.ron:9:", "fluid_blocks.0", "outside every wall"],
    );
}

#[test]
fn fluid_inside_an_obstacle() {
    check_fails(
        "obstacle",
        &edit(
            "open: [Top]),\n",
            "open: [Top]),\n        Box(name: \"rock\", min: [0.05, 0.0], max: [0.1, 0.05], fluid: Outside),\n",
        ),
        &["obstacle.ron:10:", "fluid_blocks.0", "inside obstacle `rock`"],
    );
}

#[test]
fn block_without_particles() {
    check_fails(
        "thin",
        &edit("max: [0.2, 0.1])", "max: [0.01, 0.1])"),
        &[
            "thin.ron:9:",
            "fluid_blocks.0",
            "produces no particles",
            "0.02 m",
        ],
    );
    // The second block is located, not the first.
    check_fails(
        "thin2",
        &edit(
            "max: [0.2, 0.1]),\n",
            "max: [0.2, 0.1]),\n        (min: [0.0, 0.1], max: [0.2, 0.11]),\n",
        ),
        &["thin2.ron:10:9:", "fluid_blocks.1", "produces no particles"],
    );
}

#[test]
fn unknown_probe_kind() {
    check_fails(
        "probe_kind",
        &edit("WaterHeight(name", "Velocity(name"),
        &[
            "probe_kind.ron:16:",
            "output.probes.1",
            "unknown probe kind `Velocity`",
            "Pressure, WaterHeight, Front",
        ],
    );
}

#[test]
fn other_setup_errors_are_located() {
    check_fails(
        "probe_twice",
        &edit("name: \"level\"", "name: \"bottom\""),
        &["probe_twice.ron:16:", "output.probes.1.name", "bottom"],
    );
    check_fails(
        "face",
        &edit("open: [Top]", "open: [Up]"),
        &[
            "face.ron:6:",
            "walls.0.open.0",
            "box face `Up`",
            "Bottom, Top",
        ],
    );
    check_fails(
        "domain",
        &edit(
            "    spacing:",
            "    domain: (min: [0.0, 0.0], max: [0.1, 0.1]),\n    spacing:",
        ),
        &["domain.ron:4:", "domain", "fluid"],
    );
    check_fails(
        "end",
        &edit("end: 0.01", "end: -1.0"),
        &["end.ron:11:12:", "time.end", "positive"],
    );
    check_fails(
        "mode_walls",
        &edit(
            "WaterHeight(name: \"level\", at: [0.1])",
            "ModeAmplitude(name: \"mode1\", x: [0.2, 0.0], bottom: 0.0, depth: 0.1)",
        ),
        &["mode_walls.ron:16:", "output.probes.1.x", "left < right"],
    );
    check_fails(
        "mode_zero",
        &edit(
            "WaterHeight(name: \"level\", at: [0.1])",
            "ModeAmplitude(name: \"mode0\", x: [0.0, 0.2], bottom: 0.0, depth: 0.1, mode: 0)",
        ),
        &["mode_zero.ron:16:", "output.probes.1.mode", "1 or more"],
    );
}

/// The surface row's shift is a part of the shifting: asked for alone it
/// is refused with what to set. Both coefficients are bounded, the surface
/// one by 10 and the bulk one by 50, with the range in the message.
#[test]
fn surface_shifting_needs_the_shifting() {
    set_fails(
        "surface_shift_alone",
        &["mps.surface_shifting=10.0"],
        &["mps.surface_shifting", "mps.shifting"],
    );
    set_fails(
        "surface_shift_large",
        &["mps.shifting=10.0", "mps.surface_shifting=50.0"],
        &["mps.surface_shifting", "50", "(0, 10]"],
    );
    set_fails(
        "shifting_out_of_range",
        &["mps.shifting=60.0"],
        &["mps.shifting", "60", "(0, 50]"],
    );
    set_ok(
        "surface_shift_ok",
        &["mps.shifting=10.0", "mps.surface_shifting=10.0"],
    );
    // The depth target retargets the mixed source's density part.
    set_fails(
        "depth_target_density_source",
        &["mps.depth_target=true", "mps.source=Density"],
        &["mps.depth_target", "needs the mixed source"],
    );
    set_ok("depth_target_ok", &["mps.depth_target=true"]);
    // The corrected divergence is the mixed sources' velocity term.
    set_fails(
        "divergence_density_source",
        &["mps.divergence=Corrected", "mps.source=Density"],
        &["mps.divergence", "velocity divergence of the mixed sources"],
    );
    set_ok("divergence_ok", &["mps.divergence=Corrected"]);
    // The midpoint scheme's correction is the mixed source's.
    set_fails(
        "midpoint_density_source",
        &["time.scheme=Midpoint", "mps.source=Density"],
        &["time.scheme", "Midpoint needs the mixed source"],
    );
    set_fails(
        "unknown_scheme",
        &["time.scheme=Leapfrog"],
        &["time.scheme", "Predictor", "Midpoint"],
    );
    set_ok("midpoint_ok", &["time.scheme=Midpoint"]);
}

#[test]
fn missing_case_file() {
    let dir = TmpDir::new("missing");
    let file = dir.0.join("no_such_case.ron");
    assert_fails(
        &mpsbem(&["check", file.to_str().unwrap()]),
        &["no_such_case.ron", "cannot read case file"],
    );
    assert_fails(
        &mpsbem(&["run", file.to_str().unwrap(), "--quiet"]),
        &["no_such_case.ron"],
    );
}

// ---- --set -----------------------------------------------------------------

#[test]
fn set_unknown_path_lists_fields() {
    set_fails(
        "set_unknown_nested",
        &["time.bogus=1"],
        &[
            "--set time.bogus=1",
            "`time` has no field `bogus`",
            "courant, end, max_dt",
        ],
    );
    set_fails(
        "set_unknown_top",
        &["spacin=0.01"],
        &[
            "--set spacin=0.01",
            "no field `spacin`",
            "spacing",
            "fluid_blocks",
        ],
    );
    set_fails(
        "set_unknown_in_box",
        &["walls.0.colour=3"],
        &["walls.0.colour", "no field `colour`", "marker_spacing"],
    );
}

#[test]
fn set_index_out_of_range() {
    set_fails(
        "set_index",
        &["walls.3.max=[0.5,0.5]"],
        &[
            "--set walls.3.max=[0.5,0.5]",
            "`walls` has 1 entries",
            "index 3",
        ],
    );
    set_fails(
        "set_not_index",
        &["walls.first.max=[0.5,0.5]"],
        &["walls.first.max", "is a list"],
    );
    set_fails(
        "set_bracket_index",
        &["walls[0].max=[0.5,0.5]"],
        &["walls[0].max", "indexed with a dot", "`walls.0`"],
    );
}

#[test]
fn set_bad_value_type() {
    set_fails(
        "set_type",
        &["spacing=abc"],
        &["--set spacing=abc", "`spacing`", "expected a number"],
    );
    set_fails(
        "set_variant",
        &["mps.source=Bogus"],
        &["--set mps.source=Bogus", "`mps.source`", "Density", "Mixed"],
    );
    set_fails(
        "set_nan",
        &["spacing=NaN"],
        &["--set spacing=NaN", "expected a number"],
    );
    // Parses, but setup rejects it: the message names the --set, not the file line.
    set_fails(
        "set_invalid",
        &["time.end=-1"],
        &["--set time.end=-1", "time.end", "positive"],
    );
}

#[test]
fn set_malformed() {
    set_fails(
        "set_no_eq",
        &["time.end"],
        &["--set time.end", "path=value"],
    );
    set_fails("set_no_path", &["=3"], &["--set =3", "path"]);
    set_fails(
        "set_no_value",
        &["time.end="],
        &["--set time.end=", "no value"],
    );
}

#[test]
fn set_documented_paths_take_effect() {
    let out = set_ok("set_end", &["time.end=0.2"]);
    assert!(out.contains("end 0.2 s"), "{out}");
    let out = set_ok("set_spacing", &["spacing=0.005"]);
    assert!(out.contains("spacing l0          0.005 m"), "{out}");
    assert!(out.contains("fluid particles     800\n"), "{out}");
    let out = set_ok("set_re", &["mps.re_laplacian=3.1"]);
    assert!(out.contains("(3.1 l0)"), "{out}");
    for (k, s) in [
        "mps.source=Density",
        "mps.source=Mixed(gamma: 0.05)",
        "mps.collision=None",
        "walls.0.max=[0.5,0.5]",
        "walls.0.max=[0.5, 0.5]",
        "mps.collision.distance=0.4",
        "time.max_dt=0.001",
        "walls.0.open=[Top]",
        r#"output.probes=[MaxSpeed(name: "m"), Front(name: "f", axis: 0, below: 0.02)]"#,
    ]
    .iter()
    .enumerate()
    {
        set_ok(&format!("set_ok_{k}"), &[s]);
    }
    // And the values land where they should.
    let case = parse_case(BASE, "base.ron").unwrap();
    let sets = |s: &[&str]| {
        let s: Vec<String> = s.iter().map(|s| s.to_string()).collect();
        apply_overrides(&case, &s).unwrap()
    };
    assert_eq!(sets(&["time.end=0.2"]).time.end, 0.2);
    assert_eq!(sets(&["spacing=0.005"]).spacing, Some(0.005));
    assert_eq!(sets(&["mps.re_laplacian=3.1"]).mps.re_laplacian, 3.1);
    assert_eq!(
        sets(&["mps.source=Density"]).mps.source,
        SourceTerm::Density
    );
    assert_eq!(
        sets(&["mps.source=Mixed(gamma: 0.05)"]).mps.source,
        SourceTerm::Mixed { gamma: 0.05 }
    );
    assert!(sets(&["mps.collision=None"]).mps.collision.is_none());
    match &sets(&["walls.0.max=[0.5,0.5]"]).walls[0] {
        mpsbem::case::schema::WallSpec::Box(b) => {
            assert_eq!(b.max, vec![0.5, 0.5]);
            assert_eq!(b.name, "tank", "the rest of the wall is kept");
        }
        other => panic!("wall became {other:?}"),
    }
    // Enum variants inside lists keep their names.
    let probes =
        sets(&[r#"output.probes=[MaxSpeed(name: "m"), WaterHeight(name: "h", at: [0.1])]"#])
            .output
            .probes;
    assert_eq!(probes.len(), 2);
    assert!(
        matches!(&probes[0], mpsbem::case::schema::ProbeSpec::MaxSpeed { name } if name == "m"),
        "{probes:?}"
    );
    // Later overrides win.
    assert_eq!(sets(&["time.end=0.2", "time.end=0.3"]).time.end, 0.3);
}

// ---- check -----------------------------------------------------------------

#[test]
fn check_prints_counts_constants_and_memory() {
    let out = set_ok("check", &[]);
    for needle in [
        "2D case \"cli test tank\" is valid",
        "fluid particles     50\n",
        "wall markers",
        "n0 = ",
        "lambda = ",
        "max_dt = ",
        "memory estimate",
        "bottom, level",
    ] {
        assert!(
            out.contains(needle),
            "check output lacks `{needle}`:\n{out}"
        );
    }
}

#[test]
fn check_3d_case() {
    let case = BASE
        .replace("dim: 2", "dim: 3")
        .replace("[0.0, 0.0]", "[0.0, 0.0, 0.0]")
        .replace("[0.2, 0.3]", "[0.1, 0.1, 0.3]")
        .replace("[0.2, 0.1]", "[0.1, 0.1, 0.1]")
        .replace("[0.1, 0.0]", "[0.05, 0.05, 0.0]")
        .replace("at: [0.1]", "at: [0.05, 0.05]");
    let dir = TmpDir::new("check3d");
    let file = dir.write("tank3d.ron", &case);
    let out = mpsbem(&["check", file.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(stdout.contains("3D case"), "{stdout}");
    assert!(stdout.contains("fluid particles     125\n"), "{stdout}");
}

/// Every shipped case validates (`mpsbem check`), so a schema change that
/// breaks one is caught here rather than by a user.
#[test]
fn check_shipped_cases() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0;
    for dir in ["cases2d", "cases3d"] {
        let mut cases: Vec<_> = std::fs::read_dir(root.join(dir))
            .expect("case folder")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        cases.sort();
        for path in cases {
            let out = mpsbem(&["check", path.to_str().unwrap()]);
            assert!(
                out.status.success(),
                "{}: {}",
                path.display(),
                text(&out.stderr)
            );
            assert!(text(&out.stdout).contains("is valid"), "{}", path.display());
            checked += 1;
        }
    }
    assert!(checked >= 15, "only {checked} shipped cases found");
}

#[test]
fn check_into_closed_pipe_does_not_panic() {
    let dir = TmpDir::new("pipe");
    let file = dir.write("base.ron", BASE);
    let mut child = Command::new(env!("CARGO_BIN_EXE_mpsbem"))
        .args(["check", file.to_str().unwrap()])
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // like `| head -0`
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn out_of_range_model_and_solver_options() {
    for (k, (set, path)) in [
        ("mps.surface_count=-1", "mps.surface_count"),
        ("mps.compressibility=-1e-8", "mps.compressibility"),
        ("mps.collision.restitution=1.5", "mps.collision.restitution"),
        ("solver.rel_tol=-1", "solver.rel_tol"),
        ("solver.max_iter=0", "solver.max_iter"),
        ("mps.source=MixedRelaxation(time: 0.0)", "mps.source"),
        (
            "mps.source=MixedRelaxation(time: 0.03, max_gamma: 1.5)",
            "mps.source",
        ),
    ]
    .iter()
    .enumerate()
    {
        set_fails(
            &format!("range_{k}"),
            &[set],
            &[&format!("--set {set}"), path],
        );
    }
    check_fails(
        "solver_variant",
        &edit(
            "    time:",
            "    solver: (preconditioner: Multigrid),\n    time:",
        ),
        &[
            "solver_variant.ron:11:",
            "solver.preconditioner",
            "unknown preconditioner",
            "Amg",
        ],
    );
}
