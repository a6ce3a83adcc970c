//! Golden snapshot of the paper robot's generated code: any change to the
//! derivation, the simplifier or the emitter that alters the output shows here.
//!
//! After an intended change, update the snapshot with
//! `UPDATE_GOLDEN=1 cargo test -p model-gen --test golden` and review the diff.

use std::path::Path;

#[test]
fn paper_arm_generated_code_matches_snapshot() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let file = root.join("robots/paper_arm.yaml");
    let text = std::fs::read_to_string(&file).unwrap();
    let robot = robot::load::load_robot_str(&text, &file).unwrap();
    let code = model_gen::emit::generate_single(&robot, "robots/paper_arm.yaml", &text);
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/paper_arm.rs");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&golden, &code).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&golden).unwrap_or_default();
    if code != expected {
        let first = code
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(code.lines().count().min(expected.lines().count()));
        panic!(
            "generated code for robots/paper_arm.yaml differs from tests/golden/paper_arm.rs \
             (first difference at line {}); if intended, run \
             `UPDATE_GOLDEN=1 cargo test -p model-gen --test golden` and review the diff",
            first + 1
        );
    }
}
