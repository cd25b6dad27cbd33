// dt passes: twin of src/cpu/dt.rs. eos_q_dt writes one (dt, cell, nan) per workgroup;
// dt_finalize (one workgroup) reduces them into the control block; advance closes the step.

const DT_NONE: f32 = 3.4028235e38;
var<workgroup> w_dt: array<f32, WG>;
var<workgroup> w_cell: array<u32, WG>;
var<workgroup> w_nan: array<u32, WG>;

// Order: a NaN cell wins over any dt; then the smaller dt; then the smaller cell index.
fn better(dt_a: f32, c_a: u32, n_a: u32, dt_b: f32, c_b: u32, n_b: u32) -> bool {
    if (n_a != n_b) { return n_a > n_b; }
    if (n_a == 1u) { return c_a < c_b; }
    return dt_a < dt_b || (dt_a == dt_b && c_a < c_b);
}

fn wg_reduce(lid: u32) {
    var s = WG / 2u;
    loop {
        if (s == 0u) { break; }
        if (lid < s) {
            let o = lid + s;
            if (better(w_dt[o], w_cell[o], w_nan[o], w_dt[lid], w_cell[lid], w_nan[lid])) {
                w_dt[lid] = w_dt[o];
                w_cell[lid] = w_cell[o];
                w_nan[lid] = w_nan[o];
            }
        }
        workgroupBarrier();
        s = s / 2u;
    }
}

#ifdef EOS_Q_DT
// A cell's candidate dt (and whether its state is not finite), from its sound speed and q.
struct DtCell { dt: f32, nan: u32, };
fn dt_cell(i: u32, j: u32, cs_c: f32, q_c: f32) -> DtCell {
    let c = idx(i, j);
    var r = DtCell(DT_NONE, 0u);
    var rho_c = 0.0;
    var ok = true;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        rho_c += vf_at(k) * rho[k];
        ok = ok && finite(e[k]) && finite(rho[k]);
    }
    let u00 = vec2<f32>(ux[c], uy[c]);
    let u10 = vec2<f32>(ux[c + 1u], uy[c + 1u]);
    let u01 = vec2<f32>(ux[c + W], uy[c + W]);
    let u11 = vec2<f32>(ux[c + W + 1u], uy[c + W + 1u]);
    let usum = (u00.x + u10.x + u01.x + u11.x) + (u00.y + u10.y + u01.y + u11.y);
    ok = ok && finite(rho_c) && finite(cs_c) && finite(q_c) && finite(usum);
    if (!ok) {
        r.nan = 1u;
        r.dt = 0.0;
    } else if (rho_c > 0.0) {
        let ce = sqrt(cs_c * cs_c + 2.0 * q_c / rho_c);
        var h = DX;
        if (DIM > 1u) { h = min(DX, DY); }
        if (ce > 0.0) { r.dt = min(r.dt, params.cfl * h / ce); }
        let flux = advection_fluxes(i, u00, u10, u01, u11);
        let adv = params.cfl_advection * abs(volume(i));
        if (flux.x > 0.0) { r.dt = min(r.dt, adv / flux.x); }
        if (DIM > 1u && flux.y > 0.0) { r.dt = min(r.dt, adv / flux.y); }
        let div = divergence(i, u00, u10, u01, u11);
        if (div < 0.0) { r.dt = min(r.dt, DT_DIV_SAFE / (-div)); }
    }
    return r;
}

// Every cell of a live tile: pressures, sound speed and q (eos.wgsl, viscosity.wgsl);
// every interior cell: its candidate dt, reduced to one partial per workgroup. A quiet
// tile's cells give an all-zero state's cs = q = 0 without a read (cpu/dt.rs::eos_q_dt).
@compute @workgroup_size(256)
fn eos_q_dt(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
            @builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    let t = thread_index(gid, nwg);
    var best = DT_NONE;
    var cell = 0xffffffffu;
    var nan = 0u;
    if (t < R_NI * R_NJ && ctrl.running != 0u) {
        let i = R_I0 + t % R_NI;
        let j = R_J0 + t / R_NI;
        let c = idx(i, j);
        var cs_c = 0.0;
        var q_c = 0.0;
        if (live(i, j)) {
            cs_c = eos_cell(c);
            cs[c] = cs_c;
            if (HAS_Q) { q_c = q_cell(i, j, cs_c); }
            q[c] = q_c;
        }
        if (owned_cell(i, j, params.own_cells)) {
            let d = dt_cell(i, j, cs_c, q_c);
            best = d.dt;
            nan = d.nan;
            cell = c;
        }
    }
    w_dt[lid] = best;
    w_cell[lid] = cell;
    w_nan[lid] = nan;
    workgroupBarrier();
    wg_reduce(lid);
    if (lid == 0u) {
        let g = wid.x + wid.y * nwg.x;
        part_dt[g] = w_dt[0];
        part_cell[g] = w_cell[0];
        part_nan[g] = w_nan[0];
    }
}

#endif

#ifdef DT_FINALIZE
@compute @workgroup_size(256)
fn dt_finalize(@builtin(local_invocation_index) lid: u32) {
    var best = DT_NONE;
    var cell = 0xffffffffu;
    var nan = 0u;
    for (var g = lid; g < NPART; g += WG) {
        if (better(part_dt[g], part_cell[g], part_nan[g], best, cell, nan)) {
            best = part_dt[g];
            cell = part_cell[g];
            nan = part_nan[g];
        }
    }
    w_dt[lid] = best;
    w_cell[lid] = cell;
    w_nan[lid] = nan;
    workgroupBarrier();
    wg_reduce(lid);
    if (lid != 0u || ctrl.running == 0u) { return; }
    let dt_cfl = w_dt[0];
    if (err_cell != 0xffffffffu) {
        ctrl.error = ERR_VOLUME;
        ctrl.error_cell = err_cell;
        ctrl.running = 0u;
        ctrl.dt = 0.0;
        return;
    }
    if (w_nan[0] != 0u) {
        ctrl.error = ERR_NAN;
        ctrl.error_cell = w_cell[0];
        ctrl.running = 0u;
        ctrl.dt = 0.0;
        return;
    }
    ctrl.dt_cell = w_cell[0];
    if (w_cell[0] < N) {
        ctrl.dt_cs = cs[w_cell[0]];
        ctrl.dt_q = q[w_cell[0]];
    }
    var dt: f32;
    if (ctrl.step == 0u) {
        if (params.dt_initial > 0.0) { dt = min(params.dt_initial, dt_cfl); } else { dt = DT_FIRST_FRACTION * dt_cfl; }
    } else {
        dt = min(dt_cfl, params.growth * ctrl.dt_prev);
    }
    dt = min(dt, params.dt_max);
    let remaining = ctrl.t_stop - ctrl.t;
    if (remaining <= 1e-6 * dt) {
        ctrl.running = 0u;
        ctrl.dt = 0.0;
        return;
    }
    if (dt < params.dt_min) {
        ctrl.error = ERR_DT_MIN;
        ctrl.error_cell = w_cell[0];
        ctrl.running = 0u;
        ctrl.dt = 0.0;
        return;
    }
    ctrl.dt_full = dt;
    ctrl.dt = min(dt, remaining);
}

#endif

#ifdef ADVANCE
@compute @workgroup_size(1)
fn advance() {
    if (ctrl.running == 0u) { return; }
    let y = ctrl.dt - ctrl.t_comp;
    let t = ctrl.t + y;
    ctrl.t_comp = (t - ctrl.t) - y;
    ctrl.t = t;
    ctrl.dt_prev = ctrl.dt_full;
    ctrl.step = ctrl.step + 1u;
}
#endif
