// reduce pass: twin of src/cpu/reduce.rs. Per-workgroup partial sums of mass, internal
// energy, kinetic energy and momentum; the host adds the partials in f64.
const NSUM: u32 = 5u;
var<workgroup> w_sum: array<f32, 1280>;

@compute @workgroup_size(256)
fn reduce(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    let t = thread_index(gid, nwg);
    var s = array<f32, 5>(0.0, 0.0, 0.0, 0.0, 0.0);
    if (t < R_NI * R_NJ) {
        let i = R_I0 + t % R_NI;
        let j = R_J0 + t / R_NI;
        let c = idx(i, j);
        let vol = abs(volume(i));
        var mass = 0.0;
        var ie = 0.0;
        for (var m = 0u; m < NMAT; m++) {
            let k = m * N + c;
            let mm = vf_at(k) * rho[k] * vol;
            mass += mm;
            ie += mm * e[k];
        }
        var corners = array<u32, 4>(c, c + 1u, c + W, c + W + 1u);
        var u2 = 0.0;
        var px = 0.0;
        var py = 0.0;
        for (var k = 0u; k < 4u; k++) {
            let n = corners[k];
            u2 += ux[n] * ux[n] + uy[n] * uy[n];
            px += ux[n];
            py += uy[n];
        }
        s = array<f32, 5>(mass, ie, 0.125 * mass * u2, 0.25 * mass * px, 0.25 * mass * py);
    }
    for (var k = 0u; k < NSUM; k++) { w_sum[k * WG + lid] = s[k]; }
    workgroupBarrier();
    var h = WG / 2u;
    loop {
        if (h == 0u) { break; }
        if (lid < h) {
            for (var k = 0u; k < NSUM; k++) { w_sum[k * WG + lid] += w_sum[k * WG + lid + h]; }
        }
        workgroupBarrier();
        h = h / 2u;
    }
    if (lid == 0u) {
        let g = wid.x + wid.y * nwg.x;
        for (var k = 0u; k < NSUM; k++) { part_sum[g * NSUM + k] = w_sum[k * WG]; }
    }
}
