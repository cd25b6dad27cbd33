// advect_cell pass: twin of src/cpu/advect_cell.rs (one directional remap sweep of the cell
// quantities; DIR and FIRST are generated constants of the pipeline).

fn pre_volume(i: u32, j: u32) -> f32 {
    let v = abs(volume(i));
    if (!interior_cell(i, j)) { return v; }
    let c = idx(i, j);
    let div_x = vflux_x[c + 1u] - vflux_x[c];
    var div_y = 0.0;
    if (DIM > 1u) { div_y = vflux_y[c + W] - vflux_y[c]; }
    if (FIRST && DIM > 1u) { return v + div_x + div_y; }
    if (DIR == 0u) { return v + div_x; }
    return v + div_y;
}

struct Flux { dv: array<f32, NMAT>, dm: array<f32, NMAT>, de: array<f32, NMAT>, ds: array<vec3<f32>, NMAT>, dq: array<vec2<f32>, NMAT>, };

// Material fluxes through the low face of cell (i, j), signed along +DIR.
fn face_flux(i: u32, j: u32) -> Flux {
    var o: Flux;
    let c = idx(i, j);
    var flux: f32;
    if (DIR == 0u) { flux = vflux_x[c]; } else { flux = vflux_y[c]; }
    var d: u32; var u: u32; var w: u32; var di: u32; var dj: u32;
    if (flux > 0.0) {
        d = c - STRIDE; u = c - 2u * STRIDE; w = c;
        if (DIR == 0u) { di = i - 1u; dj = j; } else { di = i; dj = j - 1u; }
    } else {
        d = c; u = c + STRIDE; w = c - STRIDE; di = i; dj = j;
    }
    let pre_d = pre_volume(di, dj);
    let af = abs(flux);
    let sigma_v = af / pre_d;
    let sgn = sign(flux);
    var dvm: array<f32, NMAT>;
    if (PURE1) { dvm[0] = af; }
    else { dvm = material_volume_fluxes(d, af, pre_d, flux > 0.0, strip_width(di, flux > 0.0, sigma_v)); }
    for (var m = 0u; m < NMAT; m++) {
        let kd = m * N + d;
        let ku = m * N + u;
        let kw = m * N + w;
        let dv = dvm[m];
        var vfd = 1.0;
        if (!PURE1) { vfd = vf_in_at(kd); }
        let present = PURE1 || (vfd > params.vf_min && vf_in_at(ku) > params.vf_min && vf_in_at(kw) > params.vf_min);
        var e_f: f32;
        var dm: f32;
        if (present && dv > 0.0) {
            let m_have = rho_in[kd] * vfd * pre_d;
            var sigma_m = sigma_v;
            if (!PURE1) { sigma_m = min(dv / (vfd * pre_d), 1.0); }
            let rho_f = limited_face(rho_in[ku], rho_in[kd], rho_in[kw], sigma_m);
            dm = min(dv * rho_f, m_have);
            e_f = limited_face(e_in[ku], e_in[kd], e_in[kw], dm / m_have);
        } else {
            dm = dv * rho_in[kd];
            e_f = e_in[kd];
        }
        o.dv[m] = sgn * dv;
        o.dm[m] = sgn * dm;
        o.de[m] = sgn * dm * e_f;
        if (HAS_STRENGTH && solid(m)) {
            o.ds[m] = sgn * dv * vec3<f32>(sv_in[sidx(S_XX, m, d)], sv_in[sidx(S_YY, m, d)], sv_in[sidx(S_XY, m, d)]);
            o.dq[m] = sgn * dm * vec2<f32>(sv_in[sidx(S_EPS, m, d)], sv_in[sidx(S_DMG, m, d)]);
        }
    }
    return o;
}

@compute @workgroup_size(256)
fn advect_cell(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    // This thread's low face is needed by a live cell on either side, its cell only when
    // live (advect_cell.rs skips the same faces and cells).
    var behind: bool;
    if (DIR == 0u) { behind = live(i - 1u, j); } else { behind = live(i, j - 1u); }
    let cell_live = live(i, j);
    if (!cell_live && !behind) { return; }
    let lo = face_flux(i, j);
    var mface = 0.0;
    for (var m = 0u; m < NMAT; m++) { mface += lo.dm[m]; }
    mflux[c] = mface;
    if (!interior_cell(i, j) || !cell_live) { return; }
    var hi: Flux;
    if (DIR == 0u) { hi = face_flux(i + 1u, j); } else { hi = face_flux(i, j + 1u); }
    let pre = pre_volume(i, j);
    var div: f32;
    if (DIR == 0u) { div = vflux_x[c + 1u] - vflux_x[c]; } else { div = vflux_y[c + W] - vflux_y[c]; }
    let post = pre - div;
    var vol: array<f32, NMAT>;
    var mass: array<f32, NMAT>;
    var en: array<f32, NMAT>;
    var vsum = 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        let v0 = vf_in_at(k) * pre;
        let m0 = rho_in[k] * v0;
        vol[m] = max(v0 + lo.dv[m] - hi.dv[m], 0.0);
        mass[m] = m0 + lo.dm[m] - hi.dm[m];
        en[m] = m0 * e_in[k] + lo.de[m] - hi.de[m];
        vsum += vol[m];
    }
    // A void share below vf_min is round-off, not void (advect_cell.rs).
    var norm = post;
    if (!HAS_VOID || vsum > post || post - vsum < params.vf_min * post) { norm = vsum; }
    var mcell = 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        let alive = vol[m] > 0.0 && mass[m] > 0.0 && norm > 0.0;
        if (alive) {
            let frac = vol[m] / norm;
            vf_out_set(k, frac);
            rho_out[k] = mass[m] / (frac * post);
            e_out[k] = en[m] / mass[m];
            mcell += mass[m];
        } else {
            vf_out_set(k, 0.0);
            rho_out[k] = 0.0;
            e_out[k] = 0.0;
        }
        if (HAS_STRENGTH && solid(m)) {
            let v0 = vf_in_at(k) * pre;
            let m0 = rho_in[k] * v0;
            var s = vec3<f32>(0.0);
            var qq = vec2<f32>(0.0);
            if (alive) {
                s = (vec3<f32>(sv_in[sidx(S_XX, m, c)], sv_in[sidx(S_YY, m, c)], sv_in[sidx(S_XY, m, c)]) * v0 + lo.ds[m] - hi.ds[m]) / vol[m];
                qq = (vec2<f32>(sv_in[sidx(S_EPS, m, c)], sv_in[sidx(S_DMG, m, c)]) * m0 + lo.dq[m] - hi.dq[m]) / mass[m];
            }
            sv_out[sidx(S_XX, m, c)] = s.x;
            sv_out[sidx(S_YY, m, c)] = s.y;
            sv_out[sidx(S_XY, m, c)] = s.z;
            sv_out[sidx(S_EPS, m, c)] = qq.x;
            sv_out[sidx(S_DMG, m, c)] = qq.y;
        }
    }
    mpost[c] = mcell;
    // Book what crossed the domain boundary (layout.rs::boundary_slots; positive: in).
    let p = 2u * NY + 2u * NX;
    var k: u32; var n: u32; var row: u32; var base: u32; var len: u32;
    if (DIR == 0u) { k = i - G; n = NX; row = j - G; base = 0u; len = NY; }
    else { k = j - G; n = NY; row = i - G; base = 2u * NY; len = NX; }
    let ie = NMAT * p;
    for (var m = 0u; m < NMAT; m++) {
        if (k == 0u) {
            bflux[m * p + base + row] = bflux[m * p + base + row] + lo.dm[m];
            bflux[ie + base + row] = bflux[ie + base + row] + lo.de[m];
        }
        if (k + 1u == n) {
            bflux[m * p + base + len + row] = bflux[m * p + base + len + row] - hi.dm[m];
            bflux[ie + base + len + row] = bflux[ie + base + len + row] - hi.de[m];
        }
    }
}
