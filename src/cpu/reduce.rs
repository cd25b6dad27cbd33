//! `reduce` pass (shaders/reduce.wgsl): conserved sums over the interior for diagnostics:
//! mass Σ M_c, internal energy Σ M_m e_m, kinetic energy Σ_c (M_c/8) Σ_corners |u_n|²
//! (each cell carries a quarter of the mass of each of its 4 nodes; this counts boundary
//! nodes with their interior share, which is what the scheme conserves), and z/x momentum.

use super::{Buf, Fields};
use crate::layout::{Layout, GHOST};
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
    // Row sums in parallel, then added in row order: rayon's `reduce` adds in a tree whose
    // shape follows the work stealing, which moves the last bit of the sums from run to run
    // (a restart must reproduce them bitwise).
    let rows: Vec<[f64; N_SUMS]> = (GHOST..GHOST + l.ny)
        .into_par_iter()
        .map(|j| {
            let mut s = [0f64; N_SUMS];
            for i in GHOST..GHOST + l.nx {
                let v = cell_sums(l, state, i, j);
                for k in 0..N_SUMS {
                    s[k] += v[k].f64();
                }
            }
            s
        })
        .collect();
    let mut total = [0f64; N_SUMS];
    for s in rows {
        for k in 0..N_SUMS {
            total[k] += s[k];
        }
    }
    total
}
