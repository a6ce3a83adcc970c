//! URDF import and export (issue 5), in the reference-configuration convention
//! of SPEC §1: at `q = 0` every link frame is parallel to the inertial frame, and
//! every vector and tensor is expressed in inertial axes.
//!
//! - [`import`]: a URDF serial chain → [`model_gen::model::Robot`];
//! - [`export`]: a robot → URDF (world-aligned frames, exact `<inertial>`);
//! - [`limits`]: checks an experiment's trajectory against the joint limits.

mod error;
pub mod export;
mod geometry;
pub mod import;
pub mod limits;
mod scan;

pub use error::{Location, Problem, UrdfError};
pub use import::{import_urdf_file, import_urdf_str, ImportOptions, ImportedRobot};
