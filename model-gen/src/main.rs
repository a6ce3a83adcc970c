//! `model-gen`: inspect what the generator makes of a robot file without building.
//!
//! * `model-gen check FILE`: validate (all problems listed, exit 1 when any);
//! * `model-gen eval FILE --q ... [--qd --qdd --tau]`: the dynamics at one state,
//!   by the graph interpreter, as the JSON of `rodilc dynamics`;
//! * `model-gen emit FILE`: print the generated Rust;
//! * `model-gen stats FILE`: per function, operation counts and generation time.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::{Parser, Subcommand};

use model_gen::derive::{derive, DeriveOptions};
use model_gen::emit::{emit_robot, format_file};

/// `println!` that ends the program quietly when stdout is closed (e.g. piped
/// into `head`) instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}

/// `print!` with the same handling of a closed stdout as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if write!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}

/// `eprintln!` that never panics: a message that cannot be written is lost, the
/// exit code still tells.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

#[derive(Parser)]
#[command(
    name = "model-gen",
    version,
    about = "Symbolic Rodrigues dynamics for robot YAML files"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot file and report every problem
    Check { file: PathBuf },
    /// Print the Rust code generated for a robot file
    Emit { file: PathBuf },
    /// Print a robot file's dynamics at one state as JSON, without building it (the
    /// keys and signs of `rodilc dynamics`)
    Eval {
        file: PathBuf,
        #[command(flatten)]
        state: model_gen::evaluate::State,
    },
    /// Print per-function operation counts and generation time
    Stats {
        file: PathBuf,
        /// Machine-readable output
        #[arg(long)]
        json: bool,
    },
}

fn load(file: &Path) -> anyhow::Result<(robot::model::Robot, String)> {
    // the loader reads the file itself, so an unreadable or non-UTF-8 file gets the
    // same `error: FILE[:LINE:COL]: ...` diagnostic as any other problem
    let (robot, warnings) =
        robot::load::load_robot_file_with_warnings(file).map_err(|e| anyhow::anyhow!("{e}"))?;
    for warning in warnings {
        errln!("{warning}");
    }
    if let Some(problem) = model_gen::driver::overflow_problem(&robot) {
        anyhow::bail!("{problem}");
    }
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("error: cannot read {}", file.display()))?;
    Ok((robot, text))
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Check { file } => {
            let (robot, _) = load(&file)?;
            let kinds: Vec<&str> = robot.links.iter().map(|l| l.joint.kind.as_str()).collect();
            outln!(
                "ok: {}: robot `{}`, {} DOF ({})",
                file.display(),
                robot.name,
                robot.dof(),
                kinds.join(", ")
            );
        }
        Command::Emit { file } => {
            let (robot, text) = load(&file)?;
            let source = file.to_string_lossy().replace('\\', "/");
            out!(
                "{}",
                model_gen::emit::generate_single(&robot, &source, &text)
            );
        }
        Command::Eval { file, state } => {
            let (robot, _) = load(&file)?;
            let out = model_gen::evaluate::dynamics_json(&robot, &state)
                .map_err(|e| anyhow::anyhow!("error: {e}"))?;
            outln!("{}", serde_json::to_string_pretty(&out)?);
        }
        Command::Stats { file, json } => {
            let (robot, text) = load(&file)?;
            let source = file.to_string_lossy().replace('\\', "/");
            let start = Instant::now();
            let derivation = derive(&robot, &DeriveOptions::default());
            let derive_time = start.elapsed();
            let generated = emit_robot(&robot, &derivation, &source, &text, derive_time);
            let start = Instant::now();
            let code = format_file(generated.tokens.clone(), &[&source]);
            let format_time = start.elapsed();
            if json {
                let functions: Vec<String> = generated
                    .functions
                    .iter()
                    .map(|f| {
                        format!(
                            "{{\"name\":\"{}\",\"adds\":{},\"muls\":{},\"fused\":{},\"divs\":{},\"negs\":{},\"trig\":{},\"temporaries\":{},\"emit_ms\":{:.3}}}",
                            f.name, f.ops.adds, f.ops.muls, f.ops.fused, f.ops.divs, f.ops.negs, f.ops.trig,
                            f.ops.temporaries, f.emit_time.as_secs_f64() * 1e3
                        )
                    })
                    .collect();
                outln!(
                    "{{\"robot\":\"{}\",\"dof\":{},\"graph_nodes\":{},\"derive_ms\":{:.3},\"format_ms\":{:.3},\"lines\":{},\"functions\":[{}]}}",
                    robot.name,
                    robot.dof(),
                    derivation.graph.len(),
                    derive_time.as_secs_f64() * 1e3,
                    format_time.as_secs_f64() * 1e3,
                    code.lines().count(),
                    functions.join(",")
                );
            } else {
                outln!(
                    "robot `{}`: {} DOF, {} graph nodes, derivation {:.1} ms, formatting {:.1} ms, {} lines",
                    robot.name,
                    robot.dof(),
                    derivation.graph.len(),
                    derive_time.as_secs_f64() * 1e3,
                    format_time.as_secs_f64() * 1e3,
                    code.lines().count()
                );
                outln!(
                    "{:<30} {:>7} {:>7} {:>6} {:>5} {:>6} {:>5} {:>6} {:>9}",
                    "function",
                    "adds",
                    "muls",
                    "fused",
                    "divs",
                    "negs",
                    "trig",
                    "temps",
                    "emit ms"
                );
                for f in &generated.functions {
                    outln!(
                        "{:<30} {:>7} {:>7} {:>6} {:>5} {:>6} {:>5} {:>6} {:>9.2}",
                        f.name,
                        f.ops.adds,
                        f.ops.muls,
                        f.ops.fused,
                        f.ops.divs,
                        f.ops.negs,
                        f.ops.trig,
                        f.ops.temporaries,
                        f.emit_time.as_secs_f64() * 1e3
                    );
                }
                if !derivation.structural_zeros.is_empty() {
                    outln!(
                        "structural zeros (zero in the file, not read): {}",
                        derivation
                            .structural_zeros
                            .iter()
                            .map(ToString::to_string)
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                }
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            errln!("{e:#}");
            ExitCode::FAILURE
        }
    }
}
