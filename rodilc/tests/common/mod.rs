//! Shared helpers of the `rodilc` command-line tests.
#![allow(dead_code)]

pub mod cli;
pub mod study;
