//! `pdv` passes (shaders/pdv.wgsl): the Lagrangian volume change and PdV work.
//! - `pdv_predict`: half-step state from uⁿ; the energy update is seed eq 4.7 (implicit in
//!   the new pressure, trapezoid rule, seed eqs 4.5–4.6) for any EOS linear in e; gives
//!   p^{n+1/2} for the forces. Every cell including ghosts.
//! - `pdv_correct`: full step from the face volume fluxes (ū = (uⁿ+uⁿ⁺¹)/2) with the same
//!   p^{n+1/2} + q the forces used, so the Lagrangian step conserves total energy to
//!   round-off (method notes §1.5–1.6). Interior cells.

use super::tiles::Tiles;
use super::view::{PdvCorrect, PdvPredict};
use super::wide::row_fn;
use super::{no_material_above, par_rows, Buf};
use crate::deck::MAX_MATERIALS;
use crate::layout::{Layout, Params, BC_OPEN, GHOST};
use crate::materials::eos::{eos_energy_update, eos_pressure, eos_sound_speed2};
use crate::materials::MaterialParams;
use crate::model::boundary::{compute_source, open_ghost};
use crate::model::closure::{gas_mask, void_share_weight, volume_split};
use crate::model::kinematics::{divergence, divergence_of, face_velocities_of};
use crate::real::Real;

/// Bulk moduli K_m = ρ_m c_m² of the materials of cell c (only needed where void is mixed in).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn bulk_moduli<R: Real>(
    l: &Layout,
    mats: &[MaterialParams],
    (vf, rho, e): (&Buf<R>, &Buf<R>, &Buf<R>),
    pm: &Buf<R>,
    c: usize,
    km: &mut [R; MAX_MATERIALS],
) {
    for (m, mat) in mats.iter().enumerate() {
        let k = m * l.n + c;
        km[m] = if vf[k] > R::ZERO {
            rho[k] * eos_sound_speed2(mat, rho[k], e[k], pm[k])
        } else {
            R::ZERO
        };
    }
}

#[inline(always)]
fn gather<R: Real>(l: &Layout, buf: &Buf<R>, c: usize, out: &mut [R; MAX_MATERIALS]) {
    for m in 0..l.nmat {
        out[m] = buf[m * l.n + c];
    }
}

/// Half-step pressure of ghost cell (i0, j0) across open (non-reflecting) sides, copied from
/// (si, sj) with pressure `p_src` and impedance `z` = ρc: on each open axis it is replaced by
/// the characteristic value p_ref + z·u_out, with u_out the outward normal velocity uⁿ of
/// the boundary face (the incoming characteristic p − z·u_out is held at its far-field
/// value p_ref: a first-order absorbing boundary, LS-DYNA's non-reflecting traction ρc·v_n
/// for p_ref = 0). Corrections on two axes add (a corner ghost is the bilinear
/// extrapolation), so a corner node feels each side's traction once.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn open_ghost_pressure<R: Real>(
    l: &Layout,
    prm: &Params,
    ux: &Buf<R>,
    uy: &Buf<R>,
    i0: usize,
    j0: usize,
    si: usize,
    sj: usize,
    p_src: R,
    z: R,
) -> R {
    let half = R::of(0.5);
    let mut p = p_src;
    let x_side = if i0 < GHOST {
        Some((0, GHOST))
    } else if i0 >= GHOST + l.nx {
        Some((1, GHOST + l.nx))
    } else {
        None
    };
    if let Some((k, ib)) = x_side {
        if prm.bc_kind[k] == BC_OPEN {
            let u = half * (ux[l.idx(ib, sj)] + ux[l.idx(ib, sj + 1)]);
            let u_out = if k == 0 { -u } else { u };
            p += R::of(prm.bc_pressure[k] as f64) + z * u_out - p_src;
        }
    }
    let y_side = if l.dim == 1 {
        None
    } else if j0 < GHOST {
        Some((2, GHOST))
    } else if j0 >= GHOST + l.ny {
        Some((3, GHOST + l.ny))
    } else {
        None
    };
    if let Some((k, jb)) = y_side {
        if prm.bc_kind[k] == BC_OPEN {
            let u = half * (uy[l.idx(si, jb)] + uy[l.idx(si + 1, jb)]);
            let u_out = if k == 2 { -u } else { u };
            p += R::of(prm.bc_pressure[k] as f64) + z * u_out - p_src;
        }
    }
    p
}

pub fn pdv_predict<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    dt: R,
    has_void: bool,
    fv: PdvPredict<R>,
) {
    let ff = &fv;
    let ph = ff.ph.writer();
    let p_half = ff.p_half.writer();
    let vf_min = R::of(prm.vf_min as f64);
    let gas = gas_mask(mats);
    let len = R::of(l.q_length() as f64);
    let cell = |i0: usize, j: usize| {
        let (mut vf, mut pm, mut km, mut r) = (
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
        );
        // Ghost cells take the half-step state of their mirror/copy source.
        let dst = l.idx(i0, j);
        let (i, sj, _) = compute_source(l, prm, i0, j);
        let c = l.idx(i, sj);
        if no_material_above(l, ff.vf, c, vf_min) && !open_ghost(l, prm, i0, j) {
            // No material above vf_min: every p_m^{n+1/2} and the cell's are the zeros
            // below, without the volume split (an open side's ghost takes its far-field
            // pressure, so it goes the whole way).
            for m in 0..l.nmat {
                ph.set(m * l.n + dst, R::ZERO);
            }
            p_half.set(dst, R::ZERO);
            return;
        }
        let dvr = R::of(0.5) * dt * divergence(l, ff.ux, ff.uy, i, sj);
        gather(l, ff.vf, c, &mut vf);
        gather(l, ff.pm, c, &mut pm);
        if has_void || gas != 0 {
            bulk_moduli(l, mats, (ff.vf, ff.rho, ff.e), ff.pm, c, &mut km);
        }
        let (_, f_void) = volume_split(l.nmat, &vf, &pm, &km, gas, dvr, vf_min, &mut r);
        // A share facing void pushes on the nodes with its relaxed pressure
        // (void_share_weight); the corrector books the same p^{n+1/2} as work.
        let with_void = has_void && f_void > vf_min;
        let mut p_cell = R::ZERO;
        for (m, mat) in mats.iter().enumerate() {
            let k = m * l.n + c;
            let mut phm = R::ZERO;
            if vf[m] > vf_min {
                let rho = ff.rho[k];
                let (e1, vf1) = half_step(mat, rho, ff.e[k], pm[m], ff.q[c], vf[m], r[m], dvr);
                phm = eos_pressure(mat, rho / (R::ONE + r[m]), e1);
                let w = if with_void {
                    void_share_weight(vf[m], vf1, f_void, len, km[m], rho, dt)
                } else {
                    R::ONE
                };
                p_cell += w * vf1 * phm;
            }
            ph.set(m * l.n + dst, phm);
        }
        if open_ghost(l, prm, i0, j) {
            let mut rho_c = R::ZERO;
            for m in 0..l.nmat {
                rho_c += vf[m] * ff.rho[m * l.n + c];
            }
            let z = rho_c * ff.cs[c];
            p_cell = open_ghost_pressure(l, prm, ff.ux, ff.uy, i0, j, i, sj, p_cell, z);
        }
        p_half.set(dst, p_cell);
    };
    // One fluid without void: the interior cells of a row in a loop the compiler
    // vectorises (`pure_predict`), the ghosts per cell.
    let pure = l.pure1 && !l.strength && !tiles.enabled && R::ONE > vf_min && super::row_loops();
    let rule = PureRule {
        half_dt: R::of(0.5) * dt,
    };
    let ax: Vec<R> = (0..=l.w).map(|i| R::of(l.area_x(i) as f64)).collect();
    let ay: Vec<R> = (0..l.w).map(|i| R::of(l.area_y(i) as f64)).collect();
    let vol: Vec<R> = (0..l.w).map(|i| R::of(l.volume(i) as f64)).collect();
    let (ux, uy): (&[R], &[R]) = (ff.ux, ff.uy);
    let (rho, e, pm, q): (&[R], &[R], &[R], &[R]) = (ff.rho, ff.e, ff.pm, ff.q);
    let (i0, i1) = (GHOST, GHOST + l.nx);
    par_rows(0, l.h - 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        let interior_row = j >= GHOST && j < GHOST + l.ny;
        if pure && interior_row {
            let c = l.idx(i0, j);
            let n = i1 - i0;
            // SAFETY: one task per row; these entries are touched only here.
            let (o_ph, o_p) = unsafe { (ph.slice(c, n), p_half.slice(c, n)) };
            pure_predict_for::<R>(mats[0].eos_kind)(
                &mats[0],
                &rule,
                (&ax[i0..], &ax[i0 + 1..], &ay[i0..], &vol[i0..]),
                [&ux[c..], &ux[c + 1..], &ux[c + l.w..], &ux[c + l.w + 1..]],
                [&uy[c..], &uy[c + 1..], &uy[c + l.w..], &uy[c + l.w + 1..]],
                (&rho[c..], &e[c..], &pm[c..], &q[c..]),
                o_ph,
                o_p,
            );
        }
        // The row loop took the interior columns of an interior row.
        let cols = if pure && interior_row { i0..i1 } else { 0..0 };
        for i in (0..cols.start).chain(cols.end.max(cols.start)..l.w - 1) {
            if tiles.live(i, j) {
                cell(i, j);
            }
        }
    });
}

/// Closure A: a material's specific energy change from its own p^{n+1/2} + q and its
/// relative volume change r, Δe = −(p + q) r / ρ.
#[inline(always)]
fn own_work<R: Real>(p: R, q: R, r: R, rho: R) -> R {
    -(p + q) * r / rho
}

/// The half-step energy and fraction of a material (seed eq 4.7): e^{n+1/2} from the
/// volume change r of the material and the cell's dvr, and f^{n+1/2} = f (1 + r)/(1 + dvr).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn half_step<R: Real>(
    mat: &MaterialParams,
    rho: R,
    e: R,
    p: R,
    q: R,
    vf: R,
    r: R,
    dvr: R,
) -> (R, R) {
    let rho1 = rho / (R::ONE + r);
    let dv = r / rho;
    let e1 = eos_energy_update(mat, rho1, e, p, q, dv, R::ZERO);
    (e1, vf * (R::ONE + r) / (R::ONE + dvr))
}

/// What `pure_predict` shares.
struct PureRule<R> {
    /// ½ dt.
    half_dt: R,
}

/// `pure_predict` for an EOS kind (`MaterialParams::eos_kind`), which is then a constant
/// of its loop.
#[allow(clippy::type_complexity)]
fn pure_predict_for<R: Real>(
    kind: u32,
) -> fn(
    &MaterialParams,
    &PureRule<R>,
    (&[R], &[R], &[R], &[R]),
    [&[R]; 4],
    [&[R]; 4],
    (&[R], &[R], &[R], &[R]),
    &mut [R],
    &mut [R],
) {
    use crate::materials::{EOS_IDEAL_GAS, EOS_MIE_GRUNEISEN, EOS_POLYNOMIAL};
    match kind {
        EOS_IDEAL_GAS => pure_predict::<R, EOS_IDEAL_GAS>,
        EOS_MIE_GRUNEISEN => pure_predict::<R, EOS_MIE_GRUNEISEN>,
        _ => pure_predict::<R, EOS_POLYNOMIAL>,
    }
}

row_fn! {
/// `pdv_predict` of one fluid without void on the interior cells of a row: the cell is its
/// own source, its one material takes the whole volume change (`volume_split`: r = dvr)
/// with the fraction 1, no void weight and no open ghost.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn pure_predict[R: Real, const KIND: u32][R, KIND](
    mat: &MaterialParams,
    k: &PureRule<R>,
    geo: (&[R], &[R], &[R], &[R]),
    ux: [&[R]; 4],
    uy: [&[R]; 4],
    state: (&[R], &[R], &[R], &[R]),
    ph: &mut [R],
    p_half: &mut [R],
) {
    let m = &MaterialParams {
        eos_kind: KIND,
        ..*mat
    };
    let n = ph.len();
    let (ax_lo, ax_hi, ay, vol) = (&geo.0[..n], &geo.1[..n], &geo.2[..n], &geo.3[..n]);
    let (ux, uy) = (ux.map(|x| &x[..n]), uy.map(|x| &x[..n]));
    let (rho, e, pm, q) = (&state.0[..n], &state.1[..n], &state.2[..n], &state.3[..n]);
    let p_half = &mut p_half[..n];
    for c in 0..n {
        let fv = face_velocities_of(ux.map(|x| x[c]), uy.map(|x| x[c]));
        let div = divergence_of([ax_lo[c], ax_hi[c], ay[c], vol[c]], fv);
        let dvr = k.half_dt * div;
        let (e1, vf1) = half_step(m, rho[c], e[c], pm[c], q[c], R::ONE, dvr, dvr);
        let phm = eos_pressure(m, rho[c] / (R::ONE + dvr), e1);
        ph[c] = phm;
        p_half[c] = R::ZERO + R::ONE * vf1 * phm;
    }
}
}

/// Returns the first cell whose volume would turn non-positive (the step is too large).
pub fn pdv_correct<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    has_void: bool,
    counted: Option<[std::ops::Range<usize>; 2]>,
    fv: PdvCorrect<R>,
) -> Option<u32> {
    let ff = &fv;
    // The cells whose volume check counts: every interior cell, or a block's own (`decomp`:
    // a halo cell near a cut is not exact, and must not hide an owned cell's error).
    let [cols, rows] = counted.unwrap_or([GHOST..GHOST + l.nx, GHOST..GHOST + l.ny]);
    let (vf_o, rho_o, e_o) = (ff.vf.writer(), ff.rho.writer(), ff.e.writer());
    let vf_min = R::of(prm.vf_min as f64);
    let gas = gas_mask(mats);
    let bad = std::sync::atomic::AtomicU32::new(u32::MAX);
    if l.pure1 && !l.strength && !tiles.enabled && R::ONE > vf_min && super::row_loops() {
        // One fluid without void: a row at a time (`pure_correct`).
        let vol: Vec<R> = (0..l.w).map(|i| R::of(l.volume(i) as f64)).collect();
        let (vx, vy, ph, q): (&[R], &[R], &[R], &[R]) = (ff.vflux_x, ff.vflux_y, ff.ph, ff.q);
        par_rows(GHOST, GHOST + l.ny, |j| {
            let c = l.idx(GHOST, j);
            let n = l.nx;
            let mut dvr = vec![R::ZERO; n];
            // SAFETY: one task per row; these entries (ρ and e are updated in place) are
            // reached only through these slices meanwhile.
            let (o_rho, o_e) = unsafe { (rho_o.slice(c, n), e_o.slice(c, n)) };
            let y = (l.dim > 1).then(|| (&vy[c..], &vy[c + l.w..]));
            pure_correct(
                (&vx[c..], &vx[c + 1..], y, &vol[GHOST..]),
                (&ph[c..], &q[c..]),
                &mut dvr,
                o_rho,
                o_e,
            );
            // The first cell whose volume would turn non-positive.
            // (NaN counts as non-positive, as in the per-cell test.)
            let positive = |x: R| x > R::ZERO;
            let counts = |k: &usize| rows.contains(&j) && cols.contains(&(GHOST + k));
            if let Some(k) = (0..n).filter(counts).find(|&k| !positive(R::ONE + dvr[k])) {
                bad.fetch_min((c + k) as u32, std::sync::atomic::Ordering::Relaxed);
            }
        });
        let b = bad.into_inner();
        return (b != u32::MAX).then_some(b);
    }
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        let (mut vf, mut pm, mut km, mut r) = (
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
            [R::ZERO; MAX_MATERIALS],
        );
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            let mut dvol = ff.vflux_x[c + 1] - ff.vflux_x[c];
            if l.dim > 1 {
                dvol += ff.vflux_y[c + l.w] - ff.vflux_y[c];
            }
            let dvr = dvol / R::of(l.volume(i) as f64);
            gather(l, &ff.vf, c, &mut vf);
            if vf[..l.nmat].iter().all(|&f| f <= R::ZERO) {
                // No material: nothing to update, only the volume check below.
                let ok = R::ONE + dvr > R::ZERO;
                if !ok && cols.contains(&i) && rows.contains(&j) {
                    bad.fetch_min(c as u32, std::sync::atomic::Ordering::Relaxed);
                }
                continue;
            }
            gather(l, ff.pm, c, &mut pm);
            if has_void || gas != 0 {
                bulk_moduli(l, mats, (&*ff.vf, &*ff.rho, &*ff.e), ff.pm, c, &mut km);
            }
            let (void_cell, _) = volume_split(l.nmat, &vf, &pm, &km, gas, dvr, vf_min, &mut r);
            let mut rho_c = R::ZERO;
            for m in 0..l.nmat {
                rho_c += vf[m] * ff.rho[m * l.n + c];
            }
            let pq = ff.p_half[c] + ff.q[c];
            let mut ok = R::ONE + dvr > R::ZERO;
            for m in 0..l.nmat {
                let k = m * l.n + c;
                if vf[m] > R::ZERO {
                    let rho = ff.rho[k];
                    ok &= R::ONE + r[m] > R::ZERO;
                    if vf[m] > vf_min {
                        // Closure A: each material works with its own p^{n+1/2}; a cell with
                        // void or with gas and condensed matter shares the cell work by
                        // mass (exact total energy either way).
                        let de = if void_cell {
                            -pq * dvr / rho_c
                        } else {
                            own_work(ff.ph[k], ff.q[c], r[m], rho)
                        };
                        e_o.set(k, ff.e[k] + de);
                    }
                    rho_o.set(k, rho / (R::ONE + r[m]));
                    // (Constant fractions, passes::Row::constant, are not stored.)
                    if !l.pure1 {
                        vf_o.set(k, vf[m] * (R::ONE + r[m]) / (R::ONE + dvr));
                    }
                }
            }
            if !ok && cols.contains(&i) && rows.contains(&j) {
                bad.fetch_min(c as u32, std::sync::atomic::Ordering::Relaxed);
            }
        }
    });
    let b = bad.into_inner();
    (b != u32::MAX).then_some(b)
}

row_fn! {
/// `pdv_correct` of one fluid without void on the interior cells of a row: its material
/// takes the whole volume change (r = dvr, `volume_split`) with its own p^{n+1/2} + q
/// (closure A), the fraction the constant 1. `flux`: the low and high x faces' volume
/// fluxes, the y faces' (2D), the volume; `load`: p^{n+1/2} and q; writes dvr and
/// updates ρ and e in place.
#[allow(clippy::type_complexity)]
fn pure_correct[R: Real][R](
    flux: (&[R], &[R], Option<(&[R], &[R])>, &[R]),
    load: (&[R], &[R]),
    dvr: &mut [R],
    rho: &mut [R],
    e: &mut [R],
) {
    let n = dvr.len();
    let (x0, x1, vol) = (&flux.0[..n], &flux.1[..n], &flux.3[..n]);
    let (ph, q) = (&load.0[..n], &load.1[..n]);
    let (rho, e) = (&mut rho[..n], &mut e[..n]);
    // The volume change: x faces, then y faces added (the per-cell order).
    for k in 0..n {
        dvr[k] = x1[k] - x0[k];
    }
    if let Some((y0, y1)) = flux.2 {
        let (y0, y1) = (&y0[..n], &y1[..n]);
        for k in 0..n {
            dvr[k] += y1[k] - y0[k];
        }
    }
    for k in 0..n {
        let r = dvr[k] / vol[k];
        dvr[k] = r;
        e[k] += own_work(ph[k], q[k], r, rho[k]);
        rho[k] = rho[k] / (R::ONE + r);
    }
}
}
