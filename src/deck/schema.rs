//! The deck as a whole: the file's sections (unknown keys are errors), the checked `Deck`,
//! and `validate`, which hands each section to its own module (`grid.rs`, `time.rs`,
//! `hydro.rs`, `material.rs`, `region.rs`, `boundary.rs`, `output.rs`, `diagnostics.rs`)
//! in the order later ones need. Keys and defaults are documented in `docs/decks.md`.

use std::path::Path;

use serde::Deserialize;

pub use super::boundary::{Bc, BcRaw, BoundaryRaw, OpenBcRaw, VelocityBcRaw};
pub use super::diagnostics::{
    DiagnosticsRaw, DiagnosticsSpec, HugoniotRaw, HugoniotSpec, ImpactRaw, ImpactSpec,
    ImpedanceRaw, ImpedanceSpec, RiemannRaw, RiemannSpec, TaylorRaw, TaylorSpec, TranslationRaw,
    TranslationSpec,
};
pub use super::grid::{Geometry, GridRaw, GridSpec};
pub use super::hydro::{HydroRaw, HydroSpec};
pub use super::material::{validate_library_material, NO_TENSION_CUTOFF_PA};
pub use super::output::{
    Lineout, LineoutRaw, OutputRaw, OutputSpec, FIELD_NAMES, MAX_OUTPUTS_PER_CADENCE,
    STRENGTH_FIELDS,
};
pub use super::region::{Region, RegionRaw, Shape};
pub use super::time::{TimeRaw, TimeSpec};
use super::{DeckError, Source};
pub use crate::materials::raw::{MaterialRaw, ThermalRaw};
use crate::materials::{library, Material};

// ------------------------------------------------------------------------------------------
// Raw form (what the TOML says)

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct DeckFile {
    pub title: Option<String>,
    pub grid: GridRaw,
    pub time: TimeRaw,
    #[serde(default)]
    pub hydro: HydroRaw,
    #[serde(rename = "material", default)]
    pub materials: Vec<MaterialRaw>,
    #[serde(rename = "region", default)]
    pub regions: Vec<RegionRaw>,
    #[serde(default)]
    pub boundary: BoundaryRaw,
    #[serde(default)]
    pub output: OutputRaw,
    #[serde(default)]
    pub diagnostics: DiagnosticsRaw,
    #[serde(default)]
    pub stop: super::ballistic::StopRaw,
    #[serde(rename = "projectile", default)]
    pub projectiles: Vec<super::ballistic::ProjectileRaw>,
    #[serde(rename = "plate", default)]
    pub plates: Vec<super::ballistic::PlateRaw>,
    /// Library files searched before the shipped `decks/materials.toml` (paths relative to
    /// the deck), e.g. what `ballista materials --import` wrote.
    #[serde(default)]
    pub material_libraries: Vec<String>,
}

// ------------------------------------------------------------------------------------------
// Validated form

/// A validated deck.
#[derive(Clone, Debug)]
pub struct Deck {
    pub title: String,
    pub file: String,
    pub grid: GridSpec,
    pub time: TimeSpec,
    pub hydro: HydroSpec,
    pub materials: Vec<Material>,
    pub regions: Vec<Region>,
    /// x_low, x_high, y_low, y_high.
    pub boundaries: [Bc; 4],
    pub output: OutputSpec,
    pub diagnostics: DiagnosticsSpec,
    /// The projectile and plate stack, where the deck places them ([[projectile]], [[plate]]).
    pub ballistic: Option<super::ballistic::BallisticSpec>,
    /// When a ballistic run is decided ([stop]).
    pub stop: super::ballistic::StopSpec,
}

pub use crate::materials::MAX_MATERIALS;

// ------------------------------------------------------------------------------------------
// Checks the sections share

pub(super) fn positive(src: &Source, key: &str, v: f64) -> Result<f64, DeckError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(src.error(key, format!("expected a positive finite number, got {v}")))
    }
}

pub(super) fn finite(src: &Source, key: &str, v: f64) -> Result<f64, DeckError> {
    if !v.is_finite() {
        Err(src.error(key, format!("expected a finite number, got {v}")))
    } else if v.abs() > f32::MAX as f64 {
        // The solver runs in f32: the value would be infinite from step 0.
        Err(src.error(
            key,
            format!("{v:e} overflows f32 (the solver's precision, |x| ≤ 3.4e38)"),
        ))
    } else {
        Ok(v)
    }
}

pub(super) fn vec2(src: &Source, key: &str, v: &[f64], dim: usize) -> Result<[f64; 2], DeckError> {
    if v.len() != dim {
        return Err(src.error(
            key,
            format!("expected {dim} coordinate(s), got {}", v.len()),
        ));
    }
    for x in v {
        finite(src, key, *x)?;
    }
    Ok([v[0], if dim > 1 { v[1] } else { 0.0 }])
}

pub fn validate(raw: DeckFile, src: &Source, dir: Option<&Path>) -> Result<Deck, DeckError> {
    let mut raw = raw;
    let libraries = library::load_files(&raw.material_libraries, dir)
        .map_err(|e| src.error("material_libraries", e))?;
    let ballistic_raw = super::ballistic::expand(&mut raw, src, &libraries)?;
    // Each section checks its own part, in the order later ones need.
    let grid = super::grid::check(&raw.grid, src)?;
    let time = super::time::check(&raw.time, src)?;
    let hydro = super::hydro::check(&raw.hydro, src)?;
    let materials = super::material::check(&raw.materials, &libraries, src)?;
    let regions = super::region::check(&raw.regions, &grid, &materials, src)?;
    let boundaries = super::boundary::check(&raw.boundary, &grid, src)?;
    let output = super::output::check(&raw.output, &grid, &time, src)?;
    let diagnostics = super::diagnostics::check(&raw.diagnostics, &grid, &time, &materials, src)?;
    let real_mat =
        |key: &str, name: &str| super::material::real_material(&materials, src, key, name);
    let has_strength = materials.iter().any(|m| m.solid.is_some());
    let mut output = output;
    if raw.output.fields.is_none() && has_strength {
        output
            .fields
            .extend(STRENGTH_FIELDS.iter().map(|s| s.to_string()));
    }
    if !has_strength {
        if let Some(f) = output
            .fields
            .iter()
            .find(|f| STRENGTH_FIELDS.contains(&f.as_str()))
        {
            return Err(src.error(
                "output.fields",
                format!("\"{f}\" needs a material with strength"),
            ));
        }
    }
    let ballistic = match ballistic_raw {
        None => None,
        Some(b) => {
            let mut parts = Vec::new();
            for (part, name) in &b.parts {
                parts.push((part.clone(), real_mat("projectile.0", name)?));
            }
            let mut plates = Vec::new();
            for (k, (name, front, rear, radius)) in b.plates.iter().enumerate() {
                plates.push(super::ballistic::PlateSpec {
                    material: real_mat(&format!("plate.{k}.material"), name)?,
                    front_m: *front,
                    rear_m: *rear,
                    radius_m: *radius,
                });
            }
            Some(super::ballistic::BallisticSpec {
                bullet: b.bullet,
                velocity_m_s: b.velocity_m_s,
                nose_at_m: b.nose_at_m,
                length_m: b.length_m,
                diameter_m: b.diameter_m,
                parts,
                plates,
            })
        }
    };
    let stop = super::ballistic::stop_spec(&raw.stop, src)?;
    if ballistic.is_some() && diagnostics.impact.is_some() {
        return Err(src.error(
            "diagnostics.impact",
            "the flyer-plate diagnostic and a [[projectile]] both report results.impact; a ballistic deck measures its impact itself",
        ));
    }
    Ok(Deck {
        ballistic,
        stop,
        title: raw.title.unwrap_or_else(|| src.file.clone()),
        file: src.file.clone(),
        grid,
        time,
        hydro,
        materials,
        regions,
        boundaries,
        output,
        diagnostics,
    })
}
