//! Material laws as pure functions of their parameters, shared in meaning with
//! `shaders/materials/` (same names, same arithmetic, same order).

pub mod eos;
pub mod library;
pub mod lsdyna;
pub mod models;
pub mod raw;
pub mod strength;

/// Most materials per cell (the per-material arrays are sized by the scene's count).
pub const MAX_MATERIALS: usize = 8;

pub use models::Strength;
pub use models::{Eos, EOS_IDEAL_GAS, EOS_MIE_GRUNEISEN, EOS_POLYNOMIAL};

const _: () = assert!(
    models::N_Y == 12 && models::N_K == 8 && models::N_D == 8,
    "MaterialParams.y, .k and .d are array<f32, 12>, array<f32, 8> and array<f32, 8> in WGSL"
);

pub use models::Damage;

/// Shear response and thermal constants of a solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    pub shear_modulus_pa: f64,
    pub strength: Strength,
    /// Specific heat c_v [J/(kg K)], room and melt temperature [K].
    pub cv: f64,
    pub t_room: f64,
    pub t_melt: f64,
    pub damage: Option<Damage>,
}

/// One material as the solver sees it.
#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    /// Reference density ρ0 [kg/m³].
    pub rho0_kg_m3: f64,
    pub eos: Eos,
    /// Strength (None: a fluid).
    pub solid: Option<Solid>,
    /// Tension cutoff p_min [Pa] (≤ 0); pressures below are clamped to it.
    pub p_cut_pa: f64,
    /// Where the numbers come from (printed by `ballista materials`).
    pub source: String,
}

/// Floor on c² as a fraction of the reference c0² (method notes §6.1: clamp c² ≥ (0.1 c0)²
/// in strong tension so the CFL never sees c = 0 inside a solid).
pub const SOUND_SPEED_FLOOR_FRACTION: f64 = 0.1;

crate::wgsl_struct! {
    /// Flat parameter block, identical on host and GPU (`struct MaterialParams`, generated).
    pub struct MaterialParams {
        pub eos_kind: u32 = "u32",
        pub strength_kind: u32 = "u32",
        pub damage_kind: u32 = "u32",
        pub _pad0: u32 = "u32",
        pub rho0: f32 = "f32",
        pub p_cut: f32 = "f32",
        /// c_min² [m²/s²]
        pub c2_min: f32 = "f32",
        /// MG density cap (B/(B−1) − ½) ρ0 (seed 4.2.1); f32::MAX when no cap applies.
        pub rho_max: f32 = "f32",
        /// EOS parameters, in the slots `models.rs` names per model (MG: K0 = ρ0 c0² derived).
        pub k: [f32; models::N_K] = "array<f32, 8>",
        /// Shear modulus G0 [Pa], c_v [J/(kg K)], room and melt temperature [K].
        pub shear_g: f32 = "f32",
        pub cv: f32 = "f32",
        pub t_room: f32 = "f32",
        pub t_melt: f32 = "f32",
        /// Yield model parameters, in the slots `models.rs` names per model.
        pub y: [f32; models::N_Y] = "array<f32, 12>",
        /// Failure parameters, in the slots `models.rs` names.
        pub d: [f32; models::N_D] = "array<f32, 8>",
    }
}

impl Material {
    /// Reference bulk sound speed c0 [m/s] at ρ0, e = 0 (used for the c² floor).
    pub fn reference_sound_speed(&self) -> f64 {
        match &self.eos {
            Eos::IdealGas { .. } => 0.0,
            Eos::Polynomial { c1, .. } => (c1 / self.rho0_kg_m3).max(0.0).sqrt(),
            Eos::MieGruneisen { c0, .. } => *c0,
        }
    }

    /// Seed section 4.2.1: the MG density is capped at (B/(B−1) − ½) ρ0 so that the
    /// Hugoniot denominator (1 − Bη)² never reaches 0. The cap sits below η = 1/B for any B > 1
    /// ((3−B)/(B+1) < 1/B ⇔ (B−1)² > 0); for B ≤ 1 there is no singularity and no cap.
    pub fn density_cap(&self) -> Option<f64> {
        match &self.eos {
            Eos::MieGruneisen { s, .. } if *s > 1.0 => {
                Some((s / (s - 1.0) - 0.5) * self.rho0_kg_m3)
            }
            _ => None,
        }
    }

    pub fn params(&self) -> MaterialParams {
        let c0 = self.reference_sound_speed();
        let mut k = self.eos.pack();
        if let Eos::MieGruneisen { c0, .. } = &self.eos {
            k[models::MG_K0] = (self.rho0_kg_m3 * c0 * c0) as f32;
        }
        let eos_kind = self.eos.code();
        let mut y = [0f32; models::N_Y];
        let mut d = [0f32; models::N_D];
        let (mut strength_kind, mut damage_kind) = (strength::STRENGTH_NONE, strength::DAMAGE_NONE);
        let (mut shear_g, mut cv, mut t_room, mut t_melt) = (0.0, 1.0, 294.0, f32::MAX);
        if let Some(sd) = &self.solid {
            shear_g = sd.shear_modulus_pa as f32;
            cv = sd.cv as f32;
            t_room = sd.t_room as f32;
            t_melt = sd.t_melt as f32;
            y = sd.strength.pack();
            strength_kind = sd.strength.code();
            if let Some(dm) = &sd.damage {
                d = dm.pack();
                damage_kind = dm.kind_code();
            }
        }
        MaterialParams {
            eos_kind,
            strength_kind,
            damage_kind,
            shear_g,
            cv,
            t_room,
            t_melt,
            y,
            d,
            rho0: self.rho0_kg_m3 as f32,
            // A gas carries no tension whatever the caller asked (method notes §6.4 floor).
            p_cut: if eos_kind == EOS_IDEAL_GAS {
                0.0
            } else {
                self.p_cut_pa as f32
            },
            c2_min: ((SOUND_SPEED_FLOOR_FRACTION * c0).powi(2)) as f32,
            rho_max: self.density_cap().map(|r| r as f32).unwrap_or(f32::MAX),
            k,
            ..Default::default()
        }
    }
}
