//! Reading `learning:` blocks (the experiment's and each case's own, docs/method.md
//! §3.4, §3.13, §3.14): each block's fields are read and checked on their own, then a
//! case's block is laid over the experiment's, field by field, and the law decides which
//! fields apply. A field the case's law does not use is an error where the case gives
//! it, and is left out where the case inherits it.

use super::{finite_number, Reader};
use crate::control::LearningLaw;
use crate::experiment::fields::{LEARNING_FIELDS, Q_FILTER_FIELDS, WEIGHTS_FIELDS};
use crate::experiment::sizes;
use crate::law::{
    FieldOrigin, Law, LearningSpec, LinearisationPoint, QFilter, Solver, SpecOrigins, DEFAULT_TAU,
};
use robot::diagnostic::Mark;
use robot::yaml::{describe, Fields, Node, NodeKind};

/// One field as a block gives it: its value and where it was written.
#[derive(Clone, Debug)]
struct Given<T> {
    value: T,
    mark: Mark,
    path: String,
}

/// The weights `Q`, `R` and the solver as a block gives them.
type NormOptimalFields<'a> = (
    Option<&'a Given<Vec<f64>>>,
    Option<&'a Given<Vec<f64>>>,
    Option<&'a Given<Solver>>,
);

/// The fields one `learning:` block gives (`None`: not given, or given and invalid, which
/// is reported already).
#[derive(Clone, Debug, Default)]
pub(super) struct LearningBlock {
    mark: Option<Mark>,
    path: String,
    ok: bool,
    law: Option<Given<&'static str>>,
    proportional: Option<Given<Vec<f64>>>,
    tau: Option<Given<f64>>,
    output_weights: Option<Given<Vec<f64>>>,
    input_weights: Option<Given<Vec<f64>>>,
    solver: Option<Given<Solver>>,
    /// `Some(None)`: `q_filter: off`.
    q_filter: Option<Given<Option<QFilter>>>,
    lead: Option<Given<usize>>,
    linearise_about: Option<Given<LinearisationPoint>>,
}

impl LearningBlock {
    /// A block that gives no field (`learning:` absent): every field has its default.
    pub(super) fn empty(path: &str) -> Self {
        LearningBlock {
            path: path.to_string(),
            ok: true,
            ..LearningBlock::default()
        }
    }
}

/// The sample time and the number of sample steps, where known (checks of `q_filter`
/// and `lead`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Sampling {
    pub(super) dt: Option<f64>,
    pub(super) intervals: Option<usize>,
}

fn given<T>(value: Option<T>, node: &Node, path: String) -> Option<Given<T>> {
    value.map(|value| Given {
        value,
        mark: node.mark(),
        path,
    })
}

impl Reader<'_> {
    /// Reads the block at `node` (`path` is `learning` or `cases.I.learning`); `case`
    /// tells whether it is a case's own block, which may not set `injection`.
    pub(super) fn learning_block(
        &mut self,
        node: &Node,
        path: &str,
        dof: usize,
        sampling: Sampling,
        case: bool,
    ) -> LearningBlock {
        let errors_before = self.diags.len();
        let mut block = LearningBlock {
            mark: Some(node.mark()),
            path: path.to_string(),
            ..LearningBlock::default()
        };
        let Some(mut fields) = self.open(node, path, "the learning law", LEARNING_FIELDS) else {
            return block;
        };
        let law = fields.given("law").map(|n| (n, fields.path_of("law")));
        let law = law.and_then(|(n, p)| {
            let found = self.choice(&mut fields, "law", "sign_d", &Law::NAMES);
            given(found, n, p)
        });
        block.law = law;
        if let Some(node) = fields.given("injection") {
            if case {
                let message = "the injection is set for the whole experiment, not per case";
                let help = "move `injection` to the experiment's top-level `learning:` block";
                self.error_help(
                    node.mark(),
                    &fields.path_of("injection"),
                    message.to_string(),
                    help.to_string(),
                );
            } // else read by `control_structure`
        }
        let gain = |x: f64| x >= 0.0 && x.is_finite();
        block.proportional =
            self.given_vector(&mut fields, "proportional", dof, "a gain >= 0", gain);
        if let Some(n) = fields.given("tau") {
            let p = fields.path_of("tau");
            let tau_ok = |x: f64| x >= 0.0 && x.is_finite();
            let v = self.number(&mut fields, "tau", DEFAULT_TAU, "a time >= 0 in s", tau_ok);
            block.tau = given(v, n, p);
        }
        if let Some(node) = fields.given("weights") {
            self.weights(node, &fields.path_of("weights"), dof, &mut block);
        }
        if let Some(n) = fields.given("solver") {
            let p = fields.path_of("solver");
            let name = self.choice(&mut fields, "solver", "auto", &Solver::NAMES);
            let solver = name.and_then(|s| {
                [Solver::Auto, Solver::Dense, Solver::Riccati]
                    .into_iter()
                    .find(|v| v.name() == s)
            });
            block.solver = given(solver, n, p);
        }
        if let Some(node) = fields.given("q_filter") {
            let p = fields.path_of("q_filter");
            let off = matches!(&node.kind, NodeKind::Scalar(s) if s.text == "off");
            let filter = if off {
                Some(None)
            } else {
                self.q_filter(node, &p, sampling.dt).map(Some)
            };
            block.q_filter = given(filter, node, p);
        }
        if let Some(n) = fields.given("lead") {
            let p = fields.path_of("lead");
            let lead = self.integer(&mut fields, "lead", 0, (0, sizes::MAX_INTERVALS as u64));
            let lead = lead.map(|l| l as usize);
            match (lead, sampling.intervals) {
                (Some(l), Some(intervals)) if l >= intervals => {
                    let message = format!(
                        "a lead of {l} samples does not fit a trial of {intervals} control samples"
                    );
                    let help = format!("give a lead below {intervals} (a few samples are usual)");
                    self.error_help(n.mark(), &p, message, help);
                }
                _ => block.lead = given(lead, n, p),
            }
        }
        if let Some(n) = fields.given("linearise_about") {
            let p = fields.path_of("linearise_about");
            let options = LinearisationPoint::NAMES;
            let name = self.choice(&mut fields, "linearise_about", "desired", &options);
            let point = name.map(|s| {
                if s == LinearisationPoint::LastTrial.name() {
                    LinearisationPoint::LastTrial
                } else {
                    LinearisationPoint::Desired
                }
            });
            block.linearise_about = given(point, n, p);
        }
        self.finish(fields);
        block.ok = self.diags.len() == errors_before;
        block
    }

    /// A vector field of `fields`, if given.
    fn given_vector(
        &mut self,
        fields: &mut Fields<'_>,
        key: &str,
        dof: usize,
        what: &str,
        check: impl Fn(f64) -> bool,
    ) -> Option<Given<Vec<f64>>> {
        let node = fields.given(key)?;
        let path = fields.path_of(key);
        let value = self.vector(fields, key, dof, None, what, check);
        given(value, node, path)
    }

    /// `weights: {output, input}`: `Q` and `R` per joint.
    fn weights(&mut self, node: &Node, path: &str, dof: usize, block: &mut LearningBlock) {
        let Some(mut fields) = self.open(node, path, "the weights", WEIGHTS_FIELDS) else {
            return;
        };
        let nonnegative = |x: f64| x >= 0.0 && x.is_finite();
        block.output_weights =
            self.given_vector(&mut fields, "output", dof, "a weight >= 0", nonnegative);
        let positive = |x: f64| x > 0.0 && x.is_finite();
        block.input_weights =
            self.given_vector(&mut fields, "input", dof, "a weight > 0", positive);
        self.finish(fields);
    }

    /// `q_filter: {cutoff_hz, order}`, the cutoff below the Nyquist frequency.
    fn q_filter(&mut self, node: &Node, path: &str, dt: Option<f64>) -> Option<QFilter> {
        let mut fields = self.open(node, path, "the q-filter", Q_FILTER_FIELDS)?;
        let cutoff_node = self.required(&mut fields, "cutoff_hz");
        let cutoff_path = fields.path_of("cutoff_hz");
        let cutoff = cutoff_node.and_then(|n| {
            let positive = |x: f64| x > 0.0;
            let value = finite_number(n).filter(|&x| positive(x));
            if value.is_none() {
                let message = format!("expected a frequency > 0 in Hz, found {}", describe(n));
                self.error(n.mark(), &cutoff_path, message);
            }
            value
        });
        let cutoff = match (cutoff, dt, cutoff_node) {
            (Some(c), Some(dt), Some(n)) if c >= 0.5 / dt => {
                let nyquist = 0.5 / dt;
                let message = format!(
                    "cutoff {c} Hz is at or above the Nyquist frequency {nyquist} Hz of dt = {dt} s"
                );
                let help =
                    format!("give a cutoff below 1/(2 dt) = {nyquist} Hz, typically well below it");
                self.error_help(n.mark(), &cutoff_path, message, help);
                None
            }
            (c, _, _) => c,
        };
        let order = self.integer(&mut fields, "order", 2, (1, 2));
        self.finish(fields);
        Some(QFilter {
            cutoff_hz: cutoff?,
            order: order? as usize,
        })
    }

    /// The spec of `own` laid over `inherited` (the experiment's block, for a case), or
    /// `own` alone (the experiment's block, or a case without a block of its own).
    pub(super) fn learning_spec(
        &mut self,
        own: &LearningBlock,
        inherited: Option<&LearningBlock>,
        dof: usize,
    ) -> Option<LearningSpec> {
        if !own.ok || inherited.is_some_and(|b| !b.ok) {
            return None;
        }
        let law_given = own.law.as_ref().or(inherited.and_then(|b| b.law.as_ref()));
        let law_name = law_given.map_or("sign_d", |g| g.value);
        let model_based = ["norm_optimal", "gradient", "inverse"].contains(&law_name);
        let uses_output = ["norm_optimal", "gradient"].contains(&law_name);
        let norm_optimal = law_name == "norm_optimal";
        let model_laws = "a model-based law (`norm_optimal`, `gradient`, `inverse`)";
        let mut ok = true;
        let proportional = self.applicable(
            own,
            inherited,
            |b| &b.proportional,
            law_name == "pd",
            "`law: pd`",
            &mut ok,
        );
        let tau = self.applicable(own, inherited, |b| &b.tau, model_based, model_laws, &mut ok);
        let solver = self.applicable(
            own,
            inherited,
            |b| &b.solver,
            norm_optimal,
            "`law: norm_optimal`",
            &mut ok,
        );
        let output = self.applicable(
            own,
            inherited,
            |b| &b.output_weights,
            uses_output,
            "`law: norm_optimal` or `law: gradient`",
            &mut ok,
        );
        let input = self.applicable(
            own,
            inherited,
            |b| &b.input_weights,
            norm_optimal,
            "`law: norm_optimal`",
            &mut ok,
        );
        let about = self.applicable(
            own,
            inherited,
            |b| &b.linearise_about,
            model_based,
            model_laws,
            &mut ok,
        );
        let q_filter = self.applicable(own, inherited, |b| &b.q_filter, true, "", &mut ok);
        let lead = self.applicable(own, inherited, |b| &b.lead, true, "", &mut ok);
        let weights = (output.as_ref(), input.as_ref(), solver.as_ref());
        let law = self.law_of(own, law_name, proportional.as_ref(), weights, dof)?;
        let origins = SpecOrigins {
            law: self.origin(own, law_given.map(|g| (g.mark, g.path.as_str())), "law"),
            solver: self.origin(
                own,
                solver.as_ref().map(|g| (g.mark, g.path.as_str())),
                "solver",
            ),
            tau: self.origin(own, tau.as_ref().map(|g| (g.mark, g.path.as_str())), "tau"),
        };
        ok.then_some(LearningSpec {
            law,
            tau: tau.map_or(DEFAULT_TAU, |g| g.value),
            q_filter: q_filter.and_then(|g| g.value),
            lead: lead.map_or(0, |g| g.value),
            linearise_about: about.map_or(LinearisationPoint::Desired, |g| g.value),
            origins,
        })
    }

    /// The law `name` with its fields, or `None` (reported at `own`) where one it needs
    /// is missing.
    fn law_of(
        &mut self,
        own: &LearningBlock,
        name: &str,
        proportional: Option<&Given<Vec<f64>>>,
        (output, input, solver): NormOptimalFields<'_>,
        dof: usize,
    ) -> Option<Law> {
        let output = || output.map_or(vec![1.0; dof], |g| g.value.clone());
        Some(match name {
            "sign_d" => Law::Heuristic(LearningLaw::SignD),
            "d" => Law::Heuristic(LearningLaw::DType),
            "p" => Law::Heuristic(LearningLaw::PType),
            "pd" => {
                let Some(p) = proportional else {
                    let expects =
                        "the P part of a `pd` law, one or one per joint, e.g. `proportional: 0.5`";
                    self.missing_in(own, "proportional", expects);
                    return None;
                };
                Law::Heuristic(LearningLaw::PdType {
                    proportional: p.value.clone(),
                })
            }
            "gradient" => Law::Gradient { output: output() },
            "inverse" => Law::Inverse,
            _ => {
                let Some(input) = input else {
                    let expects = "the input weight R > 0 per joint of the norm-optimal law, e.g. `weights: {output: 1, input: 1e-8}`";
                    self.missing_in(own, "weights.input", expects);
                    return None;
                };
                Law::NormOptimal {
                    output: output(),
                    input: input.value.clone(),
                    solver: solver.map_or(Solver::Auto, |g| g.value),
                }
            }
        })
    }

    /// A field of the spec: `own`'s, else the inherited one, when the law uses it (`applies`);
    /// when it does not, an error where `own` gives it (`uses` says which laws do) and
    /// nothing where it is inherited.
    fn applicable<T: Clone>(
        &mut self,
        own: &LearningBlock,
        inherited: Option<&LearningBlock>,
        field: impl Fn(&LearningBlock) -> &Option<Given<T>>,
        applies: bool,
        uses: &str,
        ok: &mut bool,
    ) -> Option<Given<T>> {
        if applies {
            return field(own)
                .clone()
                .or_else(|| inherited.and_then(|b| field(b).clone()));
        }
        if let Some(g) = field(own) {
            let message = format!("only used with {uses}; remove it or switch law");
            self.error(g.mark, &g.path.clone(), message);
            *ok = false;
        }
        None
    }

    /// Where a field was written, for messages of the run's checks.
    fn origin(&self, own: &LearningBlock, at: Option<(Mark, &str)>, name: &str) -> FieldOrigin {
        match at {
            Some((mark, path)) => FieldOrigin {
                origin: Some(self.diags.diagnostic(mark, path, "").origin),
                path: path.to_string(),
            },
            None => FieldOrigin {
                path: format!("{}.{name}", own.path),
                origin: None,
            },
        }
    }

    /// A field the law needs and no block gives: reported at `own`'s block.
    fn missing_in(&mut self, own: &LearningBlock, field: &str, expects: &str) {
        let Some(mark) = own.mark else {
            return;
        };
        let message = format!("missing field `{field}`");
        let help = format!("add `{field}:`, {expects}");
        self.error_help(mark, &own.path, message, help);
    }
}
