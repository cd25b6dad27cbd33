//! `ballista materials --import`: LS-DYNA cards written here, in four unit systems, against
//! their SI values worked out by hand; the entries read back as deck materials.

use approx::assert_relative_eq;
use ballista::materials::lsdyna::import;
use ballista::materials::{Eos, Strength};

/// AISI 4340 in g-cm-µs (fixed 10-column fields), the way a Dytran/LS-DYNA deck carries it.
/// By hand: ρ0 7.83 g/cm³ = 7830 kg/m³; 1 Mbar = 1e11 Pa, so G 0.77 → 77 GPa, A 7.92e-3 →
/// 792 MPa, B 5.1e-3 → 510 MPa, PC −0.02 → −2 GPa; EPSO 1e-6 /µs = 1 /s; CP 4.77e-6
/// (cm/µs)²/K = 4.77e-6 × 1e8 (m/s)²/K = 477 J/(kg K); C 0.4569 cm/µs = 4569 m/s. SPALL 1
/// (p ≥ PC) is Ballista's cut-off exactly.
const JC_G_CM_US: &str = "\
*KEYWORD
$ 4340 steel, Johnson-Cook with its Mie-Gruneisen EOS
*PART
steel plate
         1         1         1         1
*MAT_JOHNSON_COOK_TITLE
AISI 4340 steel
$      MID        RO         G         E        PR       DTF        VP    RATEOP
         1      7.83      0.77
$        A         B         N         C         M        TM        TR      EPSO
   7.92e-3    5.1e-3      0.26     0.014      1.03    1793.0     294.0    1.0e-6
$       CP        PC     SPALL        IT        D1        D2        D3        D4
   4.77e-6     -0.02       1.0       0.0      0.05      3.44     -2.12     0.002
$       D5      C2/P      EROD     EFMIN    NUMINT
      0.61
*EOS_GRUNEISEN
$    EOSID         C        S1        S2        S3     GAMAO         A        E0
         1    0.4569      1.49       0.0       0.0      2.17       0.0       0.0
$       V0
       1.0
*NODE
       1       0.0       0.0       0.0
*END
";

/// The same steel in kg-mm-ms, comma-separated free format, numbered keywords, no *PART.
/// kg/mm³ → 1e9 kg/m³ (7.83e-6 → 7830); GPa; mm/ms = m/s; 1/ms → 1e3 /s.
const JC_KG_MM_MS: &str = "\
*KEYWORD
*MAT_015
1, 7.83e-6, 77.0
0.792, 0.510, 0.26, 0.014, 1.03, 1793.0, 294.0, 1.0e-3
477.0, -2.0, 1.0, 0.0, 0.05, 3.44, -2.12, 0.002
0.61
*EOS_004
1, 4569.0, 1.49, 0.0, 0.0, 2.17
*END
";

#[test]
fn johnson_cook_with_gruneisen_converts_from_g_cm_us_as_worked_by_hand() {
    let imp = import(JC_G_CM_US, "steel.k", None, false).unwrap();
    assert_eq!(imp.units.name, "g-cm-us");
    assert!(imp.units_how.contains("inferred"), "{}", imp.units_how);
    assert!(imp.skipped.is_empty(), "{:?}", imp.skipped);
    assert_eq!(imp.entries.len(), 1);
    let e = &imp.entries[0];
    assert_eq!(e.name, "aisi_4340_steel");
    let lib = ballista::materials::library::parse_entries(&imp.to_toml("steel.k"), "t").unwrap();
    let (_, m) = &lib[0];
    assert_relative_eq!(m.rho0, 7830.0, max_relative = 1e-12);
    assert_relative_eq!(m.shear_modulus.unwrap(), 77e9, max_relative = 1e-12);
    assert_relative_eq!(m.p_cut.unwrap(), -2e9, max_relative = 1e-12);
    match &m.eos {
        ballista::materials::Eos::MieGruneisen { c0, s, gamma0 } => {
            assert_relative_eq!(*c0, 4569.0, max_relative = 1e-12);
            assert_eq!((*s, *gamma0), (1.49, 2.17));
        }
        other => panic!("expected Mie-Grüneisen, got {other:?}"),
    }
    match m.strength.as_ref().unwrap() {
        ballista::materials::Strength::JohnsonCook {
            a,
            b,
            n,
            c,
            m,
            eps_dot0,
        } => {
            assert_relative_eq!(*a, 792e6, max_relative = 1e-12);
            assert_relative_eq!(*b, 510e6, max_relative = 1e-12);
            assert_eq!((*n, *c, *m), (0.26, 0.014, 1.03));
            assert_relative_eq!(*eps_dot0, 1.0, max_relative = 1e-12);
        }
        other => panic!("expected Johnson-Cook, got {other:?}"),
    }
    let t = m.thermal.as_ref().unwrap();
    assert_relative_eq!(t.cv, 477.0, max_relative = 1e-12);
    assert_eq!((t.t_room, t.t_melt), (294.0, Some(1793.0)));
    let ballista::materials::Damage::JohnsonCook {
        d1,
        d2,
        d3,
        d4,
        d5,
        mode,
        ..
    } = m.damage.as_ref().unwrap();
    assert_eq!((*d1, *d2, *d3, *d4, *d5), (0.05, 3.44, -2.12, 0.002, 0.61));
    assert_eq!(mode, "discrete");
    assert!(
        m.source.contains("steel.k: *MAT_JOHNSON_COOK MID 1"),
        "{}",
        m.source
    );
    assert!(!m.provisional, "nothing was dropped: {}", m.source);
    // The *NODE card is not a material's, and is said so.
    assert!(
        imp.notes.iter().any(|n| n.contains("*NODE")),
        "{:?}",
        imp.notes
    );
}

#[test]
fn the_same_card_in_kg_mm_ms_free_format_gives_the_same_si_entry() {
    let a = import(JC_G_CM_US, "steel.k", None, false).unwrap();
    let b = import(JC_KG_MM_MS, "steel.k", None, false).unwrap();
    assert_eq!(b.units.name, "kg-mm-ms");
    assert_eq!(b.entries[0].name, "steel_mat_1");
    let la = ballista::materials::library::parse_entries(&a.to_toml("a"), "a").unwrap();
    let lb = ballista::materials::library::parse_entries(&b.to_toml("b"), "b").unwrap();
    let (ma, mb) = (&la[0].1, &lb[0].1);
    assert_eq!(ma.rho0, mb.rho0);
    assert_eq!(ma.shear_modulus, mb.shear_modulus);
    assert_eq!(ma.p_cut, mb.p_cut);
    assert_eq!(format!("{:?}", ma.eos), format!("{:?}", mb.eos));
    assert_eq!(format!("{:?}", ma.strength), format!("{:?}", mb.strength));
    assert_eq!(format!("{:?}", ma.damage), format!("{:?}", mb.damage));
    // Stated units that agree with the inferred ones.
    let c = import(JC_KG_MM_MS, "steel.k", Some("kg-mm-ms"), false).unwrap();
    assert_eq!(c.units_how, "(given)");
    // Given units that make the card no solid are refused, naming the value…
    let e = import(JC_KG_MM_MS, "steel.k", Some("kg-mm-us"), false).unwrap_err();
    assert!(
        e.contains("G of *MAT_JOHNSON_COOK MID 1 = 7.7e16 Pa"),
        "{e}"
    );
    // … unless the user vouches for them.
    let wrong = import(JC_KG_MM_MS, "steel.k", Some("kg-mm-us"), true).unwrap();
    let lw = ballista::materials::library::parse_entries(&wrong.to_toml("w"), "w").unwrap();
    assert_relative_eq!(lw[0].1.shear_modulus.unwrap(), 77e15, max_relative = 1e-12);
}

/// Aluminium in ton-mm-s: t/mm³ = 1e12 kg/m³ (2.7e-9 → 2700), MPa.
const EPH_TON_MM_S: &str = "\
*KEYWORD
*MAT_ELASTIC_PLASTIC_HYDRO_TITLE
Al 6061-T6 (EPH)
$      MID        RO         G      SIGY        EH        PC        FS     CHARL
         7    2.7e-9   26000.0     290.0     100.0   -1000.0       0.5
*EOS_LINEAR_POLYNOMIAL
$    EOSID        C0        C1        C2        C3        C4        C5        C6
         7       0.0   74000.0       0.0       0.0       2.0       0.0       0.0
*END
";

#[test]
fn elastic_plastic_hydro_with_polynomial_eos_converts_from_ton_mm_s() {
    let imp = import(EPH_TON_MM_S, "al.k", None, false).unwrap();
    assert_eq!(imp.units.name, "ton-mm-s");
    assert!(imp.skipped.is_empty(), "{:?}", imp.skipped);
    let lib = ballista::materials::library::parse_entries(&imp.to_toml("al.k"), "t").unwrap();
    let (name, m) = &lib[0];
    assert_eq!(name, "al_6061_t6_eph");
    assert_relative_eq!(m.rho0, 2700.0, max_relative = 1e-12);
    assert_relative_eq!(m.shear_modulus.unwrap(), 26e9, max_relative = 1e-12);
    assert_relative_eq!(m.p_cut.unwrap(), -1e9, max_relative = 1e-12);
    match &m.eos {
        ballista::materials::Eos::Polynomial { c0, c1, c4, .. } => {
            assert_eq!(*c0, 0.0);
            assert_relative_eq!(*c1, 74e9, max_relative = 1e-12);
            assert_eq!(*c4, 2.0);
        }
        other => panic!("expected polynomial, got {other:?}"),
    }
    match m.strength.as_ref().unwrap() {
        ballista::materials::Strength::ElasticPlastic {
            yield_stress,
            hardening,
        } => {
            assert_relative_eq!(*yield_stress, 290e6, max_relative = 1e-12);
            assert_relative_eq!(*hardening, 100e6, max_relative = 1e-12);
        }
        other => panic!("expected elastic-plastic, got {other:?}"),
    }
    // FS: failure at a plastic strain of 0.5 (D1 = FS, D2 = 0).
    let ballista::materials::Damage::JohnsonCook { d1, d2, mode, .. } = m.damage.as_ref().unwrap();
    assert_eq!((*d1, *d2, mode.as_str()), (0.5, 0.0, "discrete"));
}

/// OFHC copper, Steinberg-Guinan, units stated by *CONTROL_UNITS (mm, ms, kg: GPa).
/// By hand: B 2.83e-2 /GPa = 2.83e-11 /Pa; G'_T/G0 = −H; c_v = 3R/A = 3 × 8.314462618 /
/// 0.06355 kg/mol = 392.5 J/(kg K); F = 1e-3 has no Ballista equivalent: named, provisional.
const SG_CONTROL_UNITS: &str = "\
*KEYWORD
*CONTROL_UNITS
mm,ms,kg,k
*PART
copper
1,1,3,4
*MAT_STEINBERG
3, 8.93e-6, 47.7, 0.12, 36.0, 0.45, 0.0, 0.64
2.83e-2, 2.83e-2, 3.77e-4, 1.0e-3, 63.55, 1790.0, 2.02, 1.5
-1.2, 2.0
*EOS_GRUNEISEN
4, 3940.0, 1.489, 0.0, 0.0, 2.02
*END
";

#[test]
fn steinberg_with_control_units_converts_and_names_what_it_drops() {
    let imp = import(SG_CONTROL_UNITS, "cu.k", None, false).unwrap();
    assert_eq!(imp.units_how, "(from *CONTROL_UNITS)");
    let lib = ballista::materials::library::parse_entries(&imp.to_toml("cu.k"), "t").unwrap();
    let (name, m) = &lib[0];
    assert_eq!(name, "copper", "named from the *PART heading");
    assert_relative_eq!(m.rho0, 8930.0, max_relative = 1e-12);
    assert_relative_eq!(m.shear_modulus.unwrap(), 47.7e9, max_relative = 1e-12);
    assert_relative_eq!(m.p_cut.unwrap(), -1.2e9, max_relative = 1e-12);
    match m.strength.as_ref().unwrap() {
        ballista::materials::Strength::SteinbergGuinan {
            y0,
            y_max,
            beta,
            n,
            gp,
            gt,
            t_m0,
            gamma0,
            a,
            ..
        } => {
            assert_relative_eq!(*y0, 0.12e9, max_relative = 1e-12);
            assert_relative_eq!(*y_max, 0.64e9, max_relative = 1e-12);
            assert_eq!(
                (*beta, *n, *t_m0, *gamma0, *a),
                (36.0, 0.45, 1790.0, 2.02, 1.5)
            );
            assert_relative_eq!(*gp, 2.83e-11, max_relative = 1e-12);
            assert_eq!(*gt, -3.77e-4);
        }
        other => panic!("expected Steinberg-Guinan, got {other:?}"),
    }
    assert_relative_eq!(m.thermal.as_ref().unwrap().cv, 392.5, max_relative = 1e-3);
    assert!(m.provisional);
    assert!(m.source.contains("F = 1.0e-3"), "{}", m.source);
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("not imported: F = 1.0e-3")),
        "{:?}",
        imp.notes
    );
}

#[test]
fn what_cannot_be_imported_is_named() {
    // Density alone cannot tell g-cm-µs from g-cm-s.
    let bare = "*MAT_ELASTIC_PLASTIC_HYDRO\n1,7.83\n*EOS_LINEAR_POLYNOMIAL\n1\n";
    let e = import(bare, "x.k", None, false).unwrap_err();
    assert!(
        e.contains("g-cm-us") && e.contains("g-cm-s") && e.contains("--units"),
        "{e}"
    );
    // Celsius room temperature, another rate law, an unsupported card, a bad number.
    let celsius = JC_KG_MM_MS.replace("294.0", "20.0");
    let imp = import(&celsius, "x.k", None, false).unwrap();
    assert!(imp.entries.is_empty());
    assert!(
        imp.skipped[0].contains("looks like °C"),
        "{:?}",
        imp.skipped
    );
    let rateop = JC_KG_MM_MS.replace("1, 7.83e-6, 77.0", "1, 7.83e-6, 77.0, 0, 0, 0, 0, 3");
    let imp = import(&rateop, "x.k", None, false).unwrap();
    assert!(imp.skipped[0].contains("RATEOP = 3"), "{:?}", imp.skipped);
    // (Cards after *END are not read: these go before it.)
    let body = JC_KG_MM_MS.replace("*END\n", "");
    let other = format!("{body}*MAT_PLASTIC_KINEMATIC\n2, 7.8e-6, 200.0, 0.3\n");
    let imp = import(&other, "x.k", None, false).unwrap();
    assert_eq!(imp.entries.len(), 1);
    assert!(
        imp.skipped
            .iter()
            .any(|s| s.contains("*MAT_PLASTIC_KINEMATIC (id 2)")),
        "{:?}",
        imp.skipped
    );
    let bad = JC_KG_MM_MS.replace("0.792", "0.7x2");
    let e = import(&bad, "x.k", None, false).unwrap_err();
    assert!(e.contains("line 4") && e.contains("field A"), "{e}");
    // Two materials, two EOS, no *PART: which EOS is whose is not guessed.
    let two = format!(
        "{body}*MAT_015\n2, 7.83e-6, 77.0\n0.792, 0.510, 0.26, 0.014, 1.03, 1793.0, 294.0, 1.0e-3\n*EOS_004\n5, 4569.0, 1.49\n"
    );
    let imp = import(&two, "x.k", None, false).unwrap();
    assert_eq!(imp.entries.len(), 1, "MID 1 pairs with EOSID 1 by id");
    assert!(imp
        .skipped
        .iter()
        .any(|s| s.contains("MID 2") && s.contains("*PART")));
    // An EOS term Ballista's linear Hugoniot lacks is named and the entry marked.
    let s2 = JC_G_CM_US.replace("      1.49       0.0", "      1.49       0.5");
    let imp = import(&s2, "x.k", None, false).unwrap();
    assert!(
        imp.entries[0].toml.contains("S2 = 0.5"),
        "{}",
        imp.entries[0].toml
    );
    assert!(imp.entries[0].toml.contains("provisional = true"));
    // SPALL 2 (the default: spall on the principal stress) is approximated, and said so.
    let spall2 = JC_KG_MM_MS.replace("477.0, -2.0, 1.0", "477.0, -2.0, 2.0");
    let imp = import(&spall2, "x.k", None, false).unwrap();
    assert!(
        imp.entries[0].toml.contains("SPALL = 2"),
        "{}",
        imp.entries[0].toml
    );
    // A negative A is a load curve; another failure model's D's are not Johnson-Cook's.
    let curve = JC_KG_MM_MS.replace("0.792, 0.510", "-7, 0.510");
    let imp = import(&curve, "x.k", None, true).unwrap();
    assert!(imp.skipped[0].contains("load curve"), "{:?}", imp.skipped);
    let cl = JC_KG_MM_MS.replace("\n0.61\n", "\n0.61, 0, 0, 0, 0, 0, 0, 1\n");
    let imp = import(&cl, "x.k", None, false).unwrap();
    assert!(imp.skipped[0].contains("DMODEL = 1"), "{:?}", imp.skipped);
    // Fortran exponents without their letter; a tab in fixed columns is refused.
    let fortran = JC_G_CM_US.replace("   7.92e-3    5.1e-3", "    7.92-3     5.1-3");
    let imp = import(&fortran, "x.k", None, false).unwrap();
    assert_eq!(
        imp.entries[0].toml,
        import(JC_G_CM_US, "x.k", None, false).unwrap().entries[0].toml
    );
    let tab = JC_G_CM_US.replace("         1      7.83      0.77", "1\t7.83\t0.77");
    assert!(import(&tab, "x.k", None, false)
        .unwrap_err()
        .contains("tab"));
}

#[test]
fn imported_entries_are_deck_materials_through_material_libraries() {
    let dir = std::env::temp_dir().join(format!("ballista_import_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let imp = import(JC_G_CM_US, "steel.k", None, false).unwrap();
    std::fs::write(dir.join("imported.toml"), imp.to_toml("steel.k")).unwrap();
    let deck = r#"
title = "imported steel"
material_libraries = ["imported.toml"]
[grid]
cells = [50]
lower = [0.0]
upper = [0.01]
[time]
t_end = 1.0e-7
[[material]]
name = "steel"
library = "aisi_4340_steel"
[[region]]
material = "steel"
shape = "all"
"#;
    let d = match ballista::deck::parse("d.toml", deck.to_string(), Some(dir.clone())) {
        Ok((d, _)) => d,
        Err(e) => panic!("{e}"),
    };
    let m = &d.materials[0];
    assert_relative_eq!(m.rho0_kg_m3, 7830.0, max_relative = 1e-12);
    assert_eq!(m.p_cut_pa, -2e9);
    assert!(matches!(m.eos, Eos::MieGruneisen { .. }));
    let s = m.solid.as_ref().unwrap();
    assert!(matches!(s.strength, Strength::JohnsonCook { a, .. } if (a - 792e6).abs() < 1e-3));
    assert!(s.damage.as_ref().unwrap().discrete());
    // A missing library file is a deck error naming the key.
    let Err(e) = ballista::deck::parse(
        "d.toml",
        deck.replace("imported.toml", "missing.toml"),
        Some(dir.clone()),
    ) else {
        panic!("a missing library file must be refused");
    };
    assert!(format!("{e}").contains("material_libraries"), "{e}");
    // *MAT_ELASTIC_PLASTIC_HYDRO has no specific heat: the import says so and the deck adds
    // it over the entry.
    let eph = import(EPH_TON_MM_S, "al.k", None, false).unwrap();
    assert!(
        eph.notes.iter().any(|n| n.contains("thermal = { cv")),
        "{:?}",
        eph.notes
    );
    std::fs::write(dir.join("al.toml"), eph.to_toml("al.k")).unwrap();
    let al = deck.replace("imported.toml", "al.toml").replace(
        "library = \"aisi_4340_steel\"",
        "library = \"al_6061_t6_eph\"\nthermal = { cv = 896.0 }",
    );
    let d = match ballista::deck::parse("d.toml", al, Some(dir.clone())) {
        Ok((d, _)) => d,
        Err(e) => panic!("{e}"),
    };
    let s = d.materials[0].solid.as_ref().unwrap();
    assert_eq!(s.cv, 896.0);
    assert!(
        matches!(s.strength, Strength::ElasticPlastic { yield_stress, .. } if (yield_stress - 290e6).abs() < 1e-3)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_import_command_writes_the_entries_names_what_is_missing_and_keeps_a_file() {
    let dir = std::env::temp_dir().join(format!("ballista_import_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let card = dir.join("al.k");
    std::fs::write(&card, EPH_TON_MM_S).unwrap();
    let out = dir.join("lib.toml");
    let run = |extra: &[&str]| {
        let mut args = vec!["materials", "--import", card.to_str().unwrap()];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_ballista"))
            .args(&args)
            .output()
            .unwrap()
    };
    let o = run(&["--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("wrote 1 entry (al_6061_t6_eph)"), "{err}");
    // What a deck would still be told (no specific heat on *MAT_010) is said at import.
    assert!(
        err.contains("entry al_6061_t6_eph: a deck naming it must add thermal"),
        "{err}"
    );
    let lib = std::fs::read_to_string(&out).unwrap();
    assert!(
        lib.contains("[al_6061_t6_eph]") && lib.contains("units ton-mm-s"),
        "{lib}"
    );
    // An existing file is kept unless --force.
    let o = run(&["--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), lib);
    // A card it cannot import: the rest is still written, the exit status says so.
    let mixed = format!(
        "{}*MAT_PLASTIC_KINEMATIC\n2, 7.8e-9, 2.0e5, 0.3\n",
        EPH_TON_MM_S.replace("*END\n", "")
    );
    std::fs::write(&card, mixed).unwrap();
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("[al_6061_t6_eph]"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("1 entry written, 1 card(s) not imported"));
    std::fs::remove_dir_all(&dir).ok();
}
