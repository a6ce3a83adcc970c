//! Export and round trips (issue 5): robot → URDF → robot preserves the model
//! exactly, and URDF → robot → URDF preserves the URDF's dynamics.

mod common;

use common::{assert_close, fixture, Tree};
use model_gen::derive::{derive, DeriveOptions};
use model_gen::model::{Body, Joint, JointKind, JointLimits, Link, Robot, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use runtime::urdf::export::{joint_name, robot_to_urdf};
use runtime::urdf::{import_urdf_file, import_urdf_str, ImportOptions, ImportedRobot};
use std::path::{Path, PathBuf};

fn tensor(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> [[f64; 3]; 3] {
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

/// A robot exercising every feature the export writes: frustum shapes along
/// oblique directions, armature, a prismatic joint, partial and full limits.
fn test_robot() -> Robot {
    let s = 1.0 / 3f64.sqrt();
    let link = |name: &str, kind, axis, origin, limits, armature, body: Body, shape| Link {
        name: name.to_string(),
        joint: Joint {
            kind,
            axis,
            origin,
            limits,
        },
        armature,
        body,
        shape,
    };
    Robot {
        name: "export_test_arm".to_string(),
        source: PathBuf::from("robots/export_test_arm.yaml"),
        gravity: [0.0, 0.0, -9.81],
        links: vec![
            link(
                "link1",
                JointKind::Revolute,
                [0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0],
                JointLimits::default(),
                1.0,
                Body {
                    mass: 4.0,
                    com: [0.0, 0.0, 0.2345],
                    inertia: tensor(0.0791, 0.0791, 0.0041, 0.0, 0.0, 0.0),
                },
                Some(Shape::Frustum {
                    direction: [0.0, 0.0, 1.0],
                    length: 0.5,
                    base_radius: 0.05,
                    tip_radius: 0.04,
                }),
            ),
            link(
                "link2",
                JointKind::Revolute,
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 0.5],
                JointLimits {
                    lower: Some(-1.2),
                    upper: Some(2.3),
                    velocity: Some(1.5),
                    effort: Some(80.0),
                },
                0.7,
                Body {
                    mass: 3.0,
                    com: [0.18, 0.0, 0.0],
                    inertia: tensor(0.0019, 0.0402, 0.0402, 0.0, 0.0, 0.0),
                },
                Some(Shape::Frustum {
                    direction: [1.0, 0.0, 0.0],
                    length: 0.4,
                    base_radius: 0.04,
                    tip_radius: 0.03,
                }),
            ),
            link(
                "slider",
                JointKind::Prismatic,
                [s, -s, s],
                [0.4, 0.01, -0.02],
                JointLimits {
                    lower: Some(-0.1),
                    upper: Some(0.25),
                    velocity: None,
                    effort: None,
                },
                0.0,
                Body {
                    mass: 0.7,
                    com: [0.05, -0.05, 0.05],
                    inertia: tensor(0.003, 0.004, 0.0035, 0.0002, -0.0001, 0.0003),
                },
                Some(Shape::Frustum {
                    direction: [s, -s, s],
                    length: 0.3,
                    base_radius: 0.03,
                    tip_radius: 0.02,
                }),
            ),
            link(
                "wrist",
                JointKind::Revolute,
                [-0.6, 0.0, 0.8],
                [0.1, 0.1, 0.1],
                JointLimits {
                    lower: None,
                    upper: None,
                    velocity: Some(6.0),
                    effort: None,
                },
                0.05,
                Body {
                    mass: 0.3,
                    com: [0.0, 0.0, -0.03],
                    inertia: tensor(0.0002, 0.00025, 0.0001, 0.00001, 0.0, -0.00002),
                },
                Some(Shape::Frustum {
                    direction: [0.0, 0.0, -1.0],
                    length: 0.08,
                    base_radius: 0.02,
                    tip_radius: 0.02,
                }),
            ),
        ],
    }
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
    // Numbers are written in shortest round-trip form: most come back bit for bit.
    for (a, b) in robot.links.iter().zip(&back.robot.links) {
        assert_eq!(a.body.mass, b.body.mass);
        assert_eq!(a.body.inertia, b.body.inertia);
        assert_eq!(a.joint.axis, b.joint.axis);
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
    assert_eq!(urdf.links[0].name, "base_link");
    let kinds: Vec<_> = urdf.joints.iter().map(|j| j.joint_type.clone()).collect();
    assert_eq!(
        kinds,
        [
            urdf_rs::JointType::Continuous,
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
            unreachable!()
        };
        assert_eq!((link.visual.len(), link.collision.len()), (1, 1));
        let visual = &link.visual[0];
        let r = common::urdf_origin([0.0; 3], visual.origin.rpy.0);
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
    let cases: &[(&str, Option<&str>, &str, &[&str], &[(&str, f64)])] = &[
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
