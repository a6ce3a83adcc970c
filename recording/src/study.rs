//! The Rerun recording of a study (`rodilc study --rrd`, `study.rrd` in its output
//! folder): for every axis of the study and every case, the first converged trial
//! (docs/method.md §5) of each run against the axis value — one series per seed, so
//! the seeds' spread shows — and the median over the seeds that converged. The axis
//! value is a sequence timeline per axis (`axis: PATH`, the value's position on the
//! axis); a text document lists the values and the study's summary table.

use crate::RecordingError;
use rerun::RecordingStreamBuilder;
use runtime::study::results::{quartiles, summarise, summary_table, Collected, Outcome};
use std::path::Path;

/// The entity of the runs of `case` along `axis` for `seed`.
pub fn seed_entity(case: &str, axis: &str, seed: &str) -> String {
    format!("study/{case}/{axis}/seed_{seed}")
}

/// The entity of the median over the seeds of the runs of `case` along `axis`.
pub fn median_entity(case: &str, axis: &str) -> String {
    format!("study/{case}/{axis}/median")
}

/// The timeline of `axis`.
pub fn axis_timeline(axis: &str) -> String {
    format!("axis: {axis}")
}

/// Writes the recording of `collected` to `path` (a temporary sibling renamed into
/// place when complete).
pub fn record_study(path: &Path, collected: &Collected) -> Result<(), RecordingError> {
    let temporary = runtime::output::temporary_sibling(path);
    let result = write(&temporary, collected).and_then(|()| {
        std::fs::rename(&temporary, path).map_err(|io| RecordingError::Finish {
            path: path.to_path_buf(),
            io,
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// The values an axis takes, in first-seen order.
fn axis_values(collected: &Collected, axis: &str) -> Vec<String> {
    let mut values: Vec<String> = Vec::new();
    for p in &collected.points {
        if let Some((_, v)) = p.labels.iter().find(|(k, _)| k == axis) {
            if !values.contains(v) {
                values.push(v.clone());
            }
        }
    }
    values
}

fn write(path: &Path, collected: &Collected) -> Result<(), RecordingError> {
    let rec = RecordingStreamBuilder::new("rodilc_study").save(path)?;
    let mut axes: Vec<String> = Vec::new();
    for p in &collected.points {
        for (k, _) in &p.labels {
            if !axes.contains(k) {
                axes.push(k.clone());
            }
        }
    }
    let mut text = String::from("# rodilc study\n\n");
    for axis in &axes {
        let values = axis_values(collected, axis);
        let timeline = rerun::TimelineName::try_new(axis_timeline(axis))
            .unwrap_or_else(|_| rerun::TimelineName::from_static_str("axis"));
        text.push_str(&format!("- `{axis}` (timeline `{}`):", axis_timeline(axis)));
        for (i, v) in values.iter().enumerate() {
            text.push_str(&format!(" {i} = `{v}`"));
        }
        text.push('\n');
        for (i, value) in values.iter().enumerate() {
            rec.set_time_sequence(timeline, i as i64);
            let mut by_case: Vec<(String, Vec<f64>)> = Vec::new();
            for (p, outcome) in collected.points.iter().zip(&collected.outcomes) {
                let Outcome::Ok { cases, .. } = outcome else {
                    continue;
                };
                if !p.labels.iter().any(|(k, v)| k == axis && v == value) {
                    continue;
                }
                let seed = p.seed.map_or("base".to_string(), |s| s.to_string());
                for case in cases {
                    let Some(first) = case.first_converged_trial else {
                        continue;
                    };
                    rec.log(
                        seed_entity(&case.name, axis, &seed),
                        &rerun::Scalars::new([first as f64]),
                    )?;
                    match by_case.iter_mut().find(|(c, _)| *c == case.name) {
                        Some((_, firsts)) => firsts.push(first as f64),
                        None => by_case.push((case.name.clone(), vec![first as f64])),
                    }
                }
            }
            for (case, firsts) in by_case {
                if let Some(q) = quartiles(&firsts) {
                    rec.log(median_entity(&case, axis), &rerun::Scalars::new([q.median]))?;
                }
            }
        }
    }
    text.push_str("\nRuns that never converge are not plotted.\n\n```\n");
    text.push_str(&summary_table(&summarise(collected)));
    text.push_str("```\n");
    rec.log_static("study/summary", &rerun::TextDocument::from_markdown(text))?;
    rec.flush_blocking()
        .map_err(|e| RecordingError::Flush(e.to_string()))?;
    Ok(())
}
