//! A terminal progress bar over an experiment run (an [`Observer`]): one bar
//! measured in simulated trials, with the case, trial and PSO iteration in its
//! message and an ETA. Hidden when standard error is not a terminal.

use crate::experiment::{Experiment, GainSchedule};
use crate::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use indicatif::{ProgressBar, ProgressStyle};

/// A terminal progress bar over an experiment run (an [`Observer`]).
pub struct ProgressObserver {
    bar: ProgressBar,
    particles: u64,
    iterations: usize,
}

/// Simulated trials in a whole run of `experiment` (swarm candidates included).
pub fn simulations(experiment: &Experiment) -> u64 {
    let pso = &experiment.pso.swarm;
    let per_learning_trial = |schedule: &GainSchedule| match schedule {
        GainSchedule::Constant { .. } => 1,
        GainSchedule::Pso => 1 + (pso.particles * (pso.iterations + 1)) as u64,
    };
    experiment
        .cases
        .iter()
        .map(|c| 1 + experiment.trials as u64 * per_learning_trial(&c.schedule))
        .sum()
}

impl ProgressObserver {
    /// A bar for the simulated trials of `experiment` (hidden when standard error is not a terminal).
    pub fn new(experiment: &Experiment) -> Self {
        let bar = ProgressBar::new(simulations(experiment));
        let style = ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} trials simulated, eta {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        ProgressObserver {
            bar,
            particles: experiment.pso.swarm.particles as u64,
            iterations: experiment.pso.swarm.iterations,
        }
    }
}

impl Observer for ProgressObserver {
    fn case_started(&mut self, case: &CaseInfo) {
        self.bar.set_message(format!("case {}", case.name));
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        self.bar.inc(self.particles);
        self.bar.set_message(format!(
            "case {}, trial {}/{}, pso iteration {}/{}",
            case.name, swarm.trial, case.trials, swarm.iteration, self.iterations
        ));
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, _series: &TrialSeries) {
        self.bar.inc(1);
        self.bar.set_message(format!(
            "case {}, trial {}/{}",
            case.name, record.trial, case.trials
        ));
    }
    fn case_finished(&mut self, _case: &CaseInfo, _first: Option<usize>) {
        if self.bar.position() >= self.bar.length().unwrap_or(0) {
            self.bar.finish_and_clear();
        }
    }
}
