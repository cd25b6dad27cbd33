//! `[hydro]`: artificial viscosity, the KE fix, mixed-cell thresholds, the interface method.

use serde::Deserialize;

use super::{DeckError, Source};

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct HydroRaw {
    #[serde(default = "default_cq")]
    pub q_quadratic: f64,
    #[serde(default = "default_cl")]
    pub q_linear: f64,
    #[serde(default = "default_true")]
    pub kinetic_energy_fix: bool,
    #[serde(default = "default_fmin")]
    pub volume_fraction_min: f64,
    /// "youngs" (default) or "donor".
    pub interface: Option<String>,
    /// Skip tiles of untouched void (CPU path; bitwise the same result).
    #[serde(default = "default_true")]
    pub skip_quiet_tiles: bool,
}

impl Default for HydroRaw {
    fn default() -> Self {
        HydroRaw {
            q_quadratic: default_cq(),
            q_linear: default_cl(),
            kinetic_energy_fix: true,
            volume_fraction_min: default_fmin(),
            interface: None,
            skip_quiet_tiles: true,
        }
    }
}

/// LS-DYNA's default bulk-viscosity coefficients (Q1 = 1.5 quadratic, Q2 = 0.06 linear),
/// LS-DYNA Keyword Manual *CONTROL_BULK_VISCOSITY.
fn default_cq() -> f64 {
    1.5
}

fn default_cl() -> f64 {
    0.06
}

fn default_true() -> bool {
    true
}

fn default_fmin() -> f64 {
    1e-6
}

#[derive(Clone, Debug)]
pub struct HydroSpec {
    pub q_quadratic: f64,
    pub q_linear: f64,
    pub kinetic_energy_fix: bool,
    pub volume_fraction_min: f64,
    /// Youngs' PLIC in the remap (true) or donor-cell volume fractions.
    pub plic: bool,
    /// Quiet-tile skipping on the CPU path (`cpu::tiles`).
    pub skip_quiet_tiles: bool,
}

/// Check `[hydro]`.
pub(super) fn check(h: &HydroRaw, src: &Source) -> Result<HydroSpec, DeckError> {
    if !(h.q_quadratic >= 0.0 && h.q_quadratic.is_finite()) {
        return Err(src.error("hydro.q_quadratic", "expected q_quadratic ≥ 0"));
    }
    if !(h.q_linear >= 0.0 && h.q_linear.is_finite()) {
        return Err(src.error("hydro.q_linear", "expected q_linear ≥ 0"));
    }
    if !(h.volume_fraction_min > 0.0 && h.volume_fraction_min < 0.1) {
        return Err(src.error(
            "hydro.volume_fraction_min",
            "expected 0 < volume_fraction_min < 0.1",
        ));
    }
    let plic = match h.interface.as_deref() {
        None | Some("youngs") => true,
        Some("donor") => false,
        Some(other) => {
            return Err(src.error(
                "hydro.interface",
                format!("expected \"youngs\" or \"donor\", got \"{other}\""),
            ))
        }
    };
    let hydro = HydroSpec {
        q_quadratic: h.q_quadratic,
        q_linear: h.q_linear,
        kinetic_energy_fix: h.kinetic_energy_fix,
        volume_fraction_min: h.volume_fraction_min,
        plic,
        skip_quiet_tiles: h.skip_quiet_tiles,
    };
    Ok(hydro)
}
