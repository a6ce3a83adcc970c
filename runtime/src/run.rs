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
use crate::experiment::{ConfigErrors, Experiment, GainSchedule};
use crate::lanes::MAX_LANES;
use crate::law::{
    lifted_operator, model_diagnostic, next_feedforward, nominal_system, LearningSpec,
    LinearisationPoint,
};
use crate::lifted::{LiftedError, LtvSystem};
use crate::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use crate::plant::{true_params, PlantError};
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
    /// The lowest and the mean cost of this iteration's particles (diverged ones,
    /// of infinite cost, left out of the mean; `NaN` when all diverged).
    pub iteration_min_cost: f64,
    /// The mean over the finite costs.
    pub iteration_mean_cost: f64,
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
    #[error("robot `{0}` is not in the generated registry (see `rodilc robots`)")]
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
    let mut cases = Vec::new();
    for (case, model) in experiment.cases.iter().zip(&mut models) {
        let (lower, upper) = match case.schedule {
            GainSchedule::Pso => (experiment.pso.lower.clone(), experiment.pso.upper.clone()),
            GainSchedule::Constant { .. } => (Vec::new(), Vec::new()),
        };
        let info = CaseInfo {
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
        };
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
        cases.push(runner.run(&case.schedule, observer)?);
        if crate::interrupt::requested() {
            break;
        }
    }
    let interrupted = crate::interrupt::requested();
    observer.run_finished(interrupted);
    Ok(ExperimentResult {
        experiment: experiment.clone(),
        cases,
        interrupted,
    })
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

impl<R: RobotModel<N>, const N: usize> CaseRunner<'_, R, N> {
    fn run(
        &mut self,
        schedule: &GainSchedule,
        observer: &mut dyn Observer,
    ) -> Result<CaseResult, RunError> {
        observer.case_started(&self.info);
        let mut rng = ChaCha8Rng::seed_from_u64(self.experiment.seed);
        let mut swarm_history = Vec::new();
        let mut certificates = None;
        self.record_trial(0, [0.0; N], observer)?;
        for trial in 1..=self.experiment.trials {
            // Ctrl-C stops the run between trials (the finished ones are kept).
            if crate::interrupt::requested() {
                break;
            }
            let (gains, source) = match schedule {
                GainSchedule::Constant { gains } => (array(gains), CONSTANT_GAINS),
                GainSchedule::Pso => (
                    self.tune_gains(trial, &mut rng, observer, &mut swarm_history)?,
                    TRIAL_ONE_GAINS,
                ),
            };
            if trial == 1 && self.experiment.certificates == CertificateMode::Auto {
                let certified = self.certifier.certify_case(self.learning, &gains, source);
                observer.case_certified(&self.info, &certified);
                certificates = Some(certified);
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
            certificates,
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
        let info = &self.info;
        swarm.minimise(
            |positions, costs| evaluate_swarm(self.simulator, &self.inputs, positions, costs),
            |swarm, costs| {
                let finite: Vec<f64> = costs.iter().copied().filter(|c| c.is_finite()).collect();
                history.push(SwarmIteration {
                    trial,
                    iteration: swarm.iteration() - 1,
                    best_cost: swarm.global_best_cost(),
                    best_gains: swarm.global_best().to_vec(),
                    iteration_min_cost: costs.iter().copied().fold(f64::INFINITY, f64::min),
                    iteration_mean_cost: finite.iter().sum::<f64>() / finite.len() as f64,
                });
                observer.swarm_iteration(
                    info,
                    &SwarmSnapshot {
                        trial,
                        iteration: swarm.iteration() - 1,
                        positions: swarm.positions(),
                        costs,
                        global_best: swarm.global_best(),
                        global_best_cost: swarm.global_best_cost(),
                    },
                )
            },
        );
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
