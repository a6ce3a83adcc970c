//! Every shipped robot's compiled, generated dynamics against the independent numeric
//! reference (docs/method.md §1.10, §2), and against model-gen's expression
//! graph interpreted before any simplification or CSE.
//!
//! For each robot in `generated::ROBOTS`, the robot file is loaded again with
//! `robot::load::load_robot_str` and handed to the reference; on seeded random
//! states and three parameter sets (nominal, every link 15 % heavier as in docs/method.md §2, and
//! a random perturbation of every nonzero parameter), the mass matrix, Christoffel
//! symbols, K, Qg, inverse and forward dynamics, energies and link poses must agree.
//!
//! Tolerance 1e-9 relative. Both sides are exact formulas evaluated in f64,
//! so honest implementations agree to round-off (~1e-14 measured); any modelling
//! error (a wrong sign, axis, lever arm, or a missing term) is O(1e-2) or larger.
//! Relative error is taken over each quantity as a whole (see `compare`); the floors
//! are 1e-3 of a characteristic size (`rodilc_tests::evaluation`), so they only
//! matter where a quantity vanishes altogether. Link poses are compared for every
//! parameter set (they do not depend on the parameters).

use generated::{RobotModel, RobotVisitor};
use model_gen::derive::{derive, DeriveOptions};
use robot::model::{InertialParams, Robot};
use rodilc_tests::compare::Checker;
use rodilc_tests::convert::{from_generated, to_generated};
use rodilc_tests::evaluation::{
    check_evaluations, compiled_evaluation, reference_evaluation, scales,
};
use rodilc_tests::random::{joint_kinds, mass_scaled, perturbed_params, random_state, rng};
use rodilc_tests::ReferenceModel;

const STATES: usize = 25;

fn load(yaml: &str, source: &str) -> Robot {
    robot::load::load_robot_str(yaml, std::path::Path::new(source))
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
                check_evaluations(
                    ch,
                    name,
                    &ctx,
                    &compiled_evaluation::<R, N>(&p, &st),
                    &reference_evaluation(&reference, params, &st),
                    &sc,
                );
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
                check_evaluations(
                    &mut self.checker,
                    &format!("{} compiled vs unsimplified", R::NAME),
                    &ctx,
                    &compiled_evaluation::<R, N>(&p, &st),
                    &ev,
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
