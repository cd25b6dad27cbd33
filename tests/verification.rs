//! Verification decks against exact answers (Rankine-Hugoniot, exact Riemann solution) and
//! conservation laws. Each prints its error next to its run time.

mod common;
use common::*;

/// Seed 4.3.3 piston: plateau p, ρ, up and shock position within 1 % of the RH jump.
fn check_piston(sets: &[&str], label: &str) {
    let (_, r) = run_cpu("piston_bronze.toml", sets);
    let (ep, er, eu, ex) = (
        result(&r, "hugoniot", "err_p"),
        result(&r, "hugoniot", "err_rho"),
        result(&r, "hugoniot", "err_u"),
        result(&r, "hugoniot", "err_position"),
    );
    println!("piston {label}: err p {ep:.2e} rho {er:.2e} up {eu:.2e} shock position {ex:.2e}; {} steps in {:.3} s", r.steps, r.wall_s);
    for (name, e) in [("p", ep), ("rho", er), ("up", eu), ("position", ex)] {
        assert!(e.abs() <= 0.01, "{label}: {name} error {e} exceeds 1 %");
    }
}

#[test]
fn piston_bronze_polynomial_matches_rankine_hugoniot() {
    check_piston(&[], "polynomial EOS");
}

#[test]
fn piston_bronze_mie_gruneisen_matches_rankine_hugoniot() {
    check_piston(
        &["material.0.library=\"commercial_bronze_mg\""],
        "Mie-Gruneisen EOS",
    );
}

/// Toro test 1: L1 density error ≤ 4e-3 at 400 cells, observed order ≥ 0.8.
#[test]
fn sod_converges_to_exact_riemann_solution() {
    let mut errs = Vec::new();
    for n in [100, 200, 400, 800] {
        let set = format!("grid.cells=[{n}]");
        let (_, r) = run_cpu("sod.toml", &[&set]);
        let l1 = result(&r, "riemann", "l1_density");
        println!(
            "sod {n:4} cells: L1(rho) = {l1:.4e}  run time {:.3} s ({} steps)",
            r.wall_s, r.steps
        );
        errs.push((n as f64, l1));
    }
    let l400 = errs[2].1;
    assert!(l400 <= 4e-3, "L1 density error at 400 cells {l400} > 4e-3");
    // Least-squares slope of log(err) against log(n).
    let k = errs.len() as f64;
    let (sx, sy) = errs
        .iter()
        .fold((0.0, 0.0), |a, (n, e)| (a.0 + n.ln(), a.1 + e.ln()));
    let (mx, my) = (sx / k, sy / k);
    let num: f64 = errs
        .iter()
        .map(|(n, e)| (n.ln() - mx) * (e.ln() - my))
        .sum();
    let den: f64 = errs.iter().map(|(n, _)| (n.ln() - mx).powi(2)).sum();
    let order = -num / den;
    println!("sod observed order {order:.3}");
    assert!(order >= 0.8, "observed order {order} < 0.8");
}

/// Seed fig 4.8: without viscosity the post-shock oscillation is visible; with
/// c_L = 0.5, c_Q = 1.5 the overshoot is ≤ 15 % and the oscillation settles within 10 cells.
#[test]
fn impulse_artificial_viscosity_damps_post_shock_oscillation() {
    let (_, off) = run_cpu(
        "impulse_bronze_av.toml",
        &["hydro.q_quadratic=0", "hydro.q_linear=0"],
    );
    let (_, on) = run_cpu("impulse_bronze_av.toml", &[]);
    let osc_off = result(&off, "hugoniot", "oscillation_after_10_cells");
    let over_off = result(&off, "hugoniot", "overshoot");
    let over_on = result(&on, "hugoniot", "overshoot");
    let settle_on = result(&on, "hugoniot", "settle_cells");
    let err_on = result(&on, "hugoniot", "err_p");
    println!(
        "impulse: q off overshoot {over_off:.3}, oscillation 10-40 cells behind {osc_off:.3}; q on overshoot {over_on:.4}, settles in {settle_on} cells, plateau error {err_on:.2e}; run times {:.3} s / {:.3} s",
        off.wall_s, on.wall_s
    );
    // "Visible": the undamped ringing stays above 5 % of the jump 10 cells behind the front.
    assert!(
        osc_off > 0.05 && over_off > 0.15,
        "no visible oscillation without viscosity"
    );
    assert!(over_on <= 0.15, "overshoot {over_on} > 15 %");
    assert!(
        settle_on <= 10.0,
        "oscillation settles after {settle_on} cells > 10"
    );
    assert!(err_on.abs() <= 0.01);
}

/// Closed 2D axisymmetric box: mass and total energy drift ≤ 1e-5 over 1000 steps, the
/// acceptance figure a kinetic-energy treatment must meet (measured 4.5e-7 and 3.4e-7 in
/// f32; 1e-9 in f64). The bound is that requirement rather than 3× the measurement: f32
/// round-off over 1000 steps is what it allows for.
#[test]
fn closed_axisymmetric_box_conserves_mass_and_energy() {
    let (_, r) = run_cpu("closed_box_axi.toml", &[]);
    let dm = r.summary["mass_change"].as_f64().unwrap();
    let de = r.summary["energy_change"].as_f64().unwrap();
    println!(
        "closed box: {} steps, mass drift {dm:.2e}, energy drift {de:.2e}, run time {:.3} s",
        r.steps, r.wall_s
    );
    assert_eq!(r.steps, 1000);
    assert!(
        dm.abs() <= 1e-5 && de.abs() <= 1e-5,
        "drift mass {dm} energy {de}"
    );
}

/// Without the DeBar fix the remap loses kinetic energy: the fix is what conserves it.
#[test]
fn kinetic_energy_fix_is_what_conserves_energy() {
    let (_, r) = run_cpu("closed_box_axi.toml", &["hydro.kinetic_energy_fix=false"]);
    let de = r.summary["energy_change"].as_f64().unwrap();
    println!("closed box without KE fix: energy drift {de:.3e}");
    assert!(
        de < -1e-3,
        "expected a clear KE loss without the fix, got {de}"
    );
}

/// A block through void onto a wall: mass kept, all fields finite.
#[test]
fn void_block_keeps_mass_and_stays_finite() {
    let (s, r) = run_cpu("void_block.toml", &[]);
    let dm = r.summary["mass_change"].as_f64().unwrap();
    println!(
        "void block: mass drift {dm:.2e}, {} steps in {:.3} s",
        r.steps, r.wall_s
    );
    // Conservation is exact in arithmetic: the same run in f64 keeps mass to 1e-14
    // (asserted below at 1e-12). In f32 the remap's ρ = M/(f·V) round-off accumulates over
    // the ~1000 steps in the cut cells around the block: measured 1.5e-5 with the
    // interface reconstruction (3e-6 with donor fractions). 3e-5 is that round-off with a
    // margin; a real leak would show in f64.
    assert!(dm.abs() <= 3e-5, "mass drift {dm}");
    let r64 = run_scene(
        &scene("void_block.toml", &[]),
        ballista::run::BackendChoice::Cpu64,
    );
    let dm64 = r64.summary["mass_change"].as_f64().unwrap();
    println!("void block f64: mass drift {dm64:.2e}");
    assert!(dm64.abs() <= 1e-12, "f64 mass drift {dm64}");
    let f = &r.fields;
    assert!(all_finite(f), "a field turned non-finite");
    // Void stays void far from the block: the left part of the box is empty.
    let l = &s.layout;
    let c = l.idx(ballista::layout::GHOST + 2, ballista::layout::GHOST + 2);
    assert!(f.vf[c] < 1e-3, "void cell filled: vf = {}", f.vf[c]);
}

/// The f32 result against the same run in f64: the round-off of the single-precision
/// path on a shock problem.
#[test]
fn f32_round_off_is_small_on_sod() {
    use ballista::run::BackendChoice;
    let s = scene("sod.toml", &[]);
    let r32 = run_scene(&s, BackendChoice::Cpu);
    let r64 = run_scene(&s, BackendChoice::Cpu64);
    let d = ballista::check::compare(&s.layout, &r64.fields, &r32.fields);
    let worst = d.iter().map(|x| x.max_rel).fold(0.0, f64::max);
    let l32 = r32.summary["results"]["riemann"]["l1_density"]
        .as_f64()
        .unwrap();
    let l64 = r64.summary["results"]["riemann"]["l1_density"]
        .as_f64()
        .unwrap();
    println!("sod f32 vs f64: max field difference {worst:.2e}; L1 f32 {l32:.6e} f64 {l64:.6e}");
    // f32 carries ~7 digits; after 362 steps the largest field difference is 4.4e-6 of its
    // scale and L1 differs by 5.3e-5 of itself, far below the discretisation error
    // (L1 1.3e-3). Bounds 2e-5 and 2e-4 (4×).
    assert!(worst < 2e-5, "f32 vs f64 {worst:e}");
    assert!((l32 - l64).abs() < 2e-4 * l64, "L1 f32 {l32} f64 {l64}");
}

/// Toro's test 2 (the 123 problem): a strong double rarefaction with a near-vacuum centre.
/// The remap's kinetic-energy defect goes back into internal energy (DeBar) through the face
/// KE flux of `advect_mom::ke_flux`; with DeBar's ½ nf u_f² the centre was +28 % dense and
/// −21 % cold at 800, 1600 and 3200 cells alike. Measured now (CPU f32): centre ρ −1.5 /
/// +0.2 / +0.8 %, e −2.0 / −1.3 / −1.1 % at 800 / 1600 / 3200 cells; L1(e) 2.3e-3 / 1.4e-3
/// / 7e-4. Asserted: centre ρ and e within 4 % at 1600 cells (3× the larger measured
/// error; the issue asks for 5 %), and L1 of ρ and e falling at every refinement.
#[test]
fn toro_123_centre_converges_with_the_ke_fix() {
    let mut l1 = Vec::new();
    for n in [400, 800, 1600, 3200] {
        let set = format!("grid.cells=[{n}]");
        let (_, r) = run_cpu("toro_123.toml", &[&set]);
        let (er, ee) = (
            result(&r, "riemann", "centre_density_error"),
            result(&r, "riemann", "centre_energy_error"),
        );
        let (lr, le) = (
            result(&r, "riemann", "l1_density"),
            result(&r, "riemann", "l1_energy"),
        );
        println!(
            "toro 123 {n:4} cells: centre rho {er:+.4} e {ee:+.4}, L1 rho {lr:.3e} e {le:.3e}, run time {:.3} s",
            r.wall_s
        );
        if n == 1600 {
            assert!(er.abs() <= 0.04, "centre density error {er} at 1600 cells");
            assert!(ee.abs() <= 0.04, "centre energy error {ee} at 1600 cells");
        }
        l1.push((lr, le));
    }
    for w in l1.windows(2) {
        assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "L1 not falling: {l1:?}");
    }
}

/// Sod's tube along y leaving a 16 × 64 box through its y sides by t = 0.6 (the shock and
/// contact through the top, the rarefaction through the bottom), against the exact
/// solution of the infinite tube. Measured (CPU f32): L1(ρ) 0.021 with non-reflecting
/// sides, 0.118 with transmitting (zero-gradient) ones, 0.135 with walls; at the lower side
/// ρ = 0.648 non-reflecting and 0.284 transmitting against the exact 0.597. Asserted:
/// non-reflecting L1(ρ) ≤ 0.04, and at least 3× below the transmitting sides (measured 5.7×).
/// The mass that crosses the sides (net +14 % non-reflecting, −4.3 % transmitting) is booked
/// per boundary face: the mass balance, change minus net inflow over the initial mass,
/// stays at f32 round-off (measured 1.6e-6 and 1.7e-6; bound 5e-6).
#[test]
fn open_sides_let_waves_leave() {
    let (_, open) = run_cpu("open_box_sod.toml", &[]);
    let (_, tr) = run_cpu(
        "open_box_sod.toml",
        &[
            "boundary.y_low=\"transmit\"",
            "boundary.y_high=\"transmit\"",
        ],
    );
    let (lo, lt) = (
        result(&open, "riemann", "l1_density"),
        result(&tr, "riemann", "l1_density"),
    );
    println!(
        "open box: L1(rho) non-reflecting {lo:.4e} ({:.3} s), transmitting {lt:.4e}",
        open.wall_s
    );
    assert!(lo <= 0.04, "non-reflecting L1(rho) {lo}");
    assert!(lt >= 3.0 * lo, "transmitting {lt} vs non-reflecting {lo}");
    for r in [&open, &tr] {
        let (raw, bal) = (
            r.summary["mass_change"].as_f64().unwrap(),
            r.summary["mass_error"].as_f64().unwrap(),
        );
        println!("open box: mass change {raw:.3e}, balance {bal:.2e}");
        assert!(
            raw.abs() > 0.02 && bal.abs() < 5e-6,
            "mass change {raw}, balance {bal}"
        );
    }
}

/// Energy that crosses open sides is booked (summary `inflow_energy_j`): the internal
/// energy the remap moves through the boundary faces, and per boundary node the work of the
/// outside in the Lagrangian step (ghost-cell forces, a prescribed piston velocity) and the
/// kinetic energy the remap moves past the node's interior share. The balance, change minus
/// inflow over the larger of the initial and final total energy, is then round-off where the
/// raw change is of order one. Measured on CPU f64 (the booking is exact, so the balance is
/// f64 round-off): ≤ 3.3e-15 on these decks (raw changes 0.093–0.999); CPU f32 ≤ 3.2e-6
/// (Toro 1-2-3's near-vacuum centre). Asserted: 1e-14 (f64), 1e-5 (f32), and the raw change
/// above 0.03 so the case is one where the booking matters.
#[test]
fn open_sides_book_energy() {
    use ballista::run::BackendChoice;
    let cases: [(&str, &[&str]); 5] = [
        ("open_box_sod.toml", &[]),
        (
            "open_box_sod.toml",
            &[
                "boundary.y_low=\"transmit\"",
                "boundary.y_high=\"transmit\"",
            ],
        ),
        ("toro_123.toml", &[]),
        ("piston_bronze.toml", &[]),
        ("impulse_bronze_av.toml", &[]),
    ];
    for (name, sets) in cases {
        let s = scene(name, sets);
        for (backend, bound) in [(BackendChoice::Cpu64, 1e-14), (BackendChoice::Cpu, 1e-5)] {
            let r = run_scene(&s, backend);
            let g = |k: &str| r.summary[k].as_f64().unwrap();
            let (raw, bal, e_in) = (g("energy_change"), g("energy_error"), g("inflow_energy_j"));
            println!(
                "{name} {sets:?} {backend:?}: raw energy change {raw:.3e}, inflow {e_in:.4e} J, \
                 balance {bal:.2e} ({:.2} s)",
                r.wall_s
            );
            assert!(raw.abs() > 0.03, "{name}: raw change {raw}");
            assert!(bal.abs() <= bound, "{name} {backend:?}: balance {bal:e}");
        }
    }
}

/// The time step's bounds are separate (docs/method.md, "Time step"): a uniform gas (c =
/// √1.4) moving at u takes dt = cfl·Δx/c while the sound bound is the smaller, and
/// cfl_advection·Δx/u once the flow is fast enough that the advective one is; the old
/// combined bound cfl·Δx/(c + u) would be below both. First step from the CFL limit
/// (dt_initial above it), so dt is the bound itself to f32 rounding.
#[test]
fn time_step_bounds_are_separate() {
    let first_dt = |u: f64, cfl_adv: f64| {
        let text = format!(
            "[grid]\ncells = [16, 16]\nlower = [0.0, 0.0]\nupper = [1.0, 1.0]\n\
             [time]\nt_end = 1.0\ncfl = 0.5\ncfl_advection = {cfl_adv}\ndt_initial = 10.0\n\
             [[material]]\nname = \"gas\"\nrho0 = 1.0\neos = {{ kind = \"ideal_gas\", gamma = 1.4 }}\n\
             [[region]]\nmaterial = \"gas\"\nshape = \"all\"\ndensity = 1.0\npressure = 1.0\nvelocity = [{u}, 0.0]\n\
             [boundary]\nx_low = \"transmit\"\nx_high = \"transmit\"\ny_low = \"transmit\"\ny_high = \"transmit\"\n"
        );
        let (d, src) = ballista::deck::parse("dt", text, None).unwrap();
        let s = ballista::scene::Scene::build(d, &src).unwrap();
        let mut b = ballista::run::make_backend(&s, ballista::run::BackendChoice::Cpu).unwrap();
        b.advance_to(1.0, 1).dt
    };
    let (dx, c) = (1.0 / 16.0, 1.4f64.sqrt());
    let cases = [
        (0.5, 0.5, 0.5 * dx / c, "sound"),
        (5.0, 0.5, 0.5 * dx / 5.0, "advection"),
        (
            5.0,
            0.25,
            0.25 * dx / 5.0,
            "advection, cfl_advection = 0.25",
        ),
    ];
    for (u, cfl_adv, expect, what) in cases {
        let dt = first_dt(u, cfl_adv);
        println!(
            "u = {u}: dt = {dt:.6e}, {what} bound {expect:.6e}, combined {:.6e}",
            0.5 * dx / (c + u)
        );
        assert!(
            (dt / expect - 1.0).abs() < 1e-6,
            "u = {u}: dt {dt} against the {what} bound {expect}"
        );
    }
}

/// Toro's strong-shock tests 3–5 (pressure ratio 1e5; two colliding shocks; test 3 in a frame
/// moving at 19.6, where the cold gas moves faster than its sound speed, so the advective
/// bound of the time step acts) stay finite and within 3× of the L1 errors measured at 400
/// cells with the separate time-step bounds (density 0.0234 / 0.0880 / 0.0108, velocity
/// 0.093 / 0.058 / 0.099).
#[test]
fn toro_strong_shock_tests_stay_stable_and_accurate() {
    for (deck, l1_rho, l1_u) in [
        ("toro_3.toml", 0.0234, 0.093),
        ("toro_4.toml", 0.0880, 0.058),
        ("toro_5.toml", 0.0108, 0.099),
    ] {
        let (_, r) = run_cpu(deck, &[]);
        let (e_rho, e_u) = (
            result(&r, "riemann", "l1_density"),
            result(&r, "riemann", "l1_velocity"),
        );
        println!(
            "{deck}: {} steps, L1 density {e_rho:.4}, velocity {e_u:.4}, run time {:.3} s",
            r.steps, r.wall_s
        );
        assert_eq!(r.summary["stop_reason"], "t_end", "{deck}");
        assert!(
            e_rho <= 3.0 * l1_rho && e_u <= 3.0 * l1_u,
            "{deck}: L1 density {e_rho}, velocity {e_u}"
        );
    }
}
