//! Checkpoint / restart and interrupts (src/checkpoint.rs, run.rs::restart): a run continued
//! from a checkpoint ends bit for bit where the uninterrupted run ends, on the CPU in f32
//! and f64 and on the GPU adapter; checkpoints do not change a run; a changed deck, another
//! backend, another build or a damaged file is refused with a message saying which; an
//! interrupted run leaves a summary, a dump and a checkpoint it continues from.

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use ballista::run::{self, BackendChoice, RunOptions, RunReport};

/// The SS109 stack at 0.4 mm cells for 10 µs: strength, damage, four materials and void,
/// and the ballistic tracker, in about a second.
const DECK: &str = "ballistic/ss109_on_5.0mm.toml";
const SETS: &[&str] = &[
    "grid.cells=[30, 120]",
    "time.t_end=1.0e-5",
    "output.png_times=[4.0e-6]",
    "output.history_interval=20",
];

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballista_restart_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sets(extra: &[&str]) -> Vec<String> {
    SETS.iter().chain(extra).map(|s| s.to_string()).collect()
}

/// A backend by choice, or the GPU adapter whose description is `adapter`.
#[derive(Clone, Copy)]
enum On<'a> {
    Choice(BackendChoice),
    Adapter(&'a str),
}

fn run_to(out: &Path, backend: BackendChoice, extra: &[&str]) -> RunReport {
    run_on(out, On::Choice(backend), extra)
}

fn run_on(out: &Path, on: On, extra: &[&str]) -> RunReport {
    let s = run::load_scene(&deck(DECK), &sets(extra)).unwrap();
    let mut b: Box<dyn ballista::solver::Backend> = match on {
        On::Choice(c) => run::make_backend(&s, c).unwrap(),
        On::Adapter(a) => Box::new(ballista::gpu::GpuBackend::new(&s, Some(a)).unwrap()),
    };
    let opts = RunOptions {
        out_dir: Some(out.to_path_buf()),
        png: false,
        ..Default::default()
    };
    run::run(&s, b.as_mut(), &opts).unwrap()
}

fn restart_to(ckpt: &Path, out: &Path, extra: &[&str]) -> RunReport {
    let extra: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let (s, mut b, r) = run::restart(ckpt, None, &extra, None, false).unwrap();
    let opts = RunOptions {
        out_dir: Some(out.to_path_buf()),
        png: false,
        ..Default::default()
    };
    run::run_resumed(&s, b.as_mut(), &opts, Some(r)).unwrap()
}

fn assert_same_run(a: &RunReport, b: &RunReport, what: &str) {
    assert_eq!(a.steps, b.steps, "{what}: steps");
    assert_eq!(a.t_s.to_bits(), b.t_s.to_bits(), "{what}: end time");
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
    for (name, x, y) in [
        ("vf", &a.fields.vf, &b.fields.vf),
        ("rho", &a.fields.rho, &b.fields.rho),
        ("e", &a.fields.e, &b.fields.e),
        ("ux", &a.fields.ux, &b.fields.ux),
        ("uy", &a.fields.uy, &b.fields.uy),
        ("sv", &a.fields.sv, &b.fields.sv),
    ] {
        assert!(bits(x) == bits(y), "{what}: field {name} differs");
    }
    let (sa, sb) = (
        a.summary.as_object().unwrap(),
        b.summary.as_object().unwrap(),
    );
    for (k, v) in sa {
        if !PROCESS_KEYS.contains(&k.as_str()) {
            assert_eq!(Some(v), sb.get(k), "{what}: summary.{k}");
        }
    }
}

fn history(d: &Path) -> String {
    std::fs::read_to_string(d.join("history.csv")).unwrap()
}

/// Checkpoints do not change the run, and a restart from the middle one ends where the
/// uninterrupted run ends, bit for bit, history included.
fn bitwise_restart(backend: On, name: &str) {
    let (plain, with, cont) = (
        dir(&format!("{name}_plain")),
        dir(&format!("{name}_ckpt")),
        dir(&format!("{name}_cont")),
    );
    let a = run_on(&plain, backend, &[]);
    let b = run_on(
        &with,
        backend,
        &["output.checkpoint_every=3.0e-6", "output.checkpoint_keep=3"],
    );
    assert_same_run(&a, &b, &format!("{name}: with checkpoints"));
    assert_eq!(history(&plain), history(&with));
    let list = ballista::checkpoint::list(&with);
    assert_eq!(list.len(), 3, "{name}: kept {list:?}");
    // The middle checkpoint lies between the output time (4 µs) and the end.
    let c = restart_to(&list[1], &cont, &[]);
    assert_same_run(
        &a,
        &c,
        &format!("{name}: restarted from {}", list[1].display()),
    );
    assert_eq!(history(&plain), history(&cont), "{name}: history");
    assert_eq!(c.summary["restarts"], 1);
    // The first lies before the output time: the restart writes that output again.
    let again = dir(&format!("{name}_first"));
    let d = restart_to(&list[0], &again, &[]);
    assert_same_run(
        &a,
        &d,
        &format!("{name}: restarted from {}", list[0].display()),
    );
    assert!(
        has_file_with(&again, "t4.0000e-6"),
        "{name}: output at 4 µs not written"
    );
    for d in [plain, with, cont, again] {
        let _ = std::fs::remove_dir_all(d);
    }
}

fn has_file_with(d: &Path, tag: &str) -> bool {
    std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .any(|e| e.file_name().to_string_lossy().contains(tag))
}

#[test]
fn restart_is_bitwise_cpu_f32() {
    bitwise_restart(On::Choice(BackendChoice::Cpu), "f32");
}

#[test]
fn restart_is_bitwise_cpu_f64() {
    bitwise_restart(On::Choice(BackendChoice::Cpu64), "f64");
}

/// On every adapter found (lavapipe and llvmpipe in CI), each continuing on its own.
#[test]
fn restart_is_bitwise_gpu() {
    let adapters = ballista::gpu::adapters();
    assert!(
        !adapters.is_empty(),
        "no GPU adapter (CI has lavapipe and llvmpipe)"
    );
    for (k, a) in adapters.iter().enumerate() {
        println!("adapter {a}");
        bitwise_restart(On::Adapter(a), &format!("gpu{k}"));
    }
}

/// A checkpoint at the end extends the run to a later t_end (`--set time.t_end`), and
/// what a restart may not change is refused, naming the key, the backend or the build.
#[test]
fn restart_extends_and_refuses() {
    let first = dir("extend_first");
    let a = run_to(
        &first,
        BackendChoice::Cpu,
        &["output.checkpoint_at_end=true"],
    );
    let list = ballista::checkpoint::list(&first);
    assert_eq!(list.len(), 1);
    let ck = &list[0];
    let cont = dir("extend_cont");
    let b = restart_to(ck, &cont, &["time.t_end=1.5e-5"]);
    assert!(
        b.t_s > 1.49e-5 && b.steps > a.steps,
        "extended to {} s",
        b.t_s
    );
    let hist = history(&cont);
    assert!(
        hist.starts_with(&history(&first)),
        "the history goes on from the first run's"
    );

    let err = |sets: &[&str], backend: Option<BackendChoice>, ck: &Path| -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match run::restart(ck, None, &sets, backend, false) {
            Ok(_) => panic!("restart with {sets:?} {backend:?} accepted"),
            Err(e) => e.to_string(),
        }
    };
    let e = err(&["hydro.q_linear=0.5"], None, ck);
    assert!(e.contains("hydro.q_linear"), "{e}");
    let e = err(&["grid.cells=[60, 240]"], None, ck);
    assert!(e.contains("grid.cells"), "{e}");
    let e = err(&[], Some(BackendChoice::Cpu64), ck);
    assert!(e.contains("cpu backend (f32)"), "{e}");
    // The deck file itself, changed outside the allowed tables.
    let edited = first.join("edited.toml");
    let text = std::fs::read_to_string(deck(DECK)).unwrap();
    std::fs::write(
        &edited,
        text.replace("velocity = 950.0", "velocity = 900.0"),
    )
    .unwrap();
    let s: Vec<String> = sets(&[]);
    let e = run::restart(ck, Some(&edited), &s, None, false)
        .err()
        .expect("edited deck accepted")
        .to_string();
    assert!(e.contains("projectile"), "{e}");
    // Another build.
    let other = first.join("other_build");
    copy_dir(ck, &other);
    let m = other.join("checkpoint.json");
    let j = std::fs::read_to_string(&m).unwrap();
    let v = ballista::checkpoint::code_version();
    std::fs::write(&m, j.replace(&v, "0.0.9+000000000000")).unwrap();
    let e = err(&[], None, &other);
    assert!(e.contains("0.0.9+000000000000") && e.contains(&v), "{e}");
    // … accepted on request, with the warning in the summary.
    let (s2, mut b2, r2) = run::restart(&other, None, &[], None, true).unwrap();
    let opts = RunOptions::default();
    let r = run::run_resumed(&s2, b2.as_mut(), &opts, Some(r2)).unwrap();
    assert!(r.summary["warnings"].to_string().contains("--any-build"));
    // A damaged state file.
    let cut = first.join("truncated");
    copy_dir(ck, &cut);
    let st = cut.join("state.bin");
    let bytes = std::fs::read(&st).unwrap();
    std::fs::write(&st, &bytes[..bytes.len() / 2]).unwrap();
    let e = err(&[], None, &cut);
    assert!(e.contains("truncated"), "{e}");
    // An unfinished one.
    let partial = first.join("checkpoint_00000001.partial");
    std::fs::create_dir_all(&partial).unwrap();
    let e = err(&[], None, &partial);
    assert!(e.contains("incomplete"), "{e}");
    for d in [first, cont] {
        let _ = std::fs::remove_dir_all(d);
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// An interrupt ends the run after its batch with stop_reason "interrupted", a field dump
/// and a checkpoint; continued from it, the run ends as the uninterrupted one.
#[test]
fn interrupt_leaves_a_checkpoint_to_continue_from() {
    let (plain, cut, cont) = (dir("int_plain"), dir("int_cut"), dir("int_cont"));
    let a = run_to(&plain, BackendChoice::Cpu, &[]);
    let s = run::load_scene(&deck(DECK), &sets(&[])).unwrap();
    let mut b = run::make_backend(&s, BackendChoice::Cpu).unwrap();
    // Raised before the first batch: the run stops after it.
    let opts = RunOptions {
        out_dir: Some(cut.clone()),
        png: false,
        interrupt: Some(Arc::new(AtomicBool::new(true))),
        ..Default::default()
    };
    let r = run::run(&s, b.as_mut(), &opts).unwrap();
    assert_eq!(r.summary["stop_reason"], "interrupted");
    assert_eq!(r.steps, 20, "one batch of history_interval steps");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop_reason"], "interrupted");
    assert!(has_file_with(&cut, ".vti"), "no field dump");
    let list = ballista::checkpoint::list(&cut);
    assert_eq!(list.len(), 1);
    let c = restart_to(&list[0], &cont, &[]);
    assert_same_run(&a, &c, "continued after the interrupt");
    for d in [plain, cut, cont] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// SIGINT to `ballista run`: exit status 130, summary.json with "interrupted", and the
/// command to continue on stderr.
#[cfg(unix)]
#[test]
fn sigint_ends_a_run_with_a_summary() {
    let out = dir("sigint");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_ballista"))
        .args([
            "run",
            deck(DECK).to_str().unwrap(),
            "--backend",
            "cpu",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .args([
            "--set",
            "grid.cells=[60, 240]",
            "--set",
            "output.png_times=[6.0e-5]",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the run is stepping (a few history rows written).
    let start = std::time::Instant::now();
    while std::fs::read_to_string(out.join("history.csv"))
        .map(|h| h.lines().count() < 4)
        .unwrap_or(true)
    {
        assert!(
            start.elapsed().as_secs() < 120,
            "the run never started stepping"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    // The shell's builtin kill: no procps needed.
    let kill = std::process::Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("ballista run --restart"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop_reason"], "interrupted");
    assert!(summary["t_end"].as_f64().unwrap() < 6.0e-5);
    assert_eq!(ballista::checkpoint::list(&out).len(), 1);
    let _ = std::fs::remove_dir_all(out);
}

/// A checkpoint that falls due as a batch lands on an output time is written after that
/// time's outputs; the restart does not write them again and still ends bit for bit.
#[test]
fn checkpoint_at_an_output_time() {
    let (plain, with, cont) = (dir("at_plain"), dir("at_ckpt"), dir("at_cont"));
    let a = run_to(&plain, BackendChoice::Cpu, &[]);
    run_to(
        &with,
        BackendChoice::Cpu,
        &[
            "output.checkpoint_every=3.99e-6",
            "output.checkpoint_keep=5",
        ],
    );
    let list = ballista::checkpoint::list(&with);
    let (meta, _) = ballista::checkpoint::read_meta(&list[0], false).unwrap();
    assert!(
        (meta.t_s - 4.0e-6).abs() < 1e-11,
        "first checkpoint at {} s",
        meta.t_s
    );
    let c = restart_to(&list[0], &cont, &[]);
    assert_same_run(&a, &c, "restarted at the output time");
    assert_eq!(history(&plain), history(&cont));
    assert!(
        !has_file_with(&cont, "t4.0000e-6"),
        "the 4 µs output written again"
    );
    for d in [plain, with, cont] {
        let _ = std::fs::remove_dir_all(d);
    }
}
