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
use super::viscosity::q_cell;
use super::CpuControl;
use crate::layout::{
    Layout, Params, DT_DIV_SAFE, DT_FIRST_FRACTION, ERR_DT_MIN, ERR_NAN, ERR_VOLUME, GHOST,
};
use crate::materials::MaterialParams;
use crate::model::kinematics::{advection_fluxes, divergence};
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
    let mut dt = R::of(DT_NONE as f64);
    if rho_c > R::ZERO {
        // Lagrangian phase: sound speed with the viscous term, on the smallest spacing.
        let ce = (cs_c * cs_c + R::of(2.0) * q_c / rho_c).sqrt();
        let h = if l.dim > 1 { l.dx.min(l.dy) } else { l.dx };
        if ce > R::ZERO {
            dt = dt.min(R::of(prm.cfl as f64) * R::of(h as f64) / ce);
        }
        // Remap: the Courant number of each sweep on its own.
        let flux = advection_fluxes(l, ux, uy, i, j);
        let adv = R::of(prm.cfl_advection as f64) * R::of(l.volume(i) as f64).abs();
        if flux[0] > R::ZERO {
            dt = dt.min(adv / flux[0]);
        }
        if l.dim > 1 && flux[1] > R::ZERO {
            dt = dt.min(adv / flux[1]);
        }
        // Compression: the volume may not shrink by more than a fraction in a step.
        let div = divergence(l, ux, uy, i, j);
        if div < R::ZERO {
            dt = dt.min(R::of(DT_DIV_SAFE as f64) / (-div));
        }
    }
    Some(dt)
}

/// The reduction's order: a NaN cell wins over any dt, then the smaller dt, then the
/// smaller cell index (so the result does not depend on the order of the cells).
#[inline(always)]
fn better<R: Real>(a: (R, u32, bool), b: (R, u32, bool)) -> bool {
    if a.2 != b.2 {
        return a.2;
    }
    if a.2 {
        return a.1 < b.1;
    }
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// Pass `eos_q_dt`: on every cell (ghosts too) of a live tile the material pressures and
/// sound speed (`eos_cell`) and the artificial viscosity (`q_cell`, when the deck has one),
/// then every interior cell's stable step from them, reduced to (dt_min, controlling cell,
/// NaN seen). One sweep reads each cell's state once for all three. A quiet tile's cells
/// (cpu/tiles.rs) give the values of an all-zero state, cs = q = 0, without a read: what
/// the arrays hold there.
pub fn eos_q_dt<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    mats: &[MaterialParams],
    with_q: bool,
    fv: EosQDt<R>,
) -> (R, u32, bool) {
    let ff = &fv;
    let (pm, cs, q) = (ff.pm.writer(), ff.cs.writer(), ff.q.writer());
    let none = (R::of(DT_NONE as f64), u32::MAX, false);
    (0..l.h - 1)
        .into_par_iter()
        .map(|j| {
            let mut best = none;
            let row_live = tiles.row_live(j);
            let interior_row = j >= GHOST && j < GHOST + l.ny;
            for i in 0..l.w - 1 {
                let c = l.idx(i, j);
                let mut cell = (R::ZERO, R::ZERO);
                if row_live && tiles.live(i, j) {
                    let cs_c = eos_cell(l, prm, mats, (ff.vf, ff.rho, ff.e, ff.sv), pm, c);
                    cs.set(c, cs_c);
                    let mut q_c = R::ZERO;
                    if with_q {
                        q_c = q_cell(l, prm, (ff.vf, ff.rho), (ff.ux, ff.uy), cs_c, i, j);
                    }
                    q.set(c, q_c);
                    cell = (cs_c, q_c);
                }
                if interior_row && i >= GHOST && i < GHOST + l.nx {
                    let cand = match dt_cell(l, prm, ff, cell, i, j) {
                        None => (R::ZERO, c as u32, true),
                        Some(dt) => (dt, c as u32, false),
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
