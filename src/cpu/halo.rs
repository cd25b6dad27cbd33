//! `halo` passes (shaders/halo.wgsl): fill the ghost layers from the interior by the
//! boundary rule (method notes §11.6). Walls, the axis and velocity boundaries mirror
//! (normal velocity and normal fluxes odd, about the prescribed boundary velocity);
//! transmitting sides copy the nearest interior value.

use super::tiles::Tiles;
use super::view::{HaloNodes, HaloState, HaloSweep};
use crate::layout::{Layout, Params, BC_CLAMPED, GHOST, NS, S_XY};
use crate::model::boundary::ghost_source;
use crate::real::Real;

/// Run `f(i, j)` over the ghost frame (every entry of `frame_entry`'s enumeration once,
/// the WGSL's thread-to-entry map), walked row by row: the rows below and above the
/// interior whole, the side columns of the others. Decoding each entry from its index took
/// two 64-bit divisions per ghost entry. Every ghost's source is interior
/// (`ghost_source`; the test `every_ghost_source_is_interior`), so the order does not
/// matter.
fn par_frame(l: &Layout, f: impl Fn(usize, usize) + Sync + Send) {
    use rayon::prelude::*;
    // A few chunks per thread: the frame is small against a task's cost.
    let min_rows = (l.h / (4 * rayon::current_num_threads())).max(1);
    (0..l.h)
        .into_par_iter()
        .with_min_len(min_rows)
        .for_each(|j| {
            if j < GHOST || j >= GHOST + l.ny {
                (0..l.w).for_each(|i| f(i, j));
            } else {
                (0..GHOST).chain(GHOST + l.nx..l.w).for_each(|i| f(i, j));
            }
        });
}

/// Node velocities: the normal component is odd about the boundary's prescribed velocity.
pub fn halo_nodes<R: Real>(l: &Layout, prm: &Params, t: f32, fv: HaloNodes<R>) {
    let (ox, oy) = (fv.ux.writer(), fv.uy.writer());
    let two = R::of(2.0);
    par_frame(l, |i, j| {
        if let Some((si, sj, mx, my)) = ghost_source(l, prm, true, true, i, j) {
            let (n, s) = (l.idx(i, j), l.idx(si, sj));
            let mut vx = ox.get(s);
            let mut vy = oy.get(s);
            if mx {
                let side = if i < GHOST { 0 } else { 1 };
                vx = two * R::of(prm.bc_normal_velocity(side, t) as f64) - vx;
            }
            if my {
                let side = if j < GHOST { 2 } else { 3 };
                let vb = if l.dim == 1 {
                    0.0
                } else {
                    prm.bc_normal_velocity(side, t)
                };
                vy = two * R::of(vb as f64) - vy;
            }
            // No slip across a clamped side: the tangential component is odd too.
            let side_x = if i < GHOST { 0 } else { 1 };
            let side_y = if j < GHOST { 2 } else { 3 };
            if mx && prm.bc_kind[side_x] == BC_CLAMPED {
                vy = -vy;
            }
            if my && l.dim > 1 && prm.bc_kind[side_y] == BC_CLAMPED {
                vx = -vx;
            }
            ox.set(n, vx);
            oy.set(n, vy);
        }
    });
}

/// After a cell sweep in direction `dir`: the face mass fluxes (node-staggered and odd
/// along `dir`) and the post-sweep cell masses (even) into the ghosts.
pub fn halo_sweep<R: Real>(l: &Layout, prm: &Params, dir: usize, fv: HaloSweep<R>) {
    let (mf, mp) = (fv.mflux.writer(), fv.mpost.writer());
    par_frame(l, |i, j| {
        if let Some((si, sj, _, _)) = ghost_source(l, prm, false, false, i, j) {
            mp.set(l.idx(i, j), mp.get(l.idx(si, sj)));
        }
        if let Some((si, sj, mx, my)) = ghost_source(l, prm, dir == 0, dir == 1, i, j) {
            let odd = if dir == 0 { mx } else { my };
            let v = mf.get(l.idx(si, sj));
            mf.set(l.idx(i, j), if odd { -v } else { v });
        }
    });
}

/// Ghosts of the cell state copy k (and its strength state: the shear stress s_xy is odd
/// under a mirror in x or in y, even under both).
///
/// A ghost whose source lies in a quiet tile is left as it is: the source has held +0 in
/// both copies since the last step the tile was live (which computed it from all-zero
/// inputs, cpu/tiles.rs), and every halo since then copied that +0 (or its −0 for an odd
/// s_xy), so the ghost already holds what the copy would write. Only in 2D: a 1D step's
/// single sweep ends with `copy_state`, which copies state copy 1 whole, ghosts included,
/// into copy 0, and copy 1's ghosts get no halo in 1D, so there the last halo is not the
/// last writer (`tests/tiles.rs`, the 1D case, fails without this). (The kernel copies
/// every ghost; the values are the same. The sweep and node halos fill scratch arrays
/// that share storage with others, so they do not skip.)
pub fn halo_state<R: Real>(l: &Layout, prm: &Params, tiles: &Tiles, fv: HaloState<R>) {
    let all = [fv.vf.writer(), fv.rho.writer(), fv.e.writer()];
    // Constant fractions (passes::Row::constant) are not copied.
    let cells = if l.pure1 { &all[1..] } else { &all[..] };
    let sv = fv.sv.writer();
    // The strength state of the solids lies slot after slot (Layout::sidx): component q of
    // every solid, then q + 1.
    let (nq, nsolid) = if l.strength { (NS, l.nsolid()) } else { (0, 0) };
    par_frame(l, |i, j| {
        if let Some((si, sj, mx, my)) = ghost_source(l, prm, false, false, i, j) {
            if l.dim > 1 && !tiles.live(si, sj) {
                return;
            }
            let (c, s) = (l.idx(i, j), l.idx(si, sj));
            for o in cells {
                for m in 0..l.nmat {
                    o.set(m * l.n + c, o.get(m * l.n + s));
                }
            }
            for q in 0..nq {
                // s_xy is odd under a mirror in x or in y, even under both.
                let odd = q == S_XY && mx != my;
                for k in q * nsolid..(q + 1) * nsolid {
                    let v = sv.get(k * l.n + s);
                    sv.set(k * l.n + c, if odd { -v } else { v });
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::boundary::{frame_entry, frame_len};
    use std::sync::Mutex;

    fn deck(cells: &str, upper: &str) -> crate::deck::Deck {
        let lower = if upper.contains(',') {
            "[0.0, 0.0]"
        } else {
            "[0.0]"
        };
        let text = format!("[grid]\ncells = {cells}\nlower = {lower}\nupper = {upper}\n[time]\nt_end = 1.0\n[[material]]\nname = \"gas\"\nrho0 = 1.0\neos = {{ kind = \"ideal_gas\", gamma = 1.4 }}\n[[region]]\nmaterial = \"gas\"\nshape = \"all\"\ndensity = 1.0\nenergy = 1.0\n");
        crate::deck::parse("frame", text, None).unwrap().0
    }

    fn layout(cells: &str, upper: &str) -> Layout {
        Layout::new(&deck(cells, upper))
    }

    /// Every ghost entry's source is an interior entry of its staggering, so a halo pass
    /// reads nothing it writes (an axis with fewer entries than the ghost layers, a 1D
    /// grid's y or one cell across, once sourced its outer ghosts from the inner ones, and
    /// their values depended on the order of the threads).
    #[test]
    fn every_ghost_source_is_interior() {
        for (cells, upper) in [
            ("[7, 5]", "[7.0, 5.0]"),
            ("[40, 1]", "[4.0, 0.1]"),
            ("[1, 6]", "[0.1, 6.0]"),
            ("[9]", "[1.0]"),
        ] {
            let d = deck(cells, upper);
            let l = Layout::new(&d);
            let prm = Params::new(&d, &l);
            for (node_x, node_y) in [(false, false), (true, false), (false, true), (true, true)] {
                let hi_x = GHOST + l.nx - 1 + node_x as usize;
                let hi_y = GHOST + l.ny - 1 + node_y as usize;
                for t in 0..frame_len(&l) {
                    let (i, j) = frame_entry(&l, t);
                    if let Some((si, sj, _, _)) = ghost_source(&l, &prm, node_x, node_y, i, j) {
                        assert!(
                            (GHOST..=hi_x).contains(&si) && (GHOST..=hi_y).contains(&sj),
                            "grid {cells}, nodes ({node_x}, {node_y}): ghost ({i}, {j}) from ({si}, {sj})"
                        );
                    }
                }
            }
        }
    }

    /// The row walk visits exactly the entries of the GPU's enumeration, each once.
    #[test]
    fn the_frame_walk_is_the_kernels_enumeration() {
        for (cells, upper) in [
            ("[7, 5]", "[7.0, 5.0]"),
            ("[40, 3]", "[4.0, 0.3]"),
            ("[9]", "[1.0]"),
        ] {
            let l = layout(cells, upper);
            let seen = Mutex::new(Vec::new());
            par_frame(&l, |i, j| seen.lock().unwrap().push((i, j)));
            let mut walk = seen.into_inner().unwrap();
            walk.sort_unstable();
            let mut kernel: Vec<_> = (0..frame_len(&l)).map(|t| frame_entry(&l, t)).collect();
            kernel.sort_unstable();
            let n = kernel.len();
            kernel.dedup();
            assert_eq!(
                kernel.len(),
                n,
                "grid {cells}: the enumeration repeats an entry"
            );
            assert_eq!(walk, kernel, "grid {cells}");
        }
    }
}
