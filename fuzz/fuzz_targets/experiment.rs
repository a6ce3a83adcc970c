//! Experiment YAML and `--set` overrides → the experiment reader and the checks
//! before a run: `runtime::fuzzing::experiment`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| runtime::fuzzing::experiment(data));
