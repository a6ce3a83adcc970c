//! Public loader: robot files → validated [`Robot`]s.
//!
//! - [`load_robot_str`]: one robot from text (the path is only used in messages and as
//!   [`Robot::source`]);
//! - [`load_robot_file`]: one robot from a file;
//! - [`load_robot_dir`]: every `*.yaml` / `*.yml` file of a directory, sorted by file
//!   name. The problems of all files are collected into one [`LoadError`]; two files
//!   that define the same robot name (or names with the same generated type name) are an
//!   error that names both files.
//!
//! The loader never panics, whatever the input.

use std::path::{Path, PathBuf};

use crate::diagnostic::{io_reason, Diagnostic, Diagnostics, LoadError, SourcePos};
use crate::input::InputError;
use crate::model::Robot;
use crate::parse::parse_robot;
use crate::validate::{camel_case, validate};

/// Loads one robot from YAML text; `path` names it in messages and becomes
/// [`Robot::source`].
pub fn load_robot_str(text: &str, path: &Path) -> Result<Robot, LoadError> {
    load_robot_str_with_warnings(text, path).map(|(robot, _)| robot)
}

/// Loads one robot from a file.
pub fn load_robot_file(path: &Path) -> Result<Robot, LoadError> {
    load_robot_file_with_warnings(path).map(|(robot, _)| robot)
}

/// As [`load_robot_str`], with the warnings of the load (e.g. geometry snapped to
/// exact zeros, docs/method.md §1.16), in file order.
pub fn load_robot_str_with_warnings(
    text: &str,
    path: &Path,
) -> Result<(Robot, Vec<Diagnostic>), LoadError> {
    load_with_name_pos(text, path).map(|(robot, _, warnings)| (robot, warnings))
}

/// As [`load_robot_file`], with the warnings of the load.
pub fn load_robot_file_with_warnings(path: &Path) -> Result<(Robot, Vec<Diagnostic>), LoadError> {
    let text = read_text(path)?;
    load_robot_str_with_warnings(&text, path)
}

/// Loads every `*.yaml` / `*.yml` file of `dir` (not recursing), sorted by file name.
pub fn load_robot_dir(dir: &Path) -> Result<Vec<Robot>, LoadError> {
    load_robot_sources(dir).map(|loaded| loaded.robots.into_iter().map(|r| r.robot).collect())
}

/// A robot with the text of the file it was loaded from.
#[derive(Clone, Debug)]
pub struct RobotWithText {
    /// The validated robot.
    pub robot: Robot,
    /// The file's text, as read (for diagnostics that quote it).
    pub text: String,
    /// The warnings of its load, in file order.
    pub warnings: Vec<Diagnostic>,
}

/// What [`load_robot_sources`] read from a directory.
#[derive(Clone, Debug)]
pub struct LoadedDir {
    /// Every robot, in file-name order.
    pub robots: Vec<RobotWithText>,
    /// Every robot file found (each read exactly once).
    pub files: Vec<PathBuf>,
}

/// As [`load_robot_dir`], keeping each file's text and the list of files read:
/// one pass over the directory, so what is generated and what is declared as
/// input are the same files.
pub fn load_robot_sources(dir: &Path) -> Result<LoadedDir, LoadError> {
    let files = robot_files(dir)?;
    let mut robots: Vec<(RobotWithText, SourcePos)> = Vec::new();
    let mut diagnostics = Vec::new();
    for file in &files {
        let loaded = read_text(file)
            .and_then(|text| {
                load_with_name_pos(&text, file).map(|(robot, pos, warnings)| {
                    (
                        RobotWithText {
                            robot,
                            text,
                            warnings,
                        },
                        pos,
                    )
                })
            })
            .map_err(LoadError::into_diagnostics);
        match loaded {
            Ok((loaded, name_pos)) => {
                let robot = &loaded.robot;
                let clash = robots
                    .iter()
                    .map(|(o, pos)| (&o.robot, pos))
                    .find(|(other, _)| {
                        other.name == robot.name
                            || camel_case(&other.name) == camel_case(&robot.name)
                    });
                if let Some((other, other_pos)) = clash {
                    let message = if other.name == robot.name {
                        format!(
                            "robot `{}` is already defined in {}:{}",
                            robot.name,
                            other.source.display(),
                            other_pos
                        )
                    } else {
                        format!(
                            "robot `{}` gets the same type name `{}` as robot `{}` of {}:{}",
                            robot.name,
                            camel_case(&robot.name),
                            other.name,
                            other.source.display(),
                            other_pos
                        )
                    };
                    diagnostics.push(Diagnostic::at(file, name_pos, "name", message).with_help(
                        "robot names must be unique across the directory; rename one of them",
                    ));
                } else {
                    robots.push((loaded, name_pos));
                }
            }
            Err(mut ds) => diagnostics.append(&mut ds),
        }
    }
    if diagnostics.is_empty() {
        Ok(LoadedDir {
            robots: robots.into_iter().map(|(r, _)| r).collect(),
            files,
        })
    } else {
        Err(LoadError::new(diagnostics))
    }
}

/// The robot files of `dir`, sorted by file name.
pub fn robot_files(dir: &Path) -> Result<Vec<PathBuf>, LoadError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| {
            Diagnostic::file_level(
                dir,
                format!("cannot read robot directory: {}", io_reason(&e)),
            )
            .with_help("check that the directory exists and is readable")
        })
        .map_err(|d| LoadError::new(vec![d]))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry
            .map_err(|e| {
                Diagnostic::file_level(
                    dir,
                    format!("cannot read robot directory: {}", io_reason(&e)),
                )
            })
            .map_err(|d| LoadError::new(vec![d]))?;
        let path = entry.path();
        let is_yaml = matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("yaml" | "yml")
        );
        if is_yaml && path.is_file() {
            files.push(path);
        }
    }
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    Ok(files)
}

fn read_text(path: &Path) -> Result<String, LoadError> {
    let diagnostic = match crate::input::read_text(path) {
        Ok(text) => return Ok(text),
        Err(InputError::Io(e)) => {
            Diagnostic::file_level(path, format!("cannot read robot file: {}", io_reason(&e)))
                .with_help("check the path; robot files live in robots/")
        }
        Err(InputError::TooLarge) => Diagnostic::file_level(
            path,
            format!("cannot read robot file: {}", InputError::TooLarge),
        )
        .with_help("a robot file is a few kB of yaml; check that this is the right file"),
        Err(InputError::NotUtf8(pos)) => Diagnostic::at(path, pos, "", "file is not valid utf-8")
            .with_help("save the robot file as utf-8 text"),
    };
    Err(LoadError::new(vec![diagnostic]))
}

fn load_with_name_pos(
    text: &str,
    path: &Path,
) -> Result<(Robot, SourcePos, Vec<Diagnostic>), LoadError> {
    let mut diags = Diagnostics::new(path);
    let raw = parse_robot(text, &mut diags);
    let robot = raw.as_ref().and_then(|raw| validate(raw, path, &mut diags));
    match (robot, raw) {
        (Some(robot), Some(raw)) if diags.is_empty() => {
            let name_pos = raw.name.map_or(raw.pos, |n| n.pos);
            let mut warnings = diags.take_warnings();
            warnings.sort_by_key(|w| (w.line(), w.column()));
            Ok((robot, name_pos, warnings))
        }
        _ => {
            let mut list = diags.into_vec();
            if list.is_empty() {
                // Cannot happen (no robot without a diagnostic), but never fail silently.
                list.push(Diagnostic::file_level(
                    path,
                    "robot file could not be loaded",
                ));
            }
            Err(LoadError::new(list))
        }
    }
}
