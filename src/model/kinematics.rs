//! Cell kinematics from node velocities (twin: `shaders/model/kinematics.wgsl`).

use super::Field;
use crate::layout::Layout;
use crate::real::Real;

/// Face-average normal velocities of a cell from its 4 corner nodes' (u_x, u_y) in the
/// order (i, j), (i+1, j), (i, j+1), (i+1, j+1): [u_lo, u_hi, v_lo, v_hi] on the low and
/// high x faces and the low and high y faces.
#[inline(always)]
pub fn face_velocities_of<R: Real>(ux: [R; 4], uy: [R; 4]) -> [R; 4] {
    let half = R::of(0.5);
    [
        half * (ux[0] + ux[2]),
        half * (ux[1] + ux[3]),
        half * (uy[0] + uy[1]),
        half * (uy[2] + uy[3]),
    ]
}

/// The column geometry a cell's kinematics use: area_x at its low and high faces, area_y
/// and the volume.
#[inline(always)]
pub fn cell_geometry<R: Real>(l: &Layout, i: usize) -> [R; 4] {
    [
        R::of(l.area_x(i) as f64),
        R::of(l.area_x(i + 1) as f64),
        R::of(l.area_y(i) as f64),
        R::of(l.volume(i) as f64),
    ]
}

/// `divergence` from the face velocities and the column geometry.
#[inline(always)]
pub fn divergence_of<R: Real>(g: [R; 4], fv: [R; 4]) -> R {
    let [ax_lo, ax_hi, ay, vol] = g;
    let [u_lo, u_hi, v_lo, v_hi] = fv;
    (ax_hi * u_hi - ax_lo * u_lo + ay * (v_hi - v_lo)) / vol
}

/// `advection_fluxes` from the face velocities and the column geometry.
#[inline(always)]
pub fn advection_fluxes_of<R: Real>(g: [R; 4], fv: [R; 4]) -> [R; 2] {
    let [ax_lo, ax_hi, ay, _] = g;
    let [u_lo, u_hi, v_lo, v_hi] = fv;
    [
        (ax_lo * u_lo).abs().max((ax_hi * u_hi).abs()),
        ay.abs() * v_lo.abs().max(v_hi.abs()),
    ]
}

/// Face-average normal velocities of cell (i, j) from its 4 corner nodes.
#[inline(always)]
fn face_velocities<R: Real, F: Field<R> + ?Sized>(
    l: &Layout,
    ux: &F,
    uy: &F,
    i: usize,
    j: usize,
) -> [R; 4] {
    let n = l.idx(i, j);
    let c = [n, n + 1, n + l.w, n + l.w + 1];
    face_velocities_of(c.map(|k| ux[k]), c.map(|k| uy[k]))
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
    divergence_of(cell_geometry(l, i), face_velocities(l, ux, uy, i, j))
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
    advection_fluxes_of(cell_geometry(l, i), face_velocities(l, ux, uy, i, j))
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
