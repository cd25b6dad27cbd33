//! Cell kinematics from node velocities (twin: `shaders/model/kinematics.wgsl`).

use super::Field;
use crate::layout::Layout;
use crate::real::Real;

/// Face-average normal velocities of cell (i, j) from its 4 corner nodes: [u_lo, u_hi, v_lo,
/// v_hi] on the low and high x faces and the low and high y faces.
#[inline(always)]
fn face_velocities<R: Real, F: Field<R> + ?Sized>(
    l: &Layout,
    ux: &F,
    uy: &F,
    i: usize,
    j: usize,
) -> [R; 4] {
    let n00 = l.idx(i, j);
    let n10 = n00 + 1;
    let n01 = n00 + l.w;
    let n11 = n01 + 1;
    let half = R::of(0.5);
    [
        half * (ux[n00] + ux[n01]),
        half * (ux[n10] + ux[n11]),
        half * (uy[n00] + uy[n10]),
        half * (uy[n01] + uy[n11]),
    ]
}

/// Cell volume change rate ΔV/(V dt) = Σ_faces ±A ū / V from node velocities: the flux form
/// that equals tr D exactly (method notes §1.6 (iii), 3.3), so q, ΔV and the work agree.
#[inline(always)]
pub fn divergence<R: Real, F: Field<R> + ?Sized>(
    l: &Layout,
    ux: &F,
    uy: &F,
    i: usize,
    j: usize,
) -> R {
    let ax_lo = R::of(l.area_x(i) as f64);
    let ax_hi = R::of(l.area_x(i + 1) as f64);
    let ay = R::of(l.area_y(i) as f64);
    let [u_lo, u_hi, v_lo, v_hi] = face_velocities(l, ux, uy, i, j);
    (ax_hi * u_hi - ax_lo * u_lo + ay * (v_hi - v_lo)) / R::of(l.volume(i) as f64)
}

/// Advective face fluxes of cell (i, j), one per sweep direction: the largest face
/// volume-flux rate |A_f ū_f| [m³/s, or m²/s in 1D] of the cell's two faces across that
/// direction, ū_f the face average of the node velocities as in `divergence`. dt times a
/// flux over the cell volume is the Courant number F/V that `flux_calc` will hand that sweep
/// if the velocity holds (method notes §5: the advective bound of the time step, taken as
/// cfl_advection · V / flux, one division like the sound bound).
#[inline(always)]
pub fn advection_fluxes<R: Real, F: Field<R> + ?Sized>(
    l: &Layout,
    ux: &F,
    uy: &F,
    i: usize,
    j: usize,
) -> [R; 2] {
    let ax_lo = R::of(l.area_x(i) as f64);
    let ax_hi = R::of(l.area_x(i + 1) as f64);
    let ay = R::of(l.area_y(i) as f64);
    let [u_lo, u_hi, v_lo, v_hi] = face_velocities(l, ux, uy, i, j);
    [
        (ax_lo * u_lo).abs().max((ax_hi * u_hi).abs()),
        ay.abs() * v_lo.abs().max(v_hi.abs()),
    ]
}

/// Velocity gradient of cell (i, j) at the cell centre from its 4 corner velocities of
/// (ux, uy) (method notes §1.4 / 3.3): [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y, D_θθ] with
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
pub fn corners_mid<R: Real, F: Field<R> + ?Sized>(l: &Layout, u0: &F, u1: &F, c: usize) -> [R; 4] {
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
