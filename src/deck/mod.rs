//! Input decks: TOML in SI units. Parsing (serde, unknown keys rejected), `--set` overrides,
//! and validation that names the file, line and key of every problem. Every key is
//! documented in `docs/decks.md`.

pub mod ballistic;
pub mod boundary;
pub mod diagnostics;
pub mod grid;
pub mod hydro;
pub mod material;
pub mod output;
pub mod region;
pub mod schema;
pub mod time;

use std::fmt;
use std::path::{Path, PathBuf};

pub use schema::*;

/// A problem in a deck: where it is and what was expected.
#[derive(Debug, Clone)]
pub struct DeckError {
    pub file: String,
    pub line: Option<usize>,
    pub key: String,
    pub message: String,
}

impl fmt::Display for DeckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.file == "--set" {
            return write!(f, "--set {}: {}", self.key, self.message);
        }
        match self.line {
            Some(l) => write!(f, "{}:{}: ", self.file, l)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.key.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "key `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for DeckError {}

/// A deck's text together with its name, for locating keys.
pub struct Source {
    pub file: String,
    pub text: String,
    doc: Option<toml_edit::ImDocument<String>>,
}

impl Source {
    pub fn new(file: &str, text: String) -> Self {
        let doc = toml_edit::ImDocument::parse(text.clone()).ok();
        Source {
            file: file.to_string(),
            text,
            doc,
        }
    }

    fn line_of(&self, byte: usize) -> usize {
        self.text[..byte.min(self.text.len())].matches('\n').count() + 1
    }

    /// Line of a dotted key path (`region.2.velocity`); falls back to the deepest parent found.
    pub fn line_of_key(&self, path: &str) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let mut cur: Option<&dyn toml_edit::TableLike> = Some(doc.as_table());
        let mut cur_item: Option<&toml_edit::Item> = None;
        let mut best = None;
        for part in path.split('.') {
            if let Ok(idx) = part.parse::<usize>() {
                match cur_item {
                    Some(toml_edit::Item::ArrayOfTables(a)) => {
                        let Some(t) = a.get(idx) else { break };
                        if let Some(s) = t.span() {
                            best = Some(self.line_of(s.start));
                        }
                        cur = Some(t);
                        cur_item = None;
                    }
                    Some(toml_edit::Item::Value(toml_edit::Value::Array(arr))) => {
                        if let Some(s) = arr.get(idx).and_then(|v| v.span()) {
                            best = Some(self.line_of(s.start));
                        }
                        break;
                    }
                    _ => break,
                }
            } else {
                let Some(t) = cur else { break };
                if let Some(s) = t.key(part).and_then(|k| k.span()) {
                    best = Some(self.line_of(s.start));
                }
                let Some(it) = t.get(part) else { break };
                cur_item = Some(it);
                cur = it.as_table_like();
            }
        }
        best
    }

    pub fn error(&self, key: &str, message: impl Into<String>) -> DeckError {
        DeckError {
            file: self.file.clone(),
            line: self.line_of_key(key),
            key: key.to_string(),
            message: message.into(),
        }
    }
}

/// Apply `key.path=value` overrides to the deck text. Values are TOML (`0.05`, `[400]`,
/// `"wall"`); a bare word that is not valid TOML is taken as a string.
pub fn apply_overrides(file: &str, text: &str, sets: &[String]) -> Result<String, DeckError> {
    if sets.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: toml_edit::DocumentMut =
        text.parse().map_err(|e: toml_edit::TomlError| DeckError {
            file: file.to_string(),
            line: e.span().map(|s| text[..s.start].matches('\n').count() + 1),
            key: String::new(),
            message: e.message().to_string(),
        })?;
    for set in sets {
        let err = |m: String| DeckError {
            file: "--set".into(),
            line: None,
            key: set.clone(),
            message: m,
        };
        let (path, value) = set
            .split_once('=')
            .ok_or_else(|| err("expected key.path=value".into()))?;
        let value = set_value(value.trim()).map_err(err)?;
        let parts: Vec<&str> = path.trim().split('.').collect();
        let mut item: &mut toml_edit::Item = doc.as_item_mut();
        for (n, part) in parts.iter().enumerate() {
            let last = n + 1 == parts.len();
            if let Ok(idx) = part.parse::<usize>() {
                match item {
                    toml_edit::Item::ArrayOfTables(a) => {
                        let len = a.len();
                        match a.get_mut(idx) {
                            Some(t) => {
                                // Continue inside the element table.
                                let rest: Vec<&str> = parts[n + 1..].to_vec();
                                set_in_table(t, &rest, value.clone()).map_err(err)?;
                                break;
                            }
                            None => {
                                return Err(err(format!(
                                    "index {idx} out of range (there are {len})"
                                )))
                            }
                        }
                    }
                    toml_edit::Item::Value(toml_edit::Value::Array(arr)) if last => {
                        let len = arr.len();
                        match arr.get_mut(idx) {
                            Some(v) => {
                                *v = value.clone();
                                break;
                            }
                            None => {
                                return Err(err(format!(
                                    "index {idx} out of range (there are {len})"
                                )))
                            }
                        }
                    }
                    _ => {
                        return Err(err(format!(
                            "`{part}` indexes something that is not a list"
                        )))
                    }
                }
            } else if last {
                match item.as_table_like_mut() {
                    Some(t) => {
                        t.insert(part, toml_edit::Item::Value(value.clone()));
                    }
                    None => return Err(err(format!("`{part}`'s parent is not a table"))),
                }
            } else {
                let t = item
                    .as_table_like_mut()
                    .ok_or_else(|| err(format!("`{part}`'s parent is not a table")))?;
                if t.get(part).is_none() {
                    t.insert(part, toml_edit::Item::Table(toml_edit::Table::new()));
                }
                item = t.get_mut(part).unwrap();
            }
        }
    }
    Ok(doc.to_string())
}

/// The TOML value of a `--set`: TOML if it parses (`0.05`, `[400]`, `"wall"`), a bare word
/// as a string (`wall`); what looks like a number, a list or a table but does not parse is
/// an error that says so (`1e999` overflows; `[10,` is not a list).
fn set_value(v: &str) -> Result<toml_edit::Value, String> {
    if let Ok(x) = v.parse::<toml_edit::Value>() {
        return Ok(x);
    }
    let numeric = v.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c));
    if numeric {
        return Err(match v.parse::<f64>() {
            Ok(x) if x.is_infinite() => {
                format!("`{v}` overflows a 64-bit float (largest ≈ 1.8e308)")
            }
            Ok(x) => format!(
                "`{v}` reads as {x:e} but is not a TOML number (write it as 1.0e-3, 400 or -2.5)"
            ),
            Err(_) => format!("`{v}` is not a number"),
        });
    }
    if v.starts_with(['[', '{', '"', '\'']) {
        let e = v
            .parse::<toml_edit::Value>()
            .err()
            .map(|e| e.message().trim().replace('\n', "; "));
        return Err(format!(
            "`{v}` is not a TOML {}: {}",
            if v.starts_with('[') {
                "list"
            } else if v.starts_with('{') {
                "inline table"
            } else {
                "string"
            },
            e.unwrap_or_default()
        ));
    }
    Ok(toml_edit::Value::from(v))
}

/// Serde's words for people: no internal type names (`TimeRaw`, `Eos`), plain names for
/// the TOML kinds expected.
pub fn humanize(message: &str) -> String {
    let mut m = message.to_string();
    // "expected struct TimeRaw", "expected internally tagged enum Eos"
    for (pat, with) in [
        (
            "expected internally tagged enum ",
            "expected a table with its `kind`",
        ),
        ("expected struct ", "expected a table"),
        ("expected enum ", "expected one of its names"),
    ] {
        while let Some(a) = m.find(pat) {
            let rest = &m[a + pat.len()..];
            let end = rest
                .find(|c: char| !c.is_alphanumeric() && c != '_')
                .unwrap_or(rest.len());
            m = format!("{}{with}{}", &m[..a], &rest[end..]);
        }
    }
    m.replace("expected f64", "expected a number")
        .replace("expected i64", "expected an integer")
        .replace("expected u32", "expected a whole number")
        .replace("expected usize", "expected a whole number")
        .replace("expected a sequence", "expected a list [..]")
        .replace("expected a boolean", "expected true or false")
}

fn set_in_table(
    t: &mut toml_edit::Table,
    rest: &[&str],
    value: toml_edit::Value,
) -> Result<(), String> {
    if rest.is_empty() {
        return Err("a whole table cannot be replaced".into());
    }
    let mut tl: &mut dyn toml_edit::TableLike = t;
    for (n, part) in rest.iter().enumerate() {
        if n + 1 == rest.len() {
            tl.insert(part, toml_edit::Item::Value(value));
            return Ok(());
        }
        if tl.get(part).is_none() {
            tl.insert(part, toml_edit::Item::Table(toml_edit::Table::new()));
        }
        tl = tl
            .get_mut(part)
            .and_then(|i| i.as_table_like_mut())
            .ok_or_else(|| format!("`{part}` is not a table"))?;
    }
    Ok(())
}

/// Read, override, parse and validate a deck file.
pub fn load(path: &Path, sets: &[String]) -> Result<(Deck, Source), DeckError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| DeckError {
        file: file.clone(),
        line: None,
        key: String::new(),
        message: format!("cannot read deck: {e}"),
    })?;
    let text = apply_overrides(&file, &text, sets)?;
    parse(&file, text.clone(), path.parent().map(Path::to_path_buf))
        .map_err(|e| blame_set(e, sets, &text))
}

/// An error at a key that a `--set` gave (or on the line it wrote) is the `--set`'s: say
/// so, with its argument, instead of a line of the rewritten deck `text`.
pub fn blame_set(e: DeckError, sets: &[String], text: &str) -> DeckError {
    if sets.is_empty() {
        return e;
    }
    let src = Source::new(&e.file, text.to_string());
    for set in sets {
        let Some((key, _)) = set.split_once('=') else {
            continue;
        };
        let key = key.trim();
        let by_key = !e.key.is_empty() && (e.key == key || e.key.starts_with(&format!("{key}.")));
        let by_line = e.line.is_some() && src.line_of_key(key) == e.line;
        if by_key || by_line {
            return DeckError {
                file: "--set".into(),
                line: None,
                key: set.clone(),
                message: e.message,
            };
        }
    }
    e
}

/// Parse and validate deck text (`dir` is where `materials.toml` is looked up from).
pub fn parse(file: &str, text: String, dir: Option<PathBuf>) -> Result<(Deck, Source), DeckError> {
    let src = Source::new(file, text);
    let raw: DeckFile = toml::from_str(&src.text).map_err(|e| {
        let line = e.span().map(|s| src.line_of(s.start));
        DeckError {
            file: file.to_string(),
            line,
            key: String::new(),
            message: humanize(e.message().trim()),
        }
    })?;
    let deck = schema::validate(raw, &src, dir.as_deref())?;
    Ok((deck, src))
}
