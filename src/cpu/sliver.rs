//! Sliver cleanup passes (shaders/sliver.wgsl), run after the remap and the KE fix
//! (method notes §11.5: conservative, gather only, no atomics).
//!
//! A material share 0 < f_m ≤ f_min (hydro.volume_fraction_min) is a sliver: the EOS,
//! viscosity, strength and PdV passes treat it as absent, so nothing evolves its state and
//! the remap's round-off drives it to nonsense (before this pass: 2e5 K, e = −1.8e20 J/kg and
//! a time step that collapsed on such cells). Three passes remove every sliver each step:
//! - `sliver_target`: a *lone* cell (material present, none above f_min) picks the face
//!   neighbour holding the most mass among those with a material above f_min, else none
//!   (code in `mflux`); a sliver of material m in a held cell picks the face neighbour
//!   holding the most of m above f_min, else none (code per material in `ph`, free between
//!   pdv_correct and the next step's pdv_predict).
//! - `sliver_gather`: a cell with a material above f_min merges those of its own slivers
//!   that found no neighbour into its largest material (volume, mass, energy), then gathers
//!   the lone cells and the slivers that picked it: their mass into the same material where
//!   it is held, else into the largest one, with their volume (taken from the cell's void,
//!   beyond it from all its materials alike; without the volume a share just above f_min
//!   was compressed step after step to 3.9 ρ0); their internal energy plus the kinetic
//!   energy the move changes in the reduce's count (M/8 Σ_corners |u|²), so that total
//!   energy and mass are unchanged. (Momentum on the nodes shifts by M/4 Σ Δu for a moved
//!   sliver, ≤ f_min of a cell's.) History stays with its material: plastic strain and
//!   damage are mass-averaged only with slivers of the same material, the receiver's stress
//!   is kept; a steel sliver merged into air gives the air none (at a density ratio of 6500
//!   it would otherwise carry a visible plastic strain).
//! - `sliver_clear`: lone cells are emptied, and slivers sent to a neighbour are removed;
//!   a lone cell that found no neighbour adds its mass and energy to the per-cell discarded
//!   counters (`disc`), which the summary reports so the balance stays closed (CTH-style
//!   bookkeeping).
//!
//! The whole-cell codes live in `mflux`, free between the momentum remap and the next sweep.

use super::reduce::cell_sums;
use super::tiles::Tiles;
use super::view::{SliverClear, SliverGather, SliverTarget};
use super::{par_rows, Buf, Fields};
use crate::deck::MAX_MATERIALS;
use crate::layout::{Layout, Params, GHOST, NS, SLIVER_DISCARD, SLIVER_KEEP, S_DMG, S_EPS};
use crate::real::Real;

/// No material in the cell.
pub const CLASS_EMPTY: u32 = 0;
/// Material present, every share ≤ f_min.
pub const CLASS_LONE: u32 = 1;
/// At least one material above f_min.
pub const CLASS_HELD: u32 = 2;

#[inline(always)]
pub fn cell_class<R: Real>(l: &Layout, vf: &[R], c: usize, f_min: R) -> u32 {
    let (mut any, mut held) = (false, false);
    for m in 0..l.nmat {
        let f = vf[m * l.n + c];
        any |= f > R::ZERO;
        held |= f > f_min;
    }
    if held {
        CLASS_HELD
    } else if any {
        CLASS_LONE
    } else {
        CLASS_EMPTY
    }
}

/// Face neighbour k of cell (i, j): 0: −x, 1: +x, 2: −y, 3: +y (i − 1 may be a ghost).
#[inline(always)]
pub fn neighbour(i: usize, j: usize, k: usize) -> (usize, usize) {
    match k {
        0 => (i - 1, j),
        1 => (i + 1, j),
        2 => (i, j - 1),
        _ => (i, j + 1),
    }
}

/// Σ_corners |u|² of cell c (the reduce's kinetic-energy weight, reduce.rs).
#[inline(always)]
pub fn corner_u2<R: Real>(l: &Layout, ux: &Buf<R>, uy: &Buf<R>, c: usize) -> R {
    let mut s = R::ZERO;
    for n in [c, c + 1, c + l.w, c + l.w + 1] {
        s += ux[n] * ux[n] + uy[n] * uy[n];
    }
    s
}

pub fn sliver_target<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, fv: SliverTarget<R>) {
    let ff = &fv;
    let out = ff.mflux.writer();
    let out_m = ff.ph.writer();
    let f_min = R::of(prm.vf_min as f64);
    let (vf, rho) = (ff.vf, ff.rho);
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            let mut code = SLIVER_KEEP;
            let class = cell_class(l, vf, c, f_min);
            // A sliver in a cell that holds other material goes to the face neighbour with
            // the most of the same material above f_min; with none it merges in the cell.
            for m in 0..l.nmat {
                let k = m * l.n + c;
                let mut code_m = SLIVER_KEEP;
                if class == CLASS_HELD && vf[k] > R::ZERO && vf[k] <= f_min {
                    let mut best = f_min;
                    for d in 0..2 * l.dim {
                        let (ni, nj) = neighbour(i, j, d);
                        if l.interior_cell(ni, nj) && vf[m * l.n + l.idx(ni, nj)] > best {
                            best = vf[m * l.n + l.idx(ni, nj)];
                            code_m = 1 + d as u32;
                        }
                    }
                }
                out_m.set(k, R::of(code_m as f64));
            }
            if class == CLASS_LONE {
                code = SLIVER_DISCARD;
                let mut best = R::ZERO;
                for k in 0..2 * l.dim {
                    let (ni, nj) = neighbour(i, j, k);
                    if !l.interior_cell(ni, nj) {
                        continue;
                    }
                    let nc = l.idx(ni, nj);
                    if cell_class(l, vf, nc, f_min) != CLASS_HELD {
                        continue;
                    }
                    let mut mass = R::ZERO;
                    for m in 0..l.nmat {
                        mass += vf[m * l.n + nc] * rho[m * l.n + nc];
                    }
                    mass = mass * R::of(l.volume(ni).abs() as f64);
                    if mass > best {
                        best = mass;
                        code = 1 + k as u32;
                    }
                }
            }
            out.set(c, R::of(code as f64));
        }
    });
}

/// Whether a cell holding material has anything to gather: a sliver of its own, or a lone
/// neighbour that picked it. Most cells have neither and are left untouched (bit for bit).
#[inline(always)]
pub fn has_work<R: Real>(
    l: &Layout,
    vf: &[R],
    code: &[R],
    code_m: &[R],
    i: usize,
    j: usize,
    f_min: R,
) -> bool {
    let c = l.idx(i, j);
    for m in 0..l.nmat {
        let f = vf[m * l.n + c];
        if f > R::ZERO && f <= f_min {
            return true;
        }
    }
    for k in 0..2 * l.dim {
        let (ni, nj) = neighbour(i, j, k);
        if !l.interior_cell(ni, nj) {
            continue;
        }
        let (nc, here) = (l.idx(ni, nj), R::of((1 + (k ^ 1)) as f64));
        if code[nc] == here || (0..l.nmat).any(|m| code_m[m * l.n + nc] == here) {
            return true;
        }
    }
    false
}

pub fn sliver_gather<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, fv: SliverGather<R>) {
    let ff = &fv;
    let (vf_o, rho_o, e_o) = (ff.vf.writer(), ff.rho.writer(), ff.e.writer());
    let sv_o = ff.sv.writer();
    let f_min = R::of(prm.vf_min as f64);
    let (vf, rho, e, sv) = (&*ff.vf, &*ff.rho, &*ff.e, &*ff.sv);
    let (code, code_m) = (ff.mflux, ff.ph);
    let eighth = R::of(0.125);
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            if cell_class(l, vf, c, f_min) != CLASS_HELD
                || !has_work(l, vf, code, code_m, i, j, f_min)
            {
                continue;
            }
            let vol = R::of(l.volume(i).abs() as f64);
            // Per material: volume, mass, energy, M·ε_p and M·D of its own mass, that mass.
            let mut vm = [R::ZERO; MAX_MATERIALS];
            let mut mm = [R::ZERO; MAX_MATERIALS];
            let mut em = [R::ZERO; MAX_MATERIALS];
            let mut mq = [[R::ZERO; 2]; MAX_MATERIALS];
            let mut mw = [R::ZERO; MAX_MATERIALS];
            let mut changed = [false; MAX_MATERIALS];
            let mut r = 0;
            for m in 0..l.nmat {
                let k = m * l.n + c;
                vm[m] = vf[k] * vol;
                mm[m] = rho[k] * vm[m];
                em[m] = mm[m] * e[k];
                if l.solid(m) {
                    mq[m] = [
                        sv[l.sidx(S_EPS, m, c)] * mm[m],
                        sv[l.sidx(S_DMG, m, c)] * mm[m],
                    ];
                    mw[m] = mm[m];
                }
                if vf[k] > vf[r * l.n + c] {
                    r = m;
                }
            }
            // The cell's own slivers into its largest material, unless one goes to a
            // neighbour (sliver_clear removes it; this pass leaves it to be read there).
            for m in 0..l.nmat {
                let f_m = vf[m * l.n + c];
                if m == r || f_m <= R::ZERO || f_m > f_min {
                    continue;
                }
                if code_m[m * l.n + c] != R::of(SLIVER_KEEP as f64) {
                    vm[m] = R::ZERO;
                    continue;
                }
                vm[r] += vm[m];
                mm[r] += mm[m];
                em[r] += em[m];
                vm[m] = R::ZERO;
                changed[m] = true;
                changed[r] = true;
            }
            // Neighbours that send this cell their lone content or a sliver (neighbour k
            // picks code 1 + (k ^ 1)).
            let u2_c = corner_u2(l, ff.ux, ff.uy, c);
            for k in 0..2 * l.dim {
                let (ni, nj) = neighbour(i, j, k);
                if !l.interior_cell(ni, nj) {
                    continue;
                }
                let nc = l.idx(ni, nj);
                let here = R::of((1 + (k ^ 1)) as f64);
                let whole = code[nc] == here;
                if !whole && !(0..l.nmat).any(|m| code_m[m * l.n + nc] == here) {
                    continue;
                }
                let vol_n = R::of(l.volume(ni).abs() as f64);
                let u2_n = corner_u2(l, ff.ux, ff.uy, nc);
                for m in 0..l.nmat {
                    let kn = m * l.n + nc;
                    if vf[kn] <= R::ZERO || !(whole || code_m[kn] == here) {
                        continue;
                    }
                    let dm = rho[kn] * vf[kn] * vol_n;
                    let de = dm * e[kn] + eighth * dm * (u2_n - u2_c);
                    let same = vm[m] > R::ZERO;
                    let t = if same { m } else { r };
                    vm[t] += vf[kn] * vol_n;
                    mm[t] += dm;
                    em[t] += de;
                    if l.solid(m) && same {
                        mq[t][0] += dm * sv[l.sidx(S_EPS, m, nc)];
                        mq[t][1] += dm * sv[l.sidx(S_DMG, m, nc)];
                        mw[t] += dm;
                    }
                    changed[t] = true;
                }
            }
            // A gathered sliver brings its volume, so a small receiving share is not
            // compressed by the mass it gains (a 1.6e-6 share of plate gathering its
            // neighbours' slivers reached 3.9 ρ0, c = 4.8e4 m/s, and held dt at 1/7 for
            // microseconds; a 3.3e-4 jacket share in a full cell, 2.5 ρ0). It takes the
            // cell's void; beyond it every material of the cell gives way alike (by at most
            // the slivers' share, ≤ f_min per neighbour).
            let mut total = R::ZERO;
            for v in vm.iter().take(l.nmat) {
                total += *v;
            }
            if total > vol {
                let scale = vol / total;
                for m in 0..l.nmat {
                    if vm[m] > R::ZERO {
                        vm[m] = vm[m] * scale;
                        changed[m] = true;
                    }
                }
            }
            for m in 0..l.nmat {
                if !changed[m] {
                    continue;
                }
                let k = m * l.n + c;
                let alive = vm[m] > R::ZERO && mm[m] > R::ZERO;
                if alive {
                    vf_o.set(k, vm[m] / vol);
                    rho_o.set(k, mm[m] / vm[m]);
                    e_o.set(k, em[m] / mm[m]);
                } else {
                    vf_o.set(k, R::ZERO);
                    rho_o.set(k, R::ZERO);
                    e_o.set(k, R::ZERO);
                }
                if l.solid(m) {
                    if alive {
                        sv_o.set(l.sidx(S_EPS, m, c), mq[m][0] / mw[m]);
                        sv_o.set(l.sidx(S_DMG, m, c), mq[m][1] / mw[m]);
                    } else {
                        for q in 0..NS {
                            sv_o.set(l.sidx(q, m, c), R::ZERO);
                        }
                    }
                }
            }
        }
    });
}

pub fn sliver_clear<R: Real>(l: &Layout, tiles: &Tiles, fv: SliverClear<R>) {
    let ff = &fv;
    let (vf_o, rho_o, e_o) = (ff.vf.writer(), ff.rho.writer(), ff.e.writer());
    let sv_o = ff.sv.writer();
    let disc = ff.disc.writer();
    let state = (&*ff.vf, &*ff.rho, &*ff.e, ff.ux, ff.uy);
    // Empty material m's share of cell c: fraction, state and strength state.
    let clear = |m: usize, c: usize| {
        let k = m * l.n + c;
        vf_o.set(k, R::ZERO);
        rho_o.set(k, R::ZERO);
        e_o.set(k, R::ZERO);
        if l.solid(m) {
            for q in 0..NS {
                sv_o.set(l.sidx(q, m, c), R::ZERO);
            }
        }
    };
    par_rows(GHOST, GHOST + l.ny, |j| {
        if !tiles.row_live(j) {
            return;
        }
        for i in GHOST..GHOST + l.nx {
            if !tiles.live(i, j) {
                continue;
            }
            let c = l.idx(i, j);
            let code = ff.mflux[c];
            if code == R::of(SLIVER_KEEP as f64) {
                // A held cell: remove the slivers it gave to a neighbour.
                for m in 0..l.nmat {
                    if ff.ph[m * l.n + c] != R::of(SLIVER_KEEP as f64) {
                        clear(m, c);
                    }
                }
                continue;
            }
            if code == R::of(SLIVER_DISCARD as f64) {
                // Its mass and its internal plus kinetic energy as the reduce counts them.
                let s = cell_sums(l, state, i, j);
                disc.set(c, ff.disc[c] + s[0]);
                disc.set(l.n + c, ff.disc[l.n + c] + (s[1] + s[2]));
            }
            for m in 0..l.nmat {
                clear(m, c);
            }
        }
    });
}

/// [discarded sliver mass kg, discarded sliver energy J, KE defect not turned into heat J]
/// summed over the grid.
pub fn booked<R: Real>(l: &Layout, f: &Fields<R>) -> [f64; 3] {
    let parts = super::reduce::tile_partials(l, [0, 0], (0..l.w, 0..l.h), |i, j| {
        booked_at(l, f, l.idx(i, j))
    });
    super::reduce::total(parts.into_iter().map(|(_, s)| s))
}

/// The books of array position `c`: [mass, energy] of discarded slivers and the KE defect.
#[inline]
pub fn booked_at<R: Real>(l: &Layout, f: &Fields<R>, c: usize) -> [f64; 3] {
    [0, 1, 2].map(|k| f.disc[k * l.n + c].f64())
}
