// damage pass: twin of src/cpu/damage.rs (Johnson-Cook damage, seed eqs 3.32–3.33).
fn damage_increment(m: u32, s: vec3<f32>, dmg: f32, de: f32, dt: f32, p: f32, e: f32) -> f32 {
    let szz = -(s.x + s.y);
    let seq = sqrt(1.5 * (s.x * s.x + s.y * s.y + szz * szz + 2.0 * s.z * s.z));
    if (de <= 0.0 || seq <= SIGMA_EQ_TINY || dmg >= 1.0) { return dmg; }
    let ts = homologous(m, temperature(m, e));
    let ef = failure_strain(m, -p / seq, de / dt, ts);
    return min(dmg + de / ef, 1.0);
}

@compute @workgroup_size(256)
fn damage(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let c = idx(at.i, at.j);
    let dt = ctrl.dt;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        if (mats[m].damage_kind == DAMAGE_NONE || vf_at(k) <= params.vf_min) { continue; }
        let s = vec3<f32>(sv[sidx(S_XX, m, c)], sv[sidx(S_YY, m, c)], sv[sidx(S_XY, m, c)]);
        let d = damage_increment(m, s, sv[sidx(S_DMG, m, c)], dep[k], dt, pm[k], e[k]);
        sv[sidx(S_DMG, m, c)] = d;
        if (d >= 1.0) {
            sv[sidx(S_XX, m, c)] = 0.0;
            sv[sidx(S_YY, m, c)] = 0.0;
            sv[sidx(S_XY, m, c)] = 0.0;
        }
    }
}
