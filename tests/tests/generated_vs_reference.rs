//! Every shipped robot's compiled, generated dynamics against the independent numeric
//! reference (issue 2 "Verification", SPEC §1–§2), and against model-gen's expression
//! graph interpreted before any simplification or CSE.
//!
//! For each robot in `generated::ROBOTS`, the robot file is loaded again with
//! `model_gen::load::load_robot_str` and handed to the reference; on seeded random
//! states and three parameter sets (nominal, every link 15 % heavier as in SPEC §2, and
//! a random perturbation of every nonzero parameter), the mass matrix, Christoffel
//! symbols, K, Qg, inverse and forward dynamics, energies and link poses must agree.
//!
//! Tolerance 1e-9 relative (issue 2). Both sides are exact formulas evaluated in f64,
//! so honest implementations agree to round-off (~1e-14 measured); any modelling
//! error (a wrong sign, axis, lever arm, or a missing term) is O(1e-2) or larger.
//! Relative error is taken over each quantity as a whole (see `compare`); the floors
//! below are 1e-3 of a characteristic size, so they only matter where a quantity
//! vanishes altogether.

use generated::{RobotModel, RobotVisitor};
use model_gen::derive::{derive, DeriveOptions, Evaluation};
use model_gen::model::{InertialParams, Robot};
use nalgebra::Vector3;
use rodilc_tests::compare::{flatten, Checker};
use rodilc_tests::convert::{from_generated, to_generated};
use rodilc_tests::random::{joint_kinds, mass_scaled, perturbed_params, random_state, rng, State};
use rodilc_tests::ReferenceModel;

const TOLERANCE: f64 = 1e-9;
const STATES: usize = 25;

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

fn rows<const N: usize>(m: &[[f64; N]; N]) -> Vec<f64> {
    flatten(m)
}

fn gamma_flat<const N: usize>(g: &[[[f64; N]; N]; N]) -> Vec<f64> {
    g.iter().flat_map(|m| flatten(m)).collect()
}

fn nested_flat(g: &[Vec<Vec<f64>>]) -> Vec<f64> {
    g.iter().flat_map(|m| flatten(m)).collect()
}

/// Characteristic sizes of one robot at one state, for the floors.
struct Scales {
    inertia: f64,
    force: f64,
    energy: f64,
}

fn scales(
    robot: &Robot,
    reference: &ReferenceModel,
    params: &[InertialParams],
    st: &State,
) -> Scales {
    let g = Vector3::from(robot.gravity).norm();
    let a = reference.mass_matrix(params, &st.q);
    let com = reference.centres_of_mass(params, &st.q);
    Scales {
        inertia: a.amax(),
        force: params.iter().map(|p| p.mass * (g + 1.0)).sum(),
        energy: params
            .iter()
            .zip(&com)
            .map(|(p, c)| p.mass * g * (c.norm() + 1.0))
            .sum(),
    }
}

fn load(yaml: &str, source: &str) -> Robot {
    model_gen::load::load_robot_str(yaml, std::path::Path::new(source))
        .unwrap_or_else(|e| panic!("shipped robot {source} does not load: {e}"))
}

struct CompiledVsReference {
    checker: Checker,
}

impl RobotVisitor for CompiledVsReference {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let ch = &mut self.checker;
        let robot = load(R::YAML, R::SOURCE);
        let reference = ReferenceModel::new(&robot);
        let name = R::NAME;
        ch.require(robot.dof() == N, || {
            format!("{name}: YAML has {} links, generated N = {N}", robot.dof())
        });
        ch.require(R::GRAVITY == robot.gravity, || {
            format!(
                "{name}: GRAVITY {:?} != YAML {:?}",
                R::GRAVITY,
                robot.gravity
            )
        });

        // The generated nominal parameters are the robot file's (frustum values derived by the loader).
        let nominal = robot.nominal_params();
        let generated_nominal = from_generated(&R::nominal_params());
        for (i, (g, y)) in generated_nominal.iter().zip(&nominal).enumerate() {
            let flat =
                |p: &InertialParams| [&[p.mass][..], &p.com, &p.inertia, &[p.armature]].concat();
            ch.check(
                &format!("{name} nominal_params"),
                &format!("link {i}"),
                &flat(g),
                &flat(y),
                1e-14,
                0.0,
            );
        }

        let mut r = rng(0x5eed ^ N as u64);
        let param_sets = [
            ("nominal", nominal.clone()),
            ("mass x1.15", mass_scaled(&nominal, 1.15)),
            ("perturbed", perturbed_params(&mut r, &nominal)),
        ];
        let kinds = joint_kinds(&robot);
        for (set_name, params) in &param_sets {
            let p = to_generated::<N>(params);
            for s in 0..STATES {
                let st = random_state(&mut r, &kinds);
                let ctx = format!("{set_name}, state {s}, q {:?}, qd {:?}", st.q, st.qd);
                let sc = scales(&robot, &reference, params, &st);
                let (q, qd, qdd, tau) = (
                    arr::<N>(&st.q),
                    arr::<N>(&st.qd),
                    arr::<N>(&st.qdd),
                    arr::<N>(&st.tau),
                );
                let qd2 = st.qd.iter().map(|v| v * v).sum::<f64>();

                let a_ref = reference.mass_matrix(params, &st.q);
                let a_ref_rows: Vec<f64> = a_ref
                    .row_iter()
                    .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
                    .collect();
                ch.check(
                    &format!("{name} mass_matrix"),
                    &ctx,
                    &rows(&R::mass_matrix(&p, &q)),
                    &a_ref_rows,
                    TOLERANCE,
                    0.0,
                );
                ch.check(
                    &format!("{name} christoffel"),
                    &ctx,
                    &gamma_flat(&R::christoffel(&p, &q)),
                    &nested_flat(&reference.christoffel_polarized(params, &st.q)),
                    TOLERANCE,
                    1e-3 * sc.inertia,
                );
                ch.check(
                    &format!("{name} coriolis_centrifugal"),
                    &ctx,
                    &R::coriolis_centrifugal(&p, &q, &qd),
                    reference
                        .coriolis_centrifugal(params, &st.q, &st.qd)
                        .as_slice(),
                    TOLERANCE,
                    1e-3 * sc.inertia * qd2,
                );
                ch.check(
                    &format!("{name} gravity"),
                    &ctx,
                    &R::gravity(&p, &q),
                    reference.gravity(params, &st.q).as_slice(),
                    TOLERANCE,
                    1e-3 * sc.force,
                );
                ch.check(
                    &format!("{name} inverse_dynamics"),
                    &ctx,
                    &R::inverse_dynamics(&p, &q, &qd, &qdd),
                    reference
                        .inverse_dynamics(params, &st.q, &st.qd, &st.qdd)
                        .as_slice(),
                    TOLERANCE,
                    1e-3 * sc.force,
                );
                let fd_ref = reference
                    .forward_dynamics(params, &st.q, &st.qd, &st.tau)
                    .expect("reference a is positive definite");
                ch.check(
                    &format!("{name} forward_dynamics"),
                    &ctx,
                    &R::forward_dynamics(&p, &q, &qd, &tau),
                    fd_ref.as_slice(),
                    TOLERANCE,
                    1e-3,
                );
                ch.check(
                    &format!("{name} kinetic_energy"),
                    &ctx,
                    &[R::kinetic_energy(&p, &q, &qd)],
                    &[reference.kinetic_energy(params, &st.q, &st.qd)],
                    TOLERANCE,
                    0.0,
                );
                ch.check(
                    &format!("{name} potential_energy"),
                    &ctx,
                    &[R::potential_energy(&p, &q)],
                    &[reference.potential_energy(params, &st.q)],
                    TOLERANCE,
                    1e-3 * sc.energy,
                );
                if *set_name == "nominal" {
                    let poses = R::link_poses(&q);
                    for (i, (pose, frame)) in
                        poses.iter().zip(reference.kinematics(&st.q)).enumerate()
                    {
                        let rot: Vec<f64> = (0..3)
                            .flat_map(|r| (0..3).map(move |c| (r, c)))
                            .map(|(r, c)| frame.rotation[(r, c)])
                            .collect();
                        ch.check(
                            &format!("{name} link_poses rotation"),
                            &format!("{ctx}, link {i}"),
                            &flatten(&pose.rotation),
                            &rot,
                            TOLERANCE,
                            1.0,
                        );
                        ch.check(
                            &format!("{name} link_poses translation"),
                            &format!("{ctx}, link {i}"),
                            &pose.translation,
                            frame.origin.as_slice(),
                            TOLERANCE,
                            1e-3,
                        );
                    }
                }
            }
        }
        self.checker
    }
}

#[test]
fn every_shipped_robot_matches_the_reference() {
    assert!(!generated::ROBOTS.is_empty(), "no robots are generated");
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, CompiledVsReference { checker })
            .unwrap_or_else(|| panic!("visit_robot does not know {}", info.name));
    }
    checker.finish("generated vs reference");
}

/// Compares every field of an interpreter [`Evaluation`] with the compiled kernels.
fn check_evaluation<R: RobotModel<N>, const N: usize>(
    ch: &mut Checker,
    what: &str,
    ctx: &str,
    ev: &Evaluation,
    p: &generated::Params<f64, N>,
    st: &State,
    scale: &Scales,
) {
    let (q, qd, qdd, tau) = (
        arr::<N>(&st.q),
        arr::<N>(&st.qd),
        arr::<N>(&st.qdd),
        arr::<N>(&st.tau),
    );
    let qd2 = st.qd.iter().map(|v| v * v).sum::<f64>();
    ch.check(
        &format!("{what} mass_matrix"),
        ctx,
        &rows(&R::mass_matrix(p, &q)),
        &flatten(&ev.mass_matrix),
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} christoffel"),
        ctx,
        &gamma_flat(&R::christoffel(p, &q)),
        &nested_flat(&ev.christoffel),
        TOLERANCE,
        1e-3 * scale.inertia,
    );
    ch.check(
        &format!("{what} coriolis_centrifugal"),
        ctx,
        &R::coriolis_centrifugal(p, &q, &qd),
        &ev.coriolis_centrifugal,
        TOLERANCE,
        1e-3 * scale.inertia * qd2,
    );
    ch.check(
        &format!("{what} gravity"),
        ctx,
        &R::gravity(p, &q),
        &ev.gravity,
        TOLERANCE,
        1e-3 * scale.force,
    );
    ch.check(
        &format!("{what} inverse_dynamics"),
        ctx,
        &R::inverse_dynamics(p, &q, &qd, &qdd),
        &ev.inverse_dynamics,
        TOLERANCE,
        1e-3 * scale.force,
    );
    ch.check(
        &format!("{what} forward_dynamics"),
        ctx,
        &R::forward_dynamics(p, &q, &qd, &tau),
        &ev.forward_dynamics,
        TOLERANCE,
        1e-3,
    );
    ch.check(
        &format!("{what} kinetic_energy"),
        ctx,
        &[R::kinetic_energy(p, &q, &qd)],
        &[ev.kinetic_energy],
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} potential_energy"),
        ctx,
        &[R::potential_energy(p, &q)],
        &[ev.potential_energy],
        TOLERANCE,
        1e-3 * scale.energy,
    );
}

struct CompiledVsInterpreter {
    checker: Checker,
}

impl RobotVisitor for CompiledVsInterpreter {
    type Output = Checker;
    fn visit<R: RobotModel<N>, const N: usize>(mut self) -> Checker {
        let robot = load(R::YAML, R::SOURCE);
        let reference = ReferenceModel::new(&robot);
        let unsimplified = derive(&robot, &DeriveOptions::literal());
        let nominal = robot.nominal_params();
        let mut r = rng(0xc0de ^ N as u64);
        let kinds = joint_kinds(&robot);
        for (set_name, params) in [
            ("nominal", nominal.clone()),
            ("mass x1.15", mass_scaled(&nominal, 1.15)),
        ] {
            let p = to_generated::<N>(&params);
            for s in 0..10 {
                let st = random_state(&mut r, &kinds);
                let ev = unsimplified.evaluate(&params, &st.q, &st.qd, &st.qdd, &st.tau);
                let sc = scales(&robot, &reference, &params, &st);
                let ctx = format!("{set_name}, state {s}, q {:?}", st.q);
                check_evaluation::<R, N>(
                    &mut self.checker,
                    &format!("{} compiled vs unsimplified", R::NAME),
                    &ctx,
                    &ev,
                    &p,
                    &st,
                    &sc,
                );
            }
        }
        self.checker
    }
}

#[test]
fn compiled_code_matches_the_unsimplified_interpreter() {
    let mut checker = Checker::new();
    for info in generated::ROBOTS {
        checker = generated::visit_robot(info.name, CompiledVsInterpreter { checker })
            .unwrap_or_else(|| panic!("visit_robot does not know {}", info.name));
    }
    checker.finish("compiled vs unsimplified interpreter");
}
