//! EOS laws against values computed by hand, and the exact-answer oracles used by the
//! verification tests against published numbers.

use approx::assert_relative_eq;
use ballista::diagnostics::{hugoniot, riemann};
use ballista::materials::eos::{eos_ab, eos_energy_update, eos_pressure, eos_sound_speed2};
use ballista::materials::{Eos, Material};

fn mat(eos: Eos, rho0: f64) -> Material {
    Material {
        name: "m".into(),
        rho0_kg_m3: rho0,
        eos,
        solid: None,
        p_cut_pa: -1e30,
        source: String::new(),
    }
}

fn copper() -> Material {
    mat(
        Eos::MieGruneisen {
            c0: 3940.0,
            s: 1.489,
            gamma0: 2.02,
        },
        8930.0,
    )
}

#[test]
fn mie_gruneisen_returns_the_hugoniot_pressure_on_the_hugoniot() {
    // Seed eq 3.12–3.13: p_H = ρ0 c0² η/(1 − sη)², e_H = p_H η/(2ρ0); eq 3.16 at (ρ, e_H) = p_H.
    let m = copper().params();
    for eta in [0.01f64, 0.05, 0.1, 0.2] {
        let rho = 8930.0 / (1.0 - eta);
        let ph = 8930.0 * 3940.0f64.powi(2) * eta / (1.0 - 1.489 * eta).powi(2);
        let eh = ph * eta / (2.0 * 8930.0);
        assert_relative_eq!(eos_pressure::<f64>(&m, rho, eh), ph, max_relative = 1e-5);
    }
}

#[test]
fn mie_gruneisen_sound_speed_is_c0_at_reference_and_includes_energy_term() {
    let m = copper().params();
    assert_relative_eq!(
        eos_sound_speed2::<f64>(&m, 8930.0, 0.0, 0.0).sqrt(),
        3940.0,
        max_relative = 1e-6
    );
    // At η = 0.1, e = 1e5: c² = (ρ0/ρ²)(K0 (1 + (s − Γ0)η)/(1 − sη)³ + Γ0 p) by hand.
    let (eta, e) = (0.1f64, 1.0e5);
    let rho = 8930.0 / (1.0 - eta);
    let k0 = 8930.0 * 3940.0f64.powi(2);
    let xi = k0 * eta * (1.0 - 0.5 * 2.02 * eta) / (1.0 - 1.489 * eta).powi(2);
    let p = xi + 2.02 * 8930.0 * e;
    let c2 = 8930.0 / (rho * rho)
        * (k0 * (1.0 + (1.489 - 2.02) * eta) / (1.0 - 1.489 * eta).powi(3) + 2.02 * p);
    assert_relative_eq!(eos_pressure::<f64>(&m, rho, e), p, max_relative = 1e-5);
    assert_relative_eq!(
        eos_sound_speed2::<f64>(&m, rho, e, p),
        c2,
        max_relative = 1e-5
    );
}

#[test]
fn mie_gruneisen_density_is_capped_below_the_singularity() {
    // Seed 4.2.1: ρ ≤ (B/(B−1) − ½) ρ0.
    let m = copper();
    let cap = m.density_cap().unwrap();
    assert_relative_eq!(cap, (1.489 / 0.489 - 0.5) * 8930.0, max_relative = 1e-12);
    assert!(1.0 - 8930.0 / cap < 1.0 / 1.489);
    let p = m.params();
    let at_cap = eos_pressure::<f64>(&p, cap, 0.0);
    assert!(at_cap.is_finite());
    assert_relative_eq!(
        eos_pressure::<f64>(&p, 2.0 * cap, 0.0),
        at_cap,
        max_relative = 1e-6
    );
}

#[test]
fn polynomial_and_ideal_gas_by_hand() {
    let poly = mat(
        Eos::Polynomial {
            c0: 0.0,
            c1: 100e9,
            c2: 50e9,
            c3: 10e9,
            c4: 2.0,
            c5: 0.0,
            c6: 0.0,
        },
        8000.0,
    )
    .params();
    // μ = 0.05: A = 100e9·0.05 + 50e9·0.0025 + 10e9·0.000125 = 5.12625e9, B = 2 ρ0.
    let (a, b) = eos_ab::<f64>(&poly, 8400.0);
    assert_relative_eq!(a, 5.12625e9, max_relative = 1e-5);
    assert_relative_eq!(b, 16000.0, max_relative = 1e-6);
    // In expansion C2 (and C6) drop out: μ = −0.05 → A = −5e9 − 1.25e6.
    let (a, _) = eos_ab::<f64>(&poly, 7600.0);
    assert_relative_eq!(a, -5.00125e9, max_relative = 1e-5);
    let gas = mat(Eos::IdealGas { gamma: 1.4 }, 1.0).params();
    assert_relative_eq!(
        eos_pressure::<f64>(&gas, 2.0, 2.5),
        2.0,
        max_relative = 1e-6
    );
    assert_relative_eq!(
        eos_sound_speed2::<f64>(&gas, 2.0, 2.5, 2.0),
        1.4,
        max_relative = 1e-6
    );
    // Tension cutoff: an ideal gas never goes below p = 0.
    assert_eq!(eos_pressure::<f64>(&gas, 1.0, -1.0), 0.0);
}

#[test]
fn energy_update_is_the_implicit_trapezoid_rule() {
    // Seed eq 4.7: e1 solves e1 = e0 − ½(p(ρ1,e1) + p0)Δv − qΔv.
    let m = copper().params();
    let (rho0, e0) = (8930.0f64, 1.0e4);
    let rho1 = 9100.0;
    let p0 = eos_pressure::<f64>(&m, rho0, e0);
    let dv = 1.0 / rho1 - 1.0 / rho0;
    let q = 1.0e8;
    let e1 = eos_energy_update::<f64>(&m, rho1, e0, p0, q, dv, 0.0);
    let p1 = eos_pressure::<f64>(&m, rho1, e1);
    assert_relative_eq!(e1, e0 - 0.5 * (p1 + p0) * dv - q * dv, max_relative = 1e-9);
}

#[test]
fn rankine_hugoniot_solver_matches_published_copper_state() {
    // method notes §12.1: Cu, up = 500 m/s: Us 4684.5 m/s, ρ1 9997.0, p1 20.916 GPa.
    let j = hugoniot::jump(&copper().params(), 8930.0, 0.0, 500.0);
    assert_relative_eq!(j.us_m_s, 4684.5, max_relative = 1e-4);
    assert_relative_eq!(j.rho1_kg_m3, 9997.0, max_relative = 1e-4);
    assert_relative_eq!(j.p1_pa, 20.916e9, max_relative = 1e-4);
    assert_relative_eq!(j.e1_j_kg, 1.25e5, max_relative = 1e-6);
}

#[test]
fn riemann_solver_matches_toro_test_1() {
    // Toro table 4.3 / method notes §12.2: p* = 0.30313, u* = 0.92745, ρ*L = 0.42632, ρ*R = 0.26557.
    let (l, r) = ([1.0, 0.0, 1.0], [0.125, 0.0, 0.1]);
    let st = riemann::star(1.4, l, r);
    assert_relative_eq!(st.p, 0.30313, max_relative = 2e-5);
    assert_relative_eq!(st.u, 0.92745, max_relative = 2e-5);
    let left_star = riemann::sample(1.4, l, r, st, 0.5);
    let right_star = riemann::sample(1.4, l, r, st, 1.5);
    assert_relative_eq!(left_star[0], 0.42632, max_relative = 2e-5);
    assert_relative_eq!(right_star[0], 0.26557, max_relative = 2e-5);
    // Shock at 1.75216: just behind and ahead.
    assert_relative_eq!(
        riemann::sample(1.4, l, r, st, 1.75)[0],
        0.26557,
        max_relative = 2e-5
    );
    assert_eq!(riemann::sample(1.4, l, r, st, 1.76)[0], 0.125);
}

#[test]
fn library_entries_parse_and_cite_sources() {
    let list = ballista::materials::library::entries().unwrap();
    assert!(list.len() >= 10);
    for (name, e) in list {
        assert!(!e.source.is_empty(), "{name} has no source");
        assert!(e.rho0 > 0.0);
    }
}

/// Every library entry passes the deck validation (strength, thermal and damage keys too).
#[test]
fn every_library_entry_validates() {
    for (name, _) in ballista::materials::library::entries().unwrap() {
        let text = format!(
            "[grid]\ncells = [4]\nlower = [0.0]\nupper = [1.0]\n[time]\nt_end = 1.0\n[[material]]\nname = \"m\"\nlibrary = \"{name}\"\n[[region]]\nmaterial = \"m\"\nshape = \"all\"\n"
        );
        let (d, _) = ballista::deck::parse("library.toml", text, None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(d.materials[0].rho0_kg_m3 > 0.0);
    }
}
