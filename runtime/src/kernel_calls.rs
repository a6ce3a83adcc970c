//! Which generated kernels a computation calls, and how often: [`Counted<R>`] is robot
//! `R` with every kernel call counted, so that running the real code (a trial of
//! [`crate::trial::BatchSimulator`], docs/method.md §3–§4) on it tells the kernels
//! of one control interval without a hand-kept list. With `R::KERNEL_OPS` (the
//! counts model-gen emitted) the calls become the floating-point operations the
//! kernels did, [`KernelCalls::ops`]. The counting run is for inspection only
//! (benchmarks): its results are `R`'s, bit for bit, but every call pays for the
//! counting.

use std::cell::RefCell;
use std::marker::PhantomData;

use generated::{
    InverseDynamicsDerivatives, JointInfo, JointTrig, KernelOps, LinkShape, Params, Pose,
    RobotModel, Scalar,
};
use thiserror::Error;

thread_local! {
    /// The calls counted on this thread since the innermost [`count_kernel_calls`]
    /// began, by kernel name, in the order of the first call.
    static CALLS: RefCell<Option<Vec<(&'static str, usize)>>> = const { RefCell::new(None) };
}

/// Counts one call of `kernel` (when a [`count_kernel_calls`] runs on this thread).
fn called(kernel: &'static str) {
    CALLS.with_borrow_mut(|calls| {
        let Some(calls) = calls else { return };
        match calls.iter_mut().find(|(name, _)| *name == kernel) {
            Some((_, count)) => *count += 1,
            None => calls.push((kernel, 1)),
        }
    });
}

/// The kernel calls of one computation, by kernel name (a method of
/// [`RobotModel`]), in the order of each kernel's first call.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KernelCalls {
    /// `(kernel, calls)`.
    pub calls: Vec<(&'static str, usize)>,
}

/// A kernel that was called but has no entry in `R::KERNEL_OPS`.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("robot `{robot}` lists no operation counts for its kernel `{kernel}`")]
pub struct MissingKernelOps {
    /// The robot's name.
    pub robot: &'static str,
    /// The kernel's name.
    pub kernel: &'static str,
}

impl KernelCalls {
    /// How often `kernel` was called.
    pub fn of(&self, kernel: &str) -> usize {
        self.calls
            .iter()
            .find(|(name, _)| *name == kernel)
            .map_or(0, |(_, count)| *count)
    }

    /// The operations of every counted call, per kernel (`R::KERNEL_OPS` times the
    /// calls), in the order of [`Self::calls`].
    pub fn ops_per_kernel<R: RobotModel<N>, const N: usize>(
        &self,
    ) -> Result<Vec<(&'static str, usize, KernelOps)>, MissingKernelOps> {
        self.calls
            .iter()
            .map(|&(kernel, calls)| {
                let ops = R::kernel_ops(kernel).ok_or(MissingKernelOps {
                    robot: R::NAME,
                    kernel,
                })?;
                Ok((kernel, calls, ops.times(calls)))
            })
            .collect()
    }

    /// The operations of all counted calls together.
    pub fn ops<R: RobotModel<N>, const N: usize>(&self) -> Result<KernelOps, MissingKernelOps> {
        let per_kernel = self.ops_per_kernel::<R, N>()?;
        Ok(per_kernel
            .into_iter()
            .fold(KernelOps::default(), |sum, (_, _, ops)| sum + ops))
    }
}

/// Runs `f` and counts the calls of [`Counted`] kernels it makes on this thread
/// (calls on other threads are not seen). Nested counts each see their own calls.
pub fn count_kernel_calls<T>(f: impl FnOnce() -> T) -> (T, KernelCalls) {
    let outer = CALLS.with_borrow_mut(|calls| calls.replace(Vec::new()));
    let value = f();
    let inner = CALLS.with_borrow_mut(|calls| std::mem::replace(calls, outer));
    let calls = KernelCalls {
        calls: inner.unwrap_or_default(),
    };
    // the outer count sees the inner calls too
    for &(kernel, count) in &calls.calls {
        for _ in 0..count {
            called(kernel);
        }
    }
    (value, calls)
}

/// Robot `R` with every call of its kernels counted by [`count_kernel_calls`]: each
/// method calls `R`'s and counts one call under its own name. The derivatives of
/// the forward dynamics are the trait's default, counted as the kernels it calls
/// (which is what a generated robot does).
pub struct Counted<R>(PhantomData<R>);

impl<R> Clone for Counted<R> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<R> Copy for Counted<R> {}

impl<R> Default for Counted<R> {
    fn default() -> Self {
        Counted(PhantomData)
    }
}

impl<R: RobotModel<N>, const N: usize> RobotModel<N> for Counted<R> {
    const NAME: &'static str = R::NAME;
    const SOURCE: &'static str = R::SOURCE;
    const YAML: &'static str = R::YAML;
    const GRAVITY: [f64; 3] = R::GRAVITY;
    const LINK_NAMES: [&'static str; N] = R::LINK_NAMES;
    const JOINTS: [JointInfo; N] = R::JOINTS;
    const SHAPES: [LinkShape; N] = R::SHAPES;
    const KERNEL_OPS: &'static [(&'static str, KernelOps)] = R::KERNEL_OPS;

    fn nominal_params() -> Params<f64, N> {
        R::nominal_params()
    }

    fn mass_matrix<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [[S; N]; N] {
        called("mass_matrix");
        R::mass_matrix(p, q)
    }

    fn christoffel<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [[[S; N]; N]; N] {
        called("christoffel");
        R::christoffel(p, q)
    }

    fn coriolis_centrifugal<S: Scalar>(p: &Params<S, N>, q: &[S; N], qd: &[S; N]) -> [S; N] {
        called("coriolis_centrifugal");
        R::coriolis_centrifugal(p, q, qd)
    }

    fn gravity<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [S; N] {
        called("gravity");
        R::gravity(p, q)
    }

    fn inverse_dynamics<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> [S; N] {
        called("inverse_dynamics");
        R::inverse_dynamics(p, q, qd, qdd)
    }

    fn forward_dynamics<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        tau: &[S; N],
    ) -> [S; N] {
        called("forward_dynamics");
        R::forward_dynamics(p, q, qd, tau)
    }

    fn joint_trig<S: Scalar>(q: &[S; N]) -> JointTrig<S, N> {
        called("joint_trig");
        R::joint_trig(q)
    }

    fn inverse_dynamics_with_trig<S: Scalar>(
        p: &Params<S, N>,
        t: &JointTrig<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> [S; N] {
        called("inverse_dynamics_with_trig");
        R::inverse_dynamics_with_trig(p, t, q, qd, qdd)
    }

    fn forward_dynamics_with_trig<S: Scalar>(
        p: &Params<S, N>,
        t: &JointTrig<S, N>,
        q: &[S; N],
        qd: &[S; N],
        tau: &[S; N],
    ) -> [S; N] {
        called("forward_dynamics_with_trig");
        R::forward_dynamics_with_trig(p, t, q, qd, tau)
    }

    fn kinetic_energy<S: Scalar>(p: &Params<S, N>, q: &[S; N], qd: &[S; N]) -> S {
        called("kinetic_energy");
        R::kinetic_energy(p, q, qd)
    }

    fn potential_energy<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> S {
        called("potential_energy");
        R::potential_energy(p, q)
    }

    fn link_poses<S: Scalar>(q: &[S; N]) -> [Pose<S>; N] {
        called("link_poses");
        R::link_poses(q)
    }

    fn inverse_dynamics_derivatives<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> InverseDynamicsDerivatives<S, N> {
        called("inverse_dynamics_derivatives");
        R::inverse_dynamics_derivatives(p, q, qd, qdd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use generated::PaperArm;

    type Arm = Counted<PaperArm>;

    #[test]
    fn calls_are_counted_per_kernel_and_give_the_robots_results() {
        let p = PaperArm::nominal_params();
        let q = [0.3, -0.2, 0.5];
        let ((a, qdd), calls) = count_kernel_calls(|| {
            let a = Arm::mass_matrix(&p, &q);
            let t = Arm::joint_trig(&q);
            let qdd = Arm::forward_dynamics_with_trig(&p, &t, &q, &[0.1; 3], &[1.0; 3]);
            let again = Arm::forward_dynamics(&p, &q, &[0.1; 3], &[1.0; 3]);
            assert_eq!(again, qdd);
            (a, qdd)
        });
        assert_eq!(a, PaperArm::mass_matrix(&p, &q));
        assert_eq!(
            qdd,
            PaperArm::forward_dynamics(&p, &q, &[0.1; 3], &[1.0; 3])
        );
        assert_eq!(
            calls.calls,
            [
                ("mass_matrix", 1),
                ("joint_trig", 1),
                ("forward_dynamics_with_trig", 1),
                ("forward_dynamics", 1)
            ]
        );
        let total = calls.ops::<PaperArm, 3>().unwrap();
        let expected = [
            "mass_matrix",
            "joint_trig",
            "forward_dynamics_with_trig",
            "forward_dynamics",
        ]
        .iter()
        .map(|k| PaperArm::kernel_ops(k).unwrap())
        .fold(KernelOps::default(), |sum, ops| sum + ops);
        assert_eq!(total, expected);
        assert!(total.flops() > 0);
    }

    #[test]
    fn every_kernel_is_counted_under_a_name_of_the_emitted_counts() {
        let p = PaperArm::nominal_params();
        let (q, qd, x) = ([0.3, -0.2, 0.5], [0.1; 3], [1.0; 3]);
        let t = PaperArm::joint_trig(&q);
        let ((), calls) = count_kernel_calls(|| {
            Arm::mass_matrix(&p, &q);
            Arm::christoffel(&p, &q);
            Arm::coriolis_centrifugal(&p, &q, &qd);
            Arm::gravity(&p, &q);
            Arm::inverse_dynamics(&p, &q, &qd, &x);
            Arm::forward_dynamics(&p, &q, &qd, &x);
            Arm::joint_trig(&q);
            Arm::inverse_dynamics_with_trig(&p, &t, &q, &qd, &x);
            Arm::forward_dynamics_with_trig(&p, &t, &q, &qd, &x);
            Arm::kinetic_energy(&p, &q, &qd);
            Arm::potential_energy(&p, &q);
            Arm::link_poses(&q);
            Arm::inverse_dynamics_derivatives(&p, &q, &qd, &x);
        });
        let counted: Vec<&str> = calls.calls.iter().map(|(name, _)| *name).collect();
        let emitted: Vec<&str> = PaperArm::KERNEL_OPS.iter().map(|(name, _)| *name).collect();
        let sorted = |mut names: Vec<&'static str>| {
            names.sort_unstable();
            names
        };
        assert_eq!(sorted(counted), sorted(emitted));
        assert!(calls.calls.iter().all(|&(_, count)| count == 1));
    }

    #[test]
    fn a_nested_count_sees_its_own_calls_and_the_outer_one_all() {
        let q = [0.0; 3];
        let (inner, outer) = count_kernel_calls(|| {
            Arm::link_poses(&q);
            count_kernel_calls(|| Arm::link_poses(&q)).1
        });
        assert_eq!(inner.calls, [("link_poses", 1)]);
        assert_eq!(outer.calls, [("link_poses", 2)]);
        // no count running: nothing is recorded
        Arm::link_poses(&q);
        assert_eq!(count_kernel_calls(|| ()).1.calls, []);
    }

    #[test]
    fn a_paper_trial_calls_per_interval_one_controller_and_four_plant_kernels() {
        use crate::experiment::{registered_robots, Experiment};
        use crate::run::{desired_trajectory, trial_settings};
        use crate::trial::{BatchSimulator, NoRecording, TrialInputs};
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
        let e = Experiment::load(&path, &[], &registered_robots()).unwrap();
        let nominal = PaperArm::nominal_params();
        let sim = BatchSimulator::<Arm, f64, 3>::new(&nominal, &nominal, trial_settings(&e));
        let inputs = TrialInputs::first_trial(&desired_trajectory::<3>(&e), e.intervals);
        let (outcome, calls) =
            count_kernel_calls(|| sim.simulate(&inputs, &[[0.0; 3]], &mut NoRecording));
        assert!(!outcome[0].diverged);
        // the trial of `trial.rs`: at each of the N + 1 samples the sin/cos of q and the
        // controller's inverse dynamics; over each of the N intervals one RK4 step,
        // its first stage with the controller's sin/cos
        let n = e.intervals;
        assert_eq!(n, 5000);
        assert_eq!(
            calls.calls,
            [
                ("joint_trig", n + 1),
                ("inverse_dynamics_with_trig", n + 1),
                ("forward_dynamics_with_trig", n),
                ("forward_dynamics", 3 * n),
            ]
        );
    }

    #[test]
    fn a_kernel_without_counts_is_named() {
        let calls = KernelCalls {
            calls: vec![("no_such_kernel", 2)],
        };
        let e = calls.ops::<PaperArm, 3>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "robot `paper_arm` lists no operation counts for its kernel `no_such_kernel`"
        );
    }
}
