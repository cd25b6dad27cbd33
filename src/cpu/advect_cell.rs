//! `advect_cell` pass (shaders/advect_cell.wgsl): one directional remap sweep of the cell
//! quantities (method notes §2.2–2.3, 10.5).
//! Each material's volume flux through a face comes from the interface reconstruction of
//! the donor (Youngs' PLIC, interface.rs; the plain donor fraction where the donor is pure).
//! Its mass and energy fluxes use the van Leer-limited, Courant-aware face values of ρ_m
//! and e_m where the material is present in the donor, upwind and downwind cells, donor
//! values otherwise. Energy is fluxed by mass, stress by volume, plastic strain and damage
//! by mass. Volumes, masses and energies are updated conservatively; the total face mass
//! flux and the post-sweep cell mass are stored for the momentum sweep.

use super::tiles::Tiles;
use super::view::AdvectCell;
use super::{par_row_chunks, Out};
use crate::deck::MAX_MATERIALS;
use crate::layout::{Layout, GHOST, S_DMG, S_EPS};
use crate::model::advection::limited_face;
use crate::model::interface::{material_volume_fluxes, strip_width, Strip};
use crate::real::Real;

/// Volume of cell (i, j) entering this sweep: V + the divergences not yet remapped
/// (first sweep: both directions; second: the current one). Ghosts keep their Eulerian V.
#[inline(always)]
pub fn pre_volume<R: Real>(
    l: &Layout,
    f: &AdvectCell<R>,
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
    f: &AdvectCell<R>,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    i: usize,
    j: usize,
    out: &mut FaceFlux<R>,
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
    let (vf, rho, e) = (f.vf_in, f.rho_in, f.e_in);
    // Material volume fluxes: Youngs' PLIC in a mixed donor (interface.rs); one material
    // without void has fraction 1 everywhere, so the reconstruction is skipped.
    let mut dvm = [R::ZERO; MAX_MATERIALS];
    if l.pure1 {
        dvm[0] = af;
    } else {
        let strip = Strip {
            dir,
            high: flux > R::ZERO,
            width: strip_width(l, di, dir, flux > R::ZERO, sigma_v),
        };
        material_volume_fluxes(l, vf, d, af, pre_d, strip, has_void, &mut dvm);
    }
    for (m, o) in out.iter_mut().enumerate().take(l.nmat) {
        let (kd, ku, kw) = (m * l.n + d, m * l.n + u, m * l.n + w);
        let dv = dvm[m];
        // Second order where the material is present in the donor, upwind and downwind
        // cells (a mixture of a material with itself then advects like the pure one), donor
        // values at its interfaces (method notes §10.5 step 2). The mass sent is capped at
        // what the donor holds.
        let vfd = if l.pure1 { R::ONE } else { vf[kd] };
        let present = l.pure1 || (vfd > vf_min && vf[ku] > vf_min && vf[kw] > vf_min);
        let (rho_f, e_f, dm);
        if present && dv > R::ZERO {
            let m_have = rho[kd] * vfd * pre_d;
            // (One material: the face's own Courant number, no second division.)
            let sigma_m = if l.pure1 {
                sigma_v
            } else {
                (dv / (vfd * pre_d)).min(R::ONE)
            };
            rho_f = limited_face(rho[ku], rho[kd], rho[kw], sigma_m);
            dm = (dv * rho_f).min(m_have);
            let sigma_e = dm / m_have;
            e_f = limited_face(e[ku], e[kd], e[kw], sigma_e);
        } else {
            rho_f = rho[kd];
            dm = dv * rho_f;
            e_f = e[kd];
        }
        o[0] = sign * dv;
        o[1] = sign * dm;
        o[2] = sign * dm * e_f;
        if l.solid(m) {
            // Stress by material volume, plastic strain and damage by mass; donor values
            // (method notes §2.5, 10.5).
            let sv = f.sv_in;
            for q in 0..3 {
                o[3 + q] = sign * dv * sv[l.sidx(q, m, d)];
            }
            o[6] = sign * dm * sv[l.sidx(S_EPS, m, d)];
            o[7] = sign * dm * sv[l.sidx(S_DMG, m, d)];
        }
    }
}

/// Writers of the sweep's outputs: vf, ρ, e, post-sweep cell mass, strength state, and the
/// boundary-face mass accumulators.
type CellOut<R> = (Out<R>, Out<R>, Out<R>, Out<R>, Out<R>, Out<R>);

/// Per material: volume, mass, energy, 3 stress, plastic-strain and damage fluxes.
type FaceFlux<R> = [[R; 8]; MAX_MATERIALS];

/// Update cell (i, j) from its low- and high-face material fluxes; returns nothing, writes
/// the new state of copy `1 − src` and the post-sweep cell mass.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn update_cell<R: Real>(
    l: &Layout,
    f: &AdvectCell<R>,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    i: usize,
    j: usize,
    lo: &FaceFlux<R>,
    hi: &FaceFlux<R>,
    out: CellOut<R>,
) {
    let (vf_o, rho_o, e_o, mp, sv_o, bf) = out;
    let c = l.idx(i, j);
    let pre = pre_volume(l, f, i, j, dir, first);
    let div = if dir == 0 {
        f.vflux_x[c + 1] - f.vflux_x[c]
    } else {
        f.vflux_y[c + l.w] - f.vflux_y[c]
    };
    let post = pre - div;
    let mut vol = [R::ZERO; MAX_MATERIALS];
    let mut mass = [R::ZERO; MAX_MATERIALS];
    let mut en = [R::ZERO; MAX_MATERIALS];
    let mut vsum = R::ZERO;
    for m in 0..l.nmat {
        let k = m * l.n + c;
        let v0 = f.vf_in[k] * pre;
        let m0 = f.rho_in[k] * v0;
        vol[m] = (v0 + lo[m][0] - hi[m][0]).max(R::ZERO);
        mass[m] = m0 + lo[m][1] - hi[m][1];
        en[m] = m0 * f.e_in[k] + lo[m][2] - hi[m][2];
        vsum += vol[m];
    }
    // Without void the materials fill the cell exactly; with void they may not overfill
    // it. Densities follow from the renormalised fractions, so mass is exact.
    // A void share below volume_fraction_min is round-off, not void: it is dropped (the
    // materials fill the cell), so it cannot nucleate void in tension (method notes §11.5).
    let norm = if !has_void || vsum > post || post - vsum < vf_min * post {
        vsum
    } else {
        post
    };
    let mut mcell = R::ZERO;
    for m in 0..l.nmat {
        let k = m * l.n + c;
        let alive = vol[m] > R::ZERO && mass[m] > R::ZERO && norm > R::ZERO;
        if alive {
            let frac = vol[m] / norm;
            // (Constant fractions, passes::Row::constant, are not stored.)
            if !l.pure1 {
                vf_o.set(k, frac);
            }
            rho_o.set(k, mass[m] / (frac * post));
            e_o.set(k, en[m] / mass[m]);
            mcell += mass[m];
        } else {
            if !l.pure1 {
                vf_o.set(k, R::ZERO);
            }
            rho_o.set(k, R::ZERO);
            e_o.set(k, R::ZERO);
        }
        if l.solid(m) {
            let sv = f.sv_in;
            let v0 = f.vf_in[k] * pre;
            let m0 = f.rho_in[k] * v0;
            for q in 0..3 {
                let s = if alive {
                    (sv[l.sidx(q, m, c)] * v0 + lo[m][3 + q] - hi[m][3 + q]) / vol[m]
                } else {
                    R::ZERO
                };
                sv_o.set(l.sidx(q, m, c), s);
            }
            for (q, slot) in [(S_EPS, 6), (S_DMG, 7)] {
                let x = if alive {
                    (sv[l.sidx(q, m, c)] * m0 + lo[m][slot] - hi[m][slot]) / mass[m]
                } else {
                    R::ZERO
                };
                sv_o.set(l.sidx(q, m, c), x);
            }
        }
    }
    mp.set(c, mcell);
    // Book the mass and internal energy that crossed the domain boundary (positive: in).
    let p = l.perimeter();
    let (s_lo, s_hi) = l.boundary_slots(dir, i, j);
    let ie = l.nmat * p;
    for m in 0..l.nmat {
        if let Some(s) = s_lo {
            bf.set(m * p + s, bf.get(m * p + s) + lo[m][1]);
            bf.set(ie + s, bf.get(ie + s) + lo[m][2]);
        }
        if let Some(s) = s_hi {
            bf.set(m * p + s, bf.get(m * p + s) - hi[m][1]);
            bf.set(ie + s, bf.get(ie + s) - hi[m][2]);
        }
    }
}

#[inline(always)]
fn face_mass<R: Real>(l: &Layout, o: &FaceFlux<R>) -> R {
    let mut s = R::ZERO;
    for x in o.iter().take(l.nmat) {
        s += x[1];
    }
    s
}

/// The sweep. The GPU kernel computes each face twice (once per neighbouring cell); the CPU
/// computes each once per row chunk and keeps it in a local buffer (same arithmetic).
pub fn advect_cell<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    fv: AdvectCell<R>,
) {
    let ff = &fv;
    let (vf_o, rho_o, e_o) = (ff.vf_out.writer(), ff.rho_out.writer(), ff.e_out.writer());
    let (mf, mp) = (ff.mflux.writer(), ff.mpost.writer());
    let out = (vf_o, rho_o, e_o, mp, ff.sv_out.writer(), ff.bflux.writer());
    let zero = [[R::ZERO; 8]; MAX_MATERIALS];
    if dir == 0 {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            let mut faces = vec![zero; l.nx + 1];
            for j in rows {
                if !tiles.row_live(j) {
                    continue;
                }
                for (k, face) in faces.iter_mut().enumerate() {
                    let i = GHOST + k;
                    // A face is needed by a live cell on either side.
                    if !tiles.live(i, j) && !tiles.live(i - 1, j) {
                        continue;
                    }
                    face_flux(l, ff, vf_min, 0, first, has_void, i, j, face);
                    mf.set(l.idx(i, j), face_mass(l, face));
                }
                for k in 0..l.nx {
                    if !tiles.live(GHOST + k, j) {
                        continue;
                    }
                    update_cell(
                        l,
                        ff,
                        vf_min,
                        0,
                        first,
                        has_void,
                        GHOST + k,
                        j,
                        &faces[k],
                        &faces[k + 1],
                        out,
                    );
                }
            }
        });
    } else {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            let mut lo = vec![zero; l.nx];
            let mut hi = vec![zero; l.nx];
            let j0 = rows.start;
            for (k, face) in lo.iter_mut().enumerate() {
                if !tiles.live(GHOST + k, j0) && !tiles.live(GHOST + k, j0 - 1) {
                    continue;
                }
                face_flux(l, ff, vf_min, 1, first, has_void, GHOST + k, j0, face);
                // The chunk above this one computed the same face row as its top: only the
                // first chunk stores it, so every face row is written once.
                if j0 == GHOST {
                    mf.set(l.idx(GHOST + k, j0), face_mass(l, face));
                }
            }
            for j in rows {
                for (k, face) in hi.iter_mut().enumerate() {
                    if !tiles.live(GHOST + k, j) && !tiles.live(GHOST + k, j + 1) {
                        continue;
                    }
                    face_flux(l, ff, vf_min, 1, first, has_void, GHOST + k, j + 1, face);
                    mf.set(l.idx(GHOST + k, j + 1), face_mass(l, face));
                }
                for k in 0..l.nx {
                    if !tiles.live(GHOST + k, j) {
                        continue;
                    }
                    update_cell(
                        l,
                        ff,
                        vf_min,
                        1,
                        first,
                        has_void,
                        GHOST + k,
                        j,
                        &lo[k],
                        &hi[k],
                        out,
                    );
                }
                std::mem::swap(&mut lo, &mut hi);
            }
        });
    }
}
