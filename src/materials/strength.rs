//! Strength, temperature and failure laws (twins of the functions in shaders/plasticity.wgsl
//! and shaders/damage.wgsl): yield models, shear modulus, temperature from internal energy,
//! Johnson-Cook failure strain.

pub use super::models::*;
use super::MaterialParams;
use crate::real::Real;

/// `strength_kind` of a fluid (the yield models' codes are in models.rs).
pub const STRENGTH_NONE: u32 = 0;

/// `damage_kind` without failure (the failure models' codes are in models.rs).
pub const DAMAGE_NONE: u32 = 0;

/// Rates below this are clamped before taking a logarithm (Zerilli-Armstrong has no
/// reference rate; JC clamps ε̇* ≥ 1 itself): method notes §7.5.
pub const ZA_RATE_MIN: f64 = 1.0;
/// ε_f floor: a failure strain below this is treated as this (method notes §8.1).
pub const FAILURE_STRAIN_MIN: f64 = 1e-4;
/// Below this equivalent stress the triaxiality is undefined and no damage accrues [Pa].
pub const SIGMA_EQ_TINY: f64 = 1.0;
/// Steinberg-Guinan's model is written for a 300 K reference.
pub const SG_T_REF_K: f64 = 300.0;

/// Temperature from specific internal energy (method notes §7.4, simple closure):
/// T = T_room + e / c_v, with e = 0 at room temperature. Taylor–Quinney χ = 1 implicitly:
/// all the deviatoric work stays in e and heats.
#[inline(always)]
pub fn temperature<R: Real>(m: &MaterialParams, e: R) -> R {
    R::of(m.t_room as f64) + e / R::of(m.cv as f64)
}

/// Homologous temperature T* = clamp((T − T_r)/(T_m − T_r), 0, 1).
#[inline(always)]
pub fn homologous<R: Real>(m: &MaterialParams, t: R) -> R {
    let tr = R::of(m.t_room as f64);
    ((t - tr) / (R::of(m.t_melt as f64) - tr)).clamp_to(R::ZERO, R::ONE)
}

/// Shear modulus [Pa]. Constant G for all models but Steinberg-Guinan (seed eq 3.25):
/// G = G0 [1 + (G'_p/G0) p / η^{1/3} + (G'_T/G0)(T − 300 K)], p ≥ 0, η = ρ/ρ0; 0 at or
/// above melt (T_m from Steinberg's melt curve).
#[inline(always)]
pub fn shear_modulus<R: Real>(m: &MaterialParams, rho: R, p: R, t: R) -> R {
    let g0 = R::of(m.shear_g as f64);
    if m.strength_kind == STRENGTH_STEINBERG_GUINAN {
        let y = |i: usize| R::of(m.y[i] as f64);
        let eta = rho / R::of(m.rho0 as f64);
        let tm = sg_melt(m, eta);
        if t >= tm {
            return R::ZERO;
        }
        let g = g0
            * (R::ONE
                + y(SG_GP) * p.max(R::ZERO) / eta.powf(R::of(1.0 / 3.0))
                + y(SG_GT) * (t - R::of(SG_T_REF_K)));
        return g.max(R::ZERO);
    }
    if t >= R::of(m.t_melt as f64) {
        R::ZERO
    } else {
        g0
    }
}

/// Steinberg-Guinan melt temperature T_m = T_m0 exp(2a(1 − 1/η)) η^{2(Γ0 − a − 1/3)}.
#[inline(always)]
pub fn sg_melt<R: Real>(m: &MaterialParams, eta: R) -> R {
    let y = |i: usize| R::of(m.y[i] as f64);
    let (tm0, g0, a) = (y(SG_T_M0), y(SG_GAMMA0), y(SG_A));
    tm0 * (R::of(2.0) * a * (R::ONE - R::ONE / eta)).exp()
        * eta.powf(R::of(2.0) * (g0 - a - R::of(1.0 / 3.0)))
}

/// Flow stress Y [Pa] at plastic strain ε_p, equivalent strain rate ε̇ [1/s], temperature
/// T [K], density and pressure; 0 at or above melt.
/// - Elastic–plastic: Y = Y0 + H ε_p.
/// - Johnson-Cook (seed eq 3.22): (A + B ε_p^n)(1 + C ln ε̇*)(1 − T*^m), ε̇* = max(ε̇/ε̇0, 1).
/// - Steinberg-Guinan (seed eq 3.25): Y0 [1 + β(ε_p + ε_i)]^n ≤ Y_max, times G/G0.
/// - Zerilli-Armstrong bcc (eq 3.23): C0 + C1 exp(−C3 T + C4 T ln ε̇) + C5 ε_p^n;
///   fcc (eq 3.24): C0 + C2 ε_p^{1/2} exp(−C3 T + C4 T ln ε̇); ε̇ ≥ 1/s.
#[inline(always)]
pub fn yield_stress<R: Real>(m: &MaterialParams, eps_p: R, rate: R, t: R, rho: R, p: R) -> R {
    let y = |i: usize| R::of(m.y[i] as f64);
    let eps = eps_p.max(R::ZERO);
    let yv = match m.strength_kind {
        STRENGTH_ELASTIC_PLASTIC => {
            if t >= R::of(m.t_melt as f64) {
                R::ZERO
            } else {
                y(EPP_Y0) + y(EPP_H) * eps
            }
        }
        STRENGTH_JOHNSON_COOK => {
            let ts = homologous(m, t);
            let rs = (rate / y(JC_EPS_DOT0)).max(R::ONE);
            let hard = if eps > R::ZERO {
                y(JC_A) + y(JC_B) * eps.powf(y(JC_N))
            } else {
                y(JC_A)
            };
            let soft = if ts >= R::ONE {
                R::ZERO
            } else if ts > R::ZERO {
                R::ONE - ts.powf(y(JC_M))
            } else {
                R::ONE
            };
            hard * (R::ONE + y(JC_C) * rs.ln()) * soft
        }
        STRENGTH_STEINBERG_GUINAN => {
            let g = shear_modulus(m, rho, p, t);
            let work = y(SG_Y0) * (R::ONE + y(SG_BETA) * (eps + y(SG_EPS_I))).powf(y(SG_N));
            work.min(y(SG_Y_MAX)) * g / R::of(m.shear_g as f64)
        }
        STRENGTH_ZERILLI_ARMSTRONG_BCC | STRENGTH_ZERILLI_ARMSTRONG_FCC => {
            if t >= R::of(m.t_melt as f64) {
                R::ZERO
            } else {
                let lr = rate.max(R::of(ZA_RATE_MIN)).ln();
                if m.strength_kind == STRENGTH_ZERILLI_ARMSTRONG_BCC {
                    let th = (-y(ZAB_C3) * t + y(ZAB_C4) * t * lr).exp();
                    let ep = if eps > R::ZERO {
                        eps.powf(y(ZAB_N))
                    } else {
                        R::ZERO
                    };
                    y(ZAB_C0) + y(ZAB_C1) * th + y(ZAB_C5) * ep
                } else {
                    let th = (-y(ZAF_C3) * t + y(ZAF_C4) * t * lr).exp();
                    y(ZAF_C0) + y(ZAF_C2) * eps.sqrt() * th
                }
            }
        }
        _ => R::ZERO,
    };
    yv.max(R::ZERO)
}

/// Johnson-Cook failure strain (seed eq 3.32): ε_f = [D1 + D2 exp(D3 σ*)][1 + D4 ln ε̇*][1 + D5 T*]
/// with σ* = −p/σ_eq clamped to ≤ σ*_max, floored at FAILURE_STRAIN_MIN.
#[inline(always)]
pub fn failure_strain<R: Real>(m: &MaterialParams, triaxiality: R, rate: R, t_star: R) -> R {
    let d = |i: usize| R::of(m.d[i] as f64);
    let sig = triaxiality.min(d(JCD_TRIAX_MAX));
    let rs = (rate / d(JCD_EPS_DOT0)).max(R::ONE);
    let ef = (d(JCD_D1) + d(JCD_D2) * (d(JCD_D3) * sig).exp())
        * (R::ONE + d(JCD_D4) * rs.ln())
        * (R::ONE + d(JCD_D5) * t_star);
    ef.max(R::of(FAILURE_STRAIN_MIN))
}
