//! `ballista`: the command-line front end.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand};

use ballista::run::{self, BackendChoice, RunOptions};

#[derive(Parser)]
#[command(
    name = "ballista",
    version,
    about = "GPU-accelerated Eulerian hydrocode for ballistic impact"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a deck and write summary.json, history.csv, lineouts and PNG slices.
    ///
    /// Ctrl-C (SIGINT) or SIGTERM ends the run after the current step batch with a field
    /// dump, a checkpoint and summary.json (stop_reason "interrupted"), exit status 130; a
    /// second one ends it at once.
    Run(RunArgs),
    /// Run a deck on the CPU and on the GPU side by side and report their field differences.
    Check {
        deck: PathBuf,
        #[arg(long, default_value_t = 200)]
        steps: u64,
        #[arg(long = "set")]
        sets: Vec<String>,
    },
    /// Print the pass table of a deck's step: what each pass reads and writes, the range it
    /// runs over, and the traffic per cell (src/passes.rs).
    Passes {
        deck: PathBuf,
        #[arg(long = "set")]
        sets: Vec<String>,
    },
    /// Benchmarks on each backend: time to solution (the mini-app's bm_short), then the
    /// throughput of the hydro-only, strength and three-material cases (960² cells × 87
    /// steps by default).
    Bench {
        #[arg(long, default_value_t = 960)]
        size: usize,
        #[arg(long, default_value_t = 87)]
        steps: u64,
        /// Backends to measure (default: cpu and every GPU adapter found).
        #[arg(long, value_enum)]
        backend: Vec<BackendChoice>,
        /// Cases to run (default: all).
        #[arg(long, value_enum)]
        case: Vec<ballista::bench::Case>,
        /// Print a roofline table per backend and case: bytes and flops per cell-step of
        /// each pass, achieved bandwidth and flop rate, the limit and the share of it reached.
        #[arg(long)]
        roofline: bool,
    },
    /// Run a deck for a list of --set variants (a grid of --vary values, or --case lists),
    /// several at once, each in its own directory; writes study.csv and study.json.
    Sweep {
        deck: PathBuf,
        /// KEY=V1,V2,… (repeatable: every combination is run).
        #[arg(long)]
        vary: Vec<String>,
        /// One variant as 'KEY=V;KEY2=V2' (repeatable; instead of --vary).
        #[arg(long)]
        case: Vec<String>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Run a deck at a ladder of resolutions: observed orders, error against run time,
    /// Richardson estimates of the converged values.
    Converge {
        /// One or more decks (each gets its own study directory under --out).
        #[arg(required = true)]
        decks: Vec<PathBuf>,
        /// grid.cells=[..],[..],… (default: 1/4, 1/2, 1 and 2 times the deck's cells).
        #[arg(long)]
        vary: Option<String>,
        /// Also put the tables and the error-against-run-time plot into this markdown file.
        #[arg(long)]
        doc: Option<PathBuf>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Ballistic limit of a stack by bisection on impact speed, with a Lambert-Jonas fit.
    Limit {
        deck: PathBuf,
        #[arg(long, default_value = "projectile.0.velocity")]
        vary: String,
        /// LOW,HIGH [m/s]: a partial and a complete penetration.
        #[arg(long, default_value = "700,1100")]
        bracket: String,
        /// Stop when the bracket is this narrow [m/s].
        #[arg(long, default_value_t = 5.0)]
        tol: f64,
        /// Complete penetration: perforated (default), hole, witness:<m behind the plate>,
        /// part:<bullet part>.
        #[arg(long, default_value = "perforated")]
        criterion: String,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Rate a stack against every threat of a standard (EN 1063 BR1–BR7).
    Rate {
        deck: PathBuf,
        #[arg(long, default_value = "en1063")]
        standard: String,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// List the material library (or a library file's entries), or import LS-DYNA cards.
    Materials(MaterialsArgs),
    /// List the bullet library, with each part's mass from its outline.
    Bullets,
    /// List the GPU adapters wgpu can see.
    Adapters,
}

/// `ballista run`: a deck from its start, or a checkpoint continued.
#[derive(clap::Args)]
struct RunArgs {
    /// The deck (with --restart: optional, compared with the checkpoint's).
    #[arg(required_unless_present = "restart")]
    deck: Option<PathBuf>,
    /// Output directory (default: out/<deck name>; with --restart, the checkpoint's).
    #[arg(long)]
    out: Option<PathBuf>,
    /// auto (default): a hardware GPU if present, else the CPU; with --restart, the
    /// checkpoint's backend.
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
    /// Override a deck value: --set grid.cells=[400] (repeatable).
    #[arg(long = "set")]
    sets: Vec<String>,
    /// Continue from a checkpoint directory (OUT/checkpoint_<step>); --set may change
    /// [output], [time] and [stop] keys, e.g. a later time.t_end.
    #[arg(long)]
    restart: Option<PathBuf>,
    /// Continue a checkpoint written by another build (not bit for bit; a warning).
    #[arg(long, requires = "restart")]
    any_build: bool,
    /// Replace the outputs of a previous run in the output directory.
    #[arg(long)]
    force: bool,
    /// No progress bar or progress lines.
    #[arg(long)]
    quiet: bool,
    /// Print the whole summary (summary.json) on stdout instead of one line.
    #[arg(long)]
    json: bool,
    /// Without a terminal, a progress line every this many seconds.
    #[arg(long, default_value_t = ballista::progress::LOG_EVERY_S)]
    progress_every: f64,
    /// Cut the grid into blocks with halos: N (across the longer axis), Nx1 (N blocks
    /// along x), 1xN (along y) or AxB (A along x times B along y). Under mpirun (the `mpi`
    /// feature) one block per rank, N the rank count by default; without it the blocks
    /// step in this process. The results are the undivided run's, bit for bit (on the GPU
    /// the fields; the sums are added on the host). Blocks run on the CPU path unless
    /// --backend gpu puts each on a GPU (a rank's first hardware GPU, else any adapter).
    #[arg(long)]
    decomp: Option<String>,
    /// With --decomp: cut where each block gets about the same load (`load`: the tiles
    /// holding material at the start count fully, the others little) or the same number
    /// of tiles (`even`).
    #[arg(long, default_value = "load", value_parser = ["load", "even"])]
    split: String,
    /// With --decomp: every this many steps, recut where the slowest block took over 1.1
    /// times the mean since the last look (0: never). Default: 500 over several MPI ranks,
    /// never in one process (its blocks step in turn). Bitwise the same run. Runs whose
    /// whole state is at most 1 GiB (a recut shares it with every rank).
    #[arg(long)]
    rebalance_every: Option<u64>,
    /// With --rebalance-every: recut where the slowest block took over this times the
    /// mean (default 1.1; 0: at every look).
    #[arg(long)]
    rebalance_threshold: Option<f64>,
}

/// How many ranks an MPI launcher started, where one did (its environment).
fn launcher_ranks() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.parse().ok())
}

/// The decomposition asked for (`--decomp`, or the MPI ranks) and what carries it.
#[allow(clippy::type_complexity)]
fn decomposition(
    decomp: Option<&str>,
    even: bool,
    rebalance: (Option<u64>, Option<f64>),
) -> Result<
    (
        usize,
        Option<(ballista::decomp::Spec, Box<dyn ballista::decomp::Transport>)>,
    ),
    String,
> {
    use ballista::decomp::{Local, Spec};
    let spec = decomp.map(Spec::parse).transpose()?.map(|s| Spec {
        even,
        rebalance_every: rebalance.0,
        rebalance_threshold: rebalance.1,
        ..s
    });
    #[cfg(feature = "mpi")]
    if ballista::mpi_transport::launched() {
        use ballista::decomp::Transport;
        let m = ballista::mpi_transport::Mpi::init()?;
        let n = m.ranks();
        if n > 1 {
            if let Some(s) = spec.filter(|s| s.blocks != n) {
                return Err(format!(
                    "--decomp asks for {} blocks on {n} MPI ranks: one block per rank (leave out the count, or give {n})",
                    s.blocks
                ));
            }
            let grid = spec.and_then(|s| s.grid);
            let rank = m.rank();
            let spec = Spec {
                blocks: n,
                grid,
                even,
                rebalance_every: rebalance.0,
                rebalance_threshold: rebalance.1,
            };
            return Ok((rank, Some((spec, Box::new(m)))));
        }
    }
    #[cfg(not(feature = "mpi"))]
    if let Some(n) = launcher_ranks().filter(|&n| n > 1) {
        return Err(format!(
            "started by an MPI launcher on {n} ranks, but this build has no MPI: build with `cargo build --release --features mpi` (or run one process, with --decomp for blocks in it)"
        ));
    }
    let _ = launcher_ranks;
    Ok((
        0,
        spec.map(|s| (s, Box::new(Local) as Box<dyn ballista::decomp::Transport>)),
    ))
}

/// A rank other than 0 that cannot go on: stop every rank, so none waits for it.
fn worker_failed(e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    #[cfg(feature = "mpi")]
    ballista::mpi_transport::abort(2);
    #[allow(unreachable_code)]
    ExitCode::from(2)
}

fn run_main(a: RunArgs) -> ExitCode {
    let RunArgs {
        deck,
        out,
        backend,
        sets,
        restart,
        any_build,
        force,
        quiet,
        json,
        progress_every,
        decomp,
        split,
        rebalance_every,
        rebalance_threshold,
    } = a;
    if let Some(x) = rebalance_threshold.filter(|x| !x.is_finite() || *x < 0.0) {
        eprintln!("error: --rebalance-threshold {x}: give a ratio ≥ 0 (1.1: 10 % over the mean)");
        return ExitCode::from(2);
    }
    let rebalance = (rebalance_every, rebalance_threshold);
    if (rebalance.0.is_some() || rebalance.1.is_some())
        && decomp.is_none()
        && launcher_ranks().unwrap_or(1) < 2
    {
        eprintln!("error: --rebalance-every and --rebalance-threshold recut blocks: give --decomp (or run on several MPI ranks)");
        return ExitCode::from(2);
    }
    let (rank, mut split) = match decomposition(decomp.as_deref(), split == "even", rebalance) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // A GPU checkpoint continues on its GPU only, not on blocks; one of GPU blocks (the
    // whole grid in the CPU path's layout) on GPU blocks only.
    let meta = restart
        .as_ref()
        .and_then(|c| ballista::checkpoint::read_meta(c, true).ok())
        .map(|(m, _)| m);
    let gpu_checkpoint = meta
        .as_ref()
        .is_some_and(|m| split.is_some() && m.backend != "cpu" && m.arrays.is_empty());
    let blocks_checkpoint = meta
        .as_ref()
        .is_some_and(|m| split.is_none() && m.backend == "gpu" && !m.arrays.is_empty());
    let mut make = |s: &ballista::scene::Scene, c: BackendChoice| match split.take() {
        Some((spec, t)) => run::make_decomposed(s, c, spec, t),
        None => run::make_backend(s, c),
    };
    let loaded = match &restart {
        Some(ckpt) if gpu_checkpoint => Err(run::RunError::Restart(format!(
            "{}: written on the GPU backend in one piece; it continues there only, not on blocks (drop --decomp)",
            ckpt.display()
        ))),
        Some(ckpt) if blocks_checkpoint => Err(run::RunError::Restart(format!(
            "{}: written by GPU blocks; it continues on GPU blocks (add --decomp, any block count)",
            ckpt.display()
        ))),
        Some(ckpt) => {
            run::restart_with(ckpt, deck.as_deref(), &sets, backend, any_build, make).map(
                |(s, b, r)| {
                    // A restart writes where its checkpoint lies unless told otherwise.
                    let full = ckpt.canonicalize().unwrap_or_else(|_| ckpt.clone());
                    let dir = full
                        .parent()
                        .map(PathBuf::from)
                        .unwrap_or_else(|| ".".into());
                    (s, b, Some(r), dir)
                },
            )
        }
        None => {
            let deck = deck.expect("clap requires a deck without --restart");
            run::load_scene(&deck, &sets).and_then(|s| {
                let b = make(&s, backend.unwrap_or(BackendChoice::Auto))?;
                let dir = PathBuf::from("out").join(deck.file_stem().unwrap_or_default());
                Ok((s, b, None, dir))
            })
        }
    };
    let (scene, mut b, resume, default_out) = match loaded {
        Ok(x) => x,
        Err(e) if rank != 0 => return worker_failed(&e),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if rank != 0 {
        // Rank 0 runs the driver and writes every output; this rank steps its block and
        // answers. An interrupt reaches rank 0, which finishes the batch with the others.
        let _ = ctrlc::set_handler(|| {});
        b.serve();
        return ExitCode::SUCCESS;
    }
    let out = out.unwrap_or(default_out);
    // A restart continues its run's directory; a new run does not overwrite an old one.
    let canon = |p: &std::path::Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    let same_dir = resume
        .as_ref()
        .and_then(|r| canon(&r.from).parent().map(PathBuf::from))
        .is_some_and(|d| d == canon(&out));
    if !same_dir {
        if let Err(e) = run::prepare_out_dir(&out, force) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    let mem = run::backend_memory(&scene, b.as_ref());
    let mem_line = if mem.device_bytes > 0 {
        format!(
            "memory {} on the device, {} on the host",
            ballista::memory::human(mem.device_bytes),
            ballista::memory::human(mem.host_bytes())
        )
    } else {
        format!("memory {}", ballista::memory::human(mem.host_bytes()))
    };
    let origin = match &resume {
        Some(r) => format!(
            " restarted from {} (t = {:.4e} s, step {})",
            r.from.display(),
            r.meta.t_s,
            r.meta.step
        ),
        None => String::new(),
    };
    eprintln!(
        "ballista: {}{origin} on {} ({}), {} cells, {mem_line}",
        scene.deck.file,
        b.kind(),
        b.adapter(),
        scene.layout.cells()
    );
    if resume.is_none() {
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
    }
    // First signal: finish the batch, dump, checkpoint, summary; second: leave now.
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                eprintln!("\ninterrupted again: leaving without a summary");
                std::process::exit(EXIT_INTERRUPTED as i32);
            }
            eprintln!("\ninterrupt: finishing the step batch, then dump, checkpoint and summary (again to leave at once)");
        });
    }
    let opts = RunOptions {
        out_dir: Some(out.clone()),
        progress: !quiet,
        log_every_s: progress_every,
        png: true,
        interrupt: Some(interrupt),
    };
    match run::run_resumed(&scene, b.as_mut(), &opts, resume) {
        Ok(r) => {
            if json {
                println!("{}", serde_json::to_string_pretty(&r.summary).unwrap());
            } else {
                println!("{}", run::one_line(&r.summary, &out));
            }
            if r.summary["stop_reason"] == "interrupted" {
                if let Some(c) = r.summary["checkpoints"].as_array().and_then(|v| v.last()) {
                    eprintln!(
                        "interrupted at t = {:.4e} s; continue with: ballista run --restart {}",
                        r.t_s,
                        out.join(c.as_str().unwrap_or_default()).display()
                    );
                }
                return ExitCode::from(EXIT_INTERRUPTED);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The GL adapter probe (EGL through libwayland) prints "error: XDG_RUNTIME_DIR is invalid
/// or not set" when the variable is missing, as on servers and in containers: give the
/// process a private one, before any thread exists (setting the environment later races).
fn quiet_gl_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir()) {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("ballista-runtime-{user}"));
    let mut b = std::fs::DirBuilder::new();
    b.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
    if b.create(&dir).is_ok() {
        // SAFETY: called first thing in main, while the process has one thread.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

/// Exit status of an interrupted run (128 + SIGINT, as shells report it).
const EXIT_INTERRUPTED: u8 = 130;

/// Options every study takes.
#[derive(clap::Args)]
struct StudyArgs {
    /// Study directory (default: out/<deck>_<study>).
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "cpu")]
    backend: BackendChoice,
    /// Runs at once (default: one per core on the CPU, one on a GPU; `converge`: one, so
    /// that its run times are those of the whole machine).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run variants again even where their summary.json exists.
    #[arg(long)]
    force: bool,
    /// An override for every run: --set grid.cells=[120,480] (repeatable).
    #[arg(long = "set")]
    sets: Vec<String>,
    #[arg(long)]
    quiet: bool,
}

impl StudyArgs {
    fn runner(
        &self,
        deck: &std::path::Path,
        what: &str,
        runs: usize,
        jobs: Option<usize>,
    ) -> Result<ballista::study::Runner, String> {
        let exe = std::env::current_exe()
            .map_err(|e| format!("cannot find the ballista executable: {e}"))?;
        let (jobs, threads) = ballista::study::default_jobs(self.backend, runs, self.jobs.or(jobs));
        Ok(ballista::study::Runner {
            exe,
            deck: deck.to_path_buf(),
            base_sets: self.sets.clone(),
            backend: self.backend,
            jobs,
            threads,
            force: self.force,
            out: self
                .out
                .clone()
                .unwrap_or_else(|| ballista::study::limit::default_out(deck, what)),
            progress: !self.quiet,
        })
    }
}

fn study_main(cmd: Cmd) -> Result<(), String> {
    use ballista::study;
    match cmd {
        Cmd::Sweep {
            deck,
            vary,
            case,
            study: a,
        } => {
            let combos = if case.is_empty() {
                study::grid_variants(&vary)?
            } else if vary.is_empty() {
                case.iter()
                    .map(|c| {
                        c.split(';')
                            .map(|x| x.trim().to_string())
                            .filter(|x| !x.is_empty())
                            .collect()
                    })
                    .collect()
            } else {
                return Err("give --vary or --case, not both".into());
            };
            if combos.iter().all(|c: &Vec<String>| c.is_empty()) {
                return Err("nothing to sweep: give --vary KEY=V1,V2 or --case 'KEY=V;…'".into());
            }
            let variants: Vec<study::Variant> = combos
                .into_iter()
                .enumerate()
                .map(|(i, c)| study::Variant::new(i, c))
                .collect();
            let r = a.runner(&deck, "sweep", variants.len(), None)?;
            let bar = study::study_bar(variants.len(), r.progress);
            let recs = r.run_all(&variants, &bar);
            bar.finish_and_clear();
            study::write_study(&r.out, &deck, &r.base_sets, &recs)?;
            let failed = recs.iter().filter(|x| x.summary.is_none()).count();
            eprintln!(
                "{} runs ({} failed); study.csv and study.json in {}",
                recs.len(),
                failed,
                r.out.display()
            );
            if failed > 0 {
                return Err(format!(
                    "{failed} of {} runs failed (their run.log says why)",
                    recs.len()
                ));
            }
            Ok(())
        }
        Cmd::Converge {
            decks,
            vary,
            doc,
            study: a,
        } => {
            if decks.len() > 1 && vary.is_some() {
                return Err("--vary gives one deck's ladder: run one deck with it".into());
            }
            let mut failed = Vec::new();
            for deck in &decks {
                let mut r = a.runner(deck, "converge", 4, Some(1))?;
                if decks.len() > 1 {
                    let stem = deck
                        .file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .to_string();
                    r.out = a
                        .out
                        .clone()
                        .unwrap_or_else(|| PathBuf::from("out").join("converge"))
                        .join(stem);
                }
                match study::converge::converge(&r, vary.as_deref()) {
                    Ok(_) => {}
                    Err(e) if e.contains("no diagnostic") && decks.len() > 1 => {
                        eprintln!("skipped: {e}");
                        continue;
                    }
                    Err(e) => {
                        eprintln!("error: {}: {e}", deck.display());
                        failed.push(deck.display().to_string());
                        continue;
                    }
                }
                let md = std::fs::read_to_string(r.out.join("converge.md")).unwrap_or_default();
                println!("{md}");
                if let Some(d) = &doc {
                    let stem = deck
                        .file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .to_string();
                    study::converge::write_doc(d, &r.out, &stem)?;
                    eprintln!("written into {}", d.display());
                }
                eprintln!("plots and converge.json in {}", r.out.display());
            }
            if failed.is_empty() {
                Ok(())
            } else {
                Err(format!("converge failed for {}", failed.join(", ")))
            }
        }
        Cmd::Limit {
            deck,
            vary,
            bracket,
            tol,
            criterion,
            study: a,
        } => {
            let b: Vec<f64> = bracket
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("--bracket {bracket}: expected LOW,HIGH in m/s"))?;
            if b.len() != 2 {
                return Err(format!("--bracket {bracket}: expected LOW,HIGH in m/s"));
            }
            let criterion = criterion.parse()?;
            let r = a.runner(&deck, "limit", usize::MAX, None)?;
            study::limit::limit(
                &r,
                &study::limit::LimitOptions {
                    key: vary,
                    bracket: [b[0], b[1]],
                    tol,
                    criterion,
                },
            )?;
            eprintln!(
                "limit.json, limit.md and limit_residual.png in {}",
                r.out.display()
            );
            Ok(())
        }
        Cmd::Rate {
            deck,
            standard,
            study: a,
        } => {
            if !standard.eq_ignore_ascii_case("en1063") {
                return Err(format!("--standard {standard}: only en1063 is known"));
            }
            let r = a.runner(&deck, "rate", study::rate::EN1063.len(), None)?;
            study::rate::rate(&r, &study::rate::EN1063)?;
            eprintln!("rate.json, rate.md and rate.png in {}", r.out.display());
            Ok(())
        }
        _ => unreachable!("study_main is called for studies only"),
    }
}

/// `ballista materials`: list a library, or convert LS-DYNA cards into one.
#[derive(clap::Args, Debug)]
struct MaterialsArgs {
    /// A library file to list instead of the shipped `decks/materials.toml`.
    library: Option<PathBuf>,
    /// Read *MAT_JOHNSON_COOK, *MAT_ELASTIC_PLASTIC_HYDRO, *MAT_STEINBERG and their
    /// *EOS_GRUNEISEN / *EOS_LINEAR_POLYNOMIAL from this LS-DYNA keyword file and write
    /// library entries in SI.
    #[arg(long, value_name = "FILE.k", conflicts_with = "library")]
    import: Option<PathBuf>,
    /// The card's consistent units, mass-length-time (kg-m-s, g-cm-us, kg-mm-ms, ton-mm-s,
    /// g-mm-ms, slinch-in-s, …); default: the file's *CONTROL_UNITS, else inferred.
    #[arg(long, requires = "import")]
    units: Option<String>,
    /// Write the entries to this TOML file (default: standard output).
    #[arg(long, requires = "import")]
    out: Option<PathBuf>,
    /// Overwrite --out if it exists.
    #[arg(long, requires = "out")]
    force: bool,
    /// Take the given or stated units even where a density, modulus, yield stress or sound
    /// speed comes out outside a solid's range.
    #[arg(long, requires = "import")]
    unchecked_units: bool,
}

fn materials_main(args: &MaterialsArgs) -> Result<ExitCode, String> {
    use ballista::materials::{library, lsdyna};
    let Some(path) = &args.import else {
        let list = match &args.library {
            Some(p) => {
                library::load_files(&[p.display().to_string()], None)?
                    .remove(0)
                    .entries
            }
            None => library::entries()?,
        };
        for (name, e) in list {
            println!("{}", library::describe(&name, &e));
        }
        return Ok(ExitCode::SUCCESS);
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file_name = path
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let imp = lsdyna::import(
        &text,
        &file_name,
        args.units.as_deref(),
        args.unchecked_units,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    let toml = imp.to_toml(&file_name);
    // The entries must read back as library entries (anything else is a bug here); what a
    // deck would still need is said now, not when a run is refused.
    let lib = library::LibraryFile {
        path: file_name.clone(),
        entries: library::parse_entries(&toml, "the imported entries")?,
    };
    let shipped = library::entries()?;
    for (name, _) in &lib.entries {
        let raw = library::lookup(name, std::slice::from_ref(&lib))?;
        if let Err(e) = ballista::deck::validate_library_material(&raw) {
            eprintln!("note: entry {name}: a deck naming it must add {e}");
        }
        if shipped.iter().any(|(n, _)| n == name) {
            eprintln!(
                "note: entry {name} has the name of a shipped library entry: in a deck that lists this file it shadows that one"
            );
        }
    }
    for n in &imp.notes {
        eprintln!("note: {n}");
    }
    for s in &imp.skipped {
        eprintln!("not imported: {s}");
    }
    eprintln!("units: {} {}", imp.units.name, imp.units_how);
    if !imp.entries.is_empty() {
        match &args.out {
            Some(out) => {
                if out.exists() && !args.force {
                    return Err(format!(
                        "{} exists; give --force to overwrite it",
                        out.display()
                    ));
                }
                ballista::output::write_atomic(out, toml.as_bytes())
                    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
                let names: Vec<&str> = imp.entries.iter().map(|e| e.name.as_str()).collect();
                eprintln!(
                    "wrote {} entr{} ({}) to {}; a deck uses them with material_libraries = [\"{}\"]",
                    names.len(),
                    if names.len() == 1 { "y" } else { "ies" },
                    names.join(", "),
                    out.display(),
                    out.display()
                );
            }
            None => print!("{toml}"),
        }
    }
    if imp.entries.is_empty() || !imp.skipped.is_empty() {
        eprintln!(
            "error: {} entr{} written, {} card(s) not imported (see above)",
            imp.entries.len(),
            if imp.entries.len() == 1 { "y" } else { "ies" },
            imp.skipped.len()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe panics; a CLI ends instead.
    #[cfg(unix)]
    // SAFETY: resetting a signal's disposition before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    quiet_gl_probe();
    let cli = Cli::parse();
    match cli.cmd {
        c @ (Cmd::Sweep { .. } | Cmd::Converge { .. } | Cmd::Limit { .. } | Cmd::Rate { .. }) => {
            match study_main(c) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Cmd::Run(a) => run_main(a),
        Cmd::Check { deck, steps, sets } => {
            match ballista::check::check_deck(&deck, &sets, steps) {
                Ok((report, pass)) => {
                    println!("{report}");
                    if pass {
                        ExitCode::SUCCESS
                    } else {
                        eprintln!(
                            "check failed: the GPU differs from the CPU by more than the allowed"
                        );
                        ExitCode::from(2)
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Cmd::Passes { deck, sets } => match ballista::run::load_scene(&deck, &sets) {
            Ok(scene) => {
                print!("{}", ballista::passes::step_table(&scene));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Cmd::Bench {
            size,
            steps,
            backend,
            case,
            roofline,
        } => match ballista::bench::bench(size, steps, &backend, &case, roofline) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Cmd::Materials(args) => match materials_main(&args) {
            Ok(code) => code,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Cmd::Bullets => match ballista::ballistic::bullet::library() {
            Ok(list) => {
                for (name, b) in list {
                    println!(
                        "{name:14} {} — {}, {:.3} g, Ø {:.2} mm × {:.2} mm",
                        b.description,
                        b.threat,
                        b.mass * 1e3,
                        b.diameter * 1e3,
                        b.length * 1e3
                    );
                    for p in b.parts() {
                        let rho = ballista::materials::library::lookup(&p.material, &[])
                            .ok()
                            .and_then(|m| m.rho0)
                            .unwrap_or(f64::NAN);
                        let m = rho * ballista::ballistic::bullet::revolved_volume(&p.polygon);
                        println!(
                            "{:14}   {:10} {:20} {:.3} g (nominal {:.3} g)",
                            "",
                            p.name,
                            p.material,
                            m * 1e3,
                            p.nominal_mass_kg * 1e3
                        );
                    }
                    println!("{:14}   source: {}\n", "", b.source);
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Cmd::Adapters => {
            for a in ballista::gpu::adapters() {
                println!("{a}");
            }
            ExitCode::SUCCESS
        }
    }
}
