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

pub use crate::layout::TILE;

pub struct Tiles {
    pub enabled: bool,
    nx: usize,
    ny: usize,
    tx: usize,
    ty: usize,
    /// Occupancy at the start of the last two steps, by step parity.
    occ: [Vec<bool>; 2],
    live: Vec<bool>,
    /// Any live tile in this tile row.
    row_live: Vec<bool>,
    /// Tiles on a side that feeds the grid: counted as occupied every step.
    forced: Vec<bool>,
    /// Live tiles summed over the steps, and tiles × steps (the occupied share of the run).
    pub live_tile_steps: u64,
    pub tile_steps: u64,
}

impl Tiles {
    pub fn new(l: &Layout, prm: &Params, enabled: bool) -> Tiles {
        let (tx, ty) = l.tiles_xy();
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
            occ: [vec![true; tx * ty], vec![true; tx * ty]],
            live: vec![true; tx * ty],
            row_live: vec![true; ty],
            forced,
            live_tile_steps: 0,
            tile_steps: 0,
        }
    }

    /// Forget what the flags know (a state was loaded that they do not describe): every
    /// tile counts as occupied and live again, as before the first step.
    pub fn forget(&mut self) {
        for o in self.occ.iter_mut() {
            o.fill(true);
        }
        self.live.fill(true);
        self.row_live.fill(true);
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

    /// Share of the tiles live, over the run so far.
    pub fn live_share(&self) -> f64 {
        if self.tile_steps == 0 {
            1.0
        } else {
            self.live_tile_steps as f64 / self.tile_steps as f64
        }
    }

    /// Pass `tile_occupancy`: which tiles hold any state at the start of step `step`
    /// (copy 0 of the state and uⁿ), stored by the step's parity.
    ///
    /// By bands of one tile row, in parallel: each plane of each array is read row by row
    /// across the band (so memory streams), and only over the tiles of the band not yet
    /// found occupied. The flags are an OR over the same words as tile by tile, in another
    /// order, so they are the same.
    pub fn tile_occupancy<R: Real>(&mut self, l: &Layout, v: TileOccupancy<R>, step: u32) {
        let cur = (step % 2) as usize;
        let (tx, nx, ny) = (self.tx, self.nx, self.ny);
        // The state of copy 0 as bytes, with its planes per array: any set byte in a
        // tile's row segment marks it (only +0 is all-zero bytes; -0 and NaN count).
        // Cell arrays, then node arrays (the last tile takes the last node column/row).
        let arrays = [
            (bytes(v.vf), l.nmat, false),
            (bytes(v.rho), l.nmat, false),
            (bytes(v.e), l.nmat, false),
            (bytes(v.sv), l.strength_len() / l.n, false),
            (bytes(v.ux), 1, true),
            (bytes(v.uy), 1, true),
        ];
        let wr = std::mem::size_of::<R>();
        // A tile that was not live in the last step holds now what it held at that step's
        // start, when it and its neighbours were unoccupied: +0 everywhere (no pass writes
        // a quiet tile, module notes). It is unoccupied without a read. (At the first step
        // and after a restart every tile counts as live.)
        let live_last = &self.live;
        self.occ[cur]
            .par_chunks_mut(tx)
            .enumerate()
            .for_each(|(b, occ)| {
                occ.fill(false);
                let live_row = &live_last[tx * b..tx * (b + 1)];
                // Settled: found occupied, or quiet in the last step (no allocation).
                let settled = |occ: &[bool]| occ.iter().zip(live_row).all(|(&o, &l)| o || !l);
                if settled(occ) {
                    return;
                }
                let j0 = GHOST + b * TILE;
                let j1 = (j0 + TILE).min(GHOST + ny);
                for &(arr, planes, nodes) in &arrays {
                    let je = if nodes && j1 == GHOST + ny {
                        j1 + 1
                    } else {
                        j1
                    };
                    for p in 0..planes {
                        for j in j0..je {
                            let row = p * l.n + l.idx(0, j);
                            for (a, (o, &was_live)) in occ.iter_mut().zip(live_row).enumerate() {
                                if *o || !was_live {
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
                                *o = seg.iter().fold(0u8, |acc, &x| acc | x) != 0;
                            }
                        }
                        if settled(occ) {
                            return;
                        }
                    }
                }
            });
    }

    /// Pass `tile_live`: a tile is live when it or one of its 8 neighbours was occupied at
    /// the start of this step or of the last one, or lies on a side that feeds the grid.
    pub fn tile_live(&mut self) {
        let tx = self.tx;
        let ty = self.ty;
        let (occ, forced, live) = (&self.occ, &self.forced, &mut self.live);
        let any_near = |t: usize| {
            let (a, b) = ((t % tx) as isize, (t / tx) as isize);
            // A feeding side's tile counts as occupied, so its neighbours are live too.
            (-1..=1).any(|db| {
                (-1..=1).any(|da| {
                    let (x, y) = (a + da, b + db);
                    x >= 0 && y >= 0 && (x as usize) < tx && (y as usize) < ty && {
                        let n = x as usize + tx * y as usize;
                        occ[0][n] || occ[1][n] || forced[n]
                    }
                })
            })
        };
        for (t, x) in live.iter_mut().enumerate() {
            *x = any_near(t);
        }
        for b in 0..ty {
            self.row_live[b] = self.live[b * tx..(b + 1) * tx].iter().any(|&x| x);
        }
        self.live_tile_steps += self.live.iter().filter(|&&x| x).count() as u64;
        self.tile_steps += (tx * ty) as u64;
    }
}
