//! Parse stage: robot YAML text → raw robot document with source positions
//! (issue 2, items 1 and 2; the format is documented in `robots/README.md`).
//!
//! Two steps:
//! 1. [`parse_yaml`] turns the text into a tree of [`Node`]s, each with the line and
//!    column where it starts. It drives yaml-rust2's event parser iteratively (its
//!    `Parser::load` recurses per nesting level), expands aliases with a size limit, and
//!    resolves plain scalars with the YAML 1.2 core schema (`1`, `-2.5e3`, `.inf`,
//!    `.nan` are numbers, `true`/`false` booleans, `null`/`~`/empty null, the rest
//!    strings; quoted scalars are always strings).
//! 2. [`parse_robot`] reads the tree into [`RawRobot`]: it checks every mapping for
//!    unknown, duplicate and missing fields, every value for its type, and records each
//!    problem in [`Diagnostics`] without stopping, so that all problems of a file are
//!    reported at once. Fields it could not read are `None` in the raw document.
//!
//! Semantic checks (positive masses, positive definite inertia, names, ...) belong to
//! [`crate::validate`].
//!
//! serde_yaml is not used here on purpose: a serde deserializer stops at the first
//! problem, and its positions do not survive into the deserialized values, while the
//! loader must report every problem with the position of the offending value.

use std::collections::HashMap;

use yaml_rust2::parser::{Event, Parser, Tag};
use yaml_rust2::scanner::{Marker, TScalarStyle};

use crate::error::{Diagnostics, SourcePos};
use crate::model::JointKind;

/// Deepest nesting of lists and mappings accepted (a robot file needs 5).
pub const MAX_DEPTH: usize = 64;
/// Largest number of nodes a document may expand to (after aliases).
pub const MAX_NODES: usize = 200_000;

// ---------------------------------------------------------------------------------
// YAML tree
// ---------------------------------------------------------------------------------

/// A YAML value with the position where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    pub pos: SourcePos,
}

#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    Scalar(Scalar),
    Seq(Vec<Node>),
    Map(Vec<MapEntry>),
}

/// A scalar with its source text and its resolved value.
#[derive(Clone, Debug, PartialEq)]
pub struct Scalar {
    pub text: String,
    pub value: ScalarValue,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScalarValue {
    Null,
    Bool(bool),
    Number(f64),
    /// The text itself is the value.
    String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MapEntry {
    /// The key's text; for a list or mapping used as a key, a short description of it.
    pub key: String,
    pub key_pos: SourcePos,
    pub value: Node,
}

/// A problem that stops the YAML reader (syntax error, limits).
#[derive(Clone, Debug, PartialEq)]
pub struct YamlProblem {
    pub pos: SourcePos,
    pub message: String,
    pub help: Option<String>,
}

fn marker_pos(m: &Marker) -> SourcePos {
    // yaml-rust2 markers: 1-based line, 0-based column.
    SourcePos::new(m.line().max(1), m.col() + 1)
}

/// Reads YAML text into its documents. Never panics; stops at the first syntax error.
pub fn parse_yaml(text: &str) -> Result<Vec<Node>, YamlProblem> {
    let mut parser = Parser::new_from_str(text);
    let mut builder = TreeBuilder::default();
    loop {
        match parser.next_token() {
            Ok((Event::StreamEnd, _)) => break,
            Ok((event, mark)) => {
                builder.on_event(event, marker_pos(&mark));
                if let Some(problem) = builder.problem.take() {
                    return Err(problem);
                }
            }
            Err(e) => {
                return Err(YamlProblem {
                    pos: marker_pos(e.marker()),
                    message: format!("yaml syntax error: {}", e.info()),
                    help: Some(
                        "check the indentation, the `key: value` pairs and the brackets near this position"
                            .into(),
                    ),
                })
            }
        }
    }
    Ok(builder.documents)
}

enum Frame {
    Seq {
        pos: SourcePos,
        anchor: usize,
        items: Vec<Node>,
    },
    Map {
        pos: SourcePos,
        anchor: usize,
        entries: Vec<MapEntry>,
        key: Option<Node>,
    },
}

#[derive(Default)]
struct TreeBuilder {
    stack: Vec<Frame>,
    /// Anchored nodes with their node counts.
    anchors: HashMap<usize, (Node, usize)>,
    documents: Vec<Node>,
    nodes: usize,
    problem: Option<YamlProblem>,
}

fn node_count(node: &Node) -> usize {
    // Iterative: node trees are bounded in depth, but keep this cheap and stack-safe.
    let mut count = 0;
    let mut todo = vec![node];
    while let Some(n) = todo.pop() {
        count += 1;
        match &n.kind {
            NodeKind::Scalar(_) => {}
            NodeKind::Seq(items) => todo.extend(items.iter()),
            NodeKind::Map(entries) => {
                count += entries.len(); // keys
                todo.extend(entries.iter().map(|e| &e.value));
            }
        }
    }
    count
}

impl TreeBuilder {
    fn fail(&mut self, pos: SourcePos, message: String, help: Option<&str>) {
        if self.problem.is_none() {
            self.problem = Some(YamlProblem {
                pos,
                message,
                help: help.map(str::to_owned),
            });
        }
    }

    fn count(&mut self, n: usize, pos: SourcePos) -> bool {
        self.nodes = self.nodes.saturating_add(n);
        if self.nodes > MAX_NODES {
            self.fail(
                pos,
                format!(
                    "document is too large (more than {MAX_NODES} values after expanding aliases)"
                ),
                Some("a robot file is small; remove the aliases that multiply its content"),
            );
            return false;
        }
        true
    }

    fn on_event(&mut self, event: Event, pos: SourcePos) {
        match event {
            Event::Nothing
            | Event::StreamStart
            | Event::StreamEnd
            | Event::DocumentStart
            | Event::DocumentEnd => {}
            Event::Scalar(text, style, anchor, tag) => {
                if !self.count(1, pos) {
                    return;
                }
                match resolve_scalar(text, style, tag.as_ref()) {
                    Ok(scalar) => self.finish_node(
                        Node {
                            kind: NodeKind::Scalar(scalar),
                            pos,
                        },
                        anchor,
                        1,
                    ),
                    Err(message) => self.fail(
                        pos,
                        message,
                        Some("remove the tag; robot files need no yaml tags"),
                    ),
                }
            }
            Event::Alias(id) => match self.anchors.get(&id).cloned() {
                Some((mut node, size)) => {
                    if !self.count(size, pos) {
                        return;
                    }
                    node.pos = pos;
                    self.finish_node(node, 0, size);
                }
                None => self.fail(
                    pos,
                    "alias refers to an anchor that is not defined before it".into(),
                    Some("define the anchor (`&name`) before using it (`*name`)"),
                ),
            },
            Event::SequenceStart(anchor, tag) => self.start_collection(true, anchor, tag, pos),
            Event::MappingStart(anchor, tag) => self.start_collection(false, anchor, tag, pos),
            Event::SequenceEnd | Event::MappingEnd => self.end_collection(),
        }
    }

    fn start_collection(&mut self, is_seq: bool, anchor: usize, tag: Option<Tag>, pos: SourcePos) {
        if let Some(tag) = &tag {
            if !is_core_tag(tag, &[if is_seq { "seq" } else { "map" }]) {
                self.fail(
                    pos,
                    format!("unsupported yaml tag `{}{}`", tag.handle, tag.suffix),
                    Some("remove the tag; robot files need no yaml tags"),
                );
                return;
            }
        }
        if self.stack.len() >= MAX_DEPTH {
            self.fail(
                pos,
                format!("lists and mappings are nested more than {MAX_DEPTH} levels deep"),
                Some("a robot file nests at most 5 levels; check the brackets"),
            );
            return;
        }
        if !self.count(1, pos) {
            return;
        }
        self.stack.push(if is_seq {
            Frame::Seq {
                pos,
                anchor,
                items: Vec::new(),
            }
        } else {
            Frame::Map {
                pos,
                anchor,
                entries: Vec::new(),
                key: None,
            }
        });
    }

    fn end_collection(&mut self) {
        let Some(frame) = self.stack.pop() else {
            return;
        };
        let (node, anchor) = match frame {
            Frame::Seq { pos, anchor, items } => (
                Node {
                    kind: NodeKind::Seq(items),
                    pos,
                },
                anchor,
            ),
            Frame::Map {
                pos,
                anchor,
                entries,
                ..
            } => {
                // A block mapping's start event sits at its first `:`; its first key is
                // where a reader sees the mapping begin.
                let pos = entries.first().map_or(pos, |e| e.key_pos.min(pos));
                (
                    Node {
                        kind: NodeKind::Map(entries),
                        pos,
                    },
                    anchor,
                )
            }
        };
        let size = node_count(&node);
        self.finish_node(node, anchor, size);
    }

    fn finish_node(&mut self, node: Node, anchor: usize, size: usize) {
        if anchor != 0 {
            self.anchors.insert(anchor, (node.clone(), size));
        }
        match self.stack.last_mut() {
            None => self.documents.push(node),
            Some(Frame::Seq { items, .. }) => items.push(node),
            Some(Frame::Map { entries, key, .. }) => match key.take() {
                None => *key = Some(node),
                Some(k) => {
                    let mut value = node;
                    let key_text = match &k.kind {
                        NodeKind::Scalar(s) => s.text.clone(),
                        NodeKind::Seq(_) => "<list>".to_owned(),
                        NodeKind::Map(_) => "<mapping>".to_owned(),
                    };
                    // An empty value (`mass:` and nothing) has no position of its own
                    // that helps the reader: point at its key.
                    if let NodeKind::Scalar(Scalar {
                        text,
                        value: ScalarValue::Null,
                    }) = &value.kind
                    {
                        if text.is_empty() {
                            value.pos = k.pos;
                        }
                    }
                    entries.push(MapEntry {
                        key: key_text,
                        key_pos: k.pos,
                        value,
                    });
                }
            },
        }
    }
}

const CORE_TAG_HANDLE: &str = "tag:yaml.org,2002:";

fn is_core_tag(tag: &Tag, allowed: &[&str]) -> bool {
    tag.handle == CORE_TAG_HANDLE && allowed.contains(&tag.suffix.as_str())
}

/// YAML 1.2 core schema resolution of one scalar.
fn resolve_scalar(text: String, style: TScalarStyle, tag: Option<&Tag>) -> Result<Scalar, String> {
    let value = match tag {
        Some(tag) if tag.handle == CORE_TAG_HANDLE => match tag.suffix.as_str() {
            "str" => ScalarValue::String,
            "float" | "int" => match parse_core_number(&text) {
                Some(x) => ScalarValue::Number(x),
                None => {
                    return Err(format!(
                        "`!!{}` value `{}` is not a number",
                        tag.suffix,
                        short(&text)
                    ))
                }
            },
            "bool" | "null" => match resolve_plain(&text) {
                v @ (ScalarValue::Bool(_) | ScalarValue::Null) => v,
                _ => {
                    return Err(format!(
                        "`!!{}` value `{}` is not a {}",
                        tag.suffix,
                        short(&text),
                        tag.suffix
                    ))
                }
            },
            other => return Err(format!("unsupported yaml tag `!!{other}` on a scalar")),
        },
        Some(tag) => {
            return Err(format!(
                "unsupported yaml tag `{}{}`",
                tag.handle, tag.suffix
            ))
        }
        None if style == TScalarStyle::Plain => resolve_plain(&text),
        None => ScalarValue::String,
    };
    Ok(Scalar { text, value })
}

fn resolve_plain(text: &str) -> ScalarValue {
    match text {
        "" | "~" | "null" | "Null" | "NULL" => ScalarValue::Null,
        "true" | "True" | "TRUE" => ScalarValue::Bool(true),
        "false" | "False" | "FALSE" => ScalarValue::Bool(false),
        _ => match parse_core_number(text) {
            Some(x) => ScalarValue::Number(x),
            None => ScalarValue::String,
        },
    }
}

/// Numbers of the YAML 1.2 core schema: decimal integers and floats (`1`, `-2.5`,
/// `.5`, `1e-7`, `+3.`), `0x`/`0o` integers, `.inf`/`-.inf`/`.nan` in their three
/// spellings. Anything else (`inf`, `1_000`, `1.2.3`) is not a number.
pub fn parse_core_number(text: &str) -> Option<f64> {
    let (sign, body) = match text.as_bytes().first() {
        Some(b'-') => (-1.0, &text[1..]),
        Some(b'+') => (1.0, &text[1..]),
        _ => (1.0, text),
    };
    match body {
        ".inf" | ".Inf" | ".INF" => return Some(sign * f64::INFINITY),
        ".nan" | ".NaN" | ".NAN" if body.len() == text.len() => return Some(f64::NAN),
        _ => {}
    }
    if body.len() == text.len() {
        if let Some(hex) = text.strip_prefix("0x") {
            return u64::from_str_radix(hex, 16).ok().map(|v| v as f64);
        }
        if let Some(oct) = text.strip_prefix("0o") {
            return u64::from_str_radix(oct, 8).ok().map(|v| v as f64);
        }
    }
    // [0-9]+ (. [0-9]*)? | . [0-9]+, then optional exponent [eE][-+]?[0-9]+
    let bytes = body.as_bytes();
    let mut i = 0;
    let int_digits = bytes.iter().take_while(|b| b.is_ascii_digit()).count();
    i += int_digits;
    let mut frac_digits = 0;
    if i < bytes.len() && bytes[i] == b'.' {
        i += 1;
        frac_digits = bytes[i..].iter().take_while(|b| b.is_ascii_digit()).count();
        i += frac_digits;
    }
    if int_digits == 0 && frac_digits == 0 {
        return None;
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        i += 1;
        if i < bytes.len() && (bytes[i] == b'-' || bytes[i] == b'+') {
            i += 1;
        }
        let exp_digits = bytes[i..].iter().take_while(|b| b.is_ascii_digit()).count();
        if exp_digits == 0 {
            return None;
        }
        i += exp_digits;
    }
    if i != bytes.len() {
        return None;
    }
    // The text is now known to be a plain decimal number, which Rust parses exactly
    // (correctly rounded), leading `+` included.
    text.parse::<f64>().ok()
}

fn short(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() <= MAX {
        text.to_owned()
    } else {
        let mut s: String = text.chars().take(MAX).collect();
        s.push('…');
        s
    }
}

/// Formats a number for messages: `.nan`, `.inf`, `-.inf` or Rust's shortest
/// round-trip form (`-2.0`, `1e-7`).
pub fn fmt_number(x: f64) -> String {
    if x.is_nan() {
        ".nan".into()
    } else if x == f64::INFINITY {
        ".inf".into()
    } else if x == f64::NEG_INFINITY {
        "-.inf".into()
    } else {
        format!("{x:?}")
    }
}

/// What a node is, for "expected X, found Y" messages.
pub fn describe(node: &Node) -> String {
    match &node.kind {
        NodeKind::Scalar(s) => match s.value {
            ScalarValue::Null => "nothing (null)".into(),
            ScalarValue::Bool(b) => format!("`{b}`"),
            ScalarValue::Number(_) => format!("the number {}", short(&s.text)),
            ScalarValue::String => format!("the string \"{}\"", short(&s.text)),
        },
        NodeKind::Seq(items) if items.len() == 1 => "a list of 1 item".into(),
        NodeKind::Seq(items) => format!("a list of {} items", items.len()),
        NodeKind::Map(_) => "a mapping".into(),
    }
}

// ---------------------------------------------------------------------------------
// Raw robot document
// ---------------------------------------------------------------------------------

/// A value read from the file with where it was and the field path that leads to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub pos: SourcePos,
    pub path: String,
}

/// Three numbers `[x, y, z]`, each with its own position.
pub type RawVec3 = Spanned<[Spanned<f64>; 3]>;

/// The robot document as written. `None` fields were absent or could not be read (in
/// the latter case a diagnostic has been recorded).
#[derive(Clone, Debug, PartialEq)]
pub struct RawRobot {
    pub pos: SourcePos,
    pub name: Option<Spanned<String>>,
    pub gravity: Option<RawVec3>,
    pub links: Option<Spanned<Vec<RawLink>>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawLink {
    pub pos: SourcePos,
    pub path: String,
    pub name: Option<Spanned<String>>,
    pub joint: Option<RawJoint>,
    pub armature: Option<Spanned<f64>>,
    pub body: Option<RawBody>,
    pub frustum: Option<RawFrustum>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawJoint {
    pub pos: SourcePos,
    pub path: String,
    pub kind: Option<Spanned<JointKind>>,
    pub axis: Option<RawVec3>,
    /// Absent means `[0, 0, 0]`.
    pub origin: Option<RawVec3>,
    pub limits: Option<RawLimits>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawLimits {
    pub pos: SourcePos,
    pub path: String,
    pub lower: Option<Spanned<f64>>,
    pub upper: Option<Spanned<f64>>,
    pub velocity: Option<Spanned<f64>>,
    pub effort: Option<Spanned<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawBody {
    pub pos: SourcePos,
    pub path: String,
    pub mass: Option<Spanned<f64>>,
    pub com: Option<RawVec3>,
    pub inertia: Option<RawInertia>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawInertia {
    pub pos: SourcePos,
    pub path: String,
    pub form: InertiaForm,
}

#[derive(Clone, Debug, PartialEq)]
pub enum InertiaForm {
    /// `{xx, yy, zz, xy, xz, yz}`; the products default to zero when absent.
    Components {
        xx: Option<Spanned<f64>>,
        yy: Option<Spanned<f64>>,
        zz: Option<Spanned<f64>>,
        xy: Option<Spanned<f64>>,
        xz: Option<Spanned<f64>>,
        yz: Option<Spanned<f64>>,
    },
    /// A full 3x3 matrix, row by row (must be symmetric).
    Matrix([[Spanned<f64>; 3]; 3]),
}

#[derive(Clone, Debug, PartialEq)]
pub struct RawFrustum {
    pub pos: SourcePos,
    pub path: String,
    pub direction: Option<RawVec3>,
    pub length: Option<Spanned<f64>>,
    pub base_radius: Option<Spanned<f64>>,
    pub tip_radius: Option<Spanned<f64>>,
    /// Exactly one of `mass` and `density` is given (checked here).
    pub mass: Option<Spanned<f64>>,
    pub density: Option<Spanned<f64>>,
}

// ---------------------------------------------------------------------------------
// Field specifications (also the text of "missing field" and "unknown field" help)
// ---------------------------------------------------------------------------------

/// A field a mapping may hold and what its value is.
pub struct FieldSpec {
    pub name: &'static str,
    pub expects: &'static str,
}

const fn field(name: &'static str, expects: &'static str) -> FieldSpec {
    FieldSpec { name, expects }
}

pub const ROBOT_FIELDS: &[FieldSpec] = &[
    field(
        "name",
        "the robot's snake_case name, e.g. `name: paper_arm`",
    ),
    field(
        "gravity",
        "the gravity vector in m/s^2, e.g. `gravity: [0.0, 0.0, -9.81]`",
    ),
    field("links", "the list of links, base first"),
];
pub const LINK_FIELDS: &[FieldSpec] = &[
    field("name", "the link's name, e.g. `name: link1`"),
    field("joint", "the joint that moves this link, e.g. `joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }`"),
    field("armature", "reflected rotor inertia in kg m^2 (or kg for a prismatic joint), default 0"),
    field("body", "explicit inertial parameters `{ mass, com, inertia }`"),
    field("frustum", "a truncated-cone shape `{ direction, length, base_radius, tip_radius, mass }`"),
];
pub const JOINT_FIELDS: &[FieldSpec] = &[
    field("type", "`revolute` or `prismatic`"),
    field(
        "axis",
        "the joint axis in reference axes, e.g. `axis: [0, 0, 1]`",
    ),
    field(
        "origin",
        "the joint point relative to the previous joint's point in m, default [0, 0, 0]",
    ),
    field("limits", "optional `{ lower, upper, velocity, effort }`"),
];
pub const LIMIT_FIELDS: &[FieldSpec] = &[
    field("lower", "lower position limit in rad (m for prismatic)"),
    field("upper", "upper position limit in rad (m for prismatic)"),
    field("velocity", "velocity limit in rad/s (m/s), positive"),
    field("effort", "effort limit in N m (N), positive"),
];
pub const BODY_FIELDS: &[FieldSpec] = &[
    field("mass", "the link's mass in kg, positive"),
    field(
        "com",
        "the centre of mass relative to the joint point in m, e.g. `com: [0.1, 0.0, 0.0]`",
    ),
    field(
        "inertia",
        "the central inertia tensor in kg m^2, `{ xx, yy, zz, xy, xz, yz }` or a 3x3 matrix",
    ),
];
pub const INERTIA_FIELDS: &[FieldSpec] = &[
    field("xx", "tensor entry J_xx in kg m^2"),
    field("yy", "tensor entry J_yy in kg m^2"),
    field("zz", "tensor entry J_zz in kg m^2"),
    field("xy", "tensor entry J_xy in kg m^2 (= -∫xy dm), default 0"),
    field("xz", "tensor entry J_xz in kg m^2 (= -∫xz dm), default 0"),
    field("yz", "tensor entry J_yz in kg m^2 (= -∫yz dm), default 0"),
];
pub const FRUSTUM_FIELDS: &[FieldSpec] = &[
    field(
        "direction",
        "unit vector from the joint point towards the tip, e.g. `direction: [1, 0, 0]`",
    ),
    field("length", "length in m, positive"),
    field("base_radius", "radius at the joint end in m, positive"),
    field("tip_radius", "radius at the far end in m, positive"),
    field("mass", "mass in kg (or give `density`)"),
    field("density", "density in kg/m^3 (or give `mass`)"),
];

/// Levenshtein distance, for "did you mean" suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = word.to_lowercase();
    candidates
        .into_iter()
        .map(|c| (edit_distance(&lower, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 4) && *d < c.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn child_path(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_owned()
    } else {
        format!("{parent}.{key}")
    }
}

fn list_names(specs: &[FieldSpec]) -> String {
    specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}

/// Reads the fields of one mapping, tracking which were used.
struct Fields<'n> {
    entries: &'n [MapEntry],
    pos: SourcePos,
    path: String,
    specs: &'static [FieldSpec],
    used: Vec<bool>,
}

impl<'n> Fields<'n> {
    /// `None` (with a diagnostic) when `node` is not a mapping.
    fn open(
        node: &'n Node,
        path: &str,
        what: &str,
        specs: &'static [FieldSpec],
        diags: &mut Diagnostics,
    ) -> Option<Fields<'n>> {
        let NodeKind::Map(entries) = &node.kind else {
            diags.error_help(
                node.pos,
                path,
                format!("expected {what} (a mapping), found {}", describe(node)),
                format!("give {what} as `key: value` fields: {}", list_names(specs)),
            );
            return None;
        };
        let mut used = vec![false; entries.len()];
        // Duplicate keys: report every repetition, keep the first occurrence.
        for (i, e) in entries.iter().enumerate() {
            if let Some(first) = entries[..i].iter().find(|f| f.key == e.key) {
                diags.error_help(
                    e.key_pos,
                    &child_path(path, &e.key),
                    format!(
                        "duplicate field `{}` (first given at line {})",
                        e.key, first.key_pos.line
                    ),
                    "give each field once",
                );
                used[i] = true;
            }
        }
        Some(Fields {
            entries,
            pos: node.pos,
            path: path.to_owned(),
            specs,
            used,
        })
    }

    fn spec(&self, name: &str) -> &'static FieldSpec {
        self.specs
            .iter()
            .find(|s| s.name == name)
            .unwrap_or(&self.specs[0])
    }

    fn get(&mut self, name: &str) -> Option<&'n MapEntry> {
        let entries = self.entries;
        let i = entries.iter().position(|e| e.key == name)?;
        self.used[i] = true;
        Some(&entries[i])
    }

    fn optional(&mut self, name: &str) -> Option<&'n Node> {
        self.get(name).map(|e| &e.value)
    }

    fn required(&mut self, name: &str, diags: &mut Diagnostics) -> Option<&'n Node> {
        let found = self.optional(name);
        if found.is_none() {
            diags.error_help(
                self.pos,
                &self.path,
                format!("missing field `{name}`"),
                format!("add `{name}:`, {}", self.spec(name).expects),
            );
        }
        found
    }

    fn path_of(&self, name: &str) -> String {
        child_path(&self.path, name)
    }

    /// Reports every field that is not one of the specs.
    fn finish(self, diags: &mut Diagnostics) {
        for (e, used) in self.entries.iter().zip(&self.used) {
            if *used {
                continue;
            }
            let valid = list_names(self.specs);
            let help = match suggest(&e.key, self.specs.iter().map(|s| s.name)) {
                Some(s) => format!("did you mean `{s}`? valid fields here: {valid}"),
                None => format!("valid fields here: {valid}"),
            };
            diags.error_help(
                e.key_pos,
                &child_path(&self.path, &e.key),
                format!("unknown field `{}`", short(&e.key)),
                help,
            );
        }
    }
}

fn read_number(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<f64>> {
    match &node.kind {
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Number(x),
            text,
        }) if x.is_infinite() && !text.to_ascii_lowercase().contains("inf") => {
            diags.error_help(
                node.pos,
                path,
                format!("number {} is out of range (beyond ±1.8e308)", short(text)),
                "robot values are finite; check the exponent",
            );
            None
        }
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Number(x),
            ..
        }) => Some(Spanned {
            value: *x,
            pos: node.pos,
            path: path.to_owned(),
        }),
        _ => {
            diags.error_help(
                node.pos,
                path,
                format!("expected a number, found {}", describe(node)),
                "write the value as a plain number, e.g. `0.5` (without quotes)",
            );
            None
        }
    }
}

fn read_string(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<String>> {
    match &node.kind {
        NodeKind::Scalar(Scalar {
            text,
            value: ScalarValue::String,
        }) => Some(Spanned {
            value: text.clone(),
            pos: node.pos,
            path: path.to_owned(),
        }),
        _ => {
            diags.error_help(
                node.pos,
                path,
                format!("expected a name (a string), found {}", describe(node)),
                "write a name such as `link1`; quote it if it looks like a number or a boolean",
            );
            None
        }
    }
}

fn read_vec3(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawVec3> {
    let NodeKind::Seq(items) = &node.kind else {
        diags.error_help(
            node.pos,
            path,
            format!(
                "expected a list of 3 numbers [x, y, z], found {}",
                describe(node)
            ),
            "write the vector as `[x, y, z]`, e.g. `[0.0, 0.0, 1.0]`",
        );
        return None;
    };
    if items.len() != 3 {
        diags.error_help(
            node.pos,
            path,
            format!("expected 3 numbers [x, y, z], found {}", items.len()),
            "write the vector as `[x, y, z]`, e.g. `[0.0, 0.0, 1.0]`",
        );
        return None;
    }
    let x = read_number(&items[0], &format!("{path}[0]"), diags);
    let y = read_number(&items[1], &format!("{path}[1]"), diags);
    let z = read_number(&items[2], &format!("{path}[2]"), diags);
    Some(Spanned {
        value: [x?, y?, z?],
        pos: node.pos,
        path: path.to_owned(),
    })
}

fn read_matrix3(
    node: &Node,
    path: &str,
    diags: &mut Diagnostics,
) -> Option<[[Spanned<f64>; 3]; 3]> {
    let help = "write the matrix row by row: `[[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]`";
    let NodeKind::Seq(rows) = &node.kind else {
        return None;
    };
    if rows.len() != 3 {
        diags.error_help(
            node.pos,
            path,
            format!("expected a 3x3 matrix (3 rows), found {} rows", rows.len()),
            help,
        );
        return None;
    }
    let mut out: Vec<[Spanned<f64>; 3]> = Vec::with_capacity(3);
    let mut ok = true;
    for (r, row) in rows.iter().enumerate() {
        let row_path = format!("{path}[{r}]");
        let cells = match &row.kind {
            NodeKind::Seq(cells) if cells.len() == 3 => cells,
            _ => {
                let found = match &row.kind {
                    NodeKind::Seq(cells) => format!("a row of {} numbers", cells.len()),
                    _ => describe(row),
                };
                diags.error_help(
                    row.pos,
                    &row_path,
                    format!("expected a row of 3 numbers, found {found}"),
                    help,
                );
                ok = false;
                continue;
            }
        };
        let a = read_number(&cells[0], &format!("{row_path}[0]"), diags);
        let b = read_number(&cells[1], &format!("{row_path}[1]"), diags);
        let c = read_number(&cells[2], &format!("{row_path}[2]"), diags);
        match (a, b, c) {
            (Some(a), Some(b), Some(c)) => out.push([a, b, c]),
            _ => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let mut it = out.into_iter();
    Some([it.next()?, it.next()?, it.next()?])
}

/// Reads robot text into the raw document, recording every problem in `diags`.
/// Returns `None` only when the text is not a YAML mapping at all.
pub fn parse_robot(text: &str, diags: &mut Diagnostics) -> Option<RawRobot> {
    let documents = match parse_yaml(text) {
        Ok(docs) => docs,
        Err(problem) => {
            let d = crate::error::Diagnostic::at(diags.file(), problem.pos, "", problem.message);
            diags.push(match problem.help {
                Some(h) => d.with_help(h),
                None => d,
            });
            return None;
        }
    };
    let Some(root) = documents.first() else {
        diags.error_help(
            SourcePos::new(1, 1),
            "",
            "file holds no robot (it is empty)",
            "a robot file is a mapping with `name`, `gravity` and `links`; see robots/README.md",
        );
        return None;
    };
    if let Some(second) = documents.get(1) {
        diags.error_help(
            second.pos,
            "",
            format!(
                "file holds {} yaml documents, a robot file holds one",
                documents.len()
            ),
            "put each robot in its own file and remove the `---` separators",
        );
    }
    if matches!(
        &root.kind,
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Null,
            ..
        })
    ) {
        diags.error_help(
            root.pos,
            "",
            "file holds no robot (it is empty)",
            "a robot file is a mapping with `name`, `gravity` and `links`; see robots/README.md",
        );
        return None;
    }
    let mut fields = Fields::open(root, "", "a robot", ROBOT_FIELDS, diags)?;
    let name = fields
        .required("name", diags)
        .and_then(|n| read_string(n, "name", diags));
    let gravity = fields
        .required("gravity", diags)
        .and_then(|n| read_vec3(n, "gravity", diags));
    let links = fields
        .required("links", diags)
        .and_then(|n| read_links(n, diags));
    fields.finish(diags);
    Some(RawRobot {
        pos: root.pos,
        name,
        gravity,
        links,
    })
}

fn read_links(node: &Node, diags: &mut Diagnostics) -> Option<Spanned<Vec<RawLink>>> {
    let NodeKind::Seq(items) = &node.kind else {
        diags.error_help(
            node.pos,
            "links",
            format!("expected a list of links, found {}", describe(node)),
            "write each link as a list item starting with `- name: ...`",
        );
        return None;
    };
    let links = items
        .iter()
        .enumerate()
        .filter_map(|(i, item)| read_link(item, &format!("links[{i}]"), diags))
        .collect();
    Some(Spanned {
        value: links,
        pos: node.pos,
        path: "links".into(),
    })
}

fn read_link(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawLink> {
    let mut f = Fields::open(node, path, "a link", LINK_FIELDS, diags)?;
    let name = f
        .required("name", diags)
        .and_then(|n| read_string(n, &f.path_of("name"), diags));
    let joint = f
        .required("joint", diags)
        .and_then(|n| read_joint(n, &f.path_of("joint"), diags));
    let armature = f
        .optional("armature")
        .and_then(|n| read_number(n, &f.path_of("armature"), diags));
    let body_entry = f.get("body");
    let frustum_entry = f.get("frustum");
    let (body, frustum) = match (body_entry, frustum_entry) {
        (Some(b), Some(fr)) => {
            let later = if fr.key_pos > b.key_pos { fr } else { b };
            diags.error_help(
                later.key_pos,
                path,
                "link has both `body` and `frustum`",
                "give the inertial parameters either explicitly (`body`) or as a shape (`frustum`), not both",
            );
            (None, None)
        }
        (None, None) => {
            diags.error_help(
                node.pos,
                path,
                "link has neither `body` nor `frustum`",
                "add `body: { mass, com, inertia }` or `frustum: { direction, length, base_radius, tip_radius, mass }`",
            );
            (None, None)
        }
        (Some(b), None) => (read_body(&b.value, &f.path_of("body"), diags), None),
        (None, Some(fr)) => (None, read_frustum(&fr.value, &f.path_of("frustum"), diags)),
    };
    f.finish(diags);
    Some(RawLink {
        pos: node.pos,
        path: path.to_owned(),
        name,
        joint,
        armature,
        body,
        frustum,
    })
}

fn read_joint(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawJoint> {
    let mut f = Fields::open(node, path, "a joint", JOINT_FIELDS, diags)?;
    let kind = f
        .required("type", diags)
        .and_then(|n| read_joint_kind(n, &f.path_of("type"), diags));
    let axis = f
        .required("axis", diags)
        .and_then(|n| read_vec3(n, &f.path_of("axis"), diags));
    let origin = f
        .optional("origin")
        .and_then(|n| read_vec3(n, &f.path_of("origin"), diags));
    let limits = f
        .optional("limits")
        .and_then(|n| read_limits(n, &f.path_of("limits"), diags));
    f.finish(diags);
    Some(RawJoint {
        pos: node.pos,
        path: path.to_owned(),
        kind,
        axis,
        origin,
        limits,
    })
}

const JOINT_KINDS: [JointKind; 2] = [JointKind::Revolute, JointKind::Prismatic];

fn read_joint_kind(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<JointKind>> {
    let valid = "valid joint types: revolute, prismatic";
    let NodeKind::Scalar(Scalar {
        text,
        value: ScalarValue::String,
    }) = &node.kind
    else {
        diags.error_help(
            node.pos,
            path,
            format!("expected a joint type, found {}", describe(node)),
            valid,
        );
        return None;
    };
    if let Some(kind) = JOINT_KINDS.into_iter().find(|k| k.as_str() == text) {
        return Some(Spanned {
            value: kind,
            pos: node.pos,
            path: path.to_owned(),
        });
    }
    let help = match suggest(text, JOINT_KINDS.iter().map(|k| k.as_str())) {
        Some(s) => format!("did you mean `{s}`? {valid}"),
        None => valid.to_owned(),
    };
    diags.error_help(
        node.pos,
        path,
        format!("unknown joint type `{}`", short(text)),
        help,
    );
    None
}

fn read_limits(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawLimits> {
    let mut f = Fields::open(node, path, "joint limits", LIMIT_FIELDS, diags)?;
    let num = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
        f.optional(name)
            .and_then(|n| read_number(n, &f.path_of(name), diags))
    };
    let lower = num(&mut f, "lower", diags);
    let upper = num(&mut f, "upper", diags);
    let velocity = num(&mut f, "velocity", diags);
    let effort = num(&mut f, "effort", diags);
    f.finish(diags);
    Some(RawLimits {
        pos: node.pos,
        path: path.to_owned(),
        lower,
        upper,
        velocity,
        effort,
    })
}

fn read_body(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawBody> {
    let mut f = Fields::open(node, path, "a body", BODY_FIELDS, diags)?;
    let mass = f
        .required("mass", diags)
        .and_then(|n| read_number(n, &f.path_of("mass"), diags));
    let com = f
        .required("com", diags)
        .and_then(|n| read_vec3(n, &f.path_of("com"), diags));
    let inertia = f
        .required("inertia", diags)
        .and_then(|n| read_inertia(n, &f.path_of("inertia"), diags));
    f.finish(diags);
    Some(RawBody {
        pos: node.pos,
        path: path.to_owned(),
        mass,
        com,
        inertia,
    })
}

fn read_inertia(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawInertia> {
    let form = match &node.kind {
        NodeKind::Seq(_) => InertiaForm::Matrix(read_matrix3(node, path, diags)?),
        NodeKind::Map(_) => {
            let mut f = Fields::open(node, path, "an inertia tensor", INERTIA_FIELDS, diags)?;
            let req = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
                f.required(name, diags)
                    .and_then(|n| read_number(n, &f.path_of(name), diags))
            };
            let xx = req(&mut f, "xx", diags);
            let yy = req(&mut f, "yy", diags);
            let zz = req(&mut f, "zz", diags);
            let opt = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
                f.optional(name)
                    .and_then(|n| read_number(n, &f.path_of(name), diags))
            };
            let xy = opt(&mut f, "xy", diags);
            let xz = opt(&mut f, "xz", diags);
            let yz = opt(&mut f, "yz", diags);
            f.finish(diags);
            InertiaForm::Components {
                xx,
                yy,
                zz,
                xy,
                xz,
                yz,
            }
        }
        NodeKind::Scalar(_) => {
            diags.error_help(
                node.pos,
                path,
                format!("expected an inertia tensor, found {}", describe(node)),
                "write `{ xx: .., yy: .., zz: .., xy: .., xz: .., yz: .. }` or a 3x3 matrix `[[..], [..], [..]]`",
            );
            return None;
        }
    };
    Some(RawInertia {
        pos: node.pos,
        path: path.to_owned(),
        form,
    })
}

fn read_frustum(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawFrustum> {
    let mut f = Fields::open(node, path, "a frustum", FRUSTUM_FIELDS, diags)?;
    let direction = f
        .required("direction", diags)
        .and_then(|n| read_vec3(n, &f.path_of("direction"), diags));
    let req = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
        f.required(name, diags)
            .and_then(|n| read_number(n, &f.path_of(name), diags))
    };
    let length = req(&mut f, "length", diags);
    let base_radius = req(&mut f, "base_radius", diags);
    let tip_radius = req(&mut f, "tip_radius", diags);
    let mass_entry = f.get("mass");
    let density_entry = f.get("density");
    let (mass, density) = match (mass_entry, density_entry) {
        (Some(m), Some(d)) => {
            let later = if d.key_pos > m.key_pos { d } else { m };
            diags.error_help(
                later.key_pos,
                &f.path_of(&later.key),
                "frustum has both `mass` and `density`",
                "give either the mass (kg) or the density (kg/m^3), not both",
            );
            (None, None)
        }
        (None, None) => {
            diags.error_help(
                node.pos,
                path,
                "missing field `mass` or `density`",
                "add `mass:` in kg or `density:` in kg/m^3",
            );
            (None, None)
        }
        (Some(m), None) => (read_number(&m.value, &f.path_of("mass"), diags), None),
        (None, Some(d)) => (None, read_number(&d.value, &f.path_of("density"), diags)),
    };
    f.finish(diags);
    Some(RawFrustum {
        pos: node.pos,
        path: path.to_owned(),
        direction,
        length,
        base_radius,
        tip_radius,
        mass,
        density,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar_value(text: &str) -> ScalarValue {
        resolve_plain(text)
    }

    #[test]
    fn core_schema_numbers() {
        for (text, value) in [
            ("1", 1.0),
            ("-2.5", -2.5),
            ("+3.", 3.0),
            (".5", 0.5),
            ("1e-7", 1e-7),
            ("-0.0", -0.0),
            ("0x1F", 31.0),
            ("0o17", 15.0),
            ("1E3", 1000.0),
        ] {
            assert_eq!(scalar_value(text), ScalarValue::Number(value), "{text}");
        }
        assert_eq!(
            parse_core_number("-.inf"),
            Some(f64::NEG_INFINITY),
            "negative infinity"
        );
        assert!(parse_core_number(".NaN").is_some_and(f64::is_nan));
        for text in [
            "inf", "nan", "1_000", "1.2.3", "e5", ".", "-", "1e", "+.nan", "0x", "abc",
        ] {
            assert_eq!(scalar_value(text), ScalarValue::String, "{text}");
        }
        assert_eq!(scalar_value("~"), ScalarValue::Null);
        assert_eq!(scalar_value("True"), ScalarValue::Bool(true));
    }

    #[test]
    fn positions_are_one_based_and_point_at_values() {
        let docs = parse_yaml("a: 1\nb:\n  c: [1, 2]\n").unwrap();
        let NodeKind::Map(entries) = &docs[0].kind else {
            panic!("not a map")
        };
        assert_eq!(docs[0].pos, SourcePos::new(1, 1));
        assert_eq!(entries[0].value.pos, SourcePos::new(1, 4));
        assert_eq!(entries[1].value.pos, SourcePos::new(3, 3)); // first key of the block map
        let NodeKind::Map(inner) = &entries[1].value.kind else {
            panic!("not a map")
        };
        assert_eq!(inner[0].value.pos, SourcePos::new(3, 6));
    }

    #[test]
    fn aliases_expand_and_quoted_scalars_stay_strings() {
        let docs = parse_yaml("a: &v [1, 2, 3]\nb: *v\nc: \"1.0\"\n").unwrap();
        let NodeKind::Map(entries) = &docs[0].kind else {
            panic!("not a map")
        };
        assert_eq!(entries[0].value.kind, entries[1].value.kind);
        assert_eq!(entries[1].value.pos, SourcePos::new(2, 4));
        assert!(matches!(
            &entries[2].value.kind,
            NodeKind::Scalar(Scalar {
                value: ScalarValue::String,
                ..
            })
        ));
    }

    #[test]
    fn deep_nesting_and_alias_bombs_are_refused_not_crashing() {
        let err = parse_yaml(&"[".repeat(100)).unwrap_err();
        assert!(
            err.message.contains("nested more than 64"),
            "{}",
            err.message
        );
        let err = parse_yaml(&"- ".repeat(20_000)).unwrap_err();
        assert!(
            err.message.contains("nested more than 64"),
            "{}",
            err.message
        );
        // yaml-rust2's scanner has its own limit for flow collections.
        let err = parse_yaml(&"[".repeat(100_000)).unwrap_err();
        assert!(err.message.contains("recursion limit"), "{}", err.message);

        let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for i in 0..8 {
            let prev = if i == 0 {
                "a".to_owned()
            } else {
                format!("l{}", i - 1)
            };
            bomb.push_str(&format!(
                "l{i}: &l{i} [*{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}]\n"
            ));
        }
        let err = parse_yaml(&bomb).unwrap_err();
        assert!(err.message.contains("too large"), "{}", err.message);
    }

    #[test]
    fn syntax_error_has_position() {
        let err = parse_yaml("a: [1, 2\nb: 3\n").unwrap_err();
        assert!(
            err.message.starts_with("yaml syntax error"),
            "{}",
            err.message
        );
        assert!(err.pos.line >= 1);
    }

    #[test]
    fn suggestions_catch_typos_only() {
        let names = ["mass", "com", "inertia"];
        assert_eq!(suggest("mas", names), Some("mass"));
        assert_eq!(suggest("inertial", names), Some("inertia"));
        assert_eq!(suggest("Mass", names), Some("mass"));
        assert_eq!(suggest("colour", names), None);
    }
}
