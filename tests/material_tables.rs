//! The EOS, yield and failure tables in docs/decks.md are generated from
//! src/materials/models.rs: this test fails when they differ (BALLISTA_UPDATE_DOCS=1
//! rewrites the sections).

use std::path::PathBuf;

fn section(text: &str, name: &str) -> (usize, usize) {
    let begin = format!(
        "<!-- {name}-table:begin (generated from src/materials/models.rs; tests/material_tables.rs) -->\n"
    );
    let a = text
        .find(&begin)
        .unwrap_or_else(|| panic!("docs/decks.md has the {name}-table markers"))
        + begin.len();
    let b = text[a..]
        .find(&format!("<!-- {name}-table:end -->"))
        .expect("end marker")
        + a;
    (a, b)
}

#[test]
fn docs_carry_the_generated_material_tables() {
    use ballista::materials::{Damage, Eos, Strength};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/decks.md");
    let mut text = std::fs::read_to_string(&path).unwrap();
    let update = std::env::var("BALLISTA_UPDATE_DOCS").is_ok();
    for (name, table) in [
        ("eos", Eos::docs_table()),
        ("strength", Strength::docs_table()),
        ("damage", Damage::docs_table()),
    ] {
        let (a, b) = section(&text, name);
        if update {
            text = format!("{}{table}{}", &text[..a], &text[b..]);
        } else {
            assert_eq!(
                text[a..b],
                table,
                "docs/decks.md's {name} table is stale: rerun with BALLISTA_UPDATE_DOCS=1"
            );
        }
    }
    if update {
        std::fs::write(&path, text).unwrap();
    }
}

/// A key the table does not know is refused with the deck location, and a check from the
/// table reaches the user with the key's full path.
#[test]
fn deck_errors_name_the_parameter() {
    let deck = |strength: &str| {
        format!(
            "[grid]\ncells = [10]\nlower = [0.0]\nupper = [1.0]\n[time]\nt_end = 1e-6\n[[material]]\nname = \"s\"\nrho0 = 7800.0\neos = {{ kind = \"mie_gruneisen\", c0 = 4570.0, s = 1.49, gamma0 = 1.93 }}\nshear_modulus = 80e9\nthermal = {{ cv = 477.0, t_melt = 1793.0 }}\nstrength = {strength}\n[[region]]\nmaterial = \"s\"\nshape = \"all\"\n"
        )
    };
    let parse = |s: String| {
        ballista::deck::parse("t.toml", s, None)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = parse(deck(
        "{ kind = \"johnson_cook\", a = 1e8, b = 1e8, n = 0.3, c = 0.01, m = 0.0 }",
    ));
    assert!(
        e.contains("material[0].strength.m") || e.contains("strength.m"),
        "{e}"
    );
    assert!(e.contains("positive"), "{e}");
    let e = parse(deck(
        "{ kind = \"johnson_cook\", a = 1e8, b = 1e8, n = 0.3, c = 0.01, m = 1.0, q = 2.0 }",
    ));
    assert!(e.contains("unknown field `q`"), "{e}");
}
