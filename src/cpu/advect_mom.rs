//! `advect_mom` pass (shaders/advect_mom.wgsl): momentum remap on the dual (node) mesh,
//! CloverLeaf advec_mom (method notes §2.4), with DeBar's kinetic-energy defect recorded
//! per node for `ke_fix` (method notes §1.6). Per node: the node mass after the sweep
//! (¼ Σ post-sweep cell masses) and before it (after − in + out through the dual faces),
//! formed from the cell masses and mass fluxes where they are needed rather than stored;
//! the limited donor velocity on each dual face, the momentum update, the boundary
//! conditions and the KE defect.

use super::par_row_chunks;
use super::tiles::Tiles;
use super::view::AdvectMom;
use super::wide::row_fn;
use crate::layout::{Layout, Params, GHOST};
use crate::model::advection::{limited_face, DRAINED_NODE};
use crate::model::boundary::apply_node_bc;
use crate::model::node_mass::quarter_sum;
use crate::real::Real;
use std::ops::Range;

row_fn! {
/// `out[k] = quarter_sum(a[k], b[k], c[k], d[k])` over `out` (a loop the compiler
/// vectorises: every slice is cut to one length).
fn quarter_sums[R: Real][R](out: &mut [R], a: &[R], b: &[R], c: &[R], d: &[R]) {
    let n = out.len();
    let (a, b, c, d) = (&a[..n], &b[..n], &c[..n], &d[..n]);
    for k in 0..n {
        out[k] = quarter_sum(a[k], b[k], c[k], d[k]);
    }
}
}

row_fn! {
/// Pre-sweep node masses from the post-sweep ones: the post-sweep mass less what came in
/// through the low dual face (`f_in`) plus what left through the high one (`f_out`).
fn pre_masses[R: Real][R](pre: &mut [R], post: &[R], f_in: &[R], f_out: &[R]) {
    let n = pre.len();
    let (post, f_in, f_out) = (&post[..n], &f_in[..n], &f_out[..n]);
    for k in 0..n {
        pre[k] = post[k] - f_in[k] + f_out[k];
    }
}
}

/// Advected velocity component on the dual face between nodes a and b = a + s, from the
/// pre-sweep velocities u = [u(a−s), u(a), u(b), u(b+s)] and masses `pre` of a and b
/// (flux nf ≥ 0 means mass moves towards b).
#[inline(always)]
fn face_value<R: Real>(u: [R; 4], pre: (R, R), nf: R) -> R {
    let (up, d, w, pre_d) = if nf >= R::ZERO {
        (u[0], u[1], u[2], pre.0)
    } else {
        (u[3], u[2], u[1], pre.1)
    };
    let sigma = if pre_d > R::ZERO {
        (nf.abs() / pre_d).min(R::ONE)
    } else {
        R::ONE
    };
    limited_face(up, d, w, sigma)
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
/// `u`: the pre-sweep velocities [u(n−s), u(n), u(n+s)].
#[inline(always)]
pub fn local_bound<R: Real>(v: R, u: [R; 3]) -> R {
    let lo = u[0].min(u[1]).min(u[2]);
    let hi = u[0].max(u[1]).max(u[2]);
    v.max(lo).min(hi)
}

/// One velocity component of a node after the sweep, from its pre-sweep neighbourhood
/// u = [u(n−s), u(n), u(n+s)], its masses m = (before, after) and its low and high dual
/// faces' (node mass flux, advected component); zero for a node left without mass.
/// Written as selects of values computed either way (the kernel branches; the value is
/// the same): a division under a condition keeps the CPU loop from vectorising.
#[inline(always)]
fn node_velocity<R: Real>(u: [R; 3], m: (R, R), m_min: R, lo: (R, R), hi: (R, R)) -> R {
    let (m_pre, m_post) = m;
    let v = (u[1] * m_pre + lo.1 * lo.0 - hi.1 * hi.0) / m_post;
    let bounded = local_bound(v, u);
    let v = if m_post < R::of(DRAINED_NODE) * m_pre {
        bounded
    } else {
        v
    };
    if m_post > m_min {
        v
    } else {
        R::ZERO
    }
}

/// The part of a node's KE defect that ke_fix may turn into heat: at most the dissipation of
/// mixing its post-sweep mass across the largest velocity jump to its sweep neighbours,
/// ½ m_post max|u_n − u_{n±s}|² (a donor-cell remap at Courant number ≤ 1 stays within it).
/// Where a node holds almost no mass its defect is a small difference of large face terms;
/// turned into heat unbounded it gave fragments of 1e-7–1e-5 of a cell 1e7–1e10 J/kg and
/// then node speeds of 2e4 m/s (copper rod onto steel, open sides). The rest is booked.
/// `ux`, `uy`: the pre-sweep velocities [u(n−s), u(n), u(n+s)].
#[inline(always)]
pub fn defect_bound<R: Real>(defect: R, m_post: R, ux: [R; 3], uy: [R; 3]) -> R {
    let jump = |k: usize| {
        let (dx, dy) = (ux[1] - ux[k], uy[1] - uy[k]);
        dx * dx + dy * dy
    };
    let cap = R::of(0.5) * m_post.max(R::ZERO) * jump(0).max(jump(2));
    defect.max(-cap).min(cap)
}

/// A node's KE defect over the sweep and the part of it ke_fix may place (`defect_bound`):
/// ½ m_pre |u|² + K_in − K_out − ½ m_post |v|², from its pre-sweep neighbourhood, masses
/// m = (before, after), new velocity v and its low and high faces' kinetic energies.
#[inline(always)]
fn ke_defect<R: Real>(ux: [R; 3], uy: [R; 3], m: (R, R), v: (R, R), ke: (R, R)) -> (R, R) {
    let half = R::of(0.5);
    let defect = half * (m.0 * (ux[1] * ux[1] + uy[1] * uy[1])) + ke.0
        - ke.1
        - half * (m.1 * (v.0 * v.0 + v.1 * v.1));
    (defect, defect_bound(defect, m.1, ux, uy))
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

/// One row's dual faces, by node column (structure of arrays, so the face loops vectorise).
struct FaceRow<R> {
    nf: Vec<R>,
    ux: Vec<R>,
    uy: Vec<R>,
    ke: Vec<R>,
}

impl<R: Real> FaceRow<R> {
    fn new(w: usize) -> Self {
        FaceRow {
            nf: vec![R::ZERO; w],
            ux: vec![R::ZERO; w],
            uy: vec![R::ZERO; w],
            ke: vec![R::ZERO; w],
        }
    }
    /// The four arrays from column k.
    fn from(&self, k: usize) -> [&[R]; 4] {
        [&self.nf[k..], &self.ux[k..], &self.uy[k..], &self.ke[k..]]
    }
    fn at(&self, k: usize) -> DualFace<R> {
        DualFace {
            nf: self.nf[k],
            ux: self.ux[k],
            uy: self.uy[k],
            ke: self.ke[k],
        }
    }
    /// Face values of columns `cols` (x sweep: face k between nodes k and k+1; y: column
    /// k between two node rows), whose node mass fluxes `nf` already holds: `pre` the
    /// pre-sweep masses of each face's two nodes from the face's first column, `ux`/`uy`
    /// the velocities [u(a−s), u(a), u(b), u(b+s)] from it.
    fn compute(&mut self, cols: Range<usize>, pre: (&[R], &[R]), ux: [&[R]; 4], uy: [&[R]; 4]) {
        let nf = &self.nf[cols.clone()];
        let (ofx, ofy, oke) = (
            &mut self.ux[cols.clone()],
            &mut self.uy[cols.clone()],
            &mut self.ke[cols],
        );
        face_values(nf, pre, ux, uy, ofx, ofy, oke);
    }
}

row_fn! {
/// `FaceRow::compute`'s loop: `nf` the faces' node mass fluxes; writes their velocities
/// (`ofx`, `ofy`) and KE fluxes (`oke`).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn face_values[R: Real][R](
    nf: &[R],
    pre: (&[R], &[R]),
    ux: [&[R]; 4],
    uy: [&[R]; 4],
    ofx: &mut [R],
    ofy: &mut [R],
    oke: &mut [R],
) {
    let n = nf.len();
    let (ofx, ofy, oke) = (&mut ofx[..n], &mut ofy[..n], &mut oke[..n]);
    let (pa, pb) = (&pre.0[..n], &pre.1[..n]);
    let ux = ux.map(|u| &u[..n]);
    let uy = uy.map(|u| &u[..n]);
    for k in 0..n {
        let p = (pa[k], pb[k]);
        let fx = face_value([ux[0][k], ux[1][k], ux[2][k], ux[3][k]], p, nf[k]);
        let fy = face_value([uy[0][k], uy[1][k], uy[2][k], uy[3][k]], p, nf[k]);
        ofx[k] = fx;
        ofy[k] = fy;
        oke[k] = ke_flux(
            nf[k],
            [fx, fy],
            [ux[1][k], uy[1][k]],
            [ux[2][k], uy[2][k]],
            p.0,
            p.1,
        );
    }
}
}

/// What the nodes of a sweep share.
#[derive(Clone, Copy)]
struct NodeRule<R> {
    m_min: R,
    /// counted_share of a node off the boundary (1 in 2D, ½ in 1D).
    share: R,
    first: bool,
    ke_fix: bool,
    /// A 1D grid: u_y = 0 (apply_node_bc).
    one_d: bool,
}

row_fn! {
/// The nodes of a run off the domain boundary (no boundary condition, no boundary
/// booking): the per-node arithmetic of the sweep's `node` closure in a loop the compiler
/// vectorises. `u`: [x, y] × [u(n−s), u(n), u(n+s)]; `m`: masses (before, after); `lo`,
/// `hi`: the low and high faces as (nf, ux, uy, ke); `out`: u_x, u_y, the KE defect and
/// the booked KE of these nodes.
/// Not inlined: as a function's own `&mut` arguments the outputs are known to overlap
/// nothing else, which the vectoriser needs (it gives up on the run-time overlap checks
/// of this many arrays).
#[allow(clippy::too_many_arguments)]
fn interior_nodes[R: Real][R](
    u: [[&[R]; 3]; 2],
    m: (&[R], &[R]),
    lo: [&[R]; 4],
    hi: [&[R]; 4],
    rule: NodeRule<R>,
    ox: &mut [R],
    oy: &mut [R],
    dke: &mut [R],
    kex: &mut [R],
) {
    let n = ox.len();
    let (oy, dke, kex) = (&mut oy[..n], &mut dke[..n], &mut kex[..n]);
    let ux = u[0].map(|x| &x[..n]);
    let uy = u[1].map(|x| &x[..n]);
    let (m_pre, m_post) = (&m.0[..n], &m.1[..n]);
    let lo = lo.map(|x| &x[..n]);
    let hi = hi.map(|x| &x[..n]);
    // Two loops, each without a store under a condition, so that both vectorise.
    for k in 0..n {
        let ux3 = [ux[0][k], ux[1][k], ux[2][k]];
        let uy3 = [uy[0][k], uy[1][k], uy[2][k]];
        let mm = (m_pre[k], m_post[k]);
        let vx = node_velocity(
            ux3,
            mm,
            rule.m_min,
            (lo[0][k], lo[1][k]),
            (hi[0][k], hi[1][k]),
        );
        let vy = node_velocity(
            uy3,
            mm,
            rule.m_min,
            (lo[0][k], lo[2][k]),
            (hi[0][k], hi[2][k]),
        );
        ox[k] = vx;
        oy[k] = if rule.one_d { R::ZERO } else { vy };
    }
    if !rule.ke_fix {
        return;
    }
    // The first sweep's defect replaces the stored one, the second adds to it: one loop
    // each (a select between them inside the loop tips the vectoriser's cost model).
    let (ox, oy): (&[R], &[R]) = (ox, oy);
    let (u, m, ke) = ((ux, uy), (m_pre, m_post), (lo[3], hi[3]));
    if rule.first {
        node_defects::<R, true>(u, m, ke, (ox, oy), rule.share, dke, kex);
    } else {
        node_defects::<R, false>(u, m, ke, (ox, oy), rule.share, dke, kex);
    }
}
}

/// The KE defects of `interior_nodes` (`FIRST`: the step's first sweep, whose defect
/// replaces the stored one).
#[allow(clippy::type_complexity)]
#[inline(always)]
fn node_defects<R: Real, const FIRST: bool>(
    u: ([&[R]; 3], [&[R]; 3]),
    m: (&[R], &[R]),
    ke: (&[R], &[R]),
    v: (&[R], &[R]),
    share: R,
    dke: &mut [R],
    kex: &mut [R],
) {
    let n = dke.len();
    let (ux, uy) = (u.0.map(|x| &x[..n]), u.1.map(|x| &x[..n]));
    let (m_pre, m_post, ke_lo, ke_hi) = (&m.0[..n], &m.1[..n], &ke.0[..n], &ke.1[..n]);
    let (vx, vy, kex) = (&v.0[..n], &v.1[..n], &mut kex[..n]);
    for k in 0..n {
        let ux3 = [ux[0][k], ux[1][k], ux[2][k]];
        let uy3 = [uy[0][k], uy[1][k], uy[2][k]];
        let mm = (m_pre[k], m_post[k]);
        let (defect, placed) = ke_defect(ux3, uy3, mm, (vx[k], vy[k]), (ke_lo[k], ke_hi[k]));
        dke[k] = if FIRST { placed } else { dke[k] + placed };
        kex[k] += share * (defect - placed);
    }
}

/// The sweep. The GPU kernel evaluates each dual face for both of its nodes and each node
/// mass for its node and both faces; the CPU evaluates each once per row chunk, column
/// run by column run (runs of live tiles), in loops over one row (same arithmetic).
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
    // As slices, for the row loops.
    let (ux_s, uy_s, mflux, mpost): (&[R], &[R], &[R], &[R]) = (ux, uy, ff.mflux, ff.mpost);
    let rule = NodeRule {
        m_min: R::of(prm.node_mass_min as f64),
        share: counted_share(l, R::ZERO, R::ZERO, false),
        first,
        ke_fix,
        one_d: l.dim == 1,
    };
    let m_min = rule.m_min;
    let row_loops_on = super::row_loops();
    // A node on the domain boundary: its boundary condition and booking.
    let node = |i: usize, j: usize, m: (R, R), lo: &DualFace<R>, hi: &DualFace<R>| {
        let n = l.idx(i, j);
        let ux3 = [ux[n - s], ux[n], ux[n + s]];
        let uy3 = [uy[n - s], uy[n], uy[n + s]];
        let mut vx = node_velocity(ux3, m, m_min, (lo.nf, lo.ux), (hi.nf, hi.ux));
        let mut vy = node_velocity(uy3, m, m_min, (lo.nf, lo.uy), (hi.nf, hi.uy));
        apply_node_bc(l, prm, t, i, j, &mut vx, &mut vy);
        ox.set(n, vx);
        oy.set(n, vy);
        let (m_post, slot) = (m.1, l.boundary_node_slot(i, j));
        let m_int = if slot.is_some() {
            interior_node_mass(l, ff, dir, i, j)
        } else {
            (R::ZERO, R::ZERO)
        };
        let share = counted_share(l, m_int.0, m_post, slot.is_some());
        let mut e_in = R::ZERO;
        if ke_fix {
            let (defect, placed) = ke_defect(ux3, uy3, m, (vx, vy), (lo.ke, hi.ke));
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
    // The nodes [a, b) of row j: the vectorised loop for those off the domain boundary,
    // `node` for the rest; masses by column, faces as `lo`/`hi` of a node at column k
    // (x sweep: both in one row, at k−1 and k; y: two rows, at k).
    let nodes =
        |j: usize, cols: Range<usize>, m: (&[R], &[R]), lo: &FaceRow<R>, hi: &FaceRow<R>| {
            let lo_shift = if dir == 0 { 1 } else { 0 };
            let edge_row = l.dim > 1 && (j == GHOST || j == GHOST + l.ny);
            let (ia, ib) = if edge_row || !row_loops_on {
                (cols.start, cols.start)
            } else {
                (
                    cols.start.max(GHOST + 1),
                    cols.end.min(GHOST + l.nx).max(cols.start),
                )
            };
            if ib > ia {
                let row = l.idx(0, j);
                let (na, len) = (row + ia, ib - ia);
                // SAFETY: rows belong to one chunk each, so no other thread touches row j;
                // `node` reaches its other columns only after these slices are gone.
                let (o_x, o_y, o_dke, o_kex) = unsafe {
                    (
                        ox.slice(na, len),
                        oy.slice(na, len),
                        dke.slice(na, len),
                        kex.slice(kx + na, len),
                    )
                };
                interior_nodes(
                    [
                        [&ux_s[na - s..], &ux_s[na..], &ux_s[na + s..]],
                        [&uy_s[na - s..], &uy_s[na..], &uy_s[na + s..]],
                    ],
                    (&m.0[ia..], &m.1[ia..]),
                    lo.from(ia - lo_shift),
                    hi.from(ia),
                    rule,
                    o_x,
                    o_y,
                    o_dke,
                    o_kex,
                );
            }
            for i in cols.filter(|i| *i < ia || *i >= ib) {
                node(i, j, (m.0[i], m.1[i]), &lo.at(i - lo_shift), &hi.at(i));
            }
        };
    let w = l.w;
    if dir == 0 {
        par_row_chunks(GHOST, GHOST + l.ny + 1, |rows| {
            // By node column: node fluxes of the dual faces (face k between nodes k and
            // k+1), node masses after and before the sweep, the faces.
            let mut faces = FaceRow::new(w);
            let (mut m_post, mut m_pre) = (vec![R::ZERO; w], vec![R::ZERO; w]);
            let mut runs = Vec::new();
            for j in rows {
                if !tiles.row_live(j) {
                    continue;
                }
                let (row, below) = (l.idx(0, j), l.idx(0, j - 1));
                let (mf_lo, mf_hi) = (&mflux[below..below + w], &mflux[row..row + w]);
                let (mp_lo, mp_hi) = (&mpost[below..below + w], &mpost[row..row + w]);
                let (ur, vr) = (&ux_s[row..row + w], &uy_s[row..row + w]);
                tiles.live_runs(j..=j, &mut runs);
                for r in &runs {
                    let (a, b) = (r.start, r.end);
                    // Node fluxes of faces a−2 … b (the kernel's node_flux: ¼ Σ of the 4
                    // cell-face mass fluxes around the dual face), masses of nodes a−1 … b,
                    // faces a−1 … b−1.
                    quarter_sums(
                        &mut faces.nf[a - 2..=b],
                        &mf_lo[a - 2..],
                        &mf_hi[a - 2..],
                        &mf_lo[a - 1..],
                        &mf_hi[a - 1..],
                    );
                    quarter_sums(
                        &mut m_post[a - 1..=b],
                        &mp_lo[a - 2..],
                        &mp_lo[a - 1..],
                        &mp_hi[a - 2..],
                        &mp_hi[a - 1..],
                    );
                    pre_masses(
                        &mut m_pre[a - 1..=b],
                        &m_post[a - 1..],
                        &faces.nf[a - 2..],
                        &faces.nf[a - 1..],
                    );
                    faces.compute(
                        a - 1..b,
                        (&m_pre[a - 1..], &m_pre[a..]),
                        [&ur[a - 2..], &ur[a - 1..], &ur[a..], &ur[a + 1..]],
                        [&vr[a - 2..], &vr[a - 1..], &vr[a..], &vr[a + 1..]],
                    );
                    nodes(j, a..b, (&m_pre, &m_post), &faces, &faces);
                }
            }
        });
    } else {
        par_row_chunks(GHOST, GHOST + l.ny + 1, |rows| {
            let j0 = rows.start;
            let mut runs = Vec::new();
            // Node fluxes of the dual faces between node rows r and r+1, by column (the
            // kernel's node_flux).
            let node_fluxes = |r: usize, out: &mut Vec<R>, runs: &mut Vec<Range<usize>>| {
                let (lo, hi) = (l.idx(0, r), l.idx(0, r + 1));
                let (a, b) = (&mflux[lo..lo + w], &mflux[hi..hi + w]);
                // Needed by the masses of rows r and r+1.
                tiles.live_runs(r.saturating_sub(1)..=r + 2, runs);
                for c in runs.iter() {
                    let (i0, i1) = (c.start, c.end);
                    quarter_sums(
                        &mut out[i0..i1],
                        &a[i0 - 1..],
                        &a[i0..],
                        &b[i0 - 1..],
                        &b[i0..],
                    );
                }
            };
            // Masses (after, before) of node row r from the node fluxes below and above it.
            let masses = |r: usize,
                          f: (&[R], &[R]),
                          m: (&mut Vec<R>, &mut Vec<R>),
                          runs: &mut Vec<Range<usize>>| {
                let (lo, hi) = (l.idx(0, r - 1), l.idx(0, r));
                let (a, b) = (&mpost[lo..lo + w], &mpost[hi..hi + w]);
                tiles.live_runs(r - 1..=r + 1, runs);
                for c in runs.iter() {
                    let (i0, i1) = (c.start, c.end);
                    quarter_sums(
                        &mut m.0[i0..i1],
                        &a[i0 - 1..],
                        &a[i0..],
                        &b[i0 - 1..],
                        &b[i0..],
                    );
                    pre_masses(&mut m.1[i0..i1], &m.0[i0..], &f.0[i0..], &f.1[i0..]);
                }
            };
            // Faces between node rows r and r+1, whose node fluxes `f.nf` holds.
            let faces =
                |r: usize, f: &mut FaceRow<R>, pre: (&[R], &[R]), runs: &mut Vec<Range<usize>>| {
                    tiles.live_runs(r..=r + 1, runs);
                    for c in runs.iter() {
                        let i0 = c.start;
                        // The velocity rows r−1 … r+2 from column i0.
                        let at = [0, 1, 2, 3].map(|d| l.idx(i0, r + d - 1));
                        f.compute(
                            c.clone(),
                            (&pre.0[i0..], &pre.1[i0..]),
                            at.map(|k| &ux_s[k..]),
                            at.map(|k| &uy_s[k..]),
                        );
                    }
                };
            let new_row = || (vec![R::ZERO; w], vec![R::ZERO; w]);
            let (mut below, mut here, mut above) = (new_row(), new_row(), new_row());
            let mut f_prev = vec![R::ZERO; w];
            let (mut lo, mut hi) = (FaceRow::new(w), FaceRow::new(w));
            node_fluxes(j0 - 2, &mut f_prev, &mut runs);
            node_fluxes(j0 - 1, &mut lo.nf, &mut runs);
            masses(
                j0 - 1,
                (&f_prev, &lo.nf),
                (&mut below.0, &mut below.1),
                &mut runs,
            );
            node_fluxes(j0, &mut hi.nf, &mut runs);
            masses(j0, (&lo.nf, &hi.nf), (&mut here.0, &mut here.1), &mut runs);
            faces(j0 - 1, &mut lo, (&below.1, &here.1), &mut runs);
            for j in rows {
                // hi.nf holds the node fluxes between rows j and j+1; f_prev takes those
                // between j+1 and j+2.
                node_fluxes(j + 1, &mut f_prev, &mut runs);
                masses(
                    j + 1,
                    (&hi.nf, &f_prev),
                    (&mut above.0, &mut above.1),
                    &mut runs,
                );
                faces(j, &mut hi, (&here.1, &above.1), &mut runs);
                tiles.live_runs(j..=j, &mut runs);
                for c in runs.clone() {
                    nodes(j, c, (&here.1, &here.0), &lo, &hi);
                }
                std::mem::swap(&mut lo, &mut hi);
                std::mem::swap(&mut hi.nf, &mut f_prev);
                std::mem::swap(&mut here, &mut below);
                std::mem::swap(&mut here, &mut above);
            }
        });
    }
}
