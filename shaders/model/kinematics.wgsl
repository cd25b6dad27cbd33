// Cell kinematics from node velocities: twin of src/model/kinematics.rs.

// Face-average normal velocities [u_lo, u_hi, v_lo, v_hi] (kinematics.rs::face_velocities).
fn face_velocities(u00: vec2<f32>, u10: vec2<f32>, u01: vec2<f32>, u11: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(0.5 * (u00.x + u01.x), 0.5 * (u10.x + u11.x), 0.5 * (u00.y + u10.y), 0.5 * (u01.y + u11.y));
}

// Cell ΔV/(V dt) from its 4 corner velocities in flux form (kinematics.rs::divergence).
fn divergence(i: u32, u00: vec2<f32>, u10: vec2<f32>, u01: vec2<f32>, u11: vec2<f32>) -> f32 {
    let ax_lo = area_x(i);
    let ax_hi = area_x(i + 1u);
    let ay = area_y(i);
    let f = face_velocities(u00, u10, u01, u11);
    return (ax_hi * f.y - ax_lo * f.x + ay * (f.w - f.z)) / volume(i);
}

// Largest face volume flux |A ū| per sweep direction (kinematics.rs::advection_fluxes).
fn advection_fluxes(i: u32, u00: vec2<f32>, u10: vec2<f32>, u01: vec2<f32>, u11: vec2<f32>) -> vec2<f32> {
    let ax_lo = area_x(i);
    let ax_hi = area_x(i + 1u);
    let ay = area_y(i);
    let f = face_velocities(u00, u10, u01, u11);
    return vec2<f32>(max(abs(ax_lo * f.x), abs(ax_hi * f.y)), abs(ay) * max(abs(f.z), abs(f.w)));
}

// [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y] and D_θθ from 4 corner velocities (kinematics.rs::velocity_gradient).
struct Grad { g: vec4<f32>, hoop: f32, };
fn velocity_gradient(i: u32, u00: vec2<f32>, u10: vec2<f32>, u01: vec2<f32>, u11: vec2<f32>) -> Grad {
    let inv2dx = 0.5 / DX;
    let inv2dy = 0.5 / DY;
    var r: Grad;
    r.g = vec4<f32>((u10.x + u11.x - u00.x - u01.x) * inv2dx, (u01.x + u11.x - u00.x - u10.x) * inv2dy,
                    (u10.y + u11.y - u00.y - u01.y) * inv2dx, (u01.y + u11.y - u00.y - u10.y) * inv2dy);
    r.hoop = 0.0;
    if (AXISYM) { r.hoop = 0.25 * (u00.x + u10.x + u01.x + u11.x) / x_cell(i); }
    return r;
}

// s:D per unit volume, s_zz (hoop) = −(s_xx + s_yy) (kinematics.rs::deviatoric_power).
fn deviatoric_power(sxx: f32, syy: f32, sxy: f32, gr: Grad) -> f32 {
    let szz = -(sxx + syy);
    return sxx * gr.g.x + syy * gr.g.w + szz * gr.hoop + sxy * (gr.g.y + gr.g.z);
}
