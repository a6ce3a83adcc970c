//! A small study for the study tests: its experiment, its file, its results.

use super::cli::{rodilc, text, ROOT};
use std::path::{Path, PathBuf};

/// A small experiment (3 learning trials, a small swarm, 1 s task) beside the study.
pub fn small_experiment(dir: &Path) -> PathBuf {
    let paper = std::fs::read_to_string(Path::new(ROOT).join("experiments/paper.yaml")).unwrap();
    let small = paper
        .replace("trials: 50 ", "trials: 3 ")
        .replace("duration: 5.0", "duration: 1.0")
        .replace("particles: 30", "particles: 8")
        .replace("iterations: 20", "iterations: 3");
    assert_ne!(small, paper);
    let path = dir.join("small.yaml");
    std::fs::write(&path, small).unwrap();
    path
}

/// Writes `body` as `study.yaml` (its `experiment` the small experiment) in `dir`.
pub fn study_file(dir: &Path, body: &str) -> PathBuf {
    small_experiment(dir);
    let path = dir.join("study.yaml");
    std::fs::write(&path, format!("experiment: small.yaml\n{body}")).unwrap();
    path
}

pub const SWEEP: &str = "axes:\n  uncertainty.mass_scale: [1.0, 1.3]\n  pso.w_u: { from: 0.0, to: 0.01, step: 0.005 }\npoints:\n  - { trials: 2 }\nseeds: { from: 1, to: 2 }\n";

pub fn run_ok(args: &[&str]) -> String {
    let out = rodilc(args);
    assert!(
        out.status.success(),
        "rodilc {args:?}\n{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// `results.csv` without its wall-time column (the one thing that differs between runs).
pub fn results_without_time(dir: &Path) -> String {
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let time = header.iter().position(|h| *h == "wall_time_s").unwrap();
    csv.lines()
        .map(|l| {
            let mut fields: Vec<&str> = l.split(',').collect();
            fields.remove(time);
            fields.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A run's `summary.json` without its `run` block (start time, wall time, threads:
/// the one part that differs between two runs of the same experiment); panics when
/// it has none.
pub fn summary_without_timing(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    super::cli::without_timing(&text).expect("a `run` block")
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
