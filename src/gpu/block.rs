//! What a block of a decomposed grid (`crate::decomp`) needs of its GPU: the step cut at
//! the dt reduction, so that the blocks' candidates can be reduced between the two
//! halves (the device's own `dt_finalize` then reduces the one winner it is handed), and
//! its arrays read and written in runs (the halo messages).

use super::GpuBackend;
use crate::cpu::dt::DT_NONE;
use crate::layout::Control;
use crate::passes::Arr;

/// A block's candidate for this step's dt, from its owned cells (`Params::own_cells`).
pub struct DtCandidate {
    /// The step, its cell (the block's array position; u32::MAX: none) and whether the cell
    /// is not finite, in `cpu::dt::better`'s terms.
    pub best: (f32, u32, bool),
    /// The sound speed and viscosity of that cell (0 where there is none).
    pub cs_q: (f32, f32),
    /// The first owned cell whose volume went non-positive (u32::MAX: none).
    pub vol_err: u32,
}

impl GpuBackend {
    /// The control block as the last readback left it.
    pub(crate) fn control_block(&self) -> Control {
        self.ctrl
    }

    /// Run towards `t_stop` (`advance_to`'s start, without the steps).
    pub(crate) fn start(&mut self, t_stop: f64) {
        if self.ctrl.error == 0 && self.failed().is_none() {
            let words: [u32; 2] = [1, (t_stop as f32).to_bits()];
            self.queue
                .write_buffer(self.buf(Arr::Ctrl), 20, bytemuck::cast_slice(&words));
            self.ctrl.running = 1;
            self.ctrl.t_stop = t_stop as f32;
        }
    }

    /// Where in this step's passes the dt reduction is handed over (after `eos_q_dt`).
    fn dt_cut(&self, parity: usize) -> usize {
        self.steps[parity]
            .iter()
            .position(|c| c.name == "dt_finalize")
            .expect("a step has a dt_finalize")
    }

    /// This step's passes up to and including `eos_q_dt`, and the block's candidate dt
    /// reduced from the workgroups' partials in `better`'s order (a total order: any order
    /// of reduction gives the device's winner).
    pub(crate) fn step_to_dt(&mut self) -> Result<DtCandidate, String> {
        let parity = (self.ctrl.step % 2) as usize;
        let cut = self.dt_cut(parity);
        let npart = crate::passes::dt_partials(&self.layout) as u64;
        let mut enc = self.encoder();
        let mut q = 0;
        self.record(&mut enc, &self.steps[parity][..cut], &mut q);
        self.resolve_timestamps(&mut enc, q);
        let parts = [
            (self.buf(Arr::PartDt), 0, 4 * npart),
            (self.buf(Arr::PartCell), 0, 4 * npart),
            (self.buf(Arr::PartNan), 0, 4 * npart),
            (self.buf(Arr::Err), 0, 4),
        ];
        let v = self
            .read_parts(enc, &parts)
            .map_err(|e| self.failing(format!("in step {} before its dt", self.ctrl.step), e))?;
        let dts: Vec<f32> = bytemuck::pod_collect_to_vec(&v[0]);
        let cells: Vec<u32> = bytemuck::pod_collect_to_vec(&v[1]);
        let nans: Vec<u32> = bytemuck::pod_collect_to_vec(&v[2]);
        let vol_err = u32::from_le_bytes(v[3][..4].try_into().expect("4 bytes"));
        let mut best = (DT_NONE, u32::MAX, false);
        for g in 0..npart as usize {
            let cand = (dts[g], cells[g], nans[g] != 0);
            if crate::cpu::dt::better(cand, best) {
                best = cand;
            }
        }
        let mut cs_q = (0.0, 0.0);
        if (best.1 as usize) < self.layout.n {
            let at = 4 * best.1 as u64;
            let v = self
                .read_parts(
                    self.encoder(),
                    &[(self.buf(Arr::Cs), at, 4), (self.buf(Arr::Q), at, 4)],
                )
                .map_err(|e| {
                    self.failing(format!("in step {}: reading cs and q", self.ctrl.step), e)
                })?;
            let f = |b: &[u8]| f32::from_le_bytes(b[..4].try_into().expect("4 bytes"));
            cs_q = (f(&v[0]), f(&v[1]));
        }
        Ok(DtCandidate {
            best,
            cs_q,
            vol_err,
        })
    }

    /// The rest of the step, from `dt_finalize` on, with the whole grid's winner `best` (its
    /// cell the whole grid's index) and volume error `vol_err` handed to the device; then
    /// `cs_q` as the winning cell's sound speed and viscosity (the device would read them
    /// at the whole grid's index in its own arrays; None: leave what dt_finalize set), and
    /// the control block read back.
    pub(crate) fn finish_step(
        &mut self,
        best: (f32, u32, bool),
        vol_err: u32,
        cs_q: Option<(f32, f32)>,
    ) -> Result<(), String> {
        let parity = (self.ctrl.step % 2) as usize;
        let cut = self.dt_cut(parity);
        let npart = crate::passes::dt_partials(&self.layout);
        let mut dts = vec![DT_NONE; npart];
        let mut cells = vec![u32::MAX; npart];
        let mut nans = vec![0u32; npart];
        (dts[0], cells[0], nans[0]) = (best.0, best.1, best.2 as u32);
        let w = |a: Arr, b: &[u8]| self.queue.write_buffer(self.buf(a), 0, b);
        w(Arr::PartDt, bytemuck::cast_slice(&dts));
        w(Arr::PartCell, bytemuck::cast_slice(&cells));
        w(Arr::PartNan, bytemuck::cast_slice(&nans));
        w(Arr::Err, &vol_err.to_le_bytes());
        let mut enc = self.encoder();
        let mut q = 0;
        self.record(&mut enc, &self.steps[parity][cut..], &mut q);
        self.resolve_timestamps(&mut enc, q);
        self.queue.submit([enc.finish()]);
        // dt_cs and dt_q are words 11 and 12 of the control block (the queue writes them
        // after the submission above, so over what dt_finalize set).
        if let Some((cs, q)) = cs_q {
            let words = [cs.to_bits(), q.to_bits()];
            self.queue
                .write_buffer(self.buf(Arr::Ctrl), 44, bytemuck::cast_slice(&words));
        }
        let c = self
            .read_ctrl_now()
            .map_err(|e| self.failing(format!("in step {}", self.ctrl.step), e))?;
        self.ctrl = c;
        self.sums_at = None;
        Ok(())
    }

    /// Record where a failure was met, once: the first failure stands, and a device error
    /// the device reported on its own (which `read_parts` hands on as the cause) gets this
    /// place.
    fn failing(&self, place: String, e: String) -> String {
        let first = self.failed();
        if first.is_none() || first.as_ref() == Some(&e) {
            self.fail(place, e.clone());
        }
        e
    }

    /// The control block from the device now (with the tile counts where tiles are
    /// skipped, as a batch's readback takes them).
    fn read_ctrl_now(&mut self) -> Result<Control, String> {
        use crate::layout::{TILE_LIVE_STEPS, TILE_STEPS};
        let fixed = std::mem::size_of::<Control>();
        let bytes = fixed + 12 * self.skip_tiles as usize;
        let v = self.read_parts(self.encoder(), &[(self.buf(Arr::Ctrl), 0, bytes as u64)])?;
        if self.skip_tiles {
            let w: [u32; 3] = bytemuck::pod_read_unaligned(&v[0][fixed..fixed + 12]);
            let live = w[TILE_LIVE_STEPS] as u64 | (w[TILE_LIVE_STEPS + 1] as u64) << 32;
            self.tile_counts = (live, w[TILE_STEPS] as u64);
        }
        Ok(bytemuck::pod_read_unaligned(&v[0][..fixed]))
    }

    /// Runs of f32 entries (array, first entry, entries) read in one map, one after another.
    pub(crate) fn read_runs(&self, runs: &[(Arr, usize, usize)]) -> Result<Vec<f32>, String> {
        let parts: Vec<(&wgpu::Buffer, u64, u64)> = runs
            .iter()
            .filter(|r| r.2 > 0)
            .map(|&(a, at, n)| (self.buf(a), 4 * at as u64, 4 * n as u64))
            .collect();
        if parts.is_empty() {
            return Ok(Vec::new());
        }
        let v = self
            .read_parts(self.encoder(), &parts)
            .map_err(|e| self.failing("reading a halo message".into(), e))?;
        Ok(v.iter()
            .flat_map(|b| bytemuck::pod_collect_to_vec::<u8, f32>(b))
            .collect())
    }

    /// Write runs of f32 entries (array, first entry, values); the device takes them before
    /// the next submission.
    pub(crate) fn write_runs(&self, runs: &[(Arr, usize, &[f32])]) {
        for &(a, at, v) in runs.iter().filter(|r| !r.2.is_empty()) {
            self.queue
                .write_buffer(self.buf(a), 4 * at as u64, bytemuck::cast_slice(v));
        }
    }

    /// Write a whole array's bytes (a block's state put back after a restart).
    pub(crate) fn write_array(&self, a: Arr, bytes: &[u8]) {
        self.queue.write_buffer(self.buf(a), 0, bytes);
    }

    /// The live tile-steps and steps counted (`live_tile_share`'s).
    pub(crate) fn tile_counts(&self) -> (u64, u64) {
        self.tile_counts
    }

    /// Go on from another backend's tile counts (a recut block's, `decomp`).
    pub(crate) fn add_tile_counts(&mut self, c: (u64, u64)) {
        self.tile_counts = (self.tile_counts.0 + c.0, self.tile_counts.1 + c.1);
    }

    /// Replace the control block (a loaded state's): its fixed members, and the tile
    /// words as a run starts, so that every tile is live in the next step and the counts
    /// start again (as `load_state_arrays` does); the cached sums are forgotten.
    pub(crate) fn set_control(&mut self, c: Control) {
        let mut words = bytemuck::bytes_of(&c).to_vec();
        words.extend_from_slice(bytemuck::cast_slice(&self.layout.initial_tile_words()));
        self.queue.write_buffer(self.buf(Arr::Ctrl), 0, &words);
        self.ctrl = c;
        self.tile_counts = (0, 0);
        self.sums_at = None;
    }
}

#[cfg(test)]
mod tests {
    use crate::decomp::{Decomposed, GpuPick, Local, Split};
    use crate::passes::Arr;
    use crate::solver::Backend;

    /// A device failure in one GPU block (a buffer destroyed under it) stops the blocks with
    /// the block and the place, and the driver turns it into an error, on every adapter.
    #[test]
    fn a_failing_gpu_block_stops_the_run_with_a_message() {
        let adapters = crate::gpu::adapters();
        assert!(
            !adapters.is_empty(),
            "no GPU adapter (CI has lavapipe and llvmpipe)"
        );
        let (d, src) = crate::deck::parse("bench", crate::bench::bench_deck(64, 100), None)
            .expect("bench deck");
        let scene = crate::scene::Scene::build(d, &src).expect("bench scene");
        for name in adapters {
            let mut b =
                Decomposed::<f32>::with_transport(&scene, [1, 2], Split::Even, Box::new(Local))
                    .and_then(|d| d.on_gpu(GpuPick::Adapter(name.clone())))
                    .expect("GPU blocks");
            let c = b.advance_to(1.0e3, 3);
            assert_eq!(c.step, 3);
            assert!(b.failure().is_none());
            b.blocks[1]
                .gpu
                .as_ref()
                .expect("a GPU block")
                .buf(Arr::Rho(0))
                .destroy();
            let c = b.advance_to(1.0e3, 3);
            let e = b
                .failure()
                .unwrap_or_else(|| panic!("{name}: no failure reported"));
            assert!(!c.running, "{name}: still running after {e}");
            assert!(c.step < 5, "{name}: {} steps after {e}", c.step);
            assert!(e.starts_with("block 1: in step 3"), "{name}: {e}");
            println!("{name}: {e}");
            let r = crate::run::run(&scene, &mut b, &crate::run::RunOptions::default());
            match r {
                Err(crate::run::RunError::Backend(m)) => assert!(m.contains("block 1"), "{m}"),
                Err(e) => panic!("{name}: another error: {e}"),
                Ok(_) => panic!("{name}: the run went on"),
            }
        }
    }
}
