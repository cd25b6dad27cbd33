//! `accelerate` pass (shaders/accelerate.wgsl): compatible corner forces from σ = −(p+q) I
//! at the half step (algorithms.md 1.4, axisymmetric 3.3 with its hoop term) and the nodal
//! velocity update uⁿ⁺¹ = uⁿ + dt ΣF/m_n, then the velocity boundary conditions.
//! Nodal mass m_n = ¼ Σ M_c over the 4 cells around the node (ghosts by the boundary rule).

use super::common::apply_node_bc;
use super::{par_rows, Fields};
use crate::real::Real;
use crate::state::{Layout, Params, GHOST};

/// Cell (p+q) and |mass| for the corner force and the nodal mass.
#[inline(always)]
pub fn cell_load<R: Real>(l: &Layout, f: &Fields<R>, i: usize, j: usize) -> (R, R) {
    let c = l.idx(i, j);
    let mut rho_c = R::ZERO;
    for m in 0..l.nmat {
        rho_c += f.vf[0][m * l.n + c] * f.rho[0][m * l.n + c];
    }
    (f.p_half[c] + f.q[c], rho_c * R::of(l.mass_volume(i) as f64))
}

pub fn accelerate<R: Real>(l: &Layout, prm: &Params, f: &mut Fields<R>) {
    let ff: &Fields<R> = f;
    let (ux1, uy1) = (ff.ux[1].writer(), ff.uy[1].writer());
    let dt = ff.ctrl.dt;
    let t = ff.ctrl.t.f64() as f32;
    let half = R::of(0.5);
    let inv2dx = half / R::of(l.dx as f64);
    let inv2dy = half / R::of(l.dy as f64);
    // V_c/(4 r_c) = (π/2) Δr Δz: the hoop part of the radial corner force (algorithms.md 3.3).
    let hoop = if l.axisymmetric {
        R::of((0.25 * crate::state::TWO_PI * l.dx * l.dy) as f64)
    } else {
        R::ZERO
    };
    let m_min = R::of(prm.node_mass_min as f64);
    par_rows(GHOST, GHOST + l.ny + 1, |j| {
        for i in GHOST..GHOST + l.nx + 1 {
            let n = l.idx(i, j);
            // The 4 cells, with the node's offsets a (x) and b (y) as seen from each cell.
            let (p00, m00) = cell_load(l, ff, i - 1, j - 1); // a = +1, b = +1
            let (p10, m10) = cell_load(l, ff, i, j - 1); // a = −1, b = +1
            let (p01, m01) = cell_load(l, ff, i - 1, j); // a = +1, b = −1
            let (p11, m11) = cell_load(l, ff, i, j); // a = −1, b = −1
            let v_lo = R::of(l.volume(i - 1) as f64);
            let v_hi = R::of(l.volume(i) as f64);
            let fx = (p00 + p01) * (v_lo * inv2dx + hoop) + (p10 + p11) * (hoop - v_hi * inv2dx);
            // The axial force is even under the axis mirror, so it takes |V| (ghost cells
            // across the axis have negative signed volume); the radial force is odd and
            // keeps the sign, which makes it vanish on the axis.
            let (a_lo, a_hi) = (
                R::of(l.mass_volume(i - 1) as f64),
                R::of(l.mass_volume(i) as f64),
            );
            let fy = (p00 * a_lo + p10 * a_hi - p01 * a_lo - p11 * a_hi) * inv2dy;
            let mass = R::of(0.25) * (m00 + m10 + m01 + m11);
            let (mut ux, mut uy) = (R::ZERO, R::ZERO);
            if mass > m_min {
                ux = ff.ux[0][n] + dt * fx / mass;
                uy = ff.uy[0][n] + dt * fy / mass;
            }
            apply_node_bc(l, prm, t, i, j, &mut ux, &mut uy);
            ux1.set(n, ux);
            uy1.set(n, uy);
        }
    });
}
