//! URDF import verified against Newton–Euler computed directly on the URDF's
//! own frames: for every valid fixture, on random states, the mass
//! matrix, velocity terms, gravity force and inverse dynamics of the imported
//! robot agree with the URDF's to 1e-9.

mod urdf_reference;

use model_gen::derive::{derive, DeriveOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::model::{JointKind, Robot};
use robot::urdf::{import_urdf_file, ImportOptions, ImportedRobot};
use std::path::Path;
use urdf_reference::{assert_close, fixture, max_relative_difference, Tree};

const TOLERANCE: f64 = 1e-9;
const STATES: usize = 25;

struct Case {
    file: &'static str,
    base: Option<&'static str>,
    tip: Option<&'static str>,
    /// The URDF base link the reference starts from.
    reference_base: &'static str,
    chain: &'static [&'static str],
    /// rotor_inertia * gear_ratio^2 as written in the fixture's transmissions.
    armature: &'static [(&'static str, f64)],
}

const CASES: &[Case] = &[
    Case {
        file: "serial_rpy.urdf",
        base: None,
        tip: None,
        reference_base: "world",
        chain: &["shoulder_yaw", "shoulder_pitch", "elbow"],
        armature: &[],
    },
    Case {
        file: "gantry_fixed_links.urdf",
        base: None,
        tip: None,
        reference_base: "base_link",
        chain: &["rail", "turret", "extend", "wrist"],
        armature: &[("turret", 0.02 * 5.0 * 5.0), ("rail", 0.3)],
    },
    Case {
        file: "branching_tree.urdf",
        base: None,
        tip: Some("left_fore"),
        reference_base: "base",
        chain: &["torso_yaw", "left_shoulder", "left_elbow"],
        armature: &[],
    },
    Case {
        file: "branching_tree.urdf",
        base: None,
        tip: Some("right_fore"),
        reference_base: "base",
        chain: &["torso_yaw", "right_shoulder", "right_slide"],
        armature: &[],
    },
    Case {
        file: "branching_tree.urdf",
        base: Some("torso"),
        tip: Some("left_tool"),
        reference_base: "torso",
        chain: &["left_shoulder", "left_elbow"],
        armature: &[],
    },
    KUKA_IIWA,
    UR5,
    PANDA_TO_HAND,
    PANDA_TO_FINGER,
];

// Third-party files (tests/fixtures/urdf/third_party), imported as a user would.

/// The KUKA LBR iiwa of bullet3, to its last link (the only chain).
const KUKA_IIWA: Case = Case {
    file: "third_party/kuka_iiwa.urdf",
    base: None,
    tip: Some("lbr_iiwa_link_7"),
    reference_base: "lbr_iiwa_link_0",
    chain: &[
        "lbr_iiwa_joint_1",
        "lbr_iiwa_joint_2",
        "lbr_iiwa_joint_3",
        "lbr_iiwa_joint_4",
        "lbr_iiwa_joint_5",
        "lbr_iiwa_joint_6",
        "lbr_iiwa_joint_7",
    ],
    armature: &[],
};

/// The UR5 of example-robot-data, from `base_link` (below the `world` link) to the
/// tool flange `tool0`.
const UR5: Case = Case {
    file: "third_party/ur5_robot.urdf",
    base: Some("base_link"),
    tip: Some("tool0"),
    reference_base: "base_link",
    chain: &[
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ],
    armature: &[],
};

const PANDA_ARM: [&str; 7] = [
    "panda_joint1",
    "panda_joint2",
    "panda_joint3",
    "panda_joint4",
    "panda_joint5",
    "panda_joint6",
    "panda_joint7",
];

/// The Panda of example-robot-data to its hand: both fingers (one a `<mimic>` of the
/// other) are held closed and merged into the last body.
const PANDA_TO_HAND: Case = Case {
    file: "third_party/panda.urdf",
    base: None,
    tip: Some("panda_hand"),
    reference_base: "panda_link0",
    chain: &PANDA_ARM,
    armature: &[],
};

/// The Panda to its left finger: the finger slide is the eighth joint, its mimic
/// twin is held closed.
const PANDA_TO_FINGER: Case = Case {
    file: "third_party/panda.urdf",
    base: None,
    tip: Some("panda_leftfinger"),
    reference_base: "panda_link0",
    chain: &[
        "panda_joint1",
        "panda_joint2",
        "panda_joint3",
        "panda_joint4",
        "panda_joint5",
        "panda_joint6",
        "panda_joint7",
        "panda_finger_joint1",
    ],
    armature: &[],
};

/// A third-party robot as its file describes it, every value read off the file.
struct RealRobot {
    case: &'static Case,
    name: &'static str,
    base: &'static str,
    links: &'static [&'static str],
    kinds: &'static [JointKind],
    /// The `<mass>` of the link each joint moves, plus those of the links fixed to it
    /// and of the branches held on it.
    masses: &'static [f64],
    /// `<limit lower upper velocity effort>` of each joint.
    limits: &'static [[f64; 4]],
    /// Every note of the import.
    notes: &'static [&'static str],
}

const R: JointKind = JointKind::Revolute;

// the UR5's limits are 2 pi and pi to 12 digits, as its file writes them
#[allow(clippy::approx_constant)]
const REAL_ROBOTS: &[RealRobot] = &[
    RealRobot {
        case: &KUKA_IIWA,
        name: "lbr_iiwa",
        base: "lbr_iiwa_link_0",
        links: &[
            "lbr_iiwa_link_1",
            "lbr_iiwa_link_2",
            "lbr_iiwa_link_3",
            "lbr_iiwa_link_4",
            "lbr_iiwa_link_5",
            "lbr_iiwa_link_6",
            "lbr_iiwa_link_7",
        ],
        kinds: &[R; 7],
        masses: &[4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3],
        limits: &[
            [-2.96705972839, 2.96705972839, 10.0, 300.0],
            [-2.09439510239, 2.09439510239, 10.0, 300.0],
            [-2.96705972839, 2.96705972839, 10.0, 300.0],
            [-2.09439510239, 2.09439510239, 10.0, 300.0],
            [-2.96705972839, 2.96705972839, 10.0, 300.0],
            [-2.09439510239, 2.09439510239, 10.0, 300.0],
            [-3.05432619099, 3.05432619099, 10.0, 300.0],
        ],
        // lbr_iiwa_link_0 has <mass value="0.0"/>: nothing is dropped
        notes: &[],
    },
    RealRobot {
        case: &UR5,
        name: "ur5",
        base: "base_link",
        links: &[
            "shoulder_link",
            "upper_arm_link",
            "forearm_link",
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
        ],
        kinds: &[R; 6],
        // ee_link and tool0, fixed to wrist_3_link, have no <inertial>
        masses: &[3.7, 8.393, 2.275, 1.219, 1.219, 0.1879],
        limits: &[
            [-6.28318530718, 6.28318530718, 3.15, 150.0],
            [-6.28318530718, 6.28318530718, 3.15, 150.0],
            [-3.14159265359, 3.14159265359, 3.15, 150.0],
            [-6.28318530718, 6.28318530718, 3.2, 28.0],
            [-6.28318530718, 6.28318530718, 3.2, 28.0],
            [-6.28318530718, 6.28318530718, 3.2, 28.0],
        ],
        notes: &["links `base_link` belong to the fixed base; their inertia does not enter the model"],
    },
    RealRobot {
        case: &PANDA_TO_HAND,
        name: "panda",
        base: "panda_link0",
        links: &[
            "panda_link1",
            "panda_link2",
            "panda_link3",
            "panda_link4",
            "panda_link5",
            "panda_link6",
            "panda_link7",
        ],
        kinds: &[R; 7],
        // panda_link7 + panda_hand + both fingers (panda_link8 and panda_hand_tcp: mass 0)
        masses: &[
            4.970684,
            0.646926,
            3.228604,
            3.587895,
            1.225946,
            1.666555,
            0.735522 + 0.73 + 0.015 + 0.015,
        ],
        limits: &PANDA_ARM_LIMITS,
        notes: &[
            "joint `panda_finger_joint1` is not on the chain from `panda_link0` to `panda_hand`: it is held at its zero position and link `panda_leftfinger` is merged into the body of `panda_link7`",
            "the mimic joint `panda_finger_joint2` is off the chain from `panda_link0` to `panda_hand`: it is held at its zero position and link `panda_rightfinger` is merged into the body of `panda_link7`",
            "links `panda_link0` belong to the fixed base; their inertia does not enter the model",
        ],
    },
    RealRobot {
        case: &PANDA_TO_FINGER,
        name: "panda",
        base: "panda_link0",
        links: &[
            "panda_link1",
            "panda_link2",
            "panda_link3",
            "panda_link4",
            "panda_link5",
            "panda_link6",
            "panda_link7",
            "panda_leftfinger",
        ],
        kinds: &[R, R, R, R, R, R, R, JointKind::Prismatic],
        masses: &[
            4.970684,
            0.646926,
            3.228604,
            3.587895,
            1.225946,
            1.666555,
            0.735522 + 0.73 + 0.015,
            0.015,
        ],
        limits: &[
            PANDA_ARM_LIMITS[0],
            PANDA_ARM_LIMITS[1],
            PANDA_ARM_LIMITS[2],
            PANDA_ARM_LIMITS[3],
            PANDA_ARM_LIMITS[4],
            PANDA_ARM_LIMITS[5],
            PANDA_ARM_LIMITS[6],
            [0.0, 0.04, 0.2, 100.0],
        ],
        notes: &[
            "the mimic joint `panda_finger_joint2` is off the chain from `panda_link0` to `panda_leftfinger`: it is held at its zero position and link `panda_rightfinger` is merged into the body of `panda_link7`",
            "links `panda_link0` belong to the fixed base; their inertia does not enter the model",
        ],
    },
];

const PANDA_ARM_LIMITS: [[f64; 4]; 7] = [
    [-2.8973, 2.8973, 2.175, 87.0],
    [-1.7628, 1.7628, 2.175, 87.0],
    [-2.8973, 2.8973, 2.175, 87.0],
    [-3.0718, -0.0698, 2.175, 87.0],
    [-2.8973, 2.8973, 2.61, 12.0],
    [-0.0175, 3.7525, 2.61, 12.0],
    [-2.8973, 2.8973, 2.61, 12.0],
];

fn import(case: &Case) -> ImportedRobot {
    let options = ImportOptions {
        base: case.base.map(str::to_string),
        tip: case.tip.map(str::to_string),
        ..ImportOptions::default()
    };
    import_urdf_file(&fixture(case.file), &options).unwrap_or_else(|e| panic!("{}: {e}", case.file))
}

fn reference(case: &Case) -> Tree {
    let urdf = urdf_rs::read_file(fixture(case.file)).unwrap();
    Tree::from_urdf(&urdf, case.reference_base, case.chain, case.armature)
}

/// Random states, revolute angles over a full turn, prismatic within +-0.5 m.
fn random_states(robot: &Robot, seed: u64) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..STATES)
        .map(|_| {
            let q = robot
                .links
                .iter()
                .map(|l| match l.joint.kind {
                    JointKind::Revolute => {
                        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                    }
                    JointKind::Prismatic => rng.random_range(-0.5..0.5),
                })
                .collect();
            let qd = (0..robot.dof())
                .map(|_| rng.random_range(-2.0..2.0))
                .collect();
            let qdd = (0..robot.dof())
                .map(|_| rng.random_range(-3.0..3.0))
                .collect();
            (q, qd, qdd)
        })
        .collect()
}

/// The imported model, evaluated by model-gen's derivation (the Rodrigues
/// approach, interpreted), against Newton–Euler on the URDF's own frames.
#[test]
fn imported_dynamics_match_newton_euler_on_the_urdf_frames() {
    for (c, case) in CASES.iter().enumerate() {
        let imported = import(case);
        assert_eq!(imported.joint_names, case.chain, "{}", case.file);
        let urdf = reference(case);
        let derivation = derive(&imported.robot, &DeriveOptions::default());
        let params = imported.robot.nominal_params();
        let mut worst = 0.0f64;
        for (q, qd, qdd) in random_states(&imported.robot, 100 + c as u64) {
            let what =
                |name: &str| format!("{} (tip {:?}) {name} at q = {q:?}", case.file, case.tip);
            let e = derivation.evaluate(&params, &q, &qd, &qdd, &[]);
            let m_ref = urdf.mass_matrix(&q);
            let m: Vec<f64> = (0..q.len())
                .flat_map(|col| e.mass_matrix.iter().map(move |row| row[col]))
                .collect();
            assert_close(&what("a(q)"), &m, m_ref.as_slice(), TOLERANCE);
            let k_ref = urdf.coriolis_centrifugal(&q, &qd);
            let k_from_christoffel: Vec<f64> = (0..q.len())
                .map(|c| {
                    let mut sum = 0.0;
                    for a in 0..q.len() {
                        for b in 0..q.len() {
                            sum += e.christoffel[a][b][c] * qd[a] * qd[b];
                        }
                    }
                    sum
                })
                .collect();
            assert_close(
                &what("K"),
                &e.coriolis_centrifugal,
                k_ref.as_slice(),
                TOLERANCE,
            );
            assert_close(
                &what("sum Gamma qd qd"),
                &k_from_christoffel,
                k_ref.as_slice(),
                TOLERANCE,
            );
            let g_ref = urdf.gravity_force(&q);
            assert_close(&what("Qg"), &e.gravity, g_ref.as_slice(), TOLERANCE);
            let tau_ref = urdf.inverse_dynamics(&q, &qd, &qdd, true);
            assert_close(
                &what("Qu"),
                &e.inverse_dynamics,
                tau_ref.as_slice(),
                TOLERANCE,
            );
            let t_ref = urdf.kinetic_energy(&q, &qd);
            assert_close(&what("T"), &[e.kinetic_energy], &[t_ref], TOLERANCE);
            worst = worst
                .max(max_relative_difference(&m, m_ref.as_slice()))
                .max(max_relative_difference(
                    &e.coriolis_centrifugal,
                    k_ref.as_slice(),
                ))
                .max(max_relative_difference(
                    &k_from_christoffel,
                    k_ref.as_slice(),
                ))
                .max(max_relative_difference(&e.gravity, g_ref.as_slice()))
                .max(max_relative_difference(
                    &e.inverse_dynamics,
                    tau_ref.as_slice(),
                ));
        }
        eprintln!(
            "{} tip {:?}: model-gen vs URDF Newton-Euler, worst relative difference {worst:e}",
            case.file, case.tip
        );
    }
}

/// The same comparison with the imported model evaluated by Newton–Euler over
/// its own world-aligned frames (independent of model-gen's derivation).
#[test]
fn imported_frames_match_newton_euler_on_the_urdf_frames() {
    for (c, case) in CASES.iter().enumerate() {
        let imported = import(case);
        let urdf = reference(case);
        let model = Tree::from_robot(&imported.robot);
        let mut worst = 0.0f64;
        for (q, qd, qdd) in random_states(&imported.robot, 100 + c as u64) {
            let what =
                |name: &str| format!("{} (tip {:?}) {name} at q = {q:?}", case.file, case.tip);
            let m_ref = urdf.mass_matrix(&q);
            let m = model.mass_matrix(&q);
            assert_close(
                &what("mass matrix"),
                m.as_slice(),
                m_ref.as_slice(),
                TOLERANCE,
            );
            let k_ref = urdf.coriolis_centrifugal(&q, &qd);
            let k = model.coriolis_centrifugal(&q, &qd);
            assert_close(&what("K"), k.as_slice(), k_ref.as_slice(), TOLERANCE);
            let g_ref = urdf.gravity_force(&q);
            let g = model.gravity_force(&q);
            assert_close(&what("Qg"), g.as_slice(), g_ref.as_slice(), TOLERANCE);
            let tau_ref = urdf.inverse_dynamics(&q, &qd, &qdd, true);
            let tau = model.inverse_dynamics(&q, &qd, &qdd, true);
            assert_close(&what("Qu"), tau.as_slice(), tau_ref.as_slice(), TOLERANCE);
            worst = worst
                .max(max_relative_difference(m.as_slice(), m_ref.as_slice()))
                .max(max_relative_difference(k.as_slice(), k_ref.as_slice()))
                .max(max_relative_difference(g.as_slice(), g_ref.as_slice()))
                .max(max_relative_difference(tau.as_slice(), tau_ref.as_slice()));
        }
        eprintln!(
            "{} tip {:?}: converted frames vs URDF frames, worst relative difference {worst:e}",
            case.file, case.tip
        );
    }
}

/// The reference itself obeys mechanics: `qd^T a qd = 2 T` from link
/// velocities, `Qg = -dV/dq`, and `K = (da/dt) qd - 1/2 d(qd^T a qd)/dq`
/// (central differences), on the URDF trees.
#[test]
fn the_reference_obeys_energy_identities() {
    let h = 1e-5;
    for (c, case) in CASES.iter().enumerate() {
        let imported = import(case);
        let tree = reference(case);
        let n = tree.dof;
        for (q, qd, _) in random_states(&imported.robot, 200 + c as u64)
            .into_iter()
            .take(5)
        {
            let m = tree.mass_matrix(&q);
            let qd_vec = nalgebra::DVector::from_vec(qd.clone());
            let two_t = (qd_vec.transpose() * &m * &qd_vec)[0];
            let t = tree.kinetic_energy(&q, &qd);
            assert!(
                (two_t - 2.0 * t).abs() < 1e-11 * t.abs().max(1.0),
                "{}: {two_t} vs 2 T = {}",
                case.file,
                2.0 * t
            );
            assert!((&m - m.transpose()).abs().max() < 1e-12);

            let shifted = |k: usize, d: f64| {
                let mut p = q.clone();
                p[k] += d;
                p
            };
            let g = tree.gravity_force(&q);
            let k_terms = tree.coriolis_centrifugal(&q, &qd);
            for k in 0..n {
                let dv = (tree.potential_energy(&shifted(k, h))
                    - tree.potential_energy(&shifted(k, -h)))
                    / (2.0 * h);
                assert!(
                    (g[k] + dv).abs() < 1e-6 * dv.abs().max(1.0),
                    "{}: Qg[{k}] = {} vs -dV/dq = {}",
                    case.file,
                    g[k],
                    -dv
                );
            }
            // (da/dt) qd along qd, and the gradient of qd^T a qd.
            let q_plus: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let q_minus: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let m_dot = (tree.mass_matrix(&q_plus) - tree.mass_matrix(&q_minus)) / (2.0 * h);
            let first = &m_dot * &qd_vec;
            for k in 0..n {
                let quad = |p: &[f64]| {
                    let mm = tree.mass_matrix(p);
                    (qd_vec.transpose() * mm * &qd_vec)[0]
                };
                let grad = (quad(&shifted(k, h)) - quad(&shifted(k, -h))) / (2.0 * h);
                let expected = first[k] - 0.5 * grad;
                assert!(
                    (k_terms[k] - expected).abs() < 1e-6 * expected.abs().max(1.0),
                    "{}: K[{k}] = {} vs {expected}",
                    case.file,
                    k_terms[k]
                );
            }
        }
    }
}

fn rotation(xyz: [f64; 3], rpy: [f64; 3]) -> nalgebra::Matrix4<f64> {
    urdf_reference::urdf_origin(xyz, rpy)
}

#[test]
fn serial_fixture_converts_frames_into_base_axes() {
    let imported = import(&CASES[0]);
    let robot = &imported.robot;
    assert_eq!(robot.name, "serial_rpy_arm");
    assert_eq!(imported.base, "world");
    assert_eq!(imported.tip, "forearm");
    assert_eq!(robot.gravity, [0.0, 0.0, -9.81]);
    let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["shoulder", "upper_arm", "forearm"]);
    // The fixed base (7.5 kg base_link) is dropped; the moving masses are kept.
    let masses: Vec<f64> = robot.links.iter().map(|l| l.body.mass).collect();
    assert_eq!(masses, [3.2, 2.4, 1.3]);
    // O_1 is the shoulder frame's origin, shifted by the fixed world_to_base joint.
    let t_base = rotation([0.1, -0.2, 0.3], [0.1, 0.2, -0.3]);
    let t1 = t_base * rotation([0.0, 0.0, 0.12], [0.0, 0.0, 0.7]);
    let t2 = t1 * rotation([0.05, 0.0, 0.2], [std::f64::consts::FRAC_PI_2, 0.3, 0.0]);
    let o1 = t1.fixed_view::<3, 1>(0, 3).into_owned();
    let o2 = t2.fixed_view::<3, 1>(0, 3).into_owned();
    assert_close("rho_11", &robot.links[0].joint.origin, o1.as_slice(), 1e-15);
    assert_close(
        "rho_22",
        &robot.links[1].joint.origin,
        (o2 - o1).as_slice(),
        1e-15,
    );
    // e_2: (0, 0.6, 0.8) in the upper_arm frame, rotated into base axes.
    let e2 = t2.fixed_view::<3, 3>(0, 0) * nalgebra::Vector3::new(0.0, 0.6, 0.8);
    assert_close("e_2", &robot.links[1].joint.axis, e2.as_slice(), 1e-15);
    // Non-unit axis (1, 1, 0) is normalised.
    let e3 = robot.links[2].joint.axis;
    assert!((e3.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-15);
    // Limits are kept as written.
    let limits = &robot.links[1].joint.limits;
    assert_eq!(
        (limits.lower, limits.upper, limits.velocity, limits.effort),
        (Some(-1.9), Some(1.7), Some(2.4), Some(60.0))
    );
    // The inertia tensor is rotated, not just copied: rotating back recovers the URDF's.
    let r = t1.fixed_view::<3, 3>(0, 0)
        * *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.5).matrix();
    let j = robot.links[0].body.inertia;
    let j_world = nalgebra::Matrix3::from_fn(|a, b| j[a][b]);
    let local = r.transpose() * j_world * r;
    let expected =
        nalgebra::Matrix3::new(0.05, 0.004, -0.003, 0.004, 0.06, 0.002, -0.003, 0.002, 0.04);
    assert!((local - expected).abs().max() < 1e-15, "{local}");
}

#[test]
fn fixed_links_merge_and_armature_and_limits_are_read() {
    let imported = import(&CASES[1]);
    let robot = &imported.robot;
    assert_eq!(imported.tip, "wrist_link");
    let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["carriage", "turret_link", "boom", "wrist_link"]);
    let kinds: Vec<JointKind> = robot.links.iter().map(|l| l.joint.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Revolute
        ]
    );
    // carriage + column; turret_link + massless bracket + boom_mount.
    let masses: Vec<f64> = robot.links.iter().map(|l| l.body.mass).collect();
    assert_close("masses", &masses, &[6.0 + 2.5, 1.8 + 0.5, 0.9, 0.4], 1e-15);
    let armature: Vec<f64> = robot.links.iter().map(|l| l.armature).collect();
    assert_eq!(armature, [0.3, 0.5, 0.0, 0.0]);
    // Continuous: no position limits, velocity and effort kept.
    let turret = &robot.links[1].joint.limits;
    assert_eq!(
        (turret.lower, turret.upper, turret.velocity, turret.effort),
        (None, None, Some(3.0), Some(30.0))
    );
    let extend = &robot.links[2].joint.limits;
    assert_eq!(
        (extend.lower, extend.upper, extend.velocity, extend.effort),
        (Some(0.0), Some(0.4), Some(0.5), Some(50.0))
    );
    // The merged centre of mass is the mass-weighted mean of the parts, in base axes.
    let t_carriage = rotation([0.2, 0.0, 0.1], [0.0, 0.0, 0.4]);
    let c_carriage = t_carriage * nalgebra::Vector4::new(0.02, -0.01, 0.03, 1.0);
    let t_column = t_carriage * rotation([0.0, 0.05, 0.1], [0.2, 0.0, 0.0]);
    let c_column = t_column * nalgebra::Vector4::new(0.0, 0.0, 0.2, 1.0);
    let com = (6.0 * c_carriage + 2.5 * c_column) / 8.5;
    let o1 = t_carriage.fixed_view::<3, 1>(0, 3).into_owned();
    let rho1 = com.fixed_rows::<3>(0).into_owned() - o1;
    assert_close("rho_1", &robot.links[0].body.com, rho1.as_slice(), 1e-15);
}

#[test]
fn off_chain_branches_are_held_and_reported() {
    let imported = import(&CASES[2]);
    let robot = &imported.robot;
    // torso + head + the whole right arm (held at q = 0); left_fore + left_tool.
    let masses: Vec<f64> = robot.links.iter().map(|l| l.body.mass).collect();
    assert_close(
        "masses",
        &masses,
        &[10.0 + 1.5 + 2.0 + 0.8, 2.2, 1.1 + 0.3],
        1e-15,
    );
    let notes = imported.notes.join("\n");
    assert!(
        notes.contains("joint `right_shoulder` is not on the chain from `base` to `left_fore`: it is held at its zero position and link `right_upper` is merged into the body of `torso`"),
        "{notes}"
    );
    assert!(
        notes.contains("joint `right_slide` is not on the chain"),
        "{notes}"
    );
    // With --base torso, the torso and everything on it is fixed base.
    let from_torso = import(&CASES[4]);
    assert_eq!(from_torso.robot.dof(), 2);
    assert!(
        from_torso
            .notes
            .iter()
            .any(|n| n.contains("`torso`") && n.contains("fixed base")),
        "{:?}",
        from_torso.notes
    );
}

/// The third-party files import with the links, joints, masses, limits and notes
/// their text gives (their dynamics are checked with every case above).
#[test]
fn third_party_robots_import_as_their_files_describe() {
    for real in REAL_ROBOTS {
        let case = real.case;
        let imported = import(case);
        let what = format!("{} (tip {:?})", case.file, case.tip);
        let robot = &imported.robot;
        assert_eq!(robot.name, real.name, "{what}");
        assert_eq!(imported.base, real.base, "{what}");
        assert_eq!(Some(imported.tip.as_str()), case.tip, "{what}");
        assert_eq!(robot.dof(), case.chain.len(), "{what}");
        assert_eq!(imported.joint_names, case.chain, "{what}");
        let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, real.links, "{what}");
        let kinds: Vec<JointKind> = robot.links.iter().map(|l| l.joint.kind).collect();
        assert_eq!(kinds, real.kinds, "{what}");
        let masses: Vec<f64> = robot.links.iter().map(|l| l.body.mass).collect();
        assert_close(&format!("{what} masses"), &masses, real.masses, 1e-12);
        assert_eq!(robot.links.len(), real.limits.len(), "{what}");
        for (link, limits) in robot.links.iter().zip(real.limits) {
            let l = &link.joint.limits;
            assert_eq!(
                [l.lower, l.upper, l.velocity, l.effort],
                limits.map(Some),
                "{what}: limits of {}",
                link.name
            );
        }
        // URDF is z up; none of these files has a transmission with rotor inertia
        assert_eq!(robot.gravity, [0.0, 0.0, -9.81], "{what}");
        assert!(robot.links.iter().all(|l| l.armature == 0.0), "{what}");
        let mut notes: Vec<&str> = imported.notes.iter().map(String::as_str).collect();
        let mut expected = real.notes.to_vec();
        notes.sort_unstable();
        expected.sort_unstable();
        assert_eq!(notes, expected, "{what}");
    }
}

/// What a user runs: `rodilc import-urdf FILE --tip LINK -o robots/NAME.yaml`, then
/// `model-gen check robots/NAME.yaml`; here through the library calls those commands
/// make (`import_urdf_file`, `ImportedRobot::to_yaml`; `load_robot_file`,
/// `overflow_problem`). The file written is accepted, and the robot it describes has
/// the dynamics of the URDF.
#[test]
fn third_party_robot_files_pass_model_gen_check() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf-import-robot-files");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (c, real) in REAL_ROBOTS.iter().enumerate() {
        let file = dir.join(format!("{}_{c}.yaml", real.name));
        std::fs::write(&file, import(real.case).to_yaml()).unwrap();
        let check = |e: &dyn std::fmt::Display| panic!("model-gen check {}: {e}", file.display());
        let robot = robot::load::load_robot_file(&file).unwrap_or_else(|e| check(&e));
        if let Some(problem) = model_gen::driver::overflow_problem(&robot) {
            check(&problem);
        }
        assert_eq!(
            (robot.name.as_str(), robot.dof()),
            (real.name, real.links.len())
        );
        let urdf = reference(real.case);
        let model = Tree::from_robot(&robot);
        for (q, qd, qdd) in random_states(&robot, 300 + c as u64).into_iter().take(5) {
            let what = |name: &str| format!("{} {name} at q = {q:?}", file.display());
            let m = model.mass_matrix(&q);
            let m_ref = urdf.mass_matrix(&q);
            assert_close(&what("a(q)"), m.as_slice(), m_ref.as_slice(), TOLERANCE);
            let g = model.gravity_force(&q);
            let g_ref = urdf.gravity_force(&q);
            assert_close(&what("Qg"), g.as_slice(), g_ref.as_slice(), TOLERANCE);
            let tau = model.inverse_dynamics(&q, &qd, &qdd, true);
            let tau_ref = urdf.inverse_dynamics(&q, &qd, &qdd, true);
            assert_close(&what("Qu"), tau.as_slice(), tau_ref.as_slice(), TOLERANCE);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The KUKA file writes its right angles as `1.57079632679`, which leaves `5e-12`
/// of noise in every rotated axis, offset and inertia; the import snaps it
/// (docs/method.md §1.16), so each axis is a signed unit vector of the base axes and
/// every product of inertia (zero in the file, the links turned by right angles) is
/// exactly zero again, and says what it changed.
#[test]
fn the_kuka_iiwa_keeps_its_structural_zeros() {
    let imported = import(&KUKA_IIWA);
    for link in &imported.robot.links {
        let axis = link.joint.axis;
        let zeros = axis.iter().filter(|x| **x == 0.0).count();
        let ones = axis.iter().filter(|x| x.abs() == 1.0).count();
        assert_eq!((zeros, ones), (2, 1), "{}: axis {axis:?}", link.name);
        let j = link.body.inertia;
        assert_eq!([j[0][1], j[0][2], j[1][2]], [0.0; 3], "{}", link.name);
    }
    assert!(!imported.snapped.is_empty());
    let largest = imported
        .snapped
        .iter()
        .flat_map(|s| s.components.iter().map(|(_, v)| v.abs()))
        .fold(0.0_f64, f64::max);
    assert!(largest > 1e-13 && largest < 1e-11, "{largest:e}");
    // with snapping off the noise is kept
    let options = ImportOptions {
        tip: KUKA_IIWA.tip.map(str::to_string),
        snap_tolerance: Some(0.0),
        ..ImportOptions::default()
    };
    let noisy = import_urdf_file(&fixture(KUKA_IIWA.file), &options).unwrap();
    assert!(noisy.snapped.is_empty());
    assert!(noisy.robot.links[1].joint.axis.iter().all(|x| *x != 0.0));
}
