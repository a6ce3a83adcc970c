//! `rodilc compare DIR...`: the cases of several runs side by side, one column per
//! run folder, read from each folder's `summary.json` (docs/method.md §5 lists what
//! a run's results hold): the run's experiment, overrides and wall time, and per case
//! the first converged trial, the final trial's max |e_i| per joint in the joint's
//! unit and its cost. Every folder is checked before anything is printed.

use anyhow::{bail, Result};
use clap::Args;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `rodilc compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Output folders of `rodilc run` (each holds the run's summary.json)
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
}

/// What one run folder's `summary.json` says.
#[derive(Debug)]
struct RunColumn {
    folder: String,
    experiment: String,
    overrides: Vec<String>,
    robot: String,
    seed: u64,
    units: Vec<String>,
    bounds: Vec<f64>,
    wall_time_s: f64,
    threads: u64,
    started: String,
    cases: Vec<CaseColumn>,
}

#[derive(Debug)]
struct CaseColumn {
    name: String,
    trials: usize,
    first_converged_trial: Option<u64>,
    final_max_abs_error: Vec<f64>,
    /// `None`: the final trial diverged.
    final_cost: Option<f64>,
}

pub fn compare(args: &CompareArgs) -> Result<()> {
    let mut runs = Vec::new();
    let mut problems = 0;
    for dir in &args.dirs {
        match read_run(dir) {
            Ok(run) => runs.push(run),
            Err(message) => {
                errln!("error: {message}");
                problems += 1;
            }
        }
    }
    if problems > 0 {
        let noun = if problems == 1 { "folder" } else { "folders" };
        bail!("cannot compare: {problems} {noun} (above) are not run folders");
    }
    out!("{}", table(&runs));
    Ok(())
}

/// The run in `dir`, or the message (with its `help:` line) saying why it is not one.
fn read_run(dir: &Path) -> Result<RunColumn, String> {
    let shown = dir.display();
    let help_run = "  help: give the output folders of `rodilc run` (results/<name>, or results/<name>+<hash> for a run with `--set`)";
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is a file, not a run folder"
        } else {
            "no such folder"
        };
        return Err(format!("{shown}: {what}\n{help_run}"));
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|_| format!("{shown} is not a run folder: it has no summary.json\n{help_run}"))?;
    let summary: Value = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{} is not valid json: {e}\n  help: the run that wrote it was cut short; run it again",
            path.display()
        )
    })?;
    if summary.get("groups").is_some() {
        return Err(format!(
            "{shown} is a study's folder, not a run's\n  help: compare the study's points ({shown}/points/<hash>) or read {shown}/results.csv"
        ));
    }
    parse_run(&summary, dir).ok_or_else(|| {
        format!(
            "{} is not the summary of a run of this rodilc (it lacks `provenance` or `run`)\n  help: run the experiment again with this rodilc to record what `compare` shows",
            path.display()
        )
    })
}

fn strings(value: &Value) -> Option<Vec<String>> {
    value
        .as_array()?
        .iter()
        .map(|v| v.as_str().map(str::to_string))
        .collect()
}

fn numbers(value: &Value) -> Option<Vec<f64>> {
    value.as_array()?.iter().map(Value::as_f64).collect()
}

fn parse_run(summary: &Value, dir: &Path) -> Option<RunColumn> {
    let provenance = summary.get("provenance")?;
    let run = summary.get("run")?;
    let mut cases = Vec::new();
    for case in summary.get("cases")?.as_array()? {
        let trials = case.get("trials")?.as_array()?;
        let last = trials.last()?;
        cases.push(CaseColumn {
            name: case.get("name")?.as_str()?.to_string(),
            trials: trials.len().saturating_sub(1),
            first_converged_trial: case.get("first_converged_trial")?.as_u64(),
            final_max_abs_error: numbers(last.get("max_abs_error")?)?,
            final_cost: last.get("cost")?.as_f64(),
        });
    }
    Some(RunColumn {
        folder: dir.display().to_string(),
        experiment: summary.get("experiment")?.as_str()?.to_string(),
        overrides: strings(provenance.get("overrides")?)?,
        robot: summary.get("robot")?.as_str()?.to_string(),
        seed: summary.get("seed")?.as_u64()?,
        units: strings(summary.get("joint_units")?)?,
        bounds: numbers(summary.get("error_bound")?)?,
        wall_time_s: run.get("wall_time_s")?.as_f64()?,
        threads: run.get("threads")?.as_u64()?,
        started: run.get("started")?.as_str()?.to_string(),
        cases,
    })
}

/// The rows of the table: a label and one cell per run.
type Row = (String, Vec<String>);

fn run_rows(runs: &[RunColumn]) -> Vec<Row> {
    let cells = |f: &dyn Fn(&RunColumn) -> String| runs.iter().map(f).collect::<Vec<_>>();
    fn units(r: &RunColumn) -> Vec<&str> {
        r.units.iter().map(String::as_str).collect()
    }
    vec![
        ("experiment".into(), cells(&|r| r.experiment.clone())),
        (
            "overrides".into(),
            cells(&|r| {
                if r.overrides.is_empty() {
                    "-".into()
                } else {
                    r.overrides.join(" ")
                }
            }),
        ),
        ("robot".into(), cells(&|r| r.robot.clone())),
        ("seed".into(), cells(&|r| r.seed.to_string())),
        (
            "error bound".into(),
            cells(&|r| runtime::experiment::describe_bounds(&r.bounds, &units(r))),
        ),
        (
            "wall time".into(),
            cells(&|r| format!("{:.2} s ({} threads)", r.wall_time_s, r.threads)),
        ),
        ("started".into(), cells(&|r| r.started.clone())),
    ]
}

fn case_rows(runs: &[RunColumn], name: &str) -> Vec<Row> {
    fn find<'r>(r: &'r RunColumn, name: &str) -> Option<&'r CaseColumn> {
        r.cases.iter().find(|c| c.name == name)
    }
    let case_of = |r| find(r, name);
    let cell = |f: &dyn Fn(&RunColumn, &CaseColumn) -> String| -> Vec<String> {
        runs.iter()
            .map(|r| case_of(r).map_or("-".into(), |c| f(r, c)))
            .collect()
    };
    let mut rows = vec![
        (
            "  first converged trial".to_string(),
            cell(&|_, c| {
                c.first_converged_trial
                    .map_or("never".into(), |k| k.to_string())
            }),
        ),
        ("  trials".to_string(), cell(&|_, c| c.trials.to_string())),
    ];
    let joints = runs
        .iter()
        .filter_map(|r| case_of(r).map(|c| c.final_max_abs_error.len()))
        .max()
        .unwrap_or(0);
    for i in 0..joints {
        rows.push((
            format!("  final max|e{}|", i + 1),
            cell(&|r, c| match c.final_max_abs_error.get(i) {
                Some(e) => {
                    let unit = r.units.get(i).map_or("rad", String::as_str);
                    format!("{e:.6} {unit}")
                }
                None => "-".into(),
            }),
        ));
    }
    rows.push((
        "  final cost".to_string(),
        cell(&|_, c| {
            c.final_cost
                .map_or("diverged".into(), |j| format!("{j:.5e}"))
        }),
    ));
    rows
}

/// The side-by-side table of `runs`: the runs' facts, then each case (in the order
/// the runs first name them).
fn table(runs: &[RunColumn]) -> String {
    let mut sections: Vec<(Option<String>, Vec<Row>)> = vec![(None, run_rows(runs))];
    let mut names: Vec<&str> = Vec::new();
    for case in runs.iter().flat_map(|r| &r.cases) {
        if !names.contains(&case.name.as_str()) {
            names.push(&case.name);
        }
    }
    for name in names {
        sections.push((Some(format!("case `{name}`")), case_rows(runs, name)));
    }
    let header: Vec<String> = runs.iter().map(|r| r.folder.clone()).collect();
    let label_width = sections
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|(l, _)| l.chars().count()))
        .max()
        .unwrap_or(0);
    let widths: Vec<usize> = (0..runs.len())
        .map(|i| {
            let cells = sections.iter().flat_map(|(_, rows)| rows.iter());
            cells
                .map(|(_, c)| c[i].chars().count())
                .chain([header[i].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    let line = |out: &mut String, label: &str, cells: &[String]| {
        let _ = write!(out, "{label:<label_width$}");
        for (cell, width) in cells.iter().zip(&widths) {
            let _ = write!(out, "  {cell:<width$}");
        }
        let trimmed = out.trim_end().len();
        out.truncate(trimmed);
        out.push('\n');
    };
    line(&mut out, "", &header);
    for (title, rows) in &sections {
        if let Some(title) = title {
            let _ = writeln!(out, "{title}");
        }
        for (label, cells) in rows {
            line(&mut out, label, cells);
        }
    }
    out
}
