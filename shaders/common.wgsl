// Layout helpers every pass uses: indices, the column geometry, ranges, the ghost-frame
// enumeration's thread entry (twins of src/layout.rs). Prepended, after the generated
// layout header, to every pass together with shaders/materials/ and shaders/model/
// (src/gpu/shaders.rs::COMMON).

const WG: u32 = 256u;

// Params, Control and MaterialParams are generated from their Rust definitions
// (src/wgsl.rs) into the header.

fn idx(i: u32, j: u32) -> u32 { return i + W * j; }
// Column geometry from the host's table (layout.rs::geometry_table): blocks of W + 1.
fn x_node(i: u32) -> f32 { return geom[i]; }
fn x_cell(i: u32) -> f32 { return geom[(W + 1u) + i]; }
// Signed cell volume (method notes §3.1); masses use its magnitude.
// Planar columns are all alike: the constants, no table read.
fn volume(i: u32) -> f32 {
    if (AXISYM) { return geom[2u * (W + 1u) + i]; }
    return DX * DY;
}
// |V| carrying a cell's mass; ghosts use their mirror cell (layout.rs::mass_volume).
fn mass_volume(i: u32) -> f32 {
    if (AXISYM) { return geom[3u * (W + 1u) + i]; }
    return DX * DY;
}
fn area_x(i: u32) -> f32 {
    if (AXISYM) { return geom[4u * (W + 1u) + i]; }
    return DY;
}
fn area_y(i: u32) -> f32 {
    if (AXISYM) { return geom[5u * (W + 1u) + i]; }
    return DX;
}
// Energy slot of a node on the domain boundary, NONE inside (layout.rs::boundary_node_slot).
const NO_SLOT: u32 = 0xffffffffu;
fn boundary_node_slot(i: u32, j: u32) -> u32 {
    let a = i - G;
    let b = j - G;
    if (a == 0u) { return b; }
    if (a == NX) { return NY + 1u + b; }
    if (DIM > 1u && b == 0u) { return 2u * (NY + 1u) + a; }
    if (DIM > 1u && b == NY) { return 2u * (NY + 1u) + NX + 1u + a; }
    return NO_SLOT;
}
fn interior_cell(i: u32, j: u32) -> bool {
    return i >= G && i < G + NX && j >= G && j < G + NY;
}
// Whether cell (i, j) may set dt and counts in the volume check (o: Params::own_cells;
// passed in, since not every pass binds the parameters).
fn owned_cell(i: u32, j: u32, o: vec4<u32>) -> bool {
    return i >= o.x && i < o.y && j >= o.z && j < o.w;
}
fn thread_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 { return gid.x + gid.y * nwg.x * WG; }

// The entry (i, j) of this thread in the pass's range (generated R_* constants), and
// whether the thread has one.
struct Entry { i: u32, j: u32, ok: bool, };
fn range_entry(gid: vec3<u32>, nwg: vec3<u32>) -> Entry {
    let t = thread_index(gid, nwg);
    return Entry(R_I0 + t % R_NI, R_J0 + t / R_NI, t < R_NI * R_NJ);
}
// Is cell or node (i, j) in a tile the passes compute this step (cpu/tiles.rs,
// Tiles::live)? Ghosts and the last node row and column belong to the nearest interior tile.
// A run that does not skip has every flag set and no tile passes: its kernels are the same
// code, so that skipping cannot change a bit through what the shader compiler makes of a
// different source (contracted multiply-adds differ between two compilations).
fn live(i: u32, j: u32) -> bool {
    let a = min(select(i - G, 0u, i < G), NX - 1u) / TILE;
    let b = min(select(j - G, 0u, j < G), NY - 1u) / TILE;
    return ctrl.tiles[TILE_LIVE + a + TX * b] != 0u;
}
fn finite(x: f32) -> bool { return (bitcast<u32>(x) & 0x7fffffffu) < 0x7f800000u; }

