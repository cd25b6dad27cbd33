//! Strength: the yield, temperature and failure laws against values computed by hand
//! (edge cases included), the radial return and Jaumann rate on single material points, and
//! the elastic-precursor wave (method notes §12.4).

mod common;

use approx::assert_relative_eq;
use ballista::cpu::plasticity::radial_return;
use ballista::materials::strength::*;
use ballista::materials::{Damage, Eos, Material, MaterialParams, Solid, Strength};

fn solid(strength: Strength, g: f64, t_melt: f64, damage: Option<Damage>) -> MaterialParams {
    Material {
        name: "m".into(),
        rho0_kg_m3: 7830.0,
        eos: Eos::Polynomial {
            c0: 0.0,
            c1: 173.3e9,
            c2: 0.0,
            c3: 0.0,
            c4: 0.0,
            c5: 0.0,
            c6: 0.0,
        },
        solid: Some(Solid {
            shear_modulus_pa: g,
            strength,
            cv: 477.0,
            t_room: 294.0,
            t_melt,
            damage,
        }),
        p_cut_pa: -1e30,
        source: String::new(),
    }
    .params()
}

/// AISI 4340 Johnson-Cook ([JC83]: A 792, B 510 MPa, n 0.26, C 0.014, m 1.03, Tm 1793 K).
fn jc_4340() -> MaterialParams {
    solid(
        Strength::JohnsonCook {
            a: 792e6,
            b: 510e6,
            n: 0.26,
            c: 0.014,
            m: 1.03,
            eps_dot0: 1.0,
        },
        80e9,
        1793.0,
        None,
    )
}

#[test]
fn johnson_cook_by_hand_with_edge_cases() {
    let m = jc_4340();
    // Zero strain, reference rate, room temperature: Y = A.
    assert_relative_eq!(
        yield_stress::<f64>(&m, 0.0, 1.0, 294.0, 7830.0, 0.0),
        792e6,
        max_relative = 1e-6
    );
    // Rate below the reference is clamped (ε̇* ≥ 1): still A.
    assert_relative_eq!(
        yield_stress::<f64>(&m, 0.0, 1e-3, 294.0, 7830.0, 0.0),
        792e6,
        max_relative = 1e-6
    );
    // ε_p = 0.1, ε̇ = 1e3, T = 800 K by hand.
    let ts: f64 = (800.0 - 294.0) / (1793.0 - 294.0);
    let by_hand =
        (792e6 + 510e6 * 0.1f64.powf(0.26)) * (1.0 + 0.014 * 1e3f64.ln()) * (1.0 - ts.powf(1.03));
    assert_relative_eq!(
        yield_stress::<f64>(&m, 0.1, 1e3, 800.0, 7830.0, 0.0),
        by_hand,
        max_relative = 1e-6
    );
    // At and above melt: no strength, no shear modulus.
    assert_eq!(yield_stress::<f64>(&m, 0.1, 1e3, 1793.0, 7830.0, 0.0), 0.0);
    assert_eq!(yield_stress::<f64>(&m, 0.1, 1e3, 2500.0, 7830.0, 0.0), 0.0);
    assert_eq!(shear_modulus::<f64>(&m, 7830.0, 0.0, 1800.0), 0.0);
    // Below room temperature T* clamps at 0.
    assert_relative_eq!(
        yield_stress::<f64>(&m, 0.0, 1.0, 200.0, 7830.0, 0.0),
        792e6,
        max_relative = 1e-6
    );
}

#[test]
fn elastic_plastic_steinberg_guinan_and_zerilli_armstrong_by_hand() {
    let epp = solid(
        Strength::ElasticPlastic {
            yield_stress: 400e6,
            hardening: 100e6,
        },
        43e9,
        f32::MAX as f64,
        None,
    );
    assert_relative_eq!(
        yield_stress::<f64>(&epp, 0.5, 1e4, 1000.0, 8930.0, 0.0),
        450e6,
        max_relative = 1e-6
    );
    // Steinberg-Guinan, OFHC copper ([Steinberg96]): G0 47.7 GPa, Y0 0.12, Ymax 0.64 GPa, β 36,
    // n 0.45, G'p/G0 2.83/Mbar, G'T/G0 −3.77e-4/K (G softens with T), Tm0 1790 K, Γ0 2.02,
    // a 1.5. (The helper's ρ0 is 7830 kg/m³.)
    let sg = solid(
        Strength::SteinbergGuinan {
            y0: 0.12e9,
            y_max: 0.64e9,
            beta: 36.0,
            n: 0.45,
            eps_i: 0.0,
            gp: 2.83e-11,
            gt: -3.77e-4,
            t_m0: 1790.0,
            gamma0: 2.02,
            a: 1.5,
        },
        47.7e9,
        f32::MAX as f64,
        None,
    );
    let (rho, p, t) = (7830.0 * 1.05, 10e9, 400.0);
    let eta: f64 = 1.05;
    let g = 47.7e9 * (1.0 + 2.83e-11 * p / eta.powf(1.0 / 3.0) - 3.77e-4 * (t - 300.0));
    assert_relative_eq!(shear_modulus::<f64>(&sg, rho, p, t), g, max_relative = 1e-5);
    let y = (0.12e9 * (1.0 + 36.0 * 0.1f64).powf(0.45)).min(0.64e9) * g / 47.7e9;
    assert_relative_eq!(
        yield_stress::<f64>(&sg, 0.1, 1e3, t, rho, p),
        y,
        max_relative = 1e-5
    );
    // Work hardening saturates at Y_max.
    let ysat = yield_stress::<f64>(&sg, 50.0, 1e3, 300.0, 7830.0, 0.0);
    assert_relative_eq!(ysat, 0.64e9, max_relative = 1e-5);
    // Tension does not soften G (p clamped at 0); above the melt curve G = Y = 0.
    assert_relative_eq!(
        shear_modulus::<f64>(&sg, 7830.0, -5e9, 300.0),
        47.7e9,
        max_relative = 1e-6
    );
    assert_eq!(yield_stress::<f64>(&sg, 0.1, 1e3, 5000.0, 7830.0, 0.0), 0.0);
    // Zerilli-Armstrong fcc copper: C2 890 MPa, C3 0.0028, C4 1.15e-4 ([ZA87]).
    let za = solid(
        Strength::ZerilliArmstrongFcc {
            c0: 65e6,
            c2: 890e6,
            c3: 0.0028,
            c4: 1.15e-4,
        },
        46e9,
        1356.0,
        None,
    );
    let by_hand =
        65e6 + 890e6 * 0.2f64.sqrt() * (-0.0028 * 400.0 + 1.15e-4 * 400.0 * 1e4f64.ln()).exp();
    assert_relative_eq!(
        yield_stress::<f64>(&za, 0.2, 1e4, 400.0, 8930.0, 0.0),
        by_hand,
        max_relative = 1e-6
    );
    // Rates below 1/s are clamped before the log; zero strain gives the athermal C0 only (fcc).
    assert_relative_eq!(
        yield_stress::<f64>(&za, 0.0, 1e-3, 400.0, 8930.0, 0.0),
        65e6,
        max_relative = 1e-6
    );
}

#[test]
fn johnson_cook_failure_strain_by_hand() {
    let dmg = Damage::JohnsonCook {
        d1: 0.05,
        d2: 3.44,
        d3: -2.12,
        d4: 0.002,
        d5: 0.61,
        eps_dot0: 1.0,
        triaxiality_max: 1.5,
        mode: "softening".into(),
    };
    let m = solid(
        Strength::ElasticPlastic {
            yield_stress: 1e9,
            hardening: 0.0,
        },
        80e9,
        1793.0,
        Some(dmg),
    );
    let ef = |s: f64, r: f64, t: f64| {
        (0.05 + 3.44 * (-2.12 * s).exp()) * (1.0 + 0.002 * r.max(1.0).ln()) * (1.0 + 0.61 * t)
    };
    assert_relative_eq!(
        failure_strain::<f64>(&m, 1.0 / 3.0, 1e3, 0.2),
        ef(1.0 / 3.0, 1e3, 0.2),
        max_relative = 1e-6
    );
    // Negative triaxiality (compression) raises ε_f; a rate below the reference is clamped.
    assert!(failure_strain::<f64>(&m, -0.5, 1.0, 0.0) > failure_strain::<f64>(&m, 0.5, 1.0, 0.0));
    assert_relative_eq!(
        failure_strain::<f64>(&m, 0.0, 1e-6, 0.0),
        ef(0.0, 1.0, 0.0),
        max_relative = 1e-6
    );
    // Triaxiality is clamped at σ*_max.
    assert_relative_eq!(
        failure_strain::<f64>(&m, 5.0, 1.0, 0.0),
        ef(1.5, 1.0, 0.0),
        max_relative = 1e-6
    );
}

#[test]
fn temperature_follows_internal_energy() {
    let m = jc_4340();
    assert_relative_eq!(temperature::<f64>(&m, 0.0), 294.0, max_relative = 1e-6);
    assert_relative_eq!(
        temperature::<f64>(&m, 477.0 * 100.0),
        394.0,
        max_relative = 1e-6
    );
    assert_eq!(homologous::<f64>(&m, 100.0), 0.0);
    assert_eq!(homologous::<f64>(&m, 3000.0), 1.0);
}

/// Strain-driven uniaxial loading of one point reaches the yield surface |σ_x − σ_y| = Y.
#[test]
fn radial_return_caps_uniaxial_loading_at_yield() {
    let m = solid(
        Strength::ElasticPlastic {
            yield_stress: 290e6,
            hardening: 0.0,
        },
        27.6e9,
        f32::MAX as f64,
        None,
    );
    let (dt, rate) = (1e-8f64, -1e4f64); // 1D compression D_xx
    let third = rate / 3.0;
    let d = [
        rate - third,
        -third,
        -third,
        0.0,
        0.0,
        (2.0f64 / 3.0 * ((2.0 * third).powi(2) * 1.5)).sqrt(),
    ];
    let mut s = [0.0; 3];
    let mut eps = 0.0;
    for _ in 0..200 {
        let r = radial_return(&m, s, eps, 0.0, &d, dt, 2703.0, 0.0, 0.0);
        s = [r[0], r[1], r[2]];
        eps += r[3];
    }
    // Uniaxial strain: s_yy = s_zz = −s_xx/2, so σ_x − σ_y = s_xx − s_yy = 1.5 s_xx.
    assert_relative_eq!((s[0] - s[1]).abs(), 290e6, max_relative = 1e-6);
    // Equivalent total strain (2/3)|ε_xx| = (2/3)·0.02; its elastic part at yield is Y/(3G).
    let elastic = 290e6 / (3.0 * 27.6e9);
    assert_relative_eq!(eps, 0.02 * 2.0 / 3.0 - elastic, max_relative = 2e-3);
}

/// Pure spin (D = 0) rotates s without changing s:s beyond O(dt²) per step (Jaumann rate).
#[test]
fn pure_spin_keeps_stress_magnitude() {
    let m = solid(
        Strength::ElasticPlastic {
            yield_stress: 1e12,
            hardening: 0.0,
        },
        80e9,
        f32::MAX as f64,
        None,
    );
    let omega = 1e4f64; // rad/s
    let dt = 1e-8;
    let d = [0.0, 0.0, 0.0, 0.0, omega, 0.0];
    let mut s = [100e6, -50e6, 30e6];
    let norm = |s: &[f64; 3]| s[0] * s[0] + s[1] * s[1] + (s[0] + s[1]).powi(2) + 2.0 * s[2] * s[2];
    let n0 = norm(&s);
    let steps = 1000;
    for _ in 0..steps {
        let r = radial_return(&m, s, 0.0, 0.0, &d, dt, 7830.0, 0.0, 0.0);
        s = [r[0], r[1], r[2]];
    }
    let growth = norm(&s) / n0 - 1.0;
    println!("pure spin, 1000 steps of ω dt = 1e-4: s:s changed by {growth:.3e}");
    // Forward Euler on a rotation grows |s|² by up to (2ω dt)² per step (the Jaumann term
    // turns the in-plane pair (s_xx − s_yy, 2 s_xy) at 2ω): at most 4e-5 over 1000 steps;
    // measured 3.1e-5. Bound 8e-5 (2.6×).
    assert!(
        growth.abs() < 2.0 * steps as f64 * (2.0 * omega * dt).powi(2),
        "s:s changed by {growth}"
    );
    assert!((s[2] - 30e6).abs() > 1e4, "no rotation happened");
}

/// method notes §12.4: elastic precursor speed and amplitude within 2 % of small-strain
/// theory, the plastic plateau likewise.
#[test]
fn elastic_precursor_matches_theory() {
    let (s, r) = common::run_cpu("hel_al6061.toml", &[]);
    let l = &s.layout;
    let f = &r.fields;
    let (rho0, k, g, y, up) = (2703.0f64, 74.22e9f64, 27.6e9f64, 0.29e9f64, 200.0f64);
    let cl = ((k + 4.0 * g / 3.0) / rho0).sqrt();
    let cb = (k / rho0).sqrt();
    let s_hel = (k + 4.0 * g / 3.0) * y / (2.0 * g);
    let u_hel = s_hel / (rho0 * cl);
    let s2 = s_hel + rho0 * cb * (up - u_hel);
    let g0 = ballista::layout::GHOST;
    let (x, sx): (Vec<f64>, Vec<f64>) = (0..l.nx)
        .map(|i| {
            let c = l.idx(g0 + i, g0);
            let p = ballista::diagnostics::cell_pressure(&s, f, c);
            (
                l.x_cell(g0 + i) as f64,
                p - f.sv[l.sidx(ballista::layout::S_XX, 0, c)] as f64,
            )
        })
        .unzip();
    let cross = |level: f64| -> f64 {
        for i in (1..x.len()).rev() {
            if sx[i - 1] >= level && sx[i] < level {
                return x[i - 1] + (level - sx[i - 1]) / (sx[i] - sx[i - 1]) * (x[i] - x[i - 1]);
            }
        }
        panic!("no front at {level}");
    };
    let t = r.t_s;
    let (xe, xp) = (cross(0.5 * s_hel), cross(0.5 * (s_hel + s2)));
    let mean = |a: f64, b: f64| {
        let v: Vec<f64> = x
            .iter()
            .zip(&sx)
            .filter(|(xx, _)| **xx >= a && **xx <= b)
            .map(|(_, s)| *s)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let pre = mean(xp + 0.25 * (xe - xp), xp + 0.75 * (xe - xp));
    let plastic = mean(0.25 * xp, 0.75 * xp);
    let (e_speed, e_amp, e_pl) = (xe / t / cl - 1.0, pre / s_hel - 1.0, plastic / s2 - 1.0);
    println!(
        "HEL: precursor {:.1} m/s (theory {cl:.1}, {e_speed:+.2e}), amplitude {:.4} GPa (theory {:.4}, {e_amp:+.2e}); plastic plateau {:.4} GPa (theory {:.4}, {e_pl:+.2e}), plastic front {:.0} m/s (c_B {cb:.0}); {} steps in {:.3} s",
        xe / t,
        pre / 1e9,
        s_hel / 1e9,
        plastic / 1e9,
        s2 / 1e9,
        xp / t,
        r.steps,
        r.wall_s
    );
    assert!(e_speed.abs() < 0.02 && e_amp.abs() < 0.02 && e_pl.abs() < 0.02);
}

/// Taylor bar (seed table 4.1): the energy balance — initial kinetic energy = kinetic +
/// internal (which holds the plastic work) — to 1e-5 (measured −2.3e-6 over 4858 f32
/// steps; the copper benchmark's 7589 steps reach 3.4e-5, so round-off grows with the step
/// count), and the final length within 5 % of Taylor's formula as the seed plots it
/// (measured −2.2 %).
#[test]
fn taylor_bar_energy_balance() {
    let (s, r) = common::run_cpu("taylor_4340.toml", &[]);
    let de = r.summary["energy_change"].as_f64().unwrap();
    let l = &s.layout;
    let g = ballista::layout::GHOST;
    // Final length: highest z on the axis column where the steel fraction crosses 0.5.
    let mut lf = 0.0;
    for j in 0..l.ny {
        let v = r.fields.vf[l.idx(g, g + j)];
        if v >= 0.5 {
            lf = l.y_cell(g + j) as f64 + 0.5 * l.dy as f64;
        }
    }
    let l0 = 0.0081;
    let taylor = common::result(&r, "taylor", "taylor_formula");
    println!(
        "Taylor 4340 at 343 m/s: energy balance {de:+.3e}, Lf/L0 = {:.3} (Taylor's formula as in seed fig 4.2: {taylor:.3}); {} steps in {:.2} s",
        lf / l0,
        r.steps,
        r.wall_s
    );
    assert!(de.abs() <= 1e-5, "energy balance off by {de}");
    assert!(
        (lf / l0 / taylor - 1.0).abs() < 0.05,
        "Lf/L0 {} vs Taylor {taylor}",
        lf / l0
    );
}

/// Seed fig 4.2: the Taylor bar at 150–350 m/s against Taylor's formula as the seed plots
/// it, L_f/L0 = exp(−ρv²/3124e6), plotted (PNG) with the deviation printed. 0.2 mm cells
/// keep the sweep quick. Measured deviations: −0.8, −1.1, −1.2, −1.6, −1.2 % from 150 to
/// 350 m/s. Bound 4 % (2.5× the largest); it fails for a wrong yield or hardening (Taylor's
/// formula with σy = A alone sits 20–30 % away); L_f/L0 must fall with speed.
#[test]
fn taylor_sweep_follows_taylors_formula() {
    let speeds = [150.0, 200.0, 250.0, 300.0, 350.0];
    let (mut sim, mut formula) = (Vec::new(), Vec::new());
    for v in speeds {
        let sets = [
            "grid.cells=[40, 43]".to_string(),
            format!("region.1.velocity=[0.0, -{v}]"),
            format!("diagnostics.taylor.velocity={v}"),
        ];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        let (_, r) = common::run_cpu("taylor_4340.toml", &sets);
        let ratio = common::result(&r, "taylor", "lf_over_l0");
        let f = common::result(&r, "taylor", "taylor_formula");
        println!("Taylor 4340 at {v:3} m/s: Lf/L0 = {ratio:.3}, formula {f:.3}, deviation {:+.1} %, run time {:.2} s", 100.0 * (ratio / f - 1.0), r.wall_s);
        sim.push(ratio);
        formula.push(f);
    }
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("taylor_sweep_4340.png");
    ballista::output::png::line_plot(
        &path,
        "Taylor bar AISI 4340: Lf/L0 against impact speed",
        "impact speed [m/s]",
        "Lf/L0 [-]",
        &speeds,
        &sim,
        Some(("Taylor's formula exp(-ρv²/2σy)", &formula)),
    )
    .unwrap();
    println!("plot: {}", path.display());
    for k in 0..speeds.len() {
        assert!(
            (sim[k] / formula[k] - 1.0).abs() < 0.04,
            "{} m/s: {} vs {}",
            speeds[k],
            sim[k],
            formula[k]
        );
        if k > 0 {
            assert!(sim[k] < sim[k - 1], "L_f/L0 must fall with speed");
        }
    }
}

/// The copper-rod benchmark (L0 = 32.4 mm, R0 = 3.2 mm, 227 m/s, bilinear 400 MPa /
/// 100 MPa): final length, mushroom radius and largest plastic strain at 0.2 and 0.1 mm
/// cells with their run times. Published Lagrangian results for this benchmark are a final
/// length of about 21.4–21.5 mm and a largest plastic strain near 3 [L, not re-read]; the
/// test asserts what the method itself must deliver: the length converges (0.2 vs 0.1 mm
/// within 1.5 %, measured 0.6 %), sits within 3 % of 21.45 mm, and the energy balance
/// holds to 1 %.
#[test]
fn copper_taylor_benchmark_converges() {
    let mut lengths = Vec::new();
    for (cells, dx) in [("grid.cells=[40, 165]", 0.2), ("grid.cells=[80, 330]", 0.1)] {
        let (_, r) = common::run_cpu("taylor_copper_bilinear.toml", &[cells]);
        let lf = common::result(&r, "taylor", "final_length_m");
        let rm = 0.5 * common::result(&r, "taylor", "mushroom_diameter_m");
        let ep = common::result(&r, "taylor", "max_plastic_strain");
        let eb = common::result(&r, "taylor", "energy_balance");
        println!(
            "copper Taylor {dx} mm: final length {:.2} mm, mushroom radius {:.2} mm, max plastic strain {ep:.2}, energy balance {eb:+.2e}; {} steps in {:.1} s",
            lf * 1e3,
            rm * 1e3,
            r.steps,
            r.wall_s
        );
        assert!(eb.abs() < 0.01);
        lengths.push(lf);
    }
    assert!(
        (lengths[1] / lengths[0] - 1.0).abs() < 0.015,
        "length not converging: {lengths:?}"
    );
    assert!(
        (lengths[1] / 0.02145 - 1.0).abs() < 0.03,
        "final length {} m",
        lengths[1]
    );
}

/// Seed 4.4.2, damage mesh study: the Taylor bar with JC damage at 0.2, 0.1 and 0.05 mm
/// cells; damage and von Mises stress on the centreline at t = 1.0 µs plotted together.
/// Measured: peak damage 0.076 / 0.0915 / 0.0921; the 0.1 and 0.05 mm centreline profiles
/// differ by 0.13 % of the peak in L1 — converged, no localisation at this time. Bound: peak
/// within 5 % and L1 within 2 % of the peak between 0.1 and 0.05 mm; the 0.2 mm mesh is
/// 17 % low in peak, so the bound separates a converged pair from an unconverged one.
#[test]
fn damage_mesh_study_converges() {
    let mut profiles = Vec::new();
    let mut dmg_series = Vec::new();
    let mut vm_series = Vec::new();
    for (cells, dx) in [
        ("grid.cells=[40, 43]", 0.2),
        ("grid.cells=[80, 85]", 0.1),
        ("grid.cells=[160, 170]", 0.05),
    ] {
        let (s, r) = common::run_cpu(
            "taylor_4340_damage.toml",
            &[cells, "time.t_end=1.0e-6", "output.png_times=[1.0e-6]"],
        );
        let l = &s.layout;
        let g = ballista::layout::GHOST;
        let (mut z, mut d, mut vm) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..l.ny {
            let c = l.idx(g, g + j);
            z.push(l.y_cell(g + j) as f64);
            d.push(ballista::derived::strength_value(
                &s, &r.fields, "damage", c,
            ));
            vm.push(ballista::derived::strength_value(
                &s,
                &r.fields,
                "von_mises",
                c,
            ));
        }
        let peak = d.iter().cloned().fold(0.0, f64::max);
        println!(
            "damage mesh study {dx} mm: peak centreline damage {peak:.4}, run time {:.2} s",
            r.wall_s
        );
        dmg_series.push((format!("{dx} mm"), z.clone(), d.clone()));
        vm_series.push((format!("{dx} mm"), z.clone(), vm));
        profiles.push((z, d, peak));
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    ballista::output::png::multi_line_plot(
        &dir.join("damage_mesh_study_damage.png"),
        "Taylor 4340, centreline damage at 1.0 µs",
        "z [m]",
        "damage [-]",
        &dmg_series,
    )
    .unwrap();
    ballista::output::png::multi_line_plot(
        &dir.join("damage_mesh_study_von_mises.png"),
        "Taylor 4340, centreline von Mises stress at 1.0 µs",
        "z [m]",
        "von Mises stress [Pa]",
        &vm_series,
    )
    .unwrap();
    // L1 difference of the 0.1 mm profile against the 0.05 mm one interpolated to its cells.
    let (zc, dc, pc) = &profiles[1];
    let (zf, df, pf) = &profiles[2];
    let interp = |x: f64| -> f64 {
        for k in 1..zf.len() {
            if zf[k] >= x {
                let s = (x - zf[k - 1]) / (zf[k] - zf[k - 1]);
                return df[k - 1] + s * (df[k] - df[k - 1]);
            }
        }
        df[df.len() - 1]
    };
    let l1: f64 = zc
        .iter()
        .zip(dc)
        .map(|(z, d)| (d - interp(*z)).abs())
        .sum::<f64>()
        / zc.len() as f64;
    println!(
        "damage mesh study: L1(0.1 − 0.05 mm) = {:.2} % of the peak; plots in {}",
        100.0 * l1 / pf,
        dir.display()
    );
    assert!((pc / pf - 1.0).abs() < 0.05, "peak damage {pc} vs {pf}");
    assert!(l1 / pf < 0.02, "profiles differ by {}", l1 / pf);
}

/// Seed 4.6: Mie-Grüneisen against a constant bulk modulus in the same Taylor bar. Reported:
/// the pressure oscillation behind the impact shock on the centreline at 1 µs (max |p − p̄| /
/// p̄ over the shocked part, p̄ its mean) and the peak temperature at the end. Asserted: both
/// run to the end with their energy balance to 1e-5 (measured −2.3e-6 and −2.5e-6), their
/// shocked pressures agree within 4 % (measured 7.611 and 7.515 GPa, −1.3 %; ρ0c0² =
/// 163.7 GPa for the Steinberg fit against K = 172.5 GPa) and their final lengths within
/// 1 % (measured 0.731 and 0.733).
#[test]
fn mie_gruneisen_versus_bulk_modulus_taylor_bar() {
    let mut plateau = Vec::new();
    let mut lengths = Vec::new();
    for (label, sets) in [
        ("bulk modulus", vec![]),
        (
            "Mie-Gruneisen",
            vec![
                "material.0.eos={ kind = \"mie_gruneisen\", c0 = 4578.0, s = 1.33, gamma0 = 1.67 }",
                "material.0.rho0=7810.0",
            ],
        ),
    ] {
        let mut early = sets.clone();
        early.extend(["time.t_end=1.0e-6", "output.png_times=[1.0e-6]"]);
        let (s, r) = common::run_cpu("taylor_4340.toml", &early);
        let l = &s.layout;
        let g = ballista::layout::GHOST;
        let p: Vec<f64> = (0..l.ny)
            .map(|j| ballista::diagnostics::cell_pressure(&s, &r.fields, l.idx(g, g + j)))
            .collect();
        let pmax = p.iter().cloned().fold(0.0, f64::max);
        let shocked: Vec<f64> = p.iter().cloned().filter(|x| *x > 0.5 * pmax).collect();
        let mean = shocked.iter().sum::<f64>() / shocked.len() as f64;
        let osc = shocked.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max) / mean;
        let (s2, r2) = common::run_cpu("taylor_4340.toml", &sets);
        let l2 = &s2.layout;
        let mut t_peak: f64 = 0.0;
        for j in g..g + l2.ny {
            for i in g..g + l2.nx {
                let c = l2.idx(i, j);
                if r2.fields.vf[c] > 0.5 {
                    t_peak = t_peak.max(ballista::derived::strength_value(
                        &s2,
                        &r2.fields,
                        "temperature",
                        c,
                    ));
                }
            }
        }
        let eb = common::result(&r2, "taylor", "energy_balance");
        let lf = common::result(&r2, "taylor", "lf_over_l0");
        println!("{label}: shocked centreline pressure {:.3} GPa, oscillation {:.1} %, peak temperature {t_peak:.0} K, Lf/L0 {lf:.3}, energy balance {eb:+.1e}; run time {:.1} s", mean / 1e9, 100.0 * osc, r2.wall_s);
        assert!(eb.abs() < 1e-5, "{label}: energy balance {eb}");
        plateau.push(mean);
        lengths.push(lf);
    }
    assert!((plateau[1] / plateau[0] - 1.0).abs() < 0.04, "{plateau:?}");
    assert!((lengths[1] / lengths[0] - 1.0).abs() < 0.01, "{lengths:?}");
}
