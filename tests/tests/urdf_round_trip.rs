//! Export and round trips: robot → URDF → robot preserves the model
//! exactly, and URDF → robot → URDF preserves the URDF's dynamics.

mod urdf_reference;

use model_gen::derive::{derive, DeriveOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::model::{Robot, Shape};
use robot::urdf::export::{joint_name, robot_to_urdf};
use robot::urdf::{import_urdf_file, import_urdf_str, ImportOptions, ImportedRobot};
use std::path::Path;
use urdf_reference::{assert_close, fixture, Tree};

/// A robot exercising every feature the export writes, loaded like any robot
/// file: frustum shapes along oblique directions, armature, a prismatic joint,
/// partial and full limits, an explicit body with off-diagonal inertia, and
/// gravity that is not `-z`.
const TEST_ROBOT: &str = r#"
name: export_test_arm
gravity: [0.5, -0.2, -9.7]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0], limits: { lower: -3.0 } }
    armature: 1.0
    frustum: { direction: [0, 0, 1], length: 0.5, base_radius: 0.05, tip_radius: 0.04, mass: 4.0 }
  - name: link2
    joint: { type: revolute, axis: [0, 1, 0], origin: [0, 0, 0.5],
             limits: { lower: -1.2, upper: 2.3, velocity: 1.5, effort: 80 } }
    armature: 0.7
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, density: 2700 }
  - name: slider
    joint: { type: prismatic, axis: [1, -1, 1], origin: [0.4, 0.01, -0.02], limits: { lower: -0.1, upper: 0.25 } }
    frustum: { direction: [1, -1, 1], length: 0.3, base_radius: 0.03, tip_radius: 0.02, mass: 0.7 }
  - name: wrist
    joint: { type: revolute, axis: [-0.6, 0, 0.8], origin: [0.1, 0.1, 0.1], limits: { velocity: 6.0 } }
    armature: 0.05
    body:
      mass: 0.3
      com: [0.0, 0.0, -0.03]
      inertia: { xx: 0.0002, yy: 0.00025, zz: 0.0001, xy: 0.00001, xz: 0.0, yz: -0.00002 }
"#;

fn test_robot() -> Robot {
    robot::load::load_robot_str(TEST_ROBOT, Path::new("robots/export_test_arm.yaml")).unwrap()
}

fn reimport(urdf: &str) -> ImportedRobot {
    import_urdf_str(urdf, Path::new("exported.urdf"), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n{urdf}"))
}

/// Every number of the model, link by link.
fn model_numbers(robot: &Robot) -> Vec<f64> {
    let mut out = robot.gravity.to_vec();
    for l in &robot.links {
        out.extend(l.joint.axis);
        out.extend(l.joint.origin);
        out.push(l.armature);
        out.push(l.body.mass);
        out.extend(l.body.com);
        out.extend(l.body.inertia.iter().flatten());
    }
    out
}

fn assert_same_model(what: &str, a: &Robot, b: &Robot, tol: f64) {
    let names = |r: &Robot| {
        r.links
            .iter()
            .map(|l| (l.name.clone(), l.joint.kind, l.joint.limits))
            .collect::<Vec<_>>()
    };
    assert_eq!(names(a), names(b), "{what}: names, kinds or limits differ");
    assert_close(what, &model_numbers(a), &model_numbers(b), tol);
}

fn random_states(n: usize, seed: u64) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = |r: f64| {
        (0..n)
            .map(|_| rng.random_range(-r..r))
            .collect::<Vec<f64>>()
    };
    (0..20).map(|_| (v(3.0), v(2.0), v(3.0))).collect()
}

fn assert_same_dynamics(what: &str, a: &Robot, b: &Robot, tol: f64) {
    let (da, db) = (
        derive(a, &DeriveOptions::default()),
        derive(b, &DeriveOptions::default()),
    );
    let (pa, pb) = (a.nominal_params(), b.nominal_params());
    for (q, qd, qdd) in random_states(a.dof(), 5) {
        let (ea, eb) = (
            da.evaluate(&pa, &q, &qd, &qdd, &[]),
            db.evaluate(&pb, &q, &qd, &qdd, &[]),
        );
        let flat = |m: &Vec<Vec<f64>>| m.iter().flatten().copied().collect::<Vec<f64>>();
        assert_close(
            &format!("{what}: a(q)"),
            &flat(&ea.mass_matrix),
            &flat(&eb.mass_matrix),
            tol,
        );
        assert_close(
            &format!("{what}: K"),
            &ea.coriolis_centrifugal,
            &eb.coriolis_centrifugal,
            tol,
        );
        assert_close(&format!("{what}: Qg"), &ea.gravity, &eb.gravity, tol);
        assert_close(
            &format!("{what}: Qu"),
            &ea.inverse_dynamics,
            &eb.inverse_dynamics,
            tol,
        );
    }
}

#[test]
fn robot_to_urdf_to_robot_is_exact() {
    let robot = test_robot();
    let urdf = robot_to_urdf(&robot);
    let back = reimport(&urdf);
    assert_eq!(back.robot.name, "export_test_arm");
    assert_eq!(
        back.joint_names,
        ["link1_joint", "link2_joint", "slider_joint", "wrist_joint"]
    );
    assert_same_model("robot -> URDF -> robot", &robot, &back.robot, 1e-12);
    // Numbers are written in shortest round-trip form: masses, tensors and
    // armatures come back bit for bit. (Axes may move by an ulp: the loader
    // normalises `[-0.5999999999999999, 0, 0.8]` to `[-0.6, 0, 0.8000000000000002]`.)
    for (a, b) in robot.links.iter().zip(&back.robot.links) {
        assert_eq!(a.body.mass, b.body.mass);
        assert_eq!(a.body.inertia, b.body.inertia);
        assert_eq!(a.armature, b.armature);
    }
    assert_same_dynamics("robot -> URDF -> robot", &robot, &back.robot, 1e-12);
    // The missing velocity/effort limits were written as the 0 placeholder.
    assert!(
        back.notes
            .iter()
            .any(|n| n.contains("joint `slider_joint`: velocity=\"0\"")),
        "{:?}",
        back.notes
    );
}

#[test]
fn exported_urdf_has_world_aligned_frames_exact_inertials_and_shapes() {
    let robot = test_robot();
    let text = robot_to_urdf(&robot);
    let urdf = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(urdf.links.len(), 5);
    assert!(
        text.contains("<rodilc:gravity xyz=\"0.5 -0.2 -9.7\"/>"),
        "{text}"
    );
    assert_eq!(urdf.links[0].name, "base_link");
    let kinds: Vec<_> = urdf.joints.iter().map(|j| j.joint_type.clone()).collect();
    assert_eq!(
        kinds,
        [
            urdf_rs::JointType::Revolute,
            urdf_rs::JointType::Revolute,
            urdf_rs::JointType::Prismatic,
            urdf_rs::JointType::Continuous
        ]
    );
    for (i, joint) in urdf.joints.iter().enumerate() {
        assert_eq!(joint.name, joint_name(&robot, i));
        assert_eq!(joint.origin.rpy.0, [0.0; 3]);
        assert_eq!(joint.origin.xyz.0, robot.links[i].joint.origin);
        assert_eq!(joint.axis.xyz.0, robot.links[i].joint.axis);
    }
    assert_eq!(
        (urdf.joints[1].limit.lower, urdf.joints[1].limit.upper),
        (-1.2, 2.3)
    );
    assert_eq!(
        (urdf.joints[1].limit.velocity, urdf.joints[1].limit.effort),
        (1.5, 80.0)
    );
    for (i, link) in urdf.links[1..].iter().enumerate() {
        let body = &robot.links[i].body;
        assert_eq!(link.inertial.origin.xyz.0, body.com);
        assert_eq!(link.inertial.origin.rpy.0, [0.0; 3]);
        assert_eq!(link.inertial.mass.value, body.mass);
        let j = &link.inertial.inertia;
        assert_eq!(
            [j.ixx, j.iyy, j.izz, j.ixy, j.ixz, j.iyz],
            [
                body.inertia[0][0],
                body.inertia[1][1],
                body.inertia[2][2],
                body.inertia[0][1],
                body.inertia[0][2],
                body.inertia[1][2]
            ]
        );
        // The cylinder lies along the frustum: its z axis is the direction,
        // its centre halfway along, its length the frustum's.
        let Some(Shape::Frustum {
            direction,
            length,
            base_radius,
            tip_radius,
        }) = robot.links[i].shape
        else {
            assert!(link.visual.is_empty() && link.collision.is_empty());
            continue;
        };
        assert_eq!((link.visual.len(), link.collision.len()), (1, 1));
        let visual = &link.visual[0];
        let r = urdf_reference::urdf_origin([0.0; 3], visual.origin.rpy.0);
        let z = r.fixed_view::<3, 1>(0, 2).into_owned();
        assert_close("cylinder axis", z.as_slice(), &direction, 1e-12);
        assert_close(
            "cylinder centre",
            &visual.origin.xyz.0,
            &direction.map(|d| 0.5 * length * d),
            1e-15,
        );
        let urdf_rs::Geometry::Cylinder { radius, length: l } = visual.geometry else {
            panic!("visual is not a cylinder")
        };
        assert_eq!((radius, l), (0.5 * (base_radius + tip_radius), length));
        let urdf_rs::Geometry::Cylinder { radius, .. } = link.collision[0].geometry else {
            panic!("collision is not a cylinder")
        };
        assert_eq!(radius, base_radius.max(tip_radius));
    }
    // Armature is written with Drake's extension, for the joints that have one.
    assert_eq!(text.matches("<drake:rotor_inertia value=").count(), 3);
    assert!(text.contains("<drake:rotor_inertia value=\"0.7\"/>"));
    assert!(text.contains("xmlns:drake=\"http://drake.mit.edu\""));
}

/// URDF → robot → URDF → robot: the second import equals the first, and the
/// exported URDF has the same dynamics as the original, on its own frames.
#[test]
fn urdf_to_robot_to_urdf_preserves_the_dynamics() {
    // (file, tip, reference base link, chain joints, armature per joint)
    type Case<'a> = (
        &'a str,
        Option<&'a str>,
        &'a str,
        &'a [&'a str],
        &'a [(&'a str, f64)],
    );
    let cases: &[Case] = &[
        (
            "serial_rpy.urdf",
            None,
            "world",
            &["shoulder_yaw", "shoulder_pitch", "elbow"],
            &[],
        ),
        (
            "gantry_fixed_links.urdf",
            None,
            "base_link",
            &["rail", "turret", "extend", "wrist"],
            &[("turret", 0.5), ("rail", 0.3)],
        ),
        (
            "branching_tree.urdf",
            Some("right_fore"),
            "base",
            &["torso_yaw", "right_shoulder", "right_slide"],
            &[],
        ),
    ];
    for &(file, tip, base, chain, armature) in cases {
        let options = ImportOptions {
            tip: tip.map(str::to_string),
            ..ImportOptions::default()
        };
        let first = import_urdf_file(&fixture(file), &options).unwrap();
        let exported = robot_to_urdf(&first.robot);
        let second = reimport(&exported);
        assert_same_model(
            &format!("{file}: URDF -> robot -> URDF -> robot"),
            &first.robot,
            &second.robot,
            1e-12,
        );

        let original = Tree::from_urdf(
            &urdf_rs::read_file(fixture(file)).unwrap(),
            base,
            chain,
            armature,
        );
        let exported_urdf = urdf_rs::read_from_string(&exported).unwrap();
        let names: Vec<String> = (0..first.robot.dof())
            .map(|i| joint_name(&first.robot, i))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let exported_armature: Vec<(&str, f64)> = names
            .iter()
            .zip(&first.robot.links)
            .map(|(n, l)| (*n, l.armature))
            .collect();
        let again = Tree::from_urdf(&exported_urdf, "base_link", &names, &exported_armature);
        for (q, qd, qdd) in random_states(first.robot.dof(), 9) {
            let what = |x: &str| format!("{file}: exported URDF {x}");
            assert_close(
                &what("a(q)"),
                again.mass_matrix(&q).as_slice(),
                original.mass_matrix(&q).as_slice(),
                1e-9,
            );
            assert_close(
                &what("Qu"),
                again.inverse_dynamics(&q, &qd, &qdd, true).as_slice(),
                original.inverse_dynamics(&q, &qd, &qdd, true).as_slice(),
                1e-9,
            );
        }
    }
}

fn shipped_robots() -> Vec<Robot> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    robot::load::load_robot_dir(&dir).unwrap()
}

/// YAML → URDF → YAML for every robot in `robots/`: the model and its dynamics
/// come back to 1e-12.
#[test]
fn yaml_to_urdf_to_yaml_preserves_every_shipped_robot() {
    let robots = shipped_robots();
    assert!(robots.len() >= 3, "{} robots", robots.len());
    for robot in robots {
        let urdf = robot_to_urdf(&robot);
        let back = reimport(&urdf);
        let yaml = back.to_yaml();
        let reloaded = robot::load::load_robot_str(&yaml, Path::new("reimported.yaml"))
            .unwrap_or_else(|e| panic!("{}: {e}\n{yaml}", robot.name));
        assert_eq!(reloaded.name, robot.name);
        assert_same_model(
            &format!("{}: YAML -> URDF -> YAML", robot.name),
            &robot,
            &reloaded,
            1e-12,
        );
        assert_same_dynamics(
            &format!("{}: YAML -> URDF -> YAML", robot.name),
            &robot,
            &reloaded,
            1e-12,
        );
    }
}

/// URDF → YAML → URDF: the YAML loads, and the URDF written from it has the
/// original URDF's dynamics; importing that URDF again gives the same YAML model.
#[test]
fn urdf_to_yaml_to_urdf_preserves_the_dynamics() {
    let imported = import_urdf_file(
        &fixture("gantry_fixed_links.urdf"),
        &ImportOptions::default(),
    )
    .unwrap();
    let yaml = imported.to_yaml();
    assert!(
        yaml.starts_with("# imported by `rodilc import-urdf` from "),
        "{yaml}"
    );
    assert!(yaml.contains("# links and their URDF joints: carriage <- joint `rail`, turret_link <- joint `turret`"), "{yaml}");
    let from_yaml =
        robot::load::load_robot_str(&yaml, Path::new("robots/gantry_fixed_links.yaml")).unwrap();
    assert_same_model("URDF -> YAML", &imported.robot, &from_yaml, 1e-15);
    let urdf_again = robot_to_urdf(&from_yaml);
    let again = reimport(&urdf_again);
    assert_same_model(
        "URDF -> YAML -> URDF -> robot",
        &from_yaml,
        &again.robot,
        1e-12,
    );

    let chain = ["rail", "turret", "extend", "wrist"];
    let original = Tree::from_urdf(
        &urdf_rs::read_file(fixture("gantry_fixed_links.urdf")).unwrap(),
        "base_link",
        &chain,
        &[("turret", 0.5), ("rail", 0.3)],
    );
    let names: Vec<String> = (0..4).map(|i| joint_name(&from_yaml, i)).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let exported = Tree::from_urdf(
        &urdf_rs::read_from_string(&urdf_again).unwrap(),
        "base_link",
        &names,
        &[(names[0], 0.3), (names[1], 0.5)],
    );
    for (q, qd, qdd) in random_states(4, 11) {
        assert_close(
            "URDF -> YAML -> URDF: Qu",
            exported.inverse_dynamics(&q, &qd, &qdd, true).as_slice(),
            original.inverse_dynamics(&q, &qd, &qdd, true).as_slice(),
            1e-9,
        );
        assert_close(
            "URDF -> YAML -> URDF: a(q)",
            exported.mass_matrix(&q).as_slice(),
            original.mass_matrix(&q).as_slice(),
            1e-9,
        );
    }
}
