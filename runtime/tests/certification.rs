//! The certificates of a run (docs/method.md §3.15) on real runs of the shipped robots.

use runtime::experiment::{registered_robots, Experiment};
use runtime::run::run_experiment;
use std::path::Path;

const PAPER: &str = include_str!("../../experiments/paper.yaml");

fn paper(overrides: &[&str]) -> Experiment {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::parse(PAPER, Path::new("paper.yaml"), "paper", &overrides, &registered_robots())
        .unwrap()
}

#[test]
fn explore() {
    for (dur, dt) in [(1.0, 0.01), (5.0, 0.01), (5.0, 0.001)] {
        let d = format!("duration={dur}");
        let t = format!("dt={dt}");
        let e = paper(&[&d, &t, "trials=1", "pso.iterations=1", "pso.particles=2"]);
        let start = std::time::Instant::now();
        let r = run_experiment(&e, &mut ()).unwrap();
        eprintln!("{dur} {dt}: {:.2} s", start.elapsed().as_secs_f64());
        for c in &r.cases {
            eprintln!("{}", runtime::output::case_table(c));
        }
    }
}
