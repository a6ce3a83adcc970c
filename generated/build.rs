//! Runs model-gen over every `robots/*.yaml` of the workspace and writes the
//! generated dynamics to `$OUT_DIR/robots.rs`. All logic lives in
//! `model_gen::driver`; this script only drives it.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = manifest
        .parent()
        .expect("generated/ lives in the workspace")
        .to_path_buf();
    let robots = root.join("robots");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo")).join("robots.rs");
    println!("cargo:rerun-if-changed={}", robots.display());
    // the files are declared even when loading fails, so fixing one reruns us
    for file in model_gen::driver::robot_files(&robots).unwrap_or_default() {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    match model_gen::driver::generate_dir(&robots, &root) {
        Ok(generated) => match model_gen::driver::write_if_changed(&out, &generated.code) {
            Ok(_) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: cannot write {}: {e}", out.display());
                ExitCode::FAILURE
            }
        },
        Err(errors) => {
            // one `cargo::error=` per problem (cargo prints them as errors), and the
            // full text on stderr
            for line in errors
                .to_string()
                .lines()
                .filter(|l| l.starts_with("error: "))
            {
                println!("cargo::error={}", line.trim_start_matches("error: "));
            }
            eprintln!("{errors}");
            eprintln!("note: fix the robot file(s) above; `cargo run -p model-gen -- check FILE` validates one file");
            ExitCode::FAILURE
        }
    }
}
