//! `rodilc`: run iterative-learning-control experiments on the generated robots
//! (docs/method.md §3–§5), list the robots, evaluate their dynamics, and convert
//! robots to and from URDF, run studies (sweeps of an experiment), and draw a run's
//! figures (`rodilc plot`).

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use recording::RerunObserver;
use runtime::experiment::{registered_robots, Experiment};
use runtime::observer::Observer;
use runtime::output::{case_table, write_results, RunFacts};
use runtime::progress::ProgressObserver;
use runtime::run::run_experiment;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The first error writing to standard output, if any: the program goes on (the
/// result files matter more than the printed report) and `main` reports it at the end.
static STDOUT_ERROR: std::sync::OnceLock<std::io::Error> = std::sync::OnceLock::new();

/// Writes to standard output; a closed pipe (`| head`) or a full device does not stop
/// the program (see [`STDOUT_ERROR`]).
fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    if STDOUT_ERROR.get().is_some() {
        return;
    }
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        let _ = STDOUT_ERROR.set(e);
    }
}

/// `println!` that never panics and never stops the program (see [`write_stdout`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` with the same handling as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!($($arg)*))
    };
}

/// `eprintln!` that never panics: an unwritable stderr loses the message, nothing else.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod compare;
mod plot;
mod recording_args;
mod study_cli;
mod urdf_cli;

/// The experiment run when `rodilc` is called without arguments.
const PAPER_EXPERIMENT: &str = "experiments/paper.yaml";

#[derive(Parser)]
#[command(
    name = "rodilc",
    version,
    about = "Iterative learning control of robots generated from robots/*.yaml",
    long_about = "Iterative learning control of robots generated from robots/*.yaml: feedback \
                  linearisation with the nominal model, PD feedback and a sign-D learning \
                  feed-forward whose gains a particle swarm tunes before every trial, on a \
                  simulated robot that differs from the model.\n\nWithout a command, runs \
                  experiments/paper.yaml (the paper's experiment, both cases)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment file and write its results
    Run(RunArgs),
    /// Print the cases of several runs side by side (their output folders)
    Compare(compare::CompareArgs),
    /// Run a study: an experiment swept over seeds, robots, uncertainty, laws, ...
    /// (resumable; `plan`, `run-point` and `collect` run it beyond one machine)
    Study(study_cli::StudyArgs),
    /// List the generated robots
    Robots,
    /// Print a robot's nominal dynamics at one state as JSON
    Dynamics(DynamicsArgs),
    /// Convert a URDF serial chain into a robot file (docs/method.md §1 reference configuration)
    ImportUrdf(urdf_cli::ImportUrdfArgs),
    /// Write a robot as URDF (world-aligned frames, exact inertials)
    ExportUrdf(urdf_cli::ExportUrdfArgs),
    /// Draw a finished run's figures (SVG and PNG): convergence against the bound, the
    /// final trial, the learning gains, the swarm's cost
    Plot(plot::PlotArgs),
}

/// Options of `rodilc run` (observers such as recorders add their flags here).
#[derive(Args, Debug, Clone)]
struct RunArgs {
    /// Experiment file (YAML, see experiments/paper.yaml)
    #[arg(default_value = PAPER_EXPERIMENT)]
    file: PathBuf,
    /// Override a field of the file, as a dotted path and a YAML value, e.g.
    /// `--set pso.w_u=0.01 --set trials=80 --set cases.1.gains=[0.1,0.1,0.1]`
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Write the results here instead of the file's `output` folder (with `--set`,
    /// by default a folder of its own: `<output>+<hash of the resolved experiment>`)
    #[arg(long, value_name = "DIR")]
    output: Option<PathBuf>,
    /// Replace the results in the output folder even when they are another run's
    #[arg(long)]
    force: bool,
    /// Worker threads for the swarm's simulations (default: one per core);
    /// results are identical for any number
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    /// Do not print the per-trial tables
    #[arg(long)]
    no_table: bool,
    #[command(flatten)]
    recording: recording_args::RecordingArgs,
}

#[derive(Args, Debug)]
struct DynamicsArgs {
    /// Robot name (see `rodilc robots`)
    robot: String,
    // `--q --qd --qdd --tau --derivatives`: declared once, with `model-gen eval`
    #[command(flatten)]
    state: model_gen::evaluate::State,
}

fn main() -> std::process::ExitCode {
    // errors are printed as a message chain, never with a backtrace (even with
    // RUST_BACKTRACE set): they are the user's input problems, not crashes
    match dispatch(Cli::parse()) {
        Ok(()) => match STDOUT_ERROR.get() {
            // the reader went away (`| head`): what it read was what it wanted
            None => std::process::ExitCode::SUCCESS,
            Some(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                std::process::ExitCode::SUCCESS
            }
            Some(e) => {
                errln!(
                    "error: cannot write to standard output: {}",
                    robot::diagnostic::io_reason(e)
                );
                std::process::ExitCode::FAILURE
            }
        },
        Err(e) => {
            errln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        None => run(default_run_args()),
        Some(Command::Run(args)) => run(args),
        Some(Command::Compare(args)) => compare::compare(&args),
        Some(Command::Study(args)) => study_cli::study(args),
        Some(Command::Robots) => robots(),
        Some(Command::Dynamics(args)) => dynamics(&args),
        Some(Command::ImportUrdf(args)) => urdf_cli::import_urdf(&args),
        Some(Command::ExportUrdf(args)) => urdf_cli::export_urdf(&args),
        Some(Command::Plot(args)) => plot::plot(&args),
    }
}

fn default_run_args() -> RunArgs {
    let mut file = PathBuf::from(PAPER_EXPERIMENT);
    if !file.exists() {
        // `cargo run` from inside the workspace but not at its root
        let in_workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(PAPER_EXPERIMENT);
        if in_workspace.exists() {
            file = in_workspace;
        }
    }
    RunArgs {
        file,
        overrides: Vec::new(),
        output: None,
        force: false,
        threads: None,
        quiet: false,
        no_table: false,
        recording: Default::default(),
    }
}

/// The observers of a run: the progress bar and such, and the recorder apart (its
/// outcome is asked for when the run is over).
type RunObservers = (Vec<Box<dyn Observer>>, Option<RerunObserver>);

/// The observers of a run, from the command-line options.
fn build_observers(args: &RunArgs, experiment: &Experiment) -> Result<RunObservers> {
    let mut observers: Vec<Box<dyn Observer>> = Vec::new();
    if !args.quiet {
        observers.push(Box::new(ProgressObserver::new(experiment)));
    }
    Ok((observers, rerun_recorder(args, experiment)?))
}

/// The Rerun recording the options ask for: by default a `.rrd` file in the
/// output folder.
fn rerun_recorder(args: &RunArgs, experiment: &Experiment) -> Result<Option<RerunObserver>> {
    use recording::ExperimentDocument;
    let plan = args.recording.plan(&experiment.output);
    if !plan.is_active() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let document = ExperimentDocument {
        path: args.file.display().to_string(),
        text,
        overrides: args.overrides.clone(),
    };
    let recorder = RerunObserver::new(plan.config(&experiment.name), document)
        .context("cannot start the rerun recording")?;
    for warning in recorder.warnings() {
        errln!("warning: {warning}");
    }
    Ok(Some(recorder))
}

/// The experiment `args` ask for, checked, with the command line's output folder
/// and worker threads applied.
fn load_experiment(args: &RunArgs) -> Result<Experiment> {
    let mut experiment = match Experiment::load(&args.file, &args.overrides, &registered_robots()) {
        Ok(experiment) => experiment,
        Err(errors) => {
            // every problem in the `error:` / `help:` form, then one summary line
            for diagnostic in &errors.0 {
                errln!("{diagnostic}");
            }
            let count = errors.0.len();
            let problems = if count == 1 { "problem" } else { "problems" };
            bail!(
                "invalid experiment {}: {count} {problems} (above)",
                args.file.display()
            );
        }
    };
    // Joint limits: refuse a desired trajectory that leaves them, warn about effort.
    let limits = runtime::experiment::limits::check_experiment_limits(&experiment);
    for warning in limits.warnings() {
        errln!("warning: {warning}\n  help: {}", warning.help());
    }
    if let Some(message) = limits.error_message(&experiment.robot) {
        bail!("{}: {message}", args.file.display());
    }
    let sets_output = args.overrides.iter().any(|o| {
        o.split_once('=')
            .is_some_and(|(key, _)| key.trim() == "output")
    });
    if let Some(output) = &args.output {
        experiment.output.clone_from(output);
    } else if !args.overrides.is_empty() && !sets_output {
        // a variant of the file's experiment: its own folder beside the file's
        experiment.output = experiment.overridden_output();
        outln!(
            "results go to {}: with `--set` a run gets a folder of its own, named by its resolved experiment's hash",
            experiment.output.display()
        );
    }
    if let Some(threads) = args.threads {
        configure_threads(threads)?;
    }
    Ok(experiment)
}

/// A run's error with its `help:` line, in the form of every other error.
fn run_error(error: runtime::run::RunError) -> anyhow::Error {
    match error.help() {
        help if help.is_empty() => anyhow::anyhow!("{error}"),
        help => anyhow::anyhow!("{error}\n  help: {help}"),
    }
}

/// Starts the worker pool with `threads` threads (`--threads`).
fn configure_threads(threads: usize) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = 4 * cores;
    if threads == 0 || threads > most {
        bail!(
            "--threads {threads}: give 1 to {most} (4 × the {cores} cores of this machine); \
             the results are identical for any number"
        );
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .context("cannot start the worker threads")
}

fn run(args: RunArgs) -> Result<()> {
    let experiment = load_experiment(&args)?;
    // the output folder is created, checked writable and held before any work
    let _lock = runtime::output::lock_output(&experiment.output).map_err(anyhow::Error::msg)?;
    if !args.force {
        runtime::output::check_results_are_ours(&experiment.output, &experiment)
            .map_err(anyhow::Error::msg)?;
    }
    let mut observers = build_observers(&args, &experiment)?;
    // Ctrl-C: finish the current trial, keep what was done, exit with status 130.
    runtime::interrupt::install_handler().map_err(anyhow::Error::msg)?;
    let started_at = start_time();
    let started = Instant::now();
    let result = run_experiment(&experiment, &mut observers).map_err(run_error)?;
    let elapsed = started.elapsed();
    let facts = run_facts(&args.overrides, started_at, elapsed);
    let (progress, recorder) = observers;
    drop(progress);
    // The recording ended with the run: complete and in place, or, when its file
    // could not be written, removed (which frees its space for the result files).
    let outcome = recorder.map(|r| r.finish());
    let recorded = outcome
        .as_ref()
        .and_then(|o| o.as_ref().ok())
        .and_then(|summary| summary.rrd.clone());
    let recording_failure = outcome.and_then(recording_args::failure);
    // The result files first: the printed report may go to a closed or full stdout.
    let files = write_results(&result, &facts).map_err(|e| {
        if let Some(failure) = &recording_failure {
            errln!("error: {}", failure.message(false));
        }
        anyhow::anyhow!(
            "cannot write the results to {}: {}",
            experiment.output.display(),
            robot::diagnostic::io_reason(&e)
        )
    })?;
    report(
        &experiment,
        &args,
        &result,
        elapsed,
        &files,
        recorded.as_deref(),
    );
    if result.interrupted {
        let kept = match recording_failure {
            Some(_) => "the results hold",
            None => "the results and the recording hold",
        };
        errln!("interrupted: {kept} the trials finished before Ctrl-C");
    }
    if let Some(failure) = recording_failure {
        bail!("{}", failure.message(true));
    }
    if result.interrupted {
        std::process::exit(runtime::interrupt::EXIT_CODE);
    }
    Ok(())
}

/// The version of rodilc.
pub(crate) const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit rodilc was built from, `unknown` outside a git checkout (build.rs).
pub(crate) const GIT_REVISION: &str = env!("RODILC_GIT_REVISION");

/// Now, UTC, in RFC 3339 to the second (`2026-12-16T20:01:08Z`).
pub(crate) fn start_time() -> String {
    format!("{:.0}", jiff::Timestamp::now())
}

/// The facts of a run that `summary.json` records beside its results.
pub(crate) fn run_facts(
    overrides: &[String],
    started: String,
    elapsed: std::time::Duration,
) -> RunFacts {
    RunFacts {
        rodilc_version: VERSION.to_string(),
        git_revision: GIT_REVISION.to_string(),
        overrides: overrides.to_vec(),
        started,
        wall_time_s: elapsed.as_secs_f64(),
        threads: rayon::current_num_threads(),
    }
}

/// The printed report of a run: the tables, each case's outcome, the files written.
fn report(
    experiment: &Experiment,
    args: &RunArgs,
    result: &runtime::run::ExperimentResult,
    elapsed: std::time::Duration,
    files: &[PathBuf],
    recorded: Option<&Path>,
) {
    if !args.no_table {
        for case in &result.cases {
            outln!("{}", case_table(case));
        }
    }
    let bounds = experiment.bounds_text();
    for case in &result.cases {
        match case.first_converged_trial {
            Some(k) => outln!(
                "{}: every joint below {bounds} from trial {k} on",
                case.info.name
            ),
            None => outln!("{}: never stays below {bounds}", case.info.name),
        }
    }
    outln!(
        "ran in {:.2} s ({}); results in {}",
        elapsed.as_secs_f64(),
        runtime::machine::describe(rayon::current_num_threads()),
        experiment.output.display()
    );
    for f in files {
        outln!("  {}", f.display());
    }
    if let Some(rrd) = recorded {
        outln!(
            "  {} (the recording: `rerun {}`)",
            rrd.display(),
            rrd.display()
        );
    }
}

fn robots() -> Result<()> {
    if generated::ROBOTS.is_empty() {
        outln!("no robots generated (add robot files to robots/)");
    }
    for r in generated::ROBOTS {
        let joints: Vec<&str> = r.joints.iter().map(|j| j.kind.as_str()).collect();
        outln!(
            "{:<24} {} joints ({})  {}",
            r.name,
            r.dof,
            joints.join(", "),
            r.source
        );
    }
    Ok(())
}

fn dynamics(args: &DynamicsArgs) -> Result<()> {
    let Some(robot) = generated::ROBOTS.iter().find(|r| r.name == args.robot) else {
        let names: Vec<&str> = generated::ROBOTS.iter().map(|r| r.name).collect();
        bail!(
            "unknown robot `{}`; available robots: {}",
            args.robot,
            if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            }
        );
    };
    let state = &args.state;
    if state.derivatives && state.qdd.is_none() && state.tau.is_none() {
        bail!(
            "--derivatives: nothing to differentiate\n\
             help: give `--qdd` for the derivatives of the inverse dynamics, `--tau` for those of the forward dynamics"
        );
    }
    let d = robot.dynamics;
    let qd = if state.qd.is_empty() {
        vec![0.0; robot.dof]
    } else {
        state.qd.clone()
    };
    let arguments = [
        ("--q", Some(&state.q)),
        ("--qd", Some(&qd)),
        ("--qdd", state.qdd.as_ref()),
        ("--tau", state.tau.as_ref()),
    ];
    for (flag, values) in arguments {
        if let Some(bad) = values.and_then(|v| v.iter().find(|x| !x.is_finite())) {
            bail!("{flag}: {bad} is not a finite number; give finite values, e.g. `{flag} 0.1,0.2,0.3`");
        }
    }
    let outputs = d.mass_matrix(&state.q).map_err(|e| anyhow::anyhow!("{e}"));
    if outputs.is_ok_and(|a| a.iter().flatten().any(|x| !x.is_finite())) {
        bail!(
            "the dynamics of robot `{}` are not finite at this state; check the robot file's magnitudes",
            robot.name
        );
    }
    let err = |e: String| anyhow::anyhow!("{e} for robot `{}`", robot.name);
    let mut out = json!({
        "robot": robot.name,
        "q": state.q,
        "qd": qd,
        "mass_matrix": d.mass_matrix(&state.q).map_err(err)?,
        "christoffel": d.christoffel(&state.q).map_err(err)?,
        "coriolis_centrifugal": d.coriolis_centrifugal(&state.q, &qd).map_err(err)?,
        "gravity": d.gravity(&state.q).map_err(err)?,
        "kinetic_energy": d.kinetic_energy(&state.q, &qd).map_err(err)?,
        "potential_energy": d.potential_energy(&state.q).map_err(err)?,
    });
    if let Some(qdd) = &state.qdd {
        out["qdd"] = json!(qdd);
        out["inverse_dynamics"] = json!(d.inverse_dynamics(&state.q, &qd, qdd).map_err(err)?);
    }
    if let Some(tau) = &state.tau {
        out["tau"] = json!(tau);
        out["forward_dynamics"] = json!(d.forward_dynamics(&state.q, &qd, tau).map_err(err)?);
    }
    if state.derivatives {
        add_derivatives(&mut out, state, &qd, robot).map_err(err)?;
    }
    outln!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// The keys of `--derivatives` (docs/method.md §1.9, §1.17): `inverse_dynamics_d_q`,
/// `inverse_dynamics_d_qd` with `--qdd`; `forward_dynamics_d_q`, `forward_dynamics_d_qd`,
/// `forward_dynamics_d_tau` with `--tau`; each `[i][j] = ∂out_i/∂x_j`.
fn add_derivatives(
    out: &mut serde_json::Value,
    state: &model_gen::evaluate::State,
    qd: &[f64],
    robot: &generated::RobotInfo,
) -> Result<(), String> {
    let d = robot.dynamics;
    if let Some(qdd) = &state.qdd {
        let id = d.inverse_dynamics_derivatives(&state.q, qd, qdd)?;
        out["inverse_dynamics_d_q"] = json!(id.d_q);
        out["inverse_dynamics_d_qd"] = json!(id.d_qd);
    }
    if let Some(tau) = &state.tau {
        let fd = d.forward_dynamics_derivatives(&state.q, qd, tau)?;
        out["forward_dynamics_d_q"] = json!(fd.d_q);
        out["forward_dynamics_d_qd"] = json!(fd.d_qd);
        out["forward_dynamics_d_tau"] = json!(fd.d_tau);
    }
    Ok(())
}
