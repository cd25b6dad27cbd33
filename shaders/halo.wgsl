// halo passes: twin of src/cpu/halo.rs. Ghost entries copy (transmit) or mirror (walls,
// axis, velocity boundaries) the interior; node velocities are odd about the boundary
// velocity and face mass fluxes odd along the sweep direction.

#ifdef HALO_STATE
@compute @workgroup_size(256)
fn halo_state(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    // Only while the clock runs, as every pass (a stopped step leaves every array alone).
    if (ctrl.running == 0u) { return; }
    let at = frame_thread(gid, nwg);
    if (!at.ok) { return; }
    let i = at.i; let j = at.j;
    let gs = ghost_source(false, false, i, j);
    if (!gs.ghost) { return; }
    let c = idx(i, j);
    let s = idx(gs.si, gs.sj);
    for (var m = 0u; m < NMAT; m++) {
        vf_set(m * N + c, vf_at(m * N + s));
        rho[m * N + c] = rho[m * N + s];
        e[m * N + c] = e[m * N + s];
        if (HAS_STRENGTH && solid(m)) {
            for (var q = 0u; q < NS; q++) {
                let v = sv[sidx(q, m, s)];
                // s_xy is odd under a mirror in x or in y, even under both.
                if (q == S_XY && (gs.mx != gs.my)) { sv[sidx(q, m, c)] = -v; } else { sv[sidx(q, m, c)] = v; }
            }
        }
    }
}
#endif

#ifdef HALO_NODES
@compute @workgroup_size(256)
fn halo_nodes(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    // Only while the clock runs, as every pass (a stopped step leaves every array alone).
    if (ctrl.running == 0u) { return; }
    let at = frame_thread(gid, nwg);
    if (!at.ok) { return; }
    let i = at.i; let j = at.j;
    let gs = ghost_source(true, true, i, j);
    if (!gs.ghost) { return; }
    let n = idx(i, j);
    let s = idx(gs.si, gs.sj);
    var vx = ux[s];
    var vy = uy[s];
    if (gs.mx) {
        var side = 1u;
        if (i < G) { side = 0u; }
        vx = 2.0 * bc_normal_velocity(side, ctrl.t) - vx;
    }
    if (gs.my) {
        var side = 3u;
        if (j < G) { side = 2u; }
        var vb = 0.0;
        if (DIM != 1u) { vb = bc_normal_velocity(side, ctrl.t); }
        vy = 2.0 * vb - vy;
    }
    // No slip across a clamped side (halo.rs).
    var side_x = 1u;
    if (i < G) { side_x = 0u; }
    var side_y = 3u;
    if (j < G) { side_y = 2u; }
    if (gs.mx && params.bc_kind[side_x] == BC_CLAMPED) { vy = -vy; }
    if (gs.my && DIM != 1u && params.bc_kind[side_y] == BC_CLAMPED) { vx = -vx; }
    ux[n] = vx;
    uy[n] = vy;
}
#endif

#ifdef HALO_SWEEP
@compute @workgroup_size(256)
fn halo_sweep(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = frame_thread(gid, nwg);
    if (!at.ok) { return; }
    let i = at.i; let j = at.j;
    let gc = ghost_source(false, false, i, j);
    if (gc.ghost) { mpost[idx(i, j)] = mpost[idx(gc.si, gc.sj)]; }
    let gf = ghost_source(DIR == 0u, DIR == 1u, i, j);
    if (gf.ghost) {
        var odd = gf.my;
        if (DIR == 0u) { odd = gf.mx; }
        let v = mflux[idx(gf.si, gf.sj)];
        if (odd) { mflux[idx(i, j)] = -v; } else { mflux[idx(i, j)] = v; }
    }
}
#endif
