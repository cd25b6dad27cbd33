//! `accelerate` pass (shaders/accelerate.wgsl): compatible corner forces from σ = −(p+q) I
//! at the half step (method notes §1.4, axisymmetric 3.3 with its hoop term) and the nodal
//! velocity update uⁿ⁺¹ = uⁿ + dt ΣF/m_n, then the velocity boundary conditions.
//! Nodal mass m_n = ¼ Σ M_c over the 4 cells around the node (ghosts by the boundary rule).

use super::par_row_chunks;
use super::tiles::Tiles;
use super::view::Accelerate;
use super::wide::row_fn;
use crate::layout::{Layout, Params, GHOST};
use crate::model::boundary::apply_node_bc;
use crate::real::Real;

/// Cell load for the corner forces and the nodal mass: [p + q, |mass|, s_xx, s_yy, s_xy]
/// with the cell's half-step deviatoric stress Σ f_m s_m^{n+1/2} (stress_predict).
#[inline(always)]
pub fn cell_load<R: Real>(l: &Layout, f: &Accelerate<R>, i: usize, j: usize) -> [R; 5] {
    let c = l.idx(i, j);
    let mut rho_c = R::ZERO;
    let (mut sxx, mut syy, mut sxy) = (R::ZERO, R::ZERO, R::ZERO);
    for m in 0..l.nmat {
        let k = m * l.n + c;
        rho_c += f.vf[k] * f.rho[k];
    }
    if l.strength {
        sxx = f.sh[c];
        syy = f.sh[l.n + c];
        sxy = f.sh[2 * l.n + c];
    }
    [
        f.p_half[c] + f.q[c],
        rho_c * R::of(l.mass_volume(i) as f64),
        sxx,
        syy,
        sxy,
    ]
}

/// Corner force of a cell on the node at its corner (a, b) = (±1, ±1) (method notes §1.4,
/// 3.3): F_x = −V[σ_xx a/(2Δx) + σ_xy b/(2Δy)] − V/(4 r_c) σ_θθ,
/// F_y = −|V|[σ_yy b/(2Δy) + σ_xy a/(2Δx)], σ = −(p+q) I + s. The radial force takes the
/// signed volume (odd under the axis mirror), the axial one the mirror cell's |V| (even).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn corner_force<R: Real>(
    load: &[R; 5],
    v: R,
    a_v: R,
    a: R,
    b: R,
    inv2dx: R,
    inv2dy: R,
    hoop: R,
) -> (R, R) {
    let sxx = load[2] - load[0];
    let syy = load[3] - load[0];
    let sxy = load[4];
    let stt = -(load[2] + load[3]) - load[0];
    let fx = -v * (sxx * a * inv2dx + sxy * b * inv2dy) - hoop * stt;
    let fy = -a_v * (syy * b * inv2dy + sxy * a * inv2dx);
    (fx, fy)
}

/// Work of the outside on boundary node n in this Lagrangian step (method notes §1.5):
/// the change of the kinetic energy the domain counts at the node (its interior mass
/// share m_int) less the work of the interior cells' corner forces F_int, whose PdV twin
/// is taken from their internal energy: W = ½(uⁿ + uⁿ⁺¹)·[m_int (uⁿ⁺¹ − uⁿ) − dt F_int].
/// With no ghosts it is zero to round-off; it holds the ghost cells' forces and what a
/// prescribed boundary velocity does.
#[inline(always)]
pub fn boundary_work<R: Real>(m_int: R, f_int: (R, R), u0: (R, R), u1: (R, R), dt: R) -> R {
    let half = R::of(0.5);
    half * (u0.0 + u1.0) * (m_int * (u1.0 - u0.0) - dt * f_int.0)
        + half * (u0.1 + u1.1) * (m_int * (u1.1 - u0.1) - dt * f_int.1)
}

row_fn! {
/// Pure-pressure forces and the velocity update of the nodes [a, b) of a row off the
/// domain boundary (the `accelerate` loop's arithmetic without its boundary condition and
/// booking), in a loop the compiler vectorises. `pq`, `ms`: p + q and |mass| of the cell
/// rows below and above, by column; `vol`, `mvol`: the signed and mass volumes by column;
/// `k`: (dt, inv2dx, inv2dy, hoop, m_min, 1D). Not inlined, so the outputs are known to
/// overlap nothing.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn pressure_nodes[R: Real][R](
    cols: std::ops::Range<usize>,
    pq: (&[R], &[R]),
    ms: (&[R], &[R]),
    vol: &[R],
    mvol: &[R],
    u: (&[R], &[R]),
    k: (R, R, R, R, R, bool),
    ux1: &mut [R],
    uy1: &mut [R],
) {
    let (dt, inv2dx, inv2dy, hoop, m_min, one_d) = k;
    let (a, n) = (cols.start, cols.len());
    // Column i − 1 (the cells below-left and above-left of node i) and column i.
    fn span<R>(x: &[R], a: usize, n: usize) -> &[R] {
        &x[a..a + n]
    }
    let lo = |x| span(x, a - 1, n);
    let hi = |x| span(x, a, n);
    let (p00, p10, p01, p11) = (lo(pq.0), hi(pq.0), lo(pq.1), hi(pq.1));
    let (m00, m10, m01, m11) = (lo(ms.0), hi(ms.0), lo(ms.1), hi(ms.1));
    let (v_lo, v_hi, a_lo, a_hi) = (lo(vol), hi(vol), lo(mvol), hi(mvol));
    let (u0x, u0y) = (&u.0[..n], &u.1[..n]);
    let (ux1, uy1) = (&mut ux1[..n], &mut uy1[..n]);
    for k in 0..n {
        let (fx, fy) = pressure_force(
            (p00[k], p10[k], p01[k], p11[k]),
            (v_lo[k], v_hi[k], a_lo[k], a_hi[k]),
            inv2dx,
            inv2dy,
            hoop,
        );
        let mass = R::of(0.25) * (m00[k] + m10[k] + m01[k] + m11[k]);
        let (vx, vy) = (u0x[k] + dt * fx / mass, u0y[k] + dt * fy / mass);
        let live = mass > m_min;
        ux1[k] = if live { vx } else { R::ZERO };
        uy1[k] = if live { vy } else { R::ZERO };
    }
    // A 1D grid's boundary condition, u_y = 0 (after the loop: a loop-invariant condition
    // in it keeps the loop from vectorising).
    if one_d {
        uy1.fill(R::ZERO);
    }
}
}

/// The corner forces of σ = −(p+q) I on a node from its 4 cells' p + q (p00, p10, p01,
/// p11: below-left, below-right, above-left, above-right) and volumes (v_lo, v_hi: signed,
/// a_lo, a_hi: mass volumes of the left and right columns): `corner_force` with the zero
/// stress terms left out, the hydro-only scenes' path.
#[inline(always)]
fn pressure_force<R: Real>(
    p: (R, R, R, R),
    v: (R, R, R, R),
    inv2dx: R,
    inv2dy: R,
    hoop: R,
) -> (R, R) {
    let (p00, p10, p01, p11) = p;
    let (v_lo, v_hi, a_lo, a_hi) = v;
    (
        (p00 + p01) * (v_lo * inv2dx + hoop) + (p10 + p11) * (hoop - v_hi * inv2dx),
        (p00 * a_lo + p10 * a_hi - p01 * a_lo - p11 * a_hi) * inv2dy,
    )
}

pub fn accelerate<R: Real>(
    l: &Layout,
    tiles: &Tiles,
    prm: &Params,
    dt: R,
    t: f32,
    fv: Accelerate<R>,
) {
    let ff = &fv;
    let (ux1, uy1) = (ff.ux1.writer(), ff.uy1.writer());
    let bn = ff.bnode.writer();
    let half = R::of(0.5);
    let inv2dx = half / R::of(l.dx as f64);
    let inv2dy = half / R::of(l.dy as f64);
    // V_c/(4 r_c) = (π/2) Δr Δz: the hoop part of the radial corner force (method notes §3.3).
    let hoop = if l.axisymmetric {
        R::of((0.25 * crate::layout::TWO_PI * l.dx * l.dy) as f64)
    } else {
        R::ZERO
    };
    let m_min = R::of(prm.node_mass_min as f64);
    // By column: signed and mass volumes.
    let vol: Vec<R> = (0..l.w).map(|i| R::of(l.volume(i) as f64)).collect();
    let mvol: Vec<R> = (0..l.w).map(|i| R::of(l.mass_volume(i) as f64)).collect();
    let node = |i: usize, j: usize| {
        let n = l.idx(i, j);
        // The 4 cells, with the node's offsets a (x) and b (y) as seen from each cell.
        let l00 = cell_load(l, ff, i - 1, j - 1); // a = +1, b = +1
        let l10 = cell_load(l, ff, i, j - 1); // a = −1, b = +1
        let l01 = cell_load(l, ff, i - 1, j); // a = +1, b = −1
        let l11 = cell_load(l, ff, i, j); // a = −1, b = −1
        let v_lo = R::of(l.volume(i - 1) as f64);
        let v_hi = R::of(l.volume(i) as f64);
        let (a_lo, a_hi) = (
            R::of(l.mass_volume(i - 1) as f64),
            R::of(l.mass_volume(i) as f64),
        );
        let (one, mone) = (R::ONE, -R::ONE);
        let mass = R::of(0.25) * (l00[1] + l10[1] + l01[1] + l11[1]);
        // The forces move only a node with mass (a void node stays at rest).
        let (fx, fy) = if mass <= m_min {
            (R::ZERO, R::ZERO)
        } else if l.strength {
            let f00 = corner_force(&l00, v_lo, a_lo, one, one, inv2dx, inv2dy, hoop);
            let f10 = corner_force(&l10, v_hi, a_hi, mone, one, inv2dx, inv2dy, hoop);
            let f01 = corner_force(&l01, v_lo, a_lo, one, mone, inv2dx, inv2dy, hoop);
            let f11 = corner_force(&l11, v_hi, a_hi, mone, mone, inv2dx, inv2dy, hoop);
            (f00.0 + f10.0 + f01.0 + f11.0, f00.1 + f10.1 + f01.1 + f11.1)
        } else {
            pressure_force(
                (l00[0], l10[0], l01[0], l11[0]),
                (v_lo, v_hi, a_lo, a_hi),
                inv2dx,
                inv2dy,
                hoop,
            )
        };
        let (mut ux, mut uy) = (R::ZERO, R::ZERO);
        if mass > m_min {
            ux = ff.ux[n] + dt * fx / mass;
            uy = ff.uy[n] + dt * fy / mass;
        }
        apply_node_bc(l, prm, t, i, j, &mut ux, &mut uy);
        ux1.set(n, ux);
        uy1.set(n, uy);
        if let Some(slot) = l.boundary_node_slot(i, j) {
            // The corner forces and mass shares of the interior cells only.
            let (mut fi, mut m_int) = ((R::ZERO, R::ZERO), R::ZERO);
            let corners = [
                (i - 1, j - 1, &l00, v_lo, a_lo, one, one),
                (i, j - 1, &l10, v_hi, a_hi, mone, one),
                (i - 1, j, &l01, v_lo, a_lo, one, mone),
                (i, j, &l11, v_hi, a_hi, mone, mone),
            ];
            for (ci, cj, ld, v, av, a, b) in corners {
                if l.interior_cell(ci, cj) {
                    let fc = corner_force(ld, v, av, a, b, inv2dx, inv2dy, hoop);
                    fi = (fi.0 + fc.0, fi.1 + fc.1);
                    m_int += R::of(0.25) * ld[1];
                }
            }
            let u0 = (ff.ux[n], ff.uy[n]);
            let w = boundary_work(m_int, fi, u0, (ux, uy), dt);
            bn.set(slot, bn.get(slot) + w);
        }
    };
    let (ux, uy): (&[R], &[R]) = (ff.ux, ff.uy);
    let (vf, rho, p_half, q): (&[R], &[R], &[R], &[R]) = (ff.vf, ff.rho, ff.p_half, ff.q);
    let k = (dt, inv2dx, inv2dy, hoop, m_min, l.dim == 1);
    let row_loops_on = super::row_loops();
    par_row_chunks(GHOST, GHOST + l.ny + 1, |rows| {
        // p + q and |mass| of the cell rows j − 1 and j over the columns a run's nodes need
        // (buffers of the chunk).
        let (mut pq, mut ms) = (
            [vec![R::ZERO; l.w], vec![R::ZERO; l.w]],
            [vec![R::ZERO; l.w], vec![R::ZERO; l.w]],
        );
        let mut runs = Vec::new();
        for j in rows {
            if !tiles.row_live(j) {
                continue;
            }
            tiles.live_runs(j..=j, &mut runs);
            let edge_row = l.dim > 1 && (j == GHOST || j == GHOST + l.ny);
            for r in runs.iter().cloned() {
                let (ia, ib) = if l.strength || edge_row || !row_loops_on {
                    (r.start, r.start)
                } else {
                    (r.start.max(GHOST + 1), r.end.min(GHOST + l.nx).max(r.start))
                };
                if ib > ia {
                    // (`cell_load` a row at a time: p + q, and Σ f_m ρ_m times the mass volume.)
                    for (d, (pq_r, ms_r)) in pq.iter_mut().zip(ms.iter_mut()).enumerate() {
                        let (i0, n) = (ia - 1, ib - ia + 1);
                        let c = l.idx(i0, j - 1 + d);
                        let (pq_r, ms_r) = (&mut pq_r[i0..i0 + n], &mut ms_r[i0..i0 + n]);
                        let (ph, q) = (&p_half[c..c + n], &q[c..c + n]);
                        for k in 0..n {
                            pq_r[k] = ph[k] + q[k];
                            ms_r[k] = R::ZERO;
                        }
                        for m in 0..l.nmat {
                            let at = m * l.n + c;
                            let (vf, rho) = (&vf[at..at + n], &rho[at..at + n]);
                            for k in 0..n {
                                ms_r[k] += vf[k] * rho[k];
                            }
                        }
                        for (x, v) in ms_r.iter_mut().zip(&mvol[i0..i0 + n]) {
                            *x = *x * *v;
                        }
                    }
                    let n = l.idx(ia, j);
                    // SAFETY: row j belongs to this chunk; `node` reaches its other columns
                    // only after these slices are gone.
                    let (o_x, o_y) = unsafe { (ux1.slice(n, ib - ia), uy1.slice(n, ib - ia)) };
                    pressure_nodes(
                        ia..ib,
                        (&pq[0], &pq[1]),
                        (&ms[0], &ms[1]),
                        &vol,
                        &mvol,
                        (&ux[n..], &uy[n..]),
                        k,
                        o_x,
                        o_y,
                    );
                }
                for i in r.filter(|i| *i < ia || *i >= ib) {
                    node(i, j);
                }
            }
        }
    });
}
