// sliver passes: twins of src/cpu/sliver.rs (sliver_target, sliver_gather, sliver_clear;
// method notes §11.5). The target codes live in mflux; disc holds [M; E] discarded per cell.
const CLASS_EMPTY: u32 = 0u;
const CLASS_LONE: u32 = 1u;
const CLASS_HELD: u32 = 2u;

fn cell_class(c: u32) -> u32 {
    var any = false;
    var held = false;
    for (var m = 0u; m < NMAT; m++) {
        let f = vf[m * N + c];
        any = any || f > 0.0;
        held = held || f > params.vf_min;
    }
    if (held) { return CLASS_HELD; }
    if (any) { return CLASS_LONE; }
    return CLASS_EMPTY;
}

// Face neighbour k of (i, j): 0: −x, 1: +x, 2: −y, 3: +y.
fn neighbour(i: u32, j: u32, k: u32) -> vec2<u32> {
    if (k == 0u) { return vec2<u32>(i - 1u, j); }
    if (k == 1u) { return vec2<u32>(i + 1u, j); }
    if (k == 2u) { return vec2<u32>(i, j - 1u); }
    return vec2<u32>(i, j + 1u);
}

fn corner_u2(c: u32) -> f32 {
    var corners = array<u32, 4>(c, c + 1u, c + W, c + W + 1u);
    var s = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let n = corners[k];
        s += ux[n] * ux[n] + uy[n] * uy[n];
    }
    return s;
}

#ifdef SLIVER_TARGET
@compute @workgroup_size(256)
fn sliver_target(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    var code = SLIVER_KEEP;
    let cls = cell_class(c);
    // A sliver in a held cell: the face neighbour with the most of the same material.
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        var code_m = SLIVER_KEEP;
        if (cls == CLASS_HELD && vf[k] > 0.0 && vf[k] <= params.vf_min) {
            var best_f = params.vf_min;
            for (var d = 0u; d < 2u * DIM; d++) {
                let nb = neighbour(i, j, d);
                if (interior_cell(nb.x, nb.y) && vf[m * N + idx(nb.x, nb.y)] > best_f) {
                    best_f = vf[m * N + idx(nb.x, nb.y)];
                    code_m = 1u + d;
                }
            }
        }
        ph[k] = f32(code_m);
    }
    if (cls == CLASS_LONE) {
        code = SLIVER_DISCARD;
        var best = 0.0;
        for (var k = 0u; k < 2u * DIM; k++) {
            let nb = neighbour(i, j, k);
            if (!interior_cell(nb.x, nb.y)) { continue; }
            let nc = idx(nb.x, nb.y);
            if (cell_class(nc) != CLASS_HELD) { continue; }
            var mass = 0.0;
            for (var m = 0u; m < NMAT; m++) { mass += vf[m * N + nc] * rho[m * N + nc]; }
            mass *= abs(volume(nb.x));
            if (mass > best) {
                best = mass;
                code = 1u + k;
            }
        }
    }
    mflux[c] = f32(code);
}
#endif

#ifdef SLIVER_GATHER
// A sliver of its own, or a lone neighbour that picked this cell (sliver.rs::has_work).
fn has_work(i: u32, j: u32) -> bool {
    let c = idx(i, j);
    for (var m = 0u; m < NMAT; m++) {
        let f = vf[m * N + c];
        if (f > 0.0 && f <= params.vf_min) { return true; }
    }
    for (var k = 0u; k < 2u * DIM; k++) {
        let nb = neighbour(i, j, k);
        if (!interior_cell(nb.x, nb.y)) { continue; }
        let nc = idx(nb.x, nb.y);
        let here = f32(1u + (k ^ 1u));
        if (mflux[nc] == here) { return true; }
        for (var m = 0u; m < NMAT; m++) { if (ph[m * N + nc] == here) { return true; } }
    }
    return false;
}

@compute @workgroup_size(256)
fn sliver_gather(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    if (cell_class(c) != CLASS_HELD || !has_work(i, j)) { return; }
    let vol = abs(volume(i));
    var vm: array<f32, NMAT>;
    var mm: array<f32, NMAT>;
    var em: array<f32, NMAT>;
    var mq: array<vec2<f32>, NMAT>;
    var mw: array<f32, NMAT>;
    var changed: array<bool, NMAT>;
    var r = 0u;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        vm[m] = vf[k] * vol;
        mm[m] = rho[k] * vm[m];
        em[m] = mm[m] * e[k];
        changed[m] = false;
        if (HAS_STRENGTH && solid(m)) {
            mq[m] = vec2<f32>(sv[sidx(S_EPS, m, c)] * mm[m], sv[sidx(S_DMG, m, c)] * mm[m]);
            mw[m] = mm[m];
        }
        if (vf[k] > vf[r * N + c]) { r = m; }
    }
    // The cell's own slivers into its largest material, unless one goes to a neighbour.
    for (var m = 0u; m < NMAT; m++) {
        let f_m = vf[m * N + c];
        if (m == r || f_m <= 0.0 || f_m > params.vf_min) { continue; }
        if (ph[m * N + c] != f32(SLIVER_KEEP)) {
            vm[m] = 0.0;
            continue;
        }
        vm[r] += vm[m];
        mm[r] += mm[m];
        em[r] += em[m];
        vm[m] = 0.0;
        changed[m] = true;
        changed[r] = true;
    }
    // Neighbours that send this cell their lone content or a sliver (neighbour k picks
    // code 1 + (k ^ 1)).
    let u2_c = corner_u2(c);
    for (var k = 0u; k < 2u * DIM; k++) {
        let nb = neighbour(i, j, k);
        if (!interior_cell(nb.x, nb.y)) { continue; }
        let nc = idx(nb.x, nb.y);
        let here = f32(1u + (k ^ 1u));
        let whole = mflux[nc] == here;
        var any_m = false;
        for (var m = 0u; m < NMAT; m++) { any_m = any_m || ph[m * N + nc] == here; }
        if (!whole && !any_m) { continue; }
        let vol_n = abs(volume(nb.x));
        let u2_n = corner_u2(nc);
        for (var m = 0u; m < NMAT; m++) {
            let kn = m * N + nc;
            if (vf[kn] <= 0.0 || !(whole || ph[kn] == here)) { continue; }
            let dm = rho[kn] * vf[kn] * vol_n;
            let de = dm * e[kn] + 0.125 * dm * (u2_n - u2_c);
            let same = vm[m] > 0.0;
            var t = r;
            if (same) { t = m; }
            vm[t] += vf[kn] * vol_n;
            mm[t] += dm;
            em[t] += de;
            if (HAS_STRENGTH && solid(m) && same) {
                mq[t] += vec2<f32>(dm * sv[sidx(S_EPS, m, nc)], dm * sv[sidx(S_DMG, m, nc)]);
                mw[t] += dm;
            }
            changed[t] = true;
        }
    }
    // A gathered sliver brings its volume: the cell's void, beyond it all materials alike
    // give way (sliver.rs).
    var total = 0.0;
    for (var m = 0u; m < NMAT; m++) { total += vm[m]; }
    if (total > vol) {
        let scale = vol / total;
        for (var m = 0u; m < NMAT; m++) {
            if (vm[m] > 0.0) {
                vm[m] *= scale;
                changed[m] = true;
            }
        }
    }
    for (var m = 0u; m < NMAT; m++) {
        if (!changed[m]) { continue; }
        let k = m * N + c;
        let alive = vm[m] > 0.0 && mm[m] > 0.0;
        if (alive) {
            vf[k] = vm[m] / vol;
            rho[k] = mm[m] / vm[m];
            e[k] = em[m] / mm[m];
        } else {
            vf[k] = 0.0;
            rho[k] = 0.0;
            e[k] = 0.0;
        }
        if (HAS_STRENGTH && solid(m)) {
            if (alive) {
                sv[sidx(S_EPS, m, c)] = mq[m].x / mw[m];
                sv[sidx(S_DMG, m, c)] = mq[m].y / mw[m];
            } else {
                for (var q = 0u; q < NS; q++) { sv[sidx(q, m, c)] = 0.0; }
            }
        }
    }
}

#endif
#ifdef SLIVER_CLEAR
@compute @workgroup_size(256)
fn sliver_clear(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let c = idx(i, j);
    let code = mflux[c];
    if (code == f32(SLIVER_KEEP)) {
        // A held cell: remove the slivers it gave to a neighbour.
        for (var m = 0u; m < NMAT; m++) {
            let k = m * N + c;
            if (ph[k] != f32(SLIVER_KEEP)) {
                vf[k] = 0.0;
                rho[k] = 0.0;
                e[k] = 0.0;
                if (HAS_STRENGTH && solid(m)) {
                    for (var q = 0u; q < NS; q++) { sv[sidx(q, m, c)] = 0.0; }
                }
            }
        }
        return;
    }
    if (code == f32(SLIVER_DISCARD)) {
        // Mass and internal plus kinetic energy as the reduce counts them (reduce.rs::cell_sums).
        let vol = abs(volume(i));
        var dm = 0.0;
        var ie = 0.0;
        for (var m = 0u; m < NMAT; m++) {
            let k = m * N + c;
            let mass = vf[k] * rho[k] * vol;
            dm += mass;
            ie += mass * e[k];
        }
        let de = ie + 0.125 * dm * corner_u2(c);
        disc[c] = disc[c] + dm;
        disc[N + c] = disc[N + c] + de;
    }
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        vf[k] = 0.0;
        rho[k] = 0.0;
        e[k] = 0.0;
        if (HAS_STRENGTH && solid(m)) {
            for (var q = 0u; q < NS; q++) { sv[sidx(q, m, c)] = 0.0; }
        }
    }
}
#endif
