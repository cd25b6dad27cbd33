//! The pass table: for every pass of the schedule, the arrays it reads and writes (under the
//! name its kernel and its CPU function use), the index range it sweeps and its workgroup
//! shape. It is the one statement of the solver's data flow: the GPU backend generates each
//! kernel's bindings from it, `bench` its traffic figure, `ballista passes` and the table in
//! `docs/method.md` their rows, and the CPU backend hands each pass a view holding exactly the
//! arrays its row names (`cpu::view`). A new pass, or a new dimension, adds rows here.

use crate::layout::{Layout, GHOST};
use crate::schedule::Pass;

/// Threads per workgroup (`WG` in common.wgsl); every pass runs one thread per index of its
/// range, linearised row-major.
pub const WORKGROUP: u32 = 256;
/// Most workgroups along x of one dispatch (WebGPU's guaranteed minimum limit).
pub const MAX_GROUPS_X: u32 = 65535;

/// The workgroup grid for `count` threads: along x, wrapping into y past the x limit.
pub fn groups_for(count: u32) -> (u32, u32) {
    let g = count.div_ceil(WORKGROUP).max(1);
    if g <= MAX_GROUPS_X {
        (g, 1)
    } else {
        (MAX_GROUPS_X, g.div_ceil(MAX_GROUPS_X))
    }
}

/// Workgroups of an interior-cell dispatch: the number of partial results of the
/// conservation-sum reduction.
pub fn partials(l: &Layout) -> usize {
    let (x, y) = groups_for((l.nx * l.ny) as u32);
    (x * y) as usize
}

/// Workgroups of an every-cell dispatch (`eos_q_dt`): the number of partial results of the
/// dt reduction (`NPART` in the kernels).
pub fn dt_partials(l: &Layout) -> usize {
    let (x, y) = groups_for(((l.w - 1) * (l.h - 1)) as u32);
    (x * y) as usize
}

/// Every array of the solver: a typed handle (no look-up by string). `name()` is the buffer
/// label, the checkpoint key and the name in the docs table; the digit is the copy (state
/// ping-pong 0/1, velocity uⁿ/Lagrangian/scratch 0/1/2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Arr {
    /// The parameter block (`Params`, uniform).
    Params,
    /// The material table (`MaterialParams` per material).
    Mats,
    /// The control block (`Control`: clock, dt, error flags).
    Ctrl,
    /// The cell whose state went bad first (u32, atomic min).
    Err,
    /// Planar/axisymmetric geometry table (face areas, volumes per row/column).
    Geom,
    /// Volume fractions per material, state copy k.
    Vf(u8),
    /// Material densities, copy k.
    Rho(u8),
    /// Material specific internal energies, copy k.
    E(u8),
    /// Node velocity x, copy k.
    Ux(u8),
    /// Node velocity y, copy k.
    Uy(u8),
    /// Material pressures at tⁿ.
    Pm,
    /// Material pressures at the half step.
    Ph,
    /// Cell sound speed.
    Cs,
    /// Artificial viscosity.
    Q,
    /// Cell pressure at the half step.
    PHalf,
    /// Volume swept through the x (low) face in the Lagrangian step.
    VfluxX,
    /// Volume swept through the y (low) face.
    VfluxY,
    /// Mass flux through a face of the current sweep (and the sliver target codes).
    Mflux,
    /// Cell mass after the current sweep.
    Mpost,
    /// Strength state per material (deviator, plastic strain, damage), copy k.
    Sv(u8),
    /// Plastic strain increment of the step.
    Dep,
    /// Half-step stress deviator of the cell.
    Sh,
    /// Kinetic energy lost in the momentum remap (the KE fix's source).
    Dke,
    /// Booked discrete corrections (cut-off mass, energy, momentum) per cell.
    Disc,
    /// Boundary fluxes per material and face slot, then the boundary work.
    Bflux,
    /// Work done at boundary nodes.
    Bnode,
    /// dt reduction partials: the smallest dt per workgroup.
    PartDt,
    /// … the cell that set it.
    PartCell,
    /// … whether a non-finite value was seen.
    PartNan,
    /// Conservation-sum partials per workgroup.
    PartSum,
}

impl Arr {
    /// Every array, in checkpoint (and memory-table) order.
    pub const ALL: [Arr; Arr::COUNT] = [
        Arr::Params,
        Arr::Mats,
        Arr::Ctrl,
        Arr::Err,
        Arr::Geom,
        Arr::Vf(0),
        Arr::Vf(1),
        Arr::Rho(0),
        Arr::Rho(1),
        Arr::E(0),
        Arr::E(1),
        Arr::Ux(0),
        Arr::Ux(1),
        Arr::Ux(2),
        Arr::Uy(0),
        Arr::Uy(1),
        Arr::Uy(2),
        Arr::Sv(0),
        Arr::Sv(1),
        Arr::Pm,
        Arr::Ph,
        Arr::Cs,
        Arr::Q,
        Arr::PHalf,
        Arr::VfluxX,
        Arr::VfluxY,
        Arr::Mflux,
        Arr::Mpost,
        Arr::Dep,
        Arr::Sh,
        Arr::Dke,
        Arr::Disc,
        Arr::Bflux,
        Arr::Bnode,
        Arr::PartDt,
        Arr::PartCell,
        Arr::PartNan,
        Arr::PartSum,
    ];

    /// The field arrays both backends hold (the CPU path's `Fields`, the GPU's storage
    /// buffers of the same name): everything but the constant blocks, the control block and
    /// the GPU-only reduction partials.
    pub fn fields() -> impl Iterator<Item = Arr> {
        Arr::ALL[5..34].iter().copied()
    }

    /// Dense index of the handle (for tables of buffers).
    pub fn index(self) -> usize {
        match self {
            Arr::Params => 0,
            Arr::Mats => 1,
            Arr::Ctrl => 2,
            Arr::Err => 3,
            Arr::Geom => 4,
            Arr::Vf(k) => 5 + k as usize,
            Arr::Rho(k) => 7 + k as usize,
            Arr::E(k) => 9 + k as usize,
            Arr::Ux(k) => 11 + k as usize,
            Arr::Uy(k) => 14 + k as usize,
            Arr::Sv(k) => 17 + k as usize,
            Arr::Pm => 19,
            Arr::Ph => 20,
            Arr::Cs => 21,
            Arr::Q => 22,
            Arr::PHalf => 23,
            Arr::VfluxX => 24,
            Arr::VfluxY => 25,
            Arr::Mflux => 26,
            Arr::Mpost => 27,
            Arr::Dep => 28,
            Arr::Sh => 29,
            Arr::Dke => 30,
            Arr::Disc => 31,
            Arr::Bflux => 32,
            Arr::Bnode => 33,
            Arr::PartDt => 34,
            Arr::PartCell => 35,
            Arr::PartNan => 36,
            Arr::PartSum => 37,
        }
    }

    /// Number of distinct handles (`index() < COUNT`).
    pub const COUNT: usize = 38;

    /// The buffer label and checkpoint key.
    pub fn name(self) -> &'static str {
        const VF: [&str; 2] = ["vf0", "vf1"];
        const RHO: [&str; 2] = ["rho0", "rho1"];
        const E: [&str; 2] = ["e0", "e1"];
        const UX: [&str; 3] = ["ux0", "ux1", "ux2"];
        const UY: [&str; 3] = ["uy0", "uy1", "uy2"];
        const SV: [&str; 2] = ["sv0", "sv1"];
        match self {
            Arr::Params => "params",
            Arr::Mats => "mats",
            Arr::Ctrl => "ctrl",
            Arr::Err => "err",
            Arr::Geom => "geom",
            Arr::Vf(k) => VF[k as usize],
            Arr::Rho(k) => RHO[k as usize],
            Arr::E(k) => E[k as usize],
            Arr::Ux(k) => UX[k as usize],
            Arr::Uy(k) => UY[k as usize],
            Arr::Sv(k) => SV[k as usize],
            Arr::Pm => "pm",
            Arr::Ph => "ph",
            Arr::Cs => "cs",
            Arr::Q => "q",
            Arr::PHalf => "p_half",
            Arr::VfluxX => "vflux_x",
            Arr::VfluxY => "vflux_y",
            Arr::Mflux => "mflux",
            Arr::Mpost => "mpost",
            Arr::Dep => "dep",
            Arr::Sh => "sh",
            Arr::Dke => "dke",
            Arr::Disc => "disc",
            Arr::Bflux => "bflux",
            Arr::Bnode => "bnode",
            Arr::PartDt => "part_dt",
            Arr::PartCell => "part_cell",
            Arr::PartNan => "part_nan",
            Arr::PartSum => "part_sum",
        }
    }

    /// Entries (f32/u32 words; the blocks in bytes / 4) of the array for this layout.
    /// Arrays a scene does not use (strength state without strength) keep one entry so that
    /// every binding is valid.
    pub fn len(self, l: &Layout) -> usize {
        let (n, nm) = (l.n, l.n * l.nmat);
        match self {
            Arr::Params => std::mem::size_of::<crate::layout::Params>() / 4,
            Arr::Mats => l.nmat * std::mem::size_of::<crate::materials::MaterialParams>() / 4,
            // The fixed members, then the quiet-tile words (`layout::CONTROL_TAIL`).
            Arr::Ctrl => std::mem::size_of::<crate::layout::Control>() / 4 + l.tile_words(),
            Arr::Err => 1,
            Arr::Geom => l.geometry_table().len(),
            Arr::Vf(_) | Arr::Rho(_) | Arr::E(_) | Arr::Pm | Arr::Ph => nm,
            Arr::Ux(_) | Arr::Uy(_) => n,
            Arr::Cs | Arr::Q | Arr::PHalf | Arr::VfluxX | Arr::VfluxY => n,
            Arr::Mflux | Arr::Mpost | Arr::Dke => n,
            Arr::Sv(_) => l.strength_len(),
            Arr::Dep => {
                if l.strength {
                    nm
                } else {
                    1
                }
            }
            Arr::Sh => {
                if l.strength {
                    3 * n
                } else {
                    1
                }
            }
            Arr::Disc => 3 * n,
            Arr::Bflux => (l.nmat + 1) * l.perimeter(),
            Arr::Bnode => l.node_perimeter(),
            Arr::PartDt | Arr::PartCell | Arr::PartNan => dt_partials(l),
            Arr::PartSum => partials(l) * crate::model::N_SUMS,
        }
    }

    /// The array whose storage this one uses: itself, or for a scratch array of `ALIASES`
    /// the array it shares a buffer with.
    pub fn storage(self) -> Arr {
        ALIASES
            .iter()
            .find(|(a, _)| *a == self)
            .map(|(_, owner)| *owner)
            .unwrap_or(self)
    }

    /// Entries held for this array: an array that lends its storage holds the longest of
    /// itself and its borrowers; a borrower holds none of its own.
    pub fn stored_len(self, l: &Layout) -> usize {
        if self.storage() != self {
            return 0;
        }
        ALIASES
            .iter()
            .filter(|(_, owner)| *owner == self)
            .map(|(a, _)| a.len(l))
            .fold(self.len(l), usize::max)
    }

    /// Words per cell a sweep over every cell touches once (0 for arrays that are not
    /// per-cell: blocks, boundary tallies, partials).
    pub fn words_per_cell(self, l: &Layout) -> usize {
        match self {
            Arr::Params | Arr::Mats | Arr::Ctrl | Arr::Err | Arr::Geom => 0,
            Arr::Bflux | Arr::Bnode | Arr::PartDt | Arr::PartCell | Arr::PartNan => 0,
            Arr::PartSum => 0,
            a => a.len(l) / l.n,
        }
    }
}

/// Scratch arrays that live in another array's storage: (the array, the one whose buffer
/// it uses). Each is written before it is read within a step and dead by the step's end, and
/// its live range (first to last pass that touches it) never meets its owner's or a fellow
/// borrower's, so one buffer serves both (`check_aliases` proves it on the schedule; the
/// fingerprints show the results bitwise unchanged). The Lagrangian phase's half-step
/// stress, half-step pressure and Δε_p are dead before the remap's mass fluxes and cell
/// masses are born (the node masses are formed from these where advect_mom and ke_fix need
/// them, not stored); the sound speed after pdv_predict (dt_finalize keeps the dt cell's
/// in the control block), so the x velocity between the two sweeps lives in it; the
/// material pressures at tⁿ after pdv_correct (plasticity and damage, which read them too,
/// run before it), so the y velocity between the sweeps lives in them. Every pass reads pm
/// of its own cell (pdv_predict's ghosts: of their mirror/copy source, an interior cell of
/// the same live tile), which eos_q_dt wrote earlier in the step (every entry of a cell it
/// computes), so the y velocity's values and its halo in pm's ghost frame reach no reader. (The viscosity cannot take
/// the y velocity: accelerate reads q of the cells around a live node, quiet ones
/// included, and the halos write the y velocity's ghost frame every step, so a quiet
/// ghost cell would read a mirrored velocity's −0 where the skipping invariant needs q's
/// own +0.)
pub const ALIASES: [(Arr, Arr); 5] = [
    (Arr::Dep, Arr::Sh),
    (Arr::Mflux, Arr::Sh),
    (Arr::Mpost, Arr::PHalf),
    (Arr::Ux(2), Arr::Cs),
    (Arr::Uy(2), Arr::Pm),
];

/// Check that the arrays sharing a buffer (`ALIASES`) are never live at once in the
/// schedule `steps` (each a step's rows, in order): every member of a group is first
/// touched by a pass that writes it without reading it (nothing carries over from the
/// step before), and the members' live ranges (each overwrite to the last touch before the
/// next) are disjoint, so that no pass binds two of them. Arrays the layout `l` leaves
/// unused are not live. Every pass of a step acts or none after the clock stops (the halos
/// too). The check compares passes, not index ranges: a writer over fewer entries than a
/// later reader's stencil would pass it, and the fingerprints and the bitwise restart and
/// tile tests are what show that no such read exists.
pub fn check_aliases(steps: &[Vec<Row>], l: &Layout) -> Result<(), String> {
    for rows in steps {
        // The live ranges of an array: from each pass that overwrites it (`Write`) to the
        // last pass that touches it before the next overwrite.
        let ranges = |a: Arr| -> Result<Vec<(usize, usize)>, String> {
            let mut out: Vec<(usize, usize)> = Vec::new();
            for (k, r) in rows.iter().enumerate() {
                for io in r.io.iter().filter(|io| io.arr == a) {
                    match (io.access, out.last_mut()) {
                        (Access::Write, _) => out.push((k, k)),
                        (_, Some(last)) => last.1 = k,
                        (access, None) => {
                            return Err(format!(
                                "{} shares a buffer (passes::ALIASES) but its first pass in the step, {}, reads it ({access:?}): it would read another array's values",
                                a.name(),
                                r.entry
                            ))
                        }
                    }
                }
            }
            Ok(out)
        };
        let owners: Vec<Arr> = ALIASES.iter().map(|(_, o)| *o).collect();
        for owner in owners {
            let members: Vec<Arr> = std::iter::once(owner)
                .chain(ALIASES.iter().filter(|(_, o)| *o == owner).map(|(a, _)| *a))
                // An array the scene does not use keeps one entry that no pass reads
                // (`Arr::len`): its bindings are formal.
                .filter(|a| a.len(l) > 1)
                .collect();
            let live: Vec<(Arr, Vec<(usize, usize)>)> = members
                .iter()
                .map(|a| ranges(*a).map(|r| (*a, r)))
                .collect::<Result<_, _>>()?;
            for (i, (a, ra)) in live.iter().enumerate() {
                for (b, rb) in &live[i + 1..] {
                    for (f0, l0) in ra {
                        for (f1, l1) in rb {
                            if f0 <= l1 && f1 <= l0 {
                                return Err(format!(
                                    "{} (live in passes {f0}–{l0}: {}–{}) and {} (passes {f1}–{l1}: {}–{}) share a buffer but are live at once",
                                    a.name(),
                                    rows[*f0].entry,
                                    rows[*l0].entry,
                                    b.name(),
                                    rows[*f1].entry,
                                    rows[*l1].entry
                                ));
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// How a pass uses an array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// The uniform parameter block.
    Uniform,
    /// Read only.
    Read,
    /// Written without being read (every touched entry is overwritten).
    Write,
    /// Read and written (accumulated, updated in place, or read at a neighbour and written).
    ReadWrite,
}

impl Access {
    pub fn writes(self) -> bool {
        matches!(self, Access::Write | Access::ReadWrite)
    }
    /// Times the array moves through memory in one pass over it.
    fn moves(self) -> usize {
        match self {
            Access::Uniform => 0,
            Access::Read | Access::Write => 1,
            Access::ReadWrite => 2,
        }
    }
}

/// The WGSL type an array is bound as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    F32s,
    U32s,
    U32,
    AtomicU32,
    Control,
    Params,
    Materials,
}

impl Ty {
    pub fn wgsl(self) -> &'static str {
        match self {
            Ty::F32s => "array<f32>",
            Ty::U32s => "array<u32>",
            Ty::U32 => "u32",
            Ty::AtomicU32 => "atomic<u32>",
            Ty::Control => "Control",
            Ty::Params => "Params",
            Ty::Materials => "array<MaterialParams>",
        }
    }
}

/// One array a pass uses: the name its kernel and CPU view use, the array, access, type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Io {
    pub name: &'static str,
    pub arr: Arr,
    pub access: Access,
    pub ty: Ty,
}

/// The index range a pass runs over: i0..i0+ni, j0..j0+nj in padded cell (or node)
/// coordinates, or a position in the ghost frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Range {
    pub i0: usize,
    pub ni: usize,
    pub j0: usize,
    pub nj: usize,
}

impl Range {
    pub fn new(i0: usize, ni: usize, j0: usize, nj: usize) -> Range {
        Range { i0, ni, j0, nj }
    }
}

/// What a range counts, for the traffic figure and the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Span {
    /// Interior cells.
    Interior,
    /// Every cell including the ghost layers.
    AllCells,
    /// Interior nodes and the boundary nodes.
    Nodes,
    /// The faces of one sweep direction (interior cells plus one).
    Faces,
    /// The nodes one sweep needs (one ghost node beyond each side).
    SweepNodes,
    /// Every padded index (a whole-array copy).
    Whole,
    /// The ghost frame only.
    Frame,
    /// One thread (one workgroup reducing the partials).
    One,
    /// Interior cells, one workgroup per tile.
    Tiles,
}

impl Span {
    fn label(self) -> &'static str {
        match self {
            Span::Interior => "interior cells",
            Span::AllCells => "all cells (ghosts too)",
            Span::Nodes => "nodes",
            Span::Faces => "faces of the sweep",
            Span::SweepNodes => "nodes of the sweep ±1",
            Span::Whole => "whole arrays",
            Span::Frame => "ghost frame",
            Span::One => "one workgroup",
            Span::Tiles => "interior cells by tile",
        }
    }
    /// Does the traffic scale with the cell count?
    fn per_cell(self) -> bool {
        !matches!(self, Span::Frame | Span::One)
    }
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    /// The pass name (`Pass::name`): the CPU function and the WGSL entry point.
    pub entry: &'static str,
    /// The shader file `shaders/<file>.wgsl`.
    pub file: &'static str,
    /// Preprocessor switches of the shader file.
    pub defines: &'static [&'static str],
    /// Specialisation constants (sweep direction and the like).
    pub consts: String,
    pub span: Span,
    pub range: Range,
    /// Arrays in binding order (`params` and `mats` first in every pass).
    pub io: Vec<Io>,
    /// Entries of the pass that this scene holds constant and no pass binds: the volume
    /// fractions of one material without void, 1 in every cell (`constant_fractions`).
    pub constant: Vec<Io>,
}

impl Row {
    /// The workgroup grid of the dispatch.
    pub fn groups(&self) -> (u32, u32) {
        if self.span == Span::One {
            // dt_finalize reduces the partials in one workgroup; advance is one thread.
            (1, 1)
        } else {
            groups_for((self.range.ni * self.range.nj) as u32)
        }
    }

    /// f32 words moved per cell if every array the pass touches moves once per touch (a
    /// read-write array twice); 0 for passes over the ghost frame or one workgroup.
    pub fn words_per_cell(&self, l: &Layout) -> usize {
        if !self.span.per_cell() {
            return 0;
        }
        self.io
            .iter()
            .map(|io| io.arr.words_per_cell(l) * io.access.moves())
            .sum()
    }

    /// The entry for `name`, if the row has one.
    /// Storage buffers the row binds (all but the uniform parameter block): the device
    /// limit per shader stage it needs.
    pub fn storage_buffers(&self) -> usize {
        self.io
            .iter()
            .filter(|io| io.access != Access::Uniform)
            .count()
    }
    pub fn get(&self, name: &str) -> Option<&Io> {
        self.io.iter().find(|io| io.name == name)
    }
}

fn io(name: &'static str, arr: Arr, access: Access) -> Io {
    let ty = match arr {
        Arr::PartCell | Arr::PartNan => Ty::U32s,
        Arr::Ctrl => Ty::Control,
        Arr::Err => Ty::U32,
        _ => Ty::F32s,
    };
    Io {
        name,
        arr,
        access,
        ty,
    }
}
fn r(name: &'static str, arr: Arr) -> Io {
    io(name, arr, Access::Read)
}
fn w(name: &'static str, arr: Arr) -> Io {
    io(name, arr, Access::Write)
}
fn rw(name: &'static str, arr: Arr) -> Io {
    io(name, arr, Access::ReadWrite)
}

fn sweep_consts(l: &Layout, dir: usize, first: bool) -> String {
    let stride = if dir == 0 { 1 } else { l.w };
    format!(
        "const DIR: u32 = {dir}u;\nconst FIRST: bool = {first};\nconst STRIDE: u32 = {stride}u;\n"
    )
}

/// The row of one pass of this layout's schedule.
pub fn row(p: Pass, l: &Layout) -> Row {
    use Arr::*;
    let interior = Range::new(GHOST, l.nx, GHOST, l.ny);
    let all_cells = Range::new(0, l.w - 1, 0, l.h - 1);
    let nodes = Range::new(GHOST, l.nx + 1, GHOST, l.ny + 1);
    // Halo passes dispatch the ghost frame only (frame_entry in shaders/model/boundary.wgsl).
    let frame = Range::new(0, crate::model::boundary::frame_len(l), 0, 1);
    let one = Range::new(0, 1, 0, 1);
    // Every pass binds params and mats (common.wgsl uses them), the control block and the
    // geometry table, then its own arrays.
    let ctrl = |access| io("ctrl", Ctrl, access);
    let base = |access| {
        vec![
            Io {
                name: "params",
                arr: Params,
                access: Access::Uniform,
                ty: Ty::Params,
            },
            Io {
                name: "mats",
                arr: Mats,
                access: Access::Read,
                ty: Ty::Materials,
            },
            ctrl(access),
            r("geom", Geom),
        ]
    };
    // What gather and clear share: the state they move, the codes of sliver_target and the
    // velocities the kinetic-energy weights read.
    let sliver_moves = || {
        vec![
            rw("vf", Vf(0)),
            rw("rho", Rho(0)),
            rw("e", E(0)),
            rw("sv", Sv(0)),
            r("mflux", Mflux),
            r("ph", Ph),
            r("ux", Ux(0)),
            r("uy", Uy(0)),
        ]
    };
    let k8 = |k: usize| k as u8;
    let none = String::new;
    let (file, entry, defines, consts, span, range, own): (
        &'static str,
        &'static str,
        &'static [&'static str],
        String,
        Span,
        Range,
        Vec<Io>,
    ) = match p {
        // One workgroup of TILE² threads per tile: does any state word of the tile's cells
        // and nodes have a bit set?
        Pass::TileOccupancy => (
            "tiles",
            "tile_occupancy",
            &["TILE_OCCUPANCY"],
            none(),
            Span::Tiles,
            Range::new(
                0,
                l.ntiles() * crate::layout::TILE * crate::layout::TILE,
                0,
                1,
            ),
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                r("e", E(0)),
                r("sv", Sv(0)),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
            ],
        ),
        // One workgroup marks the tiles near an occupied one live.
        Pass::TileLive => (
            "tiles",
            "tile_live",
            &["TILE_LIVE"],
            none(),
            Span::One,
            one,
            vec![],
        ),
        // Every cell (ghosts too): pressures, sound speed and q; the interior cells' stable
        // step reduced to one partial per workgroup.
        Pass::EosQDt { q } => (
            "dt",
            "eos_q_dt",
            &["EOS_Q_DT"],
            format!("const HAS_Q: bool = {q};\n"),
            Span::AllCells,
            all_cells,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                r("e", E(0)),
                r("sv", Sv(0)),
                w("pm", Pm),
                w("cs", Cs),
                w("q", Q),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                w("part_dt", PartDt),
                w("part_cell", PartCell),
                w("part_nan", PartNan),
            ],
        ),
        // One workgroup reduces the partials and sets dt, or reports the first bad cell.
        Pass::DtFinalize => (
            "dt",
            "dt_finalize",
            &["DT_FINALIZE"],
            none(),
            Span::One,
            one,
            vec![
                r("part_dt", PartDt),
                r("part_cell", PartCell),
                r("part_nan", PartNan),
                r("err_cell", Err),
                r("cs", Cs),
                r("q", Q),
            ],
        ),
        // One thread advances the clock.
        Pass::Advance => (
            "dt",
            "advance",
            &["ADVANCE"],
            none(),
            Span::One,
            one,
            vec![],
        ),
        Pass::PdvPredict => (
            "pdv",
            "pdv_predict",
            &["PREDICT"],
            none(),
            Span::AllCells,
            all_cells,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                r("e", E(0)),
                r("pm", Pm),
                r("q", Q),
                r("cs", Cs),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                w("ph", Ph),
                w("p_half", PHalf),
            ],
        ),
        Pass::PdvCorrect => (
            "pdv",
            "pdv_correct",
            &[],
            none(),
            Span::Interior,
            interior,
            vec![
                rw("vf", Vf(0)),
                rw("rho", Rho(0)),
                rw("e", E(0)),
                r("pm", Pm),
                r("ph", Ph),
                r("p_half", PHalf),
                r("q", Q),
                r("vflux_x", VfluxX),
                r("vflux_y", VfluxY),
                Io {
                    name: "err_cell",
                    arr: Err,
                    access: Access::ReadWrite,
                    ty: Ty::AtomicU32,
                },
            ],
        ),
        Pass::Accelerate => (
            "accelerate",
            "accelerate",
            &[],
            none(),
            Span::Nodes,
            nodes,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                r("p_half", PHalf),
                r("q", Q),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                w("ux1", Ux(1)),
                w("uy1", Uy(1)),
                r("sh", Sh),
                rw("bnode", Bnode),
            ],
        ),
        Pass::HaloNodes(k) => (
            "halo",
            "halo_nodes",
            &["HALO_NODES"],
            none(),
            Span::Frame,
            frame,
            vec![rw("ux", Ux(k8(k))), rw("uy", Uy(k8(k)))],
        ),
        Pass::FluxCalc => (
            "flux_calc",
            "flux_calc",
            &[],
            none(),
            Span::Nodes,
            nodes,
            vec![
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                r("ux1", Ux(1)),
                r("uy1", Uy(1)),
                w("vflux_x", VfluxX),
                w("vflux_y", VfluxY),
            ],
        ),
        Pass::HaloState(k) => (
            "halo",
            "halo_state",
            &["HALO_STATE"],
            none(),
            Span::Frame,
            frame,
            vec![
                rw("vf", Vf(k8(k))),
                rw("rho", Rho(k8(k))),
                rw("e", E(k8(k))),
                rw("sv", Sv(k8(k))),
            ],
        ),
        Pass::AdvectCell { dir, first, src } => {
            let range = if dir == 0 {
                Range::new(GHOST, l.nx + 1, GHOST, l.ny)
            } else {
                Range::new(GHOST, l.nx, GHOST, l.ny + 1)
            };
            let (s, d) = (k8(src), k8(1 - src));
            (
                "advect_cell",
                "advect_cell",
                &[],
                sweep_consts(l, dir, first),
                Span::Faces,
                range,
                vec![
                    r("vf_in", Vf(s)),
                    r("rho_in", Rho(s)),
                    r("e_in", E(s)),
                    w("vf_out", Vf(d)),
                    w("rho_out", Rho(d)),
                    w("e_out", E(d)),
                    r("vflux_x", VfluxX),
                    r("vflux_y", VfluxY),
                    w("mflux", Mflux),
                    w("mpost", Mpost),
                    r("sv_in", Sv(s)),
                    w("sv_out", Sv(d)),
                    rw("bflux", Bflux),
                ],
            )
        }
        Pass::HaloSweep { dir } => (
            "halo",
            "halo_sweep",
            &["HALO_SWEEP"],
            sweep_consts(l, dir, false),
            Span::Frame,
            frame,
            vec![rw("mflux", Mflux), rw("mpost", Mpost)],
        ),
        Pass::AdvectMom {
            dir,
            src,
            dst,
            first,
        } => (
            "advect_mom",
            "advect_mom",
            &[],
            sweep_consts(l, dir, first),
            Span::Nodes,
            nodes,
            vec![
                r("mflux", Mflux),
                r("mpost", Mpost),
                r("ux_in", Ux(k8(src))),
                r("uy_in", Uy(k8(src))),
                w("ux_out", Ux(k8(dst))),
                w("uy_out", Uy(k8(dst))),
                rw("dke", Dke),
                rw("disc", Disc),
                rw("bnode", Bnode),
            ],
        ),
        Pass::StressPredict => (
            "plasticity",
            "stress_predict",
            &["PREDICT"],
            none(),
            Span::AllCells,
            all_cells,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                r("e", E(0)),
                r("pm", Pm),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                r("sv", Sv(0)),
                w("sh", Sh),
            ],
        ),
        Pass::Plasticity => (
            "plasticity",
            "plasticity",
            &[],
            none(),
            Span::Interior,
            interior,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                rw("e", E(0)),
                r("pm", Pm),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
                r("ux1", Ux(1)),
                r("uy1", Uy(1)),
                rw("sv", Sv(0)),
                w("dep", Dep),
            ],
        ),
        Pass::Damage => (
            "damage",
            "damage",
            &[],
            none(),
            Span::Interior,
            interior,
            vec![
                r("vf", Vf(0)),
                r("e", E(0)),
                r("pm", Pm),
                rw("sv", Sv(0)),
                r("dep", Dep),
            ],
        ),
        Pass::KeFix => (
            "ke_fix",
            "ke_fix",
            &[],
            none(),
            Span::Interior,
            interior,
            vec![
                r("mpost", Mpost),
                r("dke", Dke),
                r("vf", Vf(0)),
                rw("e", E(0)),
            ],
        ),
        // Each binds what it writes read-write and the rest read-only, so that every
        // hand-over (codes, then the state) is a usage change the backend orders.
        Pass::SliverTarget => (
            "sliver",
            "sliver_target",
            &["SLIVER_TARGET"],
            none(),
            Span::Interior,
            interior,
            vec![
                r("vf", Vf(0)),
                r("rho", Rho(0)),
                w("mflux", Mflux),
                w("ph", Ph),
                r("ux", Ux(0)),
                r("uy", Uy(0)),
            ],
        ),
        Pass::SliverGather => (
            "sliver",
            "sliver_gather",
            &["SLIVER_GATHER"],
            none(),
            Span::Interior,
            interior,
            sliver_moves(),
        ),
        Pass::SliverClear => {
            let mut v = sliver_moves();
            v.push(rw("disc", Disc));
            (
                "sliver",
                "sliver_clear",
                &["SLIVER_CLEAR"],
                none(),
                Span::Interior,
                interior,
                v,
            )
        }
        Pass::CopyState => (
            "copy_state",
            "copy_state",
            &[],
            none(),
            Span::Whole,
            Range::new(0, l.n, 0, 1),
            vec![
                r("vf_in", Vf(1)),
                r("rho_in", Rho(1)),
                r("e_in", E(1)),
                r("sv_in", Sv(1)),
                w("vf_out", Vf(0)),
                w("rho_out", Rho(0)),
                w("e_out", E(0)),
                w("sv_out", Sv(0)),
            ],
        ),
    };
    let writes_ctrl = matches!(
        p,
        Pass::DtFinalize | Pass::Advance | Pass::TileOccupancy | Pass::TileLive
    );
    let mut io = base(if writes_ctrl {
        Access::ReadWrite
    } else {
        Access::Read
    });
    io.extend(own);
    constant_fractions(
        l,
        Row {
            entry,
            file,
            defines,
            consts,
            span,
            range,
            io,
            constant: Vec::new(),
        },
    )
}

/// One material without void (`Layout::pure1`) has volume fraction 1 in every cell, ghosts
/// included, in both state copies, from the initial fill on: no pass reads, writes or
/// copies it. Its entries move from the row's bindings to `Row::constant`, where the GPU
/// header turns each into an accessor returning 1 (`NAME_at`) and a no-op store
/// (`NAME_set`), and the CPU path leaves the arrays unwritten.
fn constant_fractions(l: &Layout, mut row: Row) -> Row {
    if l.pure1 {
        let (constant, io) = row
            .io
            .into_iter()
            .partition(|io| matches!(io.arr, Arr::Vf(_)));
        row.io = io;
        row.constant = constant;
    }
    row
}

/// The conservation-sum pass (`sums()`, outside the step schedule).
pub fn reduce_row(l: &Layout) -> Row {
    use Arr::*;
    let mut io = row(Pass::EosQDt { q: false }, l).io[..4].to_vec();
    io.extend([
        r("vf", Vf(0)),
        r("rho", Rho(0)),
        r("e", E(0)),
        r("ux", Ux(0)),
        r("uy", Uy(0)),
        w("part_sum", PartSum),
    ]);
    constant_fractions(
        l,
        Row {
            entry: "reduce",
            file: "reduce",
            defines: &[],
            consts: String::new(),
            span: Span::Interior,
            range: Range::new(GHOST, l.nx, GHOST, l.ny),
            io,
            constant: Vec::new(),
        },
    )
}

/// The passes of one step as a Markdown table (distinct rows: a pass that runs once per
/// sweep shows once per direction and copy).
pub fn markdown(passes: &[Pass], l: &Layout) -> String {
    let mut s = String::from(
        "| pass | reads | writes (read-write *) | runs over | words/cell |\n|---|---|---|---|---|\n",
    );
    let mut total = 0;
    for p in passes {
        let row = row(*p, l);
        let named = |f: &dyn Fn(&Io) -> bool| -> String {
            row.io
                .iter()
                .filter(|io| io.access != Access::Uniform && f(io))
                // The blocks every pass reads are left out; the control block shows where
                // it is written.
                .filter(|io| !matches!(io.arr, Arr::Params | Arr::Mats | Arr::Geom))
                .filter(|io| io.arr != Arr::Ctrl || io.access.writes())
                .map(|io| {
                    let star = if io.access == Access::ReadWrite {
                        "*"
                    } else {
                        ""
                    };
                    if io.name == io.arr.name() {
                        format!("`{}`{star}", io.name)
                    } else {
                        format!("`{}`={}{star}", io.name, io.arr.name())
                    }
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let reads = named(&|io| io.access == Access::Read);
        let writes = named(&|io| io.access.writes());
        let words = row.words_per_cell(l);
        total += words;
        let label = match p {
            Pass::AdvectCell { dir, .. }
            | Pass::HaloSweep { dir }
            | Pass::AdvectMom { dir, .. } => format!("{} ({})", row.entry, ["x", "y"][*dir]),
            _ => row.entry.to_string(),
        };
        s += &format!(
            "| {label} | {reads} | {writes} | {} | {words} |\n",
            row.span.label()
        );
    }
    s += &format!("| **step** | | | | **{total}** |\n");
    s
}

/// The table of one (even) step of a scene, with its totals: what `ballista passes` prints
/// and `docs/method.md` carries for the calibration deck.
pub fn step_table(scene: &crate::scene::Scene) -> String {
    let l = &scene.layout;
    let s = crate::schedule::Schedule::build(scene);
    let words: usize = s.steps[0]
        .iter()
        .map(|p| row(*p, l).words_per_cell(l))
        .sum();
    format!(
        "{}\n{} material{}, {} × {} cells, {}strength: {} passes per step, {words} words = {} bytes per cell-step.\n",
        markdown(&s.steps[0], l),
        l.nmat,
        if l.nmat == 1 { "" } else { "s" },
        l.nx,
        l.ny,
        if l.strength { "" } else { "no " },
        s.steps[0].len(),
        4 * words
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_dense_and_named_once() {
        let mut seen = [false; Arr::COUNT];
        let mut names = std::collections::BTreeSet::new();
        for a in Arr::ALL {
            assert!(!seen[a.index()], "{a:?} twice");
            seen[a.index()] = true;
            assert!(names.insert(a.name()), "{} twice", a.name());
        }
        assert!(seen.iter().all(|s| *s));
        for (k, a) in Arr::ALL.iter().enumerate() {
            assert_eq!(a.index(), k, "{a:?}: ALL is in index order");
        }
        let fields: Vec<_> = Arr::fields().collect();
        assert_eq!(fields.first(), Some(&Arr::Vf(0)));
        assert_eq!(fields.last(), Some(&Arr::Bnode));
    }
}
