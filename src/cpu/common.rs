//! Helpers shared by several passes (twins of the functions in `shaders/common.wgsl`).

use super::Buf;
use crate::real::Real;
use crate::state::{Layout, Params, BC_TRANSMIT, BC_WALL};

/// Van Leer-limited, Courant-aware face value (algorithms.md 2.3, CloverLeaf advec_cell):
/// φ_face = φ_D + sign(Δdn)(1−σ) min(|Δup|, |Δdn|, [(1+σ)|Δup| + (2−σ)|Δdn|]/6) where the
/// upwind and downwind differences have the same sign, else the donor value.
#[inline(always)]
pub fn limited_face<R: Real>(phi_u: R, phi_d: R, phi_w: R, sigma: R) -> R {
    let dup = phi_d - phi_u;
    let ddn = phi_w - phi_d;
    if dup * ddn > R::ZERO {
        let adup = dup.abs();
        let addn = ddn.abs();
        let third = ((R::ONE + sigma) * adup + (R::of(2.0) - sigma) * addn) / R::of(6.0);
        phi_d + ddn.signum0() * (R::ONE - sigma) * adup.min(addn).min(third)
    } else {
        phi_d
    }
}

/// Mixed-cell volume partition (algorithms.md 9.2): the relative volume change r_m = ΔV_m/V_m
/// of each material for a cell relative change dvr = ΔV/V.
/// - No void in the cell: equal strain rate, r_m = dvr (closure A).
/// - Void present, compression: the void closes first; materials take the rest by volume.
/// - Void present, expansion: a material in compression expands at most to p = 0
///   (r ≤ p_m/K_m, K_m = ρ_m c_m²); one at p ≤ 0 keeps its volume; the void takes the rest.
///
/// Returns whether the cell held void.
#[inline(always)]
pub fn volume_split<R: Real>(
    nmat: usize,
    vf: &[R],
    pm: &[R],
    km: &[R],
    dvr: R,
    vf_min: R,
    r: &mut [R],
) -> bool {
    let mut fmat = R::ZERO;
    for m in 0..nmat {
        fmat += vf[m];
    }
    let fvoid = R::ONE - fmat;
    if fvoid <= vf_min || fmat <= R::ZERO {
        for rm in r.iter_mut().take(nmat) {
            *rm = dvr;
        }
        return false;
    }
    if dvr < R::ZERO {
        let dv_void = dvr.max(-fvoid);
        let rest = (dvr - dv_void) / fmat;
        for rm in r.iter_mut().take(nmat) {
            *rm = rest;
        }
    } else {
        let share = dvr / fmat;
        for m in 0..nmat {
            r[m] = if pm[m] > R::ZERO && km[m] > R::ZERO {
                share.min(pm[m] / km[m])
            } else {
                R::ZERO
            };
        }
    }
    true
}

/// Cell volume change rate ΔV/(V dt) = Σ_faces ±A ū / V from node velocities: the flux form
/// that equals tr D exactly (algorithms.md 1.6 (iii), 3.3), so q, ΔV and the work agree.
#[inline(always)]
pub fn divergence<R: Real>(l: &Layout, ux: &Buf<R>, uy: &Buf<R>, i: usize, j: usize) -> R {
    let n00 = l.idx(i, j);
    let n10 = n00 + 1;
    let n01 = n00 + l.w;
    let n11 = n01 + 1;
    let half = R::of(0.5);
    let ax_lo = R::of(l.area_x(i) as f64);
    let ax_hi = R::of(l.area_x(i + 1) as f64);
    let ay = R::of(l.area_y(i) as f64);
    let u_lo = half * (ux[n00] + ux[n01]);
    let u_hi = half * (ux[n10] + ux[n11]);
    let v_lo = half * (uy[n00] + uy[n10]);
    let v_hi = half * (uy[n01] + uy[n11]);
    (ax_hi * u_hi - ax_lo * u_lo + ay * (v_hi - v_lo)) / R::of(l.volume(i) as f64)
}

/// Apply the velocity boundary conditions to node (i, j): the normal component on a wall or
/// axis is 0, on a velocity boundary the prescribed value; a transmitting side is free.
/// A 1D grid has symmetry walls in y, so u_y = 0 there.
#[inline(always)]
pub fn apply_node_bc<R: Real>(
    l: &Layout,
    prm: &Params,
    t: f32,
    i: usize,
    j: usize,
    ux: &mut R,
    uy: &mut R,
) {
    let g = crate::state::GHOST;
    if i == g && prm.bc_kind[0] != BC_TRANSMIT {
        *ux = R::of(prm.bc_normal_velocity(0, t) as f64);
    }
    if i == g + l.nx && prm.bc_kind[1] != BC_TRANSMIT {
        *ux = R::of(prm.bc_normal_velocity(1, t) as f64);
    }
    if l.dim == 1 {
        *uy = R::ZERO;
        return;
    }
    if j == g && prm.bc_kind[2] != BC_TRANSMIT {
        *uy = R::of(prm.bc_normal_velocity(2, t) as f64);
    }
    if j == g + l.ny && prm.bc_kind[3] != BC_TRANSMIT {
        *uy = R::of(prm.bc_normal_velocity(3, t) as f64);
    }
    let _ = BC_WALL;
}

/// Velocity gradient of cell (i, j) at the cell centre from its 4 corner velocities of
/// (ux, uy) (algorithms.md 1.4 / 3.3): [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y, D_θθ] with
/// D_θθ = ū_r / r_c in axisymmetry (0 in plane strain).
#[inline(always)]
pub fn velocity_gradient<R: Real>(l: &Layout, ux: &[R; 4], uy: &[R; 4], i: usize) -> [R; 5] {
    // corners: 0 = (i, j), 1 = (i+1, j), 2 = (i, j+1), 3 = (i+1, j+1)
    let half = R::of(0.5);
    let inv2dx = half / R::of(l.dx as f64);
    let inv2dy = half / R::of(l.dy as f64);
    let dudx = (ux[1] + ux[3] - ux[0] - ux[2]) * inv2dx;
    let dudy = (ux[2] + ux[3] - ux[0] - ux[1]) * inv2dy;
    let dvdx = (uy[1] + uy[3] - uy[0] - uy[2]) * inv2dx;
    let dvdy = (uy[2] + uy[3] - uy[0] - uy[1]) * inv2dy;
    let hoop = if l.axisymmetric {
        R::of(0.25) * (ux[0] + ux[1] + ux[2] + ux[3]) / R::of(l.x_cell(i) as f64)
    } else {
        R::ZERO
    };
    [dudx, dudy, dvdx, dvdy, hoop]
}

/// Corner velocities of cell c as the time-centred ū = (uⁿ + uⁿ⁺¹)/2.
#[inline(always)]
pub fn corners_mid<R: Real>(l: &Layout, u0: &Buf<R>, u1: &Buf<R>, c: usize) -> [R; 4] {
    let half = R::of(0.5);
    let n = [c, c + 1, c + l.w, c + l.w + 1];
    [
        half * (u0[n[0]] + u1[n[0]]),
        half * (u0[n[1]] + u1[n[1]]),
        half * (u0[n[2]] + u1[n[2]]),
        half * (u0[n[3]] + u1[n[3]]),
    ]
}

/// Deviatoric power s:D per unit volume, s_zz (hoop) = −(s_xx + s_yy).
#[inline(always)]
pub fn deviatoric_power<R: Real>(sxx: R, syy: R, sxy: R, g: &[R; 5]) -> R {
    let szz = -(sxx + syy);
    sxx * g[0] + syy * g[3] + szz * g[4] + sxy * (g[1] + g[2])
}
