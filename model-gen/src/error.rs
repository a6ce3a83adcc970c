//! Diagnostics of the parse + validate stages (issue 2, item 2: "validation with clear
//! errors").
//!
//! A [`Diagnostic`] names the file, the line and column of the offending value, the
//! field path inside the robot document (`links[2].body.inertia`), what is wrong, and
//! (usually) what to do about it. A [`LoadError`] carries *every* diagnostic of a
//! load: the loader collects all problems of a file (and of every file of a
//! directory) before it fails.
//!
//! Display format, one block per diagnostic:
//!
//! ```text
//! error: robots/arm.yaml:7:13: links[0].body.mass: mass must be positive, found -2.0
//!   help: give the link's mass in kg, e.g. `mass: 2.0`
//! ```
//!
//! Parts the parser cannot know are left out: `FILE:LINE:` without a column, `FILE:`
//! without a line (e.g. an unreadable file), and no `FIELD:` part for problems that do
//! not belong to a field (YAML syntax errors).

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a source file, both 1-based. The column counts characters, not bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct SourcePos {
    pub line: usize,
    pub column: usize,
}

impl SourcePos {
    pub fn new(line: usize, column: usize) -> Self {
        SourcePos { line, column }
    }
}

impl fmt::Display for SourcePos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// One problem found while loading a robot file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", render_diagnostic(self))]
pub struct Diagnostic {
    /// File the problem is in (as given to the loader).
    pub file: PathBuf,
    /// 1-based line of the offending value; `None` when there is no source text (I/O errors).
    pub line: Option<usize>,
    /// 1-based column (characters) of the offending value.
    pub column: Option<usize>,
    /// Path of the field inside the document, e.g. `links[2].body.inertia`; empty when the
    /// problem does not belong to a field (YAML syntax, unreadable file).
    pub field_path: String,
    /// What is wrong (lowercase, no trailing period).
    pub message: String,
    /// What to do about it (lowercase, no trailing period).
    pub help: Option<String>,
}

impl Diagnostic {
    /// A diagnostic at a known source position.
    pub fn at(
        file: &Path,
        pos: SourcePos,
        field_path: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic {
            file: file.to_path_buf(),
            line: Some(pos.line),
            column: Some(pos.column),
            field_path: field_path.into(),
            message: message.into(),
            help: None,
        }
    }

    /// A diagnostic about a whole file (no line or column), e.g. an I/O error.
    pub fn file_level(file: &Path, message: impl Into<String>) -> Self {
        Diagnostic {
            file: file.to_path_buf(),
            line: None,
            column: None,
            field_path: String::new(),
            message: message.into(),
            help: None,
        }
    }

    /// The same diagnostic with a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn file(&self) -> &Path {
        &self.file
    }
    pub fn line(&self) -> Option<usize> {
        self.line
    }
    pub fn column(&self) -> Option<usize> {
        self.column
    }
    pub fn field_path(&self) -> &str {
        &self.field_path
    }
    pub fn message(&self) -> &str {
        &self.message
    }
    pub fn help(&self) -> Option<&str> {
        self.help.as_deref()
    }
    /// Line and column, when both are known.
    pub fn pos(&self) -> Option<SourcePos> {
        Some(SourcePos::new(self.line?, self.column?))
    }
}

fn render_diagnostic(d: &Diagnostic) -> String {
    let mut out = format!("error: {}:", d.file.display());
    if let Some(line) = d.line {
        out.push_str(&format!("{line}:"));
        if let Some(column) = d.column {
            out.push_str(&format!("{column}:"));
        }
    }
    if !d.field_path.is_empty() {
        out.push_str(&format!(" {}:", d.field_path));
    }
    out.push_str(&format!(" {}", d.message));
    if let Some(help) = &d.help {
        out.push_str(&format!("\n  help: {help}"));
    }
    out
}

/// Every problem of one load (a file, a text, or a directory of files). Never empty.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", render_all(&self.diagnostics))]
pub struct LoadError {
    diagnostics: Vec<Diagnostic>,
}

fn render_all(diagnostics: &[Diagnostic]) -> String {
    diagnostics
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

impl LoadError {
    /// Wraps diagnostics; they are ordered by file (in the order first seen) and then by
    /// position, so that the report reads top to bottom.
    pub fn new(diagnostics: Vec<Diagnostic>) -> Self {
        let mut files: Vec<PathBuf> = Vec::new();
        for d in &diagnostics {
            if !files.contains(&d.file) {
                files.push(d.file.clone());
            }
        }
        let mut diagnostics = diagnostics;
        diagnostics.sort_by_key(|d| {
            let file_rank = files.iter().position(|f| *f == d.file).unwrap_or(0);
            (file_rank, d.line.unwrap_or(0), d.column.unwrap_or(0))
        });
        LoadError { diagnostics }
    }

    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    pub fn into_diagnostics(self) -> Vec<Diagnostic> {
        self.diagnostics
    }

    /// Number of diagnostics (at least one).
    pub fn len(&self) -> usize {
        self.diagnostics.len()
    }

    /// Always `false` for an error built by the loader; present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }
}

/// Collects the diagnostics of one file while it is parsed and validated.
#[derive(Debug)]
pub struct Diagnostics {
    file: PathBuf,
    list: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn new(file: &Path) -> Self {
        Diagnostics {
            file: file.to_path_buf(),
            list: Vec::new(),
        }
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Records a problem at `pos` without a help line.
    pub fn error(&mut self, pos: SourcePos, path: &str, message: impl Into<String>) {
        self.list
            .push(Diagnostic::at(&self.file, pos, path, message));
    }

    /// Records a problem at `pos` with a help line.
    pub fn error_help(
        &mut self,
        pos: SourcePos,
        path: &str,
        message: impl Into<String>,
        help: impl Into<String>,
    ) {
        self.list
            .push(Diagnostic::at(&self.file, pos, path, message).with_help(help));
    }

    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.list.push(diagnostic);
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    pub fn len(&self) -> usize {
        self.list.len()
    }

    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.list
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_has_file_position_field_message_and_help() {
        let d = Diagnostic::at(
            Path::new("robots/a.yaml"),
            SourcePos::new(7, 13),
            "links[0].body.mass",
            "mass must be positive, found -2.0",
        )
        .with_help("give the mass in kg");
        assert_eq!(
            d.to_string(),
            "error: robots/a.yaml:7:13: links[0].body.mass: mass must be positive, found -2.0\n  help: give the mass in kg"
        );
    }

    #[test]
    fn display_leaves_out_unknown_parts() {
        let d = Diagnostic::file_level(Path::new("x.yaml"), "cannot read file: not found");
        assert_eq!(d.to_string(), "error: x.yaml: cannot read file: not found");
        let mut d = Diagnostic::at(Path::new("x.yaml"), SourcePos::new(3, 1), "", "bad");
        d.column = None;
        assert_eq!(d.to_string(), "error: x.yaml:3: bad");
    }

    #[test]
    fn load_error_orders_by_file_then_position_and_prints_all() {
        let a = Path::new("a.yaml");
        let b = Path::new("b.yaml");
        let err = LoadError::new(vec![
            Diagnostic::at(b, SourcePos::new(1, 1), "name", "n"),
            Diagnostic::at(a, SourcePos::new(9, 2), "x", "second"),
            Diagnostic::at(a, SourcePos::new(2, 5), "y", "first"),
        ]);
        let lines: Vec<String> = err.to_string().lines().map(str::to_owned).collect();
        assert_eq!(
            lines,
            [
                "error: b.yaml:1:1: name: n",
                "error: a.yaml:2:5: y: first",
                "error: a.yaml:9:2: x: second"
            ]
        );
        assert_eq!(err.len(), 3);
    }
}
