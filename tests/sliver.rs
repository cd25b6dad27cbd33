//! Sliver cleanup (src/cpu/sliver.rs, method notes §11.5) on the four-material bullet deck:
//! no material share at or below hydro.volume_fraction_min survives a step, no material
//! above it runs away in temperature, and in a closed box mass and energy are conserved
//! with the discarded slivers booked.

mod common;
use common::*;

/// The README bullet deck at half resolution (0.3 mm cells) through first contact and
/// 8 µs of penetration.
const BULLET: &str = "ballistic/ss109_like_plate_axi.toml";
const COARSE: [&str; 3] = [
    "grid.cells=[30, 117]",
    "time.t_end=8e-6",
    "output.png_times=[]",
];

/// Hottest material share above f_min as T / T_melt (T = T_room + e/c_v).
fn hottest(s: &ballista::scene::Scene, f: &ballista::solver::HostFields) -> (f64, usize) {
    let l = &s.layout;
    let mut worst = (0f64, 0);
    for (m, mat) in s.mats.iter().enumerate() {
        if mat.cv <= 0.0 || mat.t_melt <= 0.0 {
            continue;
        }
        for c in 0..l.n {
            let k = m * l.n + c;
            if f.vf[k] > s.params.vf_min {
                let t = mat.t_room as f64 + f.e[k] as f64 / mat.cv as f64;
                if t / mat.t_melt as f64 > worst.0 {
                    worst = (t / mat.t_melt as f64, m);
                }
            }
        }
    }
    worst
}

#[test]
fn bullet_leaves_no_sliver_and_no_runaway_temperature() {
    let (s, r) = run_cpu(BULLET, &COARSE);
    let l = &s.layout;
    let f = &r.fields;
    assert!(all_finite(f));
    let slivers = (0..l.nmat * l.n)
        .filter(|&k| f.vf[k] > 0.0 && f.vf[k] <= s.params.vf_min)
        .count();
    let (ratio, m) = hottest(&s, f);
    println!("slivers {slivers}, hottest material {m} at {ratio:.3} T_melt");
    assert_eq!(
        slivers, 0,
        "material shares at or below volume_fraction_min survive"
    );
    // The hottest share is the jacket (material 2) where it shears off the penetrator,
    // heated by plastic work: measured 1.13 T_melt (T = T_room + e/c_v keeps no latent heat,
    // so a molten shear band reads above T_melt). Before the cleanup slivers reached 2e5 K
    // (> 100 T_melt). Bound: 3 T_melt; a shock at 950 m/s heats steel, brass or lead by
    // ~100 K, so only plastic work can approach it.
    assert!(ratio < 3.0, "material {m} at {ratio} T_melt");
}

#[test]
fn closed_bullet_conserves_mass_and_energy_with_discards_booked() {
    let mut sets = COARSE.to_vec();
    sets.extend(["boundary.x_high=\"wall\"", "boundary.y_low=\"wall\""]);
    let (_, r) = run_cpu(BULLET, &sets);
    let sm = &r.summary;
    let (dm, de) = (
        sm["mass_error"].as_f64().unwrap(),
        sm["energy_error"].as_f64().unwrap(),
    );
    let (mass, disc_m, disc_e) = (
        sm["mass_kg"].as_f64().unwrap(),
        sm["discarded_mass_kg"].as_f64().unwrap(),
        sm["discarded_energy_j"].as_f64().unwrap(),
    );
    println!("mass balance {dm:.3e}, energy balance {de:.3e}, discarded {disc_m:.3e} kg {disc_e:.3e} J of {mass:.3e} kg");
    // f32 round-off: measured mass 2.0e-7, energy 5.6e-7, nothing discarded.
    assert!(dm.abs() < 1e-6, "mass {dm:e}");
    assert!(de.abs() < 2e-6, "energy {de:e}");
}

/// The copper rod onto steel with open sides: before the mass-weighted KE flux, the KE
/// defect bound and the bounded velocity of draining nodes, dt fell from 7e-9 to 1e-11 s
/// at 4.2 µs (f32) and the run stopped. Now dt stays at or above its first (ramped) step,
/// 4.0e-9 s, through 8 µs on the CPU in f32 and f64 alike (1156 and 1155 steps).
#[test]
fn copper_rod_keeps_its_time_step() {
    let (s, r) = run_cpu(
        "ballistic/copper_rod_steel_axi.toml",
        &["output.png_times=[]"],
    );
    assert!(all_finite(&r.fields));
    assert!(
        r.t_s >= s.deck.time.t_end_s * (1.0 - 1e-6),
        "stopped at {}",
        r.t_s
    );
    let dt_mean = r.t_s / r.steps as f64;
    println!(
        "{} steps, mean dt {dt_mean:.3e} s, summary {}",
        r.steps, r.summary["dt_warnings"]
    );
    // Measured mean 6.9e-9 s against 7.0e-9 s over the first microsecond; no watchdog report.
    assert!(dt_mean > 5e-9, "mean dt {dt_mean:e}");
    assert_eq!(
        r.summary["dt_warnings"].as_array().map(|a| a.len()),
        Some(0)
    );
    // Plate material comes in through the transmitting sides (measured 0.80 g, +18 % of the
    // initial mass); booked per face, the mass balance is round-off (measured 1.7e-7).
    // The energy it brings (raw change +22.6 %) is booked too: balance measured −8.1e-7.
    let g = |k: &str| r.summary[k].as_f64().unwrap();
    let (inflow, bal) = (
        r.summary["inflow_mass_kg"]["plate"].as_f64().unwrap(),
        g("mass_error"),
    );
    let (e_raw, e_bal) = (g("energy_change"), g("energy_error"));
    println!("plate inflow {inflow:.3e} kg, mass balance {bal:.2e}; energy raw {e_raw:.3e}, balance {e_bal:.2e}");
    assert!(inflow > 5e-4, "plate inflow {inflow}");
    assert!(bal.abs() < 1e-6, "mass balance {bal}");
    assert!(e_raw > 0.1, "raw energy change {e_raw}");
    assert!(e_bal.abs() < 3e-6, "energy balance {e_bal:e}");
}

/// The same rod in a closed box: the energy balance (change plus the booked KE defect, less
/// what the walls book: the ghost cells' share of the wall nodes' defect, −0.016 J of
/// 1570 J) measured −2.0e-6 (f32), mass 2.6e-7; bounds 6e-6 and 1e-6.
#[test]
fn copper_rod_in_a_box_balances_energy() {
    let sets = [
        "output.png_times=[]",
        "boundary.x_high=\"wall\"",
        "boundary.y_low=\"wall\"",
        "boundary.y_high=\"wall\"",
    ];
    let (_, r) = run_cpu("ballistic/copper_rod_steel_axi.toml", &sets);
    let (dm, de) = (
        r.summary["mass_error"].as_f64().unwrap(),
        r.summary["energy_error"].as_f64().unwrap(),
    );
    println!(
        "mass {dm:.2e}, energy {de:.2e}, raw energy {}",
        r.summary["energy_change"]
    );
    assert!(dm.abs() < 1e-6, "mass {dm:e}");
    assert!(de.abs() < 6e-6, "energy {de:e}");
}
