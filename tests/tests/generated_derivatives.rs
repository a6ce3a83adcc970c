//! The derivative kernels of every shipped robot (docs/method.md §1.17) on seeded
//! random states and three parameter sets:
//!
//! - `inverse_dynamics_derivatives`: `∂Qu/∂q`, `∂Qu/∂qd` against central differences
//!   of the generated `inverse_dynamics` and of the independent nalgebra RNEA
//!   (`rodilc_tests::reference`); its `torque` is `inverse_dynamics`; and `∂Qu/∂qdd = a`
//!   (central differences of both inverse dynamics in `qdd` against the generated
//!   mass matrix and the reference CRBA);
//! - `forward_dynamics_derivatives`: `∂qdd/∂q`, `∂qdd/∂qd`, `∂qdd/∂tau` against central
//!   differences of the generated `forward_dynamics` and of the reference's Cholesky
//!   forward dynamics; the identities `a ∂qdd/∂x = −∂Qu/∂x` at `qdd = FD(q, qd, tau)`
//!   (eq. (1.45)) and `∂qdd/∂tau · a = I` (eq. (1.46));
//! - the `wide::f64x4` derivative kernels equal the `f64` ones lane by lane;
//! - the graph interpreter's derivatives (`model_gen`, before compilation) equal the
//!   compiled ones, and the literal world-frame derivation differentiated the same way
//!   gives the same values.
//!
//! Worst errors are printed with `--nocapture`.

use generated::{Params, RobotModel, RobotVisitor};
use nalgebra::DMatrix;
use robot::model::{InertialParams, Robot};
use rodilc_tests::compare::{central_differences, flatten, Checker, DIFFERENCE_TOLERANCE};
use rodilc_tests::convert::to_generated;
use rodilc_tests::random::{joint_kinds, mass_scaled, perturbed_params, random_state, rng};
use rodilc_tests::ReferenceModel;
use wide::f64x4;

/// Round-off of the kernels, O(1000) operations (as in `generated_properties`).
const ROUND_OFF: f64 = 1e-12;
/// Fourth-order central differences (`rodilc_tests::compare::central_differences`).
const FINITE_DIFFERENCE: f64 = DIFFERENCE_TOLERANCE;
/// The forward dynamics is differenced through a solve with `a`, whose condition
/// number (up to ~1e3 for the shipped robots) multiplies the round-off above.
const FORWARD_FINITE_DIFFERENCE: f64 = 1e-7;
const STATES: usize = 8;

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

fn load(yaml: &str, source: &str) -> Robot {
    robot::load::load_robot_str(yaml, std::path::Path::new(source))
        .unwrap_or_else(|e| panic!("shipped robot {source} does not load: {e}"))
}

fn rows<const N: usize>(m: &[[f64; N]; N]) -> Vec<Vec<f64>> {
    m.iter().map(|r| r.to_vec()).collect()
}

fn matrix<const N: usize>(m: &[[f64; N]; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |r, c| m[r][c])
}

fn dmatrix_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// A characteristic generalised force: every link's weight and an inertial force of
/// the same order (the floor of relative errors, as in `generated_properties`).
fn force_scale(robot: &Robot, params: &[InertialParams]) -> f64 {
    let g = nalgebra::Vector3::from(robot.gravity).norm();
    params.iter().map(|p| p.mass * (g + 1.0)).sum()
}

fn parameter_sets(
    r: &mut rand_chacha::ChaCha8Rng,
    robot: &Robot,
) -> Vec<(&'static str, Vec<InertialParams>)> {
    let nominal = robot.nominal_params();
    vec![
        ("nominal", nominal.clone()),
        ("mass x1.15", mass_scaled(&nominal, 1.15)),
        ("perturbed", perturbed_params(r, &nominal)),
    ]
}

struct Derivatives {
    checker: Checker,
}

impl RobotVisitor for Derivatives {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let robot = load(R::YAML, R::SOURCE);
        let reference = ReferenceModel::new(&robot);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0xd1ff ^ N as u64);
        for (set_name, params) in parameter_sets(&mut r, &robot) {
            let p = to_generated::<N>(&params);
            let scale = force_scale(&robot, &params);
            for s in 0..STATES {
                let st = random_state(&mut r, &kinds);
                let ctx = format!("{set_name}, state {s}, q {:?}, qd {:?}", st.q, st.qd);
                let state = [&st.q, &st.qd, &st.qdd, &st.tau].map(|v| arr::<N>(v));
                let case = Case {
                    reference: &reference,
                    params: &params,
                    ctx: &ctx,
                    scale,
                };
                case.inverse::<R, N>(&mut self.checker, &p, state);
                case.forward::<R, N>(&mut self.checker, &p, state);
            }
        }
        self.checker
    }
}

/// One robot, parameter set and state.
struct Case<'a> {
    reference: &'a ReferenceModel,
    params: &'a [InertialParams],
    ctx: &'a str,
    scale: f64,
}

impl Case<'_> {
    fn inverse<R: RobotModel<N>, const N: usize>(
        &self,
        ch: &mut Checker,
        p: &Params<f64, N>,
        [q, qd, qdd, _]: [[f64; N]; 4],
    ) {
        let name = R::NAME;
        let (ctx, scale) = (self.ctx, self.scale);
        let d = R::inverse_dynamics_derivatives(p, &q, &qd, &qdd);
        let id = R::inverse_dynamics(p, &q, &qd, &qdd);
        ch.check(
            &format!("{name} torque = inverse_dynamics"),
            ctx,
            &d.torque,
            &id,
            ROUND_OFF,
            scale,
        );
        let generated = |q: &[f64], qd: &[f64], qdd: &[f64]| {
            R::inverse_dynamics(p, &arr(q), &arr(qd), &arr(qdd)).to_vec()
        };
        let reference = |q: &[f64], qd: &[f64], qdd: &[f64]| {
            self.reference
                .inverse_dynamics(self.params, q, qd, qdd)
                .as_slice()
                .to_vec()
        };
        let (d_q, d_qd) = (flatten(&rows(&d.d_q)), flatten(&rows(&d.d_qd)));
        for (source, f) in [
            (
                "generated",
                &generated as &dyn Fn(&[f64], &[f64], &[f64]) -> Vec<f64>,
            ),
            ("reference", &reference),
        ] {
            let fd_q = central_differences(&q, |x| f(x, &qd, &qdd));
            let fd_qd = central_differences(&qd, |x| f(&q, x, &qdd));
            let fd_qdd = central_differences(&qdd, |x| f(&q, &qd, x));
            for (what, actual, expected) in [
                ("dQu/dq", &d_q, flatten(&fd_q)),
                ("dQu/dqd", &d_qd, flatten(&fd_qd)),
            ] {
                ch.check(
                    &format!("{name} {what} vs differences of {source}"),
                    ctx,
                    actual,
                    &expected,
                    FINITE_DIFFERENCE,
                    scale,
                );
            }
            // ∂Qu/∂qdd = a: Qu is linear in qdd, the differences exact to round-off
            ch.check(
                &format!("{name} a vs dQu/dqdd of {source}"),
                ctx,
                &flatten(&rows(&R::mass_matrix(p, &q))),
                &flatten(&fd_qdd),
                FINITE_DIFFERENCE,
                scale,
            );
        }
        let crba = self.reference.mass_matrix(self.params, &q);
        ch.check(
            &format!("{name} a vs reference CRBA"),
            ctx,
            &flatten(&rows(&R::mass_matrix(p, &q))),
            &flatten(&dmatrix_rows(&crba)),
            ROUND_OFF,
            scale,
        );
    }

    fn forward<R: RobotModel<N>, const N: usize>(
        &self,
        ch: &mut Checker,
        p: &Params<f64, N>,
        [q, qd, _, tau]: [[f64; N]; 4],
    ) {
        let name = R::NAME;
        let ctx = self.ctx;
        let d = R::forward_dynamics_derivatives(p, &q, &qd, &tau);
        let fd = R::forward_dynamics(p, &q, &qd, &tau);
        ch.check(
            &format!("{name} qdd = forward_dynamics"),
            ctx,
            &d.qdd,
            &fd,
            0.0,
            1.0,
        );
        // floor of the relative errors: the size of qdd (the derivatives' entries are
        // accelerations per unit of q, qd, tau)
        let a = matrix(&R::mass_matrix(p, &q));
        let qdd_scale = 1.0 + fd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let generated = |q: &[f64], qd: &[f64], tau: &[f64]| {
            R::forward_dynamics(p, &arr(q), &arr(qd), &arr(tau)).to_vec()
        };
        let reference = |q: &[f64], qd: &[f64], tau: &[f64]| {
            self.reference
                .forward_dynamics(self.params, q, qd, tau)
                .expect("a is positive definite")
                .as_slice()
                .to_vec()
        };
        let computed = [&d.d_q, &d.d_qd, &d.d_tau].map(|m| flatten(&rows(m)));
        for (source, f) in [
            (
                "generated",
                &generated as &dyn Fn(&[f64], &[f64], &[f64]) -> Vec<f64>,
            ),
            ("reference", &reference),
        ] {
            let expected = [
                central_differences(&q, |x| f(x, &qd, &tau)),
                central_differences(&qd, |x| f(&q, x, &tau)),
                central_differences(&tau, |x| f(&q, &qd, x)),
            ];
            for ((what, actual), expected) in ["dqdd/dq", "dqdd/dqd", "dqdd/dtau"]
                .iter()
                .zip(&computed)
                .zip(&expected)
            {
                ch.check(
                    &format!("{name} {what} vs differences of {source}"),
                    ctx,
                    actual,
                    &flatten(expected),
                    FORWARD_FINITE_DIFFERENCE,
                    qdd_scale,
                );
            }
        }
        // eq. (1.45): a ∂qdd/∂x = −∂Qu/∂x at qdd = FD(q, qd, tau)
        let id = R::inverse_dynamics_derivatives(p, &q, &qd, &fd);
        for (what, dqdd, dqu) in [("q", &d.d_q, &id.d_q), ("qd", &d.d_qd, &id.d_qd)] {
            let lhs = -(&a * matrix(dqdd));
            ch.check(
                &format!("{name} a dqdd/d{what} = -dQu/d{what}"),
                ctx,
                lhs.as_slice(),
                matrix(dqu).as_slice(),
                ROUND_OFF,
                self.scale,
            );
        }
        // eq. (1.46): ∂qdd/∂tau · a = I
        let product = matrix(&d.d_tau) * &a;
        ch.check(
            &format!("{name} dqdd/dtau a = I"),
            ctx,
            product.as_slice(),
            DMatrix::<f64>::identity(N, N).as_slice(),
            ROUND_OFF,
            1.0,
        );
    }
}

#[test]
fn derivative_kernels_match_central_differences_and_the_identities() {
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, Derivatives { checker }).unwrap();
    }
    checker.finish("derivative kernels");
}

/// The `f64x4` kernels, four different states at once, lane by lane against `f64`.
struct Simd {
    checker: Checker,
}

impl RobotVisitor for Simd {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let robot = load(R::YAML, R::SOURCE);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0x51d ^ N as u64);
        let p: Params<f64, N> = R::nominal_params();
        let p4: Params<f64x4, N> = p.splat();
        let states: Vec<_> = (0..4).map(|_| random_state(&mut r, &kinds)).collect();
        let lanes = |pick: fn(&rodilc_tests::random::State) -> &Vec<f64>| -> [f64x4; N] {
            std::array::from_fn(|i| f64x4::new(std::array::from_fn(|k| pick(&states[k])[i])))
        };
        let (q4, qd4, qdd4, tau4) = (
            lanes(|s| &s.q),
            lanes(|s| &s.qd),
            lanes(|s| &s.qdd),
            lanes(|s| &s.tau),
        );
        let id4 = R::inverse_dynamics_derivatives(&p4, &q4, &qd4, &qdd4);
        let fd4 = R::forward_dynamics_derivatives(&p4, &q4, &qd4, &tau4);
        let lane = |m: &[[f64x4; N]; N], k: usize| -> Vec<f64> {
            m.iter()
                .flat_map(|r| r.iter().map(move |x| x.to_array()[k]))
                .collect()
        };
        for (k, st) in states.iter().enumerate() {
            let id = R::inverse_dynamics_derivatives(&p, &arr(&st.q), &arr(&st.qd), &arr(&st.qdd));
            let fd = R::forward_dynamics_derivatives(&p, &arr(&st.q), &arr(&st.qd), &arr(&st.tau));
            let ctx = format!("lane {k}");
            let pairs = [
                ("dQu/dq", lane(&id4.d_q, k), flatten(&rows(&id.d_q))),
                ("dQu/dqd", lane(&id4.d_qd, k), flatten(&rows(&id.d_qd))),
                ("dqdd/dq", lane(&fd4.d_q, k), flatten(&rows(&fd.d_q))),
                ("dqdd/dqd", lane(&fd4.d_qd, k), flatten(&rows(&fd.d_qd))),
                ("dqdd/dtau", lane(&fd4.d_tau, k), flatten(&rows(&fd.d_tau))),
            ];
            for (what, simd, scalar) in pairs {
                self.checker.check(
                    &format!("{} {what} f64x4", R::NAME),
                    &ctx,
                    &simd,
                    &scalar,
                    ROUND_OFF,
                    1.0,
                );
            }
        }
        self.checker
    }
}

#[test]
fn simd_derivative_kernels_agree_with_f64() {
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, Simd { checker }).unwrap();
    }
    checker.finish("f64x4 derivative kernels vs f64");
}

/// The symbolic derivatives before compilation: the interpreter on the default graph
/// (link frames, simplified) and on the literal one (world frame, no simplification)
/// against the compiled kernel.
struct Interpreted {
    checker: Checker,
}

impl RobotVisitor for Interpreted {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        use model_gen::derive::{derive, DeriveOptions};
        let robot = load(R::YAML, R::SOURCE);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0x1e7 ^ N as u64);
        let params = robot.nominal_params();
        let p = to_generated::<N>(&params);
        let scale = force_scale(&robot, &params);
        for (form, options) in [
            ("default graph", DeriveOptions::default()),
            ("literal graph", DeriveOptions::literal()),
        ] {
            let derivation = derive(&robot, &options);
            for s in 0..3 {
                let st = random_state(&mut r, &kinds);
                let e = derivation.evaluate(&params, &st.q, &st.qd, &st.qdd, &[]);
                let d =
                    R::inverse_dynamics_derivatives(&p, &arr(&st.q), &arr(&st.qd), &arr(&st.qdd));
                let ctx = format!("state {s}");
                for (what, interpreted, compiled) in [
                    ("dQu/dq", &e.inverse_dynamics_d_q, rows(&d.d_q)),
                    ("dQu/dqd", &e.inverse_dynamics_d_qd, rows(&d.d_qd)),
                ] {
                    self.checker.check(
                        &format!("{} {what} {form}", R::NAME),
                        &ctx,
                        &flatten(interpreted),
                        &flatten(&compiled),
                        ROUND_OFF,
                        scale,
                    );
                }
            }
        }
        self.checker
    }
}

#[test]
fn interpreted_symbolic_derivatives_equal_the_compiled_kernels() {
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, Interpreted { checker }).unwrap();
    }
    checker.finish("interpreted vs compiled derivatives");
}

/// Pinocchio's `computeRNEADerivatives` and `computeABADerivatives` for the PUMA 560
/// (its URDF from `rodilc export-urdf`, the armature of the robot file) at one state,
/// recorded by `tests/fixtures/pinocchio/puma560_derivatives.py`: the same matrices
/// (docs/method.md §1.9: `dtau_dq`, `dtau_dv`, `ddq_dq`, `ddq_dv`, `Minv`), to
/// round-off (measured ~2e-15 relative).
#[test]
fn puma560_derivatives_equal_pinocchio() {
    use generated::Puma560;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/pinocchio/puma560_derivatives.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let fixture: serde_json::Value = serde_json::from_str(&text).unwrap();
    let vector = |key: &str| -> [f64; 6] {
        let v: Vec<f64> = serde_json::from_value(fixture[key].clone()).unwrap();
        arr(&v)
    };
    let matrix = |algorithm: &str, key: &str| -> Vec<f64> {
        let m: Vec<Vec<f64>> = serde_json::from_value(fixture[algorithm][key].clone())
            .unwrap_or_else(|e| panic!("{algorithm}.{key}: {e}"));
        flatten(&m)
    };
    let (q, qd, qdd, tau) = (vector("q"), vector("qd"), vector("qdd"), vector("tau"));
    let p = Puma560::nominal_params();
    let id = Puma560::inverse_dynamics_derivatives(&p, &q, &qd, &qdd);
    let fd = Puma560::forward_dynamics_derivatives(&p, &q, &qd, &tau);
    let mut ch = Checker::new();
    let rnea = "computeRNEADerivatives";
    let aba = "computeABADerivatives";
    let qdd_pinocchio: Vec<f64> = serde_json::from_value(fixture[aba]["ddq"].clone()).unwrap();
    for (what, ours, theirs) in [
        (
            "dQu/dq = dtau_dq",
            flatten(&rows(&id.d_q)),
            matrix(rnea, "dtau_dq"),
        ),
        (
            "dQu/dqd = dtau_dv",
            flatten(&rows(&id.d_qd)),
            matrix(rnea, "dtau_dv"),
        ),
        ("qdd = ddq", fd.qdd.to_vec(), qdd_pinocchio),
        (
            "dqdd/dq = ddq_dq",
            flatten(&rows(&fd.d_q)),
            matrix(aba, "ddq_dq"),
        ),
        (
            "dqdd/dqd = ddq_dv",
            flatten(&rows(&fd.d_qd)),
            matrix(aba, "ddq_dv"),
        ),
        (
            "dqdd/dtau = Minv",
            flatten(&rows(&fd.d_tau)),
            matrix(aba, "Minv"),
        ),
    ] {
        ch.check(what, "pinocchio fixture", &ours, &theirs, ROUND_OFF, 0.0);
    }
    ch.finish("puma560 vs pinocchio");
}
