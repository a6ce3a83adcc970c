//! The experiment runner (docs/method.md §3–§4): for each case, trial 0 without
//! feed-forward, then learning trials `1..=trials`, each with its learning gain
//! `M^k` constant or tuned by the particle swarm, and the learning memory
//! updated from the trial's record. Observers are told about every case,
//! swarm iteration and trial.
//!
//! Conventions (docs/method.md §4): before learning trial `k` a fresh swarm (positions
//! uniform in the box, zero velocities) searches `diag(M^k)`, each candidate
//! costed by simulating trial `k` with it; trial `k`'s record is the simulation
//! at the swarm's best gains. The swarm's candidates are simulated in SIMD
//! batches of eight ([`BatchScalar`], one candidate per lane, batch `b` holding
//! particles `8b..8b+7`), batches in parallel with rayon; lanes do not interact
//! and every reduction runs in a fixed order, so results are bit-identical for
//! any number of threads. The record is re-simulated in lane 0, which gives
//! bit for bit what the swarm computed for that candidate.

use crate::certification::{
    CaseCertificates, CertificateMode, Certifier, CONSTANT_GAINS, TRIAL_ONE_GAINS,
};
use crate::experiment::{CaseSpec, ConfigErrors, Experiment, GainSchedule};
use crate::lanes::MAX_LANES;
use crate::law::{
    lifted_operator, model_diagnostic, next_feedforward, nominal_system, LearningSpec,
    LinearisationPoint,
};
use crate::lifted::{LiftedError, LtvSystem};
use crate::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use crate::plant::{true_params, PlantError};
use crate::pruning::PrunedEvaluation;
use crate::pso::{Bounds, ParticleSwarm, SwarmError};
use crate::trajectory::{BoundaryState, JointTrajectory};
use crate::trial::{
    empty_series, BatchSimulator, LaneOutcome, NoRecording, TrialInputs, TrialSettings,
};
use generated::{RobotModel, RobotVisitor, Scalar};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use thiserror::Error;

/// The scalar the swarm is simulated with: eight candidates per call.
///
/// `wide::f64x8` is one AVX-512 register where the target has AVX-512 (this
/// machine: 40 % less CPU time than `wide::f64x4` for the paper run) and two
/// AVX2 registers elsewhere. Each lane computes exactly what it computes in a
/// `wide::f64x4` (same operations, same `sin_cos`), so the choice does not
/// change any result.
pub type BatchScalar = crate::lanes::F64x8;

/// The results of one case.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case's static facts.
    pub info: CaseInfo,
    /// Trials `0..=trials`.
    pub trials: Vec<TrialRecord>,
    /// The first trial from which every trial is below the error bound ([`first_converged_trial`]).
    pub first_converged_trial: Option<usize>,
    /// The time series of the last trial.
    pub final_series: TrialSeries,
    /// Every PSO iteration of every tuned trial, in order (empty for constant gains).
    pub swarm_history: Vec<SwarmIteration>,
    /// The convergence certificates at trial 1's gains (docs/method.md §3.15); `None`
    /// with `certificates: off`, or when the case has no learning trial or was
    /// interrupted before trial 1.
    pub certificates: Option<CaseCertificates>,
}

/// One iteration of the swarm that tunes a trial's gains (docs/method.md §3.8): the
/// cost history a PSO user looks at.
#[derive(Clone, Debug, PartialEq)]
pub struct SwarmIteration {
    /// The trial whose gains are tuned.
    pub trial: usize,
    /// 0 for the initial swarm, then one per update.
    pub iteration: usize,
    /// The swarm's best cost so far and the gains that gave it.
    pub best_cost: f64,
    /// The gains of `best_cost`.
    pub best_gains: Vec<f64>,
    /// The lowest and the mean cost of this iteration's particles costed exactly
    /// (pruned ones, whose cost is only a lower bound, left out of both; diverged
    /// ones, of infinite cost, left out of the mean; `NaN` when none is left).
    pub iteration_min_cost: f64,
    /// The mean over the finite exact costs.
    pub iteration_mean_cost: f64,
    /// How many particles were pruned (docs/method.md §4.11): stopped once their
    /// partial cost reached their personal best, so their cost is not known.
    pub pruned: usize,
}

#[derive(Clone, Debug)]
/// The results of a whole run.
pub struct ExperimentResult {
    /// The experiment that was run.
    pub experiment: Experiment,
    /// One result per case, in file order.
    pub cases: Vec<CaseResult>,
    /// The user stopped the run (Ctrl-C, [`crate::interrupt`]): the last case
    /// holds the trials finished so far and later cases are missing.
    pub interrupted: bool,
}

#[derive(Debug, Error)]
/// Why an experiment cannot run.
pub enum RunError {
    #[error("robot `{0}` is not in the generated registry")]
    /// The robot is not in the registry.
    UnknownRobot(String),
    #[error("experiment is for {expected} joints but robot `{robot}` has {found}")]
    /// The experiment's number of joints is not the robot's.
    Dof {
        /// The robot's name.
        robot: String,
        /// The experiment's number of joints.
        expected: usize,
        /// The robot's number of joints.
        found: usize,
    },
    #[error("{file}: {error}")]
    /// The uncertainty does not fit the robot.
    Plant {
        /// The experiment file.
        file: String,
        /// What does not fit.
        error: PlantError,
    },
    #[error("{0}")]
    /// A case's learning law does not fit its model (checked before any trial).
    Model(ConfigErrors),
    #[error("case `{case}`, learning from trial {trial}: {error}")]
    /// A model-based law failed on a model relinearised during the run.
    Law {
        /// The case's name.
        case: String,
        /// The trial learned from.
        trial: usize,
        /// What failed.
        error: LiftedError,
    },
    #[error("{file}: pso: {error}")]
    /// The PSO settings are invalid.
    Swarm {
        /// The experiment file.
        file: String,
        /// What is invalid.
        error: SwarmError,
    },
}

impl RunError {
    /// What to do about it: the `help:` line printed under the error (empty when the
    /// error's own diagnostics carry their help lines).
    pub fn help(&self) -> String {
        match self {
            RunError::UnknownRobot(robot) => format!(
                "`rodilc robots` lists the robots built in; a robot file `robots/{robot}.yaml` is built in by `cargo build`"
            ),
            RunError::Dof { expected, found, .. } => format!(
                "give the experiment's per-joint fields {found} values each, or choose a robot with {expected} joints"
            ),
            RunError::Plant { error, .. } => match error {
                PlantError::MassScaleLength { expected, .. } => format!(
                    "give uncertainty.mass_scale one factor per link ({expected} values), or one for all"
                ),
                PlantError::StructuralZero { .. } => {
                    "place the payload so that it keeps that value zero (e.g. on the link's axis)"
                        .to_string()
                }
            },
            RunError::Swarm { error, .. } => match error {
                SwarmError::BoundsLength { .. } => {
                    "give pso.lower and pso.upper one value per joint each".to_string()
                }
                SwarmError::BadBound { dimension, .. } => format!(
                    "give joint {} finite bounds with pso.lower below pso.upper",
                    dimension + 1
                ),
                SwarmError::NoParticles => "set pso.particles to 1 or more".to_string(),
            },
            // each diagnostic carries its own help line
            RunError::Model(_) => String::new(),
            RunError::Law { case, .. } => format!(
                "linearise case `{case}`'s law about the desired motion (`learning.linearise_about: desired`), or lower its step sizes"
            ),
        }
    }
}

/// Whether every joint's maximum absolute error in `trial` is below its bound
/// (`bounds[i]` for joint `i`, in the joint's unit; docs/method.md §4.8).
pub fn below_bounds(trial: &TrialRecord, bounds: &[f64]) -> bool {
    trial
        .max_abs_error
        .iter()
        .zip(bounds)
        .all(|(&e, &bound)| e < bound)
}

/// The first trial from which every later trial (itself included) has every
/// joint's maximum absolute error below its bound (`bounds[i]` for joint `i`) and
/// did not diverge.
pub fn first_converged_trial(trials: &[TrialRecord], bounds: &[f64]) -> Option<usize> {
    let ok = |t: &TrialRecord| !t.diverged && below_bounds(t, bounds);
    let failing_after = trials.iter().rposition(|t| !ok(t));
    match failing_after {
        None => trials.first().map(|t| t.trial),
        Some(i) => trials.get(i + 1).map(|t| t.trial),
    }
}

/// Runs every case of `experiment` on the robot it names.
pub fn run_experiment(
    experiment: &Experiment,
    observer: &mut dyn Observer,
) -> Result<ExperimentResult, RunError> {
    struct Visit<'a> {
        experiment: &'a Experiment,
        observer: &'a mut dyn Observer,
    }
    impl RobotVisitor for Visit<'_> {
        type Output = Result<ExperimentResult, RunError>;
        fn visit<R: RobotModel<N>, const N: usize>(self) -> Self::Output {
            run_experiment_on::<R, N>(self.experiment, self.observer)
        }
    }
    generated::visit_robot(
        &experiment.robot,
        Visit {
            experiment,
            observer,
        },
    )
    .unwrap_or_else(|| Err(RunError::UnknownRobot(experiment.robot.clone())))
}

fn array<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

/// The trial settings of `experiment` for a robot with `N` joints.
pub fn trial_settings<const N: usize>(experiment: &Experiment) -> TrialSettings<N> {
    TrialSettings {
        duration: experiment.duration,
        intervals: experiment.intervals,
        kp: array(&experiment.kp),
        kv: array(&experiment.kv),
        control: experiment.control,
        method: experiment.integrator,
        limits: experiment.divergence,
        weights: experiment.pso.weights,
    }
}

/// The desired motion of `experiment`.
pub fn desired_trajectory<const N: usize>(experiment: &Experiment) -> JointTrajectory<N> {
    let t = &experiment.trajectory;
    let start = std::array::from_fn(|i| BoundaryState {
        position: t.start[i],
        velocity: t.start_velocity[i],
        acceleration: t.start_acceleration[i],
    });
    let end = std::array::from_fn(|i| BoundaryState {
        position: t.goal[i],
        velocity: t.goal_velocity[i],
        acceleration: t.goal_acceleration[i],
    });
    JointTrajectory::from_boundary(start, end, experiment.duration)
}

/// Runs every case of `experiment` on robot `R` (which must have `experiment.dof` joints).
pub fn run_experiment_on<R: RobotModel<N>, const N: usize>(
    experiment: &Experiment,
    observer: &mut dyn Observer,
) -> Result<ExperimentResult, RunError> {
    if experiment.dof != N {
        return Err(RunError::Dof {
            robot: R::NAME.to_string(),
            expected: experiment.dof,
            found: N,
        });
    }
    let nominal = R::nominal_params();
    let plant =
        true_params(&nominal, &R::LINK_NAMES, &experiment.uncertainty).map_err(|error| {
            RunError::Plant {
                file: experiment.source.clone(),
                error,
            }
        })?;
    let settings = trial_settings(experiment);
    let simulator = BatchSimulator::<R, BatchScalar, N>::new(&nominal, &plant, settings.clone());
    let trajectory = desired_trajectory::<N>(experiment);
    let mut models = check_laws::<R, N>(experiment, simulator.settings(), &trajectory)?;
    let certifier = Certifier::<R, N>::new(
        nominal,
        plant,
        &settings,
        &trajectory,
        experiment.uncertainty_set.as_ref(),
        experiment.seed,
    );
    // The certificates (§3.15) need a case's trial-1 gains and no trial needs them: they
    // are computed on the thread pool beside the trials, filling the time its workers
    // would wait, a constant case's from the start of the run, a PSO case's once its
    // swarm has chosen (with one thread, each before the swarm that follows it).
    let certify = experiment.certificates == CertificateMode::Auto && experiment.trials >= 1;
    let mut certificates: Vec<Option<CaseCertificates>> =
        experiment.cases.iter().map(|_| None).collect();
    let run = rayon::in_place_scope(|scope| -> Result<Vec<CaseResult>, RunError> {
        let mut slots: Vec<_> = certificates
            .iter_mut()
            .map(|slot| Some(slot).filter(|_| certify))
            .collect();
        for (case, slot) in experiment.cases.iter().zip(&mut slots) {
            if let GainSchedule::Constant { gains } = &case.schedule {
                if let Some(slot) = slot.take() {
                    let (certifier, learning, gains) = (&certifier, &case.learning, gains.clone());
                    scope.spawn(move |_| {
                        *slot = Some(certifier.certify_case(learning, &gains, CONSTANT_GAINS));
                    });
                }
            }
        }
        let mut cases = Vec::new();
        for ((case, model), slot) in experiment.cases.iter().zip(&mut models).zip(slots) {
            let info = case_info::<N>(experiment, case);
            let mut runner = CaseRunner {
                simulator: &simulator,
                certifier: &certifier,
                experiment,
                info,
                learning: &case.learning,
                model: model.take(),
                trajectory: &trajectory,
                inputs: TrialInputs::first_trial(&trajectory, experiment.intervals),
                series: empty_series(N, experiment.intervals + 1),
                records: Vec::with_capacity(experiment.trials + 1),
            };
            cases.push(runner.run(&case.schedule, observer, scope, slot)?);
            if crate::interrupt::requested() {
                break;
            }
        }
        Ok(cases)
    });
    let mut cases = run?;
    for (case, certified) in cases.iter_mut().zip(certificates) {
        // a constant case's were computed from the start: kept only if it reached trial 1
        let certified = certified.filter(|_| case.trials.len() > 1);
        if let Some(certified) = &certified {
            observer.case_certified(&case.info, certified);
        }
        case.certificates = certified;
    }
    let interrupted = crate::interrupt::requested();
    observer.run_finished(interrupted);
    Ok(ExperimentResult {
        experiment: experiment.clone(),
        cases,
        interrupted,
    })
}

/// What the observers are told of `case` of `experiment` on a robot with `N` joints.
fn case_info<const N: usize>(experiment: &Experiment, case: &CaseSpec) -> CaseInfo {
    let (lower, upper) = match case.schedule {
        GainSchedule::Pso => (experiment.pso.lower.clone(), experiment.pso.upper.clone()),
        GainSchedule::Constant { .. } => (Vec::new(), Vec::new()),
    };
    CaseInfo {
        name: case.name.clone(),
        schedule: case.schedule.kind(),
        robot: experiment.robot.clone(),
        dof: N,
        trials: experiment.trials,
        dt: experiment.dt,
        samples: experiment.intervals + 1,
        error_bound: experiment
            .error_bound
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max),
        error_bounds: experiment.error_bound.clone(),
        joint_units: experiment.joint_units.clone(),
        gain_lower: lower,
        gain_upper: upper,
    }
}

struct CaseRunner<'a, R, const N: usize> {
    simulator: &'a BatchSimulator<R, BatchScalar, N>,
    certifier: &'a Certifier<'a, R, N>,
    experiment: &'a Experiment,
    info: CaseInfo,
    learning: &'a LearningSpec,
    /// The lifted nominal model of a model-based law along the desired trajectory.
    model: Option<LtvSystem>,
    trajectory: &'a JointTrajectory<N>,
    inputs: TrialInputs<N>,
    series: TrialSeries,
    records: Vec<TrialRecord>,
}

impl<'a, R: RobotModel<N>, const N: usize> CaseRunner<'a, R, N> {
    /// Runs the case's trials; `certificates`, when given, receives the certificates at
    /// trial 1's gains, computed in `scope` beside the later trials.
    fn run<'s>(
        &mut self,
        schedule: &GainSchedule,
        observer: &mut dyn Observer,
        scope: &rayon::Scope<'s>,
        mut certificates: Option<&'s mut Option<CaseCertificates>>,
    ) -> Result<CaseResult, RunError>
    where
        'a: 's,
    {
        observer.case_started(&self.info);
        let mut rng = ChaCha8Rng::seed_from_u64(self.experiment.seed);
        let mut swarm_history = Vec::new();
        self.record_trial(0, [0.0; N], observer)?;
        for trial in 1..=self.experiment.trials {
            // Ctrl-C stops the run between trials (the finished ones are kept).
            if crate::interrupt::requested() {
                break;
            }
            let gains = match schedule {
                GainSchedule::Constant { gains } => array(gains),
                GainSchedule::Pso => {
                    self.tune_gains(trial, &mut rng, observer, &mut swarm_history)?
                }
            };
            if let Some(slot) = certificates.take() {
                let (certifier, learning) = (self.certifier, self.learning);
                scope.spawn(move |_| {
                    *slot = Some(certifier.certify_case(learning, &gains, TRIAL_ONE_GAINS));
                });
            }
            self.record_trial(trial, gains, observer)?;
        }
        let first = first_converged_trial(&self.records, &self.experiment.error_bound);
        if !crate::interrupt::requested() {
            observer.case_finished(&self.info, first);
        }
        Ok(CaseResult {
            info: self.info.clone(),
            trials: std::mem::take(&mut self.records),
            first_converged_trial: first,
            final_series: self.series.clone(),
            swarm_history,
            certificates: None,
        })
    }

    /// Simulates trial `trial` with `gains`, records it, tells the observers and
    /// learns from it for the next trial.
    fn record_trial(
        &mut self,
        trial: usize,
        gains: [f64; N],
        observer: &mut dyn Observer,
    ) -> Result<(), RunError> {
        let outcome = self
            .simulator
            .simulate(&self.inputs, &[gains], &mut self.series)[0];
        let record = TrialRecord {
            trial,
            max_abs_error: outcome.max_abs_error.to_vec(),
            rms_error: outcome.rms_error.to_vec(),
            gains: gains.to_vec(),
            cost: outcome.cost,
            diverged: outcome.diverged,
        };
        observer.trial_finished(&self.info, &record, &self.series);
        self.records.push(record);
        self.learn(trial)
    }

    /// The next trial's feed-forward from the trial just recorded, by the case's law
    /// (`crate::law`); a model-based law relinearised about the last trial keeps the
    /// desired trajectory's model where that trial diverged.
    fn learn(&mut self, trial: usize) -> Result<(), RunError> {
        let spec = self.learning;
        let relinearised = match (&self.model, spec.linearise_about) {
            (Some(_), LinearisationPoint::LastTrial) => nominal_system::<R, N>(
                spec,
                self.simulator.settings(),
                self.trajectory,
                Some(&self.series),
            )
            .ok(),
            _ => None,
        };
        let system = relinearised.as_ref().or(self.model.as_ref());
        let (base, direction) = next_feedforward(spec, system, &self.series, self.experiment.dt)
            .map_err(|error| RunError::Law {
                case: self.info.name.clone(),
                trial,
                error,
            })?;
        self.inputs.set_feedforward(&base, &direction, &self.series);
        Ok(())
    }

    /// Runs the swarm that picks `diag(M^trial)`, appending its iterations to
    /// `history`.
    fn tune_gains(
        &self,
        trial: usize,
        rng: &mut ChaCha8Rng,
        observer: &mut dyn Observer,
        history: &mut Vec<SwarmIteration>,
    ) -> Result<[f64; N], RunError> {
        let pso = &self.experiment.pso;
        let swarm_error = |error| RunError::Swarm {
            file: self.experiment.source.clone(),
            error,
        };
        let bounds = Bounds::new(pso.lower.clone(), pso.upper.clone()).map_err(swarm_error)?;
        let mut swarm = ParticleSwarm::new(pso.swarm, bounds, rng).map_err(swarm_error)?;
        let prune = pso.prune && crate::pruning::applies(self.simulator.settings());
        let (simulator, inputs) = (self.simulator, &self.inputs);
        // The whole search runs on a worker of the thread pool, so each evaluation's
        // batches start there instead of being handed over from this thread (and it
        // waiting) 21 times per trial; the observers hear of the iterations after it.
        let evaluated = rayon::scope(|_| {
            let mut evaluated = Vec::with_capacity(pso.swarm.iterations + 1);
            loop {
                let evaluation = evaluate_candidates(simulator, inputs, &swarm, prune);
                // a pruned candidate's lower bound is at least its personal best, so
                // it moves no best, exactly as its full cost would not (§4.11)
                swarm.tell(&evaluation.costs);
                evaluated.push((
                    swarm_iteration(trial, &swarm, &evaluation),
                    swarm.positions().to_vec(),
                    evaluation,
                ));
                if swarm.finished() {
                    break;
                }
                swarm.advance();
            }
            evaluated
        });
        for (iteration, positions, evaluation) in evaluated {
            observer.swarm_iteration(
                &self.info,
                &SwarmSnapshot {
                    trial,
                    iteration: iteration.iteration,
                    positions: &positions,
                    costs: &evaluation.costs,
                    pruned: &evaluation.pruned,
                    global_best: &iteration.best_gains,
                    global_best_cost: iteration.best_cost,
                },
            );
            history.push(iteration);
        }
        Ok(array(swarm.global_best()))
    }
}

/// The lifted nominal model of every case with a model-based law (`None` for the others),
/// along the desired trajectory, with its law built on it once: every problem (a singular
/// `G`, a dense size above the memory limit) is reported, naming its field, before any
/// trial runs (docs/method.md §3.14).
fn check_laws<R: RobotModel<N>, const N: usize>(
    experiment: &Experiment,
    settings: &TrialSettings<N>,
    trajectory: &JointTrajectory<N>,
) -> Result<Vec<Option<LtvSystem>>, RunError> {
    let mut diagnostics = Vec::new();
    let mut models = Vec::new();
    for case in &experiment.cases {
        let spec = &case.learning;
        if !spec.law.is_model_based() {
            models.push(None);
            continue;
        }
        let checked = nominal_system::<R, N>(spec, settings, trajectory, None).and_then(|system| {
            lifted_operator(spec, &system, &[1.0; N], experiment.dt)?;
            Ok(system)
        });
        match checked {
            Ok(system) => models.push(Some(system)),
            Err(error) => {
                let d = model_diagnostic(spec, &error, &experiment.source);
                if !diagnostics.contains(&d) {
                    diagnostics.push(d);
                }
                models.push(None);
            }
        }
    }
    if diagnostics.is_empty() {
        Ok(models)
    } else {
        Err(RunError::Model(ConfigErrors(diagnostics)))
    }
}

/// The costs of `swarm`'s current positions, pruned (§4.11) or not.
fn evaluate_candidates<R: RobotModel<N>, G: rand::Rng, const N: usize>(
    simulator: &BatchSimulator<R, BatchScalar, N>,
    inputs: &TrialInputs<N>,
    swarm: &ParticleSwarm<G>,
    prune: bool,
) -> PrunedEvaluation {
    let positions = swarm.positions();
    if prune {
        return crate::pruning::evaluate_pruned(
            simulator,
            inputs,
            positions,
            swarm.personal_best_costs(),
        );
    }
    let mut costs = vec![f64::INFINITY; positions.len()];
    evaluate_swarm(simulator, inputs, positions, &mut costs);
    PrunedEvaluation {
        pruned: vec![false; costs.len()],
        costs,
        batch_samples: 0,
    }
}

/// The history row of the iteration just told to `swarm`: min and mean over the
/// exactly costed particles only.
fn swarm_iteration<G: rand::Rng>(
    trial: usize,
    swarm: &ParticleSwarm<G>,
    evaluation: &PrunedEvaluation,
) -> SwarmIteration {
    let exact = || {
        evaluation
            .costs
            .iter()
            .zip(&evaluation.pruned)
            .filter(|(_, &pruned)| !pruned)
            .map(|(&c, _)| c)
    };
    let finite: Vec<f64> = exact().filter(|c| c.is_finite()).collect();
    SwarmIteration {
        trial,
        iteration: swarm.iteration() - 1,
        best_cost: swarm.global_best_cost(),
        best_gains: swarm.global_best().to_vec(),
        iteration_min_cost: exact().fold(f64::INFINITY, f64::min),
        iteration_mean_cost: finite.iter().sum::<f64>() / finite.len() as f64,
        pruned: evaluation.pruned.iter().filter(|&&p| p).count(),
    }
}

/// Costs of every particle: batch `b` simulates particles `8b..8b+7` in the
/// lanes of one SIMD trial; batches run in parallel.
pub fn evaluate_swarm<R: RobotModel<N>, const N: usize>(
    simulator: &BatchSimulator<R, BatchScalar, N>,
    inputs: &TrialInputs<N>,
    positions: &[Vec<f64>],
    costs: &mut [f64],
) {
    let gains: Vec<[f64; N]> = positions.iter().map(|p| array(p)).collect();
    costs
        .par_chunks_mut(BatchScalar::LANES)
        .zip(gains.par_chunks(BatchScalar::LANES))
        .for_each(|(costs, gains)| {
            let outcomes: [LaneOutcome<N>; MAX_LANES] =
                simulator.simulate(inputs, gains, &mut NoRecording);
            for (cost, outcome) in costs.iter_mut().zip(&outcomes) {
                *cost = outcome.cost;
            }
        });
}
