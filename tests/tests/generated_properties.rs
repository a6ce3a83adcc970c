//! Physical and structural properties of every shipped robot's generated dynamics
//! (docs/method.md §1.10, sanity properties), on seeded random states:
//!
//! - `a(q)` symmetric positive definite;
//! - `Gamma_ab,c = Gamma_ba,c`, and `K_c = sum_ab Gamma_ab,c qd_a qd_b` (christoffel and
//!   coriolis_centrifugal agree);
//! - `da/dt - 2C` skew-symmetric with `C_cb = sum_a Gamma_ab,c qd_a`, `da/dt` by finite
//!   differences of the generated `a` along `qd` (with the exact identity
//!   `da_bc/dt = sum_a (Gamma_ab,c + Gamma_ac,b) qd_a` the property would hold by
//!   construction and test nothing);
//! - `Qg = -dV/dq` by central finite differences of the generated potential energy;
//! - inverse dynamics inverts forward dynamics;
//! - energy conserved in zero-torque motion (RK4 on the generated forward dynamics);
//! - the `wide::f64x4` kernels agree with `f64` lane by lane, the `f32` kernels with
//!   `f64` to f32 accuracy.

use generated::{LinkParams, Params, RobotModel, RobotVisitor};
use nalgebra::{DMatrix, Vector3};
use rand_chacha::ChaCha8Rng;
use robot::model::{InertialParams, Robot};
use rodilc_tests::compare::{flatten, Checker};
use rodilc_tests::convert::to_generated;
use rodilc_tests::integrate::rk4_step;
use rodilc_tests::random::{joint_kinds, mass_scaled, perturbed_params, random_state, rng, State};
use wide::f64x4;

/// Pure round-off on O(1000) operations.
const ROUND_OFF: f64 = 1e-12;
/// Fourth-order central differences with h = 1e-3 (see `reference_consistency`).
const FINITE_DIFFERENCE: f64 = 1e-8;
const H: f64 = 1e-3;
const STATES: usize = 20;

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

fn load(yaml: &str, source: &str) -> Robot {
    robot::load::load_robot_str(yaml, std::path::Path::new(source))
        .unwrap_or_else(|e| panic!("shipped robot {source} does not load: {e}"))
}

fn matrix<const N: usize>(m: &[[f64; N]; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |r, c| m[r][c])
}

fn force_scale(robot: &Robot, params: &[InertialParams]) -> f64 {
    let g = Vector3::from(robot.gravity).norm();
    params.iter().map(|p| p.mass * (g + 1.0)).sum()
}

/// Parameter sets the properties are checked with: nominal and two valid perturbations.
fn parameter_sets(r: &mut ChaCha8Rng, robot: &Robot) -> Vec<(&'static str, Vec<InertialParams>)> {
    let nominal = robot.nominal_params();
    vec![
        ("nominal", nominal.clone()),
        ("mass x1.15", mass_scaled(&nominal, 1.15)),
        ("perturbed", perturbed_params(r, &nominal)),
    ]
}

struct Properties {
    checker: Checker,
}

impl RobotVisitor for Properties {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let ch = &mut self.checker;
        let name = R::NAME;
        let robot = load(R::YAML, R::SOURCE);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0x9a9e ^ N as u64);
        for (set_name, params) in parameter_sets(&mut r, &robot) {
            let p = to_generated::<N>(&params);
            for s in 0..STATES {
                let st = random_state(&mut r, &kinds);
                let ctx = format!("{set_name}, state {s}, q {:?}, qd {:?}", st.q, st.qd);
                let (q, qd, tau) = (arr::<N>(&st.q), arr::<N>(&st.qd), arr::<N>(&st.tau));
                let a = matrix(&R::mass_matrix(&p, &q));
                let a_scale = a.amax();

                ch.check(
                    &format!("{name} a symmetric"),
                    &ctx,
                    a.as_slice(),
                    a.transpose().as_slice(),
                    ROUND_OFF,
                    0.0,
                );
                let min_eig = a.clone().symmetric_eigenvalues().min();
                ch.require(min_eig > 0.0 && a.clone().cholesky().is_some(), || {
                    format!("{name} ({ctx}): a not positive definite, min eigenvalue {min_eig:e}")
                });

                let gamma = R::christoffel(&p, &q);
                let swapped: Vec<f64> = (0..N)
                    .flat_map(|a| (0..N).flat_map(move |b| (0..N).map(move |c| (b, a, c))))
                    .map(|(b, a, c)| gamma[b][a][c])
                    .collect();
                let flat: Vec<f64> = gamma.iter().flat_map(|m| flatten(m)).collect();
                ch.check(
                    &format!("{name} Gamma_ab,c = Gamma_ba,c"),
                    &ctx,
                    &flat,
                    &swapped,
                    ROUND_OFF,
                    1e-3 * a_scale,
                );

                let qd2: f64 = st.qd.iter().map(|v| v * v).sum();
                let k_from_gamma: Vec<f64> = (0..N)
                    .map(|c| {
                        (0..N)
                            .map(|i| (0..N).map(|j| gamma[i][j][c] * qd[i] * qd[j]).sum::<f64>())
                            .sum()
                    })
                    .collect();
                ch.check(
                    &format!("{name} K = sum Gamma qd qd"),
                    &ctx,
                    &R::coriolis_centrifugal(&p, &q, &qd),
                    &k_from_gamma,
                    ROUND_OFF,
                    1e-3 * a_scale * qd2,
                );

                let along = |t: f64| {
                    let x: [f64; N] = std::array::from_fn(|i| q[i] + t * qd[i]);
                    matrix(&R::mass_matrix(&p, &x))
                };
                let a_dot =
                    (along(-2.0 * H) - along(2.0 * H) + 8.0 * (along(H) - along(-H))) / (12.0 * H);
                let c_matrix = DMatrix::from_fn(N, N, |c, b| {
                    (0..N).map(|i| gamma[i][b][c] * qd[i]).sum::<f64>()
                });
                let skew = &a_dot - 2.0 * &c_matrix;
                let symmetric_part = &skew + skew.transpose();
                let zeros = vec![0.0; N * N];
                ch.check(
                    &format!("{name} da/dt - 2C skew"),
                    &ctx,
                    symmetric_part.as_slice(),
                    &zeros,
                    FINITE_DIFFERENCE,
                    a_dot
                        .amax()
                        .max(a_scale * st.qd.iter().fold(0.0f64, |m, v| m.max(v.abs()))),
                );

                let dv: Vec<f64> = (0..N)
                    .map(|k| {
                        let v = |t: f64| {
                            let mut x = q;
                            x[k] += t;
                            R::potential_energy(&p, &x)
                        };
                        -(v(-2.0 * H) - v(2.0 * H) + 8.0 * (v(H) - v(-H))) / (12.0 * H)
                    })
                    .collect();
                ch.check(
                    &format!("{name} Qg = -dV/dq"),
                    &ctx,
                    &R::gravity(&p, &q),
                    &dv,
                    FINITE_DIFFERENCE,
                    force_scale(&robot, &params),
                );

                let qdd = R::forward_dynamics(&p, &q, &qd, &tau);
                ch.check(
                    &format!("{name} ID(FD(tau)) = tau"),
                    &ctx,
                    &R::inverse_dynamics(&p, &q, &qd, &qdd),
                    &tau,
                    1e-10,
                    force_scale(&robot, &params),
                );

                let t = R::kinetic_energy(&p, &q, &qd);
                let qd_v = nalgebra::DVector::from_column_slice(&qd);
                ch.check(
                    &format!("{name} T = qd a qd / 2"),
                    &ctx,
                    &[t],
                    &[0.5 * qd_v.dot(&(&a * &qd_v))],
                    ROUND_OFF,
                    0.0,
                );
            }
        }
        self.checker
    }
}

#[test]
fn generated_dynamics_have_the_physical_properties() {
    assert!(!generated::ROBOTS.is_empty(), "no robots are generated");
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, Properties { checker })
            .unwrap_or_else(|| panic!("visit_robot does not know {}", info.name));
    }
    checker.finish("generated dynamics properties");
}

struct EnergyDrift;

impl RobotVisitor for EnergyDrift {
    type Output = (f64, f64);
    /// (worst relative drift of the generated model, smallest drift of a model with K scaled by 0.9).
    fn visit<R: RobotModel<N>, const N: usize>(self) -> (f64, f64) {
        let robot = load(R::YAML, R::SOURCE);
        let p = R::nominal_params();
        let mut r = rng(0xe9e ^ N as u64);
        let mut worst = 0.0f64;
        let mut broken_min = f64::INFINITY;
        for _ in 0..3 {
            let st = random_state(&mut r, &joint_kinds(&robot));
            for k_factor in [1.0, 0.9] {
                let f = |q: &[f64], qd: &[f64]| -> Vec<f64> {
                    let (q, qd) = (arr::<N>(q), arr::<N>(qd));
                    let k = R::coriolis_centrifugal(&p, &q, &qd);
                    let tau: [f64; N] = std::array::from_fn(|i| (1.0 - k_factor) * k[i]);
                    R::forward_dynamics(&p, &q, &qd, &tau).to_vec()
                };
                let energy = |q: &[f64], qd: &[f64]| {
                    R::kinetic_energy(&p, &arr(q), &arr(qd)) + R::potential_energy(&p, &arr(q))
                };
                let (mut q, mut qd) = (st.q.clone(), st.qd.clone());
                let e0 = energy(&q, &qd);
                let mut t_max = R::kinetic_energy(&p, &arr(&q), &arr(&qd));
                let mut drift = 0.0f64;
                for _ in 0..500 {
                    (q, qd) = rk4_step(&f, &q, &qd, 1e-3);
                    t_max = t_max.max(R::kinetic_energy(&p, &arr(&q), &arr(&qd)));
                    drift = drift.max((energy(&q, &qd) - e0).abs());
                }
                let relative = drift / t_max;
                if k_factor == 1.0 {
                    worst = worst.max(relative);
                } else {
                    broken_min = broken_min.min(relative);
                }
            }
        }
        (worst, broken_min)
    }
}

#[test]
fn zero_torque_motion_conserves_energy() {
    // Same bound and justification as `reference_consistency`: dt = 1 ms over 0.5 s,
    // RK4 error ~ T (dt / tau)^4 / tau ~ 5e-8 for time scales tau >= 0.1 s; bound 1e-6.
    // A 10 % error in K must be caught by the same bound.
    const BOUND: f64 = 1e-6;
    let mut failures = Vec::new();
    for info in generated::ROBOTS {
        let (drift, broken) = generated::visit_robot(info.name, EnergyDrift).unwrap();
        println!(
            "{}: relative energy drift {drift:.3e} (K x 0.9: {broken:.3e})",
            info.name
        );
        if drift >= BOUND {
            failures.push(format!(
                "{}: relative energy drift {drift:e} >= {BOUND:e}",
                info.name
            ));
        }
        if info.dof >= 2 && broken <= 100.0 * BOUND {
            failures.push(format!(
                "{}: the check is blind, K x 0.9 drifts only {broken:e}",
                info.name
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn to_lanes<const N: usize>(sets: [&Params<f64, N>; 4]) -> Params<f64x4, N> {
    Params {
        links: std::array::from_fn(|i| {
            let lane =
                |f: &dyn Fn(&LinkParams<f64>) -> f64| f64x4::from(sets.map(|s| f(&s.links[i])));
            LinkParams {
                mass: lane(&|l| l.mass),
                com: std::array::from_fn(|k| lane(&|l| l.com[k])),
                inertia: std::array::from_fn(|k| lane(&|l| l.inertia[k])),
                armature: lane(&|l| l.armature),
            }
        }),
    }
}

fn lanes<const N: usize>(states: &[[f64; N]; 4]) -> [f64x4; N] {
    std::array::from_fn(|i| f64x4::from([states[0][i], states[1][i], states[2][i], states[3][i]]))
}

fn lane<const N: usize>(v: &[f64x4; N], l: usize) -> [f64; N] {
    std::array::from_fn(|i| v[i].to_array()[l])
}

fn lane_matrix<const N: usize>(m: &[[f64x4; N]; N], l: usize) -> Vec<f64> {
    m.iter()
        .flat_map(|row| row.iter().map(move |x| x.to_array()[l]))
        .collect()
}

struct SimdAndSinglePrecision {
    checker: Checker,
}

impl RobotVisitor for SimdAndSinglePrecision {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let ch = &mut self.checker;
        let name = R::NAME;
        let robot = load(R::YAML, R::SOURCE);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0x51d ^ N as u64);
        let sets: Vec<Params<f64, N>> = parameter_sets(&mut r, &robot)
            .iter()
            .map(|(_, p)| to_generated::<N>(p))
            .collect();
        for batch in 0..5 {
            // Four different states and parameter sets, one per lane.
            let states: Vec<State> = (0..4).map(|_| random_state(&mut r, &kinds)).collect();
            let per_lane = |f: &dyn Fn(&State) -> &Vec<f64>| -> [[f64; N]; 4] {
                std::array::from_fn(|l| arr::<N>(f(&states[l])))
            };
            let (q4, qd4, qdd4, tau4) = (
                per_lane(&|s| &s.q),
                per_lane(&|s| &s.qd),
                per_lane(&|s| &s.qdd),
                per_lane(&|s| &s.tau),
            );
            let lane_params = [&sets[0], &sets[1], &sets[2], &sets[batch % 3]];
            let pw = to_lanes(lane_params);
            let (q, qd, qdd, tau) = (lanes(&q4), lanes(&qd4), lanes(&qdd4), lanes(&tau4));
            let a = R::mass_matrix(&pw, &q);
            let gamma = R::christoffel(&pw, &q);
            let k = R::coriolis_centrifugal(&pw, &q, &qd);
            let g = R::gravity(&pw, &q);
            let id = R::inverse_dynamics(&pw, &q, &qd, &qdd);
            let fd = R::forward_dynamics(&pw, &q, &qd, &tau);
            let t = R::kinetic_energy(&pw, &q, &qd).to_array();
            let v = R::potential_energy(&pw, &q).to_array();
            let poses = R::link_poses(&q);
            for l in 0..4 {
                let p = lane_params[l];
                let ctx = format!("batch {batch}, lane {l}, q {:?}", q4[l]);
                let (ql, qdl, qddl, taul) = (&q4[l], &qd4[l], &qdd4[l], &tau4[l]);
                let a1 = R::mass_matrix(p, ql);
                // Lanes run the same IEEE operations as f64 except for wide's sin/cos
                // (a polynomial kernel, within a few ulp of std's): a few ulp through O(1000) operations.
                const LANE: f64 = 1e-12;
                let a_scale = a1.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                let qd2: f64 = qdl.iter().map(|x| x * x).sum();
                let force = force_scale(&robot, &rodilc_tests::convert::from_generated(p));
                ch.check(
                    &format!("{name} f64x4 mass_matrix"),
                    &ctx,
                    &lane_matrix(&a, l),
                    &flatten(&a1),
                    LANE,
                    0.0,
                );
                let gamma_lane: Vec<f64> = gamma.iter().flat_map(|m| lane_matrix(m, l)).collect();
                let gamma1: Vec<f64> = R::christoffel(p, ql)
                    .iter()
                    .flat_map(|m| flatten(m))
                    .collect();
                ch.check(
                    &format!("{name} f64x4 christoffel"),
                    &ctx,
                    &gamma_lane,
                    &gamma1,
                    LANE,
                    1e-3 * a_scale,
                );
                ch.check(
                    &format!("{name} f64x4 coriolis_centrifugal"),
                    &ctx,
                    &lane(&k, l),
                    &R::coriolis_centrifugal(p, ql, qdl),
                    LANE,
                    1e-3 * a_scale * qd2,
                );
                ch.check(
                    &format!("{name} f64x4 gravity"),
                    &ctx,
                    &lane(&g, l),
                    &R::gravity(p, ql),
                    LANE,
                    1e-3 * force,
                );
                ch.check(
                    &format!("{name} f64x4 inverse_dynamics"),
                    &ctx,
                    &lane(&id, l),
                    &R::inverse_dynamics(p, ql, qdl, qddl),
                    LANE,
                    1e-3 * force,
                );
                // The solve amplifies the kernels' error by at most cond(a) (<= 1e3 here, checked below).
                let a_m = matrix(&a1);
                let eig = a_m.symmetric_eigenvalues();
                let cond = eig.max() / eig.min();
                ch.require(cond < 1e3, || {
                    format!("{name} ({ctx}): cond(a) = {cond:e}, tolerances assume < 1e3")
                });
                ch.check(
                    &format!("{name} f64x4 forward_dynamics"),
                    &ctx,
                    &lane(&fd, l),
                    &R::forward_dynamics(p, ql, qdl, taul),
                    LANE * cond,
                    1e-3,
                );
                ch.check(
                    &format!("{name} f64x4 kinetic_energy"),
                    &ctx,
                    &[t[l]],
                    &[R::kinetic_energy(p, ql, qdl)],
                    LANE,
                    0.0,
                );
                ch.check(
                    &format!("{name} f64x4 potential_energy"),
                    &ctx,
                    &[v[l]],
                    &[R::potential_energy(p, ql)],
                    LANE,
                    1e-3 * force,
                );
                for (i, (pw_i, p1)) in poses.iter().zip(R::link_poses(ql)).enumerate() {
                    let rot: Vec<f64> = pw_i
                        .rotation
                        .iter()
                        .flat_map(|row| row.iter().map(|x| x.to_array()[l]))
                        .collect();
                    ch.check(
                        &format!("{name} f64x4 link_poses"),
                        &format!("{ctx}, link {i}"),
                        &rot,
                        &flatten(&p1.rotation),
                        LANE,
                        1.0,
                    );
                    ch.check(
                        &format!("{name} f64x4 link_poses"),
                        &format!("{ctx}, link {i}"),
                        &lane(&pw_i.translation, l),
                        &p1.translation,
                        LANE,
                        1e-3,
                    );
                }
            }

            // f32: compared with f64 at the same f32-rounded inputs, so only f32 arithmetic
            // differs. Unit round-off u = 6e-8; rounding errors of a sum of k terms grow
            // like sqrt(k) u in practice (k <~ 200 here: ~14 u = 8.5e-7; the worst case
            // k u = 1.2e-5 needs every rounding to line up), measured worst ~6 u. Tolerance
            // 2e-6 (33 u), relative to the size of the terms summed, so the floors here
            // are the full characteristic sizes (a value that cancels to near zero keeps
            // the absolute error of its terms). The solve multiplies by cond(a).
            const SINGLE: f64 = 2e-6;
            let p = lane_params[0];
            let p32 = Params {
                links: p.links.map(|l| LinkParams {
                    mass: l.mass as f32,
                    com: l.com.map(|x| x as f32),
                    inertia: l.inertia.map(|x| x as f32),
                    armature: l.armature as f32,
                }),
            };
            let p_back = Params {
                links: p32.links.map(|l| LinkParams {
                    mass: l.mass as f64,
                    com: l.com.map(f64::from),
                    inertia: l.inertia.map(f64::from),
                    armature: l.armature as f64,
                }),
            };
            let r32 = |v: &[f64; N]| v.map(|x| x as f32);
            let r64 = |v: &[f32; N]| v.map(f64::from);
            let (q32, qd32, qdd32, tau32) =
                (r32(&q4[0]), r32(&qd4[0]), r32(&qdd4[0]), r32(&tau4[0]));
            let (q64, qd64, qdd64, tau64) = (r64(&q32), r64(&qd32), r64(&qdd32), r64(&tau32));
            let ctx = format!("batch {batch}, q {q64:?}");
            let a64 = R::mass_matrix(&p_back, &q64);
            let a_scale = a64.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            let qd2: f64 = qd64.iter().map(|x| x * x).sum();
            let force = force_scale(&robot, &rodilc_tests::convert::from_generated(&p_back));
            let m32 = |m: [[f32; N]; N]| {
                m.iter()
                    .flat_map(|r| r.map(f64::from))
                    .collect::<Vec<f64>>()
            };
            ch.check(
                &format!("{name} f32 mass_matrix"),
                &ctx,
                &m32(R::mass_matrix(&p32, &q32)),
                &flatten(&a64),
                SINGLE,
                0.0,
            );
            let g32: Vec<f64> = R::christoffel(&p32, &q32)
                .iter()
                .flat_map(|m| m32(*m))
                .collect();
            let g64: Vec<f64> = R::christoffel(&p_back, &q64)
                .iter()
                .flat_map(|m| flatten(m))
                .collect();
            ch.check(
                &format!("{name} f32 christoffel"),
                &ctx,
                &g32,
                &g64,
                SINGLE,
                a_scale,
            );
            ch.check(
                &format!("{name} f32 coriolis_centrifugal"),
                &ctx,
                &r64(&R::coriolis_centrifugal(&p32, &q32, &qd32)),
                &R::coriolis_centrifugal(&p_back, &q64, &qd64),
                SINGLE,
                a_scale * qd2,
            );
            ch.check(
                &format!("{name} f32 gravity"),
                &ctx,
                &r64(&R::gravity(&p32, &q32)),
                &R::gravity(&p_back, &q64),
                SINGLE,
                force,
            );
            ch.check(
                &format!("{name} f32 inverse_dynamics"),
                &ctx,
                &r64(&R::inverse_dynamics(&p32, &q32, &qd32, &qdd32)),
                &R::inverse_dynamics(&p_back, &q64, &qd64, &qdd64),
                SINGLE,
                force,
            );
            let eig = matrix(&a64).symmetric_eigenvalues();
            let cond = eig.max() / eig.min();
            ch.check(
                &format!("{name} f32 forward_dynamics"),
                &ctx,
                &r64(&R::forward_dynamics(&p32, &q32, &qd32, &tau32)),
                &R::forward_dynamics(&p_back, &q64, &qd64, &tau64),
                SINGLE * cond,
                1.0,
            );
            ch.check(
                &format!("{name} f32 kinetic_energy"),
                &ctx,
                &[f64::from(R::kinetic_energy(&p32, &q32, &qd32))],
                &[R::kinetic_energy(&p_back, &q64, &qd64)],
                SINGLE,
                0.0,
            );
            ch.check(
                &format!("{name} f32 potential_energy"),
                &ctx,
                &[f64::from(R::potential_energy(&p32, &q32))],
                &[R::potential_energy(&p_back, &q64)],
                SINGLE,
                force,
            );
        }
        self.checker
    }
}

#[test]
fn simd_and_single_precision_kernels_agree_with_f64() {
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, SimdAndSinglePrecision { checker }).unwrap();
    }
    checker.finish("f64x4 and f32 kernels vs f64");
}

/// `inverse_dynamics_with_trig` / `forward_dynamics_with_trig` with
/// `joint_trig(q)` give the plain kernels' results bit for bit, in every scalar
/// type (the runtime shares one `joint_trig` between the controller and the
/// plant's first RK4 stage, and its results must not depend on that).
struct SharedTrig;

impl SharedTrig {
    fn check<R: RobotModel<N>, S: generated::Scalar, const N: usize>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        x: &[S; N],
        bits: impl Fn(&[S; N]) -> Vec<u64>,
        ctx: &str,
    ) {
        let t = R::joint_trig(q);
        assert_eq!(
            bits(&R::inverse_dynamics_with_trig(p, &t, q, qd, x)),
            bits(&R::inverse_dynamics(p, q, qd, x)),
            "{} inverse dynamics, {ctx}",
            R::NAME
        );
        assert_eq!(
            bits(&R::forward_dynamics_with_trig(p, &t, q, qd, x)),
            bits(&R::forward_dynamics(p, q, qd, x)),
            "{} forward dynamics, {ctx}",
            R::NAME
        );
        // prismatic joints carry no trig; every revolute angle a kernel reads is set
        for (j, joint) in R::JOINTS.iter().enumerate() {
            if joint.kind == generated::JointKind::Prismatic {
                assert_eq!(bits(&[t.sin[j]; N]), bits(&[S::zero(); N]));
            }
        }
    }
}

impl RobotVisitor for SharedTrig {
    type Output = usize;
    fn visit<R: RobotModel<N>, const N: usize>(self) -> usize {
        let robot = load(R::YAML, R::SOURCE);
        let kinds = joint_kinds(&robot);
        let mut r = rng(0x7e16 ^ N as u64);
        let nominal = R::nominal_params();
        let mut checked = 0;
        for s in 0..STATES {
            let st: [State; 4] = std::array::from_fn(|_| random_state(&mut r, &kinds));
            let ctx = format!("state {s}");
            let (q, qd, x) = (
                arr::<N>(&st[0].q),
                arr::<N>(&st[0].qd),
                arr::<N>(&st[0].tau),
            );
            let f64_bits = |v: &[f64; N]| v.iter().map(|x| x.to_bits()).collect();
            Self::check::<R, f64, N>(&nominal, &q, &qd, &x, f64_bits, &ctx);
            let f32_bits = |v: &[f32; N]| v.iter().map(|x| u64::from(x.to_bits())).collect();
            let p32 = Params {
                links: nominal.links.map(|l| LinkParams {
                    mass: l.mass as f32,
                    com: l.com.map(|c| c as f32),
                    inertia: l.inertia.map(|c| c as f32),
                    armature: l.armature as f32,
                }),
            };
            let to32 = |v: &[f64; N]| v.map(|x| x as f32);
            Self::check::<R, f32, N>(&p32, &to32(&q), &to32(&qd), &to32(&x), f32_bits, &ctx);
            let qs: [[f64; N]; 4] = std::array::from_fn(|l| arr::<N>(&st[l].q));
            let qds: [[f64; N]; 4] = std::array::from_fn(|l| arr::<N>(&st[l].qd));
            let xs: [[f64; N]; 4] = std::array::from_fn(|l| arr::<N>(&st[l].tau));
            let lanes_bits = |v: &[f64x4; N]| {
                v.iter()
                    .flat_map(|x| x.to_array().map(f64::to_bits))
                    .collect()
            };
            Self::check::<R, f64x4, N>(
                &to_lanes([&nominal; 4]),
                &lanes(&qs),
                &lanes(&qds),
                &lanes(&xs),
                lanes_bits,
                &ctx,
            );
            checked += 1;
        }
        checked
    }
}

#[test]
fn kernels_with_shared_trig_equal_the_plain_kernels_bit_for_bit() {
    for info in generated::ROBOTS {
        let checked = generated::visit_robot(info.name, SharedTrig).unwrap();
        assert_eq!(checked, STATES, "{}", info.name);
    }
}
