//! The resolved experiment: every field of a validated [`Experiment`], defaults and
//! `--set` overrides included, written back in the experiment file's own form (JSON
//! is YAML, so the resolved experiment is itself an experiment file that reads back
//! to the same experiment). `summary.json` records it, and its SHA-256 is the run's
//! identity: it names the folder of a run with overrides and tells whether a folder
//! holds this run's results or another's (`experiments/README.md`, "Run folders").
//!
//! The output folder and the file the experiment was read from are not part of it:
//! they say where a run is, not what it is.
//!
//! A learning spec is written with the fields its law uses (`tau` only for a model-based
//! law, `proportional` only for `pd`, ...); at the top level an absent `q_filter` and a
//! zero `lead` are left out, so that an experiment written before those fields keeps its
//! identity. A case whose learning differs from the experiment's records its whole spec
//! (`q_filter: off` where it has none), so that it reads back the same whatever the
//! experiment's block holds.

use super::{Experiment, GainSchedule};
use crate::certification::{
    CertificateMode, MassScaleRanges, ScaleRange, SetSampling, UncertaintySet,
};
use crate::control::LearningLaw;
use crate::integrator::IntegrationMethod;
use crate::law::{Law, LearningSpec};
use crate::pso::Topology;
use serde_json::{json, Map, Value};
use sha2::{Digest, Sha256};
use std::path::PathBuf;

/// Hex digits of the resolved experiment's SHA-256 in the name of a run folder.
pub const FOLDER_HASH_DIGITS: usize = 8;

impl Experiment {
    /// The experiment with every field resolved, in the experiment file's form.
    pub fn resolved(&self) -> Value {
        let mut top = Map::new();
        top.insert("name".into(), json!(self.name));
        top.insert("robot".into(), json!(self.robot));
        top.insert("seed".into(), json!(self.seed));
        top.insert("trials".into(), json!(self.trials));
        top.insert("duration".into(), json!(self.duration));
        top.insert("dt".into(), json!(self.dt));
        top.insert("integrator".into(), integrator(&self.integrator));
        let mut uncertainty = Map::new();
        uncertainty.insert("mass_scale".into(), json!(self.uncertainty.mass_scale));
        if let Some(p) = &self.uncertainty.payload {
            uncertainty.insert(
                "payload".into(),
                json!({ "mass": p.mass, "position": p.position }),
            );
        }
        if let Some(set) = &self.uncertainty_set {
            uncertainty.insert("set".into(), uncertainty_set(set));
        }
        top.insert("uncertainty".into(), Value::Object(uncertainty));
        let t = &self.trajectory;
        top.insert(
            "trajectory".into(),
            json!({
                "start": t.start,
                "goal": t.goal,
                "start_velocity": t.start_velocity,
                "goal_velocity": t.goal_velocity,
                "start_acceleration": t.start_acceleration,
                "goal_acceleration": t.goal_acceleration,
            }),
        );
        top.insert("feedback".into(), json!({ "kp": self.kp, "kv": self.kv }));
        top.insert(
            "control".into(),
            json!({ "inner": self.control.inner.name() }),
        );
        let mut top_learning = learning(&self.learning, false);
        top_learning["injection"] = json!(self.control.injection.name());
        top.insert("learning".into(), top_learning);
        top.insert("error_bound".into(), json!(self.error_bound));
        top.insert(
            "divergence".into(),
            json!({
                "max_position": self.divergence.max_position,
                "max_velocity": self.divergence.max_velocity,
            }),
        );
        let p = &self.pso;
        top.insert(
            "pso".into(),
            json!({
                "particles": p.swarm.particles,
                "iterations": p.swarm.iterations,
                "inertia": p.swarm.inertia,
                "c1": p.swarm.cognitive,
                "c2": p.swarm.social,
                "topology": match p.swarm.topology {
                    Topology::Global => "gbest",
                    Topology::Ring => "lbest",
                },
                "lower": p.lower,
                "upper": p.upper,
                "w_u": p.weights.input_change,
                "w_e": p.weights.error,
                "w_max": p.weights.max_error,
            }),
        );
        let cases: Vec<Value> = self
            .cases
            .iter()
            .map(|c| {
                let mut case = match &c.schedule {
                    GainSchedule::Pso => json!({ "name": c.name, "schedule": "pso" }),
                    GainSchedule::Constant { gains } => {
                        json!({ "name": c.name, "schedule": "constant", "gains": gains })
                    }
                };
                if c.learning != self.learning {
                    case["learning"] = learning(&c.learning, true);
                }
                case
            })
            .collect();
        top.insert("cases".into(), Value::Array(cases));
        // written when not the default, so that the runs from before the field keep
        // their identity (and folders)
        if self.certificates != CertificateMode::Auto {
            top.insert("certificates".into(), json!(self.certificates.name()));
        }
        Value::Object(top)
    }

    /// SHA-256 (hex) of the resolved experiment's canonical JSON (compact, keys
    /// sorted at every level): the run's identity.
    pub fn resolved_sha256(&self) -> String {
        let mut text = String::new();
        canonical_json(&self.resolved(), &mut text);
        Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// The folder of this experiment run with `--set` overrides: the file's output
    /// folder with `+` and the first [`FOLDER_HASH_DIGITS`] hex digits of the
    /// resolved experiment's SHA-256 (`results/paper+3f2a9c1e`), beside the folder
    /// of the file as written.
    pub fn overridden_output(&self) -> PathBuf {
        let hash = &self.resolved_sha256()[..FOLDER_HASH_DIGITS];
        let name = self
            .output
            .file_name()
            .map_or_else(|| self.name.clone(), |n| n.to_string_lossy().into_owned());
        self.output.with_file_name(format!("{name}+{hash}"))
    }
}

fn integrator(method: &IntegrationMethod) -> Value {
    match method {
        IntegrationMethod::Rk4 { substeps } => json!({ "method": "rk4", "substeps": substeps }),
        IntegrationMethod::DormandPrince(d) => json!({
            "method": "dopri5",
            "relative_tolerance": d.relative_tolerance,
            "absolute_tolerance": d.absolute_tolerance,
            "max_steps_per_interval": d.max_steps_per_interval,
        }),
    }
}

fn uncertainty_set(set: &UncertaintySet) -> Value {
    let range = |r: &ScaleRange| json!([r.low, r.high]);
    let mass_scale = match &set.mass_scale {
        MassScaleRanges::Shared(r) => range(r),
        MassScaleRanges::PerLink(ranges) => Value::Array(ranges.iter().map(range).collect()),
    };
    match set.sampling {
        SetSampling::Random { samples } => json!({ "mass_scale": mass_scale, "samples": samples }),
        SetSampling::Grid { points } => json!({ "mass_scale": mass_scale, "grid": points }),
    }
}

/// A learning spec in the file's form; `whole` also writes an absent q-filter (`off`) and
/// a zero lead (a case's spec, which must not inherit them).
fn learning(spec: &LearningSpec, whole: bool) -> Value {
    let mut out = match &spec.law {
        Law::Heuristic(LearningLaw::PdType { proportional }) => {
            json!({ "law": "pd", "proportional": proportional })
        }
        Law::NormOptimal {
            output,
            input,
            solver,
        } => json!({
            "law": spec.law.name(),
            "weights": { "output": output, "input": input },
            "solver": solver.name(),
        }),
        Law::Gradient { output } => json!({
            "law": spec.law.name(),
            "weights": { "output": output },
        }),
        law => json!({ "law": law.name() }),
    };
    if spec.law.is_model_based() {
        out["tau"] = json!(spec.tau);
        out["linearise_about"] = json!(spec.linearise_about.name());
    }
    match &spec.q_filter {
        Some(q) => out["q_filter"] = json!({ "cutoff_hz": q.cutoff_hz, "order": q.order }),
        None if whole => out["q_filter"] = json!("off"),
        None => {}
    }
    if whole || spec.lead > 0 {
        out["lead"] = json!(spec.lead);
    }
    out
}

/// `value` as compact JSON with the keys of every object sorted, whatever order
/// `serde_json`'s maps keep (its `preserve_order` feature may be on in a build).
fn canonical_json(value: &Value, out: &mut String) {
    match value {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, key) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(key.clone()).to_string());
                out.push(':');
                canonical_json(&map[key], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(item, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}
