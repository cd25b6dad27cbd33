//! Checkpoint / restart: the whole state of a run, written so that a restarted run goes on
//! bit for bit as the uninterrupted one would (on the same backend and precision).
//!
//! A checkpoint is a directory `checkpoint_<step>` in the run's output directory:
//! - `checkpoint.json`: what a person (and the restart) needs to know first — format, code
//!   version, deck text (with its `--set`s applied), backend, precision, time, step;
//! - `state.bin`: every field array of the backend (both ping-pong copies, the scratch
//!   arrays, the booked fluxes and the control block) as named raw little-endian arrays,
//!   and the driver's state (outcome tracker, time-step watchdog, output bookkeeping) as
//!   MessagePack, which keeps every f64 (NaN and ±∞ included) exact;
//! - `history.csv`: the history up to the checkpoint (a restart continues it).
//!
//! It is written as `checkpoint_<step>.partial` and renamed when complete, so a run killed
//! while writing leaves no checkpoint that looks whole.
//!
//! The state is taken between step batches, never by cutting a step short, so writing
//! checkpoints does not change a run: a run with `checkpoint_every` is bitwise the run
//! without it.

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Version of the on-disk layout of `state.bin` and `checkpoint.json`.
pub const FORMAT: u32 = 1;
const MAGIC: &[u8; 16] = b"BALLISTA-CKPT-01";
/// Name of the driver's state among the arrays of `state.bin`.
pub const DRIVER: &str = "driver";
/// Deck tables a restart may change: they steer the run (when it ends, what it writes, when
/// it is decided), not the state it continues from.
pub const RESTART_MAY_CHANGE: &[&str] = &["output", "time", "stop"];

/// The version of this build: package version and commit (build.rs).
pub fn code_version() -> String {
    format!("{}+{}", env!("CARGO_PKG_VERSION"), env!("BALLISTA_COMMIT"))
}

/// What `checkpoint.json` holds.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct Meta {
    pub format: u32,
    pub code_version: String,
    /// The deck's file as given to the run, and its directory (where `materials.toml` is
    /// looked up).
    pub deck_file: String,
    pub deck_dir: Option<PathBuf>,
    /// The deck text the run used, `--set`s applied.
    pub deck_text: String,
    /// "cpu" or "gpu", and "f32" or "f64".
    pub backend: String,
    pub precision: String,
    pub adapter: String,
    pub t_s: f64,
    pub step: u64,
    /// Cells along x and y, materials.
    pub dims: [usize; 2],
    pub materials: usize,
    /// Bytes of `state.bin`.
    pub state_bytes: u64,
    /// Whose array layout `state.bin` holds when it is not `backend`'s: "cpu" for GPU blocks
    /// (`decomp`), whose checkpoint is the whole grid's in the CPU path's f32 layout, so
    /// that it continues on GPU blocks of any count (empty: `backend`'s own).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub arrays: String,
}

/// Named byte arrays, in a fixed order.
pub type Arrays = Vec<(String, Vec<u8>)>;

/// Write a checkpoint of `arrays` (the backend's) and `driver` (serialized driver state)
/// into `dir/checkpoint_<step>`, with a copy of `history` if it exists. Returns its path.
pub fn write(
    dir: &Path,
    meta: &Meta,
    arrays: &Arrays,
    driver: &[u8],
    history: Option<&Path>,
) -> Result<PathBuf, String> {
    let name = format!("checkpoint_{:08}", meta.step);
    let fin = dir.join(&name);
    let tmp = dir.join(format!("{name}.partial"));
    let e = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|x| e(&tmp, x))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|x| e(&tmp, x))?;
    let state = tmp.join("state.bin");
    let mut bytes = 0u64;
    {
        let file = std::fs::File::create(&state).map_err(|x| e(&state, x))?;
        let mut w = std::io::BufWriter::new(file);
        let mut put = |b: &[u8]| -> Result<(), String> {
            bytes += b.len() as u64;
            w.write_all(b).map_err(|x| e(&state, x))
        };
        put(MAGIC)?;
        for (key, data) in arrays
            .iter()
            .map(|(k, d)| (k.as_str(), d.as_slice()))
            .chain([(DRIVER, driver)])
        {
            put(&(key.len() as u32).to_le_bytes())?;
            put(key.as_bytes())?;
            put(&(data.len() as u64).to_le_bytes())?;
            put(data)?;
        }
        w.into_inner()
            .map_err(|x| format!("{}: {x}", state.display()))?
            .sync_all()
            .map_err(|x| e(&state, x))?;
    }
    let meta = Meta {
        state_bytes: bytes,
        ..meta.clone()
    };
    let json = serde_json::to_string_pretty(&meta).map_err(|x| x.to_string())? + "\n";
    let mp = tmp.join("checkpoint.json");
    std::fs::write(&mp, json).map_err(|x| e(&mp, x))?;
    if let Some(h) = history.filter(|h| h.exists()) {
        let hp = tmp.join("history.csv");
        std::fs::copy(h, &hp).map_err(|x| e(&hp, x))?;
    }
    if fin.exists() {
        std::fs::remove_dir_all(&fin).map_err(|x| e(&fin, x))?;
    }
    std::fs::rename(&tmp, &fin).map_err(|x| e(&fin, x))?;
    Ok(fin)
}

/// Read `checkpoint.json` of a checkpoint directory, refusing another format, and another
/// build unless `any_build` (then the difference is returned as a warning: the state loads,
/// but the continuation is the new build's arithmetic).
pub fn read_meta(ckpt: &Path, any_build: bool) -> Result<(Meta, Option<String>), String> {
    let mp = ckpt.join("checkpoint.json");
    if !mp.exists() {
        return Err(if ckpt.extension().is_some_and(|x| x == "partial") {
            format!(
                "{}: an incomplete checkpoint (the run stopped while writing it); use the one before",
                ckpt.display()
            )
        } else {
            format!("{}: not a checkpoint (no checkpoint.json)", ckpt.display())
        });
    }
    let text = std::fs::read_to_string(&mp).map_err(|e| format!("{}: {e}", mp.display()))?;
    let meta: Meta = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a checkpoint: {e}", mp.display()))?;
    if meta.format != FORMAT {
        return Err(format!(
            "{}: checkpoint format {} (this build reads format {FORMAT})",
            ckpt.display(),
            meta.format
        ));
    }
    let here = code_version();
    let mut warning = None;
    if meta.code_version != here {
        let why = format!(
            "{}: written by ballista {}, this is {here}",
            ckpt.display(),
            meta.code_version
        );
        if !any_build {
            return Err(format!(
                "{why}; a restart continues bit for bit only on the build that wrote it (run that build, rerun the deck, or accept the difference with --any-build)"
            ));
        }
        warning = Some(format!(
            "{why}: continued with this build's arithmetic (--any-build)"
        ));
    }
    Ok((meta, warning))
}

/// The arrays of `state.bin`, by name (the driver's state among them as `DRIVER`).
pub fn read_arrays(ckpt: &Path, meta: &Meta) -> Result<BTreeMap<String, Vec<u8>>, String> {
    let path = ckpt.join("state.bin");
    let bad = |why: &str| format!("{}: {why}", path.display());
    let mut data = Vec::new();
    std::fs::File::open(&path)
        .and_then(|mut f| f.read_to_end(&mut data))
        .map_err(|e| bad(&e.to_string()))?;
    if data.len() as u64 != meta.state_bytes {
        return Err(bad(&format!(
            "{} bytes, checkpoint.json says {} (truncated or replaced)",
            data.len(),
            meta.state_bytes
        )));
    }
    if !data.starts_with(MAGIC) {
        return Err(bad("not a ballista state file"));
    }
    let mut at = MAGIC.len();
    let mut take = |n: usize| -> Result<&[u8], String> {
        let s = data
            .get(at..at + n)
            .ok_or_else(|| bad("ends inside an array"))?;
        at += n;
        Ok(s)
    };
    let mut out = BTreeMap::new();
    while let Ok(len) = take(4) {
        let klen = u32::from_le_bytes(len.try_into().unwrap()) as usize;
        let key = String::from_utf8(take(klen)?.to_vec()).map_err(|_| bad("bad array name"))?;
        let n = u64::from_le_bytes(take(8)?.try_into().unwrap()) as usize;
        let v = take(n)?.to_vec();
        let last = key == DRIVER;
        out.insert(key, v);
        if last {
            break;
        }
    }
    if !out.contains_key(DRIVER) {
        return Err(bad("no driver state"));
    }
    Ok(out)
}

/// Keys (dotted) that differ between two deck texts outside the tables a restart may change.
pub fn deck_changes(old_text: &str, new_text: &str) -> Result<Vec<String>, String> {
    let parse = |t: &str| -> Result<toml::Table, String> {
        let mut v: toml::Table = toml::from_str(t).map_err(|e| e.message().to_string())?;
        for k in RESTART_MAY_CHANGE {
            v.remove(*k);
        }
        Ok(v)
    };
    let (a, b) = (parse(old_text)?, parse(new_text)?);
    let mut out = Vec::new();
    diff("", &toml::Value::Table(a), &toml::Value::Table(b), &mut out);
    Ok(out)
}

fn diff(path: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (toml::Value::Table(x), toml::Value::Table(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => diff(&join(k), p, q, out),
                    _ => out.push(join(k)),
                }
            }
        }
        (toml::Value::Array(x), toml::Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                diff(&join(&i.to_string()), p, q, out);
            }
        }
        _ if a == b => {}
        _ => out.push(path.to_string()),
    }
}

/// Checkpoints in `dir` (written by any run there), oldest first.
pub fn list(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("checkpoint_") && !n.ends_with(".partial"))
                && p.join("checkpoint.json").exists()
        })
        .collect();
    v.sort();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deck_changes_ignore_run_control_tables() {
        let a = "[grid]\ncells = [10, 20]\n[time]\nt_end = 1.0\n[output]\npng_times = [0.5]\n";
        let b =
            "[grid]\ncells = [10, 20]\n[time]\nt_end = 2.0\ncfl = 0.3\n[stop]\nenabled = false\n";
        assert!(deck_changes(a, b).unwrap().is_empty());
        let c = "[grid]\ncells = [10, 21]\nlower = [0, 0]\n[time]\nt_end = 1.0\n";
        assert_eq!(
            deck_changes(a, c).unwrap(),
            vec!["grid.cells.1", "grid.lower"]
        );
    }
}
