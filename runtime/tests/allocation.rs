//! A trial allocates nothing (the kernels and the simulation are allocation-free): the
//! simulation of a whole 5 s trial of the paper arm, in 8-lane and scalar
//! batches, with and without recording into a preallocated series, is measured
//! with a counting global allocator.

mod common;

use common::settings;
use generated::{PaperArm, RobotModel};
use runtime::integrator::IntegrationMethod;
use runtime::lanes::F64x8;
use runtime::plant::{true_params, Uncertainty};
use runtime::trajectory::JointTrajectory;
use runtime::trial::{empty_series, BatchSimulator, NoRecording, TrialInputs};

#[test]
#[allow(clippy::approx_constant)] // the paper's rounded targets (docs/method.md §4)
fn a_trial_makes_no_allocation() {
    let nominal = PaperArm::nominal_params();
    let uncertainty = Uncertainty {
        mass_scale: vec![1.15; 3],
        payload: None,
    };
    let plant = true_params(&nominal, &PaperArm::LINK_NAMES, &uncertainty).unwrap();
    let s = settings::<3>(5.0, 5000, IntegrationMethod::Rk4 { substeps: 1 });
    let trajectory = JointTrajectory::rest_to_rest([0.0, 0.0, 0.0], [1.5708, 0.7854, 0.5236], 5.0);
    let inputs = TrialInputs::first_trial(&trajectory, 5000);
    let wide = BatchSimulator::<PaperArm, F64x8, 3>::new(&nominal, &plant, s.clone());
    let scalar = BatchSimulator::<PaperArm, f64, 3>::new(&nominal, &plant, s);
    let gains: Vec<[f64; 3]> = (0..8).map(|k| [0.01 * k as f64, 0.02, 0.03]).collect();
    let mut series = empty_series(3, 5001);

    let mut outcome = None;
    let info = allocation_counter::measure(|| {
        outcome = Some(wide.simulate(&inputs, &gains, &mut NoRecording));
    });
    assert_eq!(info.count_total, 0, "8-lane trial allocated {info:?}");
    let info = allocation_counter::measure(|| {
        outcome = Some(scalar.simulate(&inputs, &gains[..1], &mut series));
    });
    assert_eq!(
        info.count_total, 0,
        "recorded scalar trial allocated {info:?}"
    );
    // the measured code did run a real trial
    let outcome = outcome.unwrap()[0];
    assert!(!outcome.diverged && outcome.max_abs_error.iter().all(|&e| e > 0.0 && e < 1.0));
    assert!(series.q.iter().any(|&x| x != 0.0));
}
