//! rodilc runtime: iterative learning control of a simulated, uncertain robot
//! (docs/method.md §3–§5).
//!
//! Pieces, from the inside out: [`trajectory`] (desired motion), [`control`]
//! (feedback linearisation, PD, learning laws), [`plant`] (the real robot's
//! parameters), [`integrator`] (zero-order-hold integration), [`trial`] (one
//! trial for a SIMD batch of candidate gains), [`pso`] (the particle swarm),
//! [`experiment`] (experiment files), [`run`] (the trial loop of each case),
//! [`output`] (result files and tables) and [`observer`] (hooks for progress
//! bars and recorders, such as the `recording` crate's Rerun recorder); [`dual`] (dual
//! numbers), [`linearise`] (the exact Jacobians of a trial's sample steps) and
//! [`lifted`] (the lifted trial system, model-based learning laws and their
//! convergence certificates); [`law`] (a case's learning law in a run, heuristic or
//! model-based, and its lifted operator), [`certification`] (the certificates of a
//! run's cases: nominal, robust over the uncertainty set, and the simulated plant's);
//! [`machine`] names the machine beside every timing, [`kernel_calls`] counts the generated
//! kernels a computation calls and the operations they do. With the `fuzzing` feature, `fuzzing` holds
//! the body of the fuzz target `experiment`.

#![warn(missing_docs)]

pub mod certification;
pub mod control;
pub mod dual;
pub mod experiment;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
pub mod integrator;
pub mod interrupt;
pub mod kernel_calls;
pub mod lanes;
pub mod law;
pub mod lifted;
pub mod linearise;
pub mod machine;
pub mod observer;
pub mod output;
pub mod plant;
pub mod progress;
pub mod pruning;
pub mod pso;
pub mod run;
pub mod study;
pub mod trajectory;
pub mod trial;
