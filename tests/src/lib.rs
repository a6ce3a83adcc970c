//! Independent numeric references and helpers for the end-to-end tests
//! (docs/method.md §1.10, §2).
//!
//! - [`reference`](mod@reference): RNEA / CRBA / energies / kinematics / Christoffel symbols in plain
//!   nalgebra, sharing no code with model-gen's symbolic derivation;
//! - [`random`]: seeded random robots, parameter sets and states;
//! - [`compare`]: relative comparisons that collect every disagreement;
//! - [`evaluation`]: one robot's dynamics at one state from the interpreter, the
//!   compiled kernels or the reference, and their field-by-field comparison;
//! - [`convert`]: between model-gen's and the generated crate's parameter types;
//! - [`integrate`]: a fixed-step RK4 integrator for the energy-conservation checks.

#![warn(missing_docs)]

pub mod compare;
pub mod convert;
pub mod evaluation;
pub mod integrate;
pub mod random;
pub mod reference;

pub use reference::ReferenceModel;
