//! `flux_calc` pass (shaders/flux_calc.wgsl): face volume fluxes of this step,
//! F = dt A_f ū_f with ū the face average of (uⁿ + uⁿ⁺¹)/2 (method notes §2.1, 3.5). The
//! same numbers give the corrector's ΔV, so PdV work and remap agree.

use super::par_rows;
use super::tiles::Tiles;
use super::view::FluxCalc;
use crate::layout::{Layout, GHOST};
use crate::real::Real;

pub fn flux_calc<R: Real>(l: &Layout, tiles: &Tiles, dt: R, v: FluxCalc<R>) {
    let (fx, fy) = (v.vflux_x.writer(), v.vflux_y.writer());
    let quarter = R::of(0.25);
    let (u0, u1, v0, v1) = (v.ux, v.ux1, v.uy, v.uy1);
    par_rows(GHOST, GHOST + l.ny + 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx + 1 {
            if !tiles.live(i, j) {
                continue;
            }
            let n = l.idx(i, j);
            if j < GHOST + l.ny {
                let s = u0[n] + u1[n] + u0[n + l.w] + u1[n + l.w];
                fx.set(n, dt * R::of(l.area_x(i) as f64) * quarter * s);
            }
            if l.dim > 1 && i < GHOST + l.nx {
                let s = v0[n] + v1[n] + v0[n + 1] + v1[n + 1];
                fy.set(n, dt * R::of(l.area_y(i) as f64) * quarter * s);
            }
        }
    });
}
