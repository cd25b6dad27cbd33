//! `[[material]]`: each material merged with its library entry and checked (the EOS, yield
//! and failure models check their own parameters: `materials/models.rs`).

use super::schema::{positive, MAX_MATERIALS};
use super::{DeckError, Source};
pub use crate::materials::raw::{MaterialRaw, ThermalRaw};
use crate::materials::{library, Eos, Material, Solid};

/// "No cutoff": a tension far beyond any solid's strength that stays finite in f32.
pub const NO_TENSION_CUTOFF_PA: f64 = -1.0e30;

/// A library entry (as a deck material) through the deck's material checks, for
/// `ballista materials --import`: what a deck naming it would be told.
pub fn validate_library_material(m: &MaterialRaw) -> Result<Material, String> {
    let src = Source::new("library entry", String::new());
    material_from_raw(&src, &m.name, m).map_err(|e| {
        let key = e
            .key
            .strip_prefix(&format!("{}.", m.name))
            .unwrap_or(&e.key);
        format!("{key}: {}", e.message)
    })
}

fn material_from_raw(src: &Source, key: &str, m: &MaterialRaw) -> Result<Material, DeckError> {
    let rho0 = m.rho0.ok_or_else(|| {
        src.error(
            &format!("{key}.rho0"),
            "expected rho0 [kg/m³] (or a library entry)",
        )
    })?;
    let rho0 = positive(src, &format!("{key}.rho0"), rho0)?;
    let eos_key = format!("{key}.eos");
    let eos = m.eos.clone().ok_or_else(|| {
        src.error(
            &eos_key,
            "expected an [material.eos] table (or a library entry)",
        )
    })?;
    // Each parameter's check is in its one definition (materials/models.rs).
    eos.check()
        .map_err(|(k, msg)| src.error(&format!("{eos_key}.{k}"), msg))?;
    let p_cut_pa = match (&eos, m.p_cut) {
        (Eos::IdealGas { .. }, Some(p)) if p != 0.0 => {
            return Err(src.error(
                &format!("{key}.p_cut"),
                "an ideal gas carries no tension (p_cut must be 0)",
            ))
        }
        (Eos::IdealGas { .. }, _) => 0.0,
        (_, Some(p)) if p.is_finite() && p <= 0.0 => p,
        (_, Some(p)) => {
            return Err(src.error(
                &format!("{key}.p_cut"),
                format!("expected p_cut ≤ 0 [Pa], got {p}"),
            ))
        }
        // No cutoff given: tension is unlimited (as LS-DYNA's default PC = 0 → no cutoff for EOS).
        (_, None) => NO_TENSION_CUTOFF_PA,
    };
    let solid = solid_from_raw(src, key, m)?;
    Ok(Material {
        name: m.name.clone(),
        rho0_kg_m3: rho0,
        eos,
        solid,
        p_cut_pa,
        source: m
            .source
            .clone()
            .unwrap_or_else(|| "given in the deck".into()),
    })
}

fn solid_from_raw(src: &Source, key: &str, m: &MaterialRaw) -> Result<Option<Solid>, DeckError> {
    let Some(st) = &m.strength else {
        if m.damage.is_some() {
            return Err(src.error(&format!("{key}.damage"), "damage needs a `strength` model"));
        }
        return Ok(None);
    };
    let g = m.shear_modulus.ok_or_else(|| {
        src.error(
            &format!("{key}.shear_modulus"),
            "a material with strength needs shear_modulus [Pa]",
        )
    })?;
    let g = positive(src, &format!("{key}.shear_modulus"), g)?;
    let th = m.thermal.as_ref().ok_or_else(|| {
        src.error(
            &format!("{key}.thermal"),
            "a material with strength needs thermal = { cv = …, t_room = …, t_melt = … }",
        )
    })?;
    let cv = positive(src, &format!("{key}.thermal.cv"), th.cv)?;
    let t_room = positive(src, &format!("{key}.thermal.t_room"), th.t_room)?;
    let sk = format!("{key}.strength");
    // Each parameter's check is in its one definition (materials/models.rs).
    let strength = st.clone();
    strength
        .check()
        .map_err(|(k, msg)| src.error(&format!("{sk}.{k}"), msg))?;
    let t_melt = match th.t_melt {
        Some(t) if t.is_finite() && t > t_room => t,
        Some(t) => {
            return Err(src.error(
                &format!("{key}.thermal.t_melt"),
                format!("expected t_melt > t_room, got {t}"),
            ))
        }
        None if !strength.needs_t_melt() => f32::MAX as f64,
        None => {
            return Err(src.error(
                &format!("{key}.thermal.t_melt"),
                "this yield model needs t_melt [K]",
            ))
        }
    };
    let damage = match &m.damage {
        None => None,
        Some(d) => {
            // Each parameter's check is in its one definition (materials/models.rs).
            d.check()
                .map_err(|(k, msg)| src.error(&format!("{key}.damage.{k}"), msg))?;
            Some(d.clone())
        }
    };
    Ok(Some(Solid {
        shear_modulus_pa: g,
        strength,
        cv,
        t_room,
        t_melt,
        damage,
    }))
}

/// Check every `[[material]]` (merged with its library entry).
pub(super) fn check(
    raws: &[MaterialRaw],
    libraries: &[library::LibraryFile],
    src: &Source,
) -> Result<Vec<Material>, DeckError> {
    if raws.is_empty() {
        return Err(src.error("material", "expected at least one [[material]]"));
    }
    if raws.len() > MAX_MATERIALS {
        let names: Vec<&str> = raws.iter().map(|m| m.name.as_str()).collect();
        return Err(src.error(
            "material",
            format!("expected at most {MAX_MATERIALS} materials, got {} ({names:?}, with the projectile's parts and the plates' materials)", names.len()),
        ));
    }
    let mut materials = Vec::new();
    for (i, m) in raws.iter().enumerate() {
        let key = format!("material.{i}");
        if m.name == "void" {
            return Err(src.error(
                &format!("{key}.name"),
                "\"void\" is reserved for empty space",
            ));
        }
        if materials.iter().any(|x: &Material| x.name == m.name) {
            return Err(src.error(
                &format!("{key}.name"),
                format!("material \"{}\" is defined twice", m.name),
            ));
        }
        let base = match &m.library {
            Some(lib) => Some(
                library::lookup(lib, libraries)
                    .map_err(|e| src.error(&format!("{key}.library"), e))?,
            ),
            None => None,
        };
        let merged = library::merge(base, m.clone());
        let mat = material_from_raw(src, &key, &merged)?;
        materials.push(mat);
    }
    Ok(materials)
}

/// The index of material `name` (None for "void"), or an error naming the known ones.
pub(super) fn find_material(
    materials: &[Material],
    src: &Source,
    key: &str,
    name: &str,
) -> Result<Option<usize>, DeckError> {
    if name == "void" {
        return Ok(None);
    }
    materials
        .iter()
        .position(|m| m.name == name)
        .map(Some)
        .ok_or_else(|| {
            let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            src.error(
                key,
                format!("unknown material \"{name}\"; expected \"void\" or one of {names:?}"),
            )
        })
}

/// As `find_material`, but void is refused.
pub(super) fn real_material(
    materials: &[Material],
    src: &Source,
    key: &str,
    name: &str,
) -> Result<usize, DeckError> {
    find_material(materials, src, key, name)?
        .ok_or_else(|| src.error(key, "expected a material, not void"))
}
