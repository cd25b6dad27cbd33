// Boundary rules: twin of src/model/boundary.rs (node conditions, ghost sources, the
// ghost frame).

// Prescribed normal velocity of boundary k at time t (layout.rs::bc_normal_velocity).
fn bc_normal_velocity(k: u32, t: f32) -> f32 {
    if (params.bc_kind[k] == BC_VELOCITY && t >= params.bc_t_start[k] && t < params.bc_t_stop[k]) {
        return params.bc_velocity[k];
    }
    return 0.0;
}

// Sides whose ghosts copy the edge cells (layout.rs::bc_copies).
fn bc_copies(kind: u32) -> bool { return kind == BC_TRANSMIT || kind == BC_OPEN; }

// boundary.rs::open_ghost: a ghost across an open (non-reflecting) side.
fn open_ghost(i: u32, j: u32) -> bool {
    return (i < G && params.bc_kind[0] == BC_OPEN) || (i >= G + NX && params.bc_kind[1] == BC_OPEN)
        || (DIM != 1u && j < G && params.bc_kind[2] == BC_OPEN)
        || (DIM != 1u && j >= G + NY && params.bc_kind[3] == BC_OPEN);
}

// boundary.rs::apply_node_bc
fn apply_node_bc(t: f32, i: u32, j: u32, u: vec2<f32>) -> vec2<f32> {
    var r = u;
    if (i == G && !bc_copies(params.bc_kind[0])) { r.x = bc_normal_velocity(0u, t); }
    if (i == G + NX && !bc_copies(params.bc_kind[1])) { r.x = bc_normal_velocity(1u, t); }
    if (DIM == 1u) { r.y = 0.0; return r; }
    if (j == G && !bc_copies(params.bc_kind[2])) { r.y = bc_normal_velocity(2u, t); }
    if (j == G + NY && !bc_copies(params.bc_kind[3])) { r.y = bc_normal_velocity(3u, t); }
    // A clamped side holds its nodes at rest along it too (boundary.rs).
    if ((i == G && params.bc_kind[0] == BC_CLAMPED) || (i == G + NX && params.bc_kind[1] == BC_CLAMPED)) { r.y = 0.0; }
    if ((j == G && params.bc_kind[2] == BC_CLAMPED) || (j == G + NY && params.bc_kind[3] == BC_CLAMPED)) { r.x = 0.0; }
    return r;
}

// Ghost-entry source by the boundary rule (boundary.rs::ghost_source).
struct Ghost { si: u32, sj: u32, mx: bool, my: bool, ghost: bool, };

fn ghost_axis(v: i32, n: i32, node: bool, lo: u32, hi: u32, force_mirror: bool) -> vec3<i32> {
    // (source, mirrored, is_ghost)
    let g = i32(G);
    var hi_edge = g + n - 1;
    if (node) { hi_edge = g + n; }
    // Mirror images clamped into the interior [g, hi_edge] (boundary.rs: an axis with
    // fewer entries than the ghost layers must not source a ghost from another ghost).
    if (v < g) {
        if (!force_mirror && bc_copies(params.bc_kind[lo])) { return vec3<i32>(g, 0, 1); }
        if (node) { return vec3<i32>(clamp(2 * g - v, g, hi_edge), 1, 1); }
        return vec3<i32>(clamp(2 * g - 1 - v, g, hi_edge), 1, 1);
    }
    if (v > hi_edge) {
        if (!force_mirror && bc_copies(params.bc_kind[hi])) { return vec3<i32>(hi_edge, 0, 1); }
        if (node) { return vec3<i32>(clamp(2 * (g + n) - v, g, hi_edge), 1, 1); }
        return vec3<i32>(clamp(2 * (g + n) - 1 - v, g, hi_edge), 1, 1);
    }
    return vec3<i32>(v, 0, 0);
}

fn ghost_source(node_x: bool, node_y: bool, i: u32, j: u32) -> Ghost {
    let ax = ghost_axis(i32(i), i32(NX), node_x, 0u, 1u, false);
    let ay = ghost_axis(i32(j), i32(NY), node_y, 2u, 3u, DIM == 1u);
    var g: Ghost;
    g.si = u32(clamp(ax.x, 0, i32(W) - 1));
    g.sj = u32(clamp(ay.x, 0, i32(H) - 1));
    g.mx = ax.y == 1;
    g.my = ay.y == 1;
    g.ghost = ax.z == 1 || ay.z == 1;
    return g;
}

// The cell whose state a cell computes from: itself, or for a ghost its mirror/copy source,
// so ghost values are exact images of the interior (cylindrical walls are not mirror
// planes, so ghosts must not be computed from their own geometry).
fn compute_cell(i: u32, j: u32) -> vec2<u32> {
    let gs = ghost_source(false, false, i, j);
    if (gs.ghost) { return vec2<u32>(gs.si, gs.sj); }
    return vec2<u32>(i, j);
}

// The ghost frame (boundary.rs::frame_entry): entries outside the interior cells, enumerated so
// that halo passes dispatch only the frame.
const FRAME_SIDE: u32 = G + (W - G - NX);
const FRAME_LEN: u32 = W * G + W * (H - G - NY) + NY * FRAME_SIDE;
// The ghost-frame entry of this thread (halo passes).
fn frame_thread(gid: vec3<u32>, nwg: vec3<u32>) -> Entry {
    let t = thread_index(gid, nwg);
    let fe = frame_entry(min(t, FRAME_LEN - 1u));
    return Entry(fe.x, fe.y, t < FRAME_LEN);
}
fn frame_entry(t: u32) -> vec2<u32> {
    let nb = W * G;
    let nt = W * (H - G - NY);
    if (t < nb) { return vec2<u32>(t % W, t / W); }
    if (t < nb + nt) { let t2 = t - nb; return vec2<u32>(t2 % W, G + NY + t2 / W); }
    let t3 = t - nb - nt;
    let r = t3 / FRAME_SIDE;
    let k = t3 % FRAME_SIDE;
    var i = k;
    if (k >= G) { i = G + NX + (k - G); }
    return vec2<u32>(i, G + r);
}
