//! Quiet-tile skipping (docs/performance.md, "Quiet tiles"): the CPU twins of the passes
//! `tile_occupancy` and `tile_live` (shaders/tiles.wgsl, whose flags live in the control
//! block's tail), and the flags the CPU passes read.
//!
//! The interior is cut into `TILE` × `TILE` tiles. A tile is *occupied* at the start of a
//! step when any state word of its cells or nodes (every material's fraction, density,
//! energy and strength state in copy 0, and the node velocity uⁿ) has a bit set: void that
//! no material ever reached holds +0 there. A pass skips the cells and nodes of a tile that
//! is not *live*; a tile is live when it or one of its 8 neighbours was occupied at the
//! start of this step or of the last one, or when it or a neighbour lies on a side that
//! feeds the grid (a velocity or non-reflecting boundary).
//!
//! Why skipping leaves every result bitwise as it would be without it: within one step a
//! cell's outputs depend only on the start-of-step state within the step's reach, which is
//! below one tile: each pass reads at most 2 cells or nodes away, and chained pass by pass
//! (the Lagrangian step ~1.5, the first sweep with its 3×3 PLIC normals ~3.5, the momentum
//! sweep ~6, ke_fix, the sliver target and gather ~8) it stays under 12 cells along an axis.
//! A skipped tile and
//! its neighbours held +0 state at the start of this step and of the last one, so its
//! outputs of this step are each pass's value for all-zero inputs, which does not depend on
//! dt or t (every such term is multiplied by a zero mass, volume or velocity). The last
//! step computed the tile (live then through the hysteresis) from the same all-zero inputs
//! and stored exactly those values, in both ping-pong copies; nothing else writes a quiet
//! tile. The "nothing here" codes must be +0 as well: a quiet cell's `mflux` holds the
//! last step's sliver code when a live node beside it reads it as a mass flux, so
//! `SLIVER_KEEP` is 0 (asserted below), the mass flux of a void face.
//! `tests/tiles.rs` checks the invariant on decks with void, bitwise.
//!
//! Per material (CPU path only): the occupancy keeps one bit per material (any of its state
//! words set in the tile), and a live tile's *live materials* (`mats`) are those occupied in
//! it or a neighbour at the start of this step or the last. The remap sweep
//! (`advect_cell`), whose per-material loads and stores dominate a multi-material cell,
//! leaves out a material that is not live in the cell's tile. The same argument, restricted
//! to that material, makes this exact: it held +0 within the step's reach at the start of
//! this step and the last, so it sends no volume and its budget is zeros (which leave the
//! cell's sums as they are), and the stores the sweep would make, the zeros of an emptied
//! material, are what both copies already hold, since the last step stored them or also
//! left them (by induction from the first step, when every material counts as live). The
//! other passes compute every material (they store scratch arrays that share storage, and
//! leaving their absent materials out measured no faster); what they write for a material
//! with +0 state is +0 again, which `tests/tiles.rs` checks word by word after every step
//! of a four-material deck. The scan reads, in a live tile, only the materials that were
//! live there in the last step (the others still hold +0). The GPU computes every material
//! of a live tile: the same values.

use crate::layout::{Layout, Params, BC_OPEN, BC_VELOCITY, GHOST};
use crate::real::Real;
use rayon::prelude::*;

use super::view::TileOccupancy;
use super::Buf;

fn bytes<R: Real>(b: &Buf<R>) -> &[u8] {
    let values: &[R] = b;
    bytemuck::cast_slice(values)
}

const _: () = assert!(crate::layout::SLIVER_KEEP == 0);

/// Occupancy bit of the node velocities (bits 0..MAX_MATERIALS are the materials').
const NODE_BIT: u16 = 1 << 8;
/// Every material and the nodes.
const ALL_BITS: u16 = u16::MAX;
const _: () = assert!(crate::layout::MAX_MATERIALS <= 8);

pub use crate::layout::TILE;

pub struct Tiles {
    pub enabled: bool,
    nx: usize,
    ny: usize,
    tx: usize,
    ty: usize,
    /// Occupancy at the start of the last two steps, by step parity: bit m set when some
    /// state word of material m in the tile is set, bit `NODE_BIT` for the node velocity.
    occ: [Vec<u16>; 2],
    live: Vec<bool>,
    /// This step's live materials by tile: bit m when material m is occupied in the tile
    /// or one of its 8 neighbours at the start of this step or of the last one (every
    /// material on a tile near a feeding side). Bits only of live tiles.
    live_mats: Vec<u16>,
    /// Any live tile in this tile row.
    row_live: Vec<bool>,
    /// Tiles on a side that feeds the grid: counted as occupied every step.
    forced: Vec<bool>,
    /// Live tiles summed over the steps, and tiles × steps (the occupied share of the run).
    pub live_tile_steps: u64,
    pub tile_steps: u64,
    /// The deck's materials as bits, and their live bits summed over tiles and steps.
    mat_bits: u16,
    pub live_material_tile_steps: u64,
}

impl Tiles {
    pub fn new(l: &Layout, prm: &Params, enabled: bool) -> Tiles {
        let (tx, ty) = l.tiles_xy();
        let mat_bits = ((1u32 << l.nmat) - 1) as u16;
        let feeds = |k: usize| k < 2 * l.dim && matches!(prm.bc_kind[k], BC_VELOCITY | BC_OPEN);
        let mut forced = vec![false; tx * ty];
        for b in 0..ty {
            for a in 0..tx {
                forced[a + tx * b] = (a == 0 && feeds(0))
                    || (a == tx - 1 && feeds(1))
                    || (b == 0 && feeds(2))
                    || (b == ty - 1 && feeds(3));
            }
        }
        Tiles {
            enabled,
            nx: l.nx,
            ny: l.ny,
            tx,
            ty,
            // Nothing is known before the first step: every tile counts as occupied.
            occ: [vec![ALL_BITS; tx * ty], vec![ALL_BITS; tx * ty]],
            live: vec![true; tx * ty],
            live_mats: vec![mat_bits; tx * ty],
            row_live: vec![true; ty],
            forced,
            live_tile_steps: 0,
            tile_steps: 0,
            mat_bits,
            live_material_tile_steps: 0,
        }
    }

    /// Forget what the flags know (a state was loaded that they do not describe): every
    /// tile counts as occupied and live again, as before the first step.
    pub fn forget(&mut self) {
        for o in self.occ.iter_mut() {
            o.fill(ALL_BITS);
        }
        self.live.fill(true);
        self.live_mats.fill(self.mat_bits);
        self.row_live.fill(true);
    }

    /// Mark the tiles of the interior cells `cols` × `rows` (0 the first) occupied at the
    /// start of the last two steps and live with every material, as before the first step:
    /// their state was copied in from elsewhere (a decomposed grid's halo, `decomp`), so
    /// what the flags know of them does not hold.
    pub fn touch_cells(&mut self, cols: std::ops::Range<usize>, rows: std::ops::Range<usize>) {
        if cols.is_empty() || rows.is_empty() {
            return;
        }
        let a = cols.start / TILE..=(cols.end - 1).min(self.nx - 1) / TILE;
        let b = rows.start / TILE..=(rows.end - 1).min(self.ny - 1) / TILE;
        for tb in b {
            for t in a.clone().map(|ta| ta + tb * self.tx) {
                for o in self.occ.iter_mut() {
                    o[t] = ALL_BITS;
                }
                self.live[t] = true;
                self.live_mats[t] = self.mat_bits;
            }
            self.row_live[tb] = true;
        }
    }

    /// The tile of cell or node (i, j); ghosts and the last node row and column belong to
    /// the nearest interior tile.
    #[inline(always)]
    fn tile(&self, i: usize, j: usize) -> usize {
        let a = i.saturating_sub(GHOST).min(self.nx - 1) / TILE;
        a + self.tx * self.tile_row(j)
    }

    /// The tile row of cell or node row j (ghost rows and the last node row clamped).
    #[inline(always)]
    fn tile_row(&self, j: usize) -> usize {
        j.saturating_sub(GHOST).min(self.ny - 1) / TILE
    }

    /// Whether the passes compute cell or node (i, j) this step.
    #[inline(always)]
    pub fn live(&self, i: usize, j: usize) -> bool {
        !self.enabled || self.live[self.tile(i, j)]
    }

    /// The materials the passes compute in cell (i, j) this step, bit m for material m
    /// (every bit when skipping is off). A material without its bit holds +0 in every
    /// state word of the cell's tile and its neighbours, in both copies (module notes).
    #[inline(always)]
    pub fn mats(&self, i: usize, j: usize) -> u32 {
        if self.enabled {
            self.live_mats[self.tile(i, j)] as u32
        } else {
            ALL_BITS as u32
        }
    }

    /// Whether any cell or node of row j is computed this step.
    #[inline(always)]
    pub fn row_live(&self, j: usize) -> bool {
        !self.enabled || self.row_live[self.tile_row(j)]
    }

    /// The node columns [GHOST, GHOST + nx] of which some tile in the rows `rows` (cell or
    /// node rows, clamped as `live` clamps them) is live, as maximal runs in `out`: the
    /// ranges a row pass computes. The last tile of a row also holds node column
    /// GHOST + nx.
    pub fn live_runs(
        &self,
        rows: std::ops::RangeInclusive<usize>,
        out: &mut Vec<std::ops::Range<usize>>,
    ) {
        out.clear();
        let end = GHOST + self.nx + 1;
        if !self.enabled {
            out.push(GHOST..end);
            return;
        }
        let (b0, b1) = (self.tile_row(*rows.start()), self.tile_row(*rows.end()));
        for a in 0..self.tx {
            let on = (b0..=b1).any(|b| self.live[a + self.tx * b]);
            if !on {
                continue;
            }
            let lo = GHOST + a * TILE;
            let hi = if a + 1 == self.tx { end } else { lo + TILE };
            match out.last_mut() {
                Some(r) if r.end == lo => r.end = hi,
                _ => out.push(lo..hi),
            }
        }
    }

    /// The last step's live flags, by tile (all set when skipping is off: nothing updates
    /// their start value then).
    pub fn live_flags(&self) -> Vec<bool> {
        self.live.clone()
    }

    /// Share of the (material, tile) pairs live, over the run so far: how much of the
    /// per-material work the sweeps that skip materials (`mats`) do.
    pub fn live_material_share(&self) -> f64 {
        let nmat = self.mat_bits.count_ones() as u64;
        if self.tile_steps == 0 {
            1.0
        } else {
            self.live_material_tile_steps as f64 / (self.tile_steps * nmat) as f64
        }
    }

    /// This step's live materials by tile (`mats`), as bits of the deck's materials.
    pub fn live_material_flags(&self) -> Vec<u16> {
        self.live_mats.clone()
    }

    /// Share of the tiles live, over the run so far.
    pub fn live_share(&self) -> f64 {
        if self.tile_steps == 0 {
            1.0
        } else {
            self.live_tile_steps as f64 / self.tile_steps as f64
        }
    }

    /// Pass `tile_occupancy`: which materials (and node velocities) each tile holds at
    /// the start of step `step` (copy 0 of the state and uⁿ), stored by the step's parity.
    ///
    /// By bands of one tile row, in parallel: each plane of each array is read row by row
    /// across the band (so memory streams), and only over the tiles of the band whose bit
    /// for that plane is still sought. The flags are an OR over the same words as tile by
    /// tile, in another order, so they are the same.
    pub fn tile_occupancy<R: Real>(&mut self, l: &Layout, v: TileOccupancy<R>, step: u32) {
        let cur = (step % 2) as usize;
        let (tx, nx, ny) = (self.tx, self.nx, self.ny);
        // The state of copy 0 as bytes, one plane at a time with the bit it sets: any set
        // byte in a tile's row segment marks it (only +0 is all-zero bytes; -0 and NaN
        // count). Cell planes of each material, then the node planes (the last tile takes
        // the last node column/row).
        let (vf, rho, e, sv) = (bytes(v.vf), bytes(v.rho), bytes(v.e), bytes(v.sv));
        let mut planes: Vec<(&[u8], usize, u16, bool)> = Vec::new();
        for m in 0..l.nmat {
            let bit = 1u16 << m;
            for arr in [vf, rho, e] {
                planes.push((arr, m * l.n, bit, false));
            }
            if l.solid(m) {
                for k in l.sidx_all(m, 0) {
                    planes.push((sv, k, bit, false));
                }
            }
        }
        for arr in [bytes(v.ux), bytes(v.uy)] {
            planes.push((arr, 0, NODE_BIT, true));
        }
        let wr = std::mem::size_of::<R>();
        // What each tile's scan looks for: a tile that was not live in the last step holds
        // now what it held at that step's start, when it and its neighbours were
        // unoccupied: +0 everywhere (no pass writes a quiet tile, module notes), so
        // nothing. Likewise a material that was not live in a live tile still holds +0
        // there. (At the first step and after a restart everything counts as live.)
        let (live_last, mats_last) = (&self.live, &self.live_mats);
        self.occ[cur]
            .par_chunks_mut(tx)
            .enumerate()
            .for_each(|(b, occ)| {
                // The bits tile a of the band is sought for (only the deck's materials:
                // a bit that cannot be found would keep the band from settling).
                let sought = |a: usize| {
                    let t = tx * b + a;
                    if live_last[t] {
                        mats_last[t] | NODE_BIT
                    } else {
                        0
                    }
                };
                occ.fill(0);
                let settled =
                    |occ: &[u16]| occ.iter().enumerate().all(|(a, &o)| sought(a) & !o == 0);
                if settled(occ) {
                    return;
                }
                let j0 = GHOST + b * TILE;
                let j1 = (j0 + TILE).min(GHOST + ny);
                for &(arr, base, bit, nodes) in &planes {
                    let je = if nodes && j1 == GHOST + ny {
                        j1 + 1
                    } else {
                        j1
                    };
                    for j in j0..je {
                        let row = base + l.idx(0, j);
                        for (a, o) in occ.iter_mut().enumerate() {
                            if (sought(a) & !*o) & bit == 0 {
                                continue;
                            }
                            let i0 = GHOST + a * TILE;
                            let i1 = (i0 + TILE).min(GHOST + nx);
                            let ie = if nodes && i1 == GHOST + nx {
                                i1 + 1
                            } else {
                                i1
                            };
                            let seg = &arr[(row + i0) * wr..(row + ie) * wr];
                            if seg.iter().fold(0u8, |acc, &x| acc | x) != 0 {
                                *o |= bit;
                            }
                        }
                    }
                    if settled(occ) {
                        return;
                    }
                }
            });
    }

    /// Pass `tile_live`: a tile is live when it or one of its 8 neighbours was occupied at
    /// the start of this step or of the last one, or lies on a side that feeds the grid.
    pub fn tile_live(&mut self) {
        let tx = self.tx;
        let ty = self.ty;
        let (occ, forced) = (&self.occ, &self.forced);
        // The occupancy bits of the tile and its 8 neighbours at the start of this step and
        // of the last; a feeding side's tile counts as holding everything, so its
        // neighbours are live too, with every material.
        let near = |t: usize| {
            let (a, b) = ((t % tx) as isize, (t / tx) as isize);
            let mut bits = 0u16;
            for db in -1..=1 {
                for da in -1..=1 {
                    let (x, y) = (a + da, b + db);
                    if x >= 0 && y >= 0 && (x as usize) < tx && (y as usize) < ty {
                        let n = x as usize + tx * y as usize;
                        bits |= occ[0][n] | occ[1][n];
                        if forced[n] {
                            bits = ALL_BITS;
                        }
                    }
                }
            }
            bits
        };
        for t in 0..tx * ty {
            let bits = near(t);
            self.live[t] = bits != 0;
            self.live_mats[t] = bits & self.mat_bits;
        }
        for b in 0..ty {
            self.row_live[b] = self.live[b * tx..(b + 1) * tx].iter().any(|&x| x);
        }
        self.live_tile_steps += self.live.iter().filter(|&&x| x).count() as u64;
        let bits = self.mat_bits;
        let mats: u32 = self
            .live_mats
            .iter()
            .map(|&b| (b & bits).count_ones())
            .sum();
        self.live_material_tile_steps += mats as u64;
        self.tile_steps += (tx * ty) as u64;
    }
}
