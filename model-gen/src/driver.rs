//! Drives the stages for a directory of robot files, as `generated/build.rs` and
//! the CLI use them: load and validate every `*.yaml` (all problems of all files
//! collected), derive, emit one file, and write it only when its content changed.

use std::io;
use std::path::{Path, PathBuf};

use crate::derive::{derive, DeriveOptions};
use crate::emit::{generate_file, RobotSource};
use crate::expr::Node;
use robot::diagnostic::{Diagnostic, LoadError};
use robot::load::load_robot_sources;
use robot::model::Robot;

/// The generated source of a robot directory, with the inputs it was made from.
#[derive(Clone, Debug)]
pub struct GeneratedSource {
    /// The text of `robots.rs`: every robot, the registry and the dispatcher.
    pub code: String,
    /// Every file read (for `cargo:rerun-if-changed`).
    pub inputs: Vec<PathBuf>,
    /// The warnings of the loads (geometry snapped to exact zeros), file by file.
    pub warnings: Vec<Diagnostic>,
}

/// Generates the code of every robot in `dir`. Paths in the output are given
/// relative to `workspace_root`, so the code does not depend on where the
/// checkout lives.
pub fn generate_dir(dir: &Path, workspace_root: &Path) -> Result<GeneratedSource, LoadError> {
    let loaded = load_robot_sources(dir)?;
    let overflowing: Vec<Diagnostic> = loaded
        .robots
        .iter()
        .filter_map(|r| overflow_problem(&r.robot))
        .collect();
    if !overflowing.is_empty() {
        return Err(LoadError::new(overflowing));
    }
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
    let warnings = loaded
        .robots
        .iter()
        .flat_map(|r| r.warnings.iter().cloned())
        .collect();
    Ok(GeneratedSource {
        code,
        inputs: loaded.files,
        warnings,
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

/// The problem of a robot whose derivation folds a constant into a non-finite value
/// (an overflow of its geometry): the emitter could not write it as a Rust literal,
/// and the code would compute NaN. Validation bounds every number, so this guards
/// against overflows the bounds do not foresee, with the robot file named.
pub fn overflow_problem(robot: &Robot) -> Option<Diagnostic> {
    let derivation = derive(robot, &DeriveOptions::default());
    let finite = derivation.graph.nodes().iter().all(|node| match node {
        Node::Const(bits) => f64::from_bits(*bits).is_finite(),
        _ => true,
    });
    if finite {
        return None;
    }
    Some(
        Diagnostic::file_level(
            &robot.source,
            format!(
                "the derivation of robot `{}` overflows: a constant it folds is not finite",
                robot.name
            ),
        )
        .with_help("check the magnitudes of the joint origins, axes and shapes"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_overflowing_derivation_is_refused_with_the_robot_file_named() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let file = root.join("robots/paper_arm.yaml");
        let mut robot = robot::load::load_robot_file(&file).unwrap();
        assert_eq!(overflow_problem(&robot), None);
        // beyond what validation lets through: the folded geometry overflows
        robot.links[2].joint.origin = [1e308, 0.0, 0.0];
        let d = overflow_problem(&robot).unwrap();
        assert_eq!(d.file, file);
        assert_eq!(
            d.message,
            "the derivation of robot `paper_arm` overflows: a constant it folds is not finite"
        );
        // and the emitter writes a compile error, not a panic, should one slip through
        let code = crate::emit::generate_single(&robot, "robots/paper_arm.yaml", "");
        assert!(
            code.contains("compile_error!"),
            "no compile error in the emitted code"
        );
    }
}
