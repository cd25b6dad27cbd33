// plasticity pass: twin of src/cpu/plasticity.rs (Jaumann elastic predictor, von Mises
// radial return to (1 − D) σ_y, seed eqs 3.17–3.21 and 4.19).

struct Deform { p: vec3<f32>, dxy: f32, omega: f32, rate: f32, };
fn deformation(gr: Grad) -> Deform {
    var d: Deform;
    let dxx = gr.g.x;
    let dyy = gr.g.w;
    let dzz = gr.hoop;
    d.dxy = 0.5 * (gr.g.y + gr.g.z);
    let third = (dxx + dyy + dzz) / 3.0;
    d.p = vec3<f32>(dxx - third, dyy - third, dzz - third);
    d.omega = 0.5 * (gr.g.y - gr.g.z);
    d.rate = sqrt(2.0 / 3.0 * (d.p.x * d.p.x + d.p.y * d.p.y + d.p.z * d.p.z + 2.0 * d.dxy * d.dxy));
    return d;
}

fn radial_return(m: u32, s: vec3<f32>, eps: f32, dmg: f32, d: Deform, dt: f32, rho: f32, e: f32, p: f32) -> vec4<f32> {
    let t = temperature(m, e);
    let g = shear_modulus(m, rho, p, t);
    if (dmg >= 1.0 || g <= 0.0) { return vec4<f32>(0.0); }
    let txx = s.x + dt * (2.0 * g * d.p.x + 2.0 * d.omega * s.z);
    let tyy = s.y + dt * (2.0 * g * d.p.y - 2.0 * d.omega * s.z);
    let txy = s.z + dt * (2.0 * g * d.dxy + d.omega * (s.y - s.x));
    let tzz = -(txx + tyy);
    let seq = sqrt(1.5 * (txx * txx + tyy * tyy + tzz * tzz + 2.0 * txy * txy));
    var y = yield_stress(m, eps, d.rate, t, rho, p);
    if (mats[m].damage_kind == DAMAGE_JC_SOFTENING) { y = (1.0 - dmg) * y; }
    if (seq > y) {
        var scale = 0.0;
        if (seq > 0.0) { scale = y / seq; }
        return vec4<f32>(txx * scale, tyy * scale, txy * scale, (seq - y) / (3.0 * g));
    }
    return vec4<f32>(txx, tyy, txy, 0.0);
}

// Half-step stress of material m in cell c from s^n and u^n (plasticity.rs::half_step_stress).
fn half_step_stress(m: u32, c: u32, d_n: Deform) -> vec3<f32> {
    let k = m * N + c;
    if (mats[m].strength_kind == STRENGTH_NONE || vf_at(k) <= params.vf_min) { return vec3<f32>(0.0); }
    let s = vec3<f32>(sv[sidx(S_XX, m, c)], sv[sidx(S_YY, m, c)], sv[sidx(S_XY, m, c)]);
    let r = radial_return(m, s, sv[sidx(S_EPS, m, c)], sv[sidx(S_DMG, m, c)], d_n, 0.5 * ctrl.dt, rho[k], e[k], pm[k]);
    return r.xyz;
}

fn deformation_at(c: u32, i: u32) -> Deform {
    return deformation(velocity_gradient(i, vec2<f32>(ux[c], uy[c]), vec2<f32>(ux[c + 1u], uy[c + 1u]),
                                         vec2<f32>(ux[c + W], uy[c + W]), vec2<f32>(ux[c + W + 1u], uy[c + W + 1u])));
}

#ifdef PREDICT
// stress_predict pass: the cell's half-step deviatoric stress for the corner forces.
@compute @workgroup_size(256)
fn stress_predict(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i0 = at.i;
    let j0 = at.j;
    let dst = idx(i0, j0);
    let gs = ghost_source(false, false, i0, j0);
    var i = i0;
    var j = j0;
    var flip = false;
    if (gs.ghost) { i = gs.si; j = gs.sj; flip = gs.mx != gs.my; }
    let c = idx(i, j);
    let d = deformation_at(c, i);
    var acc = vec3<f32>(0.0);
    for (var m = 0u; m < NMAT; m++) {
        acc += vf_at(m * N + c) * half_step_stress(m, c, d);
    }
    sh[dst] = acc.x;
    sh[N + dst] = acc.y;
    if (flip) { sh[2u * N + dst] = -acc.z; } else { sh[2u * N + dst] = acc.z; }
}
#else
@compute @workgroup_size(256)
fn plasticity(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    var n = array<u32, 4>(c, c + 1u, c + W, c + W + 1u);
    var u: array<vec2<f32>, 4>;
    for (var k = 0u; k < 4u; k++) {
        let q = n[k];
        u[k] = vec2<f32>(0.5 * (ux[q] + ux1[q]), 0.5 * (uy[q] + uy1[q]));
    }
    let gr = velocity_gradient(i, u[0], u[1], u[2], u[3]);
    let d = deformation(gr);
    let dt = ctrl.dt;
    // Deviatoric work with the half-step stress the forces used (plasticity.rs).
    let d_n = deformation_at(c, i);
    var fmat = 0.0;
    var rho_c = 0.0;
    var dev_cell = 0.0;
    var dev: array<f32, NMAT>;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        let h = half_step_stress(m, c, d_n);
        dev[m] = dt * deviatoric_power(h.x, h.y, h.z, gr);
        fmat += vf_at(k);
        rho_c += vf_at(k) * rho[k];
        dev_cell += vf_at(k) * dev[m];
    }
    let void_cell = 1.0 - fmat > params.vf_min && fmat > 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        if (vf_at(k) > params.vf_min) {
            var de = dev[m] / rho[k];
            if (void_cell) { de = dev_cell / rho_c; }
            e[k] = e[k] + de;
        }
    }
    for (var m = 0u; m < NMAT; m++) {
        if (mats[m].strength_kind == STRENGTH_NONE) { continue; }
        let k = m * N + c;
        var r = vec4<f32>(0.0);
        if (vf_at(k) > params.vf_min) {
            let s = vec3<f32>(sv[sidx(S_XX, m, c)], sv[sidx(S_YY, m, c)], sv[sidx(S_XY, m, c)]);
            r = radial_return(m, s, sv[sidx(S_EPS, m, c)], sv[sidx(S_DMG, m, c)], d, dt, rho[k], e[k], pm[k]);
        }
        sv[sidx(S_XX, m, c)] = r.x;
        sv[sidx(S_YY, m, c)] = r.y;
        sv[sidx(S_XY, m, c)] = r.z;
        sv[sidx(S_EPS, m, c)] = sv[sidx(S_EPS, m, c)] + r.w;
        dep[k] = r.w;
    }
}
#endif
