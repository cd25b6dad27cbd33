// pdv passes: twin of src/cpu/pdv.rs. Predictor: half-step state with seed eq 4.7;
// corrector: full step from the face volume fluxes with the forces' p^{n+1/2} + q.

fn bulk_moduli(c: u32) -> array<f32, NMAT> {
    var km: array<f32, NMAT>;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        if (vf_at(k) > 0.0) { km[m] = rho[k] * eos_sound_speed2(m, rho[k], e[k], pm[k]); } else { km[m] = 0.0; }
    }
    return km;
}

fn gather_vf(c: u32) -> array<f32, NMAT> {
    var a: array<f32, NMAT>;
    for (var m = 0u; m < NMAT; m++) { a[m] = vf_at(m * N + c); }
    return a;
}

fn gather_pm(c: u32) -> array<f32, NMAT> {
    var a: array<f32, NMAT>;
    for (var m = 0u; m < NMAT; m++) { a[m] = pm[m * N + c]; }
    return a;
}

#ifdef PREDICT
// pdv.rs::open_ghost_pressure: the characteristic half-step pressure of a ghost across open
// (non-reflecting) sides.
fn open_ghost_pressure(i0: u32, j0: u32, si: u32, sj: u32, p_src: f32, z: f32) -> f32 {
    var p = p_src;
    var xk = 4u; var ib = 0u;
    if (i0 < G) { xk = 0u; ib = G; } else if (i0 >= G + NX) { xk = 1u; ib = G + NX; }
    if (xk < 4u && params.bc_kind[xk] == BC_OPEN) {
        let u = 0.5 * (ux[idx(ib, sj)] + ux[idx(ib, sj + 1u)]);
        var u_out = u;
        if (xk == 0u) { u_out = -u; }
        p += params.bc_pressure[xk] + z * u_out - p_src;
    }
    var yk = 4u; var jb = 0u;
    if (DIM != 1u) {
        if (j0 < G) { yk = 2u; jb = G; } else if (j0 >= G + NY) { yk = 3u; jb = G + NY; }
    }
    if (yk < 4u && params.bc_kind[yk] == BC_OPEN) {
        let u = 0.5 * (uy[idx(si, jb)] + uy[idx(si + 1u, jb)]);
        var u_out = u;
        if (yk == 2u) { u_out = -u; }
        p += params.bc_pressure[yk] + z * u_out - p_src;
    }
    return p;
}

@compute @workgroup_size(256)
fn pdv_predict(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    // Ghost cells take the half-step state of their mirror/copy source.
    let dst = idx(at.i, at.j);
    let src = compute_cell(at.i, at.j);
    let i = src.x;
    let c = idx(src.x, src.y);
    let dt = ctrl.dt;
    let dvr = 0.5 * dt * divergence(i, vec2<f32>(ux[c], uy[c]), vec2<f32>(ux[c + 1u], uy[c + 1u]),
                                    vec2<f32>(ux[c + W], uy[c + W]), vec2<f32>(ux[c + W + 1u], uy[c + W + 1u]));
    let vfa = gather_vf(c);
    let pma = gather_pm(c);
    var km: array<f32, NMAT>;
    if (HAS_VOID || GAS_MASK != 0u) { km = bulk_moduli(c); }
    let sp = volume_split(vfa, pma, km, dvr);
    // A share facing void pushes with its relaxed pressure (pdv.rs, void_share_weight).
    let with_void = HAS_VOID && sp.f_void > params.vf_min;
    var p_cell = 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        var phm = 0.0;
        if (vfa[m] > params.vf_min) {
            let r0 = rho[k];
            let rho1 = r0 / (1.0 + sp.r[m]);
            let dv = sp.r[m] / r0;
            let e1 = eos_energy_update(m, rho1, e[k], pma[m], q[c], dv, 0.0);
            phm = eos_pressure(m, rho1, e1);
            let vf1 = vfa[m] * (1.0 + sp.r[m]) / (1.0 + dvr);
            var w = 1.0;
            if (with_void) { w = void_share_weight(vfa[m], vf1, sp.f_void, km[m], r0, dt); }
            p_cell += w * vf1 * phm;
        }
        ph[m * N + dst] = phm;
    }
    if (open_ghost(at.i, at.j)) {
        var rho_c = 0.0;
        for (var m = 0u; m < NMAT; m++) { rho_c += vfa[m] * rho[m * N + c]; }
        let z = rho_c * cs[c];
        p_cell = open_ghost_pressure(at.i, at.j, src.x, src.y, p_cell, z);
    }
    p_half[dst] = p_cell;
}
#else
@compute @workgroup_size(256)
fn pdv_correct(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    var dvol = vflux_x[c + 1u] - vflux_x[c];
    if (DIM > 1u) { dvol += vflux_y[c + W] - vflux_y[c]; }
    let dvr = dvol / volume(i);
    let vfa = gather_vf(c);
    let pma = gather_pm(c);
    var km: array<f32, NMAT>;
    if (HAS_VOID || GAS_MASK != 0u) { km = bulk_moduli(c); }
    let sp = volume_split(vfa, pma, km, dvr);
    var rho_c = 0.0;
    for (var m = 0u; m < NMAT; m++) { rho_c += vfa[m] * rho[m * N + c]; }
    let pq = p_half[c] + q[c];
    var ok = 1.0 + dvr > 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        if (vfa[m] > 0.0) {
            let r0 = rho[k];
            ok = ok && (1.0 + sp.r[m] > 0.0);
            if (vfa[m] > params.vf_min) {
                var de: f32;
                if (sp.void_cell) { de = -pq * dvr / rho_c; } else { de = -(ph[k] + q[c]) * sp.r[m] / r0; }
                e[k] = e[k] + de;
            }
            rho[k] = r0 / (1.0 + sp.r[m]);
            vf_set(k, vfa[m] * (1.0 + sp.r[m]) / (1.0 + dvr));
        }
    }
    if (!ok && owned_cell(i, j, params.own_cells)) {
        // Several cells may fail at once; keep the smallest index like the CPU path.
        atomicMin(&err_cell, c);
    }
}
#endif
