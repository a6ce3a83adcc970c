//! `rodilc import-urdf` and `rodilc export-urdf`, run as a user would.

mod common;

use common::cli::{rodilc, text};

use std::path::Path;

fn numbers(robot: &robot::model::Robot) -> Vec<f64> {
    let mut out = robot.gravity.to_vec();
    for l in &robot.links {
        out.extend(
            l.joint
                .axis
                .iter()
                .chain(&l.joint.origin)
                .chain(&l.body.com),
        );
        out.extend([l.body.mass, l.armature]);
        out.extend(l.body.inertia.iter().flatten());
    }
    out
}

#[test]
fn import_writes_a_robot_file_to_stdout_or_a_file() {
    let out = rodilc(&["import-urdf", "tests/fixtures/urdf/serial_rpy.urdf"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let yaml = text(&out.stdout);
    let robot = robot::load::load_robot_str(&yaml, Path::new("stdout.yaml")).unwrap();
    assert_eq!(robot.name, "serial_rpy_arm");
    let library = robot::urdf::import_urdf_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/urdf/serial_rpy.urdf"),
        &Default::default(),
    )
    .unwrap();
    // Equal up to the last bit of an axis: the loader re-normalises axes on
    // every load and may move one by an ulp.
    for (x, y) in numbers(&robot).iter().zip(numbers(&library.robot)) {
        assert!((x - y).abs() <= 1e-15 * y.abs().max(1.0), "{x} vs {y}");
    }

    let dir = common::cli::scratch("rodilc-urdf-cli", "import");
    let file = dir.join("robots/arm.yaml");
    let out = rodilc(&[
        "import-urdf",
        "tests/fixtures/urdf/branching_tree.urdf",
        "--tip",
        "left_fore",
        "--name",
        "left_arm",
        "--gravity",
        "0,-9.81,0",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(out.stdout.is_empty());
    let err = text(&out.stderr);
    assert!(
        err.contains("note: joint `right_shoulder` is not on the chain"),
        "{err}"
    );
    assert!(
        err.contains("wrote robot `left_arm` (3 joints, chain `base` -> `left_fore`) to"),
        "{err}"
    );
    let robot = robot::load::load_robot_file(&file).unwrap();
    assert_eq!(robot.name, "left_arm");
    assert_eq!(robot.gravity, [0.0, -9.81, 0.0]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn import_errors_are_clear_and_never_panic() {
    let out = rodilc(&["import-urdf", "tests/fixtures/urdf/branching_tree.urdf"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("candidate tips are `left_fore`, `right_fore`"),
        "{err}"
    );
    let out = rodilc(&["import-urdf", "tests/fixtures/urdf/invalid_zero_axis.urdf"]);
    let err = text(&out.stderr);
    assert!(
        err.contains("invalid_zero_axis.urdf:7:5: joint `j1` <axis>"),
        "{err}"
    );
    let out = rodilc(&[
        "import-urdf",
        "tests/fixtures/urdf/serial_rpy.urdf",
        "--gravity",
        "0,0",
    ]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("--gravity needs three finite numbers"));
    for out in [
        rodilc(&["import-urdf", "no/such.urdf"]),
        rodilc(&["import-urdf", "tests/fixtures/urdf/invalid_cycle.urdf"]),
        rodilc(&["export-urdf", "no_such_robot"]),
    ] {
        assert!(!out.status.success());
        assert!(
            !text(&out.stderr).contains("panicked"),
            "{}",
            text(&out.stderr)
        );
    }
}

#[test]
fn export_writes_any_registered_robot() {
    let out = rodilc(&["export-urdf", "no_such_robot"]);
    let err = text(&out.stderr);
    assert!(
        err.contains("no robot named `no_such_robot` is registered; registered robots: paper_arm,"),
        "{err}"
    );

    let dir = common::cli::scratch("rodilc-urdf-cli", "export");
    let file = dir.join("paper_arm.urdf");
    let out = rodilc(&["export-urdf", "paper_arm", "-o", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let urdf = std::fs::read_to_string(&file).unwrap();
    let back = robot::urdf::import_urdf_str(&urdf, &file, &Default::default()).unwrap();
    let original = robot::load::load_robot_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/paper_arm.yaml"),
    )
    .unwrap();
    let (a, b) = (numbers(&back.robot), numbers(&original));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} vs {y}");
    }
    // A robot file works too, and stdout is the default.
    let out = rodilc(&["export-urdf", "robots/scara_rrp.yaml"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("<robot name=\"scara_rrp\""));
    std::fs::remove_dir_all(dir).unwrap();
}
