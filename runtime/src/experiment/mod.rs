//! Experiment files (`experiments/*.yaml`): the robot, its uncertainty, the task,
//! the controller and the learning-gain schedule of each case (SPEC §2–§4), with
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
//! trajectory: { start: [0, 0, 0], goal: [1.5708, 0.7854, 0.5236] }   # optional start/goal _velocity/_acceleration
//! feedback: { kp: 10, kv: 6.3 }                 # one value or one per joint
//! learning: { law: sign_d }                     # sign_d | d | p | pd (pd also takes proportional: [..])
//! error_bound: 0.008
//! divergence: { max_position: 100, max_velocity: 1000 }
//! pso: { particles: 30, iterations: 20, inertia: 0.9, c1: 1.9, c2: 2.0, topology: gbest,
//!        lower: [0, 0, 0], upper: [1, 0.5, 0.3], w_u: 0.001, w_e: 1, w_max: 0 }
//! cases:
//!   - { name: pso, schedule: pso }
//!   - { name: constant, schedule: constant, gains: [0.05, 0.095, 0.06] }
//! ```
//!
//! Every field except `robot`, `trajectory.goal` and `cases` has the paper's
//! value as default. Vectors take one value per joint, or one value for all.

pub mod tree;

use crate::control::LearningLaw;
use crate::integrator::{DormandPrinceSettings, IntegrationMethod};
use crate::plant::{Payload, Uncertainty};
use crate::pso::{SwarmSettings, Topology};
use crate::trial::{CostWeights, DivergenceLimits};
use std::fmt;
use std::path::{Path, PathBuf};
use tree::{Node, Origin, Value};

/// A robot the experiment may name: registry name and number of joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AvailableRobot<'a> {
    pub name: &'a str,
    pub dof: usize,
}

/// The robots of `generated::ROBOTS`.
pub fn registered_robots() -> Vec<AvailableRobot<'static>> {
    generated::ROBOTS
        .iter()
        .map(|r| AvailableRobot {
            name: r.name,
            dof: r.dof,
        })
        .collect()
}

/// How the learning gain `M^k` of a case is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum GainSchedule {
    /// The same `diag(M)` for every learning trial.
    Constant { gains: Vec<f64> },
    /// Tuned by the particle swarm before each learning trial.
    Pso,
}

impl GainSchedule {
    pub fn name(&self) -> &'static str {
        match self {
            GainSchedule::Constant { .. } => "constant",
            GainSchedule::Pso => "pso",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    pub name: String,
    pub schedule: GainSchedule,
}

/// The swarm and its cost (SPEC §3).
#[derive(Clone, Debug, PartialEq)]
pub struct PsoSpec {
    pub swarm: SwarmSettings,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub weights: CostWeights,
}

/// Boundary conditions of the desired motion, one value per joint each.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySpec {
    pub start: Vec<f64>,
    pub goal: Vec<f64>,
    pub start_velocity: Vec<f64>,
    pub goal_velocity: Vec<f64>,
    pub start_acceleration: Vec<f64>,
    pub goal_acceleration: Vec<f64>,
}

/// A validated experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// The file it was read from (for messages).
    pub source: String,
    pub name: String,
    pub robot: String,
    pub dof: usize,
    pub output: PathBuf,
    pub seed: u64,
    pub trials: usize,
    pub duration: f64,
    pub dt: f64,
    /// `N = T / dt`.
    pub intervals: usize,
    pub integrator: IntegrationMethod,
    pub uncertainty: Uncertainty,
    pub trajectory: TrajectorySpec,
    pub kp: Vec<f64>,
    pub kv: Vec<f64>,
    pub learning: LearningLaw,
    pub error_bound: f64,
    pub divergence: DivergenceLimits,
    pub pso: PsoSpec,
    pub cases: Vec<CaseSpec>,
}

/// One problem found in an experiment file.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// `file:line:column`, or `--set key=value`.
    pub location: String,
    /// Dotted field path, e.g. `pso.w_u`.
    pub field: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.location, self.message)
        } else {
            write!(f, "{}: {}: {}", self.location, self.field, self.message)
        }
    }
}

/// Every problem found in an experiment file (never empty).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lines: Vec<String> = self.0.iter().map(ToString::to_string).collect();
        write!(f, "{}", lines.join("\n"))
    }
}

impl Experiment {
    /// Reads and validates an experiment file, with `overrides` (`key=value`) applied.
    pub fn load(
        path: &Path,
        overrides: &[String],
        robots: &[AvailableRobot<'_>],
    ) -> Result<Self, ConfigErrors> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            ConfigErrors(vec![ConfigError {
                location: source.clone(),
                field: String::new(),
                message: format!("cannot read the experiment file: {e}"),
            }])
        })?;
        let stem = path
            .file_stem()
            .map_or("experiment".into(), |s| s.to_string_lossy().into_owned());
        Self::parse(&text, &source, &stem, overrides, robots)
    }

    /// Parses and validates experiment text; `source` names it in messages and
    /// `default_name` is used when the file has no `name`.
    pub fn parse(
        text: &str,
        source: &str,
        default_name: &str,
        overrides: &[String],
        robots: &[AvailableRobot<'_>],
    ) -> Result<Self, ConfigErrors> {
        let mut reader = Reader {
            source,
            errors: Vec::new(),
        };
        let mut root = match tree::parse_document(text) {
            Ok(root) => root,
            Err(e) => {
                reader.error(&e.origin, "", e.message);
                return Err(ConfigErrors(reader.errors));
            }
        };
        for argument in overrides {
            if let Err(message) = tree::apply_override(&mut root, argument) {
                reader.errors.push(ConfigError {
                    location: format!("--set {argument}"),
                    field: String::new(),
                    message,
                });
            }
        }
        let experiment = reader.experiment(&root, default_name, robots);
        match experiment {
            Some(e) if reader.errors.is_empty() => Ok(e),
            _ => Err(ConfigErrors(reader.errors)),
        }
    }
}

struct Reader<'s> {
    source: &'s str,
    errors: Vec<ConfigError>,
}

/// The fields of one mapping, with unknown keys reported at the end.
struct Fields<'n> {
    path: String,
    origin: &'n Origin,
    entries: &'n [(String, Origin, Node)],
    allowed: &'static [&'static str],
}

impl<'n> Fields<'n> {
    fn get(&self, key: &str) -> Option<&'n Node> {
        debug_assert!(self.allowed.contains(&key), "field {key} not declared");
        self.entries
            .iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, _, v)| v)
            .filter(|v| !v.is_null())
    }
    fn path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }
}

fn join(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Reader<'_> {
    fn location(&self, origin: &Origin) -> String {
        match origin {
            Origin::File { line, column } => format!("{}:{line}:{column}", self.source),
            Origin::Override { argument } => format!("--set {argument}"),
        }
    }

    fn error(&mut self, origin: &Origin, field: &str, message: impl Into<String>) {
        self.errors.push(ConfigError {
            location: self.location(origin),
            field: field.to_string(),
            message: message.into(),
        });
    }

    fn fields<'n>(
        &mut self,
        node: &'n Node,
        path: &str,
        allowed: &'static [&'static str],
    ) -> Option<Fields<'n>> {
        match &node.value {
            Value::Mapping(entries) => {
                for (key, origin, _) in entries {
                    if !allowed.contains(&key.as_str()) {
                        let field = if path.is_empty() {
                            key.clone()
                        } else {
                            format!("{path}.{key}")
                        };
                        self.error(
                            origin,
                            &field,
                            format!("unknown field, expected one of {}", join(allowed)),
                        );
                    }
                }
                Some(Fields {
                    path: path.to_string(),
                    origin: &node.origin,
                    entries,
                    allowed,
                })
            }
            _ => {
                let expected = format!(
                    "expected a mapping with fields {}, found {}",
                    join(allowed),
                    node.describe()
                );
                self.error(&node.origin, path, expected);
                None
            }
        }
    }

    fn required<'n>(&mut self, fields: &Fields<'n>, key: &str, what: &str) -> Option<&'n Node> {
        let node = fields.get(key);
        if node.is_none() {
            let message = format!("missing field `{key}` ({what})");
            self.error(fields.origin, &fields.path, message);
        }
        node
    }

    fn number_node(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        let parsed = match &node.value {
            Value::Scalar {
                text,
                quoted: false,
            } => parse_float(text),
            _ => None,
        };
        if parsed.is_none() {
            self.error(
                &node.origin,
                path,
                format!("expected {what}, found {}", node.describe()),
            );
        }
        parsed
    }

    /// A number satisfying `check` (described by `what`), or `default` if absent.
    fn number(
        &mut self,
        fields: &Fields<'_>,
        key: &str,
        default: f64,
        what: &str,
        check: impl Fn(f64) -> bool,
    ) -> Option<f64> {
        let Some(node) = fields.get(key) else {
            return Some(default);
        };
        let path = fields.path(key);
        let value = self.number_node(node, &path, what)?;
        if !check(value) {
            self.error(
                &node.origin,
                &path,
                format!("expected {what}, found {value}"),
            );
            return None;
        }
        Some(value)
    }

    fn integer(&mut self, fields: &Fields<'_>, key: &str, default: u64, min: u64) -> Option<u64> {
        let Some(node) = fields.get(key) else {
            return Some(default);
        };
        let path = fields.path(key);
        let parsed = match &node.value {
            Value::Scalar {
                text,
                quoted: false,
            } => text.replace('_', "").parse::<u64>().ok(),
            _ => None,
        };
        match parsed {
            Some(v) if v >= min => Some(v),
            _ => {
                let message = format!(
                    "expected a whole number >= {min}, found {}",
                    node.describe()
                );
                self.error(&node.origin, &path, message);
                None
            }
        }
    }

    fn text(&mut self, node: &Node, path: &str, what: &str) -> Option<String> {
        match &node.value {
            Value::Scalar { text, .. } if !node.is_null() => Some(text.clone()),
            _ => {
                self.error(
                    &node.origin,
                    path,
                    format!("expected {what}, found {}", node.describe()),
                );
                None
            }
        }
    }

    fn choice(
        &mut self,
        fields: &Fields<'_>,
        key: &str,
        default: &'static str,
        options: &[&'static str],
    ) -> Option<&'static str> {
        let Some(node) = fields.get(key) else {
            return Some(default);
        };
        let path = fields.path(key);
        let text = self.text(node, &path, &format!("one of {}", join(options)))?;
        let found = options.iter().find(|o| **o == text).copied();
        if found.is_none() {
            self.error(
                &node.origin,
                &path,
                format!("unknown value `{text}`, expected one of {}", join(options)),
            );
        }
        found
    }

    /// One number per joint, or a single number for every joint.
    fn vector(
        &mut self,
        fields: &Fields<'_>,
        key: &str,
        dof: usize,
        default: Option<f64>,
        what: &str,
        check: impl Fn(f64) -> bool,
    ) -> Option<Vec<f64>> {
        let path = fields.path(key);
        let node = match (fields.get(key), default) {
            (Some(node), _) => node,
            (None, Some(d)) => return Some(vec![d; dof]),
            // the length is unknown without a robot, which is reported already
            (None, None) if dof == 0 => return None,
            (None, None) => {
                let message = format!("missing field `{key}` ({dof} numbers, {what})");
                self.error(fields.origin, &fields.path, message);
                return None;
            }
        };
        let values = match &node.value {
            Value::Sequence(items) => {
                if dof != 0 && items.len() != dof {
                    let message = format!(
                        "expected {dof} numbers (one per joint), found {}",
                        items.len()
                    );
                    self.error(&node.origin, &path, message);
                    return None;
                }
                let mut values = Vec::with_capacity(dof);
                let mut ok = true;
                for (i, item) in items.iter().enumerate() {
                    let item_path = format!("{path}.{i}");
                    match self.number_node(item, &item_path, what) {
                        Some(v) if check(v) => values.push(v),
                        Some(v) => {
                            self.error(
                                &item.origin,
                                &item_path,
                                format!("expected {what}, found {v}"),
                            );
                            ok = false;
                        }
                        None => ok = false,
                    }
                }
                ok.then_some(values)?
            }
            Value::Scalar { .. } => {
                let what_all = format!("{what}, or a list of {dof} (one per joint)");
                let v = self.number_node(node, &path, &what_all)?;
                if !check(v) {
                    self.error(&node.origin, &path, format!("expected {what}, found {v}"));
                    return None;
                }
                vec![v; dof]
            }
            Value::Mapping(_) => {
                let message = format!("expected {dof} numbers (one per joint), found a mapping");
                self.error(&node.origin, &path, message);
                return None;
            }
        };
        Some(values)
    }

    fn experiment(
        &mut self,
        root: &Node,
        default_name: &str,
        robots: &[AvailableRobot<'_>],
    ) -> Option<Experiment> {
        const TOP: &[&str] = &[
            "name",
            "robot",
            "output",
            "seed",
            "trials",
            "duration",
            "dt",
            "integrator",
            "uncertainty",
            "trajectory",
            "feedback",
            "learning",
            "error_bound",
            "divergence",
            "pso",
            "cases",
        ];
        let top = self.fields(root, "", TOP)?;
        let name = match top.get("name") {
            Some(node) => self.text(node, "name", "a case-folder name"),
            None => Some(default_name.to_string()),
        };
        let robot = self.robot(&top, robots);
        // without a known robot (dof 0) lists of any length pass; everything else is still checked
        let dof = robot.map_or(0, |r| r.dof);
        let output = match top.get("output") {
            Some(node) => self
                .text(node, "output", "a folder path")
                .map(PathBuf::from),
            None => name.as_ref().map(|n| PathBuf::from("results").join(n)),
        };
        let seed = self.integer(&top, "seed", 1, 0);
        let trials = self.integer(&top, "trials", 50, 0);
        let duration = self.number(
            &top,
            "duration",
            5.0,
            "a positive duration in seconds",
            |x| x > 0.0 && x.is_finite(),
        );
        let dt = self.number(
            &top,
            "dt",
            0.001,
            "a positive sample time in seconds",
            |x| x > 0.0 && x.is_finite(),
        );
        let intervals = match (duration, dt) {
            (Some(t), Some(dt)) => {
                let n = (t / dt).round();
                if n < 1.0 || (n * dt - t).abs() > 1e-9 * t {
                    let origin = top.get("dt").map_or(top.origin, |n| &n.origin);
                    self.error(origin, "dt", format!("duration {t} s is not a whole number of samples of {dt} s; pick a dt that divides it"));
                    None
                } else {
                    Some(n as usize)
                }
            }
            _ => None,
        };
        let integrator = self.integrator(&top);
        let uncertainty = self.uncertainty(&top, dof);
        let trajectory = self.trajectory(&top, dof);
        let (kp, kv) = self.feedback(&top, dof);
        let learning = self.learning(&top, dof);
        let pso = self.pso(&top, dof);
        let cases = self.cases(&top, dof);
        let error_bound = self.number(
            &top,
            "error_bound",
            0.008,
            "a positive error bound in rad (or m)",
            |x| x > 0.0,
        );
        let divergence = self.divergence(&top);
        Some(Experiment {
            source: self.source.to_string(),
            name: name?,
            robot: robot?.name.to_string(),
            dof,
            output: output?,
            seed: seed?,
            trials: trials? as usize,
            duration: duration?,
            dt: dt?,
            intervals: intervals?,
            integrator: integrator?,
            uncertainty: uncertainty?,
            trajectory: trajectory?,
            kp: kp?,
            kv: kv?,
            learning: learning?,
            error_bound: error_bound?,
            divergence: divergence?,
            pso: pso?,
            cases: cases?,
        })
    }

    fn robot<'r>(
        &mut self,
        top: &Fields<'_>,
        robots: &[AvailableRobot<'r>],
    ) -> Option<AvailableRobot<'r>> {
        let node = self.required(top, "robot", "a robot name, see `rodilc robots`")?;
        let name = self.text(node, "robot", "a robot name")?;
        let found = robots.iter().find(|r| r.name == name).copied();
        if found.is_none() {
            let names: Vec<&str> = robots.iter().map(|r| r.name).collect();
            let available = if names.is_empty() {
                "none".to_string()
            } else {
                join(&names)
            };
            self.error(
                &node.origin,
                "robot",
                format!("unknown robot `{name}`; available robots: {available} (add a robot file to robots/ for another)"),
            );
        }
        found
    }

    fn integrator(&mut self, top: &Fields<'_>) -> Option<IntegrationMethod> {
        let Some(node) = top.get("integrator") else {
            return Some(IntegrationMethod::Rk4 { substeps: 1 });
        };
        let fields = self.fields(
            node,
            "integrator",
            &[
                "method",
                "substeps",
                "relative_tolerance",
                "absolute_tolerance",
                "max_steps_per_interval",
            ],
        )?;
        let method = self.choice(&fields, "method", "rk4", &["rk4", "dopri5"])?;
        if method == "rk4" {
            for key in [
                "relative_tolerance",
                "absolute_tolerance",
                "max_steps_per_interval",
            ] {
                if let Some(n) = fields.get(key) {
                    self.error(
                        &n.origin,
                        &fields.path(key),
                        "only used with `method: dopri5`; remove it or switch method",
                    );
                }
            }
            let substeps = self.integer(&fields, "substeps", 1, 1)?;
            Some(IntegrationMethod::Rk4 {
                substeps: substeps as usize,
            })
        } else {
            if let Some(n) = fields.get("substeps") {
                self.error(
                    &n.origin,
                    "integrator.substeps",
                    "only used with `method: rk4`; remove it or switch method",
                );
            }
            let d = DormandPrinceSettings::default();
            let positive = |x: f64| x > 0.0 && x.is_finite();
            let rtol = self.number(
                &fields,
                "relative_tolerance",
                d.relative_tolerance,
                "a positive tolerance",
                positive,
            );
            let atol = self.number(
                &fields,
                "absolute_tolerance",
                d.absolute_tolerance,
                "a positive tolerance",
                positive,
            );
            let steps = self.integer(
                &fields,
                "max_steps_per_interval",
                d.max_steps_per_interval as u64,
                1,
            );
            Some(IntegrationMethod::DormandPrince(DormandPrinceSettings {
                relative_tolerance: rtol?,
                absolute_tolerance: atol?,
                max_steps_per_interval: steps? as usize,
            }))
        }
    }

    fn uncertainty(&mut self, top: &Fields<'_>, dof: usize) -> Option<Uncertainty> {
        let Some(node) = top.get("uncertainty") else {
            return Some(Uncertainty {
                mass_scale: vec![1.0; dof],
                payload: None,
            });
        };
        let fields = self.fields(node, "uncertainty", &["mass_scale", "payload"])?;
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let mass_scale = self.vector(
            &fields,
            "mass_scale",
            dof,
            Some(1.0),
            "a positive mass factor",
            positive,
        );
        let payload = match fields.get("payload") {
            None => Some(None),
            Some(node) => {
                let p = self.fields(node, "uncertainty.payload", &["mass", "position"])?;
                let mass = self.number(&p, "mass", 0.0, "a payload mass >= 0 in kg", |x| {
                    x >= 0.0 && x.is_finite()
                });
                let position =
                    self.vector(&p, "position", 3, None, "a coordinate in m", f64::is_finite);
                Some(Some(Payload {
                    mass: mass?,
                    position: position?.try_into().ok()?,
                }))
            }
        };
        Some(Uncertainty {
            mass_scale: mass_scale?,
            payload: payload?,
        })
    }

    fn trajectory(&mut self, top: &Fields<'_>, dof: usize) -> Option<TrajectorySpec> {
        let node = self.required(
            top,
            "trajectory",
            "the desired motion, `{ start: [..], goal: [..] }`",
        )?;
        let fields = self.fields(
            node,
            "trajectory",
            &[
                "start",
                "goal",
                "start_velocity",
                "goal_velocity",
                "start_acceleration",
                "goal_acceleration",
            ],
        )?;
        let finite = f64::is_finite;
        let start = self.vector(&fields, "start", dof, Some(0.0), "a joint position", finite);
        let goal = self.vector(&fields, "goal", dof, None, "a joint position", finite);
        let v0 = self.vector(
            &fields,
            "start_velocity",
            dof,
            Some(0.0),
            "a joint velocity",
            finite,
        );
        let vf = self.vector(
            &fields,
            "goal_velocity",
            dof,
            Some(0.0),
            "a joint velocity",
            finite,
        );
        let a0 = self.vector(
            &fields,
            "start_acceleration",
            dof,
            Some(0.0),
            "a joint acceleration",
            finite,
        );
        let af = self.vector(
            &fields,
            "goal_acceleration",
            dof,
            Some(0.0),
            "a joint acceleration",
            finite,
        );
        Some(TrajectorySpec {
            start: start?,
            goal: goal?,
            start_velocity: v0?,
            goal_velocity: vf?,
            start_acceleration: a0?,
            goal_acceleration: af?,
        })
    }

    fn feedback(&mut self, top: &Fields<'_>, dof: usize) -> (Option<Vec<f64>>, Option<Vec<f64>>) {
        let gain = |x: f64| x >= 0.0 && x.is_finite();
        let Some(node) = top.get("feedback") else {
            return (Some(vec![10.0; dof]), Some(vec![6.3; dof]));
        };
        let Some(fields) = self.fields(node, "feedback", &["kp", "kv"]) else {
            return (None, None);
        };
        (
            self.vector(&fields, "kp", dof, Some(10.0), "a gain >= 0", gain),
            self.vector(&fields, "kv", dof, Some(6.3), "a gain >= 0", gain),
        )
    }

    fn learning(&mut self, top: &Fields<'_>, dof: usize) -> Option<LearningLaw> {
        let Some(node) = top.get("learning") else {
            return Some(LearningLaw::SignD);
        };
        let fields = self.fields(node, "learning", &["law", "proportional"])?;
        let law = self.choice(&fields, "law", "sign_d", &["sign_d", "d", "p", "pd"])?;
        if law != "pd" {
            if let Some(n) = fields.get("proportional") {
                self.error(
                    &n.origin,
                    "learning.proportional",
                    "only used with `law: pd`; remove it or switch law",
                );
            }
        }
        Some(match law {
            "sign_d" => LearningLaw::SignD,
            "d" => LearningLaw::DType,
            "p" => LearningLaw::PType,
            _ => LearningLaw::PdType {
                proportional: self.vector(
                    &fields,
                    "proportional",
                    dof,
                    None,
                    "a gain >= 0",
                    |x| x >= 0.0 && x.is_finite(),
                )?,
            },
        })
    }

    fn divergence(&mut self, top: &Fields<'_>) -> Option<DivergenceLimits> {
        let (p, v) = (100.0, 1000.0);
        let Some(node) = top.get("divergence") else {
            return Some(DivergenceLimits {
                max_position: p,
                max_velocity: v,
            });
        };
        let fields = self.fields(node, "divergence", &["max_position", "max_velocity"])?;
        let positive = |x: f64| x > 0.0;
        let max_position = self.number(&fields, "max_position", p, "a positive limit", positive);
        let max_velocity = self.number(&fields, "max_velocity", v, "a positive limit", positive);
        Some(DivergenceLimits {
            max_position: max_position?,
            max_velocity: max_velocity?,
        })
    }

    fn pso(&mut self, top: &Fields<'_>, dof: usize) -> Option<PsoSpec> {
        const KEYS: &[&str] = &[
            "particles",
            "iterations",
            "inertia",
            "c1",
            "c2",
            "topology",
            "lower",
            "upper",
            "w_u",
            "w_e",
            "w_max",
        ];
        let empty = Node {
            value: Value::Mapping(Vec::new()),
            origin: top.origin.clone(),
        };
        let node = top.get("pso").unwrap_or(&empty);
        let fields = self.fields(node, "pso", KEYS)?;
        let d = SwarmSettings::default();
        let particles = self.integer(&fields, "particles", d.particles as u64, 1);
        let iterations = self.integer(&fields, "iterations", d.iterations as u64, 0);
        let finite = |x: f64| x.is_finite();
        let inertia = self.number(
            &fields,
            "inertia",
            d.inertia,
            "a finite inertia weight",
            finite,
        );
        let c1 = self.number(
            &fields,
            "c1",
            d.cognitive,
            "a finite acceleration coefficient",
            finite,
        );
        let c2 = self.number(
            &fields,
            "c2",
            d.social,
            "a finite acceleration coefficient",
            finite,
        );
        let topology = self.choice(&fields, "topology", "gbest", &["gbest", "lbest"]);
        let paper_upper = [1.0, 0.5, 0.3];
        let default_upper = (dof == 3).then_some(()).map(|_| paper_upper);
        let gain = |x: f64| x >= 0.0 && x.is_finite();
        let lower = self.vector(&fields, "lower", dof, Some(0.0), "a gain bound >= 0", gain);
        let upper = match default_upper {
            Some(upper) if fields.get("upper").is_none() => Some(upper.to_vec()),
            _ => self.vector(&fields, "upper", dof, None, "a gain bound >= 0", gain),
        };
        if let (Some(l), Some(u)) = (&lower, &upper) {
            for i in 0..dof {
                if l[i] > u[i] {
                    let origin = fields.get("upper").map_or(fields.origin, |n| &n.origin);
                    self.error(
                        origin,
                        &format!("pso.upper.{i}"),
                        format!("upper bound {} is below the lower bound {}", u[i], l[i]),
                    );
                }
            }
        }
        let weight = |x: f64| x >= 0.0 && x.is_finite();
        let w_u = self.number(&fields, "w_u", 0.001, "a weight >= 0", weight);
        let w_e = self.number(&fields, "w_e", 1.0, "a weight >= 0", weight);
        let w_max = self.number(&fields, "w_max", 0.0, "a weight >= 0", weight);
        Some(PsoSpec {
            swarm: SwarmSettings {
                particles: particles? as usize,
                iterations: iterations? as usize,
                inertia: inertia?,
                cognitive: c1?,
                social: c2?,
                topology: if topology? == "gbest" {
                    Topology::Global
                } else {
                    Topology::Ring
                },
            },
            lower: lower?,
            upper: upper?,
            weights: CostWeights {
                input_change: w_u?,
                error: w_e?,
                max_error: w_max?,
            },
        })
    }

    fn cases(&mut self, top: &Fields<'_>, dof: usize) -> Option<Vec<CaseSpec>> {
        let node = self.required(
            top,
            "cases",
            "a list of `{ name, schedule: pso | constant }`",
        )?;
        let Value::Sequence(items) = &node.value else {
            self.error(
                &node.origin,
                "cases",
                format!("expected a list of cases, found {}", node.describe()),
            );
            return None;
        };
        if items.is_empty() {
            self.error(&node.origin, "cases", "expected at least one case");
            return None;
        }
        let mut cases = Vec::new();
        let mut ok = true;
        for (index, item) in items.iter().enumerate() {
            match self.case(item, index, dof) {
                Some(case) => {
                    if cases.iter().any(|c: &CaseSpec| c.name == case.name) {
                        let message = format!(
                            "duplicate case name `{}`; case names must differ",
                            case.name
                        );
                        self.error(&item.origin, &format!("cases.{index}.name"), message);
                        ok = false;
                    }
                    cases.push(case);
                }
                None => ok = false,
            }
        }
        ok.then_some(cases)
    }

    fn case(&mut self, node: &Node, index: usize, dof: usize) -> Option<CaseSpec> {
        let path = format!("cases.{index}");
        let fields = self.fields(node, &path, &["name", "schedule", "gains"])?;
        let name = self.required(&fields, "name", "a name for the case, e.g. `pso`");
        let name = name.and_then(|n| self.text(n, &format!("{path}.name"), "a case name"));
        if let Some(n) = &name {
            if n.is_empty()
                || !n
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                let origin = fields.get("name").map_or(fields.origin, |n| &n.origin);
                self.error(
                    origin,
                    &format!("{path}.name"),
                    format!("`{n}` must be letters, digits, `_` or `-` (it names output files)"),
                );
            }
        }
        self.required(&fields, "schedule", "`pso` or `constant`")?;
        let schedule = self.choice(&fields, "schedule", "pso", &["pso", "constant"])?;
        let schedule = if schedule == "constant" {
            let gains = self.vector(&fields, "gains", dof, None, "a learning gain >= 0", |x| {
                x >= 0.0 && x.is_finite()
            })?;
            GainSchedule::Constant { gains }
        } else {
            if let Some(n) = fields.get("gains") {
                self.error(
                    &n.origin,
                    &format!("{path}.gains"),
                    "only used with `schedule: constant` (the swarm picks the gains)",
                );
            }
            GainSchedule::Pso
        };
        Some(CaseSpec {
            name: name?,
            schedule,
        })
    }
}

/// YAML 1.2 core-schema floats and integers (`1`, `-0.5`, `1e-3`, `.inf` refused).
fn parse_float(text: &str) -> Option<f64> {
    let t = text.trim().replace('_', "");
    if t.is_empty()
        || t.chars()
            .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
    {
        return None;
    }
    t.parse::<f64>().ok().filter(|x| x.is_finite())
}

#[cfg(test)]
mod tests;
