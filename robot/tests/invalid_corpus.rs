//! The invalid-file corpus: invalid robot files, each with the expected message
//! fragment.
//!
//! Every `tests/invalid/*.yaml` starts with one or more lines
//! `# expect: LINE PATH: FRAGMENT` (`PATH` is `-` for problems without a field path).
//! Loading the file must fail with exactly that many diagnostics, each expectation met
//! by its own diagnostic: same line, same field path, message containing the fragment.

use std::path::{Path, PathBuf};

use robot::diagnostic::Diagnostic;
use robot::load::{load_robot_file, load_robot_str};

struct Expectation {
    line: usize,
    path: String,
    fragment: String,
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/invalid")
}

fn corpus_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    files
}

fn expectations(text: &str, file: &Path) -> Vec<Expectation> {
    let mut out = Vec::new();
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("# expect: ") else {
            break;
        };
        let (line_no, rest) = rest
            .split_once(' ')
            .unwrap_or_else(|| panic!("{}: bad expect line {line:?}", file.display()));
        let (path, fragment) = rest
            .split_once(": ")
            .unwrap_or_else(|| panic!("{}: bad expect line {line:?}", file.display()));
        out.push(Expectation {
            line: line_no.parse().unwrap(),
            path: if path == "-" {
                String::new()
            } else {
                path.to_owned()
            },
            fragment: fragment.to_owned(),
        });
    }
    assert!(!out.is_empty(), "{}: no `# expect:` header", file.display());
    out
}

fn meets(d: &Diagnostic, e: &Expectation) -> bool {
    d.line() == Some(e.line) && d.field_path() == e.path && d.message().contains(&e.fragment)
}

#[test]
fn corpus_is_large_enough() {
    assert!(
        corpus_files().len() >= 30,
        "only {} files",
        corpus_files().len()
    );
}

#[test]
fn every_invalid_file_reports_exactly_its_expected_diagnostics() {
    let mut failures = Vec::new();
    for file in corpus_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let expected = expectations(&text, &file);
        let err = match load_robot_file(&file) {
            Ok(_) => {
                failures.push(format!("{}: loaded without error", file.display()));
                continue;
            }
            Err(e) => e,
        };
        let diags = err.diagnostics();
        let mut unmatched: Vec<&Diagnostic> = diags.iter().collect();
        for e in &expected {
            match unmatched.iter().position(|d| meets(d, e)) {
                Some(i) => {
                    unmatched.remove(i);
                }
                None => failures.push(format!(
                    "{}: no diagnostic at line {} with path `{}` containing {:?}; got:\n{err}",
                    file.display(),
                    e.line,
                    e.path,
                    e.fragment
                )),
            }
        }
        if !unmatched.is_empty() {
            failures.push(format!(
                "{}: unexpected extra diagnostics:\n{}",
                file.display(),
                unmatched
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join("\n")
            ));
        }
        for d in diags {
            // Every diagnostic names the file and a column, and reads as the brief asks.
            assert_eq!(d.file(), file.as_path());
            assert!(d.column().is_some(), "{d}");
            let rendered = d.to_string();
            let prefix = format!("error: {}:{}:", file.display(), d.line().unwrap());
            assert!(rendered.starts_with(&prefix), "{rendered}");
            assert!(!d.message().ends_with('.'), "{rendered}");
            assert!(
                !d.message().starts_with(|c: char| c.is_uppercase()),
                "{rendered}"
            );
            if let Some(help) = d.help() {
                assert!(!help.ends_with('.'), "{rendered}");
                assert!(rendered.contains(&format!("\n  help: {help}")));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn loading_from_text_gives_the_same_diagnostics_as_from_the_file() {
    for file in corpus_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let from_file = load_robot_file(&file).unwrap_err();
        let from_text = load_robot_str(&text, &file).unwrap_err();
        assert_eq!(from_file, from_text, "{}", file.display());
    }
}
