//! One trial of the learning experiment, simulated for a batch of candidate
//! learning gains at once (docs/method.md §3 control, §4 simulation and conventions).
//!
//! A trial has samples `j = 0..=N`, `N = T / dt`, at `t_j = (j / N) T`. At each
//! sample the controller reads the plant state, forms
//! `uff_j = base_j + M direction_j` (the learning update, see [`crate::control`]),
//! `u_j = uff_j + Kp e_j + Kv ed_j` and the torque
//! `Qu_j = a_N(q) u_j + K_N - Qg_N` (by default; [`TrialSettings::control`] picks the
//! inner loop and where the feed-forward enters, docs/method.md §3.12), which is held
//! while the real plant is integrated to the next sample. The cost sums over all `N + 1` samples:
//! `J = dt (w_u sum |u_j - u_j^{k-1}|^2 + w_e sum |e_j|^2) + w_max max |e|`.
//!
//! Each SIMD lane carries one candidate gain `M`; lanes never interact
//! (except for the shared step size of the adaptive integrator), so a lane's
//! result does not depend on its neighbours. Nothing is allocated while a trial
//! runs. A lane whose state stops being finite or leaves the divergence limits
//! is frozen at the desired state, flagged, and costs `+inf`; the trial ends as
//! soon as every lane has diverged.
//!
//! [`BatchSimulator::simulate`] is the per-sample loop. Its pieces, in the
//! order the loop uses them:
//! - `LaneController` forms every lane's errors, feed-forward, PD command and
//!   torque (`ControlSignals`), from which lane 0's [`RecordedSample`] is taken;
//! - `CostSums` accumulates the sums and the maximum that make up `J`, and turns
//!   them into each lane's [`LaneOutcome`];
//! - `out_of_bounds` finds the lanes that left the [`DivergenceLimits`];
//!   `LaneDivergence` stops them, holds them at the desired state and remembers
//!   where they diverged; `record_diverged_tail` records the samples left when
//!   every lane has diverged and the trial stops early.

use crate::control::{control_torque, ControlStructure, LearningLaw};
use crate::integrator::{IntegrationMethod, ZeroOrderHoldIntegrator};
use crate::lanes::{Lanes, MAX_LANES};
use crate::observer::TrialSeries;
use crate::trajectory::JointTrajectory;
use generated::{JointTrig, Params, RobotModel};
use std::marker::PhantomData;

/// Weights of the learning cost `J` (docs/method.md §3; `w_max` is the optional max-norm term).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostWeights {
    /// `w_u`, on `||u^k - u^{k-1}||^2`.
    pub input_change: f64,
    /// `w_e`, on `||e^k||^2`.
    pub error: f64,
    /// `w_max`, on `max_{j,i} |e_ij|`.
    pub max_error: f64,
}

/// A trial diverges when any joint leaves these bounds or turns non-finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceLimits {
    /// Bound on every `|q_i|`.
    pub max_position: f64,
    /// Bound on every `|qd_i|`.
    pub max_velocity: f64,
}

/// Everything about a trial that stays fixed over a case.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSettings<const N: usize> {
    /// Task time `T` in s.
    pub duration: f64,
    /// Number of control intervals `N = T / dt`; samples are `0..=intervals`.
    pub intervals: usize,
    /// Proportional feedback gains `Kp`.
    pub kp: [f64; N],
    /// Derivative feedback gains `Kv`.
    pub kv: [f64; N],
    /// The controller's inner loop and feed-forward injection (default: the paper's).
    pub control: ControlStructure,
    /// How the plant is integrated over each interval.
    pub method: IntegrationMethod,
    /// Bounds whose crossing ends the trial as diverged.
    pub limits: DivergenceLimits,
    /// The weights of the cost `J`.
    pub weights: CostWeights,
}

impl<const N: usize> TrialSettings<N> {
    /// The sample time `dt = T / N` in s.
    pub fn dt(&self) -> f64 {
        self.duration / self.intervals as f64
    }
    /// Samples per trial, `N + 1`.
    pub fn samples(&self) -> usize {
        self.intervals + 1
    }
    /// `t_j = (j / N) T`.
    pub fn time(&self, j: usize) -> f64 {
        j as f64 / self.intervals as f64 * self.duration
    }
}

/// What the controller needs at one sample: the desired state and the
/// learning memory from the previous trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleInput<const N: usize> {
    /// `q_d` at the sample.
    pub q_desired: [f64; N],
    /// `qd_d` at the sample.
    pub qd_desired: [f64; N],
    /// `uff_j = uff_base_j + M direction_j`.
    pub uff_base: [f64; N],
    /// The learning direction (e.g. `sgn(ed)` of the previous trial) that the gain `M` scales.
    pub direction: [f64; N],
    /// `u_j` of the previous trial (zero before trial 0).
    pub u_previous: [f64; N],
}

/// The per-sample inputs of the next trial (desired motion and learning memory).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialInputs<const N: usize> {
    /// `q` at `t = 0`.
    pub initial_q: [f64; N],
    /// `qd` at `t = 0`.
    pub initial_qd: [f64; N],
    /// One input per sample, `0..=intervals`.
    pub samples: Vec<SampleInput<N>>,
}

impl<const N: usize> TrialInputs<N> {
    /// Inputs of trial 0: the desired motion, no feed-forward (`uff^0 = 0`), no
    /// previous input. Each trial starts at the desired initial state.
    pub fn first_trial(trajectory: &JointTrajectory<N>, intervals: usize) -> Self {
        let samples = (0..=intervals)
            .map(|j| {
                let d = trajectory.at_sample(j, intervals);
                SampleInput {
                    q_desired: d.q,
                    qd_desired: d.qd,
                    uff_base: [0.0; N],
                    direction: [0.0; N],
                    u_previous: [0.0; N],
                }
            })
            .collect::<Vec<_>>();
        TrialInputs {
            initial_q: samples[0].q_desired,
            initial_qd: samples[0].qd_desired,
            samples,
        }
    }

    /// Learn from the trial just recorded in `series`: the next trial's
    /// feed-forward terms and previous input.
    pub fn learn_from(&mut self, law: &LearningLaw, series: &TrialSeries) {
        for (j, sample) in self.samples.iter_mut().enumerate() {
            for i in 0..N {
                let at = j * N + i;
                let (base, direction) =
                    law.next_feedforward_terms(i, series.u_ff[at], series.e[at], series.ed[at]);
                sample.uff_base[i] = base;
                sample.direction[i] = direction;
                sample.u_previous[i] = series.u[at];
            }
        }
    }
}

impl<const N: usize> TrialInputs<N> {
    /// The next trial's feed-forward terms from a learning law (`crate::law`):
    /// `uff_j = base_j + M direction_j`, `N` values per sample each, and the previous
    /// input from the trial just recorded in `series`.
    ///
    /// # Panics
    /// If `base` or `direction` does not hold `N` values for every sample.
    pub fn set_feedforward(&mut self, base: &[f64], direction: &[f64], series: &TrialSeries) {
        let len = self.samples.len() * N;
        assert!(
            base.len() == len && direction.len() == len,
            "feed-forward terms of the wrong length"
        );
        for (j, sample) in self.samples.iter_mut().enumerate() {
            for i in 0..N {
                let at = j * N + i;
                sample.uff_base[i] = base[at];
                sample.direction[i] = direction[at];
                sample.u_previous[i] = series.u[at];
            }
        }
    }
}

/// Metrics of one lane's trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneOutcome<const N: usize> {
    /// `J`, `+inf` when diverged.
    pub cost: f64,
    /// `max_j |e_ij|` per joint (over the samples before a divergence).
    pub max_abs_error: [f64; N],
    /// `sqrt(mean_j e_ij^2)` per joint (over the samples before a divergence).
    pub rms_error: [f64; N],
    /// The state left the divergence bounds or turned non-finite.
    pub diverged: bool,
    /// First sample at which the state was out of bounds.
    pub diverged_at: Option<usize>,
}

impl<const N: usize> Default for LaneOutcome<N> {
    fn default() -> Self {
        LaneOutcome {
            cost: f64::INFINITY,
            max_abs_error: [0.0; N],
            rms_error: [0.0; N],
            diverged: false,
            diverged_at: None,
        }
    }
}

/// Lane-0 values of one sample, for recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedSample<const N: usize> {
    /// Time in s.
    pub t: f64,
    /// Desired positions `q_d`.
    pub q_desired: [f64; N],
    /// Desired velocities `qd_d`.
    pub qd_desired: [f64; N],
    /// Measured positions `q`.
    pub q: [f64; N],
    /// Measured velocities `qd`.
    pub qd: [f64; N],
    /// `e = q_d - q`.
    pub e: [f64; N],
    /// `ed = qd_d - qd`.
    pub ed: [f64; N],
    /// Outer-loop command `u = uff + Kp e + Kv ed`.
    pub u: [f64; N],
    /// Learning feed-forward `uff`.
    pub u_ff: [f64; N],
    /// Joint torques / forces `Qu`.
    pub torque: [f64; N],
}

/// Receives lane 0's samples during a trial ([`NoRecording`] compiles to nothing).
pub trait Recorder<const N: usize> {
    /// Whether `record` is called at all (`false` lets the trial skip building samples).
    const ACTIVE: bool;
    /// Takes sample `j` of the trial.
    fn record(&mut self, j: usize, sample: &RecordedSample<N>);
}

/// Records nothing (the swarm's evaluations).
pub struct NoRecording;

impl<const N: usize> Recorder<N> for NoRecording {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn record(&mut self, _j: usize, _sample: &RecordedSample<N>) {}
}

/// A [`TrialSeries`] with room for `samples` samples of `dof` joints.
pub fn empty_series(dof: usize, samples: usize) -> TrialSeries {
    let signal = vec![0.0; dof * samples];
    TrialSeries {
        dof,
        t: vec![0.0; samples],
        q_desired: signal.clone(),
        q: signal.clone(),
        qd_desired: signal.clone(),
        qd: signal.clone(),
        e: signal.clone(),
        ed: signal.clone(),
        u: signal.clone(),
        u_ff: signal.clone(),
        torque: signal,
    }
}

/// Writes into a pre-sized [`TrialSeries`] (see [`empty_series`]).
impl<const N: usize> Recorder<N> for TrialSeries {
    const ACTIVE: bool = true;
    #[inline]
    fn record(&mut self, j: usize, s: &RecordedSample<N>) {
        self.t[j] = s.t;
        let range = j * N..(j + 1) * N;
        self.q_desired[range.clone()].copy_from_slice(&s.q_desired);
        self.qd_desired[range.clone()].copy_from_slice(&s.qd_desired);
        self.q[range.clone()].copy_from_slice(&s.q);
        self.qd[range.clone()].copy_from_slice(&s.qd);
        self.e[range.clone()].copy_from_slice(&s.e);
        self.ed[range.clone()].copy_from_slice(&s.ed);
        self.u[range.clone()].copy_from_slice(&s.u);
        self.u_ff[range.clone()].copy_from_slice(&s.u_ff);
        self.torque[range].copy_from_slice(&s.torque);
    }
}

/// Simulates trials of robot `R` for batches of `S::LANES` candidate gains.
#[derive(Clone, Debug)]
pub struct BatchSimulator<R, S, const N: usize> {
    nominal: Params<S, N>,
    plant: Params<S, N>,
    settings: TrialSettings<N>,
    robot: PhantomData<R>,
}

impl<R: RobotModel<N>, S: Lanes, const N: usize> BatchSimulator<R, S, N> {
    /// `nominal` is what the controller knows, `plant` the real robot.
    pub fn new(
        nominal: &Params<f64, N>,
        plant: &Params<f64, N>,
        settings: TrialSettings<N>,
    ) -> Self {
        BatchSimulator {
            nominal: nominal.splat(),
            plant: plant.splat(),
            settings,
            robot: PhantomData,
        }
    }

    /// The settings the trial runs with.
    pub fn settings(&self) -> &TrialSettings<N> {
        &self.settings
    }

    /// Simulates one trial for each of `gains` (at most `S::LANES`; missing lanes
    /// repeat the first gain and are ignored) and returns one outcome per gain in
    /// the first `gains.len()` entries. Lane 0 is passed to `recorder`.
    pub fn simulate<Rec: Recorder<N>>(
        &self,
        inputs: &TrialInputs<N>,
        gains: &[[f64; N]],
        recorder: &mut Rec,
    ) -> [LaneOutcome<N>; MAX_LANES] {
        let (width, used) = (S::LANES, gains.len());
        assert!(
            used >= 1 && used <= width,
            "batch of {used} gains for {width} lanes"
        );
        assert_eq!(
            inputs.samples.len(),
            self.settings.samples(),
            "inputs have the wrong number of samples"
        );
        let mut batch = BatchRun::<S, N> {
            controller: LaneController::new(gains, &self.settings),
            q: inputs.initial_q.map(S::from_f64),
            qd: inputs.initial_qd.map(S::from_f64),
            divergence: LaneDivergence::new(used),
            cost: CostSums::new(),
        };
        let mut integrator = ZeroOrderHoldIntegrator::new(self.settings.method, self.settings.dt());
        let all = 0..self.settings.samples();
        self.run_samples(
            inputs,
            &mut batch,
            &mut integrator,
            all,
            recorder,
            &gains[0],
        );
        batch
            .cost
            .outcomes(batch.divergence.diverged_at(), &self.settings)
    }

    /// Simulates samples `span` (a range within `0..=intervals`) of the trial of
    /// each of `lanes` (at most `S::LANES`, none diverged), continuing from and
    /// updating each lane's [`LaneState`]. Splitting a trial into consecutive
    /// spans, with the lanes regrouped in any batches in between, gives bit for
    /// bit what one [`simulate`](Self::simulate) gives (docs/method.md §4.11): a
    /// lane's arithmetic never depends on its neighbours. Fixed-step integration
    /// only (the adaptive step is shared by a batch's lanes).
    pub fn simulate_span(
        &self,
        inputs: &TrialInputs<N>,
        lanes: &mut [LaneState<N>],
        span: std::ops::Range<usize>,
    ) {
        let (width, used) = (S::LANES, lanes.len());
        assert!(
            used >= 1 && used <= width,
            "batch of {used} lanes for {width} lanes"
        );
        assert!(
            matches!(self.settings.method, IntegrationMethod::Rk4 { .. }),
            "spans need a fixed-step integrator"
        );
        assert!(lanes.iter().all(|l| l.diverged_at.is_none()));
        let gather = |value: &dyn Fn(&LaneState<N>) -> [f64; N]| -> [S; N] {
            std::array::from_fn(|i| {
                let mut values = [0.0; MAX_LANES];
                for (lane, v) in values.iter_mut().enumerate().take(width) {
                    *v = value(&lanes[if lane < used { lane } else { 0 }])[i];
                }
                S::from_lanes(&values)
            })
        };
        let mut gains = [[0.0; N]; MAX_LANES];
        for (gain, lane) in gains.iter_mut().zip(lanes.iter()) {
            *gain = lane.gain;
        }
        let gains = &gains[..used];
        let mut batch = BatchRun::<S, N> {
            controller: LaneController::new(gains, &self.settings),
            q: gather(&|l| l.q),
            qd: gather(&|l| l.qd),
            divergence: LaneDivergence::new(used),
            cost: CostSums {
                input_change: gather(&|l| l.input_change),
                squared_error: gather(&|l| l.squared_error),
                max_abs_error: gather(&|l| l.max_abs_error),
            },
        };
        let mut integrator = ZeroOrderHoldIntegrator::new(self.settings.method, self.settings.dt());
        self.run_samples(
            inputs,
            &mut batch,
            &mut integrator,
            span,
            &mut NoRecording,
            &gains[0],
        );
        let scatter = |x: &[S; N]| x.map(S::to_lanes);
        let (q, qd) = (scatter(&batch.q), scatter(&batch.qd));
        let (du2, e2, emax) = (
            scatter(&batch.cost.input_change),
            scatter(&batch.cost.squared_error),
            scatter(&batch.cost.max_abs_error),
        );
        for (lane, state) in lanes.iter_mut().enumerate() {
            let take = |x: &[[f64; MAX_LANES]; N]| std::array::from_fn(|i| x[i][lane]);
            state.q = take(&q);
            state.qd = take(&qd);
            state.input_change = take(&du2);
            state.squared_error = take(&e2);
            state.max_abs_error = take(&emax);
            state.diverged_at = batch.divergence.diverged_at()[lane];
        }
    }

    /// The per-sample loop over samples `span` of `batch`'s trial: control,
    /// cost, recording of lane 0, integration to the next sample and divergence.
    /// Stops early when every lane has diverged.
    #[inline(always)]
    fn run_samples<Rec: Recorder<N>>(
        &self,
        inputs: &TrialInputs<N>,
        batch: &mut BatchRun<S, N>,
        integrator: &mut ZeroOrderHoldIntegrator,
        span: std::ops::Range<usize>,
        recorder: &mut Rec,
        first_gain: &[f64; N],
    ) {
        let settings = &self.settings;
        let BatchRun {
            controller,
            q,
            qd,
            divergence,
            cost,
        } = batch;
        for j in span {
            let input = &inputs.samples[j];
            divergence.freeze_diverged_lanes(q, qd, input);
            // sin/cos of q_j, shared by the controller and the plant's first stage
            let trig = R::joint_trig(q);
            let control = controller.command::<R>(&self.nominal, &trig, input, q, qd);
            cost.add_sample(&control.u, &input.u_previous, &control.e);
            if Rec::ACTIVE {
                let lane0_diverged = divergence.has_diverged(0);
                let sample = control.lane0_sample(settings.time(j), input, q, qd, lane0_diverged);
                recorder.record(j, &sample);
            }
            if j == settings.intervals {
                break;
            }
            let (torque, active) = (&control.torque, divergence.active());
            let failed = integrator
                .advance_with_trig::<R, S, N>(&self.plant, &trig, q, qd, torque, active)
                .is_err();
            divergence.mark(&out_of_bounds(q, qd, &settings.limits, failed), j + 1);
            if divergence.all_diverged() {
                if Rec::ACTIVE {
                    record_diverged_tail(recorder, settings, &inputs.samples, j + 1, first_gain);
                }
                break;
            }
        }
    }
}

/// A batch's trial in progress: the controller, the state of every lane, which
/// lanes diverged and the cost sums so far.
struct BatchRun<S, const N: usize> {
    controller: LaneController<S, N>,
    q: [S; N],
    qd: [S; N],
    divergence: LaneDivergence,
    cost: CostSums<S, N>,
}

/// One candidate's trial between two spans of samples
/// ([`BatchSimulator::simulate_span`]): its gain, the plant state at the next
/// sample and the cost sums of the samples so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneState<const N: usize> {
    /// The candidate's learning gain `diag(M)`.
    pub gain: [f64; N],
    /// `q` at the next sample to simulate.
    pub q: [f64; N],
    /// `qd` at the next sample to simulate.
    pub qd: [f64; N],
    /// `sum_j (u_ij - u_ij^{k-1})^2` per joint so far.
    pub input_change: [f64; N],
    /// `sum_j e_ij^2` per joint so far.
    pub squared_error: [f64; N],
    /// `max_j |e_ij|` per joint so far.
    pub max_abs_error: [f64; N],
    /// The sample at which the state left the divergence limits, if it did.
    pub diverged_at: Option<usize>,
}

impl<const N: usize> LaneState<N> {
    /// The state before sample 0 of a trial with `inputs` and gain `gain`.
    pub fn start(inputs: &TrialInputs<N>, gain: [f64; N]) -> Self {
        LaneState {
            gain,
            q: inputs.initial_q,
            qd: inputs.initial_qd,
            input_change: [0.0; N],
            squared_error: [0.0; N],
            max_abs_error: [0.0; N],
            diverged_at: None,
        }
    }

    /// `J` over the samples simulated so far (docs/method.md eq. 4.10), `+inf`
    /// once diverged. With non-negative weights it never decreases as samples
    /// are added, and after the last sample it is bit for bit the trial's
    /// [`LaneOutcome::cost`].
    pub fn cost_so_far(&self, settings: &TrialSettings<N>) -> f64 {
        if self.diverged_at.is_some() {
            return f64::INFINITY;
        }
        cost_from_sums(
            settings,
            &self.input_change,
            &self.squared_error,
            &self.max_abs_error,
        )
    }
}

/// `J = dt (w_u sum_i du2_i + w_e sum_i e2_i) + w_max max_i emax_i` (the sums
/// over joints in index order; one source for every cost).
fn cost_from_sums<const N: usize>(
    settings: &TrialSettings<N>,
    input_change: &[f64; N],
    squared_error: &[f64; N],
    max_abs_error: &[f64; N],
) -> f64 {
    let (mut sum_u, mut sum_e, mut worst) = (0.0, 0.0, 0.0f64);
    for i in 0..N {
        sum_u += input_change[i];
        sum_e += squared_error[i];
        worst = worst.max(max_abs_error[i]);
    }
    let w = &settings.weights;
    settings.dt() * (w.input_change * sum_u + w.error * sum_e) + w.max_error * worst
}

/// The controller of one trial in every lane: each lane's learning gain `M`
/// and the PD gains.
struct LaneController<S, const N: usize> {
    gain: [S; N],
    kp: [S; N],
    kv: [S; N],
    structure: ControlStructure,
}

/// What the controller computes at one sample, in every lane.
struct ControlSignals<S, const N: usize> {
    e: [S; N],
    ed: [S; N],
    uff: [S; N],
    u: [S; N],
    torque: [S; N],
}

impl<S: Lanes, const N: usize> LaneController<S, N> {
    /// Lane `l` gets `gains[l]`; the padding lanes after `gains.len()` repeat `gains[0]`.
    fn new(gains: &[[f64; N]], settings: &TrialSettings<N>) -> Self {
        let gain = std::array::from_fn(|i| {
            let mut lanes = [0.0; MAX_LANES];
            for (lane, value) in lanes.iter_mut().enumerate().take(S::LANES) {
                *value = gains[if lane < gains.len() { lane } else { 0 }][i];
            }
            S::from_lanes(&lanes)
        });
        LaneController {
            gain,
            kp: settings.kp.map(S::from_f64),
            kv: settings.kv.map(S::from_f64),
            structure: settings.control,
        }
    }

    /// At state `q`, `qd` (with `trig` its sines and cosines): the errors, the
    /// learned feed-forward `uff = base + M direction`, the PD command `u` and
    /// the torque of the controller's structure on the `nominal` model
    /// ([`control_torque`]; feedback linearisation by default).
    #[inline(always)]
    fn command<R: RobotModel<N>>(
        &self,
        nominal: &Params<S, N>,
        trig: &JointTrig<S, N>,
        input: &SampleInput<N>,
        q: &[S; N],
        qd: &[S; N],
    ) -> ControlSignals<S, N> {
        let e = std::array::from_fn(|i| S::from_f64(input.q_desired[i]) - q[i]);
        let ed = std::array::from_fn(|i| S::from_f64(input.qd_desired[i]) - qd[i]);
        let uff = std::array::from_fn(|i| {
            S::from_f64(input.uff_base[i]) + self.gain[i] * S::from_f64(input.direction[i])
        });
        let (u, torque) = control_torque::<R, S, N>(
            self.structure,
            nominal,
            trig,
            q,
            qd,
            &uff,
            (&self.kp, &self.kv),
            (&e, &ed),
        );
        ControlSignals {
            e,
            ed,
            uff,
            u,
            torque,
        }
    }
}

impl<S: Lanes, const N: usize> ControlSignals<S, N> {
    /// Lane 0's values at time `t` and state `q`, `qd`. A diverged lane 0 has
    /// no state, errors or torque (NaN); its inputs are still recorded.
    #[inline]
    fn lane0_sample(
        &self,
        t: f64,
        input: &SampleInput<N>,
        q: &[S; N],
        qd: &[S; N],
        lane0_diverged: bool,
    ) -> RecordedSample<N> {
        let masked = |x: &[S; N]| {
            if lane0_diverged {
                [f64::NAN; N]
            } else {
                lane0(x)
            }
        };
        RecordedSample {
            t,
            q_desired: input.q_desired,
            qd_desired: input.qd_desired,
            q: masked(q),
            qd: masked(qd),
            e: masked(&self.e),
            ed: masked(&self.ed),
            u: lane0(&self.u),
            u_ff: lane0(&self.uff),
            torque: masked(&self.torque),
        }
    }
}

#[inline(always)]
fn lane0<S: Lanes, const N: usize>(x: &[S; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i].to_lanes()[0])
}

/// The running sums of the cost `J`, per joint and lane, over the samples
/// simulated so far: `sum_j (u_ij - u_ij^{k-1})^2`, `sum_j e_ij^2` and
/// `max_j |e_ij|`.
struct CostSums<S, const N: usize> {
    input_change: [S; N],
    squared_error: [S; N],
    max_abs_error: [S; N],
}

impl<S: Lanes, const N: usize> CostSums<S, N> {
    fn new() -> Self {
        CostSums {
            input_change: [S::zero(); N],
            squared_error: [S::zero(); N],
            max_abs_error: [S::zero(); N],
        }
    }

    /// Adds one sample: its input `u`, the previous trial's input at the same
    /// sample and its tracking error `e`.
    #[inline(always)]
    fn add_sample(&mut self, u: &[S; N], u_previous: &[f64; N], e: &[S; N]) {
        for i in 0..N {
            let du = u[i] - S::from_f64(u_previous[i]);
            self.input_change[i] += du * du;
            self.squared_error[i] += e[i] * e[i];
            self.max_abs_error[i] = Lanes::max(self.max_abs_error[i], Lanes::abs(e[i]));
        }
    }

    /// The outcome of each lane in `diverged_at` (where that lane diverged, if
    /// it did): `J = dt (w_u sum_u + w_e sum_e) + w_max max |e|`, or `+inf` for
    /// a diverged lane, and the error statistics over the samples it counted.
    fn outcomes(
        &self,
        diverged_at: &[Option<usize>],
        settings: &TrialSettings<N>,
    ) -> [LaneOutcome<N>; MAX_LANES] {
        let du2 = self.input_change.map(S::to_lanes);
        let e2 = self.squared_error.map(S::to_lanes);
        let emax = self.max_abs_error.map(S::to_lanes);
        let mut out = [LaneOutcome::default(); MAX_LANES];
        for (lane, (o, &diverged_at)) in out.iter_mut().zip(diverged_at).enumerate() {
            let counted = diverged_at.unwrap_or(settings.samples());
            let take = |x: &[[f64; MAX_LANES]; N]| std::array::from_fn(|i| x[i][lane]);
            let (lane_du2, lane_e2, lane_emax) = (take(&du2), take(&e2), take(&emax));
            for i in 0..N {
                o.max_abs_error[i] = lane_emax[i];
                o.rms_error[i] = (lane_e2[i] / counted as f64).sqrt();
            }
            o.diverged = diverged_at.is_some();
            o.diverged_at = diverged_at;
            o.cost = if o.diverged {
                f64::INFINITY
            } else {
                cost_from_sums(settings, &lane_du2, &lane_e2, &lane_emax)
            };
        }
        out
    }
}

/// Lanes whose state is non-finite or out of the limits (or all, if the
/// integrator failed).
#[inline]
fn out_of_bounds<S: Lanes, const N: usize>(
    q: &[S; N],
    qd: &[S; N],
    limits: &DivergenceLimits,
    integrator_failed: bool,
) -> [bool; MAX_LANES] {
    if integrator_failed {
        return [true; MAX_LANES];
    }
    // fast path: every lane inside (one vector comparison per value)
    if S::all_within(q, limits.max_position) && S::all_within(qd, limits.max_velocity) {
        return [false; MAX_LANES];
    }
    let mut bad = [false; MAX_LANES];
    for i in 0..N {
        let (position, velocity) = (q[i].to_lanes(), qd[i].to_lanes());
        for lane in 0..S::LANES {
            // written so that NaN counts as out of bounds
            let inside = position[lane].abs() <= limits.max_position
                && velocity[lane].abs() <= limits.max_velocity;
            bad[lane] |= !inside;
        }
    }
    bad
}

/// Which lanes of a batch are still running, and the sample at which each of
/// the others diverged. From its divergence on, a lane is held at the desired
/// state (its ignored values stay finite, its errors zero) and costs `+inf`.
struct LaneDivergence {
    /// Lanes `0..used` carry a gain; the padding lanes after them repeat lane 0.
    used: usize,
    active: [bool; MAX_LANES],
    diverged_at: [Option<usize>; MAX_LANES],
    any_diverged: bool,
}

impl LaneDivergence {
    fn new(used: usize) -> Self {
        let mut active = [false; MAX_LANES];
        active[..used].fill(true);
        LaneDivergence {
            used,
            active,
            diverged_at: [None; MAX_LANES],
            any_diverged: false,
        }
    }

    /// Per lane, whether it is still simulated (false for the padding lanes).
    fn active(&self) -> &[bool; MAX_LANES] {
        &self.active
    }

    fn has_diverged(&self, lane: usize) -> bool {
        !self.active[lane]
    }

    /// Where each of lanes `0..used` diverged, if it did.
    fn diverged_at(&self) -> &[Option<usize>] {
        &self.diverged_at[..self.used]
    }

    /// Stops every running lane that `out_of_bounds` flags, as diverged at sample `j`.
    #[inline]
    fn mark(&mut self, out_of_bounds: &[bool; MAX_LANES], j: usize) {
        for lane in 0..self.used {
            if self.active[lane] && out_of_bounds[lane] {
                self.active[lane] = false;
                self.diverged_at[lane] = Some(j);
                self.any_diverged = true;
            }
        }
    }

    /// Whether no lane is running any more (the trial can stop).
    #[inline]
    fn all_diverged(&self) -> bool {
        self.any_diverged && !self.active[..self.used].iter().any(|&a| a)
    }

    /// Puts `input`'s desired state into every diverged lane.
    #[inline(always)]
    fn freeze_diverged_lanes<S: Lanes, const N: usize>(
        &self,
        q: &mut [S; N],
        qd: &mut [S; N],
        input: &SampleInput<N>,
    ) {
        if self.any_diverged {
            self.put_desired_state(q, qd, input);
        }
    }

    #[cold]
    fn put_desired_state<S: Lanes, const N: usize>(
        &self,
        q: &mut [S; N],
        qd: &mut [S; N],
        input: &SampleInput<N>,
    ) {
        for i in 0..N {
            let (mut position, mut velocity) = (q[i].to_lanes(), qd[i].to_lanes());
            for lane in 0..S::LANES {
                // padding lanes copy lane 0's gain; freeze them with it
                let source = if lane < self.used { lane } else { 0 };
                if !self.active[source] {
                    position[lane] = input.q_desired[i];
                    velocity[lane] = input.qd_desired[i];
                }
            }
            q[i] = S::from_lanes(&position);
            qd[i] = S::from_lanes(&velocity);
        }
    }
}

/// Records samples `first..` of a trial that stopped early because every lane
/// had diverged: lane 0 has no state, errors or torque from then on (NaN), and
/// its input is the feed-forward `uff = base + M direction` alone.
#[cold]
fn record_diverged_tail<Rec: Recorder<N>, const N: usize>(
    recorder: &mut Rec,
    settings: &TrialSettings<N>,
    samples: &[SampleInput<N>],
    first: usize,
    gain: &[f64; N],
) {
    for (j, input) in samples.iter().enumerate().skip(first) {
        let uff = std::array::from_fn(|i| input.uff_base[i] + gain[i] * input.direction[i]);
        recorder.record(
            j,
            &RecordedSample {
                t: settings.time(j),
                q_desired: input.q_desired,
                qd_desired: input.qd_desired,
                q: [f64::NAN; N],
                qd: [f64::NAN; N],
                e: [f64::NAN; N],
                ed: [f64::NAN; N],
                u: uff,
                u_ff: uff,
                torque: [f64::NAN; N],
            },
        );
    }
}
