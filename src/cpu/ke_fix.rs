//! `ke_fix` pass (shaders/ke_fix.wgsl): DeBar's correction (method notes §1.6). The kinetic
//! energy that the momentum remap removed at each node goes back into the internal energy
//! of the node's cells, by mass: cell c receives Σ_corners δKE_n (M_c/4)/m_n, so the
//! shares of a node sum to its defect and a void cell receives nothing. m_n is the node
//! mass after the last sweep, formed from its cells' post-sweep masses as advect_mom does.

use super::par_row_chunks;
use super::tiles::Tiles;
use super::view::KeFix;
use super::wide::row_fn;
use crate::layout::{Layout, Params, GHOST};
use crate::model::node_mass::quarter_sum;
use crate::real::Real;

pub fn ke_fix<R: Real>(l: &Layout, tiles: &Tiles, prm: &Params, v: KeFix<R>) {
    let e_o = v.e.writer();
    let ff = &v;
    let m_min = R::of(prm.node_mass_min as f64);
    let (mpost, dke, vf): (&[R], &[R], &[R]) = (ff.mpost, ff.dke, ff.vf);
    par_row_chunks(GHOST, GHOST + l.ny, |rows| {
        let mut runs = Vec::new();
        // Node masses of node rows j and j + 1 by column, and the cells' energies.
        let (mut m_lo, mut m_hi) = (vec![R::ZERO; l.w], vec![R::ZERO; l.w]);
        let mut de = vec![R::ZERO; l.w];
        for j in rows {
            if !tiles.row_live(j) {
                continue;
            }
            tiles.live_runs(j..=j, &mut runs);
            for r in &runs {
                let (a, b) = (r.start, r.end.min(GHOST + l.nx));
                for (m, jn) in [(&mut m_lo, j), (&mut m_hi, j + 1)] {
                    // Node (i, jn)'s cells are columns i − 1, i of cell rows jn − 1, jn.
                    let (below, above) =
                        (&mpost[l.idx(a - 1, jn - 1)..], &mpost[l.idx(a - 1, jn)..]);
                    node_masses(below, above, &mut m[a..=b]);
                }
                let c = l.idx(a, j);
                let n = b - a;
                let (d_lo, d_hi) = (&dke[c..], &dke[c + l.w..]);
                let de = &mut de[..n];
                cell_defects((&m_lo[a..], &m_hi[a..]), (d_lo, d_hi), m_min, de);
                for m in 0..l.nmat {
                    let k = m * l.n + c;
                    // SAFETY: each row belongs to one chunk; e of these cells is reached
                    // only through this slice meanwhile (ke_fix updates it in place).
                    let e = unsafe { e_o.slice(k, n) };
                    heat(&vf[k..k + n], &mpost[c..c + n], de, e);
                }
            }
        }
    });
}

row_fn! {
/// `node_mass_post` of consecutive nodes of one node row: `below` and `above` the cell
/// rows under and over it from the first node's low-x cell.
fn node_masses[R: Real][R](below: &[R], above: &[R], out: &mut [R]) {
    let n = out.len();
    let (b, a) = (&below[..n + 1], &above[..n + 1]);
    for k in 0..n {
        out[k] = quarter_sum(b[k], b[k + 1], a[k], a[k + 1]);
    }
}
}

row_fn! {
/// The energy each cell of a run receives: Σ over its 4 corner nodes of ¼ δKE_n / m_n, for
/// nodes with mass (`m`: node masses of the rows below and above the cells, from the run's
/// first column; `d`: the KE defects there). A skipped node adds +0, which leaves the sum
/// as it is (the sum is never −0), so the select gives the per-node loop's value. Not
/// inlined, so the output is known to overlap nothing.
fn cell_defects[R: Real][R](m: (&[R], &[R]), d: (&[R], &[R]), m_min: R, de: &mut [R]) {
    let n = de.len();
    let quarter = R::of(0.25);
    let (m_lo, m_hi, d_lo, d_hi) = (&m.0[..n + 1], &m.1[..n + 1], &d.0[..n + 1], &d.1[..n + 1]);
    for k in 0..n {
        let mut s = R::ZERO;
        // Corners in the per-node order: (i, j), (i+1, j), (i, j+1), (i+1, j+1).
        for (mn, dn) in [
            (m_lo[k], d_lo[k]),
            (m_lo[k + 1], d_lo[k + 1]),
            (m_hi[k], d_hi[k]),
            (m_hi[k + 1], d_hi[k + 1]),
        ] {
            let x = quarter * dn / mn;
            s += if mn > m_min { x } else { R::ZERO };
        }
        de[k] = s;
    }
}
}

row_fn! {
/// e += δe in the cells of a run where the material is present and the cell holds mass.
fn heat[R: Real][R](vf: &[R], mpost: &[R], de: &[R], e: &mut [R]) {
    let n = e.len();
    let (vf, mpost, de) = (&vf[..n], &mpost[..n], &de[..n]);
    for k in 0..n {
        let heated = e[k] + de[k];
        // (`<=`, as the per-cell test: a NaN mass is heated.)
        let skip = mpost[k] <= R::ZERO;
        e[k] = if vf[k] > R::ZERO && !skip {
            heated
        } else {
            e[k]
        };
    }
}
}
