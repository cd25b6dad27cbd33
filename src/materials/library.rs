//! The cited material library `decks/materials.toml` (compiled in, so every deck finds it).

use std::path::Path;

use crate::deck::MaterialRaw;
use serde::Deserialize;

/// The library text, as shipped.
pub const LIBRARY_TOML: &str = include_str!("../../decks/materials.toml");

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct LibraryEntry {
    pub description: String,
    pub rho0: f64,
    pub eos: crate::deck::EosRaw,
    pub p_cut: Option<f64>,
    pub shear_modulus: Option<f64>,
    pub strength: Option<crate::deck::StrengthRaw>,
    pub thermal: Option<crate::deck::ThermalRaw>,
    pub damage: Option<crate::deck::DamageRaw>,
    pub source: String,
    /// True where a number is provisional (literature value not re-read, or a stand-in).
    #[serde(default)]
    pub provisional: bool,
}

/// All entries, in file order.
pub fn entries() -> Result<Vec<(String, LibraryEntry)>, String> {
    let table: toml::Table =
        toml::from_str(LIBRARY_TOML).map_err(|e| format!("decks/materials.toml: {e}"))?;
    let mut out = Vec::new();
    for (name, v) in table {
        let entry: LibraryEntry = v
            .try_into()
            .map_err(|e| format!("decks/materials.toml: entry \"{name}\": {e}"))?;
        out.push((name, entry));
    }
    Ok(out)
}

/// A library entry as a deck material (the deck's own keys are merged over it).
pub fn lookup(name: &str, _deck_dir: Option<&Path>) -> Result<MaterialRaw, String> {
    let all = entries()?;
    let names: Vec<&str> = all.iter().map(|(n, _)| n.as_str()).collect();
    let (_, e) = all.iter().find(|(n, _)| n == name).ok_or_else(|| {
        format!("no material \"{name}\" in decks/materials.toml; expected one of {names:?}")
    })?;
    Ok(MaterialRaw {
        name: name.to_string(),
        library: None,
        rho0: Some(e.rho0),
        eos: Some(e.eos.clone()),
        p_cut: e.p_cut,
        shear_modulus: e.shear_modulus,
        strength: e.strength.clone(),
        thermal: e.thermal.clone(),
        damage: e.damage.clone(),
        source: Some(format!(
            "{}{}",
            e.source,
            if e.provisional { " [provisional]" } else { "" }
        )),
    })
}

/// Deck keys override the library's.
pub fn merge(base: Option<MaterialRaw>, over: MaterialRaw) -> MaterialRaw {
    match base {
        None => over,
        Some(b) => MaterialRaw {
            name: over.name,
            library: None,
            rho0: over.rho0.or(b.rho0),
            eos: over.eos.or(b.eos),
            p_cut: over.p_cut.or(b.p_cut),
            source: over.source.or(b.source),
            shear_modulus: over.shear_modulus.or(b.shear_modulus),
            strength: over.strength.or(b.strength),
            thermal: over.thermal.or(b.thermal),
            damage: over.damage.or(b.damage),
        },
    }
}
