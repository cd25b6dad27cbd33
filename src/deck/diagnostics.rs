//! `[diagnostics]`: the exact answers and measurements a deck asks for.

use serde::Deserialize;

use super::grid::GridSpec;
use super::material::{find_material, real_material};
use super::schema::{finite, positive, vec2};
use super::time::TimeSpec;
use super::{DeckError, Source};
use crate::materials::{Material, Strength};

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct DiagnosticsRaw {
    pub hugoniot: Option<HugoniotRaw>,
    pub riemann: Option<RiemannRaw>,
    pub taylor: Option<TaylorRaw>,
    pub translation: Option<TranslationRaw>,
    pub impedance: Option<ImpedanceRaw>,
    pub impact: Option<ImpactRaw>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct TranslationRaw {
    pub material: String,
    /// The uniform velocity the material is carried with [m/s].
    pub velocity: Vec<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceRaw {
    /// The material the pulse starts in, and the one behind the interface.
    pub incident_material: String,
    pub transmitted_material: String,
    /// Interface position along x [m].
    pub interface: f64,
    /// A time at which the whole incident pulse is in the incident material [s].
    pub incident_time: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ImpactRaw {
    /// Flyer (moving along +x at `velocity`) and target (at rest) materials.
    pub flyer: String,
    pub target: String,
    pub velocity: f64,
    /// Initial contact position along x [m].
    pub interface: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct TaylorRaw {
    pub material: String,
    /// Initial length L0 [m] and impact speed [m/s].
    pub length: f64,
    pub velocity: f64,
    /// σy in Taylor's formula L_f/L0 = exp(−ρv²/(2σy)) [Pa]; default: the JC `a` or the
    /// elastic-plastic yield of the material.
    pub yield_stress: Option<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct HugoniotRaw {
    pub material: String,
    /// Particle-velocity jump across the shock [m/s].
    pub particle_velocity: f64,
    /// Velocity of the unshocked material [m/s] (0 for a piston into material at rest).
    #[serde(default)]
    pub upstream_velocity: f64,
    /// Where the shock starts [m] and when [s].
    pub origin: f64,
    #[serde(default)]
    pub t_origin: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RiemannRaw {
    pub gamma: f64,
    /// [density, velocity, pressure] left and right of the diaphragm.
    pub left: Vec<f64>,
    pub right: Vec<f64>,
    pub diaphragm: f64,
    /// "x" (default) or "y": the direction of the tube (a 2D grid is sampled along its
    /// middle column for "y").
    pub axis: Option<String>,
}

#[derive(Clone, Debug)]
pub struct HugoniotSpec {
    pub material: usize,
    pub particle_velocity_m_s: f64,
    pub upstream_velocity_m_s: f64,
    pub origin_m: f64,
    pub t_origin_s: f64,
}

#[derive(Clone, Debug)]
pub struct RiemannSpec {
    pub gamma: f64,
    pub left: [f64; 3],
    pub right: [f64; 3],
    pub diaphragm_m: f64,
    /// 0: along x (first row); 1: along y (middle column).
    pub axis: usize,
}

#[derive(Clone, Debug, Default)]
pub struct DiagnosticsSpec {
    pub hugoniot: Option<HugoniotSpec>,
    pub riemann: Option<RiemannSpec>,
    pub taylor: Option<TaylorSpec>,
    pub translation: Option<TranslationSpec>,
    pub impedance: Option<ImpedanceSpec>,
    pub impact: Option<ImpactSpec>,
}

impl DiagnosticsSpec {
    /// Does the deck ask for any diagnostic (an exact answer or a measured outcome)?
    pub fn any(&self) -> bool {
        self.hugoniot.is_some()
            || self.riemann.is_some()
            || self.taylor.is_some()
            || self.translation.is_some()
            || self.impedance.is_some()
            || self.impact.is_some()
    }
}

#[derive(Clone, Debug)]
pub struct TranslationSpec {
    pub material: usize,
    pub velocity_m_s: [f64; 2],
}

#[derive(Clone, Debug)]
pub struct ImpedanceSpec {
    pub incident: usize,
    pub transmitted: usize,
    pub interface_m: f64,
    pub incident_time_s: f64,
}

#[derive(Clone, Debug)]
pub struct ImpactSpec {
    pub flyer: usize,
    pub target: usize,
    pub velocity_m_s: f64,
    pub interface_m: f64,
}

#[derive(Clone, Debug)]
pub struct TaylorSpec {
    pub material: usize,
    pub length_m: f64,
    pub velocity_m_s: f64,
    pub yield_pa: f64,
}

/// Check `[diagnostics]`.
pub(super) fn check(
    raw_d: &DiagnosticsRaw,
    grid: &GridSpec,
    time: &TimeSpec,
    materials: &[Material],
    src: &Source,
) -> Result<DiagnosticsSpec, DeckError> {
    let dim = grid.dim;
    let find_mat = |key: &str, name: &str| find_material(materials, src, key, name);
    let mut diagnostics = DiagnosticsSpec::default();
    if let Some(h) = &raw_d.hugoniot {
        let material = find_mat("diagnostics.hugoniot.material", &h.material)?
            .ok_or_else(|| src.error("diagnostics.hugoniot.material", "void has no Hugoniot"))?;
        diagnostics.hugoniot = Some(HugoniotSpec {
            material,
            particle_velocity_m_s: positive(
                src,
                "diagnostics.hugoniot.particle_velocity",
                h.particle_velocity,
            )?,
            upstream_velocity_m_s: finite(
                src,
                "diagnostics.hugoniot.upstream_velocity",
                h.upstream_velocity,
            )?,
            origin_m: finite(src, "diagnostics.hugoniot.origin", h.origin)?,
            t_origin_s: finite(src, "diagnostics.hugoniot.t_origin", h.t_origin)?,
        });
    }
    if let Some(r) = &raw_d.riemann {
        let state = |key: &str, v: &[f64]| -> Result<[f64; 3], DeckError> {
            if v.len() != 3 || v[0] <= 0.0 || v[2] < 0.0 || v.iter().any(|x| !x.is_finite()) {
                return Err(src.error(key, "expected [density > 0, velocity, pressure ≥ 0]"));
            }
            Ok([v[0], v[1], v[2]])
        };
        if r.gamma.is_nan() || r.gamma <= 1.0 {
            return Err(src.error("diagnostics.riemann.gamma", "expected gamma > 1"));
        }
        let axis = match r.axis.as_deref() {
            None | Some("x") => 0,
            Some("y") if dim > 1 => 1,
            Some(a) => {
                return Err(src.error(
                    "diagnostics.riemann.axis",
                    format!("expected \"x\" or, on a 2D grid, \"y\"; got \"{a}\""),
                ))
            }
        };
        diagnostics.riemann = Some(RiemannSpec {
            axis,
            gamma: r.gamma,
            left: state("diagnostics.riemann.left", &r.left)?,
            right: state("diagnostics.riemann.right", &r.right)?,
            diaphragm_m: finite(src, "diagnostics.riemann.diaphragm", r.diaphragm)?,
        });
    }

    if let Some(t) = &raw_d.taylor {
        let material = find_mat("diagnostics.taylor.material", &t.material)?
            .ok_or_else(|| src.error("diagnostics.taylor.material", "void has no Taylor length"))?;
        let default_yield = match materials[material].solid.as_ref().map(|s| &s.strength) {
            Some(Strength::JohnsonCook { a, .. }) => Some(*a),
            Some(Strength::ElasticPlastic { yield_stress, .. }) => Some(*yield_stress),
            Some(Strength::SteinbergGuinan { y0, .. }) => Some(*y0),
            _ => None,
        };
        let yield_pa = t.yield_stress.or(default_yield).ok_or_else(|| {
            src.error(
                "diagnostics.taylor.yield_stress",
                "expected yield_stress [Pa] (the material has no yield model to take it from)",
            )
        })?;
        diagnostics.taylor = Some(TaylorSpec {
            material,
            length_m: positive(src, "diagnostics.taylor.length", t.length)?,
            velocity_m_s: positive(src, "diagnostics.taylor.velocity", t.velocity)?,
            yield_pa: positive(src, "diagnostics.taylor.yield_stress", yield_pa)?,
        });
    }
    let real_mat = |key: &str, name: &str| real_material(materials, src, key, name);
    if let Some(t) = &raw_d.translation {
        diagnostics.translation = Some(TranslationSpec {
            material: real_mat("diagnostics.translation.material", &t.material)?,
            velocity_m_s: vec2(src, "diagnostics.translation.velocity", &t.velocity, 2)?,
        });
    }
    if let Some(t) = &raw_d.impedance {
        let incident = real_mat(
            "diagnostics.impedance.incident_material",
            &t.incident_material,
        )?;
        let transmitted = real_mat(
            "diagnostics.impedance.transmitted_material",
            &t.transmitted_material,
        )?;
        if incident == transmitted {
            return Err(src.error(
                "diagnostics.impedance.transmitted_material",
                "expected a material other than the incident one",
            ));
        }
        let t_inc = positive(src, "diagnostics.impedance.incident_time", t.incident_time)?;
        if t_inc >= time.t_end_s {
            return Err(src.error(
                "diagnostics.impedance.incident_time",
                "expected a time before time.t_end",
            ));
        }
        diagnostics.impedance = Some(ImpedanceSpec {
            incident,
            transmitted,
            interface_m: finite(src, "diagnostics.impedance.interface", t.interface)?,
            incident_time_s: t_inc,
        });
    }
    if let Some(t) = &raw_d.impact {
        let flyer = real_mat("diagnostics.impact.flyer", &t.flyer)?;
        let target = real_mat("diagnostics.impact.target", &t.target)?;
        diagnostics.impact = Some(ImpactSpec {
            flyer,
            target,
            velocity_m_s: positive(src, "diagnostics.impact.velocity", t.velocity)?,
            interface_m: finite(src, "diagnostics.impact.interface", t.interface)?,
        });
    }
    Ok(diagnostics)
}
