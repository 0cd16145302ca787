//! The study's results: `study.csv` (one row per variant: its name, the
//! value of every swept path, the metrics, the error) and one PNG per metric
//! column against the first swept parameter.

use super::load::LoadedStudy;
use super::run::{columns, Row};
use crate::output::csv::fmt_f64;
use crate::output::plot::{plot_xy_categorical, Series};
use crate::output::{plot_xy, write_atomic};
use anyhow::Result;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The setting columns: the `vary` paths, then the other paths that
/// explicit variants set, in order of first appearance.
pub fn setting_paths(study: &LoadedStudy) -> Vec<String> {
    let mut paths: Vec<String> = study
        .study
        .vary
        .iter()
        .map(|(p, _)| p.trim().to_string())
        .collect();
    for v in &study.variants {
        for s in &v.sets {
            if let Some((p, _)) = s.split_once('=') {
                let p = p.trim().to_string();
                if !paths.contains(&p) {
                    paths.push(p);
                }
            }
        }
    }
    paths
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes `study.csv` into `out`; returns its path.
pub fn write_table(study: &LoadedStudy, rows: &[Row], out: &Path) -> Result<PathBuf> {
    let paths = setting_paths(study);
    let metric_columns = columns(study);
    let base = serde_json::to_value(&study.base).unwrap_or(Value::Null);
    let mut text = String::new();
    let header: Vec<String> = std::iter::once("variant".to_string())
        .chain(paths.iter().cloned())
        .chain(metric_columns.iter().cloned())
        .chain(std::iter::once("error".to_string()))
        .collect();
    text.push_str(
        &header
            .iter()
            .map(|h| field(h))
            .collect::<Vec<_>>()
            .join(","),
    );
    text.push('\n');
    for (v, row) in study.variants.iter().zip(rows) {
        let mut cells = vec![field(&v.name)];
        // What the variant ran with: its overrides, then its preset's values
        // for the fields it leaves out (a preset variant's columns show the
        // preset's options, not the base case's).
        let resolved = crate::case::load::apply_overrides(&study.base, &v.sets)
            .ok()
            .map(|mut c| {
                c.preset.apply(&mut c);
                serde_json::to_value(&c).unwrap_or(Value::Null)
            });
        for p in &paths {
            let value = match v.value_of(p) {
                Some(x) => x.to_string(),
                None => lookup(resolved.as_ref().unwrap_or(&base), p)
                    .map(ron_text)
                    .unwrap_or_default(),
            };
            cells.push(field(&value));
        }
        cells.extend(row.values.iter().map(|&x| {
            if x.is_finite() {
                fmt_f64(x)
            } else {
                String::new()
            }
        }));
        cells.push(field(
            &row.error
                .clone()
                .unwrap_or_default()
                .replace(['\n', '\r'], " "),
        ));
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    let path = out.join("study.csv");
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// The node at a dotted path, stepping through enum wrappers (`{"Box": ..}`).
fn lookup<'a>(mut node: &'a Value, path: &str) -> Option<&'a Value> {
    for seg in path.split('.') {
        loop {
            match node {
                Value::Object(m)
                    if m.len() == 1
                        && !m.contains_key(seg)
                        && m.keys().all(|k| k.starts_with(char::is_uppercase)) =>
                {
                    node = m.values().next()?;
                }
                _ => break,
            }
        }
        node = match node {
            Value::Object(m) => m.get(seg)?,
            Value::Array(a) => a.get(seg.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(node)
}

/// A JSON value of the case in the case file's RON words
/// (`{"Mixed": {"gamma": 0.01}}` → `Mixed(gamma: 0.01)`).
fn ron_text(v: &Value) -> String {
    match v {
        Value::Null => "None".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => {
            if s.chars().all(|c| c.is_alphanumeric() || c == '_')
                && s.starts_with(char::is_uppercase)
            {
                s.clone()
            } else {
                format!("\"{s}\"")
            }
        }
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(ron_text).collect::<Vec<_>>().join(", ")
        ),
        Value::Object(m) => {
            if m.len() == 1 {
                let (k, inner) = m.iter().next().expect("one entry");
                if k.starts_with(char::is_uppercase) {
                    return match inner {
                        Value::Object(_) => format!("{k}{}", ron_text(inner)),
                        other => format!("{k}({})", ron_text(other)),
                    };
                }
            }
            format!(
                "({})",
                m.iter()
                    .map(|(k, x)| format!("{k}: {}", ron_text(x)))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    }
}

/// A plot line: the grid indices of the parameters after the first, and its points.
type Line = (Vec<usize>, Vec<(f64, f64)>);

/// One PNG per metric column, `<column>.png` in `out`: against the first
/// `vary` parameter (numeric axis when every value is a number, else one
/// tick per value), one line per combination of the other parameters.
/// With no `vary`, against the variant. Returns the files written.
pub fn write_plots(study: &LoadedStudy, rows: &[Row], out: &Path) -> Result<Vec<PathBuf>> {
    let vary = &study.study.vary;
    let title = if study.study.title.is_empty() {
        study.file.display().to_string()
    } else {
        study.study.title.clone()
    };
    let mut files = Vec::new();
    for (c, column) in columns(study).iter().enumerate() {
        let path = out.join(format!("{column}.png"));
        if vary.is_empty() {
            let labels: Vec<String> = study.variants.iter().map(|v| v.name.clone()).collect();
            let points = rows
                .iter()
                .enumerate()
                .map(|(k, r)| (k as f64, r.values[c]))
                .collect();
            plot_xy_categorical(
                &path,
                &title,
                "variant",
                column,
                &[Series::markers(column, points)],
                &labels,
            )?;
            files.push(path);
            continue;
        }
        let (x_path, x_values) = &vary[0];
        let numeric: Option<Vec<f64>> = x_values
            .iter()
            .map(|s| s.trim().parse::<f64>().ok())
            .collect();
        // Lines: keyed by the grid indices of the other parameters.
        let mut lines: Vec<Line> = Vec::new();
        for (v, r) in study.variants.iter().zip(rows) {
            let Some(grid) = &v.grid else { continue };
            let x = match &numeric {
                Some(xs) => xs[grid[0]],
                None => grid[0] as f64,
            };
            let key = grid[1..].to_vec();
            match lines.iter_mut().find(|(k, _)| *k == key) {
                Some((_, pts)) => pts.push((x, r.values[c])),
                None => lines.push((key, vec![(x, r.values[c])])),
            }
        }
        let series: Vec<Series> = lines
            .into_iter()
            .map(|(key, mut pts)| {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let label = key
                    .iter()
                    .enumerate()
                    .map(|(k, &i)| format!("{}={}", vary[k + 1].0.trim(), vary[k + 1].1[i].trim()))
                    .collect::<Vec<_>>()
                    .join(", ");
                let mut s = Series::line(&label, pts);
                s.style = crate::output::Style::Line;
                s
            })
            .collect();
        match numeric {
            Some(_) => plot_xy(&path, &title, x_path, column, &series)?,
            None => {
                let labels: Vec<String> = x_values.iter().map(|s| s.trim().to_string()).collect();
                plot_xy_categorical(&path, &title, x_path, column, &series, &labels)?
            }
        }
        files.push(path);
    }
    Ok(files)
}
