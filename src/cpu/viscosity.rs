//! `viscosity` pass (shaders/viscosity.wgsl): artificial viscosity from uⁿ, seed eqs 4.12
//! (quadratic, von Neumann–Richtmyer) and 4.13 (linear, Landshoff):
//! q = ρ [c_Q² (ℓ ε̇_v)² + c_L c ℓ |ε̇_v|] in compression (ε̇_v = tr D < 0), else 0.
//! Every cell including ghosts (their q loads boundary nodes).

use super::par_rows;
use super::tiles::Tiles;
use super::view::Viscosity;
use crate::layout::{Layout, Params};
use crate::model::boundary::{compute_source, open_ghost};
use crate::model::kinematics::divergence;
use crate::real::Real;

pub fn viscosity<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, v: Viscosity<R>) {
    let (vf, rho, cs) = (v.vf, v.rho, v.cs);
    let (ux, uy) = (v.ux, v.uy);
    let q = v.q.writer();
    let cq = R::of(prm.q_quad as f64);
    let cl = R::of(prm.q_lin as f64);
    let len = R::of(l.q_length() as f64);
    par_rows(0, l.h - 1, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i0 in 0..l.w - 1 {
            if !tiles.live(i0, j) {
                continue;
            }
            // Ghost cells take their mirror/copy source's value (cylindrical walls are no
            // mirror planes, so a ghost must not use its own geometry).
            let dst = l.idx(i0, j);
            let (i, sj, _) = compute_source(l, prm, i0, j);
            let c = l.idx(i, sj);
            let div = divergence(l, ux, uy, i, sj);
            let mut rho_c = R::ZERO;
            for m in 0..l.nmat {
                rho_c += vf[m * l.n + c] * rho[m * l.n + c];
            }
            let mut qc = R::ZERO;
            if div < R::ZERO && !open_ghost(l, prm, i0, j) {
                let ld = len * div;
                qc = rho_c * (cq * cq * ld * ld + cl * cs[c] * len * div.abs());
            }
            q.set(dst, qc);
        }
    });
}
