//! Bad URDF input: a clear error naming the file, line:col and element, never a
//! panic. Every problem of a file is reported at once.

mod urdf_reference;

use robot::diagnostic::SourcePos;
use robot::urdf::{import_urdf_file, import_urdf_str, ImportOptions, UrdfError};
use std::path::Path;
use urdf_reference::fixture;

fn error_of(file: &str, options: &ImportOptions) -> String {
    match import_urdf_file(&fixture(file), options) {
        Ok(_) => panic!("{file} imported without error"),
        Err(e) => e
            .to_string()
            .replace(&fixture(file).display().to_string(), file),
    }
}

fn default() -> ImportOptions {
    ImportOptions::default()
}

fn tip(tip: &str) -> ImportOptions {
    ImportOptions {
        tip: Some(tip.to_string()),
        ..ImportOptions::default()
    }
}

fn inline_error(text: &str, options: &ImportOptions) -> UrdfError {
    match import_urdf_str(text, Path::new("inline.urdf"), options) {
        Ok(r) => panic!("imported without error: {:?}", r.robot),
        Err(e) => e,
    }
}

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A two-link revolute chain with `extra` spliced in before `</robot>`.
fn chain_with(link2_inertial: &str, joint2: &str, extra: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="link1">{INERTIAL}</link>
  <link name="link2">{link2_inertial}</link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  {joint2}
{extra}</robot>"#
    )
}

const JOINT2: &str = r#"<joint name="j2" type="revolute"><origin xyz="0 0 0.3"/><parent link="link1"/><child link="link2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

#[test]
fn missing_inertial_on_a_moving_link() {
    assert_eq!(
        error_of("invalid_missing_inertial.urdf", &default()),
        "invalid_missing_inertial.urdf:6:3: link `link2`: moved by joint `j2` (joint 2 of the chain), it has no <inertial> and nothing with mass is fixed to it; add an <inertial> with positive mass"
    );
    // An explicit zero mass is named as such.
    let text = chain_with(
        r#"<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#,
        JOINT2,
        "",
    );
    let message = inline_error(&text, &default()).to_string();
    assert!(
        message.starts_with("inline.urdf:4:3: link `link2`: moved by joint `j2`"),
        "{message}"
    );
    assert!(message.contains("it has zero mass"), "{message}");
}

#[test]
fn massless_frames_are_fine_when_merged() {
    // A link without <inertial> fixed to a moving link with mass (a tool frame).
    let text = chain_with(
        INERTIAL,
        JOINT2,
        r#"  <link name="tool0"/>
  <joint name="tool" type="fixed"><parent link="link2"/><child link="tool0"/></joint>
"#,
    );
    let imported = import_urdf_str(&text, Path::new("inline.urdf"), &default()).unwrap();
    assert_eq!(imported.tip, "link2");
    assert_eq!(imported.robot.dof(), 2);
}

#[test]
fn zero_axis() {
    assert_eq!(
        error_of("invalid_zero_axis.urdf", &default()),
        "invalid_zero_axis.urdf:7:5: joint `j1` <axis>: xyz=\"0 0 0\" is not a direction (zero or not finite); give the axis as a nonzero vector such as \"0 0 1\""
    );
}

#[test]
fn unknown_joint_type() {
    assert_eq!(
        error_of("invalid_unknown_joint_type.urdf", &default()),
        "invalid_unknown_joint_type.urdf:5:3: joint `j1`: unknown joint type \"ball\"; expected revolute, continuous, prismatic or fixed"
    );
}

#[test]
fn a_link_with_two_parents_is_a_closed_loop() {
    assert_eq!(
        error_of("invalid_two_parents.urdf", &default()),
        "invalid_two_parents.urdf:7:3: link `link3`: has 2 parent joints (`j3` (line 16), `j4` (line 20)): closed loops and links with several parents are not supported; a URDF must be a tree"
    );
}

#[test]
fn a_cycle_of_joints_is_a_closed_loop() {
    assert_eq!(
        error_of("invalid_cycle.urdf", &default()),
        "invalid_cycle.urdf:13:3: joint `a_to_b`: joints `a_to_b` -> `b_to_c` -> `c_to_a` form a closed loop through links `a`, `b`, `c`; only open chains (trees) are supported"
    );
    let self_loop = chain_with(
        INERTIAL,
        r#"<joint name="j2" type="fixed"><parent link="link2"/><child link="link2"/></joint>"#,
        "",
    );
    let message = inline_error(&self_loop, &default()).to_string();
    assert!(
        message.contains("joint `j2`: connects link `link2` to itself"),
        "{message}"
    );
}

#[test]
fn floating_planar_and_mimic_are_refused_together() {
    let message = error_of("invalid_unsupported_joints.urdf", &default());
    let lines: Vec<&str> = message.lines().collect();
    assert_eq!(lines.len(), 4, "{message}");
    assert_eq!(lines[0], "3 problems in invalid_unsupported_joints.urdf:");
    assert!(lines[1].starts_with("invalid_unsupported_joints.urdf:10:3: joint `world_to_base`: floating joints are not supported"), "{message}");
    assert!(
        lines[2].starts_with(
            "invalid_unsupported_joints.urdf:13:3: joint `slider`: planar joints are not supported"
        ),
        "{message}"
    );
    assert_eq!(
        lines[3],
        "invalid_unsupported_joints.urdf:23:5: joint `j3` <mimic>: mimic joints are not supported: every joint of the chain must be an independent coordinate"
    );
    // Joints above the chosen base do not take part: --base base leaves the
    // planar joint and the mimic joint.
    let from_base = ImportOptions {
        base: Some("base".to_string()),
        ..default()
    };
    let message = error_of("invalid_unsupported_joints.urdf", &from_base);
    assert!(message.starts_with("2 problems"), "{message}");
    assert!(!message.contains("floating"), "{message}");
}

#[test]
fn a_branching_tree_without_tip_lists_the_candidates() {
    assert_eq!(
        error_of("branching_tree.urdf", &default()),
        "branching_tree.urdf: robot: the kinematic tree branches at `torso`, so the chain is ambiguous; choose it with --tip, candidate tips are `left_fore`, `right_fore`"
    );
    let message = error_of("branching_tree.urdf", &tip("hand"));
    assert!(
        message.contains("--tip `hand`: no such link; the links are base, camera_link, head,"),
        "{message}"
    );
    let message = error_of(
        "branching_tree.urdf",
        &ImportOptions {
            base: Some("left_upper".to_string()),
            tip: Some("right_fore".to_string()),
            ..ImportOptions::default()
        },
    );
    assert!(
        message.ends_with("--tip `right_fore`: the tip must be a link below the base `left_upper`; candidate tips are `left_fore`"),
        "{message}"
    );
    // A tip reached only through fixed joints has nothing to move.
    let message = error_of(
        "branching_tree.urdf",
        &ImportOptions {
            base: Some("torso".into()),
            tip: Some("camera_link".into()),
            ..ImportOptions::default()
        },
    );
    assert!(message.contains("link `camera_link`: no revolute, continuous or prismatic joint between the base `torso` and the tip"), "{message}");
}

#[test]
fn structural_mistakes_are_all_reported() {
    let text = r#"<robot name="r">
  <link name="base"/>
  <link name="base"/>
  <link name="link1"/>
  <joint name="j1" type="revolute"><parent link="bsae"/><child link="link1"/></joint>
  <joint name="j1" type="fixed"><parent link="base"/><child link="link9"/></joint>
</robot>"#;
    let err = inline_error(text, &default());
    let problems = err.problems();
    let rendered: Vec<String> = problems
        .iter()
        .map(|p| format!("{}: {}: {}", p.pos().unwrap(), p.field_path, p.message))
        .collect();
    assert_eq!(
        rendered,
        [
            "3:3: link `base`: defined twice (first at line 2); link names must be unique",
            "5:3: joint `j1`: its parent link `bsae` is not defined; add a <link name=\"bsae\"> or fix the name",
            "6:3: joint `j1`: defined twice (first at line 5); joint names must be unique",
            "6:3: joint `j1`: its child link `link9` is not defined; add a <link name=\"link9\"> or fix the name",
        ]
    );
}

#[test]
fn bad_values_are_named() {
    let negative_mass = chain_with(
        r#"<inertial><mass value="-2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        JOINT2,
        "",
    );
    let message = inline_error(&negative_mass, &default()).to_string();
    assert!(
        message.contains("inline.urdf:4:22: link `link2` <inertial>: <mass value=\"-2\"> is negative; masses are positive (kg)"),
        "{message}"
    );

    let swapped = chain_with(
        INERTIAL,
        r#"<joint name="j2" type="prismatic"><parent link="link1"/><child link="link2"/><limit lower="0.5" upper="-0.5" effort="1" velocity="1"/></joint>"#,
        "",
    );
    let message = inline_error(&swapped, &default()).to_string();
    assert!(
        message.contains("joint `j2` <limit>: lower=\"0.5\" is above upper=\"-0.5\"; swap them"),
        "{message}"
    );

    let negative_velocity = chain_with(
        INERTIAL,
        r#"<joint name="j2" type="continuous"><parent link="link1"/><child link="link2"/><limit effort="1" velocity="-3"/></joint>"#,
        "",
    );
    let message = inline_error(&negative_velocity, &default()).to_string();
    assert!(
        message.contains("joint `j2` <limit>: velocity=\"-3\" is negative; limits are magnitudes"),
        "{message}"
    );

    let not_a_number = chain_with(INERTIAL, &JOINT2.replace("0 0 0.3", "0 zero 0.3"), "");
    let message = inline_error(&not_a_number, &default()).to_string();
    assert!(
        message.starts_with("inline.urdf: robot: urdf-rs cannot read the file:"),
        "{message}"
    );

    let bad_rotor = chain_with(
        INERTIAL,
        JOINT2,
        r#"<transmission name="t"><joint name="j2"/><actuator name="m"><drake:rotor_inertia value="lots"/></actuator></transmission>
"#,
    )
    .replace("<robot name=\"r\">", "<robot name=\"r\" xmlns:drake=\"http://drake.mit.edu\">");
    let message = inline_error(&bad_rotor, &default()).to_string();
    assert!(
        message.contains(
            "transmission `t` <drake:rotor_inertia>: value=\"lots\" is not a nonnegative number"
        ),
        "{message}"
    );

    let bad_name = ImportOptions {
        name: Some("My Arm".to_string()),
        ..default()
    };
    let message = inline_error(&chain_with(INERTIAL, JOINT2, ""), &bad_name).to_string();
    assert!(
        message.contains("--name `My Arm`: robot name `My Arm` is not a snake_case identifier; use lowercase ascii letters"),
        "{message}"
    );

    // What only the robot-file validation sees is reported with the URDF names.
    let flat = chain_with(
        r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/></inertial>"#,
        JOINT2,
        "",
    );
    let message = inline_error(&flat, &default()).to_string();
    assert!(
        // at link2's <inertial>: line 4, after `  <link name="link2">`
        message.starts_with("inline.urdf:4:22: link `link2` (moved by joint `j2`): the converted robot is invalid: links[1].body.inertia: inertia breaks the triangle inequality"),
        "{message}"
    );
    assert!(
        message.ends_with("check the <inertial> of this link and of the links fixed to it"),
        "{message}"
    );
}

#[test]
fn not_a_urdf() {
    let err = inline_error(
        "<robot name=\"r\">\n  <link name=\"a\">\n</robot>",
        &default(),
    );
    let p = &err.problems()[0];
    assert!(p.message.starts_with("malformed XML"), "{p:?}");
    assert_eq!(p.line(), Some(3));

    let err = inline_error(
        "<?xml version=\"1.0\"?>\n<sdf version=\"1.7\"><model name=\"m\"/></sdf>",
        &default(),
    );
    assert_eq!(
        err.to_string(),
        "inline.urdf:2:1: <sdf>: the root element must be <robot>; is this a URDF file?"
    );

    let err = inline_error("", &default());
    assert_eq!(
        err.to_string(),
        "inline.urdf: xml: the file has no <robot> element; is this a URDF file?"
    );

    let xacro = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="l" value="0.3"/>
  <link name="a"/>
</robot>"#;
    let err = inline_error(xacro, &default());
    assert_eq!(
        err.problems()[0],
        robot::diagnostic::Diagnostic::at(
            Path::new("inline.urdf"),
            SourcePos::new(2, 3),
            "<xacro:property>",
            "this is an unexpanded xacro file; expand it first (`xacro robot.urdf.xacro > robot.urdf`)"
        )
    );

    let missing = import_urdf_file(Path::new("/nonexistent/arm.urdf"), &default()).unwrap_err();
    assert!(
        missing
            .to_string()
            .starts_with("/nonexistent/arm.urdf: cannot read the file:"),
        "{missing}"
    );
}

/// Every prefix of a valid file, and a few corruptions of it, give an error or
/// a robot: never a panic.
#[test]
fn truncated_and_corrupted_files_never_panic() {
    let text = std::fs::read_to_string(fixture("gantry_fixed_links.urdf")).unwrap();
    let mut errors = 0;
    for cut in (0..text.len()).step_by(7) {
        if !text.is_char_boundary(cut) {
            continue;
        }
        if import_urdf_str(&text[..cut], Path::new("cut.urdf"), &default()).is_err() {
            errors += 1;
        }
    }
    assert!(errors > 100);
    for (from, to) in [
        ("type=\"prismatic\"", "type=\"\""),
        ("<parent link=\"carriage\"/>", ""),
        ("<child link=\"boom\"/>", ""),
        ("xyz=\"1 0 0\"", "xyz=\"1 0\""),
        ("value=\"6.0\"", "value=\"NaN\""),
        ("ixx=\"0.08\"", "ixx=\"inf\""),
        ("rpy=\"0 0 0.4\"", "rpy=\"0 0 inf\""),
        ("name=\"rail\"", "name=\"\""),
    ] {
        let corrupted = text.replacen(from, to, 1);
        assert_ne!(corrupted, text, "{from}");
        let result = import_urdf_str(&corrupted, Path::new("bad.urdf"), &default());
        assert!(result.is_err(), "{from} -> {to} imported");
    }
}

/// Deep nesting is refused before the recursive URDF reader could exhaust the stack.
#[test]
fn deeply_nested_elements_are_refused() {
    let depth = 20_000;
    let text = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    );
    let err = inline_error(&text, &default());
    let p = &err.problems()[0];
    assert_eq!(p.field_path, "<a>");
    assert!(
        p.message
            .starts_with("elements are nested more than 64 levels deep"),
        "{err}"
    );
    assert_eq!(p.line(), Some(1));
}

/// Mimic, floating and planar joints off the chosen chain are held at q = 0 with a
/// note, one per joint (a gripper finger mimicking its twin, beside an arm imported
/// up to the hand; a mimic joint on the fixed base); on the chain they are refused.
#[test]
fn unsupported_joints_off_the_chain_are_merged_with_a_note() {
    let extra = format!(
        r#"<link name="finger">{INERTIAL}</link>
  <link name="camera">{INERTIAL}</link>
  <link name="flap">{INERTIAL}</link>
  <joint name="finger_joint" type="prismatic"><parent link="link1"/><child link="finger"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="j1"/></joint>
  <joint name="camera_mount" type="floating"><parent link="link1"/><child link="camera"/></joint>
  <joint name="flap_joint" type="revolute"><parent link="base"/><child link="flap"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>
"#
    );
    let text = chain_with(INERTIAL, JOINT2, &extra);
    let imported = import_urdf_str(&text, Path::new("inline.urdf"), &tip("link2")).unwrap();
    assert_eq!(imported.joint_names, ["j1", "j2"]);
    let notes_on = |joint: &str| -> Vec<&String> {
        let quoted = format!("`{joint}`");
        imported
            .notes
            .iter()
            .filter(|n| n.contains(&quoted))
            .collect()
    };
    assert_eq!(
        notes_on("finger_joint"),
        ["the mimic joint `finger_joint` is off the chain from `base` to `link2`: it is held at its zero position and link `finger` is merged into the body of `link1`"],
        "{:?}",
        imported.notes
    );
    assert_eq!(
        notes_on("flap_joint"),
        ["the mimic joint `flap_joint` is off the chain from `base` to `link2`: it is held at its zero position and link `flap` belongs to the fixed base"],
        "{:?}",
        imported.notes
    );
    let camera = notes_on("camera_mount");
    assert!(
        camera.len() == 1
            && camera[0].starts_with("the floating joint `camera_mount` is off the chain"),
        "{:?}",
        imported.notes
    );
    // the same mimic joint on the chain is refused
    let message = inline_error(&text, &tip("finger")).to_string();
    assert!(
        message.contains("joint `finger_joint` <mimic>: mimic joints are not supported"),
        "{message}"
    );
}
