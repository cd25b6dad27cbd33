//! Studies: many runs of one deck. The sweep engine (this file) runs a deck for a list of
//! `--set` variants, each in its own sub-directory as a separate `ballista run` process,
//! several at once where the cores allow; it skips a variant whose `summary.json` is
//! already there for the same settings (unless forced), shows one progress bar over the
//! whole study, and writes every variant's settings and summary numbers to `study.csv` and
//! `study.json`. `converge`, `limit` and `rate` are studies built on it.

pub mod converge;
pub mod limit;
pub mod rate;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use serde_json::{json, Value};

use crate::run::BackendChoice;

/// One run of a study: a name (its sub-directory) and the `--set` overrides it adds to the
/// study's own.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: String,
    pub sets: Vec<String>,
}

impl Variant {
    /// A variant named after its index and settings, e.g. `02_velocity_950`.
    pub fn new(index: usize, sets: Vec<String>) -> Variant {
        let mut name = format!("{index:02}");
        for s in &sets {
            let (k, v) = s.split_once('=').unwrap_or((s.as_str(), ""));
            let key = k.rsplit('.').next().unwrap_or(k);
            name.push('_');
            name.push_str(&slug(&format!("{key}_{v}")));
        }
        Variant { name, sets }
    }
}

/// A file-name-safe form of a setting: letters, digits, '.', '-' kept, runs of anything
/// else become one '_', and list commas become 'x' (`[120,480]` → `_120x480_`, trimmed).
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for ch in s.chars() {
        let c = match ch {
            ',' => 'x',
            c if c.is_ascii_alphanumeric() || c == '.' || c == '-' => c,
            _ => '_',
        };
        if c == '_' && out.ends_with('_') {
            continue;
        }
        out.push(c);
    }
    out.trim_matches('_').to_string()
}

/// Split `a,b,[1,2],"x,y"` at the commas outside brackets and quotes.
pub fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for ch in s.chars() {
        match ch {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim().to_string());
    }
    out
}

/// The variants of `--vary KEY=V1,V2,…` options: every combination (a grid), in order.
pub fn grid_variants(varies: &[String]) -> Result<Vec<Vec<String>>, String> {
    let mut combos: Vec<Vec<String>> = vec![Vec::new()];
    for v in varies {
        let (key, vals) = v
            .split_once('=')
            .ok_or_else(|| format!("--vary {v}: expected KEY=V1,V2,…"))?;
        let vals = split_values(vals);
        if vals.is_empty() {
            return Err(format!("--vary {v}: no values after '='"));
        }
        let mut next = Vec::new();
        for c in &combos {
            for x in &vals {
                let mut c = c.clone();
                c.push(format!("{}={x}", key.trim()));
                next.push(c);
            }
        }
        combos = next;
    }
    Ok(combos)
}

/// How a study runs its variants.
#[derive(Clone, Debug)]
pub struct Runner {
    /// The `ballista` executable that runs each variant.
    pub exe: PathBuf,
    pub deck: PathBuf,
    /// Overrides common to every variant.
    pub base_sets: Vec<String>,
    pub backend: BackendChoice,
    /// Runs at once, and CPU threads each.
    pub jobs: usize,
    pub threads: usize,
    /// Run again even where a summary exists.
    pub force: bool,
    pub out: PathBuf,
    pub progress: bool,
}

/// What one variant gave.
#[derive(Clone, Debug)]
pub struct Record {
    pub variant: Variant,
    pub dir: PathBuf,
    /// `summary.json`, when the run finished.
    pub summary: Option<Value>,
    /// Why it did not, with the end of its log.
    pub error: Option<String>,
    /// Taken from an earlier study run.
    pub reused: bool,
}

impl Record {
    pub fn number(&self, key: &str) -> Option<f64> {
        self.summary.as_ref().and_then(|s| lookup(s, key)?.as_f64())
    }
}

/// A value by dotted path (`results.impact.plates.0.hole_diameter_m`).
pub fn lookup<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let mut cur = v;
    for part in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get(part)?,
            Value::Array(a) => a.get(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Jobs and threads per job: on the CPU, as many runs at once as there are cores (one thread
/// each: independent runs scale better than threads in one run), unless asked otherwise; on
/// a GPU one run after another.
pub fn default_jobs(backend: BackendChoice, runs: usize, jobs: Option<usize>) -> (usize, usize) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let gpu = match backend {
        BackendChoice::Gpu => true,
        BackendChoice::Auto => crate::gpu::hardware_adapter_present(),
        _ => false,
    };
    let jobs = if gpu {
        1
    } else {
        jobs.unwrap_or(cores).clamp(1, runs.max(1))
    };
    (jobs, (cores / jobs).max(1))
}

/// The progress bar over a whole study (hidden without a terminal or with `progress` off;
/// then each finished run prints a line instead).
pub fn study_bar(total: usize, progress: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !progress || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(total as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

/// A line above the bar, or on stderr when the bar is hidden.
pub fn say(bar: &indicatif::ProgressBar, line: &str) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}

impl Runner {
    fn backend_name(&self) -> String {
        use clap::ValueEnum;
        self.backend
            .to_possible_value()
            .map_or("auto".into(), |p| p.get_name().to_string())
    }

    /// The settings a variant's run is made with, as recorded next to its summary: the deck
    /// (path and a hash of its text), the overrides, the backend, and the executable (its
    /// size and modification time: a rebuilt code, with its built-in material and bullet
    /// libraries, runs again).
    fn settings(&self, v: &Variant) -> Value {
        use std::hash::{Hash, Hasher};
        let mut sets = self.base_sets.clone();
        sets.extend(v.sets.iter().cloned());
        let mut h = std::collections::hash_map::DefaultHasher::new();
        std::fs::read(&self.deck).unwrap_or_default().hash(&mut h);
        let exe = std::fs::metadata(&self.exe).ok().map(|m| {
            let t = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            format!("{} bytes, modified {t} ns", m.len())
        });
        json!({
            "deck": self.deck.display().to_string(),
            "deck_hash": format!("{:016x}", h.finish()),
            "sets": sets,
            "backend": self.backend_name(),
            "version": env!("CARGO_PKG_VERSION"),
            "executable": exe,
        })
    }

    /// Run the variants (those with a matching summary are taken as they are), `jobs` at a
    /// time; the bar advances once per variant.
    pub fn run_all(&self, variants: &[Variant], bar: &indicatif::ProgressBar) -> Vec<Record> {
        let next = AtomicUsize::new(0);
        let results: Mutex<Vec<Option<Record>>> = Mutex::new(vec![None; variants.len()]);
        std::thread::scope(|s| {
            for _ in 0..self.jobs.min(variants.len()).max(1) {
                s.spawn(|| loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(v) = variants.get(k) else { break };
                    let r = self.run_one(v);
                    let line = match (&r.summary, &r.error) {
                        (Some(s), _) => format!(
                            "{}: {}{}",
                            v.name,
                            brief(s),
                            if r.reused {
                                " (from an earlier run)"
                            } else {
                                ""
                            }
                        ),
                        (None, Some(e)) => format!("{}: failed: {e}", v.name),
                        _ => v.name.clone(),
                    };
                    say(bar, &line);
                    bar.inc(1);
                    results.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(r);
                });
            }
        });
        results
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .into_iter()
            .flatten()
            .collect()
    }

    fn run_one(&self, v: &Variant) -> Record {
        let dir = self.out.join(&v.name);
        let settings = self.settings(v);
        let summary_path = dir.join("summary.json");
        let settings_path = dir.join("variant.json");
        let mut rec = Record {
            variant: v.clone(),
            dir: dir.clone(),
            summary: None,
            error: None,
            reused: false,
        };
        if !self.force {
            let same = std::fs::read_to_string(&settings_path)
                .ok()
                .and_then(|t| serde_json::from_str::<Value>(&t).ok())
                .is_some_and(|old| old == settings);
            if same {
                // A run that failed writes a summary too, with its error, and an interrupted
                // one stopped early: neither is a result.
                if let Some(s) = std::fs::read_to_string(&summary_path)
                    .ok()
                    .and_then(|t| serde_json::from_str::<Value>(&t).ok())
                    .filter(|s| s.get("error").is_none() && s["stop_reason"] != "interrupted")
                {
                    rec.summary = Some(s);
                    rec.reused = true;
                    return rec;
                }
            }
        }
        if let Err(e) = std::fs::create_dir_all(&dir) {
            rec.error = Some(format!("{}: {e}", dir.display()));
            return rec;
        }
        // A summary left by other settings must not be read as this run's.
        let _ = std::fs::remove_file(&summary_path);
        if let Err(e) = crate::output::write_json(&settings_path, &settings) {
            rec.error = Some(e);
            return rec;
        }
        let log_path = dir.join("run.log");
        let log = match std::fs::File::create(&log_path) {
            Ok(f) => f,
            Err(e) => {
                rec.error = Some(format!("{}: {e}", log_path.display()));
                return rec;
            }
        };
        let mut cmd = Command::new(&self.exe);
        cmd.arg("run")
            .arg(&self.deck)
            .arg("--out")
            .arg(&dir)
            .arg("--backend")
            .arg(self.backend_name())
            .arg("--quiet")
            // The runner decided this variant runs (again): its old outputs go.
            .arg("--force");
        for s in self.base_sets.iter().chain(&v.sets) {
            cmd.arg("--set").arg(s);
        }
        cmd.env("RAYON_NUM_THREADS", self.threads.to_string())
            .stdin(Stdio::null())
            .stdout(Stdio::from(match log.try_clone() {
                Ok(l) => l,
                Err(e) => {
                    rec.error = Some(format!("{}: {e}", log_path.display()));
                    return rec;
                }
            }))
            .stderr(Stdio::from(log));
        let t0 = Instant::now();
        match cmd.status() {
            Ok(st) if st.success() => {
                match std::fs::read_to_string(&summary_path)
                    .map_err(|e| e.to_string())
                    .and_then(|t| serde_json::from_str::<Value>(&t).map_err(|e| e.to_string()))
                {
                    Ok(s) => rec.summary = Some(s),
                    Err(e) => rec.error = Some(format!("no summary.json: {e}")),
                }
            }
            Ok(st) => {
                rec.error = Some(format!(
                    "`ballista run` exited with {st} after {:.1} s: {}",
                    t0.elapsed().as_secs_f64(),
                    log_tail(&log_path)
                ))
            }
            Err(e) => rec.error = Some(format!("cannot start {}: {e}", self.exe.display())),
        }
        rec
    }
}

/// The last error line of a run's log (or its last line).
fn log_tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines
        .iter()
        .rev()
        .find(|l| l.starts_with("error"))
        .or(lines.last())
        .map_or("(empty log)".into(), |l| l.to_string())
}

/// One line about a finished run: its verdict or stop reason, and its wall time.
pub fn brief(s: &Value) -> String {
    let wall = s.get("wall_s").and_then(Value::as_f64).unwrap_or(f64::NAN);
    let what = s
        .get("verdict")
        .and_then(Value::as_str)
        .map(str::to_string)
        .unwrap_or_else(|| {
            format!(
                "{} after {} steps",
                s.get("stop_reason").and_then(Value::as_str).unwrap_or("?"),
                s.get("steps").and_then(Value::as_u64).unwrap_or(0)
            )
        });
    format!("{what}, {wall:.1} s")
}

/// Scalars of a JSON tree by dotted path (lists of scalars joined by ';').
pub fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        Value::Array(a) if a.iter().any(|x| x.is_object() || x.is_array()) => {
            for (k, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}.{k}"), x, out);
            }
        }
        Value::Array(a) => {
            let s: Vec<String> = a
                .iter()
                .map(|x| x.as_str().map_or(x.to_string(), str::to_string))
                .collect();
            out.insert(prefix.to_string(), Value::String(s.join(";")));
        }
        _ => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

fn csv_field(v: &Value) -> String {
    let s = match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        x => x.to_string(),
    };
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// `study.csv` and `study.json` in the study's directory: one row per variant, its
/// settings (`set:KEY` columns) and every scalar of its summary.
pub fn write_study(
    out: &Path,
    deck: &Path,
    base_sets: &[String],
    records: &[Record],
) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut set_keys: Vec<String> = Vec::new();
    let mut keys = std::collections::BTreeSet::new();
    let mut rows = Vec::new();
    for r in records {
        let mut row = BTreeMap::new();
        for s in base_sets.iter().chain(&r.variant.sets) {
            let (k, v) = s.split_once('=').unwrap_or((s, ""));
            let col = format!("set:{}", k.trim());
            if !set_keys.contains(&col) {
                set_keys.push(col.clone());
            }
            row.insert(col, Value::String(v.trim().to_string()));
        }
        if let Some(s) = &r.summary {
            let mut flat = BTreeMap::new();
            flatten("", s, &mut flat);
            for (k, v) in flat {
                if k == "files" {
                    continue;
                }
                keys.insert(k.clone());
                row.insert(k, v);
            }
        }
        rows.push(row);
    }
    let mut csv = String::from("variant,status");
    for k in set_keys.iter().chain(keys.iter()) {
        csv.push(',');
        csv.push_str(&csv_field(&Value::String(k.clone())));
    }
    csv.push('\n');
    for (r, row) in records.iter().zip(&rows) {
        csv.push_str(&csv_field(&Value::String(r.variant.name.clone())));
        csv.push(',');
        csv.push_str(&csv_field(&Value::String(status(r))));
        for k in set_keys.iter().chain(keys.iter()) {
            csv.push(',');
            csv.push_str(&row.get(k).map(csv_field).unwrap_or_default());
        }
        csv.push('\n');
    }
    let csv_path = out.join("study.csv");
    std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let list: Vec<Value> = records
        .iter()
        .map(|r| {
            json!({
                "variant": r.variant.name,
                "sets": r.variant.sets,
                "dir": r.dir.display().to_string(),
                "status": status(r),
                "error": r.error,
                "summary": r.summary,
            })
        })
        .collect();
    crate::output::write_json(
        &out.join("study.json"),
        &json!({ "deck": deck.display().to_string(), "sets": base_sets, "runs": list }),
    )
}

fn status(r: &Record) -> String {
    match (&r.summary, r.reused) {
        (Some(_), true) => "reused".into(),
        (Some(_), false) => "ran".into(),
        _ => "failed".into(),
    }
}

/// The machine a study ran on, for the figures it reports.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}
