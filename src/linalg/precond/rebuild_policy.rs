//! [`RebuildPolicy`]: when a kept AMG hierarchy has degraded enough to be
//! renewed.

/// When to renew a reused hierarchy: after each build (or refresh) the first
/// solve's iteration count becomes the baseline; a later solve needing more
/// than `factor` × baseline (and at least `slack` more) asks for a renewal.
///
/// Why iteration counts: they are the direct measure of preconditioner
/// quality, cost nothing to observe, and a rebuild costs about as much as a
/// few iterations, so renewing only on degradation is the cheap policy.
#[derive(Debug, Clone, PartialEq)]
pub struct RebuildPolicy {
    /// Degradation factor (see [`AmgOptions::rebuild_factor`](super::AmgOptions::rebuild_factor)).
    pub factor: f64,
    /// Absolute slack in iterations, so that 2 → 4 iterations at tiny sizes
    /// does not trigger rebuilds every step. Default 2.
    pub slack: usize,
    baseline: Option<usize>,
    fresh: bool,
}

impl RebuildPolicy {
    /// A policy with the given factor, slack 2, and no baseline yet (so the
    /// first query asks for a build).
    pub fn new(factor: f64) -> Self {
        Self {
            factor,
            slack: 2,
            baseline: None,
            fresh: false,
        }
    }

    /// Call right after building or refreshing the hierarchy.
    pub fn note_build(&mut self) {
        self.fresh = true;
    }

    /// Call after every solve with its iteration count.
    pub fn observe(&mut self, iterations: usize) {
        if self.fresh || self.baseline.is_none() {
            self.baseline = Some(iterations);
            self.fresh = false;
        }
    }

    /// Iterations of the first solve after the last build, if known.
    pub fn baseline(&self) -> Option<usize> {
        self.baseline
    }

    /// Whether a solve that took `iterations` shows enough degradation to
    /// renew the hierarchy before the next step.
    pub fn degraded(&self, iterations: usize) -> bool {
        match self.baseline {
            None => true,
            Some(b) => iterations > b + self.slack && iterations as f64 > self.factor * b as f64,
        }
    }
}
