//! The one diagnostic type of every robot-description front end: robot files, experiment
//! files, `--set` overrides and URDF files.
//!
//! A [`Diagnostic`] names where the problem is (the file and the line and column of the
//! offending value, or the `--set` override that wrote it), the field path inside the
//! document (`links[2].body.inertia`, `pso.w_u`, or a URDF element), what is wrong, and
//! (usually) what to do about it. A [`LoadError`] carries *every* diagnostic of a robot
//! load: the loaders collect all problems of a file (and of every file of a directory)
//! before they fail.
//!
//! Display format, one block per diagnostic:
//!
//! ```text
//! error: robots/arm.yaml:7:13: links[0].body.mass: mass must be positive, found -2.0
//!   help: give the link's mass in kg, e.g. `mass: 2.0`
//! error: --set pso.w_u=-1: pso.w_u: expected a weight >= 0, found -1
//! ```
//!
//! Parts that are not known are left out: `FILE:LINE:` without a column, `FILE:`
//! without a line (e.g. an unreadable file), and no `FIELD:` part for problems that do
//! not belong to a field (YAML syntax errors). [`Diagnostic::headline`] is the first
//! line without the `error: ` prefix, for containers that list many problems.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a source file, both 1-based. The column counts characters, not bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct SourcePos {
    /// The line, 1-based.
    pub line: usize,
    /// The column in characters, 1-based.
    pub column: usize,
}

impl SourcePos {
    /// The position at `line`:`column` (both 1-based).
    pub fn new(line: usize, column: usize) -> Self {
        SourcePos { line, column }
    }
}

impl fmt::Display for SourcePos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Where a diagnostic's value was written.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Origin {
    /// In the file, at a line and column when they are known (1-based; the column
    /// counts characters).
    File {
        /// The 1-based line, if known.
        line: Option<usize>,
        /// The 1-based column in characters, if known.
        column: Option<usize>,
    },
    /// In a `--set key=value` override, given here as written.
    Override {
        /// The override as given on the command line.
        argument: String,
    },
}

/// Whether a diagnostic stops the load or only tells the user something.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Severity {
    /// The input is refused.
    #[default]
    Error,
    /// The input is accepted as changed or read in a way the user should know about
    /// (e.g. geometry snapped to exact zeros).
    Warning,
}

impl Severity {
    /// The prefix of the rendered diagnostic: `error` or `warning`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One problem found in a robot, experiment or URDF file, or in a `--set` override.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", render_diagnostic(self))]
pub struct Diagnostic {
    /// An error (the default) or a warning.
    pub severity: Severity,
    /// The file the problem is in, or that the override applies to (as given).
    pub file: PathBuf,
    /// Where in it: a position, or an override.
    pub origin: Origin,
    /// Path of the field inside the document, e.g. `links[2].body.inertia` (for URDF,
    /// the element, e.g. ``joint `elbow` ``); empty when the problem does not belong to
    /// a field (YAML syntax, unreadable file).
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
            severity: Severity::Error,
            file: file.to_path_buf(),
            origin: Origin::File {
                line: Some(pos.line),
                column: Some(pos.column),
            },
            field_path: field_path.into(),
            message: message.into(),
            help: None,
        }
    }

    /// A diagnostic about a whole file (no line or column), e.g. an I/O error.
    pub fn file_level(file: &Path, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            file: file.to_path_buf(),
            origin: Origin::File {
                line: None,
                column: None,
            },
            field_path: String::new(),
            message: message.into(),
            help: None,
        }
    }

    /// A diagnostic about a value written by the `--set` override `argument` to `file`.
    pub fn in_override(
        file: &Path,
        argument: &str,
        field_path: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity: Severity::Error,
            file: file.to_path_buf(),
            origin: Origin::Override {
                argument: argument.to_owned(),
            },
            field_path: field_path.into(),
            message: message.into(),
            help: None,
        }
    }

    /// The same diagnostic as a warning.
    pub fn as_warning(mut self) -> Self {
        self.severity = Severity::Warning;
        self
    }

    /// The same diagnostic with a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// The file the diagnostic is about.
    pub fn file(&self) -> &Path {
        &self.file
    }
    /// The line in the file (`None` for an override or a whole-file problem).
    pub fn line(&self) -> Option<usize> {
        match self.origin {
            Origin::File { line, .. } => line,
            Origin::Override { .. } => None,
        }
    }
    /// The column in the file (`None` for an override or without a line).
    pub fn column(&self) -> Option<usize> {
        match self.origin {
            Origin::File { column, .. } => column,
            Origin::Override { .. } => None,
        }
    }
    /// The dotted field path, e.g. `links[1].joint.axis` (empty for a problem that belongs to no field).
    pub fn field_path(&self) -> &str {
        &self.field_path
    }
    /// What is wrong, lowercase, without a trailing period.
    pub fn message(&self) -> &str {
        &self.message
    }
    /// The `help:` line, if there is one.
    pub fn help(&self) -> Option<&str> {
        self.help.as_deref()
    }
    /// Line and column, when both are known.
    pub fn pos(&self) -> Option<SourcePos> {
        Some(SourcePos::new(self.line()?, self.column()?))
    }

    /// `FILE:LINE:COL` (as much of it as is known), or `--set ARGUMENT`.
    pub fn location(&self) -> String {
        match &self.origin {
            Origin::Override { argument } => format!("--set {argument}"),
            Origin::File { line, column } => {
                let mut out = self.file.display().to_string();
                if let Some(line) = line {
                    out.push_str(&format!(":{line}"));
                    if let Some(column) = column {
                        out.push_str(&format!(":{column}"));
                    }
                }
                out
            }
        }
    }

    /// `LOCATION: FIELD: MESSAGE`, the first line without its `error: ` (or
    /// `warning: `) prefix.
    pub fn headline(&self) -> String {
        if self.field_path.is_empty() {
            format!("{}: {}", self.location(), self.message)
        } else {
            format!("{}: {}: {}", self.location(), self.field_path, self.message)
        }
    }
}

fn render_diagnostic(d: &Diagnostic) -> String {
    let severity = d.severity.as_str();
    match &d.help {
        Some(help) => format!("{severity}: {}\n  help: {help}", d.headline()),
        None => format!("{severity}: {}", d.headline()),
    }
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
            (file_rank, d.line().unwrap_or(0), d.column().unwrap_or(0))
        });
        LoadError { diagnostics }
    }

    /// Every diagnostic, sorted by file and position.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Every diagnostic, sorted by file and position, by value.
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

/// Which text a YAML value was read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Source {
    /// The document (the file) itself.
    #[default]
    Document,
    /// The `--set` override with this index, in the order given.
    Override(usize),
}

/// Where a value was written: its text and its position in that text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Mark {
    /// The text the value was read from.
    pub source: Source,
    /// The position in that text.
    pub pos: SourcePos,
}

impl From<SourcePos> for Mark {
    fn from(pos: SourcePos) -> Self {
        Mark {
            source: Source::Document,
            pos,
        }
    }
}

/// Collects the diagnostics of one file (and of the `--set` overrides applied to it)
/// while it is read and validated.
#[derive(Debug)]
pub struct Diagnostics {
    file: PathBuf,
    overrides: Vec<String>,
    list: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
}

impl Diagnostics {
    /// A collector for `file`, with no `--set` overrides.
    pub fn new(file: &Path) -> Self {
        Self::with_overrides(file, &[])
    }

    /// A collector for `file` with the `--set` arguments that [`Source::Override`]
    /// indices refer to.
    pub fn with_overrides(file: &Path, overrides: &[String]) -> Self {
        Diagnostics {
            file: file.to_path_buf(),
            overrides: overrides.to_vec(),
            list: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The file whose diagnostics are collected.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// A diagnostic at `mark` (a file position or an override).
    pub fn diagnostic(
        &self,
        mark: impl Into<Mark>,
        path: &str,
        message: impl Into<String>,
    ) -> Diagnostic {
        let mark = mark.into();
        match mark.source {
            Source::Override(i) if i < self.overrides.len() => {
                Diagnostic::in_override(&self.file, &self.overrides[i], path, message)
            }
            _ => Diagnostic::at(&self.file, mark.pos, path, message),
        }
    }

    /// Records a problem at `mark` without a help line.
    pub fn error(&mut self, mark: impl Into<Mark>, path: &str, message: impl Into<String>) {
        let d = self.diagnostic(mark, path, message);
        self.list.push(d);
    }

    /// Records a problem at `mark` with a help line.
    pub fn error_help(
        &mut self,
        mark: impl Into<Mark>,
        path: &str,
        message: impl Into<String>,
        help: impl Into<String>,
    ) {
        let d = self.diagnostic(mark, path, message).with_help(help);
        self.list.push(d);
    }

    /// Records `diagnostic`: a problem, or a warning by its severity (warnings never
    /// fail a load).
    pub fn push(&mut self, diagnostic: Diagnostic) {
        match diagnostic.severity {
            Severity::Error => self.list.push(diagnostic),
            Severity::Warning => self.warnings.push(diagnostic),
        }
    }

    /// The warnings recorded so far.
    pub fn warnings(&self) -> &[Diagnostic] {
        &self.warnings
    }

    /// Takes the warnings, leaving none.
    pub fn take_warnings(&mut self) -> Vec<Diagnostic> {
        std::mem::take(&mut self.warnings)
    }

    /// No problem recorded (warnings do not count).
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The number of problems (warnings do not count).
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// The problems (without the warnings).
    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.list
    }
}

/// An operating-system error as a message reads it: `no space left on device`
/// rather than `No space left on device (os error 28)`.
pub fn io_reason(err: &std::io::Error) -> String {
    let text = err.to_string();
    let text = match err.raw_os_error() {
        Some(code) => text
            .strip_suffix(&format!(" (os error {code})"))
            .unwrap_or(&text)
            .to_string(),
        None => text,
    };
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => text,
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
        d.origin = Origin::File {
            line: Some(3),
            column: None,
        };
        assert_eq!(d.to_string(), "error: x.yaml:3: bad");
        let d = Diagnostic::in_override(Path::new("x.yaml"), "pso.w_u=-1", "pso.w_u", "bad")
            .with_help("give a weight >= 0");
        assert_eq!(
            d.to_string(),
            "error: --set pso.w_u=-1: pso.w_u: bad\n  help: give a weight >= 0"
        );
        assert_eq!(d.headline(), "--set pso.w_u=-1: pso.w_u: bad");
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
