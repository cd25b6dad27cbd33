//! What both backends share: the per-cell and per-node arithmetic that a CPU pass
//! (`src/cpu/<pass>.rs`) and its WGSL kernel (`shaders/<pass>.wgsl`) both call, and the
//! constants of the closures. Each file here has a WGSL twin of the same name in
//! `shaders/model/`, doing the same arithmetic in the same order; the material laws (EOS,
//! strength, damage) are the same kind of shared model and live in `materials` (twins in
//! `shaders/materials/`). Nothing here knows a backend: `cpu/` and `gpu/` import from here,
//! never the other way round.

pub mod advection;
pub mod boundary;
pub mod closure;
pub mod interface;
pub mod interface3d;
pub mod kinematics;
pub mod node_mass;

/// [mass, internal energy, kinetic energy, x-momentum, y-momentum] per cell.
pub const N_SUMS: usize = 5;

/// Read access to one field array: the CPU backend's unchecked `Buf` or a plain slice.
pub trait Field<R>: std::ops::Index<usize, Output = R> {}
impl<R, T: std::ops::Index<usize, Output = R> + ?Sized> Field<R> for T {}
