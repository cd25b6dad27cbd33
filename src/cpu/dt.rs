//! `dt` passes (shaders/dt.wgsl): the cell state and CFL reduction (`eos_q_dt`, with the
//! EOS of cpu/eos.rs and the viscosity of cpu/viscosity.rs), its finalisation into the
//! control block, and the end-of-step time advance. Method notes §5 and §4.4:
//! three bounds, each with its own safety factor: the Lagrangian phase's sound-speed limit
//! dt_c = cfl · min(Δx, Δy) / c_e, c_e = sqrt(c² + 2q/ρ) (the viscous limit); the remap's
//! advective limit per sweep, dt_u = cfl_advection · V / max_f |A_f ū_f|; and compression,
//! dt_div = DT_DIV_SAFE/|tr D|; then the growth, dt_max and t_stop limits.
//! The growth limit applies to the last full dt: a step cut to land on t_stop is not one.

use super::eos::eos_cell;
use super::tiles::Tiles;
use super::view::{DtFinalize, EosQDt};
use super::viscosity::{q_cell, q_value};
use super::wide::row_fn;
use super::CpuControl;
use crate::layout::{
    Layout, Params, DT_DIV_SAFE, DT_FIRST_FRACTION, ERR_DT_MIN, ERR_NAN, ERR_VOLUME, GHOST,
};
use crate::materials::eos::{eos_pressure, eos_sound_speed2};
use crate::materials::MaterialParams;
use crate::materials::{EOS_IDEAL_GAS, EOS_MIE_GRUNEISEN, EOS_POLYNOMIAL};
use crate::model::kinematics::{
    advection_fluxes, advection_fluxes_of, divergence, divergence_of, face_velocities_of,
};
use crate::real::Real;
use rayon::prelude::*;

/// Largest f32, the "no limit" value of the reduction.
pub const DT_NONE: f32 = f32::MAX;

/// Candidate dt of one interior cell whose sound speed and viscosity are `cs_c`, `q_c`;
/// None if its state is not finite.
#[inline(always)]
pub fn dt_cell<R: Real>(
    l: &Layout,
    prm: &Params,
    f: &EosQDt<R>,
    (cs_c, q_c): (R, R),
    i: usize,
    j: usize,
) -> Option<R> {
    let c = l.idx(i, j);
    let (ux, uy) = (f.ux, f.uy);
    let mut rho_c = R::ZERO;
    let mut ok = true;
    for m in 0..l.nmat {
        let k = m * l.n + c;
        rho_c += f.vf[k] * f.rho[k];
        ok &= f.e[k].is_finite() && f.rho[k].is_finite();
    }
    // Every node velocity finite: a sum of the 8 components is (max would pass a NaN by).
    let n = [c, c + 1, c + l.w, c + l.w + 1];
    let usum =
        (ux[n[0]] + ux[n[1]] + ux[n[2]] + ux[n[3]]) + (uy[n[0]] + uy[n[1]] + uy[n[2]] + uy[n[3]]);
    ok &= rho_c.is_finite() && cs_c.is_finite() && q_c.is_finite() && usum.is_finite();
    if !ok {
        return None;
    }
    let h = if l.dim > 1 { l.dx.min(l.dy) } else { l.dx };
    let cfl_h = R::of(prm.cfl as f64) * R::of(h as f64);
    let adv = R::of(prm.cfl_advection as f64) * R::of(l.volume(i) as f64).abs();
    let flux = advection_fluxes(l, ux, uy, i, j);
    let div = divergence(l, ux, uy, i, j);
    Some(stable_step(
        rho_c,
        (cs_c, q_c),
        cfl_h,
        adv,
        flux,
        l.dim > 1,
        div,
    ))
}

/// The stable step of a cell of density ρ_c with sound speed and viscosity (c, q): the
/// Lagrangian phase's sound speed with the viscous term on the smallest spacing
/// (cfl_h = cfl · h), the remap's Courant number of each sweep on its own (adv =
/// cfl_advection · |V| over the largest face flux of the sweep) and compression (the
/// volume may not shrink by more than a fraction in a step); DT_NONE without mass.
/// Written as selects of values computed either way, so the row loop vectorises.
#[inline(always)]
pub fn stable_step<R: Real>(
    rho_c: R,
    (cs_c, q_c): (R, R),
    cfl_h: R,
    adv: R,
    flux: [R; 2],
    two_d: bool,
    div: R,
) -> R {
    let none = R::of(DT_NONE as f64);
    let ce = (cs_c * cs_c + R::of(2.0) * q_c / rho_c).sqrt();
    let mut dt = if ce > R::ZERO {
        none.min(cfl_h / ce)
    } else {
        none
    };
    dt = if flux[0] > R::ZERO {
        dt.min(adv / flux[0])
    } else {
        dt
    };
    dt = if two_d && flux[1] > R::ZERO {
        dt.min(adv / flux[1])
    } else {
        dt
    };
    dt = if div < R::ZERO {
        dt.min(R::of(DT_DIV_SAFE as f64) / (-div))
    } else {
        dt
    };
    if rho_c > R::ZERO {
        dt
    } else {
        none
    }
}

/// The reduction's order: a NaN cell wins over any dt, then the smaller dt, then the
/// smaller cell index (so the result does not depend on the order of the cells).
#[inline(always)]
pub(crate) fn better<R: Real>(a: (R, u32, bool), b: (R, u32, bool)) -> bool {
    if a.2 != b.2 {
        return a.2;
    }
    if a.2 {
        return a.1 < b.1;
    }
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// One fluid without void or skipped tiles: `eos_q_dt` a row at a time, in loops the
/// compiler vectorises (the EOS of every cell; q and the stable step of the interior
/// cells; the ghosts' q per cell, `q_cell`), then the row's reduction. The same
/// arithmetic as the per-cell path, its branches written as selects of values computed
/// either way.
fn eos_q_dt_pure<R: Real>(
    l: &Layout,
    prm: &Params,
    mat: &MaterialParams,
    with_q: bool,
    [dt_cols, dt_rows]: [std::ops::Range<usize>; 2],
    ff: &EosQDt<R>,
) -> (R, u32, bool) {
    let (pm_w, cs_w, q_w) = (ff.pm.writer(), ff.cs.writer(), ff.q.writer());
    let (vf, rho, e): (&[R], &[R], &[R]) = (ff.vf, ff.rho, ff.e);
    let (ux, uy): (&[R], &[R]) = (ff.ux, ff.uy);
    let w = l.w;
    // By column: face areas, volume, the advective bound's numerator.
    let ax: Vec<R> = (0..=w).map(|i| R::of(l.area_x(i) as f64)).collect();
    let ay: Vec<R> = (0..w).map(|i| R::of(l.area_y(i) as f64)).collect();
    let vol: Vec<R> = (0..w).map(|i| R::of(l.volume(i) as f64)).collect();
    let adv: Vec<R> = (0..w)
        .map(|i| R::of(prm.cfl_advection as f64) * R::of(l.volume(i) as f64).abs())
        .collect();
    let rule = CellRule {
        vf_min: R::of(prm.vf_min as f64),
        cq: R::of(prm.q_quad as f64),
        cl: R::of(prm.q_lin as f64),
        len: R::of(l.q_length() as f64),
        cfl_h: R::of(prm.cfl as f64) * R::of(if l.dim > 1 { l.dx.min(l.dy) } else { l.dx } as f64),
        two_d: l.dim > 1,
    };
    let none = (R::of(DT_NONE as f64), u32::MAX, false);
    let (i0, i1) = (GHOST, GHOST + l.nx);
    (0..l.h - 1)
        .into_par_iter()
        .map(|j| {
            let row = l.idx(0, j);
            let n = w - 1;
            // SAFETY: one task per row; the row's entries are touched only here.
            let (pm, cs, q) =
                unsafe { (pm_w.slice(row, n), cs_w.slice(row, n), q_w.slice(row, n)) };
            eos_row(
                mat,
                rule.vf_min,
                (&vf[row..], &rho[row..], &e[row..]),
                pm,
                cs,
            );
            let interior_row = j >= GHOST && j < GHOST + l.ny;
            let mut best = none;
            if interior_row {
                let c = row + i0;
                let m = i1 - i0;
                let mut dt = vec![R::ZERO; m];
                let f = match (with_q, rule.two_d) {
                    (true, true) => interior_cells::<R, true, true>,
                    (true, false) => interior_cells::<R, true, false>,
                    (false, true) => interior_cells::<R, false, true>,
                    (false, false) => interior_cells::<R, false, false>,
                };
                f(
                    &rule,
                    (&ax[i0..], &ax[i0 + 1..], &ay[i0..], &vol[i0..], &adv[i0..]),
                    (&vf[c..], &rho[c..], &e[c..]),
                    [&ux[c..], &ux[c + 1..], &ux[c + w..], &ux[c + w + 1..]],
                    [&uy[c..], &uy[c + 1..], &uy[c + w..], &uy[c + w + 1..]],
                    &cs[i0..i1],
                    &mut q[i0..i1],
                    &mut dt,
                );
                // (Only the cells that may set dt: every interior cell, or a block's own.)
                let ks = dt_cols.start.max(i0) - i0..dt_cols.end.min(i1) - i0;
                for k in ks.filter(|_| dt_rows.contains(&j)) {
                    let cand = if dt[k] < R::ZERO {
                        (R::ZERO, (c + k) as u32, true)
                    } else {
                        (dt[k], (c + k) as u32, false)
                    };
                    if better(cand, best) {
                        best = cand;
                    }
                }
            }
            // The ghosts' viscosity: their mirror/copy source's kinematics (q_cell).
            for i in (0..n).filter(|&i| !interior_row || i < i0 || i >= i1) {
                q[i] = if with_q {
                    q_cell(l, prm, (ff.vf, ff.rho), (ff.ux, ff.uy), cs[i], i, j)
                } else {
                    R::ZERO
                };
            }
            best
        })
        .reduce(|| none, |a, b| if better(b, a) { b } else { a })
}

/// What the cells of `eos_q_dt_pure` share.
struct CellRule<R> {
    vf_min: R,
    cq: R,
    cl: R,
    len: R,
    /// cfl · the smallest spacing.
    cfl_h: R,
    two_d: bool,
}

/// `eos_cell` of one fluid along a row: each cell's pressure and sound speed, with the
/// EOS kind a constant of the loop (chosen per kind: inside the loop the chain of kinds
/// keeps it from vectorising).
fn eos_row<R: Real>(
    mat: &MaterialParams,
    vf_min: R,
    state: (&[R], &[R], &[R]),
    pm: &mut [R],
    cs: &mut [R],
) {
    match mat.eos_kind {
        EOS_IDEAL_GAS => eos_row_of::<R, EOS_IDEAL_GAS>(mat, vf_min, state, pm, cs),
        EOS_MIE_GRUNEISEN => eos_row_of::<R, EOS_MIE_GRUNEISEN>(mat, vf_min, state, pm, cs),
        _ => eos_row_of::<R, EOS_POLYNOMIAL>(mat, vf_min, state, pm, cs),
    }
}

row_fn! {
fn eos_row_of[R: Real, const KIND: u32][R, KIND](
    mat: &MaterialParams,
    vf_min: R,
    state: (&[R], &[R], &[R]),
    pm: &mut [R],
    cs: &mut [R],
) {
    let (vf, rho, e) = state;
    let m = &MaterialParams {
        eos_kind: KIND,
        ..*mat
    };
    let n = pm.len();
    let (rho, e, cs) = (&rho[..n], &e[..n], &mut cs[..n]);
    // The fraction is the constant 1 (passes::Row::constant), so the material is present
    // in every cell or in none (a select per cell keeps the loop from vectorising).
    if R::ONE <= vf_min {
        pm.fill(R::ZERO);
        cs.fill(R::ZERO);
        return;
    }
    debug_assert!(vf[..n].iter().all(|&x| x == R::ONE));
    for k in 0..n {
        let p = eos_pressure(m, rho[k], e[k]);
        let c2 = eos_sound_speed2(m, rho[k], e[k], p);
        pm[k] = p;
        cs[k] = R::ZERO.max(c2).sqrt();
    }
}
}

row_fn! {
/// The interior cells of a row: q (`q_cell` with the cell its own source) and the
/// candidate step (`dt_cell`; −1 where its state is not finite). `geo`: area_x at the low
/// and high faces, area_y, volume and cfl_advection·|V| from the first cell; `state`: vf,
/// ρ, e; `ux`, `uy`: the corner nodes (i, j), (i+1, j), (i, j+1), (i+1, j+1).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn interior_cells[R: Real, const WITH_Q: bool, const TWO_D: bool][R, WITH_Q, TWO_D](
    k: &CellRule<R>,
    geo: (&[R], &[R], &[R], &[R], &[R]),
    state: (&[R], &[R], &[R]),
    ux: [&[R]; 4],
    uy: [&[R]; 4],
    cs: &[R],
    q: &mut [R],
    dt: &mut [R],
) {
    let n = q.len();
    let (ax_lo, ax_hi, ay, vol, adv) = (
        &geo.0[..n],
        &geo.1[..n],
        &geo.2[..n],
        &geo.3[..n],
        &geo.4[..n],
    );
    let (vf, rho, e, cs) = (&state.0[..n], &state.1[..n], &state.2[..n], &cs[..n]);
    let (ux, uy) = (ux.map(|x| &x[..n]), uy.map(|x| &x[..n]));
    let dt = &mut dt[..n];
    for c in 0..n {
        let (u4, v4) = (ux.map(|x| x[c]), uy.map(|x| x[c]));
        let fv = face_velocities_of(u4, v4);
        let g = [ax_lo[c], ax_hi[c], ay[c], vol[c]];
        let div = divergence_of(g, fv);
        let rho_c = R::ZERO + vf[c] * rho[c];
        // q_cell: the cell is its own source, not an open ghost.
        let qv = q_value(rho_c, div, cs[c], (k.cq, k.cl, k.len));
        let q_c = if WITH_Q && div < R::ZERO { qv } else { R::ZERO };
        q[c] = q_c;
        // dt_cell.
        let usum = (ux[0][c] + ux[1][c] + ux[2][c] + ux[3][c])
            + (uy[0][c] + uy[1][c] + uy[2][c] + uy[3][c]);
        // (`&`, not `&&`: no branch in the loop.)
        let finite = e[c].is_finite()
            & rho[c].is_finite()
            & rho_c.is_finite()
            & cs[c].is_finite()
            & q_c.is_finite()
            & usum.is_finite();
        let flux = advection_fluxes_of(g, fv);
        let d = stable_step(rho_c, (cs[c], q_c), k.cfl_h, adv[c], flux, TWO_D, div);
        // A state that is not finite is marked by a negative step (every step is ≥ 0).
        dt[c] = if finite { d } else { -R::ONE };
    }
}
}

/// Pass `eos_q_dt`: on every cell (ghosts too) of a live tile the material pressures and
/// sound speed (`eos_cell`) and the artificial viscosity (`q_cell`, when the deck has one),
/// then every interior cell's stable step from them, reduced to (dt_min, controlling cell,
/// NaN seen). One sweep reads each cell's state once for all three. A quiet tile's cells
/// (cpu/tiles.rs) give the values of an all-zero state without a read: cs = q = 0, what
/// the arrays hold there, and no stable step (DT_NONE: no mass).
pub fn eos_q_dt<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    with_q: bool,
    dt_cells: Option<[std::ops::Range<usize>; 2]>,
    fv: EosQDt<R>,
) -> (R, u32, bool) {
    let ff = &fv;
    let every = [GHOST..GHOST + l.nx, GHOST..GHOST + l.ny];
    let [dt_cols, dt_rows] = dt_cells.unwrap_or(every);
    if l.pure1 && !l.strength && !tiles.enabled && super::row_loops() {
        return eos_q_dt_pure(l, prm, &mats[0], with_q, [dt_cols, dt_rows], ff);
    }
    let (pm, cs, q) = (ff.pm.writer(), ff.cs.writer(), ff.q.writer());
    let none = (R::of(DT_NONE as f64), u32::MAX, false);
    (0..l.h - 1)
        .into_par_iter()
        .map(|j| {
            let mut best = none;
            let row_live = tiles.row_live(j);
            // (Only the rows that may set dt: every interior row, or a block's own.)
            let interior_row = dt_rows.contains(&j);
            for i in 0..l.w - 1 {
                let c = l.idx(i, j);
                let mut cell = (R::ZERO, R::ZERO);
                let live = row_live && tiles.live(i, j);
                if live {
                    let cs_c = eos_cell(l, prm, mats, (ff.vf, ff.rho, ff.e, ff.sv), pm, c);
                    cs.set(c, cs_c);
                    let mut q_c = R::ZERO;
                    if with_q {
                        q_c = q_cell(l, prm, (ff.vf, ff.rho), (ff.ux, ff.uy), cs_c, i, j);
                    }
                    q.set(c, q_c);
                    cell = (cs_c, q_c);
                }
                if interior_row && dt_cols.contains(&i) {
                    let cand = if !live {
                        // A quiet cell and its corner nodes hold +0 (cpu/tiles.rs): no
                        // mass, so `dt_cell` gives DT_NONE; without the reads.
                        (R::of(DT_NONE as f64), c as u32, false)
                    } else {
                        match dt_cell(l, prm, ff, cell, i, j) {
                            None => (R::ZERO, c as u32, true),
                            Some(dt) => (dt, c as u32, false),
                        }
                    };
                    if better(cand, best) {
                        best = cand;
                    }
                }
            }
            best
        })
        .reduce(|| none, |a, b| if better(b, a) { b } else { a })
}

/// Turn the reduced CFL step into this step's dt (control-block logic of dt_finalize).
pub fn dt_finalize<R: Real>(
    prm: &Params,
    ctrl: &mut CpuControl<R>,
    (dt_cfl, cell, nan): (R, u32, bool),
    v: DtFinalize<R>,
) {
    if ctrl.running == 0 {
        return;
    }
    if ctrl.vol_err != u32::MAX {
        ctrl.error = ERR_VOLUME;
        ctrl.error_cell = ctrl.vol_err;
        ctrl.running = 0;
        ctrl.dt = R::ZERO;
        return;
    }
    if nan {
        ctrl.error = ERR_NAN;
        ctrl.error_cell = cell;
        ctrl.running = 0;
        ctrl.dt = R::ZERO;
        return;
    }
    ctrl.dt_cell = cell;
    if (cell as usize) < v.cs.len() {
        ctrl.dt_cs = v.cs[cell as usize];
        ctrl.dt_q = v.q[cell as usize];
    }
    let mut dt;
    if ctrl.step == 0 {
        let first = R::of(prm.dt_initial as f64);
        dt = if first > R::ZERO {
            first.min(dt_cfl)
        } else {
            R::of(DT_FIRST_FRACTION as f64) * dt_cfl
        };
    } else {
        dt = dt_cfl.min(R::of(prm.growth as f64) * ctrl.dt_prev);
    }
    dt = dt.min(R::of(prm.dt_max as f64));
    let remaining = ctrl.t_stop - ctrl.t;
    // Within a millionth of a step of the stop time: arrived.
    if remaining <= R::of(1e-6) * dt {
        ctrl.running = 0;
        ctrl.dt = R::ZERO;
        return;
    }
    if dt < R::of(prm.dt_min as f64) {
        ctrl.error = ERR_DT_MIN;
        ctrl.error_cell = cell;
        ctrl.running = 0;
        ctrl.dt = R::ZERO;
        return;
    }
    ctrl.dt_full = dt;
    ctrl.dt = dt.min(remaining);
}

/// End of step: t += dt (Kahan-compensated, so long runs in f32 keep their clock), step += 1.
pub fn advance<R: Real>(ctrl: &mut CpuControl<R>) {
    if ctrl.running == 0 {
        return;
    }
    let y = ctrl.dt - ctrl.t_comp;
    let t = ctrl.t + y;
    ctrl.t_comp = (t - ctrl.t) - y;
    ctrl.t = t;
    // The next step grows from the uncut dt: a step cut short at an output time is not a
    // stability limit. Growing from it cost ~7 steps per output time (×1.1 per step) and
    // turned the f32 clock's round-off (1e-8 s at t = 0.05) into a 5e-5 relative change of
    // every later step; the GPU and CPU then parted by 1e-4 on the two-gas tube.
    ctrl.dt_prev = ctrl.dt_full;
    ctrl.step += 1;
}
