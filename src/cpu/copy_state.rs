//! `copy_state` pass (shaders/copy_state.wgsl): a 1D step has one sweep, which ends in state
//! copy 1; copy 1 is copied into copy 0, on both backends (the GPU's kernel is gated on the
//! control block like every pass). Only 1D steps have it, so the copy costs little.

use super::view::CopyState;
use crate::layout::Layout;
use crate::real::Real;

pub fn copy_state<R: Real>(l: &Layout, mut v: CopyState<R>) {
    // Constant fractions (passes::Row::constant) are not copied.
    if !l.pure1 {
        v.vf_out.copy_from(v.vf_in);
    }
    v.rho_out.copy_from(v.rho_in);
    v.e_out.copy_from(v.e_in);
    v.sv_out.copy_from(v.sv_in);
}
