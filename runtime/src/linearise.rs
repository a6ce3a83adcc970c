//! Exact linearisation of the sampled closed loop (docs/method.md §4.10): for each
//! control sample `k` the Jacobians of one sample step
//! `x_{k+1} = Φ_k(x_k, uff_k)`, `x = (q, qd)`,
//!
//! ```text
//!     A_k = ∂Φ_k/∂x_k   (2n × 2n),      B_k = ∂Φ_k/∂uff_k   (2n × n),      y = q = C x,  C = [I_n 0]
//! ```
//!
//! computed by running exactly the code of a simulated sample ([`crate::trial`]): the
//! errors against the desired state, the controller of [`control_torque`] (PD, the
//! inner loop on the controller's model, the chosen injection), the torque held over
//! the sample and the run's integrator ([`ZeroOrderHoldIntegrator`], RK4 with its
//! substeps or Dormand–Prince), on forward-mode [`Dual`] numbers instead of `f64`.
//! The partials are the derivatives of that computation, not of a continuous-time
//! approximation of it.
//!
//! **Which model.** A learning law may use only the nominal model and measured errors:
//! pass `R::nominal_params()` as both the controller's and the predicted robot's
//! parameters. The simulated plant's parameters (`plant::true_params`) are known to
//! the simulation only; linearising with them is a diagnostic (how far the nominal
//! `G` is from the true one), never an input to a learning law.
//!
//! **Index conventions** (docs/method.md §4.2). A trial has samples `j = 0..=N`. The
//! torque computed at sample `k` from `x_k` and `uff_k` is held over `[t_k, t_{k+1})`,
//! so `uff_k` first changes `x_{k+1}`; `uff_N` changes nothing, and `x_0` is the
//! desired initial state whatever the feed-forward. [`ClosedLoopLinearisation`] holds
//! `A_k`, `B_k` for `k = 0..N-1`. With `Φ(j, i) = A_{j-1} ⋯ A_i` (`Φ(i, i) = I`), the
//! change of the joint trajectory caused by a change of the feed-forward is
//!
//! ```text
//!     Δq_j = Σ_{k=0..j-1} G[j][k] Δuff_k,      G[j][k] = C Φ(j, k+1) B_k   (n × n),   j = 1..N
//! ```
//!
//! block lower triangular with the one-sample shift of the hold: its first nonzero
//! block in each column is `G[k+1][k] = C B_k`. Since `e = q_d − q`, the next trial's
//! error is `e^{k+1} ≈ e^k − G Δuff` to first order.

use crate::control::{control_torque, ControlStructure, Injection};
use crate::dual::Dual;
use crate::integrator::{IntegrationFailure, ZeroOrderHoldIntegrator};
use crate::lanes::MAX_LANES;
use crate::observer::TrialSeries;
use crate::trajectory::JointTrajectory;
use crate::trial::TrialSettings;
use generated::{Params, RobotModel, Scalar};
use thiserror::Error;

/// Where one sample step is linearised: the state measured at the sample and the
/// feed-forward applied there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint<const N: usize> {
    /// `q` measured at the sample.
    pub q: [f64; N],
    /// `qd` measured at the sample.
    pub qd: [f64; N],
    /// The feed-forward `uff` applied over the sample step.
    pub uff: [f64; N],
}

impl<const N: usize> OperatingPoint<N> {
    /// The desired motion at samples `0..=intervals`, with the feed-forward that makes
    /// the `nominal` model follow it if the torque were not held: `uff = qdd_d` with
    /// acceleration injection into feedback linearisation, otherwise
    /// `uff = ID_N(q_d, qd_d, qdd_d) − Qu(q_d, qd_d; uff = 0, e = 0)` (the torque the
    /// inner loop leaves missing), docs/method.md §4.10.
    pub fn along_desired<R: RobotModel<N>>(
        trajectory: &JointTrajectory<N>,
        intervals: usize,
        structure: ControlStructure,
        nominal: &Params<f64, N>,
    ) -> Vec<Self> {
        let zero = [0.0; N];
        (0..=intervals)
            .map(|j| {
                let d = trajectory.at_sample(j, intervals);
                let uff = if structure.inner.takes_acceleration()
                    && structure.injection == Injection::Acceleration
                {
                    d.qdd
                } else {
                    let trig = R::joint_trig(&d.q);
                    let needed = R::inverse_dynamics(nominal, &d.q, &d.qd, &d.qdd);
                    let (_, given) = control_torque::<R, f64, N>(
                        structure,
                        nominal,
                        &trig,
                        &d.q,
                        &d.qd,
                        &zero,
                        (&zero, &zero),
                        (&zero, &zero),
                    );
                    std::array::from_fn(|i| needed[i] - given[i])
                };
                OperatingPoint {
                    q: d.q,
                    qd: d.qd,
                    uff,
                }
            })
            .collect()
    }

    /// The recorded trial `series` (lane 0 of a simulation): its measured `q`, `qd`
    /// and applied `u_ff` at every sample. A diverged trial's samples are NaN, and so
    /// is its linearisation from there on.
    pub fn from_series(series: &TrialSeries) -> Vec<Self> {
        assert_eq!(series.dof, N, "a series of {} joints", series.dof);
        let at = |signal: &[f64], j: usize| std::array::from_fn(|i| signal[j * N + i]);
        (0..series.t.len())
            .map(|j| OperatingPoint {
                q: at(&series.q, j),
                qd: at(&series.qd, j),
                uff: at(&series.u_ff, j),
            })
            .collect()
    }
}

/// The Jacobians of every sample step of a trial, row-major, for `k = 0..intervals-1`
/// (conventions in the module documentation). The state is `x = (q_1..q_n, qd_1..qd_n)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopLinearisation {
    /// `n`, the number of joints.
    pub dof: usize,
    /// `N`: the number of sample steps (the trial has `N + 1` samples).
    pub intervals: usize,
    /// The sample time `dt`.
    pub dt: f64,
    /// `A_k` for `k = 0..N-1`, each `2n × 2n` row-major: entry `(r, c)` of `A_k` is
    /// `a[k (2n)² + r 2n + c] = ∂x_{k+1, r} / ∂x_{k, c}`.
    pub a: Vec<f64>,
    /// `B_k` for `k = 0..N-1`, each `2n × n` row-major: entry `(r, c)` of `B_k` is
    /// `b[k 2n² + r n + c] = ∂x_{k+1, r} / ∂uff_{k, c}`.
    pub b: Vec<f64>,
    /// `Φ_k(x_k, uff_k)`, the state the step predicts from the operating point `k`, `2n`
    /// values per step (`(q, qd)` at sample `k + 1`).
    pub next_state: Vec<f64>,
}

impl ClosedLoopLinearisation {
    /// `2n`.
    pub fn states(&self) -> usize {
        2 * self.dof
    }

    /// `A_k`, `2n × 2n` row-major.
    pub fn a_k(&self, k: usize) -> &[f64] {
        let size = self.states() * self.states();
        &self.a[k * size..(k + 1) * size]
    }

    /// `B_k`, `2n × n` row-major.
    pub fn b_k(&self, k: usize) -> &[f64] {
        let size = self.states() * self.dof;
        &self.b[k * size..(k + 1) * size]
    }
}

/// Why a trial could not be linearised.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum LinearisationError {
    #[error("{found} operating points for {intervals} sample steps (need at least {intervals})")]
    /// Fewer operating points than sample steps.
    TooFewPoints {
        /// The number of sample steps.
        intervals: usize,
        /// The number of operating points given.
        found: usize,
    },
    #[error("operating point {sample} is not finite (a diverged trial?)")]
    /// An operating point has a non-finite value.
    NotFinite {
        /// Its sample index.
        sample: usize,
    },
    #[error("sample {sample}: {failure}")]
    /// The plant could not be integrated over a sample step.
    Integration {
        /// The sample step's index.
        sample: usize,
        /// Why the integration failed.
        failure: IntegrationFailure,
    },
}

/// [`linearise`] along the desired motion: the operating points of
/// [`OperatingPoint::along_desired`] on `R`'s nominal model, the controller on the
/// nominal model, `predicted_robot` integrated (the nominal model itself for a learning
/// law; another plant for its certificate, docs/method.md §3.15).
pub fn linearise_along_desired<R: RobotModel<N>, const N: usize>(
    predicted_robot: &Params<f64, N>,
    settings: &TrialSettings<N>,
    trajectory: &JointTrajectory<N>,
) -> Result<ClosedLoopLinearisation, LinearisationError> {
    let nominal = R::nominal_params();
    let points = OperatingPoint::along_desired::<R>(
        trajectory,
        settings.intervals,
        settings.control,
        &nominal,
    );
    linearise::<R, N>(&nominal, predicted_robot, settings, trajectory, &points)
}

/// The Jacobians `A_k`, `B_k` of the closed loop of `settings` (controller structure,
/// PD gains, sample time, integrator) at `points[k]`, `k = 0..settings.intervals-1`,
/// against the desired motion `trajectory` at the samples. The controller computes
/// its inner loop with `controller_model`; the step integrates `predicted_robot`.
/// For a learning law both are the nominal parameters (module documentation).
pub fn linearise<R: RobotModel<N>, const N: usize>(
    controller_model: &Params<f64, N>,
    predicted_robot: &Params<f64, N>,
    settings: &TrialSettings<N>,
    trajectory: &JointTrajectory<N>,
    points: &[OperatingPoint<N>],
) -> Result<ClosedLoopLinearisation, LinearisationError> {
    let steps = settings.intervals;
    if points.len() < steps {
        return Err(LinearisationError::TooFewPoints {
            intervals: steps,
            found: points.len(),
        });
    }
    let stepper = DualStep::<R, N> {
        controller: controller_model.splat(),
        robot: predicted_robot.splat(),
        kp: settings.kp.map(Dual::constant),
        kv: settings.kv.map(Dual::constant),
        structure: settings.control,
        robot_type: std::marker::PhantomData,
    };
    let states = 2 * N;
    let mut out = ClosedLoopLinearisation {
        dof: N,
        intervals: steps,
        dt: settings.dt(),
        a: vec![0.0; steps * states * states],
        b: vec![0.0; steps * states * N],
        next_state: vec![0.0; steps * states],
    };
    // one integrator per seeded block: the adaptive one keeps its step between samples
    let mut integrators =
        [(); 3].map(|_| ZeroOrderHoldIntegrator::new(settings.method, settings.dt()));
    for (k, point) in points.iter().take(steps).enumerate() {
        let finite = |v: &[f64; N]| v.iter().all(|x| x.is_finite());
        if !(finite(&point.q) && finite(&point.qd) && finite(&point.uff)) {
            return Err(LinearisationError::NotFinite { sample: k });
        }
        let desired = trajectory.at_sample(k, steps);
        for (block, integrator) in integrators.iter_mut().enumerate() {
            let (q, qd) = stepper
                .step(integrator, point, (&desired.q, &desired.qd), block)
                .map_err(|failure| LinearisationError::Integration { sample: k, failure })?;
            out.store(k, block, &q, &qd);
        }
    }
    Ok(out)
}

impl ClosedLoopLinearisation {
    /// Writes the partials of `x_{k+1} = (q, qd)` with respect to block `block` of the
    /// inputs (0: `q_k`, 1: `qd_k`, 2: `uff_k`) into `A_k` or `B_k`.
    fn store<const N: usize>(
        &mut self,
        k: usize,
        block: usize,
        q: &[Dual<N>; N],
        qd: &[Dual<N>; N],
    ) {
        let states = 2 * N;
        for (r, x) in q.iter().chain(qd.iter()).enumerate() {
            self.next_state[k * states + r] = x.value;
            for (c, &partial) in x.partials.iter().enumerate() {
                if block < 2 {
                    self.a[k * states * states + r * states + block * N + c] = partial;
                } else {
                    self.b[k * states * N + r * N + c] = partial;
                }
            }
        }
    }
}

/// One sample step of the closed loop on duals: the models and gains, as constants.
struct DualStep<R, const N: usize> {
    controller: Params<Dual<N>, N>,
    robot: Params<Dual<N>, N>,
    kp: [Dual<N>; N],
    kv: [Dual<N>; N],
    structure: ControlStructure,
    robot_type: std::marker::PhantomData<R>,
}

impl<R: RobotModel<N>, const N: usize> DualStep<R, N> {
    /// `Φ_k(point)` with the partials with respect to block `seeded` of the inputs
    /// (0: `q`, 1: `qd`, 2: `uff`), through the same operations as a simulated sample
    /// (`trial::BatchSimulator::simulate`).
    fn step(
        &self,
        integrator: &mut ZeroOrderHoldIntegrator,
        point: &OperatingPoint<N>,
        (q_desired, qd_desired): (&[f64; N], &[f64; N]),
        seeded: usize,
    ) -> Result<([Dual<N>; N], [Dual<N>; N]), IntegrationFailure> {
        let input = |values: &[f64; N], block: usize| -> [Dual<N>; N] {
            std::array::from_fn(|i| {
                if block == seeded {
                    Dual::variable(values[i], i)
                } else {
                    Dual::constant(values[i])
                }
            })
        };
        let (mut q, mut qd, uff) = (
            input(&point.q, 0),
            input(&point.qd, 1),
            input(&point.uff, 2),
        );
        let trig = R::joint_trig(&q);
        let e = std::array::from_fn(|i| Dual::from_f64(q_desired[i]) - q[i]);
        let ed = std::array::from_fn(|i| Dual::from_f64(qd_desired[i]) - qd[i]);
        let (_, torque) = control_torque::<R, Dual<N>, N>(
            self.structure,
            &self.controller,
            &trig,
            &q,
            &qd,
            &uff,
            (&self.kp, &self.kv),
            (&e, &ed),
        );
        integrator.advance_with_trig::<R, Dual<N>, N>(
            &self.robot,
            &trig,
            &mut q,
            &mut qd,
            &torque,
            &[true; MAX_LANES],
        )?;
        Ok((q, qd))
    }
}
