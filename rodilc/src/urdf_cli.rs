//! `rodilc import-urdf` and `rodilc export-urdf`: thin command-line wrappers around
//! [`robot::urdf`].

use anyhow::{bail, Result};
use clap::Args;
use robot::urdf::export::robot_to_urdf;
use robot::urdf::{import_urdf_file, ImportOptions};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ImportUrdfArgs {
    /// URDF file (expand xacro files first)
    file: PathBuf,
    /// Fixed base link of the chain (default: the tree's root)
    #[arg(long, value_name = "LINK")]
    base: Option<String>,
    /// Last link of the chain; needed when the tree branches
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Robot name, snake_case (default: the URDF's robot name)
    #[arg(long)]
    name: Option<String>,
    /// Gravity in the base link's axes, e.g. `--gravity 0,0,-9.81` (default: the
    /// file's <rodilc:gravity>, else 0,0,-9.81: URDF is z up)
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    gravity: Option<Vec<f64>>,
    /// Relative tolerance below which axis components, offsets and products of inertia
    /// are set to exact zeros (docs/method.md §1.16); 0 turns it off
    #[arg(long, value_name = "TOL", default_value_t = robot::canonical::DEFAULT_SNAP_TOLERANCE)]
    snap_tolerance: f64,
    /// Write the robot file here (e.g. robots/NAME.yaml) instead of standard output
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Replace an existing output file, even one that defines a robot of this name
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
pub struct ExportUrdfArgs {
    /// Registered robot name (see `rodilc robots`), or a robot file (`*.yaml`)
    robot: String,
    /// Write the URDF here instead of standard output
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

pub fn import_urdf(args: &ImportUrdfArgs) -> Result<()> {
    let gravity = match args.gravity.as_deref() {
        None => None,
        Some(&[x, y, z]) if [x, y, z].iter().all(|v| v.is_finite()) => Some([x, y, z]),
        Some(other) => {
            bail!("--gravity needs three finite numbers, e.g. `--gravity 0,0,-9.81`, got {other:?}")
        }
    };
    let options = ImportOptions {
        base: args.base.clone(),
        tip: args.tip.clone(),
        name: args.name.clone(),
        gravity,
        snap_tolerance: Some(args.snap_tolerance),
    };
    let imported = import_urdf_file(&args.file, &options)?;
    for note in &imported.notes {
        errln!("note: {note}");
    }
    if let Some(summary) = imported.snapped_summary() {
        errln!("warning: {summary}");
        errln!("  help: each value is listed in the robot file's header; `--snap-tolerance 0` keeps them as they are");
    }
    let yaml = imported.to_yaml();
    match &args.output {
        None => out!("{yaml}"),
        Some(path) => {
            if !args.force {
                check_destination(path, &imported.robot.name)?;
            }
            write_file(path, &yaml)?;
            errln!(
                "wrote robot `{}` ({} joints, chain `{}` -> `{}`) to {}; build again (`cargo build`) to generate its dynamics",
                imported.robot.name,
                imported.robot.dof(),
                imported.base,
                imported.tip,
                path.display()
            );
        }
    }
    Ok(())
}

pub fn export_urdf(args: &ExportUrdfArgs) -> Result<()> {
    let path = Path::new(&args.robot);
    let is_file = path.extension().is_some_and(|e| e == "yaml" || e == "yml");
    let urdf = if is_file {
        let robot = robot::load::load_robot_file(path).map_err(|e| anyhow::anyhow!("{e}"))?;
        robot_to_urdf(&robot)
    } else {
        registered_robot_urdf(&args.robot)?
    };
    match &args.output {
        None => out!("{urdf}"),
        Some(out) => {
            write_file(out, &urdf)?;
            errln!("wrote {} to {}", args.robot, out.display());
        }
    }
    Ok(())
}

/// The URDF of a registered robot (`generated::ROBOTS`), from the text of its
/// robot file as it was built.
fn registered_robot_urdf(name: &str) -> Result<String> {
    let Some(info) = generated::ROBOTS.iter().find(|r| r.name == name) else {
        let known: Vec<&str> = generated::ROBOTS.iter().map(|r| r.name).collect();
        let known = if known.is_empty() {
            "none".to_string()
        } else {
            known.join(", ")
        };
        bail!("no robot named `{name}` is registered; registered robots: {known}");
    };
    let robot = robot::load::load_robot_str(info.yaml, Path::new(info.source))
        .map_err(|e| anyhow::anyhow!("robot `{name}`: its robot file does not load: {e}"))?;
    Ok(robot_to_urdf(&robot))
}

/// Refuses to replace `path`, or to put a second robot named `name` (or with the same
/// generated type name) into the folder of robot files `path` goes into: the build
/// would refuse the folder, and the other robot file would be lost or shadowed.
fn check_destination(path: &Path, name: &str) -> Result<()> {
    if path.exists() {
        bail!(
            "{} exists already; give another `-o` file, or `--force` to replace it",
            path.display()
        );
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let type_name = robot::validate::camel_case(name);
    for file in robot::load::robot_files(dir).unwrap_or_default() {
        // a file that does not load fails the build anyway; only names matter here
        let Ok(other) = robot::load::load_robot_file(&file) else {
            continue;
        };
        if other.name == name || robot::validate::camel_case(&other.name) == type_name {
            bail!(
                "robot `{name}` would clash with robot `{}` of {}; give another `--name` (e.g. `--name {name}_urdf`), or `--force` to write it anyway",
                other.name,
                file.display()
            );
        }
    }
    Ok(())
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            anyhow::anyhow!(
                "cannot create the folder {}: {}",
                dir.display(),
                robot::diagnostic::io_reason(&e)
            )
        })?;
    }
    std::fs::write(path, text).map_err(|e| {
        anyhow::anyhow!(
            "cannot write {}: {}",
            path.display(),
            robot::diagnostic::io_reason(&e)
        )
    })
}
