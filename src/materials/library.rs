//! The cited material library `decks/materials.toml` (compiled in, so every deck finds it).

use std::path::Path;

use super::raw::MaterialRaw;
use serde::Deserialize;

/// The library text, as shipped.
pub const LIBRARY_TOML: &str = include_str!("../../decks/materials.toml");

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct LibraryEntry {
    pub description: String,
    pub rho0: f64,
    pub eos: super::models::Eos,
    pub p_cut: Option<f64>,
    pub shear_modulus: Option<f64>,
    pub strength: Option<super::models::Strength>,
    pub thermal: Option<super::raw::ThermalRaw>,
    pub damage: Option<super::models::Damage>,
    pub source: String,
    /// True where a number is provisional (literature value not re-read, or a stand-in).
    #[serde(default)]
    pub provisional: bool,
}

/// A library file of the user's (a deck's `material_libraries`, e.g. the output of
/// `ballista materials --import`), searched before the shipped library.
#[derive(Debug, Clone)]
pub struct LibraryFile {
    pub path: String,
    pub entries: Vec<(String, LibraryEntry)>,
}

/// The entries of a library text; `origin` names it in errors.
pub fn parse_entries(text: &str, origin: &str) -> Result<Vec<(String, LibraryEntry)>, String> {
    let table: toml::Table = toml::from_str(text).map_err(|e| format!("{origin}: {e}"))?;
    let mut out = Vec::new();
    for (name, v) in table {
        let entry: LibraryEntry = v
            .try_into()
            .map_err(|e| format!("{origin}: entry \"{name}\": {e}"))?;
        out.push((name, entry));
    }
    Ok(out)
}

/// All entries of the shipped library.
pub fn entries() -> Result<Vec<(String, LibraryEntry)>, String> {
    parse_entries(LIBRARY_TOML, "decks/materials.toml")
}

/// Read a deck's library files (paths relative to the deck's directory).
pub fn load_files(paths: &[String], deck_dir: Option<&Path>) -> Result<Vec<LibraryFile>, String> {
    paths
        .iter()
        .map(|p| {
            let full = match deck_dir {
                Some(d) if Path::new(p).is_relative() => d.join(p),
                _ => Path::new(p).to_path_buf(),
            };
            let text = std::fs::read_to_string(&full)
                .map_err(|e| format!("cannot read material library {}: {e}", full.display()))?;
            Ok(LibraryFile {
                path: p.clone(),
                entries: parse_entries(&text, &full.display().to_string())?,
            })
        })
        .collect()
}

/// A library entry as a deck material (the deck's own keys are merged over it): from the
/// first of `extra` that has it, else from the shipped library.
pub fn lookup(name: &str, extra: &[LibraryFile]) -> Result<MaterialRaw, String> {
    let shipped = entries()?;
    let found = extra
        .iter()
        .flat_map(|f| f.entries.iter())
        .chain(shipped.iter())
        .find(|(n, _)| n == name);
    let Some((_, e)) = found else {
        let mut names: Vec<&str> = extra
            .iter()
            .flat_map(|f| f.entries.iter())
            .chain(shipped.iter())
            .map(|(n, _)| n.as_str())
            .collect();
        names.dedup();
        let files: Vec<&str> = extra.iter().map(|f| f.path.as_str()).collect();
        return Err(format!(
            "no material \"{name}\" in {}decks/materials.toml; expected one of {names:?}",
            files.iter().map(|f| format!("{f}, ")).collect::<String>()
        ));
    };
    Ok(MaterialRaw {
        name: name.to_string(),
        library: None,
        rho0: Some(e.rho0),
        eos: Some(e.eos.clone()),
        p_cut: e.p_cut,
        shear_modulus: e.shear_modulus,
        strength: e.strength.clone(),
        thermal: e.thermal.clone(),
        damage: e.damage.clone(),
        source: Some(format!(
            "{}{}",
            e.source,
            if e.provisional { " [provisional]" } else { "" }
        )),
    })
}

/// Deck keys override the library's.
pub fn merge(base: Option<MaterialRaw>, over: MaterialRaw) -> MaterialRaw {
    match base {
        None => over,
        Some(b) => MaterialRaw {
            name: over.name,
            library: None,
            rho0: over.rho0.or(b.rho0),
            eos: over.eos.or(b.eos),
            p_cut: over.p_cut.or(b.p_cut),
            source: over.source.or(b.source),
            shear_modulus: over.shear_modulus.or(b.shear_modulus),
            strength: over.strength.or(b.strength),
            thermal: over.thermal.or(b.thermal),
            damage: over.damage.or(b.damage),
        },
    }
}

/// A library entry for people: every parameter with its unit (SI, stresses in MPa or GPa).
pub fn describe(name: &str, e: &LibraryEntry) -> String {
    let gpa = |x: f64| format!("{} GPa", (x / 1e9 * 1e4).round() / 1e4);
    let mut s = format!("{name}: {}\n", e.description);
    s += &format!("  density      ρ0 = {} kg/m³\n", e.rho0);
    s += &format!("  EOS          {}\n", e.eos.describe());
    if let Some(p) = e.p_cut {
        s += &format!("  tension cut  p_min = {}\n", gpa(p));
    }
    if let Some(g) = e.shear_modulus {
        s += &format!("  shear        G = {}\n", gpa(g));
    }
    if let Some(st) = &e.strength {
        s += &format!("  strength     {}\n", st.describe());
    }
    if let Some(t) = &e.thermal {
        s += &format!(
            "  thermal      c_v = {} J/(kg K), T_room = {} K{}\n",
            t.cv,
            t.t_room,
            t.t_melt
                .map(|m| format!(", melt T_m = {m} K"))
                .unwrap_or_default()
        );
    }
    if let Some(d) = &e.damage {
        s += &format!("  failure      {}\n", d.describe());
    }
    s += &format!(
        "  source       {}{}\n",
        e.source,
        if e.provisional { " [provisional]" } else { "" }
    );
    s
}
