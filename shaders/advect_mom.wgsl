// advect_mom passes: twin of src/cpu/advect_mom.rs (momentum remap on the dual mesh with
// DeBar's KE defect; DIR and FIRST are generated constants).

fn node_flux(i: u32, j: u32) -> f32 {
    let c = idx(i, j);
    if (DIR == 0u) { return 0.25 * (mflux[c - W] + mflux[c] + mflux[c - W + 1u] + mflux[c + 1u]); }
    return 0.25 * (mflux[c - 1u] + mflux[c] + mflux[c - 1u + W] + mflux[c + W]);
}

// advect_mom.rs (quarter_sums, pre_masses): (pre, post) of node n = idx(i, j), whose low dual face
// carries f_in and high one f_out.
fn node_masses(n: u32, f_in: f32, f_out: f32) -> vec2<f32> {
    let m_post = node_mass_post(n);
    return vec2<f32>(m_post - f_in + f_out, m_post);
}

fn face_velocity_x(k: u32, nf: f32, pre: vec2<f32>) -> f32 {
    var d = k + STRIDE; var up = k + 2u * STRIDE; var w = k; var pre_d = pre.y;
    if (nf >= 0.0) { d = k; up = k - STRIDE; w = k + STRIDE; pre_d = pre.x; }
    var sigma = 1.0;
    if (pre_d > 0.0) { sigma = min(abs(nf) / pre_d, 1.0); }
    return limited_face(ux_in[up], ux_in[d], ux_in[w], sigma);
}
fn face_velocity_y(k: u32, nf: f32, pre: vec2<f32>) -> f32 {
    var d = k + STRIDE; var up = k + 2u * STRIDE; var w = k; var pre_d = pre.y;
    if (nf >= 0.0) { d = k; up = k - STRIDE; w = k + STRIDE; pre_d = pre.x; }
    var sigma = 1.0;
    if (pre_d > 0.0) { sigma = min(abs(nf) / pre_d, 1.0); }
    return limited_face(uy_in[up], uy_in[d], uy_in[w], sigma);
}

// Kinetic energy through a dual face (advect_mom.rs::ke_flux):
// ½ nf [2 u_f·ū − (w_a|u_a|² + w_b|u_b|²)], ū = w_a u_a + w_b u_b, w = m/(m_a + m_b).
fn ke_flux(nf: f32, uf: vec2<f32>, ua: vec2<f32>, ub: vec2<f32>, ma_in: f32, mb_in: f32) -> f32 {
    let ma = max(ma_in, 0.0);
    let mb = max(mb_in, 0.0);
    let msum = ma + mb;
    var wa = 0.5;
    if (msum > 0.0) { wa = ma / msum; }
    let wb = 1.0 - wa;
    let ubx = wa * ua.x + wb * ub.x;
    let uby = wa * ua.y + wb * ub.y;
    return 0.5 * nf * (2.0 * (uf.x * ubx + uf.y * uby)
                       - (wa * (ua.x * ua.x + ua.y * ua.y) + wb * (ub.x * ub.x + ub.y * ub.y)));
}

// Interior cells' shares of the node mass after and before this sweep
// (advect_mom.rs::interior_node_mass).
fn interior_node_mass(i: u32, j: u32) -> vec2<f32> {
    var m = vec2<f32>(0.0);
    for (var t = 0u; t < 4u; t++) {
        let ci = i + (t & 1u) - 1u;
        let cj = j + (t >> 1u) - 1u;
        if (interior_cell(ci, cj)) {
            let c = idx(ci, cj);
            m += 0.25 * vec2<f32>(mpost[c], mpost[c] - mflux[c] + mflux[c + STRIDE]);
        }
    }
    return m;
}

// advect_mom.rs::counted_share
fn counted_share(m_int_post: f32, m_post: f32, boundary: bool) -> f32 {
    if (boundary) {
        if (m_post > 0.0) { return m_int_post / m_post; }
        return 0.0;
    }
    if (DIM == 1u) { return 0.5; }
    return 1.0;
}

fn inside_node(a: u32, b: u32) -> bool {
    return a >= G && a <= G + NX && b >= G && b <= G + NY && boundary_node_slot(a, b) == NO_SLOT;
}

// advect_mom.rs::boundary_remap_energy
fn boundary_remap_energy(i: u32, j: u32, m_int: vec2<f32>, u: vec2<f32>, v: vec2<f32>, k_lo: f32, k_hi: f32) -> f32 {
    var e = 0.5 * m_int.x * (v.x * v.x + v.y * v.y) - 0.5 * m_int.y * (u.x * u.x + u.y * u.y);
    var hi_n = vec2<u32>(i + 1u, j);
    var lo_n = vec2<u32>(i - 1u, j);
    if (DIR == 1u) { hi_n = vec2<u32>(i, j + 1u); lo_n = vec2<u32>(i, j - 1u); }
    // An inside node's counted share (one in 2D, ½ in 1D).
    let share_in = counted_share(0.0, 0.0, false);
    if (inside_node(hi_n.x, hi_n.y)) { e += share_in * k_hi; }
    if (inside_node(lo_n.x, lo_n.y)) { e -= share_in * k_lo; }
    return e;
}

// Share of a node's KE defect that ke_fix may heat with (advect_mom.rs::defect_bound).
fn defect_bound(defect: f32, m_post: f32, n: u32) -> f32 {
    let d_lo = vec2<f32>(ux_in[n] - ux_in[n - STRIDE], uy_in[n] - uy_in[n - STRIDE]);
    let d_hi = vec2<f32>(ux_in[n] - ux_in[n + STRIDE], uy_in[n] - uy_in[n + STRIDE]);
    let j_lo = d_lo.x * d_lo.x + d_lo.y * d_lo.y;
    let j_hi = d_hi.x * d_hi.x + d_hi.y * d_hi.y;
    let cap = 0.5 * max(m_post, 0.0) * max(j_lo, j_hi);
    return min(max(defect, -cap), cap);
}

@compute @workgroup_size(256)
fn advect_mom(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (ctrl.running == 0u) { return; }
    let at = range_entry(gid, nwg);
    if (!at.ok || !live(at.i, at.j)) { return; }
    let i = at.i; let j = at.j;
    let n = idx(i, j);
    // The dual-face fluxes from node n − 2·STRIDE to n + 2·STRIDE, and the masses of the
    // node and its sweep neighbours.
    var nf_2lo: f32; var nf_lo: f32; var nf_hi1: f32;
    if (DIR == 0u) {
        nf_2lo = node_flux(i - 2u, j); nf_lo = node_flux(i - 1u, j); nf_hi1 = node_flux(i + 1u, j);
    } else {
        nf_2lo = node_flux(i, j - 2u); nf_lo = node_flux(i, j - 1u); nf_hi1 = node_flux(i, j + 1u);
    }
    let nf_hi = node_flux(i, j);
    let mass_lo = node_masses(n - STRIDE, nf_2lo, nf_lo);
    let mass = node_masses(n, nf_lo, nf_hi);
    let mass_hi = node_masses(n + STRIDE, nf_hi, nf_hi1);
    let ulx = face_velocity_x(n - STRIDE, nf_lo, vec2<f32>(mass_lo.x, mass.x));
    let uly = face_velocity_y(n - STRIDE, nf_lo, vec2<f32>(mass_lo.x, mass.x));
    let uhx = face_velocity_x(n, nf_hi, vec2<f32>(mass.x, mass_hi.x));
    let uhy = face_velocity_y(n, nf_hi, vec2<f32>(mass.x, mass_hi.x));
    let m_pre = mass.x;
    let m_post = mass.y;
    var v = vec2<f32>(0.0, 0.0);
    if (m_post > params.node_mass_min) {
        v = vec2<f32>((ux_in[n] * m_pre + ulx * nf_lo - uhx * nf_hi) / m_post,
                      (uy_in[n] * m_pre + uly * nf_lo - uhy * nf_hi) / m_post);
        // A draining node keeps a local average (advect_mom.rs::local_bound).
        if (m_post < DRAINED_NODE * m_pre) {
            let bx = vec3<f32>(ux_in[n - STRIDE], ux_in[n], ux_in[n + STRIDE]);
            let by = vec3<f32>(uy_in[n - STRIDE], uy_in[n], uy_in[n + STRIDE]);
            v = vec2<f32>(min(max(v.x, min(min(bx.x, bx.y), bx.z)), max(max(bx.x, bx.y), bx.z)),
                          min(max(v.y, min(min(by.x, by.y), by.z)), max(max(by.x, by.y), by.z)));
        }
    }
    v = apply_node_bc(ctrl.t, i, j, v);
    ux_out[n] = v.x;
    uy_out[n] = v.y;
    let slot = boundary_node_slot(i, j);
    let boundary = slot != NO_SLOT;
    var m_int = vec2<f32>(0.0);
    if (boundary) { m_int = interior_node_mass(i, j); }
    let share = counted_share(m_int.x, m_post, boundary);
    let a = ux_in[n];
    let b = uy_in[n];
    let u_n = vec2<f32>(a, b);
    let k_lo = ke_flux(nf_lo, vec2<f32>(ulx, uly), vec2<f32>(ux_in[n - STRIDE], uy_in[n - STRIDE]), u_n, mass_lo.x, m_pre);
    let k_hi = ke_flux(nf_hi, vec2<f32>(uhx, uhy), u_n, vec2<f32>(ux_in[n + STRIDE], uy_in[n + STRIDE]), m_pre, mass_hi.x);
    var e_in = 0.0;
    if (KE_FIX) {
        let defect = 0.5 * (m_pre * (a * a + b * b)) + k_lo - k_hi - 0.5 * (m_post * (v.x * v.x + v.y * v.y));
        let placed = defect_bound(defect, m_post, n);
        var total = placed;
        if (!FIRST) { total = dke[n] + placed; }
        dke[n] = total;
        // The domain's share of what is not placed (advect_mom.rs).
        let unplaced = share * (defect - placed);
        disc[2u * N + n] = disc[2u * N + n] + unplaced;
        e_in += unplaced;
        if ((!FIRST || DIM == 1u) && m_post > params.node_mass_min) { e_in += share * total; }
    }
    if (boundary) {
        e_in += boundary_remap_energy(i, j, m_int, u_n, v, k_lo, k_hi);
        bnode[slot] = bnode[slot] + e_in;
    }
}
