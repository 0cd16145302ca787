//! The far field of a hybrid case (fluid blocks and `far_field` together):
//! checks what the coupling needs and builds the junction.

use super::setup::FieldError;
use crate::bem::{BemDimension, FarFieldConfig};
use crate::boundary::{Slip, WallMarkers};
use crate::coupling::{Junction, JunctionFluid};
use crate::dim::{Dim, Vector};
use anyhow::Result;

/// Builds the junction of `ff`, its markers appended to `markers` as a
/// wall part named `junction` (free slip). `top`: the top of the highest
/// fluid block, the default still level.
pub(super) fn build_junction<const D: usize>(
    ff: &FarFieldConfig,
    markers: &mut WallMarkers<D>,
    wall_names: &mut Vec<String>,
    gravity: &Vector<D>,
    density: f64,
    l0: f64,
    top: f64,
) -> Result<Junction<D>>
where
    Dim<D>: BemDimension<D>,
{
    let err = |path: &str, message: String| -> anyhow::Error {
        FieldError {
            path: path.into(),
            message,
        }
        .into()
    };
    let g = -gravity[D - 1];
    if !(g.is_finite() && g > 0.0) || (0..D - 1).any(|k| gravity[k] != 0.0) {
        return Err(err(
            "gravity",
            format!(
                "{:?}: a hybrid case needs gravity straight down the last axis (the linear far field's vertical)",
                gravity.as_slice()
            ),
        ));
    }
    let still_level = ff.junction.still_level.unwrap_or(top);
    if !still_level.is_finite() {
        return Err(err(
            "far_field.junction.still_level",
            format!("{still_level} is not a height"),
        ));
    }
    if wall_names.iter().any(|n| n == "junction") {
        return Err(err(
            "walls",
            "a wall is named `junction`, the name of the hybrid's junction markers: rename it"
                .into(),
        ));
    }
    let part =
        u16::try_from(wall_names.len()).map_err(|_| err("walls", "too many wall parts".into()))?;
    wall_names.push("junction".into());
    markers.part_slip.push(Slip::FreeSlip);
    let fluid = JunctionFluid {
        density,
        gravity: g,
        spacing: l0,
        still_level,
    };
    Junction::new(ff, markers, part, fluid).map_err(|e| err("far_field", format!("{e:#}")))
}
