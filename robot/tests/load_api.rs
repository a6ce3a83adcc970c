//! The public loader API: collecting every problem, the message format, directories
//! (ordering, duplicate names across files), I/O problems, and the accepted forms and
//! defaults of the robot format (robots/README.md).

use std::path::{Path, PathBuf};

use robot::diagnostic::LoadError;
use robot::load::{load_robot_dir, load_robot_file, load_robot_sources, load_robot_str};
use robot::model::{JointKind, Robot, Shape};

const VALID: &str = "\
name: test_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.001, xz: 0.0, yz: 0.0 }
  - name: link2
    joint: { type: prismatic, axis: [1, 0, 0], origin: [0.2, 0, 0] }
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
";

fn load(text: &str) -> Result<Robot, LoadError> {
    load_robot_str(text, Path::new("mem.yaml"))
}

fn load_ok(text: &str) -> Robot {
    load(text).unwrap_or_else(|e| panic!("{e}\n---\n{text}"))
}

/// A scratch directory under the system temp dir, removed on drop.
struct ScratchDir(PathBuf);

impl ScratchDir {
    fn new(tag: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("model-gen-load-api-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        ScratchDir(dir)
    }
    fn write(&self, name: &str, content: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, content).unwrap();
        p
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn the_valid_text_loads() {
    let r = load_ok(VALID);
    assert_eq!(r.name, "test_arm");
    assert_eq!(r.source, Path::new("mem.yaml"));
    assert_eq!(r.links[1].joint.kind, JointKind::Prismatic);
    assert_eq!(r.links[0].body.inertia[0][1], 0.001);
    assert_eq!(r.links[0].body.inertia[1][0], 0.001);
}

#[test]
fn a_file_with_three_problems_reports_all_three() {
    let text = VALID
        .replace("      mass: 2.0", "      mass: -2.0") // line 7
        .replace("type: prismatic", "type: slider") // line 11
        .replace("gravity: [0.0, 0.0, -9.81]", "gravity: [0.0, 0.0, .nan]"); // line 2
    let err = load(&text).unwrap_err();
    let got: Vec<(Option<usize>, &str)> = err
        .diagnostics()
        .iter()
        .map(|d| (d.line(), d.field_path()))
        .collect();
    assert_eq!(
        got,
        [
            (Some(2), "gravity[2]"),
            (Some(7), "links[0].body.mass"),
            (Some(11), "links[1].joint.type"),
        ],
        "{err}"
    );
    assert!(err.diagnostics()[0].message().contains("finite"));
    assert!(err.diagnostics()[1].message().contains("must be positive"));
    assert!(err.diagnostics()[2]
        .message()
        .contains("unknown joint type `slider`"));
    assert_eq!(err.to_string().matches("error: mem.yaml:").count(), 3);
}

#[test]
fn structural_and_semantic_problems_are_reported_together() {
    let text = VALID
        .replace("      com: [0.1, 0.0, 0.0]", "      com: [0.1, 0.0]") // line 8, structural
        .replace("length: 0.4", "length: -0.4") // line 12, semantic
        .replace("  - name: link2", "  - name: link2\n    colour: blue"); // line 11, unknown
    let err = load(&text).unwrap_err();
    let lines: Vec<Option<usize>> = err.diagnostics().iter().map(|d| d.line()).collect();
    assert_eq!(lines, [Some(8), Some(11), Some(13)], "{err}");
}

#[test]
fn message_format_is_file_line_column_field_message_then_help() {
    let err = load(&VALID.replace("      mass: 2.0", "      mass: -2.0")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "error: mem.yaml:7:13: links[0].body.mass: mass must be positive, found -2.0\n  help: give the link's mass in kg, e.g. `mass: 2.0`"
    );
    let d = &err.diagnostics()[0];
    assert_eq!(d.file(), Path::new("mem.yaml"));
    assert_eq!((d.line(), d.column()), (Some(7), Some(13)));
}

#[test]
fn unknown_field_suggests_the_intended_one() {
    let err = load(&VALID.replace("      com:", "      cmo:")).unwrap_err();
    let unknown = err
        .diagnostics()
        .iter()
        .find(|d| d.message() == "unknown field `cmo`")
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        unknown.help().unwrap().starts_with("did you mean `com`?"),
        "{err}"
    );
    // ... and the now missing `com` is reported as well.
    assert!(err
        .diagnostics()
        .iter()
        .any(|d| d.message() == "missing field `com`" && d.field_path() == "links[0].body"));
}

#[test]
fn defaults_forms_and_normalisation() {
    let text = "\
name: forms
gravity: [0, 0, -9.81]
links:
  - name: a
    joint: { type: revolute, axis: [0, 0, 2] }
    body: { mass: 1, com: [0, 0, 0], inertia: { xx: 1, yy: 1, zz: 1 } }
  - name: b
    joint:
      type: revolute
      axis: [1, 1, 0]
      origin: &o [0.5, 0, 0]
      limits: { lower: -1.5, upper: 1.5 }
    armature: 0.25
    body:
      mass: 2
      com: *o
      inertia:
        - [0.1, 0.01, 0.0]
        - [0.01, 0.2, 0.0]
        - [0.0, 0.0, 0.25]
  - name: c
    joint: { type: prismatic, axis: [0, 0, -3] }
    frustum: { direction: [0, 3, 4], length: 0.5, base_radius: 0.1, tip_radius: 0.1, density: 1000 }
";
    let r = load_ok(text);
    let [a, b, c] = &r.links[..] else {
        panic!("three links")
    };
    // Integers are numbers; the origin and armature default to zero; products to zero.
    assert_eq!(a.joint.origin, [0.0; 3]);
    assert_eq!(a.armature, 0.0);
    assert_eq!(
        a.body.inertia,
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );
    assert_eq!(a.joint.limits, Default::default());
    // Axes are normalised.
    assert_eq!(a.joint.axis, [0.0, 0.0, 1.0]);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((b.joint.axis[0] - h).abs() < 1e-15 && (b.joint.axis[1] - h).abs() < 1e-15);
    assert_eq!(c.joint.axis, [0.0, 0.0, -1.0]);
    // Aliases, limits, armature, and the matrix form of the inertia.
    assert_eq!(b.joint.origin, [0.5, 0.0, 0.0]);
    assert_eq!(b.body.com, [0.5, 0.0, 0.0]);
    assert_eq!(
        (b.joint.limits.lower, b.joint.limits.upper),
        (Some(-1.5), Some(1.5))
    );
    assert_eq!(b.joint.limits.velocity, None);
    assert_eq!(b.armature, 0.25);
    assert_eq!(
        b.body.inertia,
        [[0.1, 0.01, 0.0], [0.01, 0.2, 0.0], [0.0, 0.0, 0.25]]
    );
    // Frustum by density, direction normalised to (0, 0.6, 0.8).
    let volume = std::f64::consts::PI * 0.01 * 0.5;
    assert!((c.body.mass - 1000.0 * volume).abs() < 1e-12);
    let Some(Shape::Frustum { direction, .. }) = c.shape else {
        panic!("frustum shape")
    };
    assert!((direction[1] - 0.6).abs() < 1e-15 && (direction[2] - 0.8).abs() < 1e-15);
    assert!((c.body.com[1] - 0.15).abs() < 1e-15 && (c.body.com[2] - 0.2).abs() < 1e-15);
}

#[test]
fn matrix_and_component_forms_agree() {
    let components = load_ok(VALID);
    let matrix = load_ok(&VALID.replace(
        "inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.001, xz: 0.0, yz: 0.0 }",
        "inertia: [[0.01, 0.001, 0.0], [0.001, 0.02, 0.0], [0.0, 0.0, 0.02]]",
    ));
    assert_eq!(components, matrix);
}

#[test]
fn directory_loads_yaml_and_yml_sorted_by_file_name_and_ignores_other_files() {
    let dir = ScratchDir::new("order");
    dir.write("b.yml", VALID.replace("test_arm", "bravo").as_bytes());
    dir.write("a.yaml", VALID.replace("test_arm", "alpha").as_bytes());
    dir.write("c.yaml", VALID.replace("test_arm", "charlie").as_bytes());
    dir.write("notes.txt", b"not a robot: [");
    dir.write("README.md", b"# robots");
    let names: Vec<String> = load_robot_dir(&dir.0)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|r| r.name)
        .collect();
    assert_eq!(names, ["alpha", "bravo", "charlie"]);
}

#[test]
fn directory_sources_keep_each_file_text_and_list_exactly_the_files_read() {
    let dir = ScratchDir::new("sources");
    let bravo = VALID.replace("test_arm", "bravo");
    let alpha = format!("# first robot\n{}", VALID.replace("test_arm", "alpha"));
    let b = dir.write("b.yml", bravo.as_bytes());
    let a = dir.write("a.yaml", alpha.as_bytes());
    dir.write("notes.txt", b"not a robot: [");
    let loaded = load_robot_sources(&dir.0).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.files, [a.clone(), b.clone()]);
    let got: Vec<(&str, &str, &Path)> = loaded
        .robots
        .iter()
        .map(|r| {
            (
                r.robot.name.as_str(),
                r.text.as_str(),
                r.robot.source.as_path(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("alpha", alpha.as_str(), a.as_path()),
            ("bravo", bravo.as_str(), b.as_path())
        ]
    );
}

#[test]
fn directory_reports_two_files_defining_the_same_robot_naming_both() {
    let dir = ScratchDir::new("dup");
    let first = dir.write("first.yaml", VALID.as_bytes());
    let second = dir.write("second.yaml", format!("# copy\n{VALID}").as_bytes());
    let err = load_robot_dir(&dir.0).unwrap_err();
    assert_eq!(err.len(), 1, "{err}");
    let d = &err.diagnostics()[0];
    assert_eq!(d.file(), second);
    assert_eq!(
        (d.line(), d.column(), d.field_path()),
        (Some(2), Some(7), "name")
    );
    assert!(
        d.message().contains(&format!(
            "robot `test_arm` is already defined in {}:1:7",
            first.display()
        )),
        "{err}"
    );
}

#[test]
fn directory_reports_names_that_give_the_same_type_name() {
    let dir = ScratchDir::new("camel");
    dir.write("a.yaml", VALID.replace("test_arm", "arm_2link").as_bytes());
    dir.write("b.yaml", VALID.replace("test_arm", "arm2link").as_bytes());
    let err = load_robot_dir(&dir.0).unwrap_err();
    assert_eq!(err.len(), 1, "{err}");
    assert!(
        err.diagnostics()[0]
            .message()
            .contains("gets the same type name `Arm2link` as robot `arm_2link`"),
        "{err}"
    );
}

#[test]
fn directory_collects_the_problems_of_every_file() {
    let dir = ScratchDir::new("many");
    let bad1 = dir.write("one.yaml", VALID.replace("mass: 2.0", "mass: 0").as_bytes());
    dir.write("two.yaml", VALID.replace("test_arm", "fine").as_bytes());
    let bad3 = dir.write(
        "three.yaml",
        VALID
            .replace("test_arm", "three")
            .replace("revolute", "rotary")
            .as_bytes(),
    );
    let err = load_robot_dir(&dir.0).unwrap_err();
    let files: Vec<&Path> = err.diagnostics().iter().map(|d| d.file()).collect();
    assert_eq!(files, [bad1.as_path(), bad3.as_path()], "{err}");
}

#[test]
fn missing_files_and_directories_are_diagnostics() {
    let err = load_robot_file(Path::new("/nonexistent/robot.yaml")).unwrap_err();
    let d = &err.diagnostics()[0];
    assert_eq!(d.line(), None);
    assert!(
        d.message()
            .starts_with("cannot read robot file: no such file"),
        "{err}"
    );
    assert!(err
        .to_string()
        .starts_with("error: /nonexistent/robot.yaml: cannot read"));
    let err = load_robot_dir(Path::new("/nonexistent/robots")).unwrap_err();
    assert!(err.diagnostics()[0]
        .message()
        .starts_with("cannot read robot directory"));
}

#[test]
fn non_utf8_file_points_at_the_bad_byte() {
    let dir = ScratchDir::new("utf8");
    let mut bytes = VALID.as_bytes().to_vec();
    let at = VALID.find("link1").unwrap() + 2; // line 4, column 13: after "  - name: li"
    bytes.insert(at, 0xff);
    let file = dir.write("bad.yaml", &bytes);
    let err = load_robot_file(&file).unwrap_err();
    let d = &err.diagnostics()[0];
    assert_eq!((d.line(), d.column()), (Some(4), Some(13)), "{err}");
    assert_eq!(d.message(), "file is not valid utf-8");
}

/// What a URDF's rounded `π/2` leaves in rotated values: `cos(1.5707963268)`.
const NOISY: &str = "\
name: noisy_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, -5.1e-12, 0.0]
      inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 1e-14, xz: 0.0, yz: 0.0 }
  - name: link2
    joint: { type: revolute, axis: [-5.1e-12, 1, 0], origin: [0.4, 0, 2e-12] }
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
";

#[test]
fn near_zero_geometry_is_snapped_with_a_warning_at_each_field() {
    let (robot, warnings) =
        robot::load::load_robot_str_with_warnings(NOISY, Path::new("mem.yaml")).unwrap();
    assert_eq!(robot.links[0].body.com, [0.1, 0.0, 0.0]);
    assert_eq!(robot.links[0].body.inertia[0][1], 0.0);
    assert_eq!(robot.links[0].body.inertia[1][0], 0.0);
    assert_eq!(robot.links[1].joint.axis, [0.0, 1.0, 0.0]);
    assert_eq!(robot.links[1].joint.origin, [0.4, 0.0, 0.0]);
    let rendered: Vec<String> = warnings.iter().map(ToString::to_string).collect();
    let headlines: Vec<String> = warnings.iter().map(|w| w.headline()).collect();
    assert_eq!(
        headlines,
        [
            "mem.yaml:8:12: links[0].body.com: set 1 component of the centre of mass to 0 (y = -5.1e-12; each within 4.0e-10 of zero)",
            "mem.yaml:9:16: links[0].body.inertia: set 1 component of the products of inertia to 0 (xy = 1e-14; each within 2.0e-11 of zero)",
            "mem.yaml:11:36: links[1].joint.axis: set 1 component of the joint axis to 0 (x = -5.1e-12; each within 1.0e-9 of zero)",
            "mem.yaml:11:62: links[1].joint.origin: set 1 component of the joint origin to 0 (z = 2e-12; each within 4.0e-10 of zero)",
        ],
        "{rendered:#?}"
    );
    assert!(
        rendered[0].starts_with("warning: mem.yaml:8:12: "),
        "{}",
        rendered[0]
    );
    assert!(
        rendered[0].contains("\n  help: write exact zeros"),
        "{}",
        rendered[0]
    );
    // the plain loader gives the same robot; a zero tolerance keeps the file's values
    assert_eq!(load_ok(NOISY), robot);
    let kept = load_ok(&NOISY.replace("links:", "snap_tolerance: 0\nlinks:"));
    assert_eq!(kept.links[1].joint.origin, [0.4, 0.0, 2e-12]);
    assert_eq!(kept.links[0].body.com, [0.1, -5.1e-12, 0.0]);
    // exact files load without warnings
    let (_, none) =
        robot::load::load_robot_str_with_warnings(VALID, Path::new("mem.yaml")).unwrap();
    assert!(none.is_empty(), "{none:?}");
}
