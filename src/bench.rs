//! `ballista bench`: throughput of the hydro-only 2D ideal-gas problem of the standard
//! Lagrange-remap mini-app benchmark (a 10 × 10 box, a dense energetic corner region in a
//! light ambient gas, 960² cells, 87 steps) on each backend.

use crate::deck;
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
    let s = Schedule::build(scene);
    s.steps[0]
        .iter()
        .map(|p| crate::passes::row(*p, &scene.layout).words_per_cell(&scene.layout))
        .sum()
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

fn measure(b: &mut dyn Backend, scene: &Scene, steps: u64) -> (f64, u64) {
    // One step to warm up (pipelines, caches), then the timed steps.
    b.advance_to(scene.deck.time.t_end_s, 1);
    let start = std::time::Instant::now();
    let c = b.advance_to(scene.deck.time.t_end_s, steps);
    (start.elapsed().as_secs_f64(), c.step.saturating_sub(1))
}

pub fn bench(size: usize, steps: u64, which: &[BackendChoice]) -> Result<(), String> {
    time_to_solution(size, which)?;
    bench_case(
        &bench_deck(size, steps + 1),
        "hydro-only 2D ideal gas",
        size,
        steps,
        which,
    )?;
    bench_case(
        &bench_strength_deck(size, steps + 1),
        "strength + damage 2D (AISI 4340, JC)",
        size,
        steps,
        which,
    )?;
    bench_case(
        &bench_multimaterial_deck(size, steps + 1),
        "3 materials, strength + damage 2D (Cu into 4340, in air)",
        size,
        steps,
        which,
    )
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

fn bench_case(
    text: &str,
    what: &str,
    size: usize,
    steps: u64,
    which: &[BackendChoice],
) -> Result<(), String> {
    let text = text.to_string();
    let (d, src) = deck::parse("bench", text, None).map_err(|e| e.to_string())?;
    let scene = Scene::build(d, &src).map_err(|e| e.to_string())?;
    let cells = scene.layout.cells() as f64;
    let bpc = bytes_per_cell_step(&scene);
    println!("bench: {what}, {size}x{size} cells, {steps} steps; {bpc:.0} bytes/cell-step (minimum traffic of the schedule)");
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
    let all = which.is_empty();
    if all || which.contains(&BackendChoice::Cpu) || which.contains(&BackendChoice::Auto) {
        let mut b = CpuBackend::<f32>::new(&scene);
        let (wall, n) = measure(&mut b, &scene, steps);
        let rate = cells * n as f64 / wall;
        let copy = cpu_copy_bandwidth();
        println!(
            "  cpu   {:48} {:>8.3} s  {:>10.3e} cell-steps/s  {:>7.2} GB/s effective, copy {:.2} GB/s ({:.0} %)",
            b.adapter(),
            wall,
            rate,
            rate * bpc / 1e9,
            copy / 1e9,
            100.0 * rate * bpc / copy
        );
        println!("        time by pass: {}", pass_shares(&b.pass_seconds()));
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
                    println!(
                        "  gpu   {:48} {:>8.3} s  {:>10.3e} cell-steps/s  {:>7.2} GB/s effective, copy {:.2} GB/s ({:.0} %)",
                        b.adapter(),
                        wall,
                        rate,
                        rate * bpc / 1e9,
                        copy / 1e9,
                        if copy > 0.0 { 100.0 * rate * bpc / copy } else { 0.0 }
                    );
                    // Timestamps around every dispatch cost a pass boundary each: a separate
                    // short run, so that the rate above is the untimed schedule's.
                    match crate::gpu::GpuBackend::new(&scene, Some(&name))
                        .and_then(|mut t| t.time_passes().map(|_| t))
                    {
                        Ok(mut t) => {
                            measure(&mut t, &scene, steps.min(TIMED_STEPS));
                            println!("        time by pass: {}", pass_shares(&t.pass_seconds()));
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
