//! The body of the fuzz target `experiment` (`fuzz/`), shared with its replay test
//! (see `robot::fuzzing`). Compiled with the `fuzzing` feature.

use crate::experiment::limits::{check_experiment_limits, experiment_trajectory};
use crate::experiment::{registered_robots, sizes, ConfigErrors, Experiment, GainSchedule};
use crate::plant::true_params;
use crate::pso::{Bounds, ParticleSwarm};
use generated::{RobotModel, RobotVisitor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::diagnostic::Origin;
use robot::fuzzing::{check_diagnostic, check_file_position};

/// Most `--set` overrides taken from one input.
const MAX_OVERRIDES: usize = 16;

/// The experiment file and its `--set` overrides: the text up to the first NUL byte
/// is the file (a NUL is an error in a file anyway), every line after it one override.
pub fn split_input(data: &[u8]) -> (String, Vec<String>) {
    let text = String::from_utf8_lossy(data);
    match text.split_once('\0') {
        None => (text.into_owned(), Vec::new()),
        Some((file, rest)) => (
            file.to_string(),
            rest.split('\n')
                .take(MAX_OVERRIDES)
                .map(str::to_string)
                .collect(),
        ),
    }
}

/// Fuzz target `experiment`: an experiment file with `--set` overrides (see
/// [`split_input`]), read against the generated robots as `rodilc run` reads it. An
/// accepted experiment is within every size limit, has one finite value per joint
/// wherever the run indexes by joint, and gets through the checks and the set-up the
/// run does before its first trial; a refused one has well-formed diagnostics.
pub fn experiment(data: &[u8]) {
    let (text, overrides) = split_input(data);
    let robots = registered_robots();
    match Experiment::parse(&text, "experiments/fuzz.yaml", "fuzz", &overrides, &robots) {
        Ok(e) => check_accepted(&e),
        Err(ConfigErrors(diagnostics)) => {
            assert!(
                !diagnostics.is_empty(),
                "a refused experiment without diagnostics"
            );
            for d in &diagnostics {
                check_diagnostic(d);
                match &d.origin {
                    Origin::File { .. } => check_file_position(d),
                    Origin::Override { argument } => assert!(
                        overrides.contains(argument),
                        "a diagnostic names an override not given: {d}"
                    ),
                }
            }
        }
    }
}

fn check_accepted(e: &Experiment) {
    let n = e.dof;
    let robot = generated::ROBOTS.iter().find(|r| r.name == e.robot);
    assert_eq!(robot.map(|r| r.dof), Some(n), "robot `{}`", e.robot);
    assert!(e.trials as u64 <= sizes::MAX_TRIALS);
    assert!(e.intervals >= 1 && e.intervals <= sizes::MAX_INTERVALS);
    assert!(e.pso.swarm.particles as u64 <= sizes::MAX_PARTICLES);
    assert!(e.pso.swarm.iterations as u64 <= sizes::MAX_ITERATIONS);
    let bytes = sizes::estimated_run_bytes(e.intervals, n, e.cases.len());
    assert!(bytes <= sizes::MAX_RUN_BYTES, "{bytes} bytes");
    // what the run allocates per case, computed without overflow
    let series = (e.intervals + 1).checked_mul(9 * n + 1);
    assert!(series.and_then(|s| s.checked_mul(8)).is_some());
    assert!(e.trials.checked_add(1).is_some());
    let t = &e.trajectory;
    let per_joint: [(&str, &[f64]); 10] = [
        ("kp", &e.kp),
        ("kv", &e.kv),
        ("start", &t.start),
        ("goal", &t.goal),
        ("start_velocity", &t.start_velocity),
        ("goal_velocity", &t.goal_velocity),
        ("start_acceleration", &t.start_acceleration),
        ("goal_acceleration", &t.goal_acceleration),
        ("mass_scale", &e.uncertainty.mass_scale),
        ("pso.lower", &e.pso.lower),
    ];
    for (name, values) in per_joint
        .into_iter()
        .chain([("pso.upper", &e.pso.upper[..])])
    {
        assert_eq!(values.len(), n, "{name}: {values:?}");
        assert!(values.iter().all(|x| x.is_finite()), "{name}: {values:?}");
    }
    for case in &e.cases {
        if let GainSchedule::Constant { gains } = &case.schedule {
            assert_eq!(gains.len(), n, "gains of case {}", case.name);
            assert!(gains.iter().all(|x| x.is_finite()), "{gains:?}");
        }
    }
    // the robust certificate's plants: bounded in number, positive and finite
    if let Some(set) = &e.uncertainty_set {
        assert!(set.plant_count() <= sizes::MAX_SET_PLANTS);
        let plants = set.plants(n, e.seed);
        assert_eq!(plants.len() as u64, set.plant_count());
        let valid = |x: &f64| x.is_finite() && *x > 0.0;
        assert!(plants.iter().all(|p| p.len() == n && p.iter().all(valid)));
    }
    for case in &e.cases {
        check_learning(&case.learning, n, e);
    }
    let scalars = [e.duration, e.dt, e.divergence.max_position];
    assert!(scalars.iter().all(|x| x.is_finite()), "{scalars:?}");
    assert_eq!(e.error_bound.len(), n, "error_bound");
    assert!(e.error_bound.iter().all(|x| x.is_finite() && *x > 0.0));
    assert!(e.duration > 0.0 && e.dt > 0.0);
    for p in experiment_trajectory(e) {
        let (q, qd, qdd) = p.evaluate(e.duration);
        assert!(q.is_finite() && qd.is_finite() && qdd.is_finite());
    }
    let limits = check_experiment_limits(e);
    if let Some(message) = limits.error_message(&e.robot) {
        assert!(!message.ends_with('.'), "{message}");
    }
    generated::visit_robot(&e.robot, SetUp(e));
}

/// A case's learning spec fits the robot and the sampling: one finite value per joint,
/// positive input weights, a cutoff below Nyquist, a lead shorter than the trial.
fn check_learning(spec: &crate::law::LearningSpec, n: usize, e: &Experiment) {
    use crate::control::LearningLaw;
    use crate::law::Law;
    let per_joint: Vec<&[f64]> = match &spec.law {
        Law::Heuristic(LearningLaw::PdType { proportional }) => vec![proportional],
        Law::NormOptimal { output, input, .. } => {
            assert!(input.iter().all(|r| *r > 0.0), "input weights {input:?}");
            vec![output, input]
        }
        Law::Gradient { output } => vec![output],
        _ => Vec::new(),
    };
    for values in per_joint {
        assert_eq!(values.len(), n, "{spec}: {values:?}");
        assert!(
            values.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{values:?}"
        );
    }
    assert!(spec.tau.is_finite() && spec.tau >= 0.0, "tau {}", spec.tau);
    if let Some(q) = &spec.q_filter {
        assert!(q.cutoff_hz > 0.0 && q.cutoff_hz < 0.5 / e.dt, "{q:?}");
        assert!(spec.filter(e.dt).is_ok(), "{q:?}");
    }
    assert!(spec.lead < e.intervals.max(1), "lead {}", spec.lead);
}

/// The set-up of `run::run_experiment_on` before the first trial: the plant, and the
/// swarm of every PSO case (built before each learning trial, so a swarm that
/// cannot be built would fail the run after the cases before it).
struct SetUp<'e>(&'e Experiment);

impl RobotVisitor for SetUp<'_> {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) -> Self::Output {
        let e = self.0;
        if let Err(error) = true_params(&R::nominal_params(), &R::LINK_NAMES, &e.uncertainty) {
            let message = error.to_string();
            assert!(!message.ends_with('.'), "{message}");
        }
        if !e.cases.iter().any(|c| c.schedule == GainSchedule::Pso) {
            return;
        }
        let bounds = Bounds::new(e.pso.lower.clone(), e.pso.upper.clone());
        let bounds = bounds.unwrap_or_else(|error| panic!("accepted pso bounds: {error}"));
        let rng = ChaCha8Rng::seed_from_u64(e.seed);
        let swarm = ParticleSwarm::new(e.pso.swarm, bounds, rng)
            .unwrap_or_else(|error| panic!("accepted swarm: {error}"));
        let finite = swarm.positions().iter().flatten().all(|x| x.is_finite());
        assert!(finite, "swarm positions are not finite");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_experiment_inputs_replay_without_a_failure() {
        robot::fuzzing::replay("experiment", experiment);
    }

    #[test]
    fn the_input_splits_into_the_file_and_one_override_per_line() {
        let (file, overrides) = split_input(b"robot: paper_arm\n\0trials=3\ndt=0.01");
        assert_eq!(file, "robot: paper_arm\n");
        assert_eq!(overrides, ["trials=3", "dt=0.01"]);
        assert_eq!(split_input(b"seed: 1").1, Vec::<String>::new());
    }
}
