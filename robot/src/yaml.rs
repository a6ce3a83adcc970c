//! The one span-keeping YAML reader of rodilc: robot files, experiment files and
//! `--set key=value` overrides are all read by it (the formats are documented in
//! `robots/README.md` and `experiments/README.md`).
//!
//! - [`parse_yaml`] turns text into a tree of [`Node`]s, each with the line and column
//!   where it starts and the [`Source`] it was read from (the document, or one `--set`
//!   override). It drives yaml-rust2's event parser iteratively (its `Parser::load`
//!   recurses per nesting level), expands aliases with a size limit, and resolves plain
//!   scalars with the YAML 1.2 core schema: `1`, `-2.5e3`, `0x1F`, `.inf`, `.nan` are
//!   numbers, `true`/`false` booleans, `null`/`~`/empty null, the rest strings; quoted
//!   scalars are always strings. This is the one number dialect of every input
//!   (`1_000` is not a number).
//! - [`apply_override`] writes one `--set` override into a tree.
//! - [`Fields`] reads the fields of one mapping against a table of [`FieldSpec`]s:
//!   unknown fields (with a "did you mean"), duplicate and missing fields become
//!   diagnostics, and reading goes on, so that every problem is reported at once.
//!
//! serde_yaml is not used on purpose: a serde deserializer stops at the first
//! problem, and its positions do not survive into the deserialized values, while the
//! loaders must report every problem with the position of the offending value.

use std::collections::HashMap;

use yaml_rust2::parser::{Event, Parser, Tag};
use yaml_rust2::scanner::{Marker, TScalarStyle};

use crate::diagnostic::{Diagnostics, Mark, Source, SourcePos};

/// Deepest nesting of lists and mappings accepted (a robot file needs 5).
pub const MAX_DEPTH: usize = 64;
/// Largest number of nodes a document may expand to (after aliases).
pub const MAX_NODES: usize = 200_000;

// ---------------------------------------------------------------------------------
// YAML tree
// ---------------------------------------------------------------------------------

/// A YAML value with the position where it starts and the text it was read from.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// What the value is: a scalar, a list or a mapping.
    pub kind: NodeKind,
    /// Where the value starts.
    pub pos: SourcePos,
    /// The text the value was read from.
    pub source: Source,
}

impl Node {
    /// Where the node was written, for diagnostics.
    pub fn mark(&self) -> Mark {
        Mark {
            source: self.source,
            pos: self.pos,
        }
    }

    /// `true` for a null scalar (`~`, `null`, or nothing at all).
    pub fn is_null(&self) -> bool {
        matches!(
            &self.kind,
            NodeKind::Scalar(Scalar {
                value: ScalarValue::Null,
                ..
            })
        )
    }

    /// An empty (null) node.
    pub fn null(pos: SourcePos, source: Source) -> Node {
        Node {
            kind: NodeKind::Scalar(Scalar {
                text: String::new(),
                value: ScalarValue::Null,
            }),
            pos,
            source,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
/// The three kinds of YAML value.
pub enum NodeKind {
    /// A plain or quoted scalar.
    Scalar(Scalar),
    /// A list, in order.
    Seq(Vec<Node>),
    /// A mapping, entries in the order written.
    Map(Vec<MapEntry>),
}

/// A scalar with its source text and its resolved value.
#[derive(Clone, Debug, PartialEq)]
pub struct Scalar {
    /// The text as written (unquoted).
    pub text: String,
    /// The value it resolves to under the YAML 1.2 core schema.
    pub value: ScalarValue,
}

#[derive(Clone, Copy, Debug, PartialEq)]
/// The value of a scalar under the YAML 1.2 core schema.
pub enum ScalarValue {
    /// `~`, `null` or nothing.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// An integer or float (`.inf` and `.nan` included).
    Number(f64),
    /// The text itself is the value.
    String,
}

#[derive(Clone, Debug, PartialEq)]
/// One `key: value` entry of a mapping.
pub struct MapEntry {
    /// The key's text; for a list or mapping used as a key, a short description of it.
    pub key: String,
    /// Where the key was written.
    pub key_pos: SourcePos,
    /// The text the key was read from.
    pub key_source: Source,
    /// The value.
    pub value: Node,
}

impl MapEntry {
    /// Where the key was written, for diagnostics.
    pub fn key_mark(&self) -> Mark {
        Mark {
            source: self.key_source,
            pos: self.key_pos,
        }
    }
}

/// A problem that stops the YAML reader (syntax error, limits).
#[derive(Clone, Debug, PartialEq)]
pub struct YamlProblem {
    /// Where the problem is.
    pub pos: SourcePos,
    /// What is wrong, lowercase.
    pub message: String,
    /// A `help:` line, if there is one.
    pub help: Option<String>,
}

fn marker_pos(m: &Marker) -> SourcePos {
    // yaml-rust2 markers: 1-based line, 0-based column.
    SourcePos::new(m.line().max(1), m.col() + 1)
}

/// Reads YAML text into its documents. Never panics; stops at the first syntax error.
pub fn parse_yaml(text: &str) -> Result<Vec<Node>, YamlProblem> {
    parse_yaml_in(text, Source::Document)
}

/// [`parse_yaml`] for text that comes from `source` (every node is marked with it).
///
/// A leading byte-order mark is skipped (editors on Windows write one); a NUL
/// character is refused (it would silently end the text for yaml-rust2).
pub fn parse_yaml_in(text: &str, source: Source) -> Result<Vec<Node>, YamlProblem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some(offset) = text.find('\0') {
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        return Err(YamlProblem {
            pos: SourcePos::new(line, column),
            message: "the text holds a NUL character".into(),
            help: Some("robot and experiment files are plain text; remove the NUL byte".into()),
        });
    }
    let mut parser = Parser::new_from_str(text);
    let mut builder = TreeBuilder {
        source,
        ..TreeBuilder::default()
    };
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
    source: Source,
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
                            source: self.source,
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
                    source: self.source,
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
                        source: self.source,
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
                        key_source: k.source,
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
            "float" => match parse_core_number(&text) {
                Some(x) => ScalarValue::Number(x),
                None => {
                    return Err(format!(
                        "`!!float` value `{}` is not a number",
                        short(&text)
                    ))
                }
            },
            "int" => match parse_core_number(&text).filter(|_| is_core_integer(&text)) {
                Some(x) => ScalarValue::Number(x),
                None => {
                    return Err(format!(
                        "`!!int` value `{}` is not a whole number",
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

/// Integers of the YAML 1.2 core schema: `[-+]?[0-9]+`, `0o[0-7]+`, `0x[0-9a-fA-F]+`.
pub fn is_core_integer(text: &str) -> bool {
    let digits = |t: &str, radix: u32| !t.is_empty() && t.chars().all(|c| c.is_digit(radix));
    if let Some(hex) = text.strip_prefix("0x") {
        return digits(hex, 16);
    }
    if let Some(octal) = text.strip_prefix("0o") {
        return digits(octal, 8);
    }
    digits(text.strip_prefix(['-', '+']).unwrap_or(text), 10)
}

/// The whole number a node holds: a core-schema integer (`12`, `0x1F`, `0o17`), read
/// exactly from its text.
pub fn whole_number(node: &Node) -> Option<u64> {
    let NodeKind::Scalar(Scalar {
        text,
        value: ScalarValue::Number(_),
    }) = &node.kind
    else {
        return None;
    };
    let digits = text.strip_prefix('+').unwrap_or(text);
    if let Some(hex) = digits.strip_prefix("0x") {
        return u64::from_str_radix(hex, 16).ok();
    }
    if let Some(octal) = digits.strip_prefix("0o") {
        return u64::from_str_radix(octal, 8).ok();
    }
    digits
        .bytes()
        .all(|b| b.is_ascii_digit())
        .then(|| digits.parse::<u64>().ok())
        .flatten()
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

/// `text`, cut to 40 characters for messages.
pub fn short(text: &str) -> String {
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
            // as written, in backticks: `2.` or `0x1F` is not the end of a sentence
            ScalarValue::Number(_) => format!("the number `{}`", short(&s.text)),
            ScalarValue::String => format!("the string \"{}\"", short(&s.text)),
        },
        NodeKind::Seq(items) if items.len() == 1 => "a list of 1 item".into(),
        NodeKind::Seq(items) => format!("a list of {} items", items.len()),
        NodeKind::Map(_) => "a mapping".into(),
    }
}

/// Applies one `--set key=value` override to `root`: `key` is a dotted path (mapping
/// keys, or list indices from 0), `value` is read as YAML (`80`, `0.01`,
/// `[0.1, 0.2, 0.3]`, `{method: rk4, substeps: 2}`) with every node marked as coming
/// from `source`. Missing mapping keys are created, so an override may also add an
/// optional field. The error is a message for the override as a whole.
pub fn apply_override(root: &mut Node, argument: &str, source: Source) -> Result<(), String> {
    let Some((key, value_text)) = argument.split_once('=') else {
        return Err("expected `key=value`, e.g. `pso.w_u=0.01`".into());
    };
    let path: Vec<&str> = key.trim().split('.').collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(format!("`{key}` is not a dotted field path like `pso.w_u`"));
    }
    if value_text.trim().is_empty() {
        return Err(format!(
            "`{key}` has no value; give one, e.g. `{key}=1`, or leave the override out for the default"
        ));
    }
    let start = SourcePos::new(1, 1);
    let value = match parse_yaml_in(value_text, source) {
        Ok(mut documents) if documents.len() <= 1 => {
            documents.pop().unwrap_or_else(|| Node::null(start, source))
        }
        Ok(_) => return Err("the value holds more than one yaml document".into()),
        Err(problem) => return Err(problem.message),
    };
    let mut node = root;
    for (depth, segment) in path.iter().enumerate() {
        let so_far = path[..=depth].join(".");
        if node.is_null() {
            node.kind = NodeKind::Map(Vec::new());
        }
        node = match &mut node.kind {
            NodeKind::Map(entries) => {
                let index = match entries.iter().position(|e| e.key == *segment) {
                    Some(index) => index,
                    None => {
                        entries.push(MapEntry {
                            key: segment.to_string(),
                            key_pos: start,
                            key_source: source,
                            value: Node {
                                kind: NodeKind::Map(Vec::new()),
                                pos: start,
                                source,
                            },
                        });
                        entries.len() - 1
                    }
                };
                &mut entries[index].value
            }
            NodeKind::Seq(items) => {
                let len = items.len();
                let index = segment
                    .parse::<usize>()
                    .ok()
                    .filter(|&i| i < len)
                    .ok_or_else(|| {
                        format!(
                            "`{so_far}`: the list has {len} items, use an index from 0 to {}",
                            len.saturating_sub(1)
                        )
                    })?;
                &mut items[index]
            }
            NodeKind::Scalar(_) => {
                let parent = path[..depth].join(".");
                return Err(format!(
                    "`{so_far}`: `{parent}` is a single value, not a mapping or list"
                ));
            }
        };
    }
    *node = value;
    Ok(())
}

/// A field a mapping may hold and what its value is.
pub struct FieldSpec {
    /// The field's name.
    pub name: &'static str,
    /// What its value is, e.g. `the link's mass in kg, positive` (the text of the "missing field" help).
    pub expects: &'static str,
}

/// A [`FieldSpec`], for `const` tables.
pub const fn field(name: &'static str, expects: &'static str) -> FieldSpec {
    FieldSpec { name, expects }
}

/// The closest of `candidates` to `word` by Levenshtein distance (`strsim`), if it
/// is close enough to be a likely typo: "did you mean" suggestions of every reader
/// (fields, values, robot names, `--set` paths).
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = word.to_lowercase();
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(&lower, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 4) && *d < c.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// `parent.key`, or `key` at the top level.
pub fn child_path(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_owned()
    } else {
        format!("{parent}.{key}")
    }
}

/// The names of `specs`, comma separated.
pub fn list_names(specs: &[FieldSpec]) -> String {
    specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}

/// Reads the fields of one mapping, tracking which were used.
pub struct Fields<'n> {
    entries: &'n [MapEntry],
    mark: Mark,
    path: String,
    specs: &'static [FieldSpec],
    used: Vec<bool>,
}

impl<'n> Fields<'n> {
    /// `None` (with a diagnostic) when `node` is not a mapping.
    pub fn open(
        node: &'n Node,
        path: &str,
        what: &str,
        specs: &'static [FieldSpec],
        diags: &mut Diagnostics,
    ) -> Option<Fields<'n>> {
        let NodeKind::Map(entries) = &node.kind else {
            diags.error_help(
                node.mark(),
                path,
                format!("expected {what} (a mapping), found {}", describe(node)),
                format!("give {what} as `key: value` fields: {}", list_names(specs)),
            );
            return None;
        };
        let mut used = vec![false; entries.len()];
        // Duplicate keys: report every repetition, keep the first occurrence (a map of
        // first occurrences keeps this linear in the number of keys).
        let mut first_of: HashMap<&str, usize> = HashMap::with_capacity(entries.len());
        for (i, e) in entries.iter().enumerate() {
            let first = *first_of.entry(e.key.as_str()).or_insert(i);
            if first != i {
                let first = &entries[first];
                diags.error_help(
                    e.key_mark(),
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
            mark: node.mark(),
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

    /// The entry `name`, marked as used.
    pub fn get(&mut self, name: &str) -> Option<&'n MapEntry> {
        let entries = self.entries;
        let i = entries.iter().position(|e| e.key == name)?;
        self.used[i] = true;
        Some(&entries[i])
    }

    /// The value of `name`, if given.
    pub fn optional(&mut self, name: &str) -> Option<&'n Node> {
        self.get(name).map(|e| &e.value)
    }

    /// The value of `name`; a "missing field" diagnostic when it is not given.
    pub fn required(&mut self, name: &str, diags: &mut Diagnostics) -> Option<&'n Node> {
        let found = self.optional(name);
        if found.is_none() {
            self.missing(name, diags);
        }
        found
    }

    /// The value of `name` if it is given and not null (an empty value stands for the
    /// field's default).
    pub fn given(&mut self, name: &str) -> Option<&'n Node> {
        self.optional(name).filter(|n| !n.is_null())
    }

    /// As [`Fields::given`], with a "missing field" diagnostic when it is not.
    pub fn required_given(&mut self, name: &str, diags: &mut Diagnostics) -> Option<&'n Node> {
        let found = self.given(name);
        if found.is_none() {
            self.missing(name, diags);
        }
        found
    }

    /// Reports the field `name` as missing, with what it expects.
    pub fn missing(&self, name: &str, diags: &mut Diagnostics) {
        diags.error_help(
            self.mark,
            &self.path,
            format!("missing field `{name}`"),
            format!("add `{name}:`, {}", self.spec(name).expects),
        );
    }

    /// Where the mapping was written.
    pub fn mark(&self) -> Mark {
        self.mark
    }

    /// The field path of `name` inside this mapping.
    pub fn path_of(&self, name: &str) -> String {
        child_path(&self.path, name)
    }

    /// Reports every field that is not one of the specs.
    pub fn finish(self, diags: &mut Diagnostics) {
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
                e.key_mark(),
                &child_path(&self.path, &e.key),
                format!("unknown field `{}`", short(&e.key)),
                help,
            );
        }
    }
}

#[cfg(test)]
mod tests;
