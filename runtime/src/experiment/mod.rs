//! Experiment files (`experiments/*.yaml`): the robot, its uncertainty, the task,
//! the controller and the learning-gain schedule of each case (docs/method.md §2–§4), with
//! validation that names the file, line, field and what was expected, and
//! `--set key=value` overrides of any field.
//!
//! ```yaml
//! name: paper                   # optional, defaults to the file name
//! robot: paper_arm              # a name from `rodilc robots`
//! output: results/paper         # optional, defaults to results/<name>
//! seed: 1
//! trials: 50                    # learning trials after trial 0
//! duration: 5.0                 # T, seconds
//! dt: 0.001                     # control sample time
//! integrator: { method: rk4, substeps: 1 }      # or { method: dopri5, relative_tolerance: 1e-12, absolute_tolerance: 1e-12 }
//! uncertainty: { mass_scale: 1.15 }             # one factor or one per link; optional payload: { mass, position: [x, y, z] }
//!                                               # and set: { mass_scale: [1.0, 1.3], samples: 64 } (robust certificate)
//! trajectory: { start: [0, 0, 0], goal: [1.5708, 0.7854, 0.5236] }   # optional start/goal _velocity/_acceleration
//! feedback: { kp: 10, kv: 6.3 }                 # one value or one per joint
//! control: { inner: feedback_linearisation }    # | pd_gravity | pd (then kp, kv are torque gains)
//! learning: { law: sign_d, injection: acceleration }   # sign_d | d | p | pd (pd also takes proportional: [..]) | norm_optimal | gradient | inverse; injection: acceleration | torque
//!                               # and tau, weights, solver, q_filter, lead, linearise_about (docs/method.md §3.14)
//! error_bound: 0.008          # per joint (rad or m), one value for every joint
//! certificates: auto          # or off: the cases' convergence certificates at trial 1's gains
//! divergence: { max_position: 100, max_velocity: 1000 }
//! pso: { particles: 30, iterations: 20, inertia: 0.9, c1: 1.9, c2: 2.0, topology: gbest,
//!        lower: [0, 0, 0], upper: [1, 0.5, 0.3], w_u: 0.001, w_e: 1, w_max: 0 }
//! cases:
//!   - { name: pso, schedule: pso }
//!   - { name: constant, schedule: constant, gains: [0.05, 0.095, 0.06] }
//!   - { name: nilc, schedule: constant, gains: 1, learning: { law: norm_optimal, weights: { input: 1e-8 } } }
//! ```
//!
//! Every field except `robot`, `trajectory.goal` and `cases` has the paper's value
//! (docs/method.md §3–§4) as default. Vectors take one value per joint, or one value
//! for all. The reader is in `read.rs`; the format is documented in
//! `experiments/README.md`.

mod fields;
pub mod limits;
mod read;
mod resolved;
pub mod sizes;

use crate::certification::{CertificateMode, UncertaintySet};
use crate::control::ControlStructure;
use crate::integrator::IntegrationMethod;
use crate::law::LearningSpec;
use crate::plant::Uncertainty;
use crate::pso::SwarmSettings;
use crate::trial::{CostWeights, DivergenceLimits};
use generated::JointInfo;
use robot::diagnostic::Diagnostic;
use std::fmt;
use std::path::{Path, PathBuf};

pub use resolved::FOLDER_HASH_DIGITS;

/// A robot the experiment may name: registry name, number of joints and their kinds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvailableRobot<'a> {
    /// Registry name.
    pub name: &'a str,
    /// Number of joints.
    pub dof: usize,
    /// Each joint (its kind, revolute or prismatic, gives the unit of its
    /// position); empty where unknown, when every joint counts as revolute.
    pub joints: &'a [JointInfo],
}

/// The robots of `generated::ROBOTS`.
pub fn registered_robots() -> Vec<AvailableRobot<'static>> {
    generated::ROBOTS
        .iter()
        .map(|r| AvailableRobot {
            name: r.name,
            dof: r.dof,
            joints: r.joints,
        })
        .collect()
}

/// Per-joint bounds as a message reads them: `0.008 rad` when every joint has the
/// same bound and unit, else each joint's (`[0.01 rad, 0.01 rad, 0.002 m]`).
pub fn describe_bounds(bounds: &[f64], units: &[&str]) -> String {
    let unit = |i: usize| units.get(i).copied().unwrap_or("rad");
    let uniform =
        bounds.windows(2).all(|w| w[0] == w[1]) && (0..bounds.len()).all(|i| unit(i) == unit(0));
    match bounds.first() {
        Some(b) if uniform => format!("{b} {}", unit(0)),
        _ => {
            let each: Vec<String> = bounds
                .iter()
                .enumerate()
                .map(|(i, b)| format!("{b} {}", unit(i)))
                .collect();
            format!("[{}]", each.join(", "))
        }
    }
}

/// How the learning gain `M^k` of a case is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum GainSchedule {
    /// The same `diag(M)` for every learning trial.
    Constant {
        /// `diag(M)`, one gain per joint.
        gains: Vec<f64>,
    },
    /// Tuned by the particle swarm before each learning trial.
    Pso,
}

impl GainSchedule {
    /// Which kind of schedule this is, without its data.
    pub fn kind(&self) -> ScheduleKind {
        match self {
            GainSchedule::Constant { .. } => ScheduleKind::Constant,
            GainSchedule::Pso => ScheduleKind::Pso,
        }
    }

    /// The schedule's name in experiment files and result files.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// The kind of a [`GainSchedule`]: what observers and result files need to know.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScheduleKind {
    /// Constant gains.
    Constant,
    /// Gains tuned by the particle swarm.
    Pso,
}

impl ScheduleKind {
    /// `constant` or `pso`, as written in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            ScheduleKind::Constant => "constant",
            ScheduleKind::Pso => "pso",
        }
    }
}

impl fmt::Display for ScheduleKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Clone, Debug, PartialEq)]
/// One entry of `cases:`: a named way to choose the learning gains.
pub struct CaseSpec {
    /// The case's name (its folder and entity path component, e.g. `pso`).
    pub name: String,
    /// How the learning gains `M^k` are chosen (for a model-based law, its step sizes).
    pub schedule: GainSchedule,
    /// The case's learning law, resolved: the case's own `learning:` block over the
    /// experiment's.
    pub learning: LearningSpec,
}

/// The swarm and its cost (docs/method.md §3).
#[derive(Clone, Debug, PartialEq)]
pub struct PsoSpec {
    /// Swarm size, iterations, coefficients and topology.
    pub swarm: SwarmSettings,
    /// Lower corner of the search box of `diag(M)`, one value per joint.
    pub lower: Vec<f64>,
    /// Upper corner of the search box of `diag(M)`, one value per joint.
    pub upper: Vec<f64>,
    /// The weights of the cost `J` (docs/method.md §3.6).
    pub weights: CostWeights,
    /// Stop simulating a candidate once its partial cost reaches its personal best
    /// (docs/method.md §4.11; default `true`). The chosen gains and every exact
    /// cost are the same either way.
    pub prune: bool,
}

/// Boundary conditions of the desired motion, one value per joint each.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySpec {
    /// `q(0)`, in each joint's unit.
    pub start: Vec<f64>,
    /// `q(T)`, in each joint's unit.
    pub goal: Vec<f64>,
    /// `qd(0)`.
    pub start_velocity: Vec<f64>,
    /// `qd(T)`.
    pub goal_velocity: Vec<f64>,
    /// `qdd(0)`.
    pub start_acceleration: Vec<f64>,
    /// `qdd(T)`.
    pub goal_acceleration: Vec<f64>,
}

/// A validated experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// The file it was read from (for messages).
    pub source: String,
    /// Names the run in `summary.json` (default: the file name).
    pub name: String,
    /// Registry name of the robot.
    pub robot: String,
    /// The robot's number of joints.
    pub dof: usize,
    /// The unit of each joint's position, error and error bound (`rad` or `m`).
    pub joint_units: Vec<&'static str>,
    /// Folder for the result files.
    pub output: PathBuf,
    /// Seed of the swarm's random numbers (ChaCha8).
    pub seed: u64,
    /// Learning trials after trial 0 (which has no feed-forward).
    pub trials: usize,
    /// Task time `T` in s.
    pub duration: f64,
    /// Control sample time in s (divides `T`).
    pub dt: f64,
    /// `N = T / dt`.
    pub intervals: usize,
    /// How the plant is advanced over one control interval.
    pub integrator: IntegrationMethod,
    /// How the simulated robot differs from the nominal model (docs/method.md §2.3).
    pub uncertainty: Uncertainty,
    /// The plants over which the robust certificate is the worst case
    /// (`uncertainty.set`, docs/method.md §3.15); `None` without one.
    pub uncertainty_set: Option<UncertaintySet>,
    /// Boundary conditions of the desired quintic motion (docs/method.md §4.3).
    pub trajectory: TrajectorySpec,
    /// Proportional feedback gains `Kp`, one per joint.
    pub kp: Vec<f64>,
    /// Derivative feedback gains `Kv`, one per joint.
    pub kv: Vec<f64>,
    /// The inner loop (`control.inner`) and the feed-forward's injection
    /// (`learning.injection`), docs/method.md §3.12.
    pub control: ControlStructure,
    /// The experiment's learning law (`learning:`), which a case's own `learning:`
    /// block overrides field by field ([`CaseSpec::learning`] is what each case runs).
    pub learning: LearningSpec,
    /// Per joint, in the joint's unit: the bound on `max |e_i|` for "converged".
    pub error_bound: Vec<f64>,
    /// Bounds whose crossing ends a trial as diverged (docs/method.md §4.7).
    pub divergence: DivergenceLimits,
    /// The swarm and its cost.
    pub pso: PsoSpec,
    /// The cases, each run on its own from trial 0.
    pub cases: Vec<CaseSpec>,
    /// Whether each case's convergence certificates are computed at its trial 1's gains
    /// (docs/method.md §3.15).
    pub certificates: CertificateMode,
}

/// Every problem found in an experiment file and its `--set` overrides (never
/// empty), top to bottom.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ConfigErrors(pub Vec<Diagnostic>);

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let blocks: Vec<String> = self.0.iter().map(ToString::to_string).collect();
        write!(f, "{}", blocks.join("\n"))
    }
}

impl Experiment {
    /// Reads and validates an experiment file, with `overrides` (`key=value`) applied.
    pub fn load(
        path: &Path,
        overrides: &[String],
        robots: &[AvailableRobot<'_>],
    ) -> Result<Self, ConfigErrors> {
        let text = robot::input::read_text(path).map_err(|e| {
            ConfigErrors(vec![Diagnostic::file_level(
                path,
                format!("cannot read the experiment file: {e}"),
            )
            .with_help(
                "check the path; `rodilc run` without a file runs experiments/paper.yaml",
            )])
        })?;
        let stem = path
            .file_stem()
            .map_or("experiment".into(), |s| s.to_string_lossy().into_owned());
        Self::parse(&text, path, &stem, overrides, robots)
    }

    /// Parses and validates experiment text; `source` names it in messages and
    /// `default_name` is used when the file has no `name`.
    pub fn parse(
        text: &str,
        source: impl AsRef<Path>,
        default_name: &str,
        overrides: &[String],
        robots: &[AvailableRobot<'_>],
    ) -> Result<Self, ConfigErrors> {
        read::read_experiment(text, source.as_ref(), default_name, overrides, robots)
            .map_err(ConfigErrors)
    }

    /// The error bounds with their units, as messages and tables show them.
    pub fn bounds_text(&self) -> String {
        describe_bounds(&self.error_bound, &self.joint_units)
    }
}

#[cfg(test)]
mod control_tests;
#[cfg(test)]
mod tests;
