//! `ke_fix` pass (shaders/ke_fix.wgsl): DeBar's correction (method notes §1.6). The kinetic
//! energy that the momentum remap removed at each node goes back into the internal energy
//! of the node's cells, by mass: cell c receives Σ_corners δKE_n (M_c/4)/m_n, so the
//! shares of a node sum to its defect and a void cell receives nothing. m_n is the node
//! mass after the last sweep, formed from its cells' post-sweep masses as advect_mom does.

use super::advect_mom::node_mass_post;
use super::par_rows;
use super::tiles::Tiles;
use super::view::KeFix;
use crate::layout::{Layout, Params, GHOST};
use crate::real::Real;

pub fn ke_fix<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, v: KeFix<R>) {
    let e_o = v.e.writer();
    let ff = &v;
    let m_min = R::of(prm.node_mass_min as f64);
    let quarter = R::of(0.25);
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            if ff.mpost[c] <= R::ZERO {
                continue;
            }
            let mut de = R::ZERO;
            for n in [c, c + 1, c + l.w, c + l.w + 1] {
                let m_post = node_mass_post(l, ff.mpost, n);
                if m_post > m_min {
                    de += quarter * ff.dke[n] / m_post;
                }
            }
            for m in 0..l.nmat {
                let k = m * l.n + c;
                if ff.vf[k] > R::ZERO {
                    e_o.set(k, ff.e[k] + de);
                }
            }
        }
    });
}
