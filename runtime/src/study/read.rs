//! Reading a study file with the YAML reader of [`robot::yaml`] and its field tables:
//! every problem is a [`Diagnostic`] at `file:line:col` with the field named and, for
//! a misspelt field, a "did you mean".

use super::{DEFAULT_MAX_POINTS, SEED_FIELD};
use robot::diagnostic::{Diagnostic, Diagnostics, Mark, SourcePos};
use robot::yaml::{
    field, fmt_number, parse_core_number, parse_yaml, FieldSpec, Fields, Node, NodeKind, Scalar,
    ScalarValue,
};
use std::path::{Path, PathBuf};

const STUDY_FIELDS: &[FieldSpec] = &[
    field(
        "experiment",
        "the base experiment file, relative to the study file",
    ),
    field(
        "axes",
        "a mapping of override paths (as `--set` takes) to value lists or `{ from, to, step }`",
    ),
    field(
        "points",
        "a list of mappings of override paths to values, e.g. `- { trials: 20 }`",
    ),
    field("seeds", "a list of seeds or `{ from, to, step }`"),
    field(
        "max_points",
        "the most points the study may have, a whole number (default 100000)",
    ),
];
const RANGE_FIELDS: &[FieldSpec] = &[
    field("from", "the first value"),
    field("to", "the last value (included when a step lands on it)"),
    field("step", "the step between values (default 1), not 0"),
];

/// One value of a study (an axis value, a point's override, a seed) as the YAML
/// text a `--set` override takes, and where the study file gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyValue {
    /// The value as YAML text.
    pub text: String,
    /// Where the study file gives it.
    pub pos: SourcePos,
}

/// An axis: an override path and the values it takes.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The override path, e.g. `pso.w_u`.
    pub key: String,
    /// Where the study file gives it.
    pub pos: SourcePos,
    /// The values, in the order written.
    pub values: Vec<StudyValue>,
}

/// One explicit point: its overrides in the order written.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitPoint {
    /// Where the point is written.
    pub pos: SourcePos,
    /// Its `[path, value]` overrides.
    pub overrides: Vec<(String, StudyValue)>,
}

/// A study file, read and checked on its own (its overrides are checked against the
/// experiment when it is planned, [`super::plan`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The study file, as given.
    pub file: PathBuf,
    /// Its text (part of the study's hash).
    pub text: String,
    /// The base experiment file: `experiment` resolved against the study's folder.
    pub experiment: PathBuf,
    /// Where `experiment:` is written.
    pub experiment_pos: SourcePos,
    /// The axes, whose values are combined in full (a product).
    pub axes: Vec<Axis>,
    /// The explicit points.
    pub points: Vec<ExplicitPoint>,
    /// The seeds (whole numbers), or none to keep the experiment's seed.
    pub seeds: Option<(SourcePos, Vec<StudyValue>)>,
    /// The most points the study may have (`max_points:`).
    pub max_points: usize,
}

/// Reads the study file `path`.
pub fn read_study(path: &Path) -> Result<Study, Vec<Diagnostic>> {
    let text = robot::input::read_text(path).map_err(|e| {
        vec![
            Diagnostic::file_level(path, format!("cannot read the study file: {e}"))
                .with_help("check the path; shipped studies are in experiments/studies/"),
        ]
    })?;
    parse_study(&text, path)
}

/// Reads study `text`; `path` names it in messages and anchors `experiment`.
pub fn parse_study(text: &str, path: &Path) -> Result<Study, Vec<Diagnostic>> {
    let mut diags = Diagnostics::new(path);
    let root = match parse_yaml(text) {
        Ok(mut documents) if documents.len() == 1 => documents.pop().unwrap_or_else(|| {
            Node::null(SourcePos::new(1, 1), robot::diagnostic::Source::Document)
        }),
        Ok(documents) if documents.is_empty() => {
            Node::null(SourcePos::new(1, 1), robot::diagnostic::Source::Document)
        }
        Ok(documents) => {
            let message = format!(
                "file holds {} yaml documents, a study file holds one",
                documents.len()
            );
            diags.error(documents[1].mark(), "", message);
            return Err(diags.into_vec());
        }
        Err(problem) => {
            let d = diags.diagnostic(problem.pos, "", problem.message);
            diags.push(match problem.help {
                Some(help) => d.with_help(help),
                None => d,
            });
            return Err(diags.into_vec());
        }
    };
    let study = study_fields(&root, text, path, &mut diags);
    match study {
        Some(study) if diags.is_empty() => Ok(study),
        _ => Err(diags.into_vec()),
    }
}

fn study_fields(root: &Node, text: &str, path: &Path, diags: &mut Diagnostics) -> Option<Study> {
    let mut fields = Fields::open(root, "", "a study", STUDY_FIELDS, diags)?;
    let experiment = fields
        .required_given("experiment", diags)
        .and_then(|node| match &node.kind {
            NodeKind::Scalar(Scalar {
                text,
                value: ScalarValue::String,
            }) if !text.is_empty() => Some((text.clone(), node.pos)),
            _ => {
                diags.error_help(
                    node.mark(),
                    "experiment",
                    format!(
                        "expected a file path, found {}",
                        robot::yaml::describe(node)
                    ),
                    "give the base experiment file, e.g. `experiment: ../paper.yaml`",
                );
                None
            }
        });
    let axes = match fields.given("axes") {
        Some(node) => read_axes(node, diags),
        None => Vec::new(),
    };
    let points = match fields.given("points") {
        Some(node) => read_points(node, diags),
        None => Vec::new(),
    };
    let seeds = fields
        .given("seeds")
        .map(|node| (node.pos, read_values(node, "seeds", true, diags)));
    let max_points = match fields.given("max_points") {
        Some(node) => match robot::yaml::whole_number(node) {
            Some(n) if n >= 1 => n as usize,
            _ => {
                diags.error_help(
                    node.mark(),
                    "max_points",
                    format!(
                        "expected a whole number >= 1, found {}",
                        robot::yaml::describe(node)
                    ),
                    "give the most points the study may have, e.g. `max_points: 1000`",
                );
                DEFAULT_MAX_POINTS
            }
        },
        None => DEFAULT_MAX_POINTS,
    };
    fields.finish(diags);
    let (experiment, experiment_pos) = experiment?;
    let base = path.parent().unwrap_or(Path::new(""));
    Some(Study {
        file: path.to_path_buf(),
        text: text.to_string(),
        experiment: base.join(experiment),
        experiment_pos,
        axes,
        points,
        seeds,
        max_points,
    })
}

/// Where a key's override path is wrong, the problem (the path is otherwise checked
/// against the experiment when the study is planned).
fn key_problem(key: &str) -> Option<String> {
    if key.split('.').any(str::is_empty) {
        return Some(format!("`{key}` is not a dotted field path like `pso.w_u`"));
    }
    (key == SEED_FIELD)
        .then(|| "`seed` is set by the study's `seeds`, not by an override".to_string())
}

fn read_axes(node: &Node, diags: &mut Diagnostics) -> Vec<Axis> {
    let NodeKind::Map(entries) = &node.kind else {
        diags.error_help(
            node.mark(),
            "axes",
            format!("expected a mapping, found {}", robot::yaml::describe(node)),
            "give `override.path: [values]` per axis, e.g. `uncertainty.mass_scale: [1.0, 1.15]`",
        );
        return Vec::new();
    };
    let mut axes: Vec<Axis> = Vec::new();
    for entry in entries {
        let path = format!("axes.{}", entry.key);
        if let Some(first) = axes.iter().find(|a| a.key == entry.key) {
            let message = format!(
                "duplicate axis `{}` (first given at line {})",
                entry.key, first.pos.line
            );
            diags.error_help(entry.key_mark(), &path, message, "give each axis once");
            continue;
        }
        if let Some(problem) = key_problem(&entry.key) {
            diags.error(entry.key_mark(), &path, problem);
            continue;
        }
        let values = read_values(&entry.value, &path, false, diags);
        axes.push(Axis {
            key: entry.key.clone(),
            pos: entry.key_pos,
            values,
        });
    }
    axes
}

fn read_points(node: &Node, diags: &mut Diagnostics) -> Vec<ExplicitPoint> {
    let NodeKind::Seq(items) = &node.kind else {
        diags.error_help(
            node.mark(),
            "points",
            format!("expected a list, found {}", robot::yaml::describe(node)),
            "give a list of override mappings, e.g. `points: [{ trials: 20 }]`",
        );
        return Vec::new();
    };
    let mut points = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("points.{i}");
        let NodeKind::Map(entries) = &item.kind else {
            diags.error_help(
                item.mark(),
                &path,
                format!(
                    "expected a mapping of overrides, found {}",
                    robot::yaml::describe(item)
                ),
                "give `{ override.path: value, ... }`, e.g. `{ trials: 20 }`",
            );
            continue;
        };
        let mut overrides: Vec<(String, StudyValue)> = Vec::new();
        for entry in entries {
            let path = format!("{path}.{}", entry.key);
            if overrides.iter().any(|(k, _)| *k == entry.key) {
                diags.error_help(
                    entry.key_mark(),
                    &path,
                    format!("duplicate field `{}`", entry.key),
                    "give each field once",
                );
            } else if let Some(problem) = key_problem(&entry.key) {
                diags.error(entry.key_mark(), &path, problem);
            } else if entry.value.is_null() {
                diags.error_help(
                    entry.value.mark(),
                    &path,
                    format!("`{}` has no value", entry.key),
                    "give a value, or leave the override out for the experiment's",
                );
            } else {
                let value = StudyValue {
                    text: yaml_text(&entry.value),
                    pos: entry.value.pos,
                };
                overrides.push((entry.key.clone(), value));
            }
        }
        points.push(ExplicitPoint {
            pos: item.pos,
            overrides,
        });
    }
    points
}

/// The values of an axis or of `seeds`: a non-empty list, or a `{ from, to, step }`
/// range (whole numbers only for seeds).
fn read_values(node: &Node, path: &str, seeds: bool, diags: &mut Diagnostics) -> Vec<StudyValue> {
    let values = match &node.kind {
        NodeKind::Seq(items) => items
            .iter()
            .map(|item| StudyValue {
                text: yaml_text(item),
                pos: item.pos,
            })
            .collect(),
        NodeKind::Map(_) => read_range(node, path, diags),
        NodeKind::Scalar(_) => {
            diags.error_help(
                node.mark(),
                path,
                format!(
                    "expected a list or a range, found {}",
                    robot::yaml::describe(node)
                ),
                "give the values as a list, `[1.0, 1.15]`, or a range, `{ from: 1, to: 10 }`",
            );
            return Vec::new();
        }
    };
    if values.is_empty() && !matches!(node.kind, NodeKind::Map(_)) {
        diags.error_help(
            node.mark(),
            path,
            "the list of values is empty",
            "give at least one value, or leave the axis out",
        );
    }
    if seeds {
        for item in seed_nodes(node) {
            if robot::yaml::whole_number(item).is_none() {
                diags.error_help(
                    item.mark(),
                    path,
                    format!(
                        "a seed is a whole number >= 0, found {}",
                        robot::yaml::describe(item)
                    ),
                    "give seeds such as `[1, 2, 3]` or `{ from: 1, to: 10 }`",
                );
            }
        }
        if matches!(node.kind, NodeKind::Map(_))
            && values.iter().any(|v| v.text.parse::<u64>().is_err())
        {
            diags.error_help(
                node.mark(),
                path,
                "a range of seeds needs whole numbers >= 0",
                "give whole numbers, e.g. `{ from: 1, to: 10 }`",
            );
        }
    }
    values
}

/// The list items of `seeds` (a range's values are whole numbers by construction
/// when its ends and step are).
fn seed_nodes(node: &Node) -> &[Node] {
    match &node.kind {
        NodeKind::Seq(items) => items,
        _ => &[],
    }
}

fn read_range(node: &Node, path: &str, diags: &mut Diagnostics) -> Vec<StudyValue> {
    let Some(mut fields) = Fields::open(node, path, "a range", RANGE_FIELDS, diags) else {
        return Vec::new();
    };
    let number = |fields: &mut Fields<'_>,
                  name: &str,
                  diags: &mut Diagnostics|
     -> Option<(f64, bool, Mark)> {
        let node = fields.required_given(name, diags)?;
        match &node.kind {
            NodeKind::Scalar(Scalar {
                value: ScalarValue::Number(x),
                ..
            }) if x.is_finite() => Some((*x, is_integer(node), node.mark())),
            _ => {
                diags.error_help(
                    node.mark(),
                    &robot::yaml::child_path(path, name),
                    format!(
                        "expected a finite number, found {}",
                        robot::yaml::describe(node)
                    ),
                    "a range is `{ from: 0.0, to: 0.01, step: 0.005 }`",
                );
                None
            }
        }
    };
    let from = number(&mut fields, "from", diags);
    let to = number(&mut fields, "to", diags);
    let step = if fields.optional("step").is_some_and(|n| !n.is_null()) {
        number(&mut fields, "step", diags)
    } else {
        Some((1.0, true, node.mark()))
    };
    fields.finish(diags);
    let (Some((from, from_int, _)), Some((to, to_int, _)), Some((step, step_int, step_mark))) =
        (from, to, step)
    else {
        return Vec::new();
    };
    let step_path = robot::yaml::child_path(path, "step");
    if step == 0.0 {
        diags.error_help(
            step_mark,
            &step_path,
            "the step is 0",
            "give a step that leads from `from` to `to`, e.g. `step: 0.1`",
        );
        return Vec::new();
    }
    let steps = (to - from) / step;
    if steps < -1e-9 {
        diags.error_help(
            step_mark,
            &step_path,
            format!(
                "a step of {} never leads from {} to {}",
                fmt_number(step),
                fmt_number(from),
                fmt_number(to)
            ),
            "give a step with the sign of `to - from`",
        );
        return Vec::new();
    }
    // more values than any study may hold: refused here, before they are listed
    let count = (steps + 1e-9).floor() + 1.0;
    if count > super::DEFAULT_MAX_POINTS as f64 * 10.0 {
        diags.error_help(
            node.mark(),
            path,
            format!("the range has {count:.0} values"),
            "give a larger step or a shorter range",
        );
        return Vec::new();
    }
    let integers = from_int && to_int && step_int;
    (0..count as usize)
        .map(|i| StudyValue {
            text: range_value(from, step, i, integers),
            pos: node.pos,
        })
        .collect()
}

/// The `i`-th value of a range as YAML text: exact for whole numbers, and for
/// decimals rounded to 12 significant digits (`0.1 + 2 × 0.1` is `0.3`).
fn range_value(from: f64, step: f64, i: usize, integers: bool) -> String {
    let x = from + i as f64 * step;
    if integers {
        return format!("{}", x as i64);
    }
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    fmt_number(rounded)
}

/// Whether `node` is a number written as a core-schema integer (`3`, `-2`, `0x1F`).
fn is_integer(node: &Node) -> bool {
    matches!(&node.kind, NodeKind::Scalar(Scalar { text, value: ScalarValue::Number(_) }) if robot::yaml::is_core_integer(text))
}

/// `node` as YAML text that reads back as the same value (what a `--set` override
/// takes): numbers and booleans as written, strings plain when that reads back as
/// the same string and double-quoted otherwise, lists and mappings in flow style.
pub fn yaml_text(node: &Node) -> String {
    match &node.kind {
        NodeKind::Scalar(Scalar { text, value }) => match value {
            ScalarValue::Null => "null".into(),
            ScalarValue::Bool(_) | ScalarValue::Number(_) => text.clone(),
            ScalarValue::String => string_text(text),
        },
        NodeKind::Seq(items) => {
            let items: Vec<String> = items.iter().map(yaml_text).collect();
            format!("[{}]", items.join(", "))
        }
        NodeKind::Map(entries) => {
            let entries: Vec<String> = entries
                .iter()
                .map(|e| format!("{}: {}", string_text(&e.key), yaml_text(&e.value)))
                .collect();
            format!("{{{}}}", entries.join(", "))
        }
    }
}

fn string_text(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '/' | '.'))
        && !text.starts_with('-')
        && parse_core_number(text).is_none()
        && !matches!(
            text.to_ascii_lowercase().as_str(),
            "true" | "false" | "null" | "~" | ".inf" | ".nan"
        );
    if plain {
        return text.to_string();
    }
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(text: &str) -> Vec<String> {
        let study = parse_study(
            &format!("experiment: x.yaml\naxes:\n  a.b: {text}\n"),
            Path::new("s.yaml"),
        )
        .unwrap();
        study.axes[0]
            .values
            .iter()
            .map(|v| v.text.clone())
            .collect()
    }

    #[test]
    fn ranges_list_their_values_rounded_and_integers_exactly() {
        assert_eq!(
            values("{ from: 0.0, to: 0.01, step: 0.005 }"),
            ["0.0", "0.005", "0.01"]
        );
        assert_eq!(
            values("{ from: 0.1, to: 0.3, step: 0.1 }"),
            ["0.1", "0.2", "0.3"]
        );
        assert_eq!(values("{ from: 1, to: 10, step: 4 }"), ["1", "5", "9"]);
        assert_eq!(values("{ from: 3, to: 1, step: -1 }"), ["3", "2", "1"]);
        assert_eq!(values("{ from: 2, to: 2 }"), ["2"]);
    }

    #[test]
    fn values_are_written_back_as_yaml_that_reads_the_same() {
        assert_eq!(
            values(
                r#"[1.0, "1.0", sign_d, [0.1, 2], {method: rk4, substeps: 2}, "a b", true, "true"]"#
            ),
            [
                "1.0",
                "\"1.0\"",
                "sign_d",
                "[0.1, 2]",
                "{method: rk4, substeps: 2}",
                "\"a b\"",
                "true",
                "\"true\""
            ]
        );
    }

    #[test]
    fn a_step_leading_away_is_refused() {
        let errors = parse_study(
            "experiment: x.yaml\naxes:\n  a: { from: 0, to: 1, step: -1 }\n",
            Path::new("s.yaml"),
        )
        .unwrap_err();
        assert_eq!(errors.len(), 1);
        assert!(
            errors[0].message.contains("never leads from 0.0 to 1.0"),
            "{}",
            errors[0]
        );
    }
}
