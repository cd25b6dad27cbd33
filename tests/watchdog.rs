//! The time-step watchdog in a run: the bronze piston starting at 2000 m/s after 2 µs drops
//! dt from 1.48e-8 to 1.37e-8 s (0.93 of its running median) when the shock forms in the
//! cells ahead of it (cell (4, 0) controls: its q; the piston's own speed bounds only the
//! advective limit, 2.5e-8 s). With the watch fraction set above that ratio the run reports
//! the controlling cell once and goes on; with the stop fraction above it too, it stops with
//! a field dump naming the cell.
//! (The defaults, 0.1 and 1e-3, leave this physical drop alone.)

mod common;
use common::*;

use ballista::run::{self, BackendChoice, RunOptions};

const LATE_PISTON: &str = "boundary.x_low={ velocity = 2000.0, t_start = 2e-6 }";

#[test]
fn a_drop_is_reported_once_with_its_cell() {
    let (_, r) = run_cpu(
        "piston_bronze.toml",
        &[
            LATE_PISTON,
            "time.dt_watch_fraction=0.97",
            "time.dt_stop_fraction=0.5",
        ],
    );
    let w = r.summary["dt_warnings"].as_array().unwrap();
    println!("{w:?}");
    assert_eq!(w.len(), 1);
    let line = w[0].as_str().unwrap();
    assert!(line.contains("time step dropped") && line.contains("in cell (4, 0)"));
    assert!(line.contains("c = 3.386") && line.contains("q = "));
    assert_eq!(r.summary["stop_reason"], "t_end");
    // The defaults: no report.
    let (_, r) = run_cpu("piston_bronze.toml", &[LATE_PISTON]);
    assert!(r.summary["dt_warnings"].as_array().unwrap().is_empty());
}

#[test]
fn a_collapse_stops_the_run_with_a_dump() {
    let s = scene(
        "piston_bronze.toml",
        &[
            LATE_PISTON,
            "time.dt_watch_fraction=0.97",
            "time.dt_stop_fraction=0.96",
        ],
    );
    let dir = std::env::temp_dir().join(format!("ballista_watchdog_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut b = run::make_backend(&s, BackendChoice::Cpu).unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        progress: false,
        png: false,
        ..Default::default()
    };
    let e = match run::run(&s, b.as_mut(), &opts) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("the run went on past the stop fraction"),
    };
    println!("{e}");
    assert!(e.contains("time step collapsed") && e.contains("in cell (4, 0)"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let dump = summary["dump"].as_str().unwrap();
    assert!(dir.join(dump).exists(), "no field dump {dump}");
    let _ = std::fs::remove_dir_all(&dir);
}
