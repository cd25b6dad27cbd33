//! CPU-versus-GPU cross-check: run the same scene on the CPU path and on each GPU adapter
//! for a number of steps and compare every field.

use std::path::Path;

use crate::layout::{Layout, GHOST};
use crate::run::{load_scene, RunError};
use crate::scene::Scene;
use crate::solver::{Backend, CpuBackend, HostFields};

/// CPU-vs-GPU verdict: on every field and both measures, the GPU may differ from the CPU
/// (f32) by at most `RATIO_LIMIT` times what the CPU in f32 differs from the CPU in f64 on
/// the same deck and steps (the round-off the f32 path carries anyway), or by
/// `DIFF_FLOOR` where f32 and f64 agree to a few ulps. Measured on the shipped decks
/// (tests/cross_check.rs, llvmpipe Vulkan and GL): ratios 0.6–3 on most decks, up to 5
/// on the PLIC disc and 8.5 (local) at the bronze piston's shock front, where two f32
/// paths land a front a round-off apart; one deck (void_block) reaches 11.6 and has its
/// own bound there. The ungated copy_state pass (the output-time defect) gives 17 on Sod.
pub const RATIO_LIMIT: f64 = 10.0;
/// Relative differences below this pass whatever f32 vs f64 shows: ~8 f32 ulps.
pub const DIFF_FLOOR: f64 = 1e-6;
/// The local measure compares a cell with its own magnitude, but not below this share of
/// the field's scale (where the field is round-off, e.g. the momentum of a still cell).
pub const LOCAL_FLOOR: f64 = 1e-3;

/// Per-field difference: max over interior entries of |a − b| divided by the field scale
/// (`max_rel`), and of |a − b| / max(|a|, |b|, LOCAL_FLOOR · scale) (`max_local`).
#[derive(Clone, Debug)]
pub struct FieldDiff {
    pub field: String,
    pub max_rel: f64,
    pub max_local: f64,
    pub scale: f64,
    /// Where the largest difference is: (material, i, j) interior indices, and both values.
    pub at: (usize, usize, usize),
    pub values: (f32, f32),
    /// Where the largest local difference is, and both values.
    pub at_local: (usize, usize, usize),
    pub values_local: (f32, f32),
}

#[derive(Clone, Debug)]
pub struct CheckResult {
    pub adapter: String,
    pub steps_cpu: u64,
    pub steps_gpu: u64,
    pub t_cpu: f64,
    pub t_gpu: f64,
    /// The stop time both legs of the run passed through (an output time).
    pub t_stop_mid: f64,
    /// CPU (f32) vs GPU.
    pub diffs: Vec<FieldDiff>,
    /// CPU (f32) vs CPU (f64), the same fields in the same order.
    pub reference: Vec<FieldDiff>,
}

impl CheckResult {
    pub fn worst(&self) -> f64 {
        self.diffs.iter().map(|d| d.max_rel).fold(0.0, f64::max)
    }
    /// Allowed difference for a measured f32-vs-f64 difference.
    pub fn allowed(reference: f64, ratio_limit: f64) -> f64 {
        (ratio_limit * reference).max(DIFF_FLOOR)
    }
    /// Fields (with the measure) that fail the verdict at `RATIO_LIMIT`; empty when the
    /// check passes.
    pub fn failures(&self) -> Vec<String> {
        self.failures_at(RATIO_LIMIT)
    }
    /// The verdict with another ratio limit.
    pub fn failures_at(&self, ratio_limit: f64) -> Vec<String> {
        let mut out = Vec::new();
        if self.steps_cpu != self.steps_gpu {
            out.push(format!(
                "step counts differ: cpu {} gpu {}",
                self.steps_cpu, self.steps_gpu
            ));
        }
        for (d, r) in self.diffs.iter().zip(&self.reference) {
            for (what, g, f) in [
                ("scaled", d.max_rel, r.max_rel),
                ("local", d.max_local, r.max_local),
            ] {
                if g.is_nan() || g > Self::allowed(f, ratio_limit) {
                    out.push(format!(
                        "{} ({what}): gpu {:.3e} > allowed {:.3e} (f32 vs f64 {:.3e})",
                        d.field,
                        g,
                        Self::allowed(f, ratio_limit),
                        f
                    ));
                }
            }
        }
        out
    }
}

fn diff(
    l: &Layout,
    name: &str,
    a: &[f32],
    b: &[f32],
    count: usize,
    node: bool,
    scale_of: Option<f64>,
) -> FieldDiff {
    let (mut scale, mut dmax) = (0f64, 0f64);
    let mut at = (0, 0, 0);
    let mut values = (0.0, 0.0);
    let extra = if node { 1 } else { 0 };
    for m in 0..count {
        for j in GHOST..GHOST + l.ny + extra {
            for i in GHOST..GHOST + l.nx + extra {
                let k = m * l.n + l.idx(i, j);
                scale = scale.max(scale_of.unwrap_or((a[k] as f64).abs()));
                let d = (a[k] as f64 - b[k] as f64).abs();
                if d > dmax {
                    dmax = d;
                    at = (m, i - GHOST, j - GHOST);
                    values = (a[k], b[k]);
                }
            }
        }
    }
    let mut local = 0f64;
    let mut at_local = (0, 0, 0);
    let mut values_local = (0.0, 0.0);
    for m in 0..count {
        for j in GHOST..GHOST + l.ny + extra {
            for i in GHOST..GHOST + l.nx + extra {
                let k = m * l.n + l.idx(i, j);
                let (x, y) = (a[k] as f64, b[k] as f64);
                let mag = x.abs().max(y.abs()).max(LOCAL_FLOOR * scale);
                if mag > 0.0 && (x - y).abs() / mag > local {
                    local = (x - y).abs() / mag;
                    at_local = (m, i - GHOST, j - GHOST);
                    values_local = (a[k], b[k]);
                }
            }
        }
    }
    FieldDiff {
        field: name.to_string(),
        max_rel: if scale > 0.0 { dmax / scale } else { dmax },
        max_local: local,
        scale,
        at,
        values,
        at_local,
        values_local,
    }
}

/// Partial densities f_m ρ_m, energy densities f_m ρ_m e_m and nodal momenta m_n u_n: the
/// conserved quantities, which stay meaningful where a material is a sliver or a node is
/// nearly empty (there ρ, e and u are ratios of round-off-sized numbers and may legitimately
/// differ, or one path may drop a 1e-10 sliver that the other keeps).
///
/// Scales: a field is compared with the size of its own budget — energy densities with the
/// largest total (internal + kinetic) energy density, momentum components with the largest
/// momentum magnitude — because a quantity that is zero in exact arithmetic (the internal
/// energy of a cold block, the cross-stream momentum of a symmetric flow) carries only
/// round-off, which cannot be compared relative to itself.
fn conserved(l: &Layout, f: &HostFields) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>, f64, f64) {
    let mut pd = vec![0f32; l.n * l.nmat];
    let mut ed = vec![0f32; l.n * l.nmat];
    let mut cell_mass = vec![0f32; l.n];
    for m in 0..l.nmat {
        for c in 0..l.n {
            let k = m * l.n + c;
            pd[k] = f.vf[k] * f.rho[k];
            ed[k] = pd[k] * f.e[k];
            cell_mass[c] += pd[k];
        }
    }
    let (mut px, mut py) = (vec![0f32; l.n], vec![0f32; l.n]);
    for j in 1..l.h - 1 {
        for i in 1..l.w - 1 {
            let n = l.idx(i, j);
            let m = 0.25
                * (cell_mass[n] + cell_mass[n - 1] + cell_mass[n - l.w] + cell_mass[n - l.w - 1]);
            px[n] = m * f.ux[n];
            py[n] = m * f.uy[n];
        }
    }
    let mut e_scale: f64 = 0.0;
    let mut p_scale: f64 = 0.0;
    for j in GHOST..GHOST + l.ny {
        for i in GHOST..GHOST + l.nx {
            let c = l.idx(i, j);
            let u2 = 0.25
                * [c, c + 1, c + l.w, c + l.w + 1]
                    .iter()
                    .map(|&n| (f.ux[n] * f.ux[n] + f.uy[n] * f.uy[n]) as f64)
                    .sum::<f64>();
            let ie: f64 = (0..l.nmat).map(|m| ed[m * l.n + c] as f64).sum();
            e_scale = e_scale.max(ie.abs() + 0.5 * cell_mass[c] as f64 * u2);
        }
    }
    for n in 0..l.n {
        p_scale = p_scale.max(((px[n] as f64).powi(2) + (py[n] as f64).powi(2)).sqrt());
    }
    (pd, ed, px, py, e_scale, p_scale)
}

/// Compare two field sets over the interior.
pub fn compare(l: &Layout, a: &HostFields, b: &HostFields) -> Vec<FieldDiff> {
    let (pa, ea, xa, ya, es, ps) = conserved(l, a);
    let (pb, eb, xb, yb, _, _) = conserved(l, b);
    // Only what the deck has: fractions where there is more than one material or void, the
    // y momentum in 2D.
    let mut v = Vec::new();
    if !l.pure1 {
        v.push(diff(
            l,
            "volume_fraction",
            &a.vf,
            &b.vf,
            l.nmat,
            false,
            None,
        ));
    }
    v.push(diff(l, "partial_density", &pa, &pb, l.nmat, false, None));
    v.push(diff(l, "energy_density", &ea, &eb, l.nmat, false, Some(es)));
    v.push(diff(l, "momentum_x", &xa, &xb, 1, true, Some(ps)));
    if l.dim > 1 {
        v.push(diff(l, "momentum_y", &ya, &yb, 1, true, Some(ps)));
    }
    if l.strength {
        // The stress, plastic strain and damage a cell carries, f_m q_m: in a sliver the
        // material's own values are ratios of round-off and may legitimately differ.
        let weighted = |f: &HostFields, q: usize| -> Vec<f32> {
            let mut out = vec![0f32; l.nmat * l.n];
            // A fluid carries none (zero).
            for m in (0..l.nmat).filter(|m| l.solid(*m)) {
                for c in 0..l.n {
                    out[m * l.n + c] = f.vf[m * l.n + c] * f.sv[l.sidx(q, m, c)];
                }
            }
            out
        };
        let mut sa = Vec::new();
        let mut sb = Vec::new();
        for q in 0..3 {
            sa.extend(weighted(a, q));
            sb.extend(weighted(b, q));
        }
        let smax = sa.iter().fold(0f64, |m, x| m.max((*x as f64).abs()));
        v.push(diff(
            l,
            "deviatoric_stress",
            &sa,
            &sb,
            3 * l.nmat,
            false,
            Some(smax),
        ));
        let (ea, eb) = (
            weighted(a, crate::layout::S_EPS),
            weighted(b, crate::layout::S_EPS),
        );
        let emax = ea.iter().fold(0f64, |m, x| m.max((*x as f64).abs()));
        v.push(diff(
            l,
            "plastic_strain",
            &ea,
            &eb,
            l.nmat,
            false,
            Some(emax),
        ));
        let (da, db) = (
            weighted(a, crate::layout::S_DMG),
            weighted(b, crate::layout::S_DMG),
        );
        v.push(diff(l, "damage", &da, &db, l.nmat, false, Some(1.0)));
    }
    v
}

/// What a run booked across its sides, with the totals that scale it.
struct Booked {
    mass_in_kg: Vec<f64>,
    energy_in_j: f64,
    mass_kg: f64,
    energy_j: f64,
}

impl Booked {
    fn of(b: &mut dyn Backend) -> Booked {
        let s = b.sums();
        Booked {
            mass_in_kg: b.inflow().iter().map(|s| s.iter().sum()).collect(),
            energy_in_j: b.inflow_energy(),
            mass_kg: s[0],
            energy_j: s[1] + s[2],
        }
    }
    /// The booked inflows as two entries, `boundary_mass` (worst material) and
    /// `boundary_energy`, each against the run's total mass or energy.
    fn compare(&self, o: &Booked) -> Vec<FieldDiff> {
        let entry = |name: &str, d: f64, scale: f64, a: f64, b: f64| {
            let rel = if scale > 0.0 { d / scale } else { 0.0 };
            FieldDiff {
                field: name.into(),
                max_rel: rel,
                max_local: rel,
                scale,
                at: (0, 0, 0),
                values: (a as f32, b as f32),
                at_local: (0, 0, 0),
                values_local: (a as f32, b as f32),
            }
        };
        let (mut dm, mut am, mut bm) = (0f64, 0f64, 0f64);
        for (a, b) in self.mass_in_kg.iter().zip(&o.mass_in_kg) {
            if (a - b).abs() >= dm {
                (dm, am, bm) = ((a - b).abs(), *a, *b);
            }
        }
        vec![
            entry("boundary_mass", dm, self.mass_kg.abs(), am, bm),
            entry(
                "boundary_energy",
                (self.energy_in_j - o.energy_in_j).abs(),
                self.energy_j.abs(),
                self.energy_in_j,
                o.energy_in_j,
            ),
        ]
    }
}

/// Run `steps` steps to t_end (or fewer if it comes first) on the CPU in f32 and f64 and on
/// every GPU adapter found, each stopping once on the way at the same stop time (as a run
/// stops at an output time) and then going on: a pass that acts after the stop, or a
/// state the stop changes, shows as a difference.
pub fn check_scene(scene: &Scene, steps: u64) -> Result<Vec<CheckResult>, String> {
    let t_end = scene.deck.time.t_end_s;
    // The stop time: half a step past where the CPU is after half the steps, so that the
    // step before it is cut short, as at an output time.
    let t_mid = {
        let mut probe = CpuBackend::<f32>::new(scene);
        let c = probe.advance_to(t_end, (steps / 2).max(1));
        (c.t + 0.5 * c.dt).min(t_end)
    };
    let two_legs = |b: &mut dyn Backend| -> (crate::solver::ControlHost, HostFields, Booked) {
        let c1 = b.advance_to(t_mid, steps);
        let left = steps.saturating_sub(c1.step);
        let c = if left > 0 && c1.error == 0 {
            b.advance_to(t_end, left)
        } else {
            c1
        };
        (c, b.fields(), Booked::of(b))
    };
    let (cc, fc, bc) = two_legs(&mut CpuBackend::<f32>::new(scene));
    let (_, f64_fields, b64) = two_legs(&mut CpuBackend::<f64>::new(scene));
    // Walls and clamped sides book nothing: the side tallies are compared where a side is
    // open to flow or work.
    let open = crate::layout::has_open_boundary(&scene.params, scene.layout.dim);
    let mut reference = compare(&scene.layout, &fc, &f64_fields);
    if open {
        reference.extend(bc.compare(&b64));
    }
    let mut out = Vec::new();
    let adapters = crate::gpu::adapters();
    if adapters.is_empty() {
        return Err("no GPU adapter found (install mesa-vulkan-drivers for lavapipe)".into());
    }
    for name in adapters {
        let mut gpu = crate::gpu::GpuBackend::new(scene, Some(&name))?;
        let (gc, fg, bg) = two_legs(&mut gpu);
        // A device failure leaves zeros or a stale state: not a difference to report.
        if let Some(e) = gpu.failure() {
            return Err(format!("{}: {e}", gpu.adapter()));
        }
        let mut diffs = compare(&scene.layout, &fc, &fg);
        if open {
            diffs.extend(bc.compare(&bg));
        }
        out.push(CheckResult {
            adapter: gpu.adapter(),
            steps_cpu: cc.step,
            steps_gpu: gc.step,
            t_cpu: cc.t,
            t_gpu: gc.t,
            t_stop_mid: t_mid,
            diffs,
            reference: reference.clone(),
        });
    }
    Ok(out)
}

/// The report of `ballista check` and whether every adapter passed.
pub fn check_deck(path: &Path, sets: &[String], steps: u64) -> Result<(String, bool), RunError> {
    let scene = load_scene(path, sets)?;
    let res = check_scene(&scene, steps).map_err(RunError::Backend)?;
    let mut s = format!(
        "{}: CPU (f32) vs GPU after {steps} steps, through a stop at t = {:.6e} s; allowed: \
         {RATIO_LIMIT} × the CPU f32-vs-f64 difference, at least {DIFF_FLOOR:e}\n",
        path.display(),
        res.first().map(|r| r.t_stop_mid).unwrap_or(0.0)
    );
    let mut pass = true;
    for r in res {
        s += &format!(
            "  {}: steps cpu {} gpu {}, t cpu {:.9e} gpu {:.9e} s\n",
            r.adapter, r.steps_cpu, r.steps_gpu, r.t_cpu, r.t_gpu
        );
        s +=
            "    field            scaled (f32 vs f64)    local (f32 vs f64)    worst scaled at; worst local at\n";
        for (d, f) in r.diffs.iter().zip(&r.reference) {
            s += &format!(
                "    {:16} {:.3e} ({:.3e})    {:.3e} ({:.3e})    material {} cell ({}, {}): cpu {:e}, gpu {:e}; material {} cell ({}, {}): cpu {:e}, gpu {:e}\n",
                d.field, d.max_rel, f.max_rel, d.max_local, f.max_local, d.at.0, d.at.1, d.at.2, d.values.0, d.values.1,
                d.at_local.0, d.at_local.1, d.at_local.2, d.values_local.0, d.values_local.1
            );
        }
        let fails = r.failures();
        if fails.is_empty() {
            s += "    PASS\n";
        } else {
            pass = false;
            for f in fails {
                s += &format!("    FAIL {f}\n");
            }
        }
    }
    Ok((s, pass))
}
