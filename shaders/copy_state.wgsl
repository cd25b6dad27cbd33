// copy_state pass: twin of src/cpu/copy_state.rs (state copy 1 into copy 0). A 1D step
// has one sweep, which ends in copy 1. The copy is a kernel, not a buffer copy, so that like
// every other pass it does nothing once the step loop has stopped: an ungated copy in the
// steps of a batch after the stop put copy 1 (the state before ke_fix) back into copy 0.
@compute @workgroup_size(256)
fn copy_state(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok) { return; }
    let c = at.i;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        vf_out_set(k, vf_in_at(k));
        rho_out[k] = rho_in[k];
        e_out[k] = e_in[k];
        if (HAS_STRENGTH && solid(m)) {
            for (var q = 0u; q < NS; q++) { sv_out[sidx(q, m, c)] = sv_in[sidx(q, m, c)]; }
        }
    }
}
