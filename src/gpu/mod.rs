//! The GPU path: wgpu on any adapter (Vulkan, Metal, DX12, GL; software ones included).
//! Each pass of the schedule is a WGSL compute pipeline built from
//! `layout::wgsl_header` + `shaders::COMMON` (common.wgsl, materials/, model/) + generated bindings + `shaders/<pass>.wgsl`,
//! specialised per scene (constants for layout, ranges, sweep direction). One command buffer
//! carries a batch of steps; dt and t stay on the GPU and the host reads the control block
//! back once per batch.

mod shaders;

use std::collections::HashMap;
use std::sync::Arc;

use crate::layout::{Control, Layout, Params};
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
    pipeline: Arc<wgpu::ComputePipeline>,
    bind_group: wgpu::BindGroup,
    groups: (u32, u32),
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
        let info = chosen.get_info();
        let limits = chosen.limits();
        let (device, queue) = pollster::block_on(chosen.request_device(&wgpu::DeviceDescriptor {
            label: Some("ballista"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| format!("{}: cannot open device: {e}", describe(&info)))?;
        let l = scene.layout.clone();
        let field_bytes = (l.n * l.nmat * 4) as u64;
        if field_bytes > limits.max_storage_buffer_binding_size as u64 {
            return Err(format!(
                "{}: a per-material field needs {field_bytes} bytes, more than the adapter's {} per binding",
                describe(&info),
                limits.max_storage_buffer_binding_size
            ));
        }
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
        let schedule = Schedule::build(scene);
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
        gb.reduce = Some(gb.build(&header, &passes::reduce_row(&l))?);
        gb.n_sum_groups = passes::partials(&l) as u32;
        // Fill the ghosts of the initial state, as the CPU path does.
        let init = [
            gb.command(&header, Pass::HaloState(0))?,
            gb.command(&header, Pass::HaloState(1))?,
            gb.command(&header, Pass::HaloNodes(0))?,
        ];
        gb.submit(&init);
        Ok(gb)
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
        let geom = l.geometry_table();
        for a in Arr::ALL {
            let zeros;
            let data: &[u8] = match a {
                Arr::Params => bytemuck::bytes_of(&scene.params),
                Arr::Mats => bytemuck::cast_slice(&scene.mats),
                Arr::Ctrl => bytemuck::bytes_of(&ctrl),
                Arr::Err => bytemuck::bytes_of(&u32::MAX),
                Arr::Geom => bytemuck::cast_slice(&geom),
                Arr::Vf(_) => bytemuck::cast_slice(&scene.vf),
                Arr::Rho(_) => bytemuck::cast_slice(&scene.rho),
                Arr::E(_) => bytemuck::cast_slice(&scene.e),
                Arr::Ux(_) => bytemuck::cast_slice(&scene.ux),
                Arr::Uy(_) => bytemuck::cast_slice(&scene.uy),
                // Strength state starts at zero: stress-free, no plastic strain, no damage.
                _ => {
                    zeros = vec![0u8; a.len(&l).max(1) * 4];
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
            debug_assert_eq!(self.buffers.len(), a.index());
            self.buffers.push(buf);
        }
    }

    fn command(&mut self, header: &str, p: Pass) -> Result<Cmd, String> {
        let row = passes::row(p, &self.layout);
        self.build(header, &row)
    }

    /// The pipeline of one table row: header, shared WGSL, the row's range constants and
    /// bindings (in row order), then the pass's own source.
    fn build(&mut self, header: &str, row: &Row) -> Result<Cmd, String> {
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
        let npart = passes::partials(&self.layout);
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
            pipeline,
            bind_group,
            groups: row.groups(),
        })
    }

    fn record(&self, enc: &mut wgpu::CommandEncoder, cmds: &[Cmd]) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: None,
        });
        for cmd in cmds {
            pass.set_pipeline(&cmd.pipeline);
            pass.set_bind_group(0, &cmd.bind_group, &[]);
            pass.dispatch_workgroups(cmd.groups.0, cmd.groups.1, 1);
        }
    }

    fn submit(&self, cmds: &[Cmd]) {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.record(&mut enc, cmds);
        self.queue.submit([enc.finish()]);
    }

    fn read_bytes(&self, a: Arr, bytes: u64) -> Vec<u8> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(self.buf(a), 0, &staging, 0, bytes);
        self.queue.submit([enc.finish()]);
        let slice = staging.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
        let data = slice
            .get_mapped_range()
            .map(|v| v.to_vec())
            .unwrap_or_default();
        staging.unmap();
        data
    }

    pub fn read_f32(&self, a: Arr, count: usize) -> Vec<f32> {
        bytemuck::cast_slice(&self.read_bytes(a, (count * 4) as u64)).to_vec()
    }

    fn ctrl(&self) -> Control {
        *bytemuck::from_bytes(&self.read_bytes(Arr::Ctrl, std::mem::size_of::<Control>() as u64))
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
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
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

fn control_host(c: &Control) -> ControlHost {
    ControlHost {
        t: c.t as f64 - c.t_comp as f64,
        dt: c.dt_prev as f64,
        step: c.step as u64,
        running: c.running == 1,
        error: c.error,
        error_cell: c.error_cell,
        dt_cell: c.dt_cell,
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
        let mut c = self.ctrl();
        if c.error == 0 {
            // Write running = 1 and t_stop (fields 5 and 6 of the control block).
            let words: [u32; 2] = [1, (t_stop as f32).to_bits()];
            self.queue
                .write_buffer(self.buf(Arr::Ctrl), 20, bytemuck::cast_slice(&words));
        }
        let start = c.step as u64;
        loop {
            let done = c.step as u64 - start;
            if done >= max_steps || c.error != 0 {
                break;
            }
            let n = (max_steps - done).min(self.sync_steps);
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            for s in 0..n {
                let parity = ((c.step as u64 + s) % 2) as usize;
                self.record(&mut enc, &self.steps[parity]);
            }
            self.queue.submit([enc.finish()]);
            c = self.ctrl();
            if c.running == 0 {
                break;
            }
        }
        control_host(&c)
    }
    fn control(&mut self) -> ControlHost {
        control_host(&self.ctrl())
    }
    fn sums(&mut self) -> [f64; 5] {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.record(&mut enc, self.reduce.as_slice());
        self.queue.submit([enc.finish()]);
        let n = crate::model::N_SUMS;
        let v = self.read_f32(Arr::PartSum, self.n_sum_groups as usize * n);
        let mut s = [0f64; 5];
        for g in 0..self.n_sum_groups as usize {
            for k in 0..n {
                s[k] += v[g * n + k] as f64;
            }
        }
        s
    }
    fn cell_cs_q(&mut self, c: usize) -> (f64, f64) {
        let n = self.layout.n;
        let (cs, q) = (self.read_f32(Arr::Cs, n), self.read_f32(Arr::Q, n));
        (cs[c] as f64, q[c] as f64)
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
        let mut arrays: Vec<Arr> = Arr::ALL.into_iter().filter(|a| !is_constant(*a)).collect();
        arrays.sort_by_key(|a| a.name());
        arrays
            .into_iter()
            .map(|a| {
                let size = self.buf(a).size();
                (a.name().to_string(), self.read_bytes(a, size))
            })
            .collect()
    }
    fn load_state_arrays(
        &mut self,
        arrays: &std::collections::BTreeMap<String, Vec<u8>>,
    ) -> Result<(), String> {
        for a in Arr::ALL.into_iter().filter(|a| !is_constant(*a)) {
            let buf = self.buf(a);
            let mut dst = vec![0u8; buf.size() as usize];
            crate::solver::load_array(arrays, a.name(), &mut dst)?;
            self.queue.write_buffer(buf, 0, &dst);
        }
        self.queue.submit([]);
        Ok(())
    }
}

/// Buffers the scene alone defines (parameters, material table, geometry): not state.
fn is_constant(a: Arr) -> bool {
    matches!(a, Arr::Params | Arr::Mats | Arr::Geom)
}

#[allow(dead_code)]
fn _params_size_check() {
    const _: () = assert!(std::mem::size_of::<Params>() % 16 == 0);
}
