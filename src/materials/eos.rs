//! Equations of state: p(ρ, e) = A(ρ) + B(ρ) e and the sound speed. Twin of the EOS
//! functions in `shaders/materials/eos.wgsl`.

use super::models::{
    IG_GAMMA, MG_GAMMA0, MG_K0, MG_S, PL_C0, PL_C1, PL_C2, PL_C3, PL_C4, PL_C5, PL_C6,
};
use super::{MaterialParams, EOS_IDEAL_GAS, EOS_MIE_GRUNEISEN};
use crate::real::Real;

/// Mie-Grüneisen compression η = 1 − ρ0/ρ with ρ capped per seed 4.2.1; returns
/// (η, capped ρ, s, Γ0, K0 = ρ0c0²).
#[inline(always)]
fn mg_state<R: Real>(m: &MaterialParams, rho: R) -> (R, R, R, R, R) {
    let rho_c = rho.min(R::of(m.rho_max as f64));
    let eta = R::ONE - R::of(m.rho0 as f64) / rho_c;
    (
        eta,
        rho_c,
        R::of(m.k[MG_S] as f64),
        R::of(m.k[MG_GAMMA0] as f64),
        R::of(m.k[MG_K0] as f64),
    )
}

/// The EOS written as p = A(ρ) + B(ρ)·e (method notes §6.2), which every supported EOS is.
/// Returns (A [Pa], B [Pa·kg/J]).
///
/// - Ideal gas: A = 0, B = (γ−1) ρ.
/// - Polynomial: A = C0 + C1μ + C2μ² + C3μ³, B = (C4 + C5μ + C6μ²) ρ0 (C2 = C6 = 0 for μ < 0).
/// - Mie-Grüneisen (seed eq 3.16): A = ξ(η) = ρ0c0²η(1 − Γ0η/2)/(1 − sη)², B = Γ0ρ0,
///   η = 1 − ρ0/ρ, with the linear branch ξ = ρ0c0²η in expansion and ρ capped per seed 4.2.1.
///   In expansion (ρ < ρ0) B = Γ0ρ, constant Γ (LS-DYNA's *EOS_GRUNEISEN with a = Γ0, the
///   Radioss default), instead of the seed's constant Γρ = Γ0ρ0: with that, the thermal
///   pressure of a hot share expanded to a few per cent of its density stayed Γ0ρ0e, and
///   its Grüneisen parameter Γ0ρ0/ρ (34 for a jacket at 6 % density) fed the cell's
///   compression work back into it 17× faster than a gas (docs/method.md, mixed cells).
///   Continuous at ρ0; near ρ0 the two differ by the factor ρ/ρ0.
#[inline(always)]
pub fn eos_ab<R: Real>(m: &MaterialParams, rho: R) -> (R, R) {
    let rho0 = R::of(m.rho0 as f64);
    if m.eos_kind == EOS_IDEAL_GAS {
        let gamma = R::of(m.k[IG_GAMMA] as f64);
        (R::ZERO, (gamma - R::ONE) * rho)
    } else if m.eos_kind == EOS_MIE_GRUNEISEN {
        let (eta, _, s, g0, k0) = mg_state(m, rho);
        let xi = if eta > R::ZERO {
            let den = R::ONE - s * eta;
            k0 * eta * (R::ONE - R::of(0.5) * g0 * eta) / (den * den)
        } else {
            k0 * eta
        };
        let b = if eta > R::ZERO { g0 * rho0 } else { g0 * rho };
        (xi, b)
    } else {
        let c = |i: usize| R::of(m.k[i] as f64);
        let mu = rho / rho0 - R::ONE;
        let (c2, c6) = if mu < R::ZERO {
            (R::ZERO, R::ZERO)
        } else {
            (c(PL_C2), c(PL_C6))
        };
        let a = c(PL_C0) + mu * (c(PL_C1) + mu * (c2 + mu * c(PL_C3)));
        let b = (c(PL_C4) + mu * (c(PL_C5) + mu * c6)) * rho0;
        (a, b)
    }
}

/// Pressure with the tension cutoff p ≥ p_cut (method notes §6.5 "cutoff" mode; ideal gas
/// has p_cut = 0, the 6.4 floor).
#[inline(always)]
pub fn eos_pressure<R: Real>(m: &MaterialParams, rho: R, e: R) -> R {
    let (a, b) = eos_ab(m, rho);
    (a + b * e).max(R::of(m.p_cut as f64))
}

/// Square of the bulk sound speed, c² = (∂p/∂ρ)_e + (p/ρ²)(∂p/∂e)_ρ, floored at c2_min.
/// For Mie-Grüneisen this is seed eq 4.8 plus the energy term: c² = (ρ0/ρ²)(dξ/dη + Γ0 p),
/// dξ/dη = ρ0c0²[1 + (s − Γ0)η]/(1 − sη)³ (method notes §6.1).
#[inline(always)]
pub fn eos_sound_speed2<R: Real>(m: &MaterialParams, rho: R, e: R, p: R) -> R {
    let rho0 = R::of(m.rho0 as f64);
    let c2 = if m.eos_kind == EOS_IDEAL_GAS {
        let gamma = R::of(m.k[IG_GAMMA] as f64);
        gamma * p / rho
    } else if m.eos_kind == EOS_MIE_GRUNEISEN {
        let (eta, rho_c, s, g0, k0) = mg_state(m, rho);
        if eta > R::ZERO {
            let den = R::ONE - s * eta;
            let dxi = k0 * (R::ONE + (s - g0) * eta) / (den * den * den);
            rho0 / (rho_c * rho_c) * (dxi + g0 * p)
        } else {
            // B = Γ0ρ: (∂p/∂ρ)_e = ρ0c0²ρ0/ρ² + Γ0e, (p/ρ²)(∂p/∂e)_ρ = Γ0p/ρ.
            k0 * rho0 / (rho_c * rho_c) + g0 * (e + p / rho_c)
        }
    } else {
        let c = |i: usize| R::of(m.k[i] as f64);
        let mu = rho / rho0 - R::ONE;
        let (c2, c6) = if mu < R::ZERO {
            (R::ZERO, R::ZERO)
        } else {
            (c(PL_C2), c(PL_C6))
        };
        let big_e = rho0 * e;
        let dp_dmu = c(PL_C1)
            + mu * (R::of(2.0) * c2 + R::of(3.0) * mu * c(PL_C3))
            + (c(PL_C5) + R::of(2.0) * c6 * mu) * big_e;
        let b = (c(PL_C4) + mu * (c(PL_C5) + mu * c6)) * rho0;
        dp_dmu / rho0 + p / (rho * rho) * b
    };
    c2.max(R::of(m.c2_min as f64))
}

/// Seed eq 4.7 generalised to any EOS linear in e (method notes §6.2): the new specific
/// internal energy from a trapezoid-rule PdV update that is implicit in the new pressure,
/// e¹ = [e⁰ − Δv(½(A(ρ¹) + p⁰) + q) + Δw] / (1 + ½ B(ρ¹) Δv),   Δv = 1/ρ¹ − 1/ρ⁰.
#[inline(always)]
pub fn eos_energy_update<R: Real>(
    m: &MaterialParams,
    rho1: R,
    e0: R,
    p0: R,
    q: R,
    dv: R,
    dw: R,
) -> R {
    let (a, b) = eos_ab(m, rho1);
    (e0 - dv * (R::of(0.5) * (a + p0) + q) + dw) / (R::ONE + R::of(0.5) * b * dv)
}
