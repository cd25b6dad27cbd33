//! Material laws as pure functions of their parameters, shared in meaning with
//! `shaders/common.wgsl` (same names, same arithmetic, same order).

pub mod eos;
pub mod library;

use bytemuck::{Pod, Zeroable};

/// EOS kinds, the `eos_kind` code used by both backends.
pub const EOS_IDEAL_GAS: u32 = 0;
pub const EOS_POLYNOMIAL: u32 = 1;
pub const EOS_MIE_GRUNEISEN: u32 = 2;

/// Equation of state, in deck terms.
#[derive(Clone, Debug, PartialEq)]
pub enum Eos {
    /// p = (γ−1) ρ e.
    IdealGas { gamma: f64 },
    /// LS-DYNA *EOS_LINEAR_POLYNOMIAL: p = C0 + C1 μ + C2 μ² + C3 μ³ + (C4 + C5 μ + C6 μ²) ρ0 e,
    /// μ = ρ/ρ0 − 1, with C2 = C6 = 0 in expansion.
    Polynomial { c: [f64; 7] },
    /// Mie-Grüneisen on a linear Us = c0 + s up Hugoniot (seed eq 3.16).
    MieGruneisen { c0: f64, s: f64, gamma0: f64 },
}

/// One material as the solver sees it.
#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    /// Reference density ρ0 [kg/m³].
    pub rho0_kg_m3: f64,
    pub eos: Eos,
    /// Tension cutoff p_min [Pa] (≤ 0); pressures below are clamped to it.
    pub p_cut_pa: f64,
    /// Where the numbers come from (printed by `ballista materials`).
    pub source: String,
}

/// Floor on c² as a fraction of the reference c0² (algorithms.md 6.1: clamp c² ≥ (0.1 c0)²
/// in strong tension so the CFL never sees c = 0 inside a solid).
pub const SOUND_SPEED_FLOOR_FRACTION: f64 = 0.1;

/// Flat parameter block, identical on host and GPU (`struct MaterialParams` in common.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct MaterialParams {
    pub eos_kind: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    pub rho0: f32,
    pub p_cut: f32,
    /// c_min² [m²/s²]
    pub c2_min: f32,
    /// MG density cap (B/(B−1) − ½) ρ0 (seed 4.2.1); f32::MAX when no cap applies.
    pub rho_max: f32,
    /// Ideal gas: [γ]. Polynomial: C0..C6. MG: [c0, s, Γ0, K0 = ρ0 c0²].
    pub k: [f32; 8],
}

impl Material {
    /// Reference bulk sound speed c0 [m/s] at ρ0, e = 0 (used for the c² floor).
    pub fn reference_sound_speed(&self) -> f64 {
        match &self.eos {
            Eos::IdealGas { .. } => 0.0,
            Eos::Polynomial { c } => (c[1] / self.rho0_kg_m3).max(0.0).sqrt(),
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
        let mut k = [0f32; 8];
        let eos_kind = match &self.eos {
            Eos::IdealGas { gamma } => {
                k[0] = *gamma as f32;
                EOS_IDEAL_GAS
            }
            Eos::Polynomial { c } => {
                for (i, v) in c.iter().enumerate() {
                    k[i] = *v as f32;
                }
                EOS_POLYNOMIAL
            }
            Eos::MieGruneisen { c0, s, gamma0 } => {
                k[0] = *c0 as f32;
                k[1] = *s as f32;
                k[2] = *gamma0 as f32;
                k[3] = (self.rho0_kg_m3 * c0 * c0) as f32;
                EOS_MIE_GRUNEISEN
            }
        };
        MaterialParams {
            eos_kind,
            rho0: self.rho0_kg_m3 as f32,
            // A gas carries no tension whatever the caller asked (algorithms.md 6.4 floor).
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
