//! URDF text (with the base and tip chosen by three header bytes) → import → robot
//! YAML → load: `robot::fuzzing::urdf_import`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| robot::fuzzing::urdf_import(data));
