//! `advect_mom` passes (shaders/advect_mom.wgsl): momentum remap on the dual (node) mesh,
//! CloverLeaf advec_mom (algorithms.md 2.4), with DeBar's kinetic-energy defect recorded
//! per node for `ke_fix` (algorithms.md 1.6).
//! - `advect_mom_mass`: node mass after the sweep (¼ Σ post-sweep cell masses) and before it
//!   (after − in + out through the dual faces).
//! - `advect_mom`: limited donor velocity on each dual face, momentum update, boundary
//!   conditions, KE defect.

use super::common::{apply_node_bc, limited_face};
use super::{par_rows, Fields};
use crate::real::Real;
use crate::state::{Layout, Params, GHOST};

/// Node mass flux through the dual face between node (i,j) and its +dir neighbour: the
/// average of the 4 cell-face mass fluxes around it.
#[inline(always)]
pub fn node_flux<R: Real>(l: &Layout, f: &Fields<R>, dir: usize, i: usize, j: usize) -> R {
    let c = l.idx(i, j);
    let q = R::of(0.25);
    if dir == 0 {
        q * (f.mflux[c - l.w] + f.mflux[c] + f.mflux[c - l.w + 1] + f.mflux[c + 1])
    } else {
        q * (f.mflux[c - 1] + f.mflux[c] + f.mflux[c - 1 + l.w] + f.mflux[c + l.w])
    }
}

pub fn advect_mom_mass<R: Real>(l: &Layout, f: &mut Fields<R>, dir: usize) {
    let ff: &Fields<R> = f;
    let (pre, post) = (ff.nm_pre.writer(), ff.nm_post.writer());
    let (i0, i1, j0, j1) = if dir == 0 {
        (GHOST - 1, GHOST + l.nx + 2, GHOST, GHOST + l.ny + 1)
    } else {
        (GHOST, GHOST + l.nx + 1, GHOST - 1, GHOST + l.ny + 2)
    };
    let s = if dir == 0 { 1 } else { l.w };
    let q = R::of(0.25);
    par_rows(j0, j1, |j| {
        for i in i0..i1 {
            let n = l.idx(i, j);
            let mp = &ff.mpost;
            let m_post = q * (mp[n - l.w - 1] + mp[n - l.w] + mp[n - 1] + mp[n]);
            let (bi, bj) = if dir == 0 { (i - 1, j) } else { (i, j - 1) };
            let f_in = node_flux(l, ff, dir, bi, bj);
            let f_out = node_flux(l, ff, dir, i, j);
            post.set(n, m_post);
            pre.set(n, m_post - f_in + f_out);
            let _ = s;
        }
    });
}

/// Advected velocity component on the dual face between nodes k and k+s (flux nf ≥ 0 means
/// mass moves towards k+s).
#[inline(always)]
fn face_velocity<R: Real>(u: &[R], pre: &[R], k: usize, s: usize, nf: R) -> R {
    let (d, up, w) = if nf >= R::ZERO {
        (k, k - s, k + s)
    } else {
        (k + s, k + 2 * s, k)
    };
    let sigma = if pre[d] > R::ZERO {
        (nf.abs() / pre[d]).min(R::ONE)
    } else {
        R::ONE
    };
    limited_face(u[up], u[d], u[w], sigma)
}

#[allow(clippy::too_many_arguments)]
pub fn advect_mom<R: Real>(
    l: &Layout,
    prm: &Params,
    f: &mut Fields<R>,
    dir: usize,
    src: usize,
    dst: usize,
    first: bool,
    ke_fix: bool,
) {
    let ff: &Fields<R> = f;
    let (ox, oy) = (ff.ux[dst].writer(), ff.uy[dst].writer());
    let dke = ff.dke.writer();
    let (ux, uy) = (&ff.ux[src], &ff.uy[src]);
    let t = ff.ctrl.t.f64() as f32;
    let m_min = R::of(prm.node_mass_min as f64);
    let s = if dir == 0 { 1 } else { l.w };
    let half = R::of(0.5);
    par_rows(GHOST, GHOST + l.ny + 1, |j| {
        for i in GHOST..GHOST + l.nx + 1 {
            let n = l.idx(i, j);
            let (bi, bj) = if dir == 0 { (i - 1, j) } else { (i, j - 1) };
            let nf_lo = node_flux(l, ff, dir, bi, bj);
            let nf_hi = node_flux(l, ff, dir, i, j);
            let ulx = face_velocity(ux, &ff.nm_pre, n - s, s, nf_lo);
            let uly = face_velocity(uy, &ff.nm_pre, n - s, s, nf_lo);
            let uhx = face_velocity(ux, &ff.nm_pre, n, s, nf_hi);
            let uhy = face_velocity(uy, &ff.nm_pre, n, s, nf_hi);
            let (m_pre, m_post) = (ff.nm_pre[n], ff.nm_post[n]);
            let (mut vx, mut vy) = (R::ZERO, R::ZERO);
            if m_post > m_min {
                vx = (ux[n] * m_pre + ulx * nf_lo - uhx * nf_hi) / m_post;
                vy = (uy[n] * m_pre + uly * nf_lo - uhy * nf_hi) / m_post;
            }
            apply_node_bc(l, prm, t, i, j, &mut vx, &mut vy);
            ox.set(n, vx);
            oy.set(n, vy);
            if ke_fix {
                let defect = half
                    * (m_pre * (ux[n] * ux[n] + uy[n] * uy[n]) + nf_lo * (ulx * ulx + uly * uly)
                        - nf_hi * (uhx * uhx + uhy * uhy)
                        - m_post * (vx * vx + vy * vy));
                dke.set(n, if first { defect } else { dke.get(n) + defect });
            }
        }
    });
}
