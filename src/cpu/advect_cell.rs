//! `advect_cell` pass (shaders/advect_cell.wgsl): one directional remap sweep of the cell
//! quantities (method notes §2.2–2.3, 10.5).
//! Each material's volume flux through a face comes from the interface reconstruction of
//! the donor (Youngs' PLIC, interface.rs; the plain donor fraction where the donor is pure).
//! Its mass and energy fluxes use the van Leer-limited, Courant-aware face values of ρ_m
//! and e_m where the material is present in the donor, upwind and downwind cells, donor
//! values otherwise. Energy is fluxed by mass, stress by volume, plastic strain and damage
//! by mass. Volumes, masses and energies are updated conservatively; the total face mass
//! flux and the post-sweep cell mass are stored for the momentum sweep.

use super::tiles::Tiles;
use super::view::AdvectCell;
use super::wide::row_fn;
use super::{par_row_chunks, Out};
use crate::deck::MAX_MATERIALS;
use crate::layout::{Layout, GHOST, S_DMG, S_EPS};
use crate::model::advection::limited_face;
use crate::model::interface::{material_volume_fluxes, strip_width, Strip};
use crate::real::Real;
use std::ops::Range;

/// Volume of cell (i, j) entering this sweep: V + the divergences not yet remapped
/// (first sweep: both directions; second: the current one). Ghosts keep their Eulerian V.
#[inline(always)]
pub fn pre_volume<R: Real>(
    l: &Layout,
    f: &AdvectCell<R>,
    i: usize,
    j: usize,
    dir: usize,
    first: bool,
) -> R {
    let v = R::of(l.volume(i).abs() as f64);
    if !l.interior_cell(i, j) {
        return v;
    }
    let c = l.idx(i, j);
    let div_x = f.vflux_x[c + 1] - f.vflux_x[c];
    let div_y = if l.dim > 1 {
        f.vflux_y[c + l.w] - f.vflux_y[c]
    } else {
        R::ZERO
    };
    if first && l.dim > 1 {
        v + div_x + div_y
    } else if dir == 0 {
        v + div_x
    } else {
        v + div_y
    }
}

/// The mass and specific energy a material sends through a face of volume flux dv ≥ 0
/// (method notes §10.5 step 2): second order (`second_order`: present in the donor,
/// upwind and downwind cells, and moving) from the van Leer-limited face values of ρ and e
/// at Courant numbers σ_m and dm/m_have, the mass capped at what the donor holds
/// (m_have); the donor's values otherwise. `rho`, `e`: (upwind, donor, downwind). Written
/// as a select of values computed either way (the kernel branches; the value is the same)
/// so that the one-fluid row loop vectorises.
#[inline(always)]
fn material_face<R: Real>(
    dv: R,
    m_have: R,
    sigma_m: R,
    rho: [R; 3],
    e: [R; 3],
    second_order: bool,
) -> (R, R) {
    let rho_f = limited_face(rho[0], rho[1], rho[2], sigma_m);
    let dm = (dv * rho_f).min(m_have);
    let e_f = limited_face(e[0], e[1], e[2], dm / m_have);
    if second_order {
        (dm, e_f)
    } else {
        (dv * rho[1], e[1])
    }
}

/// A material's volume, mass and energy in a cell after the sweep, from its state
/// (fraction, ρ, e) in a cell of pre-sweep volume `pre` and the (volume, mass, energy)
/// fluxes through the cell's low and high faces.
#[inline(always)]
fn material_budget<R: Real>(state: (R, R, R), pre: R, lo: (R, R, R), hi: (R, R, R)) -> (R, R, R) {
    let v0 = state.0 * pre;
    let m0 = state.1 * v0;
    (
        (v0 + lo.0 - hi.0).max(R::ZERO),
        m0 + lo.1 - hi.1,
        m0 * state.2 + lo.2 - hi.2,
    )
}

/// Whether a material holds volume and mass after the sweep (`material_state`).
#[inline(always)]
fn material_alive<R: Real>(vol: R, mass: R, norm: R) -> bool {
    vol > R::ZERO && mass > R::ZERO && norm > R::ZERO
}

/// A material's state after the sweep from its volume, mass and energy in a cell of
/// post-sweep volume `post` whose fractions are normalised by `norm`: (alive, fraction,
/// density, specific energy), zeros for a material the sweep emptied.
#[inline(always)]
fn material_state<R: Real>(vol: R, mass: R, en: R, norm: R, post: R) -> (bool, R, R, R) {
    let alive = material_alive(vol, mass, norm);
    let frac = vol / norm;
    let rho = mass / (frac * post);
    let e = en / mass;
    if alive {
        (true, frac, rho, e)
    } else {
        (false, R::ZERO, R::ZERO, R::ZERO)
    }
}

/// Material fluxes (volume, mass, energy; signed along +dir) through the low face of cell c.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn face_flux<R: Real>(
    l: &Layout,
    f: &AdvectCell<R>,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    i: usize,
    j: usize,
    mats: u32,
    out: &mut FaceFlux<R>,
) {
    let s = if dir == 0 { 1 } else { l.w };
    let c = l.idx(i, j);
    let flux = if dir == 0 { f.vflux_x[c] } else { f.vflux_y[c] };
    let (d, u, w, di, dj) = if flux > R::ZERO {
        let (di, dj) = if dir == 0 { (i - 1, j) } else { (i, j - 1) };
        (c - s, c - 2 * s, c, di, dj)
    } else {
        (c, c + s, c - s, i, j)
    };
    let pre_d = pre_volume(l, f, di, dj, dir, first);
    let af = flux.abs();
    let sigma_v = af / pre_d;
    let sign = flux.signum0();
    let (vf, rho, e) = (f.vf_in, f.rho_in, f.e_in);
    // Material volume fluxes: Youngs' PLIC in a mixed donor (interface.rs); one material
    // without void has fraction 1 everywhere, so the reconstruction is skipped.
    let mut dvm = [R::ZERO; MAX_MATERIALS];
    if l.pure1 {
        dvm[0] = af;
    } else {
        let strip = Strip {
            dir,
            high: flux > R::ZERO,
            width: strip_width(l, di, dir, flux > R::ZERO, sigma_v),
        };
        material_volume_fluxes(l, vf, d, af, pre_d, strip, has_void, mats, &mut dvm);
    }
    for (m, o) in out.iter_mut().enumerate().take(l.nmat) {
        let (kd, ku, kw) = (m * l.n + d, m * l.n + u, m * l.n + w);
        let dv = dvm[m];
        // (A material not live on either side's tile is absent from the donor: dv = 0.
        // The full product differs only where the face's volume flux is already NaN or
        // infinite, af·(+0) being NaN; the run stops at the next eos_q_dt either way.)
        if mats & (1 << m) == 0 || dv == R::ZERO {
            // Nothing of this material crosses (absent from the donor, or no flux): every
            // flux below is a zero (the kernel's zero-initialised `Flux`, which takes the
            // first-order branch here). Zeros of either sign add alike where they are used.
            // (Only a donor whose ρ, e or stress is already NaN differs: 0 here, NaN in the
            // full product; the run stops at the next eos_q_dt either way.)
            *o = [R::ZERO; 8];
            continue;
        }
        // Second order where the material is present in the donor, upwind and downwind
        // cells (a mixture of a material with itself then advects like the pure one), donor
        // values at its interfaces (method notes §10.5 step 2). The mass sent is capped at
        // what the donor holds.
        let vfd = if l.pure1 { R::ONE } else { vf[kd] };
        let present = l.pure1 || (vfd > vf_min && vf[ku] > vf_min && vf[kw] > vf_min);
        let m_have = rho[kd] * vfd * pre_d;
        // (One material: the face's own Courant number, no second division.)
        let sigma_m = if l.pure1 {
            sigma_v
        } else {
            (dv / (vfd * pre_d)).min(R::ONE)
        };
        let (dm, e_f) = material_face(
            dv,
            m_have,
            sigma_m,
            [rho[ku], rho[kd], rho[kw]],
            [e[ku], e[kd], e[kw]],
            present && dv > R::ZERO,
        );
        o[0] = sign * dv;
        o[1] = sign * dm;
        o[2] = sign * dm * e_f;
        if l.solid(m) {
            // Stress by material volume, plastic strain and damage by mass; donor values
            // (method notes §2.5, 10.5).
            let (sv, s) = (f.sv_in, l.sidx_all(m, d));
            for q in 0..3 {
                o[3 + q] = sign * dv * sv[s[q]];
            }
            o[6] = sign * dm * sv[s[S_EPS]];
            o[7] = sign * dm * sv[s[S_DMG]];
        }
    }
}

/// Writers of the sweep's outputs: vf, ρ, e, post-sweep cell mass, strength state, and the
/// boundary-face mass accumulators.
type CellOut<R> = (Out<R>, Out<R>, Out<R>, Out<R>, Out<R>, Out<R>);

/// Per material: volume, mass, energy, 3 stress, plastic-strain and damage fluxes.
type FaceFlux<R> = [[R; 8]; MAX_MATERIALS];

/// Update cell (i, j) from its low- and high-face material fluxes; returns nothing, writes
/// the new state of copy `1 − src` and the post-sweep cell mass.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn update_cell<R: Real>(
    l: &Layout,
    f: &AdvectCell<R>,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    i: usize,
    j: usize,
    mats: u32,
    lo: &FaceFlux<R>,
    hi: &FaceFlux<R>,
    out: CellOut<R>,
) {
    let (vf_o, rho_o, e_o, mp, sv_o, bf) = out;
    let c = l.idx(i, j);
    let pre = pre_volume(l, f, i, j, dir, first);
    let div = if dir == 0 {
        f.vflux_x[c + 1] - f.vflux_x[c]
    } else {
        f.vflux_y[c + l.w] - f.vflux_y[c]
    };
    let post = pre - div;
    let mut vol = [R::ZERO; MAX_MATERIALS];
    let mut mass = [R::ZERO; MAX_MATERIALS];
    let mut en = [R::ZERO; MAX_MATERIALS];
    let mut vsum = R::ZERO;
    // A material that is not live in the cell's tile (`Tiles::mats`) has no state there
    // and no flux through its faces: its budget is zeros, which leave the sums below as
    // they are, and its outputs already hold the zeros an emptied material stores.
    let live = |m: usize| mats & (1 << m) != 0;
    for m in (0..l.nmat).filter(|&m| live(m)) {
        let k = m * l.n + c;
        let lo3 = (lo[m][0], lo[m][1], lo[m][2]);
        let hi3 = (hi[m][0], hi[m][1], hi[m][2]);
        let state = (f.vf_in[k], f.rho_in[k], f.e_in[k]);
        (vol[m], mass[m], en[m]) = material_budget(state, pre, lo3, hi3);
        vsum += vol[m];
    }
    // Without void the materials fill the cell exactly; with void they may not overfill
    // it. Densities follow from the renormalised fractions, so mass is exact.
    // A void share below volume_fraction_min is round-off, not void: it is dropped (the
    // materials fill the cell), so it cannot nucleate void in tension (method notes §11.5).
    let norm = if !has_void || vsum > post || post - vsum < vf_min * post {
        vsum
    } else {
        post
    };
    let mut mcell = R::ZERO;
    for m in (0..l.nmat).filter(|&m| live(m)) {
        let k = m * l.n + c;
        if !material_alive(vol[m], mass[m], norm) {
            // Emptied or absent: the zeros `material_state` and the strength update below
            // would store, without their divisions (the kernel's `alive` branch).
            if !l.pure1 {
                vf_o.set(k, R::ZERO);
            }
            rho_o.set(k, R::ZERO);
            e_o.set(k, R::ZERO);
            if l.solid(m) {
                for s in l.sidx_all(m, c) {
                    sv_o.set(s, R::ZERO);
                }
            }
            continue;
        }
        // Alive from here on.
        let (_, frac, rho, e) = material_state(vol[m], mass[m], en[m], norm, post);
        // (Constant fractions, passes::Row::constant, are not stored.)
        if !l.pure1 {
            vf_o.set(k, frac);
        }
        rho_o.set(k, rho);
        e_o.set(k, e);
        mcell += mass[m];
        if l.solid(m) {
            let (sv, ix) = (f.sv_in, l.sidx_all(m, c));
            let v0 = f.vf_in[k] * pre;
            let m0 = f.rho_in[k] * v0;
            for q in 0..3 {
                let s = (sv[ix[q]] * v0 + lo[m][3 + q] - hi[m][3 + q]) / vol[m];
                sv_o.set(ix[q], s);
            }
            for (q, slot) in [(S_EPS, 6), (S_DMG, 7)] {
                let x = (sv[ix[q]] * m0 + lo[m][slot] - hi[m][slot]) / mass[m];
                sv_o.set(ix[q], x);
            }
        }
    }
    mp.set(c, mcell);
    book_boundary(l, dir, i, j, lo, hi, bf);
}

/// Book the mass and internal energy that crossed the domain boundary through the faces
/// of cell (i, j) (positive: in).
#[inline(always)]
fn book_boundary<R: Real>(
    l: &Layout,
    dir: usize,
    i: usize,
    j: usize,
    lo: &FaceFlux<R>,
    hi: &FaceFlux<R>,
    bf: Out<R>,
) {
    let p = l.perimeter();
    let (s_lo, s_hi) = l.boundary_slots(dir, i, j);
    let ie = l.nmat * p;
    for m in 0..l.nmat {
        if let Some(s) = s_lo {
            bf.set(m * p + s, bf.get(m * p + s) + lo[m][1]);
            bf.set(ie + s, bf.get(ie + s) + lo[m][2]);
        }
        if let Some(s) = s_hi {
            bf.set(m * p + s, bf.get(m * p + s) - hi[m][1]);
            bf.set(ie + s, bf.get(ie + s) - hi[m][2]);
        }
    }
}

row_fn! {
/// One fluid without void (`Layout::pure1`, no strength): the faces of a run of one row,
/// face k between cells a = k − s and b = k, in a loop the compiler vectorises; the same
/// arithmetic as `face_flux` with the fraction 1. `flux`: volume fluxes; `pre`: pre-sweep
/// volumes of a and b; `rho`, `e`: the state at [a − s, a, b, b + s]. Not inlined, so the
/// outputs are known to overlap nothing.
#[allow(clippy::too_many_arguments)]
fn pure_faces[R: Real][R](
    flux: &[R],
    pre: (&[R], &[R]),
    rho: [&[R]; 4],
    e: [&[R]; 4],
    fv: &mut [R],
    fm: &mut [R],
    fe: &mut [R],
) {
    let n = flux.len();
    let (pa, pb) = (&pre.0[..n], &pre.1[..n]);
    let (rho, e) = (rho.map(|x| &x[..n]), e.map(|x| &x[..n]));
    let (fv, fm, fe) = (&mut fv[..n], &mut fm[..n], &mut fe[..n]);
    for k in 0..n {
        let f = flux[k];
        let pos = f > R::ZERO;
        // (upwind, donor, downwind) and the donor's volume, picked from values loaded
        // either way (a load under the condition keeps the loop from vectorising).
        let (r, ee, (p_a, p_b)) = (rho.map(|x| x[k]), e.map(|x| x[k]), (pa[k], pb[k]));
        let pick = |x: [R; 4]| {
            if pos {
                [x[0], x[1], x[2]]
            } else {
                [x[3], x[2], x[1]]
            }
        };
        let (r3, e3, pre_d) = (pick(r), pick(ee), if pos { p_a } else { p_b });
        let af = f.abs();
        let sigma_v = af / pre_d;
        let sign = f.signum0();
        // ρ_d · vf_d · V_d with vf_d = 1.
        let m_have = r3[1] * R::ONE * pre_d;
        let (dm, e_f) = material_face(af, m_have, sigma_v, r3, e3, af > R::ZERO);
        fv[k] = sign * af;
        fm[k] = sign * dm;
        fe[k] = sign * dm * e_f;
    }
}
}

row_fn! {
/// One fluid without void: the cells of a run of one row from their low (`lo`) and high
/// (`hi`) faces as (volume, mass, energy) fluxes, as `update_cell` does with the fraction 1
/// (its boundary booking apart). `pre`: pre-sweep volumes; `div`: (low, high) volume
/// fluxes of the sweep; `state`: ρ and e in. Writes ρ, e and the post-sweep cell mass.
#[allow(clippy::too_many_arguments)]
fn pure_cells[R: Real][R](
    pre: &[R],
    div: (&[R], &[R]),
    state: (&[R], &[R]),
    lo: [&[R]; 3],
    hi: [&[R]; 3],
    rho_o: &mut [R],
    e_o: &mut [R],
    mp: &mut [R],
) {
    let n = pre.len();
    let (d0, d1, rho, e) = (&div.0[..n], &div.1[..n], &state.0[..n], &state.1[..n]);
    let (lo, hi) = (lo.map(|x| &x[..n]), hi.map(|x| &x[..n]));
    let (rho_o, e_o, mp) = (&mut rho_o[..n], &mut e_o[..n], &mut mp[..n]);
    for k in 0..n {
        let post = pre[k] - (d1[k] - d0[k]);
        // (The fraction is 1.)
        let (vol, mass, en) = material_budget(
            (R::ONE, rho[k], e[k]),
            pre[k],
            (lo[0][k], lo[1][k], lo[2][k]),
            (hi[0][k], hi[1][k], hi[2][k]),
        );
        // No void: the fractions are normalised by their sum.
        let norm = R::ZERO + vol;
        let (alive, _, r, ee) = material_state(vol, mass, en, norm, post);
        rho_o[k] = r;
        e_o[k] = ee;
        mp[k] = if alive { R::ZERO + mass } else { R::ZERO };
    }
}
}

row_fn! {
/// `o += (x1 − x0) + (y1 − y0)`: the pre-sweep volumes of the first of two sweeps from the
/// cells' (low, high) volume fluxes along x and y (`pre_volume`).
fn add_divergence_2[R: Real][R](o: &mut [R], x: (&[R], &[R]), y: (&[R], &[R])) {
    let n = o.len();
    let (x0, x1, y0, y1) = (&x.0[..n], &x.1[..n], &y.0[..n], &y.1[..n]);
    for k in 0..n {
        o[k] = o[k] + (x1[k] - x0[k]) + (y1[k] - y0[k]);
    }
}
}

row_fn! {
/// `o += d1 − d0`: the pre-sweep volumes from the cells' (low, high) volume fluxes of the
/// sweep (`pre_volume`).
fn add_divergence[R: Real][R](o: &mut [R], d: (&[R], &[R])) {
    let n = o.len();
    let (d0, d1) = (&d.0[..n], &d.1[..n]);
    for k in 0..n {
        o[k] += d1[k] - d0[k];
    }
}
}

/// The sweep for one fluid without void, by runs of live cells along rows (the faces of a
/// run in one loop, its cells in another).
fn advect_cell_pure<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    dir: usize,
    first: bool,
    ff: &AdvectCell<R>,
) {
    let (rho_w, e_w) = (ff.rho_out.writer(), ff.e_out.writer());
    let (mf_w, mp_w, bf) = (ff.mflux.writer(), ff.mpost.writer(), ff.bflux.writer());
    let (rho, e): (&[R], &[R]) = (ff.rho_in, ff.e_in);
    let vflux: &[R] = if dir == 0 { ff.vflux_x } else { ff.vflux_y };
    let (w, end) = (l.w, GHOST + l.nx);
    let s = if dir == 0 { 1 } else { w };
    // Pre-sweep volumes of row r over `cols` (`pre_volume`, a row at a time).
    let volume: Vec<R> = (0..w).map(|i| R::of(l.volume(i).abs() as f64)).collect();
    let (vx, vy): (&[R], &[R]) = (ff.vflux_x, ff.vflux_y);
    let pre_row = |r: usize, cols: Range<usize>, out: &mut [R]| {
        out[cols.clone()].copy_from_slice(&volume[cols.clone()]);
        let (i0, i1) = (cols.start.max(GHOST), cols.end.min(end));
        if r < GHOST || r >= GHOST + l.ny || i1 <= i0 {
            return;
        }
        let c = l.idx(i0, r);
        let o = &mut out[i0..i1];
        let n = o.len();
        // The low and high faces' volume fluxes of the n cells from c.
        fn faces<R>(a: &[R], c: usize, s: usize, n: usize) -> (&[R], &[R]) {
            (&a[c..c + n], &a[c + s..c + s + n])
        }
        let div = |a, s| faces(a, c, s, n);
        if first && l.dim > 1 {
            let ((x0, x1), (y0, y1)) = (div(vx, 1), div(vy, w));
            add_divergence_2(o, (x0, x1), (y0, y1));
        } else {
            let (d0, d1) = if dir == 0 { div(vx, 1) } else { div(vy, w) };
            add_divergence(o, (d0, d1));
        }
    };
    // The edge cells of a run: the boundary booking, from the face buffers.
    // (Faces by column: along x the low face of cell i is face i and its high face i + 1;
    // along y both are column i of the two face rows.)
    let book = |j: usize, cols: Range<usize>, lo: &FaceRow<R>, hi: &FaceRow<R>| {
        let edge_row = dir == 1 && (j == GHOST || j + 1 == GHOST + l.ny);
        for i in cols.filter(|&i| edge_row || (dir == 0 && (i == GHOST || i + 1 == end))) {
            let mut a = [[R::ZERO; 8]; MAX_MATERIALS];
            let mut b = a;
            let k_hi = if dir == 0 { i + 1 } else { i };
            (a[0][1], a[0][2]) = (lo.m[i], lo.e[i]);
            (b[0][1], b[0][2]) = (hi.m[k_hi], hi.e[k_hi]);
            book_boundary(l, dir, i, j, &a, &b, bf);
        }
    };
    // Live node-column runs as cell runs.
    let cells = |runs: &[Range<usize>], k: usize| runs[k].start..runs[k].end.min(end);
    if dir == 0 {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            // By column: pre-sweep volumes, and the low face of each cell.
            let mut pre = vec![R::ZERO; w];
            let mut f = FaceRow::new(w);
            let mut runs = Vec::new();
            for j in rows {
                if !tiles.row_live(j) {
                    continue;
                }
                tiles.live_runs(j..=j, &mut runs);
                let row = l.idx(0, j);
                let (rho_r, e_r) = (&rho[row..], &e[row..]);
                for k in 0..runs.len() {
                    let (a, b) = (cells(&runs, k).start, cells(&runs, k).end);
                    // Faces a … b (face k: the low face of cell k), donors a−1 … b.
                    pre_row(j, a - 1..b + 1, &mut pre);
                    let nf = b + 1 - a;
                    pure_faces(
                        &vflux[row + a..row + b + 1],
                        (&pre[a - 1..], &pre[a..]),
                        [a - 2, a - 1, a, a + 1].map(|k| &rho_r[k..]),
                        [a - 2, a - 1, a, a + 1].map(|k| &e_r[k..]),
                        &mut f.v[a..a + nf],
                        &mut f.m[a..a + nf],
                        &mut f.e[a..a + nf],
                    );
                    // SAFETY: each row belongs to one chunk; these ranges of row j are
                    // touched only here while the slices live.
                    let (mf, rho_o, e_o, mp) = unsafe {
                        (
                            mf_w.slice(row + a, nf),
                            rho_w.slice(row + a, b - a),
                            e_w.slice(row + a, b - a),
                            mp_w.slice(row + a, b - a),
                        )
                    };
                    for (o, m) in mf.iter_mut().zip(&f.m[a..a + nf]) {
                        *o = R::ZERO + *m;
                    }
                    pure_cells(
                        &pre[a..b],
                        (&vflux[row + a..], &vflux[row + a + 1..]),
                        (&rho[row + a..], &e[row + a..]),
                        [&f.v[a..], &f.m[a..], &f.e[a..]],
                        [&f.v[a + 1..], &f.m[a + 1..], &f.e[a + 1..]],
                        rho_o,
                        e_o,
                        mp,
                    );
                    book(j, a..b, &f, &f);
                }
            }
        });
    } else {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            let j0 = rows.start;
            // By column: pre-sweep volumes of the rows below and at the face row, the
            // low faces of the cells of row j (lo) and of row j + 1 (hi).
            let (mut p_lo, mut p_hi) = (vec![R::ZERO; w], vec![R::ZERO; w]);
            let (mut lo, mut hi) = (FaceRow::new(w), FaceRow::new(w));
            let mut runs = Vec::new();
            // Faces between rows r − 1 and r over the runs live in either; `p_lo`, `p_hi`
            // are filled with rows r − 1 and r there.
            let faces = |r: usize,
                         f: &mut FaceRow<R>,
                         p: (&mut Vec<R>, &mut Vec<R>),
                         runs: &mut Vec<Range<usize>>,
                         store: bool| {
                tiles.live_runs(r - 1..=r, runs);
                let row = l.idx(0, r);
                // The state rows r − 2 … r + 1 from column i.
                let at = |d: usize, i: usize| row + i + d * w - 2 * w;
                for k in 0..runs.len() {
                    let (a, b) = (cells(runs, k).start, cells(runs, k).end);
                    pre_row(r - 1, a..b, p.0);
                    pre_row(r, a..b, p.1);
                    pure_faces(
                        &vflux[row + a..row + b],
                        (&p.0[a..], &p.1[a..]),
                        [0, 1, 2, 3].map(|d| &rho[at(d, a)..]),
                        [0, 1, 2, 3].map(|d| &e[at(d, a)..]),
                        &mut f.v[a..b],
                        &mut f.m[a..b],
                        &mut f.e[a..b],
                    );
                    if store {
                        // SAFETY: face row r is stored by one chunk only (below).
                        let mf = unsafe { mf_w.slice(row + a, b - a) };
                        for (o, m) in mf.iter_mut().zip(&f.m[a..b]) {
                            *o = R::ZERO + *m;
                        }
                    }
                }
            };
            // The chunk below this one computed the same face row as its top: only the
            // first chunk stores it, so every face row is written once.
            faces(j0, &mut lo, (&mut p_lo, &mut p_hi), &mut runs, j0 == GHOST);
            for j in rows {
                // Row j's volumes (p_lo) come with the faces above it, over runs that
                // cover the cells' own.
                faces(j + 1, &mut hi, (&mut p_lo, &mut p_hi), &mut runs, true);
                tiles.live_runs(j..=j, &mut runs);
                let row = l.idx(0, j);
                for k in 0..runs.len() {
                    let (a, b) = (cells(&runs, k).start, cells(&runs, k).end);
                    // SAFETY: row j belongs to this chunk; touched only here meanwhile.
                    let (rho_o, e_o, mp) = unsafe {
                        (
                            rho_w.slice(row + a, b - a),
                            e_w.slice(row + a, b - a),
                            mp_w.slice(row + a, b - a),
                        )
                    };
                    pure_cells(
                        &p_lo[a..b],
                        (&vflux[row + a..], &vflux[row + s + a..]),
                        (&rho[row + a..], &e[row + a..]),
                        [&lo.v[a..], &lo.m[a..], &lo.e[a..]],
                        [&hi.v[a..], &hi.m[a..], &hi.e[a..]],
                        rho_o,
                        e_o,
                        mp,
                    );
                    book(j, a..b, &lo, &hi);
                }
                std::mem::swap(&mut lo, &mut hi);
            }
        });
    }
}

/// One row's faces (volume, mass, energy fluxes), by column.
struct FaceRow<R> {
    v: Vec<R>,
    m: Vec<R>,
    e: Vec<R>,
}

impl<R: Real> FaceRow<R> {
    fn new(w: usize) -> Self {
        FaceRow {
            v: vec![R::ZERO; w],
            m: vec![R::ZERO; w],
            e: vec![R::ZERO; w],
        }
    }
}

#[inline(always)]
fn face_mass<R: Real>(l: &Layout, o: &FaceFlux<R>) -> R {
    let mut s = R::ZERO;
    for x in o.iter().take(l.nmat) {
        s += x[1];
    }
    s
}

/// The sweep. The GPU kernel computes each face twice (once per neighbouring cell); the CPU
/// computes each once per row chunk and keeps it in a local buffer (same arithmetic).
pub fn advect_cell<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    vf_min: R,
    dir: usize,
    first: bool,
    has_void: bool,
    fv: AdvectCell<R>,
) {
    let ff = &fv;
    if l.pure1 && !l.solid(0) && super::row_loops() {
        advect_cell_pure(l, tiles, dir, first, ff);
        return;
    }
    let (vf_o, rho_o, e_o) = (ff.vf_out.writer(), ff.rho_out.writer(), ff.e_out.writer());
    let (mf, mp) = (ff.mflux.writer(), ff.mpost.writer());
    let out = (vf_o, rho_o, e_o, mp, ff.sv_out.writer(), ff.bflux.writer());
    let zero = [[R::ZERO; 8]; MAX_MATERIALS];
    if dir == 0 {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            let mut faces = vec![zero; l.nx + 1];
            for j in rows {
                if !tiles.row_live(j) {
                    continue;
                }
                for (k, face) in faces.iter_mut().enumerate() {
                    let i = GHOST + k;
                    // A face is needed by a live cell on either side.
                    if !tiles.live(i, j) && !tiles.live(i - 1, j) {
                        continue;
                    }
                    let mats = tiles.mats(i, j) | tiles.mats(i - 1, j);
                    face_flux(l, ff, vf_min, 0, first, has_void, i, j, mats, face);
                    mf.set(l.idx(i, j), face_mass(l, face));
                }
                for k in 0..l.nx {
                    if !tiles.live(GHOST + k, j) {
                        continue;
                    }
                    update_cell(
                        l,
                        ff,
                        vf_min,
                        0,
                        first,
                        has_void,
                        GHOST + k,
                        j,
                        tiles.mats(GHOST + k, j),
                        &faces[k],
                        &faces[k + 1],
                        out,
                    );
                }
            }
        });
    } else {
        par_row_chunks(GHOST, GHOST + l.ny, |rows| {
            let mut lo = vec![zero; l.nx];
            let mut hi = vec![zero; l.nx];
            let j0 = rows.start;
            for (k, face) in lo.iter_mut().enumerate() {
                if !tiles.live(GHOST + k, j0) && !tiles.live(GHOST + k, j0 - 1) {
                    continue;
                }
                let mats = tiles.mats(GHOST + k, j0) | tiles.mats(GHOST + k, j0 - 1);
                face_flux(l, ff, vf_min, 1, first, has_void, GHOST + k, j0, mats, face);
                // The chunk above this one computed the same face row as its top: only the
                // first chunk stores it, so every face row is written once.
                if j0 == GHOST {
                    mf.set(l.idx(GHOST + k, j0), face_mass(l, face));
                }
            }
            for j in rows {
                for (k, face) in hi.iter_mut().enumerate() {
                    if !tiles.live(GHOST + k, j) && !tiles.live(GHOST + k, j + 1) {
                        continue;
                    }
                    let i = GHOST + k;
                    let mats = tiles.mats(i, j) | tiles.mats(i, j + 1);
                    face_flux(l, ff, vf_min, 1, first, has_void, i, j + 1, mats, face);
                    mf.set(l.idx(GHOST + k, j + 1), face_mass(l, face));
                }
                for k in 0..l.nx {
                    if !tiles.live(GHOST + k, j) {
                        continue;
                    }
                    update_cell(
                        l,
                        ff,
                        vf_min,
                        1,
                        first,
                        has_void,
                        GHOST + k,
                        j,
                        tiles.mats(GHOST + k, j),
                        &lo[k],
                        &hi[k],
                        out,
                    );
                }
                std::mem::swap(&mut lo, &mut hi);
            }
        });
    }
}
