//! The learning laws of a run (docs/method.md §3.14) on the generated `paper_arm`, from
//! experiment files: the model-based laws, shaped heuristic ones, per-case laws, the
//! lifted operator of each law against what the run applies, and the errors of bad input.

use runtime::experiment::{registered_robots, Experiment};
use runtime::law::{
    law_output, lifted_error, lifted_operator, next_feedforward, nominal_system, Law,
};
use runtime::lifted::LtvSystem;
use runtime::observer::{CaseInfo, Observer};
use runtime::run::{
    desired_trajectory, run_experiment, trial_settings, ExperimentResult, RunError,
};
use runtime::trial::{empty_series, BatchSimulator, TrialInputs};
use std::path::Path;

const BOUND: f64 = 0.008;

fn load(file: &str, overrides: &[&str]) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../experiments")
        .join(file);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::load(&path, &overrides, &registered_robots()).unwrap_or_else(|e| panic!("{e}"))
}

/// The paper's experiment with one constant case of `law` and `gains`.
fn paper_with(law: &str, gains: &str, trials: usize) -> Experiment {
    load(
        "paper.yaml",
        &[
            &format!("trials={trials}"),
            &format!("learning={law}"),
            &format!("cases=[{{name: c, schedule: constant, gains: {gains}}}]"),
        ],
    )
}

fn run(e: &Experiment, threads: usize) -> ExperimentResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_experiment(e, &mut ()).unwrap_or_else(|e| panic!("{e}")))
}

fn worst(result: &ExperimentResult, case: usize) -> Vec<f64> {
    result.cases[case]
        .trials
        .iter()
        .map(|t| t.max_abs_error.iter().copied().fold(0.0, f64::max))
        .collect()
}

/// Norm-optimal ILC with β = 1 is the exact norm-optimal update: on the paper's arm
/// (links 15 % heavier than the model it linearises) every joint is below the bound from
/// trial 2 on, and the error falls by about ten each trial until it reaches 1e-7.
#[test]
fn norm_optimal_with_unit_step_converges_below_the_bound_in_two_trials() {
    let e = paper_with(
        "{law: norm_optimal, weights: {output: 1, input: 1e-8}}",
        "1",
        8,
    );
    let result = run(&e, 2);
    let worst = worst(&result, 0);
    assert_eq!(result.cases[0].first_converged_trial, Some(2), "{worst:?}");
    for k in 1..5 {
        assert!(worst[k] < worst[k - 1] / 9.0, "trial {k}: {worst:?}");
    }
    assert!(worst[8] < 1e-6, "{worst:?}");
}

/// The dense and the Riccati solvers give the same run.
#[test]
fn norm_optimal_dense_and_riccati_runs_agree() {
    let short = ["duration=0.5", "pso.upper=1"];
    let mut runs = Vec::new();
    for solver in ["dense", "riccati"] {
        let mut e = paper_with(
            &format!(
                "{{law: norm_optimal, weights: {{output: 1, input: 1e-8}}, solver: {solver}}}"
            ),
            "1",
            3,
        );
        e = Experiment::parse(
            &serde_json::to_string(&e.resolved()).unwrap(),
            "resolved.json",
            "r",
            &short.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            &registered_robots(),
        )
        .unwrap();
        runs.push(worst(&run(&e, 2), 0));
    }
    for (dense, riccati) in runs[0].iter().zip(&runs[1]) {
        assert!(
            (dense - riccati).abs() <= 1e-9 * dense.max(1e-6),
            "{runs:?}"
        );
    }
    assert!(runs[0][3] < runs[0][0] / 1000.0, "{runs:?}");
}

/// The inverse law removes the error of the linear model in one trial with β = 1 and
/// halves it per trial with β = 0.5.
#[test]
fn inverse_law_converges_with_its_step() {
    let result = run(&paper_with("{law: inverse}", "1", 5), 2);
    let full = worst(&result, 0);
    assert_eq!(result.cases[0].first_converged_trial, Some(2), "{full:?}");
    let result = run(&paper_with("{law: inverse}", "0.5", 5), 2);
    let half = worst(&result, 0);
    for k in 2..=5 {
        let ratio = half[k] / half[k - 1];
        assert!((0.5..0.56).contains(&ratio), "trial {k}: {half:?}");
    }
}

/// The gradient law with a step near 1/σ_max(G)² decreases the error monotonically.
#[test]
fn gradient_law_decreases_the_error_monotonically() {
    let result = run(&paper_with("{law: gradient}", "100", 6), 2);
    let worst = worst(&result, 0);
    for k in 1..=6 {
        assert!(worst[k] < worst[k - 1], "trial {k}: {worst:?}");
    }
    assert!(worst[6] < 0.5 * worst[0], "{worst:?}");
}

/// Every case of the shipped `model_based.yaml` runs its own law: the error of each falls,
/// and the norm-optimal cases get below the bound.
#[test]
fn the_shipped_experiment_runs_one_law_per_case() {
    let e = load("model_based.yaml", &["trials=4"]);
    let names: Vec<&str> = e.cases.iter().map(|c| c.learning.law.name()).collect();
    assert_eq!(
        names,
        [
            "sign_d",
            "norm_optimal",
            "norm_optimal",
            "inverse",
            "gradient",
            "p"
        ]
    );
    let result = run(&e, 2);
    for (i, case) in e.cases.iter().enumerate() {
        let worst = worst(&result, i);
        assert!(worst[4] < worst[0], "{}: {worst:?}", case.name);
    }
    assert!(result.cases[1]
        .first_converged_trial
        .is_some_and(|k| k <= 2));
    assert!(result.cases[2]
        .first_converged_trial
        .is_some_and(|k| k <= 4));
}

/// The swarm tunes a model-based law's step sizes per joint as it tunes `M`, with the same
/// result for one and two threads, certificates included. (With unequal steps per joint
/// the law is not self-adjoint: its spectral radius is Krylov–Schur's within its budget,
/// or bounded by the norm, eq. (3.48), and certified below 1 either way here.)
#[test]
fn pso_tunes_the_norm_optimal_step_sizes_bit_identically_for_any_thread_count() {
    let e = load(
        "paper.yaml",
        &[
            "trials=3",
            "learning={law: norm_optimal, weights: {output: 1, input: 1e-8}}",
            "pso={particles: 8, iterations: 3, lower: 0, upper: 1.2}",
            "cases=[{name: tuned, schedule: pso}]",
        ],
    );
    let (one, two) = (run(&e, 1), run(&e, 2));
    assert_eq!(one.cases[0].trials, two.cases[0].trials);
    assert_eq!(one.cases[0].swarm_history, two.cases[0].swarm_history);
    let certificates = one.cases[0].certificates.as_ref().unwrap();
    assert_eq!(Some(certificates), two.cases[0].certificates.as_ref());
    let gains = &certificates.gains;
    assert!(gains.iter().any(|g| *g != gains[0]), "{gains:?}");
    for numbers in [&certificates.nominal, &certificates.plant] {
        let radius = numbers.spectral_radius.upper_bound().unwrap();
        assert!(radius < 1.0, "{numbers:?}");
    }
    let worst = worst(&one, 0);
    assert!(worst[3] < BOUND, "{worst:?}");
    for t in &one.cases[0].trials[1..] {
        assert!(t.gains.iter().all(|g| (0.0..=1.2).contains(g)), "{t:?}");
    }
}

/// Trial 0 of a short paper run on `paper_arm`, and the next trial's feed-forward terms by
/// the run's code, for the law written in `learning`.
fn learned_from_trial_zero(learning: &str) -> (Experiment, Vec<f64>, Vec<f64>, LtvSystem) {
    type R = generated::PaperArm;
    let e = load(
        "paper.yaml",
        &["duration=0.5", &format!("learning={learning}")],
    );
    let spec = &e.cases[0].learning;
    let settings = trial_settings::<3>(&e);
    let trajectory = desired_trajectory::<3>(&e);
    let nominal = <R as generated::RobotModel<3>>::nominal_params();
    let plant = runtime::plant::true_params(
        &nominal,
        &<R as generated::RobotModel<3>>::LINK_NAMES,
        &e.uncertainty,
    )
    .unwrap();
    let sim = BatchSimulator::<R, f64, 3>::new(&nominal, &plant, settings.clone());
    let inputs = TrialInputs::first_trial(&trajectory, e.intervals);
    let mut series = empty_series(3, e.intervals + 1);
    sim.simulate(&inputs, &[[0.0; 3]], &mut series);
    let system = nominal_system::<R, 3>(spec, &settings, &trajectory, None).unwrap();
    let model = spec.law.is_model_based().then_some(&system);
    let (_, direction) = next_feedforward(spec, model, &series, e.dt).unwrap();
    let error = lifted_error(spec, &series);
    (e, direction, error, system)
}

/// The lifted operator of a law (gains 1), applied to the trial's lifted error, is the
/// direction the run computes at samples `0..N−1`, and the run holds it at sample `N`:
/// the certificates built on it certify the law that runs.
#[test]
fn the_lifted_operator_is_the_direction_the_run_applies() {
    for learning in [
        "{law: p}",
        "{law: p, q_filter: {cutoff_hz: 20, order: 1}, lead: 2}",
        "{law: norm_optimal, weights: {output: [1, 2, 1], input: 1e-8}, solver: dense}",
        "{law: norm_optimal, weights: {output: 1, input: 1e-7}, solver: riccati, q_filter: {cutoff_hz: 30}}",
        "{law: gradient, weights: {output: [1, 1, 3]}, lead: 3}",
        "{law: inverse, tau: 0.08}",
    ] {
        let (e, direction, error, system) = learned_from_trial_zero(learning);
        let spec = &e.cases[0].learning;
        let n = e.dof;
        let law = lifted_operator(spec, &system, &[1.0; 3], e.dt).unwrap();
        assert_eq!(law.surrogate, None, "{learning}");
        let du = law.operator.update(&error).unwrap();
        assert_eq!(direction.len(), du.len() + n);
        let scale = du.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0, "{learning}");
        for (k, (a, b)) in direction.iter().zip(&du).enumerate() {
            assert!((a - b).abs() <= 1e-12 * scale, "{learning}: entry {k}: {a} vs {b}");
        }
        if spec.law.is_model_based() || spec.is_shaped() {
            assert_eq!(direction[du.len()..], direction[du.len() - n..du.len()]);
        }
    }
}

/// Independently of the law's code: the inverse law's direction solves `G d = e_y` on the
/// dense lifted `G`, the norm-optimal one `(GᵀQG + R) d = GᵀQ e_y`, the P law's is the
/// error of the same sample (`e_0 = 0`).
#[test]
fn the_runs_directions_solve_their_laws_equations() {
    let (e, d, ey, system) = learned_from_trial_zero("{law: inverse}");
    let g = system.dense(usize::MAX).unwrap();
    let n_du = ey.len();
    let gd: Vec<f64> = (0..n_du)
        .map(|i| (0..n_du).map(|j| g[(i, j)] * d[j]).sum())
        .collect();
    let scale = ey.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (a, b) in gd.iter().zip(&ey) {
        assert!((a - b).abs() < 1e-8 * scale, "{a} vs {b}");
    }
    assert_eq!(law_output(&e.cases[0].learning, 1), vec![1.0, 0.05]);

    let (_, d, ey, system) =
        learned_from_trial_zero("{law: norm_optimal, weights: {output: 1, input: 1e-8}}");
    let g = system.dense(usize::MAX).unwrap();
    let gd: Vec<f64> = (0..n_du)
        .map(|i| (0..n_du).map(|j| g[(i, j)] * d[j]).sum())
        .collect();
    // Gᵀ (e − G d) = R d
    for j in 0..n_du {
        let lhs: f64 = (0..n_du).map(|i| g[(i, j)] * (ey[i] - gd[i])).sum();
        let rhs = 1e-8 * d[j];
        assert!(
            (lhs - rhs).abs() < 1e-9 * scale * 0.1,
            "{j}: {lhs} vs {rhs}"
        );
    }

    let (e, d, _, _) = learned_from_trial_zero("{law: p}");
    let (_, _, e_q, _) = learned_from_trial_zero("{law: p}");
    let n = e.dof;
    assert_eq!(d[..n], [0.0; 3]);
    assert_eq!(d[n..n_du], e_q[..n_du - n]);
}

/// Records whether any trial ran.
#[derive(Default)]
struct Trials(usize);

impl Observer for Trials {
    fn case_started(&mut self, _: &CaseInfo) {
        self.0 += 1;
    }
}

fn run_error(text: &str) -> String {
    let e = Experiment::parse(text, "laws.yaml", "laws", &[], &registered_robots())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut trials = Trials::default();
    let error = run_experiment(&e, &mut trials).expect_err("the run must be refused");
    assert_eq!(trials.0, 0, "no case may start");
    assert!(matches!(error, RunError::Model(_)));
    error.to_string()
}

const HEAD: &str = "robot: paper_arm
trials: 2
duration: 0.5
trajectory: { goal: [1.5708, 0.7854, 0.5236] }
";

/// A law whose model does not fit it is refused before any trial, naming the field
/// where it was written: here a dense norm-optimal solve on the paper's horizon.
/// (`inverse` with `tau: 0`, y = q, is not refused on `paper_arm`: the nominal closed
/// loop is decoupled and its sampling zero sits at −1, so the zero dynamics grow only
/// linearly, by 2.4e3 over 5000 samples; the mapping of a singular or unstable inverse to
/// its field is tested on synthetic systems in `runtime::law`.)
#[test]
fn a_dense_solve_above_the_memory_limit_is_refused_before_any_trial() {
    let text = format!(
        "{}learning: {{ law: norm_optimal, weights: {{ input: 1e-8 }}, solver: dense }}
cases:
  - {{ name: no, schedule: constant, gains: 1 }}
",
        HEAD.replace("duration: 0.5", "duration: 5.0")
    );
    assert_eq!(
        run_error(&text),
        "error: laws.yaml:5:66: learning.solver: `solver: dense` needs the 15000×15000 normal matrix GᵀQG + R, 1716.6 MiB, above the limit of 1024 MiB\n  help: use `solver: riccati` (the same update in O(N) memory) or `solver: auto`"
    );
}

fn read_errors(text: &str) -> String {
    match Experiment::parse(text, "laws.yaml", "laws", &[], &registered_robots()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Bad `learning` fields: each a clear error at its place, with a help line.
#[test]
fn bad_learning_fields_are_errors_naming_the_field() {
    let case = "cases:\n  - { name: c, schedule: constant, gains: 1 }\n";
    for (learning, expected) in [
        (
            "{ law: norm_optimel }",
            "error: laws.yaml:5:18: learning.law: unknown value `norm_optimel`, expected one of `sign_d`, `d`, `p`, `pd`, `norm_optimal`, `gradient`, `inverse`\n  help: did you mean `norm_optimal`?",
        ),
        (
            "{ law: norm_optimal, weights: { output: [1, -1, 1], input: 1e-8 } }",
            "error: laws.yaml:5:55: learning.weights.output.1: expected a weight >= 0, found -1\n  help: `learning.weights.output` is Q, the weight of the error, >= 0, one or one per joint (default 1)",
        ),
        (
            "{ law: norm_optimal, weights: { input: 0 } }",
            "error: laws.yaml:5:50: learning.weights.input: expected a weight > 0, found 0\n  help: `learning.weights.input` is R, the weight of the update, > 0, one or one per joint",
        ),
        (
            "{ law: norm_optimal }",
            "error: laws.yaml:5:11: learning: missing field `weights.input`\n  help: add `weights.input:`, the input weight R > 0 per joint of the norm-optimal law, e.g. `weights: {output: 1, input: 1e-8}`",
        ),
        (
            "{ law: p, q_filter: { cutoff_hz: 500 } }",
            "error: laws.yaml:5:44: learning.q_filter.cutoff_hz: cutoff 500 Hz is at or above the Nyquist frequency 500 Hz of dt = 0.001 s\n  help: give a cutoff below 1/(2 dt) = 500 Hz, typically well below it",
        ),
        (
            "{ law: p, q_filter: { cutoff_hz: 5, order: 3 } }",
            "error: laws.yaml:5:54: learning.q_filter.order: 3 is above the limit 2 of this field\n  help: give a whole number from 1 to 2",
        ),
        (
            "{ law: d, lead: 500 }",
            "error: laws.yaml:5:27: learning.lead: a lead of 500 samples does not fit a trial of 500 control samples\n  help: give a lead below 500 (a few samples are usual)",
        ),
        (
            "{ law: sign_d, tau: 0.1 }",
            "error: laws.yaml:5:31: learning.tau: only used with a model-based law (`norm_optimal`, `gradient`, `inverse`); remove it or switch law\n  help: `learning.tau` is τ in s of the output y = q + τ qd a model-based law works on (default 0.05)",
        ),
        (
            "{ law: gradient, weights: { input: 1 } }",
            "error: laws.yaml:5:46: learning.weights.input: only used with `law: norm_optimal`; remove it or switch law\n  help: `learning.weights.input` is R, the weight of the update, > 0, one or one per joint",
        ),
    ] {
        let text = format!("{HEAD}learning: {learning}\n{case}");
        assert_eq!(read_errors(&text), expected, "{learning}");
    }
    let text = format!(
        "{HEAD}cases:\n  - {{ name: c, schedule: pso, learning: {{ law: p, injection: torque }} }}\n"
    );
    assert_eq!(
        read_errors(&text),
        "error: laws.yaml:6:62: cases.0.learning.injection: the injection is set for the whole experiment, not per case\n  help: move `injection` to the experiment's top-level `learning:` block"
    );
}

/// A case's `learning:` overrides the experiment's field by field; fields its law does
/// not use are inherited silently; the resolved experiment records each case's whole spec
/// and reads back to the same experiment.
#[test]
fn per_case_learning_inherits_field_by_field_and_reads_back() {
    let text = format!(
        "{HEAD}learning: {{ law: norm_optimal, weights: {{ output: 2, input: 1e-8 }}, tau: 0.1, q_filter: {{ cutoff_hz: 20 }} }}
cases:
  - {{ name: inherits, schedule: constant, gains: 1 }}
  - {{ name: riccati, schedule: constant, gains: 1, learning: {{ solver: riccati, lead: 2 }} }}
  - {{ name: sign_d, schedule: constant, gains: 0.1, learning: {{ law: sign_d }} }}
  - {{ name: unfiltered, schedule: constant, gains: 1, learning: {{ law: inverse, q_filter: off }} }}
"
    );
    let e = Experiment::parse(&text, "laws.yaml", "laws", &[], &registered_robots()).unwrap();
    let specs: Vec<String> = e.cases.iter().map(|c| c.learning.to_string()).collect();
    assert_eq!(
        specs,
        [
            "norm_optimal + q_filter 20 Hz",
            "norm_optimal + q_filter 20 Hz + lead 2",
            "sign_d + q_filter 20 Hz",
            "inverse",
        ]
    );
    assert_eq!(e.cases[0].learning, e.learning);
    assert_eq!(e.cases[1].learning.tau, 0.1);
    assert!(matches!(
        e.cases[1].learning.law,
        Law::NormOptimal { ref output, solver: runtime::law::Solver::Riccati, .. } if output == &vec![2.0; 3]
    ));
    assert_eq!(e.cases[3].learning.tau, 0.1);
    let resolved = e.resolved();
    assert!(resolved["cases"][0].get("learning").is_none());
    assert_eq!(
        resolved["cases"][2]["learning"],
        serde_json::json!({ "law": "sign_d", "q_filter": { "cutoff_hz": 20.0, "order": 2 }, "lead": 0 })
    );
    assert_eq!(resolved["cases"][3]["learning"]["q_filter"], "off");
    let back = Experiment::parse(
        &serde_json::to_string_pretty(&resolved).unwrap(),
        "resolved.json",
        "laws",
        &[],
        &registered_robots(),
    )
    .unwrap();
    assert_eq!(
        Experiment {
            source: e.source.clone(),
            output: e.output.clone(),
            ..back.clone()
        },
        e
    );
    assert_eq!(back.resolved_sha256(), e.resolved_sha256());
}
