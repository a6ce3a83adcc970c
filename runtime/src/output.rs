//! Result files and the printed report (docs/method.md §5: the figures the paper shows
//! must be derivable from them): `summary.json` (per case: `name`, `schedule`,
//! `trials` with `trial`, `max_abs_error`, `rms_error`, `gains`, `cost`,
//! `diverged`, and `first_converged_trial`), `metrics.csv` (the same per-trial
//! metrics, one row per case and trial) and `<case>_final_trial.csv` (the last
//! trial's `t`, `q_d`, `q`, `e`, `u`, `torque` per joint).
//!
//! Non-finite numbers (the cost of a diverged trial) are `null` in JSON and
//! `inf` / `NaN` in CSV.

use crate::observer::TrialRecord;
use crate::run::{CaseResult, ExperimentResult};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Serialize)]
struct CaseSummary<'a> {
    name: &'a str,
    schedule: &'a str,
    trials: &'a [TrialRecord],
    first_converged_trial: Option<usize>,
}

#[derive(Serialize)]
struct Summary<'a> {
    experiment: &'a str,
    source: &'a str,
    robot: &'a str,
    seed: u64,
    error_bound: f64,
    cases: Vec<CaseSummary<'a>>,
}

/// `summary.json` as text.
pub fn summary_json(result: &ExperimentResult) -> String {
    let e = &result.experiment;
    let summary = Summary {
        experiment: &e.name,
        source: &e.source,
        robot: &e.robot,
        seed: e.seed,
        error_bound: e.error_bound,
        cases: result
            .cases
            .iter()
            .map(|c| CaseSummary {
                name: &c.info.name,
                schedule: c.info.schedule.name(),
                trials: &c.trials,
                first_converged_trial: c.first_converged_trial,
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

/// Writes every result file into the experiment's output folder and returns
/// the paths written.
pub fn write_results(result: &ExperimentResult) -> std::io::Result<Vec<PathBuf>> {
    write_results_to(result, &result.experiment.output)
}

pub fn write_results_to(result: &ExperimentResult, folder: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(folder)?;
    let mut files = vec![
        (folder.join("summary.json"), summary_json(result)),
        (folder.join("metrics.csv"), metrics_csv(result)),
    ];
    for case in &result.cases {
        files.push((
            folder.join(format!("{}_final_trial.csv", case.info.name)),
            final_trial_csv(case),
        ));
    }
    for (path, text) in &files {
        std::fs::write(path, text)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// The per-trial table of one case and its first converged trial, for the terminal.
pub fn case_table(case: &CaseResult) -> String {
    let dof = case.info.dof;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "case `{}` ({} gains), robot {}, error bound {}",
        case.info.name, case.info.schedule, case.info.robot, case.info.error_bound
    );
    let _ = write!(out, "trial");
    for i in 1..=dof {
        let _ = write!(out, "  {:>10}", format!("max|e{i}|"));
    }
    for i in 1..=dof {
        let _ = write!(out, "  {:>8}", format!("M{i}"));
    }
    let _ = writeln!(out, "  {:>11}", "cost");
    for t in &case.trials {
        let _ = write!(out, "{:>5}", t.trial);
        for e in &t.max_abs_error {
            let _ = write!(out, "  {e:>10.6}");
        }
        for g in &t.gains {
            let _ = write!(out, "  {g:>8.5}");
        }
        let _ = write!(out, "  {:>11.5e}", t.cost);
        if t.diverged {
            out.push_str("  diverged");
        } else if t.max_abs_error.iter().all(|&e| e < case.info.error_bound) {
            out.push_str("  *");
        }
        out.push('\n');
    }
    match case.first_converged_trial {
        Some(k) => {
            let _ = writeln!(
                out,
                "first trial from which every joint stays below {}: {k}",
                case.info.error_bound
            );
        }
        None => {
            let _ = writeln!(
                out,
                "no trial from which every joint stays below {} within {} trials",
                case.info.error_bound, case.info.trials
            );
        }
    }
    out
}
