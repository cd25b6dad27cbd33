//! Domain decomposition by blocks of rows with deep halos: the part of running on several
//! machines that does not depend on the transport. Here the blocks step in one process,
//! in lockstep, and their halos are copied in memory; an MPI rank would hold one block and
//! send the same rows.
//!
//! A 2D grid is cut along y into blocks of whole tile rows. Each block is a scene of its
//! own: the rows it owns plus `HALO_ROWS` rows of each neighbour (its halo), on the same x
//! columns, with the same layout flags and geometry as the whole grid, and a transmitting
//! side where it was cut. It runs the whole schedule, every pass, on all its rows.
//!
//! Why the owned rows end every step bitwise as in the undivided run: within one step a
//! cell's outputs depend only on the state at the start of the step within the step's
//! reach, under 12 cells along an axis (cpu/tiles.rs, module notes); the halo is 16 rows
//! deep, so an owned cell's reach lies inside the block, where the start-of-step state is
//! the undivided run's: every array a step reads before it writes it (`step_inputs`, from
//! the pass table: the state's copy 0, uⁿ, and the per-cell accumulators), the others
//! being overwritten before any pass reads them. What the cut side's ghosts do reaches at
//! most 12 rows into the halo. After each step every block's halo rows of those arrays
//! are copied from the blocks that own them (one message per neighbour and step), so the
//! next step starts exact again. The one value a step takes from outside its
//! reach is dt: every block's eos_q_dt reduces over its owned rows only, and the blocks'
//! candidates are reduced in the order of `cpu::dt::better` with global cell indices, so
//! the step is the undivided run's. A volume error counts only in owned rows, the same way.
//! The halo tiles are marked occupied and live after each copy (`Tiles::touch_rows`): their
//! state came from outside, so the skipping flags' history does not describe it.
//!
//! Not yet here: splits along x (axisymmetric geometry is a function of the column, so a
//! split along x needs the column offset in `Layout`), the conservation sums, boundary
//! books and outputs assembled from the blocks, and the MPI transport.

use std::ops::Range;

use crate::layout::{Layout, BC_TRANSMIT, GHOST, TILE};
use crate::real::Real;
use crate::scene::Scene;
use crate::schedule::Pass;
use crate::solver::CpuBackend;

/// Rows of each neighbour a block holds: one tile row, beyond a step's reach (< 12).
pub const HALO_ROWS: usize = TILE;

/// One block: its backend, the global interior rows it owns and those it holds.
pub struct Block<R: Real> {
    pub backend: CpuBackend<R>,
    pub own: Range<usize>,
    pub span: Range<usize>,
}

/// A grid cut into blocks of rows that step together.
pub struct Decomposed<R: Real> {
    pub blocks: Vec<Block<R>>,
    /// The whole grid's layout.
    pub layout: Layout,
}

/// Arrays that are not fields on the grid (per-block books and the control block).
const NOT_ON_THE_GRID: [&str; 2] = ["bflux", "bnode"];

/// The scene of the rows `span` (global interior rows) of `scene`, cut sides transmitting.
fn block_scene(scene: &Scene, span: &Range<usize>) -> Scene {
    let g = &scene.layout;
    let mut l = g.clone();
    l.ny = span.len();
    l.h = l.ny + 2 * GHOST + 1;
    l.n = l.w * l.h;
    l.y0 = g.y0 + span.start as f32 * g.dy;
    let mut deck = scene.deck.clone();
    deck.grid.cells[1] = l.ny;
    deck.grid.lower_m[1] = g.y0 as f64 + span.start as f64 * g.dy as f64;
    deck.grid.upper_m[1] = g.y0 as f64 + span.end as f64 * g.dy as f64;
    let mut params = scene.params;
    if span.start > 0 {
        params.bc_kind[2] = BC_TRANSMIT;
    }
    if span.end < g.ny {
        params.bc_kind[3] = BC_TRANSMIT;
    }
    // Array rows: local row r is global row r + span.start (ghost rows included).
    let n = l.n;
    let rows = |v: &[f32]| -> Vec<f32> {
        let planes = v.len() / g.n;
        let mut out = Vec::with_capacity(planes * n);
        for p in 0..planes {
            let a = p * g.n + span.start * g.w;
            out.extend_from_slice(&v[a..a + n]);
        }
        out
    };
    let (vf, rho, e) = (rows(&scene.vf), rows(&scene.rho), rows(&scene.e));
    let (ux, uy) = (rows(&scene.ux), rows(&scene.uy));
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

impl<R: Real> Decomposed<R> {
    /// Cut `scene` into `n` blocks of whole tile rows, as even as the tile rows allow.
    pub fn new(scene: &Scene, n: usize) -> Result<Self, String> {
        let g = &scene.layout;
        if g.dim < 2 {
            return Err("a split along y needs a 2D grid".into());
        }
        let tile_rows = g.ny.div_ceil(TILE);
        if n == 0 || n > tile_rows {
            return Err(format!(
                "{n} blocks: the grid has {tile_rows} tile rows of {TILE} cells to share"
            ));
        }
        let blocks = (0..n)
            .map(|k| {
                let (t0, t1) = (k * tile_rows / n, (k + 1) * tile_rows / n);
                let own = t0 * TILE..(t1 * TILE).min(g.ny);
                let span = own.start.saturating_sub(HALO_ROWS)..(own.end + HALO_ROWS).min(g.ny);
                let mut backend = CpuBackend::new(&block_scene(scene, &span));
                let lo = own.start - span.start + GHOST;
                backend.dt_rows = Some(lo..lo + own.len());
                Block { backend, own, span }
            })
            .collect();
        Ok(Decomposed {
            blocks,
            layout: g.clone(),
        })
    }

    /// Advance every block by up to `max_steps` steps towards `t_stop`, in lockstep.
    pub fn advance_to(&mut self, t_stop: f64, max_steps: u64) {
        for b in &mut self.blocks {
            let c = &mut b.backend.f.ctrl;
            c.t_stop = R::of(t_stop);
            if c.error == 0 {
                c.running = 1;
            }
        }
        let mut k = 0;
        while k < max_steps && self.blocks[0].backend.f.ctrl.running != 0 {
            self.step();
            k += 1;
        }
    }

    /// One step of every block, pass by pass, with dt and the volume check reduced over
    /// the owned rows, then the halo copies.
    fn step(&mut self) {
        let w = self.layout.w;
        let b0 = &self.blocks[0].backend;
        let passes = b0.schedule.steps[(b0.f.ctrl.step % 2) as usize].clone();
        for p in passes {
            if p == Pass::DtFinalize {
                self.reduce_dt(w);
            }
            for b in &mut self.blocks {
                b.backend.exec(p);
            }
        }
        self.copy_halos();
    }

    /// The blocks' dt candidates (owned rows) and volume errors (owned rows), reduced with
    /// global cell indices in `better`'s order, handed to every block.
    fn reduce_dt(&mut self, w: usize) {
        let mut best: Option<(R, u32, bool)> = None;
        let mut vol_err = u32::MAX;
        for b in &mut self.blocks {
            let shift = (b.span.start * w) as u32;
            let (dt, c, nan) = b.backend.pending_dt.expect("eos_q_dt before dt_finalize");
            let cand = (dt, c.saturating_add(shift), nan);
            if best.is_none_or(|x| crate::cpu::dt::better(cand, x)) {
                best = Some(cand);
            }
            let v = b.backend.f.ctrl.vol_err;
            if v != u32::MAX {
                let row = v as usize / w;
                let own = &b.backend.dt_rows.clone().expect("owned rows");
                if own.contains(&row) {
                    vol_err = vol_err.min(v + shift);
                }
            }
        }
        for b in &mut self.blocks {
            b.backend.pending_dt = best;
            b.backend.f.ctrl.vol_err = vol_err;
        }
    }

    /// Copy the step inputs' halo rows from the blocks that own them.
    fn copy_halos(&mut self) {
        let w = self.layout.w;
        for k in 0..self.blocks.len().saturating_sub(1) {
            let (lo, hi) = self.blocks.split_at_mut(k + 1);
            let (a, b) = (&mut lo[k], &mut hi[0]);
            // a's high halo from b's rows, b's low halo from a's.
            copy_rows(b, a, a.own.end..a.span.end, w);
            copy_rows(a, b, b.span.start..b.own.start, w);
        }
    }

    /// Every grid array of the whole grid assembled from the blocks' owned rows (ghost rows
    /// and node rows beyond the owned cells from the block that holds them nearest), in
    /// `state_arrays` order and names: what the undivided run holds there.
    pub fn owned_arrays(&self) -> Vec<(String, Vec<R>)> {
        let g = &self.layout;
        let names: Vec<&str> = self.blocks[0]
            .backend
            .f
            .arrays()
            .into_iter()
            .map(|(name, _)| name)
            .collect();
        let mut out = Vec::new();
        for (ai, name) in names.iter().enumerate() {
            if NOT_ON_THE_GRID.contains(name) {
                continue;
            }
            let arr0 = self.blocks[0].backend.f.arrays()[ai].1.len();
            let n0 = self.blocks[0].backend.layout.n;
            if arr0 == 0 || arr0 % n0 != 0 {
                continue;
            }
            let planes = arr0 / n0;
            let mut v = vec![R::ZERO; planes * g.n];
            for (bi, b) in self.blocks.iter().enumerate() {
                let src: &[R] = b.backend.f.arrays()[ai].1;
                let n = b.backend.layout.n;
                // Array rows this block supplies: its owned rows, and the ghost rows (and
                // the last node row) at the grid's edges.
                let first = if bi == 0 { 0 } else { b.own.start + GHOST };
                let last = if bi + 1 == self.blocks.len() {
                    g.h
                } else {
                    b.own.end + GHOST
                };
                for p in 0..planes {
                    for r in first..last {
                        let lr = r - b.span.start;
                        let (d, s) = (p * g.n + r * g.w, p * n + lr * g.w);
                        v[d..d + g.w].copy_from_slice(&src[s..s + g.w]);
                    }
                }
            }
            out.push((name.to_string(), v));
        }
        out
    }
}

/// The arrays (by storage) a step reads before it writes them, in either step parity:
/// from the pass table, the first access of each storage buffer in the step's order. The
/// rest a step overwrites before any pass reads them (`passes::Access::Write`: every
/// entry a later pass reads; the entries near the cut side it does not reach the owned
/// rows through), so a block's halo needs only these.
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

/// Copy the global interior rows `rows` of the step's input arrays (`step_inputs`) from
/// block `from` to `to`.
fn copy_rows<R: Real>(from: &Block<R>, to: &mut Block<R>, rows: Range<usize>, w: usize) {
    let inputs = step_inputs(&to.backend.schedule, &to.backend.layout);
    if rows.is_empty() {
        return;
    }
    let (nf, nt) = (from.backend.layout.n, to.backend.layout.n);
    let src = from.backend.f.arrays();
    let dst = to.backend.f.arrays_mut();
    for ((name, s), (_, d)) in src.into_iter().zip(dst) {
        let (s, d): (&[R], &mut [R]) = (s, d);
        if NOT_ON_THE_GRID.contains(&name) || s.is_empty() || s.len() % nf != 0 {
            continue;
        }
        if !inputs.contains(&name) {
            continue;
        }
        for p in 0..s.len() / nf {
            for r in rows.clone() {
                let (rs, rd) = (r + GHOST - from.span.start, r + GHOST - to.span.start);
                let (a, b) = (p * nf + rs * w, p * nt + rd * w);
                d[b..b + w].copy_from_slice(&s[a..a + w]);
            }
        }
    }
    let lo = rows.start - to.span.start;
    to.backend.tiles.touch_rows(lo..lo + rows.len());
}
