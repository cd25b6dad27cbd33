// Interface geometry for the 3D remap: twin of src/model/interface3d.rs (Youngs' PLIC in
// the unit cube, method notes §10.4; Scardovelli & Zaleski 2000). Not yet prepended to a
// kernel (the passes are 2D); tests/interface3d.rs evaluates it against the CPU twin.

const PLANE_NEWTON_STEPS: u32 = 8u;

fn sorted3(m: vec3<f32>) -> vec3<f32> {
    var a = m.x; var b = m.y; var c = m.z;
    if (a > b) { let t = a; a = b; b = t; }
    if (b > c) { let t = b; b = c; c = t; }
    if (a > b) { let t = a; a = b; b = t; }
    return vec3<f32>(a, b, c);
}

// Volume under x <= alpha of the unit cube cut by the normal n = (a, b, c), 0 <= a <= b <= c,
// a + b + c = 1, for x <= 1/2, and dV/dx (the branches of the CPU twin).
fn lower_volume(n: vec3<f32>, x: f32) -> vec2<f32> {
    let a = n.x; let b = n.y; let c = n.z;
    let bc = b * c;
    if (x < a) {
        return vec2<f32>(x * x * x / (6.0 * a * bc), x * x / (2.0 * a * bc));
    } else if (x < b) {
        return vec2<f32>((x * (x - a) + a * a / 3.0) / (2.0 * bc), (2.0 * x - a) / (2.0 * bc));
    } else if (c >= a + b && x >= a + b) {
        return vec2<f32>((2.0 * x - a - b) / (2.0 * c), 1.0 / c);
    }
    var v = (x * (x - a) + a * a / 3.0) / (2.0 * bc);
    var dv = (2.0 * x - a) / (2.0 * bc);
    for (var k = 0u; k < 2u; k++) {
        let corner = select(c, b, k == 0u);
        if (x > corner) {
            let t = x - corner;
            v -= t * t * (t / a) / (6.0 * bc);
            dv -= t * (t / a) / (2.0 * bc);
        }
    }
    return vec2<f32>(v, dv);
}

// Fraction of the unit cube under m . xi <= alpha, any signs.
fn cut_volume(m: vec3<f32>, alpha: f32) -> f32 {
    var al = alpha;
    var a = m;
    for (var k = 0u; k < 3u; k++) {
        if (a[k] < 0.0) { al -= a[k]; a[k] = -a[k]; }
    }
    let sum = a.x + a.y + a.z;
    if (al <= 0.0 || sum <= 0.0) { return 0.0; }
    if (al >= sum) { return 1.0; }
    let n = sorted3(vec3<f32>(a.x / sum, a.y / sum, a.z / sum));
    let x = al / sum;
    var v: f32;
    if (x <= 0.5) { v = lower_volume(n, x).x; } else { v = 1.0 - lower_volume(n, 1.0 - x).x; }
    return min(max(v, 0.0), 1.0);
}

// Plane constant alpha with cut_volume(m, alpha) = f, 0 < f < 1.
fn plane_constant(m: vec3<f32>, f: f32) -> f32 {
    var shift = 0.0;
    var a3 = m;
    for (var k = 0u; k < 3u; k++) {
        if (a3[k] < 0.0) { shift += a3[k]; a3[k] = -a3[k]; }
    }
    let sum = a3.x + a3.y + a3.z;
    if (sum <= 0.0) { return 0.0; }
    let n = sorted3(vec3<f32>(a3.x / sum, a3.y / sum, a3.z / sum));
    let a = n.x; let b = n.y; let c = n.z;
    let upper = f > 0.5;
    let g = select(f, 1.0 - f, upper);
    let bc = b * c;
    let v_a = a * a / (6.0 * bc);
    var v_b = 0.0;
    if (b > 0.0) { v_b = (b * (b - a) + a * a / 3.0) / (2.0 * bc); }
    let prism = c >= a + b;
    var x: f32;
    if (a > 0.0 && g <= v_a) {
        x = pow(6.0 * a * bc * g, 1.0 / 3.0);
    } else if (b > 0.0 && g <= v_b) {
        x = (a + sqrt(max(8.0 * bc * g - a * a / 3.0, 0.0))) / 2.0;
    } else if (prism && g >= lower_volume(n, a + b).x) {
        x = c * g + (a + b) / 2.0;
    } else {
        let top = select(0.5, a + b, prism);
        x = top;
        for (var k = 0u; k < PLANE_NEWTON_STEPS; k++) {
            let vd = lower_volume(n, x);
            x = min(max(x - (vd.x - g) / vd.y, b), top);
        }
    }
    if (upper) { x = 1.0 - x; }
    return x * sum + shift;
}

// Share of the flux strip (normalised width w along dir, at the high or low face) under
// the plane, the strip rescaled to the unit cube.
fn strip_volume(m: vec3<f32>, alpha: f32, dir: u32, high: bool, w: f32) -> f32 {
    if (w <= 0.0) { return 0.0; }
    let start = select(0.0, 1.0 - w, high);
    var ms = m;
    ms[dir] = m[dir] * w;
    return cut_volume(ms, alpha - m[dir] * start);
}

// Youngs' normal -grad F of the 3x3x3 block f (index 9(k+1) + 3(j+1) + (i+1)), 1-2-1 by
// 1-2-1 weights over 32, not normalised.
fn youngs_normal(f: array<f32, 27>) -> vec3<f32> {
    let w = vec3<f32>(1.0, 2.0, 1.0);
    var g = vec3<f32>(0.0);
    for (var p = 0u; p < 3u; p++) {
        for (var q = 0u; q < 3u; q++) {
            let wt = w[p] * w[q];
            g.x += wt * (f[9u * q + 3u * p + 2u] - f[9u * q + 3u * p]);
            g.y += wt * (f[9u * q + 6u + p] - f[9u * q + p]);
            g.z += wt * (f[18u + 3u * q + p] - f[3u * q + p]);
        }
    }
    let scale = 1.0 / 32.0;
    return vec3<f32>(-g.x * scale, -g.y * scale, -g.z * scale);
}
