//! `advect_mom` pass (shaders/advect_mom.wgsl): momentum remap on the dual (node) mesh,
//! CloverLeaf advec_mom (method notes §2.4), with DeBar's kinetic-energy defect recorded
//! per node for `ke_fix` (method notes §1.6). Per node: the node mass after the sweep
//! (¼ Σ post-sweep cell masses) and before it (after − in + out through the dual faces),
//! formed from the cell masses and mass fluxes where they are needed rather than stored;
//! the limited donor velocity on each dual face, the momentum update, the boundary
//! conditions and the KE defect.

use super::tiles::Tiles;
use super::view::AdvectMom;
use super::{par_row_chunks, Buf};
use crate::layout::{Layout, Params, GHOST};
use crate::model::advection::{limited_face, DRAINED_NODE};
use crate::model::boundary::apply_node_bc;
use crate::real::Real;

/// Node mass flux through the dual face between node (i,j) and its +dir neighbour: the
/// average of the 4 cell-face mass fluxes around it.
#[inline(always)]
pub fn node_flux<R: Real>(l: &Layout, mflux: &Buf<R>, dir: usize, i: usize, j: usize) -> R {
    let c = l.idx(i, j);
    let q = R::of(0.25);
    if dir == 0 {
        q * (mflux[c - l.w] + mflux[c] + mflux[c - l.w + 1] + mflux[c + 1])
    } else {
        q * (mflux[c - 1] + mflux[c] + mflux[c - 1 + l.w] + mflux[c + l.w])
    }
}

/// Mass of node n after the sweep: ¼ Σ of the post-sweep masses of its 4 cells (ke_fix
/// uses the last sweep's).
#[inline(always)]
pub fn node_mass_post<R: Real>(l: &Layout, mpost: &Buf<R>, n: usize) -> R {
    R::of(0.25) * (mpost[n - l.w - 1] + mpost[n - l.w] + mpost[n - 1] + mpost[n])
}

/// Masses of node (i, j) before and after this sweep: (pre, post), the pre-sweep mass
/// being the post-sweep one less what came in through the low dual face plus what left
/// through the high one.
#[inline(always)]
fn node_masses<R: Real>(l: &Layout, f: &AdvectMom<R>, dir: usize, i: usize, j: usize) -> (R, R) {
    let m_post = node_mass_post(l, f.mpost, l.idx(i, j));
    let (bi, bj) = if dir == 0 { (i - 1, j) } else { (i, j - 1) };
    let f_in = node_flux(l, f.mflux, dir, bi, bj);
    let f_out = node_flux(l, f.mflux, dir, i, j);
    (m_post - f_in + f_out, m_post)
}

/// Advected velocity component on the dual face between nodes k and k+s (flux nf ≥ 0 means
/// mass moves towards k+s; `pre`: the pre-sweep masses of k and k+s).
#[inline(always)]
fn face_velocity<R: Real>(u: &Buf<R>, pre: (R, R), k: usize, s: usize, nf: R) -> R {
    let (d, up, w, pre_d) = if nf >= R::ZERO {
        (k, k - s, k + s, pre.0)
    } else {
        (k + s, k + 2 * s, k, pre.1)
    };
    let sigma = if pre_d > R::ZERO {
        (nf.abs() / pre_d).min(R::ONE)
    } else {
        R::ONE
    };
    limited_face(u[up], u[d], u[w], sigma)
}

/// One dual face: node mass flux, the advected velocity components, and the kinetic
/// energy it carries for the KE defect (`ke_flux`).
#[derive(Clone, Copy, Default)]
struct DualFace<R> {
    nf: R,
    ux: R,
    uy: R,
    ke: R,
}

/// Kinetic energy carried through a dual face of node mass flux `nf` and advected velocity
/// u_f between nodes a and b with pre-sweep velocities u_a, u_b and masses m_a, m_b:
/// K = ½ nf [2 u_f·ū − (w_a|u_a|² + w_b|u_b|²)], ū = w_a u_a + w_b u_b, w = m/(m_a + m_b)
/// (docs/method.md, "Energy"). Any face value telescopes, so the sum of the node defects
/// (and total energy) does not depend on it; it decides only how a face's dissipation is
/// split. For a donor-cell face (u_f = u_a) the donor receives w_b ½ nf |u_a − u_b|² and
/// the receiver ½ nf |u_a − u_b|² [m_b/(m_b + nf) − w_b], both ≥ 0 while nf ≤ m_a.
/// DeBar's ½ nf |u_f|² charges a donor whose own velocity differs from u_f with kinetic
/// energy it never had (the centre of a double rarefaction: −21 % in e at any resolution);
/// equal weights ½ charged a nearly empty receiver with −¼ nf |u_a|² (its velocity, zero
/// for a massless node, is not a velocity of any mass): −8e5 J/kg in copper spreading over
/// void at 1.9 km/s, which then collapsed the time step.
#[inline(always)]
pub fn ke_flux<R: Real>(nf: R, uf: [R; 2], ua: [R; 2], ub: [R; 2], ma: R, mb: R) -> R {
    let half = R::of(0.5);
    let (ma, mb) = (ma.max(R::ZERO), mb.max(R::ZERO));
    let msum = ma + mb;
    let wa = if msum > R::ZERO { ma / msum } else { half };
    let wb = R::ONE - wa;
    let ubx = wa * ua[0] + wb * ub[0];
    let uby = wa * ua[1] + wb * ub[1];
    half * nf
        * (R::of(2.0) * (uf[0] * ubx + uf[1] * uby)
            - (wa * (ua[0] * ua[0] + ua[1] * ua[1]) + wb * (ub[0] * ub[0] + ub[1] * ub[1])))
}

/// The post-sweep velocity of a draining node, bounded by the pre-sweep velocities of the
/// node and its sweep neighbours. Its update divides face terms of the size of the mass that
/// left by the small mass that stayed, so a limited face velocity a little off the node's own
/// is amplified (m_pre/m_post = 60 gave 2.8e4 m/s at the edge of copper-rod ejecta, and the
/// run collapsed). A bounded remap keeps the velocity a local average, as a donor-cell remap
/// at Courant number ≤ 1 does; the momentum the bound removes is small (the node is nearly
/// empty) and its kinetic energy goes through the KE defect.
#[inline(always)]
pub fn local_bound<R: Real>(v: R, u: &Buf<R>, n: usize, s: usize) -> R {
    let lo = u[n - s].min(u[n]).min(u[n + s]);
    let hi = u[n - s].max(u[n]).max(u[n + s]);
    v.max(lo).min(hi)
}

/// The part of a node's KE defect that ke_fix may turn into heat: at most the dissipation of
/// mixing its post-sweep mass across the largest velocity jump to its sweep neighbours,
/// ½ m_post max|u_n − u_{n±s}|² (a donor-cell remap at Courant number ≤ 1 stays within it).
/// Where a node holds almost no mass its defect is a small difference of large face terms;
/// turned into heat unbounded it gave fragments of 1e-7–1e-5 of a cell 1e7–1e10 J/kg and
/// then node speeds of 2e4 m/s (copper rod onto steel, open sides). The rest is booked.
#[inline(always)]
pub fn defect_bound<R: Real>(
    defect: R,
    m_post: R,
    ux: &Buf<R>,
    uy: &Buf<R>,
    n: usize,
    s: usize,
) -> R {
    let jump = |k: usize| {
        let (dx, dy) = (ux[n] - ux[k], uy[n] - uy[k]);
        dx * dx + dy * dy
    };
    let cap = R::of(0.5) * m_post.max(R::ZERO) * jump(n - s).max(jump(n + s));
    defect.max(-cap).min(cap)
}

/// Mass shares of the interior cells around node (i, j) after and before this sweep,
/// ¼ Σ M_c over those cells (the before from the after less the sweep's face fluxes).
#[inline(always)]
fn interior_node_mass<R: Real>(
    l: &Layout,
    f: &AdvectMom<R>,
    dir: usize,
    i: usize,
    j: usize,
) -> (R, R) {
    let s = if dir == 0 { 1 } else { l.w };
    let q = R::of(0.25);
    let (mut post, mut pre) = (R::ZERO, R::ZERO);
    for (ci, cj) in [(i - 1, j - 1), (i, j - 1), (i - 1, j), (i, j)] {
        if l.interior_cell(ci, cj) {
            let c = l.idx(ci, cj);
            post += q * f.mpost[c];
            pre += q * (f.mpost[c] - f.mflux[c] + f.mflux[c + s]);
        }
    }
    (post, pre)
}

/// The share of node n's kinetic energy and KE defect that the domain counts: its interior
/// cells' share of the post-sweep node mass (reduce.rs counts KE, ke_fix places the defect
/// with these weights). One inside the 2D domain; ½ inside a 1D one, whose ghost rows
/// copy the single row of cells.
#[inline(always)]
pub fn counted_share<R: Real>(l: &Layout, m_int_post: R, m_post: R, boundary: bool) -> R {
    if boundary {
        if m_post > R::ZERO {
            m_int_post / m_post
        } else {
            R::ZERO
        }
    } else if l.dim == 1 {
        R::of(0.5)
    } else {
        R::ONE
    }
}

/// Energy this sweep moves into the domain past boundary node (i, j) (positive: in), so
/// that the domain's energy changes by exactly what its sides book: the change of the
/// kinetic energy the domain counts at the node, its share of the node's KE defect (the
/// rest is heat the ghost cells take), and the kinetic energy the dual faces pass on to
/// nodes inside (weighted by their share). The interior nodes' face terms telescope to
/// these, so the domain's total is exact to round-off.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn boundary_remap_energy<R: Real>(
    l: &Layout,
    dir: usize,
    i: usize,
    j: usize,
    m_int: (R, R),
    u: [R; 2],
    v: [R; 2],
    k_lo: R,
    k_hi: R,
) -> R {
    let half = R::of(0.5);
    let (m_int_post, m_int_pre) = m_int;
    let mut e = half * m_int_post * (v[0] * v[0] + v[1] * v[1])
        - half * m_int_pre * (u[0] * u[0] + u[1] * u[1]);
    let inside = |a: usize, b: usize| {
        a >= GHOST
            && a <= GHOST + l.nx
            && b >= GHOST
            && b <= GHOST + l.ny
            && l.boundary_node_slot(a, b).is_none()
    };
    let (hi_n, lo_n) = if dir == 0 {
        ((i + 1, j), (i - 1, j))
    } else {
        ((i, j + 1), (i, j - 1))
    };
    // An inside node's counted share (one in 2D, ½ in 1D).
    let share_in = counted_share(l, R::ZERO, R::ZERO, false);
    if inside(hi_n.0, hi_n.1) {
        e += share_in * k_hi;
    }
    if inside(lo_n.0, lo_n.1) {
        e -= share_in * k_lo;
    }
    e
}

/// Dual face between node n = idx(i, j) and n + s (s = 1 along x, W along y), whose
/// pre-sweep masses are `pre`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn dual_face<R: Real>(
    l: &Layout,
    f: &AdvectMom<R>,
    ux: &Buf<R>,
    uy: &Buf<R>,
    dir: usize,
    i: usize,
    j: usize,
    pre: (R, R),
) -> DualFace<R> {
    let s = if dir == 0 { 1 } else { l.w };
    let n = l.idx(i, j);
    let nf = node_flux(l, f.mflux, dir, i, j);
    let fx = face_velocity(ux, pre, n, s, nf);
    let fy = face_velocity(uy, pre, n, s, nf);
    DualFace {
        nf,
        ux: fx,
        uy: fy,
        ke: ke_flux(
            nf,
            [fx, fy],
            [ux[n], uy[n]],
            [ux[n + s], uy[n + s]],
            pre.0,
            pre.1,
        ),
    }
}

/// The sweep. The GPU kernel evaluates each dual face for both of its nodes; the CPU
/// evaluates it once per row chunk (same arithmetic).
#[allow(clippy::too_many_arguments)]
pub fn advect_mom<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    t: f32,
    dir: usize,
    first: bool,
    ke_fix: bool,
    fv: AdvectMom<R>,
) {
    let ff = &fv;
    let (ox, oy) = (ff.ux_out.writer(), ff.uy_out.writer());
    let dke = ff.dke.writer();
    // The KE defect the bound keeps out of the internal energy, booked per node.
    let kex = ff.disc.writer();
    let kx = 2 * l.n;
    let bn = ff.bnode.writer();
    let s = if dir == 0 { 1 } else { l.w };
    let (ux, uy) = (ff.ux_in, ff.uy_in);
    let m_min = R::of(prm.node_mass_min as f64);
    let half = R::of(0.5);
    let node = |i: usize, j: usize, (m_pre, m_post): (R, R), lo: &DualFace<R>, hi: &DualFace<R>| {
        let n = l.idx(i, j);
        let (mut vx, mut vy) = (R::ZERO, R::ZERO);
        if m_post > m_min {
            vx = (ux[n] * m_pre + lo.ux * lo.nf - hi.ux * hi.nf) / m_post;
            vy = (uy[n] * m_pre + lo.uy * lo.nf - hi.uy * hi.nf) / m_post;
            if m_post < R::of(DRAINED_NODE) * m_pre {
                vx = local_bound(vx, ux, n, s);
                vy = local_bound(vy, uy, n, s);
            }
        }
        apply_node_bc(l, prm, t, i, j, &mut vx, &mut vy);
        ox.set(n, vx);
        oy.set(n, vy);
        let slot = l.boundary_node_slot(i, j);
        let m_int = if slot.is_some() {
            interior_node_mass(l, ff, dir, i, j)
        } else {
            (R::ZERO, R::ZERO)
        };
        let share = counted_share(l, m_int.0, m_post, slot.is_some());
        let mut e_in = R::ZERO;
        if ke_fix {
            let defect = half * (m_pre * (ux[n] * ux[n] + uy[n] * uy[n])) + lo.ke
                - hi.ke
                - half * (m_post * (vx * vx + vy * vy));
            let placed = defect_bound(defect, m_post, ux, uy, n, s);
            let total = if first { placed } else { dke.get(n) + placed };
            dke.set(n, total);
            // The domain loses its share of what is not placed; booked here and, at a
            // boundary node, counted in what the side let in.
            let unplaced = share * (defect - placed);
            kex.set(kx + n, kex.get(kx + n) + unplaced);
            e_in += unplaced;
            // After the last sweep ke_fix heats the domain with its share of the defect.
            if (!first || l.dim == 1) && m_post > m_min {
                e_in += share * total;
            }
        }
        if let Some(slot) = slot {
            e_in +=
                boundary_remap_energy(l, dir, i, j, m_int, [ux[n], uy[n]], [vx, vy], lo.ke, hi.ke);
            bn.set(slot, bn.get(slot) + e_in);
        }
    };
    let nodes_x = l.nx + 1;
    let unset = (R::ZERO, R::ZERO);
    if dir == 0 {
        par_row_chunks(GHOST, GHOST + l.ny + 1, |rows| {
            // Dual faces GHOST−1 … GHOST+nx: face k sits between nodes k and k+1; node
            // masses of nodes GHOST−1 … GHOST+nx+1 (entry k: node GHOST−1+k).
            let mut faces = vec![DualFace::default(); nodes_x + 1];
            let mut masses = vec![unset; nodes_x + 2];
            for j in rows {
                if !tiles.row_live(j) {
                    continue;
                }
                for (k, m) in masses.iter_mut().enumerate() {
                    // Needed by a face of a live node (its own or a neighbour's).
                    let i = GHOST - 1 + k;
                    if tiles.live(i - 1, j) || tiles.live(i, j) || tiles.live(i + 1, j) {
                        *m = node_masses(l, ff, 0, i, j);
                    }
                }
                for (k, face) in faces.iter_mut().enumerate() {
                    // A dual face is needed by a live node on either side.
                    if tiles.live(GHOST - 1 + k, j) || tiles.live(GHOST + k, j) {
                        let pre = (masses[k].0, masses[k + 1].0);
                        *face = dual_face(l, ff, ux, uy, 0, GHOST - 1 + k, j, pre);
                    }
                }
                for k in 0..nodes_x {
                    if tiles.live(GHOST + k, j) {
                        node(GHOST + k, j, masses[k + 1], &faces[k], &faces[k + 1]);
                    }
                }
            }
        });
    } else {
        par_row_chunks(GHOST, GHOST + l.ny + 1, |rows| {
            let j0 = rows.start;
            // Node masses of row r at the nodes a face of rows r−1…r+1 needs (entry k:
            // node GHOST+k).
            let row_masses = |r: usize, m: &mut Vec<(R, R)>| {
                for (k, x) in m.iter_mut().enumerate() {
                    let i = GHOST + k;
                    if tiles.live(i, r - 1) || tiles.live(i, r) || tiles.live(i, r + 1) {
                        *x = node_masses(l, ff, 1, i, r);
                    }
                }
            };
            let mut below = vec![unset; nodes_x];
            let mut here = vec![unset; nodes_x];
            let mut above = vec![unset; nodes_x];
            row_masses(j0 - 1, &mut below);
            row_masses(j0, &mut here);
            let mut lo: Vec<DualFace<R>> = (0..nodes_x)
                .map(|k| {
                    if tiles.live(GHOST + k, j0 - 1) || tiles.live(GHOST + k, j0) {
                        let pre = (below[k].0, here[k].0);
                        dual_face(l, ff, ux, uy, 1, GHOST + k, j0 - 1, pre)
                    } else {
                        DualFace::default()
                    }
                })
                .collect();
            let mut hi = lo.clone();
            for j in rows {
                row_masses(j + 1, &mut above);
                for (k, face) in hi.iter_mut().enumerate() {
                    if tiles.live(GHOST + k, j) || tiles.live(GHOST + k, j + 1) {
                        let pre = (here[k].0, above[k].0);
                        *face = dual_face(l, ff, ux, uy, 1, GHOST + k, j, pre);
                    }
                }
                for k in 0..nodes_x {
                    if tiles.live(GHOST + k, j) {
                        node(GHOST + k, j, here[k], &lo[k], &hi[k]);
                    }
                }
                std::mem::swap(&mut lo, &mut hi);
                std::mem::swap(&mut here, &mut above);
            }
        });
    }
}
