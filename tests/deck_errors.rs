//! Bad input gets a clear error naming file, line, key and what was expected — never a panic.

use ballista::deck::{self, DeckError};

const GOOD: &str = r#"
[grid]
cells = [10]
lower = [0.0]
upper = [1.0]

[time]
t_end = 1.0

[[material]]
name = "gas"
rho0 = 1.0
eos = { kind = "ideal_gas", gamma = 1.4 }

[[region]]
material = "gas"
shape = "all"
pressure = 1.0
"#;

fn parse(text: &str) -> Result<deck::Deck, DeckError> {
    deck::parse("test.toml", text.to_string(), None).map(|(d, _)| d)
}

fn err(text: &str) -> DeckError {
    match parse(text) {
        Ok(_) => panic!("deck accepted:\n{text}"),
        Err(e) => {
            println!("{e}");
            e
        }
    }
}

#[test]
fn good_deck_parses() {
    let d = parse(GOOD).unwrap();
    assert_eq!(d.grid.cells[0], 10);
    assert_eq!(d.materials[0].name, "gas");
}

#[test]
fn unknown_key_names_line_and_key() {
    let e = err(&GOOD.replace("t_end = 1.0", "t_end = 1.0\nt_ned = 2.0"));
    assert_eq!(e.file, "test.toml");
    assert_eq!(e.line, Some(9));
    assert!(e.message.contains("t_ned"), "{e}");
}

#[test]
fn wrong_type_is_reported() {
    let e = err(&GOOD.replace("t_end = 1.0", "t_end = \"soon\""));
    assert_eq!(e.line, Some(8));
    assert!(e.message.contains("expected a number"), "{e}");
}

#[test]
fn non_positive_density_is_rejected_with_its_line() {
    let e = err(&GOOD.replace("rho0 = 1.0", "rho0 = -1.0"));
    assert_eq!(e.key, "material.0.rho0");
    assert_eq!(e.line, Some(12));
    assert!(e.message.contains("positive"), "{e}");
}

#[test]
fn cfl_of_one_is_rejected() {
    let e = err(&GOOD.replace("t_end = 1.0", "t_end = 1.0\ncfl = 1.0"));
    assert_eq!(e.key, "time.cfl");
    assert_eq!(e.line, Some(9));
}

#[test]
fn empty_grid_is_rejected() {
    let e = err(&GOOD.replace("cells = [10]", "cells = []"));
    assert_eq!(e.key, "grid.cells");
    assert!(e.message.contains("empty"), "{e}");
    let e = err(&GOOD.replace("cells = [10]", "cells = [0]"));
    assert!(e.message.contains("≥ 1"), "{e}");
}

#[test]
fn unknown_material_and_library_entry_are_rejected() {
    let e = err(&GOOD.replace("material = \"gas\"", "material = \"steel\""));
    assert_eq!(e.key, "region.0.material");
    assert!(e.message.contains("unknown material"), "{e}");
    let e = err(&GOOD.replace("rho0 = 1.0", "library = \"unobtainium\""));
    assert_eq!(e.key, "material.0.library");
}

#[test]
fn wrong_boundary_and_shape_keys_are_rejected() {
    let e = err(&format!("{GOOD}\n[boundary]\nx_low = \"sticky\"\n"));
    assert_eq!(e.key, "boundary.x_low");
    let e = err(&GOOD.replace("shape = \"all\"", "shape = \"box\"\nradius = 1.0"));
    assert_eq!(e.key, "region.0.radius");
}

#[test]
fn pressure_without_energy_term_is_rejected() {
    // A bulk-modulus EOS has B = 0: a pressure cannot set its energy.
    let text = GOOD.replace(
        "eos = { kind = \"ideal_gas\", gamma = 1.4 }",
        "eos = { kind = \"polynomial\", c1 = 1.0e9 }",
    );
    let (d, src) = deck::parse("test.toml", text, None).unwrap();
    let e = ballista::scene::Scene::build(d, &src)
        .err()
        .expect("accepted");
    println!("{e}");
    assert_eq!(e.key, "region.0.pressure");
    assert_eq!(e.line, Some(18));
}

#[test]
fn set_overrides_values_and_rejects_nonsense() {
    let t = deck::apply_overrides(
        "t",
        GOOD,
        &["grid.cells=[40]".into(), "material.0.eos.gamma=1.67".into()],
    )
    .unwrap();
    let d = parse(&t).unwrap();
    assert_eq!(d.grid.cells[0], 40);
    assert!(
        matches!(d.materials[0].eos, ballista::materials::Eos::IdealGas { gamma } if (gamma - 1.67).abs() < 1e-12)
    );
    let e = deck::apply_overrides("t", GOOD, &["grid.cells".into()]).unwrap_err();
    assert!(e.message.contains("key.path=value"));
    let e = deck::apply_overrides("t", GOOD, &["material.3.rho0=2".into()]).unwrap_err();
    assert!(e.message.contains("out of range"), "{e}");
    // A choice key names its key and the accepted values.
    let t = deck::apply_overrides("t", GOOD, &["hydro.interface=\"plic\"".into()]).unwrap();
    let e = parse(&t).unwrap_err();
    assert!(
        e.key == "hydro.interface" && e.message.contains("\"youngs\" or \"donor\""),
        "{e}"
    );
}

#[test]
fn every_shipped_deck_parses() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("decks");
    let entries = ["verify", "ballistic"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap());
    for entry in entries {
        let p = entry.unwrap().path();
        if p.extension().map(|e| e == "toml").unwrap_or(false) {
            ballista::run::load_scene(&p, &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
    }
}

/// Values the f32 solver cannot hold are refused at the deck, not turned into inf at step 0.
#[test]
fn values_that_overflow_f32_are_refused() {
    let e = err(&GOOD.replace("pressure = 1.0", "pressure = 1.0\nvelocity = [1e39]"));
    assert!(e.message.contains("overflows f32"), "{e}");
    let e = err(&format!(
        "{GOOD}\n[boundary]\nx_low = {{ velocity = 1e308 }}\n"
    ));
    assert!(e.message.contains("overflows f32"), "{e}");
}

/// A region outside the grid fills nothing: an error naming the region.
#[test]
fn region_outside_the_grid_is_refused() {
    let text = format!(
        "{GOOD}\n[[region]]\nmaterial = \"gas\"\nshape = \"box\"\nlower = [2.0]\nupper = [3.0]\npressure = 2.0\n"
    );
    let (d, src) = deck::parse("test.toml", text, None).unwrap();
    let e = match ballista::scene::Scene::build(d, &src) {
        Ok(_) => panic!("region outside the grid accepted"),
        Err(e) => e,
    };
    println!("{e}");
    assert!(e.message.contains("fills no cell"), "{e}");
}

#[test]
fn non_reflecting_boundary_parses_and_bad_kind_is_named() {
    let d = parse(&format!(
        "{GOOD}\n[boundary]\nx_low = {{ kind = \"non_reflecting\", pressure = 1.0 }}\nx_high = \"non_reflecting\"\n"
    ))
    .unwrap();
    assert_eq!(
        d.boundaries[0],
        deck::Bc::NonReflecting { pressure_pa: 1.0 }
    );
    let e = err(&format!(
        "{GOOD}\n[boundary]\nx_low = {{ kind = \"absorbing\" }}\n"
    ));
    assert!(e.message.contains("non_reflecting"), "{e}");
}

#[test]
fn watchdog_fractions_out_of_order_are_rejected() {
    let text = GOOD.replace(
        "[time]",
        "[time]\ndt_watch_fraction = 1e-4\ndt_stop_fraction = 1e-3",
    );
    let e = err(&text);
    assert_eq!(e.key, "time.dt_watch_fraction");
    assert!(e.message.contains("dt_stop_fraction < dt_watch_fraction"));
}

/// A bad `--set` blames the `--set` and its argument, says what a value that is not a
/// number is, and never shows an internal type name.
#[test]
fn set_errors_blame_the_set() {
    let sod = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("decks/verify/sod.toml");
    let msg = |set: &str| -> String {
        match deck::load(&sod, &[set.to_string()]) {
            Ok(_) => panic!("--set {set} accepted"),
            Err(e) => e.to_string(),
        }
    };
    for (set, want) in [
        (
            "time.t_end=abc",
            "--set time.t_end=abc: invalid type: string \"abc\", expected a number",
        ),
        (
            "time.t_end=1e999",
            "--set time.t_end=1e999: `1e999` overflows a 64-bit float",
        ),
        (
            "time.cfl=0.5.1",
            "--set time.cfl=0.5.1: `0.5.1` is not a number",
        ),
        (
            "grid.cells=[10,",
            "--set grid.cells=[10,: `[10,` is not a TOML list",
        ),
        (
            "time=5",
            "--set time=5: invalid type: integer `5`, expected a table",
        ),
        (
            "hydro.q_linear=-1",
            "--set hydro.q_linear=-1: expected q_linear ≥ 0",
        ),
    ] {
        let m = msg(set);
        assert!(m.starts_with(want), "{m}");
        assert!(!m.contains("Raw") && !m.contains("sod.toml:"), "{m}");
    }
}

#[test]
fn advective_safety_factor_above_one_is_rejected() {
    let e = err(&GOOD.replace("t_end = 1.0", "t_end = 1.0\ncfl_advection = 1.5"));
    assert_eq!(e.key, "time.cfl_advection");
    assert_eq!(e.line, Some(9));
    assert!(e.message.contains("Courant"), "{e}");
}
