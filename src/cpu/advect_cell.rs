//! `advect_cell` pass (shaders/advect_cell.wgsl): one directional remap sweep of the cell
//! quantities (algorithms.md 2.2–2.3, 10.5 without interface reconstruction yet).
//! Each material's volume flux is the face volume flux times the donor's volume fraction
//! (first order); its mass and energy fluxes use the van Leer-limited, Courant-aware face
//! values of ρ and e where the donor, upwind and downwind cells are all pure in it, donor
//! values otherwise. Energy is fluxed by mass. Volumes, masses and energies are updated
//! conservatively; the total face mass flux and the post-sweep cell mass are stored for the
//! momentum sweep.

use super::common::limited_face;
use super::{par_rows, Fields};
use crate::deck::MAX_MATERIALS;
use crate::real::Real;
use crate::state::{Layout, GHOST, PURE_TOLERANCE};

/// Volume of cell (i, j) entering this sweep: V + the divergences not yet remapped
/// (first sweep: both directions; second: the current one). Ghosts keep their Eulerian V.
#[inline(always)]
pub fn pre_volume<R: Real>(
    l: &Layout,
    f: &Fields<R>,
    i: usize,
    j: usize,
    dir: usize,
    first: bool,
) -> R {
    let v = R::of(l.volume(i).abs() as f64);
    if !l.interior_cell(i, j) {
        return v;
    }
    let c = l.idx(i, j);
    let div_x = f.vflux_x[c + 1] - f.vflux_x[c];
    let div_y = if l.dim > 1 {
        f.vflux_y[c + l.w] - f.vflux_y[c]
    } else {
        R::ZERO
    };
    if first && l.dim > 1 {
        v + div_x + div_y
    } else if dir == 0 {
        v + div_x
    } else {
        v + div_y
    }
}

/// Material fluxes (volume, mass, energy; signed along +dir) through the low face of cell c.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn face_flux<R: Real>(
    l: &Layout,
    f: &Fields<R>,
    src: usize,
    dir: usize,
    first: bool,
    i: usize,
    j: usize,
    out: &mut [[R; 3]; MAX_MATERIALS],
) {
    let s = if dir == 0 { 1 } else { l.w };
    let c = l.idx(i, j);
    let flux = if dir == 0 { f.vflux_x[c] } else { f.vflux_y[c] };
    let (d, u, w, di, dj) = if flux > R::ZERO {
        let (di, dj) = if dir == 0 { (i - 1, j) } else { (i, j - 1) };
        (c - s, c - 2 * s, c, di, dj)
    } else {
        (c, c + s, c - s, i, j)
    };
    let pre_d = pre_volume(l, f, di, dj, dir, first);
    let af = flux.abs();
    let sigma_v = af / pre_d;
    let sign = flux.signum0();
    let pure_lim = R::ONE - R::of(PURE_TOLERANCE as f64);
    let (vf, rho, e) = (&f.vf[src], &f.rho[src], &f.e[src]);
    for (m, o) in out.iter_mut().enumerate().take(l.nmat) {
        let (kd, ku, kw) = (m * l.n + d, m * l.n + u, m * l.n + w);
        let dv = af * vf[kd];
        let pure = vf[kd] > pure_lim && vf[ku] > pure_lim && vf[kw] > pure_lim;
        let (rho_f, e_f, dm);
        if pure {
            rho_f = limited_face(rho[ku], rho[kd], rho[kw], sigma_v);
            dm = dv * rho_f;
            let sigma_m = dm / (rho[kd] * vf[kd] * pre_d);
            e_f = limited_face(e[ku], e[kd], e[kw], sigma_m);
        } else {
            rho_f = rho[kd];
            dm = dv * rho_f;
            e_f = e[kd];
        }
        o[0] = sign * dv;
        o[1] = sign * dm;
        o[2] = sign * dm * e_f;
    }
}

pub fn advect_cell<R: Real>(
    l: &Layout,
    f: &mut Fields<R>,
    dir: usize,
    first: bool,
    src: usize,
    has_void: bool,
) {
    let ff: &Fields<R> = f;
    let dst = 1 - src;
    let (vf_o, rho_o, e_o) = ff.state_writers(dst);
    let (mf, mp) = (ff.mflux.writer(), ff.mpost.writer());
    let (i1, j1) = if dir == 0 {
        (GHOST + l.nx + 1, GHOST + l.ny)
    } else {
        (GHOST + l.nx, GHOST + l.ny + 1)
    };
    par_rows(GHOST, j1, |j| {
        let mut lo = [[R::ZERO; 3]; MAX_MATERIALS];
        let mut hi = [[R::ZERO; 3]; MAX_MATERIALS];
        let mut vol = [R::ZERO; MAX_MATERIALS];
        let mut mass = [R::ZERO; MAX_MATERIALS];
        let mut en = [R::ZERO; MAX_MATERIALS];
        for i in GHOST..i1 {
            let c = l.idx(i, j);
            face_flux(l, ff, src, dir, first, i, j, &mut lo);
            let mut mface = R::ZERO;
            for o in lo.iter().take(l.nmat) {
                mface += o[1];
            }
            mf.set(c, mface);
            if !l.interior_cell(i, j) {
                continue;
            }
            let (hi_i, hi_j) = if dir == 0 { (i + 1, j) } else { (i, j + 1) };
            face_flux(l, ff, src, dir, first, hi_i, hi_j, &mut hi);
            let pre = pre_volume(l, ff, i, j, dir, first);
            let div = if dir == 0 {
                ff.vflux_x[c + 1] - ff.vflux_x[c]
            } else {
                ff.vflux_y[c + l.w] - ff.vflux_y[c]
            };
            let post = pre - div;
            let mut vsum = R::ZERO;
            for m in 0..l.nmat {
                let k = m * l.n + c;
                let v0 = ff.vf[src][k] * pre;
                let m0 = ff.rho[src][k] * v0;
                vol[m] = (v0 + lo[m][0] - hi[m][0]).max(R::ZERO);
                mass[m] = m0 + lo[m][1] - hi[m][1];
                en[m] = m0 * ff.e[src][k] + lo[m][2] - hi[m][2];
                vsum += vol[m];
            }
            // Without void the materials fill the cell exactly; with void they may not
            // overfill it. Densities follow from the renormalised fractions, so mass is exact.
            let norm = if !has_void || vsum > post { vsum } else { post };
            let mut mcell = R::ZERO;
            for m in 0..l.nmat {
                let k = m * l.n + c;
                if vol[m] > R::ZERO && mass[m] > R::ZERO && norm > R::ZERO {
                    let frac = vol[m] / norm;
                    vf_o.set(k, frac);
                    rho_o.set(k, mass[m] / (frac * post));
                    e_o.set(k, en[m] / mass[m]);
                    mcell += mass[m];
                } else {
                    vf_o.set(k, R::ZERO);
                    rho_o.set(k, R::ZERO);
                    e_o.set(k, R::ZERO);
                }
            }
            mp.set(c, mcell);
        }
    });
}
