//! Backends and the time loop. A backend executes the scene's schedule; the driver stops it
//! at output times, samples history, and turns a broken state into a clear report.

use std::fmt;

use crate::cpu::{self, Fields};
use crate::layout::{Layout, Params, ERR_DT_MIN, ERR_NAN, ERR_VOLUME, GHOST};
use crate::materials::MaterialParams;
use crate::passes;
use crate::real::Real;
use crate::scene::Scene;
use crate::schedule::{Pass, Schedule};

/// The control block as the host sees it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ControlHost {
    pub t: f64,
    pub dt: f64,
    pub step: u64,
    pub running: bool,
    pub error: u32,
    pub error_cell: u32,
    pub dt_cell: u32,
    /// Sound speed [m/s] and viscosity [Pa] of `dt_cell` when it set dt.
    pub dt_cs: f64,
    pub dt_q: f64,
}

/// Fields copied to the host (f32, the layout of `layout.rs`).
#[derive(Clone, Debug)]
pub struct HostFields {
    pub vf: Vec<f32>,
    pub rho: Vec<f32>,
    pub e: Vec<f32>,
    pub ux: Vec<f32>,
    pub uy: Vec<f32>,
    /// Strength state (layout.rs NS components per material; one entry without strength).
    pub sv: Vec<f32>,
}

pub trait Backend {
    /// "cpu" or "gpu".
    fn kind(&self) -> &'static str;
    /// Adapter (GPU) or thread count and precision (CPU).
    fn adapter(&self) -> String;
    /// Step until t reaches `t_stop` or `max_steps` more steps are done.
    fn advance_to(&mut self, t_stop: f64, max_steps: u64) -> ControlHost;
    fn control(&mut self) -> ControlHost;
    /// [mass, internal energy, kinetic energy, x-momentum, y-momentum] over the interior.
    fn sums(&mut self) -> [f64; 5];
    /// Booked so far, grid totals: [mass kg, energy J] of discarded slivers (cpu/sliver.rs)
    /// and the KE defect [J] kept out of the internal energy (advect_mom::defect_bound).
    fn booked(&mut self) -> [f64; 3];
    /// Mass of each material that entered through each side so far [kg] (x_low, x_high,
    /// y_low, y_high; negative: left), from the remap's boundary-face fluxes.
    fn inflow(&mut self) -> Vec<[f64; 4]>;
    /// Energy that entered through the domain's sides so far [J] (negative: left): the
    /// internal energy the remap moved through the boundary faces, and per boundary node
    /// the work of the outside in the Lagrangian step and the kinetic energy the remap moved
    /// past the node's interior share (advect_mom.rs::boundary_remap_energy).
    fn inflow_energy(&mut self) -> f64;
    fn fields(&mut self) -> HostFields;
    /// "f32" or "f64": the precision of the state.
    fn precision(&self) -> &'static str;
    /// Share of the tiles the passes computed over the run so far (`cpu::tiles`); None
    /// where every cell is computed every step.
    fn live_tile_share(&self) -> Option<f64> {
        None
    }
    /// Share of the (material, tile) pairs whose material the remap sweep computed over
    /// the run so far (`cpu::tiles::Tiles::mats`); None where it computes every material.
    fn live_material_share(&self) -> Option<f64> {
        None
    }
    /// Whose array layout a checkpoint of this backend holds, where not its own `kind`
    /// ("cpu" for GPU blocks, `decomp`; empty: its own).
    fn checkpoint_arrays(&self) -> &'static str {
        ""
    }
    /// A failure of the device the backend runs on (lost, a refused command, a failed
    /// readback), after which its results are not the state: the run stops and says so.
    fn failure(&self) -> Option<String> {
        None
    }
    /// Seconds spent in each pass over the run so far, where the backend times them.
    fn pass_seconds(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    /// Write the fields at `t` (`d`, derived from the assembled fields) as VTK image data
    /// into `dir`: one `.vti`, or for a decomposed run a piece per block and a `.pvti`
    /// that joins them (`decomp`).
    fn write_vti(
        &mut self,
        d: &crate::derived::Derived,
        t: f64,
        dir: &std::path::Path,
    ) -> Result<Vec<std::path::PathBuf>, String> {
        Ok(vec![crate::output::vtk::write_vti(d, t, dir)?])
    }
    /// Over MPI, on the ranks other than 0: do what rank 0's calls announce until it is
    /// done (`decomp::Decomposed`); nothing elsewhere.
    fn serve(&mut self) {}
    /// A decomposed run's blocks and their load (`decomp`), for the summary.
    fn decomposition(&self) -> Option<serde_json::Value> {
        None
    }
    /// Every array of the run's state by name, as raw bytes (a checkpoint).
    fn state_arrays(&mut self) -> crate::checkpoint::Arrays;
    /// Load the arrays of `state_arrays` (same layout, same backend and precision).
    fn load_state_arrays(
        &mut self,
        arrays: &std::collections::BTreeMap<String, Vec<u8>>,
    ) -> Result<(), String>;
}

/// `Backend::inflow_energy` from the boundary books: the energy plane of the face
/// accumulators (after the materials' mass planes), then the node accumulators.
pub fn inflow_energy_of(l: &Layout, bflux: &[f64], bnode: &[f64]) -> f64 {
    let (nm, p) = (l.nmat, l.perimeter());
    let faces: f64 = (0..p).map(|s| bflux[nm * p + s]).sum();
    faces + bnode.iter().sum::<f64>()
}

/// Copy a checkpoint's array into a field, refusing a missing one or another size.
pub fn load_array(
    arrays: &std::collections::BTreeMap<String, Vec<u8>>,
    key: &str,
    dst: &mut [u8],
) -> Result<(), String> {
    let src = arrays
        .get(key)
        .ok_or_else(|| format!("the checkpoint has no array \"{key}\""))?;
    if src.len() != dst.len() {
        return Err(format!(
            "array \"{key}\" holds {} bytes in the checkpoint, {} in this run's layout",
            src.len(),
            dst.len()
        ));
    }
    dst.copy_from_slice(src);
    Ok(())
}

/// The CPU path in precision R.
pub struct CpuBackend<R: Real> {
    pub layout: Layout,
    pub params: Params,
    pub mats: Vec<MaterialParams>,
    pub has_void: bool,
    pub ke_fix: bool,
    pub schedule: Schedule,
    /// The pass table's row of every pass in the schedule.
    rows: std::collections::HashMap<Pass, passes::Row>,
    pub f: Fields<R>,
    /// eos_q_dt's reduction handed to dt_finalize (the GPU keeps it in a buffer).
    pub(crate) pending_dt: Option<(R, u32, bool)>,
    /// Seconds spent per pass name (`ballista bench` prints them).
    pub pass_seconds: std::collections::BTreeMap<&'static str, f64>,
    /// Arithmetic done per pass name, where R counts it (`crate::flops::Counted`) and the
    /// pool has one thread (the tally is per thread: `bench::count_ops`).
    pub pass_ops: std::collections::BTreeMap<&'static str, crate::flops::Ops>,
    /// Which tiles the passes compute this step (`cpu::tiles`).
    pub tiles: cpu::tiles::Tiles,
}

impl<R: Real> CpuBackend<R> {
    pub fn new(scene: &Scene) -> Self {
        let l = scene.layout.clone();
        let mut f = Fields::<R>::new(&l);
        for k in 0..2 {
            f.vf[k].copy_from_slice(
                &scene
                    .vf
                    .iter()
                    .map(|x| R::of(*x as f64))
                    .collect::<Vec<_>>(),
            );
            f.rho[k].copy_from_slice(
                &scene
                    .rho
                    .iter()
                    .map(|x| R::of(*x as f64))
                    .collect::<Vec<_>>(),
            );
            f.e[k].copy_from_slice(&scene.e.iter().map(|x| R::of(*x as f64)).collect::<Vec<_>>());
        }
        // Every velocity copy with storage of its own starts at uⁿ (the x velocity between
        // the sweeps lives in the sound speed's, passes::ALIASES).
        let (ux0, uy0): (Vec<R>, Vec<R>) = (
            scene.ux.iter().map(|x| R::of(*x as f64)).collect(),
            scene.uy.iter().map(|x| R::of(*x as f64)).collect(),
        );
        for k in 0..3u8 {
            let own = |a: passes::Arr| a.storage() == a;
            if own(passes::Arr::Ux(k)) {
                f.ux[k as usize].copy_from_slice(&ux0);
            }
            if own(passes::Arr::Uy(k)) {
                f.uy[k as usize].copy_from_slice(&uy0);
            }
        }
        let schedule = Schedule::build(scene);
        // Scratch arrays share storage (passes::ALIASES): a schedule under which two of them
        // are live at once is a defect of the build (tests/pass_table.rs checks every deck).
        if let Err(e) = schedule.check_aliases(&l) {
            panic!("the schedule breaks the scratch aliasing: {e}");
        }
        // The table rows of every pass this backend dispatches (the ghost fills of the
        // initial state below included).
        let init = [Pass::HaloState(0), Pass::HaloState(1), Pass::HaloNodes(0)];
        let mut rows = std::collections::HashMap::new();
        for p in schedule.steps.iter().flatten().chain(&init) {
            rows.entry(*p).or_insert_with(|| passes::row(*p, &l));
        }
        let tiles = cpu::tiles::Tiles::new(&l, &scene.params, scene.skips_quiet_tiles());
        let mut b = CpuBackend {
            tiles,
            layout: l,
            params: scene.params,
            mats: scene.mats.clone(),
            has_void: scene.has_void,
            ke_fix: scene.deck.hydro.kinetic_energy_fix,
            schedule,
            rows,
            f,
            pending_dt: None,
            pass_seconds: Default::default(),
            pass_ops: Default::default(),
        };
        // Fill the ghosts of the initial state, as the GPU does (its control block starts
        // running; this one runs for the fill and then waits for advance_to).
        b.f.ctrl.running = 1;
        for p in init {
            b.exec(p);
        }
        b.f.ctrl.running = 0;
        b
    }

    /// Execute one pass of the schedule on the view its table row names.
    pub fn exec(&mut self, pass: Pass) {
        use cpu::view as v;
        if let Pass::TileOccupancy | Pass::TileLive = pass {
            // The tile passes write the tile flags the other passes read.
            let row = &self.rows[&pass];
            let (mut slots, ctrl) = self.f.split();
            if ctrl.running == 0 {
                return;
            }
            let step = ctrl.step;
            if pass == Pass::TileOccupancy {
                let fv = v::TileOccupancy::take(row, &mut slots);
                self.tiles.tile_occupancy(&self.layout, fv, step);
            } else {
                // No arrays: the tile flags are the CPU path's own.
                v::covers(row, &[]);
                self.tiles.tile_live();
            }
            return;
        }
        let (l, prm, mats) = (&self.layout, &self.params, &self.mats[..]);
        let tl = &self.tiles;
        let row = &self.rows[&pass];
        let (mut slots, ctrl) = self.f.split();
        // Every pass, the halos included, acts only while the clock runs: a step cut off
        // at t_stop leaves every array as it was (a halo of a copy that shares storage,
        // passes::ALIASES, would otherwise rewrite its owner's ghost frame).
        if ctrl.running == 0 {
            return;
        }
        let s = &mut slots;
        let (dt, t) = (ctrl.dt, ctrl.t.f64() as f32);
        let vf_min = R::of(prm.vf_min as f64);
        match pass {
            Pass::EosQDt { q } => {
                // The cells that may set dt: every interior one, or a block's own.
                let cells = Some(prm.owned_ranges());
                let fv = v::EosQDt::take(row, s);
                let r = cpu::dt::eos_q_dt(l, tl, prm, mats, q, cells, fv);
                self.pending_dt = Some(r);
            }
            Pass::DtFinalize => {
                let reduced = self.pending_dt.take().expect("eos_q_dt before dt_finalize");
                cpu::dt::dt_finalize(prm, ctrl, reduced, v::DtFinalize::take(row, s));
            }
            Pass::PdvPredict => {
                let fv = v::PdvPredict::take(row, s);
                cpu::pdv::pdv_predict(l, tl, prm, mats, dt, self.has_void, fv)
            }
            Pass::Accelerate => {
                cpu::accelerate::accelerate(l, tl, prm, dt, t, v::Accelerate::take(row, s))
            }
            Pass::HaloNodes(_) => cpu::halo::halo_nodes(l, prm, t, v::HaloNodes::take(row, s)),
            Pass::FluxCalc => cpu::flux_calc::flux_calc(l, tl, dt, v::FluxCalc::take(row, s)),
            Pass::PdvCorrect => {
                let fv = v::PdvCorrect::take(row, s);
                let counted = Some(prm.owned_ranges());
                if let Some(b) = cpu::pdv::pdv_correct(l, tl, prm, mats, self.has_void, counted, fv)
                {
                    ctrl.vol_err = ctrl.vol_err.min(b);
                }
            }
            Pass::StressPredict => {
                let fv = v::StressPredict::take(row, s);
                cpu::plasticity::stress_predict(l, tl, prm, mats, dt, fv)
            }
            Pass::Plasticity => {
                cpu::plasticity::plasticity(l, tl, prm, mats, dt, v::Plasticity::take(row, s))
            }
            Pass::Damage => cpu::damage::damage(l, tl, prm, mats, dt, v::Damage::take(row, s)),
            Pass::HaloState(_) => cpu::halo::halo_state(l, prm, tl, v::HaloState::take(row, s)),
            Pass::AdvectCell { dir, first, .. } => {
                let fv = v::AdvectCell::take(row, s);
                cpu::advect_cell::advect_cell(l, tl, vf_min, dir, first, self.has_void, fv)
            }
            Pass::HaloSweep { dir } => {
                cpu::halo::halo_sweep(l, prm, dir, v::HaloSweep::take(row, s))
            }
            Pass::AdvectMom { dir, first, .. } => {
                let fv = v::AdvectMom::take(row, s);
                cpu::advect_mom::advect_mom(l, tl, prm, t, dir, first, self.ke_fix, fv)
            }
            Pass::CopyState => cpu::copy_state::copy_state(l, v::CopyState::take(row, s)),
            Pass::KeFix => cpu::ke_fix::ke_fix(l, tl, prm, v::KeFix::take(row, s)),
            Pass::SliverTarget => {
                cpu::sliver::sliver_target(l, tl, prm, v::SliverTarget::take(row, s))
            }
            Pass::SliverGather => {
                cpu::sliver::sliver_gather(l, tl, prm, v::SliverGather::take(row, s))
            }
            Pass::SliverClear => cpu::sliver::sliver_clear(l, tl, v::SliverClear::take(row, s)),
            Pass::Advance => cpu::dt::advance(ctrl),
            Pass::TileOccupancy | Pass::TileLive => unreachable!("handled above"),
        }
    }
}

impl<R: Real> CpuBackend<R> {
    fn step(&mut self) {
        let parity = (self.f.ctrl.step % 2) as usize;
        let passes = self.schedule.steps[parity].clone();
        for p in passes {
            // On a pool of several threads the calling thread's tally misses the passes'
            // parallel work: none then, rather than a partial count.
            let ops0 = R::op_counts().filter(|_| rayon::current_num_threads() == 1);
            let t0 = std::time::Instant::now();
            self.exec(p);
            *self.pass_seconds.entry(p.name()).or_default() += t0.elapsed().as_secs_f64();
            if let (Some(a), Some(b)) = (ops0, R::op_counts()) {
                let e = self.pass_ops.entry(p.name()).or_default();
                *e = e.plus(&b.minus(&a));
            }
        }
    }
}

impl<R: Real> Backend for CpuBackend<R> {
    fn kind(&self) -> &'static str {
        "cpu"
    }
    fn adapter(&self) -> String {
        format!(
            "CPU, {} threads, {}, {}",
            rayon::current_num_threads(),
            if std::mem::size_of::<R>() == 4 {
                "f32"
            } else {
                "f64"
            },
            crate::cpu::wide::describe()
        )
    }
    fn advance_to(&mut self, t_stop: f64, max_steps: u64) -> ControlHost {
        self.f.ctrl.t_stop = R::of(t_stop);
        if self.f.ctrl.error == 0 {
            self.f.ctrl.running = 1;
        }
        let mut n = 0;
        while self.f.ctrl.running == 1 && n < max_steps {
            self.step();
            n += 1;
        }
        self.control()
    }
    fn control(&mut self) -> ControlHost {
        let c = &self.f.ctrl;
        ControlHost {
            t: c.t.f64() - c.t_comp.f64(),
            dt: c.dt_prev.f64(),
            step: c.step as u64,
            running: c.running == 1,
            error: c.error,
            error_cell: c.error_cell,
            dt_cell: c.dt_cell,
            dt_cs: c.dt_cs.f64(),
            dt_q: c.dt_q.f64(),
        }
    }
    fn sums(&mut self) -> [f64; 5] {
        cpu::reduce::reduce(&self.layout, &self.f)
    }
    fn inflow(&mut self) -> Vec<[f64; 4]> {
        let v: Vec<f64> = self.f.bflux.iter().map(|x| x.f64()).collect();
        self.layout.inflow_by_side(&v)
    }
    fn inflow_energy(&mut self) -> f64 {
        let f64s = |b: &[R]| b.iter().map(|x| x.f64()).collect::<Vec<f64>>();
        inflow_energy_of(&self.layout, &f64s(&self.f.bflux), &f64s(&self.f.bnode))
    }
    fn booked(&mut self) -> [f64; 3] {
        cpu::sliver::booked(&self.layout, &self.f)
    }
    fn fields(&mut self) -> HostFields {
        let cv = |b: &[R]| b.iter().map(|x| x.f64() as f32).collect::<Vec<f32>>();
        HostFields {
            vf: cv(&self.f.vf[0]),
            rho: cv(&self.f.rho[0]),
            e: cv(&self.f.e[0]),
            ux: cv(&self.f.ux[0]),
            uy: cv(&self.f.uy[0]),
            sv: cv(&self.f.sv[0]),
        }
    }
    fn live_tile_share(&self) -> Option<f64> {
        self.tiles.enabled.then(|| self.tiles.live_share())
    }
    fn live_material_share(&self) -> Option<f64> {
        self.tiles.enabled.then(|| self.tiles.live_material_share())
    }
    fn pass_seconds(&self) -> Vec<(&'static str, f64)> {
        self.pass_seconds.iter().map(|(k, v)| (*k, *v)).collect()
    }
    fn precision(&self) -> &'static str {
        if std::mem::size_of::<R>() == 4 {
            "f32"
        } else {
            "f64"
        }
    }
    fn state_arrays(&mut self) -> crate::checkpoint::Arrays {
        assert!(
            self.pending_dt.is_none(),
            "state taken inside a step (between eos_q_dt and dt_finalize)"
        );
        let mut v: crate::checkpoint::Arrays = self
            .f
            .arrays()
            .into_iter()
            .map(|(k, b)| (k.to_string(), bytemuck::cast_slice::<R, u8>(b).to_vec()))
            .collect();
        v.push(("ctrl".into(), self.f.ctrl.to_bytes()));
        v
    }
    fn load_state_arrays(
        &mut self,
        arrays: &std::collections::BTreeMap<String, Vec<u8>>,
    ) -> Result<(), String> {
        for (k, b) in self.f.arrays_mut() {
            load_array(arrays, k, bytemuck::cast_slice_mut::<R, u8>(b))?;
        }
        let c = arrays
            .get("ctrl")
            .ok_or("the checkpoint has no control block")?;
        self.f.ctrl = cpu::CpuControl::from_bytes(c)
            .ok_or("the checkpoint's control block has another size")?;
        self.pending_dt = None;
        // The occupancy scan trusts the last step's flags (a quiet tile still holds +0):
        // not for a state loaded over them.
        self.tiles.forget();
        Ok(())
    }
}

/// Why a run stopped early: the step, time, cell and fields that broke.
#[derive(Debug, Clone)]
pub struct Instability {
    pub step: u64,
    pub t_s: f64,
    pub reason: String,
    pub cell: (usize, usize),
    pub position_m: (f64, f64),
    pub state: String,
}

impl fmt::Display for Instability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "run unstable at step {}, t = {:.6e} s: {} in cell ({}, {}) at ({:.6e}, {:.6e}) m; {}",
            self.step,
            self.t_s,
            self.reason,
            self.cell.0,
            self.cell.1,
            self.position_m.0,
            self.position_m.1,
            self.state
        )
    }
}

impl std::error::Error for Instability {}

/// Describe a control-block error with the state of the offending cell.
pub fn instability(
    l: &Layout,
    ctrl: &ControlHost,
    fields: &HostFields,
    dt_min: f64,
) -> Option<Instability> {
    let reason = match ctrl.error {
        0 => return None,
        ERR_NAN => "non-finite field (NaN or Inf)".to_string(),
        ERR_DT_MIN if ctrl.step == 0 => format!(
            "the first time step (time.dt_initial, or {} × the CFL limit) is below time.dt_min = {dt_min:e} s: lower dt_min, raise cfl, or check the state of the controlling cell",
            crate::layout::DT_FIRST_FRACTION
        ),
        ERR_DT_MIN => format!("time step fell below dt_min = {dt_min:e} s"),
        ERR_VOLUME => {
            "a cell volume turned non-positive in the Lagrangian step (step too large)".to_string()
        }
        e => format!("error code {e}"),
    };
    Some(instability_at(
        l,
        ctrl.step,
        ctrl.t,
        reason,
        ctrl.error_cell as usize,
        fields,
    ))
}

/// The report of cell c (padded index) at a given step: position and per-material state.
pub fn instability_at(
    l: &Layout,
    step: u64,
    t_s: f64,
    reason: String,
    c: usize,
    fields: &HostFields,
) -> Instability {
    let (i, j) = (c % l.w, c / l.w);
    let mut state = String::new();
    for m in 0..l.nmat {
        let k = m * l.n + c;
        if k < fields.vf.len() {
            state += &format!(
                "material {m}: vf = {:e}, rho = {:e} kg/m³, e = {:e} J/kg; ",
                fields.vf[k], fields.rho[k], fields.e[k]
            );
        }
    }
    if c + l.w + 1 < fields.ux.len() {
        state += &format!(
            "corner velocities ux = [{:e}, {:e}, {:e}, {:e}] m/s",
            fields.ux[c],
            fields.ux[c + 1],
            fields.ux[c + l.w],
            fields.ux[c + l.w + 1]
        );
    }
    Instability {
        step,
        t_s,
        reason,
        cell: (i.saturating_sub(GHOST), j.saturating_sub(GHOST)),
        position_m: (
            l.x_cell(i) as f64,
            if l.dim > 1 { l.y_cell(j) as f64 } else { 0.0 },
        ),
        state,
    }
}
