//! One run: deck → scene → backend → time loop with outputs → summary.

use crate::derived::Derived;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::deck::{self, DeckError};
use crate::output;
use crate::scene::Scene;
use crate::solver::{instability, instability_at, Backend, ControlHost, CpuBackend, Instability};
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
    /// A checkpoint that cannot be continued from (and why).
    Restart(String),
    /// The run will not fit in memory (the sizes, and what to change).
    Memory(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Deck(e) => write!(f, "{e}"),
            RunError::Backend(e) => write!(f, "backend: {e}"),
            RunError::Unstable(e) => write!(f, "{e}"),
            RunError::Output(e) => write!(f, "output: {e}"),
            RunError::Restart(e) => write!(f, "restart: {e}"),
            RunError::Memory(e) => write!(f, "memory: {e}"),
        }
    }
}
impl std::error::Error for RunError {}

impl From<DeckError> for RunError {
    fn from(e: DeckError) -> Self {
        RunError::Deck(e)
    }
}

/// An output directory for a new run: refused if it holds a previous run's outputs
/// (summary.json or history.csv) unless `force`, which removes the files a run writes
/// there — and nothing else — so that no stale picture of the old run remains.
pub fn prepare_out_dir(dir: &Path, force: bool) -> Result<(), RunError> {
    let previous = ["summary.json", "history.csv"]
        .iter()
        .any(|f| dir.join(f).exists());
    if !previous {
        return Ok(());
    }
    if !force {
        return Err(RunError::Output(format!(
            "{} holds the outputs of a previous run; give --force to replace them, or another --out",
            dir.display()
        )));
    }
    // Names a run writes: fixed ones, and `<what>_t<time>.<png|vti|pvti|csv>` with a time
    // tag that reads as a number (so my_test.png is not one), a VTK piece with `_p<k>`
    // after it.
    let time_tagged = |name: &str| {
        let Some((stem, ext)) = name.rsplit_once('.') else {
            return false;
        };
        let stem = match stem.rsplit_once("_p") {
            Some((s, k)) if ext == "vti" && k.parse::<usize>().is_ok() => s,
            _ => stem,
        };
        ["png", "vti", "pvti", "csv"].contains(&ext)
            && stem
                .rsplit_once("_t")
                .is_some_and(|(_, tag)| tag.parse::<f64>().is_ok())
    };
    let ours = |name: &str| {
        name == "summary.json"
            || name == "history.csv"
            || name == "impact_velocity.png"
            || name == "impact_penetration.png"
            || name.starts_with("checkpoint_0")
            || (name.starts_with('.') && name.ends_with(".partial"))
            || time_tagged(name)
    };
    for e in std::fs::read_dir(dir)
        .map_err(|e| RunError::Output(format!("{}: {e}", dir.display())))?
        .flatten()
    {
        let name = e.file_name().to_string_lossy().to_string();
        if !ours(&name) {
            continue;
        }
        let p = e.path();
        let r = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        r.map_err(|x| RunError::Output(format!("{}: {x}", p.display())))?;
    }
    Ok(())
}

/// Load a deck and build its scene.
pub fn load_scene(path: &Path, sets: &[String]) -> Result<Scene, RunError> {
    let (deck, src) = deck::load(path, sets)?;
    check_memory(&deck)?;
    let mut scene = Scene::build(deck, &src)?;
    scene.deck_dir = path
        .parent()
        .map(|d| d.canonicalize().unwrap_or_else(|_| d.to_path_buf()));
    Ok(scene)
}

/// Refuse a deck whose scene (and one readback of it) will not fit in the host's memory,
/// before the scene is built.
fn check_memory(deck: &crate::deck::Deck) -> Result<(), RunError> {
    let l = crate::layout::Layout::new(deck);
    // The part every backend needs on the host: the scene and one readback.
    let e = crate::memory::estimate(&l, true, 4);
    crate::memory::check_host(&e, l.cells(), "the scene", false).map_err(RunError::Memory)
}

/// The memory a backend choice needs for a scene.
pub fn memory_estimate(scene: &Scene, choice: BackendChoice) -> crate::memory::Estimate {
    let l = &scene.layout;
    match choice {
        BackendChoice::Cpu64 => crate::memory::estimate(l, false, 8),
        BackendChoice::Gpu => crate::memory::estimate(l, true, 4),
        BackendChoice::Cpu => crate::memory::estimate(l, false, 4),
        BackendChoice::Auto => {
            crate::memory::estimate(l, crate::gpu::hardware_adapter_present(), 4)
        }
    }
}

/// The memory estimate of a scene on the backend it runs on.
pub fn backend_memory(scene: &Scene, b: &dyn Backend) -> crate::memory::Estimate {
    let real = if b.precision() == "f64" { 8 } else { 4 };
    crate::memory::estimate(&scene.layout, b.kind() == "gpu", real)
}

/// Create the requested backend for a scene.
pub fn make_backend(scene: &Scene, choice: BackendChoice) -> Result<Box<dyn Backend>, RunError> {
    // The CPU path's fields live on the host: refuse what will not fit, with the sizes.
    if let BackendChoice::Cpu | BackendChoice::Cpu64 = choice {
        let e = memory_estimate(scene, choice);
        let what = if choice == BackendChoice::Cpu {
            "CPU f32"
        } else {
            "CPU f64"
        };
        crate::memory::check_host(&e, scene.layout.cells(), what, true)
            .map_err(RunError::Memory)?;
    }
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
            make_backend(scene, BackendChoice::Cpu)
        }
    }
}

/// The scene cut into blocks (`decomp`), on the CPU path or each on a GPU (`--backend
/// gpu`; `auto` stays on the CPU), this rank's blocks on `transport` (all of them with
/// `decomp::Local`).
pub fn make_decomposed(
    scene: &Scene,
    choice: BackendChoice,
    spec: crate::decomp::Spec,
    transport: Box<dyn crate::decomp::Transport>,
) -> Result<Box<dyn Backend>, RunError> {
    use crate::decomp::{Decomposed, Rebalance, Split};
    let grid = spec.grid_for(&scene.layout);
    let every = spec.rebalance_every.unwrap_or(if transport.ranks() > 1 {
        crate::decomp::REBALANCE_EVERY_STEPS
    } else {
        0
    });
    let rebalance = (every > 0).then_some(Rebalance {
        every_steps: every,
        threshold: spec
            .rebalance_threshold
            .unwrap_or(crate::decomp::REBALANCE_THRESHOLD),
    });
    let split = if spec.even {
        Split::Even
    } else {
        Split::ByLoad
    };
    let e = |e: String| RunError::Backend(format!("--decomp: {e}"));
    match choice {
        BackendChoice::Gpu => {
            // A rank's GPU: the launcher says which rank it is on its machine.
            let local = [
                "OMPI_COMM_WORLD_LOCAL_RANK",
                "MPI_LOCALRANKID",
                "SLURM_LOCALID",
            ]
            .iter()
            .find_map(|k| std::env::var(k).ok()?.parse().ok())
            .unwrap_or(0);
            let pick = crate::decomp::GpuPick::LocalRank(local);
            let b = Decomposed::<f32>::with_transport(scene, grid, split, transport)
                .and_then(|d| d.on_gpu(pick))
                .map_err(e)?;
            Ok(Box::new(b))
        }
        BackendChoice::Cpu64 => {
            let b = Decomposed::<f64>::with_transport(scene, grid, split, transport).map_err(e)?;
            Ok(Box::new(b.rebalancing(rebalance)))
        }
        BackendChoice::Cpu | BackendChoice::Auto => {
            let b = Decomposed::<f32>::with_transport(scene, grid, split, transport).map_err(e)?;
            Ok(Box::new(b.rebalancing(rebalance)))
        }
    }
}

pub struct RunOptions {
    pub out_dir: Option<PathBuf>,
    pub progress: bool,
    /// Without a terminal, a progress line every this many seconds.
    pub log_every_s: f64,
    /// Write PNG slices (lineouts and CSV are always written when out_dir is set).
    pub png: bool,
    /// Set by SIGINT/SIGTERM (main.rs): the run ends after the current step batch with a
    /// field dump, a checkpoint and `stop_reason: "interrupted"`.
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            out_dir: None,
            progress: false,
            log_every_s: crate::progress::LOG_EVERY_S,
            png: true,
            interrupt: None,
        }
    }
}

/// The fields, or the device failure that left them unread (a failed readback reads as
/// zeros, which must not reach an output, the tracker or a diagnostic).
fn read_fields(
    backend: &mut dyn Backend,
    ctrl: &crate::solver::ControlHost,
) -> Result<crate::solver::HostFields, RunError> {
    let f = backend.fields();
    match backend.failure() {
        Some(e) => Err(RunError::Backend(format!(
            "{}: {e}; reading the fields at step {}, t = {:.6e} s",
            backend.adapter(),
            ctrl.step,
            ctrl.t
        ))),
        None => Ok(f),
    }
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

/// Everything the time loop carries besides the backend's fields: what a checkpoint holds
/// so that a restart goes on as the uninterrupted run.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct DriverState {
    /// Conservation sums at the start of the run: the errors are measured against them.
    pub s0: [f64; 5],
    /// Seconds spent stepping, and writing outputs and checkpoints.
    pub wall_s: f64,
    pub output_s: f64,
    /// Names of the files written.
    pub outputs: Vec<String>,
    pub warnings: Vec<String>,
    pub dt_warnings: Vec<String>,
    /// First sampled time the kinetic energy fell below REST_KE_FRACTION of its start.
    pub t_rest_s: Option<f64>,
    /// Incident plateau of the impedance diagnostic, once sampled.
    pub incident_pa: Option<f64>,
    pub steps_checked: bool,
    /// The latest output time whose outputs are written (−∞: none).
    pub done_through_s: f64,
    /// When the next checkpoint is due (simulated time).
    pub next_checkpoint_s: Option<f64>,
    /// Checkpoint directories written by this run and the ones it restarted from, oldest first.
    pub checkpoints: Vec<String>,
    pub restarts: u32,
    pub watch: DtWatch,
    pub tracker: Option<crate::ballistic::outcome::Tracker>,
}

/// A run continued from a checkpoint (`restart`).
pub struct Resume {
    pub from: PathBuf,
    pub meta: crate::checkpoint::Meta,
    pub driver: DriverState,
}

/// Run a scene on a backend to t_end.
pub fn run(
    scene: &Scene,
    backend: &mut dyn Backend,
    opts: &RunOptions,
) -> Result<RunReport, RunError> {
    run_resumed(scene, backend, opts, None)
}

/// Run a scene on a backend to t_end, from its start or (`resume`) from a checkpoint loaded
/// into the backend.
/// The run's stops: (time, PNG slices, VTK file) at png_times, the png_every and
/// vtk_every cadences (VTK at the PNG times too with `vtk`), and t_end; sorted, one entry
/// per time.
pub fn output_times(deck: &crate::deck::Deck) -> Vec<(f64, bool, bool)> {
    let o = &deck.output;
    let t_end = deck.time.t_end_s;
    let mut v: Vec<(f64, bool, bool)> = o.png_times_s.iter().map(|t| (*t, true, o.vtk)).collect();
    let mut cadence = |dt: Option<f64>, png: bool| {
        if let Some(dt) = dt {
            // k·dt, not a running sum: no drift over thousands of outputs.
            let mut k = 1.0;
            while k * dt <= t_end * (1.0 + 1e-12) {
                v.push(((k * dt).min(t_end), png, o.vtk || !png));
                k += 1.0;
            }
        }
    };
    cadence(o.png_every_s, true);
    cadence(o.vtk_every_s, false);
    v.push((t_end, false, false));
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Times within round-off of each other are one stop with both outputs.
    let mut out: Vec<(f64, bool, bool)> = Vec::new();
    for s in v {
        match out.last_mut() {
            Some(l) if (s.0 - l.0).abs() <= 1e-9 * t_end => {
                // A cluster at the end is the end (the run ends there, not just before).
                if s.0 == t_end {
                    l.0 = t_end;
                }
                l.1 |= s.1;
                l.2 |= s.2;
            }
            _ => out.push(s),
        }
    }
    out
}

/// One line for people: deck, backend, steps to what time and why, wall time, the
/// conservation errors, the verdict of a ballistic run, where the outputs are.
pub fn one_line(summary: &serde_json::Value, out: &Path) -> String {
    let f = |k: &str| summary[k].as_f64().unwrap_or(f64::NAN);
    let mut s = format!(
        "{}: {} steps to t = {:.4e} s ({}) on {} in {:.1} s stepping + {:.1} s writing; mass error {:.1e}, energy error {:.1e}",
        summary["deck"].as_str().unwrap_or("?"),
        summary["steps"],
        f("t_end"),
        summary["stop_reason"].as_str().unwrap_or("?"),
        summary["adapter"].as_str().unwrap_or("?"),
        f("wall_s"),
        f("output_s"),
        f("mass_error"),
        f("energy_error"),
    );
    if let Some(v) = summary["verdict"].as_str() {
        s += &format!("; {v}");
    }
    s + &format!("; outputs in {}", out.display())
}

pub fn run_resumed(
    scene: &Scene,
    backend: &mut dyn Backend,
    opts: &RunOptions,
    resume: Option<Resume>,
) -> Result<RunReport, RunError> {
    let deck = &scene.deck;
    let oerr = |p: &Path, e: std::io::Error| RunError::Output(format!("{}: {e}", p.display()));
    if let Some(d) = &opts.out_dir {
        std::fs::create_dir_all(d).map_err(|e| oerr(d, e))?;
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
    let t_end = deck.time.t_end_s;
    let ctrl0 = backend.control();
    let mut stops = output_times(deck);
    // Diagnostics that sample an intermediate time stop the loop there too.
    let t_incident = deck
        .diagnostics
        .impedance
        .as_ref()
        .map(|s| s.incident_time_s);
    if let Some(ti) = t_incident {
        if !stops.iter().any(|s| s.0 == ti) {
            stops.push((ti, false, false));
        }
    }
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    let interval = deck.output.history_interval as u64;
    let restarted_from = resume.as_ref().map(|r| r.from.clone());
    let mut history;
    let mut st = match resume {
        Some(r) => {
            let mut st = r.driver;
            st.restarts += 1;
            // The restart's [time] may set other watchdog fractions.
            st.watch
                .set_fractions(deck.time.dt_watch_fraction, deck.time.dt_stop_fraction);
            // Output times the checkpoint has passed are not written again; new ones
            // before it cannot be.
            let (done, t_now) = (st.done_through_s, ctrl0.t);
            for (t, _, _) in stops.iter().filter(|s| s.0 > done && s.0 <= t_now) {
                let line = format!(
                    "output time {t:e} s lies before the checkpoint's t = {t_now:e} s: not written"
                );
                say(&None, &format!("warning: {line}"));
                st.warnings.push(line);
            }
            stops.retain(|s| s.0 > done && s.0 > t_now);
            // The history up to the checkpoint, then this run's rows.
            history = match &opts.out_dir {
                Some(d) => {
                    let h = d.join("history.csv");
                    let saved = r.from.join("history.csv");
                    if saved.exists() {
                        std::fs::copy(&saved, &h).map_err(|e| oerr(&h, e))?;
                        Some(output::History::append(d).map_err(RunError::Output)?)
                    } else {
                        Some(output::History::create(d, &extra_columns).map_err(RunError::Output)?)
                    }
                }
                None => None,
            };
            // Files of the run before the checkpoint that are where this run writes.
            st.outputs
                .retain(|n| opts.out_dir.as_ref().is_some_and(|d| d.join(n).exists()));
            st.checkpoints
                .retain(|n| opts.out_dir.as_ref().is_some_and(|d| d.join(n).exists()));
            st
        }
        None => {
            history = match &opts.out_dir {
                Some(d) => {
                    Some(output::History::create(d, &extra_columns).map_err(RunError::Output)?)
                }
                None => None,
            };
            let s0 = backend.sums();
            // One readback of the initial fields serves the tracker and the first row.
            let f0 = ballistic
                .map(|_| read_fields(backend, &ctrl0))
                .transpose()?;
            let tracker = ballistic
                .zip(f0.as_ref())
                .map(|(b, f)| crate::ballistic::outcome::Tracker::new(scene, b, f, ctrl0.t));
            if let Some(h) = history.as_mut() {
                let extra = f0.as_ref().map(extra_row).unwrap_or_default();
                h.row(ctrl0.step, ctrl0.t, 0.0, &s0, &extra)
                    .map_err(RunError::Output)?;
            }
            DriverState {
                s0,
                wall_s: 0.0,
                output_s: 0.0,
                outputs: Vec::new(),
                warnings: scene.warnings.clone(),
                dt_warnings: Vec::new(),
                t_rest_s: None,
                incident_pa: None,
                steps_checked: false,
                done_through_s: f64::NEG_INFINITY,
                next_checkpoint_s: deck.output.checkpoint_every_s.map(|dt| ctrl0.t + dt),
                checkpoints: Vec::new(),
                restarts: 0,
                watch: DtWatch::new(deck.time.dt_watch_fraction, deck.time.dt_stop_fraction),
                tracker,
            }
        }
    };
    // A restart may have changed the cadence (`--set output.checkpoint_every=…`).
    if let Some(dt) = deck.output.checkpoint_every_s {
        let next = st.next_checkpoint_s.get_or_insert(ctrl0.t + dt);
        *next = next.min(ctrl0.t + dt);
    } else {
        st.next_checkpoint_s = None;
    }
    let s0 = st.s0;
    let mut progress = crate::progress::Progress::new(opts.progress, opts.log_every_s, t_end);
    let bar = progress.bar().clone();
    let interrupted = || {
        opts.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
    };
    let mut ctrl = ctrl0;
    let mut stop_reason = "t_end";
    for (t_stop, png_here, vtk_here) in stops {
        if stop_reason != "t_end" {
            break;
        }
        loop {
            let interval = interval
                .min(deck.time.max_steps.saturating_sub(ctrl.step))
                .max(1);
            let start = Instant::now();
            ctrl = backend.advance_to(t_stop, interval);
            st.wall_s += start.elapsed().as_secs_f64();
            if let Some(e) = backend.failure() {
                progress.finish();
                return Err(RunError::Backend(format!(
                    "{}: {e}; the run stopped after step {}, t = {:.6e} s, with no outputs after it (restart from a checkpoint written before it)",
                    backend.adapter(),
                    ctrl.step,
                    ctrl.t
                )));
            }
            if ctrl.error != 0 {
                let f = backend.fields();
                let inst =
                    instability(&scene.layout, &ctrl, &f, deck.time.dt_min_s).expect("error set");
                return Err(fail(scene, opts, &bar, &f, ctrl.t, inst));
            }
            // A step cut short to land on t_stop is not a sample of the stable step.
            if ctrl.running && ctrl.dt > 0.0 {
                let verdict = st.watch.check(ctrl.dt);
                if verdict != Verdict::Fine {
                    let f = backend.fields();
                    let c = ctrl.dt_cell as usize;
                    let (cs, q) = (ctrl.dt_cs, ctrl.dt_q);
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
                    st.dt_warnings.push(line);
                }
            }
            // Once the first step's ramp (×growth from DT_FIRST_FRACTION) is over: will
            // max_steps end the run before t_end?
            if !st.steps_checked
                && ctrl.step >= STEPS_BEFORE_ESTIMATE
                && ctrl.running
                && ctrl.dt > 0.0
            {
                st.steps_checked = true;
                let need = ctrl.step as f64 + (t_end - ctrl.t) / ctrl.dt;
                if need > deck.time.max_steps as f64 {
                    let t_reach = ctrl.t + (deck.time.max_steps - ctrl.step) as f64 * ctrl.dt;
                    let line = format!(
                        "t_end = {t_end:e} s needs about {need:.3e} steps at the present dt = {:.3e} s, more than time.max_steps = {}: the run will stop near t = {t_reach:.3e} s",
                        ctrl.dt, deck.time.max_steps
                    );
                    say(&bar, &format!("warning: {line}"));
                    st.warnings.push(line);
                }
            }
            let s = backend.sums();
            if st.t_rest_s.is_none() && s0[2] > 0.0 && s[2] <= REST_KE_FRACTION * s0[2] {
                st.t_rest_s = Some(ctrl.t);
            }
            let mut decided = None;
            let mut extra = Vec::new();
            if let (Some(spec), Some(tr)) = (ballistic, st.tracker.as_mut()) {
                let at_check = ctrl.t >= tr.next_check_s || !ctrl.running;
                if at_check || history.is_some() {
                    let f = read_fields(backend, &ctrl)?;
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
            progress.update(ctrl.t, ctrl.dt, ctrl.step);
            if ctrl.step >= deck.time.max_steps {
                // Like LS-DYNA's ENDCYC: a normal end, recorded as the stop reason.
                stop_reason = "max_steps";
                break;
            }
            if !ctrl.running {
                break;
            }
            // Between batches the state is whole: a checkpoint here changes nothing.
            let stop_now = interrupted();
            if stop_now || st.next_checkpoint_s.is_some_and(|t| ctrl.t >= t) {
                checkpoint(scene, backend, opts, &bar, &mut st, ctrl, history.is_some())?;
            }
            if stop_now {
                stop_reason = "interrupted";
                break;
            }
        }
        if let (Some(ti), Some(spec)) = (t_incident, &deck.diagnostics.impedance) {
            if t_stop == ti && !ctrl.running {
                let f = read_fields(backend, &ctrl)?;
                st.incident_pa = Some(crate::diagnostics::impedance::incident_plateau(
                    &Derived::new(scene, &f),
                    spec,
                ));
            }
        }
        // A decided ballistic run is pictured where it ended, an interrupted one dumped.
        let png_here = png_here || matches!(stop_reason, "stopped" | "perforated" | "interrupted");
        if let Some(d) = &opts.out_dir {
            let start = Instant::now();
            let f = read_fields(backend, &ctrl)?;
            // Derived once per output time, read by every writer.
            let dv = Derived::new(scene, &f);
            let mut files = Vec::new();
            if png_here && opts.png {
                files.extend(output::write_pngs(&dv, ctrl.t, d).map_err(RunError::Output)?);
            }
            if vtk_here || (png_here && (deck.output.vtk || stop_reason == "interrupted")) {
                files.extend(
                    backend
                        .write_vti(&dv, ctrl.t, d)
                        .map_err(RunError::Output)?,
                );
            }
            files.extend(output::write_lineouts(&dv, ctrl.t, d).map_err(RunError::Output)?);
            for p in files {
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                if !st.outputs.contains(&name) {
                    st.outputs.push(name);
                }
            }
            st.output_s += start.elapsed().as_secs_f64();
        }
        if stop_reason == "t_end" && !ctrl.running {
            st.done_through_s = t_stop;
            // The last output time is the end: the end checkpoint (below) covers it.
            let last = t_stop >= t_end;
            let stop_now = interrupted() && !last;
            if !last && (stop_now || st.next_checkpoint_s.is_some_and(|t| ctrl.t >= t)) {
                checkpoint(scene, backend, opts, &bar, &mut st, ctrl, history.is_some())?;
            }
            if stop_now {
                stop_reason = "interrupted";
                // The field dump an interrupt promises, where this stop wrote none.
                if let (Some(d), false) = (&opts.out_dir, vtk_here || (png_here && deck.output.vtk))
                {
                    let f = read_fields(backend, &ctrl)?;
                    let dv = Derived::new(scene, &f);
                    for p in backend
                        .write_vti(&dv, ctrl.t, d)
                        .map_err(RunError::Output)?
                    {
                        st.outputs
                            .push(p.file_name().unwrap().to_string_lossy().to_string());
                    }
                }
            }
        }
    }
    progress.finish();
    if deck.output.checkpoint_at_end && stop_reason != "interrupted" {
        checkpoint(scene, backend, opts, &bar, &mut st, ctrl, history.is_some())?;
    }
    let wall = st.wall_s;
    let s1 = backend.sums();
    let booked = backend.booked();
    let inflow: Vec<f64> = backend.inflow().iter().map(|s| s.iter().sum()).collect();
    let inflow_total: f64 = inflow.iter().sum();
    let inflow_energy = backend.inflow_energy();
    let fields = backend.fields();
    if let Some(e) = backend.failure() {
        return Err(RunError::Backend(format!(
            "{}: {e}; reading the final state at step {}, t = {:.6e} s",
            backend.adapter(),
            ctrl.step,
            ctrl.t
        )));
    }
    let recorded = crate::diagnostics::Recorded {
        incident_pa: st.incident_pa,
    };
    let mut results = crate::diagnostics::results(&Derived::new(scene, &fields), ctrl.t, &recorded);
    let mut verdict = None;
    if let (Some(spec), Some(tr)) = (ballistic, st.tracker.as_mut()) {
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
        t.insert("time_to_rest_s".into(), json!(st.t_rest_s));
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
    let closed = !crate::layout::has_open_boundary(&scene.params, scene.layout.dim);
    let cells = scene.layout.cells() as u64;
    // Pictures of the impact: velocities and penetration against time.
    if let (Some(d), Some(tr), Some(spec)) = (&opts.out_dir, &st.tracker, ballistic) {
        if opts.png && tr.series.len() > 1 {
            let start = Instant::now();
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
                    if !st.outputs.iter().any(|n| n == file) {
                        st.outputs.push(file.to_string());
                    }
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
            st.output_s += start.elapsed().as_secs_f64();
        }
    }
    let mem = backend_memory(scene, backend);
    let memory = json!({
        "host_bytes": mem.host_bytes(),
        "device_bytes": mem.device_bytes,
        "bytes_per_cell": (mem.host_bytes() + mem.device_bytes) / cells.max(1),
        "host_available_bytes": crate::memory::host_available(),
    });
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
        // Stepping only (every run before a restart included); writing is output_s.
        "wall_s": wall,
        "output_s": st.output_s,
        "cell_steps_per_s": if wall > 0.0 { (cells * ctrl.step) as f64 / wall } else { 0.0 },
        // Quiet-tile skipping: the share of 16 × 16 tiles computed, over all steps (null:
        // every tile, every step).
        "live_tile_share": backend.live_tile_share(),
        // Of the (material, tile) pairs, the share the remap sweep computed (CPU path; null
        // where it computes every material of a live tile).
        "live_material_share": backend.live_material_share(),
        // A decomposed run's blocks: where each lies, its cells, tiles computed and time in
        // the halo exchange (null for an undivided run).
        "decomposition": backend.decomposition(),
        // Stepping time per pass (CPU path; empty where the backend does not time passes).
        "pass_seconds": backend.pass_seconds().into_iter().map(|(k, v)| (k.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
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
        "dt_warnings": st.dt_warnings,
        "warnings": st.warnings,
        "mass_kg": s1[0],
        "internal_energy_j": s1[1],
        "kinetic_energy_j": s1[2],
        "results": results,
        "restarts": st.restarts,
        "restarted_from": restarted_from.map(|p| p.display().to_string()),
        "checkpoints": st.checkpoints,
        "code_version": crate::checkpoint::code_version(),
        "memory": memory,
        "files": st.outputs,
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

/// Write a checkpoint of the run as it stands between two batches (none without an output
/// directory), drop the oldest beyond `output.checkpoint_keep`, and set the next due time.
fn checkpoint(
    scene: &Scene,
    backend: &mut dyn Backend,
    opts: &RunOptions,
    bar: &Option<indicatif::ProgressBar>,
    st: &mut DriverState,
    ctrl: ControlHost,
    with_history: bool,
) -> Result<(), RunError> {
    let deck = &scene.deck;
    if let (Some(every), Some(next)) = (
        deck.output.checkpoint_every_s,
        st.next_checkpoint_s.as_mut(),
    ) {
        while *next <= ctrl.t {
            *next += every;
        }
    }
    let Some(d) = &opts.out_dir else {
        return Ok(());
    };
    let start = Instant::now();
    let l = &scene.layout;
    let meta = crate::checkpoint::Meta {
        format: crate::checkpoint::FORMAT,
        code_version: crate::checkpoint::code_version(),
        deck_file: deck.file.clone(),
        deck_dir: scene.deck_dir.clone(),
        deck_text: scene.deck_text.clone(),
        backend: backend.kind().into(),
        precision: backend.precision().into(),
        adapter: backend.adapter(),
        t_s: ctrl.t,
        step: ctrl.step,
        dims: [l.nx, l.ny],
        materials: l.nmat,
        state_bytes: 0,
        arrays: backend.checkpoint_arrays().into(),
    };
    let name = format!("checkpoint_{:08}", ctrl.step);
    if !st.checkpoints.contains(&name) {
        st.checkpoints.push(name);
    }
    // The checkpoint's own driver state already counts it (and its time) as written.
    let driver = rmp_serde::to_vec(&*st).map_err(|e| RunError::Output(e.to_string()))?;
    let mut arrays = backend.state_arrays();
    if let Some(e) = backend.failure() {
        return Err(RunError::Backend(format!(
            "{}: {e}; no checkpoint written at step {}",
            backend.adapter(),
            ctrl.step
        )));
    }
    // The material parameters as the run used them: a restart whose materials.toml has
    // changed them is refused.
    arrays.push((
        MATERIAL_PARAMS.into(),
        bytemuck::cast_slice(&scene.mats).to_vec(),
    ));
    let history = with_history.then(|| d.join("history.csv"));
    let path = crate::checkpoint::write(d, &meta, &arrays, &driver, history.as_deref())
        .map_err(RunError::Output)?;
    while st.checkpoints.len() > deck.output.checkpoint_keep {
        let old = st.checkpoints.remove(0);
        let _ = std::fs::remove_dir_all(d.join(old));
    }
    st.output_s += start.elapsed().as_secs_f64();
    if opts.progress {
        say(
            bar,
            &format!(
                "checkpoint at t = {:.4e} s, step {}: {}",
                ctrl.t,
                ctrl.step,
                path.display()
            ),
        );
    }
    Ok(())
}

/// The array of a checkpoint that holds the scene's material parameters.
const MATERIAL_PARAMS: &str = "material_params";

/// Load a checkpoint for a restart: its deck (or `deck`, which may differ from it only in
/// the tables of `checkpoint::RESTART_MAY_CHANGE`) with `sets` applied, the backend it was
/// written on with its state, and the driver's state. `any_build`: accept a checkpoint
/// of another build (with a warning).
pub fn restart(
    ckpt: &Path,
    deck: Option<&Path>,
    sets: &[String],
    backend: Option<BackendChoice>,
    any_build: bool,
) -> Result<(Scene, Box<dyn Backend>, Resume), RunError> {
    // GPU blocks' checkpoints (the CPU path's layout) continue on GPU blocks only.
    if let Ok((m, _)) = crate::checkpoint::read_meta(ckpt, true) {
        if m.backend == "gpu" && !m.arrays.is_empty() {
            return Err(RunError::Restart(format!(
                "{}: written by GPU blocks; it continues on GPU blocks (`restart_with` and `make_decomposed`; --decomp on the command line)",
                ckpt.display()
            )));
        }
    }
    restart_with(ckpt, deck, sets, backend, any_build, make_backend)
}

/// `restart`, the backend made by `make` (a decomposed one, `make_decomposed`).
pub fn restart_with(
    ckpt: &Path,
    deck: Option<&Path>,
    sets: &[String],
    backend: Option<BackendChoice>,
    any_build: bool,
    make: impl FnOnce(&Scene, BackendChoice) -> Result<Box<dyn Backend>, RunError>,
) -> Result<(Scene, Box<dyn Backend>, Resume), RunError> {
    use crate::checkpoint;
    let (meta, build_warning) =
        checkpoint::read_meta(ckpt, any_build).map_err(RunError::Restart)?;
    let text = match deck {
        Some(p) => {
            let t = std::fs::read_to_string(p).map_err(|e| {
                RunError::Restart(format!("{}: cannot read deck: {e}", p.display()))
            })?;
            deck::apply_overrides(&p.display().to_string(), &t, sets)?
        }
        None => deck::apply_overrides(&meta.deck_file, &meta.deck_text, sets)?,
    };
    let changed = checkpoint::deck_changes(&meta.deck_text, &text).map_err(RunError::Restart)?;
    if !changed.is_empty() {
        return Err(RunError::Restart(format!(
            "{}: the deck differs from the checkpoint's in {}; a restart may change only [{}] keys (rerun the deck from its start for anything else)",
            ckpt.display(),
            changed.join(", "),
            checkpoint::RESTART_MAY_CHANGE.join("], [")
        )));
    }
    let (d, src) = deck::parse(&meta.deck_file, text.clone(), meta.deck_dir.clone())
        .map_err(|e| deck::blame_set(e, sets, &text))?;
    check_memory(&d)?;
    let mut scene = Scene::build(d, &src)?;
    scene.deck_dir = meta.deck_dir.clone();
    let l = &scene.layout;
    if [l.nx, l.ny] != meta.dims || l.nmat != meta.materials {
        return Err(RunError::Restart(format!(
            "{}: the checkpoint holds {:?} cells × {} materials, the deck {:?} × {}",
            ckpt.display(),
            meta.dims,
            meta.materials,
            [l.nx, l.ny],
            l.nmat
        )));
    }
    let written = match (meta.backend.as_str(), meta.precision.as_str()) {
        ("cpu", "f64") => BackendChoice::Cpu64,
        ("cpu", _) => BackendChoice::Cpu,
        _ => BackendChoice::Gpu,
    };
    if let Some(b) = backend.filter(|b| *b != BackendChoice::Auto && *b != written) {
        return Err(RunError::Restart(format!(
            "{}: written on the {} backend ({}); it continues only there, not on --backend {:?} (drop --backend)",
            ckpt.display(),
            meta.backend,
            meta.precision,
            b
        )));
    }
    // The GPU it ran on: another adapter's compiler may round differently. (GPU blocks'
    // checkpoints, in the CPU path's layout, continue on GPU blocks: `make`.)
    let mut b = match written {
        BackendChoice::Gpu if meta.arrays.is_empty() => {
            crate::gpu::GpuBackend::new(&scene, Some(&meta.adapter))
                .map(|g| Box::new(g) as Box<dyn Backend>)
                .map_err(|e| {
                    RunError::Restart(format!(
                        "{}: written on the GPU adapter {}: {e}",
                        ckpt.display(),
                        meta.adapter
                    ))
                })?
        }
        _ => make(&scene, written)?,
    };
    let arrays = checkpoint::read_arrays(ckpt, &meta).map_err(RunError::Restart)?;
    // (A checkpoint of an earlier build, taken with --any-build, may not record them.)
    let recorded = arrays.get(MATERIAL_PARAMS).map(Vec::as_slice);
    if recorded.is_some_and(|m| m != bytemuck::cast_slice::<_, u8>(&scene.mats)) {
        return Err(RunError::Restart(format!(
            "{}: the material parameters differ from those the checkpoint ran with (was materials.toml in {} changed?); rerun the deck from its start",
            ckpt.display(),
            meta.deck_dir.as_deref().map(|d| d.display().to_string()).unwrap_or_else(|| "the deck's directory".into())
        )));
    }
    b.load_state_arrays(&arrays)
        .map_err(|e| RunError::Restart(format!("{}: {e}", ckpt.display())))?;
    let mut driver: DriverState = rmp_serde::from_slice(&arrays[checkpoint::DRIVER])
        .map_err(|e| RunError::Restart(format!("{}: driver state: {e}", ckpt.display())))?;
    if let Some(w) = build_warning {
        say(&None, &format!("warning: {w}"));
        driver.warnings.push(w);
    }
    Ok((
        scene,
        b,
        Resume {
            from: ckpt.to_path_buf(),
            meta,
            driver,
        },
    ))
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
fn corner_speed(l: &crate::layout::Layout, f: &crate::solver::HostFields, c: usize) -> f64 {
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
        let dump = output::vtk::write_vti(&Derived::new(scene, f), t_s, d)
            .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
            .ok();
        let _ = output::write_json(
            &d.join("summary.json"),
            &json!({"deck": scene.deck.file, "error": inst.to_string(), "step": inst.step, "t": inst.t_s, "dump": dump}),
        );
    }
    RunError::Unstable(inst)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAS: &str = "[grid]\ncells = [10]\nlower = [0.0]\nupper = [1.0]\n[time]\nt_end = 1.0\n[[material]]\nname = \"gas\"\nrho0 = 1.0\neos = { kind = \"ideal_gas\", gamma = 1.4 }\n[[region]]\nmaterial = \"gas\"\nshape = \"all\"\ndensity = 1.0\npressure = 1.0\n[output]\n";

    fn deck(extra: &str) -> crate::deck::Deck {
        crate::deck::parse("t.toml", format!("{GAS}{extra}\n"), None)
            .unwrap()
            .0
    }

    /// Cadences add stops at k·Δt (no drift), merged with png_times; VTK follows the
    /// PNGs with `vtk` and its own cadence.
    #[test]
    fn output_cadences() {
        let d = deck("png_times = [0.25]\npng_every = 0.1\nvtk_every = 0.5\nvtk = false");
        let v = output_times(&d);
        assert_eq!(v.len(), 11, "{v:?}");
        assert_eq!(v[1], (0.2, true, false));
        assert_eq!(v[2], (0.25, true, false));
        assert!((v[5].0 - 0.5).abs() < 1e-12 && v[5].1 && v[5].2, "{v:?}");
        assert_eq!(v[10], (1.0, true, true));
        let e = crate::deck::parse("t.toml", format!("{GAS}png_every = 1e-6\n"), None)
            .err()
            .expect("1e6 outputs accepted");
        assert!(e.to_string().contains("output.png_every"), "{e}");
    }

    /// A directory with a previous run is refused, and with force only the run's files go.
    #[test]
    fn previous_outputs_refused_or_replaced() {
        let d = std::env::temp_dir().join(format!("ballista_prev_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("checkpoint_00000010")).unwrap();
        for f in [
            "summary.json",
            "history.csv",
            "density_t1.0000e-5.png",
            "fields_t2.0000e-5.vti",
            "notes.txt",
            "my.png",
            "my_test.png",
            "data_tuned.csv",
        ] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        let e = prepare_out_dir(&d, false).unwrap_err().to_string();
        assert!(e.contains("--force"), "{e}");
        prepare_out_dir(&d, true).unwrap();
        let mut left: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .collect();
        left.sort();
        assert_eq!(
            left,
            ["data_tuned.csv", "my.png", "my_test.png", "notes.txt"]
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
