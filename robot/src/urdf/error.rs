//! Errors of the URDF conversion: every problem names the file, the line and
//! column of the element, the element itself, what was wrong and what to do.

use std::path::{Path, PathBuf};

use crate::diagnostic::{Diagnostic, SourcePos};

/// Positions of byte offsets of one text, for offsets asked in increasing order (as
/// a scan meets them): each call continues from the previous one, so a whole scan
/// costs one pass over the text, even for a file that is one long line.
pub struct PositionCursor<'t> {
    text: &'t str,
    offset: usize,
    pos: SourcePos,
}

impl<'t> PositionCursor<'t> {
    pub fn new(text: &'t str) -> Self {
        PositionCursor {
            text,
            offset: 0,
            pos: SourcePos::new(1, 1),
        }
    }

    /// The position of byte `offset` (clamped to the text; an offset before the
    /// previous one starts again from the beginning).
    pub fn position(&mut self, offset: usize) -> SourcePos {
        let offset = offset.min(self.text.len());
        if offset < self.offset {
            *self = PositionCursor::new(self.text);
        }
        let passed = String::from_utf8_lossy(&self.text.as_bytes()[self.offset..offset]);
        for c in passed.chars() {
            if c == '\n' {
                self.pos = SourcePos::new(self.pos.line + 1, 1);
            } else {
                self.pos.column += 1;
            }
        }
        self.offset = offset;
        self.pos
    }
}

/// The position of byte `offset` in `text` (1-based line, column in characters).
pub fn position_of_offset(text: &str, offset: usize) -> SourcePos {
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
    SourcePos::new(line, column)
}

/// One thing wrong with a URDF file: a [`Diagnostic`] whose field path is the element
/// (``joint `elbow` ``, ``link `tool0` <inertial>``), at the element's position when it
/// is known. The file is filled in by [`UrdfError::invalid`].
pub fn problem(
    at: Option<SourcePos>,
    element: impl Into<String>,
    message: impl Into<String>,
) -> Diagnostic {
    let no_file = Path::new("");
    match at {
        Some(pos) => Diagnostic::at(no_file, pos, element, message),
        None => Diagnostic {
            field_path: element.into(),
            ..Diagnostic::file_level(no_file, message)
        },
    }
}

/// Errors of URDF import and export.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    #[error("{}: cannot read the file: {source}; check the path", path.display())]
    /// The URDF file could not be read.
    Read {
        /// The file given.
        path: PathBuf,
        #[source]
        /// Why it could not be read.
        source: crate::input::InputError,
    },
    /// Every problem found in a URDF file (collected before failing).
    #[error("{}", render_problems(path, problems))]
    Invalid {
        /// The URDF file.
        path: PathBuf,
        /// Every problem, in file order.
        problems: Vec<Diagnostic>,
    },
}

fn render_problems(path: &Path, problems: &[Diagnostic]) -> String {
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
        out.push_str(&p.headline());
    }
    out
}

impl UrdfError {
    /// The problems of the URDF file `path`, each now naming that file.
    pub fn invalid(path: &Path, problems: Vec<Diagnostic>) -> Self {
        let problems = problems
            .into_iter()
            .map(|p| Diagnostic {
                file: path.to_path_buf(),
                ..p
            })
            .collect();
        UrdfError::Invalid {
            path: path.to_path_buf(),
            problems,
        }
    }

    /// The problems of an invalid file (empty for other errors).
    pub fn problems(&self) -> &[Diagnostic] {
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
        assert_eq!(position_of_offset(text, 0), SourcePos::new(1, 1));
        assert_eq!(position_of_offset(text, 3), SourcePos::new(2, 1));
        // 'é' is two bytes; the 'f' line starts after it.
        assert_eq!(position_of_offset(text, 8), SourcePos::new(3, 1));
        assert_eq!(position_of_offset(text, 7), SourcePos::new(2, 4));
    }

    #[test]
    fn the_cursor_agrees_with_the_direct_lookup() {
        let text = "ab\ncdé\nf\n\nlong line é é";
        let mut cursor = PositionCursor::new(text);
        let offsets: Vec<usize> = (0..=text.len())
            .filter(|&o| text.is_char_boundary(o))
            .collect();
        for &o in &offsets {
            assert_eq!(
                cursor.position(o),
                position_of_offset(text, o),
                "offset {o}"
            );
        }
        // going back restarts
        assert_eq!(cursor.position(3), SourcePos::new(2, 1));
        // a 1 MB single line: one pass, not one pass per lookup
        let line = "<a/>".repeat(250_000);
        let mut cursor = PositionCursor::new(&line);
        for o in (0..line.len()).step_by(4) {
            assert_eq!(cursor.position(o).column, o + 1);
        }
    }

    #[test]
    fn problems_render_with_file_line_and_column() {
        let err = UrdfError::invalid(
            Path::new("arm.urdf"),
            vec![
                problem(Some(SourcePos::new(3, 5)), "joint `j1`", "bad thing"),
                problem(None, "robot", "other thing"),
            ],
        );
        assert_eq!(
            err.to_string(),
            "2 problems in arm.urdf:\narm.urdf:3:5: joint `j1`: bad thing\narm.urdf: robot: other thing"
        );
    }
}
