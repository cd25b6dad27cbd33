//! The raw form of a material as a deck or a library file writes it (serde, unknown keys are
//! errors): one definition that `deck` (which checks it into a `Material`) and the library
//! and LS-DYNA import read. Keys and defaults are documented in `docs/decks.md`.

use serde::Deserialize;

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct MaterialRaw {
    pub name: String,
    /// Take the material from `decks/materials.toml` under this name; keys given here override.
    pub library: Option<String>,
    pub rho0: Option<f64>,
    /// Equation of state (`models::Eos`, checked by the deck).
    pub eos: Option<super::models::Eos>,
    pub p_cut: Option<f64>,
    pub source: Option<String>,
    /// Shear modulus G [Pa]; needed with `strength`.
    pub shear_modulus: Option<f64>,
    /// Yield model (`models::Strength`: one definition per parameter, checked by the deck).
    pub strength: Option<super::models::Strength>,
    pub thermal: Option<ThermalRaw>,
    /// Failure model (`models::Damage`, checked by the deck).
    pub damage: Option<super::models::Damage>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ThermalRaw {
    /// Specific heat [J/(kg K)].
    pub cv: f64,
    #[serde(default = "default_t_room")]
    pub t_room: f64,
    /// Melt temperature [K] (JC, EPP, ZA; SG uses its own melt curve).
    pub t_melt: Option<f64>,
}
fn default_t_room() -> f64 {
    294.0
}
