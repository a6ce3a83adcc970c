//! model-gen: the staged generator behind rodilc.
//!
//! Stages, each a plain type that can be tested alone:
//! 1. **parse** (`parse`): robot YAML text → raw document with source locations;
//! 2. **validate** (`validate`): raw document → [`model::Robot`], collecting every problem;
//! 3. **derive** (`derive`): Rodrigues derivation (SPEC §1) into an expression graph (`expr`);
//! 4. **optimise** (`expr`): hash-consing, constant folding, algebraic simplification, CSE;
//! 5. **emit** (`emit`): expression graph → `syn::File` → prettyplease text.
//!
//! The loader API ([`load`]) runs stages 1 and 2; [`write`] turns a robot back into YAML.

pub mod derive;
pub mod driver;
pub mod emit;
pub mod error;
pub mod expr;
pub mod load;
pub mod model;
pub mod parse;
pub mod shapes;
pub mod validate;
pub mod write;
