//! Integration of the real plant under sampled-data control (docs/method.md §4): the
//! torque computed at sample `t_j` is held while the plant's ODE
//! `a(q) qdd + K(q, qd) - Qg(q) = Qu` advances one control interval `dt`.
//!
//! Two methods: classic RK4 with a fixed number of substeps per interval (the
//! default, one substep), and adaptive Dormand–Prince 5(4) with local error
//! control, restarted at every sample because the held torque jumps there (the
//! accuracy reference). Both work on any [`Lanes`] scalar, so a batch of plants
//! advances in one call; Dormand–Prince picks one step size for the whole batch,
//! from the largest error of its active lanes.

use crate::lanes::{Lanes, MAX_LANES};
use generated::{JointTrig, Params, RobotModel};
use thiserror::Error;

/// Tolerances of the adaptive reference integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrinceSettings {
    /// Relative error tolerance per step.
    pub relative_tolerance: f64,
    /// Absolute error tolerance per step.
    pub absolute_tolerance: f64,
    /// Accepted plus rejected steps allowed within one control interval.
    pub max_steps_per_interval: usize,
}

impl Default for DormandPrinceSettings {
    fn default() -> Self {
        DormandPrinceSettings {
            relative_tolerance: 1e-12,
            absolute_tolerance: 1e-12,
            max_steps_per_interval: 10_000,
        }
    }
}

/// How the plant is advanced over one control interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegrationMethod {
    /// Fixed-step RK4, `substeps` equal steps per interval.
    Rk4 {
        /// Equal RK4 steps per control interval, at least 1.
        substeps: usize,
    },
    /// Adaptive Dormand–Prince 5(4).
    DormandPrince(DormandPrinceSettings),
}

impl IntegrationMethod {
    /// `rk4` or `dopri5`, as written in experiment files.
    pub fn name(&self) -> &'static str {
        match self {
            IntegrationMethod::Rk4 { .. } => "rk4",
            IntegrationMethod::DormandPrince(_) => "dopri5",
        }
    }
}

/// The adaptive integrator could not meet its tolerance (the state is blowing up).
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[error("adaptive integration failed within a control interval: {reason}")]
pub struct IntegrationFailure {
    /// What went wrong, lowercase.
    pub reason: &'static str,
}

/// Advances a batch of plants from sample to sample; keeps the adaptive step
/// size between intervals.
#[derive(Clone, Debug)]
pub struct ZeroOrderHoldIntegrator {
    method: IntegrationMethod,
    dt: f64,
    proposed_step: f64,
}

#[inline(always)]
fn acceleration<R: RobotModel<N>, S: Lanes, const N: usize>(
    params: &Params<S, N>,
    q: &[S; N],
    qd: &[S; N],
    torque: &[S; N],
) -> [S; N] {
    R::forward_dynamics(params, q, qd, torque)
}

#[inline(always)]
fn axpy<S: Lanes, const N: usize>(x: &[S; N], h: S, y: &[S; N]) -> [S; N] {
    std::array::from_fn(|i| x[i] + h * y[i])
}

impl ZeroOrderHoldIntegrator {
    /// An integrator over control intervals of `dt` seconds.
    pub fn new(method: IntegrationMethod, dt: f64) -> Self {
        ZeroOrderHoldIntegrator {
            method,
            dt,
            proposed_step: dt,
        }
    }

    /// The integration method.
    pub fn method(&self) -> IntegrationMethod {
        self.method
    }

    /// Forget the adaptive step size (at the start of a trial).
    pub fn reset(&mut self) {
        self.proposed_step = self.dt;
    }

    /// Advance `(q, qd)` by one control interval with `torque` held. `active`
    /// marks the lanes whose error counts for the adaptive step size.
    #[inline]
    pub fn advance<R: RobotModel<N>, S: Lanes, const N: usize>(
        &mut self,
        params: &Params<S, N>,
        q: &mut [S; N],
        qd: &mut [S; N],
        torque: &[S; N],
        active: &[bool; MAX_LANES],
    ) -> Result<(), IntegrationFailure> {
        let trig = R::joint_trig(q);
        self.advance_with_trig::<R, S, N>(params, &trig, q, qd, torque, active)
    }

    /// [`Self::advance`] with `trig = R::joint_trig(q)` already computed (by the
    /// controller, at the same sample): the first stage's forward dynamics reuse
    /// it. The result is bit for bit that of [`Self::advance`].
    #[inline]
    pub fn advance_with_trig<R: RobotModel<N>, S: Lanes, const N: usize>(
        &mut self,
        params: &Params<S, N>,
        trig: &JointTrig<S, N>,
        q: &mut [S; N],
        qd: &mut [S; N],
        torque: &[S; N],
        active: &[bool; MAX_LANES],
    ) -> Result<(), IntegrationFailure> {
        match self.method {
            IntegrationMethod::Rk4 { substeps } => {
                let h = self.dt / substeps as f64;
                rk4_step_with_trig::<R, S, N>(params, trig, q, qd, torque, h);
                for _ in 1..substeps {
                    rk4_step::<R, S, N>(params, q, qd, torque, h);
                }
                Ok(())
            }
            IntegrationMethod::DormandPrince(settings) => self
                .dormand_prince_interval::<R, S, N>(params, trig, q, qd, torque, active, &settings),
        }
    }

    fn dormand_prince_interval<R: RobotModel<N>, S: Lanes, const N: usize>(
        &mut self,
        params: &Params<S, N>,
        trig: &JointTrig<S, N>,
        q: &mut [S; N],
        qd: &mut [S; N],
        torque: &[S; N],
        active: &[bool; MAX_LANES],
        settings: &DormandPrinceSettings,
    ) -> Result<(), IntegrationFailure> {
        let dt = self.dt;
        let mut elapsed = 0.0;
        let mut h = self.proposed_step.min(dt);
        let mut k1 = (
            *qd,
            R::forward_dynamics_with_trig(params, trig, q, qd, torque),
        );
        for _ in 0..settings.max_steps_per_interval {
            let remaining = dt - elapsed;
            let last = h >= remaining * (1.0 - 1e-12);
            let step = if last { remaining } else { h };
            let (q_new, qd_new, k7, error) =
                dormand_prince_step::<R, S, N>(params, q, qd, torque, &k1, step);
            let norm = error_norm(q, qd, &q_new, &qd_new, &error, active, settings);
            let factor = if norm == 0.0 {
                5.0
            } else {
                (0.9 * norm.powf(-0.2)).clamp(0.2, 5.0)
            };
            if norm <= 1.0 {
                *q = q_new;
                *qd = qd_new;
                k1 = k7;
                elapsed += step;
                if !last {
                    h = step * factor;
                } else {
                    // keep the controller's proposal, not the clipped last step
                    self.proposed_step = (h * factor).min(dt);
                    return Ok(());
                }
            } else {
                h = step * factor.min(1.0);
                if h.is_nan() || h <= 1e-14 * dt {
                    return Err(IntegrationFailure {
                        reason: "step size underflow",
                    });
                }
            }
        }
        Err(IntegrationFailure {
            reason: "too many steps",
        })
    }
}

/// One classic RK4 step of `(q, qd)` with the torque held.
#[inline(always)]
pub fn rk4_step<R: RobotModel<N>, S: Lanes, const N: usize>(
    params: &Params<S, N>,
    q: &mut [S; N],
    qd: &mut [S; N],
    torque: &[S; N],
    h: f64,
) {
    let trig = R::joint_trig(q);
    rk4_step_with_trig::<R, S, N>(params, &trig, q, qd, torque, h);
}

/// [`rk4_step`] with `trig = R::joint_trig(q)` given: the first stage is at `q`
/// itself, so its sin/cos are the controller's (the other three stages are at
/// other configurations and compute their own).
#[inline(always)]
pub fn rk4_step_with_trig<R: RobotModel<N>, S: Lanes, const N: usize>(
    params: &Params<S, N>,
    trig: &JointTrig<S, N>,
    q: &mut [S; N],
    qd: &mut [S; N],
    torque: &[S; N],
    h: f64,
) {
    let half = S::from_f64(0.5 * h);
    let full = S::from_f64(h);
    let sixth = S::from_f64(h / 6.0);
    let two = S::from_f64(2.0);
    let a1 = R::forward_dynamics_with_trig(params, trig, q, qd, torque);
    let q2 = axpy(q, half, qd);
    let qd2 = axpy(qd, half, &a1);
    let a2 = acceleration::<R, S, N>(params, &q2, &qd2, torque);
    let q3 = axpy(q, half, &qd2);
    let qd3 = axpy(qd, half, &a2);
    let a3 = acceleration::<R, S, N>(params, &q3, &qd3, torque);
    let q4 = axpy(q, full, &qd3);
    let qd4 = axpy(qd, full, &a3);
    let a4 = acceleration::<R, S, N>(params, &q4, &qd4, torque);
    for i in 0..N {
        q[i] += sixth * (qd[i] + two * (qd2[i] + qd3[i]) + qd4[i]);
        qd[i] += sixth * (a1[i] + two * (a2[i] + a3[i]) + a4[i]);
    }
}

type Derivative<S, const N: usize> = ([S; N], [S; N]);

/// One Dormand–Prince 5(4) step: new state (5th order), the derivative there
/// (first stage of the next step) and the embedded error estimate.
#[allow(clippy::type_complexity)]
#[inline]
fn dormand_prince_step<R: RobotModel<N>, S: Lanes, const N: usize>(
    params: &Params<S, N>,
    q: &[S; N],
    qd: &[S; N],
    torque: &[S; N],
    k1: &Derivative<S, N>,
    h: f64,
) -> ([S; N], [S; N], Derivative<S, N>, Derivative<S, N>) {
    const A: [[f64; 6]; 6] = [
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    // 5th minus embedded 4th order weights
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let mut k: [Derivative<S, N>; 7] = [*k1; 7];
    let mut q_stage = *q;
    let mut qd_stage = *qd;
    for stage in 1..7 {
        q_stage = *q;
        qd_stage = *qd;
        for (j, &a) in A[stage - 1].iter().enumerate().take(stage) {
            if a != 0.0 {
                let ha = S::from_f64(h * a);
                for i in 0..N {
                    q_stage[i] += ha * k[j].0[i];
                    qd_stage[i] += ha * k[j].1[i];
                }
            }
        }
        k[stage] = (
            qd_stage,
            acceleration::<R, S, N>(params, &q_stage, &qd_stage, torque),
        );
    }
    // stage 7 is evaluated at the 5th-order solution (FSAL)
    let mut error = ([S::zero(); N], [S::zero(); N]);
    for (j, &e) in E.iter().enumerate() {
        if e != 0.0 {
            let he = S::from_f64(h * e);
            for i in 0..N {
                error.0[i] += he * k[j].0[i];
                error.1[i] += he * k[j].1[i];
            }
        }
    }
    (q_stage, qd_stage, k[6], error)
}

/// Hairer's scaled RMS error norm, the largest over the active lanes.
fn error_norm<S: Lanes, const N: usize>(
    q: &[S; N],
    qd: &[S; N],
    q_new: &[S; N],
    qd_new: &[S; N],
    error: &Derivative<S, N>,
    active: &[bool; MAX_LANES],
    settings: &DormandPrinceSettings,
) -> f64 {
    let mut sums = [0.0; MAX_LANES];
    let parts = [(q, q_new, &error.0), (qd, qd_new, &error.1)];
    for (old, new, err) in parts {
        for i in 0..N {
            let (old, new, err) = (old[i].to_lanes(), new[i].to_lanes(), err[i].to_lanes());
            for lane in 0..S::LANES {
                let scale = settings.absolute_tolerance
                    + settings.relative_tolerance * old[lane].abs().max(new[lane].abs());
                let r = err[lane] / scale;
                sums[lane] += r * r;
            }
        }
    }
    let mut worst: f64 = 0.0;
    for lane in 0..S::LANES {
        if active[lane] {
            let norm = (sums[lane] / (2 * N) as f64).sqrt();
            if !norm.is_finite() {
                return f64::INFINITY;
            }
            worst = worst.max(norm);
        }
    }
    worst
}
