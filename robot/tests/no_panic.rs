//! The loader never panics, whatever the text: arbitrary text, YAML-like token soup, and random byte edits of the
//! shipped robots. Whatever it returns is well formed: a robot that survives the writer
//! round trip, or diagnostics with 1-based positions.

use std::path::Path;

use proptest::prelude::*;

use robot::load::load_robot_str;
use robot::write::robot_to_yaml;

const SHIPPED: &[&str] = &[
    include_str!("../../robots/paper_arm.yaml"),
    include_str!("../../robots/paper_arm_no_armature.yaml"),
    include_str!("../../robots/planar_2link.yaml"),
    include_str!("../../robots/scara_rrp.yaml"),
    include_str!("../../robots/puma560.yaml"),
    include_str!("../../model-gen/benches/fixtures/arm7.yaml"),
];

const TOKENS: &[&str] = &[
    "name",
    "gravity",
    "links",
    "joint",
    "type",
    "revolute",
    "prismatic",
    "axis",
    "origin",
    "limits",
    "lower",
    "upper",
    "body",
    "mass",
    "com",
    "inertia",
    "xx",
    "yy",
    "zz",
    "xy",
    "frustum",
    "direction",
    "length",
    "base_radius",
    "tip_radius",
    "density",
    "armature",
    ": ",
    ":",
    "- ",
    "-",
    "[",
    "]",
    "{",
    "}",
    ", ",
    "\n",
    "\n  ",
    "\n    ",
    "  ",
    "\t",
    "#",
    "&a ",
    "*a",
    "&b ",
    "*b",
    "!!float ",
    "!!str ",
    "!x ",
    "? ",
    "|\n",
    ">\n",
    "---\n",
    "...\n",
    "\"",
    "'",
    "\\",
    "0",
    "1",
    "-1",
    "0.5",
    "1e308",
    "-1e-320",
    ".nan",
    ".inf",
    "-.inf",
    "~",
    "null",
    "true",
    "0x1F",
    "paper_arm",
    "link1",
    "%YAML 1.2\n",
    "\u{feff}",
    "é",
    "\r\n",
];

fn check(text: &str) -> Result<(), TestCaseError> {
    let path = Path::new("fuzz.yaml");
    match load_robot_str(text, path) {
        Ok(robot) => {
            // A robot that loads survives the writer.
            let again = load_robot_str(&robot_to_yaml(&robot), path);
            prop_assert_eq!(again.as_ref().ok(), Some(&robot));
        }
        Err(err) => {
            prop_assert!(!err.is_empty());
            for d in err.diagnostics() {
                prop_assert!(d.line().is_some_and(|l| l >= 1), "{}", d);
                prop_assert!(d.column().is_some_and(|c| c >= 1), "{}", d);
                prop_assert!(!d.message().is_empty());
            }
            let _ = err.to_string();
        }
    }
    Ok(())
}

fn mutate(text: &str, edits: &[(usize, u8, u8)]) -> String {
    const BYTES: &[u8] = b" \n\t:-[]{},#&*!|>'\"0123456789.eE+abxyz_\\\x00\xff";
    let mut bytes = text.as_bytes().to_vec();
    for &(at, op, b) in edits {
        let b = BYTES[b as usize % BYTES.len()];
        if bytes.is_empty() {
            bytes.push(b);
            continue;
        }
        let i = at % bytes.len();
        match op % 4 {
            0 => bytes[i] = b,
            1 => bytes.insert(i, b),
            2 => {
                bytes.remove(i);
            }
            _ => {
                // Duplicate or drop a whole line-sized chunk.
                let end = (i + 1 + at % 40).min(bytes.len());
                let chunk: Vec<u8> = bytes[i..end].to_vec();
                if b.is_multiple_of(2) {
                    bytes.splice(i..i, chunk);
                } else {
                    bytes.drain(i..end);
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        check(&text)?;
    }

    #[test]
    fn yaml_like_token_soup_never_panics(tokens in prop::collection::vec(prop::sample::select(TOKENS), 0..120)) {
        check(&tokens.concat())?;
    }

    #[test]
    fn mutated_shipped_robots_never_panic(
        which in 0..SHIPPED.len(),
        edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..12),
    ) {
        check(&mutate(SHIPPED[which], &edits))?;
    }
}

#[test]
fn pathological_inputs_are_refused_cleanly() {
    let path = Path::new("p.yaml");
    for text in [
        String::new(),
        "\u{feff}".to_owned(),
        "[".repeat(10_000),
        "{".repeat(300),
        "- ".repeat(5_000),
        "a: &a [1]\n".to_owned() + &"b: *a\n".repeat(10),
        "name: x\n".repeat(3),
        "\0\0\0".to_owned(),
        "name: paper_arm\nlinks: *nowhere\n".to_owned(),
        "? [a, b]\n: 1\n".to_owned(),
        format!("name: {}\n", "a".repeat(100_000)),
    ] {
        let err = load_robot_str(&text, path).unwrap_err();
        assert!(!err.is_empty());
    }
}
