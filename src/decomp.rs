//! Domain decomposition into blocks of tiles with deep halos, and the run on them:
//! in one process (`Local`), or one block per MPI rank (`crate::mpi_transport`, the `mpi`
//! feature). Both go through the same code here; only the `Transport` moves the bytes.
//!
//! A grid is cut along x, y or both into a grid of blocks of whole tiles (16 cells). Each
//! block is a scene of its own: the cells it owns plus `HALO_ROWS` of its neighbours' on
//! each side it was cut (its halo, corners included), with the same layout flags and
//! geometry as the whole grid (a block computes its radii from the whole grid's columns,
//! `Layout::i0`), and a transmitting side where it was cut. It runs the whole schedule,
//! every pass, on all its cells.
//!
//! Why the owned cells end every step bitwise as in the undivided run: within one step a
//! cell's outputs depend only on the state at the start of the step within the step's
//! reach, under 12 cells along an axis (cpu/tiles.rs, module notes); the halo is 16 rows
//! deep, so an owned cell's reach lies inside the block, where the start-of-step state is
//! the undivided run's: every array a step reads before it writes it (`step_inputs`, from
//! the pass table: the state's copy 0, uⁿ, and the per-cell accumulators), the others
//! being overwritten before any pass reads them. What the cut side's ghosts do reaches at
//! most 12 cells into the halo. After each step every block sends each neighbour (corner
//! neighbours too) the cells of those arrays its halo holds of the block's own (one
//! message per neighbour and step), so the
//! next step starts exact again. The one value a step takes from outside its reach is
//! dt: every block's eos_q_dt reduces over its owned cells only, and the blocks'
//! candidates are reduced in the order of `cpu::dt::better` with global cell indices, so
//! the step is the undivided run's (with the sound speed and viscosity of the cell that
//! set it, from the block that owns it). A volume error counts only in owned cells, the
//! same way. The halo tiles are marked occupied and live after each copy
//! (`Tiles::touch_cells`): their state came from outside, so the skipping flags' history
//! does not describe it.
//!
//! What the driver reads is assembled so that it does not depend on the split either:
//! the conservation sums and the books are per-tile partials (`cpu::reduce::tile_partials`)
//! of the owned tiles, added in the whole grid's tile order as the undivided run adds
//! them; the boundary books are per face and per node, each taken from the block that
//! owns it; fields and checkpoints are the owned cells put in place. The state a
//! checkpoint of a decomposed run holds for a continuation (the step inputs, the books,
//! the control block) is the undivided run's, so it continues on any number of blocks.
//! (Scratch arrays may differ on quiet tiles, where the undivided run skips a tile that a
//! block near a cut computes: docs/scaling.md.)
//!
//! Over MPI, rank 0 runs the driver (`run::run_resumed`) on a `Decomposed` whose other
//! blocks live on the other ranks; each of its calls is first announced to them
//! (`Transport::announce`), and they `serve` it: step, or send their part of a sum or a
//! field. Every rank reads the deck (and a checkpoint) itself.
//!
//! GPU blocks (`Decomposed::on_gpu`): each block steps on a GPU, its step cut at the dt
//! reduction (`crate::gpu::block`), the halos read from and written to its buffers; the
//! CPU backend of the block then only holds what the driver's reads assemble.
//!
//! Rebalancing (`Rebalance`): every so many steps the blocks' measured stepping seconds
//! are compared, and where they parted the grid is recut and the whole state moved to the
//! new blocks as a restart would move it.
//!
//! Not yet here: 3D, and the halo exchange overlapped with interior work.

use std::collections::BTreeMap;
use std::ops::Range;

use crate::gpu::GpuBackend;
use crate::layout::{Layout, BC_TRANSMIT, GHOST, TILE};
use crate::passes::Arr;
use crate::real::Real;
use crate::scene::Scene;
use crate::schedule::Pass;
use crate::solver::{Backend, ControlHost, CpuBackend, HostFields};

/// Cells of each neighbour a block holds across a cut: one tile, beyond a step's reach
/// (< 12).
pub const HALO_ROWS: usize = TILE;

/// One block: its backend, and where the block steps on a GPU, that GPU's backend (the
/// CPU one then does not step: it holds the control block after every step and the
/// arrays as the GPU's were last read, `Decomposed::download`, for what the driver reads).
pub struct Block<R: Real> {
    pub backend: CpuBackend<R>,
    pub gpu: Option<GpuBackend>,
    /// The step whose GPU array `backend` holds, by array.
    pub host_at: BTreeMap<&'static str, u32>,
}

/// Where a block lies, known to every rank: the whole grid's interior cells it owns and
/// holds along x and y (0 the first), and its layout.
#[derive(Clone, Debug)]
pub struct Part {
    pub own: [Range<usize>; 2],
    pub span: [Range<usize>; 2],
    pub layout: Layout,
}

impl Part {
    /// The whole grid's array positions this block gives for the whole grid along `axis`
    /// (local positions plus `span.start`): its owned cells, and at the grid's edges the
    /// ghosts and the last node row or column.
    fn owned_positions(&self, g: &Layout, axis: usize) -> Range<usize> {
        let (own, span) = (&self.own[axis], &self.span[axis]);
        let cells = if axis == 0 { g.nx } else { g.ny };
        let first = if own.start == 0 { 0 } else { own.start + GHOST };
        let last = if own.end == cells {
            cells + 2 * GHOST + 1
        } else {
            own.end + GHOST
        };
        first - span.start..last - span.start
    }
    /// The array positions of the whole grid's this block holds along `axis` (local): its
    /// cells, and the ghosts where it was not cut.
    fn held_positions(&self, g: &Layout, axis: usize) -> Range<usize> {
        let span = &self.span[axis];
        let cells = if axis == 0 { g.nx } else { g.ny };
        let first = if span.start == 0 { 0 } else { GHOST };
        let last = span.len() + GHOST + if span.end == cells { GHOST + 1 } else { 0 };
        first..last
    }
    /// The local array positions of the whole grid's positions `r` along `axis`.
    fn local(&self, axis: usize, r: &Range<usize>) -> Range<usize> {
        r.start - self.span[axis].start..r.end - self.span[axis].start
    }
    /// The whole grid's positions of the local positions `r` along `axis`.
    fn global(&self, axis: usize, r: &Range<usize>) -> Range<usize> {
        r.start + self.span[axis].start..r.end + self.span[axis].start
    }
}

/// Whether array position `c` of block `p` is one of the cells it owns.
fn owns(p: &Part, c: u32) -> bool {
    let w = p.layout.w;
    let at = [c as usize % w, c as usize / w];
    (0..2).all(|a| {
        let lo = p.own[a].start - p.span[a].start + GHOST;
        (lo..lo + p.own[a].len()).contains(&at[a])
    })
}

/// The overlap of two ranges.
fn meet(a: &Range<usize>, b: &Range<usize>) -> Range<usize> {
    a.start.max(b.start)..a.end.min(b.end).max(a.start.max(b.start))
}

/// Bytes from one block to another, and the ranks holding them.
pub struct Msg {
    pub from: usize,
    pub to: usize,
    pub from_rank: usize,
    pub to_rank: usize,
    pub bytes: Vec<u8>,
}

/// What moves bytes between the blocks of a decomposed run. Every rank calls each
/// collective (`exchange`, `allgather`, `gather`) in the same order.
pub trait Transport {
    /// This process's rank and the number of ranks.
    fn rank(&self) -> usize;
    fn ranks(&self) -> usize;
    /// The rank holding block `k` of `n`.
    fn holder(&self, k: usize, n: usize) -> usize;
    /// Send each message to the rank holding its block; return those for this rank's
    /// blocks, one for each `expect`ed (from, to) pair (its bytes empty), in that order.
    fn exchange(&mut self, out: Vec<Msg>, expect: Vec<Msg>) -> Vec<Msg>;
    /// Every rank's bytes, in rank order, on every rank.
    fn allgather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>>;
    /// Every rank's bytes, in rank order, on rank 0 (nothing elsewhere).
    fn gather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>>;
    /// Rank 0: hand a command to the other ranks. Others: wait for the next one.
    fn announce(&mut self, cmd: &[u8]);
    fn next_command(&mut self) -> Vec<u8>;
    /// End every rank's process (a rank that cannot go on, so the others do not wait).
    fn abort(&self, code: i32) -> !;
    /// "in one process", "MPI, 4 ranks".
    fn describe(&self) -> String;
}

/// Every block in this process: the messages go from one block's buffer to the next.
pub struct Local;

impl Transport for Local {
    fn rank(&self) -> usize {
        0
    }
    fn ranks(&self) -> usize {
        1
    }
    fn holder(&self, _: usize, _: usize) -> usize {
        0
    }
    fn exchange(&mut self, mut out: Vec<Msg>, expect: Vec<Msg>) -> Vec<Msg> {
        expect
            .iter()
            .map(|e| {
                let k = out
                    .iter()
                    .position(|m| m.from == e.from && m.to == e.to)
                    .expect("a message for every halo");
                out.swap_remove(k)
            })
            .collect()
    }
    fn allgather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>> {
        vec![mine]
    }
    fn gather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>> {
        vec![mine]
    }
    fn announce(&mut self, _: &[u8]) {}
    fn abort(&self, code: i32) -> ! {
        std::process::exit(code)
    }
    fn next_command(&mut self) -> Vec<u8> {
        unreachable!("one process has no one to serve")
    }
    fn describe(&self) -> String {
        "in one process".into()
    }
}

/// Where the cuts go along the axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// As many tiles in each block as the tiles allow.
    Even,
    /// About the same load in each block (`slab_loads`): the materials live in each tile
    /// at the start, plus a little for every tile.
    ByLoad,
}

/// Stepping cost of a quiet tile relative to one material live in a tile, for the split
/// by load (docs/scaling.md, "Load balance").
pub const QUIET_TILE_COST: f64 = 0.3;

/// How to cut: a number of blocks and, optionally, how many along x and y (`--decomp N`,
/// `NxM`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    pub blocks: usize,
    /// Blocks along x and y; None: all `blocks` across the longer axis.
    pub grid: Option<[usize; 2]>,
    /// Cut evenly by tiles (`Split::Even`), not by load (`Split::ByLoad`, the default).
    pub even: bool,
    /// Look at the balance every this many steps and recut where it parted (`Rebalance`;
    /// 0: never); None: every `REBALANCE_EVERY_STEPS` over several ranks, never in one
    /// process (whose blocks step in turn, so that their balance costs no time).
    pub rebalance_every: Option<u64>,
    /// `Rebalance::threshold` (None: `REBALANCE_THRESHOLD`).
    pub rebalance_threshold: Option<f64>,
}

/// Steps between looks at the balance over several ranks (`Spec::rebalance_every`).
pub const REBALANCE_EVERY_STEPS: u64 = 500;
/// The default `Rebalance::threshold`: a recut is made where the slowest block took more
/// than this times the blocks' mean since the last look (docs/scaling.md, "Rebalancing":
/// a recut of SS109 at 0.1 mm on 2 ranks cost 0.1 s, under 2 % of the ~6 s of the 500
/// steps between looks, and a 10 % excess costs the run up to 10 % of those steps).
pub const REBALANCE_THRESHOLD: f64 = 1.1;
/// The largest whole state a recut shares with every rank (1 GiB: under MPI's 2³¹-byte
/// count for one gather, and memory every rank can spare beside its block).
pub const REBALANCE_STATE_MAX: usize = 1 << 30;

impl Spec {
    /// "4" (across the longer axis), "4x1" (4 blocks along x), "1x4" (along y), "2x3"
    /// (2 along x times 3 along y).
    pub fn parse(s: &str) -> Result<Spec, String> {
        let bad = || {
            format!(
                "--decomp {s:?}: give a block count (4), or blocks along x and y (4x1, 1x4, 2x2)"
            )
        };
        let num = |t: &str| t.trim().parse::<usize>().ok().filter(|&n| n > 0);
        match s.split_once(['x', 'X']) {
            None => num(s).map(|n| Spec {
                blocks: n,
                grid: None,
                even: false,
                rebalance_every: None,
                rebalance_threshold: None,
            }),
            Some((a, b)) => num(a).zip(num(b)).map(|(a, b)| Spec {
                blocks: a * b,
                grid: Some([a, b]),
                even: false,
                rebalance_every: None,
                rebalance_threshold: None,
            }),
        }
        .ok_or_else(bad)
    }
    /// The blocks along x and y on `l`: as asked, else all across the axis with more
    /// cells (its cuts are the shorter, so the halos the smaller).
    pub fn grid_for(&self, l: &Layout) -> [usize; 2] {
        self.grid.unwrap_or(if l.dim > 1 && l.ny > l.nx {
            [1, self.blocks]
        } else {
            [self.blocks, 1]
        })
    }
}

/// A grid cut into blocks that step together.
pub struct Decomposed<R: Real> {
    /// This rank's blocks (all of them in one process), `first` the index of the first.
    pub blocks: Vec<Block<R>>,
    /// Their scenes (the deck, materials and layout the outputs derive fields with), and
    /// the whole grid's without its fields (the image the VTK pieces lie in).
    scenes: Vec<Scene>,
    whole: Scene,
    pub first: usize,
    /// Every block's place.
    pub parts: Vec<Part>,
    /// The whole grid's layout, and the blocks along x and y (block k at (k % nx, k / nx)).
    pub layout: Layout,
    pub grid: [usize; 2],
    /// The arrays a halo carries (`step_inputs`), found once.
    inputs: Vec<&'static str>,
    transport: Box<dyn Transport>,
    /// Seconds each local block spent in the halo exchange and the dt reduction.
    comm_s: Vec<f64>,
    /// The blocks' load as of the last `advance_to` (rank 0; `decomposition`).
    loads: Vec<Load>,
    /// When to recut the grid by the measured load (`Decomposed::rebalancing`).
    rebalance: Option<Rebalance>,
    /// Steps since the last look at the balance, each local block's stepping seconds
    /// then, and the recuts made.
    since_check: u64,
    times_at_check: Vec<f64>,
    recuts: u32,
    recut_s: f64,
    /// The GPUs the blocks step on (`on_gpu`; None: the CPU path).
    gpu_pick: Option<GpuPick>,
}

/// When a decomposed run recuts its grid: every `every_steps` steps it compares the
/// blocks' stepping seconds since the last look, and where the slowest block took more
/// than `threshold` times the mean it recuts (`Decomposed::rebalance_if_due`; 0: at every
/// look, even to the same cuts).
#[derive(Clone, Copy, Debug)]
pub struct Rebalance {
    pub every_steps: u64,
    pub threshold: f64,
}

/// One block's load, for the summary.
#[derive(Clone, Debug, Default)]
struct Load {
    cells: usize,
    live_tile_share: f64,
    live_material_share: f64,
    comm_s: f64,
    pass_s: BTreeMap<String, f64>,
}

/// The load of each tile (`Split::ByLoad`), in tile order: the materials live in it (held
/// in it or a neighbour, as `cpu::tiles` counts them: the stepping cost of a cell grows
/// with the materials it carries), plus `QUIET_TILE_COST`.
fn tile_loads(scene: &Scene) -> Vec<f64> {
    let l = &scene.layout;
    let (tx, ty) = l.tiles_xy();
    let mut held = vec![0u32; tx * ty];
    for m in 0..l.nmat {
        for j in 0..l.ny {
            for i in 0..l.nx {
                if scene.vf[m * l.n + l.idx(i + GHOST, j + GHOST)] > 0.0 {
                    held[i / TILE + tx * (j / TILE)] |= 1 << m;
                }
            }
        }
    }
    let skips = scene.skips_quiet_tiles();
    let mut loads = vec![0.0; tx * ty];
    for b in 0..ty {
        for a in 0..tx {
            let mut live = 0u32;
            for (x, y) in (a.saturating_sub(1)..(a + 2).min(tx))
                .flat_map(|x| (b.saturating_sub(1)..(b + 2).min(ty)).map(move |y| (x, y)))
            {
                live |= held[x + tx * y];
            }
            // Without skipping every tile computes every material.
            let mats = if skips {
                live.count_ones()
            } else {
                l.nmat as u32
            };
            loads[a + tx * b] = mats as f64 + QUIET_TILE_COST;
        }
    }
    loads
}

/// `tiles` loads summed over the slabs of tiles along `axis`.
fn slab_loads(l: &Layout, tiles: &[f64], axis: usize) -> Vec<f64> {
    let (tx, ty) = l.tiles_xy();
    let mut loads = vec![0.0; if axis == 0 { tx } else { ty }];
    for b in 0..ty {
        for a in 0..tx {
            loads[if axis == 0 { a } else { b }] += tiles[a + tx * b];
        }
    }
    loads
}

/// The cells each column and row of `grid` blocks owns along x and y: cut where the
/// slabs carry about the same of the per-tile `loads` (None: the same number of tiles).
fn cut_grid(
    g: &Layout,
    grid: [usize; 2],
    loads: Option<&[f64]>,
) -> Result<[Vec<Range<usize>>; 2], String> {
    let mut owns: [Vec<Range<usize>>; 2] = [Vec::new(), Vec::new()];
    for a in 0..2 {
        let cells = if a == 0 { g.nx } else { g.ny };
        let tiles = cells.div_ceil(TILE);
        let n = grid[a];
        if n == 0 || n > tiles {
            return Err(format!(
                "{n} blocks along {}: the grid has {tiles} tiles of {TILE} cells along {} to share",
                ["x", "y"][a],
                ["x", "y"][a]
            ));
        }
        let slabs = loads.filter(|_| n > 1).map(|t| slab_loads(g, t, a));
        let cuts = cut_tiles(slabs.as_deref(), tiles, n);
        owns[a] = (0..n)
            .map(|k| cuts[k] * TILE..(cuts[k + 1] * TILE).min(cells))
            .collect();
    }
    Ok(owns)
}

/// The first tile of each of `n` blocks along `tiles` tiles, and the end: even, or where
/// the running load first reaches each block's share (every block at least one tile).
fn cut_tiles(loads: Option<&[f64]>, tiles: usize, n: usize) -> Vec<usize> {
    let Some(w) = loads else {
        return (0..=n).map(|k| k * tiles / n).collect();
    };
    let total: f64 = w.iter().sum();
    let mut cuts = vec![0];
    let mut run = 0.0;
    let mut t = 0;
    for k in 1..n {
        let share = total * k as f64 / n as f64;
        // At least one tile past the last cut, and one left for each block after.
        while t < tiles - (n - k) && (t < cuts[k - 1] + 1 || run + w[t] / 2.0 < share) {
            run += w[t];
            t += 1;
        }
        cuts.push(t);
    }
    cuts.push(tiles);
    cuts
}

/// Arrays that are not fields on the grid (the boundary books and the control block).
const NOT_ON_THE_GRID: [&str; 2] = ["bflux", "bnode"];

/// The array index ranges of a block's array (layout `b`) and the whole grid's (`g`) that
/// cover the same cells: for each plane and each row of the block's positions `rows`, the
/// columns `cols`; the block's position (0, 0) is the whole grid's `off`. `f(local,
/// global, len)` for each contiguous piece, in that order (planes, then rows).
fn pieces(
    g: &Layout,
    b: &Layout,
    planes: usize,
    (cols, rows): (&Range<usize>, &Range<usize>),
    off: [usize; 2],
    mut f: impl FnMut(usize, usize, usize),
) {
    if cols.is_empty() {
        return;
    }
    for p in 0..planes {
        for r in rows.clone() {
            f(
                p * b.n + r * b.w + cols.start,
                p * g.n + (r + off[1]) * g.w + cols.start + off[0],
                cols.len(),
            );
        }
    }
}

/// The layout of the cells `span` (the whole grid's interior cells along x and y) of `g`.
fn block_layout(g: &Layout, span: &[Range<usize>; 2]) -> Layout {
    let mut l = g.clone();
    l.nx = span[0].len();
    l.w = l.nx + 2 * GHOST + 1;
    l.i0 = g.i0 + span[0].start;
    l.ny = span[1].len();
    l.h = l.ny + 2 * GHOST + 1;
    l.y0 = g.y0 + span[1].start as f32 * g.dy;
    l.n = l.w * l.h;
    l
}

/// The scene of the cells `span` (the whole grid's interior cells along x and y) of
/// `scene`, cut sides transmitting.
fn block_scene(scene: &Scene, span: &[Range<usize>; 2]) -> Scene {
    let g = &scene.layout;
    let l = block_layout(g, span);
    let mut deck = scene.deck.clone();
    let mut params = scene.params;
    for (a, sp) in span.iter().enumerate() {
        let cells = if a == 0 { g.nx } else { g.ny };
        if sp.len() == cells {
            continue;
        }
        let (lo, d) = if a == 1 {
            (g.y0 as f64, g.dy as f64)
        } else {
            (g.x0 as f64, g.dx as f64)
        };
        deck.grid.lower_m[a] = lo + sp.start as f64 * d;
        deck.grid.upper_m[a] = lo + sp.end as f64 * d;
        deck.grid.cells[a] = sp.len();
        if sp.start > 0 {
            params.bc_kind[2 * a] = BC_TRANSMIT;
        }
        if sp.end < cells {
            params.bc_kind[2 * a + 1] = BC_TRANSMIT;
        }
    }
    // Every array position of the block, ghosts included, is a cell of the whole grid.
    let off = [span[0].start, span[1].start];
    let slice = |v: &[f32]| slice_block(g, &l, off, v);
    let (vf, rho, e) = (slice(&scene.vf), slice(&scene.rho), slice(&scene.e));
    let (ux, uy) = (slice(&scene.ux), slice(&scene.uy));
    Scene {
        deck,
        layout: l,
        params,
        mats: scene.mats.clone(),
        vf,
        rho,
        e,
        ux,
        uy,
        has_void: scene.has_void,
        warnings: Vec::new(),
        deck_text: scene.deck_text.clone(),
        deck_dir: scene.deck_dir.clone(),
    }
}

/// A whole-grid array's entries at every array position of a block (layout `l`, whose
/// position (0, 0) is the whole grid's `off`).
fn slice_block<T: Copy + Default>(g: &Layout, l: &Layout, off: [usize; 2], v: &[T]) -> Vec<T> {
    let planes = v.len() / g.n;
    let mut out = vec![T::default(); planes * l.n];
    pieces(g, l, planes, (&(0..l.w), &(0..l.h)), off, |a, b, n| {
        out[a..a + n].copy_from_slice(&v[b..b + n])
    });
    out
}

/// The slots of a block's boundary books that are slots of the whole grid's: (local,
/// global, owned), one plane. Faces (`nodes` false): x-low and x-high by row, y-low and
/// y-high by column (`Layout::perimeter`); nodes: the same by node row and column
/// (`Layout::boundary_node_slot`). A block has the slots of a side of the whole grid's
/// where it reaches that side; each is owned by the block owning its row or column (a
/// node row or column by the block owning the cells above or right of it, the last by
/// the last block).
fn book_slots(g: &Layout, p: &Part, nodes: bool) -> Vec<(usize, usize, bool)> {
    let b = &p.layout;
    let e = nodes as usize;
    let cells = [g.nx, g.ny];
    let mut v = Vec::new();
    for side in 0..4 {
        // The x sides run along y (slots by row), the y sides along x.
        let (run, across) = if side < 2 { (1, 0) } else { (0, 1) };
        let reaches = if side % 2 == 0 {
            p.span[across].start == 0
        } else {
            p.span[across].end == cells[across]
        };
        if !reaches {
            continue;
        }
        // A block that holds the side in its halo has its slots (exact there) but does not
        // own them: the block at the side does.
        let at_side = if side % 2 == 0 {
            p.own[across].start == 0
        } else {
            p.own[across].end == cells[across]
        };
        let n_local = if run == 1 { b.ny + e } else { b.nx + e };
        let (lbase, gbase) = match side {
            0 => (0, 0),
            1 => (b.ny + e, g.ny + e),
            2 => (2 * (b.ny + e), 2 * (g.ny + e)),
            _ => (2 * (b.ny + e) + b.nx + e, 2 * (g.ny + e) + g.nx + e),
        };
        let (own, span) = (&p.own[run], &p.span[run]);
        for k in 0..n_local {
            let gk = k + span.start;
            // A node at a block's own corner, where it was cut along x, goes to the block's
            // x slot (cut: no slot of the whole grid's), not to the whole grid's y slot.
            let corner = nodes
                && run == 0
                && ((k == 0 && span.start > 0) || (k == n_local - 1 && span.end < cells[0]));
            if !corner {
                let owned =
                    at_side && (own.contains(&gk) || (nodes && gk == cells[run] && own.end == gk));
                v.push((lbase + k, gbase + gk, owned));
            }
        }
    }
    v
}

/// The array (a GPU buffer) of a field's name.
fn gpu_array(name: &str) -> Arr {
    Arr::ALL
        .into_iter()
        .find(|a| a.name() == name)
        .expect("every field is an array of the table")
}

/// Whether an array of `len` entries is a field on a grid of `n` positions (not a
/// one-entry placeholder).
fn on_grid<T>(a: &[T], n: usize) -> bool {
    !a.is_empty() && a.len() % n == 0
}

/// Little-endian packing of what the ranks send each other.
fn put_u64(v: &mut Vec<u8>, x: u64) {
    v.extend_from_slice(&x.to_le_bytes());
}
fn get_u64(b: &[u8], at: &mut usize) -> u64 {
    let x = u64::from_le_bytes(b[*at..*at + 8].try_into().expect("8 bytes"));
    *at += 8;
    x
}
fn get_f64(b: &[u8], at: &mut usize) -> f64 {
    f64::from_bits(get_u64(b, at))
}

/// Named arrays as bytes (name length, name, data length, data), and back.
fn encode_arrays(a: &crate::checkpoint::Arrays) -> Vec<u8> {
    let mut v = Vec::new();
    for (k, d) in a {
        put_u64(&mut v, k.len() as u64);
        v.extend_from_slice(k.as_bytes());
        put_u64(&mut v, d.len() as u64);
        v.extend_from_slice(d);
    }
    v
}
fn decode_arrays(b: &[u8]) -> crate::checkpoint::Arrays {
    let mut out = Vec::new();
    let mut at = 0;
    while at < b.len() {
        let n = get_u64(b, &mut at) as usize;
        let k = String::from_utf8_lossy(&b[at..at + n]).into_owned();
        at += n;
        let n = get_u64(b, &mut at) as usize;
        out.push((k, b[at..at + n].to_vec()));
        at += n;
    }
    out
}

/// The commands rank 0 announces (`Transport::announce`).
const CMD_QUIT: u8 = 0;
const CMD_ADVANCE: u8 = 1;
const CMD_SUMS: u8 = 2;
const CMD_BOOKED: u8 = 3;
const CMD_BOOKS: u8 = 4;
const CMD_FIELDS: u8 = 5;
const CMD_STATE: u8 = 6;
const CMD_VTI: u8 = 7;

/// The fields `Backend::fields` gives (state copy 0), by `Fields::arrays` name.
const FIELD_ARRAYS: [&str; 6] = ["vf0", "rho0", "e0", "ux0", "uy0", "sv0"];

impl<R: Real> Decomposed<R> {
    /// Cut `scene` along `axis` (0: x, 1: y) into `n` blocks of whole tiles, as even as the
    /// tiles allow, all in this process.
    pub fn new(scene: &Scene, n: usize, axis: usize) -> Result<Self, String> {
        let grid = if axis == 0 { [n, 1] } else { [1, n] };
        Self::with_transport(scene, grid, Split::Even, Box::new(Local))
    }

    /// Cut `scene` into `grid` blocks along x and y where `split` says, with this rank's
    /// blocks (`Transport::holder`) only.
    pub fn with_transport(
        scene: &Scene,
        grid: [usize; 2],
        split: Split,
        transport: Box<dyn Transport>,
    ) -> Result<Self, String> {
        let g = &scene.layout;
        if grid[1] > 1 && g.dim < 2 {
            return Err(format!("{} blocks along y need a 2D grid", grid[1]));
        }
        let loads = (split == Split::ByLoad).then(|| tile_loads(scene));
        let owns = cut_grid(g, grid, loads.as_deref())?;
        Self::from_owns(scene, grid, owns, transport).map_err(|e| e.0)
    }

    /// The blocks owning `owns` (the cells along x and along y of each column and row of
    /// blocks) of `scene`, this rank's on `transport`.
    fn from_owns(
        scene: &Scene,
        grid: [usize; 2],
        owns: [Vec<Range<usize>>; 2],
        transport: Box<dyn Transport>,
    ) -> Result<Self, (String, Box<dyn Transport>)> {
        let g = &scene.layout;
        let n = grid[0] * grid[1];
        let parts: Vec<Part> = (0..n)
            .map(|k| {
                let own = [owns[0][k % grid[0]].clone(), owns[1][k / grid[0]].clone()];
                let cells = [g.nx, g.ny];
                let span = [0, 1].map(|a| {
                    own[a].start.saturating_sub(HALO_ROWS)..(own[a].end + HALO_ROWS).min(cells[a])
                });
                let layout = block_layout(g, &span);
                Part { own, span, layout }
            })
            .collect();
        let me = transport.rank();
        let mine: Vec<usize> = (0..n).filter(|&k| transport.holder(k, n) == me).collect();
        let Some(&first) = mine.first() else {
            return Err(("this rank holds no block".into(), transport));
        };
        let scenes: Vec<Scene> = mine
            .iter()
            .map(|&k| {
                let p = &parts[k];
                let mut bs = block_scene(scene, &p.span);
                // dt and the volume check from the owned cells only.
                let [i, j] = [0, 1].map(|a| {
                    let lo = (p.own[a].start - p.span[a].start + GHOST) as u32;
                    [lo, lo + p.own[a].len() as u32]
                });
                bs.params.own_cells = [i[0], i[1], j[0], j[1]];
                bs
            })
            .collect();
        let blocks = scenes
            .iter()
            .map(|bs| Block {
                backend: CpuBackend::new(bs),
                gpu: None,
                host_at: BTreeMap::new(),
            })
            .collect::<Vec<Block<R>>>();
        let b0 = &blocks[0].backend;
        let inputs = step_inputs(&b0.schedule, &b0.layout);
        let comm_s = vec![0.0; blocks.len()];
        let n_local = blocks.len();
        let whole = Scene {
            deck: scene.deck.clone(),
            layout: g.clone(),
            params: scene.params,
            mats: scene.mats.clone(),
            vf: Vec::new(),
            rho: Vec::new(),
            e: Vec::new(),
            ux: Vec::new(),
            uy: Vec::new(),
            has_void: scene.has_void,
            warnings: Vec::new(),
            deck_text: String::new(),
            deck_dir: scene.deck_dir.clone(),
        };
        Ok(Decomposed {
            blocks,
            scenes,
            whole,
            first,
            parts,
            layout: g.clone(),
            grid,
            inputs,
            transport,
            comm_s,
            loads: Vec::new(),
            rebalance: None,
            since_check: 0,
            times_at_check: vec![0.0; n_local],
            recuts: 0,
            recut_s: 0.0,
            gpu_pick: None,
        })
    }

    /// Recut the grid during the run where the blocks' load parts (`Rebalance`).
    pub fn rebalancing(mut self, r: Option<Rebalance>) -> Self {
        // A recut shares the whole state with every rank: not past REBALANCE_STATE_MAX.
        let b = &self.blocks[0].backend;
        let words: usize = b.f.arrays().iter().map(|(_, a)| a.len() / b.layout.n).sum();
        let bytes = words * self.layout.n * std::mem::size_of::<R>();
        if r.is_some() && bytes > REBALANCE_STATE_MAX && self.transport.rank() == 0 {
            eprintln!(
                "note: no rebalancing: a recut shares the whole state ({}) with every rank, over the {} it may",
                crate::memory::human(bytes as u64),
                crate::memory::human(REBALANCE_STATE_MAX as u64)
            );
        }
        self.rebalance = r.filter(|_| bytes <= REBALANCE_STATE_MAX);
        self
    }

    /// `Rebalance`: after `every_steps` steps, the blocks' stepping seconds since the last
    /// look (every rank has them all); where the slowest block took more than `threshold`
    /// times the mean, new cuts where the slabs carry the same load, each tile's load the
    /// model of `Split::ByLoad` on the present state scaled so that each block's tiles add
    /// up to its measured seconds; then every rank takes the whole grid's state (as a
    /// checkpoint holds it) and continues on blocks of the new cuts, as a restart would:
    /// bitwise the run it was.
    fn rebalance_if_due(&mut self) {
        let Some(r) = self.rebalance else { return };
        self.since_check += 1;
        if self.since_check < r.every_steps {
            return;
        }
        self.since_check = 0;
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let total: f64 = b.backend.pass_seconds.values().sum();
            put_u64(&mut mine, (self.first + bi) as u64);
            put_u64(&mut mine, (total - self.times_at_check[bi]).to_bits());
            self.times_at_check[bi] = total;
        }
        let n = self.parts.len();
        let mut secs = vec![0.0; n];
        for bytes in self.transport.allgather(mine) {
            let mut at = 0;
            while at < bytes.len() {
                let k = get_u64(&bytes, &mut at) as usize;
                secs[k] = get_f64(&bytes, &mut at);
            }
        }
        let mean = secs.iter().sum::<f64>() / n as f64;
        let slowest = secs.iter().copied().fold(0.0, f64::max);
        // (A block that measured no time gives its tiles no weight: no recut then.)
        let timed = secs.iter().all(|&x| x > 0.0);
        if n < 2 || !timed || slowest <= r.threshold * mean {
            return;
        }
        // The whole grid's state on every rank.
        let t0 = std::time::Instant::now();
        let state = self.state_all();
        let bytes = if self.transport.rank() == 0 {
            encode_arrays(&state)
        } else {
            Vec::new()
        };
        let state = decode_arrays(&self.transport.allgather(bytes)[0]);
        let scene = self.scene_of(&state);
        let g = &self.layout;
        let (tx, _) = g.tiles_xy();
        let mut loads = tile_loads(&scene);
        let owner = |t: usize| {
            let (i, j) = ((t % tx) * TILE, (t / tx) * TILE);
            self.parts
                .iter()
                .position(|p| p.own[0].contains(&i) && p.own[1].contains(&j))
                .expect("every tile has an owner")
        };
        let mut model = vec![0.0; n];
        for (t, x) in loads.iter().enumerate() {
            model[owner(t)] += x;
        }
        for (t, x) in loads.iter_mut().enumerate() {
            let k = owner(t);
            *x *= secs[k] / model[k].max(f64::MIN_POSITIVE);
        }
        let owns = match cut_grid(g, self.grid, Some(&loads)) {
            Ok(o) => o,
            Err(_) => return,
        };
        let same = (0..n).all(|k| {
            let p = &self.parts[k];
            p.own[0] == owns[0][k % self.grid[0]] && p.own[1] == owns[1][k / self.grid[0]]
        });
        // (A threshold of 0 recuts at every look, the same cuts too: tests/decomp.rs.)
        if same && r.threshold > 0.0 {
            return;
        }
        // GPU blocks give their devices up first (a block may fill one), keeping their
        // tile counts.
        let gpu_counts: Vec<Option<(u64, u64)>> = self
            .blocks
            .iter_mut()
            .map(|b| b.gpu.take().map(|g| g.tile_counts()))
            .collect();
        let transport = std::mem::replace(&mut self.transport, Box::new(Local));
        let map: BTreeMap<String, Vec<u8>> = state.into_iter().collect();
        // A rank that cannot go on ends the job, through the transport it was handed.
        let fail = |e: String, t: Box<dyn Transport>| -> ! {
            eprintln!("error: rank {}: recutting the blocks: {e}", t.rank());
            t.abort(5)
        };
        let mut next = match Self::from_owns(&scene, self.grid, owns, transport) {
            Ok(d) => d,
            Err((e, t)) => fail(e, t),
        };
        if let Some(pick) = &self.gpu_pick {
            if let Err(e) = next.put_on_gpu(pick) {
                let t = std::mem::replace(&mut next.transport, Box::new(Local));
                fail(e, t);
            }
        }
        if let Err(e) = next.load_state_arrays(&map) {
            let t = std::mem::replace(&mut next.transport, Box::new(Local));
            fail(e, t);
        }
        // (After the load, which starts a GPU's counts again.)
        for (b, c) in next.blocks.iter_mut().zip(&gpu_counts) {
            if let (Some(g), Some(c)) = (b.gpu.as_mut(), c) {
                g.add_tile_counts(*c);
            }
        }
        for (nb, b) in next.blocks.iter_mut().zip(&mut self.blocks) {
            let (nt, t) = (&mut nb.backend.tiles, &b.backend.tiles);
            // The run's counts, not the new cut's alone.
            nt.live_tile_steps += t.live_tile_steps;
            nt.tile_steps += t.tile_steps;
            nt.live_material_tile_steps += t.live_material_tile_steps;
            nb.backend.pass_seconds = std::mem::take(&mut b.backend.pass_seconds);
        }
        next.comm_s = std::mem::take(&mut self.comm_s);
        next.rebalance = self.rebalance;
        next.times_at_check = std::mem::take(&mut self.times_at_check);
        next.recuts = self.recuts + 1;
        next.recut_s = self.recut_s + t0.elapsed().as_secs_f64();
        // The old blocks go with a transport that announces nothing.
        std::mem::swap(self, &mut next);
    }

    /// The whole grid's scene holding `state` (a checkpoint's arrays) as its fields.
    fn scene_of(&self, state: &crate::checkpoint::Arrays) -> Scene {
        let w = &self.whole;
        let field = |name: &str| -> Vec<f32> {
            let b = &state
                .iter()
                .find(|(k, _)| k == name)
                .expect("a state array")
                .1;
            let v: Vec<R> = bytemuck::pod_collect_to_vec(b);
            v.iter().map(|x| x.f64() as f32).collect()
        };
        Scene {
            deck: w.deck.clone(),
            layout: w.layout.clone(),
            params: w.params,
            mats: w.mats.clone(),
            vf: field("vf0"),
            rho: field("rho0"),
            e: field("e0"),
            ux: field("ux0"),
            uy: field("uy0"),
            has_void: w.has_void,
            warnings: Vec::new(),
            deck_text: String::new(),
            deck_dir: w.deck_dir.clone(),
        }
    }

    /// Rank 0 of several: tell the others what to do next.
    fn announce(&mut self, cmd: &[u8]) {
        if self.transport.ranks() > 1 && self.transport.rank() == 0 {
            self.transport.announce(cmd);
        }
    }

    /// The other ranks: do what rank 0 announces until it is done.
    fn serve_commands(&mut self) {
        loop {
            let cmd = self.transport.next_command();
            let mut at = 1;
            match cmd[0] {
                CMD_ADVANCE => {
                    let t_stop = get_f64(&cmd, &mut at);
                    let max_steps = get_u64(&cmd, &mut at);
                    self.advance_all(t_stop, max_steps);
                }
                CMD_SUMS => {
                    self.sums_all();
                }
                CMD_BOOKED => {
                    self.booked_all();
                }
                CMD_BOOKS => {
                    self.books_all();
                }
                CMD_FIELDS => {
                    self.assemble(&FIELD_ARRAYS);
                }
                CMD_STATE => {
                    self.state_all();
                }
                CMD_VTI => {
                    let t = get_f64(&cmd, &mut at);
                    let dir =
                        std::path::PathBuf::from(String::from_utf8_lossy(&cmd[at..]).as_ref());
                    let _ = self.write_pieces(None, t, &dir);
                }
                _ => return,
            }
        }
    }

    /// Advance every block by up to `max_steps` steps towards `t_stop`, in lockstep (all
    /// ranks).
    pub fn advance_all(&mut self, t_stop: f64, max_steps: u64) {
        for b in &mut self.blocks {
            let c = &mut b.backend.f.ctrl;
            c.t_stop = R::of(t_stop);
            if c.error == 0 {
                c.running = 1;
            }
            if let Some(gpu) = &mut b.gpu {
                gpu.start(t_stop);
            }
        }
        // Every block's control block is the same after every step (dt and the errors come
        // from the reductions), so each rank stops where the others do.
        let mut k = 0;
        while k < max_steps && self.blocks[0].backend.f.ctrl.running != 0 {
            self.step();
            k += 1;
            self.rebalance_if_due();
        }
        self.gather_loads();
    }

    /// One step of every block, pass by pass, with dt and the volume check reduced over
    /// the owned cells, then the halo exchange.
    fn step(&mut self) {
        if self.blocks[0].gpu.is_some() {
            return self.step_gpu();
        }
        let b0 = &self.blocks[0].backend;
        let passes = b0.schedule.steps[(b0.f.ctrl.step % 2) as usize].clone();
        for p in passes {
            let winner = (p == Pass::DtFinalize).then(|| self.reduce_dt());
            for b in &mut self.blocks {
                let t0 = std::time::Instant::now();
                let running = b.backend.f.ctrl.running != 0;
                // A block keeps its own first volume error (owned cells, its index, as
                // the undivided run keeps its first); dt_finalize sees the whole grid's.
                let own_vol_err = b.backend.f.ctrl.vol_err;
                let vol_ok = winner.is_none_or(|w| w.0 == u32::MAX);
                if let Some(w) = winner {
                    b.backend.f.ctrl.vol_err = w.0;
                }
                b.backend.exec(p);
                if winner.is_some() {
                    b.backend.f.ctrl.vol_err = own_vol_err;
                }
                *b.backend.pass_seconds.entry(p.name()).or_default() += t0.elapsed().as_secs_f64();
                // dt_finalize reads the sound speed and viscosity of the cell that set dt
                // from its own arrays: the block owning it sent them.
                if let Some((_, nan, cs, q)) = winner {
                    if running && vol_ok && !nan {
                        if let Some((cs, q)) = cs.zip(q) {
                            b.backend.f.ctrl.dt_cs = R::of(cs);
                            b.backend.f.ctrl.dt_q = R::of(q);
                        }
                    }
                }
            }
        }
        self.exchange_halos();
    }

    /// A block's array position as the whole grid's.
    fn global_cell(&self, k: usize, c: u32) -> u32 {
        if c == u32::MAX {
            return c;
        }
        let p = &self.parts[k];
        let w = p.layout.w;
        let (i, j) = (
            c as usize % w + p.span[0].start,
            c as usize / w + p.span[1].start,
        );
        (i + self.layout.w * j) as u32
    }

    /// Whether a block's array position is one of the cells it owns.
    fn owns_cell(&self, k: usize, c: u32) -> bool {
        owns(&self.parts[k], c)
    }

    /// The blocks' dt candidates (owned cells) reduced with the whole grid's cell indices in
    /// `better`'s order and handed to every block, and their volume errors (owned cells)
    /// reduced to the whole grid's first; returns that volume error, the winning
    /// candidate's NaN flag, and the sound speed and viscosity of its cell (None where it
    /// set no cell).
    fn reduce_dt(&mut self) -> (u32, bool, Option<f64>, Option<f64>) {
        let t0 = std::time::Instant::now();
        // Per local block: dt, global cell, NaN, cs, q (NaN: no cell), volume error.
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let k = self.first + bi;
            let (dt, c, nan) = b.backend.pending_dt.expect("eos_q_dt before dt_finalize");
            let f = &b.backend.f;
            let (cs, q) = if (c as usize) < f.cs.len() {
                (f.cs[c as usize].f64(), f.q[c as usize].f64())
            } else {
                (f64::NAN, f64::NAN)
            };
            let v = f.ctrl.vol_err;
            let vol = if v != u32::MAX && self.owns_cell(k, v) {
                self.global_cell(k, v)
            } else {
                u32::MAX
            };
            put_u64(&mut mine, dt.f64().to_bits());
            put_u64(&mut mine, self.global_cell(k, c) as u64);
            put_u64(&mut mine, nan as u64);
            put_u64(&mut mine, cs.to_bits());
            put_u64(&mut mine, q.to_bits());
            put_u64(&mut mine, vol as u64);
            // The block's clock: every block steps from the same one (checked below).
            put_u64(&mut mine, f.ctrl.step as u64);
            put_u64(&mut mine, f.ctrl.t.f64().to_bits());
        }
        let all = self.transport.allgather(mine);
        let mut clock: Option<(u64, u64)> = None;
        let mut best: Option<(R, u32, bool)> = None;
        let mut at_best = (f64::NAN, f64::NAN);
        let mut vol_err = u32::MAX;
        for bytes in &all {
            let mut at = 0;
            while at < bytes.len() {
                let dt = R::of(get_f64(bytes, &mut at));
                let c = get_u64(bytes, &mut at) as u32;
                let nan = get_u64(bytes, &mut at) != 0;
                let (cs, q) = (get_f64(bytes, &mut at), get_f64(bytes, &mut at));
                vol_err = vol_err.min(get_u64(bytes, &mut at) as u32);
                let here = (get_u64(bytes, &mut at), get_u64(bytes, &mut at));
                if *clock.get_or_insert(here) != here {
                    // Blocks whose clocks part would go on out of lockstep (GPUs of
                    // different arithmetic could): stop every rank here, saying so.
                    let c = clock.unwrap_or(here);
                    eprintln!(
                        "error: the blocks' clocks parted: step {} at t = {:e} s against step {} at t = {:e} s (rank {})",
                        c.0,
                        f64::from_bits(c.1),
                        here.0,
                        f64::from_bits(here.1),
                        self.transport.rank()
                    );
                    self.transport.abort(4);
                }
                let cand = (dt, c, nan);
                if best.is_none_or(|x| crate::cpu::dt::better(cand, x)) {
                    best = Some(cand);
                    at_best = (cs, q);
                }
            }
        }
        for b in &mut self.blocks {
            b.backend.pending_dt = best;
        }
        let dt = t0.elapsed().as_secs_f64();
        for s in &mut self.comm_s {
            *s += dt;
        }
        let (_, _, nan) = best.expect("a block");
        let some = |x: f64| (!x.is_nan()).then_some(x);
        (vol_err, nan, some(at_best.0), some(at_best.1))
    }

    /// The whole grid's positions (x, y) of block `to`'s halo that block `from` owns (empty
    /// where they do not meet).
    fn halo_cells(&self, from: usize, to: usize) -> [Range<usize>; 2] {
        let (f, t) = (&self.parts[from], &self.parts[to]);
        let g = &self.layout;
        [0, 1].map(|a| {
            meet(
                &t.global(a, &t.held_positions(g, a)),
                &f.global(a, &f.owned_positions(g, a)),
            )
        })
    }

    /// Send every block whose halo holds cells this rank's blocks own the step inputs
    /// there (corner neighbours too); put what arrives in the halos, and mark their tiles
    /// as unknown.
    fn exchange_halos(&mut self) {
        let t0 = std::time::Instant::now();
        let n = self.parts.len();
        let mut out = Vec::new();
        let mut expect = Vec::new();
        for bi in 0..self.blocks.len() {
            let k = self.first + bi;
            let me = self.transport.rank();
            for m in (0..n).filter(|&m| m != k) {
                let them = self.transport.holder(m, n);
                let to_m = self.halo_cells(k, m);
                if !to_m[0].is_empty() && !to_m[1].is_empty() {
                    out.push(Msg {
                        from: k,
                        to: m,
                        from_rank: me,
                        to_rank: them,
                        bytes: self.pack(bi, &to_m),
                    });
                }
                let from_m = self.halo_cells(m, k);
                if !from_m[0].is_empty() && !from_m[1].is_empty() {
                    expect.push(Msg {
                        from: m,
                        to: k,
                        from_rank: them,
                        to_rank: me,
                        bytes: Vec::new(),
                    });
                }
            }
        }
        let got = self.transport.exchange(out, expect);
        for msg in got {
            let cells = self.halo_cells(msg.from, msg.to);
            self.unpack(msg.to - self.first, &cells, &msg.bytes);
        }
        let dt = t0.elapsed().as_secs_f64();
        for s in &mut self.comm_s {
            *s += dt;
        }
    }

    /// The step inputs of local block `bi` at the whole grid's positions `cells`.
    fn pack(&self, bi: usize, cells: &[Range<usize>; 2]) -> Vec<u8> {
        let b = &self.blocks[bi];
        let p = &self.parts[self.first + bi];
        let l = &b.backend.layout;
        let (cols, rows) = (p.local(0, &cells[0]), p.local(1, &cells[1]));
        let mut v: Vec<R> = Vec::new();
        let mut runs = Vec::new();
        for (name, s) in b.backend.f.arrays() {
            let s: &[R] = s;
            if !self.inputs.contains(&name) || !on_grid(s, l.n) {
                continue;
            }
            let arr = gpu_array(name);
            pieces(l, l, s.len() / l.n, (&cols, &rows), [0, 0], |a, _, n| {
                if b.gpu.is_some() {
                    runs.push((arr, a, n));
                } else {
                    v.extend_from_slice(&s[a..a + n])
                }
            });
        }
        if let Some(gpu) = &b.gpu {
            // A failed read sends zeros of the message's size (recorded: the step's end
            // stops the run on the failure).
            let n: usize = runs.iter().map(|r| r.2).sum();
            let got = gpu.read_runs(&runs).unwrap_or_else(|_| vec![0.0; n]);
            v = got.iter().map(|x| R::of(*x as f64)).collect();
        }
        bytemuck::cast_slice(&v).to_vec()
    }

    /// `pack`'s bytes into local block `bi`'s positions `cells` (the whole grid's).
    fn unpack(&mut self, bi: usize, cells: &[Range<usize>; 2], bytes: &[u8]) {
        let p = self.parts[self.first + bi].clone();
        let b = &mut self.blocks[bi];
        let l = b.backend.layout.clone();
        let (cols, rows) = (p.local(0, &cells[0]), p.local(1, &cells[1]));
        let vals: Vec<R> = bytemuck::pod_collect_to_vec(bytes);
        let on_gpu: Vec<f32> = match b.gpu {
            Some(_) => vals.iter().map(|x| x.f64() as f32).collect(),
            None => Vec::new(),
        };
        let mut runs = Vec::new();
        let mut k = 0;
        for (name, d) in b.backend.f.arrays_mut() {
            let d: &mut [R] = d;
            if !self.inputs.contains(&name) || !on_grid(d, l.n) {
                continue;
            }
            let arr = gpu_array(name);
            pieces(&l, &l, d.len() / l.n, (&cols, &rows), [0, 0], |a, _, n| {
                if on_gpu.is_empty() {
                    d[a..a + n].copy_from_slice(&vals[k..k + n]);
                } else {
                    runs.push((arr, a, &on_gpu[k..k + n]));
                }
                k += n;
            });
        }
        assert_eq!(k, vals.len(), "a halo message of another size");
        if let Some(gpu) = &b.gpu {
            gpu.write_runs(&runs);
            b.host_at.clear();
        }

        // Interior cells (0 the first) of the positions.
        let cells_of = |r: &Range<usize>, n: usize| {
            r.start.saturating_sub(GHOST).min(n)..r.end.saturating_sub(GHOST).min(n)
        };
        // (A GPU block's flags need no marks: its occupancy pass reads every tile each
        // step, and the halo's state at the step's start is exact; `on_gpu`.)
        b.backend
            .tiles
            .touch_cells(cells_of(&cols, l.nx), cells_of(&rows, l.ny));
    }

    /// Per-tile partials of `f(block, i, j)` over the local blocks' owned positions
    /// (`interior`: owned interior cells, else `Part::owned_positions`), gathered on rank 0
    /// and added in the whole grid's tile order.
    fn tile_total<const K: usize>(
        &mut self,
        interior: bool,
        f: impl Fn(&CpuBackend<R>, usize, usize) -> [f64; K] + Sync,
    ) -> [f64; K] {
        let g = &self.layout;
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let p = &self.parts[self.first + bi];
            let [cols, rows] = [0, 1].map(|a| {
                if interior {
                    let lo = p.own[a].start - p.span[a].start + GHOST;
                    lo..lo + p.own[a].len()
                } else {
                    p.owned_positions(g, a)
                }
            });
            let off = [p.span[0].start, p.span[1].start];
            let be = &b.backend;
            let parts = crate::cpu::reduce::tile_partials(g, off, (cols, rows), |i, j| f(be, i, j));
            for (t, s) in parts {
                put_u64(&mut mine, t as u64);
                for x in s {
                    put_u64(&mut mine, x.to_bits());
                }
            }
        }
        let mut parts: Vec<(usize, [f64; K])> = Vec::new();
        for bytes in self.transport.gather(mine) {
            let mut at = 0;
            while at < bytes.len() {
                let t = get_u64(&bytes, &mut at) as usize;
                parts.push((t, std::array::from_fn(|_| get_f64(&bytes, &mut at))));
            }
        }
        parts.sort_by_key(|p| p.0);
        crate::cpu::reduce::total(parts.into_iter().map(|p| p.1))
    }

    fn sums_all(&mut self) -> [f64; 5] {
        self.download(Some(&["vf0", "rho0", "e0", "ux0", "uy0"]));
        self.tile_total(true, |b, i, j| {
            let f = &b.f;
            let state = (&f.vf[0], &f.rho[0], &f.e[0], &f.ux[0], &f.uy[0]);
            crate::cpu::reduce::cell_sums(&b.layout, state, i, j).map(|v| v.f64())
        })
    }

    fn booked_all(&mut self) -> [f64; 3] {
        self.download(Some(&["disc"]));
        self.tile_total(false, |b, i, j| {
            crate::cpu::sliver::booked_at(&b.layout, &b.f, b.layout.idx(i, j))
        })
    }

    /// The whole grid's boundary books (face, node) on rank 0, each slot from the block
    /// owning it, in R.
    fn books_r(&mut self) -> (Vec<R>, Vec<R>) {
        self.download(Some(&["bflux", "bnode"]));
        let g = &self.layout;
        let (gp, gnp) = (g.perimeter(), g.node_perimeter());
        let mut mine: Vec<u8> = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let p = &self.parts[self.first + bi];
            let (lp, lnp) = (p.layout.perimeter(), p.layout.node_perimeter());
            let f = &b.backend.f;
            for (nodes, book, lper, gper) in [(false, &f.bflux, lp, gp), (true, &f.bnode, lnp, gnp)]
            {
                let planes = book.len() / lper;
                for (ls, gs, owned) in book_slots(g, p, nodes) {
                    if !owned {
                        continue;
                    }
                    for pl in 0..planes {
                        put_u64(&mut mine, (nodes as u64) << 63 | (pl * gper + gs) as u64);
                        put_u64(&mut mine, book[pl * lper + ls].f64().to_bits());
                    }
                }
            }
        }
        let f0 = &self.blocks[0].backend.f;
        let flux_planes = f0.bflux.len() / self.parts[self.first].layout.perimeter();
        let (mut bflux, mut bnode) = (vec![R::ZERO; flux_planes * gp], vec![R::ZERO; gnp]);
        for bytes in self.transport.gather(mine) {
            let mut at = 0;
            while at < bytes.len() {
                let slot = get_u64(&bytes, &mut at);
                let x = R::of(get_f64(&bytes, &mut at));
                let k = (slot & !(1 << 63)) as usize;
                if slot >> 63 == 1 {
                    bnode[k] = x;
                } else {
                    bflux[k] = x;
                }
            }
        }
        (bflux, bnode)
    }

    fn books_all(&mut self) -> (Vec<f64>, Vec<f64>) {
        let (a, b) = self.books_r();
        let f64s = |v: Vec<R>| v.into_iter().map(|x| x.f64()).collect();
        (f64s(a), f64s(b))
    }

    /// The whole grid's arrays `names` (`Fields::arrays` names) on rank 0, from the
    /// blocks' owned positions.
    fn assemble(&mut self, names: &[&str]) -> Vec<(String, Vec<R>)> {
        self.download(Some(names));
        let g = self.layout.clone();
        let own_rect = |p: &Part| [0, 1].map(|a| p.owned_positions(&g, a));
        let mut mine: Vec<R> = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let l = &b.backend.layout;
            let [cols, rows] = own_rect(&self.parts[self.first + bi]);
            for (name, s) in b.backend.f.arrays() {
                let s: &[R] = s;
                if names.contains(&name) && on_grid(s, l.n) {
                    pieces(l, l, s.len() / l.n, (&cols, &rows), [0, 0], |a, _, n| {
                        mine.extend_from_slice(&s[a..a + n])
                    });
                }
            }
        }
        let all = self.transport.gather(bytemuck::cast_slice(&mine).to_vec());
        if all.is_empty() {
            return Vec::new();
        }
        let f0 = self.blocks[0].backend.f.arrays();
        let n0 = self.blocks[0].backend.layout.n;
        // A placeholder array (one entry where the scene needs none) is every block's.
        let mut out: Vec<(String, Vec<R>, bool)> = f0
            .iter()
            .filter(|(name, _)| names.contains(name))
            .map(|(name, s)| match on_grid(s, n0) {
                true => (name.to_string(), vec![R::ZERO; s.len() / n0 * g.n], true),
                false => (name.to_string(), s.to_vec(), false),
            })
            .collect();
        // Rank r's bytes hold its blocks in order, each block its arrays in order.
        let n = self.parts.len();
        let mut k = 0;
        for (r, bytes) in all.iter().enumerate() {
            let vals: Vec<R> = bytemuck::pod_collect_to_vec(bytes);
            let mut at = 0;
            while k < n && self.transport.holder(k, n) == r {
                let p = &self.parts[k];
                let [cols, rows] = own_rect(p);
                let off = [p.span[0].start, p.span[1].start];
                for (_, v, _) in out.iter_mut().filter(|a| a.2) {
                    let planes = v.len() / g.n;
                    pieces(&g, &p.layout, planes, (&cols, &rows), off, |_, gl, n| {
                        v[gl..gl + n].copy_from_slice(&vals[at..at + n]);
                        at += n;
                    });
                }
                k += 1;
            }
            assert_eq!(at, vals.len(), "rank {r}'s fields of another size");
        }
        out.into_iter().map(|(k, v, _)| (k, v)).collect()
    }

    /// Every grid array of the whole grid assembled from the blocks' owned cells (the
    /// ghosts, and the last node row or column, at the grid's edges from the edge blocks),
    /// by `Fields::arrays` name: what the undivided run holds there (rank 0).
    pub fn owned_arrays(&mut self) -> Vec<(String, Vec<R>)> {
        self.download(None);
        let n0 = self.blocks[0].backend.layout.n;
        let names: Vec<&'static str> = self.blocks[0]
            .backend
            .f
            .arrays()
            .into_iter()
            .filter(|(name, a)| {
                !NOT_ON_THE_GRID.contains(name) && !a.is_empty() && a.len() % n0 == 0
            })
            .map(|(name, _)| name)
            .collect();
        self.assemble(&names)
    }

    /// The state as `CpuBackend::state_arrays` gives it for the whole grid (rank 0).
    fn state_all(&mut self) -> crate::checkpoint::Arrays {
        let grid = self.owned_arrays();
        let (bflux, bnode) = self.books_r();
        let names: Vec<&'static str> = self.blocks[0]
            .backend
            .f
            .arrays()
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        // The control block is every block's, but for the volume error: the whole grid's
        // first, from the blocks' own.
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            put_u64(
                &mut mine,
                self.global_cell(self.first + bi, b.backend.f.ctrl.vol_err) as u64,
            );
        }
        let vol_err = self
            .transport
            .gather(mine)
            .iter()
            .flat_map(|b| {
                b.chunks(8)
                    .map(|c| u64::from_le_bytes(c.try_into().unwrap()) as u32)
            })
            .min();
        if self.transport.rank() != 0 {
            return Vec::new();
        }
        let mut c = self.blocks[0].backend.f.ctrl;
        c.vol_err = vol_err.unwrap_or(u32::MAX);
        let ctrl = c.to_bytes();
        let mut v: crate::checkpoint::Arrays = Vec::new();
        for name in names {
            let bytes = match name {
                "bflux" => bytemuck::cast_slice::<R, u8>(&bflux).to_vec(),
                "bnode" => bytemuck::cast_slice::<R, u8>(&bnode).to_vec(),
                _ => match grid.iter().find(|(k, _)| k == name) {
                    Some((_, a)) => bytemuck::cast_slice::<R, u8>(a).to_vec(),
                    // A placeholder array (one entry, not on the grid).
                    None => {
                        let a = self.blocks[0].backend.f.arrays();
                        let s = a.iter().find(|(k, _)| *k == name).expect("array").1;
                        bytemuck::cast_slice::<R, u8>(s).to_vec()
                    }
                },
            };
            v.push((name.to_string(), bytes));
        }
        v.push(("ctrl".into(), ctrl));
        v
    }

    /// Every rank's blocks' load, on rank 0.
    fn gather_loads(&mut self) {
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let p = &self.parts[self.first + bi];
            // A GPU computes every material of a live tile.
            let (tiles, mats) = match &b.gpu {
                Some(g) => {
                    let t = g.live_tile_share().unwrap_or(1.0);
                    (t, t)
                }
                None => (
                    b.backend.tiles.live_share(),
                    b.backend.tiles.live_material_share(),
                ),
            };
            let mut s = format!(
                "{} {} {} {}",
                p.own[0].len() * p.own[1].len(),
                tiles,
                mats,
                self.comm_s[bi]
            );
            for (k, v) in &b.backend.pass_seconds {
                s += &format!(" {k}={v}");
            }
            mine.push(s);
        }
        let bytes = mine.join("\n").into_bytes();
        let all = self.transport.gather(bytes);
        self.loads = all
            .iter()
            .flat_map(|b| {
                String::from_utf8_lossy(b)
                    .lines()
                    .map(String::from)
                    .collect::<Vec<_>>()
            })
            .map(|line| {
                let w: Vec<&str> = line.split(' ').collect();
                let num = |k: usize| w.get(k).and_then(|x| x.parse().ok()).unwrap_or(0.0);
                Load {
                    cells: num(0) as usize,
                    live_tile_share: num(1),
                    live_material_share: num(2),
                    comm_s: num(3),
                    pass_s: w[4.min(w.len())..]
                        .iter()
                        .filter_map(|kv| kv.split_once('='))
                        .map(|(k, v)| (k.to_string(), v.parse().unwrap_or(0.0)))
                        .collect(),
                }
            })
            .collect();
    }

    /// Each block writes its owned cells' piece of the fields at `t` into `dir`; rank 0
    /// (`whole`: the fields derived for the whole grid) then writes the `.pvti` that joins
    /// them, once every rank has said it wrote its pieces.
    fn write_pieces(
        &mut self,
        whole: Option<&crate::derived::Derived>,
        t: f64,
        dir: &std::path::Path,
    ) -> Result<Vec<std::path::PathBuf>, String> {
        self.download(Some(&FIELD_ARRAYS));
        let mut mine = Vec::new();
        for (bi, b) in self.blocks.iter_mut().enumerate() {
            let k = self.first + bi;
            let p = &self.parts[k];
            let f = b.backend.fields();
            let d = crate::derived::Derived::new(&self.scenes[bi], &f);
            let cells = [0, 1].map(|a| {
                let lo = p.own[a].start - p.span[a].start;
                lo..lo + p.own[a].len()
            });
            let at = [p.span[0].start, p.span[1].start];
            if let Err(e) =
                crate::output::vtk::write_vti_piece(&d, &self.whole, &cells, at, k, t, dir)
            {
                mine.extend(format!("block {k}: {e}\n").into_bytes());
            }
        }
        let errors: Vec<String> = self
            .transport
            .gather(mine)
            .iter()
            .map(|b| String::from_utf8_lossy(b).to_string())
            .filter(|e| !e.is_empty())
            .collect();
        let Some(whole) = whole else {
            return Ok(Vec::new());
        };
        if !errors.is_empty() {
            return Err(errors.concat().trim_end().to_string());
        }
        let extents: Vec<[Range<usize>; 2]> = self.parts.iter().map(|p| p.own.clone()).collect();
        let pvti = crate::output::vtk::write_pvti(whole, &self.whole, &extents, t, dir)?;
        let mut files = vec![pvti];
        files.extend((0..self.parts.len()).map(|k| dir.join(crate::output::vtk::piece_name(t, k))));
        Ok(files)
    }

    /// "3 blocks along y", "2 × 2 blocks".
    fn describe_grid(&self) -> String {
        match self.grid {
            [n, 1] => format!("{n} blocks along x"),
            [1, n] => format!("{n} blocks along y"),
            [a, b] => format!("{a} × {b} blocks"),
        }
    }
}

/// Which GPU a rank's blocks step on (`Decomposed::on_gpu`).
#[derive(Clone, Debug)]
pub enum GpuPick {
    /// The adapter whose description contains this.
    Adapter(String),
    /// The process's rank among those on its machine: its hardware GPU in turn (several
    /// ranks per GPU where there are more ranks), else any adapter.
    LocalRank(usize),
}

/// GPU blocks (`Decomposed::on_gpu`).
impl<R: Real> Decomposed<R> {
    /// Step every local block on a GPU (`pick`: the adapter whose description contains a
    /// name, or the hardware GPU of a local rank, `GpuBackend::new_for_rank`). The GPU computes in f32 and skips
    /// quiet tiles where the deck does. Its halo tiles need no marks after an exchange, as
    /// the CPU path's do (`Tiles::touch_cells`): the GPU's occupancy pass reads every tile
    /// every step (the CPU path's leaves a quiet one unread, and its halo copy and its
    /// live materials trust the flags' history), and a halo's state at the start of a
    /// step is exact, so a quiet tile there is one whose all-zero outputs are what the
    /// owned cells within a step's reach read (tests/decomp.rs, with quiet halo tiles).
    pub fn on_gpu(mut self, pick: GpuPick) -> Result<Self, String> {
        self.put_on_gpu(&pick)?;
        Ok(self)
    }

    /// `on_gpu` in place (a recut puts its new blocks on the GPUs the old ones left).
    fn put_on_gpu(&mut self, pick: &GpuPick) -> Result<(), String> {
        if std::mem::size_of::<R>() != 4 {
            return Err("GPU blocks compute in f32: use --backend gpu without cpu64".into());
        }
        for (bi, b) in self.blocks.iter_mut().enumerate() {
            let scene = &self.scenes[bi];
            let gpu = match pick {
                GpuPick::Adapter(name) => GpuBackend::new(scene, Some(name.as_str())),
                GpuPick::LocalRank(k) => GpuBackend::new_for_rank(scene, *k),
            }
            .map_err(|e| format!("block {}: {e}", self.first + bi))?;
            b.gpu = Some(gpu);
            b.host_at.clear();
        }
        self.gpu_pick = Some(pick.clone());
        Ok(())
    }

    /// The GPU blocks' first failure, with the block.
    fn gpu_failure(&self) -> Option<String> {
        self.blocks.iter().enumerate().find_map(|(bi, b)| {
            let f = b.gpu.as_ref()?.failure()?;
            Some(format!("block {}: {f}", self.first + bi))
        })
    }

    /// Stop on a GPU block's failure: every local block stops; over several ranks, whose
    /// steps go in lockstep, the job ends with the message (the other ranks cannot go on).
    fn stop_on_gpu_failure(&mut self) -> bool {
        let Some(e) = self.gpu_failure() else {
            return false;
        };
        if self.transport.ranks() > 1 {
            eprintln!("error: rank {}: {e}", self.transport.rank());
            self.transport.abort(3);
        }
        for b in &mut self.blocks {
            b.backend.f.ctrl.running = 0;
        }
        true
    }

    /// One step of every GPU block: its passes up to eos_q_dt, the blocks' candidates
    /// reduced as `step` reduces them, the rest of its passes, then the halo exchange.
    fn step_gpu(&mut self) {
        let t0 = std::time::Instant::now();
        for b in &mut self.blocks {
            // Even a step that does not advance (the clock at t_stop) rewrites scratch.
            b.host_at.clear();
            let gpu = b.gpu.as_mut().expect("a GPU block");
            let Ok(c) = gpu.step_to_dt() else { continue };
            let f = &mut b.backend.f;
            // reduce_dt reads the candidate, its cell's cs and q and the volume error here.
            b.backend.pending_dt = Some((R::of(c.best.0 as f64), c.best.1, c.best.2));
            if (c.best.1 as usize) < f.cs.len() {
                let (cs, q): (&mut [R], &mut [R]) = (&mut f.cs, &mut f.q);
                cs[c.best.1 as usize] = R::of(c.cs_q.0 as f64);
                q[c.best.1 as usize] = R::of(c.cs_q.1 as f64);
            }
            f.ctrl.vol_err = c.vol_err;
        }
        if self.stop_on_gpu_failure() {
            return;
        }
        let (vol_err, nan, cs, q) = self.reduce_dt();
        for b in &mut self.blocks {
            let own_vol_err = b.backend.f.ctrl.vol_err;
            let best = b.backend.pending_dt.take().expect("reduce_dt's winner");
            let best = (best.0.f64() as f32, best.1, best.2);
            // As `step`: the winning cell's cs and q where it set dt without an error.
            let cs_q = (vol_err == u32::MAX && !nan)
                .then(|| cs.zip(q).map(|(c, q)| (c as f32, q as f32)))
                .flatten();
            let gpu = b.gpu.as_mut().expect("a GPU block");
            if gpu.finish_step(best, vol_err, cs_q).is_err() {
                continue;
            }
            b.backend.f.ctrl = cpu_control(&gpu.control_block(), own_vol_err);
        }
        if self.stop_on_gpu_failure() {
            return;
        }
        let per_block = t0.elapsed().as_secs_f64() / self.blocks.len() as f64;
        for b in &mut self.blocks {
            *b.backend.pass_seconds.entry("gpu_step").or_default() += per_block;
        }
        self.exchange_halos();
        self.stop_on_gpu_failure();
    }

    /// Read GPU blocks' arrays `names` (None: all) into their CPU backends, where they are
    /// not from this step already (what the driver reads is assembled from those).
    fn download(&mut self, names: Option<&[&str]>) {
        for b in &mut self.blocks {
            let Some(gpu) = b.gpu.as_ref() else { continue };
            let step = gpu.control_block().step;
            for (name, d) in b.backend.f.arrays_mut() {
                let d: &mut [R] = d;
                let wanted = names.is_none_or(|n| n.contains(&name));
                if !wanted || d.is_empty() || b.host_at.get(name) == Some(&step) {
                    continue;
                }
                let v = gpu.read_f32(gpu_array(name), d.len());
                for (x, y) in d.iter_mut().zip(&v) {
                    *x = R::of(*y as f64);
                }
                b.host_at.insert(name, step);
            }
        }
        // Over several ranks a failed read here would reach rank 0 as zeros.
        self.stop_on_gpu_failure();
    }

    /// Put every GPU block's CPU arrays and control block on its GPU (after a load).
    fn upload(&mut self) {
        for b in &mut self.blocks {
            let Some(gpu) = b.gpu.as_mut() else { continue };
            for (name, s) in b.backend.f.arrays() {
                let s: &[R] = s;
                if !s.is_empty() {
                    let v: Vec<f32> = s.iter().map(|x| x.f64() as f32).collect();
                    gpu.write_array(gpu_array(name), bytemuck::cast_slice(&v));
                }
            }
            let c = &b.backend.f.ctrl;
            gpu.write_array(Arr::Err, &c.vol_err.to_le_bytes());
            gpu.set_control(gpu_control(c));
            b.host_at.clear();
        }
    }
}

/// The CPU path's control block from a GPU's (the volume error is the CPU path's own word:
/// the GPU keeps it in a buffer of its own).
fn cpu_control<R: Real>(c: &crate::layout::Control, vol_err: u32) -> crate::cpu::CpuControl<R> {
    let r = |x: f32| R::of(x as f64);
    crate::cpu::CpuControl {
        t: r(c.t),
        t_comp: r(c.t_comp),
        dt: r(c.dt),
        dt_prev: r(c.dt_prev),
        dt_full: r(c.dt_full),
        t_stop: r(c.t_stop),
        dt_cs: r(c.dt_cs),
        dt_q: r(c.dt_q),
        step: c.step,
        running: c.running,
        error: c.error,
        error_cell: c.error_cell,
        dt_cell: c.dt_cell,
        vol_err,
    }
}

/// `cpu_control`'s inverse.
fn gpu_control<R: Real>(c: &crate::cpu::CpuControl<R>) -> crate::layout::Control {
    let f = |x: R| x.f64() as f32;
    crate::layout::Control {
        t: f(c.t),
        t_comp: f(c.t_comp),
        dt: f(c.dt),
        dt_prev: f(c.dt_prev),
        step: c.step,
        running: c.running,
        t_stop: f(c.t_stop),
        error: c.error,
        error_cell: c.error_cell,
        dt_cell: c.dt_cell,
        dt_full: f(c.dt_full),
        dt_cs: f(c.dt_cs),
        dt_q: f(c.dt_q),
        _pad: [0; 3],
    }
}

impl<R: Real> Drop for Decomposed<R> {
    fn drop(&mut self) {
        self.announce(&[CMD_QUIT]);
    }
}

impl<R: Real> Backend for Decomposed<R> {
    fn kind(&self) -> &'static str {
        match self.blocks[0].gpu {
            Some(_) => "gpu",
            None => "cpu",
        }
    }
    fn failure(&self) -> Option<String> {
        self.gpu_failure()
    }
    fn checkpoint_arrays(&self) -> &'static str {
        match self.blocks[0].gpu {
            Some(_) => "cpu",
            None => "",
        }
    }
    fn adapter(&self) -> String {
        let first = match &self.blocks[0].gpu {
            Some(g) => g.adapter(),
            None => self.blocks[0].backend.adapter(),
        };
        format!(
            "{}; {}, {}",
            first,
            self.describe_grid(),
            self.transport.describe()
        )
    }
    fn advance_to(&mut self, t_stop: f64, max_steps: u64) -> ControlHost {
        let mut cmd = vec![CMD_ADVANCE];
        put_u64(&mut cmd, t_stop.to_bits());
        put_u64(&mut cmd, max_steps);
        self.announce(&cmd);
        self.advance_all(t_stop, max_steps);
        self.control()
    }
    fn control(&mut self) -> ControlHost {
        // Cells in it (dt's, an error's) are the whole grid's already (`reduce_dt`).
        self.blocks[0].backend.control()
    }
    fn sums(&mut self) -> [f64; 5] {
        self.announce(&[CMD_SUMS]);
        self.sums_all()
    }
    fn booked(&mut self) -> [f64; 3] {
        self.announce(&[CMD_BOOKED]);
        self.booked_all()
    }
    fn inflow(&mut self) -> Vec<[f64; 4]> {
        self.announce(&[CMD_BOOKS]);
        let (bflux, _) = self.books_all();
        self.layout.inflow_by_side(&bflux)
    }
    fn inflow_energy(&mut self) -> f64 {
        self.announce(&[CMD_BOOKS]);
        let (bflux, bnode) = self.books_all();
        crate::solver::inflow_energy_of(&self.layout, &bflux, &bnode)
    }
    fn fields(&mut self) -> HostFields {
        self.announce(&[CMD_FIELDS]);
        let a = self.assemble(&FIELD_ARRAYS);
        let get = |name: &str| -> Vec<f32> {
            a.iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.iter().map(|x| x.f64() as f32).collect())
                .unwrap_or_default()
        };
        HostFields {
            vf: get("vf0"),
            rho: get("rho0"),
            e: get("e0"),
            ux: get("ux0"),
            uy: get("uy0"),
            sv: get("sv0"),
        }
    }
    fn precision(&self) -> &'static str {
        self.blocks[0].backend.precision()
    }
    /// The blocks' mean (each over its own tiles, halos included).
    fn live_tile_share(&self) -> Option<f64> {
        let b = &self.blocks[0].backend;
        let n = self.loads.len().max(1) as f64;
        b.tiles
            .enabled
            .then(|| self.loads.iter().map(|l| l.live_tile_share).sum::<f64>() / n)
    }
    fn live_material_share(&self) -> Option<f64> {
        let b = &self.blocks[0].backend;
        let n = self.loads.len().max(1) as f64;
        b.tiles.enabled.then(|| {
            self.loads
                .iter()
                .map(|l| l.live_material_share)
                .sum::<f64>()
                / n
        })
    }
    /// In one process the blocks' sum (they run one after the other); over several ranks
    /// the slowest block's, pass by pass.
    fn pass_seconds(&self) -> Vec<(&'static str, f64)> {
        let sequential = self.transport.ranks() == 1;
        let names: Vec<&'static str> = self.blocks[0]
            .backend
            .pass_seconds
            .keys()
            .copied()
            .collect();
        names
            .into_iter()
            .map(|k| {
                let v = self.loads.iter().filter_map(|l| l.pass_s.get(k).copied());
                (
                    k,
                    if sequential {
                        v.sum()
                    } else {
                        v.fold(0.0, f64::max)
                    },
                )
            })
            .collect()
    }
    fn serve(&mut self) {
        self.serve_commands()
    }
    /// A piece per block, written by the rank holding it, and a `.pvti` (rank 0).
    fn write_vti(
        &mut self,
        d: &crate::derived::Derived,
        t: f64,
        dir: &std::path::Path,
    ) -> Result<Vec<std::path::PathBuf>, String> {
        let mut cmd = vec![CMD_VTI];
        put_u64(&mut cmd, t.to_bits());
        cmd.extend_from_slice(dir.to_string_lossy().as_bytes());
        self.announce(&cmd);
        self.write_pieces(Some(d), t, dir)
    }
    fn decomposition(&self) -> Option<serde_json::Value> {
        let blocks: Vec<serde_json::Value> = self
            .parts
            .iter()
            .zip(&self.loads)
            .enumerate()
            .map(|(k, (p, l))| {
                serde_json::json!({
                    "rank": self.transport.holder(k, self.parts.len()),
                    "own_cells": [[p.own[0].start, p.own[0].end], [p.own[1].start, p.own[1].end]],
                    "halo_bytes_per_step": self.halo_bytes_from(k),
                    "cells": l.cells,
                    "live_tile_share": l.live_tile_share,
                    "exchange_s": l.comm_s,
                    "pass_s": l.pass_s.values().sum::<f64>(),
                })
            })
            .collect();
        let messages: usize = (0..self.parts.len())
            .map(|k| self.halo_messages_from(k))
            .sum();
        Some(serde_json::json!({
            "blocks": self.parts.len(),
            "grid": self.grid,
            "ranks": self.transport.ranks(),
            "halo_cells": HALO_ROWS,
            "halo_messages_per_step": messages,
            "rebalance_every_steps": self.rebalance.map(|r| r.every_steps),
            "recuts": self.recuts,
            "recut_s": self.recut_s,
            "per_block": blocks,
        }))
    }
    fn state_arrays(&mut self) -> crate::checkpoint::Arrays {
        self.announce(&[CMD_STATE]);
        self.state_all()
    }
    /// Every rank loads the whole grid's checkpoint and takes its blocks' cells (halos
    /// and ghosts included) and boundary books: no command, each rank reads it itself.
    fn load_state_arrays(&mut self, arrays: &BTreeMap<String, Vec<u8>>) -> Result<(), String> {
        let g = self.layout.clone();
        let (gp, gnp) = (g.perimeter(), g.node_perimeter());
        for (bi, b) in self.blocks.iter_mut().enumerate() {
            let p = &self.parts[self.first + bi];
            let mut mine = BTreeMap::new();
            for (name, s) in b.backend.f.arrays() {
                let src = arrays
                    .get(name)
                    .ok_or_else(|| format!("the checkpoint has no array \"{name}\""))?;
                let vals: Vec<R> = bytemuck::pod_collect_to_vec(src);
                let book = match name {
                    "bflux" => Some((false, gp, p.layout.perimeter())),
                    "bnode" => Some((true, gnp, p.layout.node_perimeter())),
                    _ => None,
                };
                let local: Vec<R> = if let Some((nodes, gper, lper)) = book {
                    let planes = s.len() / lper;
                    if vals.len() != planes * gper {
                        return Err(format!("array \"{name}\": another grid's boundary books"));
                    }
                    let mut v = vec![R::ZERO; s.len()];
                    for (ls, gs, _) in book_slots(&g, p, nodes) {
                        for pl in 0..planes {
                            v[pl * lper + ls] = vals[pl * gper + gs];
                        }
                    }
                    v
                } else if s.len() % p.layout.n == 0 && !s.is_empty() {
                    if vals.len() != s.len() / p.layout.n * g.n {
                        return Err(format!("array \"{name}\": another grid's size"));
                    }
                    slice_block(&g, &p.layout, [p.span[0].start, p.span[1].start], &vals)
                } else {
                    vals
                };
                mine.insert(
                    name.to_string(),
                    bytemuck::cast_slice::<R, u8>(&local).to_vec(),
                );
            }
            if let Some(c) = arrays.get("ctrl") {
                // The whole grid's first volume error, as this block's index where it owns
                // the cell.
                let mut ctrl = crate::cpu::CpuControl::<R>::from_bytes(c)
                    .ok_or("the checkpoint's control block has another size")?;
                let v = ctrl.vol_err;
                ctrl.vol_err = u32::MAX;
                if v != u32::MAX {
                    let (i, j) = (v as usize % g.w, v as usize / g.w);
                    let l = &p.layout;
                    let local = [
                        i.checked_sub(p.span[0].start),
                        j.checked_sub(p.span[1].start),
                    ];
                    if let [Some(li), Some(lj)] = local {
                        let lc = (li + l.w * lj) as u32;
                        if li < l.w && lj < l.h && owns(p, lc) {
                            ctrl.vol_err = lc;
                        }
                    }
                }
                mine.insert("ctrl".into(), ctrl.to_bytes());
            }
            b.backend.load_state_arrays(&mine)?;
        }
        self.upload();
        Ok(())
    }
}

impl<R: Real> Decomposed<R> {
    /// Halo messages block `k` sends each step (corner neighbours included).
    fn halo_messages_from(&self, k: usize) -> usize {
        (0..self.parts.len())
            .filter(|&m| m != k && self.halo_cells(k, m).iter().all(|r| !r.is_empty()))
            .count()
    }
    /// Bytes block `k` sends each step in its halo messages.
    fn halo_bytes_from(&self, k: usize) -> usize {
        let cells: usize = (0..self.parts.len())
            .filter(|&m| m != k)
            .map(|m| {
                self.halo_cells(k, m)
                    .iter()
                    .map(|r| r.len())
                    .product::<usize>()
            })
            .sum();
        cells * self.halo_bytes_per_cell()
    }
    /// Bytes a halo cell carries: the step inputs' entries per cell.
    pub fn halo_bytes_per_cell(&self) -> usize {
        let b = &self.blocks[0].backend;
        let n = b.layout.n;
        b.f.arrays()
            .into_iter()
            .filter(|(name, s)| self.inputs.contains(name) && !s.is_empty() && s.len() % n == 0)
            .map(|(_, s)| s.len() / n * std::mem::size_of::<R>())
            .sum()
    }
}

/// The arrays (by storage) a step reads before it writes them, in either step parity:
/// from the pass table, the first access of each storage buffer in the step's order. The
/// rest a step overwrites before any pass reads them (`passes::Access::Write`: every
/// entry a later pass reads; the entries near the cut side it does not reach the owned
/// cells through), so a block's halo needs only these.
pub fn step_inputs(schedule: &crate::schedule::Schedule, l: &Layout) -> Vec<&'static str> {
    use crate::passes::Access;
    let mut inputs = Vec::new();
    for rows in schedule.rows(l) {
        let mut seen = Vec::new();
        for row in rows {
            for io in &row.io {
                let buf = io.arr.storage().name();
                if io.access == Access::Uniform || seen.contains(&buf) {
                    continue;
                }
                seen.push(buf);
                if io.access != Access::Write && !inputs.contains(&buf) {
                    inputs.push(buf);
                }
            }
        }
    }
    inputs
}
