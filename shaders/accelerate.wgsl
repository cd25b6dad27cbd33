// accelerate pass: twin of src/cpu/accelerate.rs (compatible corner forces, algorithms.md
// 1.4 and 3.3; u^{n+1} = u^n + dt ΣF/m_n; velocity boundary conditions).

// (p + q, |mass|) of cell (i, j).
fn cell_load(i: u32, j: u32) -> vec2<f32> {
    let c = idx(i, j);
    var rho_c = 0.0;
    for (var m = 0u; m < NMAT; m++) { rho_c += vf[m * N + c] * rho[m * N + c]; }
    return vec2<f32>(p_half[c] + q[c], rho_c * mass_volume(i));
}

@compute @workgroup_size(256)
fn accelerate(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let t = thread_index(gid, nwg);
    if (t >= R_NI * R_NJ) { return; }
    let i = R_I0 + t % R_NI;
    let j = R_J0 + t / R_NI;
    let n = idx(i, j);
    let dt = ctrl.dt;
    let inv2dx = 0.5 / DX;
    let inv2dy = 0.5 / DY;
    var hoop = 0.0;
    if (AXISYM) { hoop = 0.25 * TWO_PI * DX * DY; }
    let l00 = cell_load(i - 1u, j - 1u);
    let l10 = cell_load(i, j - 1u);
    let l01 = cell_load(i - 1u, j);
    let l11 = cell_load(i, j);
    let v_lo = volume(i - 1u);
    let v_hi = volume(i);
    let fx = (l00.x + l01.x) * (v_lo * inv2dx + hoop) + (l10.x + l11.x) * (hoop - v_hi * inv2dx);
    // Axial force even under the axis mirror (|V|), radial force odd (signed V).
    let a_lo = mass_volume(i - 1u);
    let a_hi = mass_volume(i);
    let fy = (l00.x * a_lo + l10.x * a_hi - l01.x * a_lo - l11.x * a_hi) * inv2dy;
    let mass = 0.25 * (l00.y + l10.y + l01.y + l11.y);
    var u = vec2<f32>(0.0, 0.0);
    if (mass > params.node_mass_min) {
        u = vec2<f32>(ux[n] + dt * fx / mass, uy[n] + dt * fy / mass);
    }
    u = apply_node_bc(ctrl.t, i, j, u);
    ux1[n] = u.x;
    uy1[n] = u.y;
}
