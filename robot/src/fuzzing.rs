//! Bodies of the fuzz targets of `fuzz/` that need only this crate, and the checks
//! and replay shared with the targets of `model-gen` and `runtime`.
//!
//! Each target is one function of the input bytes, called both by the libFuzzer
//! target of the same name (`fuzz/fuzz_targets/`) and by the replay test, which feeds
//! it every committed file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/`
//! on the stable toolchain. A target panics exactly when it finds a bug: a panic in
//! the library, or a broken promise (a diagnostic that is not lowercase, a written
//! robot that does not load back).
//!
//! Compiled with the `fuzzing` feature (and in this crate's own tests).

use std::path::{Path, PathBuf};

use crate::diagnostic::Diagnostic;
use crate::load::load_robot_str;
use crate::model::Robot;
use crate::urdf::export::robot_to_urdf;
use crate::urdf::{import_urdf_str, ImportOptions, UrdfError};

/// Checks the style every message and help line promises: not empty, not starting
/// with a capitalised word, no trailing period.
pub fn check_diagnostic(d: &Diagnostic) {
    check_sentence(&d.message, d);
    if let Some(help) = &d.help {
        check_sentence(help, d);
    }
    // rendering never panics
    let _ = d.to_string();
}

fn check_sentence(text: &str, d: &Diagnostic) {
    assert!(!text.trim().is_empty(), "empty message or help: {d:?}");
    let mut chars = text.chars();
    let capitalised = matches!(
        (chars.next(), chars.next()),
        (Some(a), Some(b)) if a.is_uppercase() && b.is_lowercase()
    );
    assert!(!capitalised, "message or help starts capitalised: {d}");
    assert!(
        !text.ends_with('.'),
        "message or help ends with a period: {d}"
    );
}

/// A diagnostic of a file problem that has a position: both parts known and 1-based.
pub fn check_file_position(d: &Diagnostic) {
    assert!(
        d.line().is_some_and(|l| l >= 1) && d.column().is_some_and(|c| c >= 1),
        "no line and column: {d}"
    );
}

/// Where the replay test finds the committed inputs of `target`: its corpus and its
/// regressions.
pub fn input_dirs(target: &str) -> [PathBuf; 2] {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    [
        fuzz.join("corpus").join(target),
        fuzz.join("regressions").join(target),
    ]
}

/// Feeds every committed input of `target` to `body`; panics naming every input
/// that made it panic, or when there is no input at all.
pub fn replay(target: &str, body: fn(&[u8])) {
    let mut files: Vec<PathBuf> = input_dirs(target)
        .iter()
        .filter_map(|dir| std::fs::read_dir(dir).ok())
        .flatten()
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.is_file() && !is_readme(path))
        .collect();
    files.sort();
    assert!(
        !files.is_empty(),
        "no committed inputs for fuzz target {target}"
    );
    let failed: Vec<String> = files
        .iter()
        .filter(|path| {
            let data = std::fs::read(path).unwrap();
            std::panic::catch_unwind(|| body(&data)).is_err()
        })
        .map(|path| path.display().to_string())
        .collect();
    assert!(
        failed.is_empty(),
        "{} of {} inputs of {target} fail: {failed:?}",
        failed.len(),
        files.len()
    );
}

fn is_readme(path: &Path) -> bool {
    path.file_name().is_some_and(|n| n == "README.md")
}

/// The URDF target's import options, from the first three bytes: byte 0 picks
/// whether a base, a tip, a name and a gravity are given; bytes 1 and 2 pick the
/// base and the tip among the links the file declares (or a link it lacks).
fn urdf_options(header: &[u8], text: &str) -> ImportOptions {
    let byte = |i: usize| header.get(i).copied().unwrap_or(0);
    let links: Vec<String> = urdf_rs::read_from_string(text)
        .map(|urdf| urdf.links.into_iter().map(|l| l.name).collect())
        .unwrap_or_default();
    let pick = |selector: u8| match links.len() {
        0 => "missing_link".to_string(),
        n => links
            .get(selector as usize % (n + 1))
            .cloned()
            .unwrap_or_else(|| "missing_link".to_string()),
    };
    let flags = byte(0);
    ImportOptions {
        base: (flags & 1 != 0).then(|| pick(byte(1))),
        tip: (flags & 2 != 0).then(|| pick(byte(2))),
        name: (flags & 4 != 0)
            .then(|| ["fuzz_arm", "Fuzz-Arm", "", "type"][(flags >> 4 & 3) as usize].to_string()),
        gravity: (flags & 8 != 0).then_some([0.0, -9.81, 0.0]),
    }
}

/// Fuzz target `urdf_import`: three header bytes (see [`urdf_options`]), then URDF
/// text. An import that succeeds writes a robot file that loads back into the same
/// robot, and exports a URDF that imports again; one that fails has well-formed
/// diagnostics.
pub fn urdf_import(data: &[u8]) {
    let (header, body) = data.split_at(data.len().min(3));
    let text = String::from_utf8_lossy(body);
    let path = Path::new("fuzz.urdf");
    let options = urdf_options(header, &text);
    match import_urdf_str(&text, path, &options) {
        Ok(imported) => {
            let yaml = imported.to_yaml();
            match load_robot_str(&yaml, path) {
                Ok(robot) => assert_eq!(robot, imported.robot, "written robot differs:\n{yaml}"),
                Err(e) => panic!("the written robot file does not load: {e}\n{yaml}"),
            }
            check_export(&imported.robot);
        }
        Err(UrdfError::Invalid { problems, .. }) => {
            assert!(!problems.is_empty(), "an invalid urdf without problems");
            problems.iter().for_each(check_diagnostic);
        }
        Err(e @ UrdfError::Read { .. }) => panic!("reading text cannot fail: {e}"),
    }
}

/// The robot exported to URDF (`rodilc export-urdf`) imports again, with the same
/// name, links and joint kinds.
fn check_export(robot: &Robot) {
    let urdf = robot_to_urdf(robot);
    let back = import_urdf_str(&urdf, Path::new("exported.urdf"), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("the exported urdf does not import: {e}\n{urdf}"))
        .robot;
    let outline = |r: &Robot| {
        let links: Vec<_> = r
            .links
            .iter()
            .map(|l| (l.name.clone(), l.joint.kind))
            .collect();
        (r.name.clone(), links)
    };
    assert_eq!(outline(&back), outline(robot), "exported:\n{urdf}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_urdf_inputs_replay_without_a_failure() {
        replay("urdf_import", urdf_import);
    }

    #[test]
    fn the_style_check_refuses_capitals_and_periods() {
        let d = |m: &str| Diagnostic::file_level(Path::new("f"), m);
        check_diagnostic(&d("URDF has no link"));
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d("Bad thing"))).is_err());
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d("bad thing."))).is_err());
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d(" "))).is_err());
    }
}
