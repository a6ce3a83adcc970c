//! model-gen's symbolic derivation (SPEC §1), evaluated by its expression-graph
//! interpreter without compiling anything, against the independent numeric reference
//! on seeded random robots built here: 1–7 DOF, revolute and prismatic joints,
//! axis-aligned and oblique axes, zero and nonzero offsets and centres of mass, full
//! inertia tensors, armature, oblique gravity. Three variants of the derivation are
//! checked, each against the reference and against the literal one, so neither
//! simplification nor the link-frame reformulation changes a value:
//! `DeriveOptions::default()` (what is compiled), `simplify: false` with link frames,
//! and `DeriveOptions::literal()` (SPEC §1's world-frame sums, no simplification).
//!
//! Tolerance 1e-9 relative, as for the compiled code (see `generated_vs_reference`):
//! the interpreter and the reference are both exact formulas in f64 and differ by
//! round-off only; floors are 1e-3 of a characteristic size of each quantity.

use model_gen::derive::{derive, DeriveOptions, Evaluation};
use model_gen::model::{InertialParams, Robot};
use nalgebra::Vector3;
use rodilc_tests::compare::{flatten, Checker};
use rodilc_tests::random::{joint_kinds, perturbed_params, random_robot, random_state, rng, State};
use rodilc_tests::ReferenceModel;

const TOLERANCE: f64 = 1e-9;
const ROBOTS_PER_DOF: usize = 4;
const STATES: usize = 5;

fn gamma_flat(g: &[Vec<Vec<f64>>]) -> Vec<f64> {
    g.iter().flat_map(|m| flatten(m)).collect()
}

struct Scales {
    inertia: f64,
    force: f64,
    energy: f64,
    qd2: f64,
}

fn scales(
    robot: &Robot,
    reference: &ReferenceModel,
    params: &[InertialParams],
    st: &State,
) -> Scales {
    let g = Vector3::from(robot.gravity).norm();
    let com = reference.centres_of_mass(params, &st.q);
    Scales {
        inertia: reference.mass_matrix(params, &st.q).amax(),
        force: params.iter().map(|p| p.mass * (g + 1.0)).sum(),
        energy: params
            .iter()
            .zip(&com)
            .map(|(p, c)| p.mass * g * (c.norm() + 1.0))
            .sum(),
        qd2: st.qd.iter().map(|v| v * v).sum(),
    }
}

/// Compares an evaluation with the reference.
fn check_against_reference(
    ch: &mut Checker,
    what: &str,
    ctx: &str,
    ev: &Evaluation,
    reference: &ReferenceModel,
    params: &[InertialParams],
    st: &State,
    sc: &Scales,
) {
    let a = reference.mass_matrix(params, &st.q);
    let a_rows: Vec<f64> = a
        .row_iter()
        .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
        .collect();
    ch.check(
        &format!("{what} mass_matrix"),
        ctx,
        &flatten(&ev.mass_matrix),
        &a_rows,
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} christoffel"),
        ctx,
        &gamma_flat(&ev.christoffel),
        &gamma_flat(&reference.christoffel_polarized(params, &st.q)),
        TOLERANCE,
        1e-3 * sc.inertia,
    );
    ch.check(
        &format!("{what} coriolis_centrifugal"),
        ctx,
        &ev.coriolis_centrifugal,
        reference
            .coriolis_centrifugal(params, &st.q, &st.qd)
            .as_slice(),
        TOLERANCE,
        1e-3 * sc.inertia * sc.qd2,
    );
    ch.check(
        &format!("{what} gravity"),
        ctx,
        &ev.gravity,
        reference.gravity(params, &st.q).as_slice(),
        TOLERANCE,
        1e-3 * sc.force,
    );
    ch.check(
        &format!("{what} inverse_dynamics"),
        ctx,
        &ev.inverse_dynamics,
        reference
            .inverse_dynamics(params, &st.q, &st.qd, &st.qdd)
            .as_slice(),
        TOLERANCE,
        1e-3 * sc.force,
    );
    let fd = reference
        .forward_dynamics(params, &st.q, &st.qd, &st.tau)
        .expect("reference a is positive definite");
    ch.check(
        &format!("{what} forward_dynamics"),
        ctx,
        &ev.forward_dynamics,
        fd.as_slice(),
        TOLERANCE,
        1e-3,
    );
    ch.check(
        &format!("{what} kinetic_energy"),
        ctx,
        &[ev.kinetic_energy],
        &[reference.kinetic_energy(params, &st.q, &st.qd)],
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} potential_energy"),
        ctx,
        &[ev.potential_energy],
        &[reference.potential_energy(params, &st.q)],
        TOLERANCE,
        1e-3 * sc.energy,
    );
    for (i, ((rotation, translation), frame)) in ev
        .link_poses
        .iter()
        .zip(reference.kinematics(&st.q))
        .enumerate()
    {
        let rot: Vec<f64> = (0..3)
            .flat_map(|r| (0..3).map(move |c| (r, c)))
            .map(|(r, c)| frame.rotation[(r, c)])
            .collect();
        ch.check(
            &format!("{what} link_poses rotation"),
            &format!("{ctx}, link {i}"),
            &flatten(rotation),
            &rot,
            TOLERANCE,
            1.0,
        );
        ch.check(
            &format!("{what} link_poses translation"),
            &format!("{ctx}, link {i}"),
            translation,
            frame.origin.as_slice(),
            TOLERANCE,
            1e-3,
        );
    }
}

fn check_against_each_other(
    ch: &mut Checker,
    what: &str,
    ctx: &str,
    x: &Evaluation,
    y: &Evaluation,
    sc: &Scales,
) {
    ch.check(
        &format!("{what} mass_matrix"),
        ctx,
        &flatten(&x.mass_matrix),
        &flatten(&y.mass_matrix),
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} christoffel"),
        ctx,
        &gamma_flat(&x.christoffel),
        &gamma_flat(&y.christoffel),
        TOLERANCE,
        1e-3 * sc.inertia,
    );
    ch.check(
        &format!("{what} coriolis_centrifugal"),
        ctx,
        &x.coriolis_centrifugal,
        &y.coriolis_centrifugal,
        TOLERANCE,
        1e-3 * sc.inertia * sc.qd2,
    );
    ch.check(
        &format!("{what} gravity"),
        ctx,
        &x.gravity,
        &y.gravity,
        TOLERANCE,
        1e-3 * sc.force,
    );
    ch.check(
        &format!("{what} inverse_dynamics"),
        ctx,
        &x.inverse_dynamics,
        &y.inverse_dynamics,
        TOLERANCE,
        1e-3 * sc.force,
    );
    ch.check(
        &format!("{what} forward_dynamics"),
        ctx,
        &x.forward_dynamics,
        &y.forward_dynamics,
        TOLERANCE,
        1e-3,
    );
    ch.check(
        &format!("{what} kinetic_energy"),
        ctx,
        &[x.kinetic_energy],
        &[y.kinetic_energy],
        TOLERANCE,
        0.0,
    );
    ch.check(
        &format!("{what} potential_energy"),
        ctx,
        &[x.potential_energy],
        &[y.potential_energy],
        TOLERANCE,
        1e-3 * sc.energy,
    );
}

#[test]
fn derivation_matches_reference_on_random_robots() {
    let mut r = rng(7);
    let mut ch = Checker::new();
    for dof in 1..=7 {
        for k in 0..ROBOTS_PER_DOF {
            let robot = random_robot(&mut r, dof, &format!("random_{dof}_{k}"));
            let reference = ReferenceModel::new(&robot);
            let variants = [
                ("optimised", derive(&robot, &DeriveOptions::default())),
                (
                    "unsimplified link-frame",
                    derive(
                        &robot,
                        &DeriveOptions {
                            simplify: false,
                            ..DeriveOptions::default()
                        },
                    ),
                ),
                ("literal", derive(&robot, &DeriveOptions::literal())),
            ];
            let nominal = robot.nominal_params();
            let kinds = joint_kinds(&robot);
            for s in 0..STATES {
                // Alternate nominal and perturbed parameters (same structural zeros).
                let params = if s % 2 == 0 {
                    nominal.clone()
                } else {
                    perturbed_params(&mut r, &nominal)
                };
                let st = random_state(&mut r, &kinds);
                let sc = scales(&robot, &reference, &params, &st);
                let ctx = format!(
                    "{} {:?} axes {:?}, state {s}, q {:?}",
                    robot.name,
                    kinds,
                    robot.links.iter().map(|l| l.joint.axis).collect::<Vec<_>>(),
                    st.q
                );
                let evaluations: Vec<Evaluation> = variants
                    .iter()
                    .map(|(_, d)| d.evaluate(&params, &st.q, &st.qd, &st.qdd, &st.tau))
                    .collect();
                for ((what, _), ev) in variants.iter().zip(&evaluations) {
                    check_against_reference(&mut ch, what, &ctx, ev, &reference, &params, &st, &sc);
                }
                let literal = &evaluations[2];
                for ((what, _), ev) in variants.iter().zip(&evaluations).take(2) {
                    check_against_each_other(
                        &mut ch,
                        &format!("{what} vs literal"),
                        &ctx,
                        ev,
                        literal,
                        &sc,
                    );
                }
            }
        }
    }
    ch.finish("derivation (interpreted) vs reference, random robots");
}
