//! The pure-BEM wave tank through the command line: `check` prints the
//! panel count and the N² memory, `run` writes gauges.csv (time, then one
//! elevation column per gauge), summary.json and the free surface as VTK,
//! and the standing wave's left-wall gauge oscillates with the linear period.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mpsbem"))
}

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// `mpsbem check CASE`, which must succeed; its standard output.
fn check_ok(case: &std::path::Path) -> String {
    let out = bin().arg("check").arg(case).output().expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn bem_tank_check_and_run() {
    let case = repo("cases2d/bem_standing_wave.ron");
    let text = check_ok(&case);
    assert!(text.contains("panels") && text.contains("MB"), "{text}");

    let dir = std::env::temp_dir().join(format!("mpsbem_cli_bem_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args(["run", "--quiet", "--set", "time.end=3.0", "--out"])
        .arg(&dir)
        .arg(&case)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = mpsbem::output::read_csv(&dir.join("gauges.csv")).expect("gauges.csv");
    assert_eq!(header[0], "time");
    assert!(header.iter().any(|h| h == "left_wall"), "{header:?}");
    assert!(dir.join("summary.json").exists());
    assert!(dir.join("free_surface.pvd").exists());
    // Zero up-crossings of the left-wall elevation: spacing = the period.
    let k = header
        .iter()
        .position(|h| h == "left_wall")
        .expect("column");
    let mut crossings = Vec::new();
    for w in rows.windows(2) {
        let (a, b) = (w[0][k], w[1][k]);
        if a < 0.0 && b >= 0.0 {
            crossings.push(w[0][0] + (w[1][0] - w[0][0]) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() >= 2, "no oscillation: {crossings:?}");
    let period = crossings[1] - crossings[0];
    let k_wave = std::f64::consts::PI;
    let omega = (9.81 * k_wave * (k_wave * 0.5f64).tanh()).sqrt();
    let exact = 2.0 * std::f64::consts::PI / omega;
    // One period from output samples every 0.05 s: interpolation error of the
    // crossing times is well below 1 %.
    assert!(
        (period / exact - 1.0).abs() < 0.01,
        "period {period} vs {exact}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hybrid_with_a_bem_free_surface_is_refused_clearly() {
    let dir = std::env::temp_dir().join(format!("mpsbem_cli_hybrid_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let case = dir.join("hybrid.ron");
    let bem = std::fs::read_to_string(repo("cases2d/bem_standing_wave.ron")).expect("case");
    let hybrid = bem.replacen(
        "    far_field:",
        "    spacing: 0.01,\n    fluid_blocks: [(min: [0.0, -0.1], max: [1.0, 0.0])],\n    far_field:",
        1,
    );
    std::fs::write(&case, hybrid).expect("write");
    let out = bin().arg("check").arg(&case).output().expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    // The far field beside the particles may not have its own free
    // surface yet: the error names the part, the field and what is allowed.
    assert!(
        err.contains("free_surface")
            && err.contains("far_field")
            && err.contains("Wall and Junction"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The hybrid through the command line: `check` reports the far field
/// (node count, the kept junction block, build time), and a junction
/// setting out of range is refused naming the field and the range.
#[test]
fn hybrid_check_reports_the_far_field_and_refuses_bad_junction_settings() {
    let case = repo("cases2d/hybrid_standing_wave.ron");
    let text = check_ok(&case);
    assert!(
        text.contains("far field (hybrid)") && text.contains("100 on the junction"),
        "{text}"
    );
    for (set, needle) in [
        ("far_field.junction.relaxation=1.5", "(0, 1]"),
        ("far_field.junction.smoothing_weight=0.0", "(0, 1]"),
        (
            "far_field.junction.sampling_radius=0.5",
            "at least 1 spacing",
        ),
    ] {
        let out = bin()
            .arg("check")
            .arg(&case)
            .args(["--set", set])
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        let field = set
            .split('=')
            .next()
            .unwrap_or_default()
            .rsplit('.')
            .next()
            .unwrap_or_default();
        assert!(!out.status.success(), "{set} accepted");
        assert!(
            err.contains("far_field") && err.contains(field) && err.contains(needle),
            "{set}: {err}"
        );
    }
}
