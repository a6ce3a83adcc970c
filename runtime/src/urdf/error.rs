//! Errors of the URDF conversion: every problem names the file, the line and
//! column of the element, the element itself, what was wrong and what to do.

use std::fmt;
use std::path::PathBuf;

/// 1-based line and column of an element in the URDF text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text`.
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let offset = offset.min(text.len());
        let before = &text.as_bytes()[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        let column = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count()
            + 1;
        Location { line, column }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// One thing wrong with a URDF file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where the offending element starts, when it is known.
    pub location: Option<Location>,
    /// The element, e.g. ``joint `elbow` `` or ``link `tool0` <inertial>``.
    pub element: String,
    /// What is wrong and what to do, lowercase, no trailing period.
    pub message: String,
}

impl Problem {
    pub fn new(
        location: Option<Location>,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Problem {
            location,
            element: element.into(),
            message: message.into(),
        }
    }
}

/// Errors of URDF import and export.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    #[error("{}: cannot read the file: {source}; check the path", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Every problem found in a URDF file (collected before failing).
    #[error("{}", render_problems(path, problems))]
    Invalid {
        path: PathBuf,
        problems: Vec<Problem>,
    },
    #[error(
        "no robot named `{name}` is registered; registered robots: {}",
        list_or_none(known)
    )]
    UnknownRobot { name: String, known: Vec<String> },
    /// The robot file of a registered robot failed to load (a stale build).
    #[error("robot `{name}`: its robot file does not load: {message}")]
    RobotFile { name: String, message: String },
}

fn list_or_none(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_string()
    } else {
        items.join(", ")
    }
}

fn render_problems(path: &std::path::Path, problems: &[Problem]) -> String {
    let mut out = String::new();
    if problems.len() > 1 {
        out.push_str(&format!(
            "{} problems in {}:\n",
            problems.len(),
            path.display()
        ));
    }
    for (i, p) in problems.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        match p.location {
            Some(at) => out.push_str(&format!("{}:{at}: ", path.display())),
            None => out.push_str(&format!("{}: ", path.display())),
        }
        out.push_str(&format!("{}: {}", p.element, p.message));
    }
    out
}

impl UrdfError {
    /// The problems of an invalid file (empty for other errors).
    pub fn problems(&self) -> &[Problem] {
        match self {
            UrdfError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_are_one_based_lines_and_columns() {
        let text = "ab\ncdé\nf";
        assert_eq!(
            Location::of_offset(text, 0),
            Location { line: 1, column: 1 }
        );
        assert_eq!(
            Location::of_offset(text, 3),
            Location { line: 2, column: 1 }
        );
        // 'é' is two bytes; the 'f' line starts after it.
        assert_eq!(
            Location::of_offset(text, 8),
            Location { line: 3, column: 1 }
        );
        assert_eq!(
            Location::of_offset(text, 7),
            Location { line: 2, column: 4 }
        );
    }

    #[test]
    fn problems_render_with_file_line_and_column() {
        let err = UrdfError::Invalid {
            path: PathBuf::from("arm.urdf"),
            problems: vec![
                Problem::new(
                    Some(Location { line: 3, column: 5 }),
                    "joint `j1`",
                    "bad thing",
                ),
                Problem::new(None, "robot", "other thing"),
            ],
        };
        assert_eq!(
            err.to_string(),
            "2 problems in arm.urdf:\narm.urdf:3:5: joint `j1`: bad thing\narm.urdf: robot: other thing"
        );
    }
}
