//! `flux_calc` pass (shaders/flux_calc.wgsl): face volume fluxes of this step,
//! F = dt A_f ū_f with ū the face average of (uⁿ + uⁿ⁺¹)/2 (method notes §2.1, 3.5). The
//! same numbers give the corrector's ΔV, so PdV work and remap agree.

use super::par_rows;
use super::tiles::Tiles;
use super::view::FluxCalc;
use super::wide::row_fn;
use crate::layout::{Layout, GHOST};
use crate::real::Real;

row_fn! {
/// F = dt · A · ¼ (u0_a + u1_a + u0_b + u1_b) over a run of faces whose nodes are a and b,
/// in a loop the compiler vectorises. Not inlined, so the output is known to overlap
/// nothing.
fn face_fluxes[R: Real][R](dt: R, area: &[R], a: (&[R], &[R]), b: (&[R], &[R]), out: &mut [R]) {
    let n = out.len();
    let quarter = R::of(0.25);
    let (area, a0, a1, b0, b1) = (&area[..n], &a.0[..n], &a.1[..n], &b.0[..n], &b.1[..n]);
    for k in 0..n {
        let s = a0[k] + a1[k] + b0[k] + b1[k];
        out[k] = dt * area[k] * quarter * s;
    }
}
}

pub fn flux_calc<R: Real>(l: &Layout, tiles: &Tiles, dt: R, v: FluxCalc<R>) {
    let (fx, fy) = (v.vflux_x.writer(), v.vflux_y.writer());
    let (u0, u1, v0, v1): (&[R], &[R], &[R], &[R]) = (v.ux, v.ux1, v.uy, v.uy1);
    let ax: Vec<R> = (0..=l.w).map(|i| R::of(l.area_x(i) as f64)).collect();
    let ay: Vec<R> = (0..l.w).map(|i| R::of(l.area_y(i) as f64)).collect();
    par_rows(GHOST, GHOST + l.ny + 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        let mut runs = Vec::new();
        tiles.live_runs(j..=j, &mut runs);
        let row = l.idx(0, j);
        for r in runs {
            let (a, b) = (r.start, r.end);
            let n = row + a;
            // The x face at node (i, j) spans nodes (i, j) and (i, j+1), the y face nodes
            // (i, j) and (i+1, j).
            if j < GHOST + l.ny {
                // SAFETY: one task per row; these entries are touched only here.
                let out = unsafe { fx.slice(n, b - a) };
                let up = n + l.w;
                face_fluxes(
                    dt,
                    &ax[a..],
                    (&u0[n..], &u1[n..]),
                    (&u0[up..], &u1[up..]),
                    out,
                );
            }
            let b = b.min(GHOST + l.nx);
            if l.dim > 1 && b > a {
                // SAFETY: as above.
                let out = unsafe { fy.slice(n, b - a) };
                face_fluxes(
                    dt,
                    &ay[a..],
                    (&v0[n..], &v1[n..]),
                    (&v0[n + 1..], &v1[n + 1..]),
                    out,
                );
            }
        }
    });
}
