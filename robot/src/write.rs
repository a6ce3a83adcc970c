//! Robot writer: [`Robot`] → robot YAML in the format of `robots/README.md`
//! (used by the URDF importer).
//!
//! The output loads back into the same robot to the bit:
//! `load_robot_str(&robot_to_yaml(&r), &r.source) == r`. To get there:
//! - numbers are printed with Rust's shortest round-trip form (`{:?}`: `0.1`, `-9.81`,
//!   `1e-7`), which the loader parses back exactly;
//! - axes and directions are already unit vectors, which the loader keeps unchanged;
//! - a link whose shape is a frustum is written as `frustum` (with its `mass`) when
//!   recomputing the body from the frustum gives exactly the stored body (always the
//!   case for a robot loaded from a file, since the loader computes it the same way); the
//!   derived body follows as a comment for the reader. Otherwise the link gets an
//!   explicit `body`, and the shape survives only as a comment (it is not data then);
//! - a body's inertia is written as `{ xx, yy, zz, xy, xz, yz }` from the upper
//!   triangle of the (symmetric) tensor;
//! - `armature` is written when it is not `0.0`, `origin` always, `limits` when any
//!   limit is set (only the limits that are set).

use std::fmt::Write as _;

use crate::canonical::DEFAULT_SNAP_TOLERANCE;
use crate::model::{Body, Link, Robot, Shape};
use crate::shapes::Frustum;
use crate::yaml::{fmt_number, parse_core_number};

/// Writes `robot` as robot YAML.
pub fn robot_to_yaml(robot: &Robot) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# robot file written by model-gen from {}",
        comment_text(&robot.source.display().to_string())
    );
    let _ = writeln!(out, "name: {}", yaml_string(&robot.name));
    let _ = writeln!(out, "gravity: {}", vec3(&robot.gravity));
    if robot.snap_tolerance != DEFAULT_SNAP_TOLERANCE {
        let _ = writeln!(out, "snap_tolerance: {}", fmt_number(robot.snap_tolerance));
    }
    let _ = writeln!(out, "links:");
    for link in &robot.links {
        write_link(&mut out, link);
    }
    out
}

fn write_link(out: &mut String, link: &Link) {
    let j = &link.joint;
    let _ = writeln!(out, "  - name: {}", yaml_string(&link.name));
    let _ = writeln!(out, "    joint:");
    let _ = writeln!(out, "      type: {}", j.kind.as_str());
    let _ = writeln!(out, "      axis: {}", vec3(&j.axis));
    let _ = writeln!(out, "      origin: {}", vec3(&j.origin));
    let limits: Vec<String> = [
        ("lower", j.limits.lower),
        ("upper", j.limits.upper),
        ("velocity", j.limits.velocity),
        ("effort", j.limits.effort),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.map(|v| format!("{k}: {}", num(v))))
    .collect();
    if !limits.is_empty() {
        let _ = writeln!(out, "      limits: {{ {} }}", limits.join(", "));
    }
    if link.armature.to_bits() != 0.0_f64.to_bits() {
        let _ = writeln!(out, "    armature: {}", num(link.armature));
    }
    match &link.shape {
        Some(shape) if frustum_reproduces(shape, &link.body) => {
            let f = Frustum::from_shape(shape);
            let _ = writeln!(out, "    frustum:");
            let _ = writeln!(out, "      direction: {}", vec3(&f.direction));
            let _ = writeln!(out, "      length: {}", num(f.length));
            let _ = writeln!(out, "      base_radius: {}", num(f.base_radius));
            let _ = writeln!(out, "      tip_radius: {}", num(f.tip_radius));
            let _ = writeln!(out, "      mass: {}", num(link.body.mass));
            let _ = writeln!(
                out,
                "    # derived body: com {}, inertia {}",
                vec3(&link.body.com),
                inertia(&link.body.inertia)
            );
        }
        other => {
            let b = &link.body;
            let _ = writeln!(out, "    body:");
            let _ = writeln!(out, "      mass: {}", num(b.mass));
            let _ = writeln!(out, "      com: {}", vec3(&b.com));
            let _ = writeln!(out, "      inertia: {}", inertia(&b.inertia));
            if let Some(Shape::Frustum {
                direction,
                length,
                base_radius,
                tip_radius,
            }) = other
            {
                let _ = writeln!(
                    out,
                    "    # shape (not reproducing the body exactly, kept as a note): frustum {{ direction: {}, length: {}, base_radius: {}, tip_radius: {} }}",
                    vec3(direction),
                    num(*length),
                    num(*base_radius),
                    num(*tip_radius)
                );
            }
        }
    }
}

/// Whether loading the frustum with `mass: body.mass` gives `body` to the bit.
fn frustum_reproduces(shape: &Shape, body: &Body) -> bool {
    let again = Frustum::from_shape(shape).body(body.mass);
    let bits = |b: &Body| {
        let mut v = vec![b.mass.to_bits()];
        v.extend(b.com.iter().map(|x| x.to_bits()));
        v.extend(b.inertia.iter().flatten().map(|x| x.to_bits()));
        v
    };
    bits(&again) == bits(body)
}

fn num(x: f64) -> String {
    fmt_number(x)
}

fn vec3(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn inertia(j: &[[f64; 3]; 3]) -> String {
    format!(
        "{{ xx: {}, yy: {}, zz: {}, xy: {}, xz: {}, yz: {} }}",
        num(j[0][0]),
        num(j[1][1]),
        num(j[2][2]),
        num(j[0][1]),
        num(j[0][2]),
        num(j[1][2])
    )
}

fn comment_text(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// A YAML scalar that reads back as the string `s`: plain when that is unambiguous,
/// double-quoted with escapes otherwise.
pub fn yaml_string(s: &str) -> String {
    let plain_chars = !s.is_empty()
        && s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    let special = matches!(
        s,
        "null" | "Null" | "NULL" | "true" | "True" | "TRUE" | "false" | "False" | "FALSE"
    ) || parse_core_number(s).is_some();
    if plain_chars && !special {
        return s.to_owned();
    }
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::yaml::{parse_yaml, NodeKind, ScalarValue};

    #[test]
    fn strings_read_back_unchanged() {
        for s in [
            "link1",
            "true",
            "1.5",
            "null",
            "a: b",
            "# not a comment",
            "quote\"d",
            "back\\slash",
            "tab\there",
            "new\nline",
            "\u{7}bell",
            "ünï cödé",
            "- dash",
            "",
            " padded ",
            "*alias",
            "&anchor",
            "[x]",
            "{y}",
        ] {
            let text = format!("k: {}\n", yaml_string(s));
            let docs = parse_yaml(&text).unwrap_or_else(|e| panic!("{s:?}: {e:?}"));
            let NodeKind::Map(entries) = &docs[0].kind else {
                panic!("{s:?}")
            };
            let NodeKind::Scalar(sc) = &entries[0].value.kind else {
                panic!("{s:?}")
            };
            assert_eq!(sc.value, ScalarValue::String, "{s:?}");
            assert_eq!(sc.text, s);
        }
    }
}
