//! The resolved point list of a study: the product of its axes, then its explicit
//! points, each run for every seed (seeds vary fastest); every point checked by the
//! experiment reader with its overrides before anything runs; stable hashes; the
//! `points.jsonl` form (one self-describing JSON object per line) and shards.

use super::read::{Study, StudyValue};
use super::{PLAN_VERSION, SEED_FIELD};
use crate::experiment::{AvailableRobot, Experiment};
use robot::diagnostic::{Diagnostic, Origin, SourcePos};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// One point of a plan, as one line of `points.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannedPoint {
    /// The study's hash: its file and its base experiment's text.
    pub study: String,
    /// The plan format, [`PLAN_VERSION`].
    pub version: u32,
    /// Position in the plan, from 0.
    pub index: usize,
    /// Number of points in the plan.
    pub count: usize,
    /// Hash of the resolved experiment (base text and overrides): the point's folder.
    pub hash: String,
    /// The base experiment file (as the study resolved it).
    pub experiment: String,
    /// SHA-256 of the base experiment's text.
    pub experiment_sha256: String,
    /// The study's default output folder.
    pub output: String,
    /// The `--set` overrides of the point, the seed last.
    pub overrides: Vec<String>,
    /// The overrides the study varies (axes and explicit points) as `[path, value]`,
    /// the seed apart.
    pub labels: Vec<(String, String)>,
    /// The point's seed, if the study varies seeds.
    pub seed: Option<u64>,
}

/// A study resolved into points, with the base experiment's text.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Every point, in plan order.
    pub points: Vec<PlannedPoint>,
    /// The base experiment file's text.
    pub experiment_text: String,
    /// Every point's experiment as the reader resolved it while checking the plan,
    /// in the order of `points`: what the point runs, so that it is read once.
    pub experiments: Vec<Experiment>,
}

/// A problem with a points file or a shard (the study file's problems are
/// [`Diagnostic`]s).
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{file}: {message}")]
    /// A points file could not be read or written.
    Points {
        /// The points file.
        file: String,
        /// What is wrong.
        message: String,
    },
    #[error("--shard {given}: {message}")]
    /// A `--shard` argument could not be read.
    Shard {
        /// The argument as given.
        given: String,
        /// What is wrong.
        message: String,
    },
}

/// `sha256` of `parts`, each followed by a zero byte, as 64 hex digits.
fn sha256_hex(parts: &[&[u8]]) -> String {
    let mut hasher = Sha256::new();
    for part in parts {
        hasher.update(part);
        hasher.update([0u8]);
    }
    hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The short hash (16 hex digits) of a resolved experiment: its base text and its
/// overrides in the order they are applied.
pub fn point_hash(experiment_text: &str, overrides: &[String]) -> String {
    let mut parts: Vec<&[u8]> = vec![b"rodilc point", experiment_text.as_bytes()];
    parts.extend(overrides.iter().map(|o| o.as_bytes()));
    sha256_hex(&parts)[..16].to_string()
}

/// The short hash of a study: its file's text and its base experiment's text.
pub fn study_hash(study_text: &str, experiment_text: &str) -> String {
    let version = PLAN_VERSION.to_string();
    sha256_hex(&[
        b"rodilc study",
        version.as_bytes(),
        study_text.as_bytes(),
        experiment_text.as_bytes(),
    ])[..16]
        .to_string()
}

/// SHA-256 of an experiment text, in full.
pub fn text_sha256(text: &str) -> String {
    sha256_hex(&[text.as_bytes()])
}

/// One point before it is checked: its overrides with where the study gives each.
struct Draft {
    overrides: Vec<(String, StudyValue, String)>,
    seed: Option<(u64, StudyValue)>,
}

/// Resolves `study` into its points, checking each against the experiment reader;
/// `output` is the study's output folder (recorded in every point).
pub fn plan_study(
    study: &Study,
    output: &Path,
    robots: &[AvailableRobot<'_>],
) -> Result<Plan, Vec<Diagnostic>> {
    let at = |pos: SourcePos, path: &str, message: String| {
        Diagnostic::at(&study.file, pos, path, message)
    };
    let text = robot::input::read_text(&study.experiment).map_err(|e| {
        vec![at(
            study.experiment_pos,
            "experiment",
            format!("cannot read {}: {e}", study.experiment.display()),
        )
        .with_help("the path is relative to the study file's folder")]
    })?;
    let count = point_count(study)?;
    let drafts = drafts(study, count);
    let study_id = study_hash(&study.text, &text);
    let experiment_sha = text_sha256(&text);
    let source = study.experiment.display().to_string();
    let stem = experiment_stem(&study.experiment);
    let mut problems: Vec<Diagnostic> = Vec::new();
    let mut points: Vec<PlannedPoint> = Vec::with_capacity(drafts.len());
    let mut experiments: Vec<Experiment> = Vec::with_capacity(drafts.len());
    for (index, draft) in drafts.iter().enumerate() {
        let mut overrides: Vec<String> = draft
            .overrides
            .iter()
            .map(|(k, v, _)| format!("{k}={}", v.text))
            .collect();
        if let Some((seed, _)) = &draft.seed {
            overrides.push(format!("{SEED_FIELD}={seed}"));
        }
        if problems.len() < 20 {
            match Experiment::parse(&text, &study.experiment, &stem, &overrides, robots) {
                Ok(experiment) if problems.is_empty() => experiments.push(experiment),
                Ok(_) => {}
                Err(errors) => {
                    for d in errors.0 {
                        let d = in_study(study, draft, &overrides, d);
                        if !problems.contains(&d) {
                            problems.push(d);
                        }
                    }
                }
            }
        }
        let hash = point_hash(&text, &overrides);
        if let Some(same) = points.iter().find(|p| p.hash == hash) {
            problems.push(
                at(
                    draft
                        .overrides
                        .first()
                        .map_or(SourcePos::new(1, 1), |o| o.1.pos),
                    "points",
                    format!(
                        "point {index} is the same experiment as point {}",
                        same.index
                    ),
                )
                .with_help("give every point once"),
            );
            continue;
        }
        points.push(PlannedPoint {
            study: study_id.clone(),
            version: PLAN_VERSION,
            index,
            count: drafts.len(),
            hash,
            experiment: source.clone(),
            experiment_sha256: experiment_sha.clone(),
            output: output.display().to_string(),
            overrides,
            labels: draft
                .overrides
                .iter()
                .map(|(k, v, _)| (k.clone(), v.text.clone()))
                .collect(),
            seed: draft.seed.as_ref().map(|s| s.0),
        });
    }
    if problems.is_empty() {
        Ok(Plan {
            points,
            experiment_text: text,
            experiments,
        })
    } else {
        Err(problems)
    }
}

/// The default name of the base experiment (its file name), as `rodilc run` has it.
pub fn experiment_stem(path: &Path) -> String {
    path.file_stem()
        .map_or("experiment".into(), |s| s.to_string_lossy().into_owned())
}

/// The number of points, refused beyond `max_points` before any is listed.
fn point_count(study: &Study) -> Result<usize, Vec<Diagnostic>> {
    let product = if study.axes.is_empty() {
        usize::from(study.points.is_empty())
    } else {
        study
            .axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX)
    };
    let seeds = study.seeds.as_ref().map_or(1, |s| s.1.len());
    let total = product
        .checked_add(study.points.len())
        .and_then(|n| n.checked_mul(seeds))
        .unwrap_or(usize::MAX);
    if total <= study.max_points {
        return Ok(total);
    }
    let mut terms: Vec<String> = study
        .axes
        .iter()
        .map(|a| format!("{} values of `{}`", a.values.len(), a.key))
        .collect();
    if !study.points.is_empty() {
        terms.push(format!("{} explicit points", study.points.len()));
    }
    if let Some((_, s)) = &study.seeds {
        terms.push(format!("{} seeds", s.len()));
    }
    let shown = if total == usize::MAX {
        "more than can be counted".to_string()
    } else {
        total.to_string()
    };
    Err(vec![Diagnostic::at(
        &study.file,
        SourcePos::new(1, 1),
        "max_points",
        format!(
            "the study has {shown} points ({}), more than max_points {}",
            terms.join(", "),
            study.max_points
        ),
    )
    .with_help(
        "shorten an axis, or raise `max_points` if you mean it",
    )])
}

/// The points of `study` in plan order: the axes' product (the last axis fastest),
/// then the explicit points, each for every seed.
fn drafts(study: &Study, count: usize) -> Vec<Draft> {
    let mut combos: Vec<Vec<(String, StudyValue, String)>> = Vec::new();
    if !study.axes.is_empty() {
        let mut digits = vec![0usize; study.axes.len()];
        'product: loop {
            combos.push(
                study
                    .axes
                    .iter()
                    .zip(&digits)
                    .map(|(a, &i)| {
                        (
                            a.key.clone(),
                            a.values[i].clone(),
                            format!("axes.{}", a.key),
                        )
                    })
                    .collect(),
            );
            for d in (0..digits.len()).rev() {
                digits[d] += 1;
                if digits[d] < study.axes[d].values.len() {
                    continue 'product;
                }
                digits[d] = 0;
            }
            break;
        }
    } else if study.points.is_empty() {
        combos.push(Vec::new());
    }
    for (i, point) in study.points.iter().enumerate() {
        combos.push(
            point
                .overrides
                .iter()
                .map(|(k, v)| (k.clone(), v.clone(), format!("points.{i}.{k}")))
                .collect(),
        );
    }
    let seeds: Vec<Option<(u64, StudyValue)>> = match &study.seeds {
        Some((_, values)) => values
            .iter()
            .map(|v| Some((v.text.parse().unwrap_or(0), v.clone())))
            .collect(),
        None => vec![None],
    };
    let mut out = Vec::with_capacity(count);
    for combo in combos {
        for seed in &seeds {
            out.push(Draft {
                overrides: combo.clone(),
                seed: seed.clone(),
            });
        }
    }
    out
}

/// An experiment reader's diagnostic about a point, placed in the study file: a
/// problem of an override at the value that the study gives it.
fn in_study(study: &Study, draft: &Draft, overrides: &[String], d: Diagnostic) -> Diagnostic {
    let Origin::Override { argument } = &d.origin else {
        return d;
    };
    let index = overrides.iter().position(|o| o == argument).unwrap_or(0);
    let (pos, path) = match draft.overrides.get(index) {
        Some((_, value, path)) => (value.pos, path.clone()),
        None => (
            draft
                .seed
                .as_ref()
                .map_or(SourcePos::new(1, 1), |s| s.1.pos),
            "seeds".to_string(),
        ),
    };
    let inner = if d.field_path.is_empty() {
        d.message.clone()
    } else {
        format!("{}: {}", d.field_path, d.message)
    };
    let out = Diagnostic::at(
        &study.file,
        pos,
        path,
        format!("`--set {argument}` on {}: {inner}", d.file.display()),
    );
    match &d.help {
        Some(help) => out.with_help(help.clone()),
        None => out,
    }
}

/// A deterministic part of a plan: the points whose index is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard's index, `0 <= index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Reads `i/n` (`0 <= i < n`).
    pub fn parse(given: &str) -> Result<Shard, PlanError> {
        let error = |message: &str| PlanError::Shard {
            given: given.to_string(),
            message: message.to_string(),
        };
        let (i, n) = given
            .split_once('/')
            .ok_or_else(|| error("expected `i/n`, e.g. `0/4` for the first of 4 shards"))?;
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            return Err(error("expected whole numbers `i/n`, e.g. `0/4`"));
        };
        if count == 0 || index >= count {
            return Err(error("give `i/n` with 0 <= i < n, e.g. `0/4` to `3/4`"));
        }
        Ok(Shard { index, count })
    }

    /// Whether point `point` belongs to this shard.
    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index
    }
}

/// The points of a plan as `points.jsonl` text.
pub fn points_jsonl<'a>(points: impl IntoIterator<Item = &'a PlannedPoint>) -> String {
    let mut out = String::new();
    for p in points {
        out.push_str(&serde_json::to_string(p).expect("a point is plain data"));
        out.push('\n');
    }
    out
}

/// Reads `points.jsonl` text (all of a plan, or a shard of it): every line one point
/// of the same study and plan version.
pub fn read_points_jsonl(text: &str, file: &Path) -> Result<Vec<PlannedPoint>, PlanError> {
    let error = |line: usize, message: String| PlanError::Points {
        file: format!("{}:{line}", file.display()),
        message,
    };
    let mut points: Vec<PlannedPoint> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let version: Option<u32> = serde_json::from_str::<serde_json::Value>(line)
            .ok()
            .and_then(|v| v.get("version").and_then(|v| v.as_u64()))
            .and_then(|v| u32::try_from(v).ok());
        if let Some(v) = version.filter(|&v| v != PLAN_VERSION) {
            return Err(error(
                i + 1,
                format!("a points file of plan version {v}; this rodilc reads version {PLAN_VERSION}, plan the study again"),
            ));
        }
        let point: PlannedPoint = serde_json::from_str(line)
            .map_err(|e| error(i + 1, format!("not a point of `rodilc study plan`: {e}")))?;
        if let Some(first) = points.first() {
            if first.study != point.study {
                return Err(error(
                    i + 1,
                    format!(
                        "a point of study {}, the file began with study {}",
                        point.study, first.study
                    ),
                ));
            }
        }
        points.push(point);
    }
    if points.is_empty() {
        return Err(PlanError::Points {
            file: file.display().to_string(),
            message: "holds no points".into(),
        });
    }
    Ok(points)
}

/// The base experiment of a point, read and checked against the plan's hash.
pub fn experiment_text(point: &PlannedPoint) -> Result<String, String> {
    let path = PathBuf::from(&point.experiment);
    let text = robot::input::read_text(&path)
        .map_err(|e| format!("cannot read the base experiment {}: {e}", point.experiment))?;
    if text_sha256(&text) != point.experiment_sha256 {
        return Err(format!(
            "the base experiment {} changed since the study was planned; plan it again",
            point.experiment
        ));
    }
    Ok(text)
}
