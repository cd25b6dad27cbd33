//! Input that runs but is probably not what was meant gets a warning in the run header
//! and in summary.json, or an error that says what to change.

mod common;
use common::*;

#[test]
fn region_partly_outside_the_grid_is_reported() {
    // The plate box of the bullet deck widened past the outer radius (9 mm) by 1 mm.
    let s = scene(
        "ballistic/ss109_like_plate_axi.toml",
        &["region.1.upper=[0.010, 0.010]", "grid.cells=[30, 117]"],
    );
    println!("{:?}", s.warnings);
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("region.1 extends 1.0000e-3 m beyond the grid's x_high side"));
    // The deck as it is: no warning.
    let s = scene("ballistic/ss109_like_plate_axi.toml", &[]);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn a_large_cfl_with_strength_is_reported() {
    // SS109 on 5.0 mm at 0.2 mm stops at time.cfl = 0.3, 0.5 and 0.7 and perforates at 0.9
    // (docs/ballistic_scenes.md, "Time step"): above 0.7 a deck with strength is warned.
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["time.cfl=0.9"]);
    println!("{:?}", s.warnings);
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("time.cfl = 0.9 with strength"));
    for ok in ["time.cfl=0.7", "time.cfl=0.5"] {
        let s = scene("ballistic/ss109_on_5.0mm.toml", &[ok]);
        assert!(s.warnings.is_empty(), "{ok}: {:?}", s.warnings);
    }
    // A fluid deck at 0.9: no warning (the bound is a strength finding).
    let s = scene("sod.toml", &["time.cfl=0.9"]);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn hugoniot_without_a_drive_says_why() {
    let sets = ["boundary.x_low=\"wall\""];
    let s = scene("piston_bronze.toml", &sets);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("nothing drives the shock")),
        "{:?}",
        s.warnings
    );
    let r = run_scene(&s, ballista::run::BackendChoice::Cpu);
    let h = &r.summary["results"]["hugoniot"];
    println!("{h}");
    assert!(h["status"].as_str().unwrap().starts_with("no shock front"));
    assert!(h["err_position"].is_null() && h["err_p"].is_null());
    assert_eq!(r.summary["warnings"].as_array().unwrap().len(), 1);
}

#[test]
fn max_steps_short_of_t_end_is_estimated() {
    // Sod at 400 cells needs 372 steps to t = 0.2 by the estimate at step 30 (it takes
    // 362); 100 cannot.
    let (_, r) = run_cpu("sod.toml", &["time.max_steps=100"]);
    let w = r.summary["warnings"].as_array().unwrap();
    println!("{w:?}");
    assert_eq!(r.summary["stop_reason"], "max_steps");
    assert!(w.iter().any(|x| x
        .as_str()
        .unwrap()
        .contains("more than time.max_steps = 100")));
    let (_, r) = run_cpu("sod.toml", &[]);
    assert!(r.summary["warnings"].as_array().unwrap().is_empty());
}

#[test]
fn first_step_below_dt_min_names_the_keys_to_change() {
    let s = scene("sod.toml", &["time.dt_min=1e-2"]);
    let mut b = ballista::run::make_backend(&s, ballista::run::BackendChoice::Cpu).unwrap();
    let opts = ballista::run::RunOptions {
        out_dir: None,
        progress: false,
        png: false,
        ..Default::default()
    };
    let e = match ballista::run::run(&s, b.as_mut(), &opts) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("ran with dt_min above the first step"),
    };
    println!("{e}");
    assert!(e.contains("the first time step") && e.contains("lower dt_min"));
}
