//! `copy_state` pass (shaders/copy_state.wgsl): a 1D step has one sweep, which ends in state
//! copy 1; copy 1 becomes copy 0. The CPU swaps the arrays (same result, no copy); the GPU
//! copies in a kernel gated on the control block like every pass.

use super::Fields;
use crate::real::Real;

pub fn copy_state<R: Real>(f: &mut Fields<R>) {
    f.vf.swap(0, 1);
    f.rho.swap(0, 1);
    f.e.swap(0, 1);
    f.sv.swap(0, 1);
}
