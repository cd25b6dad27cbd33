//! `plasticity` pass (shaders/plasticity.wgsl): deviatoric stress update per material.
//! Elastic predictor with the Jaumann rate, s* = sⁿ + dt [2G D' + W s − s W], then von
//! Mises radial return (seed eqs 3.17–3.21) to the current yield (1 − D) σ_y (seed eq 4.19;
//! D from the previous step, the operator split of seed 4.4.1), Δε_p = (σ_eq* − Y)/(3G)
//! (method notes §7.2–7.3). Y is evaluated explicitly from ε_pⁿ, Tⁿ⁺ and the total
//! equivalent strain rate sqrt(2/3 D':D') of this step (no start-up problem at ε̇_p = 0).
//! Kinematics from ū = (uⁿ + uⁿ⁺¹)/2, the same ū as the PdV work. Runs before
//! `pdv_correct`, on the state at tⁿ: it first adds the deviatoric work dt s^{n+1/2}:D(ū)
//! to e (the half-step stress the forces used, so the step conserves total energy; a cell
//! holding void shares the cell's work by mass, as pdv_correct does), then updates s.

use super::tiles::Tiles;
use super::view::{Plasticity, StressPredict};
use super::{no_material_above, par_rows, Buf};
use crate::deck::MAX_MATERIALS;
use crate::layout::{Layout, Params, GHOST, S_DMG, S_EPS, S_XX, S_XY, S_YY};
use crate::materials::strength::{
    shear_modulus, temperature, yield_stress, DAMAGE_JC_SOFTENING, STRENGTH_NONE,
};
use crate::materials::MaterialParams;
use crate::model::kinematics::{corners_mid, deviatoric_power, velocity_gradient};
use crate::real::Real;

/// Deviatoric rate of deformation and spin: [D'_xx, D'_yy, D'_zz, D_xy, ω, ε̇_eq].
#[inline(always)]
pub fn deformation<R: Real>(g: &[R; 5]) -> [R; 6] {
    let half = R::of(0.5);
    let (dxx, dyy, dzz) = (g[0], g[3], g[4]);
    let dxy = half * (g[1] + g[2]);
    let third = (dxx + dyy + dzz) / R::of(3.0);
    let (pxx, pyy, pzz) = (dxx - third, dyy - third, dzz - third);
    let omega = half * (g[1] - g[2]);
    let rate =
        (R::of(2.0 / 3.0) * (pxx * pxx + pyy * pyy + pzz * pzz + R::of(2.0) * dxy * dxy)).sqrt();
    [pxx, pyy, pzz, dxy, omega, rate]
}

/// One material point: returns (s_xx, s_yy, s_xy, Δε_p).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn radial_return<R: Real>(
    mat: &MaterialParams,
    s: [R; 3],
    eps: R,
    dmg: R,
    d: &[R; 6],
    dt: R,
    rho: R,
    e: R,
    p: R,
) -> [R; 4] {
    let t = temperature(mat, e);
    let g = shear_modulus(mat, rho, p, t);
    if dmg >= R::ONE || g <= R::ZERO {
        // Failed or molten: no deviatoric stress (method notes §7.5, 8.3).
        return [R::ZERO; 4];
    }
    let two = R::of(2.0);
    let (sxx, syy, sxy) = (s[0], s[1], s[2]);
    let txx = sxx + dt * (two * g * d[0] + two * d[4] * sxy);
    let tyy = syy + dt * (two * g * d[1] - two * d[4] * sxy);
    let txy = sxy + dt * (two * g * d[3] + d[4] * (syy - sxx));
    let tzz = -(txx + tyy);
    let seq = (R::of(1.5) * (txx * txx + tyy * tyy + tzz * tzz + two * txy * txy)).sqrt();
    let mut y = yield_stress(mat, eps, d[5], t, rho, p);
    if mat.damage_kind == DAMAGE_JC_SOFTENING {
        y = (R::ONE - dmg) * y;
    }
    if seq > y {
        let scale = if seq > R::ZERO { y / seq } else { R::ZERO };
        [
            txx * scale,
            tyy * scale,
            txy * scale,
            (seq - y) / (R::of(3.0) * g),
        ]
    } else {
        [txx, tyy, txy, R::ZERO]
    }
}

/// Half-step deviatoric stress s^{n+1/2} of material m in cell c: the same update over dt/2
/// driven by uⁿ (returned to the yield surface). The corner forces use it, as they use
/// p^{n+1/2}: with sⁿ in the forces and ū in the update the elastic step has the
/// amplification sqrt(1 + (ω dt)²/2) > 1 and elastic waves grow without bound (measured: an
/// elastic bar gained 15× its kinetic energy in 30 µs); the half step makes it neutral.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn half_step_stress<R: Real>(
    l: &Layout,
    prm: &Params,
    mat: &MaterialParams,
    (vf, rho, e, pm, sv): State<'_, R>,
    dt: R,
    m: usize,
    c: usize,
    d_n: &[R; 6],
) -> [R; 3] {
    let k = m * l.n + c;
    if mat.strength_kind == STRENGTH_NONE || vf[k] <= R::of(prm.vf_min as f64) {
        return [R::ZERO; 3];
    }
    let ix = l.sidx_all(m, c);
    let s = [sv[ix[S_XX]], sv[ix[S_YY]], sv[ix[S_XY]]];
    let r = radial_return(
        mat,
        s,
        sv[ix[S_EPS]],
        sv[ix[S_DMG]],
        d_n,
        R::of(0.5) * dt,
        rho[k],
        e[k],
        pm[k],
    );
    [r[0], r[1], r[2]]
}

/// The tⁿ state half_step_stress reads: fractions, densities, energies, pressures and the
/// strength state (read through `Buf`, whose entries another thread may be writing).
pub type State<'a, R> = (&'a Buf<R>, &'a Buf<R>, &'a Buf<R>, &'a Buf<R>, &'a Buf<R>);

/// Deformation of cell c from the corner velocities of copy k alone (uⁿ: k = 0).
#[inline(always)]
fn deformation_at<R: Real>(l: &Layout, ux: &Buf<R>, uy: &Buf<R>, c: usize, i: usize) -> [R; 6] {
    let n = [c, c + 1, c + l.w, c + l.w + 1];
    let cx = [ux[n[0]], ux[n[1]], ux[n[2]], ux[n[3]]];
    let cy = [uy[n[0]], uy[n[1]], uy[n[2]], uy[n[3]]];
    deformation(&velocity_gradient(l, &cx, &cy, i))
}

/// `stress_predict` pass: the cell's half-step deviatoric stress Σ f_m s_m^{n+1/2} for the
/// corner forces, on every cell; a ghost takes its mirror cell's value (s_xy odd under a
/// single mirror).
pub fn stress_predict<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    dt: R,
    fv: StressPredict<R>,
) {
    let ff = &fv;
    let state = (ff.vf, ff.rho, ff.e, ff.pm, ff.sv);
    let sh = ff.sh.writer();
    let vf_min = R::of(prm.vf_min as f64);
    par_rows(0, l.h - 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i0 in 0..l.w - 1 {
            if !tiles.live(i0, j) {
                continue;
            }
            let dst = l.idx(i0, j);
            let (i, sj, flip) = crate::model::boundary::compute_source(l, prm, i0, j);
            let c = l.idx(i, sj);
            let mut acc = [R::ZERO; 3];
            // A cell with no material above vf_min has zero half-step stresses
            // (`half_step_stress`): acc stays zero, without the kinematics.
            let empty = no_material_above(l, ff.vf, c, vf_min);
            let d = if empty {
                [R::ZERO; 6]
            } else {
                deformation_at(l, ff.ux, ff.uy, c, i)
            };
            for (m, mat) in mats.iter().enumerate().filter(|_| !empty) {
                let h = half_step_stress(l, prm, mat, state, dt, m, c, &d);
                let v = ff.vf[m * l.n + c];
                for q in 0..3 {
                    acc[q] += v * h[q];
                }
            }
            sh.set(dst, acc[0]);
            sh.set(l.n + dst, acc[1]);
            sh.set(2 * l.n + dst, if flip { -acc[2] } else { acc[2] });
        }
    });
}

pub fn plasticity<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    dt: R,
    fv: Plasticity<R>,
) {
    let ff = &fv;
    let state = (ff.vf, ff.rho, &*ff.e, ff.pm, &*ff.sv);
    let (sv, dep) = (ff.sv.writer(), ff.dep.writer());
    let e_o = ff.e.writer();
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
            if no_material_above(l, ff.vf, c, vf_min) {
                // No material above vf_min (void, or its round-off): no work is added and
                // every strength state returns zeros below, so store those without the
                // kinematics (the kernel computes them; the stored values are the same).
                for (m, mat) in mats.iter().enumerate() {
                    if mat.strength_kind != STRENGTH_NONE {
                        let ix = l.sidx_all(m, c);
                        for q in [S_XX, S_YY, S_XY] {
                            sv.set(ix[q], R::ZERO);
                        }
                        sv.set(ix[S_EPS], sv.get(ix[S_EPS]) + R::ZERO);
                        dep.set(m * l.n + c, R::ZERO);
                    }
                }
                continue;
            }
            let cx = corners_mid(l, ff.ux, ff.ux1, c);
            let cy = corners_mid(l, ff.uy, ff.uy1, c);
            let grad = velocity_gradient(l, &cx, &cy, i);
            let d = deformation(&grad);
            // Deviatoric work with the s^{n+1/2} the forces used (method notes §1.5): per
            // material, or by mass where void shares the cell.
            let d_n = deformation_at(l, ff.ux, ff.uy, c, i);
            let (mut fmat, mut rho_c, mut dev_cell) = (R::ZERO, R::ZERO, R::ZERO);
            let mut dev = [R::ZERO; MAX_MATERIALS];
            for (m, mat) in mats.iter().enumerate() {
                let k = m * l.n + c;
                let h = half_step_stress(l, prm, mat, state, dt, m, c, &d_n);
                dev[m] = dt * deviatoric_power(h[0], h[1], h[2], &grad);
                fmat += ff.vf[k];
                rho_c += ff.vf[k] * ff.rho[k];
                dev_cell += ff.vf[k] * dev[m];
            }
            let void_cell = R::ONE - fmat > vf_min && fmat > R::ZERO;
            for m in 0..l.nmat {
                let k = m * l.n + c;
                if ff.vf[k] > vf_min {
                    let de = if void_cell {
                        dev_cell / rho_c
                    } else {
                        dev[m] / ff.rho[k]
                    };
                    e_o.set(k, e_o.get(k) + de);
                }
            }
            for (m, mat) in mats.iter().enumerate() {
                if mat.strength_kind == STRENGTH_NONE {
                    continue;
                }
                let k = m * l.n + c;
                let [ixx, iyy, ixy, ie, idm] = l.sidx_all(m, c);
                let r = if ff.vf[k] > vf_min {
                    let s = [sv.get(ixx), sv.get(iyy), sv.get(ixy)];
                    radial_return(
                        mat,
                        s,
                        sv.get(ie),
                        sv.get(idm),
                        &d,
                        dt,
                        ff.rho[k],
                        e_o.get(k),
                        ff.pm[k],
                    )
                } else {
                    [R::ZERO; 4]
                };
                sv.set(ixx, r[0]);
                sv.set(iyy, r[1]);
                sv.set(ixy, r[2]);
                sv.set(ie, sv.get(ie) + r[3]);
                dep.set(k, r[3]);
            }
        }
    });
}
