//! Reading a finished run's folder for `rodilc plot` (docs/method.md §5.7: the figures are
//! derived from the result files alone): `summary.json` for the cases, the error bound
//! and the first converged trials; `metrics.csv`, `<case>_final_trial.csv` and
//! `<case>_swarm_history.csv` for the series, by their documented column names only.
//!
//! Every problem names the file (and for a CSV, the line and the column) it was found in.

use anyhow::{bail, Context, Result};
use runtime::output::{FINAL_TRIAL_SUFFIX, SWARM_HISTORY_SUFFIX};
use std::path::{Path, PathBuf};

/// Everything the figures of one run need.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The experiment's name (`summary.json`'s `experiment`).
    pub experiment: String,
    /// The robot's name (`summary.json`'s `robot`).
    pub robot: String,
    /// The error bound of each joint (one number in `summary.json` applies to all).
    pub bound: Vec<f64>,
    /// Units of each joint's position: `rad` (revolute) or `m` (prismatic).
    pub position_units: Vec<&'static str>,
    /// The cases, in `summary.json`'s order.
    pub cases: Vec<CaseData>,
}

impl RunData {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.bound.len()
    }

    /// Units of joint `i`'s torque or force.
    pub fn effort_unit(&self, i: usize) -> &'static str {
        if self.position_units[i] == "m" {
            "N"
        } else {
            "N·m"
        }
    }
}

/// One case of a run.
#[derive(Debug, Clone)]
pub struct CaseData {
    /// The case's name.
    pub name: String,
    /// Its gain schedule (`pso`, `constant`, ...).
    pub schedule: String,
    /// The first trial from which every joint stays below its bound.
    pub first_converged_trial: Option<usize>,
    /// Its trials' metrics, in `metrics.csv`'s order.
    pub trials: Vec<TrialMetrics>,
    /// The final trial's time series.
    pub final_trial: FinalTrial,
    /// The swarm's history (PSO cases only).
    pub swarm: Option<Vec<SwarmIteration>>,
}

/// One trial's row of `metrics.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialMetrics {
    /// Trial number `k`.
    pub trial: usize,
    /// `max_t |e_i|` per joint.
    pub max_abs_error: Vec<f64>,
    /// The learning gains `M_i` of the trial.
    pub gains: Vec<f64>,
}

/// The columns of `<case>_final_trial.csv` the figures use.
#[derive(Debug, Clone, Default)]
pub struct FinalTrial {
    /// Time of each sample, in seconds.
    pub t: Vec<f64>,
    /// `e_i(t)` per joint (outer index the joint).
    pub e: Vec<Vec<f64>>,
    /// Torque or force of each joint (outer index the joint).
    pub torque: Vec<Vec<f64>>,
}

/// One row of `<case>_swarm_history.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SwarmIteration {
    /// The trial the swarm tuned gains for.
    pub trial: usize,
    /// The swarm's iteration.
    pub iteration: usize,
    /// The best cost found so far in this trial's search.
    pub best_cost: f64,
}

/// Reads the run in `folder`.
pub fn read_run(folder: &Path) -> Result<RunData> {
    let summary_path = folder.join("summary.json");
    if !folder.is_dir() {
        bail!(
            "{} is not a folder\nhelp: give the output folder of a `rodilc run`, e.g. results/paper",
            folder.display()
        );
    }
    if !summary_path.is_file() {
        bail!("{}", not_a_run_message(folder));
    }
    let summary = Summary::read(&summary_path)?;
    let metrics_path = folder.join("metrics.csv");
    let metrics = Table::read(&metrics_path)?;
    let dof = metrics.count_columns("max_abs_error_");
    if dof == 0 {
        bail!(
            "{}:1: no `max_abs_error_1` column in the header\nhelp: the file must be a `metrics.csv` written by `rodilc run`",
            metrics_path.display()
        );
    }
    let bound = summary.bound(dof)?;
    let mut cases = Vec::new();
    for (name, schedule, first_converged_trial) in &summary.cases {
        let trials = case_metrics(&metrics, name, dof)?;
        let final_path = folder.join(format!("{name}{FINAL_TRIAL_SUFFIX}"));
        let final_trial = read_final_trial(&final_path, dof)?;
        let swarm_path = folder.join(format!("{name}{SWARM_HISTORY_SUFFIX}"));
        let swarm = if swarm_path.is_file() {
            Some(read_swarm(&swarm_path)?)
        } else {
            None
        };
        cases.push(CaseData {
            name: name.clone(),
            schedule: schedule.clone(),
            first_converged_trial: *first_converged_trial,
            trials,
            final_trial,
            swarm,
        });
    }
    Ok(RunData {
        experiment: summary.experiment,
        position_units: position_units(&summary.robot, dof),
        robot: summary.robot,
        bound,
        cases,
    })
}

/// Why `folder` (which has no `summary.json`) is not a run, with the runs inside it if any.
fn not_a_run_message(folder: &Path) -> String {
    let mut inside: Vec<String> = std::fs::read_dir(folder)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().join("summary.json").is_file())
        .map(|e| e.path().display().to_string())
        .collect();
    inside.sort();
    let help = if inside.is_empty() {
        "help: give the output folder of a `rodilc run`, e.g. results/paper".to_string()
    } else {
        format!("help: the runs inside it: {}", inside.join(", "))
    };
    format!(
        "{} is not a run folder: it has no summary.json\n{help}",
        folder.display()
    )
}

/// Units of each joint's position, from the generated robot of that name (`rad` for
/// every joint of a robot this build does not know).
fn position_units(robot: &str, dof: usize) -> Vec<&'static str> {
    let known = generated::ROBOTS
        .iter()
        .find(|r| r.name == robot)
        .map_or_else(Vec::new, |r| r.position_units());
    (0..dof)
        .map(|i| known.get(i).copied().unwrap_or("rad"))
        .collect()
}

/// The parts of `summary.json` the figures use.
struct Summary {
    path: PathBuf,
    experiment: String,
    robot: String,
    error_bound: serde_json::Value,
    /// name, schedule, first converged trial
    cases: Vec<(String, String, Option<usize>)>,
}

impl Summary {
    fn read(path: &Path) -> Result<Summary> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            let reason = e.to_string();
            let reason = reason.split(" at line ").next().unwrap_or_default();
            anyhow::anyhow!(
                "{}:{}:{}: not valid JSON: {reason}\nhelp: the file must be a summary.json written by `rodilc run`",
                path.display(),
                e.line(),
                e.column()
            )
        })?;
        let shown = path.display();
        let text_field = |key: &str| -> String {
            json.get(key)
                .and_then(|v| v.as_str())
                .unwrap_or("")
                .to_string()
        };
        let Some(cases_json) = json.get("cases").and_then(|c| c.as_array()) else {
            bail!("{shown}: no `cases` list\nhelp: the file must be a summary.json written by `rodilc run`");
        };
        let mut cases = Vec::new();
        for (index, case) in cases_json.iter().enumerate() {
            let Some(name) = case.get("name").and_then(|n| n.as_str()) else {
                bail!("{shown}: `cases.{index}` has no `name`");
            };
            let schedule = case.get("schedule").and_then(|s| s.as_str()).unwrap_or("");
            let first = case
                .get("first_converged_trial")
                .and_then(|k| k.as_u64())
                .map(|k| k as usize);
            cases.push((name.to_string(), schedule.to_string(), first));
        }
        if cases.is_empty() {
            bail!("{shown}: the run has no cases");
        }
        Ok(Summary {
            path: path.to_path_buf(),
            experiment: text_field("experiment"),
            robot: text_field("robot"),
            error_bound: json
                .get("error_bound")
                .cloned()
                .unwrap_or(serde_json::Value::Null),
            cases,
        })
    }

    /// The bound of each of `dof` joints: `error_bound` as one number or one per joint.
    fn bound(&self, dof: usize) -> Result<Vec<f64>> {
        let shown = self.path.display();
        let positive = |v: &serde_json::Value| v.as_f64().filter(|b| b.is_finite() && *b > 0.0);
        match &self.error_bound {
            serde_json::Value::Array(list) => {
                let bounds: Option<Vec<f64>> = list.iter().map(positive).collect();
                match bounds {
                    Some(b) if b.len() == dof => Ok(b),
                    _ => bail!(
                        "{shown}: `error_bound` must be a positive number or a list of {dof} (one per joint), found {}",
                        self.error_bound
                    ),
                }
            }
            value => match positive(value) {
                Some(b) => Ok(vec![b; dof]),
                None => bail!(
                    "{shown}: `error_bound` must be a positive number or a list of {dof} (one per joint), found {value}"
                ),
            },
        }
    }
}

/// The rows of `metrics.csv` that belong to case `name`.
fn case_metrics(metrics: &Table, name: &str, dof: usize) -> Result<Vec<TrialMetrics>> {
    let case = metrics.column("case")?;
    let trial = metrics.column("trial")?;
    let errors = metrics.joint_columns("max_abs_error", dof)?;
    let gains = metrics.joint_columns("gain", dof)?;
    let mut trials = Vec::new();
    for row in 0..metrics.rows.len() {
        if metrics.text(row, case) != name {
            continue;
        }
        trials.push(TrialMetrics {
            trial: metrics.whole(row, trial)?,
            max_abs_error: metrics.numbers(row, &errors)?,
            gains: metrics.numbers(row, &gains)?,
        });
    }
    if trials.is_empty() {
        bail!(
            "{}: no rows of case `{name}`, which summary.json lists\nhelp: the run's files are from different runs; run it again",
            metrics.path.display()
        );
    }
    Ok(trials)
}

fn read_final_trial(path: &Path, dof: usize) -> Result<FinalTrial> {
    let table = Table::read(path)?;
    let t = table.column("t")?;
    let e = table.joint_columns("e", dof)?;
    let torque = table.joint_columns("torque", dof)?;
    let mut out = FinalTrial {
        t: Vec::with_capacity(table.rows.len()),
        e: vec![Vec::with_capacity(table.rows.len()); dof],
        torque: vec![Vec::with_capacity(table.rows.len()); dof],
    };
    for row in 0..table.rows.len() {
        out.t.push(table.number(row, t)?);
        for (i, value) in table.numbers(row, &e)?.into_iter().enumerate() {
            out.e[i].push(value);
        }
        for (i, value) in table.numbers(row, &torque)?.into_iter().enumerate() {
            out.torque[i].push(value);
        }
    }
    if out.t.is_empty() {
        bail!("{}: no samples below the header", path.display());
    }
    Ok(out)
}

fn read_swarm(path: &Path) -> Result<Vec<SwarmIteration>> {
    let table = Table::read(path)?;
    let trial = table.column("trial")?;
    let iteration = table.column("iteration")?;
    let best = table.column("best_cost")?;
    (0..table.rows.len())
        .map(|row| {
            Ok(SwarmIteration {
                trial: table.whole(row, trial)?,
                iteration: table.whole(row, iteration)?,
                best_cost: table.number(row, best)?,
            })
        })
        .collect()
}

/// A comma-separated table with a header line (the result files have no quoting).
struct Table {
    path: PathBuf,
    header: Vec<String>,
    /// line number (1-based) and fields of each data row
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    fn read(path: &Path) -> Result<Table> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
                "{} is missing from the run folder\nhelp: the run is incomplete; run it again",
                path.display()
            ),
            Err(e) => bail!(
                "cannot read {}: {}",
                path.display(),
                robot::diagnostic::io_reason(&e)
            ),
        };
        let mut lines = text.lines().enumerate();
        let Some((_, header)) = lines.next().filter(|(_, h)| !h.trim().is_empty()) else {
            bail!("{}:1: empty file, expected a header line", path.display());
        };
        let header: Vec<String> = header.split(',').map(|h| h.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (index, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<String> = line.split(',').map(|f| f.trim().to_string()).collect();
            if fields.len() != header.len() {
                bail!(
                    "{}:{}: {} fields, the header has {}\nhelp: the file is damaged or cut short; run again",
                    path.display(),
                    index + 1,
                    fields.len(),
                    header.len()
                );
            }
            rows.push((index + 1, fields));
        }
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    fn column(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}:1: no `{name}` column in the header\nhelp: the columns are documented in runtime/src/output.rs",
                self.path.display()
            )
        })
    }

    /// The columns `{prefix}_1` .. `{prefix}_{dof}`.
    fn joint_columns(&self, prefix: &str, dof: usize) -> Result<Vec<usize>> {
        (1..=dof)
            .map(|i| self.column(&format!("{prefix}_{i}")))
            .collect()
    }

    /// How many columns `{prefix}1`, `{prefix}2`, ... follow each other from 1.
    fn count_columns(&self, prefix: &str) -> usize {
        (1..)
            .take_while(|i| self.header.iter().any(|h| *h == format!("{prefix}{i}")))
            .count()
    }

    fn text(&self, row: usize, column: usize) -> &str {
        &self.rows[row].1[column]
    }

    fn number(&self, row: usize, column: usize) -> Result<f64> {
        let field = self.text(row, column);
        field.parse::<f64>().map_err(|_| {
            anyhow::anyhow!(
                "{}:{}: column `{}`: `{field}` is not a number",
                self.path.display(),
                self.rows[row].0,
                self.header[column]
            )
        })
    }

    fn whole(&self, row: usize, column: usize) -> Result<usize> {
        let field = self.text(row, column);
        field.parse::<usize>().map_err(|_| {
            anyhow::anyhow!(
                "{}:{}: column `{}`: `{field}` is not a whole number",
                self.path.display(),
                self.rows[row].0,
                self.header[column]
            )
        })
    }

    fn numbers(&self, row: usize, columns: &[usize]) -> Result<Vec<f64>> {
        columns.iter().map(|&c| self.number(row, c)).collect()
    }
}
