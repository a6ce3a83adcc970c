//! The exact closed-loop linearisation (docs/method.md §4.10) against independent
//! references: central differences of the simulator's own sample step, the sampled
//! PD double integrator that feedback linearisation makes of every nominal robot
//! (eq. (4.9)), and the `dt²/2 a_N(q)⁻¹` first block of the PD loops.

mod common;

use generated::{Params, RobotModel, RobotVisitor};
use runtime::control::{ControlStructure, Injection, InnerLoop};
use runtime::integrator::IntegrationMethod;
use runtime::lifted::{LtvSystem, DEFAULT_DENSE_LIMIT_BYTES};
use runtime::linearise::{linearise, ClosedLoopLinearisation, OperatingPoint};
use runtime::plant::{true_params, Uncertainty};
use runtime::trajectory::JointTrajectory;
use runtime::trial::{empty_series, BatchSimulator, SampleInput, TrialInputs, TrialSettings};

const PD_GRAVITY_TORQUE: ControlStructure = ControlStructure {
    inner: InnerLoop::PdGravity,
    injection: Injection::Torque,
};

fn settings<R: RobotModel<N>, const N: usize>(
    duration: f64,
    intervals: usize,
    control: ControlStructure,
    method: IntegrationMethod,
) -> TrialSettings<N> {
    let mut s = common::settings::<N>(duration, intervals, method);
    s.control = control;
    if control.inner != InnerLoop::FeedbackLinearisation {
        // torque gains: the FL gains scaled by the joint's inertia (docs/method.md §3.12)
        let a = R::mass_matrix(&R::nominal_params(), &[0.05; N]);
        s.kp = std::array::from_fn(|i| 10.0 * a[i][i]);
        s.kv = std::array::from_fn(|i| 6.3 * a[i][i]);
    }
    s
}

/// A motion of every joint, the same on every robot (within every shipped robot's limits).
fn motion<const N: usize>(duration: f64) -> JointTrajectory<N> {
    JointTrajectory::rest_to_rest([0.05; N], [0.15; N], duration)
}

/// The next state `(q, qd)` of one simulated sample step from `(q, qd)` with feed-forward
/// `uff`, by the trial simulator itself (a one-interval trial).
fn simulated_step<R: RobotModel<N>, const N: usize>(
    sim: &BatchSimulator<R, f64, N>,
    desired: ([f64; N], [f64; N]),
    state: ([f64; N], [f64; N]),
    uff: [f64; N],
) -> Vec<f64> {
    let sample = SampleInput {
        q_desired: desired.0,
        qd_desired: desired.1,
        uff_base: uff,
        direction: [0.0; N],
        u_previous: [0.0; N],
    };
    let inputs = TrialInputs {
        initial_q: state.0,
        initial_qd: state.1,
        samples: vec![sample, sample],
    };
    let mut series = empty_series(N, 2);
    sim.simulate(&inputs, &[[0.0; N]], &mut series);
    [&series.q[N..], &series.qd[N..]].concat()
}

/// `[A_k | B_k]` by central differences of [`simulated_step`], `2n × 3n` row-major.
fn central_differences<R: RobotModel<N>, const N: usize>(
    sim: &BatchSimulator<R, f64, N>,
    desired: ([f64; N], [f64; N]),
    point: &OperatingPoint<N>,
) -> Vec<f64> {
    let (rows, cols) = (2 * N, 3 * N);
    let mut jacobian = vec![0.0; rows * cols];
    for c in 0..cols {
        // state steps of 1e-6; the feed-forward enters almost linearly: a larger step
        let h = if c < 2 * N { 1e-6 } else { 1e-3 };
        let shifted = |sign: f64| {
            let mut p = *point;
            match c / N {
                0 => p.q[c % N] += sign * h,
                1 => p.qd[c % N] += sign * h,
                _ => p.uff[c % N] += sign * h,
            }
            simulated_step(sim, desired, (p.q, p.qd), p.uff)
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        for r in 0..rows {
            jacobian[r * cols + c] = (plus[r] - minus[r]) / (2.0 * h);
        }
    }
    jacobian
}

struct CentralDifferences;

impl RobotVisitor for CentralDifferences {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let nominal = R::nominal_params();
        let (duration, intervals) = (1.0, 100);
        let trajectory = motion::<N>(duration);
        let structures = [ControlStructure::default(), PD_GRAVITY_TORQUE];
        let methods = [
            IntegrationMethod::Rk4 { substeps: 1 },
            IntegrationMethod::Rk4 { substeps: 3 },
        ];
        for (structure, method) in structures.into_iter().zip(methods) {
            let s = settings::<R, N>(duration, intervals, structure, method);
            // the simulator over one sample step
            let one_step = TrialSettings {
                duration: s.dt(),
                intervals: 1,
                ..s.clone()
            };
            let sim = BatchSimulator::<R, f64, N>::new(&nominal, &nominal, one_step);
            let mut points =
                OperatingPoint::along_desired::<R>(&trajectory, intervals, structure, &nominal);
            // off the desired motion, so that the errors and the PD act too
            for (i, p) in points.iter_mut().enumerate() {
                p.q[i % N] += 0.02;
                p.qd[(i + 1) % N] -= 0.05;
            }
            let lin = linearise::<R, N>(&nominal, &nominal, &s, &trajectory, &points).unwrap();
            for k in [0, 37, 99] {
                let d = trajectory.at_sample(k, intervals);
                let fd = central_differences(&sim, (d.q, d.qd), &points[k]);
                let exact = stacked(&lin, k);
                for r in 0..2 * N {
                    let row = &exact[r * 3 * N..(r + 1) * 3 * N];
                    let scale = row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    for c in 0..3 * N {
                        let (a, b) = (row[c], fd[r * 3 * N + c]);
                        assert!(
                            (a - b).abs() <= 1e-6 * scale + 1e-13,
                            "{} {structure:?} sample {k}: [A|B][{r}][{c}] = {a:e}, central difference {b:e}",
                            R::NAME
                        );
                    }
                }
            }
        }
    }
}

/// `[A_k | B_k]` as one `2n × 3n` row-major matrix.
fn stacked(lin: &ClosedLoopLinearisation, k: usize) -> Vec<f64> {
    let (n, states) = (lin.dof, lin.states());
    let (a, b) = (lin.a_k(k), lin.b_k(k));
    (0..states)
        .flat_map(|r| {
            a[r * states..(r + 1) * states]
                .iter()
                .chain(&b[r * n..(r + 1) * n])
                .copied()
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn jacobians_match_central_differences_of_the_simulated_step_on_every_robot() {
    for robot in generated::ROBOTS {
        generated::visit_robot(robot.name, CentralDifferences).unwrap();
    }
}

/// The lifted blocks `G[j][k] = C Φ(j, k+1) B_k` for `j = 1..N`, `k < j`, as
/// `g[(j-1) N + k]` (each `n × n` row-major; zero for `k ≥ j`).
fn lifted_blocks(lin: &ClosedLoopLinearisation) -> Vec<Vec<f64>> {
    let (n, states, steps) = (lin.dof, lin.states(), lin.intervals);
    let mut g = vec![vec![0.0; n * n]; steps * steps];
    for k in 0..steps {
        // column block k: Φ(j, k+1) B_k for j = k+1.., propagated by the A's
        let mut column = lin.b_k(k).to_vec(); // states × n
        for j in k + 1..=steps {
            g[(j - 1) * steps + k].copy_from_slice(&column[..n * n]);
            if j < steps {
                let a = lin.a_k(j);
                let mut next = vec![0.0; states * n];
                for r in 0..states {
                    for c in 0..n {
                        next[r * n + c] = (0..states)
                            .map(|m| a[r * states + m] * column[m * n + c])
                            .sum();
                    }
                }
                column = next;
            }
        }
    }
    g
}

/// The same blocks for the sampled PD double integrator of every joint (eq. (4.9)):
/// `x_{k+1} = Ad x_k + Bd u_k`, `u_k = uff_k + Kp (q_d − q_k) + Kv (qd_d − qd_k)`, so
/// `A = Ad − Bd [Kp Kv]`, `B = Bd`, `Ad = [[1, dt], [0, 1]]`, `Bd = [dt²/2, dt]`.
fn double_integrator_blocks(dt: f64, kp: &[f64], kv: &[f64], steps: usize) -> Vec<Vec<f64>> {
    let n = kp.len();
    let mut g = vec![vec![0.0; n * n]; steps * steps];
    for i in 0..n {
        let a = [
            [1.0 - 0.5 * dt * dt * kp[i], dt - 0.5 * dt * dt * kv[i]],
            [-dt * kp[i], 1.0 - dt * kv[i]],
        ];
        // impulse response C A^m B, m = 0..steps-1
        let mut x = [0.5 * dt * dt, dt];
        for m in 0..steps {
            for k in 0..steps - m {
                g[(k + m) * steps + k][i * n + i] = x[0];
            }
            x = [
                a[0][0] * x[0] + a[0][1] * x[1],
                a[1][0] * x[0] + a[1][1] * x[1],
            ];
        }
    }
    g
}

fn relative_difference(g: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    let squares = |f: &dyn Fn(usize, usize) -> f64| -> f64 {
        (0..g.len())
            .map(|b| (0..g[b].len()).map(|e| f(b, e).powi(2)).sum::<f64>())
            .sum()
    };
    (squares(&|b, e| g[b][e] - reference[b][e]) / squares(&|b, e| reference[b][e])).sqrt()
}

struct DoubleIntegrator;

impl RobotVisitor for DoubleIntegrator {
    type Output = (f64, f64);
    fn visit<R: RobotModel<N>, const N: usize>(self) -> (f64, f64) {
        let nominal = R::nominal_params();
        let duration = 1.0;
        let trajectory = motion::<N>(duration);
        let difference = |intervals: usize| {
            let s = settings::<R, N>(
                duration,
                intervals,
                ControlStructure::default(),
                IntegrationMethod::Rk4 { substeps: 1 },
            );
            let points =
                OperatingPoint::along_desired::<R>(&trajectory, intervals, s.control, &nominal);
            let lin = linearise::<R, N>(&nominal, &nominal, &s, &trajectory, &points).unwrap();
            let reference = double_integrator_blocks(s.dt(), &s.kp, &s.kv, intervals);
            relative_difference(&lifted_blocks(&lin), &reference)
        };
        (difference(200), difference(400))
    }
}

#[test]
fn nominal_feedback_linearised_loop_is_the_sampled_pd_double_integrator_up_to_order_dt() {
    for robot in generated::ROBOTS {
        let (coarse, fine) = generated::visit_robot(robot.name, DoubleIntegrator).unwrap();
        let ratio = coarse / fine;
        eprintln!(
            "{}: relative difference {coarse:.3e} at dt = 5 ms, {fine:.3e} at 2.5 ms, ratio {ratio:.3}",
            robot.name
        );
        assert!(coarse < 0.05, "{}: G differs by {coarse}", robot.name);
        assert!((1.8..2.2).contains(&ratio), "{}: ratio {ratio}", robot.name);
    }
}

/// The linearisation is the lifted system's input as it is (docs/method.md §3.13.1 and
/// §4.10 share their conventions): `runtime::lifted`'s dense `G`, built from the
/// row-major `A_k`, `B_k` and `C = [I 0]`, equals the blocks assembled here from the
/// same matrices, and its matrix-free product equals the dense one.
struct LiftedHandOff(ControlStructure);

impl RobotVisitor for LiftedHandOff {
    type Output = (f64, f64);
    fn visit<R: RobotModel<N>, const N: usize>(self) -> (f64, f64) {
        let nominal = R::nominal_params();
        let (duration, intervals) = (0.5, 100);
        let trajectory = motion::<N>(duration);
        let s = settings::<R, N>(
            duration,
            intervals,
            self.0,
            IntegrationMethod::Rk4 { substeps: 1 },
        );
        let points =
            OperatingPoint::along_desired::<R>(&trajectory, intervals, s.control, &nominal);
        let lin = linearise::<R, N>(&nominal, &nominal, &s, &trajectory, &points).unwrap();
        let states = lin.states();
        let c: Vec<f64> = (0..N * states)
            .map(|i| if i / states == i % states { 1.0 } else { 0.0 })
            .collect();
        let system = LtvSystem::from_row_major(states, N, N, &lin.a, &lin.b, &c).unwrap();
        let dense = system.dense(DEFAULT_DENSE_LIMIT_BYTES).unwrap();
        let blocks = lifted_blocks(&lin);
        let (mut worst, mut largest) = (0.0_f64, 0.0_f64);
        for j in 0..intervals {
            for k in 0..intervals {
                for r in 0..N {
                    for col in 0..N {
                        let expected = blocks[j * intervals + k][r * N + col];
                        let found = dense[(j * N + r, k * N + col)];
                        worst = worst.max((found - expected).abs());
                        largest = largest.max(expected.abs());
                    }
                }
            }
        }
        // matrix-free against dense on a fixed, non-trivial input
        let u: Vec<f64> = (0..intervals * N)
            .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
            .collect();
        let mut y = vec![0.0; intervals * N];
        system.apply(&u, &mut y);
        let mut product_error = 0.0_f64;
        for row in 0..intervals * N {
            let expected: f64 = (0..intervals * N)
                .map(|col| dense[(row, col)] * u[col])
                .sum();
            product_error = product_error.max((y[row] - expected).abs());
        }
        (worst / largest, product_error / largest)
    }
}

#[test]
fn the_linearisation_feeds_the_lifted_system_with_the_same_conventions() {
    for control in [ControlStructure::default(), PD_GRAVITY_TORQUE] {
        for robot in generated::ROBOTS {
            let (blocks, product) =
                generated::visit_robot(robot.name, LiftedHandOff(control)).unwrap();
            eprintln!(
                "{} {control:?}: dense G vs blocks {blocks:.1e}, G·u vs dense {product:.1e}",
                robot.name
            );
            assert!(
                blocks < 1e-13,
                "{}: dense G differs by {blocks}",
                robot.name
            );
            assert!(product < 1e-10, "{}: G·u differs by {product}", robot.name);
        }
    }
}

/// `C B_k` against `dt²/2 a_N(q_k)⁻¹` (the PD loops in torque units: the held torque
/// accelerates by `a⁻¹ Δuff`), the largest relative difference over `k`, and how much
/// `C B_k` changes along the motion.
fn first_blocks<R: RobotModel<N>, const N: usize>(intervals: usize) -> (f64, f64, Vec<f64>) {
    let nominal = R::nominal_params();
    let duration = 1.0;
    let trajectory = JointTrajectory::rest_to_rest([0.0; N], [1.2; N], duration);
    let s = settings::<R, N>(
        duration,
        intervals,
        PD_GRAVITY_TORQUE,
        IntegrationMethod::Rk4 { substeps: 1 },
    );
    let points = OperatingPoint::along_desired::<R>(&trajectory, intervals, s.control, &nominal);
    let lin = linearise::<R, N>(&nominal, &nominal, &s, &trajectory, &points).unwrap();
    let dt = s.dt();
    let block = |k: usize| lin.b_k(k)[..N * N].to_vec();
    let norm = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let (mut worst, mut variation) = (0.0f64, 0.0f64);
    for k in 0..intervals {
        let a = R::mass_matrix(&nominal, &points[k].q);
        let inverse = nalgebra::SMatrix::<f64, N, N>::from_fn(|r, c| a[r][c])
            .try_inverse()
            .unwrap();
        let reference: Vec<f64> = (0..N * N)
            .map(|e| 0.5 * dt * dt * inverse[(e / N, e % N)])
            .collect();
        let diff: Vec<f64> = block(k)
            .iter()
            .zip(&reference)
            .map(|(x, y)| x - y)
            .collect();
        worst = worst.max(norm(&diff) / norm(&reference));
        let change: Vec<f64> = block(k).iter().zip(&block(0)).map(|(x, y)| x - y).collect();
        variation = variation.max(norm(&change) / norm(&block(0)));
    }
    (worst, variation, block(intervals / 2))
}

#[test]
fn pd_gravity_with_torque_injection_has_a_robot_dependent_time_varying_g() {
    let (coarse, variation, paper) = first_blocks::<generated::PaperArm, 3>(200);
    let (fine, _, _) = first_blocks::<generated::PaperArm, 3>(400);
    eprintln!("paper_arm: C B_k vs dt²/2 a⁻¹: {coarse:.3e} (5 ms), {fine:.3e} (2.5 ms); C B_k varies by {variation:.3}");
    assert!(
        coarse < 0.05 && (1.8..2.2).contains(&(coarse / fine)),
        "{coarse} {fine}"
    );
    assert!(
        variation > 0.05,
        "C B_k changes by only {variation} along the motion"
    );
    // another robot of the same size: another G
    let (_, _, bare) = first_blocks::<generated::PaperArmNoArmature, 3>(200);
    let differs = paper
        .iter()
        .zip(&bare)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = paper.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(differs > 0.1 * scale, "{paper:?} vs {bare:?}");
}

/// Along a recorded trial of the heavier plant, linearised with the plant's own
/// parameters (the simulation-only diagnostic), each step predicts the recorded next
/// state bit for bit: the linearisation runs the simulator's code.
struct RecordedTrial;

impl RobotVisitor for RecordedTrial {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let nominal = R::nominal_params();
        let uncertainty = Uncertainty {
            mass_scale: vec![1.15; N],
            payload: None,
        };
        let plant: Params<f64, N> = true_params(&nominal, &R::LINK_NAMES, &uncertainty).unwrap();
        let (duration, intervals) = (0.5, 250);
        let trajectory = motion::<N>(duration);
        for structure in [ControlStructure::default(), PD_GRAVITY_TORQUE] {
            let s = settings::<R, N>(
                duration,
                intervals,
                structure,
                IntegrationMethod::Rk4 { substeps: 2 },
            );
            let sim = BatchSimulator::<R, f64, N>::new(&nominal, &plant, s.clone());
            let mut inputs = TrialInputs::first_trial(&trajectory, intervals);
            for (j, sample) in inputs.samples.iter_mut().enumerate() {
                sample.uff_base = [0.3 * (j as f64 * 0.05).sin(); N];
            }
            let mut series = empty_series(N, intervals + 1);
            sim.simulate(&inputs, &[[0.0; N]], &mut series);
            let points = OperatingPoint::from_series(&series);
            let lin = linearise::<R, N>(&nominal, &plant, &s, &trajectory, &points).unwrap();
            for k in 0..intervals {
                let recorded = [
                    &series.q[(k + 1) * N..(k + 2) * N],
                    &series.qd[(k + 1) * N..(k + 2) * N],
                ]
                .concat();
                let predicted = &lin.next_state[k * 2 * N..(k + 1) * 2 * N];
                assert_eq!(
                    predicted,
                    &recorded[..],
                    "{} {structure:?} step {k}",
                    R::NAME
                );
            }
        }
    }
}

#[test]
fn along_a_recorded_trial_each_step_reproduces_the_simulation_bit_for_bit() {
    for robot in generated::ROBOTS {
        generated::visit_robot(robot.name, RecordedTrial).unwrap();
    }
}

/// Every controller structure, fed the feed-forward of `OperatingPoint::along_desired`
/// (the nominal inverse dynamics in that structure's units), makes the nominal robot
/// track the desired motion up to the hold's `O(dt)` (the held torque lags by about
/// `dt/2`): halving `dt` halves the error, and without it the PD alone leaves errors
/// more than 20 times larger.
struct IdealFeedForward;

/// The largest `|e|` of a trial of the nominal robot, without and with the
/// feed-forward of `along_desired`.
fn tracking<R: RobotModel<N>, const N: usize>(
    structure: ControlStructure,
    intervals: usize,
) -> (f64, f64) {
    let nominal = R::nominal_params();
    let duration = 1.0;
    let trajectory = JointTrajectory::rest_to_rest([0.0; N], [0.5; N], duration);
    let s = settings::<R, N>(
        duration,
        intervals,
        structure,
        IntegrationMethod::Rk4 { substeps: 1 },
    );
    let sim = BatchSimulator::<R, f64, N>::new(&nominal, &nominal, s);
    let points = OperatingPoint::along_desired::<R>(&trajectory, intervals, structure, &nominal);
    let mut inputs = TrialInputs::first_trial(&trajectory, intervals);
    let worst = |inputs: &TrialInputs<N>| {
        let outcome = sim.simulate(inputs, &[[0.0; N]], &mut runtime::trial::NoRecording)[0];
        assert!(!outcome.diverged, "{} {structure:?} diverged", R::NAME);
        outcome.max_abs_error.iter().fold(0.0f64, |m, &e| m.max(e))
    };
    let without = worst(&inputs);
    for (sample, point) in inputs.samples.iter_mut().zip(&points) {
        sample.uff_base = point.uff;
    }
    (without, worst(&inputs))
}

impl RobotVisitor for IdealFeedForward {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let structures = [
            ControlStructure::default(),
            ControlStructure {
                inner: InnerLoop::FeedbackLinearisation,
                injection: Injection::Torque,
            },
            PD_GRAVITY_TORQUE,
            ControlStructure {
                inner: InnerLoop::Pd,
                injection: Injection::Torque,
            },
        ];
        for structure in structures {
            let (untracked, coarse) = tracking::<R, N>(structure, 500);
            let (_, fine) = tracking::<R, N>(structure, 1000);
            eprintln!(
                "{} {structure:?}: max |e| {untracked:.3e} without the feed-forward, {coarse:.3e} with it at 2 ms, {fine:.3e} at 1 ms",
                R::NAME
            );
            assert!(coarse < 0.05 * untracked, "{} {structure:?}", R::NAME);
            let ratio = coarse / fine;
            assert!(
                (1.7..2.3).contains(&ratio),
                "{} {structure:?}: ratio {ratio}",
                R::NAME
            );
        }
    }
}

#[test]
fn the_ideal_feedforward_of_each_structure_makes_the_nominal_robot_track() {
    for robot in generated::ROBOTS {
        generated::visit_robot(robot.name, IdealFeedForward).unwrap();
    }
}

/// An experiment file's `control.inner` and `learning.injection` reach the trials of
/// a run: trial 0 of the paper's experiment (shortened) with the PD-plus-gravity loop
/// is bit for bit a direct simulation of that structure, in lane 0 of the swarm's
/// eight-lane scalar and in plain `f64`, and differs from the paper's controller.
#[test]
fn an_experiments_controller_structure_reaches_its_trials_in_every_scalar() {
    use runtime::experiment::{registered_robots, Experiment};
    use runtime::run::{desired_trajectory, run_experiment, trial_settings};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let overrides = |extra: &[&str]| -> Vec<String> {
        [
            "duration=0.5",
            "trials=0",
            "cases=[{name: c, schedule: constant, gains: 0}]",
        ]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
    };
    let load =
        |extra: &[&str]| Experiment::load(&path, &overrides(extra), &registered_robots()).unwrap();
    let e = load(&[
        "control.inner=pd_gravity",
        "feedback.kp=[17.2, 17.2, 10.5]",
        "feedback.kv=[10.8, 10.8, 6.6]",
    ]);
    assert_eq!(e.control, PD_GRAVITY_TORQUE);
    let run = |e: &Experiment| {
        run_experiment(e, &mut ()).unwrap().cases[0].trials[0]
            .max_abs_error
            .clone()
    };
    let from_run = run(&e);
    type Arm = generated::PaperArm;
    let nominal = Arm::nominal_params();
    let plant = true_params(&nominal, &Arm::LINK_NAMES, &e.uncertainty).unwrap();
    let inputs = TrialInputs::first_trial(&desired_trajectory::<3>(&e), e.intervals);
    let settings = trial_settings::<3>(&e);
    assert_eq!(settings.control, PD_GRAVITY_TORQUE);
    let plain = BatchSimulator::<Arm, f64, 3>::new(&nominal, &plant, settings.clone()).simulate(
        &inputs,
        &[[0.0; 3]],
        &mut runtime::trial::NoRecording,
    )[0];
    let eight = BatchSimulator::<Arm, runtime::lanes::F64x8, 3>::new(&nominal, &plant, settings)
        .simulate(&inputs, &[[0.0; 3]; 3], &mut runtime::trial::NoRecording)[0];
    assert_eq!(from_run, plain.max_abs_error.to_vec());
    assert_eq!(from_run, eight.max_abs_error.to_vec());
    let paper = run(&load(&[]));
    assert!(
        from_run.iter().zip(&paper).all(|(a, b)| a != b),
        "{from_run:?} vs {paper:?}"
    );
}

/// Through the adaptive integrator the partials are those of the steps it chose: both
/// integrators approximate the derivatives of the same exact flow, so Dormand–Prince
/// at 1e-12 and RK4 with 4 substeps of 2.5 ms agree closely, and a single 10 ms RK4
/// step per sample is about 4⁴ times further off (RK4's order, `O(h⁴)`).
#[test]
fn dormand_prince_and_rk4_linearisations_approach_the_same_flow() {
    type Arm = generated::PaperArm;
    let nominal = Arm::nominal_params();
    let (duration, intervals) = (1.0, 100);
    let trajectory = motion::<3>(duration);
    let lin = |method| {
        let s = settings::<Arm, 3>(duration, intervals, PD_GRAVITY_TORQUE, method);
        let points =
            OperatingPoint::along_desired::<Arm>(&trajectory, intervals, s.control, &nominal);
        linearise::<Arm, 3>(&nominal, &nominal, &s, &trajectory, &points).unwrap()
    };
    let reference = lin(IntegrationMethod::DormandPrince(Default::default()));
    let largest_difference = |other: &ClosedLoopLinearisation| {
        let pairs = reference
            .a
            .iter()
            .zip(&other.a)
            .chain(reference.b.iter().zip(&other.b));
        pairs.map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    };
    let fine = largest_difference(&lin(IntegrationMethod::Rk4 { substeps: 4 }));
    let coarse = largest_difference(&lin(IntegrationMethod::Rk4 { substeps: 1 }));
    eprintln!("largest |Δ| of A_k, B_k against dopri5: RK4 x4 {fine:.3e}, RK4 x1 {coarse:.3e}");
    assert!(fine < 1e-9, "{fine}");
    // RK4's fourth order carries over to its derivatives: 4 substeps, 4⁴ = 256 times closer
    let ratio = coarse / fine;
    assert!(
        (150.0..400.0).contains(&ratio),
        "{coarse} vs {fine}: ratio {ratio}"
    );
}
