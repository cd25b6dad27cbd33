//! The equation-of-state part of the `eos_q_dt` pass (src/cpu/dt.rs; shaders/eos.wgsl):
//! material pressures p_m = p(ρ_m, e_m) and the cell sound speed c = max_m c_m, on every
//! cell including ghosts. (The cell pressure Σ f_m p_m at tⁿ is not stored: the forces use
//! the half-step one, outputs evaluate it from the state.)

use super::{Buf, Out};
use crate::layout::S_DMG;
use crate::layout::{Layout, Params};
use crate::materials::eos::{eos_pressure, eos_sound_speed2};
use crate::materials::strength::{shear_modulus, temperature, STRENGTH_NONE};
use crate::materials::MaterialParams;
use crate::real::Real;

/// Cell c: store each material's pressure in `pm` and return the cell's sound speed.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn eos_cell<R: Real>(
    l: &Layout,
    prm: &Params,
    mats: &[MaterialParams],
    (vf, rho, e, sv): (&Buf<R>, &Buf<R>, &Buf<R>, &Buf<R>),
    pm: Out<R>,
    c: usize,
) -> R {
    let vf_min = R::of(prm.vf_min as f64);
    let mut c2_max = R::ZERO;
    for (m, mat) in mats.iter().enumerate() {
        let k = m * l.n + c;
        let mut pk = R::ZERO;
        if vf[k] > vf_min {
            pk = eos_pressure(mat, rho[k], e[k]);
            let mut c2 = eos_sound_speed2(mat, rho[k], e[k], pk);
            if l.strength && mat.strength_kind != STRENGTH_NONE {
                // Failed material carries no tension; an intact solid adds its shear
                // stiffness to the CFL speed: c_L² = c² + 4G/(3ρ) (method notes §5).
                if sv[l.sidx(S_DMG, m, c)] >= R::ONE {
                    pk = pk.max(R::ZERO);
                } else {
                    let t = temperature(mat, e[k]);
                    let g = shear_modulus(mat, rho[k], pk, t);
                    c2 += R::of(4.0 / 3.0) * g / rho[k];
                }
            }
            c2_max = c2_max.max(c2);
        }
        pm.set(k, pk);
    }
    c2_max.sqrt()
}
