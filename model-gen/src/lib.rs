//! model-gen: the symbolic generator behind rodilc.
//!
//! It starts where the [`robot`] crate ends (a validated [`robot::model::Robot`]) and
//! turns the robot into specialised Rust. Stages, each a plain type that can be tested
//! alone:
//! 1. **derive** (`derive`): the Rodrigues derivation (docs/method.md §1) into an
//!    expression graph (`expr`);
//! 2. **optimise** (`expr`): hash-consing, constant folding, algebraic simplification, CSE;
//! 3. **emit** (`emit`): expression graph → `syn::File` → prettyplease text.
//!
//! [`driver`] runs robot loading and these stages for the build script of `generated`;
//! [`evaluate`] (feature `cli`) evaluates a robot file's dynamics with no build;
//! `fuzzing` (feature `fuzzing`) runs them for the fuzz target `robot_pipeline`.

#![warn(missing_docs)]

pub mod derive;
pub mod driver;
pub mod emit;
#[cfg(feature = "cli")]
pub mod evaluate;
pub mod expr;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
