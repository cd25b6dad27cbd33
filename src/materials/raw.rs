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
    pub damage: Option<DamageRaw>,
}

fn one() -> f64 {
    1.0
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

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct DamageRaw {
    /// Only "johnson_cook".
    pub kind: String,
    pub d1: f64,
    pub d2: f64,
    pub d3: f64,
    #[serde(default)]
    pub d4: f64,
    #[serde(default)]
    pub d5: f64,
    #[serde(default = "one")]
    pub eps_dot0: f64,
    /// "softening" (operator split, default) or "discrete".
    #[serde(default = "default_damage_mode")]
    pub mode: String,
    #[serde(default = "default_triax_max")]
    pub triaxiality_max: f64,
}
fn default_damage_mode() -> String {
    "softening".into()
}
/// Johnson & Cook (1985) fitted their failure data up to σ* ≈ 1.5 (method notes §8.1).
fn default_triax_max() -> f64 {
    1.5
}
