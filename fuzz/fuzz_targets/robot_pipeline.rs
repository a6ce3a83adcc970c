//! Robot YAML → load (parse + validate) → derive → emit: `model_gen::fuzzing::robot_pipeline`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| model_gen::fuzzing::robot_pipeline(data));
