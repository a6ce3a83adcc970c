//! Internal consistency of the numeric reference on seeded random robots (1–7 DOF,
//! random axes, offsets, inertias, joint types), so that it can be trusted where no
//! closed form exists. The checks pit independent formulations against each other and
//! against physical laws (docs/method.md §1):
//!
//! - RNEA(q, qd, qdd) = CRBA(q) qdd + RNEA(q, qd, 0) (RNEA and CRBA share only the
//!   forward kinematics);
//! - kinetic energy from link velocities = 1/2 qd^T a qd;
//! - `K` from RNEA = `sum Gamma qd qd` with `Gamma` from finite differences of the CRBA
//!   matrix (the Lagrangian definition): RNEA's velocity terms are the ones `a(q)` implies;
//! - `Qg = -dV/dq` by central finite differences;
//! - forward dynamics inverts inverse dynamics; `a` symmetric positive definite;
//!   `da/dt - 2C` skew-symmetric;
//! - energy conserved by zero-torque motion (RK4), while a deliberately wrong model
//!   (K scaled by 0.9) is caught by the same bound.

use robot::model::{InertialParams, Robot};
use rodilc_tests::compare::{flatten, Checker};
use rodilc_tests::integrate::rk4_step;
use rodilc_tests::random::{joint_kinds, perturbed_params, random_robot, random_state, rng};
use rodilc_tests::ReferenceModel;

/// Round-off of O(100) operations on O(1) values, with margin for cancellation.
const ROUND_OFF: f64 = 1e-12;
/// Fourth-order central differences with h = 1e-3: truncation ~h^4 = 1e-12 times the
/// fifth derivative's scale, round-off ~eps / h = 2e-13; 1e-8 leaves room for robots
/// whose derivatives are larger than their values (long lever arms).
const FINITE_DIFFERENCE: f64 = 1e-8;
const H: f64 = 1e-3;

fn robots(seed: u64, count_per_dof: usize) -> Vec<(Robot, Vec<InertialParams>)> {
    let mut r = rng(seed);
    let mut out = Vec::new();
    for dof in 1..=7 {
        for k in 0..count_per_dof {
            let robot = random_robot(&mut r, dof, &format!("random_{dof}_{k}"));
            let params = if k % 2 == 0 {
                robot.nominal_params()
            } else {
                perturbed_params(&mut r, &robot.nominal_params())
            };
            out.push((robot, params));
        }
    }
    out
}

fn to_rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// A characteristic force: every link's weight, and an inertial force of the same order.
fn force_scale(robot: &Robot, params: &[InertialParams]) -> f64 {
    let g = nalgebra::Vector3::from(robot.gravity).norm();
    params.iter().map(|p| p.mass * (g + 1.0)).sum()
}

#[test]
fn rnea_crba_energy_and_christoffel_agree() {
    let mut ch = Checker::new();
    let mut r = rng(101);
    for (robot, params) in robots(100, 6) {
        let model = ReferenceModel::new(&robot);
        let n = model.dof();
        let kinds = joint_kinds(&robot);
        for s in 0..4 {
            let st = random_state(&mut r, &kinds);
            let ctx = format!("{} state {s}", robot.name);
            let a = model.mass_matrix(&params, &st.q);
            let a_scale = a.amax();

            // Symmetric positive definite.
            ch.check(
                "a symmetric",
                &ctx,
                &flatten(&to_rows(&a)),
                &flatten(&to_rows(&a.transpose())),
                0.0,
                0.0,
            );
            let min_eig = a.clone().symmetric_eigenvalues().min();
            ch.require(min_eig > 0.0, || {
                format!("{ctx}: a not positive definite, min eigenvalue {min_eig:e}")
            });

            // RNEA = CRBA qdd + bias.
            let zero = vec![0.0; n];
            let bias = model.inverse_dynamics(&params, &st.q, &st.qd, &zero);
            let qdd = nalgebra::DVector::from_column_slice(&st.qdd);
            let split = &a * &qdd + &bias;
            let id = model.inverse_dynamics(&params, &st.q, &st.qd, &st.qdd);
            ch.check(
                "rnea = crba qdd + rnea(qdd=0)",
                &ctx,
                id.as_slice(),
                split.as_slice(),
                ROUND_OFF,
                force_scale(&robot, &params),
            );

            // Bias = K - Qg.
            let k = model.coriolis_centrifugal(&params, &st.q, &st.qd);
            let qg = model.gravity(&params, &st.q);
            ch.check(
                "rnea(qdd=0) = K - Qg",
                &ctx,
                bias.as_slice(),
                (&k - &qg).as_slice(),
                ROUND_OFF,
                force_scale(&robot, &params),
            );

            // Kinetic energy two ways.
            let qd = nalgebra::DVector::from_column_slice(&st.qd);
            let t_matrix = 0.5 * qd.dot(&(&a * &qd));
            ch.check(
                "kinetic energy = qd a qd / 2",
                &ctx,
                &[model.kinetic_energy(&params, &st.q, &st.qd)],
                &[t_matrix],
                ROUND_OFF,
                0.0,
            );

            // K from Gamma of the CRBA matrix (finite differences) and from polarised RNEA.
            let gamma_fd = model.christoffel_finite_difference(&params, &st.q, H);
            let gamma_exact = model.christoffel_polarized(&params, &st.q);
            let flat =
                |g: &Vec<Vec<Vec<f64>>>| g.iter().flat_map(|m| flatten(m)).collect::<Vec<f64>>();
            ch.check(
                "christoffel polarised RNEA vs FD of CRBA",
                &ctx,
                &flat(&gamma_exact),
                &flat(&gamma_fd),
                FINITE_DIFFERENCE,
                a_scale,
            );
            let k_from_gamma: Vec<f64> = (0..n)
                .map(|c| {
                    (0..n)
                        .map(|i| {
                            (0..n)
                                .map(|j| gamma_fd[i][j][c] * st.qd[i] * st.qd[j])
                                .sum::<f64>()
                        })
                        .sum()
                })
                .collect();
            ch.check(
                "K rnea vs sum Gamma(FD) qd qd",
                &ctx,
                k.as_slice(),
                &k_from_gamma,
                FINITE_DIFFERENCE,
                a_scale * qd.norm_squared(),
            );
            // da/dt - 2C skew-symmetric, da/dt by finite differences along qd.
            let along = |s: f64| {
                let q: Vec<f64> = st.q.iter().zip(&st.qd).map(|(q, v)| q + s * v).collect();
                model.mass_matrix(&params, &q)
            };
            let a_dot =
                (along(-2.0 * H) - along(2.0 * H) + 8.0 * (along(H) - along(-H))) / (12.0 * H);
            let c_matrix = nalgebra::DMatrix::from_fn(n, n, |c, b| {
                (0..n).map(|i| gamma_exact[i][b][c] * st.qd[i]).sum::<f64>()
            });
            let skew = &a_dot - 2.0 * &c_matrix;
            let sym_part = &skew + skew.transpose();
            ch.check(
                "da/dt - 2C skew",
                &ctx,
                &flatten(&to_rows(&sym_part)),
                &vec![0.0; n * n],
                FINITE_DIFFERENCE,
                a_dot.amax().max(a_scale * qd.amax()),
            );

            // Qg = -dV/dq.
            let dv: Vec<f64> = (0..n)
                .map(|k| {
                    let v = |s: f64| {
                        let mut q = st.q.clone();
                        q[k] += s;
                        model.potential_energy(&params, &q)
                    };
                    -(v(-2.0 * H) - v(2.0 * H) + 8.0 * (v(H) - v(-H))) / (12.0 * H)
                })
                .collect();
            ch.check(
                "Qg = -dV/dq",
                &ctx,
                qg.as_slice(),
                &dv,
                FINITE_DIFFERENCE,
                force_scale(&robot, &params),
            );

            // Forward dynamics inverts inverse dynamics.
            let fd = model
                .forward_dynamics(&params, &st.q, &st.qd, &st.tau)
                .expect("a is positive definite");
            let back = model.inverse_dynamics(&params, &st.q, &st.qd, fd.as_slice());
            ch.check(
                "ID(FD(tau)) = tau",
                &ctx,
                back.as_slice(),
                &st.tau,
                1e-10,
                force_scale(&robot, &params),
            );
        }
    }
    ch.finish("reference internal consistency");
}

/// Relative energy drift over `steps` RK4 steps of zero-torque motion, relative to the
/// largest kinetic energy reached (the energy actually exchanged).
fn energy_drift(
    model: &ReferenceModel,
    params: &[InertialParams],
    q0: &[f64],
    qd0: &[f64],
    dt: f64,
    steps: usize,
    k_factor: f64,
) -> f64 {
    let f = |q: &[f64], qd: &[f64]| -> Vec<f64> {
        // Zero torque is tau = 0; feeding tau = (1 - k_factor) K makes the motion obey
        // a qdd + k_factor K - Qg = 0 (the deliberately wrong model when k_factor != 1).
        let k = model.coriolis_centrifugal(params, q, qd);
        let tau: Vec<f64> = k.iter().map(|k| (1.0 - k_factor) * k).collect();
        model
            .forward_dynamics(params, q, qd, &tau)
            .expect("a is positive definite")
            .as_slice()
            .to_vec()
    };
    let energy = |q: &[f64], qd: &[f64]| {
        model.kinetic_energy(params, q, qd) + model.potential_energy(params, q)
    };
    let (mut q, mut qd) = (q0.to_vec(), qd0.to_vec());
    let e0 = energy(&q, &qd);
    let mut t_max = model.kinetic_energy(params, &q, &qd);
    let mut drift = 0.0f64;
    for _ in 0..steps {
        (q, qd) = rk4_step(&f, &q, &qd, dt);
        t_max = t_max.max(model.kinetic_energy(params, &q, &qd));
        drift = drift.max((energy(&q, &qd) - e0).abs());
    }
    drift / t_max
}

#[test]
fn zero_torque_motion_conserves_energy() {
    // dt = 1 ms over 0.5 s. RK4's energy error grows like T (dt / tau)^4 / tau for the
    // fastest time scale tau of the motion; with velocities up to ~10 rad/s (2 rad/s
    // initially, plus what gravity adds) tau >~ 0.1 s, giving ~5 * (0.01)^4 = 5e-8. The
    // bound 1e-6 leaves a factor 20. A model whose K is 10 % off loses or gains energy
    // at first order and must exceed the bound by far.
    const BOUND: f64 = 1e-6;
    let mut r = rng(202);
    let mut worst = 0.0f64;
    let mut worst_broken = f64::INFINITY;
    for (robot, params) in robots(200, 1)
        .into_iter()
        .filter(|(robot, _)| robot.dof() >= 2)
    {
        let model = ReferenceModel::new(&robot);
        let st = random_state(&mut r, &joint_kinds(&robot));
        let drift = energy_drift(&model, &params, &st.q, &st.qd, 1e-3, 500, 1.0);
        assert!(
            drift < BOUND,
            "{}: relative energy drift {drift:e} >= {BOUND:e}",
            robot.name
        );
        worst = worst.max(drift);
        let broken = energy_drift(&model, &params, &st.q, &st.qd, 1e-3, 500, 0.9);
        assert!(
            broken > 100.0 * BOUND,
            "{}: a model with K scaled by 0.9 drifts only {broken:e}",
            robot.name
        );
        worst_broken = worst_broken.min(broken);
    }
    println!("worst relative energy drift {worst:.3e}; smallest drift of the broken model {worst_broken:.3e}");
}
