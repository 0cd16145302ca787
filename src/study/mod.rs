//! Parameter studies: `mpsbem study STUDY.ron` runs a base case under many
//! `--set`-style variations and tabulates metrics of each run.
//!
//! | file | job |
//! | --- | --- |
//! | [`schema`] | the study file (RON): base case, `set`, `vary`, `variants`, `metrics` |
//! | [`load`] | parsing with `file:line:col` messages, checks against the case's probes |
//! | [`variants`] | the product of `vary` and the explicit variants, their directory names |
//! | [`run`] | running variants in parallel, one progress bar each, failures kept per row |
//! | [`metrics`] | period, decay per period, hydrostatic pressure error, maximum speed |
//! | [`fit`] | least-squares fit of a damped oscillation: period and decay with standard errors |
//! | [`table`] | `study.csv` and a PNG per metric |
pub mod fit;
pub mod load;
pub mod metrics;
pub mod run;
pub mod schema;
pub mod table;
pub mod variants;

pub use load::{load_study, LoadedStudy};
pub use run::{run_variants, Row, RunOptions};
pub use schema::{MetricSpec, Study};
