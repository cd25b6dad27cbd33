//! CPU-versus-GPU cross-check: run the same scene on the CPU path and on each GPU adapter
//! for a number of steps and compare every field.

use std::path::Path;

use crate::run::{load_scene, RunError};
use crate::scene::Scene;
use crate::solver::{Backend, CpuBackend, HostFields};
use crate::state::{Layout, GHOST};

/// Per-field difference: max over interior entries of |a − b| divided by max |a|.
#[derive(Clone, Debug)]
pub struct FieldDiff {
    pub field: String,
    pub max_rel: f64,
    pub scale: f64,
}

#[derive(Clone, Debug)]
pub struct CheckResult {
    pub adapter: String,
    pub steps_cpu: u64,
    pub steps_gpu: u64,
    pub t_cpu: f64,
    pub t_gpu: f64,
    pub diffs: Vec<FieldDiff>,
}

impl CheckResult {
    pub fn worst(&self) -> f64 {
        self.diffs.iter().map(|d| d.max_rel).fold(0.0, f64::max)
    }
}

fn diff(l: &Layout, name: &str, a: &[f32], b: &[f32], count: usize, node: bool) -> FieldDiff {
    let (mut scale, mut dmax) = (0f64, 0f64);
    let extra = if node { 1 } else { 0 };
    for m in 0..count {
        for j in GHOST..GHOST + l.ny + extra {
            for i in GHOST..GHOST + l.nx + extra {
                let k = m * l.n + l.idx(i, j);
                scale = scale.max((a[k] as f64).abs());
                dmax = dmax.max((a[k] as f64 - b[k] as f64).abs());
            }
        }
    }
    FieldDiff {
        field: name.to_string(),
        max_rel: if scale > 0.0 { dmax / scale } else { dmax },
        scale,
    }
}

/// Compare two field sets over the interior.
pub fn compare(l: &Layout, a: &HostFields, b: &HostFields) -> Vec<FieldDiff> {
    vec![
        diff(l, "volume_fraction", &a.vf, &b.vf, l.nmat, false),
        diff(l, "density", &a.rho, &b.rho, l.nmat, false),
        diff(l, "energy", &a.e, &b.e, l.nmat, false),
        diff(l, "velocity_x", &a.ux, &b.ux, 1, true),
        diff(l, "velocity_y", &a.uy, &b.uy, 1, true),
    ]
}

/// Run `steps` steps on the CPU (f32) and on every GPU adapter found.
pub fn check_scene(scene: &Scene, steps: u64) -> Result<Vec<CheckResult>, String> {
    let t_end = scene.deck.time.t_end_s;
    let mut cpu = CpuBackend::<f32>::new(scene);
    let cc = cpu.advance_to(t_end, steps);
    let fc = cpu.fields();
    let mut out = Vec::new();
    let adapters = crate::gpu::adapters();
    if adapters.is_empty() {
        return Err("no GPU adapter found (install mesa-vulkan-drivers for lavapipe)".into());
    }
    for name in adapters {
        let mut gpu = crate::gpu::GpuBackend::new(scene, Some(&name))?;
        let gc = gpu.advance_to(t_end, steps);
        let fg = gpu.fields();
        out.push(CheckResult {
            adapter: gpu.adapter(),
            steps_cpu: cc.step,
            steps_gpu: gc.step,
            t_cpu: cc.t,
            t_gpu: gc.t,
            diffs: compare(&scene.layout, &fc, &fg),
        });
    }
    Ok(out)
}

pub fn check_deck(path: &Path, sets: &[String], steps: u64) -> Result<String, RunError> {
    let scene = load_scene(path, sets)?;
    let res = check_scene(&scene, steps).map_err(RunError::Backend)?;
    let mut s = format!("{}: CPU (f32) vs GPU after {steps} steps\n", path.display());
    for r in res {
        s += &format!(
            "  {}: steps cpu {} gpu {}, t cpu {:.9e} gpu {:.9e} s\n",
            r.adapter, r.steps_cpu, r.steps_gpu, r.t_cpu, r.t_gpu
        );
        for d in &r.diffs {
            s += &format!("    {:16} max |Δ|/max|cpu| = {:.3e}  (max|cpu| = {:.4e})\n", d.field, d.max_rel, d.scale);
        }
    }
    Ok(s)
}
