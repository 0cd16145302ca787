//! The 2D-to-3D transfer of the decay (`--transfer NAME`): the loss per
//! period over periods 1–3 (`amplitude_decay_periods_1_3`) of the 2D
//! standing wave and of the 3D slab against L/l0, for the wave preset at
//! its Courant number 0.2 and for the set under which the 2D decay falls
//! under refinement (shifting 20, Courant 0.05). It reads the studies'
//! `*_study.csv` kept in `--out`, so it runs nothing; NAME.md is the table
//! of 2D, 3D and their gap, NAME.png the four lines.

use super::{number, read_study};
use anyhow::{Context, Result};
use mpsbem::output::{plot_xy, write_atomic, Series};
use std::fmt::Write as _;
use std::path::Path;

/// A study's kept table, and the spacing of its rows that have no
/// `spacing` column (the study set it, or the case's default 0.02 m;
/// `None` where every row has one).
struct Study {
    file: &'static str,
    spacing: Option<f64>,
}

/// One option set: its 2D and 3D studies.
struct Set {
    name: &'static str,
    flat: &'static [Study],
    slab: &'static [Study],
}

const SETS: [Set; 2] = [
    Set {
        name: "wave preset, Courant 0.2",
        flat: &[Study {
            file: "preset_refinement_study.csv",
            spacing: None,
        }],
        slab: &[
            Study {
                file: "preset_3d_study.csv",
                spacing: Some(0.02),
            },
            Study {
                file: "preset_3d_refinement_study.csv",
                spacing: None,
            },
        ],
    },
    Set {
        name: "shifting 20, Courant 0.05",
        flat: &[Study {
            file: "courant005_refinement_study.csv",
            spacing: None,
        }],
        slab: &[
            Study {
                file: "courant005_3d_study.csv",
                spacing: Some(0.02),
            },
            Study {
                file: "courant005_3d_80_study.csv",
                spacing: Some(0.0125),
            },
        ],
    },
];

const COLUMN: &str = "amplitude_decay_periods_1_3";
const SE_COLUMN: &str = "amplitude_decay_se_periods_1_3";
/// Tank length [m]: L/l0 = LENGTH / spacing.
const LENGTH: f64 = 1.0;

/// `(L/l0, loss per period, standard error)` of every row, by L/l0.
fn points(dir: &Path, studies: &[Study]) -> Result<Vec<(f64, f64, f64)>> {
    let mut out = Vec::new();
    for s in studies {
        let path = dir.join(s.file);
        for row in read_study(&path)? {
            let spacing = number(&row, "spacing")
                .or(s.spacing)
                .with_context(|| format!("{}: a row without a spacing", path.display()))?;
            let loss = number(&row, COLUMN)
                .with_context(|| format!("{}: a row without {COLUMN}", path.display()))?;
            let se = number(&row, SE_COLUMN).unwrap_or(f64::NAN);
            out.push(((LENGTH / spacing).round(), loss, se));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Reads the tables in `tables`, writes NAME.md and NAME.png in `out`.
pub fn write_transfer(tables: &Path, out: &Path, name: &str) -> Result<()> {
    let mut md = String::new();
    writeln!(
        md,
        "Loss per period of the mode amplitude over periods 1–3 (0.2–3.75 s) [%], 2D standing wave and 3D slab; gap = 3D − 2D.\n"
    )?;
    writeln!(md, "| set | L/l0 | 2D | 3D slab | gap |")?;
    writeln!(md, "|---|---:|---:|---:|---:|")?;
    let mut series = Vec::new();
    for set in &SETS {
        let flat = points(tables, set.flat)?;
        let slab = points(tables, set.slab)?;
        for &(x, loss3, se3) in &slab {
            let Some(&(_, loss2, se2)) = flat.iter().find(|p| p.0 == x) else {
                continue;
            };
            writeln!(
                md,
                "| {} | {x:.0} | {:+.2} ± {:.2} | {:+.2} ± {:.2} | {:+.2} |",
                set.name,
                100.0 * loss2,
                100.0 * se2,
                100.0 * loss3,
                100.0 * se3,
                100.0 * (loss3 - loss2)
            )?;
        }
        let line = |pts: &[(f64, f64, f64)]| pts.iter().map(|p| (p.0, 100.0 * p.1)).collect();
        series.push(Series::line(&format!("2D, {}", set.name), line(&flat)));
        series.push(Series::line(&format!("3D slab, {}", set.name), line(&slab)));
    }
    write_atomic(&out.join(format!("{name}.md")), md.as_bytes())?;
    plot_xy(
        &out.join(format!("{name}.png")),
        "standing wave: loss per period over periods 1-3, 2D and 3D slab",
        "L/l0",
        "loss per period [%] (negative: growth)",
        &series,
    )
}

#[cfg(test)]
mod tests {
    /// The shipped tables give one row per 3D run that has a 2D twin at
    /// its spacing (three for the preset, two for the Courant 0.05 set).
    #[test]
    fn transfer_table_from_the_shipped_studies() {
        let tables =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("papers/smoothing_damping");
        let out = std::env::temp_dir().join(format!("transfer_test_{}", std::process::id()));
        std::fs::create_dir_all(&out).unwrap();
        super::write_transfer(&tables, &out, "t").unwrap();
        let md = std::fs::read_to_string(out.join("t.md")).unwrap();
        let rows: Vec<&str> = md
            .lines()
            .filter(|l| l.starts_with("| wave") || l.starts_with("| shifting"))
            .collect();
        assert_eq!(rows.len(), 5, "{md}");
        assert!(out.join("t.png").exists());
        std::fs::remove_dir_all(&out).ok();
    }
}
