//! Where a case came from (the file, its text, the `--set` overrides), to
//! point messages about a field at the line that wrote it or the override
//! that changed it. Shared by `mpsbem run`/`check` and `mpsbem study`.

use super::setup::{FieldError, Setup};
use super::Case;
use crate::dim::{Dim, Dimension};
use crate::geometry::Generators;
use std::path::Path;

/// A case's origin.
pub struct Source<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub set: &'a [String],
}

impl Source<'_> {
    /// Where the value at `path` was given: `file:line:col`, or
    /// `file: --set path=value` when an override set it (or a part of it).
    pub fn at(&self, path: &str) -> String {
        let related = |p: &str| {
            p == path || path.starts_with(&format!("{p}.")) || p.starts_with(&format!("{path}."))
        };
        let overridden = self
            .set
            .iter()
            .rev()
            .find(|item| item.split_once('=').is_some_and(|(p, _)| related(p.trim())));
        if let Some(item) = overridden {
            return format!("{}: --set {item}", self.file.display());
        }
        match super::load::locate(self.text, path) {
            Some((line, col)) => format!("{}:{line}:{col}", self.file.display()),
            None => self.file.display().to_string(),
        }
    }

    /// Builds the setup, turning field errors into `file:line:col: path: message`.
    pub fn setup<const D: usize>(&self, c: &Case) -> anyhow::Result<Setup<D>>
    where
        Dim<D>: Dimension + Generators<D> + crate::bem::BemDimension<D>,
    {
        // Mesh files are named relative to the case file.
        let dir = self.file.parent().unwrap_or(std::path::Path::new(""));
        Setup::<D>::from_case_in(c, dir).map_err(|e| {
            if let Some(fe) = e.downcast_ref::<FieldError>() {
                return anyhow::anyhow!("{}: {fe}", self.at(&fe.path));
            }
            e.context(format!("{}", self.file.display()))
        })
    }
}
