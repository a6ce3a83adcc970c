//! Shared helpers of the runtime's integration tests.
#![allow(dead_code)]

pub mod two_link;

use runtime::integrator::IntegrationMethod;
use runtime::trajectory::JointTrajectory;
use runtime::trial::{CostWeights, DivergenceLimits, TrialInputs, TrialSettings};

pub fn settings<const N: usize>(
    duration: f64,
    intervals: usize,
    method: IntegrationMethod,
) -> TrialSettings<N> {
    TrialSettings {
        duration,
        intervals,
        kp: [10.0; N],
        kv: [6.3; N],
        control: Default::default(),
        method,
        limits: DivergenceLimits {
            max_position: 100.0,
            max_velocity: 1000.0,
        },
        weights: CostWeights {
            input_change: 0.001,
            error: 1.0,
            max_error: 0.0,
        },
    }
}

pub fn two_link_inputs(duration: f64, intervals: usize) -> TrialInputs<2> {
    let trajectory = JointTrajectory::rest_to_rest([0.0, 0.0], [1.2, -0.8], duration);
    TrialInputs::first_trial(&trajectory, intervals)
}
