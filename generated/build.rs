//! Runs model-gen over every `robots/*.yaml` of the workspace and writes the
//! generated dynamics to `$OUT_DIR/robots.rs`. All logic lives in
//! `model_gen::driver`; this script only drives it.

use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = manifest
        .parent()
        .expect("generated/ lives in the workspace")
        .to_path_buf();
    let robots = root.join("robots");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo")).join("robots.rs");
    // Inputs are declared relative to this package (cargo resolves them against it),
    // so a checkout copied or moved elsewhere watches its own files, not the old ones.
    // The files are declared even when loading fails, so fixing one reruns us.
    let relative = |path: &Path| Path::new("..").join(path.strip_prefix(&root).unwrap_or(path));
    println!("cargo:rerun-if-changed={}", relative(&robots).display());
    for file in robot::load::robot_files(&robots).unwrap_or_default() {
        println!("cargo:rerun-if-changed={}", relative(&file).display());
    }
    match model_gen::driver::generate_dir(&robots, &root) {
        Ok(generated) => {
            // e.g. geometry snapped to exact zeros: shown by cargo, the build goes on
            for warning in &generated.warnings {
                for line in warning.to_string().lines() {
                    println!(
                        "cargo::warning={}",
                        line.strip_prefix("warning: ").unwrap_or(line)
                    );
                }
            }
            if let Err(e) = model_gen::driver::write_if_changed(&out, &generated.code) {
                println!("cargo::error=cannot write {}: {e}", out.display());
            }
        }
        Err(errors) => {
            // every line of every diagnostic (with its help) as a `cargo::error=`
            for diagnostic in errors.diagnostics() {
                for line in diagnostic.to_string().lines() {
                    println!(
                        "cargo::error={}",
                        line.strip_prefix("error: ").unwrap_or(line)
                    );
                }
            }
            println!(
                "cargo::error=fix the robot file(s) above; \
                 `cargo run -p model-gen -- check FILE` validates one file"
            );
        }
    }
    // `cargo::error=` alone fails the build (and the script reruns next time), so
    // the script exits normally: a failing exit code would add cargo's "failed to
    // run custom build command" block with the raw script output and a note about
    // backtraces, which reads like a crash
}
