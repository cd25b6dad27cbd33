// accelerate pass: twin of src/cpu/accelerate.rs (compatible corner forces, method notes
// §1.4 and §3.3; u^{n+1} = u^n + dt ΣF/m_n; velocity boundary conditions).

// [p + q, |mass|, s_xx, s_yy, s_xy] of cell (i, j), s the half-step stress (accelerate.rs::cell_load).
struct Load { pq: f32, mass: f32, s: vec3<f32>, };
fn cell_load(i: u32, j: u32) -> Load {
    let c = idx(i, j);
    var r: Load;
    var rho_c = 0.0;
    r.s = vec3<f32>(0.0);
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        rho_c += vf_at(k) * rho[k];
    }
    if (HAS_STRENGTH) {
        r.s = vec3<f32>(sh[c], sh[N + c], sh[2u * N + c]);
    }
    r.pq = p_half[c] + q[c];
    r.mass = rho_c * mass_volume(i);
    return r;
}

// accelerate.rs::corner_force
fn corner_force(ld: Load, v: f32, a_v: f32, a: f32, b: f32, inv2dx: f32, inv2dy: f32, hoop: f32) -> vec2<f32> {
    let sxx = ld.s.x - ld.pq;
    let syy = ld.s.y - ld.pq;
    let sxy = ld.s.z;
    let stt = -(ld.s.x + ld.s.y) - ld.pq;
    let fx = -v * (sxx * a * inv2dx + sxy * b * inv2dy) - hoop * stt;
    let fy = -a_v * (syy * b * inv2dy + sxy * a * inv2dx);
    return vec2<f32>(fx, fy);
}

@compute @workgroup_size(256)
fn accelerate(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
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
    let a_lo = mass_volume(i - 1u);
    let a_hi = mass_volume(i);
    var fx: f32;
    var fy: f32;
    if (HAS_STRENGTH) {
        let f = corner_force(l00, v_lo, a_lo, 1.0, 1.0, inv2dx, inv2dy, hoop)
              + corner_force(l10, v_hi, a_hi, -1.0, 1.0, inv2dx, inv2dy, hoop)
              + corner_force(l01, v_lo, a_lo, 1.0, -1.0, inv2dx, inv2dy, hoop)
              + corner_force(l11, v_hi, a_hi, -1.0, -1.0, inv2dx, inv2dy, hoop);
        fx = f.x;
        fy = f.y;
    } else {
        // Pure pressure: the hydro-only fast path (accelerate.rs).
        fx = (l00.pq + l01.pq) * (v_lo * inv2dx + hoop) + (l10.pq + l11.pq) * (hoop - v_hi * inv2dx);
        fy = (l00.pq * a_lo + l10.pq * a_hi - l01.pq * a_lo - l11.pq * a_hi) * inv2dy;
    }
    let mass = 0.25 * (l00.mass + l10.mass + l01.mass + l11.mass);
    var u = vec2<f32>(0.0, 0.0);
    if (mass > params.node_mass_min) {
        u = vec2<f32>(ux[n] + dt * fx / mass, uy[n] + dt * fy / mass);
    }
    u = apply_node_bc(ctrl.t, i, j, u);
    ux1[n] = u.x;
    uy1[n] = u.y;
    let slot = boundary_node_slot(i, j);
    if (slot != NO_SLOT) {
        // Work of the outside on the node (accelerate.rs::boundary_work): the interior
        // cells' corner forces and mass shares only.
        var fi = vec2<f32>(0.0);
        var m_int = 0.0;
        if (interior_cell(i - 1u, j - 1u)) {
            fi += corner_force(l00, v_lo, a_lo, 1.0, 1.0, inv2dx, inv2dy, hoop);
            m_int += 0.25 * l00.mass;
        }
        if (interior_cell(i, j - 1u)) {
            fi += corner_force(l10, v_hi, a_hi, -1.0, 1.0, inv2dx, inv2dy, hoop);
            m_int += 0.25 * l10.mass;
        }
        if (interior_cell(i - 1u, j)) {
            fi += corner_force(l01, v_lo, a_lo, 1.0, -1.0, inv2dx, inv2dy, hoop);
            m_int += 0.25 * l01.mass;
        }
        if (interior_cell(i, j)) {
            fi += corner_force(l11, v_hi, a_hi, -1.0, -1.0, inv2dx, inv2dy, hoop);
            m_int += 0.25 * l11.mass;
        }
        let u0 = vec2<f32>(ux[n], uy[n]);
        let w = 0.5 * (u0.x + u.x) * (m_int * (u.x - u0.x) - dt * fi.x)
              + 0.5 * (u0.y + u.y) * (m_int * (u.y - u0.y) - dt * fi.y);
        bnode[slot] = bnode[slot] + w;
    }
}
