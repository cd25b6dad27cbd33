//! Domain decomposition by blocks of rows with deep halos: the part of running on several
//! machines that does not depend on the transport. Here the blocks step in one process,
//! in lockstep, and their halos are copied in memory; an MPI rank would hold one block and
//! send the same rows.
//!
//! A grid is cut along x or y into blocks of whole tiles (16 cells) along that axis. Each
//! block is a scene of its own: the rows (or columns) it owns plus `HALO_ROWS` of each
//! neighbour's (its halo), all of the other axis, with the same layout flags and geometry
//! as the whole grid (a block along x computes its radii from the whole grid's columns,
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
//! most 12 cells into the halo. After each step every block's halo cells of those arrays
//! are copied from the blocks that own them (one message per neighbour and step), so the
//! next step starts exact again. The one value a step takes from outside its
//! reach is dt: every block's eos_q_dt reduces over its owned cells only, and the blocks'
//! candidates are reduced in the order of `cpu::dt::better` with global cell indices, so
//! the step is the undivided run's. A volume error counts only in owned cells, the same way.
//! The halo tiles are marked occupied and live after each copy (`Tiles::touch_rows`): their
//! state came from outside, so the skipping flags' history does not describe it.
//!
//! Not yet here: blocks along both axes at once, the conservation sums, boundary books and
//! outputs assembled from the blocks, and the MPI transport.

use std::ops::Range;

use crate::layout::{Layout, BC_TRANSMIT, GHOST, TILE};
use crate::real::Real;
use crate::scene::Scene;
use crate::schedule::Pass;
use crate::solver::CpuBackend;

/// Cells of each neighbour a block holds across a cut: one tile, beyond a step's reach
/// (< 12).
pub const HALO_ROWS: usize = TILE;

/// One block: its backend, and the whole grid's interior cells along the cut axis it owns
/// and those it holds.
pub struct Block<R: Real> {
    pub backend: CpuBackend<R>,
    pub own: Range<usize>,
    pub span: Range<usize>,
}

/// A grid cut into blocks along one axis that step together.
pub struct Decomposed<R: Real> {
    pub blocks: Vec<Block<R>>,
    /// The whole grid's layout, and the axis cut (0: x, blocks of columns; 1: y, of rows).
    pub layout: Layout,
    pub axis: usize,
    /// The arrays a halo carries (`step_inputs`), found once.
    inputs: Vec<&'static str>,
}

/// Arrays that are not fields on the grid (per-block books and the control block).
const NOT_ON_THE_GRID: [&str; 2] = ["bflux", "bnode"];

/// The array index ranges of a block's array (local) and the whole grid's (global) that
/// cover the same cells: per plane, the rows (axis 1) or, row by row, the columns (axis 0).
/// `f(local, global, len)` for each contiguous piece of `span` cells along the axis from
/// array position `at` (local) and `at + span.start` (global).
fn pieces(
    g: &Layout,
    b: &Layout,
    axis: usize,
    planes: usize,
    local: Range<usize>,
    span_start: usize,
    mut f: impl FnMut(usize, usize, usize),
) {
    for p in 0..planes {
        if axis == 1 {
            // Whole rows: local array row r is global row r + span_start.
            let n = local.len() * g.w;
            f(
                p * b.n + local.start * g.w,
                p * g.n + (local.start + span_start) * g.w,
                n,
            );
        } else {
            for r in 0..g.h {
                let (lb, gb) = (p * b.n + r * b.w, p * g.n + r * g.w);
                f(lb + local.start, gb + local.start + span_start, local.len());
            }
        }
    }
}

/// The scene of the cells `span` (the whole grid's interior cells along `axis`) of
/// `scene`, cut sides transmitting.
fn block_scene(scene: &Scene, axis: usize, span: &Range<usize>) -> Scene {
    let g = &scene.layout;
    let mut l = g.clone();
    let mut deck = scene.deck.clone();
    let mut params = scene.params;
    let cut_lo = span.start > 0;
    let cut_hi = span.end < if axis == 0 { g.nx } else { g.ny };
    if axis == 1 {
        l.ny = span.len();
        l.h = l.ny + 2 * GHOST + 1;
        l.y0 = g.y0 + span.start as f32 * g.dy;
        deck.grid.lower_m[1] = g.y0 as f64 + span.start as f64 * g.dy as f64;
        deck.grid.upper_m[1] = g.y0 as f64 + span.end as f64 * g.dy as f64;
    } else {
        l.nx = span.len();
        l.w = l.nx + 2 * GHOST + 1;
        l.i0 = g.i0 + span.start;
        deck.grid.lower_m[0] = g.x0 as f64 + span.start as f64 * g.dx as f64;
        deck.grid.upper_m[0] = g.x0 as f64 + span.end as f64 * g.dx as f64;
    }
    l.n = l.w * l.h;
    deck.grid.cells[axis] = span.len();
    if cut_lo {
        params.bc_kind[2 * axis] = BC_TRANSMIT;
    }
    if cut_hi {
        params.bc_kind[2 * axis + 1] = BC_TRANSMIT;
    }
    // Every array position of the block, ghosts included, is a cell of the whole grid.
    let cells = if axis == 1 { l.h } else { l.w };
    let slice = |v: &[f32]| -> Vec<f32> {
        let planes = v.len() / g.n;
        let mut out = vec![0.0; planes * l.n];
        pieces(g, &l, axis, planes, 0..cells, span.start, |a, b, n| {
            out[a..a + n].copy_from_slice(&v[b..b + n])
        });
        out
    };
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

impl<R: Real> Decomposed<R> {
    /// Cut `scene` along `axis` (0: x, 1: y) into `n` blocks of whole tiles, as even as the
    /// tiles allow.
    pub fn new(scene: &Scene, n: usize, axis: usize) -> Result<Self, String> {
        let g = &scene.layout;
        if axis >= g.dim {
            return Err(format!(
                "a cut along axis {axis} needs a {}D grid",
                axis + 1
            ));
        }
        let cells = if axis == 0 { g.nx } else { g.ny };
        let tiles = cells.div_ceil(TILE);
        if n == 0 || n > tiles {
            return Err(format!(
                "{n} blocks: the grid has {tiles} tiles of {TILE} cells along the cut to share"
            ));
        }
        let blocks = (0..n)
            .map(|k| {
                let (t0, t1) = (k * tiles / n, (k + 1) * tiles / n);
                let own = t0 * TILE..(t1 * TILE).min(cells);
                let span = own.start.saturating_sub(HALO_ROWS)..(own.end + HALO_ROWS).min(cells);
                let bs = block_scene(scene, axis, &span);
                let l = &bs.layout;
                let mut backend = CpuBackend::new(&bs);
                let lo = own.start - span.start + GHOST;
                let mine = lo..lo + own.len();
                backend.dt_cells = Some(if axis == 0 {
                    [mine, GHOST..GHOST + l.ny]
                } else {
                    [GHOST..GHOST + l.nx, mine]
                });
                Block { backend, own, span }
            })
            .collect::<Vec<Block<R>>>();
        let b0 = &blocks[0].backend;
        let inputs = step_inputs(&b0.schedule, &b0.layout);
        Ok(Decomposed {
            blocks,
            layout: g.clone(),
            axis,
            inputs,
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
    /// the owned cells, then the halo copies.
    fn step(&mut self) {
        let b0 = &self.blocks[0].backend;
        let passes = b0.schedule.steps[(b0.f.ctrl.step % 2) as usize].clone();
        for p in passes {
            if p == Pass::DtFinalize {
                self.reduce_dt();
            }
            for b in &mut self.blocks {
                b.backend.exec(p);
            }
        }
        self.copy_halos();
    }

    /// A block's cell index as the whole grid's.
    fn global_cell(&self, b: &Block<R>, c: u32) -> u32 {
        let (w, g) = (b.backend.layout.w, &self.layout);
        let (i, j) = (c as usize % w, c as usize / w);
        let (i, j) = if self.axis == 0 {
            (i + b.span.start, j)
        } else {
            (i, j + b.span.start)
        };
        (i + g.w * j) as u32
    }

    /// The blocks' dt candidates (owned cells) and volume errors (owned cells), reduced with
    /// the whole grid's cell indices in `better`'s order, handed to every block.
    fn reduce_dt(&mut self) {
        let mut best: Option<(R, u32, bool)> = None;
        let mut vol_err = u32::MAX;
        for b in &self.blocks {
            let (dt, c, nan) = b.backend.pending_dt.expect("eos_q_dt before dt_finalize");
            let cand = (dt, self.global_cell(b, c), nan);
            if best.is_none_or(|x| crate::cpu::dt::better(cand, x)) {
                best = Some(cand);
            }
            let v = b.backend.f.ctrl.vol_err;
            if v != u32::MAX {
                let w = b.backend.layout.w;
                let along = if self.axis == 0 {
                    v as usize % w
                } else {
                    v as usize / w
                };
                let own = b.backend.dt_cells.clone().expect("owned cells");
                if own[self.axis].contains(&along) {
                    vol_err = vol_err.min(self.global_cell(b, v));
                }
            }
        }
        for b in &mut self.blocks {
            b.backend.pending_dt = best;
            b.backend.f.ctrl.vol_err = vol_err;
        }
    }

    /// Copy the step inputs' halo cells from the blocks that own them.
    fn copy_halos(&mut self) {
        let (g, axis, inputs) = (&self.layout, self.axis, &self.inputs);
        for k in 0..self.blocks.len().saturating_sub(1) {
            let (lo, hi) = self.blocks.split_at_mut(k + 1);
            let (a, b) = (&mut lo[k], &mut hi[0]);
            // a's high halo from b's cells, b's low halo from a's.
            copy_cells(g, axis, inputs, b, a, a.own.end..a.span.end);
            copy_cells(g, axis, inputs, a, b, b.span.start..b.own.start);
        }
    }

    /// Every grid array of the whole grid assembled from the blocks' owned cells (the
    /// ghosts, and the last node row or column, at the grid's edges from the edge blocks),
    /// by `Fields::arrays` name: what the undivided run holds there.
    pub fn owned_arrays(&self) -> Vec<(String, Vec<R>)> {
        let g = &self.layout;
        let f0 = self.blocks[0].backend.f.arrays();
        let n0 = self.blocks[0].backend.layout.n;
        let mut out = Vec::new();
        for (ai, (name, a0)) in f0.iter().enumerate() {
            if NOT_ON_THE_GRID.contains(name) || a0.is_empty() || a0.len() % n0 != 0 {
                continue;
            }
            let planes = a0.len() / n0;
            let mut v = vec![R::ZERO; planes * g.n];
            let cells = if self.axis == 0 { g.w } else { g.h };
            for (bi, b) in self.blocks.iter().enumerate() {
                let src: &[R] = b.backend.f.arrays()[ai].1;
                let first = if bi == 0 { 0 } else { b.own.start + GHOST };
                let last = if bi + 1 == self.blocks.len() {
                    cells
                } else {
                    b.own.end + GHOST
                };
                let local = first - b.span.start..last - b.span.start;
                let bl = &b.backend.layout;
                pieces(g, bl, self.axis, planes, local, b.span.start, |l, gl, n| {
                    v[gl..gl + n].copy_from_slice(&src[l..l + n])
                });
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

/// Copy the whole grid's interior cells `along` (along the cut axis) of the step's input
/// arrays (`inputs`, `step_inputs`) from block `from` to `to`, and mark their tiles as
/// unknown.
fn copy_cells<R: Real>(
    g: &Layout,
    axis: usize,
    inputs: &[&str],
    from: &Block<R>,
    to: &mut Block<R>,
    along: Range<usize>,
) {
    if along.is_empty() {
        return;
    }
    let (lf, lt) = (from.backend.layout.clone(), to.backend.layout.clone());
    let src = from.backend.f.arrays();
    let dst = to.backend.f.arrays_mut();
    for ((name, s), (_, d)) in src.into_iter().zip(dst) {
        let (s, d): (&[R], &mut [R]) = (s, d);
        if !inputs.contains(&name) || s.is_empty() || s.len() % lf.n != 0 {
            continue;
        }
        let planes = s.len() / lf.n;
        // The cells as array positions of `to`, and of `from` (both from the whole grid's).
        let at_to = along.start + GHOST - to.span.start..along.end + GHOST - to.span.start;
        let shift = to.span.start as isize - from.span.start as isize;
        pieces(g, &lt, axis, planes, at_to, 0, |l, _, n| {
            // The same cells in `from`: along the axis shifted by the spans' difference.
            let (p, rest) = (l / lt.n, l % lt.n);
            let (r, c) = (rest / lt.w, rest % lt.w);
            let (r, c) = if axis == 0 {
                (r, (c as isize + shift) as usize)
            } else {
                ((r as isize + shift) as usize, c)
            };
            let a = p * lf.n + r * lf.w + c;
            d[l..l + n].copy_from_slice(&s[a..a + n]);
        });
    }
    let lo = along.start - to.span.start;
    if axis == 0 {
        to.backend.tiles.touch_cols(lo..lo + along.len());
    } else {
        to.backend.tiles.touch_rows(lo..lo + along.len());
    }
}
