// flux_calc pass: twin of src/cpu/flux_calc.rs. F = dt A ū_face, ū = (u^n + u^{n+1})/2.
@compute @workgroup_size(256)
fn flux_calc(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let n = idx(i, j);
    let dt = ctrl.dt;
    if (j < G + NY) {
        let s = ux[n] + ux1[n] + ux[n + W] + ux1[n + W];
        vflux_x[n] = dt * area_x(i) * 0.25 * s;
    }
    if (DIM > 1u && i < G + NX) {
        let s = uy[n] + uy1[n] + uy[n + 1u] + uy1[n + 1u];
        vflux_y[n] = dt * area_y(i) * 0.25 * s;
    }
}
