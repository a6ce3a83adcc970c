//! A study's output folder and its aggregation: every point's folder
//! (`points/<hash>/`, the run's result files and `point.json`) read back into
//! `results.csv` (one row per point and case), `summary.json` and a table grouped
//! over seeds (success rate, median and interquartile range of the first converged
//! trial, docs/method.md §5). One code path serves the one-machine runner and
//! `rodilc study collect`.

use super::plan::PlannedPoint;
use crate::run::ExperimentResult;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The folder of the points, inside the study's output folder.
pub const POINTS_DIR: &str = "points";
/// The file that makes a point folder a finished point.
pub const POINT_FILE: &str = "point.json";
/// The plan a study's output folder belongs to.
pub const PLAN_FILE: &str = "plan.jsonl";

/// How a point ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PointStatus {
    /// The point ran to the end.
    Ok,
    /// The point's run failed.
    Failed,
}

/// `point.json`: what a finished point folder says about its run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The study's hash.
    pub study: String,
    /// The plan version the point was run under.
    pub version: u32,
    /// The point's position in the plan.
    pub index: usize,
    /// The point's hash (its folder name).
    pub hash: String,
    /// The point's `--set` overrides.
    pub overrides: Vec<String>,
    /// Whether the run finished or failed.
    pub status: PointStatus,
    /// The failure's message.
    pub error: Option<String>,
    /// Wall time of the run in s.
    pub wall_time_s: f64,
}

/// The folder of the point with `hash`.
pub fn point_dir(dir: &Path, hash: &str) -> PathBuf {
    dir.join(POINTS_DIR).join(hash)
}

/// The record of `point`'s finished folder, if there is one and it is this point's.
pub fn read_record(dir: &Path, point: &PlannedPoint) -> Option<PointRecord> {
    let text = std::fs::read_to_string(point_dir(dir, &point.hash).join(POINT_FILE)).ok()?;
    let record: PointRecord = serde_json::from_str(&text).ok()?;
    (record.hash == point.hash && record.overrides == point.overrides).then_some(record)
}

/// One case of a finished point, from its `summary.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseOutcome {
    /// The case's name.
    pub name: String,
    /// As in the run's `summary.json` (`None` when it did not converge).
    pub first_converged_trial: Option<u64>,
    /// Max |e_i| per joint at the last trial.
    pub max_abs_error: Vec<f64>,
    /// Cost of the last trial (infinite when it diverged).
    pub cost: f64,
    /// Whether any trial diverged.
    pub diverged: bool,
}

/// What a point's folder holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The point ran: its cases.
    Ok {
        /// Wall time of the run in s.
        wall_time_s: f64,
        /// Every case of the run.
        cases: Vec<CaseOutcome>,
    },
    /// The point's run failed.
    Failed {
        /// Wall time until the failure in s.
        wall_time_s: f64,
        /// The failure's message.
        error: String,
    },
    /// The point has not run (no finished folder).
    Missing,
}

/// Every point of a plan with its outcome.
#[derive(Clone, Debug)]
pub struct Collected {
    /// Every point, in plan order.
    pub points: Vec<PlannedPoint>,
    /// The outcome of each point, in the same order.
    pub outcomes: Vec<Outcome>,
}

/// Reads the outcome of every point of `points` from the study folder `dir`.
pub fn collect(dir: &Path, points: &[PlannedPoint]) -> Collected {
    collect_with(dir, points, &mut HashMap::new())
}

/// The outcome of every point of `points`: taken from `known` (by point hash) for
/// the points this process ran, read from the study folder `dir` for the others.
/// `known` holds what reading the folder would give ([`run_outcome`]), so the
/// files are those of [`collect`]; only folders that exist are read.
pub fn collect_with(
    dir: &Path,
    points: &[PlannedPoint],
    known: &mut HashMap<String, Outcome>,
) -> Collected {
    let present = point_folders(dir);
    let outcomes = points
        .iter()
        .map(|p| match known.remove(&p.hash) {
            Some(outcome) => outcome,
            None if present.contains(&p.hash) => outcome(dir, p),
            None => Outcome::Missing,
        })
        .collect();
    Collected {
        points: points.to_vec(),
        outcomes,
    }
}

/// The names of the folders in `dir/points` (one listing instead of a failed open
/// per point that has not run).
fn point_folders(dir: &Path) -> HashSet<String> {
    let Ok(entries) = std::fs::read_dir(dir.join(POINTS_DIR)) else {
        return HashSet::new();
    };
    entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// The record of every point of `points` that has a finished folder in `dir`
/// (`None` for the others), with one listing of `dir/points`.
pub fn read_records(dir: &Path, points: &[&PlannedPoint]) -> Vec<Option<PointRecord>> {
    let present = point_folders(dir);
    points
        .iter()
        .map(|p| {
            present
                .contains(&p.hash)
                .then(|| read_record(dir, p))
                .flatten()
        })
        .collect()
}

/// The outcome of a point that ran in this process, from its `record` and its
/// result in memory (`None` when it failed): the values its `summary.json` gives when read back
/// (JSON has no infinities or NaN: a non-finite error reads back as NaN, a
/// non-finite cost as infinite).
pub fn run_outcome(result: Option<&ExperimentResult>, record: &PointRecord) -> Outcome {
    let Some(result) = result.filter(|_| record.status == PointStatus::Ok) else {
        return Outcome::Failed {
            wall_time_s: record.wall_time_s,
            error: record.error.clone().unwrap_or_default(),
        };
    };
    let finite_or = |x: f64, other: f64| if x.is_finite() { x } else { other };
    let cases = result
        .cases
        .iter()
        .filter_map(|case| {
            let last = case.trials.last()?;
            Some(CaseOutcome {
                name: case.info.name.clone(),
                first_converged_trial: case.first_converged_trial.map(|k| k as u64),
                max_abs_error: last
                    .max_abs_error
                    .iter()
                    .map(|&e| finite_or(e, f64::NAN))
                    .collect(),
                cost: finite_or(last.cost, f64::INFINITY),
                diverged: case.trials.iter().any(|t| t.diverged),
            })
        })
        .collect();
    Outcome::Ok {
        wall_time_s: record.wall_time_s,
        cases,
    }
}

fn outcome(dir: &Path, point: &PlannedPoint) -> Outcome {
    let Some(record) = read_record(dir, point) else {
        return Outcome::Missing;
    };
    if record.status == PointStatus::Failed {
        return Outcome::Failed {
            wall_time_s: record.wall_time_s,
            error: record.error.unwrap_or_default(),
        };
    }
    let summary = point_dir(dir, &point.hash).join("summary.json");
    match std::fs::read_to_string(&summary)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| cases_of(&v))
    {
        Some(cases) => Outcome::Ok {
            wall_time_s: record.wall_time_s,
            cases,
        },
        None => Outcome::Failed {
            wall_time_s: record.wall_time_s,
            error: format!("{} is not a run's summary", summary.display()),
        },
    }
}

fn cases_of(summary: &serde_json::Value) -> Option<Vec<CaseOutcome>> {
    let mut out = Vec::new();
    for case in summary.get("cases")?.as_array()? {
        let trials = case.get("trials")?.as_array()?;
        let last = trials.last()?;
        let max_abs_error = last
            .get("max_abs_error")?
            .as_array()?
            .iter()
            .map(|x| x.as_f64().unwrap_or(f64::NAN))
            .collect();
        out.push(CaseOutcome {
            name: case.get("name")?.as_str()?.to_string(),
            first_converged_trial: case.get("first_converged_trial")?.as_u64(),
            max_abs_error,
            cost: last
                .get("cost")
                .and_then(|c| c.as_f64())
                .unwrap_or(f64::INFINITY),
            diverged: trials
                .iter()
                .any(|t| t.get("diverged").and_then(|d| d.as_bool()) == Some(true)),
        });
    }
    Some(out)
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The override paths of every point, in first-seen order (the columns of
/// `results.csv`).
fn label_keys(points: &[PlannedPoint]) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for p in points {
        for (k, _) in &p.labels {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    keys
}

/// `results.csv`: one row per point and case (one row with the error for a failed
/// or missing point).
pub fn results_csv(collected: &Collected) -> String {
    let keys = label_keys(&collected.points);
    let joints = collected
        .outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Ok { cases, .. } => cases.iter().map(|c| c.max_abs_error.len()).max(),
            _ => None,
        })
        .max()
        .unwrap_or(0);
    let mut out = String::from("point,hash,status");
    for k in &keys {
        let _ = write!(out, ",{}", csv_field(k));
    }
    out.push_str(",seed,case,first_converged_trial");
    for i in 1..=joints {
        let _ = write!(out, ",max_abs_error_{i}");
    }
    out.push_str(",cost,diverged,wall_time_s,error\n");
    for (point, outcome) in collected.points.iter().zip(&collected.outcomes) {
        let mut head = format!("{},{}", point.index, point.hash);
        let status = match outcome {
            Outcome::Ok { .. } => "ok",
            Outcome::Failed { .. } => "failed",
            Outcome::Missing => "missing",
        };
        let _ = write!(head, ",{status}");
        for k in &keys {
            let value = point.labels.iter().find(|(key, _)| key == k);
            let _ = write!(head, ",{}", csv_field(value.map_or("", |(_, v)| v)));
        }
        let seed = point.seed.map(|s| s.to_string()).unwrap_or_default();
        let _ = write!(head, ",{seed}");
        match outcome {
            Outcome::Ok { wall_time_s, cases } => {
                for case in cases {
                    let first = case
                        .first_converged_trial
                        .map(|k| k.to_string())
                        .unwrap_or_default();
                    let _ = write!(out, "{head},{},{first}", csv_field(&case.name));
                    for i in 0..joints {
                        match case.max_abs_error.get(i) {
                            Some(e) => {
                                let _ = write!(out, ",{e}");
                            }
                            None => out.push(','),
                        }
                    }
                    let _ = writeln!(out, ",{},{},{wall_time_s:.3},", case.cost, case.diverged);
                }
            }
            Outcome::Failed { wall_time_s, error } => {
                let _ = write!(out, "{head},,");
                out.push_str(&",".repeat(joints));
                // one line per row: the error's lines joined
                let error: Vec<&str> = error
                    .lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect();
                let _ = writeln!(out, ",,,{wall_time_s:.3},{}", csv_field(&error.join("; ")));
            }
            Outcome::Missing => {
                let _ = write!(out, "{head},,");
                out.push_str(&",".repeat(joints));
                out.push_str(",,,,not run\n");
            }
        }
    }
    out
}

/// Median and quartiles (linear interpolation between order statistics).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quartiles {
    /// The first quartile.
    pub q1: f64,
    /// The median.
    pub median: f64,
    /// The third quartile.
    pub q3: f64,
    /// `q3 - q1`.
    pub iqr: f64,
}

/// The quartiles of `values` (`None` when there are none).
pub fn quartiles(values: &[f64]) -> Option<Quartiles> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let at = |p: f64| {
        let h = (v.len() - 1) as f64 * p;
        let lo = h.floor() as usize;
        let hi = (lo + 1).min(v.len() - 1);
        v[lo] + (h - lo as f64) * (v[hi] - v[lo])
    };
    if v.is_empty() {
        return None;
    }
    let (q1, median, q3) = (at(0.25), at(0.5), at(0.75));
    Some(Quartiles {
        q1,
        median,
        q3,
        iqr: q3 - q1,
    })
}

/// One group of `summary.json`: the points that differ only in their seed, one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    /// The overrides the group shares, `[path, value]`.
    pub overrides: Vec<(String, String)>,
    /// The case's name.
    pub case: String,
    /// Points of the group that ran (one per seed).
    pub runs: usize,
    /// Points whose run failed.
    pub failed: usize,
    /// Points that have not run.
    pub missing: usize,
    /// Runs that converged within their trials.
    pub converged: usize,
    /// `converged / runs` (null without runs).
    pub success_rate: Option<f64>,
    /// Over the converged runs.
    pub first_converged_trial: Option<Quartiles>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StudySummary {
    /// The study's hash.
    pub study: String,
    /// Number of points in the plan.
    pub points: usize,
    /// Points that ran.
    pub ok: usize,
    /// Points whose run failed.
    pub failed: usize,
    /// Points that have not run.
    pub missing: usize,
    /// The groups, in plan order.
    pub groups: Vec<Group>,
}

/// The index of the group of `labels` and `case`, added when new.
fn find_group(
    groups: &mut Vec<(Group, Vec<f64>)>,
    labels: &[(String, String)],
    case: &str,
) -> usize {
    if let Some(i) = groups
        .iter()
        .position(|(g, _)| g.overrides == labels && g.case == case)
    {
        return i;
    }
    groups.push((
        Group {
            overrides: labels.to_vec(),
            case: case.to_string(),
            runs: 0,
            failed: 0,
            missing: 0,
            converged: 0,
            success_rate: None,
            first_converged_trial: None,
        },
        Vec::new(),
    ));
    groups.len() - 1
}

/// The summary over seeds of `collected`.
pub fn summarise(collected: &Collected) -> StudySummary {
    let mut groups: Vec<(Group, Vec<f64>)> = Vec::new();
    let mut counts = (0, 0, 0);
    for (point, outcome) in collected.points.iter().zip(&collected.outcomes) {
        match outcome {
            Outcome::Ok { cases, .. } => {
                counts.0 += 1;
                for case in cases {
                    let i = find_group(&mut groups, &point.labels, &case.name);
                    groups[i].0.runs += 1;
                    if let Some(k) = case.first_converged_trial {
                        groups[i].0.converged += 1;
                        groups[i].1.push(k as f64);
                    }
                }
            }
            Outcome::Failed { .. } => {
                counts.1 += 1;
                let i = find_group(&mut groups, &point.labels, "");
                groups[i].0.failed += 1;
            }
            Outcome::Missing => {
                counts.2 += 1;
                let i = find_group(&mut groups, &point.labels, "");
                groups[i].0.missing += 1;
            }
        }
    }
    let groups = groups
        .into_iter()
        .map(|(mut g, firsts)| {
            g.success_rate = (g.runs > 0).then(|| g.converged as f64 / g.runs as f64);
            g.first_converged_trial = quartiles(&firsts);
            g
        })
        .collect();
    StudySummary {
        study: collected
            .points
            .first()
            .map_or(String::new(), |p| p.study.clone()),
        points: collected.points.len(),
        ok: counts.0,
        failed: counts.1,
        missing: counts.2,
        groups,
    }
}

/// The summary as a table for the terminal.
pub fn summary_table(summary: &StudySummary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "study {}: {} points, {} ran, {} failed, {} not run",
        summary.study, summary.points, summary.ok, summary.failed, summary.missing
    );
    let _ = writeln!(
        out,
        "{:<40} {:<10} {:>5} {:>8} {:>8} {:>8} {:>8}",
        "overrides", "case", "runs", "success", "median", "q1", "q3"
    );
    for g in &summary.groups {
        let labels: Vec<String> = g
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        let labels = if labels.is_empty() {
            "(base)".to_string()
        } else {
            labels.join(" ")
        };
        if g.case.is_empty() {
            let _ = writeln!(
                out,
                "{labels:<40} {:<10} {} failed, {} not run",
                "-", g.failed, g.missing
            );
            continue;
        }
        let rate = g
            .success_rate
            .map_or("-".to_string(), |r| format!("{:.0} %", 100.0 * r));
        let q = |f: fn(&Quartiles) -> f64| {
            g.first_converged_trial
                .as_ref()
                .map_or("-".to_string(), |q| format!("{:.1}", f(q)))
        };
        let _ = writeln!(
            out,
            "{labels:<40} {:<10} {:>5} {rate:>8} {:>8} {:>8} {:>8}",
            g.case,
            g.runs,
            q(|q| q.median),
            q(|q| q.q1),
            q(|q| q.q3)
        );
    }
    out
}

/// Writes `text` to `path` whole or not at all: a temporary sibling renamed into place.
pub fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    let temporary = crate::output::temporary_sibling(path);
    std::fs::write(&temporary, text)?;
    std::fs::rename(&temporary, path)
}

/// Writes `results.csv` and `summary.json` of `collected` into `dir`, each
/// atomically; returns the summary and the paths.
pub fn write_study_results(
    dir: &Path,
    collected: &Collected,
) -> std::io::Result<(StudySummary, Vec<PathBuf>)> {
    let summary = summarise(collected);
    let csv = dir.join("results.csv");
    write_atomically(&csv, &results_csv(collected))?;
    let json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).expect("a summary is plain data") + "\n";
    write_atomically(&json, &text)?;
    Ok((summary, vec![csv, json]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        let q = quartiles(&[7.0, 1.0, 3.0, 5.0]).unwrap();
        assert_eq!((q.q1, q.median, q.q3, q.iqr), (2.5, 4.0, 5.5, 3.0));
        let q = quartiles(&[4.0]).unwrap();
        assert_eq!((q.q1, q.median, q.q3), (4.0, 4.0, 4.0));
        assert!(quartiles(&[]).is_none());
    }

    #[test]
    fn csv_fields_with_commas_are_quoted() {
        assert_eq!(csv_field("[0.1, 0.2]"), "\"[0.1, 0.2]\"");
        assert_eq!(csv_field("say \"x\", y"), "\"say \"\"x\"\", y\"");
        assert_eq!(csv_field("1.15"), "1.15");
    }
}
