//! CPU (f32) versus GPU on every verification deck and every adapter found (lavapipe Vulkan
//! and llvmpipe GL in CI), after 200 steps.
//!
//! Tolerance: max |Δ| / max |field| ≤ 5e-4. The two paths do the same f32 arithmetic in the
//! same order, but GPU compilers may fuse multiply-adds, so the step sizes differ at round-off
//! (measured δt/t ≈ 1e-6). A shock front that has travelled n cells then sits δt/t · n cells
//! apart on the two paths, and a field with jump Δ across a front of ~2 cells differs there by
//! about Δ · (δt/t) · n / 2: with n ≈ 100 that is ~5e-5 of the jump, the worst value measured
//! (bronze, 8e-5). 5e-4 leaves a factor ~6 for adapters that fuse more, and is still ~100×
//! below any error a wrong kernel produces (a wrong sign, index or limiter branch gives O(1e-2)
//! or more on these decks).

mod common;
use common::*;

const TOLERANCE: f64 = 5e-4;

/// Deviatoric stress and plastic strain: the radial return is a switch. Where a material
/// point sits on the yield surface (free-surface and foot cells of a Taylor bar) a round-off
/// difference in σ_eq* decides between an elastic and a plastic step, and the two results
/// then differ by up to one step's stress increment 2G|D'|dt, which is a few MPa there
/// against a yield of ~300 MPa. Measured worst: 3.6e-3 of the largest stress (copper Taylor,
/// 200 steps); 1e-2 keeps the margin, while the conserved fields keep the 5e-4 bound.
const SWITCH_TOLERANCE: f64 = 1e-2;
const STEPS: u64 = 200;

fn cross_check(name: &str) {
    cross_check_with(name, &[]);
}

fn cross_check_with(name: &str, sets: &[&str]) {
    let s = scene(name, sets);
    let results = ballista::check::check_scene(&s, STEPS).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(!results.is_empty(), "no GPU adapter to check against");
    for r in results {
        for d in &r.diffs {
            println!(
                "{name} on {}: {:16} max rel diff {:.3e}",
                r.adapter, d.field, d.max_rel
            );
        }
        assert_eq!(
            r.steps_cpu, r.steps_gpu,
            "{name} on {}: step counts differ",
            r.adapter
        );
        for d in &r.diffs {
            let tol = if d.field == "deviatoric_stress" || d.field == "plastic_strain" {
                SWITCH_TOLERANCE
            } else {
                TOLERANCE
            };
            assert!(
                d.max_rel <= tol,
                "{name} on {}: {} differs by {:.3e} > {tol:e}",
                r.adapter,
                d.field,
                d.max_rel
            );
        }
    }
}

#[test]
fn piston_bronze_cpu_matches_gpu() {
    cross_check("piston_bronze.toml");
}

#[test]
fn sod_cpu_matches_gpu() {
    cross_check("sod.toml");
}

#[test]
fn impulse_cpu_matches_gpu() {
    cross_check("impulse_bronze_av.toml");
}

#[test]
fn closed_box_axisymmetric_cpu_matches_gpu() {
    cross_check("closed_box_axi.toml");
}

/// With void, dt is set by the fringe cells of the free surfaces, whose thin slivers make
/// the CFL minimum jump between cells at round-off level: after 200 steps the two paths are
/// then 4e-4 apart in time (measured), and the fields by as much. A fixed step (dt_initial
/// below the CFL limit, no growth) compares the kernels at the same times, which is what
/// this test is for.
#[test]
fn void_block_cpu_matches_gpu() {
    cross_check_with(
        "void_block.toml",
        &["time.dt_initial=1.0e-8", "time.growth=1.0"],
    );
}

#[test]
fn hel_strength_cpu_matches_gpu() {
    cross_check("hel_al6061.toml");
}

/// Axisymmetric strength and damage (the Taylor bar with JC failure, coarse cells).
#[test]
fn taylor_bar_with_damage_cpu_matches_gpu() {
    cross_check_with("taylor_4340_damage.toml", &["grid.cells=[40, 43]"]);
}

#[test]
fn taylor_bar_cpu_matches_gpu() {
    cross_check_with("taylor_4340.toml", &["grid.cells=[40, 43]"]);
}

#[test]
fn copper_taylor_cpu_matches_gpu() {
    cross_check("taylor_copper_bilinear.toml");
}

/// Interface reconstruction in a planar 2D sweep pair: the disc carried through void.
#[test]
fn translate_disc_cpu_matches_gpu() {
    cross_check_with("translate_disc.toml", &["grid.cells=[48, 48]"]);
}

#[test]
fn translate_square_cpu_matches_gpu() {
    cross_check_with("translate_square.toml", &["grid.cells=[48, 48]"]);
}

/// Two materials without void: the onion's last material takes the rest of the flux.
#[test]
fn sod_two_gases_cpu_matches_gpu() {
    cross_check("sod_two_gases.toml");
}

#[test]
fn impedance_steel_zinc_cpu_matches_gpu() {
    cross_check("impedance_steel_zinc.toml");
}

#[test]
fn impact_cu_al_cpu_matches_gpu() {
    cross_check("impact_cu_al.toml");
}

/// Axisymmetric strength + damage with air: mixed steel/air cells in radial sweeps.
#[test]
fn taylor_bar_in_air_cpu_matches_gpu() {
    cross_check_with("taylor_4340_air.toml", &["grid.cells=[40, 43]"]);
}

/// Four materials plus void (onion skin with three lines), strength and damage.
#[test]
fn bullet_four_materials_cpu_matches_gpu() {
    cross_check_with(
        "ballistic/ss109_like_plate_axi.toml",
        &["grid.cells=[30, 117]"],
    );
}

/// The bench scene (2D planar ideal gas) at a reduced size.
#[test]
fn bench_scene_cpu_matches_gpu() {
    let text = ballista::bench::bench_deck(64, 300);
    let (d, src) = ballista::deck::parse("bench", text, None).unwrap();
    let s = ballista::scene::Scene::build(d, &src).unwrap();
    for r in ballista::check::check_scene(&s, STEPS).unwrap() {
        println!("bench 64² on {}: worst {:.3e}", r.adapter, r.worst());
        assert!(r.worst() <= TOLERANCE, "{}: {}", r.adapter, r.worst());
    }
}
