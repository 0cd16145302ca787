//! Parameter studies: `mpsbem study STUDY.ron` runs a base case under many
//! `--set`-style variations and tabulates metrics of each run.
//!
//! | file | job |
//! | --- | --- |
//! | [`schema`] | the study file (RON): base case, `set`, `vary`, `variants`, `metrics` |
//! | [`load`] | parsing with `file:line:col` messages, checks against the case's probes |
//! | [`variants`] | the product of `vary` and the explicit variants, their directory names |
//! | [`run`] | running variants in parallel, one progress bar each, failures kept per row |
//! | [`resume`] | `--resume`: reusing the finished runs of an interrupted study |
//! | [`metrics`] | period, decay per period, hydrostatic pressure error, maximum speed |
//! | [`fit`] | least-squares fit of a damped oscillation: period and decay with standard errors |
//! | [`table`] | `study.csv` and a PNG per metric |
pub mod fit;
pub mod load;
pub mod metrics;
pub mod resume;
pub mod run;
pub mod schema;
pub mod table;
pub mod variants;

pub use load::{load_study, LoadedStudy};
pub use run::{run_variants, Row, RunOptions};
pub use schema::{MetricSpec, Study};

/// Deterministic pseudo-random numbers, uniform in [−1, 1], for the
/// metric and fit tests' synthetic noise (a fixed sequence, so a test
/// cannot pass on one run and fail on the next).
#[cfg(test)]
pub(crate) fn test_uniform(k: usize) -> f64 {
    let mut z = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    z ^= z >> 31;
    z = z.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 29;
    (z % 2_000_001) as f64 / 1_000_000.0 - 1.0
}
