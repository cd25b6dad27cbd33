//! `eos` pass (shaders/eos.wgsl): material pressures p_m = p(ρ_m, e_m) and the cell sound
//! speed c = max_m c_m, on every cell including ghosts. (The cell pressure Σ f_m p_m at tⁿ
//! is not stored: the forces use the half-step one, outputs evaluate it from the state.)

use super::par_rows;
use super::tiles::Tiles;
use super::view::Eos;
use crate::layout::S_DMG;
use crate::layout::{Layout, Params};
use crate::materials::eos::{eos_pressure, eos_sound_speed2};
use crate::materials::strength::{shear_modulus, temperature, STRENGTH_NONE};
use crate::materials::MaterialParams;
use crate::real::Real;

pub fn eos<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, mats: &[MaterialParams], v: Eos<R>) {
    let (vf, rho, e, sv) = (v.vf, v.rho, v.e, v.sv);
    let (pm, cs) = (v.pm.writer(), v.cs.writer());
    let vf_min = R::of(prm.vf_min as f64);
    par_rows(0, l.h - 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in 0..l.w - 1 {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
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
            cs.set(c, c2_max.sqrt());
        }
    });
}
