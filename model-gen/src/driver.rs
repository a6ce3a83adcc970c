//! Drives the stages for a directory of robot files, as `generated/build.rs` and
//! the CLI use them: load and validate every `*.yaml` (all problems of all files
//! collected), derive, emit one file, and write it only when its content changed.

use std::io;
use std::path::{Path, PathBuf};

use crate::emit::{generate_file, RobotSource};
use robot::diagnostic::LoadError;
use robot::load::load_robot_sources;

/// The generated source of a robot directory, with the inputs it was made from.
#[derive(Clone, Debug)]
pub struct GeneratedSource {
    pub code: String,
    /// Every file read (for `cargo:rerun-if-changed`).
    pub inputs: Vec<PathBuf>,
}

/// Generates the code of every robot in `dir`. Paths in the output are given
/// relative to `workspace_root`, so the code does not depend on where the
/// checkout lives.
pub fn generate_dir(dir: &Path, workspace_root: &Path) -> Result<GeneratedSource, LoadError> {
    let loaded = load_robot_sources(dir)?;
    let relative: Vec<String> = loaded
        .robots
        .iter()
        .map(|r| {
            r.robot
                .source
                .strip_prefix(workspace_root)
                .unwrap_or(&r.robot.source)
                .to_string_lossy()
                .replace('\\', "/")
        })
        .collect();
    let sources: Vec<RobotSource<'_>> = loaded
        .robots
        .iter()
        .zip(&relative)
        .map(|(r, source)| RobotSource {
            robot: &r.robot,
            source,
            yaml: &r.text,
        })
        .collect();
    let code = generate_file(&sources);
    Ok(GeneratedSource {
        code,
        inputs: loaded.files,
    })
}

/// Writes `contents` to `path` unless it already holds exactly that; the write
/// goes through a temporary file and a rename, so a reader never sees half a
/// file. Returns whether the file was written.
pub fn write_if_changed(path: &Path, contents: &str) -> io::Result<bool> {
    if std::fs::read(path).is_ok_and(|old| old == contents.as_bytes()) {
        return Ok(false);
    }
    let tmp = path.with_extension("rs.tmp");
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)?;
    Ok(true)
}
