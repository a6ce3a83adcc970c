//! `rodilc study`: a study file's points run on this machine (in parallel, resumable),
//! or planned into `points.jsonl` for other machines (`plan`, `run-point`, `collect`).
//! Each point is the base experiment with its overrides applied by the experiment
//! reader, as `rodilc run FILE --set ...` applies them, and writes a run's result
//! files (docs/method.md §5) into `DIR/points/<hash>/`. The format and the folder are
//! documented in `experiments/README.md`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use rayon::prelude::*;
use runtime::experiment::{registered_robots, Experiment};
use runtime::study::plan::{
    experiment_stem, experiment_text, plan_study, points_jsonl, read_points_jsonl, Shard,
};
use runtime::study::results::{
    collect, collect_with, point_dir, read_record, read_records, run_outcome, summary_table,
    write_atomically, write_study_results, Collected, Outcome, PointRecord, PointStatus, PLAN_FILE,
    POINTS_DIR, POINT_FILE,
};
use runtime::study::{read_study, Plan, PlannedPoint, PLAN_VERSION};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The study's own recording in its output folder (`--rrd`).
const STUDY_RRD: &str = "study.rrd";

/// Options of `rodilc study`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    command: Option<StudyCommand>,
    /// Study file (YAML, see experiments/studies/)
    #[arg(required = true)]
    file: Option<PathBuf>,
    /// The study's output folder (default: results/studies/STUDY, the study file's name without .yaml)
    #[arg(long, value_name = "DIR")]
    output: Option<PathBuf>,
    #[command(flatten)]
    execution: Execution,
    /// Run only the points `i`, `i + n`, `i + 2n`, ... (0 <= i < n)
    #[arg(long, value_name = "i/n")]
    shard: Option<String>,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    /// Run the points one after another (each using every worker thread) instead of
    /// side by side; for measuring, the results are the same
    #[arg(long, hide = true)]
    one_point_at_a_time: bool,
}

/// How points run: threads and recordings.
#[derive(Args, Debug, Clone, Copy)]
struct Execution {
    /// Worker threads (default: one per core); results are identical for any number
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Write each point's Rerun recording (recording.rrd in its folder) and, for a
    /// whole study, study.rrd: the first converged trial against each axis value
    #[arg(long)]
    rrd: bool,
}

#[derive(Subcommand, Debug)]
enum StudyCommand {
    /// Write the resolved point list of a study, one JSON object per line
    Plan {
        /// Study file
        file: PathBuf,
        /// The points file to write
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
        /// The study's output folder recorded in the points (default: results/studies/STUDY)
        #[arg(long, value_name = "DIR")]
        study_output: Option<PathBuf>,
        /// Only the points `i`, `i + n`, ... (0 <= i < n)
        #[arg(long, value_name = "i/n")]
        shard: Option<String>,
    },
    /// Run one point of a points file into the study's output folder
    RunPoint {
        /// Points file of `rodilc study plan`
        points: PathBuf,
        /// The point's index in the plan (its `index`), from 0
        #[arg(long, value_name = "K")]
        index: usize,
        /// The study's output folder (default: the one recorded in the points file)
        #[arg(long, value_name = "DIR")]
        output: Option<PathBuf>,
        #[command(flatten)]
        execution: Execution,
    },
    /// Aggregate a study's output folder into results.csv and summary.json
    Collect {
        /// The study's output folder
        dir: PathBuf,
        /// Also write study.rrd: the first converged trial against each axis value,
        /// as `rodilc study FILE --rrd` does
        #[arg(long)]
        rrd: bool,
    },
}

pub fn study(args: StudyArgs) -> Result<()> {
    match args.command {
        Some(StudyCommand::Plan {
            file,
            output,
            study_output,
            shard,
        }) => plan(&file, &output, study_output, shard.as_deref()),
        Some(StudyCommand::RunPoint {
            points,
            index,
            output,
            execution,
        }) => run_point(&points, index, output, execution),
        Some(StudyCommand::Collect { dir, rrd }) => collect_cmd(&dir, rrd),
        None => {
            let file = args.file.clone().context("give a study file")?;
            run_study(&file, &args)
        }
    }
}

/// The default output folder of a study file.
fn default_output(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("results").join("studies").join(stem)
}

/// The study's points (all of them), the base experiment's text and every point's
/// experiment; every problem reported before any point runs.
fn load_plan(file: &Path, output: &Path) -> Result<Plan> {
    let report = |problems: Vec<robot::diagnostic::Diagnostic>| {
        for d in &problems {
            errln!("{d}");
        }
        let count = problems.len();
        let noun = if count == 1 { "problem" } else { "problems" };
        anyhow::anyhow!("invalid study {}: {count} {noun} (above)", file.display())
    };
    let study = read_study(file).map_err(report)?;
    plan_study(&study, output, &registered_robots()).map_err(report)
}

fn shard_of(given: Option<&str>) -> Result<Option<Shard>> {
    given.map(Shard::parse).transpose().map_err(Into::into)
}

fn plan(file: &Path, out: &Path, study_output: Option<PathBuf>, shard: Option<&str>) -> Result<()> {
    let shard = shard_of(shard)?;
    let output = study_output.unwrap_or_else(|| default_output(file));
    let points = load_plan(file, &output)?.points;
    let selected: Vec<&PlannedPoint> = points
        .iter()
        .filter(|p| shard.is_none_or(|s| s.contains(p.index)))
        .collect();
    write_atomically(out, &points_jsonl(selected.iter().copied()))
        .with_context(|| format!("cannot write {}", out.display()))?;
    outln!(
        "{} of {} points of study {} in {}",
        selected.len(),
        points.len(),
        points[0].study,
        out.display()
    );
    Ok(())
}

/// Makes `dir` the output folder of the study of `points`: writes its `plan.jsonl`
/// when it has none (and `points` is the whole plan), refuses a folder of another
/// study.
fn prepare_dir(dir: &Path, points: &[PlannedPoint]) -> Result<()> {
    std::fs::create_dir_all(dir.join(POINTS_DIR))
        .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    let plan_path = dir.join(PLAN_FILE);
    if let Ok(text) = std::fs::read_to_string(&plan_path) {
        let held = read_points_jsonl(&text, &plan_path)?;
        if held[0].study != points[0].study {
            bail!(
                "{} holds study {}, these points are of study {} (another version of the study \
                 file or its experiment); give another `--output`, or remove the folder",
                dir.display(),
                held[0].study,
                points[0].study
            );
        }
        return Ok(());
    }
    if points.len() == points[0].count {
        write_atomically(&plan_path, &points_jsonl(points))
            .with_context(|| format!("cannot write {}", plan_path.display()))?;
    }
    Ok(())
}

/// Removes what killed runs left in `dir/points` (temporary point folders); only
/// while the study holds the folder's lock.
fn remove_leftovers(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir.join(POINTS_DIR)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Sets the size of the worker pool, as `rodilc run --threads` does.
fn configure_threads(threads: Option<usize>) -> Result<()> {
    if let Some(threads) = threads {
        crate::configure_threads(threads)?;
    }
    Ok(())
}

fn run_study(file: &Path, args: &StudyArgs) -> Result<()> {
    let shard = shard_of(args.shard.as_deref())?;
    let dir = args.output.clone().unwrap_or_else(|| default_output(file));
    let Plan {
        points,
        experiment_text: text,
        experiments,
    } = load_plan(file, &dir)?;
    configure_threads(args.execution.threads)?;
    let _lock = runtime::output::lock_output(&dir).map_err(anyhow::Error::msg)?;
    prepare_dir(&dir, &points)?;
    remove_leftovers(&dir);
    runtime::interrupt::install_handler().map_err(anyhow::Error::msg)?;
    let selected: Vec<(&PlannedPoint, &Experiment)> = points
        .iter()
        .zip(&experiments)
        .filter(|(p, _)| shard.is_none_or(|s| s.contains(p.index)))
        .collect();
    let records = read_records(&dir, &selected.iter().map(|s| s.0).collect::<Vec<_>>());
    let todo: Vec<(&PlannedPoint, &Experiment)> = selected
        .iter()
        .zip(records)
        .filter(|(_, r)| r.as_ref().is_none_or(|r| r.status != PointStatus::Ok))
        .map(|(s, _)| *s)
        .collect();
    outln!(
        "study {}: {} points, {} to run, {} done before",
        points[0].study,
        selected.len(),
        todo.len(),
        selected.len() - todo.len()
    );
    let started = Instant::now();
    let progress = Progress::new(todo.len(), args.quiet);
    // the outcomes of the points run here, kept for the results instead of read back
    let outcomes: Mutex<HashMap<String, Outcome>> = Mutex::new(HashMap::new());
    let run = |(p, experiment): &(&PlannedPoint, &Experiment)| {
        if runtime::interrupt::requested() {
            return;
        }
        let ended = run_one(p, (*experiment).clone(), &text, &dir, args.execution.rrd);
        progress.finished(p, &ended);
        if let Ok(PointEnd::Ran(_, outcome)) = ended {
            let mut outcomes = outcomes.lock().unwrap_or_else(|e| e.into_inner());
            outcomes.insert(p.hash.clone(), outcome);
        }
    };
    if args.one_point_at_a_time {
        todo.iter().for_each(run);
    } else {
        todo.par_iter().for_each(run);
    }
    progress.bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let failed = progress.failed.load(Ordering::SeqCst);
    let ran = progress.done.load(Ordering::SeqCst);
    outln!(
        "ran {ran} points in {elapsed:.2} s ({:.3} points/s)",
        ran as f64 / elapsed.max(1e-9)
    );
    let mut outcomes = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
    let collected = write_collected(&dir, collect_with(&dir, &points, &mut outcomes))?;
    if args.execution.rrd {
        record_study(&dir, &collected)?;
    }
    if runtime::interrupt::requested() {
        errln!("interrupted: the finished points are kept; run the study again to go on");
        std::process::exit(runtime::interrupt::EXIT_CODE);
    }
    if failed > 0 {
        bail!("{failed} points failed (their errors are in results.csv); the others ran");
    }
    Ok(())
}

/// The study's progress bar and counters.
struct Progress {
    bar: indicatif::ProgressBar,
    done: AtomicUsize,
    failed: AtomicUsize,
}

impl Progress {
    fn new(total: usize, quiet: bool) -> Self {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(total as u64)
        };
        let style = indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} points, eta {eta}  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_message("0 failed");
        Progress {
            bar,
            done: AtomicUsize::new(0),
            failed: AtomicUsize::new(0),
        }
    }

    fn finished(&self, point: &PlannedPoint, outcome: &Result<PointEnd>) {
        let failure = match outcome {
            Ok(PointEnd::Ran(record, _)) if record.status == PointStatus::Ok => None,
            Ok(PointEnd::Ran(record, _)) => Some(record.error.clone().unwrap_or_default()),
            Ok(PointEnd::Interrupted) => return,
            Err(e) => Some(format!("{e:#}")),
        };
        self.done.fetch_add(1, Ordering::SeqCst);
        if let Some(error) = failure {
            let failed = self.failed.fetch_add(1, Ordering::SeqCst) + 1;
            self.bar.set_message(format!("{failed} failed"));
            self.bar
                .suspend(|| errln!("error: point {} failed: {error}", point.index));
        }
        self.bar.inc(1);
    }
}

/// Writes the results of `collected` into the study folder and prints its table.
fn write_collected(dir: &Path, collected: Collected) -> Result<Collected> {
    let (summary, files) = write_study_results(dir, &collected).map_err(|e| {
        anyhow::anyhow!(
            "cannot write the study's results to {}: {}",
            dir.display(),
            robot::diagnostic::io_reason(&e)
        )
    })?;
    out!("{}", summary_table(&summary));
    for f in files {
        outln!("  {}", f.display());
    }
    Ok(collected)
}

/// Writes the study's recording, `study.rrd` in `dir`.
fn record_study(dir: &Path, collected: &Collected) -> Result<()> {
    let path = dir.join(STUDY_RRD);
    recording::study::record_study(&path, collected)
        .with_context(|| format!("cannot write the study's recording {}", path.display()))?;
    outln!("  {}", path.display());
    Ok(())
}

fn collect_cmd(dir: &Path, rrd: bool) -> Result<()> {
    let plan_path = dir.join(PLAN_FILE);
    let text = std::fs::read_to_string(&plan_path).map_err(|e| {
        anyhow::anyhow!(
            "cannot read {}: {}; a study's output folder gets it from `rodilc study` or \
             `rodilc study run-point`",
            plan_path.display(),
            robot::diagnostic::io_reason(&e)
        )
    })?;
    let points = read_points_jsonl(&text, &plan_path)?;
    let collected = write_collected(dir, collect(dir, &points))?;
    if rrd {
        record_study(dir, &collected)?;
    }
    Ok(())
}

fn run_point(
    file: &Path,
    index: usize,
    output: Option<PathBuf>,
    execution: Execution,
) -> Result<()> {
    let text = robot::input::read_text(file)
        .map_err(|e| anyhow::anyhow!("cannot read the points file {}: {e}", file.display()))?;
    let points = read_points_jsonl(&text, file)?;
    let Some(point) = points.iter().find(|p| p.index == index) else {
        let count = points[0].count;
        let held = if points.len() == count {
            format!("indices 0 to {}", count - 1)
        } else {
            let some: Vec<String> = points.iter().take(5).map(|p| p.index.to_string()).collect();
            let more = if points.len() > 5 { ", ..." } else { "" };
            format!("indices {}{more}", some.join(", "))
        };
        bail!(
            "--index {index}: out of range; {} holds {} of the study's {count} points ({held})",
            file.display(),
            points.len(),
        );
    };
    let dir = output.unwrap_or_else(|| PathBuf::from(&point.output));
    let text = experiment_text(point).map_err(anyhow::Error::msg)?;
    configure_threads(execution.threads)?;
    prepare_dir(&dir, &points)?;
    if read_record(&dir, point).is_some_and(|r| r.status == PointStatus::Ok) {
        outln!(
            "point {index} was done before: {}",
            point_dir(&dir, &point.hash).display()
        );
        return Ok(());
    }
    let ended = match parse_point(point, &text) {
        Ok(experiment) => run_one(point, experiment, &text, &dir, execution.rrd)?,
        Err(error) => record_failure(point, &dir, &error)?,
    };
    match ended {
        PointEnd::Interrupted => std::process::exit(runtime::interrupt::EXIT_CODE),
        PointEnd::Ran(record, _) => match record.status {
            PointStatus::Ok => outln!(
                "point {index} ran in {:.2} s: {}",
                record.wall_time_s,
                point_dir(&dir, &point.hash).display()
            ),
            PointStatus::Failed => {
                bail!("point {index} failed: {}", record.error.unwrap_or_default())
            }
        },
    }
    Ok(())
}

/// How running one point ended.
enum PointEnd {
    /// It ran (or failed) and its folder is in place, with what the folder says.
    Ran(PointRecord, Outcome),
    /// Ctrl-C stopped it: nothing was kept.
    Interrupted,
}

/// The experiment of `point`, resolved by the reader from the base `text`.
fn parse_point(point: &PlannedPoint, text: &str) -> Result<Experiment, String> {
    let source = Path::new(&point.experiment);
    Experiment::parse(
        text,
        source,
        &experiment_stem(source),
        &point.overrides,
        &registered_robots(),
    )
    .map_err(|errors| errors.to_string())
}

/// Records `point` as failed with `error` before it could run (its experiment does
/// not resolve), in its folder as [`run_one`] does.
fn record_failure(point: &PlannedPoint, dir: &Path, error: &str) -> Result<PointEnd> {
    finish_point(point, dir, Some(error.to_string()), None, 0.0)
}

/// Runs `point`, whose resolved experiment is `experiment` (`text` the base
/// experiment's), into `dir/points/<hash>/`: a temporary sibling folder receives the
/// result files and `point.json`, then is renamed into place, so that a killed run
/// never leaves a folder that looks finished. The caller has checked that the point
/// has no finished folder.
fn run_one(
    point: &PlannedPoint,
    experiment: Experiment,
    text: &str,
    dir: &Path,
    rrd: bool,
) -> Result<PointEnd> {
    let temporary = temporary_dir(dir, point);
    let _ = std::fs::remove_dir_all(&temporary);
    std::fs::create_dir_all(&temporary)
        .with_context(|| format!("cannot create {}", temporary.display()))?;
    let started = Instant::now();
    let (error, result) = match execute(point, experiment, text, &temporary, rrd) {
        Ok(Some(result)) => (None, Some(result)),
        Ok(None) => {
            let _ = std::fs::remove_dir_all(&temporary);
            return Ok(PointEnd::Interrupted);
        }
        Err(e) => (Some(format!("{e:#}")), None),
    };
    let wall_time_s = started.elapsed().as_secs_f64();
    finish_point(point, dir, error, result.as_ref(), wall_time_s)
}

/// The hidden folder a point runs into before it is renamed into place.
fn temporary_dir(dir: &Path, point: &PlannedPoint) -> PathBuf {
    dir.join(POINTS_DIR)
        .join(format!(".{}.{}.tmp", point.hash, std::process::id()))
}

/// Writes `point.json` into the point's temporary folder (created when missing) and
/// renames the folder into place; the outcome is `result`'s when this folder is the
/// one in place, else the folder's.
fn finish_point(
    point: &PlannedPoint,
    dir: &Path,
    error: Option<String>,
    result: Option<&runtime::run::ExperimentResult>,
    wall_time_s: f64,
) -> Result<PointEnd> {
    let temporary = temporary_dir(dir, point);
    std::fs::create_dir_all(&temporary)
        .with_context(|| format!("cannot create {}", temporary.display()))?;
    let record = PointRecord {
        study: point.study.clone(),
        version: PLAN_VERSION,
        index: point.index,
        hash: point.hash.clone(),
        overrides: point.overrides.clone(),
        status: if error.is_some() {
            PointStatus::Failed
        } else {
            PointStatus::Ok
        },
        error,
        wall_time_s,
    };
    let json = serde_json::to_string_pretty(&record)? + "\n";
    std::fs::write(temporary.join(POINT_FILE), json)
        .with_context(|| format!("cannot write {}", temporary.join(POINT_FILE).display()))?;
    let target = point_dir(dir, &point.hash);
    let outcome = if put_in_place(dir, point, &temporary, &target)? {
        run_outcome(result, &record)
    } else {
        collect(dir, std::slice::from_ref(point))
            .outcomes
            .pop()
            .unwrap_or(Outcome::Missing)
    };
    Ok(PointEnd::Ran(record, outcome))
}

/// Renames the finished `temporary` folder to `target`, replacing a failed point's
/// folder; when another process finished the point meanwhile, keeps its folder
/// (`false`).
fn put_in_place(dir: &Path, point: &PlannedPoint, temporary: &Path, target: &Path) -> Result<bool> {
    if std::fs::rename(temporary, target).is_ok() {
        return Ok(true);
    }
    if read_record(dir, point).is_some_and(|r| r.status == PointStatus::Ok) {
        let _ = std::fs::remove_dir_all(temporary);
        return Ok(false);
    }
    let old = temporary.with_extension("old");
    let _ = std::fs::remove_dir_all(&old);
    if target.exists() {
        std::fs::rename(target, &old)
            .with_context(|| format!("cannot replace {}", target.display()))?;
    }
    std::fs::rename(temporary, target)
        .with_context(|| format!("cannot rename {} into place", temporary.display()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(true)
}

/// Runs `experiment` (the resolved experiment of `point`) with its result files in
/// `folder`, as `rodilc run` does; `None` when Ctrl-C stopped it.
fn execute(
    point: &PlannedPoint,
    mut experiment: Experiment,
    text: &str,
    folder: &Path,
    rrd: bool,
) -> Result<Option<runtime::run::ExperimentResult>> {
    let limits = runtime::experiment::limits::check_experiment_limits(&experiment);
    if let Some(message) = limits.error_message(&experiment.robot) {
        bail!("{}: {message}", point.experiment);
    }
    experiment.output = folder.to_path_buf();
    let mut recorder = if rrd {
        let config = recording::RecordingConfig {
            recording_name: experiment.name.clone(),
            rrd: Some(folder.join(recording::DEFAULT_RRD_NAME)),
            spawn: false,
            connect: None,
            series_stride: None,
            arm_frames: recording::RecordingConfig::ARM_FRAMES,
        };
        let document = recording::ExperimentDocument {
            path: point.experiment.clone(),
            text: text.to_string(),
            overrides: point.overrides.clone(),
        };
        Some(QuietRecorder(
            recording::RerunObserver::new(config, document)
                .context("cannot start the rerun recording")?,
        ))
    } else {
        None
    };
    let started_at = crate::start_time();
    let started = Instant::now();
    let result =
        runtime::run::run_experiment(&experiment, &mut recorder).map_err(crate::run_error)?;
    if result.interrupted {
        return Ok(None);
    }
    let failure = recorder.and_then(|r| crate::recording_args::failure(r.0.finish()));
    let facts = crate::run_facts(&point.overrides, started_at, started.elapsed());
    runtime::output::write_results_to(&result, folder, &facts).map_err(|e| {
        anyhow::anyhow!(
            "cannot write the results to {}: {}",
            folder.display(),
            robot::diagnostic::io_reason(&e)
        )
    })?;
    if let Some(failure) = failure {
        bail!("{}", failure.message(true));
    }
    Ok(Some(result))
}

/// A point's recorder without its "recording: PATH" line (the path is the point's
/// temporary folder): the recording is ended by `finish`, not by `run_finished`.
struct QuietRecorder(recording::RerunObserver);

impl runtime::observer::Observer for QuietRecorder {
    fn case_started(&mut self, case: &runtime::observer::CaseInfo) {
        self.0.case_started(case);
    }
    fn swarm_iteration(
        &mut self,
        case: &runtime::observer::CaseInfo,
        swarm: &runtime::observer::SwarmSnapshot<'_>,
    ) {
        self.0.swarm_iteration(case, swarm);
    }
    fn trial_finished(
        &mut self,
        case: &runtime::observer::CaseInfo,
        record: &runtime::observer::TrialRecord,
        series: &runtime::observer::TrialSeries,
    ) {
        self.0.trial_finished(case, record, series);
    }
    fn case_finished(&mut self, case: &runtime::observer::CaseInfo, first: Option<usize>) {
        self.0.case_finished(case, first);
    }
}
