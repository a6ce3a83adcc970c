//! The numeric reference itself, validated against textbook closed forms (docs/method.md §1):
//! the planar two-link arm (Spong, Hutchinson & Vidyasagar, *Robot Modeling and
//! Control*, §7.4.2), a polar RP arm, and a Cartesian PPP gantry. Every quantity the
//! reference offers is checked: mass matrix (CRBA), K and Qg and inverse dynamics
//! (RNEA), forward dynamics, both Christoffel constructions, energies and poses.
//!
//! Tolerances: the closed forms and the reference are both a few dozen floating-point
//! operations on O(1) values, so they agree to ~1e-15 relative; 1e-12 leaves margin
//! for cancellation. The finite-difference Christoffel symbols carry the stencil's
//! truncation (`h^4 / 30 * |a^(5)|`, ~3e-14 for h = 1e-3) and round-off
//! (`~eps |a| / h`, ~2e-13), so they get 1e-9.

use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::Rng;
use robot::model::{Body, InertialParams, Joint, JointKind, JointLimits, Link, Robot};
use rodilc_tests::compare::{flatten, Checker};
use rodilc_tests::random::rng;
use rodilc_tests::ReferenceModel;
use std::path::PathBuf;

const TIGHT: f64 = 1e-12;
const FINITE_DIFFERENCE: f64 = 1e-9;

fn link(
    kind: JointKind,
    axis: [f64; 3],
    origin: [f64; 3],
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
    armature: f64,
) -> Link {
    Link {
        name: "link".into(),
        joint: Joint {
            kind,
            axis,
            origin,
            limits: JointLimits::default(),
        },
        armature,
        body: Body { mass, com, inertia },
        shape: None,
    }
}

fn robot(gravity: [f64; 3], links: Vec<Link>) -> Robot {
    Robot {
        name: "closed_form".into(),
        source: PathBuf::from("closed_form.yaml"),
        gravity,
        links,
        snap_tolerance: robot::canonical::DEFAULT_SNAP_TOLERANCE,
    }
}

/// A symmetric tensor with the given `zz` and arbitrary other entries (which planar
/// motion about z must not feel).
fn tensor_with_zz(zz: f64, other: f64) -> [[f64; 3]; 3] {
    [
        [2.0 * other + zz, 0.3 * other, -0.2 * other],
        [0.3 * other, 1.5 * other + zz, 0.1 * other],
        [-0.2 * other, 0.1 * other, zz],
    ]
}

fn mat(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn gamma_flat(g: &[Vec<Vec<f64>>]) -> Vec<f64> {
    g.iter().flat_map(|m| flatten(m)).collect()
}

/// Checks everything against the closed forms for one state.
struct Expected {
    mass_matrix: Vec<Vec<f64>>,
    christoffel: Vec<Vec<Vec<f64>>>,
    gravity: Vec<f64>,
    potential_energy: f64,
    energy_scale: f64,
}

fn check_all(
    ch: &mut Checker,
    name: &str,
    ctx: &str,
    model: &ReferenceModel,
    p: &[InertialParams],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    ex: &Expected,
) {
    let n = q.len();
    let a = model.mass_matrix(p, q);
    ch.check(
        &format!("{name} mass_matrix"),
        ctx,
        &flatten(&mat(&a)),
        &flatten(&ex.mass_matrix),
        TIGHT,
        0.0,
    );
    let k_expected: Vec<f64> = (0..n)
        .map(|c| {
            (0..n)
                .flat_map(|a| (0..n).map(move |b| (a, b)))
                .map(|(a, b)| ex.christoffel[a][b][c] * qd[a] * qd[b])
                .sum()
        })
        .collect();
    let k = model.coriolis_centrifugal(p, q, qd);
    let k_scale = qd.iter().map(|v| v * v).sum::<f64>()
        * gamma_flat(&ex.christoffel)
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
    ch.check(
        &format!("{name} coriolis_centrifugal"),
        ctx,
        k.as_slice(),
        &k_expected,
        TIGHT,
        k_scale,
    );
    ch.check(
        &format!("{name} gravity"),
        ctx,
        model.gravity(p, q).as_slice(),
        &ex.gravity,
        TIGHT,
        1.0,
    );
    let qu: Vec<f64> = (0..n)
        .map(|i| {
            (0..n).map(|j| ex.mass_matrix[i][j] * qdd[j]).sum::<f64>() + k_expected[i]
                - ex.gravity[i]
        })
        .collect();
    ch.check(
        &format!("{name} inverse_dynamics"),
        ctx,
        model.inverse_dynamics(p, q, qd, qdd).as_slice(),
        &qu,
        TIGHT,
        k_scale + 1.0,
    );
    let fd = model
        .forward_dynamics(p, q, qd, &qu)
        .expect("mass matrix is positive definite");
    ch.check(
        &format!("{name} forward_dynamics"),
        ctx,
        fd.as_slice(),
        qdd,
        1e-11,
        1.0,
    );
    ch.check(
        &format!("{name} christoffel_polarized"),
        ctx,
        &gamma_flat(&model.christoffel_polarized(p, q)),
        &gamma_flat(&ex.christoffel),
        TIGHT,
        1e-3,
    );
    ch.check(
        &format!("{name} christoffel_finite_difference"),
        ctx,
        &gamma_flat(&model.christoffel_finite_difference(p, q, 1e-3)),
        &gamma_flat(&ex.christoffel),
        FINITE_DIFFERENCE,
        1e-3,
    );
    let t: f64 = 0.5
        * (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| qd[i] * ex.mass_matrix[i][j] * qd[j])
            .sum::<f64>();
    ch.check(
        &format!("{name} kinetic_energy"),
        ctx,
        &[model.kinetic_energy(p, q, qd)],
        &[t],
        TIGHT,
        0.0,
    );
    ch.check(
        &format!("{name} potential_energy"),
        ctx,
        &[model.potential_energy(p, q)],
        &[ex.potential_energy],
        TIGHT,
        ex.energy_scale,
    );
}

#[test]
fn planar_two_link_matches_textbook() {
    let mut r = rng(21);
    let mut ch = Checker::new();
    for sample in 0..50 {
        let (l1, lc1, lc2) = (
            r.random_range(0.2..1.5),
            r.random_range(0.05..0.8),
            r.random_range(0.05..0.8),
        );
        let (m1, m2) = (r.random_range(0.5..5.0), r.random_range(0.5..5.0));
        let (i1, i2) = (r.random_range(0.01..0.5), r.random_range(0.01..0.5));
        let (arm1, arm2) = (r.random_range(0.0..1.0), r.random_range(0.0..1.0));
        let g = 9.81;
        let bot = robot(
            [0.0, -g, 0.0],
            vec![
                link(
                    JointKind::Revolute,
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, 0.0],
                    m1,
                    [lc1, 0.0, 0.07],
                    tensor_with_zz(i1, 0.05),
                    arm1,
                ),
                link(
                    JointKind::Revolute,
                    [0.0, 0.0, 1.0],
                    [l1, 0.0, 0.2],
                    m2,
                    [lc2, 0.0, -0.03],
                    tensor_with_zz(i2, 0.04),
                    arm2,
                ),
            ],
        );
        let model = ReferenceModel::new(&bot);
        let p = bot.nominal_params();
        let q: [f64; 2] = [r.random_range(-3.0..3.0), r.random_range(-3.0..3.0)];
        let qd = [r.random_range(-2.0..2.0), r.random_range(-2.0..2.0)];
        let qdd = [r.random_range(-3.0..3.0), r.random_range(-3.0..3.0)];
        let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let d11 =
            m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2 + arm1;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2 + arm2;
        let h = -m2 * l1 * lc2 * s2;
        // Spong's c_ijk: c_121 = c_211 = c_221 = h, c_112 = -h, all others 0.
        let mut christoffel = vec![vec![vec![0.0; 2]; 2]; 2];
        christoffel[0][1][0] = h;
        christoffel[1][0][0] = h;
        christoffel[1][1][0] = h;
        christoffel[0][0][1] = -h;
        let phi1 = (m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12;
        let phi2 = m2 * lc2 * g * c12;
        let ex = Expected {
            mass_matrix: vec![vec![d11, d12], vec![d12, d22]],
            christoffel,
            gravity: vec![-phi1, -phi2],
            potential_energy: (m1 * lc1 + m2 * l1) * g * s1 + m2 * lc2 * g * s12,
            energy_scale: (m1 + m2) * g * (l1 + lc2),
        };
        let ctx = format!("sample {sample}, q {q:?}");
        check_all(
            &mut ch,
            "planar_2link",
            &ctx,
            &model,
            &p,
            &q,
            &qd,
            &qdd,
            &ex,
        );

        // Spong's K written out, independently of the Christoffel table above.
        let k = model.coriolis_centrifugal(&p, &q, &qd);
        let k_textbook = [
            h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            -h * qd[0] * qd[0],
        ];
        ch.check(
            "planar_2link K textbook",
            &ctx,
            k.as_slice(),
            &k_textbook,
            TIGHT,
            m2 * l1 * lc2 * 4.0,
        );

        // Forward kinematics: O_2 = R_z(q1) (l1, 0, 0.2), A_2 = R_z(q1 + q2).
        let frames = model.kinematics(&q);
        ch.check(
            "planar_2link O_2",
            &ctx,
            frames[1].origin.as_slice(),
            &[l1 * c1, l1 * s1, 0.2],
            TIGHT,
            1.0,
        );
        let a2 = Rotation3::from_axis_angle(&Vector3::z_axis(), q[0] + q[1]).into_inner();
        ch.check(
            "planar_2link A_2",
            &ctx,
            frames[1].rotation.as_slice(),
            a2.as_slice(),
            TIGHT,
            1.0,
        );
        ch.check(
            "planar_2link A_1",
            &ctx,
            frames[0].rotation.as_slice(),
            Matrix3::new(c1, -s1, 0.0, s1, c1, 0.0, 0.0, 0.0, 1.0).as_slice(),
            TIGHT,
            1.0,
        );
    }
    ch.finish("planar two-link arm vs textbook");
}

#[test]
fn polar_rp_arm_matches_closed_form() {
    let mut r = rng(22);
    let mut ch = Checker::new();
    for sample in 0..50 {
        let (m1, m2) = (r.random_range(0.5..5.0), r.random_range(0.5..5.0));
        let (c1, c, i1, i2) = (
            r.random_range(0.0..0.5),
            r.random_range(-0.3..0.3),
            r.random_range(0.01..0.5),
            r.random_range(0.01..0.5),
        );
        let arm2 = r.random_range(0.0..1.0);
        let g = 9.81;
        // Revolute about z at the origin, then a prismatic joint sliding along the rotated x axis.
        let bot = robot(
            [0.0, -g, 0.0],
            vec![
                link(
                    JointKind::Revolute,
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, 0.0],
                    m1,
                    [c1, 0.0, 0.0],
                    tensor_with_zz(i1, 0.03),
                    0.0,
                ),
                link(
                    JointKind::Prismatic,
                    [1.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    m2,
                    [c, 0.0, 0.0],
                    tensor_with_zz(i2, 0.02),
                    arm2,
                ),
            ],
        );
        let model = ReferenceModel::new(&bot);
        let p = bot.nominal_params();
        let q: [f64; 2] = [r.random_range(-3.0..3.0), r.random_range(-0.5..1.0)];
        let qd = [r.random_range(-2.0..2.0), r.random_range(-2.0..2.0)];
        let qdd = [r.random_range(-3.0..3.0), r.random_range(-3.0..3.0)];
        let rad = q[1] + c; // distance of C_2 from the axis
        let mut christoffel = vec![vec![vec![0.0; 2]; 2]; 2];
        // L = 1/2 (I1 + m1 c1^2 + I2 + m2 rad^2) qd1^2 + 1/2 (m2 + arm2) qd2^2:
        // Gamma_12,1 = Gamma_21,1 = m2 rad, Gamma_11,2 = -m2 rad.
        christoffel[0][1][0] = m2 * rad;
        christoffel[1][0][0] = m2 * rad;
        christoffel[0][0][1] = -m2 * rad;
        let ex = Expected {
            mass_matrix: vec![
                vec![i1 + m1 * c1 * c1 + i2 + m2 * rad * rad, 0.0],
                vec![0.0, m2 + arm2],
            ],
            christoffel,
            gravity: vec![-(m1 * c1 + m2 * rad) * g * q[0].cos(), -m2 * g * q[0].sin()],
            potential_energy: (m1 * c1 + m2 * rad) * g * q[0].sin(),
            energy_scale: (m1 + m2) * g,
        };
        let ctx = format!("sample {sample}, q {q:?}");
        check_all(&mut ch, "polar_rp", &ctx, &model, &p, &q, &qd, &qdd, &ex);
        let frames = model.kinematics(&q);
        ch.check(
            "polar_rp O_2",
            &ctx,
            frames[1].origin.as_slice(),
            &[q[1] * q[0].cos(), q[1] * q[0].sin(), 0.0],
            TIGHT,
            1.0,
        );
        ch.check(
            "polar_rp E_2",
            &ctx,
            frames[1].joint_axis.as_slice(),
            &[q[0].cos(), q[0].sin(), 0.0],
            TIGHT,
            1.0,
        );
    }
    ch.finish("polar RP arm vs closed form");
}

#[test]
fn cartesian_gantry_matches_closed_form() {
    let mut r = rng(23);
    let mut ch = Checker::new();
    for sample in 0..20 {
        let m: [f64; 3] = std::array::from_fn(|_| r.random_range(0.5..5.0));
        let arm: [f64; 3] = std::array::from_fn(|_| r.random_range(0.0..1.0));
        let g = [
            r.random_range(-9.0..9.0),
            r.random_range(-9.0..9.0),
            r.random_range(-9.0..9.0),
        ];
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let links = (0..3)
            .map(|i| {
                link(
                    JointKind::Prismatic,
                    axes[i],
                    [0.1 * i as f64, 0.2, -0.1],
                    m[i],
                    [0.05, -0.02, 0.1 * i as f64],
                    tensor_with_zz(0.1, 0.02),
                    arm[i],
                )
            })
            .collect();
        let bot = robot(g, links);
        let model = ReferenceModel::new(&bot);
        let p = bot.nominal_params();
        let q: [f64; 3] = std::array::from_fn(|_| r.random_range(-1.0..1.0));
        let qd: [f64; 3] = std::array::from_fn(|_| r.random_range(-2.0..2.0));
        let qdd: [f64; 3] = std::array::from_fn(|_| r.random_range(-3.0..3.0));
        let moved = [m[0] + m[1] + m[2], m[1] + m[2], m[2]];
        let com_height: f64 = (0..3)
            .map(|i| {
                let origin: Vector3<f64> = (0..=i)
                    .map(|k| {
                        Vector3::new(0.1 * k as f64, 0.2, -0.1) + Vector3::from(axes[k]) * q[k]
                    })
                    .sum();
                m[i] * Vector3::from(g).dot(&(origin + Vector3::new(0.05, -0.02, 0.1 * i as f64)))
            })
            .sum();
        let ex = Expected {
            mass_matrix: (0..3)
                .map(|i| {
                    (0..3)
                        .map(|j| if i == j { moved[i] + arm[i] } else { 0.0 })
                        .collect()
                })
                .collect(),
            christoffel: vec![vec![vec![0.0; 3]; 3]; 3],
            gravity: (0..3).map(|i| moved[i] * g[i]).collect(),
            potential_energy: -com_height,
            energy_scale: moved[0] * 9.0,
        };
        check_all(
            &mut ch,
            "gantry_ppp",
            &format!("sample {sample}"),
            &model,
            &p,
            &q,
            &qd,
            &qdd,
            &ex,
        );
    }
    ch.finish("Cartesian PPP gantry vs closed form");
}
