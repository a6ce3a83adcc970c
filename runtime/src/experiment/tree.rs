//! A YAML document as a tree whose every node remembers where it came from (a
//! line and column of the file, or a `--set` argument), so that validation
//! errors can point at it; and `--set key=value` overrides applied to the tree.

use std::fmt;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

/// Where a node was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// 1-based line and column in the experiment file.
    File { line: usize, column: usize },
    /// A `--set` argument, as given.
    Override { argument: String },
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A scalar's text; `quoted` for `'...'` / `"..."` / block scalars.
    Scalar {
        text: String,
        quoted: bool,
    },
    Sequence(Vec<Node>),
    /// Entries in file order: key, where the key was written, value.
    Mapping(Vec<(String, Origin, Node)>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub value: Value,
    pub origin: Origin,
}

impl Node {
    /// `true` for an empty plain scalar, `~` or `null`.
    pub fn is_null(&self) -> bool {
        matches!(&self.value, Value::Scalar { text, quoted: false } if text.is_empty() || text == "~" || text == "null")
    }

    /// Short description for error messages.
    pub fn describe(&self) -> String {
        match &self.value {
            Value::Scalar { text, .. } if self.is_null() => format!("null `{text}`"),
            Value::Scalar { text, .. } => format!("`{text}`"),
            Value::Sequence(items) => format!("a list of {} items", items.len()),
            Value::Mapping(_) => "a mapping".to_string(),
        }
    }
}

/// A syntax problem, with where it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeError {
    pub origin: Origin,
    pub message: String,
}

impl fmt::Display for TreeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.origin, self.message)
    }
}

enum Open {
    Sequence(Vec<Node>, Origin),
    Mapping(
        Vec<(String, Origin, Node)>,
        Origin,
        Option<(String, Origin)>,
    ),
}

struct Builder<'o> {
    stack: Vec<Open>,
    root: Option<Node>,
    error: Option<TreeError>,
    origin_of: &'o dyn Fn(Marker) -> Origin,
}

impl Builder<'_> {
    fn push_node(&mut self, node: Node) {
        match self.stack.last_mut() {
            None => {
                if self.root.is_none() {
                    self.root = Some(node);
                }
            }
            Some(Open::Sequence(items, _)) => items.push(node),
            Some(Open::Mapping(entries, _, pending)) => match pending.take() {
                None => match node.value {
                    Value::Scalar { text, .. } => {
                        if entries.iter().any(|(k, _, _)| *k == text) {
                            self.error.get_or_insert(TreeError {
                                origin: node.origin,
                                message: format!("duplicate key `{text}`; keep only one"),
                            });
                        } else {
                            *pending = Some((text, node.origin));
                        }
                    }
                    _ => {
                        self.error.get_or_insert(TreeError {
                            origin: node.origin,
                            message: "mapping keys must be plain names".into(),
                        });
                    }
                },
                Some((key, key_origin)) => entries.push((key, key_origin, node)),
            },
        }
    }
}

impl MarkedEventReceiver for Builder<'_> {
    fn on_event(&mut self, event: Event, mark: Marker) {
        if self.error.is_some() {
            return;
        }
        let origin = (self.origin_of)(mark);
        match event {
            Event::Scalar(text, style, _, _) => {
                let quoted = !matches!(style, TScalarStyle::Plain);
                self.push_node(Node {
                    value: Value::Scalar { text, quoted },
                    origin,
                });
            }
            Event::SequenceStart(..) => self.stack.push(Open::Sequence(Vec::new(), origin)),
            Event::MappingStart(..) => self.stack.push(Open::Mapping(Vec::new(), origin, None)),
            Event::SequenceEnd | Event::MappingEnd => {
                let node = match self.stack.pop() {
                    Some(Open::Sequence(items, origin)) => Node {
                        value: Value::Sequence(items),
                        origin,
                    },
                    Some(Open::Mapping(entries, origin, _)) => Node {
                        // the parser marks a block mapping after its first key: point at that key
                        origin: match (&origin, entries.first()) {
                            (Origin::File { .. }, Some((_, key_origin, _))) => key_origin.clone(),
                            _ => origin,
                        },
                        value: Value::Mapping(entries),
                    },
                    None => return,
                };
                self.push_node(node);
            }
            Event::Alias(_) => {
                self.error = Some(TreeError {
                    origin,
                    message: "aliases (`*name`) are not supported; write the value out".into(),
                })
            }
            _ => {}
        }
    }
}

fn parse_with(
    text: &str,
    origin_of: &dyn Fn(Marker) -> Origin,
    start: Origin,
) -> Result<Node, TreeError> {
    let mut builder = Builder {
        stack: Vec::new(),
        root: None,
        error: None,
        origin_of,
    };
    Parser::new_from_str(text)
        .load(&mut builder, false)
        .map_err(|e| TreeError {
            origin: origin_of(*e.marker()),
            message: format!("invalid YAML: {}", e.info()),
        })?;
    if let Some(error) = builder.error {
        return Err(error);
    }
    Ok(builder.root.unwrap_or(Node {
        value: Value::Scalar {
            text: String::new(),
            quoted: false,
        },
        origin: start,
    }))
}

/// Parses an experiment file.
pub fn parse_document(text: &str) -> Result<Node, TreeError> {
    parse_with(
        text,
        &|m: Marker| Origin::File {
            line: m.line(),
            column: m.col() + 1,
        },
        Origin::File { line: 1, column: 1 },
    )
}

/// Applies one `--set key=value` override: `key` is a dotted path (mapping
/// keys, or list indices from 0), `value` is parsed as YAML (`80`, `0.01`,
/// `[0.1, 0.2, 0.3]`, `{method: rk4, substeps: 2}`). Missing mapping keys are
/// created, so an override may also add an optional field.
pub fn apply_override(root: &mut Node, argument: &str) -> Result<(), String> {
    let Some((key, value_text)) = argument.split_once('=') else {
        return Err("expected `key=value`, e.g. `pso.w_u=0.01`".into());
    };
    let path: Vec<&str> = key.trim().split('.').collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(format!("`{key}` is not a dotted field path like `pso.w_u`"));
    }
    let origin = Origin::Override {
        argument: argument.to_string(),
    };
    let value =
        parse_with(value_text, &|_| origin.clone(), origin.clone()).map_err(|e| e.message)?;
    let mut node = root;
    for (depth, segment) in path.iter().enumerate() {
        let so_far = path[..=depth].join(".");
        let last = depth + 1 == path.len();
        if node.is_null() {
            node.value = Value::Mapping(Vec::new());
        }
        node = match &mut node.value {
            Value::Mapping(entries) => {
                let index = match entries.iter().position(|(k, _, _)| k == segment) {
                    Some(index) => index,
                    None => {
                        let empty = Node {
                            value: Value::Mapping(Vec::new()),
                            origin: origin.clone(),
                        };
                        entries.push((segment.to_string(), origin.clone(), empty));
                        entries.len() - 1
                    }
                };
                &mut entries[index].2
            }
            Value::Sequence(items) => {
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
            Value::Scalar { .. } => {
                let parent = path[..depth].join(".");
                return Err(format!(
                    "`{so_far}`: `{parent}` is a single value, not a mapping or list"
                ));
            }
        };
        if last {
            *node = value;
            return Ok(());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_remember_lines_and_columns() {
        let root = parse_document("a: 1\nb:\n  - x\n  - {c: 2}\n").unwrap();
        let Value::Mapping(entries) = &root.value else {
            panic!()
        };
        assert_eq!(entries[0].0, "a");
        assert_eq!(entries[0].2.origin, Origin::File { line: 1, column: 4 });
        let Value::Sequence(items) = &entries[1].2.value else {
            panic!()
        };
        assert_eq!(items[1].origin, Origin::File { line: 4, column: 6 }); // its first key
    }

    #[test]
    fn duplicate_keys_and_aliases_are_refused() {
        let e = parse_document("a: 1\na: 2\n").unwrap_err();
        assert_eq!(e.origin, Origin::File { line: 2, column: 1 });
        assert!(e.message.contains("duplicate key `a`"));
        assert!(parse_document("a: &x 1\nb: *x\n")
            .unwrap_err()
            .message
            .contains("aliases"));
        let e = parse_document("a: [1, 2\n").unwrap_err();
        assert!(e.message.starts_with("invalid YAML"), "{}", e.message);
    }

    #[test]
    fn overrides_replace_create_and_index() {
        let mut root = parse_document("pso:\n  w_u: 0.001\ncases:\n  - name: a\n").unwrap();
        apply_override(&mut root, "pso.w_u=0.01").unwrap();
        apply_override(&mut root, "trials=80").unwrap();
        apply_override(&mut root, "cases.0.name=b").unwrap();
        apply_override(&mut root, "uncertainty.payload.mass=0.5").unwrap();
        let expected = parse_document(
            "pso:\n  w_u: 0.01\ncases:\n  - name: b\ntrials: 80\nuncertainty:\n  payload:\n    mass: 0.5\n",
        )
        .unwrap();
        fn strip(n: &Node) -> String {
            match &n.value {
                Value::Scalar { text, .. } => text.clone(),
                Value::Sequence(items) => format!(
                    "[{}]",
                    items.iter().map(strip).collect::<Vec<_>>().join(",")
                ),
                Value::Mapping(e) => format!(
                    "{{{}}}",
                    e.iter()
                        .map(|(k, _, v)| format!("{k}:{}", strip(v)))
                        .collect::<Vec<_>>()
                        .join(",")
                ),
            }
        }
        assert_eq!(strip(&root), strip(&expected));
        assert!(apply_override(&mut root, "cases.3.name=x")
            .unwrap_err()
            .contains("the list has 1 items"));
        assert!(apply_override(&mut root, "trials.x=1")
            .unwrap_err()
            .contains("`trials` is a single value"));
        assert!(apply_override(&mut root, "trials")
            .unwrap_err()
            .contains("key=value"));
        assert!(apply_override(&mut root, "a..b=1")
            .unwrap_err()
            .contains("dotted field path"));
    }
}
