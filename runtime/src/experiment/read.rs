//! Reading an experiment file: the YAML tree of [`robot::yaml`] (the reader shared
//! with robot files and `--set` overrides), its fields read against the tables
//! below, every problem collected as a [`Diagnostic`] before failing.

use super::{sizes, AvailableRobot, CaseSpec, Experiment, GainSchedule, PsoSpec, TrajectorySpec};
use crate::certification::{
    CertificateMode, MassScaleRanges, ScaleRange, SetSampling, UncertaintySet,
};
use crate::control::{ControlStructure, Injection, InnerLoop};
use crate::integrator::{DormandPrinceSettings, IntegrationMethod};
use crate::law::LearningSpec;
use crate::plant::{Payload, Uncertainty};
use crate::pso::{SwarmSettings, Topology};
use crate::trajectory::{BoundaryState, QuinticPolynomial};
use crate::trial::{CostWeights, DivergenceLimits};
use robot::diagnostic::{Diagnostic, Diagnostics, Mark, Origin, Source, SourcePos};
use robot::yaml::{
    apply_override, describe, fmt_number, parse_yaml, short, suggest, FieldSpec, Fields, Node,
    NodeKind, Scalar, ScalarValue,
};
use std::path::{Path, PathBuf};

mod learning;
use learning::{LearningBlock, Sampling};

use super::fields::{
    field_help, CASE_FIELDS, CONTROL_FIELDS, DIVERGENCE_FIELDS, FEEDBACK_FIELDS, INTEGRATOR_FIELDS,
    MAX_CASE_NAME, PAYLOAD_FIELDS, PSO_FIELDS, SET_FIELDS, TOP_FIELDS, TRAJECTORY_FIELDS,
    UNCERTAINTY_FIELDS,
};

/// Reads experiment `text` from the file `source`, with `overrides` applied.
pub(super) fn read_experiment(
    text: &str,
    source: &Path,
    default_name: &str,
    overrides: &[String],
    robots: &[AvailableRobot<'_>],
) -> Result<Experiment, Vec<Diagnostic>> {
    let mut reader = Reader {
        source,
        diags: Diagnostics::with_overrides(source, overrides),
    };
    let mut root = match parse_yaml(text) {
        // an empty file is an empty document at its start (overrides may fill it)
        Ok(mut documents) if documents.len() <= 1 => documents
            .pop()
            .unwrap_or_else(|| Node::null(SourcePos::new(1, 1), Source::Document)),
        Ok(documents) => {
            let message = format!(
                "file holds {} yaml documents, an experiment file holds one",
                documents.len()
            );
            let help = "remove the `---` that starts a second document; give the variants as `--set` overrides or a study";
            reader
                .diags
                .error_help(documents[1].mark(), "", message, help);
            return Err(reader.diags.into_vec());
        }
        Err(problem) => {
            let d = reader.diags.diagnostic(problem.pos, "", problem.message);
            reader.diags.push(match problem.help {
                Some(help) => d.with_help(help),
                None => d,
            });
            return Err(reader.diags.into_vec());
        }
    };
    for (index, argument) in overrides.iter().enumerate() {
        let source = Source::Override(index);
        if let Err(message) = apply_override(&mut root, argument, source) {
            reader.diags.error_help(
                Mark {
                    source,
                    pos: Default::default(),
                },
                "",
                message,
                "`--set` takes a dotted field path and a yaml value, e.g. `--set pso.w_u=0.01` or `--set cases.1.gains=[0.1, 0.1, 0.1]`",
            );
        }
    }
    let experiment = reader.experiment(&root, default_name, robots);
    match experiment {
        Some(e) if reader.diags.is_empty() => Ok(e),
        _ => {
            let mut diagnostics = reader.diags.into_vec();
            // top to bottom: the file, then each override in order
            diagnostics.sort_by_key(|d| match &d.origin {
                Origin::File { line, column } => (0, line.unwrap_or(0), column.unwrap_or(0)),
                Origin::Override { argument } => {
                    let index = overrides.iter().position(|o| o == argument);
                    (1 + index.unwrap_or(0), 0, 0)
                }
            });
            Err(diagnostics)
        }
    }
}

/// What a case's learning is read against: the experiment's block, its spec (`None` when
/// invalid) and the sampling.
type CaseLearning<'a> = (&'a LearningBlock, Option<&'a LearningSpec>, Sampling);

struct Reader<'s> {
    source: &'s Path,
    diags: Diagnostics,
}

fn join(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The number a node holds, if it is a finite core-schema number.
fn finite_number(node: &Node) -> Option<f64> {
    match &node.kind {
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Number(x),
            ..
        }) => Some(*x).filter(|x| x.is_finite()),
        _ => None,
    }
}

impl<'s> Reader<'s> {
    /// A problem at `mark` in `field`, with the field's meaning as its help line.
    fn error(&mut self, mark: Mark, field: &str, message: impl Into<String>) {
        let d = self.diags.diagnostic(mark, field, message);
        self.diags.push(match field_help(field) {
            Some(help) => d.with_help(help),
            None => d,
        });
    }

    /// A problem at `mark` in `field` with its own help line.
    fn error_help(&mut self, mark: Mark, field: &str, message: String, help: String) {
        let d = self.diags.diagnostic(mark, field, message).with_help(help);
        self.diags.push(d);
    }

    fn open<'n>(
        &mut self,
        node: &'n Node,
        path: &str,
        what: &str,
        specs: &'static [FieldSpec],
    ) -> Option<Fields<'n>> {
        Fields::open(node, path, what, specs, &mut self.diags)
    }

    fn finish(&mut self, fields: Fields<'_>) {
        fields.finish(&mut self.diags);
    }

    fn required<'n>(&mut self, fields: &mut Fields<'n>, key: &str) -> Option<&'n Node> {
        fields.required_given(key, &mut self.diags)
    }

    fn number_node(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        let parsed = finite_number(node);
        if parsed.is_none() {
            let message = format!("expected {what}, found {}", describe(node));
            self.error(node.mark(), path, message);
        }
        parsed
    }

    /// A number satisfying `check` (described by `what`), or `default` if absent.
    fn number(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        default: f64,
        what: &str,
        check: impl Fn(f64) -> bool,
    ) -> Option<f64> {
        let Some(node) = fields.given(key) else {
            return Some(default);
        };
        let path = fields.path_of(key);
        let value = self.number_node(node, &path, what)?;
        if !check(value) {
            self.error(
                node.mark(),
                &path,
                format!("expected {what}, found {value}"),
            );
            return None;
        }
        Some(value)
    }

    /// A whole number from `min` to `max` (a size the run allocates or loops over is
    /// bounded, so that no input can exhaust memory or run forever), or `default`.
    fn integer(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        default: u64,
        (min, max): (u64, u64),
    ) -> Option<u64> {
        let Some(node) = fields.given(key) else {
            return Some(default);
        };
        let path = fields.path_of(key);
        match robot::yaml::whole_number(node) {
            Some(v) if v >= min && v <= max => Some(v),
            Some(v) if v > max => {
                let message = format!("{v} is above the limit {max} of this field");
                let help = format!("give a whole number from {min} to {max}");
                let d = self
                    .diags
                    .diagnostic(node.mark(), &path, message)
                    .with_help(help);
                self.diags.push(d);
                None
            }
            _ => {
                let message = format!("expected a whole number >= {min}, found {}", describe(node));
                self.error(node.mark(), &path, message);
                None
            }
        }
    }

    fn text(&mut self, node: &Node, path: &str, what: &str) -> Option<String> {
        match &node.kind {
            NodeKind::Scalar(Scalar { text, value }) if *value != ScalarValue::Null => {
                Some(text.clone())
            }
            _ => {
                self.error(
                    node.mark(),
                    path,
                    format!("expected {what}, found {}", describe(node)),
                );
                None
            }
        }
    }

    fn choice(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        default: &'static str,
        options: &[&'static str],
    ) -> Option<&'static str> {
        let Some(node) = fields.given(key) else {
            return Some(default);
        };
        let path = fields.path_of(key);
        let text = self.text(node, &path, &format!("one of {}", join(options)))?;
        let found = options.iter().find(|o| **o == text).copied();
        if found.is_none() {
            self.unknown_value(node.mark(), &path, &text, options);
        }
        found
    }

    /// `text` is none of `options`: an error with the closest option suggested.
    fn unknown_value(&mut self, mark: Mark, path: &str, text: &str, options: &[&'static str]) {
        let message = format!(
            "unknown value `{}`, expected one of {}",
            short(text),
            join(options)
        );
        let help = match suggest(text, options.iter().copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None => format!("give one of {}", join(options)),
        };
        self.error_help(mark, path, message, help);
    }

    /// A field that only applies to another variant: an error when it is given.
    fn unused(&mut self, fields: &mut Fields<'_>, key: &str, message: &str) {
        if let Some(node) = fields.given(key) {
            let path = fields.path_of(key);
            self.error(node.mark(), &path, message);
        }
    }

    /// One number per joint, or a single number for every joint.
    fn vector(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        dof: usize,
        default: Option<f64>,
        what: &str,
        check: impl Fn(f64) -> bool,
    ) -> Option<Vec<f64>> {
        self.joint_vector(fields, key, dof, default, &|_| what.to_string(), check)
    }

    /// [`Reader::vector`] with what each joint's value is (`what(Some(i))`, with its
    /// unit) and what a single value for every joint is (`what(None)`).
    fn joint_vector(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        dof: usize,
        default: Option<f64>,
        what: &dyn Fn(Option<usize>) -> String,
        check: impl Fn(f64) -> bool,
    ) -> Option<Vec<f64>> {
        let path = fields.path_of(key);
        let node = match (fields.given(key), default) {
            (Some(node), _) => node,
            (None, Some(d)) => return Some(vec![d; dof]),
            // the length is unknown without a robot, which is reported already
            (None, None) if dof == 0 => return None,
            (None, None) => {
                fields.missing(key, &mut self.diags);
                return None;
            }
        };
        match &node.kind {
            NodeKind::Seq(items) => {
                if dof != 0 && items.len() != dof {
                    let message = format!(
                        "expected {dof} numbers (one per joint), found {}",
                        items.len()
                    );
                    let help = format!(
                        "the robot has {dof} joints: give {dof} values, or one value for every joint (`{key}: {}`)",
                        items.first().and_then(finite_number).map_or("1".into(), fmt_number)
                    );
                    self.error_help(node.mark(), &path, message, help);
                    return None;
                }
                let mut values = Vec::with_capacity(dof);
                let mut ok = true;
                for (i, item) in items.iter().enumerate() {
                    let item_path = format!("{path}.{i}");
                    let what = what(Some(i));
                    match self.number_node(item, &item_path, &what) {
                        Some(v) if check(v) => values.push(v),
                        Some(v) => {
                            self.error(
                                item.mark(),
                                &item_path,
                                format!("expected {what}, found {v}"),
                            );
                            ok = false;
                        }
                        None => ok = false,
                    }
                }
                ok.then_some(values)
            }
            NodeKind::Scalar(_) => {
                let what = what(None);
                let what_all = format!("{what}, or a list of {dof} (one per joint)");
                let v = self.number_node(node, &path, &what_all)?;
                if !check(v) {
                    self.error(node.mark(), &path, format!("expected {what}, found {v}"));
                    return None;
                }
                Some(vec![v; dof])
            }
            NodeKind::Map(_) => {
                let message = format!("expected {dof} numbers (one per joint), found a mapping");
                self.error(node.mark(), &path, message);
                None
            }
        }
    }

    fn experiment(
        &mut self,
        root: &Node,
        default_name: &str,
        robots: &[AvailableRobot<'_>],
    ) -> Option<Experiment> {
        let mut top = self.open(root, "", "an experiment", TOP_FIELDS)?;
        let name = match top.given("name") {
            Some(node) => self.text(node, "name", "a case-folder name"),
            None => Some(default_name.to_string()),
        };
        let robot = self.robot(&mut top, robots);
        // without a known robot (dof 0) lists of any length pass; everything else is still checked
        let dof = robot.map_or(0, |r| r.dof);
        let joint_units: Vec<&'static str> = (0..dof)
            .map(|i| {
                let joints = robot.map_or(&[][..], |r| r.joints);
                joints.get(i).map_or("rad", |j| j.kind.position_unit())
            })
            .collect();
        let output = match top.given("output") {
            Some(node) => self
                .text(node, "output", "a folder path")
                .map(PathBuf::from),
            None => name.as_ref().map(|n| PathBuf::from("results").join(n)),
        };
        let seed = self.integer(&mut top, "seed", 1, (0, u64::MAX));
        let trials = self.integer(&mut top, "trials", 50, (0, sizes::MAX_TRIALS));
        let (duration, dt, intervals) = self.sampling(&mut top);
        let integrator = self.integrator(&mut top);
        let (uncertainty, uncertainty_set) = self.uncertainty(&mut top, dof);
        let trajectory = self.trajectory(&mut top, dof);
        if let (Some(spec), Some(t)) = (&trajectory, duration) {
            let mark = top.given("trajectory").map_or(top.mark(), Node::mark);
            self.check_trajectory_is_finite(spec, t, mark);
        }
        let (kp, kv) = self.feedback(&mut top, dof);
        let sampling = Sampling { dt, intervals };
        let learning_block = self.learning(&mut top, dof, sampling);
        let learning = self.learning_spec(&learning_block, None, dof);
        let control = self.control_structure(&mut top);
        let pso = self.pso(&mut top, dof);
        let cases = self.cases(
            &mut top,
            dof,
            (&learning_block, learning.as_ref(), sampling),
        );
        let error_bound = self.error_bound(&mut top, &joint_units);
        let divergence = self.divergence(&mut top);
        let certificates = self
            .choice(&mut top, "certificates", "auto", &CertificateMode::NAMES)
            .map(|name| match name {
                "off" => CertificateMode::Off,
                _ => CertificateMode::Auto,
            });
        if let (Some(n), Some(cases)) = (intervals, &cases) {
            self.check_memory(n, dof, cases.len(), top.mark());
        }
        self.finish(top);
        Some(Experiment {
            source: self.source.display().to_string(),
            name: name?,
            robot: robot?.name.to_string(),
            dof,
            joint_units,
            output: output?,
            seed: seed?,
            trials: trials? as usize,
            duration: duration?,
            dt: dt?,
            intervals: intervals?,
            integrator: integrator?,
            uncertainty: uncertainty?,
            uncertainty_set: uncertainty_set?,
            trajectory: trajectory?,
            kp: kp?,
            kv: kv?,
            control: control?,
            learning: learning?,
            error_bound: error_bound?,
            divergence: divergence?,
            pso: pso?,
            cases: cases?,
            certificates: certificates?,
        })
    }

    /// Refuses a run whose signals would not fit in [`sizes::MAX_RUN_BYTES`]
    /// (estimated by [`sizes::estimated_run_bytes`]) before anything is allocated.
    fn check_memory(&mut self, intervals: usize, dof: usize, cases: usize, mark: Mark) {
        let bytes = sizes::estimated_run_bytes(intervals, dof, cases);
        if bytes > sizes::MAX_RUN_BYTES {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            let message = format!(
                "the run would need about {:.1} GiB for its signals ({} samples × {dof} joints × {cases} cases), above the limit {:.0} GiB",
                gib(bytes),
                intervals + 1,
                gib(sizes::MAX_RUN_BYTES)
            );
            let help = "make dt larger, the duration shorter or run fewer cases at once";
            let d = self.diags.diagnostic(mark, "dt", message).with_help(help);
            self.diags.push(d);
        }
    }

    /// `duration`, `dt` and the number of sample intervals `N = T / dt`.
    fn sampling(&mut self, top: &mut Fields<'_>) -> (Option<f64>, Option<f64>, Option<usize>) {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let duration = self.number(
            top,
            "duration",
            5.0,
            "a positive duration in seconds",
            positive,
        );
        let dt = self.number(
            top,
            "dt",
            0.001,
            "a positive sample time in seconds",
            positive,
        );
        let intervals = match (duration, dt) {
            (Some(t), Some(dt)) => {
                let n = (t / dt).round();
                let mark = top.given("dt").map_or(top.mark(), Node::mark);
                if n > sizes::MAX_INTERVALS as f64 {
                    let message = format!(
                        "duration {} s at dt {} s is {n:.1e} samples per trial, above the limit {}",
                        fmt_number(t),
                        fmt_number(dt),
                        sizes::MAX_INTERVALS
                    );
                    let help = "make dt larger or the duration shorter";
                    let d = self.diags.diagnostic(mark, "dt", message).with_help(help);
                    self.diags.push(d);
                    None
                } else if n < 1.0 || (n * dt - t).abs() > 1e-9 * t {
                    let message = format!("duration {t} s is not a whole number of samples of {dt} s; pick a dt that divides it");
                    self.error(mark, "dt", message);
                    None
                } else {
                    Some(n as usize)
                }
            }
            _ => None,
        };
        (duration, dt, intervals)
    }

    fn robot<'r>(
        &mut self,
        top: &mut Fields<'_>,
        robots: &[AvailableRobot<'r>],
    ) -> Option<AvailableRobot<'r>> {
        let node = self.required(top, "robot")?;
        let name = self.text(node, "robot", "a robot name")?;
        let found = robots.iter().find(|r| r.name == name).copied();
        if found.is_none() {
            let names: Vec<&str> = robots.iter().map(|r| r.name).collect();
            let available = if names.is_empty() {
                "none".to_string()
            } else {
                join(&names)
            };
            let message = format!("unknown robot `{}`; available robots: {available} (add a robot file to robots/ for another)", short(&name));
            let help = match suggest(&name, names.iter().copied()) {
                Some(s) => format!("did you mean `{s}`? `rodilc robots` lists the robots"),
                None => "`rodilc robots` lists the robots with their joints".to_string(),
            };
            self.error_help(node.mark(), "robot", message, help);
        }
        found
    }

    fn integrator(&mut self, top: &mut Fields<'_>) -> Option<IntegrationMethod> {
        let Some(node) = top.given("integrator") else {
            return Some(IntegrationMethod::Rk4 { substeps: 1 });
        };
        let mut fields = self.open(node, "integrator", "the integrator", INTEGRATOR_FIELDS)?;
        let method = self.choice(&mut fields, "method", "rk4", &["rk4", "dopri5"]);
        let result = match method? {
            "rk4" => {
                let only_dopri5 = "only used with `method: dopri5`; remove it or switch method";
                for key in [
                    "relative_tolerance",
                    "absolute_tolerance",
                    "max_steps_per_interval",
                ] {
                    self.unused(&mut fields, key, only_dopri5);
                }
                let substeps = self.integer(&mut fields, "substeps", 1, (1, sizes::MAX_SUBSTEPS));
                substeps.map(|s| IntegrationMethod::Rk4 {
                    substeps: s as usize,
                })
            }
            _ => {
                let only_rk4 = "only used with `method: rk4`; remove it or switch method";
                self.unused(&mut fields, "substeps", only_rk4);
                self.dormand_prince(&mut fields)
            }
        };
        self.finish(fields);
        result
    }

    fn dormand_prince(&mut self, fields: &mut Fields<'_>) -> Option<IntegrationMethod> {
        let d = DormandPrinceSettings::default();
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let tolerance = "a positive tolerance";
        let rtol = self.number(
            fields,
            "relative_tolerance",
            d.relative_tolerance,
            tolerance,
            positive,
        );
        let atol = self.number(
            fields,
            "absolute_tolerance",
            d.absolute_tolerance,
            tolerance,
            positive,
        );
        let steps = self.integer(
            fields,
            "max_steps_per_interval",
            d.max_steps_per_interval as u64,
            (1, sizes::MAX_STEPS_PER_INTERVAL),
        );
        Some(IntegrationMethod::DormandPrince(DormandPrinceSettings {
            relative_tolerance: rtol?,
            absolute_tolerance: atol?,
            max_steps_per_interval: steps? as usize,
        }))
    }

    /// The simulated plant's uncertainty and the uncertainty set of the robust
    /// certificate (`uncertainty.set`).
    fn uncertainty(
        &mut self,
        top: &mut Fields<'_>,
        dof: usize,
    ) -> (Option<Uncertainty>, Option<Option<UncertaintySet>>) {
        let Some(node) = top.given("uncertainty") else {
            let nominal = Uncertainty {
                mass_scale: vec![1.0; dof],
                payload: None,
            };
            return (Some(nominal), Some(None));
        };
        let Some(mut fields) =
            self.open(node, "uncertainty", "the uncertainty", UNCERTAINTY_FIELDS)
        else {
            return (None, None);
        };
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let mass_scale = self.vector(
            &mut fields,
            "mass_scale",
            dof,
            Some(1.0),
            "a positive mass factor",
            positive,
        );
        let payload = match fields.given("payload") {
            None => Some(None),
            Some(node) => self.payload(node),
        };
        let set = match fields.given("set") {
            None => Some(None),
            Some(node) => self.uncertainty_set(node, dof).map(Some),
        };
        self.finish(fields);
        let uncertainty = mass_scale
            .zip(payload)
            .map(|(mass_scale, payload)| Uncertainty {
                mass_scale,
                payload,
            });
        (uncertainty, set)
    }

    /// `uncertainty.set: { mass_scale: [low, high] | [[low, high], ..], samples | grid }`.
    fn uncertainty_set(&mut self, node: &Node, dof: usize) -> Option<UncertaintySet> {
        let path = "uncertainty.set";
        let mut fields = self.open(node, path, "the uncertainty set", SET_FIELDS)?;
        let mass_scale = self
            .required(&mut fields, "mass_scale")
            .and_then(|n| self.scale_ranges(n, &format!("{path}.mass_scale"), dof));
        let sampling = if fields.given("samples").is_some() {
            self.unused(
                &mut fields,
                "grid",
                "`grid` applies to a gridded set; with `samples` the plants are drawn",
            );
            let samples = self.integer(&mut fields, "samples", 1, (1, sizes::MAX_SET_PLANTS));
            samples.map(|samples| SetSampling::Random {
                samples: samples as usize,
            })
        } else {
            let points = self.integer(&mut fields, "grid", 5, (2, sizes::MAX_GRID_POINTS));
            points.map(|points| SetSampling::Grid {
                points: points as usize,
            })
        };
        self.finish(fields);
        let set = UncertaintySet {
            mass_scale: mass_scale?,
            sampling: sampling?,
        };
        let plants = set.plant_count();
        if plants > sizes::MAX_SET_PLANTS {
            let message = format!(
                "the grid has {plants} plants, above the limit {}",
                sizes::MAX_SET_PLANTS
            );
            let help = "give fewer `grid` points, a shared range instead of one per link, or draw `samples` plants".to_string();
            self.error_help(node.mark(), path, message, help);
            return None;
        }
        Some(set)
    }

    /// A range `[low, high]` of mass factors shared by all links, or one per link.
    fn scale_ranges(&mut self, node: &Node, path: &str, dof: usize) -> Option<MassScaleRanges> {
        let NodeKind::Seq(items) = &node.kind else {
            let message = format!(
                "expected a range [low, high] of mass factors, or one range per link, found {}",
                describe(node)
            );
            self.error(node.mark(), path, message);
            return None;
        };
        let per_link = items.iter().any(|i| matches!(i.kind, NodeKind::Seq(_)));
        if !per_link {
            return self.scale_range(node, path).map(MassScaleRanges::Shared);
        }
        if dof != 0 && items.len() != dof {
            let message = format!(
                "expected {dof} ranges (one per link), found {}",
                items.len()
            );
            let help = format!(
                "the robot has {dof} links: give {dof} ranges [low, high], or one range for all links"
            );
            self.error_help(node.mark(), path, message, help);
            return None;
        }
        let ranges: Vec<Option<ScaleRange>> = items
            .iter()
            .enumerate()
            .map(|(i, item)| self.scale_range(item, &format!("{path}.{i}")))
            .collect();
        ranges
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .map(MassScaleRanges::PerLink)
    }

    /// One range `[low, high]`, `0 < low ≤ high`.
    fn scale_range(&mut self, node: &Node, path: &str) -> Option<ScaleRange> {
        let items = match &node.kind {
            NodeKind::Seq(items) if items.len() == 2 => items,
            _ => {
                let message = format!(
                    "expected a range [low, high] of two mass factors, found {}",
                    describe(node)
                );
                self.error(node.mark(), path, message);
                return None;
            }
        };
        let mut ends = [0.0; 2];
        for (i, item) in items.iter().enumerate() {
            let item_path = format!("{path}.{i}");
            let value = self.number_node(item, &item_path, "a positive mass factor")?;
            if value <= 0.0 {
                let message = format!("expected a positive mass factor, found {value}");
                self.error(item.mark(), &item_path, message);
                return None;
            }
            ends[i] = value;
        }
        let [low, high] = ends;
        if low > high {
            let message = format!("the range is inverted: low {low} is above high {high}");
            let help = format!("write the range as [low, high]: [{high}, {low}]");
            self.error_help(node.mark(), path, message, help);
            return None;
        }
        Some(ScaleRange { low, high })
    }

    fn payload(&mut self, node: &Node) -> Option<Option<Payload>> {
        let mut p = self.open(node, "uncertainty.payload", "the payload", PAYLOAD_FIELDS)?;
        let mass = self.number(&mut p, "mass", 0.0, "a payload mass >= 0 in kg", |x| {
            x >= 0.0 && x.is_finite()
        });
        let position = self.vector(
            &mut p,
            "position",
            3,
            None,
            "a coordinate in m",
            f64::is_finite,
        );
        self.finish(p);
        Some(Some(Payload {
            mass: mass?,
            position: position?.try_into().ok()?,
        }))
    }

    fn trajectory(&mut self, top: &mut Fields<'_>, dof: usize) -> Option<TrajectorySpec> {
        let node = self.required(top, "trajectory")?;
        let mut fields = self.open(node, "trajectory", "the trajectory", TRAJECTORY_FIELDS)?;
        let finite = f64::is_finite;
        let mut joint_values = |reader: &mut Self, key: &str, default: Option<f64>, what: &str| {
            reader.vector(&mut fields, key, dof, default, what, finite)
        };
        let start = joint_values(self, "start", Some(0.0), "a joint position");
        let goal = joint_values(self, "goal", None, "a joint position");
        let v0 = joint_values(self, "start_velocity", Some(0.0), "a joint velocity");
        let vf = joint_values(self, "goal_velocity", Some(0.0), "a joint velocity");
        let a0 = joint_values(
            self,
            "start_acceleration",
            Some(0.0),
            "a joint acceleration",
        );
        let af = joint_values(self, "goal_acceleration", Some(0.0), "a joint acceleration");
        self.finish(fields);
        Some(TrajectorySpec {
            start: start?,
            goal: goal?,
            start_velocity: v0?,
            goal_velocity: vf?,
            start_acceleration: a0?,
            goal_acceleration: af?,
        })
    }

    /// The desired motion's quintics (docs/method.md §4.3) must stay finite: a goal of
    /// 1e308 overflows them into NaN, which would make every error look like zero.
    fn check_trajectory_is_finite(&mut self, spec: &TrajectorySpec, duration: f64, mark: Mark) {
        for i in 0..spec.goal.len() {
            let at = |v: &[f64]| v.get(i).copied().unwrap_or(0.0);
            let boundary = |q: &[f64], qd: &[f64], qdd: &[f64]| BoundaryState {
                position: at(q),
                velocity: at(qd),
                acceleration: at(qdd),
            };
            let quintic = QuinticPolynomial::from_boundary(
                boundary(&spec.start, &spec.start_velocity, &spec.start_acceleration),
                boundary(&spec.goal, &spec.goal_velocity, &spec.goal_acceleration),
                duration,
            );
            let finite = quintic.coefficients.iter().all(|c| c.is_finite())
                && (0..=16).all(|k| {
                    let (q, qd, qdd) = quintic.evaluate(duration * k as f64 / 16.0);
                    q.is_finite() && qd.is_finite() && qdd.is_finite()
                });
            if !finite {
                let message = format!(
                    "the desired motion of joint {} overflows (it is not finite); give start, goal, velocities and accelerations of physical size",
                    i + 1
                );
                self.error(mark, "trajectory", message);
            }
        }
    }

    fn feedback(
        &mut self,
        top: &mut Fields<'_>,
        dof: usize,
    ) -> (Option<Vec<f64>>, Option<Vec<f64>>) {
        let gain = |x: f64| x >= 0.0 && x.is_finite();
        let Some(node) = top.given("feedback") else {
            return (Some(vec![10.0; dof]), Some(vec![6.3; dof]));
        };
        let Some(mut fields) = self.open(node, "feedback", "the feedback gains", FEEDBACK_FIELDS)
        else {
            return (None, None);
        };
        let kp = self.vector(&mut fields, "kp", dof, Some(10.0), "a gain >= 0", gain);
        let kv = self.vector(&mut fields, "kv", dof, Some(6.3), "a gain >= 0", gain);
        self.finish(fields);
        (kp, kv)
    }

    /// The experiment's `learning:` block (an empty one when absent).
    fn learning(&mut self, top: &mut Fields<'_>, dof: usize, sampling: Sampling) -> LearningBlock {
        match top.given("learning") {
            Some(node) => self.learning_block(node, "learning", dof, sampling, false),
            None => LearningBlock::empty("learning"),
        }
    }

    /// `error_bound`: the bound on each joint's `max |e_i|` in the joint's unit (`rad`
    /// or `m`), one value or one per joint (default 0.008 for every joint).
    fn error_bound(&mut self, top: &mut Fields<'_>, units: &[&str]) -> Option<Vec<f64>> {
        let mixed = units.windows(2).any(|w| w[0] != w[1]);
        let what = |joint: Option<usize>| match (joint, units.first()) {
            (Some(i), _) => format!(
                "a positive error bound in {} (joint {})",
                units.get(i).copied().unwrap_or("rad"),
                i + 1
            ),
            (None, Some(_)) if mixed => format!(
                "a positive error bound in each joint's unit ({})",
                units.join(", ")
            ),
            (None, Some(unit)) => format!("a positive error bound in {unit}"),
            (None, None) => "a positive error bound in rad (or m)".to_string(),
        };
        let positive = |x: f64| x > 0.0 && x.is_finite();
        self.joint_vector(
            top,
            "error_bound",
            units.len(),
            Some(0.008),
            &what,
            positive,
        )
    }

    /// `control.inner` and `learning.injection` (docs/method.md §3.12). The injection
    /// defaults to `acceleration` with feedback linearisation and to `torque` with the
    /// PD inner loops, whose input is a torque.
    fn control_structure(&mut self, top: &mut Fields<'_>) -> Option<ControlStructure> {
        let inner = match top.given("control") {
            None => Some(InnerLoop::default()),
            Some(node) => {
                let mut fields = self.open(node, "control", "the controller", CONTROL_FIELDS)?;
                let default = InnerLoop::default().name();
                let name = self.choice(&mut fields, "inner", default, &InnerLoop::NAMES);
                self.finish(fields);
                let all = [
                    InnerLoop::FeedbackLinearisation,
                    InnerLoop::PdGravity,
                    InnerLoop::Pd,
                ];
                name.and_then(|name| all.into_iter().find(|l| l.name() == name))
            }
        }?;
        let injection_node = top.given("learning").and_then(|node| match &node.kind {
            NodeKind::Map(entries) => entries
                .iter()
                .find(|e| e.key == "injection")
                .map(|e| &e.value)
                .filter(|v| !v.is_null()),
            _ => None,
        });
        let Some(node) = injection_node else {
            let injection = if inner.takes_acceleration() {
                Injection::Acceleration
            } else {
                Injection::Torque
            };
            return Some(ControlStructure { inner, injection });
        };
        let path = "learning.injection";
        let text = self.text(node, path, &format!("one of {}", join(&Injection::NAMES)))?;
        let injection = match text.as_str() {
            "acceleration" => Injection::Acceleration,
            "torque" => Injection::Torque,
            _ => {
                self.unknown_value(node.mark(), path, &text, &Injection::NAMES);
                return None;
            }
        };
        if injection == Injection::Acceleration && !inner.takes_acceleration() {
            let message = format!(
                "`acceleration` injection needs `control.inner: feedback_linearisation`; the `{}` inner loop takes a torque",
                inner.name()
            );
            let help = "use `learning.injection: torque` (the default with this inner loop), or `control.inner: feedback_linearisation`";
            let d = self
                .diags
                .diagnostic(node.mark(), path, message)
                .with_help(help);
            self.diags.push(d);
            return None;
        }
        Some(ControlStructure { inner, injection })
    }

    fn divergence(&mut self, top: &mut Fields<'_>) -> Option<DivergenceLimits> {
        let (p, v) = (100.0, 1000.0);
        let Some(node) = top.given("divergence") else {
            return Some(DivergenceLimits {
                max_position: p,
                max_velocity: v,
            });
        };
        let mut fields = self.open(
            node,
            "divergence",
            "the divergence limits",
            DIVERGENCE_FIELDS,
        )?;
        let positive = |x: f64| x > 0.0;
        let max_position =
            self.number(&mut fields, "max_position", p, "a positive limit", positive);
        let max_velocity =
            self.number(&mut fields, "max_velocity", v, "a positive limit", positive);
        self.finish(fields);
        Some(DivergenceLimits {
            max_position: max_position?,
            max_velocity: max_velocity?,
        })
    }

    fn pso(&mut self, top: &mut Fields<'_>, dof: usize) -> Option<PsoSpec> {
        let empty = Node {
            kind: NodeKind::Map(Vec::new()),
            pos: top.mark().pos,
            source: top.mark().source,
        };
        let node = top.given("pso").unwrap_or(&empty);
        let mut fields = self.open(node, "pso", "the swarm settings", PSO_FIELDS)?;
        let swarm = self.swarm(&mut fields);
        let (lower, upper) = self.gain_box(&mut fields, dof);
        let weight = |x: f64| x >= 0.0 && x.is_finite();
        let w_u = self.number(&mut fields, "w_u", 0.001, "a weight >= 0", weight);
        let w_e = self.number(&mut fields, "w_e", 1.0, "a weight >= 0", weight);
        let w_max = self.number(&mut fields, "w_max", 0.0, "a weight >= 0", weight);
        self.finish(fields);
        Some(PsoSpec {
            swarm: swarm?,
            lower: lower?,
            upper: upper?,
            weights: CostWeights {
                input_change: w_u?,
                error: w_e?,
                max_error: w_max?,
            },
        })
    }

    fn swarm(&mut self, fields: &mut Fields<'_>) -> Option<SwarmSettings> {
        let d = SwarmSettings::default();
        let particles = self.integer(
            fields,
            "particles",
            d.particles as u64,
            (1, sizes::MAX_PARTICLES),
        );
        let iterations = self.integer(
            fields,
            "iterations",
            d.iterations as u64,
            (0, sizes::MAX_ITERATIONS),
        );
        let finite = |x: f64| x.is_finite();
        let inertia = self.number(
            fields,
            "inertia",
            d.inertia,
            "a finite inertia weight",
            finite,
        );
        let coefficient = "a finite acceleration coefficient";
        let c1 = self.number(fields, "c1", d.cognitive, coefficient, finite);
        let c2 = self.number(fields, "c2", d.social, coefficient, finite);
        let topology = self.choice(fields, "topology", "gbest", &["gbest", "lbest"]);
        Some(SwarmSettings {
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
        })
    }

    /// The swarm's box of learning gains, `lower` and `upper`: one value or one per
    /// joint, by default `[0, 1]` for every joint (the paper's box, `upper: [1, 0.5,
    /// 0.3]`, is written in `experiments/paper.yaml`).
    fn gain_box(
        &mut self,
        fields: &mut Fields<'_>,
        dof: usize,
    ) -> (Option<Vec<f64>>, Option<Vec<f64>>) {
        let gain = |x: f64| x >= 0.0 && x.is_finite();
        let lower = self.vector(fields, "lower", dof, Some(0.0), "a gain bound >= 0", gain);
        let upper = self.vector(fields, "upper", dof, Some(1.0), "a gain bound >= 0", gain);
        if let (Some(l), Some(u)) = (&lower, &upper) {
            for i in 0..dof {
                if l[i] > u[i] {
                    let mark = fields.given("upper").map_or(fields.mark(), Node::mark);
                    let message = format!("upper bound {} is below the lower bound {}", u[i], l[i]);
                    let help = format!(
                        "give joint {} an `upper` of at least its `lower` ({})",
                        i + 1,
                        l[i]
                    );
                    self.error_help(mark, &format!("pso.upper.{i}"), message, help);
                }
            }
        }
        (lower, upper)
    }

    fn cases(
        &mut self,
        top: &mut Fields<'_>,
        dof: usize,
        learning: CaseLearning<'_>,
    ) -> Option<Vec<CaseSpec>> {
        let node = self.required(top, "cases")?;
        let NodeKind::Seq(items) = &node.kind else {
            let message = format!("expected a list of cases, found {}", describe(node));
            self.error(node.mark(), "cases", message);
            return None;
        };
        if items.is_empty() {
            self.error(node.mark(), "cases", "expected at least one case");
            return None;
        }
        let mut cases = Vec::new();
        let mut ok = true;
        for (index, item) in items.iter().enumerate() {
            match self.case(item, index, dof, learning) {
                Some(case) => {
                    if cases.iter().any(|c: &CaseSpec| c.name == case.name) {
                        let message = format!(
                            "duplicate case name `{}`; case names must differ",
                            case.name
                        );
                        self.error(item.mark(), &format!("cases.{index}.name"), message);
                        ok = false;
                    }
                    cases.push(case);
                }
                None => ok = false,
            }
        }
        ok.then_some(cases)
    }

    fn case(
        &mut self,
        node: &Node,
        index: usize,
        dof: usize,
        (experiment_block, experiment_spec, sampling): CaseLearning<'_>,
    ) -> Option<CaseSpec> {
        let path = format!("cases.{index}");
        let mut fields = self.open(node, &path, "a case", CASE_FIELDS)?;
        let name = self.required(&mut fields, "name");
        let name = name.and_then(|n| self.text(n, &format!("{path}.name"), "a case name"));
        if let Some(n) = &name {
            let valid = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
            if n.len() > MAX_CASE_NAME {
                let mark = fields.given("name").map_or(fields.mark(), Node::mark);
                let message = format!(
                    "the case name has {} characters, at most {MAX_CASE_NAME} (it names output files)",
                    n.len()
                );
                self.error(mark, &format!("{path}.name"), message);
            } else if n.is_empty() || !n.chars().all(valid) {
                let mark = fields.given("name").map_or(fields.mark(), Node::mark);
                let message =
                    format!("`{n}` must be letters, digits, `_` or `-` (it names output files)");
                self.error(mark, &format!("{path}.name"), message);
            }
        }
        let schedule = self
            .required(&mut fields, "schedule")
            .and_then(|_| self.choice(&mut fields, "schedule", "pso", &["pso", "constant"]));
        let schedule = match schedule {
            Some("constant") => {
                let gain = |x: f64| x >= 0.0 && x.is_finite();
                self.vector(
                    &mut fields,
                    "gains",
                    dof,
                    None,
                    "a learning gain >= 0",
                    gain,
                )
                .map(|gains| GainSchedule::Constant { gains })
            }
            Some(_) => {
                let only_constant =
                    "only used with `schedule: constant` (the swarm picks the gains)";
                self.unused(&mut fields, "gains", only_constant);
                Some(GainSchedule::Pso)
            }
            None => None,
        };
        let learning = match fields.given("learning") {
            Some(block) => {
                let path = format!("{path}.learning");
                let own = self.learning_block(block, &path, dof, sampling, true);
                self.learning_spec(&own, Some(experiment_block), dof)
            }
            None => experiment_spec.cloned(),
        };
        self.finish(fields);
        Some(CaseSpec {
            name: name?,
            schedule: schedule?,
            learning: learning?,
        })
    }
}
