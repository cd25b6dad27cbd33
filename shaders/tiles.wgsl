// Quiet-tile passes: twins of src/cpu/tiles.rs (docs/performance.md, "Quiet tiles"). The
// tile words live in the control block's tail (layout.rs: TILE_LIVE_STEPS, TILE_STEPS,
// TILE_OCC, then the live flags).

#ifdef TILE_OCCUPANCY
var<workgroup> tile_set: atomic<u32>;

// The velocity words of node n, OR-ed.
fn node_bits(n: u32) -> u32 { return bitcast<u32>(ux[n]) | bitcast<u32>(uy[n]); }

// One workgroup per tile, one thread per cell of it: is any bit of the tile's state set
// (every material's fraction, density, energy and strength state, and the node velocity;
// untouched void holds +0 in all of them)? The last tile column and row take the last
// node column and row.
@compute @workgroup_size(256)
fn tile_occupancy(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) li: u32) {
    let t = wid.x + wid.y * nwg.x;
    let run = ctrl.running != 0u && t < NT;
    let i = G + (t % TX) * TILE + li % TILE;
    let j = G + (t / TX) * TILE + li / TILE;
    var bits = 0u;
    if (run && i < G + NX && j < G + NY) {
        let c = idx(i, j);
        for (var m = 0u; m < NMAT; m++) {
            let k = m * N + c;
            bits |= bitcast<u32>(vf[k]) | bitcast<u32>(rho[k]) | bitcast<u32>(e[k]);
        }
        for (var p = 0u; p < SV_PLANES; p++) { bits |= bitcast<u32>(sv[p * N + c]); }
        let last_i = i == G + NX - 1u;
        let last_j = j == G + NY - 1u;
        bits |= node_bits(c);
        if (last_i) { bits |= node_bits(c + 1u); }
        if (last_j) { bits |= node_bits(c + W); }
        if (last_i && last_j) { bits |= node_bits(c + W + 1u); }
    }
    if (bits != 0u) { atomicOr(&tile_set, 1u); }
    workgroupBarrier();
    if (run && li == 0u) {
        ctrl.tiles[TILE_OCC + (ctrl.step % 2u) * NT + t] = atomicLoad(&tile_set);
    }
}
#endif

#ifdef TILE_LIVE
var<workgroup> live_count: atomic<u32>;

// Does side k feed the grid (a velocity or non-reflecting boundary)? Its tiles count as
// occupied every step.
fn feeds(k: u32) -> bool {
    return k < 2u * DIM && (params.bc_kind[k] == BC_VELOCITY || params.bc_kind[k] == BC_OPEN);
}

// Was tile (x, y) occupied at the start of this step or of the last one (or does it lie on
// a feeding side)? False outside the grid of tiles.
fn seen(x: i32, y: i32) -> bool {
    if (x < 0 || y < 0 || x >= i32(TX) || y >= i32(TY)) { return false; }
    let n = u32(x) + TX * u32(y);
    let forced = (x == 0 && feeds(0u)) || (u32(x) == TX - 1u && feeds(1u))
        || (y == 0 && feeds(2u)) || (u32(y) == TY - 1u && feeds(3u));
    return ctrl.tiles[TILE_OCC + n] != 0u || ctrl.tiles[TILE_OCC + NT + n] != 0u || forced;
}

// One workgroup: a tile is live when it or one of its 8 neighbours was seen; the live
// tiles are added to the run's count of live tile-steps (a u64 in two words), the step to
// the steps counted.
@compute @workgroup_size(256)
fn tile_live(@builtin(local_invocation_index) li: u32) {
    let run = ctrl.running != 0u;
    var count = 0u;
    if (run) {
        for (var t = li; t < NT; t += WG) {
            let a = i32(t % TX);
            let b = i32(t / TX);
            var near = false;
            for (var db = -1; db <= 1; db++) {
                for (var da = -1; da <= 1; da++) { near = near || seen(a + da, b + db); }
            }
            ctrl.tiles[TILE_LIVE + t] = select(0u, 1u, near);
            count += select(0u, 1u, near);
        }
    }
    atomicAdd(&live_count, count);
    workgroupBarrier();
    if (run && li == 0u) {
        let lo = ctrl.tiles[TILE_LIVE_STEPS];
        let sum = lo + atomicLoad(&live_count);
        ctrl.tiles[TILE_LIVE_STEPS] = sum;
        if (sum < lo) { ctrl.tiles[TILE_LIVE_STEPS + 1u] += 1u; }
        ctrl.tiles[TILE_STEPS] += 1u;
    }
}
#endif
