//! `ballista bench`: throughput of the hydro-only 2D ideal-gas problem of the standard
//! Lagrange-remap mini-app benchmark (a 10 × 10 box, a dense energetic corner region in a
//! light ambient gas, 960² cells, 87 steps) on each backend.

use std::collections::BTreeMap;

use crate::deck;
use crate::flops::{Counted, Ops};
use crate::run::BackendChoice;
use crate::scene::Scene;
use crate::schedule::Schedule;
use crate::solver::{Backend, CpuBackend};

/// End time of the mini-app's short benchmark (bm_short, [Mallinson13]) and the kinetic
/// energy its reference OpenMP build (f64) reaches there, measured on the 2-core development
/// machine: `ballista bench`'s time-to-solution target.
pub const BM_SHORT_END_TIME: f64 = 0.50297;
pub const BM_SHORT_REFERENCE_KE: f64 = 1.1932;

/// The bench deck (SI-free unit problem, γ = 1.4): ambient ρ = 0.2, e = 1; corner region
/// x < 5, y < 2 with ρ = 1, e = 2.5.
pub fn bench_deck(size: usize, steps: u64) -> String {
    bench_deck_to(size, steps, 1.0e3)
}

/// The bench deck run to `t_end` (at most `steps` steps).
pub fn bench_deck_to(size: usize, steps: u64, t_end: f64) -> String {
    format!(
        r#"title = "bench: 2D ideal-gas Lagrange-remap, {size}x{size}"
[grid]
cells = [{size}, {size}]
lower = [0.0, 0.0]
upper = [10.0, 10.0]
[time]
t_end = {t_end:e}
cfl = 0.7
growth = 1.5
dt_initial = 0.04
max_steps = {steps}
[hydro]
q_quadratic = 1.5
q_linear = 0.06
[[material]]
name = "gas"
rho0 = 1.0
eos = {{ kind = "ideal_gas", gamma = 1.4 }}
[[region]]
material = "gas"
shape = "all"
density = 0.2
energy = 1.0
[[region]]
material = "gas"
shape = "box"
lower = [0.0, 0.0]
upper = [5.0, 2.0]
density = 1.0
energy = 2.5
"#
    )
}

/// The strength + damage case: the same grid filled with AISI 4340 (Johnson-Cook strength
/// and failure, library entry `steel_4340_jc`) in which the corner region is driven at
/// 500 m/s into the wall, so the plasticity and damage passes do real work.
pub fn bench_strength_deck(size: usize, steps: u64) -> String {
    format!(
        r#"title = "bench: 2D strength + damage, {size}x{size}"
[grid]
cells = [{size}, {size}]
lower = [0.0, 0.0]
upper = [0.01, 0.01]
[time]
t_end = 1.0
cfl = 0.5
max_steps = {steps}
[hydro]
q_linear = 0.3
[[material]]
name = "steel"
library = "steel_4340_jc"
[[region]]
material = "steel"
shape = "all"
[[region]]
material = "steel"
shape = "box"
lower = [0.0, 0.0]
upper = [0.005, 0.002]
velocity = [-500.0, 0.0]
"#
    )
}

/// The multi-material case: three materials in every role a ballistic scene has — a copper
/// (Johnson-Cook strength and failure) projectile at 500 m/s into an AISI 4340 plate (JC
/// strength and failure), both in air — so the interface reconstruction, the mixed-cell
/// closure, plasticity and damage all run.
pub fn bench_multimaterial_deck(size: usize, steps: u64) -> String {
    format!(
        r#"title = "bench: 2D three materials, strength + damage, {size}x{size}"
[grid]
cells = [{size}, {size}]
lower = [0.0, 0.0]
upper = [0.01, 0.01]
[time]
t_end = 1.0
cfl = 0.5
max_steps = {steps}
[hydro]
q_linear = 0.3
[[material]]
name = "projectile"
library = "copper_ofhc_jc"
[[material]]
name = "plate"
library = "steel_4340_jc"
damage = {{ kind = "johnson_cook", d1 = 0.05, d2 = 3.44, d3 = -2.12, d4 = 0.002, d5 = 0.61 }}
[[material]]
name = "air"
library = "air"
[[region]]
material = "air"
shape = "all"
pressure = 101325.0
[[region]]
material = "plate"
shape = "box"
lower = [0.0, 0.0]
upper = [0.01, 0.004]
[[region]]
material = "projectile"
shape = "cylinder"
center = [0.005, 0.0065]
radius = 0.0025
velocity = [0.0, -500.0]
"#
    )
}

/// f32 words per cell-step from the pass table (`passes::Row::words_per_cell`): the
/// minimum traffic if every array a pass touches moves once (a read-write array twice).
/// Halo passes touch only the ghost frame.
pub fn words_per_cell_step(scene: &Scene) -> usize {
    words_by_pass(scene).values().sum()
}

pub fn bytes_per_cell_step(scene: &Scene) -> f64 {
    (words_per_cell_step(scene) * 4) as f64
}

/// Steps of the timestamped GPU run that gives the time by pass.
const TIMED_STEPS: u64 = 20;

/// "pass share%, …", largest first.
fn pass_shares(seconds: &[(&'static str, f64)]) -> String {
    let total: f64 = seconds.iter().map(|p| p.1).sum();
    let mut passes = seconds.to_vec();
    passes.sort_by(|a, b| b.1.total_cmp(&a.1));
    passes
        .iter()
        .map(|(k, v)| format!("{k} {:.0}%", 100.0 * v / total))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Host copy bandwidth [bytes/s] (read + write) of a 256 MiB f32 array copied on the
/// rayon pool the CPU backend steps on, best of three: the ceiling a pass that moves its
/// arrays once could reach.
pub fn cpu_copy_bandwidth() -> f64 {
    use rayon::prelude::*;
    const WORDS: usize = 64 << 20;
    const CHUNK: usize = 1 << 16;
    let src = vec![1.0f32; WORDS];
    let mut dst = vec![0.0f32; WORDS];
    let mut best = f64::INFINITY;
    for _ in 0..4 {
        let t = std::time::Instant::now();
        dst.par_chunks_mut(CHUNK)
            .zip(src.par_chunks(CHUNK))
            .for_each(|(d, s)| d.copy_from_slice(s));
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&dst);
    2.0 * (WORDS * 4) as f64 / best
}

/// Wall time and count of the steps timed.
fn measure(b: &mut dyn Backend, scene: &Scene, steps: u64) -> (f64, u64) {
    // One step to warm up (pipelines, caches), then the timed steps.
    let c0 = b.advance_to(scene.deck.time.t_end_s, 1).step;
    let start = std::time::Instant::now();
    let c = b.advance_to(scene.deck.time.t_end_s, steps);
    (start.elapsed().as_secs_f64(), c.step.saturating_sub(c0))
}

/// The cases `ballista bench` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Case {
    /// The hydro deck to the mini-app's end time (time to solution).
    Solution,
    /// Hydro-only 2D ideal gas, a fixed number of steps.
    Hydro,
    /// Strength + damage 2D (AISI 4340, Johnson-Cook).
    Strength,
    /// Three materials with strength and damage (Cu into 4340, in air).
    Multi,
}

pub fn bench(
    size: usize,
    steps: u64,
    which: &[BackendChoice],
    cases: &[Case],
    roofline: bool,
) -> Result<(), String> {
    let on = |c: Case| cases.is_empty() || cases.contains(&c);
    if on(Case::Solution) {
        time_to_solution(size, which)?;
    }
    let opts = CaseOptions {
        size,
        steps,
        roofline,
    };
    if on(Case::Hydro) {
        bench_case(
            &bench_deck(size, steps + 1),
            "hydro-only 2D ideal gas",
            &opts,
            which,
        )?;
    }
    if on(Case::Strength) {
        let what = "strength + damage 2D (AISI 4340, JC)";
        bench_case(&bench_strength_deck(size, steps + 1), what, &opts, which)?;
    }
    if on(Case::Multi) {
        let what = "3 materials, strength + damage 2D (Cu into 4340, in air)";
        bench_case(
            &bench_multimaterial_deck(size, steps + 1),
            what,
            &opts,
            which,
        )?;
    }
    Ok(())
}

/// The hydro deck to the mini-app's end time on each backend: wall time (stepping only),
/// steps, the kinetic energy against the reference build's (960² only) and the total-energy
/// drift, so that a faster step is never bought with a wrong answer.
fn time_to_solution(size: usize, which: &[BackendChoice]) -> Result<(), String> {
    let text = bench_deck_to(size, 1_000_000, BM_SHORT_END_TIME);
    let (d, src) = deck::parse("bench", text, None).map_err(|e| e.to_string())?;
    let scene = Scene::build(d, &src).map_err(|e| e.to_string())?;
    println!(
        "bench: time to solution, hydro-only 2D ideal gas {size}x{size} to t = {BM_SHORT_END_TIME} (the mini-app's bm_short{})",
        if size == 960 {
            format!(", reference kinetic energy {BM_SHORT_REFERENCE_KE}")
        } else {
            String::new()
        }
    );
    // Through the run driver, as `ballista run` steps it (host syncs, sampling, the failure
    // checks), without outputs: the wall time is the driver's stepping time.
    let report = |kind: &str, b: &mut dyn Backend| {
        let s0 = b.sums();
        match crate::run::run(&scene, b, &crate::run::RunOptions::default()) {
            Ok(r) => {
                let s1 = b.sums();
                let ke = s1[2];
                let drift = (s1[1] + s1[2]) / (s0[1] + s0[2]) - 1.0;
                let ke_err = if size == 960 {
                    format!(" ({:+.2} %)", 100.0 * (ke / BM_SHORT_REFERENCE_KE - 1.0))
                } else {
                    String::new()
                };
                println!(
                    "  {kind:5} {:48} {:>8.3} s  {} steps to t = {:.5}, kinetic energy {ke:.4}{ke_err}, total energy {drift:+.1e}",
                    b.adapter(),
                    r.wall_s,
                    r.steps,
                    r.t_s
                );
            }
            Err(e) => println!("  {kind:5} {:48} failed: {e}", b.adapter()),
        }
    };
    let all = which.is_empty();
    if all || which.contains(&BackendChoice::Cpu) || which.contains(&BackendChoice::Auto) {
        report("cpu", &mut CpuBackend::<f32>::new(&scene));
    }
    if which.contains(&BackendChoice::Cpu64) {
        report("cpu64", &mut CpuBackend::<f64>::new(&scene));
    }
    if all || which.contains(&BackendChoice::Gpu) {
        for name in crate::gpu::adapters() {
            match crate::gpu::GpuBackend::new(&scene, Some(&name)) {
                Ok(mut b) => report("gpu", &mut b),
                Err(e) => println!("  gpu   {name}: {e}"),
            }
        }
    }
    Ok(())
}

struct CaseOptions {
    size: usize,
    steps: u64,
    roofline: bool,
}

/// Steps of the counted run (`count_ops`): one of each parity, the two sweep orders.
const COUNTED_STEPS: u64 = 2;

/// The arithmetic of a counted run: per pass name, over `cell_steps` cell-steps.
pub struct Counts {
    pub cell_steps: f64,
    pub by_pass: BTreeMap<&'static str, Ops>,
}

impl Counts {
    /// Flops per cell-step of pass `name` (0 for a pass without arithmetic).
    pub fn flops(&self, name: &str) -> f64 {
        self.by_pass.get(name).map_or(0.0, |o| o.flops() as f64) / self.cell_steps
    }
    /// Divisions and square roots per cell-step of pass `name`.
    pub fn slow_ops(&self, name: &str) -> f64 {
        self.by_pass
            .get(name)
            .map_or(0.0, |o| (o.div + o.sqrt) as f64)
            / self.cell_steps
    }
    /// Flops per cell-step of the whole step.
    pub fn total_flops(&self) -> f64 {
        self.by_pass.values().map(|o| o.flops() as f64).sum::<f64>() / self.cell_steps
    }
}

/// Arithmetic per cell-step of each pass, from a run in `flops::Counted` (the f32 run, bit
/// for bit, with every operation tallied) of `COUNTED_STEPS` steps after one warm-up step,
/// on a one-thread pool so that the passes run on the thread whose tally is read. A sample
/// from the start of the run: passes whose work depends on the state (plasticity's return,
/// damage, mixed cells, slivers) may do more later.
pub fn count_ops(scene: &Scene) -> Result<Counts, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut b = CpuBackend::<Counted>::new(scene);
        b.advance_to(scene.deck.time.t_end_s, 1);
        b.pass_ops.clear();
        let c0 = b.control().step;
        let c = b.advance_to(scene.deck.time.t_end_s, COUNTED_STEPS);
        let steps = c.step.saturating_sub(c0).max(1) as f64;
        Ok(Counts {
            cell_steps: scene.layout.cells() as f64 * steps,
            by_pass: b.pass_ops.clone(),
        })
    })
}

/// f32 words per cell-step of each pass name, from the pass table (one step; passes that
/// run twice a step, the sweeps and halos, summed).
pub fn words_by_pass(scene: &Scene) -> BTreeMap<&'static str, usize> {
    let s = Schedule::build(scene);
    let mut w = BTreeMap::new();
    for p in &s.steps[0] {
        let row = crate::passes::row(*p, &scene.layout);
        *w.entry(p.name()).or_default() += row.words_per_cell(&scene.layout);
    }
    w
}

/// f32 arithmetic ceiling of this build on the rayon pool [flop/s]: independent multiply-add
/// chains in registers (64 lanes per thread, which the compiler packs into the build's
/// vector width), best of three. No pass can do its flops faster.
pub fn cpu_flop_rate() -> f64 {
    use rayon::prelude::*;
    const LANES: usize = 64;
    // 5·10⁸ flops per thread: ~50 ms at the rates measured here, long against the pool's
    // start-up, short against the bench.
    const ITERS: usize = 4_000_000;
    let threads = rayon::current_num_threads();
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let s: f32 = (0..threads)
            .into_par_iter()
            .map(|k| {
                let mut a = [k as f32; LANES];
                let m = std::hint::black_box(0.999_999f32);
                let c = std::hint::black_box(1e-7f32);
                for _ in 0..ITERS {
                    for x in a.iter_mut() {
                        *x = *x * m + c;
                    }
                }
                a.iter().sum::<f32>()
            })
            .sum();
        std::hint::black_box(s);
        best = best.min(t.elapsed().as_secs_f64());
    }
    (2 * LANES * ITERS * threads) as f64 / best
}

/// The roofline table of one backend on one case: per pass (largest time first) its share
/// of the time, the bytes (pass table) and flops (counted) per cell-step and their ratio,
/// divisions and square roots per cell-step, the achieved bandwidth and flop rate, the
/// ceiling that binds it (the measured copy bandwidth, or the flop rate where known,
/// whichever needs the longer time) and the share of the measured time that ceiling's time
/// is (100 %: at the roof).
fn print_roofline(
    seconds: &[(&'static str, f64)],
    cell_steps: f64,
    words: &BTreeMap<&'static str, usize>,
    counts: &Counts,
    copy_bytes_per_s: f64,
    flops_per_s: Option<f64>,
) {
    let mut rows = seconds.to_vec();
    rows.sort_by(|a, b| b.1.total_cmp(&a.1));
    let total: f64 = rows.iter().map(|r| r.1).sum();
    println!(
        "        {:16} {:>6} {:>6} {:>8} {:>6} {:>6} {:>7} {:>8} {:>9} {:>6}",
        "pass", "time", "B/cs", "flop/cs", "flop/B", "div+√", "GB/s", "Gflop/s", "bound", "of it"
    );
    for (name, sec) in rows {
        let bytes = (std::mem::size_of::<f32>() * *words.get(name).unwrap_or(&0)) as f64;
        let flops = counts.flops(name);
        let t_cell = sec / cell_steps;
        let t_bw = bytes / copy_bytes_per_s;
        let t_fl = flops_per_s.map_or(0.0, |r| flops / r);
        // Halo passes touch only the ghost frame: no per-cell figures.
        let (bound, t_roof) = if bytes == 0.0 {
            ("-", 0.0)
        } else if t_fl > t_bw {
            ("flops", t_fl)
        } else {
            ("bandwidth", t_bw)
        };
        println!(
            "        {:16} {:>5.1}% {:>6.0} {:>8.1} {:>6.2} {:>6.2} {:>7.2} {:>8.2} {:>9} {:>5.1}%",
            name,
            100.0 * sec / total,
            bytes,
            flops,
            if bytes > 0.0 { flops / bytes } else { 0.0 },
            counts.slow_ops(name),
            bytes / t_cell / 1e9,
            flops / t_cell / 1e9,
            bound,
            100.0 * t_roof / t_cell
        );
    }
}

fn bench_case(
    text: &str,
    what: &str,
    o: &CaseOptions,
    which: &[BackendChoice],
) -> Result<(), String> {
    let (size, steps) = (o.size, o.steps);
    let text = text.to_string();
    let (d, src) = deck::parse("bench", text, None).map_err(|e| e.to_string())?;
    let scene = Scene::build(d, &src).map_err(|e| e.to_string())?;
    let cells = scene.layout.cells() as f64;
    let bpc = bytes_per_cell_step(&scene);
    // The counted run costs a few single-thread steps of the grid: with --roofline only.
    let counts = if o.roofline {
        Some(count_ops(&scene)?)
    } else {
        None
    };
    let fpc = counts.as_ref().map(|c| c.total_flops());
    let flops_note = fpc.map_or(String::new(), |f| {
        format!(", {f:.0} flops/cell-step (counted)")
    });
    println!("bench: {what}, {size}x{size} cells, {steps} steps; {bpc:.0} bytes/cell-step (minimum traffic of the schedule){flops_note}");
    let mem = crate::cpu::Fields::<f32>::new(&scene.layout).bytes() as f64 / cells;
    // Every per-material array is sized by the scene's material count, whatever a cell
    // holds: one more material costs this much in every cell.
    let mut fluid = scene.layout.clone();
    fluid.nmat += 1;
    let extra = crate::cpu::Fields::<f32>::new(&fluid).bytes() as f64 / cells - mem;
    let mut solid = fluid.clone();
    solid.solid_mask |= 1 << scene.layout.nmat;
    solid.strength = true;
    let extra_solid = crate::cpu::Fields::<f32>::new(&solid).bytes() as f64 / cells - mem;
    println!("  memory: {mem:.0} B/cell (all field arrays, ghosts included; the GPU holds the same arrays); each further fluid +{extra:.0} B/cell, solid +{extra_solid:.0} B/cell");
    let words = words_by_pass(&scene);
    let all = which.is_empty();
    if all || which.contains(&BackendChoice::Cpu) || which.contains(&BackendChoice::Auto) {
        let mut b = CpuBackend::<f32>::new(&scene);
        // The first step touches the scratch arrays' pages: outside the time by pass.
        b.advance_to(scene.deck.time.t_end_s, 1);
        b.pass_seconds.clear();
        let (wall, n) = measure(&mut b, &scene, steps);
        let rate = cells * n as f64 / wall;
        let copy = cpu_copy_bandwidth();
        let peak = counts.as_ref().map(|_| cpu_flop_rate());
        let flops = match (fpc, peak) {
            (Some(f), Some(p)) => format!(
                "; {:.2} Gflop/s of {:.1} ({:.0} %)",
                rate * f / 1e9,
                p / 1e9,
                100.0 * rate * f / p
            ),
            _ => String::new(),
        };
        println!(
            "  cpu   {:48} {:>8.3} s  {:>10.3e} cell-steps/s  {:>7.2} GB/s effective, copy {:.2} GB/s ({:.0} %){flops}",
            b.adapter(),
            wall,
            rate,
            rate * bpc / 1e9,
            copy / 1e9,
            100.0 * rate * bpc / copy,
        );
        println!("        time by pass: {}", pass_shares(&b.pass_seconds()));
        if let Some(counts) = &counts {
            // The pass times include measure's warm-up step.
            let cs = cells * (n + 1) as f64;
            print_roofline(&b.pass_seconds(), cs, &words, counts, copy, peak);
        }
    }
    if all || which.contains(&BackendChoice::Gpu) {
        for name in crate::gpu::adapters() {
            match crate::gpu::GpuBackend::new(&scene, Some(&name)) {
                Ok(mut b) => {
                    let copy = b.copy_bandwidth().unwrap_or(0.0);
                    let (wall, n) = measure(&mut b, &scene, steps);
                    if let Some(e) = b.failure() {
                        println!("  gpu   {:48} failed: {e}", b.adapter());
                        continue;
                    }
                    let rate = cells * n as f64 / wall;
                    let flops = fpc.map_or(String::new(), |f| {
                        format!("; {:.2} Gflop/s", rate * f / 1e9)
                    });
                    println!(
                        "  gpu   {:48} {:>8.3} s  {:>10.3e} cell-steps/s  {:>7.2} GB/s effective, copy {:.2} GB/s ({:.0} %){flops}",
                        b.adapter(),
                        wall,
                        rate,
                        rate * bpc / 1e9,
                        copy / 1e9,
                        if copy > 0.0 { 100.0 * rate * bpc / copy } else { 0.0 },
                    );
                    // Timestamps around every dispatch cost a pass boundary each: a separate
                    // short run, so that the rate above is the untimed schedule's.
                    match crate::gpu::GpuBackend::new(&scene, Some(&name))
                        .and_then(|mut t| t.time_passes().map(|_| t))
                    {
                        Ok(mut t) => {
                            let (_, tn) = measure(&mut t, &scene, steps.min(TIMED_STEPS));
                            println!("        time by pass: {}", pass_shares(&t.pass_seconds()));
                            if let (Some(counts), true) = (&counts, copy > 0.0) {
                                // The timestamps cover measure's warm-up step too.
                                let cs = cells * (tn + 1) as f64;
                                print_roofline(&t.pass_seconds(), cs, &words, counts, copy, None);
                            }
                        }
                        Err(e) => println!("        time by pass: not measured ({e})"),
                    }
                }
                Err(e) => println!("  gpu   {name}: {e}"),
            }
        }
    }
    Ok(())
}
