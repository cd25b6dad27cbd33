//! One run: deck → scene → backend → time loop with outputs → summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::json;

use crate::deck::{self, DeckError};
use crate::output;
use crate::scene::Scene;
use crate::solver::{instability, instability_at, Backend, CpuBackend, Instability};
use crate::watchdog::{DtWatch, Verdict};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// A hardware GPU if one is present, else the CPU path.
    Auto,
    /// The multi-threaded CPU path (f32, the GPU's arithmetic).
    Cpu,
    /// The CPU path in f64 (to measure f32 round-off).
    Cpu64,
    /// wgpu on whatever adapter exists, software ones included.
    Gpu,
}

#[derive(Debug)]
pub enum RunError {
    Deck(DeckError),
    Backend(String),
    Unstable(crate::solver::Instability),
    Output(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Deck(e) => write!(f, "{e}"),
            RunError::Backend(e) => write!(f, "backend: {e}"),
            RunError::Unstable(e) => write!(f, "{e}"),
            RunError::Output(e) => write!(f, "output: {e}"),
        }
    }
}
impl std::error::Error for RunError {}

impl From<DeckError> for RunError {
    fn from(e: DeckError) -> Self {
        RunError::Deck(e)
    }
}

/// Load a deck and build its scene.
pub fn load_scene(path: &Path, sets: &[String]) -> Result<Scene, RunError> {
    let (deck, src) = deck::load(path, sets)?;
    Ok(Scene::build(deck, &src)?)
}

/// Create the requested backend for a scene.
pub fn make_backend(scene: &Scene, choice: BackendChoice) -> Result<Box<dyn Backend>, RunError> {
    match choice {
        BackendChoice::Cpu => Ok(Box::new(CpuBackend::<f32>::new(scene))),
        BackendChoice::Cpu64 => Ok(Box::new(CpuBackend::<f64>::new(scene))),
        BackendChoice::Gpu => crate::gpu::GpuBackend::new(scene, None)
            .map(|b| Box::new(b) as Box<dyn Backend>)
            .map_err(RunError::Backend),
        BackendChoice::Auto => {
            if crate::gpu::hardware_adapter_present() {
                if let Ok(b) = crate::gpu::GpuBackend::new(scene, None) {
                    return Ok(Box::new(b));
                }
            }
            Ok(Box::new(CpuBackend::<f32>::new(scene)))
        }
    }
}

pub struct RunOptions {
    pub out_dir: Option<PathBuf>,
    pub progress: bool,
    /// Write PNG slices (lineouts and CSV are always written when out_dir is set).
    pub png: bool,
}

/// What a finished run reports (also written as summary.json).
pub struct RunReport {
    pub summary: serde_json::Value,
    pub fields: crate::solver::HostFields,
    pub t_s: f64,
    pub steps: u64,
    pub wall_s: f64,
}

/// Steps after which the step-count estimate is made: 0.1 × CFL grown by 1.1 per step
/// reaches the CFL limit after 25 steps.
pub const STEPS_BEFORE_ESTIMATE: u64 = 30;

/// "At rest": kinetic energy below this fraction of its initial value.
pub const REST_KE_FRACTION: f64 = 0.01;

/// Run a scene on a backend to t_end.
pub fn run(
    scene: &Scene,
    backend: &mut dyn Backend,
    opts: &RunOptions,
) -> Result<RunReport, RunError> {
    let deck = &scene.deck;
    if let Some(d) = &opts.out_dir {
        std::fs::create_dir_all(d)
            .map_err(|e| RunError::Output(format!("{}: {e}", d.display())))?;
    }
    // Ballistic decks: per-material sums and the projectile's extent in history.csv, and
    // the outcome followed through the run ([stop]).
    let ballistic = deck.ballistic.as_ref();
    let extra_columns: Vec<String> = match ballistic {
        Some(_) => {
            let mut v = Vec::new();
            for m in &deck.materials {
                for q in [
                    "mass_kg",
                    "momentum_z_kg_m_s",
                    "kinetic_energy_j",
                    "internal_energy_j",
                ] {
                    v.push(format!("{}_{q}", m.name));
                }
            }
            v.extend(["projectile_nose_m".into(), "projectile_tail_m".into()]);
            v
        }
        None => Vec::new(),
    };
    let extra_row = |f: &crate::solver::HostFields| -> Vec<f64> {
        let mut v: Vec<f64> = crate::ballistic::outcome::material_sums(scene, f)
            .iter()
            .flatten()
            .copied()
            .collect();
        if let Some(spec) = ballistic {
            let (nose, tail) = crate::ballistic::outcome::extent(scene, spec, f);
            v.extend([nose, tail]);
        }
        v
    };
    let mut history = match &opts.out_dir {
        Some(d) => Some(output::History::create(d, &extra_columns).map_err(RunError::Output)?),
        None => None,
    };
    let t_end = deck.time.t_end_s;
    let mut stops: Vec<(f64, bool)> = deck.output.png_times_s.iter().map(|t| (*t, true)).collect();
    if !stops.iter().any(|(t, _)| *t >= t_end) {
        stops.push((t_end, false));
    }
    // Diagnostics that sample an intermediate time stop the loop there too.
    let t_incident = deck
        .diagnostics
        .impedance
        .as_ref()
        .map(|s| s.incident_time_s);
    if let Some(ti) = t_incident {
        if !stops.iter().any(|(t, _)| *t == ti) {
            stops.push((ti, false));
        }
    }
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut recorded = crate::diagnostics::Recorded::default();
    let interval = deck.output.history_interval as u64;
    let s0 = backend.sums();
    let ctrl0 = backend.control();
    // One readback of the initial fields serves the tracker and the first history row.
    let f0 = ballistic.map(|_| backend.fields());
    let mut tracker = ballistic
        .zip(f0.as_ref())
        .map(|(b, f)| crate::ballistic::outcome::Tracker::new(scene, b, f, ctrl0.t));
    if let Some(h) = history.as_mut() {
        let extra = f0.as_ref().map(extra_row).unwrap_or_default();
        h.row(ctrl0.step, ctrl0.t, 0.0, &s0, &extra)
            .map_err(RunError::Output)?;
    }
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {percent}% t={msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut wall = 0.0;
    let mut outputs = Vec::new();
    let mut ctrl = ctrl0;
    let mut stop_reason = "t_end";
    // Time to rest: the first sampled time the kinetic energy is below 1 % of its start.
    let mut t_rest: Option<f64> = None;
    let mut watch = DtWatch::new(deck.time.dt_watch_fraction, deck.time.dt_stop_fraction);
    let mut dt_warnings = Vec::new();
    let mut warnings = scene.warnings.clone();
    let mut steps_checked = false;
    for (t_stop, png_here) in stops {
        if stop_reason != "t_end" {
            break;
        }
        loop {
            let interval = interval
                .min(deck.time.max_steps.saturating_sub(ctrl.step))
                .max(1);
            let start = Instant::now();
            ctrl = backend.advance_to(t_stop, interval);
            wall += start.elapsed().as_secs_f64();
            if ctrl.error != 0 {
                let f = backend.fields();
                let inst =
                    instability(&scene.layout, &ctrl, &f, deck.time.dt_min_s).expect("error set");
                return Err(fail(scene, opts, &bar, &f, ctrl.t, inst));
            }
            // A step cut short to land on t_stop is not a sample of the stable step.
            if ctrl.active && ctrl.dt > 0.0 {
                let verdict = watch.check(ctrl.dt);
                if verdict != Verdict::Fine {
                    let f = backend.fields();
                    let c = ctrl.dt_cell as usize;
                    let (cs, q) = backend.cell_cs_q(c);
                    let (med, frac, what) = match verdict {
                        Verdict::Stop { median_s } => {
                            (median_s, deck.time.dt_stop_fraction, "time step collapsed")
                        }
                        Verdict::Warn { median_s } => {
                            (median_s, deck.time.dt_watch_fraction, "time step dropped")
                        }
                        Verdict::Fine => unreachable!(),
                    };
                    let reason = format!(
                        "{what}: dt = {:.3e} s is below {frac:e} of its running median {med:.3e} s, controlled by c = {cs:.4e} m/s, q = {q:.4e} Pa, max corner |u| = {:.4e} m/s",
                        ctrl.dt,
                        corner_speed(&scene.layout, &f, c)
                    );
                    let inst = instability_at(&scene.layout, ctrl.step, ctrl.t, reason, c, &f);
                    if let Verdict::Stop { .. } = verdict {
                        return Err(fail(scene, opts, &bar, &f, ctrl.t, inst));
                    }
                    let line = inst.to_string().replacen("run unstable", "warning", 1);
                    say(&bar, &line);
                    dt_warnings.push(line);
                }
            }
            // Once the first step's ramp (×growth from DT_FIRST_FRACTION) is over: will
            // max_steps end the run before t_end?
            if !steps_checked && ctrl.step >= STEPS_BEFORE_ESTIMATE && ctrl.active && ctrl.dt > 0.0
            {
                steps_checked = true;
                let need = ctrl.step as f64 + (t_end - ctrl.t) / ctrl.dt;
                if need > deck.time.max_steps as f64 {
                    let t_reach = ctrl.t + (deck.time.max_steps - ctrl.step) as f64 * ctrl.dt;
                    let line = format!(
                        "t_end = {t_end:e} s needs about {need:.3e} steps at the present dt = {:.3e} s, more than time.max_steps = {}: the run will stop near t = {t_reach:.3e} s",
                        ctrl.dt, deck.time.max_steps
                    );
                    say(&bar, &format!("warning: {line}"));
                    warnings.push(line);
                }
            }
            let s = backend.sums();
            if t_rest.is_none() && s0[2] > 0.0 && s[2] <= REST_KE_FRACTION * s0[2] {
                t_rest = Some(ctrl.t);
            }
            let mut decided = None;
            let mut extra = Vec::new();
            if let (Some(spec), Some(tr)) = (ballistic, tracker.as_mut()) {
                let at_check = ctrl.t >= tr.next_check_s || !ctrl.active;
                if at_check || history.is_some() {
                    let f = backend.fields();
                    if at_check {
                        let left = left_far_side(backend.inflow());
                        decided = tr.update(scene, spec, &deck.stop, &f, ctrl.t, &left);
                    }
                    extra = extra_row(&f);
                }
            }
            if let Some(h) = history.as_mut() {
                h.row(ctrl.step, ctrl.t, ctrl.dt, &s, &extra)
                    .map_err(RunError::Output)?;
            }
            if let (Some(reason), true) = (decided, deck.stop.enabled) {
                stop_reason = reason;
                break;
            }
            if let Some(b) = &bar {
                b.set_position((1000.0 * ctrl.t / t_end) as u64);
                b.set_message(format!("{:.4e} s step {}", ctrl.t, ctrl.step));
            }
            if ctrl.step >= deck.time.max_steps {
                // Like LS-DYNA's ENDCYC: a normal end, recorded as the stop reason.
                stop_reason = "max_steps";
                break;
            }
            if !ctrl.active {
                break;
            }
        }
        if let (Some(ti), Some(spec)) = (t_incident, &deck.diagnostics.impedance) {
            if t_stop == ti {
                let f = backend.fields();
                recorded.incident_pa = Some(crate::diagnostics::impedance::incident_plateau(
                    scene, spec, &f,
                ));
            }
        }
        // A decided ballistic run is pictured where it ended.
        let png_here = png_here || stop_reason == "stopped" || stop_reason == "perforated";
        if let Some(d) = &opts.out_dir {
            let f = backend.fields();
            if png_here && opts.png {
                outputs.extend(output::write_pngs(scene, &f, ctrl.t, d).map_err(RunError::Output)?);
            }
            if png_here && deck.output.vtk {
                outputs
                    .push(output::vtk::write_vti(scene, &f, ctrl.t, d).map_err(RunError::Output)?);
            }
            outputs.extend(output::write_lineouts(scene, &f, ctrl.t, d).map_err(RunError::Output)?);
        }
    }
    if let Some(b) = &bar {
        b.finish();
    }
    let s1 = backend.sums();
    let booked = backend.booked();
    let inflow: Vec<f64> = backend.inflow().iter().map(|s| s.iter().sum()).collect();
    let inflow_total: f64 = inflow.iter().sum();
    let inflow_energy = backend.inflow_energy();
    let fields = backend.fields();
    let mut results = crate::diagnostics::results(scene, &fields, ctrl.t, &recorded);
    let mut verdict = None;
    if let (Some(spec), Some(tr)) = (ballistic, tracker.as_mut()) {
        // The outcome at the end (also where the run ended by t_end or max_steps).
        if tr.last.as_ref().is_none_or(|o| o.t_s != ctrl.t) {
            let left = left_far_side(backend.inflow());
            tr.update(scene, spec, &deck.stop, &fields, ctrl.t, &left);
        }
        if let Some(o) = &tr.last {
            let line = crate::ballistic::outcome::verdict(o, tr.ke0_j, stop_reason);
            results.insert("impact".into(), serde_json::to_value(o).unwrap_or_default());
            say(&bar, &format!("{line}, {wall:.1} s"));
            verdict = Some(line);
        }
    }
    if let Some(serde_json::Value::Object(t)) = results.get_mut("taylor") {
        t.insert("time_to_rest_s".into(), json!(t_rest));
        // Initial kinetic (+ internal) energy against kinetic + internal, which holds the
        // plastic work.
        let (e0, e1) = (s0[1] + s0[2], s1[1] + s1[2]);
        t.insert(
            "energy_balance".into(),
            json!(if e0 > 0.0 { (e1 - e0) / e0 } else { 0.0 }),
        );
    }
    let e0 = s0[1] + s0[2];
    let e1 = s1[1] + s1[2];
    let e_scale = e0.abs().max(e1.abs());
    let closed = !crate::state::has_open_boundary(&scene.params, scene.layout.dim);
    let cells = scene.layout.cells() as u64;
    // Pictures of the impact: velocities and penetration against time.
    if let (Some(d), Some(tr), Some(spec)) = (&opts.out_dir, &tracker, ballistic) {
        if opts.png && tr.series.len() > 1 {
            let t_us: Vec<f64> = tr.series.iter().map(|s| s.0 * 1e6).collect();
            let mut vs = vec![(
                "projectile".to_string(),
                t_us.clone(),
                tr.series.iter().map(|s| s.1[0]).collect::<Vec<f64>>(),
            )];
            for (k, (part, _)) in spec.parts.iter().enumerate() {
                vs.push((
                    part.clone(),
                    t_us.clone(),
                    tr.series.iter().map(|s| s.1[k + 1]).collect(),
                ));
            }
            let mut plot =
                |file: &str, title: &str, y: &str, series: &[(String, Vec<f64>, Vec<f64>)]| {
                    let path = d.join(file);
                    output::png::multi_line_plot(&path, title, "t [µs]", y, series)
                        .map_err(|e| RunError::Output(format!("{}: {e}", path.display())))?;
                    outputs.push(path);
                    Ok::<(), RunError>(())
                };
            plot(
                "impact_velocity.png",
                "projectile velocity along the flight",
                "velocity [m/s]",
                &vs,
            )?;
            let depth = vec![(
                "nose".to_string(),
                t_us.clone(),
                tr.series.iter().map(|s| s.2 * 1e3).collect::<Vec<f64>>(),
            )];
            plot(
                "impact_penetration.png",
                "nose below the first plate's struck face",
                "depth [mm]",
                &depth,
            )?;
        }
    }
    let summary = json!({
        "deck": deck.file,
        "title": deck.title,
        "backend": backend.kind(),
        "adapter": backend.adapter(),
        "dims": [scene.layout.nx, if scene.layout.dim > 1 { scene.layout.ny } else { 1 }],
        "geometry": format!("{:?}", deck.grid.geometry).to_lowercase(),
        "cells": cells,
        "steps": ctrl.step,
        "t_end": ctrl.t,
        "wall_s": wall,
        "cell_steps_per_s": if wall > 0.0 { (cells * ctrl.step) as f64 / wall } else { 0.0 },
        "stop_reason": stop_reason,
        "verdict": verdict,
        "closed_domain": closed,
        // Raw changes, and the errors: change plus what the run booked (discarded slivers,
        // KE defect kept out of the heat) minus what came in through the sides, same
        // normalisation (initial mass; the larger of the initial and final total energy).
        "mass_change": (s1[0] - s0[0]) / s0[0],
        "energy_change": if e_scale > 0.0 { (e1 - e0) / e_scale } else { 0.0 },
        "mass_error": (s1[0] + booked[0] - s0[0] - inflow_total) / s0[0],
        "inflow_mass_kg": deck.materials.iter().zip(&inflow).map(|(m, x)| (m.name.clone(), json!(x))).collect::<serde_json::Map<_, _>>(),
        "energy_error": if e_scale > 0.0 { (e1 + booked[1] + booked[2] - e0 - inflow_energy) / e_scale } else { 0.0 },
        "inflow_energy_j": inflow_energy,
        "discarded_mass_kg": booked[0],
        "discarded_energy_j": booked[1],
        "ke_defect_unplaced_j": booked[2],
        "dt_warnings": dt_warnings,
        "warnings": warnings,
        "mass_kg": s1[0],
        "internal_energy_j": s1[1],
        "kinetic_energy_j": s1[2],
        "results": results,
        "files": outputs.iter().map(|p| p.file_name().unwrap().to_string_lossy().to_string()).collect::<Vec<_>>(),
    });
    if let Some(d) = &opts.out_dir {
        output::write_json(&d.join("summary.json"), &summary).map_err(RunError::Output)?;
    }
    Ok(RunReport {
        summary,
        fields,
        t_s: ctrl.t,
        steps: ctrl.step,
        wall_s: wall,
    })
}

/// Mass of each material that has left through y_low, the far side of a ballistic stack
/// (the projectile flies along −z).
fn left_far_side(inflow: Vec<[f64; 4]>) -> Vec<f64> {
    inflow.iter().map(|s| (-s[2]).max(0.0)).collect()
}

/// A line for the user: above the progress bar if one is drawn, else on stderr (a bar
/// without a terminal is hidden and would swallow it).
fn say(bar: &Option<indicatif::ProgressBar>, line: &str) {
    match bar {
        Some(b) if !b.is_hidden() => b.println(line),
        _ => eprintln!("{line}"),
    }
}

/// Largest corner speed of cell c (padded index).
fn corner_speed(l: &crate::state::Layout, f: &crate::solver::HostFields, c: usize) -> f64 {
    [c, c + 1, c + l.w, c + l.w + 1]
        .iter()
        .filter(|&&n| n < f.ux.len())
        .map(|&n| (f.ux[n] as f64).hypot(f.uy[n] as f64))
        .fold(0.0, f64::max)
}

/// A run that went wrong: abandon the bar, dump the fields and a summary naming the cell.
fn fail(
    scene: &Scene,
    opts: &RunOptions,
    bar: &Option<indicatif::ProgressBar>,
    f: &crate::solver::HostFields,
    t_s: f64,
    inst: Instability,
) -> RunError {
    if let Some(b) = bar {
        b.abandon();
    }
    if let Some(d) = &opts.out_dir {
        let dump = output::vtk::write_vti(scene, f, t_s, d)
            .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
            .ok();
        let _ = output::write_json(
            &d.join("summary.json"),
            &json!({"deck": scene.deck.file, "error": inst.to_string(), "step": inst.step, "t": inst.t_s, "dump": dump}),
        );
    }
    RunError::Unstable(inst)
}
