// ke_fix pass: twin of src/cpu/ke_fix.rs (DeBar's KE defect back into internal energy).
@compute @workgroup_size(256)
fn ke_fix(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    if (mpost[c] <= 0.0) { return; }
    var de = 0.0;
    var corners = array<u32, 4>(c, c + 1u, c + W, c + W + 1u);
    for (var k = 0u; k < 4u; k++) {
        let m_post = node_mass_post(corners[k]);
        if (m_post > params.node_mass_min) { de += 0.25 * dke[corners[k]] / m_post; }
    }
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        if (vf_at(k) > 0.0) { e[k] = e[k] + de; }
    }
}
