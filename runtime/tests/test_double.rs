//! The hand-written two-link test double (`common::two_link`) against itself: its
//! closed-form `inverse_dynamics_derivatives` are the central differences of its
//! closed-form `inverse_dynamics`, so that tests using its derivatives (docs/method.md
//! §1.17) rest on correct values.

mod common;

use common::two_link::TwoLinkArm;
use generated::RobotModel;

/// Fourth-order central differences with h = 1e-3: truncation ~h⁴ = 1e-12, round-off
/// ~ε |Qu| / h ≈ 1e-12 for torques of O(10) N m.
const TOLERANCE: f64 = 1e-8;

#[test]
fn closed_form_derivatives_are_the_differences_of_the_inverse_dynamics() {
    let p = TwoLinkArm::nominal_params();
    let h = 1e-3;
    for (q, qd, qdd) in [
        ([0.3, -0.7], [0.5, 1.2], [-0.4, 2.0]),
        ([-2.1, 1.4], [-1.5, 0.2], [1.0, -0.3]),
    ] {
        let d = TwoLinkArm::inverse_dynamics_derivatives(&p, &q, &qd, &qdd);
        assert_eq!(d.torque, TwoLinkArm::inverse_dynamics(&p, &q, &qd, &qdd));
        for j in 0..2 {
            let qu = |dq: f64, dqd: f64| {
                let (mut q, mut qd) = (q, qd);
                q[j] += dq;
                qd[j] += dqd;
                TwoLinkArm::inverse_dynamics(&p, &q, &qd, &qdd)
            };
            let diff = |f: &dyn Fn(f64) -> [f64; 2], i: usize| {
                (-f(2.0 * h)[i] + 8.0 * f(h)[i] - 8.0 * f(-h)[i] + f(-2.0 * h)[i]) / (12.0 * h)
            };
            for i in 0..2 {
                let by_q = diff(&|k| qu(k, 0.0), i);
                let by_qd = diff(&|k| qu(0.0, k), i);
                assert!(
                    (d.d_q[i][j] - by_q).abs() < TOLERANCE,
                    "dQu{i}/dq{j}: {} vs {by_q}",
                    d.d_q[i][j]
                );
                assert!(
                    (d.d_qd[i][j] - by_qd).abs() < TOLERANCE,
                    "dQu{i}/dqd{j}: {} vs {by_qd}",
                    d.d_qd[i][j]
                );
            }
        }
    }
}
