//! `mpsbem study`: a tiny study runs every variant (a failing one is a row
//! with its error, the others still complete), writes `study.csv` with one
//! row per variant and the documented columns, and a PNG per metric; bad
//! study files are reported as `file:line:col: field: what is wrong`.
//!
//! The runs are 50-particle tanks for a few steps: the test checks the
//! machinery, not the physics (the metrics' numerics are unit-tested on
//! signals with known answers in `study::metrics`).

use mpsbem::output::csv::split_line;
use std::process::Output;

mod common;
use common::cli::{mpsbem, text};
use common::tmp::TmpDir;

/// A 2D tank with 50 particles and one probe of each kind metrics read.
const CASE: &str = r#"(
    dim: 2,
    spacing: 0.02,
    walls: [Box(name: "tank", min: [0.0, 0.0], max: [0.2, 0.3], open: [Top])],
    fluid_blocks: [(min: [0.0, 0.0], max: [0.2, 0.1])],
    time: (end: 1.0),
    output: (
        interval: 0.005,
        probes: [
            Pressure(name: "bottom", point: [0.1, 0.0]),
            WaterHeight(name: "level", at: [0.0]),
            MaxSpeed(name: "speed"),
        ],
    ),
)
"#;

/// Two spacings as a product, one explicit variant at a third spacing, one
/// by its preset (on the line of the one before: the error tests below
/// read the line numbers of this text), and two that fail: an override of a field the case does not have, and a
/// negative spacing (caught by the case checks, pointed at the override).
const STUDY: &str = r#"(
    case: "tank.ron",
    title: "tiny study",
    set: ["time.end=0.02"],
    vary: [("spacing", ["0.02", "0.025"])],
    variants: [
        ["mps.no_such_field=1"],
        ["spacing=-0.01"],
        ["spacing=0.04", "mps.gradient=Symmetric"], ["preset=Wave"],
    ],
    metrics: [
        Hydrostatic(probe: "bottom"),
        MaxSpeed(probe: "speed"),
        WallTime,
        Steps,
        PpeIterations,
        MeanSpeed(probe: "speed"),
    ],
)
"#;

fn study_dir(name: &str, study: &str) -> (TmpDir, std::path::PathBuf) {
    let dir = TmpDir::new(name);
    dir.write("tank.ron", CASE);
    let file = dir.write("study.ron", study);
    (dir, file)
}

/// `mpsbem study FILE --out OUT --jobs 2 FLAG`.
fn run_study(file: &std::path::Path, out: &std::path::Path, flag: &str) -> Output {
    mpsbem(&[
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
        flag,
    ])
}

#[test]
fn study_runs_every_variant_and_keeps_failures_in_their_rows() {
    let (dir, file) = study_dir("study_tiny", STUDY);
    let out = dir.join("out");
    let run = run_study(&file, &out, "--quiet");
    let err = text(&run.stderr);
    assert!(run.status.success(), "study failed:\n{err}");
    assert!(!err.contains("panicked"), "{err}");

    let csv = std::fs::read_to_string(out.join("study.csv")).expect("study.csv written");
    let mut lines = csv.lines();
    let header = split_line(lines.next().unwrap());
    let metrics = [
        "p_mean_error_bottom",
        "p_rms_error_bottom",
        "p_rms_noise_bottom",
        "max_speed_speed",
        "max_speed_sqrt_gh_speed",
        "wall_seconds",
        "steps",
        "mean_ppe_iterations",
        "mean_max_speed_speed",
        "mean_max_speed_sqrt_gh_speed",
    ];
    let mut expected = vec![
        "variant",
        "spacing",
        "mps.no_such_field",
        "mps.gradient",
        "preset",
    ];
    expected.extend(metrics);
    expected.push("error");
    assert_eq!(header, expected);
    let rows: Vec<Vec<String>> = lines.map(split_line).collect();
    assert_eq!(rows.len(), 6, "one row per variant:\n{csv}");
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{r:?}");
    }
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let error = col("error");

    // The failing variants: their error, no metrics.
    let missing = &rows[2];
    assert!(missing[0].ends_with("no_such_field_1"), "{missing:?}");
    assert!(
        missing[error].contains("no field `no_such_field`"),
        "{missing:?}"
    );
    let negative = &rows[3];
    assert!(
        negative[error].contains("--set spacing=-0.01")
            && negative[error].contains("must be a positive number"),
        "{negative:?}"
    );
    for bad in [missing, negative] {
        assert!(metrics.iter().all(|m| bad[col(m)].is_empty()), "{bad:?}");
    }

    // The others ran: their settings, whole numbers of steps, a finite
    // pressure error, and frames off (a study's default).
    for (k, spacing) in [(0, "0.02"), (1, "0.025"), (4, "0.04")] {
        let r = &rows[k];
        assert!(r[error].is_empty(), "{r:?}");
        assert_eq!(r[col("spacing")], spacing);
        let steps: f64 = r[col("steps")].parse().unwrap();
        assert!(steps >= 1.0 && steps.fract() == 0.0, "{r:?}");
        for m in metrics {
            let v: f64 = r[col(m)].parse().unwrap_or_else(|_| panic!("{m} in {r:?}"));
            assert!(v.is_finite(), "{m} = {v}");
        }
        // A time mean lies between nothing and the largest sample.
        let speed = |m: &str| r[col(m)].parse::<f64>().unwrap();
        assert!(
            speed("mean_max_speed_speed") >= 0.0
                && speed("mean_max_speed_speed") <= speed("max_speed_speed"),
            "{r:?}"
        );
        let vdir = out.join(&r[0]);
        assert!(
            vdir.join("probes.csv").is_file() && vdir.join("summary.json").is_file(),
            "{vdir:?}"
        );
        assert!(
            !vdir.join("particles.pvd").exists(),
            "VTK should be off in studies"
        );
    }
    // The explicit variant's unset path shows the base case's value.
    assert_eq!(rows[0][col("mps.gradient")], "MinPressure");
    assert_eq!(rows[4][col("mps.gradient")], "Symmetric");
    // A preset variant shows the options its preset gave the run.
    assert!(rows[5][error].is_empty(), "{:?}", rows[5]);
    assert_eq!(rows[5][col("preset")], "Wave");
    assert_eq!(rows[5][col("mps.gradient")], "Corrected");
    assert_eq!(rows[0][col("preset")], "Classic");
    // The time step limit is set by the spacing: a coarser lattice, fewer steps.
    let steps = |k: usize| rows[k][col("steps")].parse::<f64>().unwrap();
    assert!(steps(4) < steps(0), "{} vs {}", steps(4), steps(0));

    for m in metrics {
        let png = out.join(format!("{m}.png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|_| panic!("{} missing", png.display()));
        assert!(
            bytes.starts_with(b"\x89PNG"),
            "{} is not a PNG",
            png.display()
        );
    }

    // `--resume` after editing one variant: the untouched finished runs are
    // measured again from their files (their summaries unchanged, their
    // rows the same), the edited one runs, the failed ones run and fail.
    let summary = |k: usize| std::fs::read(out.join(&rows[k][0]).join("summary.json")).unwrap();
    let before: Vec<Vec<u8>> = [0, 1, 5].map(summary).into();
    dir.write(
        "study.ron",
        &STUDY.replace("\"spacing=0.04\"", "\"spacing=0.05\""),
    );
    let again = run_study(&file, &out, "--resume");
    let err = text(&again.stderr);
    assert!(again.status.success(), "resumed study failed:\n{err}");
    assert!(
        err.contains("6 variant(s), 3 reused, 2 with errors"),
        "{err}"
    );
    let after: Vec<Vec<u8>> = [0, 1, 5].map(summary).into();
    assert!(before == after, "a reused run's summary.json was rewritten");
    let csv2 = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let rows2: Vec<Vec<String>> = csv2.lines().skip(1).map(split_line).collect();
    for k in [0, 1, 5] {
        assert_eq!(rows2[k], rows[k], "reused row {k}");
    }
    assert_eq!(rows2[4][col("spacing")], "0.05");
    assert!(rows2[4][error].is_empty(), "{:?}", rows2[4]);
    assert!(out.join(&rows2[4][0]).join("case.ron").is_file());
}

fn study_fails(name: &str, study: &str, needles: &[&str]) -> String {
    let (dir, file) = study_dir(name, study);
    let out = dir.join("out");
    let run: Output = mpsbem(&[
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = text(&run.stderr);
    assert_eq!(
        run.status.code(),
        Some(1),
        "expected failure; stderr:\n{err}"
    );
    assert!(err.starts_with("error: "), "{err}");
    for bad in ["panicked", "internal:"] {
        assert!(!err.contains(bad), "{err}");
    }
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`:\n{err}");
    }
    assert!(
        !out.join("study.csv").exists(),
        "nothing runs on a bad study file"
    );
    err
}

/// `STUDY` with one exact replacement.
fn edit(from: &str, to: &str) -> String {
    assert!(STUDY.contains(from), "test bug: `{from}` not in STUDY");
    STUDY.replacen(from, to, 1)
}

#[test]
fn bad_study_files_name_the_line_the_field_and_what_is_allowed() {
    study_fails(
        "study_unknown_field",
        &edit("    title:", "    titel:"),
        &[
            "study.ron:3:10: titel: unknown field `titel`",
            "allowed fields are: case, title, set, vary, variants, metrics",
        ],
    );
    study_fails(
        "study_unknown_metric",
        &edit("WallTime,", "WallClock,"),
        &[
            "study.ron:14:18: metrics.2: unknown metric `WallClock`",
            "allowed: Period, Decay, DecayFit, EnergyDecayFit, AmplitudeDecay, Hydrostatic, MaxSpeed, MeanSpeed, EnergyRise, ValueAt, WallTime, Steps, Removed, PpeIterations",
        ],
    );
    study_fails(
        "study_missing_case",
        &edit("\"tank.ron\"", "\"tnak.ron\""),
        &[
            "study.ron:2:5: case: cannot read case file",
            "tnak.ron",
            "relative to the study file",
        ],
    );
    study_fails(
        "study_unknown_probe",
        &edit("MaxSpeed(probe: \"speed\")", "MaxSpeed(probe: \"sped\")"),
        &["study.ron:13:18: metrics.1.probe: the case has no probe `sped`; its probes are: bottom, level, speed"],
    );
    study_fails(
        "study_value_at_negative_time",
        &edit(
            "MaxSpeed(probe: \"speed\")",
            "ValueAt(probe: \"speed\", time: -1.0)",
        ),
        &[
            "study.ron:13:",
            "metrics.1.time: -1 is not a time of the run: give a time in seconds, 0 or more",
        ],
    );
    study_fails(
        "study_value_at_unknown_probe",
        &edit(
            "MaxSpeed(probe: \"speed\")",
            "ValueAt(probe: \"sped\", time: 1.0)",
        ),
        &["study.ron:13:17: metrics.1.probe: the case has no probe `sped`"],
    );
    study_fails(
        "study_fit_unknown_gauge",
        &edit(
            "MaxSpeed(probe: \"speed\")",
            "DecayFit(gauges: [\"level\"], opposite: [\"levle\"])",
        ),
        &["study.ron:13:48: metrics.1.opposite.0: the case has no probe `levle`"],
    );
    study_fails(
        "study_wrong_probe_kind",
        &edit(
            "Hydrostatic(probe: \"bottom\")",
            "Hydrostatic(probe: \"level\")",
        ),
        &["study.ron:12:21: metrics.0.probe: probe `level` is not a Pressure probe"],
    );
    study_fails(
        "study_energy_fit_needs_an_energy_probe",
        &edit(
            "MaxSpeed(probe: \"speed\")",
            "EnergyDecayFit(probe: \"speed\")",
        ),
        &["metrics.1.probe: probe `speed` is not a KineticEnergy probe; add one to the case, e.g. KineticEnergy(name: ...)"],
    );
    study_fails(
        "study_amplitude_decay_needs_a_mode_probe",
        &edit(
            "MaxSpeed(probe: \"speed\")",
            "AmplitudeDecay(probe: \"level\", period: 1.0)",
        ),
        &["metrics.1.probe: probe `level` is not a ModeAmplitude probe"],
    );
    study_fails(
        "study_empty_values",
        &edit("[\"0.02\", \"0.025\"]", "[]"),
        &["study.ron:5:12: vary.0: `spacing` has no values"],
    );
    study_fails(
        "study_bad_set",
        &edit("time.end=0.02", "time.ned=0.02"),
        &[
            "study.ron:4:11: set.0: --set time.ned=0.02",
            "`time` has no field `ned`",
        ],
    );
    study_fails(
        "study_not_path_value",
        &edit("[\"mps.no_such_field=1\"]", "[\"spacing 0.02\"]"),
        &["study.ron:7:10: variants.0.0: `spacing 0.02` is not path=value"],
    );
    study_fails(
        "study_duplicate_column",
        &edit("        Steps,", "        Steps,\n        Steps,"),
        &["study.ron:16:9: metrics.4: column `steps` is filled by an earlier metric too"],
    );
    study_fails(
        "study_type",
        &edit("title: \"tiny study\"", "title: 3"),
        &["study.ron:3:12: title: expected a string"],
    );
}
