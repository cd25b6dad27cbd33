//! The field layout shared by both backends: grid indexing, geometry (volumes and face areas
//! in planar and axisymmetric form), the parameter block, and the WGSL header generated from
//! the same numbers, so the CPU path and the kernels cannot disagree about offsets.
//!
//! Indexing: one padded 2D array of W × H entries (3D adds a third stride, reserved) holds
//! both cell and node fields. Cell (i, j) spans nodes (i, j)…(i+1, j+1); node (i, j) is the
//! low corner of cell (i, j). Interior cells are i ∈ [G, G+nx), j ∈ [G, G+ny); interior and
//! boundary nodes are i ∈ [G, G+nx], j ∈ [G, G+ny]. G = 2 ghost layers (the van Leer
//! limiter and later the Youngs normal need two). A 1D grid is ny = 1 between two
//! symmetry walls, so every formula is the 2D one and no y sweep is dispatched.

use crate::deck::{Bc, Deck, Geometry};

/// Ghost layers on every side.
pub const GHOST: usize = 2;

/// Edge in cells of the quiet-tile squares both backends skip (docs/performance.md, "Quiet
/// tiles"): one step's reach (under 12 cells along an axis) stays inside one tile, so one
/// tile of dilation covers it; a tile row of 16 f32 is one 64-byte line, and a tile is one
/// 256-thread workgroup of the occupancy pass.
pub const TILE: usize = 16;
/// Where the tile words sit after the control block's fixed members (`Control`'s `tiles`
/// tail, u32 words): the live tiles summed over the steps (a u64, low word first), the
/// steps counted (those whose tile passes ran: a step the clock stops in counts, as on the
/// CPU path), then the occupancy at the start of the last two steps (by step parity, one
/// word per tile each), then this step's live flags.
pub const TILE_LIVE_STEPS: usize = 0;
pub const TILE_STEPS: usize = 2;
pub const TILE_OCC: usize = 3;
/// 2π, for axisymmetric volumes and areas (true volumes, not per radian: method notes §3.1).
pub const TWO_PI: f32 = std::f32::consts::TAU;
pub use crate::materials::MAX_MATERIALS;
/// A cell is pure in a material when its fraction exceeds 1 − this.
pub const PURE_TOLERANCE: f32 = 1e-6;
/// Node masses below this fraction of the lightest full node are treated as empty (a = 0,
/// u = 0): method notes §11.2.
pub const NODE_MASS_MIN_FRACTION: f32 = 1e-6;
/// Divergence limit on dt: a cell may not lose more than this fraction of its volume in a
/// step (CloverLeaf's dtdiv_safe = 0.7, method notes §4.4).
pub const DT_DIV_SAFE: f32 = 0.7;
/// First step as a fraction of the CFL estimate when the deck gives no dt_initial.
pub const DT_FIRST_FRACTION: f32 = 0.1;

/// Strength state per material and cell: deviatoric stress s_xx, s_yy, s_xy (s_rr, s_zz,
/// s_rz in axisymmetry; the out-of-plane component is −(s_xx + s_yy)), equivalent plastic
/// strain and damage.
pub const NS: usize = 5;

/// Set bits of each byte value: the solid slot counts (`Layout::sidx`, `nsolid`) from one
/// table load. The x86-64 baseline target has no POPCNT instruction, so `count_ones`
/// compiled to a dozen instructions in every strength index of the inner loops (halo_state
/// of a four-material deck cost ~1700 instructions per ghost cell).
const BITS_SET: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut k = 0;
    while k < 256 {
        t[k] = (k as u32).count_ones() as u8;
        k += 1;
    }
    t
};
// Every solid mask fits one byte.
const _: () = assert!(MAX_MATERIALS <= 8);
pub const S_XX: usize = 0;
pub const S_YY: usize = 1;
pub const S_XY: usize = 2;
pub const S_EPS: usize = 3;
pub const S_DMG: usize = 4;

/// Boundary codes used in kernels.
pub const BC_WALL: u32 = 0;
pub const BC_TRANSMIT: u32 = 1;
pub const BC_VELOCITY: u32 = 2;
/// Non-reflecting (open) side: ghosts copy the edge like `BC_TRANSMIT`, but the ghost
/// pressure that loads the boundary nodes is the characteristic one, p_ref + ρc u_out
/// (cpu/pdv.rs::open_ghost_pressure).
pub const BC_OPEN: u32 = 3;
/// Clamped (no-slip) side: a wall whose boundary nodes are held at rest in both
/// directions and whose ghost nodes mirror the tangential velocity too (a plate's rim
/// held by its frame).
pub const BC_CLAMPED: u32 = 4;

/// Sides whose ghosts copy the edge cells (zero gradient): transmitting and open ones.
#[inline(always)]
pub fn bc_copies(kind: u32) -> bool {
    kind == BC_TRANSMIT || kind == BC_OPEN
}

/// Error codes written into the control block.
/// Sliver cleanup codes (cpu/sliver.rs): what the step's cleanup does with a cell.
/// 0: the cell keeps its material; 1..=4: a lone sliver cell that goes to its face neighbour
/// at −x, +x, −y, +y; SLIVER_DISCARD: a lone sliver cell with no neighbour to take it.
pub const SLIVER_KEEP: u32 = 0;
pub const SLIVER_DISCARD: u32 = 5;

pub const ERR_NONE: u32 = 0;
pub const ERR_NAN: u32 = 1;
pub const ERR_DT_MIN: u32 = 2;
pub const ERR_VOLUME: u32 = 3;

/// Grid layout.
#[derive(Clone, Debug)]
pub struct Layout {
    pub dim: usize,
    pub nx: usize,
    pub ny: usize,
    pub w: usize,
    pub h: usize,
    /// Entries per field array.
    pub n: usize,
    pub nmat: usize,
    pub axisymmetric: bool,
    /// Some material has strength (deviatoric stress, plastic strain): the plasticity pass
    /// runs and the strength state is carried; and some has a damage model.
    pub strength: bool,
    pub damage: bool,
    /// Materials with strength (bit m: material m is a solid). Only they hold strength
    /// state: a fluid's deviator, plastic strain and damage are zero by definition, and
    /// storing them would cost NS words per cell and copy for every fluid.
    pub solid_mask: u32,
    /// One material and no void anywhere (set by the scene): fractions are identically 1.
    pub pure1: bool,
    /// Youngs' interface reconstruction in the remap (deck hydro.interface = "youngs");
    /// false: donor-cell fractions ("donor", for comparison).
    pub plic: bool,
    pub dx: f32,
    pub dy: f32,
    pub x0: f32,
    pub y0: f32,
    /// Interior column of the whole grid that this grid's first interior column is (0; a
    /// block of a grid cut along x, `decomp`, starts further right): x and r are computed
    /// from the whole grid's column, so a block's geometry is the whole grid's to the bit.
    pub i0: usize,
}

impl Layout {
    pub fn new(deck: &Deck) -> Layout {
        let g = &deck.grid;
        let nx = g.cells[0];
        let ny = g.cells[1];
        let w = nx + 2 * GHOST + 1;
        let h = ny + 2 * GHOST + 1;
        let dx = ((g.upper_m[0] - g.lower_m[0]) / nx as f64) as f32;
        // 1D: unit cross-section (1 m²), so masses are per unit area.
        let dy = if g.dim > 1 {
            ((g.upper_m[1] - g.lower_m[1]) / ny as f64) as f32
        } else {
            1.0
        };
        Layout {
            dim: g.dim,
            nx,
            ny,
            w,
            h,
            n: w * h,
            nmat: deck.materials.len(),
            axisymmetric: g.geometry == Geometry::Axisymmetric,
            strength: deck.materials.iter().any(|m| m.solid.is_some()),
            damage: deck.materials.iter().any(|m| {
                m.solid
                    .as_ref()
                    .map(|s| s.damage.is_some())
                    .unwrap_or(false)
            }),
            solid_mask: deck
                .materials
                .iter()
                .enumerate()
                .filter(|(_, m)| m.solid.is_some())
                .map(|(k, _)| 1u32 << k)
                .sum(),
            pure1: false,
            plic: deck.hydro.plic,
            dx,
            dy,
            x0: g.lower_m[0] as f32,
            y0: if g.dim > 1 { g.lower_m[1] as f32 } else { 0.0 },
            i0: 0,
        }
    }
    #[inline(always)]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        i + self.w * j
    }
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }
    /// Signed radius (or x) of node column i.
    #[inline(always)]
    pub fn x_node(&self, i: usize) -> f32 {
        self.x0 + ((i + self.i0) as f32 - GHOST as f32) * self.dx
    }
    /// Signed centre of cell column i (negative for ghosts across the axis).
    #[inline(always)]
    pub fn x_cell(&self, i: usize) -> f32 {
        self.x0 + ((i + self.i0) as f32 - GHOST as f32 + 0.5) * self.dx
    }
    #[inline(always)]
    pub fn y_cell(&self, j: usize) -> f32 {
        self.y0 + (j as f32 - GHOST as f32 + 0.5) * self.dy
    }
    /// Cell volume, signed in axisymmetry (ghosts across the axis are negative) so that
    /// ratios ΔV/V mirror correctly; masses use its magnitude. Method notes §3.1:
    /// V = 2π r_c Δr Δz (exact for the annulus), planar V = Δx Δy.
    #[inline(always)]
    pub fn volume(&self, i: usize) -> f32 {
        if self.axisymmetric {
            TWO_PI * self.x_cell(i) * self.dx * self.dy
        } else {
            self.dx * self.dy
        }
    }
    /// |Volume| that carries a cell's mass in the nodal mass and the axial force: ghost
    /// columns use their mirror cell's volume, so a ghost holds exactly its mirror's mass
    /// (at an outer radial wall the ghost annulus would otherwise be larger than its image).
    #[inline(always)]
    pub fn mass_volume(&self, i: usize) -> f32 {
        let src = if i < GHOST {
            2 * GHOST - 1 - i
        } else if i >= GHOST + self.nx {
            (2 * (GHOST + self.nx) - 1).saturating_sub(i).max(GHOST)
        } else {
            i
        };
        self.volume(src).abs()
    }
    /// Area of the x- (radial) face at node column i: 2π r_i Δz, or Δy.
    #[inline(always)]
    pub fn area_x(&self, i: usize) -> f32 {
        if self.axisymmetric {
            TWO_PI * self.x_node(i) * self.dy
        } else {
            self.dy
        }
    }
    /// Area of the y- (axial) face of cell column i: 2π r_c Δr, or Δx.
    #[inline(always)]
    pub fn area_y(&self, i: usize) -> f32 {
        if self.axisymmetric {
            TWO_PI * self.x_cell(i) * self.dx
        } else {
            self.dx
        }
    }
    /// The column geometry both backends use, in f32 as computed here: x_node, x_cell,
    /// volume, mass_volume, area_x, area_y for columns 0..=W, one block of W + 1 each (the
    /// GPU reads this table, `geom` in common.wgsl, rather than recomputing it: a fused
    /// multiply-add there rounds r differently, and at a transmitting radial side the
    /// boundary node's forces cancel only as well as its geometry does).
    pub fn geometry_table(&self) -> Vec<f32> {
        let fs: [fn(&Layout, usize) -> f32; 6] = [
            Layout::x_node,
            Layout::x_cell,
            Layout::volume,
            Layout::mass_volume,
            Layout::area_x,
            Layout::area_y,
        ];
        fs.iter()
            .flat_map(|f| (0..=self.w).map(move |i| f(self, i)))
            .collect()
    }
    /// Viscosity length ℓ (method notes §4.1): Δx in 1D, min(Δx, Δy) in 2D.
    pub fn q_length(&self) -> f32 {
        if self.dim == 1 {
            self.dx
        } else {
            self.dx.min(self.dy)
        }
    }
    /// Whether material m has strength state (`solid` in shaders/materials/strength.wgsl).
    #[inline(always)]
    pub fn solid(&self, m: usize) -> bool {
        (self.solid_mask >> m) & 1 == 1
    }
    /// Materials with strength state.
    #[inline(always)]
    pub fn nsolid(&self) -> usize {
        BITS_SET[(self.solid_mask & 0xff) as usize] as usize
    }
    /// Index of strength component q of solid material m in cell c: the solids are stored
    /// one after another, a solid's slot counting the solids before it (`sidx` in
    /// shaders/materials/strength.wgsl). Only for solids (`solid(m)`): a fluid has no slot.
    #[inline(always)]
    pub fn sidx(&self, q: usize, m: usize, c: usize) -> usize {
        debug_assert!(self.solid(m), "strength state of fluid material {m}");
        let slot = BITS_SET[(self.solid_mask & ((1u32 << m) - 1) & 0xff) as usize] as usize;
        (q * self.nsolid() + slot) * self.n + c
    }
    /// The indices of all strength components [S_XX, S_YY, S_XY, S_EPS, S_DMG] of solid
    /// material m in cell c: `sidx` of each, from one slot lookup.
    #[inline(always)]
    pub fn sidx_all(&self, m: usize, c: usize) -> [usize; 5] {
        let first = self.sidx(0, m, c);
        let stride = self.nsolid() * self.n;
        std::array::from_fn(|q| first + q * stride)
    }
    /// Quiet tiles along x and y (the last ones may be partial).
    pub fn tiles_xy(&self) -> (usize, usize) {
        (self.nx.div_ceil(TILE), self.ny.div_ceil(TILE))
    }
    pub fn ntiles(&self) -> usize {
        let (tx, ty) = self.tiles_xy();
        tx * ty
    }
    /// First word of the live flags in the control block's tile tail.
    pub fn tile_live_word(&self) -> usize {
        TILE_OCC + 2 * self.ntiles()
    }
    /// Words of the control block's tile tail (`TILE_LIVE_STEPS`, `TILE_OCC`).
    pub fn tile_words(&self) -> usize {
        self.tile_live_word() + self.ntiles()
    }
    /// The tile tail as a run starts: nothing is known, so every tile counts as occupied at
    /// the start of both earlier steps and is live; nothing counted yet.
    pub fn initial_tile_words(&self) -> Vec<u32> {
        let mut v = vec![1u32; self.tile_words()];
        v[..TILE_OCC].fill(0);
        v
    }
    /// Entries of the strength state array (one entry when no material has strength).
    pub fn strength_len(&self) -> usize {
        if self.strength {
            NS * self.nsolid() * self.n
        } else {
            1
        }
    }
    /// Faces on the domain boundary, one accumulator slot each: x-low by row, x-high by row,
    /// y-low by column, y-high by column.
    pub fn perimeter(&self) -> usize {
        2 * self.ny + 2 * self.nx
    }
    /// Slots of the low and high faces of interior cell (i, j) along `dir` that lie on the
    /// domain boundary (`boundary_slots` in advect_cell.wgsl).
    #[inline(always)]
    pub fn boundary_slots(&self, dir: usize, i: usize, j: usize) -> (Option<usize>, Option<usize>) {
        let (k, n, row) = if dir == 0 {
            (i - GHOST, self.nx, j - GHOST)
        } else {
            (j - GHOST, self.ny, i - GHOST)
        };
        let (base, len) = if dir == 0 {
            (0, self.ny)
        } else {
            (2 * self.ny, self.nx)
        };
        (
            (k == 0).then_some(base + row),
            (k + 1 == n).then_some(base + len + row),
        )
    }
    /// Per material, the boundary-face accumulators (m·P + slot) summed by side: x_low,
    /// x_high, y_low, y_high.
    pub fn inflow_by_side(&self, bflux: &[f64]) -> Vec<[f64; 4]> {
        let p = self.perimeter();
        let bounds = [0, self.ny, 2 * self.ny, 2 * self.ny + self.nx, p];
        (0..self.nmat)
            .map(|m| {
                let mut s = [0f64; 4];
                for (k, sk) in s.iter_mut().enumerate() {
                    *sk = bflux[m * p + bounds[k]..m * p + bounds[k + 1]].iter().sum();
                }
                s
            })
            .collect()
    }
    /// Nodes on the domain boundary, one energy accumulator slot each: x-low by node row,
    /// x-high by node row, y-low by node column, y-high by node column (corner nodes in the
    /// x slots; the y slots of the corner columns stay empty; in 1D only the x sides).
    pub fn node_perimeter(&self) -> usize {
        2 * (self.ny + 1) + 2 * (self.nx + 1)
    }
    /// Slot of node (i, j) when it lies on the domain boundary (`boundary_node_slot` in
    /// common.wgsl).
    #[inline(always)]
    pub fn boundary_node_slot(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (i - GHOST, j - GHOST);
        if a == 0 {
            Some(b)
        } else if a == self.nx {
            Some(self.ny + 1 + b)
        } else if self.dim > 1 && b == 0 {
            Some(2 * (self.ny + 1) + a)
        } else if self.dim > 1 && b == self.ny {
            Some(2 * (self.ny + 1) + self.nx + 1 + a)
        } else {
            None
        }
    }
    pub fn interior_cell(&self, i: usize, j: usize) -> bool {
        i >= GHOST && i < GHOST + self.nx && j >= GHOST && j < GHOST + self.ny
    }
}

crate::wgsl_struct! {
    /// The uniform parameter block (`struct Params` in the generated WGSL header).
    pub struct Params {
        pub cfl: f32 = "f32",
        pub growth: f32 = "f32",
        pub dt_max: f32 = "f32",
        pub dt_min: f32 = "f32",
        pub dt_initial: f32 = "f32",
        pub q_quad: f32 = "f32",
        pub q_lin: f32 = "f32",
        pub node_mass_min: f32 = "f32",
        /// Volume fractions below this are not a material's presence (deck hydro.volume_fraction_min).
        pub vf_min: f32 = "f32",
        /// Safety factor of the advective (per-sweep Courant) bound on dt (deck time.cfl_advection).
        pub cfl_advection: f32 = "f32",
        pub _pad1: f32 = "f32",
        pub _pad2: f32 = "f32",
        /// Per boundary (x_low, x_high, y_low, y_high): BC code, velocity, t_start, t_stop.
        pub bc_kind: [u32; 4] = "vec4<u32>",
        pub bc_velocity: [f32; 4] = "vec4<f32>",
        pub bc_t_start: [f32; 4] = "vec4<f32>",
        pub bc_t_stop: [f32; 4] = "vec4<f32>",
        /// Reference (far-field) pressure of an open side [Pa].
        pub bc_pressure: [f32; 4] = "vec4<f32>",
        /// Array columns [.x, .y) and rows [.z, .w) of the cells that may set dt and whose
        /// volume check counts: every interior cell, or a block's own (`decomp`: a halo
        /// cell near a cut is not exact, so it may neither set dt nor hide an owned error).
        pub own_cells: [u32; 4] = "vec4<u32>",
    }
}

crate::wgsl_struct! {
    /// The control block in GPU memory (`struct Control`): time and step live on the device and
    /// are read back by the host every N steps only.
    pub struct Control {
        /// Time at the start of the current step, and its Kahan compensation.
        pub t: f32 = "f32",
        pub t_comp: f32 = "f32",
        pub dt: f32 = "f32",
        pub dt_prev: f32 = "f32",
        pub step: u32 = "u32",
        /// 1 while stepping; 0 once t reached t_stop (or on error). (`active` is a word WGSL
        /// reserves.)
        pub running: u32 = "u32",
        pub t_stop: f32 = "f32",
        pub error: u32 = "u32",
        pub error_cell: u32 = "u32",
        /// Index of the cell that controlled the last dt.
        pub dt_cell: u32 = "u32",
        /// This step's dt before it was cut to land on t_stop: the next step grows from it
        /// (dt_finalize), so a stop neither slows the run nor hands on the clock's round-off.
        pub dt_full: f32 = "f32",
        /// Sound speed and viscosity of `dt_cell` when dt_finalize set dt (the time-step
        /// watch reports them: the arrays themselves are scratch by the step's end).
        pub dt_cs: f32 = "f32",
        pub dt_q: f32 = "f32",
        pub _pad: [u32; 3] = "array<u32, 3>",
    }
}

impl Params {
    pub fn new(deck: &Deck, layout: &Layout) -> Params {
        let mut p = Params {
            cfl: deck.time.cfl as f32,
            cfl_advection: deck.time.cfl_advection as f32,
            growth: deck.time.growth as f32,
            dt_max: deck.time.dt_max_s as f32,
            dt_min: deck.time.dt_min_s as f32,
            dt_initial: deck.time.dt_initial_s.unwrap_or(0.0) as f32,
            q_quad: deck.hydro.q_quadratic as f32,
            q_lin: deck.hydro.q_linear as f32,
            vf_min: deck.hydro.volume_fraction_min as f32,
            ..Default::default()
        };
        let rho_min = deck
            .materials
            .iter()
            .map(|m| m.rho0_kg_m3)
            .fold(f64::INFINITY, f64::min) as f32;
        let v_min = layout.volume(GHOST).abs();
        p.node_mass_min = NODE_MASS_MIN_FRACTION * rho_min * v_min;
        for (k, bc) in deck.boundaries.iter().enumerate() {
            let (kind, v, t0, t1) = match *bc {
                Bc::Wall | Bc::Axis => (BC_WALL, 0.0, 0.0, 0.0),
                Bc::Clamped => (BC_CLAMPED, 0.0, 0.0, 0.0),
                Bc::Transmit => (BC_TRANSMIT, 0.0, 0.0, 0.0),
                Bc::NonReflecting { pressure_pa } => {
                    p.bc_pressure[k] = pressure_pa as f32;
                    (BC_OPEN, 0.0, 0.0, 0.0)
                }
                Bc::Velocity {
                    velocity_m_s,
                    t_start_s,
                    t_stop_s,
                } => (
                    BC_VELOCITY,
                    velocity_m_s as f32,
                    t_start_s as f32,
                    t_stop_s.min(f32::MAX as f64) as f32,
                ),
            };
            p.bc_kind[k] = kind;
            p.bc_velocity[k] = v;
            p.bc_t_start[k] = t0;
            p.bc_t_stop[k] = t1;
        }
        let (g, nx, ny) = (GHOST as u32, layout.nx as u32, layout.ny as u32);
        p.own_cells = [g, g + nx, g, g + ny];
        p
    }
    /// `own_cells` as the array columns and rows they are.
    pub fn owned_ranges(&self) -> [std::ops::Range<usize>; 2] {
        let o = self.own_cells.map(|x| x as usize);
        [o[0]..o[1], o[2]..o[3]]
    }

    /// Prescribed normal velocity of boundary k at time t (walls: 0; outside the window of a
    /// velocity boundary: 0, a wall).
    #[inline(always)]
    pub fn bc_normal_velocity(&self, k: usize, t: f32) -> f32 {
        if self.bc_kind[k] == BC_VELOCITY && t >= self.bc_t_start[k] && t < self.bc_t_stop[k] {
            self.bc_velocity[k]
        } else {
            0.0
        }
    }
}

/// Does the scene have an open (mass-exchanging) boundary?
pub fn has_open_boundary(p: &Params, dim: usize) -> bool {
    (0..2 * dim).any(|k| p.bc_kind[k] != BC_WALL && p.bc_kind[k] != BC_CLAMPED)
}

/// Format an f32 so that WGSL reads back the identical value.
pub fn wgsl_f32(x: f32) -> String {
    if x == f32::MAX {
        return "3.4028235e38".into();
    }
    let s = format!("{x:e}");
    if s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// The generated WGSL header: layout constants shared with the CPU path, and the structs
/// both sides read (`Params`, `Control`, `MaterialParams`, from their Rust definitions).
pub fn wgsl_header(l: &Layout, ke_fix: bool, has_void: bool, gas_mask: u32) -> String {
    use crate::wgsl::WgslStruct;
    let (tx, ty) = l.tiles_xy();
    let structs = [
        Params::wgsl(),
        Control::wgsl_with_tail(CONTROL_TAIL),
        crate::materials::MaterialParams::wgsl(),
    ]
    .join("\n");
    structs
        + &crate::materials::models::Strength::wgsl_constants()
        + &crate::materials::models::Eos::wgsl_all()
        + &crate::materials::models::Damage::wgsl_all()
        + &format!(
        "// generated by src/layout.rs: do not edit\n\
         const G: u32 = {g}u;\nconst NX: u32 = {nx}u;\nconst NY: u32 = {ny}u;\n\
         const W: u32 = {w}u;\nconst H: u32 = {h}u;\nconst N: u32 = {n}u;\nconst NMAT: u32 = {nmat}u;\n\
         const DIM: u32 = {dim}u;\nconst AXISYM: bool = {ax};\nconst HAS_STRENGTH: bool = {hs};\nconst HAS_DAMAGE: bool = {hd};\nconst NS: u32 = {ns}u;\nconst SOLID_MASK: u32 = {smask}u;\nconst NSOLID: u32 = {nsolid}u;\nconst KE_FIX: bool = {ke};\nconst HAS_VOID: bool = {hv};\nconst PURE1: bool = {p1};\nconst PLIC: bool = {plic};\nconst NORMAL_MIN: f32 = {nmin};\n\
         const DX: f32 = {dx};\nconst DY: f32 = {dy};\nconst X0: f32 = {x0};\nconst Y0: f32 = {y0};\n\
         const TWO_PI: f32 = {tp};\nconst PURE_TOL: f32 = {pt};\nconst DT_DIV_SAFE: f32 = {dds};\nconst GAS_MASK: u32 = {gm}u;\nconst GAS_MAX_SHRINK: f32 = {gms};\n\
         const DT_FIRST_FRACTION: f32 = {dff};\nconst QLEN: f32 = {ql};\n\
         const BC_WALL: u32 = {bw}u;\nconst BC_TRANSMIT: u32 = {bt}u;\nconst BC_VELOCITY: u32 = {bv}u;\nconst BC_OPEN: u32 = {bo}u;\nconst BC_CLAMPED: u32 = {bcl}u;\n\
         const DRAINED_NODE: f32 = {dn};\n\
         const SLIVER_KEEP: u32 = {sk}u;\nconst SLIVER_DISCARD: u32 = {sd}u;\n\
         const ERR_NAN: u32 = {en}u;\nconst ERR_DT_MIN: u32 = {edt}u;\nconst ERR_VOLUME: u32 = {ev}u;\n\
         const TILE: u32 = {tile}u;\nconst TX: u32 = {tx}u;\nconst TY: u32 = {ty}u;\nconst NT: u32 = {nt}u;\n\
         const TILE_LIVE_STEPS: u32 = {tls}u;\nconst TILE_STEPS: u32 = {tst}u;\nconst TILE_OCC: u32 = {tocc}u;\nconst TILE_LIVE: u32 = {tlive}u;\nconst SV_PLANES: u32 = {svp}u;\n",
        g = GHOST,
        nx = l.nx,
        ny = l.ny,
        w = l.w,
        h = l.h,
        n = l.n,
        nmat = l.nmat,
        dim = l.dim,
        ax = l.axisymmetric,
        hs = l.strength,
        hd = l.damage,
        ns = NS,
        smask = l.solid_mask,
        nsolid = l.nsolid(),
        ke = ke_fix,
        hv = has_void,
        p1 = l.pure1,
        plic = l.plic,
        nmin = wgsl_f32(crate::model::interface::NORMAL_MIN as f32),
        dx = wgsl_f32(l.dx),
        dy = wgsl_f32(l.dy),
        x0 = wgsl_f32(l.x0),
        y0 = wgsl_f32(l.y0),
        tp = wgsl_f32(TWO_PI),
        pt = wgsl_f32(PURE_TOLERANCE),
        dds = wgsl_f32(DT_DIV_SAFE),
        gm = gas_mask,
        gms = wgsl_f32(crate::model::closure::GAS_MAX_SHRINK),
        dff = wgsl_f32(DT_FIRST_FRACTION),
        ql = wgsl_f32(l.q_length()),
        bw = BC_WALL,
        bt = BC_TRANSMIT,
        bv = BC_VELOCITY,
        bcl = BC_CLAMPED,
        bo = BC_OPEN,
        dn = wgsl_f32(crate::model::advection::DRAINED_NODE as f32),
        sk = SLIVER_KEEP,
        sd = SLIVER_DISCARD,
        en = ERR_NAN,
        edt = ERR_DT_MIN,
        ev = ERR_VOLUME,
        tile = TILE,
        nt = l.ntiles(),
        tls = TILE_LIVE_STEPS,
        tst = TILE_STEPS,
        tocc = TILE_OCC,
        tlive = l.tile_live_word(),
        svp = l.strength_len() / l.n,
    )
}

/// The member the WGSL control block has after its fixed ones: the quiet-tile words
/// (`TILE_LIVE_STEPS`, `TILE_STEPS`, `TILE_OCC`), on the GPU only (the CPU path keeps them in
/// `cpu::tiles::Tiles`). It rides in the control block because every pass binds that, and
/// a binding of its own would take advect_cell past the 16 storage buffers a stage has on
/// GL adapters.
pub const CONTROL_TAIL: &str = "tiles: array<u32>";

#[cfg(test)]
mod tests {
    use super::*;

    /// `sidx_all` is `sidx` of each component, for every solid mask of four materials.
    #[test]
    fn sidx_all_is_sidx() {
        let (nx, ny) = (5, 3);
        let (w, h) = (nx + 2 * GHOST + 1, ny + 2 * GHOST + 1);
        let mut l = Layout {
            dim: 2,
            nx,
            ny,
            w,
            h,
            n: w * h,
            nmat: 4,
            axisymmetric: false,
            strength: true,
            damage: false,
            solid_mask: 0,
            pure1: false,
            plic: true,
            dx: 1.0,
            dy: 1.0,
            x0: 0.0,
            y0: 0.0,
            i0: 0,
        };
        for mask in 1u32..16 {
            l.solid_mask = mask;
            for m in (0..4).filter(|&m| l.solid(m)) {
                for c in [0, 7, l.n - 1] {
                    let all = l.sidx_all(m, c);
                    for (q, &ix) in all.iter().enumerate() {
                        assert_eq!(ix, l.sidx(q, m, c), "mask {mask:b}, material {m}, q {q}");
                    }
                }
            }
        }
    }
}
