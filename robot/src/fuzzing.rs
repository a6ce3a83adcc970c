//! The fuzz targets of `fuzz/`: the checks and the replay they share, and (with the
//! `fuzzing` feature, and in this crate's tests) the body of `urdf_import`.
//!
//! Each target is one function of the input bytes, called both by the libFuzzer
//! target of the same name (`fuzz/fuzz_targets/`) and by the replay test, which feeds
//! it every committed file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/`
//! on the stable toolchain. A target panics exactly when it finds a bug: a panic in
//! the library, or a broken promise (a diagnostic that is not lowercase, a written
//! robot that does not load back). The other bodies are `model_gen::fuzzing` and
//! `runtime::fuzzing`, behind the `fuzzing` features of those crates; the checks here
//! are always compiled so that their tests can use them without a feature.

use std::path::{Path, PathBuf};

use crate::diagnostic::Diagnostic;

#[cfg(any(test, feature = "fuzzing"))]
mod urdf;
#[cfg(any(test, feature = "fuzzing"))]
pub use urdf::urdf_import;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_style_check_refuses_capitals_and_periods() {
        let d = |m: &str| Diagnostic::file_level(Path::new("f"), m);
        check_diagnostic(&d("URDF has no link"));
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d("Bad thing"))).is_err());
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d("bad thing."))).is_err());
        assert!(std::panic::catch_unwind(|| check_diagnostic(&d(" "))).is_err());
    }
}
