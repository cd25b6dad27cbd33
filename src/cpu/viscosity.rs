//! The viscosity part of the `eos_q_dt` pass (src/cpu/dt.rs; shaders/viscosity.wgsl):
//! artificial viscosity from uⁿ, seed eqs 4.12 (quadratic, von Neumann–Richtmyer) and 4.13
//! (linear, Landshoff): q = ρ [c_Q² (ℓ ε̇_v)² + c_L c ℓ |ε̇_v|] in compression
//! (ε̇_v = tr D < 0), else 0. Every cell including ghosts (their q loads boundary nodes).

use super::Buf;
use crate::layout::{Layout, Params};
use crate::model::boundary::{compute_source, open_ghost};
use crate::model::kinematics::divergence;
use crate::real::Real;

/// q of cell or ghost (i0, j), whose sound speed is `cs_own`. A ghost takes its
/// mirror/copy source's value (cylindrical walls are no mirror planes, so a ghost must not
/// use its own geometry); its own sound speed is its source's, bit for bit, since the halo
/// copied the source's state into it and the EOS is pointwise.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn q_cell<R: Real>(
    l: &Layout,
    prm: &Params,
    (vf, rho): (&Buf<R>, &Buf<R>),
    (ux, uy): (&Buf<R>, &Buf<R>),
    cs_own: R,
    i0: usize,
    j: usize,
) -> R {
    let cq = R::of(prm.q_quad as f64);
    let cl = R::of(prm.q_lin as f64);
    let len = R::of(l.q_length() as f64);
    let (i, sj, _) = compute_source(l, prm, i0, j);
    let c = l.idx(i, sj);
    let div = divergence(l, ux, uy, i, sj);
    let mut rho_c = R::ZERO;
    for m in 0..l.nmat {
        rho_c += vf[m * l.n + c] * rho[m * l.n + c];
    }
    let mut qc = R::ZERO;
    if div < R::ZERO && !open_ghost(l, prm, i0, j) {
        qc = q_value(rho_c, div, cs_own, (cq, cl, len));
    }
    qc
}

/// Seed eqs 4.12–4.13 in compression (div < 0): q = ρ [c_Q² (ℓ div)² + c_L c ℓ |div|],
/// `k` = (c_Q, c_L, ℓ).
#[inline(always)]
pub fn q_value<R: Real>(rho_c: R, div: R, cs: R, k: (R, R, R)) -> R {
    let (cq, cl, len) = k;
    let ld = len * div;
    rho_c * (cq * cq * ld * ld + cl * cs * len * div.abs())
}
