//! `mpsbem study --resume`: reuse the runs an earlier, interrupted study
//! finished, so a refinement study that stopped after its 40-minute variant
//! does not run it again.
//!
//! Each variant's directory holds `case.ron`, the variant's case with every
//! `--set` applied, written before its run starts. A run is reused only when
//! that file is the same as the one this study would write now (so an edited
//! base case, study `set` or variant runs again), and `summary.json` says the
//! run reached its end time without a failure. The old `summary.json` is
//! removed before a run starts, so a run killed part way cannot leave a
//! finished-looking directory behind. Files a case names (an STL mesh, a
//! motion table) are not compared: change one and rerun without `--resume`.

use crate::case::Case;
use crate::output::RunSummary;
use anyhow::{Context, Result};
use std::path::Path;

const CASE_FILE: &str = "case.ron";
const SUMMARY_FILE: &str = "summary.json";

/// The variant's case as written to `case.ron`: the comparison key.
pub fn case_text(case: &Case) -> Result<String> {
    ron::ser::to_string_pretty(case, ron::ser::PrettyConfig::default())
        .context("internal: the case cannot be written as RON")
}

/// The summary of a finished run of exactly this case in `dir`, if there
/// is one; `None` means the variant must run.
pub fn finished(dir: &Path, case: &str, end_time: f64) -> Option<RunSummary> {
    let recorded = std::fs::read_to_string(dir.join(CASE_FILE)).ok()?;
    if recorded != case || !dir.join("probes.csv").is_file() {
        return None;
    }
    let text = std::fs::read_to_string(dir.join(SUMMARY_FILE)).ok()?;
    let summary: RunSummary = serde_json::from_str(&text).ok()?;
    let complete = summary.extra.get("failure").is_none()
        && summary.final_time >= end_time - 1e-9 * end_time.abs().max(1.0);
    complete.then_some(summary)
}

/// Before a run: records the case and removes any earlier summary.
pub fn start(dir: &Path, case: &str) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let summary = dir.join(SUMMARY_FILE);
    if summary.exists() {
        std::fs::remove_file(&summary)
            .with_context(|| format!("cannot remove the old {}", summary.display()))?;
    }
    let file = dir.join(CASE_FILE);
    std::fs::write(&file, case).with_context(|| format!("cannot write {}", file.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(final_time: f64) -> RunSummary {
        RunSummary::new(10, 1.0, 100, 20, final_time)
    }

    fn write(dir: &Path, s: &RunSummary) {
        std::fs::write(dir.join("probes.csv"), "time\n0\n").unwrap();
        crate::output::write_json(&dir.join(SUMMARY_FILE), s).unwrap();
    }

    /// A finished run of the same case is reused; a different case, a run
    /// short of its end, a failed run or a restarted one is not.
    #[test]
    fn only_a_finished_run_of_the_same_case_is_reused() {
        let dir = std::env::temp_dir().join(format!("mpsbem_resume_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        start(&dir, "(spacing: 0.01)").unwrap();
        assert!(
            finished(&dir, "(spacing: 0.01)", 4.0).is_none(),
            "no summary yet"
        );
        write(&dir, &summary(4.0));
        let reused = finished(&dir, "(spacing: 0.01)", 4.0).expect("finished run");
        assert_eq!(reused.steps, 10);
        assert!(
            finished(&dir, "(spacing: 0.02)", 4.0).is_none(),
            "other case"
        );
        assert!(
            finished(&dir, "(spacing: 0.01)", 5.0).is_none(),
            "short of the end"
        );
        let mut failed = summary(4.0);
        failed.insert_extra("failure", "step 3: PPE diverged".to_string());
        write(&dir, &failed);
        assert!(
            finished(&dir, "(spacing: 0.01)", 4.0).is_none(),
            "failed run"
        );
        write(&dir, &summary(4.0));
        start(&dir, "(spacing: 0.01)").unwrap();
        assert!(
            finished(&dir, "(spacing: 0.01)", 4.0).is_none(),
            "restarted run"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
