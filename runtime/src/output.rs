//! Result files and the printed report (docs/method.md §5: the figures the paper shows
//! must be derivable from them): `summary.json` (the run's provenance: the resolved
//! experiment, the overrides, the robot file's SHA-256, rodilc's version and commit,
//! and its timing; per case: `name`, `schedule`,
//! `trials` with `trial`, `max_abs_error`, `rms_error`, `gains`, `cost`,
//! `diverged`, `first_converged_trial` and `certificates`, docs/method.md §3.15),
//! `metrics.csv` (the same per-trial
//! metrics, one row per case and trial), `<case>_final_trial.csv` (the last
//! trial's `t`, `q_d`, `q`, `e`, `u`, `torque` per joint) and, for a PSO case,
//! `<case>_swarm_history.csv` (every swarm iteration's best and mean cost and best gains).
//!
//! Non-finite numbers (the cost of a diverged trial) are `null` in JSON and
//! `inf` / `NaN` in CSV.

use crate::observer::TrialRecord;
use crate::run::{CaseResult, ExperimentResult};
use robot::diagnostic::io_reason;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Serialize)]
struct CaseSummary<'a> {
    name: &'a str,
    schedule: &'a str,
    trials: &'a [TrialRecord],
    first_converged_trial: Option<usize>,
    /// docs/method.md §3.15; absent when the case has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    certificates: Option<&'a crate::certification::CaseCertificates>,
}

/// What a run's results cannot tell by themselves: what ran them and how. The
/// caller knows them (the command line: its version, the clock, the threads).
#[derive(Clone, Debug, PartialEq)]
pub struct RunFacts {
    /// The version of rodilc that ran it.
    pub rodilc_version: String,
    /// The git commit rodilc was built from (`unknown` when not built in a git checkout).
    pub git_revision: String,
    /// The `--set` overrides, as given and in order (already applied to the experiment).
    pub overrides: Vec<String>,
    /// When the run started: UTC, RFC 3339 (`2026-12-16T20:01:08Z`).
    pub started: String,
    /// Wall time of the run, in seconds.
    pub wall_time_s: f64,
    /// Worker threads of the swarm's simulations (the results do not depend on it).
    pub threads: usize,
}

/// Where the results come from: the same for two runs of the same resolved
/// experiment with the same rodilc and robot file.
#[derive(Serialize)]
struct Provenance<'a> {
    experiment_file: &'a str,
    overrides: &'a [String],
    /// The experiment with every field resolved (defaults and overrides applied):
    /// itself an experiment file.
    resolved_experiment: serde_json::Value,
    /// The run's identity (see [`check_results_are_ours`]).
    resolved_experiment_sha256: String,
    robot_file: &'a str,
    /// SHA-256 of the robot file's text that the robot's code was generated from.
    robot_file_sha256: String,
    rodilc_version: &'a str,
    git_revision: &'a str,
}

/// The only part of `summary.json` that differs between two runs of the same
/// experiment: when and how long it ran, on how many threads.
#[derive(Serialize)]
struct Timing<'a> {
    started: &'a str,
    wall_time_s: f64,
    threads: usize,
}

#[derive(Serialize)]
struct Summary<'a> {
    experiment: &'a str,
    source: &'a str,
    robot: &'a str,
    seed: u64,
    /// Per joint, in `joint_units`.
    error_bound: &'a [f64],
    joint_units: &'a [&'static str],
    provenance: Provenance<'a>,
    run: Timing<'a>,
    cases: Vec<CaseSummary<'a>>,
}

/// The key of `summary.json`'s volatile part (start time, wall time, threads).
pub const SUMMARY_TIMING_KEY: &str = "run";

/// SHA-256 (hex) of `text`.
fn sha256_hex(text: &str) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `summary.json` as text.
pub fn summary_json(result: &ExperimentResult, facts: &RunFacts) -> String {
    let e = &result.experiment;
    let robot = generated::ROBOTS.iter().find(|r| r.name == e.robot);
    let summary = Summary {
        experiment: &e.name,
        source: &e.source,
        robot: &e.robot,
        seed: e.seed,
        error_bound: &e.error_bound,
        joint_units: &e.joint_units,
        provenance: Provenance {
            experiment_file: &e.source,
            overrides: &facts.overrides,
            resolved_experiment: e.resolved(),
            resolved_experiment_sha256: e.resolved_sha256(),
            robot_file: robot.map_or("unknown", |r| r.source),
            robot_file_sha256: robot.map_or_else(|| "unknown".into(), |r| sha256_hex(r.yaml)),
            rodilc_version: &facts.rodilc_version,
            git_revision: &facts.git_revision,
        },
        run: Timing {
            started: &facts.started,
            wall_time_s: facts.wall_time_s,
            threads: facts.threads,
        },
        cases: result
            .cases
            .iter()
            .map(|c| CaseSummary {
                name: &c.info.name,
                schedule: c.info.schedule.name(),
                trials: &c.trials,
                first_converged_trial: c.first_converged_trial,
                certificates: c.certificates.as_ref(),
            })
            .collect(),
    };
    serde_json::to_string_pretty(&summary).expect("summary is plain data") + "\n"
}

fn columns(out: &mut String, prefix: &str, dof: usize) {
    for i in 1..=dof {
        let _ = write!(out, ",{prefix}_{i}");
    }
}

fn values(out: &mut String, v: &[f64]) {
    for x in v {
        let _ = write!(out, ",{x}");
    }
}

/// `metrics.csv` as text: one row per case and trial.
pub fn metrics_csv(result: &ExperimentResult) -> String {
    let dof = result.experiment.dof;
    let mut out = String::from("case,trial");
    for prefix in ["max_abs_error", "rms_error", "gain"] {
        columns(&mut out, prefix, dof);
    }
    out.push_str(",cost,diverged\n");
    for case in &result.cases {
        for t in &case.trials {
            let _ = write!(out, "{},{}", case.info.name, t.trial);
            values(&mut out, &t.max_abs_error);
            values(&mut out, &t.rms_error);
            values(&mut out, &t.gains);
            let _ = writeln!(out, ",{},{}", t.cost, t.diverged);
        }
    }
    out
}

/// `<case>_final_trial.csv` as text: the last trial's time series.
pub fn final_trial_csv(case: &CaseResult) -> String {
    let s = &case.final_series;
    let dof = s.dof;
    let mut out = String::from("t");
    for prefix in ["q_d", "q", "e", "u", "torque"] {
        columns(&mut out, prefix, dof);
    }
    out.push('\n');
    for (j, t) in s.t.iter().enumerate() {
        let row = j * dof..(j + 1) * dof;
        let _ = write!(out, "{t}");
        for signal in [&s.q_desired, &s.q, &s.e, &s.u, &s.torque] {
            values(&mut out, &signal[row.clone()]);
        }
        out.push('\n');
    }
    out
}

/// `<case>_swarm_history.csv` as text: one row per PSO iteration of every tuned trial
/// (`trial`, `iteration`, the swarm's `best_cost` and `best_gain_i` so far, the
/// iteration's `min_cost` and `mean_cost`).
pub fn swarm_history_csv(case: &CaseResult) -> String {
    let mut out = String::from("trial,iteration,best_cost");
    columns(&mut out, "best_gain", case.info.dof);
    out.push_str(",min_cost,mean_cost\n");
    for it in &case.swarm_history {
        let _ = write!(out, "{},{},{}", it.trial, it.iteration, it.best_cost);
        values(&mut out, &it.best_gains);
        let _ = writeln!(out, ",{},{}", it.iteration_min_cost, it.iteration_mean_cost);
    }
    out
}

/// Writes every result file into the experiment's output folder and returns
/// the paths written.
pub fn write_results(result: &ExperimentResult, facts: &RunFacts) -> std::io::Result<Vec<PathBuf>> {
    write_results_to(result, &result.experiment.output, facts)
}

/// Writes the result files into `folder` as one set, replacing the previous run's.
///
/// Where the system can swap two folders in one step (Linux's
/// `renameat2(RENAME_EXCHANGE)`), a staging folder beside `folder` receives the new
/// files and a hard link to every other entry of `folder` (the recording, the lock,
/// the user's files), and one exchange puts it in place: a process killed at any
/// point leaves the previous set or the new one, never a mix. The previous results
/// (now under the staging name) are then removed, `*_final_trial.csv` of cases this
/// run does not have included.
///
/// Elsewhere, or when `folder` holds subfolders (which cannot be hard-linked), each
/// file is written under a temporary name and renamed into place, `summary.json`
/// last: every file is always whole, and a new `summary.json` means its whole set is
/// in place, but a kill between the renames can leave new CSVs beside the previous
/// summary.
pub fn write_results_to(
    result: &ExperimentResult,
    folder: &Path,
    facts: &RunFacts,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(folder)?;
    let mut files = vec![("metrics.csv".to_string(), metrics_csv(result))];
    for case in &result.cases {
        let name = format!("{}{FINAL_TRIAL_SUFFIX}", case.info.name);
        files.push((name, final_trial_csv(case)));
        if !case.swarm_history.is_empty() {
            let name = format!("{}{SWARM_HISTORY_SUFFIX}", case.info.name);
            files.push((name, swarm_history_csv(case)));
        }
    }
    files.push(("summary.json".to_string(), summary_json(result, facts)));
    if !swap_in(folder, &files)? {
        rename_each(folder, &files)?;
    }
    // listed as a reader looks for them: the summary first
    let mut written: Vec<PathBuf> = files.iter().map(|(name, _)| folder.join(name)).collect();
    written.rotate_right(1);
    Ok(written)
}

/// Whether `name` is one of the files a run writes, and so replaces.
fn is_result_file(name: &str) -> bool {
    name == "summary.json" || name == "metrics.csv" || is_case_file(name)
}

/// Whether `name` is one of the per-case files a run writes.
fn is_case_file(name: &str) -> bool {
    name.ends_with(FINAL_TRIAL_SUFFIX) || name.ends_with(SWARM_HISTORY_SUFFIX)
}

/// Puts `files` into `folder` with one folder exchange (see [`write_results_to`]);
/// `false` when the exchange cannot be used here and nothing was changed.
fn swap_in(folder: &Path, files: &[(String, String)]) -> std::io::Result<bool> {
    let Some(name) = folder.file_name() else {
        return Ok(false);
    };
    let staging = folder.with_file_name(format!(
        ".{}.{}.staging",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&staging);
    let prepared = stage(folder, &staging, files);
    let swapped = match prepared {
        Ok(true) => exchange(&staging, folder),
        Ok(false) => Ok(false),
        Err(e) => Err(e),
    };
    // after an exchange the staging name holds the previous results; otherwise the
    // unused staging folder (hard links only: the originals stay)
    let _ = std::fs::remove_dir_all(&staging);
    swapped
}

/// Fills `staging` with the new files and a hard link to every other entry of
/// `folder`; `false` when `folder` holds an entry that cannot be linked.
fn stage(folder: &Path, staging: &Path, files: &[(String, String)]) -> std::io::Result<bool> {
    std::fs::create_dir(staging)?;
    for entry in std::fs::read_dir(folder)? {
        let entry = entry?;
        let name = entry.file_name();
        if is_result_file(&name.to_string_lossy()) {
            continue;
        }
        if entry.file_type()?.is_dir()
            || std::fs::hard_link(entry.path(), staging.join(&name)).is_err()
        {
            return Ok(false);
        }
    }
    for (name, text) in files {
        std::fs::write(staging.join(name), text)?;
    }
    Ok(true)
}

/// Swaps the folders `a` and `b` in one step; `false` where the system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<bool> {
    Ok(false)
}

/// The fallback of [`write_results_to`]: temporary names renamed one by one,
/// `summary.json` last.
fn rename_each(folder: &Path, files: &[(String, String)]) -> std::io::Result<()> {
    for (name, text) in files {
        std::fs::write(temporary_sibling(&folder.join(name)), text)?;
    }
    let paths: Vec<PathBuf> = files.iter().map(|(name, _)| folder.join(name)).collect();
    remove_stale_case_files(folder, &paths)?;
    for path in &paths {
        std::fs::rename(temporary_sibling(path), path)?;
    }
    Ok(())
}

/// Where a result file is written before it is renamed into place: a hidden sibling
/// named after the process (`.summary.json.1234.tmp`), so that readers never see a
/// half-written file under the real name.
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// File name ending of a case's final-trial series.
pub const FINAL_TRIAL_SUFFIX: &str = "_final_trial.csv";

/// The file name of a PSO case's iteration history ends in this.
pub const SWARM_HISTORY_SUFFIX: &str = "_swarm_history.csv";

/// Removes the per-case files (`*_final_trial.csv`, `*_swarm_history.csv`) of `folder`
/// that are not among `files`.
fn remove_stale_case_files(folder: &Path, files: &[PathBuf]) -> std::io::Result<()> {
    for entry in std::fs::read_dir(folder)? {
        let path = entry?.path();
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let ours = files.contains(&path);
        if is_case_file(&name) && !name.starts_with('.') && !ours {
            std::fs::remove_file(&path)?;
        }
    }
    Ok(())
}

/// Refuses to write this run's results into `folder` when it holds another run's:
/// `Ok` when it has no `summary.json`, or one whose `resolved_experiment_sha256` is
/// `experiment`'s (a rerun replaces its own results); otherwise the message (with
/// its `help:` line) that names the run the folder holds.
pub fn check_results_are_ours(
    folder: &Path,
    experiment: &crate::experiment::Experiment,
) -> Result<(), String> {
    let path = folder.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let help = "give another `--output`, remove the folder, or add `--force` to replace them";
    let summary: Option<serde_json::Value> = serde_json::from_str(&text).ok();
    let provenance = summary.as_ref().and_then(|s| s.get("provenance"));
    let held = provenance
        .and_then(|p| p.get("resolved_experiment_sha256"))
        .and_then(|h| h.as_str());
    let Some(held) = held else {
        return Err(format!(
            "{} holds results whose experiment is not recorded (a summary.json of an older rodilc, or not a run's); this run would replace them\n  help: {help}",
            folder.display()
        ));
    };
    if held == experiment.resolved_sha256() {
        return Ok(());
    }
    let text_of = |key: &str| provenance.and_then(|p| p.get(key)).and_then(|v| v.as_str());
    let name = summary
        .as_ref()
        .and_then(|s| s.get("experiment"))
        .and_then(|v| v.as_str())
        .unwrap_or("?");
    let overrides: Vec<String> = provenance
        .and_then(|p| p.get("overrides"))
        .and_then(|o| o.as_array())
        .map(|o| {
            o.iter()
                .filter_map(|v| v.as_str())
                .map(|v| format!("--set {v}"))
                .collect()
        })
        .unwrap_or_default();
    let with = if overrides.is_empty() {
        String::new()
    } else {
        format!(" with {}", overrides.join(" "))
    };
    Err(format!(
        "{} holds the results of another run (`{name}` from {}{with}); this run would replace them\n  help: {help}",
        folder.display(),
        text_of("experiment_file").unwrap_or("?"),
    ))
}

/// Name of the lock file a run holds in its output folder.
pub const LOCK_FILE: &str = ".rodilc.lock";

/// An output folder held by one run: a second run into the same folder is refused
/// while this one lives. The lock is the operating system's (`flock`), so a run that
/// is killed releases it too.
#[derive(Debug)]
pub struct OutputLock {
    _file: std::fs::File,
}

/// Creates `folder` if needed and locks it for this run; fails when the folder cannot
/// be created or written, or another run holds it.
pub fn lock_output(folder: &Path) -> Result<OutputLock, String> {
    let shown = folder.display();
    std::fs::create_dir_all(folder)
        .map_err(|e| format!("cannot create the output folder {shown}: {}", io_reason(&e)))?;
    let path = folder.join(LOCK_FILE);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| {
            format!(
                "cannot write into the output folder {shown}: {}",
                io_reason(&e)
            )
        })?;
    match file.try_lock() {
        Ok(()) => Ok(OutputLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => Err(format!(
            "another rodilc run is writing into {shown}; wait for it to finish or give another `--output`"
        )),
        Err(std::fs::TryLockError::Error(e)) => {
            Err(format!("cannot lock the output folder {shown}: {}", io_reason(&e)))
        }
    }
}

/// The per-trial table of one case and its first converged trial, for the terminal.
pub fn case_table(case: &CaseResult) -> String {
    let dof = case.info.dof;
    let bounds =
        crate::experiment::describe_bounds(&case.info.error_bounds, &case.info.joint_units);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "case `{}` ({} gains), robot {}, error bound {bounds}",
        case.info.name, case.info.schedule, case.info.robot
    );
    let _ = write!(out, "trial");
    for i in 1..=dof {
        let unit = case.info.joint_units.get(i - 1).copied().unwrap_or("rad");
        let _ = write!(out, "  {:>12}", format!("max|e{i}| {unit}"));
    }
    for i in 1..=dof {
        let _ = write!(out, "  {:>8}", format!("M{i}"));
    }
    let _ = writeln!(out, "  {:>11}", "cost");
    let mut marked = false;
    for t in &case.trials {
        let _ = write!(out, "{:>5}", t.trial);
        for e in &t.max_abs_error {
            let _ = write!(out, "  {e:>12.6}");
        }
        for g in &t.gains {
            let _ = write!(out, "  {g:>8.5}");
        }
        let _ = write!(out, "  {:>11.5e}", t.cost);
        if t.diverged {
            out.push_str("  diverged");
        } else if crate::run::below_bounds(t, &case.info.error_bounds) {
            out.push_str("  *");
            marked = true;
        }
        out.push('\n');
    }
    if marked {
        let _ = writeln!(out, "* every joint below {bounds} in that trial");
    }
    if let Some(certificates) = &case.certificates {
        out.push_str(&certificates.table(dof));
    }
    match case.first_converged_trial {
        Some(k) => {
            let _ = writeln!(
                out,
                "first trial from which every joint stays below {bounds}: {k}"
            );
        }
        None => {
            let _ = writeln!(
                out,
                "no trial from which every joint stays below {bounds} within {} trials",
                case.info.trials
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rodilc-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// On Linux the set goes in with one exchange: the user's files (and the lock,
    /// the recording) stay, the previous results go, no staging folder is left.
    #[cfg(target_os = "linux")]
    #[test]
    fn the_set_is_swapped_in_with_one_exchange() {
        let folder = scratch("swap");
        std::fs::write(folder.join("summary.json"), "old").unwrap();
        std::fs::write(folder.join("gone_final_trial.csv"), "old").unwrap();
        std::fs::write(folder.join("notes.txt"), "mine").unwrap();
        let held = lock_output(&folder).unwrap();
        let files = vec![
            ("metrics.csv".to_string(), "m".to_string()),
            ("summary.json".to_string(), "new".to_string()),
        ];
        assert!(
            swap_in(&folder, &files).unwrap(),
            "the exchange was not used"
        );
        let mut names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [".rodilc.lock", "metrics.csv", "notes.txt", "summary.json"]
        );
        assert_eq!(
            std::fs::read_to_string(folder.join("summary.json")).unwrap(),
            "new"
        );
        assert_eq!(
            std::fs::read_to_string(folder.join("notes.txt")).unwrap(),
            "mine"
        );
        // the lock moved with the folder: it is still held
        assert!(lock_output(&folder).is_err());
        drop(held);
        let parent = folder.parent().unwrap();
        let staging_left = std::fs::read_dir(parent).unwrap().flatten().any(|e| {
            e.file_name().to_string_lossy().starts_with(&format!(
                ".{}.",
                folder.file_name().unwrap().to_string_lossy()
            ))
        });
        assert!(!staging_left);
        std::fs::remove_dir_all(&folder).unwrap();
    }

    /// A folder with a subfolder cannot be staged by hard links: the files are
    /// renamed one by one instead, with the same result.
    #[test]
    fn a_folder_with_subfolders_falls_back_to_renames() {
        let folder = scratch("fallback");
        std::fs::create_dir(folder.join("plots")).unwrap();
        std::fs::write(folder.join("old_final_trial.csv"), "old").unwrap();
        let files = vec![("summary.json".to_string(), "new".to_string())];
        assert!(!swap_in(&folder, &files).unwrap());
        rename_each(&folder, &files).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["plots", "summary.json"]);
        std::fs::remove_dir_all(&folder).unwrap();
    }
}
