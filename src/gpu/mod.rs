//! The GPU path: wgpu on any adapter (Vulkan, Metal, DX12, GL; software ones included).
//! Each pass of the schedule is a WGSL compute pipeline built from
//! `layout::wgsl_header` + `shaders::COMMON` (common.wgsl, materials/, model/) + generated bindings + `shaders/<pass>.wgsl`,
//! specialised per scene (constants for layout, ranges, sweep direction). One command buffer
//! carries a batch of steps; dt and t stay on the GPU and the host reads the control block
//! back once per batch.

mod block;
mod shaders;

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use crate::layout::{Control, Layout, Params, TILE_LIVE_STEPS, TILE_STEPS};
use crate::passes::{self, Access, Arr, Row};
use crate::scene::Scene;
use crate::schedule::{Pass, Schedule};
use crate::solver::{Backend, ControlHost, HostFields};

pub use crate::passes::WORKGROUP;
/// Steps per command buffer when the deck leaves sync_interval at 0.
pub const DEFAULT_SYNC_STEPS: u64 = 32;

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::all();
    wgpu::Instance::new(desc)
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// Every adapter wgpu finds, described as "name (backend, type)".
pub fn adapters() -> Vec<String> {
    let inst = instance();
    let list = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
    let mut out: Vec<String> = list.iter().map(|a| describe(&a.get_info())).collect();
    out.dedup();
    out
}

/// Is a hardware (non-CPU) GPU present?
pub fn hardware_adapter_present() -> bool {
    let inst = instance();
    let list = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
    list.iter()
        .any(|a| a.get_info().device_type != wgpu::DeviceType::Cpu)
}

/// One recorded dispatch: a pipeline, its bindings and the workgroup grid.
struct Cmd {
    /// The pass name (`Pass::name`; the per-pass timings' key).
    name: &'static str,
    pipeline: Arc<wgpu::ComputePipeline>,
    bind_group: wgpu::BindGroup,
    groups: (u32, u32),
}

/// Most bytes one readback maps at a time; a larger read goes through the same staging
/// buffer in pieces, so the host-visible memory a run holds stays bounded.
const STAGING_BYTES_MAX: u64 = 32 << 20;
/// Timestamp queries of one batch when the passes are timed (two per dispatch); a batch is
/// cut to fit. WebGPU's limit on one query set is 4096.
const TIMESTAMP_QUERIES: u32 = 4096;

/// Per-pass GPU timing (`GpuBackend::time_passes`): a timestamp before and after every
/// dispatch, each in its own compute pass, resolved with the batch's readback.
struct PassTiming {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    /// Nanoseconds per timestamp tick (`Queue::get_timestamp_period`).
    period_ns: f64,
    seconds: BTreeMap<&'static str, f64>,
}

/// The device limits the kernels of this scene use, from the pass table: storage buffers
/// per stage and bindings per group of the widest row, the largest array as one binding,
/// the workgroup shape and grid of `passes`. Everything else stays at WebGPU's downlevel
/// defaults: a run asks for what it needs and is refused, naming the limit, where an
/// adapter has less.
fn needed_limits(l: &Layout, rows: &[Row]) -> wgpu::Limits {
    let base = wgpu::Limits::downlevel_defaults();
    let storage = rows.iter().map(Row::storage_buffers).max().unwrap_or(0) as u32;
    let bindings = rows.iter().map(|r| r.io.len()).max().unwrap_or(0) as u32;
    let largest = largest_array(l).1;
    wgpu::Limits {
        max_storage_buffers_per_shader_stage: storage
            .max(base.max_storage_buffers_per_shader_stage),
        max_bindings_per_bind_group: bindings.max(base.max_bindings_per_bind_group),
        max_storage_buffer_binding_size: largest.max(base.max_storage_buffer_binding_size),
        max_buffer_size: largest.max(base.max_buffer_size),
        max_compute_workgroup_size_x: WORKGROUP.max(base.max_compute_workgroup_size_x),
        max_compute_invocations_per_workgroup: WORKGROUP
            .max(base.max_compute_invocations_per_workgroup),
        max_compute_workgroups_per_dimension: passes::MAX_GROUPS_X
            .max(base.max_compute_workgroups_per_dimension),
        ..base
    }
}

/// The largest array of the layout and its bytes (each array is one binding).
fn largest_array(l: &Layout) -> (Arr, u64) {
    Arr::ALL
        .into_iter()
        .map(|a| (a, (a.stored_len(l).max(1) * 4) as u64))
        .max_by_key(|x| x.1)
        .expect("arrays")
}

/// The limits of `need` that `have` does not meet, each as "name: needs N, the adapter
/// allows M".
fn missing_limits(need: &wgpu::Limits, have: &wgpu::Limits) -> Vec<String> {
    let mut short = Vec::new();
    need.check_limits_with_fail_fn(have, false, |name, need, allowed| {
        short.push(format!(
            "{name}: needs {need}, the adapter allows {allowed}"
        ))
    });
    short
}

pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    layout: Layout,
    /// Every array's buffer, indexed by `Arr::index`.
    buffers: Vec<wgpu::Buffer>,
    steps: [Vec<Cmd>; 2],
    /// The conservation-sum pass (built after the buffers exist).
    reduce: Option<Cmd>,
    n_sum_groups: u32,
    sync_steps: u64,
    pipelines: HashMap<String, Arc<wgpu::ComputePipeline>>,
    /// The control block as the last readback left it: the device changes it only inside a
    /// batch, and every batch ends in a readback, so the host never reads it separately.
    ctrl: Control,
    /// Conservation sums of the state at step `.0`, read with the control block at the end
    /// of the batch that reached it (the sum pass is recorded into every batch).
    sums_at: Option<(u32, [f64; 5])>,
    /// The one staging buffer every readback goes through, grown to at most
    /// STAGING_BYTES_MAX.
    staging: RefCell<Option<wgpu::Buffer>>,
    /// The first device failure (a validation error, a lost device, a failed map): the run
    /// stops and reports it instead of panicking or going on with bad data.
    failure: Arc<Mutex<Option<String>>>,
    timing: Option<PassTiming>,
    /// Quiet tiles are skipped (`Scene::skips_quiet_tiles`): the batch readback then takes
    /// the live tile-steps and the steps counted on the device (since the start or the
    /// restart, as the CPU path's `Tiles`).
    skip_tiles: bool,
    tile_counts: (u64, u64),
}

impl GpuBackend {
    /// Build the backend on the adapter whose description contains `adapter` (any if None).
    pub fn new(scene: &Scene, adapter: Option<&str>) -> Result<GpuBackend, String> {
        let inst = instance();
        let list = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        let chosen = match adapter {
            Some(name) => list.into_iter().find(|a| describe(&a.get_info()) == name || a.get_info().name.contains(name)),
            None => {
                // Prefer a hardware GPU, then any.
                let mut l = list;
                l.sort_by_key(|a| (a.get_info().device_type == wgpu::DeviceType::Cpu) as u8);
                l.into_iter().next()
            }
        }
        .ok_or_else(|| match adapter {
            Some(n) => format!("no GPU adapter matching \"{n}\""),
            None => "no GPU adapter found (install mesa-vulkan-drivers for lavapipe, or use --backend cpu)".into(),
        })?;
        Self::open(scene, chosen)
    }

    /// Build the backend on the GPU of the process with local rank `local` on its machine
    /// (a decomposed run's block, `decomp`): the hardware adapters of the first one's
    /// backend (one entry per device), taken in turn; where there is none, any adapter.
    pub fn new_for_rank(scene: &Scene, local: usize) -> Result<GpuBackend, String> {
        let inst = instance();
        let list = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        let hw: Vec<wgpu::Adapter> = list
            .into_iter()
            .filter(|a| a.get_info().device_type != wgpu::DeviceType::Cpu)
            .collect();
        let Some(first) = hw.first().map(|a| a.get_info().backend) else {
            return Self::new(scene, None);
        };
        let mut same: Vec<wgpu::Adapter> = hw
            .into_iter()
            .filter(|a| a.get_info().backend == first)
            .collect();
        let k = local % same.len();
        Self::open(scene, same.swap_remove(k))
    }

    fn open(scene: &Scene, chosen: wgpu::Adapter) -> Result<GpuBackend, String> {
        let info = chosen.get_info();
        let l = scene.layout.clone();
        let schedule = Schedule::build(scene);
        let init_passes = [Pass::HaloState(0), Pass::HaloState(1), Pass::HaloNodes(0)];
        let mut rows: Vec<Row> = schedule
            .steps
            .iter()
            .flatten()
            .chain(&init_passes)
            .map(|p| passes::row(*p, &l))
            .collect();
        rows.push(passes::reduce_row(&l));
        schedule.check_aliases(&l)?;
        let need = needed_limits(&l, &rows);
        let short = missing_limits(&need, &chosen.limits());
        if !short.is_empty() {
            let (big, bytes) = largest_array(&l);
            return Err(format!(
                "{}: the adapter lacks limits the kernels need ({}); the largest array, {}, is {bytes} bytes in one binding (arrays are not split across bindings: reduce grid.cells or use --backend cpu)",
                describe(&info),
                short.join("; "),
                big.name()
            ));
        }
        // Timestamps where the adapter has them: `time_passes` (bench) uses them.
        let features = chosen.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(chosen.request_device(&wgpu::DeviceDescriptor {
            label: Some("ballista"),
            required_features: features,
            required_limits: need,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| format!("{}: cannot open device: {e}", describe(&info)))?;
        // wgpu's default for an error nobody catches is a panic: record the first instead,
        // and let the run stop there with the message.
        let failure: Arc<Mutex<Option<String>>> = Arc::default();
        let f = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            f.lock()
                .unwrap()
                .get_or_insert_with(|| format!("device error: {}", e.to_string().trim_end()));
        }));
        let f = failure.clone();
        device.set_device_lost_callback(move |reason, msg| {
            f.lock()
                .unwrap()
                .get_or_insert_with(|| format!("device lost ({reason:?}): {msg}"));
        });
        let mut gb = GpuBackend {
            device,
            queue,
            info,
            layout: l.clone(),
            buffers: Vec::new(),
            steps: [Vec::new(), Vec::new()],
            reduce: None,
            n_sum_groups: 0,
            sync_steps: if scene.deck.time.sync_interval > 0 {
                scene.deck.time.sync_interval as u64
            } else {
                DEFAULT_SYNC_STEPS
            },
            pipelines: HashMap::new(),
            ctrl: Control {
                running: 1,
                ..Control::default()
            },
            sums_at: None,
            staging: RefCell::new(None),
            failure,
            timing: None,
            skip_tiles: scene.skips_quiet_tiles(),
            tile_counts: (0, 0),
        };
        // A device that cannot hold the fields says so here, with the size, instead of
        // failing a later dispatch.
        let scope = gb.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        gb.create_buffers(scene);
        if let Some(e) = pollster::block_on(scope.pop()) {
            let need = crate::memory::estimate(&l, true, 4).device_bytes;
            return Err(format!(
                "{}: the fields need {} of device memory and the device has not got it ({e}); reduce grid.cells or use --backend cpu",
                describe(&gb.info),
                crate::memory::human(need)
            ));
        }
        let header = crate::layout::wgsl_header(
            &l,
            scene.deck.hydro.kinetic_energy_fix,
            scene.has_void,
            crate::model::closure::gas_mask(&scene.mats),
        );
        for parity in 0..2 {
            let mut cmds = Vec::new();
            for p in &schedule.steps[parity] {
                cmds.push(gb.command(&header, *p)?);
            }
            gb.steps[parity] = cmds;
        }
        gb.reduce = Some(gb.build(&header, "reduce", &passes::reduce_row(&l))?);
        gb.n_sum_groups = passes::partials(&l) as u32;
        // Fill the ghosts of the initial state, as the CPU path does.
        let mut init = Vec::new();
        for p in init_passes {
            init.push(gb.command(&header, p)?);
        }
        gb.submit(&init);
        gb.ctrl = gb.read_ctrl();
        match gb.failed() {
            Some(e) => Err(format!("{}: {e}", describe(&gb.info))),
            None => Ok(gb),
        }
    }

    /// The buffer of one array.
    fn buf(&self, a: Arr) -> &wgpu::Buffer {
        &self.buffers[a.index()]
    }

    /// One buffer per array of the table, in `Arr::ALL` order, sized by `Arr::len`: the
    /// scene's initial state where it has one, zeros elsewhere.
    fn create_buffers(&mut self, scene: &Scene) {
        use wgpu::util::DeviceExt;
        let l = self.layout.clone();
        let ctrl = Control {
            running: 1,
            ..Control::default()
        };
        // The fixed members, then the quiet-tile words as a run starts.
        let ctrl_block: Vec<u8> = bytemuck::bytes_of(&ctrl)
            .iter()
            .copied()
            .chain(
                bytemuck::cast_slice(&l.initial_tile_words())
                    .iter()
                    .copied(),
            )
            .collect();
        let geom = l.geometry_table();
        let mut buffers: Vec<Option<wgpu::Buffer>> = vec![None; Arr::COUNT];
        // Owners first; a scratch array that lives in another's storage (`passes::ALIASES`)
        // then binds the owner's buffer.
        for a in Arr::ALL.into_iter().filter(|a| a.storage() == *a) {
            let zeros;
            let data: &[u8] = match a {
                Arr::Params => bytemuck::bytes_of(&scene.params),
                Arr::Mats => bytemuck::cast_slice(&scene.mats),
                Arr::Ctrl => &ctrl_block,
                Arr::Err => bytemuck::bytes_of(&u32::MAX),
                Arr::Geom => bytemuck::cast_slice(&geom),
                Arr::Vf(_) => bytemuck::cast_slice(&scene.vf),
                Arr::Rho(_) => bytemuck::cast_slice(&scene.rho),
                Arr::E(_) => bytemuck::cast_slice(&scene.e),
                Arr::Ux(_) => bytemuck::cast_slice(&scene.ux),
                Arr::Uy(_) => bytemuck::cast_slice(&scene.uy),
                // Strength state starts at zero: stress-free, no plastic strain, no damage.
                _ => {
                    zeros = vec![0u8; a.stored_len(&l).max(1) * 4];
                    &zeros
                }
            };
            let usage = if a == Arr::Params {
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST
            } else {
                wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST
            };
            let buf = self
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(a.name()),
                    contents: data,
                    usage,
                });
            buffers[a.index()] = Some(buf);
        }
        for a in Arr::ALL.into_iter().filter(|a| a.storage() != *a) {
            buffers[a.index()] = buffers[a.storage().index()].clone();
        }
        self.buffers = buffers
            .into_iter()
            .map(|b| b.expect("every array has a buffer"))
            .collect();
    }

    fn command(&mut self, header: &str, p: Pass) -> Result<Cmd, String> {
        let row = passes::row(p, &self.layout);
        self.build(header, p.name(), &row)
    }

    /// The pipeline of one table row: header, shared WGSL, the row's range constants and
    /// bindings (in row order), then the pass's own source.
    fn build(&mut self, header: &str, name: &'static str, row: &Row) -> Result<Cmd, String> {
        let (file, entry, range) = (row.file, row.entry, row.range);
        let mut decl = String::new();
        for (i, io) in row.io.iter().enumerate() {
            let space = match io.access {
                Access::Uniform => "uniform",
                Access::Read => "storage, read",
                Access::Write | Access::ReadWrite => "storage, read_write",
            };
            decl += &format!(
                "@group(0) @binding({i}) var<{space}> {}: {};\n",
                io.name,
                io.ty.wgsl()
            );
        }
        // Accessors of the volume fractions (`NAME_at`, `NAME_set`): the array where the
        // row binds it, the constant 1 where the scene holds it constant (passes::Row).
        for io in row.io.iter().filter(|io| matches!(io.arr, Arr::Vf(_))) {
            let n = io.name;
            decl += &format!("fn {n}_at(k: u32) -> f32 {{ return {n}[k]; }}\n");
            if io.access.writes() {
                decl += &format!("fn {n}_set(k: u32, v: f32) {{ {n}[k] = v; }}\n");
            }
        }
        for io in &row.constant {
            let n = io.name;
            decl += &format!("fn {n}_at(k: u32) -> f32 {{ return 1.0; }}\n");
            if io.access.writes() {
                decl += &format!("fn {n}_set(k: u32, v: f32) {{ }}\n");
            }
        }
        let npart = passes::dt_partials(&self.layout);
        let range_consts = format!(
            "const R_I0: u32 = {}u;\nconst R_NI: u32 = {}u;\nconst R_J0: u32 = {}u;\nconst R_NJ: u32 = {}u;\nconst NPART: u32 = {npart}u;\n",
            range.i0, range.ni, range.j0, range.nj
        );
        let body = shaders::preprocess(
            shaders::source(file).ok_or_else(|| format!("missing shader {file}.wgsl"))?,
            row.defines,
        );
        let src = format!(
            "{header}{range_consts}{}{}\n{decl}\n{body}",
            row.consts,
            shaders::COMMON
        );
        // Entry points of one file share their source text: the entry is part of the key.
        let key = format!("{entry}\n{src}");
        let pipeline = if let Some(p) = self.pipelines.get(&key) {
            p.clone()
        } else {
            let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let module = self
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(entry),
                    source: wgpu::ShaderSource::Wgsl(src.clone().into()),
                });
            let entries: Vec<wgpu::BindGroupLayoutEntry> = row
                .io
                .iter()
                .enumerate()
                .map(|(i, io)| wgpu::BindGroupLayoutEntry {
                    binding: i as u32,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: match io.access {
                            Access::Uniform => wgpu::BufferBindingType::Uniform,
                            Access::Read => wgpu::BufferBindingType::Storage { read_only: true },
                            Access::Write | Access::ReadWrite => {
                                wgpu::BufferBindingType::Storage { read_only: false }
                            }
                        },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                })
                .collect();
            let bgl = self
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(entry),
                    entries: &entries,
                });
            let pl = self
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(entry),
                    bind_group_layouts: &[Some(&bgl)],
                    immediate_size: 0,
                });
            let p = self
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    cache: None,
                });
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(format!("shader {file}.wgsl entry {entry}: {e}"));
            }
            let p = Arc::new(p);
            self.pipelines.insert(key, p.clone());
            p
        };
        let bgl = pipeline.get_bind_group_layout(0);
        let entries: Vec<wgpu::BindGroupEntry> = row
            .io
            .iter()
            .enumerate()
            .map(|(i, io)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: self.buf(io.arr).as_entire_binding(),
            })
            .collect();
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(entry),
            layout: &bgl,
            entries: &entries,
        });
        Ok(Cmd {
            name,
            pipeline,
            bind_group,
            groups: row.groups(),
        })
    }

    /// Record `cmds` into one compute pass, or, when the passes are timed, each into its own
    /// pass between two timestamps starting at query `*q`.
    fn record(&self, enc: &mut wgpu::CommandEncoder, cmds: &[Cmd], q: &mut u32) {
        let dispatch = |pass: &mut wgpu::ComputePass, cmd: &Cmd| {
            pass.set_pipeline(&cmd.pipeline);
            pass.set_bind_group(0, &cmd.bind_group, &[]);
            pass.dispatch_workgroups(cmd.groups.0, cmd.groups.1, 1);
        };
        match &self.timing {
            None => {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: None,
                });
                for cmd in cmds {
                    dispatch(&mut pass, cmd);
                }
            }
            Some(t) => {
                for cmd in cmds {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(cmd.name),
                        timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                            query_set: &t.set,
                            beginning_of_pass_write_index: Some(*q),
                            end_of_pass_write_index: Some(*q + 1),
                        }),
                    });
                    dispatch(&mut pass, cmd);
                    *q += 2;
                }
            }
        }
    }

    fn submit(&self, cmds: &[Cmd]) {
        let mut enc = self.encoder();
        let mut q = 0;
        self.record(&mut enc, cmds, &mut q);
        self.resolve_timestamps(&mut enc, q);
        self.queue.submit([enc.finish()]);
    }

    /// The first failure, if the device has reported one.
    fn failed(&self) -> Option<String> {
        self.failure.lock().unwrap().clone()
    }

    /// Record a failure met at `place`: `e` is the root cause (`read_parts` returns the
    /// first error the device reported, where it reported one), said once with where the
    /// host met it.
    fn fail(&self, place: String, e: String) {
        *self.failure.lock().unwrap() = Some(format!("{place}: {e}"));
    }

    /// The staging buffer, grown to hold at least `bytes` (≤ STAGING_BYTES_MAX).
    fn staging(&self, bytes: u64) -> wgpu::Buffer {
        let mut s = self.staging.borrow_mut();
        if s.as_ref().is_none_or(|b| b.size() < bytes) {
            let size = bytes
                .next_power_of_two()
                .clamp(4096, STAGING_BYTES_MAX.max(bytes));
            *s = Some(self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("staging"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        s.clone().expect("staging buffer")
    }

    /// Submit `enc` after copying `parts` (buffer, offset, bytes) one after another into
    /// the staging buffer, and read them back with one map. A failed wait or map is an
    /// error, never a panic.
    fn read_parts(
        &self,
        mut enc: wgpu::CommandEncoder,
        parts: &[(&wgpu::Buffer, u64, u64)],
    ) -> Result<Vec<Vec<u8>>, String> {
        let align = |b: u64| b.div_ceil(wgpu::MAP_ALIGNMENT) * wgpu::MAP_ALIGNMENT;
        let total: u64 = parts
            .iter()
            .map(|p| align(p.2))
            .sum::<u64>()
            .max(wgpu::MAP_ALIGNMENT);
        let staging = self.staging(total);
        let mut at = 0;
        for (buf, off, bytes) in parts {
            enc.copy_buffer_to_buffer(buf, *off, &staging, at, *bytes);
            at += align(*bytes);
        }
        self.queue.submit([enc.finish()]);
        let slice = staging.slice(..total);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        // The first error the device reported is the cause of any that follow.
        let cause = |e: String| self.failed().unwrap_or(e);
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| cause(format!("waiting for the device failed: {e}")))?;
        match rx.try_recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(cause(format!("mapping the readback failed: {e}"))),
            Err(_) => {
                return Err(cause(
                    "the readback was not mapped when the device went idle".into(),
                ))
            }
        }
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| cause(format!("reading the mapped readback failed: {e}")))?;
            let mut at = 0;
            parts
                .iter()
                .map(|(_, _, bytes)| {
                    let v = view[at as usize..(at + bytes) as usize].to_vec();
                    at += align(*bytes);
                    v
                })
                .collect()
        };
        staging.unmap();
        // A copy or dispatch the device refused: the data read is not the state.
        if let Some(e) = self.failed() {
            return Err(e);
        }
        Ok(out)
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None })
    }

    /// The first `bytes` of an array, in pieces of at most STAGING_BYTES_MAX. On a failure
    /// the run is told (`Backend::failure`) and gets zeros of the right size.
    fn read_bytes(&self, a: Arr, bytes: u64) -> Vec<u8> {
        // A failed device is not read again: its failure stands as first reported.
        if self.failed().is_some() {
            return vec![0; bytes as usize];
        }
        let mut out = Vec::with_capacity(bytes as usize);
        while (out.len() as u64) < bytes {
            let off = out.len() as u64;
            let n = (bytes - off).min(STAGING_BYTES_MAX);
            match self.read_parts(self.encoder(), &[(self.buf(a), off, n)]) {
                Ok(mut v) => out.append(&mut v[0]),
                Err(e) => {
                    self.fail(format!("reading {}", a.name()), e);
                    out.resize(bytes as usize, 0);
                }
            }
        }
        out
    }

    pub fn read_f32(&self, a: Arr, count: usize) -> Vec<f32> {
        // A byte vector promises no alignment: collect, never cast in place.
        bytemuck::pod_collect_to_vec(&self.read_bytes(a, (count * 4) as u64))
    }

    fn read_ctrl(&self) -> Control {
        let bytes = self.read_bytes(Arr::Ctrl, std::mem::size_of::<Control>() as u64);
        let mut c: Control = bytemuck::pod_read_unaligned(&bytes);
        if self.failed().is_some() {
            c.running = 0;
        }
        c
    }

    /// Resolve the `q` timestamps a batch wrote (timed passes only).
    fn resolve_timestamps(&self, enc: &mut wgpu::CommandEncoder, q: u32) {
        if let (Some(t), true) = (&self.timing, q > 0) {
            enc.resolve_query_set(&t.set, 0..q, &t.resolve, 0);
        }
    }

    /// The conservation sums from the per-workgroup partials (added in f64).
    fn add_partials(&self, bytes: &[u8]) -> [f64; 5] {
        let n = crate::model::N_SUMS;
        let v: Vec<f32> = bytemuck::pod_collect_to_vec(bytes);
        let mut s = [0f64; 5];
        for g in 0..self.n_sum_groups as usize {
            for k in 0..n {
                s[k] += v[g * n + k] as f64;
            }
        }
        s
    }

    /// This step's live-tile flags (the control block's tail; `cpu::tiles::Tiles::live_flags`
    /// on the CPU path), read from the device.
    pub fn tile_live_flags(&self) -> Vec<bool> {
        let l = &self.layout;
        let fixed = std::mem::size_of::<Control>();
        let bytes = self.read_bytes(Arr::Ctrl, (fixed + 4 * l.tile_words()) as u64);
        let words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes[fixed..]);
        words[l.tile_live_word()..]
            .iter()
            .map(|&w| w != 0)
            .collect()
    }

    /// Time every dispatch with GPU timestamps from now on (`ballista bench`); the batches
    /// are then cut to fit one query set. Refused where the adapter has no timestamps.
    pub fn time_passes(&mut self) -> Result<(), String> {
        if !self
            .device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
        {
            return Err(format!("{}: no timestamp queries", describe(&self.info)));
        }
        let set = self.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: TIMESTAMP_QUERIES,
        });
        let resolve = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: TIMESTAMP_QUERIES as u64 * wgpu::QUERY_SIZE as u64,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        self.timing = Some(PassTiming {
            set,
            resolve,
            period_ns: self.queue.get_timestamp_period() as f64,
            seconds: BTreeMap::new(),
        });
        Ok(())
    }

    /// Device copy bandwidth [bytes/s] (read + write) of a 64 MiB buffer-to-buffer copy.
    pub fn copy_bandwidth(&self) -> Option<f64> {
        let size: u64 = 64 << 20;
        let mk = |u| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("bw"),
                size,
                usage: u,
                mapped_at_creation: false,
            })
        };
        let a = mk(wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST);
        let c = mk(wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST);
        let reps = 8;
        let run = |n: usize| {
            let mut enc = self.encoder();
            for _ in 0..n {
                enc.copy_buffer_to_buffer(&a, 0, &c, 0, size);
            }
            let t = std::time::Instant::now();
            self.queue.submit([enc.finish()]);
            let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
            t.elapsed().as_secs_f64()
        };
        run(1);
        let t = run(reps);
        if t > 0.0 {
            Some(2.0 * size as f64 * reps as f64 / t)
        } else {
            None
        }
    }
}

/// Add the durations of the dispatches of `lists` (in recorded order, two timestamps each)
/// from the resolved timestamps.
fn book_timestamps<'a>(t: &mut PassTiming, stamps: &[u8], lists: impl Iterator<Item = &'a [Cmd]>) {
    let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(stamps);
    let mut k = 0;
    for list in lists {
        for cmd in list {
            if k + 1 < ticks.len() {
                let d = ticks[k + 1].saturating_sub(ticks[k]) as f64 * t.period_ns * 1e-9;
                *t.seconds.entry(cmd.name).or_default() += d;
            }
            k += 2;
        }
    }
}

fn control_host(c: &Control) -> ControlHost {
    ControlHost {
        t: c.t as f64 - c.t_comp as f64,
        dt: c.dt_prev as f64,
        step: c.step as u64,
        running: c.running == 1,
        error: c.error,
        error_cell: c.error_cell,
        dt_cell: c.dt_cell,
        dt_cs: c.dt_cs as f64,
        dt_q: c.dt_q as f64,
    }
}

impl Backend for GpuBackend {
    fn kind(&self) -> &'static str {
        "gpu"
    }
    fn adapter(&self) -> String {
        describe(&self.info)
    }
    fn advance_to(&mut self, t_stop: f64, max_steps: u64) -> ControlHost {
        let mut c = self.ctrl;
        if self.failed().is_some() {
            c.running = 0;
            return control_host(&c);
        }
        if c.error == 0 {
            // Write running = 1 and t_stop (fields 5 and 6 of the control block).
            let words: [u32; 2] = [1, (t_stop as f32).to_bits()];
            self.queue
                .write_buffer(self.buf(Arr::Ctrl), 20, bytemuck::cast_slice(&words));
            c.running = 1;
            c.t_stop = t_stop as f32;
        }
        let start = c.step as u64;
        let per_step = self.steps.iter().map(|s| s.len()).max().unwrap_or(1) as u64;
        let sum_bytes = (self.n_sum_groups as usize * crate::model::N_SUMS * 4) as u64;
        loop {
            let done = c.step as u64 - start;
            if done >= max_steps || c.error != 0 {
                break;
            }
            let mut n = (max_steps - done).min(self.sync_steps);
            if self.timing.is_some() {
                // Two queries per dispatch, the sum pass's included.
                n = n.min((TIMESTAMP_QUERIES as u64 / 2 - 1) / per_step).max(1);
            }
            // The batch's steps, then the conservation sums of where it ends, read back with
            // the control block in one map: one readback per batch.
            let mut enc = self.encoder();
            let mut q = 0;
            let parities: Vec<usize> = (0..n).map(|s| ((c.step as u64 + s) % 2) as usize).collect();
            for &parity in &parities {
                self.record(&mut enc, &self.steps[parity], &mut q);
            }
            self.record(&mut enc, self.reduce.as_slice(), &mut q);
            self.resolve_timestamps(&mut enc, q);
            // The control block, with the tile counts when tiles are skipped.
            let ctrl_bytes = std::mem::size_of::<Control>() + 12 * self.skip_tiles as usize;
            let mut parts = vec![
                (self.buf(Arr::Ctrl), 0, ctrl_bytes as u64),
                (self.buf(Arr::PartSum), 0, sum_bytes),
            ];
            if let Some(t) = &self.timing {
                parts.push((&t.resolve, 0, q as u64 * wgpu::QUERY_SIZE as u64));
            }
            match self.read_parts(enc, &parts) {
                Ok(v) => {
                    let fixed = std::mem::size_of::<Control>();
                    c = bytemuck::pod_read_unaligned(&v[0][..fixed]);
                    if self.skip_tiles {
                        let w: [u32; 3] = bytemuck::pod_read_unaligned(&v[0][fixed..fixed + 12]);
                        let live =
                            w[TILE_LIVE_STEPS] as u64 | (w[TILE_LIVE_STEPS + 1] as u64) << 32;
                        self.tile_counts = (live, w[TILE_STEPS] as u64);
                    }
                    self.sums_at = Some((c.step, self.add_partials(&v[1])));
                    if let Some(t) = self.timing.as_mut() {
                        let lists = parities
                            .iter()
                            .map(|p| &self.steps[*p][..])
                            .chain(std::iter::once(self.reduce.as_slice()));
                        book_timestamps(t, &v[2], lists);
                    }
                }
                Err(e) => {
                    self.fail(format!("in the steps after step {}", c.step), e);
                    c.running = 0;
                    break;
                }
            }
            if c.running == 0 {
                break;
            }
        }
        self.ctrl = c;
        control_host(&c)
    }
    fn control(&mut self) -> ControlHost {
        control_host(&self.ctrl)
    }
    fn sums(&mut self) -> [f64; 5] {
        if let Some((step, s)) = self.sums_at {
            // After a failure the last sums read stand: the device is not used again.
            if step == self.ctrl.step || self.failed().is_some() {
                return s;
            }
        }
        if self.failed().is_some() {
            return [0.0; 5];
        }
        // The sum pass and its readback in one submission, as at the end of a batch.
        let mut enc = self.encoder();
        let mut q = 0;
        self.record(&mut enc, self.reduce.as_slice(), &mut q);
        self.resolve_timestamps(&mut enc, q);
        let bytes = (self.n_sum_groups as usize * crate::model::N_SUMS * 4) as u64;
        match self.read_parts(enc, &[(self.buf(Arr::PartSum), 0, bytes)]) {
            Ok(v) => {
                let s = self.add_partials(&v[0]);
                self.sums_at = Some((self.ctrl.step, s));
                s
            }
            Err(e) => {
                self.fail("reading the conservation sums".into(), e);
                [0.0; 5]
            }
        }
    }
    fn failure(&self) -> Option<String> {
        self.failed()
    }
    fn live_tile_share(&self) -> Option<f64> {
        let (live, steps) = self.tile_counts;
        let tile_steps = steps * self.layout.ntiles() as u64;
        self.skip_tiles.then(|| {
            if tile_steps == 0 {
                1.0
            } else {
                live as f64 / tile_steps as f64
            }
        })
    }
    fn pass_seconds(&self) -> Vec<(&'static str, f64)> {
        self.timing
            .as_ref()
            .map(|t| t.seconds.iter().map(|(k, v)| (*k, *v)).collect())
            .unwrap_or_default()
    }
    fn inflow(&mut self) -> Vec<[f64; 4]> {
        let (nm, p) = (self.layout.nmat, self.layout.perimeter());
        let v: Vec<f64> = self
            .read_f32(Arr::Bflux, nm * p)
            .iter()
            .map(|x| *x as f64)
            .collect();
        self.layout.inflow_by_side(&v)
    }
    fn inflow_energy(&mut self) -> f64 {
        let (nm, p) = (self.layout.nmat, self.layout.perimeter());
        let faces = self.read_f32(Arr::Bflux, (nm + 1) * p);
        let nodes = self.read_f32(Arr::Bnode, self.layout.node_perimeter());
        faces[nm * p..]
            .iter()
            .chain(&nodes)
            .map(|x| *x as f64)
            .sum()
    }
    fn booked(&mut self) -> [f64; 3] {
        let n = self.layout.n;
        let v = self.read_f32(Arr::Disc, 3 * n);
        let mut s = [0f64; 3];
        for c in 0..n {
            for (k, sk) in s.iter_mut().enumerate() {
                *sk += v[k * n + c] as f64;
            }
        }
        s
    }
    fn fields(&mut self) -> HostFields {
        let l = &self.layout;
        HostFields {
            vf: self.read_f32(Arr::Vf(0), l.n * l.nmat),
            rho: self.read_f32(Arr::Rho(0), l.n * l.nmat),
            e: self.read_f32(Arr::E(0), l.n * l.nmat),
            ux: self.read_f32(Arr::Ux(0), l.n),
            uy: self.read_f32(Arr::Uy(0), l.n),
            sv: self.read_f32(Arr::Sv(0), l.strength_len()),
        }
    }
    fn precision(&self) -> &'static str {
        "f32"
    }
    fn state_arrays(&mut self) -> crate::checkpoint::Arrays {
        // A borrower (passes::ALIASES) is its owner's buffer: saved once, as the owner.
        let mut arrays: Vec<Arr> = Arr::ALL
            .into_iter()
            .filter(|a| !is_constant(*a) && a.storage() == *a)
            .collect();
        arrays.sort_by_key(|a| a.name());
        arrays
            .into_iter()
            .map(|a| {
                let size = self.buf(a).size();
                (a.name().to_string(), self.read_bytes(a, size))
            })
            .map(|(name, mut bytes)| {
                // The control block without its tile words: a restart starts with every
                // tile live (cpu/tiles.rs), as the CPU path's checkpoint does.
                if name == Arr::Ctrl.name() {
                    bytes.truncate(std::mem::size_of::<Control>());
                }
                (name, bytes)
            })
            .collect()
    }
    fn load_state_arrays(
        &mut self,
        arrays: &std::collections::BTreeMap<String, Vec<u8>>,
    ) -> Result<(), String> {
        for a in Arr::ALL
            .into_iter()
            .filter(|a| !is_constant(*a) && a.storage() == *a)
        {
            let buf = self.buf(a);
            let mut dst = vec![0u8; buf.size() as usize];
            if a == Arr::Ctrl {
                let fixed = std::mem::size_of::<Control>();
                crate::solver::load_array(arrays, a.name(), &mut dst[..fixed])?;
                let tiles = self.layout.initial_tile_words();
                dst[fixed..].copy_from_slice(bytemuck::cast_slice(&tiles));
            } else {
                crate::solver::load_array(arrays, a.name(), &mut dst)?;
            }
            self.queue.write_buffer(buf, 0, &dst);
        }
        self.queue.submit([]);
        // The cached control block and sums are the loaded state's; the tile counts start
        // again (as the CPU path's do).
        self.ctrl = self.read_ctrl();
        self.tile_counts = (0, 0);
        self.sums_at = None;
        match self.failed() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Buffers that are not state: what the scene alone defines (parameters, material table,
/// geometry), and the reduction partials, written and read inside a step or a sum (their
/// count follows the dispatch shape, which a checkpoint must not depend on).
fn is_constant(a: Arr) -> bool {
    matches!(
        a,
        Arr::Params
            | Arr::Mats
            | Arr::Geom
            | Arr::PartDt
            | Arr::PartCell
            | Arr::PartNan
            | Arr::PartSum
    )
}

#[allow(dead_code)]
fn _params_size_check() {
    const _: () = assert!(std::mem::size_of::<Params>() % 16 == 0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::Backend;

    fn bench_scene(size: usize) -> Scene {
        let (d, src) = crate::deck::parse("bench", crate::bench::bench_deck(size, 100), None)
            .expect("bench deck");
        Scene::build(d, &src).expect("bench scene")
    }

    /// A limit an adapter falls short of is named with both numbers, and only that one.
    #[test]
    fn a_short_limit_is_named() {
        let have = wgpu::Limits::downlevel_defaults();
        let need = wgpu::Limits {
            max_storage_buffers_per_shader_stage: have.max_storage_buffers_per_shader_stage + 8,
            ..have.clone()
        };
        let short = missing_limits(&need, &have);
        assert_eq!(short.len(), 1, "{short:?}");
        assert!(
            short[0].contains("max_storage_buffers_per_shader_stage"),
            "{short:?}"
        );
        assert!(
            short[0].contains(&format!(
                "needs {}",
                need.max_storage_buffers_per_shader_stage
            )),
            "{short:?}"
        );
        assert!(missing_limits(&have, &have).is_empty());
    }

    /// The scene's limits cover its widest row and largest array, and never ask for less
    /// than the downlevel defaults.
    #[test]
    fn needed_limits_cover_the_schedule() {
        let scene = bench_scene(600);
        let rows: Vec<Row> = Schedule::build(&scene)
            .steps
            .iter()
            .flatten()
            .map(|p| passes::row(*p, &scene.layout))
            .collect();
        let need = needed_limits(&scene.layout, &rows);
        let base = wgpu::Limits::downlevel_defaults();
        for r in &rows {
            assert!(need.max_storage_buffers_per_shader_stage as usize >= r.storage_buffers());
        }
        // The remap sweep binds more storage buffers than the downlevel default allows.
        assert!(
            need.max_storage_buffers_per_shader_stage > base.max_storage_buffers_per_shader_stage
        );
        let (_, bytes) = largest_array(&scene.layout);
        // 600² cells of f32 with ghosts: more than the 128 MiB default binding.
        assert!(bytes > (1 << 20));
        assert!(need.max_storage_buffer_binding_size >= bytes);
        assert!(
            missing_limits(&base, &need).is_empty(),
            "need below the defaults"
        );
    }

    /// A buffer lost under a running backend (as when the device drops it) stops the run
    /// with a message naming the step, instead of a panic or a state of zeros.
    #[test]
    fn a_device_failure_stops_the_run_with_a_message() {
        let adapters = adapters();
        assert!(
            !adapters.is_empty(),
            "no GPU adapter (CI has lavapipe and llvmpipe)"
        );
        let scene = bench_scene(32);
        for name in adapters {
            let mut b = GpuBackend::new(&scene, Some(&name)).expect("backend");
            let c = b.advance_to(1.0e3, 3);
            assert_eq!(c.step, 3);
            assert!(b.failure().is_none());
            b.buf(Arr::Rho(0)).destroy();
            let c = b.advance_to(1.0e3, 3);
            let e = b
                .failure()
                .unwrap_or_else(|| panic!("{name}: no failure reported"));
            assert!(!c.running, "{name}: still running after {e}");
            assert!(
                e.contains("after step 3") && e.contains("rho0"),
                "{name}: {e}"
            );
            // The driver turns it into an error naming the adapter and the step.
            let r = crate::run::run(&scene, &mut b, &crate::run::RunOptions::default());
            match r {
                Err(crate::run::RunError::Backend(m)) => {
                    assert!(m.contains(&b.adapter()) && m.contains("step"), "{m}")
                }
                Err(e) => panic!("{name}: another error: {e}"),
                Ok(_) => panic!("{name}: the run went on"),
            }
        }
    }
}
