//! The 3D interface geometry (src/model/interface3d.rs and its WGSL twin): the cut volume
//! against an independent integral and the 2D formulas, the plane constant as its inverse,
//! the flux strips as a partition of the cell, Youngs' normal on a linear field, and the
//! WGSL functions on every software adapter against the CPU twin within what f32 costs
//! the CPU twin itself.

use ballista::model::interface::{cut_area, line_constant, strip_area, Strip};
use ballista::model::interface3d::{cut_volume, plane_constant, strip_volume, youngs_normal};

/// A fixed pseudo-random sequence in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A normal with components in [−1, 1): one time in four one component is zeroed
    /// (a plane through a cube's edges; now and then a second one), one in four it is
    /// scaled by 1e-3 … 1e-9 (a normal near a coordinate plane, a → 0 but not 0).
    fn normal(&mut self) -> [f64; 3] {
        let mut m = [0.0; 3];
        for x in m.iter_mut() {
            *x = 2.0 * self.next() - 1.0;
        }
        let u = self.next();
        if u < 0.25 {
            m[(3.0 * self.next()) as usize] = 0.0;
            if self.next() < 0.25 {
                m[(3.0 * self.next()) as usize] = 0.0;
            }
        } else if u < 0.5 {
            m[(3.0 * self.next()) as usize] *= 10f64.powf(-3.0 - 6.0 * self.next());
        }
        if m.iter().all(|&x| x == 0.0) {
            m[2] = 1.0;
        }
        m
    }
    /// A `normal` and a plane constant uniform over the cube's range for it.
    fn plane(&mut self) -> ([f64; 3], f64) {
        let m = self.normal();
        let (lo, hi) = alpha_range(m);
        (m, lo + (hi - lo) * self.next())
    }
}

/// Range of α over the cube for the normal m: [Σ min(m_i, 0), Σ max(m_i, 0)].
fn alpha_range(m: [f64; 3]) -> (f64, f64) {
    let lo: f64 = m.iter().map(|&x| x.min(0.0)).sum();
    let hi: f64 = m.iter().map(|&x| x.max(0.0)).sum();
    (lo, hi)
}

/// V(m, α) = ∫₀¹ cut_area(m_p, m_q, α − m_r z) dz by Simpson's rule on n intervals,
/// along the axis r of the smallest |m_r| (the slices then change least): the integrand is
/// piecewise quadratic in z, so only the few intervals holding a kink err.
fn volume_by_slices(m: [f64; 3], alpha: f64, n: usize) -> f64 {
    let mut axes = [0, 1, 2];
    axes.sort_by(|&x, &y| m[x].abs().total_cmp(&m[y].abs()));
    let [r, p, q] = axes;
    let f = |z: f64| cut_area(m[p], m[q], alpha - m[r] * z);
    let h = 1.0 / n as f64;
    let mut s = f(0.0) + f(1.0);
    for k in 1..n {
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn cut_volume_matches_slice_integration_and_known_values() {
    // Known values: the corner tetrahedron, half the cube, an axis plane, a 2D wedge.
    for (m, alpha, v) in [
        ([1.0, 1.0, 1.0], 1.0, 1.0 / 6.0),
        ([1.0, 1.0, 1.0], 1.5, 0.5),
        ([1.0, 1.0, 1.0], 2.0, 5.0 / 6.0),
        ([0.0, 0.0, 1.0], 0.3, 0.3),
        ([0.0, 0.0, -1.0], -0.3, 0.7),
        ([1.0, 1.0, 0.0], 0.5, 0.125),
        ([1.0, 2.0, 4.0], 7.0, 1.0),
        ([1.0, 2.0, 4.0], 0.0, 0.0),
    ] {
        let got: f64 = cut_volume(m, alpha);
        assert!(
            (got - v).abs() < 1e-15,
            "{m:?} α = {alpha}: {got}, want {v}"
        );
    }
    let mut rng = Lcg(7);
    let mut worst: f64 = 0.0;
    for _ in 0..400 {
        let (m, alpha) = rng.plane();
        let d = (cut_volume(m, alpha) - volume_by_slices(m, alpha, 20000)).abs();
        worst = worst.max(d);
    }
    // Measured: 4.9e-13 (the kinks of the integrand; the quadrature, not the formula).
    println!("cut_volume vs slices: {worst:.2e}");
    assert!(worst < 1.5e-12, "cut_volume vs slice integral: {worst}");
}

#[test]
fn with_no_third_component_the_3d_functions_are_the_2d_ones() {
    let mut rng = Lcg(11);
    let (mut dv, mut da): (f64, f64) = (0.0, 0.0);
    for _ in 0..2000 {
        let (m1, m2) = (2.0 * rng.next() - 1.0, 2.0 * rng.next() - 1.0);
        let m = [m1, m2, 0.0];
        let (lo, hi) = alpha_range(m);
        let alpha = lo + (hi - lo) * rng.next();
        dv = dv.max((cut_volume(m, alpha) - cut_area(m1, m2, alpha)).abs());
        let f = 0.001 + 0.998 * rng.next();
        let scale = m1.abs() + m2.abs();
        da = da.max((plane_constant(m, f) - line_constant(m1, m2, f)).abs() / scale);
        let (w, high) = (rng.next(), rng.next() < 0.5);
        for dir in 0..2 {
            let st = Strip {
                dir,
                high,
                width: w,
            };
            let d = (strip_volume(m, alpha, dir, high, w) - strip_area(m1, m2, alpha, st)).abs();
            dv = dv.max(d);
        }
    }
    // Measured: 3.3e-16 (volumes and strips) and 2.0e-16 (f64 round-off: the same
    // branches).
    println!("3D vs 2D: volume {dv:.1e}, constant {da:.1e}");
    assert!(dv < 1e-15 && da < 6e-16, "3D vs 2D: {dv}, {da}");
}

#[test]
fn plane_constant_inverts_cut_volume() {
    let mut rng = Lcg(3);
    let (mut w64, mut w32, mut w32_rel): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..20000 {
        let m = rng.normal();
        // Fractions across (0, 1), down to slivers at either end.
        let u = rng.next();
        let f = if u < 0.1 {
            10f64.powf(-6.0 * rng.next())
        } else if u > 0.9 {
            1.0 - 10f64.powf(-6.0 * rng.next())
        } else {
            rng.next().clamp(1e-6, 1.0 - 1e-6)
        };
        // In f64 relative to the smaller of f and 1 − f: a sliver's volume comes back too.
        let g = f.min(1.0 - f);
        w64 = w64.max((cut_volume(m, plane_constant(m, f)) - f).abs() / g);
        // In f32 the plane constant carries the cube's origin (the sum of the negative
        // components), so a sliver's share of it is resolved to the f32 step of that sum,
        // as in 2D: absolute, and relative only where f is not a sliver.
        let m32 = m.map(|x| x as f32);
        let f32_ = f as f32;
        let back = cut_volume(m32, plane_constant(m32, f32_));
        let d = (back - f32_).abs() as f64;
        w32 = w32.max(d);
        if g >= 1e-3 {
            w32_rel = w32_rel.max(d / g);
        }
    }
    // Measured: 5.7e-11 (f64, relative; the same origin step, 1e-16 of a sum near 0.7
    // against a sliver's 1e-4 of α), 3.0e-7 (f32, absolute) and 5.8e-5 (f32, relative,
    // f ≥ 1e-3).
    println!("plane_constant round trip: f64 {w64:.1e}, f32 {w32:.1e}, f32 relative {w32_rel:.1e}");
    assert!(w64 < 1.7e-10, "f64 round trip {w64}");
    assert!(w32 < 9e-7, "f32 round trip {w32}");
    assert!(w32_rel < 1.8e-4, "f32 round trip, relative {w32_rel}");
}

#[test]
fn the_flux_strips_partition_the_cell() {
    // Which end each strip takes: the low half of a cell cut at x = 1/2 is full, the high
    // half empty.
    assert_eq!(strip_volume([1.0, 0.0, 0.0], 0.5, 0, false, 0.5), 1.0);
    assert_eq!(strip_volume([1.0, 0.0, 0.0], 0.5, 0, true, 0.5), 0.0);
    assert_eq!(strip_volume([0.0, 0.0, -1.0], -0.5, 2, true, 0.5), 1.0);
    assert_eq!(strip_volume([0.0, 0.0, -1.0], -0.5, 2, false, 0.5), 0.0);
    assert_eq!(strip_volume([0.0, 0.0, -1.0], -0.75, 2, true, 0.5), 0.5);
    // A cell cut at width w along each axis: the low strip of width w and the high strip
    // of width 1 − w hold together what the cell holds.
    let mut rng = Lcg(5);
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        let (m, alpha) = rng.plane();
        let w = rng.next();
        let whole = cut_volume(m, alpha);
        for dir in 0..3 {
            let parts = w * strip_volume(m, alpha, dir, false, w)
                + (1.0 - w) * strip_volume(m, alpha, dir, true, 1.0 - w);
            worst = worst.max((parts - whole).abs());
        }
    }
    // Measured: 5.6e-16.
    println!("strips vs cell: {worst:.1e}");
    assert!(worst < 1.7e-15, "strips vs cell {worst}");
}

#[test]
fn youngs_normal_of_a_linear_field_is_its_gradient() {
    let mut rng = Lcg(9);
    for _ in 0..100 {
        let p = [0, 1, 2].map(|_| 2.0 * rng.next() - 1.0);
        let mut f = [0.0; 27];
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    let x = [i, j, k].map(|v| v as f64 - 1.0);
                    f[9 * k + 3 * j + i] = 0.5 + p[0] * x[0] + p[1] * x[1] + p[2] * x[2];
                }
            }
        }
        let n = youngs_normal(&f);
        for d in 0..3 {
            assert!((n[d] + p[d]).abs() < 1e-14, "normal {n:?}, gradient {p:?}");
        }
        // Any block uniform along z gives the 2D stencil's normal (interface.rs: −g/8),
        // which pins the 1-2-1 weights.
        let c: [f64; 9] = [0; 9].map(|_| rng.next());
        let mut f2 = [0.0; 27];
        for k in 0..3 {
            for q in 0..9 {
                f2[9 * k + q] = c[q];
            }
        }
        let n2 = youngs_normal(&f2);
        let gx = (c[2] + 2.0 * c[5] + c[8]) - (c[0] + 2.0 * c[3] + c[6]);
        let gy = (c[6] + 2.0 * c[7] + c[8]) - (c[0] + 2.0 * c[1] + c[2]);
        assert!((n2[0] + gx / 8.0).abs() < 1e-14 && (n2[1] + gy / 8.0).abs() < 1e-14);
        assert_eq!(n2[2], 0.0);
        // And uniform along x, the same 2D block in (y, z): the z weights too.
        let mut f3 = [0.0; 27];
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    f3[9 * k + 3 * j + i] = c[3 * k + j];
                }
            }
        }
        let n3 = youngs_normal(&f3);
        assert!((n3[1] + gx / 8.0).abs() < 1e-14 && (n3[2] + gy / 8.0).abs() < 1e-14);
        assert_eq!(n3[0], 0.0);
    }
}

/// The harness around the WGSL twin: per sample, inputs (m, α) and (f, w, dir, high) and
/// 27 fractions; outputs (cut_volume, plane_constant, strip_volume) and the normal.
const HARNESS: &str = r#"
@group(0) @binding(0) var<storage, read> inp: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> blocks: array<f32>;
@group(0) @binding(2) var<storage, read_write> outp: array<vec4<f32>>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&outp) / 2u) { return; }
    let a = inp[2u * i];
    let b = inp[2u * i + 1u];
    let v = cut_volume(a.xyz, a.w);
    let al = plane_constant(a.xyz, b.x);
    let s = strip_volume(a.xyz, a.w, u32(b.z), b.w > 0.5, b.y);
    outp[2u * i] = vec4<f32>(v, al, s, 0.0);
    var f: array<f32, 27>;
    for (var k = 0u; k < 27u; k++) { f[k] = blocks[27u * i + k]; }
    outp[2u * i + 1u] = vec4<f32>(youngs_normal(f), 0.0);
}
"#;

struct Sample {
    m: [f64; 3],
    alpha: f64,
    f: f64,
    w: f64,
    dir: usize,
    high: bool,
    block: [f64; 27],
}

fn samples(n: usize) -> Vec<Sample> {
    let mut rng = Lcg(13);
    (0..n)
        .map(|_| {
            let (m, alpha) = rng.plane();
            let block = [0; 27].map(|_| rng.next());
            Sample {
                m,
                alpha,
                f: rng.next().clamp(1e-4, 1.0 - 1e-4),
                w: rng.next(),
                dir: (3.0 * rng.next()) as usize,
                high: rng.next() < 0.5,
                block,
            }
        })
        .collect()
}

/// The CPU twin's six outputs of a sample, in f32 or f64.
fn cpu_outputs<R: ballista::real::Real>(s: &Sample) -> [f64; 6] {
    let m = s.m.map(|x| R::of(x));
    let v = cut_volume(m, R::of(s.alpha));
    let al = plane_constant(m, R::of(s.f));
    let st = strip_volume(m, R::of(s.alpha), s.dir, s.high, R::of(s.w));
    let n = youngs_normal(&s.block.map(|x| R::of(x)));
    [v, al, st, n[0], n[1], n[2]].map(|x| x.f64())
}

#[test]
fn the_wgsl_twin_computes_what_the_cpu_twin_does() {
    let list = ballista::gpu::adapters();
    assert!(
        !list.is_empty(),
        "no GPU adapter (CI has lavapipe and llvmpipe)"
    );
    let set = samples(4096);
    // What f32 costs the CPU twin itself, per output: the tolerance for the GPU's.
    let mut f32_cost = [0f64; 6];
    for s in &set {
        let (a, b) = (cpu_outputs::<f64>(s), cpu_outputs::<f32>(s));
        for k in 0..6 {
            f32_cost[k] = f32_cost[k].max((a[k] - b[k]).abs());
        }
    }
    println!(
        "CPU f32 vs f64, per output: {:?}",
        f32_cost.map(|x| format!("{x:.1e}"))
    );
    let mut inp: Vec<f32> = Vec::new();
    let mut blocks: Vec<f32> = Vec::new();
    for s in &set {
        inp.extend(s.m.map(|x| x as f32));
        inp.push(s.alpha as f32);
        inp.extend([s.f as f32, s.w as f32, s.dir as f32, s.high as u8 as f32]);
        blocks.extend(s.block.map(|x| x as f32));
    }
    let inst = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    for adapter in pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all())) {
        let name = adapter.get_info().name;
        let out = run_harness(&adapter, &inp, &blocks, 2 * set.len());
        let mut worst = [0f64; 6];
        for (k, s) in set.iter().enumerate() {
            let want = cpu_outputs::<f64>(s);
            let got = [
                out[8 * k],
                out[8 * k + 1],
                out[8 * k + 2],
                out[8 * k + 4],
                out[8 * k + 5],
                out[8 * k + 6],
            ];
            for q in 0..6 {
                worst[q] = worst[q].max((got[q] as f64 - want[q]).abs());
            }
        }
        println!(
            "{name}: GPU vs CPU f64, per output: {:?}",
            worst.map(|x| format!("{x:.1e}"))
        );
        for q in 0..6 {
            // Within 3× what f32 costs the CPU twin (plus one f32 ulp of the output's
            // scale for the outputs that come out exact on the CPU).
            let tol = 3.0 * f32_cost[q] + 2.4e-7;
            assert!(worst[q] <= tol, "{name}: output {q}: {} > {tol}", worst[q]);
        }
    }
}

fn run_harness(adapter: &wgpu::Adapter, inp: &[f32], blocks: &[f32], outs: usize) -> Vec<f32> {
    use wgpu::util::DeviceExt;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("interface3d"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::downlevel_defaults(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .expect("device");
    let src = format!(
        "{}\n{HARNESS}",
        include_str!("../shaders/model/interface3d.wgsl")
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("interface3d"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("interface3d"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        cache: None,
    });
    let storage = |data: &[f32]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let (b_in, b_blocks) = (storage(inp), storage(blocks));
    let bytes = (outs * 16) as u64;
    let b_out = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let b_read = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: b_in.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: b_blocks.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: b_out.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups((outs as u32 / 2).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&b_out, 0, &b_read, 0, bytes);
    queue.submit([enc.finish()]);
    let slice = b_read.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let data = slice.get_mapped_range().expect("mapped range");
    bytemuck::cast_slice(&data[..]).to_vec()
}
