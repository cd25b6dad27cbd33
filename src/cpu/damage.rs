//! `damage` pass (shaders/damage.wgsl): Johnson-Cook damage (seed eqs 3.32–3.33,
//! method notes §8.1): ΔD = Δε_p / ε_f(σ*, ε̇_p, T*), σ* = −p/σ_eq from the post-return
//! stress, ε̇_p = Δε_p/dt; D ≤ 1. At D = 1 the material has failed: no deviatoric stress
//! from then on, and no tension (the EOS, cpu/eos.rs, clamps p ≥ 0).

use super::par_rows;
use super::tiles::Tiles;
use super::view::Damage;
use crate::layout::{Layout, Params, GHOST, S_DMG, S_XX, S_XY, S_YY};
use crate::materials::strength::{
    failure_strain, homologous, temperature, DAMAGE_NONE, SIGMA_EQ_TINY,
};
use crate::materials::MaterialParams;
use crate::real::Real;

/// New damage of one material point.
#[inline(always)]
pub fn damage_increment<R: Real>(
    mat: &MaterialParams,
    s: [R; 3],
    dmg: R,
    dep: R,
    dt: R,
    p: R,
    e: R,
) -> R {
    let szz = -(s[0] + s[1]);
    let seq =
        (R::of(1.5) * (s[0] * s[0] + s[1] * s[1] + szz * szz + R::of(2.0) * s[2] * s[2])).sqrt();
    if dep <= R::ZERO || seq <= R::of(SIGMA_EQ_TINY) || dmg >= R::ONE {
        return dmg;
    }
    let ts = homologous(mat, temperature(mat, e));
    let ef = failure_strain(mat, -p / seq, dep / dt, ts);
    (dmg + dep / ef).min(R::ONE)
}

pub fn damage<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    dt: R,
    v: Damage<R>,
) {
    let sv = v.sv.writer();
    let ff = &v;
    let vf_min = R::of(prm.vf_min as f64);
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            for (m, mat) in mats.iter().enumerate() {
                let k = m * l.n + c;
                if mat.damage_kind == DAMAGE_NONE || ff.vf[k] <= vf_min {
                    continue;
                }
                let ix = l.sidx_all(m, c);
                let (ixx, iyy, ixy, idm) = (ix[S_XX], ix[S_YY], ix[S_XY], ix[S_DMG]);
                let s = [sv.get(ixx), sv.get(iyy), sv.get(ixy)];
                let d = damage_increment(mat, s, sv.get(idm), ff.dep[k], dt, ff.pm[k], ff.e[k]);
                sv.set(idm, d);
                if d >= R::ONE {
                    sv.set(ixx, R::ZERO);
                    sv.set(iyy, R::ZERO);
                    sv.set(ixy, R::ZERO);
                }
            }
        }
    });
}
