//! Pruning hopeless candidates (docs/method.md §4.11) changes nothing but the work:
//! runs with and without it, and with one and two threads, choose the same gains,
//! learn the same and report the same costs bit for bit; every candidate costed
//! exactly has its unpruned cost, and a pruned one's lower bound is at most its
//! unpruned cost and at least its personal best.

use generated::{RobotModel, RobotVisitor};
use runtime::experiment::{registered_robots, Experiment};
use runtime::law::Law;
use runtime::observer::{CaseInfo, Observer, SwarmSnapshot};
use runtime::plant::true_params;
use runtime::run::{
    desired_trajectory, run_experiment, trial_settings, BatchScalar, ExperimentResult,
};
use runtime::trial::{empty_series, BatchSimulator, LaneState, NoRecording, TrialInputs};
use std::path::Path;

fn paper(overrides: &[&str]) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::load(&path, &overrides, &registered_robots()).unwrap_or_else(|e| panic!("{e}"))
}

/// Every swarm evaluation: costs and pruned flags per particle.
#[derive(Default)]
struct Evaluations(Vec<(Vec<f64>, Vec<bool>)>);

impl Observer for Evaluations {
    fn swarm_iteration(&mut self, _case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        self.0.push((swarm.costs.to_vec(), swarm.pruned.to_vec()));
    }
}

fn run(e: &Experiment, threads: usize) -> (ExperimentResult, Evaluations) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut log = Evaluations::default();
    let result = pool.install(|| run_experiment(e, &mut log).unwrap_or_else(|e| panic!("{e}")));
    (result, log)
}

/// Trials (gains, cost and errors) and swarm histories (bests) are bit for bit equal.
fn assert_same_choices(a: &ExperimentResult, b: &ExperimentResult) {
    assert_eq!(a.cases.len(), b.cases.len());
    for (ca, cb) in a.cases.iter().zip(&b.cases) {
        assert_eq!(ca.trials.len(), cb.trials.len());
        for (ta, tb) in ca.trials.iter().zip(&cb.trials) {
            assert_eq!(ta.gains, tb.gains, "trial {}", ta.trial);
            assert_eq!(ta.cost.to_bits(), tb.cost.to_bits(), "trial {}", ta.trial);
            assert_eq!(ta.max_abs_error, tb.max_abs_error);
            assert_eq!(ta.rms_error, tb.rms_error);
            assert_eq!(ta.diverged, tb.diverged);
        }
        assert_eq!(ca.final_series.u, cb.final_series.u);
        assert_eq!(ca.final_series.e, cb.final_series.e);
        assert_eq!(ca.swarm_history.len(), cb.swarm_history.len());
        for (ia, ib) in ca.swarm_history.iter().zip(&cb.swarm_history) {
            assert_eq!(ia.best_cost.to_bits(), ib.best_cost.to_bits());
            assert_eq!(ia.best_gains, ib.best_gains);
        }
    }
}

/// Pruned and unpruned evaluations agree on every exact cost; returns the
/// number of pruned candidates.
fn compare_evaluations(pruned: &Evaluations, full: &Evaluations) -> usize {
    assert_eq!(pruned.0.len(), full.0.len());
    let mut count = 0;
    for (k, ((costs, flags), (full_costs, full_flags))) in pruned.0.iter().zip(&full.0).enumerate()
    {
        assert!(full_flags.iter().all(|&f| !f), "unpruned run pruned");
        for (n, ((&c, &p), &f)) in costs.iter().zip(flags).zip(full_costs).enumerate() {
            if p {
                count += 1;
                assert!(
                    c.is_finite() && c <= f,
                    "evaluation {k} particle {n}: {c} > {f}"
                );
            } else {
                assert_eq!(c.to_bits(), f.to_bits(), "evaluation {k} particle {n}");
            }
        }
    }
    count
}

#[test]
fn pruning_keeps_every_choice_and_exact_cost_of_a_short_paper_like_run() {
    for topology in ["gbest", "lbest"] {
        let set = |prune: &str| {
            paper(&[
                "trials=4",
                "dt=0.005",
                &format!("pso.topology={topology}"),
                &format!("pso.prune={prune}"),
            ])
        };
        let (full, full_log) = run(&set("false"), 2);
        let (one, one_log) = run(&set("true"), 1);
        let (two, two_log) = run(&set("true"), 2);
        assert_same_choices(&full, &one);
        assert_same_choices(&full, &two);
        let pruned = compare_evaluations(&one_log, &full_log);
        assert_eq!(compare_evaluations(&two_log, &full_log), pruned);
        assert!(pruned > 0, "{topology}: nothing was pruned");
        // the history counts them, and leaves them out of the iteration's min and mean
        let history = &two.cases[0].swarm_history;
        assert_eq!(history.iter().map(|it| it.pruned).sum::<usize>(), pruned);
        assert!(history
            .iter()
            .all(|it| it.best_cost <= it.iteration_min_cost));
        // nothing can be pruned in an initial swarm: every personal best is +inf
        assert!(history
            .iter()
            .filter(|it| it.iteration == 0)
            .all(|it| it.pruned == 0));
    }
}

#[test]
fn pruning_keeps_the_first_trials_of_the_paper_run() {
    let (full, full_log) = run(&paper(&["trials=2", "pso.prune=false"]), 2);
    let (pruned, pruned_log) = run(&paper(&["trials=2"]), 2);
    assert_same_choices(&full, &pruned);
    let count = compare_evaluations(&pruned_log, &full_log);
    let per_iteration: Vec<usize> = pruned.cases[0]
        .swarm_history
        .iter()
        .map(|it| it.pruned)
        .collect();
    eprintln!(
        "pruned {count} of {}: {per_iteration:?}",
        30 * per_iteration.len()
    );
    assert!(count > 0);
}

struct Spans(Experiment);

impl RobotVisitor for Spans {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let e = &self.0;
        let nominal = R::nominal_params();
        let plant = true_params(&nominal, &R::LINK_NAMES, &e.uncertainty).unwrap();
        let sim = BatchSimulator::<R, BatchScalar, N>::new(&nominal, &plant, trial_settings(e));
        let mut inputs = TrialInputs::first_trial(&desired_trajectory::<N>(e), e.intervals);
        let mut series = empty_series(N, e.intervals + 1);
        sim.simulate(&inputs, &[[0.0; N]], &mut series);
        let Law::Heuristic(law) = &e.learning.law else {
            panic!("the paper's law is heuristic")
        };
        inputs.learn_from(law, &series);
        let gains: Vec<[f64; N]> = (0..8).map(|l| [0.03 * (l + 1) as f64; N]).collect();
        let whole = sim.simulate(&inputs, &gains, &mut NoRecording);
        // uneven spans, and the lanes regrouped into other batches in between
        let mut lanes: Vec<LaneState<N>> = gains
            .iter()
            .map(|&g| LaneState::start(&inputs, g))
            .collect();
        let samples = e.intervals + 1;
        let cuts = [0, 1, 7, 400, 401, samples / 2, samples];
        for (k, span) in cuts.windows(2).enumerate() {
            lanes.rotate_left(k % 3);
            let width = [8, 3, 5][k % 3];
            for batch in lanes.chunks_mut(width) {
                sim.simulate_span(&inputs, batch, span[0]..span[1]);
            }
        }
        lanes.sort_by(|a, b| a.gain[0].total_cmp(&b.gain[0]));
        for (lane, outcome) in lanes.iter().zip(&whole) {
            assert!(!outcome.diverged);
            let cost = lane.cost_so_far(sim.settings());
            assert_eq!(
                cost.to_bits(),
                outcome.cost.to_bits(),
                "gain {:?}",
                lane.gain
            );
            assert_eq!(lane.max_abs_error, outcome.max_abs_error);
        }
    }
}

#[test]
fn a_trial_simulated_in_regrouped_spans_is_the_whole_trial_bit_for_bit() {
    let e = paper(&["duration=1.0"]);
    let robot = e.robot.clone();
    generated::visit_robot(&robot, Spans(e)).expect("paper_arm is generated");
}
