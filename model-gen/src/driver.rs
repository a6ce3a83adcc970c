//! Drives the stages for a directory of robot files, as `generated/build.rs` and
//! the CLI use them: load and validate every `*.yaml` (all problems of all files
//! collected), derive, emit one file, and write it only when its content changed.

use std::io;
use std::path::{Path, PathBuf};

use crate::emit::{generate_file, RobotSource};
use crate::error::LoadError;
use crate::load::{load_robot_dir, robot_files};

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
    let robots = load_robot_dir(dir)?;
    let mut texts = Vec::with_capacity(robots.len());
    for robot in &robots {
        let text = std::fs::read_to_string(&robot.source).unwrap_or_default();
        let relative = robot
            .source
            .strip_prefix(workspace_root)
            .unwrap_or(&robot.source)
            .to_string_lossy()
            .replace('\\', "/");
        texts.push((relative, text));
    }
    let sources: Vec<RobotSource<'_>> = robots
        .iter()
        .zip(&texts)
        .map(|(robot, (source, yaml))| RobotSource {
            robot,
            source,
            yaml,
        })
        .collect();
    let code = generate_file(&sources);
    let inputs = robot_files(dir)?;
    Ok(GeneratedSource { code, inputs })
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
