//! The operation counts a generated robot carries (`RobotModel::KERNEL_OPS`) are
//! model-gen's statistics of the same code (`model_gen::emit::FunctionStats`, what
//! `model-gen stats` prints): generated anew here from the robot's embedded file,
//! kernel by kernel, in the same order, so that the emitted data cannot drift from
//! the generator's counts.

use generated::{KernelOps, RobotModel, RobotVisitor};
use std::path::Path;

/// Checks robot `R`'s `KERNEL_OPS` against model-gen run on `R::YAML`.
struct CountsAgree;

impl RobotVisitor for CountsAgree {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let robot = robot::load::load_robot_str(R::YAML, Path::new(R::SOURCE))
            .unwrap_or_else(|e| panic!("{}: {e}", R::SOURCE));
        let generated = model_gen::emit::generate_robot(&robot, R::SOURCE, R::YAML);
        let from_model_gen: Vec<(&str, KernelOps)> = generated
            .functions
            .iter()
            .map(|f| {
                let ops = &f.ops;
                let counts = KernelOps {
                    adds: ops.adds,
                    muls: ops.muls,
                    divs: ops.divs,
                    negs: ops.negs,
                    trig: ops.trig,
                    fused: ops.fused,
                };
                (f.name, counts)
            })
            .collect();
        assert_eq!(R::KERNEL_OPS, from_model_gen.as_slice(), "{}", R::NAME);
        for f in &generated.functions {
            assert_eq!(
                R::kernel_ops(f.name).map(|ops| ops.flops()),
                Some(f.ops.flops()),
                "{}: {}",
                R::NAME,
                f.name
            );
        }
    }
}

#[test]
fn the_emitted_kernel_counts_are_model_gens_statistics() {
    // a revolute arm, and one with a prismatic joint
    for name in ["paper_arm", "scara_rrp"] {
        assert_eq!(
            generated::visit_robot(name, CountsAgree),
            Some(()),
            "robot `{name}` is generated"
        );
    }
}

#[test]
fn the_paper_arms_dynamics_kernels_do_arithmetic() {
    use generated::PaperArm;
    let names: Vec<&str> = PaperArm::KERNEL_OPS.iter().map(|(k, _)| *k).collect();
    for kernel in [
        "mass_matrix",
        "inverse_dynamics",
        "forward_dynamics",
        "inverse_dynamics_with_trig",
        "forward_dynamics_with_trig",
        "joint_trig",
    ] {
        assert!(names.contains(&kernel), "{kernel} in {names:?}");
    }
    let ops = |k: &str| PaperArm::kernel_ops(k).unwrap();
    // the twins compute the same values, the plain kernel adds the sin/cos
    for kernel in ["inverse_dynamics", "forward_dynamics"] {
        let twin = ops(&format!("{kernel}_with_trig"));
        assert_eq!(ops(kernel).flops(), twin.flops(), "{kernel}");
        assert_eq!(twin.trig, 0, "{kernel}_with_trig");
        assert_eq!(ops(kernel).trig, ops("joint_trig").trig, "{kernel}");
    }
    // the forward dynamics solves by LDL^T: it divides, the inverse dynamics does not
    assert!(ops("forward_dynamics").divs > 0);
    assert_eq!(ops("inverse_dynamics").divs, 0);
    assert!(ops("forward_dynamics").flops() > ops("inverse_dynamics").flops());
    assert_eq!(ops("joint_trig").flops(), 0);
    assert_eq!(PaperArm::kernel_ops("no_such_kernel"), None);
}
