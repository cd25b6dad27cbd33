//! Per-pass views of the CPU fields: each pass receives a struct holding exactly the arrays
//! its row of the pass table (`src/passes.rs`) names, under the same names as its kernel's
//! bindings, instead of all of `Fields`. A read-only array is a `&Buf` (it cannot hand out a
//! writer), a written one a `WriteOnly` (a writer, no reads), a read-write one a `ReadWrite`
//! (both); each holds its array exclusively for the pass. A view is taken from the row on
//! every dispatch: a name the row lacks, an access other than the row's, or a row entry the
//! view leaves out stops the run there, and the shipped decks together dispatch every pass
//! (tests/fingerprints.rs), so the CPU and the GPU cannot drift apart in what a pass touches.

use std::ops::Deref;

use super::{Buf, CpuControl, Fields, Out};
use crate::passes::{Access, Arr, Row};

/// An array a pass writes without reading it (`Access::Write`).
pub struct WriteOnly<'a, R>(&'a mut Buf<R>);

impl<R> WriteOnly<'_, R> {
    /// The writer threads share (each writes its own entries).
    pub fn writer(&self) -> Out<R> {
        self.0.out()
    }
    /// Overwrite the whole array.
    pub fn copy_from(&mut self, src: &[R])
    where
        R: Copy,
    {
        self.0.copy_from_slice(src)
    }
}

/// An array a pass reads and writes (`Access::ReadWrite`).
pub struct ReadWrite<'a, R>(&'a mut Buf<R>);

impl<R> ReadWrite<'_, R> {
    pub fn writer(&self) -> Out<R> {
        self.0.out()
    }
}

impl<R> Deref for ReadWrite<'_, R> {
    type Target = Buf<R>;
    fn deref(&self) -> &Buf<R> {
        self.0
    }
}

/// The field arrays of a step, each handed out once.
pub struct Slots<'a, R> {
    /// On the stack: a view is taken per pass per step, so no allocation.
    slots: [Option<&'a mut Buf<R>>; Arr::COUNT],
}

impl<R> Fields<R> {
    /// Split the fields into their arrays (to be taken by views) and the control block.
    pub fn split(&mut self) -> (Slots<'_, R>, &mut CpuControl<R>) {
        let Fields {
            vf: [vf0, vf1],
            rho: [rho0, rho1],
            e: [e0, e1],
            pm,
            ph,
            cs,
            q,
            p_half,
            ux: [ux0, ux1, ux2],
            uy: [uy0, uy1, uy2],
            vflux_x,
            vflux_y,
            mflux,
            mpost,
            sv: [sv0, sv1],
            dep,
            sh,
            dke,
            disc,
            bflux,
            bnode,
            ctrl,
        } = self;
        let mut slots: [Option<&mut Buf<R>>; Arr::COUNT] = std::array::from_fn(|_| None);
        for (a, b) in [
            (Arr::Vf(0), vf0),
            (Arr::Vf(1), vf1),
            (Arr::Rho(0), rho0),
            (Arr::Rho(1), rho1),
            (Arr::E(0), e0),
            (Arr::E(1), e1),
            (Arr::Pm, pm),
            (Arr::Ph, ph),
            (Arr::Cs, cs),
            (Arr::Q, q),
            (Arr::PHalf, p_half),
            (Arr::Ux(0), ux0),
            (Arr::Ux(1), ux1),
            (Arr::Ux(2), ux2),
            (Arr::Uy(0), uy0),
            (Arr::Uy(1), uy1),
            (Arr::Uy(2), uy2),
            (Arr::VfluxX, vflux_x),
            (Arr::VfluxY, vflux_y),
            (Arr::Mflux, mflux),
            (Arr::Mpost, mpost),
            (Arr::Sv(0), sv0),
            (Arr::Sv(1), sv1),
            (Arr::Dep, dep),
            (Arr::Sh, sh),
            (Arr::Dke, dke),
            (Arr::Disc, disc),
            (Arr::Bflux, bflux),
            (Arr::Bnode, bnode),
        ] {
            slots[a.index()] = Some(b);
        }
        (Slots { slots }, ctrl)
    }
}

/// Row entries the CPU path keeps in its own variables rather than in arrays: the parameter
/// and material blocks and the geometry (`Layout`, `Params`, the material slice), the control
/// block and the first bad cell (`CpuControl`), and the GPU's reduction partials (the CPU
/// reduces in registers).
pub fn host_side(a: Arr) -> bool {
    matches!(
        a,
        Arr::Params
            | Arr::Mats
            | Arr::Ctrl
            | Arr::Err
            | Arr::Geom
            | Arr::PartDt
            | Arr::PartCell
            | Arr::PartNan
            | Arr::PartSum
    )
}

impl<'a, R> Slots<'a, R> {
    /// The array the row binds under `name`, checked against the access the view declares.
    pub fn take(&mut self, row: &Row, name: &str, access: Access) -> &'a mut Buf<R> {
        // The volume fractions of a scene that holds them constant (passes::Row::constant):
        // the CPU path reads them from the arrays, which hold 1 and which it never writes.
        let io = row
            .get(name)
            .or_else(|| row.constant.iter().find(|io| io.name == name))
            .unwrap_or_else(|| panic!("pass {}: its row binds no array `{name}`", row.entry));
        assert_eq!(
            io.access, access,
            "pass {}: the view takes `{name}` as {access:?}, the pass table says {:?}",
            row.entry, io.access
        );
        // A borrower (passes::ALIASES) gets its owner's array; no pass binds both.
        self.slots[io.arr.storage().index()]
            .take()
            .unwrap_or_else(|| panic!("pass {}: `{name}` taken twice", row.entry))
    }
}

/// Check that a view names every array-valued entry of its row.
pub fn covers(row: &Row, names: &[&str]) {
    let want = row.io.iter().filter(|io| !host_side(io.arr)).count() + row.constant.len();
    assert_eq!(
        want,
        names.len(),
        "pass {}: the view holds {names:?}, the row {:?}",
        row.entry,
        row.io.iter().map(|io| io.name).collect::<Vec<_>>()
    );
}

macro_rules! view_field_ty {
    (r, $a:lifetime, $R:ident) => { &$a Buf<$R> };
    (w, $a:lifetime, $R:ident) => { WriteOnly<$a, $R> };
    (rw, $a:lifetime, $R:ident) => { ReadWrite<$a, $R> };
}
macro_rules! view_field_take {
    (r, $row:ident, $s:ident, $name:ident) => {
        &*$s.take($row, stringify!($name), Access::Read)
    };
    (w, $row:ident, $s:ident, $name:ident) => {
        WriteOnly($s.take($row, stringify!($name), Access::Write))
    };
    (rw, $row:ident, $s:ident, $name:ident) => {
        ReadWrite($s.take($row, stringify!($name), Access::ReadWrite))
    };
}

macro_rules! views {
    ($($(#[$doc:meta])* $view:ident = $entry:literal { $($kind:ident $field:ident),* $(,)? })*) => {$(
        $(#[$doc])*
        pub struct $view<'a, R> {
            $(pub $field: view_field_ty!($kind, 'a, R),)*
        }
        impl<'a, R> $view<'a, R> {
            pub const NAMES: &'static [&'static str] = &[$(stringify!($field)),*];
            pub fn take(row: &Row, s: &mut Slots<'a, R>) -> Self {
                assert_eq!(row.entry, $entry, "view {} for the wrong pass", stringify!($view));
                covers(row, Self::NAMES);
                $view { $($field: view_field_take!($kind, row, s, $field),)* }
            }
        }
    )*};
}

views! {
    /// `tile_occupancy`: the state words it scans for a set bit.
    TileOccupancy = "tile_occupancy" { r vf, r rho, r e, r sv, r ux, r uy }
    /// `eos_q_dt`: material pressures, the cell sound speed and q, and the stable step of
    /// every interior cell (the minimum stays on the host).
    EosQDt = "eos_q_dt" { r vf, r rho, r e, r sv, w pm, w cs, w q, r ux, r uy }
    /// `dt_finalize`: dt from the reduction (the control block is the host's); the sound
    /// speed and viscosity of the cell that set it.
    DtFinalize = "dt_finalize" { r cs, r q }
    /// `pdv_predict`: half-step pressures.
    PdvPredict = "pdv_predict" {
        r vf, r rho, r e, r pm, r q, r cs, r ux, r uy, w ph, w p_half
    }
    /// `pdv_correct`: the Lagrangian state update.
    PdvCorrect = "pdv_correct" {
        rw vf, rw rho, rw e, r pm, r ph, r p_half, r q, r vflux_x, r vflux_y
    }
    /// `accelerate`: Lagrangian node velocities.
    Accelerate = "accelerate" {
        r vf, r rho, r p_half, r q, r ux, r uy, w ux1, w uy1, r sh, rw bnode
    }
    /// `halo_nodes`: ghost nodes of one velocity copy.
    HaloNodes = "halo_nodes" { rw ux, rw uy }
    /// `flux_calc`: swept volumes of the Lagrangian step.
    FluxCalc = "flux_calc" { r ux, r uy, r ux1, r uy1, w vflux_x, w vflux_y }
    /// `halo_state`: ghost cells of one state copy.
    HaloState = "halo_state" { rw vf, rw rho, rw e, rw sv }
    /// `advect_cell`: one sweep of the cell remap.
    AdvectCell = "advect_cell" {
        r vf_in, r rho_in, r e_in, w vf_out, w rho_out, w e_out, r vflux_x, r vflux_y,
        w mflux, w mpost, r sv_in, w sv_out, rw bflux
    }
    /// `halo_sweep`: ghost values of the sweep's mass fluxes.
    HaloSweep = "halo_sweep" { rw mflux, rw mpost }
    /// `advect_mom`: one sweep of the momentum remap.
    AdvectMom = "advect_mom" {
        r mflux, r mpost, r ux_in, r uy_in, w ux_out, w uy_out,
        rw dke, rw disc, rw bnode
    }
    /// `stress_predict`: the half-step stress deviator.
    StressPredict = "stress_predict" { r vf, r rho, r e, r pm, r ux, r uy, r sv, w sh }
    /// `plasticity`: deviatoric update and radial return.
    Plasticity = "plasticity" {
        r vf, r rho, rw e, r pm, r ux, r uy, r ux1, r uy1, rw sv, w dep
    }
    /// `damage`: Johnson-Cook damage accumulation.
    Damage = "damage" { r vf, r e, r pm, rw sv, r dep }
    /// `ke_fix`: the remap's kinetic-energy defect back into internal energy.
    KeFix = "ke_fix" { r mpost, r dke, r vf, rw e }
    /// `sliver_target`: pick a receiving neighbour per sliver.
    SliverTarget = "sliver_target" { r vf, r rho, w mflux, w ph, r ux, r uy }
    /// `sliver_gather`: receivers take their slivers in.
    SliverGather = "sliver_gather" {
        rw vf, rw rho, rw e, rw sv, r mflux, r ph, r ux, r uy
    }
    /// `sliver_clear`: the sliver cells let go (and book what no neighbour took).
    SliverClear = "sliver_clear" {
        rw vf, rw rho, rw e, rw sv, r mflux, r ph, r ux, r uy, rw disc
    }
    /// `copy_state`: state copy 1 into copy 0 (the end of a 1D step's single sweep).
    CopyState = "copy_state" {
        r vf_in, r rho_in, r e_in, r sv_in, w vf_out, w rho_out, w e_out, w sv_out
    }
}
