//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use ballista::run::{self, BackendChoice, RunOptions, RunReport};
use ballista::scene::Scene;

/// Summary keys that describe the process, not the solution.
pub const PROCESS_KEYS: &[&str] = &[
    "wall_s",
    "output_s",
    "cell_steps_per_s",
    "files",
    "checkpoints",
    "restarts",
    "restarted_from",
    "adapter",
    "memory",
    // Quiet-tile skipping and pass timers: how this process got there (a restart starts
    // with every tile and material live), not where it got.
    "live_tile_share",
    "live_material_share",
    "pass_seconds",
    // A decomposed run's blocks and their timings.
    "decomposition",
];

/// A deck by file name: `decks/verify/<name>`, or a path under `decks/` ("ballistic/…").
pub fn deck(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("decks");
    if name.contains('/') {
        root.join(name)
    } else {
        root.join("verify").join(name)
    }
}

pub fn scene(name: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    run::load_scene(&deck(name), &sets).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Run a scene to t_end on a backend without writing files.
pub fn run_scene(s: &Scene, backend: BackendChoice) -> RunReport {
    let mut b = run::make_backend(s, backend).unwrap();
    let opts = RunOptions {
        out_dir: None,
        progress: false,
        png: false,
        ..Default::default()
    };
    run::run(s, b.as_mut(), &opts).unwrap_or_else(|e| panic!("{}: {e}", s.deck.file))
}

/// Run a verification deck on the CPU path (f32) without writing files.
pub fn run_cpu(name: &str, sets: &[&str]) -> (Scene, RunReport) {
    let s = scene(name, sets);
    let r = run_scene(&s, BackendChoice::Cpu);
    (s, r)
}

pub fn result(r: &RunReport, diag: &str, key: &str) -> f64 {
    r.summary["results"][diag][key]
        .as_f64()
        .unwrap_or_else(|| panic!("results.{diag}.{key} missing in {}", r.summary))
}

/// Every field of a run's state is finite.
pub fn all_finite(f: &ballista::solver::HostFields) -> bool {
    f.rho
        .iter()
        .chain(&f.e)
        .chain(&f.vf)
        .chain(&f.ux)
        .chain(&f.uy)
        .chain(&f.sv)
        .all(|x| x.is_finite())
}

/// Assert two sets of state arrays (`Backend::state_arrays`) bitwise equal, naming the
/// first array and byte that differ.
pub fn assert_bitwise(
    what: &str,
    a: &ballista::checkpoint::Arrays,
    b: &ballista::checkpoint::Arrays,
) {
    assert_eq!(a.len(), b.len(), "{what}: array count");
    for ((ka, va), (kb, vb)) in a.iter().zip(b) {
        assert_eq!(ka, kb, "{what}: array names");
        let diff = va.iter().zip(vb).position(|(x, y)| x != y);
        assert!(
            diff.is_none(),
            "{what}: array {ka} differs at byte {diff:?}"
        );
    }
}
