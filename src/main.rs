//! `ballista`: the command-line front end.

use std::path::PathBuf;
use std::process::ExitCode;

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
    Run {
        deck: PathBuf,
        /// Output directory (default: out/<deck name>).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendChoice,
        /// Override a deck value: --set grid.cells=[400] (repeatable).
        #[arg(long = "set")]
        sets: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a deck on the CPU and on the GPU side by side and report their field differences.
    Check {
        deck: PathBuf,
        #[arg(long, default_value_t = 200)]
        steps: u64,
        #[arg(long = "set")]
        sets: Vec<String>,
    },
    /// Throughput benchmark (hydro-only 2D ideal gas, 960² cells × 87 steps) on each backend.
    Bench {
        #[arg(long, default_value_t = 960)]
        size: usize,
        #[arg(long, default_value_t = 87)]
        steps: u64,
        /// Backends to measure (default: cpu and every GPU adapter found).
        #[arg(long, value_enum)]
        backend: Vec<BackendChoice>,
    },
    /// List the material library.
    Materials,
    /// List the bullet library, with each part's mass from its outline.
    Bullets,
    /// List the GPU adapters wgpu can see.
    Adapters,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Run {
            deck,
            out,
            backend,
            sets,
            quiet,
        } => {
            let scene = match run::load_scene(&deck, &sets) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let out = out
                .unwrap_or_else(|| PathBuf::from("out").join(deck.file_stem().unwrap_or_default()));
            let mut b = match run::make_backend(&scene, backend) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            eprintln!(
                "ballista: {} on {} ({}), {} cells",
                scene.deck.file,
                b.kind(),
                b.adapter(),
                scene.layout.cells()
            );
            for w in &scene.warnings {
                eprintln!("warning: {w}");
            }
            let opts = RunOptions {
                out_dir: Some(out.clone()),
                progress: !quiet,
                png: true,
            };
            match run::run(&scene, b.as_mut(), &opts) {
                Ok(r) => {
                    println!("{}", serde_json::to_string_pretty(&r.summary).unwrap());
                    eprintln!("outputs in {}", out.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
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
        Cmd::Bench {
            size,
            steps,
            backend,
        } => match ballista::bench::bench(size, steps, &backend) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Cmd::Materials => match ballista::materials::library::entries() {
            Ok(list) => {
                for (name, e) in list {
                    if let Some(st) = &e.strength {
                        println!("{name:24} strength: {st:?}");
                    }
                    if let Some(d) = &e.damage {
                        println!("{name:24} damage: {d:?}");
                    }
                    println!(
                        "{name:24} ρ0 = {:>9.1} kg/m³  {:?}\n{:24} {}\n{:24} source: {}{}\n",
                        e.rho0,
                        e.eos,
                        "",
                        e.description,
                        "",
                        e.source,
                        if e.provisional { " [provisional]" } else { "" }
                    );
                }
                ExitCode::SUCCESS
            }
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
                        let rho = ballista::materials::library::lookup(&p.material, None)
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
