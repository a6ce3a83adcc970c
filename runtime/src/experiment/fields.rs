//! The fields of an experiment file, mapping by mapping: their names and what each
//! expects (the text of "missing field" and "unknown field" help lines). The format
//! is documented in `experiments/README.md`.

use robot::yaml::{field, FieldSpec};

/// Longest case name: it becomes part of file names (`<case>_final_trial.csv`).
pub(super) const MAX_CASE_NAME: usize = 64;

pub(super) const TOP_FIELDS: &[FieldSpec] = &[
    field("name", "the experiment's name (default: the file name)"),
    field("robot", "a robot name, see `rodilc robots`"),
    field("output", "the results folder (default: results/<name>)"),
    field(
        "seed",
        "the seed of the swarm's random numbers, a whole number",
    ),
    field("trials", "the number of learning trials after trial 0"),
    field("duration", "the task time T in seconds"),
    field("dt", "the control sample time in seconds"),
    field("integrator", "`{ method: rk4 | dopri5, ... }`"),
    field(
        "uncertainty",
        "`{ mass_scale, payload }` of the simulated robot",
    ),
    field(
        "trajectory",
        "the desired motion, `{ start: [..], goal: [..] }`",
    ),
    field("feedback", "the PD gains `{ kp, kv }`"),
    field(
        "control",
        "the inner loop `{ inner: feedback_linearisation | pd_gravity | pd }`",
    ),
    field(
        "learning",
        "the learning law `{ law: sign_d | d | p | pd | norm_optimal | gradient | inverse, ... }`",
    ),
    field(
        "error_bound",
        "the convergence bound on each joint's max |e_i| in its unit (rad or m), one or one per joint",
    ),
    field(
        "divergence",
        "`{ max_position, max_velocity }` beyond which a trial diverged",
    ),
    field(
        "pso",
        "the swarm and its cost `{ particles, iterations, ..., w_u, w_e }`",
    ),
    field("cases", "a list of `{ name, schedule: pso | constant }`"),
    field(
        "certificates",
        "`auto` (each case's convergence certificates before its trial 1) or `off`",
    ),
];
pub(super) const INTEGRATOR_FIELDS: &[FieldSpec] = &[
    field("method", "`rk4` or `dopri5`"),
    field(
        "substeps",
        "RK4 steps per control sample, a whole number >= 1",
    ),
    field("relative_tolerance", "the dopri5 relative tolerance"),
    field("absolute_tolerance", "the dopri5 absolute tolerance"),
    field(
        "max_steps_per_interval",
        "the dopri5 step limit per control sample",
    ),
];
pub(super) const UNCERTAINTY_FIELDS: &[FieldSpec] = &[
    field(
        "mass_scale",
        "the real links' mass factor, one or one per link",
    ),
    field(
        "payload",
        "a point mass `{ mass, position: [x, y, z] }` on the last link",
    ),
    field(
        "set",
        "the plants of the robust certificate, `{ mass_scale: [low, high], samples: 64 }`",
    ),
];
pub(super) const SET_FIELDS: &[FieldSpec] = &[
    field(
        "mass_scale",
        "a range `[low, high]` of mass factors for all links, or one range per link",
    ),
    field(
        "samples",
        "the number of plants drawn from the ranges (seeded), a whole number >= 1",
    ),
    field(
        "grid",
        "the points per range of a gridded set (without `samples`), a whole number >= 2 (default 5)",
    ),
];
pub(super) const PAYLOAD_FIELDS: &[FieldSpec] = &[
    field("mass", "the payload's mass in kg"),
    field(
        "position",
        "the payload's position relative to the last joint in m",
    ),
];
pub(super) const TRAJECTORY_FIELDS: &[FieldSpec] = &[
    field("start", "the start position of each joint (default 0)"),
    field("goal", "the goal position of each joint"),
    field(
        "start_velocity",
        "the start velocity of each joint (default 0)",
    ),
    field(
        "goal_velocity",
        "the goal velocity of each joint (default 0)",
    ),
    field(
        "start_acceleration",
        "the start acceleration of each joint (default 0)",
    ),
    field(
        "goal_acceleration",
        "the goal acceleration of each joint (default 0)",
    ),
];
pub(super) const FEEDBACK_FIELDS: &[FieldSpec] = &[
    field("kp", "the position gain, one or one per joint"),
    field("kv", "the velocity gain, one or one per joint"),
];
pub(super) const LEARNING_FIELDS: &[FieldSpec] = &[
    field(
        "law",
        "`sign_d`, `d`, `p`, `pd`, `norm_optimal`, `gradient` or `inverse`",
    ),
    field(
        "proportional",
        "the P part of a `pd` law, one or one per joint",
    ),
    field(
        "injection",
        "where the feed-forward enters: `acceleration` or `torque`",
    ),
    field(
        "tau",
        "τ in s of the output y = q + τ qd a model-based law works on (default 0.05)",
    ),
    field(
        "weights",
        "`{ output, input }`: Q and R per joint of `norm_optimal` (Q of `gradient`)",
    ),
    field("solver", "`auto`, `dense` or `riccati` (norm_optimal)"),
    field(
        "q_filter",
        "a zero-phase low-pass on the update `{ cutoff_hz, order: 1 | 2 }`",
    ),
    field(
        "lead",
        "samples of non-causal shift of the update (default 0)",
    ),
    field(
        "linearise_about",
        "`desired` or `last_trial`: where a model-based law is linearised",
    ),
];
pub(super) const WEIGHTS_FIELDS: &[FieldSpec] = &[
    field(
        "output",
        "Q, the weight of the error, >= 0, one or one per joint (default 1)",
    ),
    field(
        "input",
        "R, the weight of the update, > 0, one or one per joint",
    ),
];
pub(super) const Q_FILTER_FIELDS: &[FieldSpec] = &[
    field(
        "cutoff_hz",
        "the cutoff in Hz, below the Nyquist frequency 1/(2 dt)",
    ),
    field("order", "the order of one pass, 1 or 2 (default 2)"),
];
pub(super) const CONTROL_FIELDS: &[FieldSpec] = &[field(
    "inner",
    "`feedback_linearisation`, `pd_gravity` or `pd`",
)];
pub(super) const DIVERGENCE_FIELDS: &[FieldSpec] = &[
    field("max_position", "the largest |q_i| of a sane trial"),
    field("max_velocity", "the largest |qd_i| of a sane trial"),
];
pub(super) const PSO_FIELDS: &[FieldSpec] = &[
    field("particles", "the swarm size, a whole number >= 1"),
    field("iterations", "the swarm's iterations per trial"),
    field("inertia", "the inertia weight w"),
    field("c1", "the cognitive coefficient"),
    field("c2", "the social coefficient"),
    field("topology", "`gbest` or `lbest`"),
    field(
        "lower",
        "the lower bound of each learning gain, one or one per joint (default 0)",
    ),
    field(
        "upper",
        "the upper bound of each learning gain, one or one per joint (default 1)",
    ),
    field("w_u", "the weight of the input change in the cost"),
    field("w_e", "the weight of the error in the cost"),
    field("w_max", "the weight of the max-norm error in the cost"),
];
pub(super) const CASE_FIELDS: &[FieldSpec] = &[
    field("name", "a name for the case, e.g. `pso`"),
    field("schedule", "`pso` or `constant`"),
    field(
        "gains",
        "the constant learning gains (a model-based law's step sizes), one or one per joint",
    ),
    field(
        "learning",
        "the case's own learning law, over the experiment's `learning` field by field",
    ),
];

/// The tables of the mappings below the top level, by the field that holds them.
const NESTED: &[(&str, &[FieldSpec])] = &[
    ("integrator", INTEGRATOR_FIELDS),
    ("uncertainty", UNCERTAINTY_FIELDS),
    ("uncertainty.payload", PAYLOAD_FIELDS),
    ("uncertainty.set", SET_FIELDS),
    ("trajectory", TRAJECTORY_FIELDS),
    ("feedback", FEEDBACK_FIELDS),
    ("learning", LEARNING_FIELDS),
    ("learning.weights", WEIGHTS_FIELDS),
    ("learning.q_filter", Q_FILTER_FIELDS),
    ("cases.learning", LEARNING_FIELDS),
    ("cases.learning.weights", WEIGHTS_FIELDS),
    ("cases.learning.q_filter", Q_FILTER_FIELDS),
    ("divergence", DIVERGENCE_FIELDS),
    ("pso", PSO_FIELDS),
    ("cases", CASE_FIELDS),
];

/// The help line of a problem in the field at `path` (`pso.upper.1`, `cases.0.name`):
/// what the field is, from the tables above; `None` for a path no table holds.
pub(super) fn field_help(path: &str) -> Option<String> {
    // list indices (`.1`) say which item, not which field
    let named: Vec<&str> = path
        .split('.')
        .filter(|p| !p.is_empty() && !p.bytes().all(|b| b.is_ascii_digit()))
        .collect();
    let (last, parent) = named.split_last()?;
    let specs = if parent.is_empty() {
        TOP_FIELDS
    } else {
        let parent = parent.join(".");
        NESTED.iter().find(|(p, _)| *p == parent)?.1
    };
    let spec = specs.iter().find(|s| s.name == *last)?;
    Some(format!("`{}` is {}", named.join("."), spec.expects))
}
