//! Reproduction of the paper's results (docs/method.md §5) on `experiments/paper.yaml`
//! with the generated `paper_arm`.

use runtime::experiment::{registered_robots, Experiment};
use runtime::run::{run_experiment, ExperimentResult};
use std::path::Path;
use std::sync::OnceLock;

const BOUND: f64 = 0.008;

fn paper(overrides: &[&str]) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::load(&path, &overrides, &registered_robots()).unwrap_or_else(|e| panic!("{e}"))
}

fn run(e: &Experiment, threads: usize) -> ExperimentResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_experiment(e, &mut ()).unwrap_or_else(|e| panic!("{e}")))
}

/// The full paper run, shared by the tests that read it.
fn full_run() -> &'static ExperimentResult {
    static RESULT: OnceLock<ExperimentResult> = OnceLock::new();
    RESULT.get_or_init(|| run(&paper(&[]), 2))
}

fn worst_errors(result: &ExperimentResult, case: &str) -> Vec<f64> {
    let case = result.cases.iter().find(|c| c.info.name == case).unwrap();
    case.trials
        .iter()
        .map(|t| t.max_abs_error.iter().copied().fold(0.0, f64::max))
        .collect()
}

#[test]
fn pso_case_has_every_joint_below_the_bound_by_trial_20_and_stays() {
    let result = full_run();
    let pso = &result.cases[0];
    assert_eq!(pso.info.name, "pso");
    assert_eq!(pso.trials.len(), 51);
    let worst = worst_errors(result, "pso");
    let first = pso.first_converged_trial;
    assert!(
        first.is_some_and(|k| k <= 20),
        "first converged trial {first:?}; max |e| per trial: {worst:?}"
    );
    for t in &pso.trials[20..] {
        assert!(!t.diverged, "trial {} diverged", t.trial);
        assert!(
            t.max_abs_error.iter().all(|&e| e < BOUND),
            "trial {}: {:?}",
            t.trial,
            t.max_abs_error
        );
    }
    // the learning gains stay inside the box
    for t in &pso.trials[1..] {
        for (g, (lo, hi)) in t
            .gains
            .iter()
            .zip(pso.info.gain_lower.iter().zip(&pso.info.gain_upper))
        {
            assert!(lo <= g && g <= hi, "trial {}: gains {:?}", t.trial, t.gains);
        }
    }
}

#[test]
fn constant_gain_case_converges_more_slowly_and_both_within_50_trials() {
    let result = full_run();
    let pso = result.cases[0].first_converged_trial;
    let constant = &result.cases[1];
    assert_eq!(constant.info.name, "constant");
    let worst = worst_errors(result, "constant");
    let first = constant.first_converged_trial;
    assert!(
        first.is_some_and(|k| k <= 50),
        "constant gains: first converged {first:?}; max |e|: {worst:?}"
    );
    assert!(pso.is_some_and(|p| p <= 50));
    assert!(
        first > pso,
        "constant gains converged at {first:?}, pso at {pso:?}"
    );
    assert!(constant.trials[1..]
        .iter()
        .all(|t| t.gains == vec![0.05, 0.095, 0.06]));
}

#[test]
fn constant_gain_case_is_deterministic_across_runs_and_thread_counts() {
    let only_constant =
        paper(&["cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]"]);
    let one = run(&only_constant, 1);
    let two = run(&only_constant, 2);
    let again = run(&only_constant, 2);
    let full = &full_run().cases[1];
    for r in [&two, &again] {
        assert_eq!(r.cases[0].trials, one.cases[0].trials);
        assert_eq!(r.cases[0].final_series, one.cases[0].final_series);
    }
    assert_eq!(full.trials, one.cases[0].trials);
    assert_eq!(full.final_series, one.cases[0].final_series);
}

#[test]
fn pso_case_is_bit_identical_across_thread_counts() {
    let short = paper(&["trials=2", "cases=[{name: pso, schedule: pso}]"]);
    let one = run(&short, 1);
    let two = run(&short, 2);
    assert_eq!(one.cases[0].trials, two.cases[0].trials);
    assert_eq!(one.cases[0].final_series, two.cases[0].final_series);
    // and it is the beginning of the full run
    assert_eq!(one.cases[0].trials[..], full_run().cases[0].trials[..3]);
}

#[test]
fn rk4_per_sample_agrees_with_the_adaptive_reference_over_a_trial() {
    let cases = "cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]";
    let rk4 = run(&paper(&["trials=1", cases]), 2);
    let dopri = run(
        &paper(&[
            "trials=1",
            cases,
            "integrator={method: dopri5, relative_tolerance: 1e-12, absolute_tolerance: 1e-12}",
        ]),
        2,
    );
    let (a, b) = (&rk4.cases[0].final_series, &dopri.cases[0].final_series);
    assert_eq!(a.q.len(), b.q.len());
    let worst =
        a.q.iter()
            .zip(&b.q)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(worst < 1e-8, "rk4 vs dopri5 over trial 1: {worst:e} rad");
    assert!(worst > 0.0, "two different integrators");
    eprintln!("rk4 vs dopri5, max |q difference| over trial 1: {worst:e} rad");
}
