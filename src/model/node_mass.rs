//! Node masses from cell masses (twin: `shaders/model/node_mass.wgsl`), shared by
//! advect_mom, which forms a node's mass before and after a sweep, and ke_fix, which needs
//! the mass after the last sweep.

use super::Field;
use crate::layout::Layout;
use crate::real::Real;

/// ¼ (a + b + c + d), summed in that order: a node's share of four cell values.
#[inline(always)]
pub fn quarter_sum<R: Real>(a: R, b: R, c: R, d: R) -> R {
    R::of(0.25) * (a + b + c + d)
}

/// Mass of node n after the sweep: ¼ Σ of the post-sweep masses of its 4 cells.
#[inline(always)]
pub fn node_mass_post<R: Real, F: Field<R> + ?Sized>(l: &Layout, mpost: &F, n: usize) -> R {
    quarter_sum(mpost[n - l.w - 1], mpost[n - l.w], mpost[n - 1], mpost[n])
}
