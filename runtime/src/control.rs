//! The control laws of docs/method.md §3: the nominal-model feedback linearisation (inner
//! loop), PD feedback and the learning feed-forward update (outer loop).
//!
//! Outer loop of trial `k`: `u^k(t) = uff^k(t) + Kp e^k(t) + Kv ed^k(t)` with
//! `e = q_d - q`, `ed = qd_d - qd`. Inner loop:
//! `Qu = a_N(q) u + K_N(q, qd) - Qg_N(q)`, which is exactly the nominal model's
//! inverse dynamics with `u` as acceleration. That is the paper's controller and the
//! default; [`ControlStructure`] also offers PD with the nominal gravity compensation
//! or PD alone as the inner loop, and the feed-forward added after the inner loop in
//! torque units (docs/method.md §3.12, eqs. (3.13)–(3.15)). [`control_torque`] is the
//! one place where the torque is formed, for the simulation and its linearisation
//! alike.
//!
//! Every learning law here changes the feed-forward as
//! `uff^k = base^{k-1} + M^k direction^{k-1}` (per sample and joint), with `M^k` the
//! diagonal learning gain that is constant or tuned by PSO before each trial:
//!
//! | law | `base` | `direction` |
//! | --- | --- | --- |
//! | sign-D (paper) | `uff^{k-1}` | `sgn(ed^{k-1})`, `sgn(0) = 0` |
//! | D-type (Arimoto) | `uff^{k-1}` | `ed^{k-1}` |
//! | P-type | `uff^{k-1}` | `e^{k-1}` |
//! | PD-type | `uff^{k-1} + Gamma_p e^{k-1}` | `ed^{k-1}` |

use generated::{JointTrig, Params, RobotModel, Scalar};

/// Sign with `sgn(0) = 0` (docs/method.md §3; `f64::signum(0.0)` is `1.0`). NaN gives 0.
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Inner loop: the generalised forces that make the nominal model accelerate by
/// `u`, `Qu = a_N(q) u + K_N(q, qd) - Qg_N(q)`. `trig` is `R::joint_trig(q)`,
/// shared with the plant's first integration stage at the same `q`.
#[inline(always)]
pub fn feedback_linearisation<R: RobotModel<N>, S: Scalar, const N: usize>(
    nominal: &Params<S, N>,
    trig: &JointTrig<S, N>,
    q: &[S; N],
    qd: &[S; N],
    u: &[S; N],
) -> [S; N] {
    R::inverse_dynamics_with_trig(nominal, trig, q, qd, u)
}

/// The inner loop: how the command becomes generalised forces (docs/method.md §3.2, §3.12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InnerLoop {
    /// `Qu = a_N(q) v + K_N(q, qd) - Qg_N(q)`, `v` an acceleration (3.2): the paper's.
    #[default]
    FeedbackLinearisation,
    /// `Qu = v - Qg_N(q)`: PD with the nominal gravity compensation, `v` a torque (3.13).
    PdGravity,
    /// `Qu = v`: PD alone, `v` a torque (3.14).
    Pd,
}

impl InnerLoop {
    /// The names of experiment files (`control.inner`), in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["feedback_linearisation", "pd_gravity", "pd"];

    /// Name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            InnerLoop::FeedbackLinearisation => Self::NAMES[0],
            InnerLoop::PdGravity => Self::NAMES[1],
            InnerLoop::Pd => Self::NAMES[2],
        }
    }

    /// Whether the loop's input is an acceleration (feedback linearisation) rather
    /// than a torque.
    pub fn takes_acceleration(self) -> bool {
        self == InnerLoop::FeedbackLinearisation
    }
}

/// Where the learned feed-forward enters (docs/method.md §3.12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Injection {
    /// Added to the PD command before the inner loop, `v = uff + Kp e + Kv ed` (3.4):
    /// acceleration units with feedback linearisation (the paper's).
    #[default]
    Acceleration,
    /// Added to the inner loop's torque, `Qu = inner(Kp e + Kv ed) + uff` (3.15):
    /// torque units.
    Torque,
}

impl Injection {
    /// The names of experiment files (`learning.injection`), in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["acceleration", "torque"];

    /// Name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            Injection::Acceleration => Self::NAMES[0],
            Injection::Torque => Self::NAMES[1],
        }
    }
}

/// The controller's structure: its inner loop and where the feed-forward enters.
/// The default is the paper's (feedback linearisation, acceleration injection).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ControlStructure {
    /// The inner loop: feedback linearisation, PD plus gravity, or PD (docs/method.md §3.12).
    pub inner: InnerLoop,
    /// Where the learning feed-forward enters: the acceleration command or the torque.
    pub injection: Injection,
}

/// The command `u = uff + Kp e + Kv ed` (the `u` of the cost (3.10) and of the
/// records) and the generalised forces `Qu` of one sample, for the controller
/// `structure` on the `nominal` model at the measured `q`, `qd` (`trig` its sines and
/// cosines, `e`, `ed` the errors there). docs/method.md eqs. (3.2), (3.4), (3.13)–(3.15);
/// the default structure computes exactly `feedback_linearisation(pd_command(..))`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn control_torque<R: RobotModel<N>, S: Scalar, const N: usize>(
    structure: ControlStructure,
    nominal: &Params<S, N>,
    trig: &JointTrig<S, N>,
    q: &[S; N],
    qd: &[S; N],
    feedforward: &[S; N],
    (kp, kv): (&[S; N], &[S; N]),
    (e, ed): (&[S; N], &[S; N]),
) -> ([S; N], [S; N]) {
    let torque_injection = structure.injection == Injection::Torque;
    // the inner loop's input: the whole command, or the PD feedback alone
    let input = if torque_injection {
        std::array::from_fn(|i| kp[i] * e[i] + kv[i] * ed[i])
    } else {
        pd_command(feedforward, kp, kv, e, ed)
    };
    let mut torque = match structure.inner {
        InnerLoop::FeedbackLinearisation => {
            feedback_linearisation::<R, S, N>(nominal, trig, q, qd, &input)
        }
        InnerLoop::PdGravity => {
            let gravity = R::gravity(nominal, q);
            std::array::from_fn(|i| input[i] - gravity[i])
        }
        InnerLoop::Pd => input,
    };
    if !torque_injection {
        return (input, torque);
    }
    for i in 0..N {
        torque[i] += feedforward[i];
    }
    (std::array::from_fn(|i| feedforward[i] + input[i]), torque)
}

/// Outer loop: `u = uff + Kp e + Kv ed` (diagonal gains).
#[inline(always)]
pub fn pd_command<S: Scalar, const N: usize>(
    feedforward: &[S; N],
    kp: &[S; N],
    kv: &[S; N],
    e: &[S; N],
    ed: &[S; N],
) -> [S; N] {
    std::array::from_fn(|i| feedforward[i] + kp[i] * e[i] + kv[i] * ed[i])
}

/// The iterative learning law that updates the feed-forward between trials.
#[derive(Clone, Debug, PartialEq)]
pub enum LearningLaw {
    /// `uff^k = uff^{k-1} + M sgn(ed^{k-1})` — the paper's law (docs/method.md §3.4,
    /// eq. (3.7)).
    SignD,
    /// `uff^k = uff^{k-1} + M ed^{k-1}` — Arimoto's D-type law.
    DType,
    /// `uff^k = uff^{k-1} + M e^{k-1}`.
    PType,
    /// `uff^k = uff^{k-1} + Gamma_p e^{k-1} + M ed^{k-1}`, `Gamma_p` fixed per joint.
    PdType {
        /// `Gamma_p`, one gain per joint.
        proportional: Vec<f64>,
    },
}

impl LearningLaw {
    /// Name used in experiment files.
    pub fn name(&self) -> &'static str {
        match self {
            LearningLaw::SignD => "sign_d",
            LearningLaw::DType => "d",
            LearningLaw::PType => "p",
            LearningLaw::PdType { .. } => "pd",
        }
    }

    /// `(base, direction)` of the next trial at one sample and joint `joint`, from
    /// the last trial's feed-forward and errors there. Non-finite errors (the rest
    /// of a diverged trial) count as zero, so they leave the feed-forward unchanged.
    #[inline]
    pub fn next_feedforward_terms(&self, joint: usize, uff: f64, e: f64, ed: f64) -> (f64, f64) {
        let e = if e.is_finite() { e } else { 0.0 };
        let ed = if ed.is_finite() { ed } else { 0.0 };
        match self {
            LearningLaw::SignD => (uff, sgn(ed)),
            LearningLaw::DType => (uff, ed),
            LearningLaw::PType => (uff, e),
            LearningLaw::PdType { proportional } => (uff + proportional[joint] * e, ed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sgn_of_zero_is_zero_unlike_signum() {
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-0.0), 0.0);
        assert_eq!(0.0f64.signum(), 1.0);
        assert_eq!(sgn(1e-300), 1.0);
        assert_eq!(sgn(-3.0), -1.0);
        assert_eq!(sgn(f64::NAN), 0.0);
    }

    #[test]
    fn learning_laws_split_into_base_and_gain_direction() {
        let pd = LearningLaw::PdType {
            proportional: vec![0.5, 2.0],
        };
        assert_eq!(
            LearningLaw::SignD.next_feedforward_terms(0, 1.0, 0.3, -0.2),
            (1.0, -1.0)
        );
        assert_eq!(
            LearningLaw::SignD.next_feedforward_terms(0, 1.0, 0.3, 0.0),
            (1.0, 0.0)
        );
        assert_eq!(
            LearningLaw::DType.next_feedforward_terms(0, 1.0, 0.3, -0.2),
            (1.0, -0.2)
        );
        assert_eq!(
            LearningLaw::PType.next_feedforward_terms(0, 1.0, 0.3, -0.2),
            (1.0, 0.3)
        );
        assert_eq!(pd.next_feedforward_terms(1, 1.0, 0.25, -0.2), (1.5, -0.2));
        assert_eq!(
            LearningLaw::DType.next_feedforward_terms(0, 1.0, f64::NAN, f64::INFINITY),
            (1.0, 0.0)
        );
    }

    #[test]
    fn pd_command_is_feedforward_plus_diagonal_feedback() {
        let u: [f64; 2] = pd_command(
            &[1.0, -1.0],
            &[10.0, 10.0],
            &[6.3, 6.3],
            &[0.01, -0.02],
            &[0.1, 0.0],
        );
        assert!((u[0] - (1.0 + 0.1 + 0.63)).abs() < 1e-15);
        assert!((u[1] - (-1.0 - 0.2)).abs() < 1e-15);
    }
}
