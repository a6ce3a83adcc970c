//! model-gen's symbolic derivation (docs/method.md §1), evaluated by its expression-graph
//! interpreter without compiling anything, against the independent numeric reference
//! on seeded random robots built here: 1–7 DOF, revolute and prismatic joints,
//! axis-aligned and oblique axes, zero and nonzero offsets and centres of mass, full
//! inertia tensors, armature, oblique gravity. Three variants of the derivation are
//! checked, each against the reference and against the literal one, so neither
//! simplification nor the link-frame reformulation changes a value:
//! `DeriveOptions::default()` (what is compiled), `simplify: false` with link frames,
//! and `DeriveOptions::literal()` (docs/method.md §1's world-frame sums, no simplification).
//!
//! Tolerance 1e-9 relative, as for the compiled code (see `generated_vs_reference`):
//! the interpreter and the reference are both exact formulas in f64 and differ by
//! round-off only; floors are 1e-3 of a characteristic size of each quantity.

use model_gen::derive::{derive, DeriveOptions, Evaluation};
use rodilc_tests::compare::Checker;
use rodilc_tests::evaluation::{check_evaluations, reference_evaluation, scales};
use rodilc_tests::random::{joint_kinds, perturbed_params, random_robot, random_state, rng};
use rodilc_tests::ReferenceModel;

const ROBOTS_PER_DOF: usize = 4;
const STATES: usize = 5;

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
                let want = reference_evaluation(&reference, &params, &st);
                for ((what, _), ev) in variants.iter().zip(&evaluations) {
                    check_evaluations(&mut ch, what, &ctx, ev, &want, &sc);
                }
                let literal = &evaluations[2];
                for ((what, _), ev) in variants.iter().zip(&evaluations).take(2) {
                    let what = format!("{what} vs literal");
                    check_evaluations(&mut ch, &what, &ctx, ev, literal, &sc);
                }
            }
        }
    }
    ch.finish("derivation (interpreted) vs reference, random robots");
}
