//! robot: the robot-description front end of rodilc.
//!
//! - [`model`]: the validated robot ([`model::Robot`]) and its inertial parameters;
//! - [`diagnostic`]: the one [`Diagnostic`] type of every front end (robot files,
//!   experiment files, `--set` overrides, URDF), with its origin, message and help;
//! - [`yaml`]: the one span-keeping YAML reader (YAML 1.2 core schema) and the
//!   field reader built on it, shared by robot files, experiment files and `--set`;
//! - [`parse`] → [`validate`]: robot YAML → raw document → [`model::Robot`];
//! - [`canonical`]: geometry snapped to exact zeros within a tolerance;
//! - [`input`]: reading an input file as text, with a size limit;
//! - [`load`]: the loader API (text, file, directory); [`write`](mod@write): a robot back to YAML;
//! - [`shapes`]: closed forms of link shapes (docs/method.md §1);
//! - [`urdf`]: URDF import and export;
//! - [`fuzzing`]: the checks and the replay of the fuzz targets of `fuzz/` (and, with
//!   the `fuzzing` feature, the body of `urdf_import`).

#![warn(missing_docs)]

pub mod canonical;
pub mod diagnostic;
pub mod fuzzing;
pub mod input;
pub mod load;
pub mod model;
pub mod parse;
pub mod shapes;
pub mod urdf;
pub mod validate;
pub mod write;
pub mod yaml;

pub use diagnostic::{Diagnostic, LoadError};
