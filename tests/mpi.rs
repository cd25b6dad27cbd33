//! Runs over MPI (`--features mpi`; src/mpi_transport.rs, src/decomp.rs): `mpirun -n N
//! ballista run DECK` ends with the state, the history and the summary of the undivided
//! run, bit for bit, for N = 1 to 4, cuts along x and y, planar, axisymmetric and 1D, one
//! to four materials with void, strength and damage, f32 and f64; its checkpoint
//! continues on another rank count; a rank count that does not fit is refused with a
//! message, on every rank, without a hang.
//!
//! Run with `cargo test --release --features mpi --test mpi` (Open MPI's mpirun on the
//! path; as root it is given --allow-run-as-root). Each rank steps on one thread.
#![cfg(feature = "mpi")]

mod common;
use common::{deck, PROCESS_KEYS};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_ballista");

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballista_mpi_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `ballista run` with `args`, under `mpirun -n ranks` (None: a plain process), within two
/// minutes.
fn ballista(ranks: Option<usize>, args: &[String]) -> Output {
    let mut c = Command::new("timeout");
    c.arg("120");
    if let Some(n) = ranks {
        c.args(["mpirun", "--oversubscribe", "-n", &n.to_string()]);
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } == 0 {
            c.arg("--allow-run-as-root");
        }
    }
    c.arg(BIN).arg("run").args(args);
    c.env("RAYON_NUM_THREADS", "1");
    // Containers often refuse the cross-process memory attach of the shared-memory
    // transport; plain copies work everywhere.
    c.env("OMPI_MCA_btl_vader_single_copy_mechanism", "none");
    c.output().expect("timeout and mpirun on the path")
}

fn run_ok(ranks: Option<usize>, args: &[String]) {
    let o = ballista(ranks, args);
    assert!(
        o.status.success(),
        "{ranks:?} ranks, {args:?}: {}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The args of a run of `deck` with `sets`, its outputs in `dir`, a checkpoint at its end.
fn args(deck_name: &str, sets: &[&str], dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut v = vec![
        deck(deck_name).display().to_string(),
        "--out".into(),
        dir.display().to_string(),
        "--quiet".into(),
        "--force".into(),
    ];
    for s in sets
        .iter()
        .chain(&["output.png_times=[]", "output.checkpoint_at_end=true"])
    {
        v.extend(["--set".into(), s.to_string()]);
    }
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

/// A run's last checkpoint's arrays (not the driver's state, which holds timings).
fn state(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let ckpt = ballista::checkpoint::list(dir)
        .pop()
        .unwrap_or_else(|| panic!("{}: no checkpoint", dir.display()));
    let (meta, _) = ballista::checkpoint::read_meta(&ckpt, false).unwrap();
    ballista::checkpoint::read_arrays(&ckpt, &meta)
        .unwrap()
        .into_iter()
        .filter(|(k, _)| k != ballista::checkpoint::DRIVER)
        .collect()
}

fn summary(dir: &Path) -> serde_json::Map<String, serde_json::Value> {
    let s = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    v.as_object().unwrap().clone()
}

/// The arrays a continued run reads of a checkpoint of `deck_name` with `sets`: the
/// step's inputs (`decomp::step_inputs`), the boundary books and the control block. (The
/// scratch arrays a step writes before it reads them are left out: on a quiet tile they
/// keep what its last live step left, and a block's tiles near a cut are live more often
/// than the undivided grid's; `tests/decomp.rs` compares them too, where they agree.)
fn continued_from(deck_name: &str, sets: &[&str]) -> Vec<String> {
    let sets: Vec<String> = sets
        .iter()
        .chain(&["output.png_times=[]"])
        .map(|s| s.to_string())
        .collect();
    let s = ballista::run::load_scene(&deck(deck_name), &sets).unwrap();
    let b = ballista::solver::CpuBackend::<f32>::new(&s);
    let mut v: Vec<String> = ballista::decomp::step_inputs(&b.schedule, &b.layout)
        .into_iter()
        .map(String::from)
        .collect();
    for k in ["bflux", "bnode", "ctrl", "material_params"] {
        if !v.iter().any(|x| x == k) {
            v.push(k.into());
        }
    }
    v
}

/// The outputs in `got` are those in `want`: the state a continuation reads (`keep`) and
/// the history bit for bit, the summary's solution keys equal.
fn same(want: &Path, got: &Path, what: &str, keep: &[String]) {
    let (a, b) = (state(want), state(got));
    assert_eq!(a.len(), b.len(), "{what}: arrays");
    let mut compared = 0;
    for ((k, x), (kb, y)) in a.iter().zip(&b) {
        assert_eq!(k, kb, "{what}: arrays");
        if keep.contains(k) {
            assert!(x == y, "{what}: {k} differs");
            compared += 1;
        }
    }
    // (Some inputs are not in a checkpoint: the geometry and materials the deck gives.)
    assert!(compared >= 10, "{what}: {compared} arrays compared");
    let h = |d: &Path| std::fs::read_to_string(d.join("history.csv")).unwrap();
    assert!(h(want) == h(got), "{what}: history.csv differs");
    let (sa, sb) = (summary(want), summary(got));
    for (k, v) in &sa {
        if !PROCESS_KEYS.contains(&k.as_str()) {
            assert_eq!(Some(v), sb.get(k), "{what}: summary.{k}");
        }
    }
    assert!(
        sb["decomposition"].is_object() || !what.contains("ranks"),
        "{what}: no decomposition in the summary"
    );
}

/// The undivided run of `deck`, then each rank count of `ranks` along `axis` ("x", "y",
/// or "xy": the ranks as a square grid of blocks), compared.
fn check(deck_name: &str, sets: &[&str], backend: &str, axis: &str, ranks: &[usize]) {
    let name = deck_name.replace(['/', '.'], "_");
    let whole = out(&format!("{name}_{backend}_whole"));
    let keep = continued_from(deck_name, sets);
    run_ok(
        None,
        &args(deck_name, sets, &whole, &["--backend", backend]),
    );
    for &n in ranks {
        let d = out(&format!("{name}_{backend}_{axis}{n}"));
        let split = match axis {
            "x" => format!("{n}x1"),
            "y" => format!("1x{n}"),
            _ => {
                let a = (n as f64).sqrt() as usize;
                format!("{a}x{}", n / a)
            }
        };
        let extra = ["--backend", backend, "--decomp", &split];
        run_ok(Some(n), &args(deck_name, sets, &d, &extra));
        let what = format!("{deck_name} {backend}, {n} ranks along {axis}");
        same(&whole, &d, &what, &keep);
        println!("{what}: state, history and summary the undivided run's");
        let _ = std::fs::remove_dir_all(d);
    }
    let _ = std::fs::remove_dir_all(whole);
}

const SS109: &str = "ballistic/ss109_on_5.0mm.toml";

#[test]
fn results_do_not_depend_on_the_rank_count() {
    // SS109 on 5.0 mm: axisymmetric, four materials with strength and damage, void, the
    // ballistic tracker; the bullet crosses the cuts along y.
    let ss = ["grid.cells=[48, 192]", "time.max_steps=300"];
    check(SS109, &ss, "cpu", "y", &[1, 2, 3, 4]);
    check(SS109, &ss, "cpu64", "x", &[2, 3]);
    // 2 × 2 blocks: halo corners from the diagonal ranks.
    check(SS109, &ss, "cpu", "xy", &[4]);
    // Planar, one material in void, a velocity side, partial last tiles.
    let vb = ["grid.cells=[81, 41]", "time.max_steps=200"];
    check("void_block.toml", &vb, "cpu", "x", &[4]);
    check("void_block.toml", &vb, "cpu", "y", &[2]);
    check("void_block.toml", &vb, "cpu64", "xy", &[4]);
    // The Taylor bar in air (two materials, strength, no void), cut across its radius.
    check(
        "taylor_4340_air.toml",
        &["time.max_steps=200"],
        "cpu",
        "x",
        &[2],
    );
    // 1D Sod in f64.
    check("sod.toml", &[], "cpu64", "x", &[3]);
}

#[test]
fn a_checkpoint_continues_on_another_rank_count() {
    // To 6 µs: undivided; on 2 ranks with a checkpoint at 3 µs; on 3 ranks from it.
    let ss = ["grid.cells=[48, 192]", "time.t_end=6.0e-6"];
    let (whole, first, cont) = (out("whole"), out("first"), out("cont"));
    let keep = continued_from(SS109, &ss);
    run_ok(None, &args(SS109, &ss, &whole, &[]));
    let every = ["--set", "output.checkpoint_every=3.0e-6"];
    run_ok(Some(2), &args(SS109, &ss, &first, &every));
    same(&whole, &first, "2 ranks, with checkpoints", &keep);
    let ckpt = ballista::checkpoint::list(&first)
        .into_iter()
        .next()
        .expect("a checkpoint");
    let a = [
        "--restart".to_string(),
        ckpt.display().to_string(),
        "--out".into(),
        cont.display().to_string(),
        "--quiet".into(),
    ];
    run_ok(Some(3), &a);
    same(
        &whole,
        &cont,
        "2 ranks, then 3 ranks from the checkpoint at 3 µs",
        &keep,
    );
    assert_eq!(summary(&cont)["restarts"], 1);
    for d in [whole, first, cont] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_rank_count_that_does_not_fit_is_refused() {
    let d = out("refused");
    let ss = ["grid.cells=[48, 192]"];
    for (ranks, deck_name, sets, extra, says) in [
        (
            2,
            SS109,
            &ss[..],
            vec!["--decomp", "3"],
            "one block per rank",
        ),
        // 48 cells along x are 3 tiles: 4 ranks cannot share them.
        (
            4,
            SS109,
            &ss[..],
            vec!["--decomp", "4x1"],
            "3 tiles of 16 cells along x",
        ),
        // 1D: no blocks along y.
        (
            2,
            "sod.toml",
            &[][..],
            vec!["--decomp", "1x2"],
            "need a 2D grid",
        ),
    ] {
        let o = ballista(Some(ranks), &args(deck_name, sets, &d, &extra));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{ranks} ranks {extra:?}: ran");
        assert_ne!(o.status.code(), Some(124), "{ranks} ranks {extra:?}: hung");
        assert!(err.contains(says), "{ranks} ranks {extra:?}: {err}");
        println!(
            "{ranks} ranks {extra:?}: refused: {}",
            err.lines().next().unwrap_or("")
        );
    }
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn vtk_pieces_over_ranks_are_those_of_one_process() {
    // 2 × 2 blocks on 4 ranks and in one process: each rank writes its piece, rank 0 the
    // `.pvti`; the files are the same byte for byte.
    let sets = [
        "grid.cells=[48, 96]",
        "time.t_end=3.0e-6",
        "output.vtk=true",
    ];
    // (After `args`' own `output.png_times=[]`.)
    let extra = ["--decomp", "2x2", "--set", "output.png_times=[3.0e-6]"];
    let (one, four) = (out("vti_one"), out("vti_four"));
    run_ok(None, &args(SS109, &sets, &one, &extra));
    run_ok(Some(4), &args(SS109, &sets, &four, &extra));
    let mut names: Vec<String> = (0..4)
        .map(|k| format!("fields_t3.0000e-6_p{k}.vti"))
        .collect();
    names.push("fields_t3.0000e-6.pvti".into());
    for n in &names {
        let (a, b) = (std::fs::read(one.join(n)), std::fs::read(four.join(n)));
        assert!(a.is_ok() && a.ok() == b.ok(), "{n}: missing or different");
    }
    for d in [one, four] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn gpu_ranks_give_the_gpu_blocks_of_one_process() {
    // Each rank steps its block on a GPU (here the software adapter): the same state,
    // history and summary as the two GPU blocks stepping in one process (which end with
    // the undivided GPU run's fields bit for bit: tests/decomp.rs).
    let ss = ["grid.cells=[30, 120]", "time.max_steps=30"];
    let keep = continued_from(SS109, &ss);
    let extra = ["--backend", "gpu", "--decomp", "1x2"];
    let (one, two) = (out("gpu_one"), out("gpu_two"));
    run_ok(None, &args(SS109, &ss, &one, &extra));
    run_ok(Some(2), &args(SS109, &ss, &two, &extra));
    same(&one, &two, "SS109 on GPU blocks, 2 ranks along y", &keep);
    for d in [one, two] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn recuts_over_ranks_change_no_bit() {
    // SS109 on 3 ranks along y, recut at every look (threshold 0) every 50 steps: the
    // whole grid's state gathered, shared and continued on the new cuts by every rank.
    let ss = ["grid.cells=[48, 192]", "time.max_steps=300"];
    let keep = continued_from(SS109, &ss);
    let (whole, cut) = (out("recut_whole"), out("recut"));
    run_ok(None, &args(SS109, &ss, &whole, &["--backend", "cpu"]));
    let extra = [
        "--backend",
        "cpu",
        "--decomp",
        "1x3",
        "--rebalance-every",
        "50",
        "--rebalance-threshold",
        "0",
    ];
    run_ok(Some(3), &args(SS109, &ss, &cut, &extra));
    same(&whole, &cut, "SS109, 3 ranks recut every 50 steps", &keep);
    assert_eq!(summary(&cut)["decomposition"]["recuts"], 6);
    for d in [whole, cut] {
        let _ = std::fs::remove_dir_all(d);
    }
}
