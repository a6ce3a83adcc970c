//! URDF import and export, in the reference-configuration convention
//! of docs/method.md §1: at `q = 0` every link frame is parallel to the inertial frame, and
//! every vector and tensor is expressed in inertial axes.
//!
//! - [`import`]: a URDF serial chain → [`crate::model::Robot`];
//! - [`export`]: a robot → URDF (world-aligned frames, exact `<inertial>`);

mod error;
pub mod export;
mod geometry;
pub mod import;
pub(crate) mod scan;

pub use error::{position_of_offset, problem, UrdfError};
pub use import::{import_urdf_file, import_urdf_str, ImportOptions, ImportedRobot};
