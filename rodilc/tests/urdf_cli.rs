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

/// Two joints behind a URDF-style rounded right angle (`rpy="1.5707963268 0 0"`).
const ROUNDED_RIGHT_ANGLE: &str = r#"<?xml version="1.0"?>
<robot name="rounded">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="1.5707963268 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.1 0 0.05"/><mass value="1"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
"#;

#[test]
fn import_snaps_rounding_noise_to_exact_zeros_and_says_so() {
    let dir = common::cli::scratch("rodilc-urdf-cli", "snap");
    let urdf = dir.join("rounded.urdf");
    std::fs::write(&urdf, ROUNDED_RIGHT_ANGLE).unwrap();
    let import = |extra: &[&str]| {
        let mut args = vec!["import-urdf", urdf.to_str().unwrap()];
        args.extend(extra);
        rodilc(&args)
    };
    let out = import(&[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("warning: set 3 near-zero values of 3 fields in 1 links to exact zeros (largest 5.1e-12"),
        "{err}"
    );
    let yaml = text(&out.stdout);
    assert!(yaml.contains("# snapped: link `l2` (joint `j2`): set 1 component of the joint axis to 0 (z = -5.10341"), "{yaml}");
    let (robot, warnings) =
        robot::load::load_robot_str_with_warnings(&yaml, Path::new("snapped.yaml")).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    // z up, then x turned by the right angle: the second axis is -y exactly
    assert_eq!(robot.links[1].joint.axis, [0.0, -1.0, 0.0]);
    assert_eq!(robot.links[1].body.com, [0.1, -0.05, 0.0]);
    assert!(
        !yaml.contains("snap_tolerance"),
        "the default is not written"
    );

    // `--snap-tolerance 0` keeps the noise, and the file says so for the next load
    let out = import(&["--snap-tolerance", "0"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stderr).contains("warning"),
        "{}",
        text(&out.stderr)
    );
    let yaml = text(&out.stdout);
    assert!(yaml.contains("\nsnap_tolerance: 0.0\n"), "{yaml}");
    let kept = robot::load::load_robot_str(&yaml, Path::new("kept.yaml")).unwrap();
    assert_eq!(kept.snap_tolerance, 0.0);
    let axis = kept.links[1].joint.axis;
    assert!(axis[2] != 0.0 && axis[2].abs() < 1e-11, "{axis:?}");

    let out = import(&["--snap-tolerance", "0.01"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("snap tolerance must be between 0 and 1e-3, found 0.01"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn import_refuses_to_replace_a_file_or_clash_with_a_robot_of_the_folder() {
    let dir = common::cli::scratch("rodilc-urdf-cli", "clash");
    let robots = dir.join("robots");
    std::fs::create_dir_all(&robots).unwrap();
    let paper = std::fs::read_to_string(Path::new(common::cli::ROOT).join("robots/paper_arm.yaml"))
        .unwrap();
    std::fs::write(robots.join("paper_arm.yaml"), &paper).unwrap();
    let import = |name: &str, file: &str, force: bool| {
        let out = robots.join(file);
        let mut args = vec![
            "import-urdf",
            "tests/fixtures/urdf/serial_rpy.urdf",
            "--name",
            name,
            "-o",
            out.to_str().unwrap(),
        ];
        if force {
            args.push("--force");
        }
        rodilc(&args)
    };
    // the same robot name in another file of the folder
    let out = import("paper_arm", "imported.yaml", false);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("robot `paper_arm` would clash with robot `paper_arm` of ")
            && err.contains("give another `--name` (e.g. `--name paper_arm_urdf`)"),
        "{err}"
    );
    assert!(!robots.join("imported.yaml").exists());
    // the same generated type name (`planar_2link` and `planar2link` are both `Planar2link`)
    let planar =
        std::fs::read_to_string(Path::new(common::cli::ROOT).join("robots/planar_2link.yaml"))
            .unwrap();
    std::fs::write(robots.join("planar_2link.yaml"), planar).unwrap();
    let out = import("planar2link", "imported.yaml", false);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("robot `planar2link` would clash with robot `planar_2link`"),
        "{}",
        text(&out.stderr)
    );
    // an existing file
    let out = import("serial", "paper_arm.yaml", false);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains(
            "paper_arm.yaml exists already; give another `-o` file, or `--force` to replace it"
        ),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(robots.join("paper_arm.yaml")).unwrap(),
        paper
    );
    // a new name in a new file is written; `--force` replaces
    let out = import("serial", "serial.yaml", false);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = import("serial", "paper_arm.yaml", true);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = robot::load::load_robot_file(&robots.join("paper_arm.yaml")).unwrap();
    assert_eq!(written.name, "serial");
}
