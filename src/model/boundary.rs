//! Boundary rules both backends share (twin: `shaders/model/boundary.wgsl`): node velocity
//! conditions, which ghost entry copies or mirrors which interior one (method notes §11.6),
//! and the ghost frame the halo passes visit.

use crate::layout::{bc_copies, Layout, Params, BC_CLAMPED, BC_OPEN, GHOST};
use crate::real::Real;

/// Apply the velocity boundary conditions to node (i, j): the normal component on a wall or
/// axis is 0, on a velocity boundary the prescribed value; a transmitting side is free.
/// A 1D grid has symmetry walls in y, so u_y = 0 there.
#[inline(always)]
pub fn apply_node_bc<R: Real>(
    l: &Layout,
    prm: &Params,
    t: f32,
    i: usize,
    j: usize,
    ux: &mut R,
    uy: &mut R,
) {
    let g = GHOST;
    if i == g && !bc_copies(prm.bc_kind[0]) {
        *ux = R::of(prm.bc_normal_velocity(0, t) as f64);
    }
    if i == g + l.nx && !bc_copies(prm.bc_kind[1]) {
        *ux = R::of(prm.bc_normal_velocity(1, t) as f64);
    }
    if l.dim == 1 {
        *uy = R::ZERO;
        return;
    }
    if j == g && !bc_copies(prm.bc_kind[2]) {
        *uy = R::of(prm.bc_normal_velocity(2, t) as f64);
    }
    if j == g + l.ny && !bc_copies(prm.bc_kind[3]) {
        *uy = R::of(prm.bc_normal_velocity(3, t) as f64);
    }
    // A clamped side holds its nodes at rest along it too.
    if (i == g && prm.bc_kind[0] == BC_CLAMPED) || (i == g + l.nx && prm.bc_kind[1] == BC_CLAMPED) {
        *uy = R::ZERO;
    }
    if (j == g && prm.bc_kind[2] == BC_CLAMPED) || (j == g + l.ny && prm.bc_kind[3] == BC_CLAMPED) {
        *ux = R::ZERO;
    }
}

/// Whether cell (i, j) is a ghost across an open (non-reflecting) side. Its viscosity is zero:
/// the characteristic ghost pressure of `pdv::open_ghost_pressure` stands for the whole
/// load from outside.
#[inline(always)]
pub fn open_ghost(l: &Layout, prm: &Params, i: usize, j: usize) -> bool {
    (i < GHOST && prm.bc_kind[0] == BC_OPEN)
        || (i >= GHOST + l.nx && prm.bc_kind[1] == BC_OPEN)
        || (l.dim > 1 && j < GHOST && prm.bc_kind[2] == BC_OPEN)
        || (l.dim > 1 && j >= GHOST + l.ny && prm.bc_kind[3] == BC_OPEN)
}

/// Source of ghost entry (i, j) for a field staggered like cells (false) or nodes (true) on
/// each axis, and whether it is mirrored in x / y. None for non-ghost entries.
#[inline(always)]
pub fn ghost_source(
    l: &Layout,
    prm: &Params,
    node_x: bool,
    node_y: bool,
    i: usize,
    j: usize,
) -> Option<(usize, usize, bool, bool)> {
    let g = GHOST as i64;
    let (ii, jj) = (i as i64, j as i64);
    let axis = |v: i64, n: i64, node: bool, lo: usize, hi: usize, ny1: bool| -> (i64, bool, bool) {
        // returns (source, mirrored, is_ghost)
        let hi_edge = if node { g + n } else { g + n - 1 };
        // A mirror image lies in the interior [g, hi_edge] unless the axis has fewer
        // entries than the ghost layers (a 1D grid's y, one cell across): the outer ghosts
        // then take the nearest interior entry, not another ghost, which the same halo
        // pass is writing (the result would depend on the order of the threads).
        let inside = |s: i64| s.clamp(g, hi_edge);
        if v < g {
            if !ny1 && bc_copies(prm.bc_kind[lo]) {
                (g, false, true)
            } else if node {
                (inside(2 * g - v), true, true)
            } else {
                (inside(2 * g - 1 - v), true, true)
            }
        } else if v > hi_edge {
            if !ny1 && bc_copies(prm.bc_kind[hi]) {
                (hi_edge, false, true)
            } else if node {
                (inside(2 * (g + n) - v), true, true)
            } else {
                (inside(2 * (g + n) - 1 - v), true, true)
            }
        } else {
            (v, false, false)
        }
    };
    let (si, mx, gx) = axis(ii, l.nx as i64, node_x, 0, 1, false);
    let (sj, my, gy) = axis(jj, l.ny as i64, node_y, 2, 3, l.dim == 1);
    if !(gx || gy) {
        return None;
    }
    let clampi = |v: i64, max: usize| v.clamp(0, max as i64 - 1) as usize;
    Some((clampi(si, l.w), clampi(sj, l.h), mx, my))
}

/// The ghost frame: every (i, j) outside the interior cells (a superset of the node ghosts).
/// Halo passes visit only these, not the whole grid. Same enumeration as `frame_entry` in
/// shaders/model/boundary.wgsl.
pub fn frame_len(l: &Layout) -> usize {
    let side = GHOST + (l.w - GHOST - l.nx);
    l.w * GHOST + l.w * (l.h - GHOST - l.ny) + l.ny * side
}

#[inline(always)]
pub fn frame_entry(l: &Layout, t: usize) -> (usize, usize) {
    let nb = l.w * GHOST;
    let nt = l.w * (l.h - GHOST - l.ny);
    let side = GHOST + (l.w - GHOST - l.nx);
    if t < nb {
        (t % l.w, t / l.w)
    } else if t < nb + nt {
        let t2 = t - nb;
        (t2 % l.w, GHOST + l.ny + t2 / l.w)
    } else {
        let t3 = t - nb - nt;
        let (r, k) = (t3 / side, t3 % side);
        (
            if k < GHOST {
                k
            } else {
                GHOST + l.nx + (k - GHOST)
            },
            GHOST + r,
        )
    }
}

/// The cell a pass computes ghost cell (i, j) from — itself when interior — and whether a
/// shear component flips sign there (mirrored in exactly one direction). Twin of
/// `compute_cell` in shaders/model/boundary.wgsl.
#[inline(always)]
pub fn compute_source(l: &Layout, prm: &Params, i: usize, j: usize) -> (usize, usize, bool) {
    match ghost_source(l, prm, false, false, i, j) {
        Some((si, sj, mx, my)) => (si, sj, mx != my),
        None => (i, j, false),
    }
}
