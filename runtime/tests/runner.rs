//! The experiment runner, result files and observers, on the two-link test double.

mod common;

use common::two_link::TwoLinkArm;
use runtime::experiment::{AvailableRobot, Experiment};
use runtime::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use runtime::output::{case_table, metrics_csv, summary_json, write_results_to, RunFacts};
use runtime::run::{first_converged_trial, run_experiment_on, ExperimentResult};

const EXPERIMENT: &str = "
robot: two_link_test_double
seed: 7
trials: 4
duration: 1.0
dt: 0.002
uncertainty: { mass_scale: [1.15, 1.3] }
trajectory: { goal: [1.2, -0.8] }
pso: { particles: 6, iterations: 3, lower: [0, 0], upper: [2, 2] }
cases:
  - { name: swarm, schedule: pso }
  - { name: fixed, schedule: constant, gains: [0.5, 0.5] }
";

fn experiment(overrides: &[&str]) -> Experiment {
    let robots = [AvailableRobot {
        name: "two_link_test_double",
        dof: 2,
        joints: &[],
    }];
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::parse(EXPERIMENT, "test.yaml", "test", &overrides, &robots).unwrap()
}

/// The facts of a run as the command line gives them (fixed here).
fn facts() -> RunFacts {
    RunFacts {
        rodilc_version: "0.1.0".into(),
        git_revision: "unknown".into(),
        overrides: Vec::new(),
        started: "2026-12-16T20:01:08Z".into(),
        wall_time_s: 1.5,
        threads: 2,
    }
}

#[derive(Default)]
struct Log {
    cases: Vec<String>,
    swarm_iterations: Vec<(String, usize, usize, f64, Vec<f64>)>,
    trials: Vec<(String, TrialRecord)>,
    finished: Vec<(String, Option<usize>)>,
}

impl Observer for Log {
    fn case_started(&mut self, case: &CaseInfo) {
        self.cases.push(case.name.clone());
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, s: &SwarmSnapshot<'_>) {
        assert_eq!(s.positions.len(), s.costs.len());
        let best = s.costs.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(s.global_best_cost <= best);
        self.swarm_iterations.push((
            case.name.clone(),
            s.trial,
            s.iteration,
            s.global_best_cost,
            s.global_best.to_vec(),
        ));
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, series: &TrialSeries) {
        assert_eq!(series.t.len(), case.samples);
        self.trials.push((case.name.clone(), record.clone()));
    }
    fn case_finished(&mut self, case: &CaseInfo, first: Option<usize>) {
        self.finished.push((case.name.clone(), first));
    }
}

fn run_with_threads(threads: usize, e: &Experiment) -> (ExperimentResult, Log) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut log = Log::default();
        let result = run_experiment_on::<TwoLinkArm, 2>(e, &mut log).unwrap();
        (result, log)
    })
}

#[test]
fn runs_every_case_and_tells_the_observers() {
    let e = experiment(&[]);
    let (result, log) = run_with_threads(2, &e);
    assert_eq!(log.cases, ["swarm", "fixed"]);
    assert_eq!(
        log.swarm_iterations.len(),
        4 * 4,
        "trials x (iterations + 1)"
    );
    assert_eq!(log.trials.len(), 2 * 5);
    for case in &result.cases {
        assert_eq!(case.trials.len(), 5);
        assert_eq!(
            case.trials[0].gains,
            vec![0.0, 0.0],
            "trial 0 has no feed-forward"
        );
        assert_eq!(case.info.samples, 501);
        assert_eq!(case.final_series.t.len(), 501);
    }
    let swarm = &result.cases[0];
    for trial in 1..=4 {
        // the record is the swarm's own simulation at its best gains: same cost, bit for bit
        let last = log.swarm_iterations.iter().rfind(|s| s.1 == trial).unwrap();
        assert_eq!(last.2, 3);
        assert_eq!(swarm.trials[trial].cost, last.3, "trial {trial}");
        assert_eq!(swarm.trials[trial].gains, last.4);
        assert!(swarm.trials[trial]
            .gains
            .iter()
            .all(|&g| (0.0..=2.0).contains(&g)));
    }
    assert_eq!(result.cases[1].trials[3].gains, vec![0.5, 0.5]);
    // learning works on the double: the error falls over the trials
    for case in &result.cases {
        let worst = |t: &TrialRecord| t.max_abs_error.iter().copied().fold(0.0, f64::max);
        assert!(
            worst(&case.trials[4]) < 0.8 * worst(&case.trials[0]),
            "{}: {:?}",
            case.info.name,
            case.trials
        );
    }
    assert_eq!(log.finished.len(), 2);
}

#[test]
fn results_are_bit_identical_across_thread_counts_and_runs() {
    let e = experiment(&[]);
    let (one, _) = run_with_threads(1, &e);
    let (two, _) = run_with_threads(2, &e);
    let (again, _) = run_with_threads(2, &e);
    for ((a, b), c) in one.cases.iter().zip(&two.cases).zip(&again.cases) {
        assert_eq!(a.trials, b.trials);
        assert_eq!(a.final_series, b.final_series);
        assert_eq!(b.trials, c.trials);
    }
    assert_eq!(summary_json(&one, &facts()), summary_json(&two, &facts()));
    let (other_seed, _) = run_with_threads(2, &experiment(&["seed=8"]));
    assert_ne!(
        other_seed.cases[0].trials, one.cases[0].trials,
        "the seed matters"
    );
    assert_eq!(
        other_seed.cases[1].trials, one.cases[1].trials,
        "constant gains use no randomness"
    );
}

#[test]
fn ring_topology_and_other_laws_run() {
    for overrides in [
        &["pso.topology=lbest"][..],
        &["learning.law=d"],
        &["learning.law=p"],
        &["learning={law: pd, proportional: [0.5, 0.5]}"],
        &["integrator={method: rk4, substeps: 2}"],
    ] {
        let (result, _) = run_with_threads(2, &experiment(overrides));
        assert!(
            result
                .cases
                .iter()
                .all(|c| c.trials.iter().all(|t| !t.diverged && t.cost.is_finite())),
            "{overrides:?}"
        );
    }
}

#[test]
fn first_converged_trial_needs_every_later_trial_below_the_bound() {
    let record = |trial, errors: [f64; 2], diverged| TrialRecord {
        trial,
        max_abs_error: errors.to_vec(),
        rms_error: vec![0.0; 2],
        gains: vec![0.0; 2],
        cost: 0.0,
        diverged,
    };
    let trials = vec![
        record(0, [0.1, 0.1], false),
        record(1, [0.005, 0.007], false),
        record(2, [0.005, 0.009], false),
        record(3, [0.005, 0.007], false),
        record(4, [0.001, 0.0079], false),
    ];
    let bound = [0.008; 2];
    assert_eq!(first_converged_trial(&trials, &bound), Some(3));
    assert_eq!(first_converged_trial(&trials[..3], &bound), None);
    let mut diverged = trials.clone();
    diverged[4].diverged = true;
    assert_eq!(first_converged_trial(&diverged, &bound), None);
    assert_eq!(first_converged_trial(&trials, &[1.0; 2]), Some(0));
    // each joint against its own bound: joint 2's 0.009 at trial 2 passes a 0.01
    // bound; joint 1's 0.005 of trials 1 to 3 fails a 0.004 one, only trial 4 passes
    assert_eq!(first_converged_trial(&trials, &[0.008, 0.01]), Some(1));
    assert_eq!(first_converged_trial(&trials, &[0.004, 1.0]), Some(4));
    assert_eq!(first_converged_trial(&trials, &[0.006, 0.008]), Some(3));
}

#[test]
fn result_files_hold_the_records() {
    let e = experiment(&[]);
    let (result, _) = run_with_threads(2, &e);
    let folder = std::env::temp_dir().join(format!("rodilc-runner-test-{}", std::process::id()));
    let files = write_results_to(&result, &folder, &facts()).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "summary.json",
            "metrics.csv",
            "swarm_final_trial.csv",
            "swarm_swarm_history.csv",
            "fixed_final_trial.csv"
        ]
    );

    // the PSO history: every iteration of every tuned trial; the best cost only
    // falls within a trial, and the last iteration's best gains are the trial's
    let history = &result.cases[0].swarm_history;
    assert_eq!(
        history.len(),
        4 * (1 + 3),
        "4 tuned trials: the initial swarm, 3 iterations"
    );
    assert!(result.cases[1].swarm_history.is_empty());
    for trial in 1..=4 {
        let its: Vec<_> = history.iter().filter(|it| it.trial == trial).collect();
        assert_eq!(
            its.iter().map(|it| it.iteration).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
        assert!(its.windows(2).all(|w| w[1].best_cost <= w[0].best_cost));
        assert!(its.iter().all(|it| it.best_cost <= it.iteration_min_cost));
        assert!(its
            .iter()
            .all(|it| it.iteration_min_cost <= it.iteration_mean_cost));
        assert_eq!(its[3].best_gains, result.cases[0].trials[trial].gains);
    }
    let csv = std::fs::read_to_string(&files[3]).unwrap();
    assert_eq!(csv, runtime::output::swarm_history_csv(&result.cases[0]));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "trial,iteration,best_cost,best_gain_1,best_gain_2,min_cost,mean_cost"
    );
    assert_eq!(lines.len(), 1 + 16);
    let row: Vec<f64> = lines[16].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row[..3], [4.0, 3.0, history[15].best_cost]);
    assert_eq!(row[3..5], history[15].best_gains[..]);

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files[0]).unwrap()).unwrap();
    let cases = summary["cases"].as_array().unwrap();
    assert_eq!(cases[0]["name"], "swarm");
    assert_eq!(cases[0]["schedule"], "pso");
    assert_eq!(cases[1]["schedule"], "constant");
    let trials: Vec<TrialRecord> = serde_json::from_value(cases[0]["trials"].clone()).unwrap();
    // serde_json writes the shortest exact representation and, with
    // `float_roundtrip`, reads it back bit for bit
    for (read, written) in trials.iter().zip(&result.cases[0].trials) {
        assert_eq!(
            (read.trial, read.diverged),
            (written.trial, written.diverged)
        );
        assert_eq!(read.max_abs_error, written.max_abs_error);
        assert_eq!(read.gains, written.gains);
        assert_eq!(read.rms_error, written.rms_error);
        assert_eq!(read.cost.to_bits(), written.cost.to_bits());
    }
    assert_eq!(
        cases[1]["first_converged_trial"],
        serde_json::json!(result.cases[1].first_converged_trial)
    );

    let metrics = std::fs::read_to_string(&files[1]).unwrap();
    assert_eq!(metrics, metrics_csv(&result));
    let lines: Vec<&str> = metrics.lines().collect();
    assert_eq!(
        lines[0],
        "case,trial,max_abs_error_1,max_abs_error_2,rms_error_1,rms_error_2,gain_1,gain_2,cost,diverged"
    );
    assert_eq!(lines.len(), 1 + 2 * 5);
    let row: Vec<&str> = lines[3].split(',').collect();
    let t2 = &result.cases[0].trials[2];
    assert_eq!(row[0..2], ["swarm", "2"]);
    assert_eq!(row[2].parse::<f64>().unwrap(), t2.max_abs_error[0]);
    assert_eq!(row[8].parse::<f64>().unwrap(), t2.cost);

    let series = std::fs::read_to_string(&files[2]).unwrap();
    let lines: Vec<&str> = series.lines().collect();
    assert_eq!(
        lines[0],
        "t,q_d_1,q_d_2,q_1,q_2,e_1,e_2,u_1,u_2,torque_1,torque_2"
    );
    assert_eq!(lines.len(), 1 + 501);
    let last: Vec<f64> = lines[501].split(',').map(|x| x.parse().unwrap()).collect();
    let s = &result.cases[0].final_series;
    assert_eq!(last[0], 1.0);
    assert_eq!(last[1..3], s.q_desired[1000..1002]);
    assert_eq!(last[5], s.e[1000]);
    assert_eq!(last[9..11], s.torque[1000..1002]);
    std::fs::remove_dir_all(&folder).unwrap();

    let table = case_table(&result.cases[0]);
    assert!(
        table
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("trial   max|e1| rad   max|e2| rad"),
        "{table}"
    );
    // the case line and the header, 5 trials, the certificates (their heading, the
    // nominal and the plant's numbers), the outcome
    assert_eq!(table.lines().count(), 2 + 5 + 3 + 1);
}

#[test]
fn wrong_robot_dof_is_an_error_not_a_panic() {
    let robots = [AvailableRobot {
        name: "two_link_test_double",
        dof: 3,
        joints: &[],
    }];
    let text = EXPERIMENT
        .replace("[1.15, 1.3]", "1.15")
        .replace("[1.2, -0.8]", "1")
        .replace("[0, 0], upper: [2, 2]", "[0, 0, 0], upper: [2, 2, 2]")
        .replace("[0.5, 0.5]", "0.5");
    let e = Experiment::parse(&text, "t.yaml", "t", &[], &robots).unwrap();
    let err = run_experiment_on::<TwoLinkArm, 2>(&e, &mut ()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "experiment is for 3 joints but robot `two_link_test_double` has 2"
    );
}

/// A second run into a folder replaces the first run's files as one set: the old
/// run's other case files go, no temporary file stays behind.
#[test]
fn result_files_are_replaced_as_one_set() {
    let folder = std::env::temp_dir().join(format!("rodilc-runner-set-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    let (first, _) = run_with_threads(1, &experiment(&["trials=1"]));
    write_results_to(&first, &folder, &facts()).unwrap();
    assert!(folder.join("fixed_final_trial.csv").exists());
    let renamed = experiment(&["trials=1", "cases.1.name=steady"]);
    let (second, _) = run_with_threads(1, &renamed);
    write_results_to(&second, &folder, &facts()).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "metrics.csv",
            "steady_final_trial.csv",
            "summary.json",
            "swarm_final_trial.csv",
            "swarm_swarm_history.csv"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(folder.join("summary.json")).unwrap(),
        summary_json(&second, &facts())
    );
    std::fs::remove_dir_all(&folder).unwrap();
}

/// Two runs cannot hold one output folder; the lock goes with the run.
#[test]
fn an_output_folder_is_held_by_one_run() {
    let folder = std::env::temp_dir().join(format!("rodilc-runner-lock-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    let held = runtime::output::lock_output(&folder).unwrap();
    let refused = runtime::output::lock_output(&folder).unwrap_err();
    assert!(
        refused.starts_with("another rodilc run is writing into "),
        "{refused}"
    );
    drop(held);
    runtime::output::lock_output(&folder).unwrap();
    let _ = std::fs::remove_dir_all(&folder);
    let file = folder.with_extension("file");
    std::fs::write(&file, "not a folder").unwrap();
    let err = runtime::output::lock_output(&file).unwrap_err();
    assert!(err.starts_with("cannot create the output folder "), "{err}");
    std::fs::remove_file(&file).unwrap();
}
