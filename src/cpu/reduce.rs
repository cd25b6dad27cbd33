//! `reduce` pass (shaders/reduce.wgsl): conserved sums over the interior for diagnostics:
//! mass Σ M_c, internal energy Σ M_m e_m, kinetic energy Σ_c (M_c/8) Σ_corners |u_n|²
//! (each cell carries a quarter of the mass of each of its 4 nodes; this counts boundary
//! nodes with their interior share, which is what the scheme conserves), and z/x momentum.

use super::{Buf, Fields};
use std::ops::Range;

use crate::layout::{Layout, GHOST, TILE};
use crate::model::N_SUMS;
use crate::real::Real;
use rayon::prelude::*;

/// The state at tⁿ the sums read: fractions, densities, energies, node velocities.
pub type State<'a, R> = (&'a Buf<R>, &'a Buf<R>, &'a Buf<R>, &'a Buf<R>, &'a Buf<R>);

#[inline(always)]
pub fn cell_sums<R: Real>(
    l: &Layout,
    (vf, rho, e, ux, uy): State<'_, R>,
    i: usize,
    j: usize,
) -> [R; N_SUMS] {
    let c = l.idx(i, j);
    let vol = R::of(l.volume(i).abs() as f64);
    let (mut mass, mut ie) = (R::ZERO, R::ZERO);
    for m in 0..l.nmat {
        let k = m * l.n + c;
        let mm = vf[k] * rho[k] * vol;
        mass += mm;
        ie += mm * e[k];
    }
    let (mut u2, mut px, mut py) = (R::ZERO, R::ZERO, R::ZERO);
    for n in [c, c + 1, c + l.w, c + l.w + 1] {
        u2 += ux[n] * ux[n] + uy[n] * uy[n];
        px += ux[n];
        py += uy[n];
    }
    let q = R::of(0.25);
    [
        mass,
        ie,
        R::of(0.125) * mass * u2,
        q * mass * px,
        q * mass * py,
    ]
}

pub fn reduce<R: Real>(l: &Layout, f: &Fields<R>) -> [f64; N_SUMS] {
    let state = (&f.vf[0], &f.rho[0], &f.e[0], &f.ux[0], &f.uy[0]);
    let interior = (GHOST..GHOST + l.nx, GHOST..GHOST + l.ny);
    let parts = tile_partials(l, [0, 0], interior, |i, j| {
        cell_sums(l, state, i, j).map(|v| v.f64())
    });
    total(parts.into_iter().map(|(_, s)| s))
}

/// The tile (of `TILE` cells, `cpu::tiles`) of array position `p` along an axis of `cells`
/// interior cells; ghost positions join the edge tiles.
#[inline]
pub fn tile_of(p: usize, cells: usize) -> usize {
    (p.saturating_sub(GHOST) / TILE).min(cells.div_ceil(TILE) - 1)
}

/// Per-tile partial sums of `f(i, j)` over the array positions `cols × rows`, the tiles
/// numbered row-major as the whole grid `g`'s, whose position of this array's (0, 0) is
/// `off` (a block of a decomposed grid, `decomp`; [0, 0] for the whole grid). Each partial
/// adds its cells from +0, row by row, in ascending order; the partials come in tile order.
///
/// Why tiles: the sums must not depend on how the work is split. Rayon's `reduce` adds in
/// a tree whose shape follows the work stealing (the last bit of a sum would move from run
/// to run, and a restart must reproduce them bitwise), and a decomposed grid's blocks are
/// whole tiles: summing the partials in tile order gives every split the same bits.
pub fn tile_partials<const K: usize>(
    g: &Layout,
    off: [usize; 2],
    (cols, rows): (Range<usize>, Range<usize>),
    f: impl Fn(usize, usize) -> [f64; K] + Sync,
) -> Vec<(usize, [f64; K])> {
    if cols.is_empty() || rows.is_empty() {
        return Vec::new();
    }
    let ntx = g.nx.div_ceil(TILE);
    let tx = |i: usize| tile_of(i + off[0], g.nx);
    let ty = |j: usize| tile_of(j + off[1], g.ny);
    let (tx0, tx1) = (tx(cols.start), tx(cols.end - 1));
    (ty(rows.start)..=ty(rows.end - 1))
        .into_par_iter()
        .flat_map_iter(|t| {
            let mut s = vec![[0f64; K]; tx1 - tx0 + 1];
            for j in rows.clone().filter(|&j| ty(j) == t) {
                for i in cols.clone() {
                    let v = f(i, j);
                    let p = &mut s[tx(i) - tx0];
                    for k in 0..K {
                        p[k] += v[k];
                    }
                }
            }
            s.into_iter()
                .enumerate()
                .map(move |(k, v)| (t * ntx + tx0 + k, v))
        })
        .collect()
}

/// Partial sums added in the order given.
pub fn total<const K: usize>(parts: impl IntoIterator<Item = [f64; K]>) -> [f64; K] {
    let mut t = [0f64; K];
    for s in parts {
        for k in 0..K {
            t[k] += s[k];
        }
    }
    t
}
