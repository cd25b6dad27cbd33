// viscosity pass: twin of src/cpu/viscosity.rs (seed eqs 4.12–4.13). Ghost cells take the
// value of their mirror/copy source (compute_cell).
@compute @workgroup_size(256)
fn viscosity(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let dst = idx(at.i, at.j);
    let src = compute_cell(at.i, at.j);
    let i = src.x;
    let c = idx(src.x, src.y);
    let div = divergence(i, vec2<f32>(ux[c], uy[c]), vec2<f32>(ux[c + 1u], uy[c + 1u]),
                         vec2<f32>(ux[c + W], uy[c + W]), vec2<f32>(ux[c + W + 1u], uy[c + W + 1u]));
    var rho_c = 0.0;
    for (var m = 0u; m < NMAT; m++) { rho_c += vf[m * N + c] * rho[m * N + c]; }
    var qc = 0.0;
    if (div < 0.0 && !open_ghost(at.i, at.j)) {
        let ld = QLEN * div;
        qc = rho_c * (params.q_quad * params.q_quad * ld * ld + params.q_lin * cs[c] * QLEN * abs(div));
    }
    q[dst] = qc;
}
