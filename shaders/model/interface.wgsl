// Interface reconstruction: twin of src/model/interface.rs (Youngs' PLIC with onion-skin
// ordering, method notes §10.1-10.5). Prepended to advect_cell.wgsl, whose vf_in it reads.

// Fraction of the unit square under m1 xi + m2 eta <= alpha, any signs: branch form on
// the line scaled to m1 + m2 = 1 (no cancellation for normals along an axis).
fn cut_area(m1: f32, m2: f32, alpha: f32) -> f32 {
    var a1 = m1; var a2 = m2; var al = alpha;
    if (a1 < 0.0) { al -= a1; a1 = -a1; }
    if (a2 < 0.0) { al -= a2; a2 = -a2; }
    let sum = a1 + a2;
    if (al <= 0.0 || sum <= 0.0) { return 0.0; }
    if (al >= sum) { return 1.0; }
    let a = min(a1, a2) / sum;
    let b = max(a1, a2) / sum;
    let x = al / sum;
    var area: f32;
    if (x < a) { area = x * x / (2.0 * a * b); }
    else if (x <= b) { area = (x - a / 2.0) / b; }
    else { area = 1.0 - (1.0 - x) * (1.0 - x) / (2.0 * a * b); }
    return min(max(area, 0.0), 1.0);
}

// Line constant alpha with cut_area(m1, m2, alpha) = f, 0 < f < 1 (closed form).
fn line_constant(m1: f32, m2: f32, f: f32) -> f32 {
    let a1 = abs(m1); let a2 = abs(m2);
    let a = min(a1, a2);
    let b = max(a1, a2);
    var alpha: f32;
    if (a * 1e12 <= b) { alpha = f * b; }
    else if (f <= a / (2.0 * b)) { alpha = sqrt(2.0 * f * a * b); }
    else if (f <= 1.0 - a / (2.0 * b)) { alpha = f * b + a / 2.0; }
    else { alpha = a + b - sqrt(max(2.0 * a * b * (1.0 - f), 0.0)); }
    var shift = 0.0;
    if (m1 < 0.0) { shift += m1; }
    if (m2 < 0.0) { shift += m2; }
    return alpha + shift;
}

// Normalised width of the donor strip holding the Courant number sigma of its volume.
fn strip_width(i_donor: u32, high: bool, sigma: f32) -> f32 {
    let s = max(min(sigma, 1.0), 0.0);
    if (!(AXISYM && DIR == 0u)) { return s; }
    let r_lo = x_node(i_donor);
    let r_hi = x_node(i_donor + 1u);
    if (r_lo < 0.0) { return s; }
    let span = r_hi * r_hi - r_lo * r_lo;
    var delta: f32;
    if (high) { delta = r_hi - sqrt(max(r_hi * r_hi - s * span, 0.0)); }
    else { delta = sqrt(r_lo * r_lo + s * span) - r_lo; }
    return max(min(delta / DX, 1.0), 0.0);
}

// Share of the strip (along DIR, at the high or low face, width w) under the line.
fn strip_area(m1: f32, m2: f32, alpha: f32, high: bool, w: f32) -> f32 {
    if (w <= 0.0) { return 0.0; }
    var start = 0.0;
    if (high) { start = 1.0 - w; }
    if (DIR == 0u) { return cut_area(m1 * w, m2, alpha - m1 * start); }
    return cut_area(m1, m2 * w, alpha - m2 * start);
}

// Volume flux magnitude of each material through a face from donor d (interface.rs).
fn material_volume_fluxes(d: u32, af: f32, avail: f32, high: bool, w: f32) -> array<f32, NMAT> {
    var out: array<f32, NMAT>;
    let pure_lim = 1.0 - PURE_TOL;
    var mixed = true;
    for (var m = 0u; m < NMAT; m++) {
        let f = vf_in_at(m * N + d);
        out[m] = af * f;
        if (f > pure_lim) { mixed = false; }
    }
    if (!mixed || af <= 0.0 || !PLIC) { return out; }
    var cum: array<f32, 9>;
    for (var s = 0u; s < 9u; s++) { cum[s] = 0.0; }
    var lines = NMAT - 1u;
    if (HAS_VOID) { lines = NMAT; }
    let tiny = PURE_TOL;
    var prev = 0.0;
    var used = 0.0;
    for (var k = 0u; k < lines; k++) {
        let base = k * N + d;
        cum[0] += vf_in_at(base - W - 1u); cum[1] += vf_in_at(base - W); cum[2] += vf_in_at(base - W + 1u);
        cum[3] += vf_in_at(base - 1u); cum[4] += vf_in_at(base); cum[5] += vf_in_at(base + 1u);
        cum[6] += vf_in_at(base + W - 1u); cum[7] += vf_in_at(base + W); cum[8] += vf_in_at(base + W + 1u);
        let fk = cum[4];
        var flux_k: f32;
        if (fk <= tiny) { flux_k = 0.0; }
        else if (fk >= 1.0 - tiny) { flux_k = af; }
        else {
            let gx = (cum[2] + 2.0 * cum[5] + cum[8]) - (cum[0] + 2.0 * cum[3] + cum[6]);
            let gy = (cum[6] + 2.0 * cum[7] + cum[8]) - (cum[0] + 2.0 * cum[1] + cum[2]);
            let m1 = -gx * 0.125;
            let m2 = -gy * 0.125;
            let norm = abs(m1) + abs(m2);
            if (norm < NORMAL_MIN) { flux_k = af * fk; }
            else {
                let n1 = m1 / norm; let n2 = m2 / norm;
                flux_k = af * strip_area(n1, n2, line_constant(n1, n2, fk), high, w);
            }
        }
        let have = vf_in_at(base) * avail;
        let o = min(max(flux_k - prev, 0.0), have);
        out[k] = o;
        used += o;
        prev = flux_k;
    }
    if (!HAS_VOID) {
        let last = NMAT - 1u;
        out[last] = min(max(af - used, 0.0), vf_in_at(last * N + d) * avail);
    }
    return out;
}
