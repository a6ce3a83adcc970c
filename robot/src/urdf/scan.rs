//! A structural pre-pass over the URDF XML with `quick-xml`.
//!
//! `urdf-rs` reads the values but keeps no source positions, fills in defaults
//! for missing elements (a link without `<inertial>` reads as mass 0, a joint
//! without `<limit>` as limits 0) and drops elements it does not model
//! (`<transmission>`). This pass records, for every top-level `<link>`,
//! `<joint>` and `<transmission>`, where it starts and which of the children
//! and attributes the conversion cares about are actually written.

use super::error::{problem, PositionCursor};
use crate::diagnostic::{Diagnostic, SourcePos};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

#[derive(Clone, Debug, Default)]
pub struct ScannedLink {
    pub name: Option<String>,
    pub at: Option<SourcePos>,
    pub inertial: Option<SourcePos>,
}

/// Which attributes a `<limit>` element writes.
#[derive(Clone, Debug, Default)]
pub struct ScannedLimit {
    pub at: Option<SourcePos>,
    pub lower: bool,
    pub upper: bool,
    pub velocity: bool,
    pub effort: bool,
}

#[derive(Clone, Debug, Default)]
pub struct ScannedJoint {
    pub name: Option<String>,
    pub at: Option<SourcePos>,
    pub kind: Option<String>,
    pub parent: Option<String>,
    pub child: Option<String>,
    pub axis: Option<SourcePos>,
    pub limit: Option<ScannedLimit>,
    pub mimic: Option<SourcePos>,
}

/// A value written as `<tag value="..."/>`.
#[derive(Clone, Debug)]
pub struct ScannedValue {
    pub text: String,
    pub at: Option<SourcePos>,
}

/// One `<actuator>` of a `<transmission>`, with Drake's rotor-inertia extension
/// (`<drake:rotor_inertia value=.../>`, `<drake:gear_ratio value=.../>`).
#[derive(Clone, Debug, Default)]
pub struct ScannedActuator {
    pub rotor_inertia: Option<ScannedValue>,
    pub gear_ratio: Option<ScannedValue>,
}

#[derive(Clone, Debug, Default)]
pub struct ScannedTransmission {
    pub name: String,
    pub at: Option<SourcePos>,
    pub joints: Vec<String>,
    pub actuators: Vec<ScannedActuator>,
}

#[derive(Clone, Debug, Default)]
pub struct ScannedDocument {
    pub robot_name: Option<String>,
    pub links: Vec<ScannedLink>,
    pub joints: Vec<ScannedJoint>,
    pub transmissions: Vec<ScannedTransmission>,
    /// `<rodilc:gravity xyz="..."/>`, rodilc's extension for the gravity vector.
    pub gravity: Option<ScannedValue>,
    /// First `xacro:` element, if the file is an unexpanded xacro file.
    pub xacro: Option<(String, Option<SourcePos>)>,
}

fn attribute(e: &BytesStart<'_>, name: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == name.as_bytes())
        .map(|a| {
            a.unescape_value()
                .map(|v| v.into_owned())
                .unwrap_or_else(|_| String::from_utf8_lossy(&a.value).into_owned())
        })
}

fn has_attribute(e: &BytesStart<'_>, name: &str) -> bool {
    e.attributes()
        .flatten()
        .any(|a| a.key.as_ref() == name.as_bytes())
}

/// Scans `text`; fails with the position of malformed XML.
#[allow(clippy::result_large_err)] // one diagnostic, on the rare error path
pub fn scan(text: &str) -> Result<ScannedDocument, Diagnostic> {
    let mut reader = Reader::from_str(text);
    let mut scanner = Scanner::default();
    let mut positions = PositionCursor::new(text);
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let at = positions.position(reader.error_position() as usize);
            problem(
                Some(at),
                "xml",
                format!("malformed XML: {e}; fix the XML syntax"),
            )
        })?;
        let (element, is_start) = match &event {
            Event::Start(e) => (e, true),
            Event::Empty(e) => (e, false),
            Event::End(_) => {
                scanner.stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let at = positions.position(element_start(text, before));
        scanner.element(element, is_start, at)?;
    }
    scanner.finish()
}

/// The byte offset where the element read after byte offset `before` starts: the
/// first `<` after the previous event.
fn element_start(text: &str, before: usize) -> usize {
    text.get(before..)
        .and_then(|rest| rest.find('<'))
        .map_or(before, |p| before + p)
}

/// Deepest nesting of XML elements accepted (a URDF needs 5; deeper documents would
/// exhaust the stack of the recursive URDF reader).
pub const MAX_DEPTH: usize = 64;

/// The state of a scan: the document so far and the open elements.
#[derive(Default)]
struct Scanner {
    doc: ScannedDocument,
    /// Names of the open elements, outermost first.
    stack: Vec<String>,
    root_seen: bool,
}

impl Scanner {
    /// Records what the conversion needs from `element`, which starts at
    /// `location`; `is_start` if it has content (an end event follows).
    #[allow(clippy::result_large_err)] // one diagnostic, on the rare error path
    fn element(
        &mut self,
        element: &BytesStart<'_>,
        is_start: bool,
        location: SourcePos,
    ) -> Result<(), Diagnostic> {
        let at = Some(location);
        let name = String::from_utf8_lossy(element.name().as_ref()).into_owned();
        if name.starts_with("xacro:") && self.doc.xacro.is_none() {
            self.doc.xacro = Some((name.clone(), at));
        }
        let depth = self.stack.len();
        let parent = self.stack.last().map(String::as_str);
        match (depth, parent, name.as_str()) {
            (0, _, root) => self.root(root, element, at)?,
            (1, _, top) => self.top_level(top, element, at),
            (2, Some("link"), "inertial") => {
                if let Some(link) = self.doc.links.last_mut() {
                    link.inertial.get_or_insert(location);
                }
            }
            (2, Some("joint"), child) => self.joint_child(child, element, at),
            (2, Some("transmission"), child) => self.transmission_child(child, element),
            (3, Some("actuator"), tag @ ("drake:rotor_inertia" | "drake:gear_ratio")) => {
                self.actuator_value(tag, element, at)
            }
            _ => {}
        }
        if is_start {
            if self.stack.len() >= MAX_DEPTH {
                return Err(problem(
                    at,
                    format!("<{name}>"),
                    format!("elements are nested more than {MAX_DEPTH} levels deep; a URDF nests 5, check the file"),
                ));
            }
            self.stack.push(name);
        }
        Ok(())
    }

    /// The root element: there must be one, and it must be `<robot>`.
    #[allow(clippy::result_large_err)] // one diagnostic, on the rare error path
    fn root(
        &mut self,
        root: &str,
        element: &BytesStart<'_>,
        at: Option<SourcePos>,
    ) -> Result<(), Diagnostic> {
        if self.root_seen {
            return Err(problem(
                at,
                "xml",
                "more than one root element; a URDF has one <robot>",
            ));
        }
        self.root_seen = true;
        if root != "robot" {
            return Err(problem(
                at,
                format!("<{root}>"),
                "the root element must be <robot>; is this a URDF file?",
            ));
        }
        self.doc.robot_name = attribute(element, "name");
        Ok(())
    }

    /// A child of `<robot>`: a link, a joint, a transmission or rodilc's gravity.
    fn top_level(&mut self, name: &str, element: &BytesStart<'_>, at: Option<SourcePos>) {
        let doc = &mut self.doc;
        match name {
            "link" => doc.links.push(ScannedLink {
                name: attribute(element, "name"),
                at,
                inertial: None,
            }),
            "joint" => doc.joints.push(ScannedJoint {
                name: attribute(element, "name"),
                at,
                kind: attribute(element, "type"),
                ..ScannedJoint::default()
            }),
            "transmission" => doc.transmissions.push(ScannedTransmission {
                name: attribute(element, "name").unwrap_or_default(),
                at,
                ..ScannedTransmission::default()
            }),
            "rodilc:gravity" => {
                doc.gravity = Some(ScannedValue {
                    text: attribute(element, "xyz").unwrap_or_default(),
                    at,
                })
            }
            _ => {}
        }
    }

    /// A child of the last `<joint>`: its parent, child, axis, mimic or limit.
    fn joint_child(&mut self, child: &str, element: &BytesStart<'_>, at: Option<SourcePos>) {
        let Some(joint) = self.doc.joints.last_mut() else {
            return;
        };
        match child {
            "parent" => joint.parent = attribute(element, "link"),
            "child" => joint.child = attribute(element, "link"),
            "axis" => joint.axis = at,
            "mimic" => joint.mimic = at,
            "limit" => {
                joint.limit = Some(ScannedLimit {
                    at,
                    lower: has_attribute(element, "lower"),
                    upper: has_attribute(element, "upper"),
                    velocity: has_attribute(element, "velocity"),
                    effort: has_attribute(element, "effort"),
                })
            }
            _ => {}
        }
    }

    /// A child of the last `<transmission>`: a joint it names or an actuator.
    fn transmission_child(&mut self, child: &str, element: &BytesStart<'_>) {
        match child {
            "joint" => {
                if let (Some(t), Some(joint)) = (
                    self.doc.transmissions.last_mut(),
                    attribute(element, "name"),
                ) {
                    t.joints.push(joint);
                }
            }
            "actuator" => {
                if let Some(t) = self.doc.transmissions.last_mut() {
                    t.actuators.push(ScannedActuator::default());
                }
            }
            _ => {}
        }
    }

    /// Drake's `<drake:rotor_inertia>` or `<drake:gear_ratio>` (`tag`) in the
    /// last actuator of the last transmission.
    fn actuator_value(&mut self, tag: &str, element: &BytesStart<'_>, at: Option<SourcePos>) {
        let in_transmission = self.stack.get(1).map(String::as_str) == Some("transmission");
        if let (true, Some(a)) = (
            in_transmission,
            self.doc
                .transmissions
                .last_mut()
                .and_then(|t| t.actuators.last_mut()),
        ) {
            let value = ScannedValue {
                text: attribute(element, "value").unwrap_or_default(),
                at,
            };
            if tag == "drake:rotor_inertia" {
                a.rotor_inertia = Some(value);
            } else {
                a.gear_ratio = Some(value);
            }
        }
    }

    /// The scanned document; an error if there was no root element.
    #[allow(clippy::result_large_err)] // one diagnostic, on the rare error path
    fn finish(self) -> Result<ScannedDocument, Diagnostic> {
        if !self.root_seen {
            return Err(problem(
                None,
                "xml",
                "the file has no <robot> element; is this a URDF file?",
            ));
        }
        Ok(self.doc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_positions_and_presence() {
        let text = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial><mass value="1"/></inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/>
    <limit lower="-1" velocity="2"/>
  </joint>
  <transmission name="t">
    <joint name="j"/>
    <actuator name="m"><drake:rotor_inertia value="0.5"/></actuator>
  </transmission>
</robot>"#;
        let doc = scan(text).unwrap();
        assert_eq!(doc.robot_name.as_deref(), Some("r"));
        assert_eq!(doc.links.len(), 2);
        assert_eq!(doc.links[0].at, Some(SourcePos::new(3, 3)));
        assert!(doc.links[0].inertial.is_none());
        assert_eq!(doc.links[1].inertial, Some(SourcePos::new(5, 5)));
        let j = &doc.joints[0];
        assert_eq!(j.kind.as_deref(), Some("revolute"));
        assert_eq!(
            (j.parent.as_deref(), j.child.as_deref()),
            (Some("a"), Some("b"))
        );
        let l = j.limit.as_ref().unwrap();
        assert!(l.lower && !l.upper && l.velocity && !l.effort);
        assert_eq!(doc.transmissions.len(), 1);
        assert_eq!(doc.transmissions[0].joints, ["j"]);
        let actuator = &doc.transmissions[0].actuators[0];
        assert_eq!(actuator.rotor_inertia.as_ref().unwrap().text, "0.5");
        let at = actuator.rotor_inertia.as_ref().unwrap().at;
        assert_eq!(
            at,
            Some(SourcePos {
                line: 13,
                column: 24
            })
        );
    }

    #[test]
    fn malformed_xml_reports_a_position() {
        let err = scan("<robot name=\"r\">\n  <link name=\"a\">\n</robot>").unwrap_err();
        assert!(err.message.starts_with("malformed XML"), "{err:?}");
        assert!(err.pos().is_some());
    }

    #[test]
    fn the_root_must_be_robot() {
        let err = scan("<sdf version=\"1.6\"><model/></sdf>").unwrap_err();
        assert_eq!(err.field_path, "<sdf>");
        assert!(err.message.contains("must be <robot>"));
    }
}
