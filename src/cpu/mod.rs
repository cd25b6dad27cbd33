//! The CPU path: each pass is a Rust function named like its WGSL kernel
//! (`cpu::eos::eos` ↔ `shaders/eos.wgsl`), doing the same arithmetic in the same order.
//! Multi-threaded over grid rows with rayon; generic over f32/f64.

pub mod accelerate;
pub mod advect_cell;
pub mod advect_mom;
pub mod copy_state;
pub mod damage;
pub mod dt;
pub mod eos;
pub mod flux_calc;
pub mod halo;
pub mod ke_fix;
pub mod pdv;
pub mod plasticity;
pub mod reduce;
pub mod sliver;
pub mod tiles;
pub mod view;
pub mod viscosity;
pub mod wide;

use std::ops::{Deref, DerefMut};

use rayon::prelude::*;

use crate::layout::Layout;
use crate::real::Real;

/// A field array whose start is offset by a field-specific multiple of 64 bytes: equal-size
/// page-aligned arrays alias in L1 and ran 2.6–6× slower in multi-array stencils (measured
/// when the CPU path was written).
pub struct Buf<R> {
    /// Owns the storage that `ptr` points into.
    _data: Vec<R>,
    len: usize,
    /// data[off..] — cached so that taking the slice costs nothing in hot loops.
    ptr: *mut R,
}

// SAFETY: `ptr` points into `data`, which the Buf owns and never reallocates.
unsafe impl<R: Send> Send for Buf<R> {}
unsafe impl<R: Sync> Sync for Buf<R> {}

impl<R: Real> Buf<R> {
    pub fn new(len: usize, slot: usize) -> Self {
        let per_line = 64 / std::mem::size_of::<R>();
        let off = (slot % 16) * per_line;
        let mut data = vec![R::ZERO; len + off];
        // SAFETY: off ≤ data.len().
        let ptr = unsafe { data.as_mut_ptr().add(off) };
        Buf {
            _data: data,
            len,
            ptr,
        }
    }
    pub fn from_f32(v: &[f32], slot: usize) -> Self {
        let mut b = Self::new(v.len(), slot);
        for (d, s) in b.iter_mut().zip(v) {
            *d = R::of(*s as f64);
        }
        b
    }
}

/// Element access without the slice bounds check in release builds (checked in debug
/// builds): every index a pass forms comes from the layout of `layout.rs`, and the debug test
/// run exercises all of them. This is what the hot loops use (`f.rho[0][k]`).
impl<R> Buf<R> {
    /// Raw shared writer for disjoint parallel writes (each index is read, if at all, and
    /// then written by the one thread that owns it). Only the views' written arrays hand one
    /// out (`view::WriteOnly`, `view::ReadWrite`), so a pass cannot write an array its row
    /// names as read-only.
    fn out(&self) -> Out<R> {
        Out(self.ptr, self.len)
    }
}

impl<R> std::ops::Index<usize> for Buf<R> {
    type Output = R;
    #[inline(always)]
    fn index(&self, i: usize) -> &R {
        debug_assert!(i < self.len);
        // SAFETY: i < len (debug-checked; release relies on the layout's index maths).
        unsafe { &*self.ptr.add(i) }
    }
}

impl<R> Deref for Buf<R> {
    type Target = [R];
    #[inline(always)]
    fn deref(&self) -> &[R] {
        // SAFETY: ptr..ptr+len lies inside `data` (see `new`).
        unsafe { std::slice::from_raw_parts(self.ptr, self.len) }
    }
}
impl<R> DerefMut for Buf<R> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [R] {
        // SAFETY: as above, and &mut self is exclusive.
        unsafe { std::slice::from_raw_parts_mut(self.ptr, self.len) }
    }
}

/// A write handle that many threads share. Every pass writes each index from exactly one
/// thread (the cell or node it owns), which is what makes the `set` below sound.
#[derive(Clone, Copy)]
pub struct Out<R>(*mut R, usize);
unsafe impl<R> Send for Out<R> {}
unsafe impl<R> Sync for Out<R> {}
impl<R: Copy> Out<R> {
    #[inline(always)]
    pub fn set(&self, i: usize, v: R) {
        debug_assert!(i < self.1);
        // SAFETY: callers index within the field (checked in debug builds); distinct threads write distinct indices (see above).
        unsafe { *self.0.add(i) = v }
    }
    /// Entries [start, start + len) as a slice, for loops the compiler can vectorise.
    ///
    /// # Safety
    /// No other thread may touch those entries while the slice lives, and this thread
    /// may not reach them through `set`/`get` meanwhile (the rule `set` follows, per range).
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, start: usize, len: usize) -> &mut [R] {
        assert!(start + len <= self.1);
        // SAFETY: in bounds (asserted); exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(start), len) }
    }
    #[inline(always)]
    pub fn get(&self, i: usize) -> R {
        debug_assert!(i < self.1);
        // SAFETY: in bounds; only the owning thread reads back what it wrote.
        unsafe { *self.0.add(i) }
    }
}

/// Whether the passes take their row loops (on unless a test switches them off). The row
/// loops and the per-cell code they stand for do the same arithmetic, so switching them
/// off changes no bit; `tests/row_loops.rs` checks that on decks of every kind, and
/// nothing else switches it.
static ROW_LOOPS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Switch the row loops of the passes on or off (`ROW_LOOPS`).
pub fn set_row_loops(on: bool) {
    ROW_LOOPS.store(on, std::sync::atomic::Ordering::Relaxed);
}

#[inline]
pub(crate) fn row_loops() -> bool {
    ROW_LOOPS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Whether no material of cell c holds a fraction above `vf_min` (void, or its round-off):
/// the passes that act only on such materials store their zeros there without the
/// kinematics.
#[inline(always)]
pub(crate) fn no_material_above<R: Real>(l: &Layout, vf: &[R], c: usize, vf_min: R) -> bool {
    (0..l.nmat).all(|m| vf[m * l.n + c] <= vf_min)
}

/// Run `f(j)` for rows j in [j0, j1) on the rayon pool.
#[inline]
pub fn par_rows(j0: usize, j1: usize, f: impl Fn(usize) + Sync + Send) {
    // A few chunks per thread: enough to balance, few enough that task overhead stays small.
    let min_len = ((j1 - j0) / (4 * rayon::current_num_threads())).max(1);
    (j0..j1).into_par_iter().with_min_len(min_len).for_each(f);
}

/// Run `f(rows)` over [j0, j1) split into contiguous chunks of rows on the rayon pool, so
/// a pass can keep the faces it shares between neighbouring rows in a local buffer.
#[inline]
pub fn par_row_chunks(j0: usize, j1: usize, f: impl Fn(std::ops::Range<usize>) + Sync + Send) {
    let n = j1.saturating_sub(j0);
    let chunk = (n / (4 * rayon::current_num_threads())).max(1);
    (0..n.div_ceil(chunk)).into_par_iter().for_each(|k| {
        let a = j0 + k * chunk;
        f(a..(a + chunk).min(j1));
    });
}

/// The field arrays of `Fields` by name, shared or mutable (`named_arrays!(self, mut)`):
/// one list for `arrays` and `arrays_mut`, in memory::array_lengths' order.
macro_rules! named_arrays {
    ($f:ident $(, $m:ident)?) => {{
        let [vf0, vf1] = &$($m)? $f.vf;
        let [rho0, rho1] = &$($m)? $f.rho;
        let [e0, e1] = &$($m)? $f.e;
        let [ux0, ux1, ux2] = &$($m)? $f.ux;
        let [uy0, uy1, uy2] = &$($m)? $f.uy;
        let [sv0, sv1] = &$($m)? $f.sv;
        vec![
            ("vf0", vf0), ("vf1", vf1), ("rho0", rho0), ("rho1", rho1), ("e0", e0), ("e1", e1),
            ("ux0", ux0), ("ux1", ux1), ("ux2", ux2), ("uy0", uy0), ("uy1", uy1), ("uy2", uy2),
            ("sv0", sv0), ("sv1", sv1), ("pm", &$($m)? $f.pm), ("ph", &$($m)? $f.ph),
            ("cs", &$($m)? $f.cs), ("q", &$($m)? $f.q), ("p_half", &$($m)? $f.p_half),
            ("vflux_x", &$($m)? $f.vflux_x), ("vflux_y", &$($m)? $f.vflux_y),
            ("mflux", &$($m)? $f.mflux), ("mpost", &$($m)? $f.mpost), ("dep", &$($m)? $f.dep),
            ("sh", &$($m)? $f.sh), ("dke", &$($m)? $f.dke), ("disc", &$($m)? $f.disc),
            ("bflux", &$($m)? $f.bflux), ("bnode", &$($m)? $f.bnode),
        ]
    }};
}

/// Control block of the CPU path (the `Control` struct of the GPU, in R).
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuControl<R> {
    pub t: R,
    pub t_comp: R,
    pub dt: R,
    pub dt_prev: R,
    /// This step's dt before the cut at t_stop (`Control::dt_full`).
    pub dt_full: R,
    /// Sound speed and viscosity of the cell that set dt (`Control::dt_cs`, `dt_q`).
    pub dt_cs: R,
    pub dt_q: R,
    pub step: u32,
    pub running: u32,
    pub t_stop: R,
    pub error: u32,
    pub error_cell: u32,
    pub dt_cell: u32,
    /// Smallest cell whose Lagrangian volume turned non-positive (u32::MAX: none); the
    /// next dt_finalize turns it into ERR_VOLUME, as the GPU's atomic flag does.
    pub vol_err: u32,
}

impl<R: Real> CpuControl<R> {
    /// The control block as bytes (checkpoints): its reals, then its counters.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut v = Vec::new();
        for x in [
            self.t,
            self.t_comp,
            self.dt,
            self.dt_prev,
            self.dt_full,
            self.t_stop,
            self.dt_cs,
            self.dt_q,
        ] {
            v.extend_from_slice(bytemuck::bytes_of(&x));
        }
        for x in [
            self.step,
            self.running,
            self.error,
            self.error_cell,
            self.dt_cell,
            self.vol_err,
        ] {
            v.extend_from_slice(&x.to_le_bytes());
        }
        v
    }
    /// The inverse of `to_bytes` (None: another size, e.g. the other precision).
    pub fn from_bytes(b: &[u8]) -> Option<Self> {
        let r = std::mem::size_of::<R>();
        if b.len() != 8 * r + 6 * 4 {
            return None;
        }
        let real = |k: usize| -> R { bytemuck::pod_read_unaligned(&b[k * r..(k + 1) * r]) };
        let int = |k: usize| -> u32 {
            let a = 8 * r + 4 * k;
            u32::from_le_bytes(b[a..a + 4].try_into().unwrap())
        };
        Some(CpuControl {
            t: real(0),
            t_comp: real(1),
            dt: real(2),
            dt_prev: real(3),
            dt_full: real(4),
            t_stop: real(5),
            dt_cs: real(6),
            dt_q: real(7),
            step: int(0),
            running: int(1),
            error: int(2),
            error_cell: int(3),
            dt_cell: int(4),
            vol_err: int(5),
        })
    }
}

/// All fields of a run on the CPU path.
pub struct Fields<R> {
    /// Per material (index m·N + c), two copies for the remap ping-pong.
    pub vf: [Buf<R>; 2],
    pub rho: [Buf<R>; 2],
    pub e: [Buf<R>; 2],
    /// Material pressures at tⁿ and at the half step.
    pub pm: Buf<R>,
    pub ph: Buf<R>,
    /// Cell sound speed, viscosity, half-step cell pressure.
    pub cs: Buf<R>,
    pub q: Buf<R>,
    pub p_half: Buf<R>,
    /// Node velocities: [uⁿ, u_Lagrangian, scratch] for x and y.
    pub ux: [Buf<R>; 3],
    pub uy: [Buf<R>; 3],
    /// Face volume fluxes (this step), mass flux (this sweep), post-sweep cell mass.
    pub vflux_x: Buf<R>,
    pub vflux_y: Buf<R>,
    pub mflux: Buf<R>,
    pub mpost: Buf<R>,
    /// Strength state (layout.rs::NS components per material), two copies like vf/ρ/e,
    /// and this step's plastic strain increment per material (for the damage pass).
    pub sv: [Buf<R>; 2],
    pub dep: Buf<R>,
    /// Cell half-step deviatoric stress Σ f s^{n+1/2} (3 components) for the forces.
    pub sh: Buf<R>,
    /// The KE defect of the momentum remap.
    pub dke: Buf<R>,
    /// Accumulated per cell: mass and energy of discarded slivers (sliver.rs), and per node
    /// the KE defect kept out of the internal energy (advect_mom::defect_bound): [M; E; K].
    pub disc: Buf<R>,
    /// Mass of each material, then the internal energy of all of them, that entered
    /// through each boundary face (Layout::perimeter slots, index m·P + slot, the energy at
    /// nmat·P + slot; negative: left), accumulated by advect_cell.
    pub bflux: Buf<R>,
    /// Energy that entered through each boundary node (Layout::node_perimeter slots): the
    /// work of the outside on the node (accelerate) and the kinetic energy the remap moves
    /// through the boundary faces (advect_mom).
    pub bnode: Buf<R>,
    pub ctrl: CpuControl<R>,
}

impl<R: Real> Fields<R> {
    /// Every array with its name (`passes::Arr::name`: the checkpoint key).
    pub fn arrays(&self) -> Vec<(&'static str, &Buf<R>)> {
        named_arrays!(self)
    }

    /// The same arrays, writable (a checkpoint is loaded into them).
    pub fn arrays_mut(&mut self) -> Vec<(&'static str, &mut Buf<R>)> {
        named_arrays!(self, mut)
    }

    /// Bytes of all field arrays.
    pub fn bytes(&self) -> usize {
        self.arrays().iter().map(|(_, b)| b.len()).sum::<usize>() * std::mem::size_of::<R>()
    }

    /// Every array at its stored length (`passes::Arr::stored_len`: the pass table's, or
    /// for an array that lends its storage the longest of its borrowers').
    pub fn new(l: &Layout) -> Self {
        use crate::passes::Arr;
        let mut slot = 0;
        let mut b = |a: Arr| {
            slot += 1;
            // A scratch array that lives in another's storage (passes::ALIASES) holds none.
            Buf::new(a.stored_len(l), slot)
        };
        Fields {
            vf: [b(Arr::Vf(0)), b(Arr::Vf(1))],
            rho: [b(Arr::Rho(0)), b(Arr::Rho(1))],
            e: [b(Arr::E(0)), b(Arr::E(1))],
            pm: b(Arr::Pm),
            ph: b(Arr::Ph),
            cs: b(Arr::Cs),
            q: b(Arr::Q),
            p_half: b(Arr::PHalf),
            ux: [b(Arr::Ux(0)), b(Arr::Ux(1)), b(Arr::Ux(2))],
            uy: [b(Arr::Uy(0)), b(Arr::Uy(1)), b(Arr::Uy(2))],
            sv: [b(Arr::Sv(0)), b(Arr::Sv(1))],
            dep: b(Arr::Dep),
            sh: b(Arr::Sh),
            vflux_x: b(Arr::VfluxX),
            vflux_y: b(Arr::VfluxY),
            mflux: b(Arr::Mflux),
            mpost: b(Arr::Mpost),
            dke: b(Arr::Dke),
            disc: b(Arr::Disc),
            bflux: b(Arr::Bflux),
            bnode: b(Arr::Bnode),
            ctrl: CpuControl {
                vol_err: u32::MAX,
                ..CpuControl::default()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    /// The CPU path allocates exactly the arrays the memory estimate counts.
    #[test]
    fn fields_match_the_memory_estimate() {
        let text = "[grid]\ngeometry = \"axisymmetric\"\ncells = [12, 20]\nlower = [0.0, 0.0]\nupper = [0.012, 0.02]\n[time]\nt_end = 1e-6\n[[material]]\nname = \"steel\"\nlibrary = \"steel_4340_jc\"\n[[region]]\nmaterial = \"steel\"\nshape = \"all\"\n";
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("decks");
        let (deck, _) = crate::deck::parse("t.toml", text.into(), Some(dir)).unwrap();
        let l = crate::layout::Layout::new(&deck);
        assert!(l.strength);
        let f = super::Fields::<f32>::new(&l);
        let have: Vec<(&str, usize)> = f.arrays().iter().map(|(k, b)| (*k, b.len())).collect();
        // The names checkpoints use (named_arrays!) are the table's, in its order.
        assert_eq!(have, crate::memory::array_lengths(&l));
        // Lengths by hand: one material with strength, 5 strength words per material.
        let len = |k: &str| have.iter().find(|(n, _)| *n == k).unwrap().1;
        let (n, w, h) = (l.n, l.w, l.h);
        assert_eq!(n, w * h);
        assert_eq!((len("vf0"), len("ux1"), len("ux2")), (n, n, 0));
        assert_eq!((len("sv1"), len("disc")), (5 * n, 3 * n));
        // Scratch in another array's storage (passes::ALIASES) holds nothing of its own;
        // its owner holds the longest of them: Δε_p (n) and the mass flux (n) in the
        // half-step stress (3n), the post-sweep mass in the half-step pressure, the x
        // velocity between the sweeps in c.
        assert_eq!((len("dep"), len("mflux"), len("mpost")), (0, 0, 0));
        assert_eq!((len("sh"), len("p_half")), (3 * n, n));
        assert_eq!(len("bflux"), 2 * (2 * 20 + 2 * 12));
        assert_eq!(len("bnode"), 2 * 21 + 2 * 13);
    }
}
