//! Observers of an experiment run (argmin-style): the algorithms call these hooks
//! at trial and PSO-iteration granularity, never inside the simulation loop.
//! Rerun recording, progress bars and tests implement [`Observer`].
//!
//! Signals are flattened row-major: sample `j`, joint `i` is at `j * dof + i`.

use crate::certification::CaseCertificates;
use crate::experiment::ScheduleKind;

/// Static facts about one case (e.g. "pso" or "constant") of an experiment.
#[derive(Clone, Debug)]
pub struct CaseInfo {
    /// Case name, also its entity path component (e.g. `pso`, `constant`).
    pub name: String,
    /// How the case's learning gains are chosen.
    pub schedule: ScheduleKind,
    /// Registry name of the robot.
    pub robot: String,
    /// Number of joints.
    pub dof: usize,
    /// Learning trials after trial 0.
    pub trials: usize,
    /// Control sample time in s.
    pub dt: f64,
    /// Samples per trial, `T / dt + 1`.
    pub samples: usize,
    /// The largest of [`CaseInfo::error_bounds`]: one line drawn over the errors of
    /// every joint.
    pub error_bound: f64,
    /// The convergence bound of each joint, in its unit ([`CaseInfo::joint_units`]).
    pub error_bounds: Vec<f64>,
    /// The unit of each joint's position and error: `rad` or `m`.
    pub joint_units: Vec<&'static str>,
    /// PSO box bounds per joint (empty for constant gains).
    pub gain_lower: Vec<f64>,
    /// PSO box upper bounds per joint (empty for constant gains).
    pub gain_upper: Vec<f64>,
}

/// Per-trial metrics (one row of `summary.json` / the metrics CSV).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialRecord {
    /// Trial index, 0 for the trial without feed-forward.
    pub trial: usize,
    /// `max_j |e_ij|` per joint, in the joint's unit.
    pub max_abs_error: Vec<f64>,
    /// `sqrt(mean_j e_ij^2)` per joint, in the joint's unit.
    pub rms_error: Vec<f64>,
    /// Learning gains `diag(M^k)` used for this trial (zeros for trial 0).
    pub gains: Vec<f64>,
    /// `J = w_u ||u^k - u^{k-1}||^2 + w_e ||e^k||^2` (also for constant gains).
    pub cost: f64,
    /// The trial left the divergence bounds or turned non-finite (its cost is then infinite).
    pub diverged: bool,
}

/// The time series of one trial, `samples` rows of `dof` values each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialSeries {
    /// Number of joints: the values per row.
    pub dof: usize,
    /// Sample times in s, one per row.
    pub t: Vec<f64>,
    /// Desired positions `q_d`.
    pub q_desired: Vec<f64>,
    /// Measured positions `q`.
    pub q: Vec<f64>,
    /// Desired velocities `qd_d`.
    pub qd_desired: Vec<f64>,
    /// Measured velocities `qd`.
    pub qd: Vec<f64>,
    /// `e = q_d - q`.
    pub e: Vec<f64>,
    /// `ed = qd_d - qd`.
    pub ed: Vec<f64>,
    /// Outer-loop command `u = uff + Kp e + Kv ed`.
    pub u: Vec<f64>,
    /// Learning feed-forward `uff`.
    pub u_ff: Vec<f64>,
    /// Joint torques / forces `Qu`.
    pub torque: Vec<f64>,
}

/// One PSO iteration of the swarm that tunes trial `trial`'s gains.
#[derive(Clone, Debug)]
pub struct SwarmSnapshot<'a> {
    /// The trial whose gains the swarm tunes.
    pub trial: usize,
    /// 0 for the initial swarm, then one per update.
    pub iteration: usize,
    /// Particle positions, `particles` rows of `dof` values.
    pub positions: &'a [Vec<f64>],
    /// Each particle's cost `J` at this iteration (`+inf` when it diverged), or
    /// for a pruned particle the lower bound it was stopped at.
    pub costs: &'a [f64],
    /// Per particle: whether it was pruned (docs/method.md §4.11), its cost only a
    /// lower bound.
    pub pruned: &'a [bool],
    /// The best gains found so far.
    pub global_best: &'a [f64],
    /// Their cost.
    pub global_best_cost: f64,
}

/// Hooks called by the experiment runner. All have empty defaults.
pub trait Observer {
    /// Called once when a case starts, before its trial 0.
    fn case_started(&mut self, _case: &CaseInfo) {}
    /// Called after each PSO iteration of a tuned trial.
    fn swarm_iteration(&mut self, _case: &CaseInfo, _swarm: &SwarmSnapshot<'_>) {}
    /// Called once per trial, after it was simulated (with the chosen gains).
    fn trial_finished(&mut self, _case: &CaseInfo, _record: &TrialRecord, _series: &TrialSeries) {}
    /// Called once per case with its convergence certificates (docs/method.md §3.15) at
    /// trial 1's gains, when every case has run (they are computed beside the trials),
    /// in the cases' order, before `run_finished`; not for a case the run did not reach
    /// or that was interrupted before trial 1.
    fn case_certified(&mut self, _case: &CaseInfo, _certificates: &CaseCertificates) {}
    /// Called once when a case has run all its trials, with its first converged trial.
    fn case_finished(&mut self, _case: &CaseInfo, _first_converged_trial: Option<usize>) {}
    /// Called once when the run ends, also when it stopped early because the user
    /// interrupted it (`interrupted`; the current case then gets no
    /// `case_finished`). Recorders flush here.
    fn run_finished(&mut self, _interrupted: bool) {}
}

/// Several observers, each hook called on every one in order (what the CLI
/// builds: progress bar, recorders, ...).
impl Observer for Vec<Box<dyn Observer>> {
    fn case_started(&mut self, case: &CaseInfo) {
        self.iter_mut().for_each(|o| o.case_started(case));
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        self.iter_mut().for_each(|o| o.swarm_iteration(case, swarm));
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, series: &TrialSeries) {
        self.iter_mut()
            .for_each(|o| o.trial_finished(case, record, series));
    }
    fn case_certified(&mut self, case: &CaseInfo, certificates: &CaseCertificates) {
        self.iter_mut()
            .for_each(|o| o.case_certified(case, certificates));
    }
    fn case_finished(&mut self, case: &CaseInfo, first_converged_trial: Option<usize>) {
        self.iter_mut()
            .for_each(|o| o.case_finished(case, first_converged_trial));
    }
    fn run_finished(&mut self, interrupted: bool) {
        self.iter_mut().for_each(|o| o.run_finished(interrupted));
    }
}

/// Two observers, each hook called on the first, then the second (the CLI's: the
/// progress bars and such, then the recorder it asks for the outcome at the end).
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn case_started(&mut self, case: &CaseInfo) {
        self.0.case_started(case);
        self.1.case_started(case);
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        self.0.swarm_iteration(case, swarm);
        self.1.swarm_iteration(case, swarm);
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, series: &TrialSeries) {
        self.0.trial_finished(case, record, series);
        self.1.trial_finished(case, record, series);
    }
    fn case_certified(&mut self, case: &CaseInfo, certificates: &CaseCertificates) {
        self.0.case_certified(case, certificates);
        self.1.case_certified(case, certificates);
    }
    fn case_finished(&mut self, case: &CaseInfo, first_converged_trial: Option<usize>) {
        self.0.case_finished(case, first_converged_trial);
        self.1.case_finished(case, first_converged_trial);
    }
    fn run_finished(&mut self, interrupted: bool) {
        self.0.run_finished(interrupted);
        self.1.run_finished(interrupted);
    }
}

/// An observer that may not be there.
impl<O: Observer> Observer for Option<O> {
    fn case_started(&mut self, case: &CaseInfo) {
        if let Some(o) = self {
            o.case_started(case);
        }
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        if let Some(o) = self {
            o.swarm_iteration(case, swarm);
        }
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, series: &TrialSeries) {
        if let Some(o) = self {
            o.trial_finished(case, record, series);
        }
    }
    fn case_certified(&mut self, case: &CaseInfo, certificates: &CaseCertificates) {
        if let Some(o) = self {
            o.case_certified(case, certificates);
        }
    }
    fn case_finished(&mut self, case: &CaseInfo, first_converged_trial: Option<usize>) {
        if let Some(o) = self {
            o.case_finished(case, first_converged_trial);
        }
    }
    fn run_finished(&mut self, interrupted: bool) {
        if let Some(o) = self {
            o.run_finished(interrupted);
        }
    }
}

/// An observer that ignores everything.
impl Observer for () {}
