//! Reading an input file (robot, experiment or URDF file) as text, with a size limit,
//! so that a wrong path (`/dev/zero`, a log file, a mesh) fails at once with a clear
//! message instead of filling memory or reading forever.

use crate::diagnostic::SourcePos;
use std::io::Read;
use std::path::Path;

/// Largest input file read: 16 MiB. Robot and experiment files are a few kB; the
/// largest URDFs of real arms (with every link's visual and collision elements) are
/// below 1 MB.
pub const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// Why an input file could not be read as text.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("{}", crate::diagnostic::io_reason(.0))]
    /// The file could not be opened or read.
    Io(#[from] std::io::Error),
    #[error("the file is larger than {} MiB", MAX_INPUT_BYTES / (1024 * 1024))]
    /// The file is larger than [`MAX_INPUT_BYTES`].
    TooLarge,
    /// The first byte that is not UTF-8, as a position.
    #[error("the file is not valid utf-8")]
    NotUtf8(SourcePos),
}

/// The text of `path`, at most [`MAX_INPUT_BYTES`] long.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge);
    }
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..offset];
        let line = before.iter().filter(|b| **b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|b| *b == b'\n')
            .map_or(0, |i| i + 1);
        let column = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count()
            + 1;
        InputError::NotUtf8(SourcePos::new(line, column))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endless_and_binary_files_are_refused() {
        // a character device that never ends
        assert!(matches!(
            read_text(Path::new("/dev/zero")),
            Err(InputError::TooLarge)
        ));
        let dir = std::env::temp_dir().join(format!("robot-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("latin1.yaml");
        std::fs::write(&file, b"name: a\nmass: \xe9\n").unwrap();
        assert!(matches!(
            read_text(&file),
            Err(InputError::NotUtf8(pos)) if pos == SourcePos::new(2, 7)
        ));
        std::fs::write(&file, "name: a\n").unwrap();
        assert_eq!(read_text(&file).unwrap(), "name: a\n");
        assert!(matches!(
            read_text(&dir.join("missing.yaml")),
            Err(InputError::Io(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
