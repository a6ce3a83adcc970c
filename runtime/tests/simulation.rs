//! Plant integration and trial simulation, on the closed-form two-link test double.

mod common;

use common::two_link::TwoLinkArm;
use common::{settings, two_link_inputs};
use generated::{Params, RobotModel};
use runtime::control::LearningLaw;
use runtime::integrator::{
    rk4_step, DormandPrinceSettings, IntegrationMethod, ZeroOrderHoldIntegrator,
};
use runtime::lanes::{F64x8, MAX_LANES};
use runtime::plant::{true_params, Uncertainty};
use runtime::trial::{empty_series, BatchSimulator, NoRecording};
use wide::f64x4;

fn nominal() -> Params<f64, 2> {
    TwoLinkArm::nominal_params()
}

fn heavier() -> Params<f64, 2> {
    let u = Uncertainty {
        mass_scale: vec![1.15, 1.15],
        payload: None,
    };
    true_params(&nominal(), &TwoLinkArm::LINK_NAMES, &u).unwrap()
}

fn energy(p: &Params<f64, 2>, q: &[f64; 2], qd: &[f64; 2]) -> f64 {
    TwoLinkArm::kinetic_energy(p, q, qd) + TwoLinkArm::potential_energy(p, q)
}

#[test]
fn test_double_is_self_consistent() {
    // forward dynamics inverts inverse dynamics; Qg = -dV/dq; a symmetric
    let p = nominal();
    let (q, qd, qdd) = ([0.4, -1.1], [0.7, 1.3], [-0.2, 0.9]);
    let tau = TwoLinkArm::inverse_dynamics(&p, &q, &qd, &qdd);
    let back = TwoLinkArm::forward_dynamics(&p, &q, &qd, &tau);
    assert!((back[0] - qdd[0]).abs() < 1e-12 && (back[1] - qdd[1]).abs() < 1e-12);
    let g = TwoLinkArm::gravity(&p, &q);
    for i in 0..2 {
        let h = 1e-6;
        let (mut a, mut b) = (q, q);
        a[i] += h;
        b[i] -= h;
        let dv = (TwoLinkArm::potential_energy(&p, &a) - TwoLinkArm::potential_energy(&p, &b))
            / (2.0 * h);
        assert!(
            (g[i] + dv).abs() < 1e-7,
            "Qg[{i}] = {} but -dV/dq = {}",
            g[i],
            -dv
        );
    }
}

#[test]
fn zero_torque_motion_conserves_energy_with_both_integrators() {
    let p = nominal();
    let (q0, qd0) = ([0.3, 0.5], [1.0, -2.0]);
    let e0 = energy(&p, &q0, &qd0);
    let methods = [
        IntegrationMethod::Rk4 { substeps: 1 },
        IntegrationMethod::DormandPrince(DormandPrinceSettings::default()),
    ];
    for method in methods {
        let mut integ = ZeroOrderHoldIntegrator::new(method, 1e-3);
        let (mut q, mut qd) = (q0, qd0);
        for _ in 0..3000 {
            integ
                .advance::<TwoLinkArm, f64, 2>(&p, &mut q, &mut qd, &[0.0, 0.0], &[true; MAX_LANES])
                .unwrap();
        }
        let drift = (energy(&p, &q, &qd) - e0).abs();
        assert!(
            drift < 1e-9 * e0.abs().max(1.0),
            "{method:?}: energy drift {drift}"
        );
        assert!((q[0] - q0[0]).abs() > 0.1, "the arm moved");
    }
}

#[test]
fn rk4_is_fourth_order_against_the_adaptive_reference() {
    let p = nominal();
    let tau = [0.5, -0.3];
    let reference = {
        let mut integ = ZeroOrderHoldIntegrator::new(
            IntegrationMethod::DormandPrince(DormandPrinceSettings {
                relative_tolerance: 1e-13,
                absolute_tolerance: 1e-13,
                max_steps_per_interval: 100_000,
            }),
            0.5,
        );
        let (mut q, mut qd) = ([0.3, 0.5], [1.0, -2.0]);
        integ
            .advance::<TwoLinkArm, f64, 2>(&p, &mut q, &mut qd, &tau, &[true; MAX_LANES])
            .unwrap();
        q
    };
    let error = |steps: usize| {
        let (mut q, mut qd) = ([0.3, 0.5], [1.0, -2.0]);
        for _ in 0..steps {
            rk4_step::<TwoLinkArm, f64, 2>(&p, &mut q, &mut qd, &tau, 0.5 / steps as f64);
        }
        (q[0] - reference[0]).abs().max((q[1] - reference[1]).abs())
    };
    let (coarse, fine) = (error(20), error(40));
    let order = (coarse / fine).log2();
    assert!(
        (3.7..4.3).contains(&order),
        "observed order {order} ({coarse:e} -> {fine:e})"
    );
}

#[test]
fn simd_lanes_equal_the_same_candidate_simulated_alone() {
    let s = settings::<2>(2.0, 2000, IntegrationMethod::Rk4 { substeps: 1 });
    let sim = BatchSimulator::<TwoLinkArm, f64x4, 2>::new(&nominal(), &heavier(), s);
    let mut inputs = two_link_inputs(2.0, 2000);
    // give the learning update a direction: learn from one trial first
    let mut series = empty_series(2, 2001);
    sim.simulate(&inputs, &[[0.0, 0.0]], &mut series);
    inputs.learn_from(&LearningLaw::SignD, &series);
    let gains = [[0.1, 0.2], [0.05, 0.0], [0.3, 0.1], [0.0, 0.4]];
    let batch = sim.simulate(&inputs, &gains, &mut NoRecording);
    for (lane, g) in gains.iter().enumerate() {
        let alone = sim.simulate(&inputs, &[*g], &mut NoRecording);
        assert_eq!(batch[lane], alone[0], "lane {lane}");
    }
    // eight lanes compute exactly what four do
    let wide8 =
        BatchSimulator::<TwoLinkArm, F64x8, 2>::new(&nominal(), &heavier(), sim.settings().clone());
    let eight: Vec<[f64; 2]> = gains.iter().chain(gains.iter().rev()).copied().collect();
    let batch8 = wide8.simulate(&inputs, &eight, &mut NoRecording);
    assert_eq!(batch8[..4], batch[..4]);
    assert_eq!(batch8[4], batch[3]);
    // the scalar f64 path differs only by rounding (std vs SIMD sin/cos)
    let scalar =
        BatchSimulator::<TwoLinkArm, f64, 2>::new(&nominal(), &heavier(), sim.settings().clone());
    for (lane, g) in gains.iter().enumerate() {
        let one = scalar.simulate(&inputs, &[*g], &mut NoRecording)[0];
        assert!((one.cost - batch[lane].cost).abs() < 1e-12 * one.cost);
        for i in 0..2 {
            assert!((one.max_abs_error[i] - batch[lane].max_abs_error[i]).abs() < 1e-12);
        }
    }
}

#[test]
fn recorded_series_matches_the_outcome_and_the_control_law() {
    let s = settings::<2>(1.0, 1000, IntegrationMethod::Rk4 { substeps: 1 });
    let sim = BatchSimulator::<TwoLinkArm, f64x4, 2>::new(&nominal(), &heavier(), s.clone());
    let mut inputs = two_link_inputs(1.0, 1000);
    let mut series = empty_series(2, 1001);
    sim.simulate(&inputs, &[[0.0, 0.0]], &mut series);
    inputs.learn_from(&LearningLaw::SignD, &series);
    let gains = [0.2, 0.1];
    let outcome = sim.simulate(&inputs, &[gains], &mut series)[0];
    let (mut cost_u, mut cost_e) = (0.0, 0.0);
    for j in 0..=1000 {
        assert_eq!(series.t[j], j as f64 / 1000.0);
        for i in 0..2 {
            let at = 2 * j + i;
            let input = &inputs.samples[j];
            assert_eq!(series.e[at], series.q_desired[at] - series.q[at]);
            let uff = input.uff_base[i] + gains[i] * input.direction[i];
            assert!((series.u_ff[at] - uff).abs() < 1e-15);
            let u = uff + 10.0 * series.e[at] + 6.3 * series.ed[at];
            assert!((series.u[at] - u).abs() < 1e-12);
            cost_u += (series.u[at] - input.u_previous[i]).powi(2);
            cost_e += series.e[at].powi(2);
        }
        // torque is the nominal model's inverse dynamics with u as acceleration
        let q = [series.q[2 * j], series.q[2 * j + 1]];
        let qd = [series.qd[2 * j], series.qd[2 * j + 1]];
        let u = [series.u[2 * j], series.u[2 * j + 1]];
        let tau = TwoLinkArm::inverse_dynamics(&nominal(), &q, &qd, &u);
        assert!((tau[0] - series.torque[2 * j]).abs() < 1e-9);
    }
    let cost = 1e-3 * (0.001 * cost_u + cost_e);
    assert!(
        (outcome.cost - cost).abs() < 1e-12 * cost,
        "{} vs {cost}",
        outcome.cost
    );
    for i in 0..2 {
        let max = (0..=1000)
            .map(|j| series.e[2 * j + i].abs())
            .fold(0.0, f64::max);
        assert_eq!(outcome.max_abs_error[i], max);
        let rms = ((0..=1000).map(|j| series.e[2 * j + i].powi(2)).sum::<f64>() / 1001.0).sqrt();
        assert!((outcome.rms_error[i] - rms).abs() < 1e-15);
    }
    // initial state is the desired one, so the first error is exactly zero
    assert_eq!(series.e[0], 0.0);
}

#[test]
fn sign_d_learning_reduces_the_error_of_the_uncertain_plant() {
    let s = settings::<2>(2.0, 2000, IntegrationMethod::Rk4 { substeps: 1 });
    let sim = BatchSimulator::<TwoLinkArm, f64x4, 2>::new(&nominal(), &heavier(), s);
    let mut inputs = two_link_inputs(2.0, 2000);
    let mut series = empty_series(2, 2001);
    let mut max_errors = Vec::new();
    // every trial starts on the desired state: ed = 0 at sample 0, and sgn(0) = 0
    sim.simulate(&inputs, &[[0.0, 0.0]], &mut series);
    inputs.learn_from(&LearningLaw::SignD, &series);
    assert_eq!(series.ed[..2], [0.0, 0.0]);
    assert_eq!(inputs.samples[0].direction, [0.0, 0.0]);
    assert!(inputs.samples[1..]
        .iter()
        .all(|s| s.direction.iter().all(|d| d.abs() == 1.0)));
    let mut inputs = two_link_inputs(2.0, 2000);
    for k in 0..=30 {
        let gains = if k == 0 { [0.0, 0.0] } else { [0.5, 0.5] };
        let outcome = sim.simulate(&inputs, &[gains], &mut series)[0];
        assert!(!outcome.diverged);
        max_errors.push(outcome.max_abs_error[0].max(outcome.max_abs_error[1]));
        inputs.learn_from(&LearningLaw::SignD, &series);
    }
    assert!(
        max_errors[30] < 0.25 * max_errors[0],
        "max error per trial: {max_errors:?}"
    );
}

#[test]
fn a_diverging_lane_is_flagged_and_does_not_disturb_its_neighbours() {
    let mut s = settings::<2>(2.0, 2000, IntegrationMethod::Rk4 { substeps: 1 });
    s.limits.max_velocity = 20.0;
    let sim = BatchSimulator::<TwoLinkArm, f64x4, 2>::new(&nominal(), &heavier(), s);
    let mut inputs = two_link_inputs(2.0, 2000);
    let mut series = empty_series(2, 2001);
    sim.simulate(&inputs, &[[0.0, 0.0]], &mut series);
    inputs.learn_from(&LearningLaw::SignD, &series);
    let gains = [[0.1, 0.1], [5e4, 5e4], [0.2, 0.0]];
    let batch = sim.simulate(&inputs, &gains, &mut NoRecording);
    assert!(batch[1].diverged && batch[1].cost == f64::INFINITY);
    assert!(batch[1].diverged_at.unwrap() < 2000);
    for lane in [0, 2] {
        assert!(!batch[lane].diverged);
        assert_eq!(
            batch[lane],
            sim.simulate(&inputs, &[gains[lane]], &mut NoRecording)[0]
        );
    }
    // recorded: finite values before the divergence, NaN after, u = uff there
    let alone = sim.simulate(&inputs, &[gains[1]], &mut series)[0];
    let at = alone.diverged_at.unwrap();
    assert!(series.q[2 * (at - 1)].is_finite());
    assert!(series.q[2 * (at + 1)].is_nan() && series.e[2 * 2000].is_nan());
    assert_eq!(series.u[2 * 2000], series.u_ff[2 * 2000]);
    // learning from it leaves the feed-forward unchanged where the errors are unknown
    inputs.learn_from(&LearningLaw::DType, &series);
    assert!(inputs.samples[2000].direction.iter().all(|&d| d == 0.0));
    assert!(inputs
        .samples
        .iter()
        .all(|s| s.uff_base.iter().all(|x| x.is_finite())));
}

#[test]
fn rk4_trial_agrees_with_the_adaptive_reference_under_the_same_hold() {
    let rk4 = settings::<2>(2.0, 2000, IntegrationMethod::Rk4 { substeps: 1 });
    let mut dp = rk4.clone();
    dp.method = IntegrationMethod::DormandPrince(DormandPrinceSettings::default());
    let inputs = two_link_inputs(2.0, 2000);
    let mut a = empty_series(2, 2001);
    let mut b = empty_series(2, 2001);
    BatchSimulator::<TwoLinkArm, f64, 2>::new(&nominal(), &heavier(), rk4).simulate(
        &inputs,
        &[[0.0; 2]],
        &mut a,
    );
    BatchSimulator::<TwoLinkArm, f64, 2>::new(&nominal(), &heavier(), dp).simulate(
        &inputs,
        &[[0.0; 2]],
        &mut b,
    );
    let worst =
        a.q.iter()
            .zip(&b.q)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(worst < 1e-10, "rk4 vs dopri5: {worst:e} rad");
    assert!(
        a.q.iter().zip(&b.q).any(|(x, y)| x != y),
        "two different integrations"
    );
}
