//! Desired joint trajectories: one quintic polynomial per joint, fixed by the
//! position, velocity and acceleration at both ends of the task (docs/method.md §4).

/// Position, velocity and acceleration at one end of a joint's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryState {
    /// Position, rad (m for a prismatic joint).
    pub position: f64,
    /// Velocity, rad/s (m/s).
    pub velocity: f64,
    /// Acceleration, rad/s^2 (m/s^2).
    pub acceleration: f64,
}

impl BoundaryState {
    /// At rest at `position` (zero velocity and acceleration).
    pub fn at_rest(position: f64) -> Self {
        BoundaryState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        }
    }
}

/// `q(t) = sum_k c_k t^k`, `k = 0..5`, on `t in [0, duration]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuinticPolynomial {
    /// `c_0..c_5`, lowest power first.
    pub coefficients: [f64; 6],
    /// The end time in s.
    pub duration: f64,
}

impl QuinticPolynomial {
    /// The unique quintic meeting `start` at `t = 0` and `end` at `t = duration`.
    pub fn from_boundary(start: BoundaryState, end: BoundaryState, duration: f64) -> Self {
        let t = duration;
        let (q0, v0, a0) = (start.position, start.velocity, start.acceleration);
        let (qf, vf, af) = (end.position, end.velocity, end.acceleration);
        let h = qf - q0;
        let c3 =
            (20.0 * h - (8.0 * vf + 12.0 * v0) * t - (3.0 * a0 - af) * t * t) / (2.0 * t.powi(3));
        let c4 = (-30.0 * h + (14.0 * vf + 16.0 * v0) * t + (3.0 * a0 - 2.0 * af) * t * t)
            / (2.0 * t.powi(4));
        let c5 = (12.0 * h - 6.0 * (vf + v0) * t + (af - a0) * t * t) / (2.0 * t.powi(5));
        QuinticPolynomial {
            coefficients: [q0, v0, 0.5 * a0, c3, c4, c5],
            duration,
        }
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        let c = &self.coefficients;
        let q = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
        let qd = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
        let qdd = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
        (q, qd, qdd)
    }
}

/// The desired motion of all `N` joints over one trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTrajectory<const N: usize> {
    /// One quintic per joint.
    pub joints: [QuinticPolynomial; N],
}

/// Desired values of all joints at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesiredState<const N: usize> {
    /// Desired positions.
    pub q: [f64; N],
    /// Desired velocities.
    pub qd: [f64; N],
    /// Desired accelerations.
    pub qdd: [f64; N],
}

impl<const N: usize> JointTrajectory<N> {
    /// Each joint's quintic from `start` at `t = 0` to `end` at `t = duration`.
    pub fn from_boundary(
        start: [BoundaryState; N],
        end: [BoundaryState; N],
        duration: f64,
    ) -> Self {
        JointTrajectory {
            joints: std::array::from_fn(|i| {
                QuinticPolynomial::from_boundary(start[i], end[i], duration)
            }),
        }
    }

    /// Rest-to-rest motion from `start` to `goal`.
    pub fn rest_to_rest(start: [f64; N], goal: [f64; N], duration: f64) -> Self {
        Self::from_boundary(
            start.map(BoundaryState::at_rest),
            goal.map(BoundaryState::at_rest),
            duration,
        )
    }

    /// The end time `T` in s (0 for a robot without joints).
    pub fn duration(&self) -> f64 {
        self.joints.first().map_or(0.0, |p| p.duration)
    }

    /// Desired state at time `t`.
    pub fn at_time(&self, t: f64) -> DesiredState<N> {
        let mut out = DesiredState {
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        for (i, p) in self.joints.iter().enumerate() {
            (out.q[i], out.qd[i], out.qdd[i]) = p.evaluate(t);
        }
        out
    }

    /// Desired state at control sample `j` of `intervals` (docs/method.md §4: `s = j / N`,
    /// `t = s T`, so the last sample lands exactly on the end of the task).
    pub fn at_sample(&self, j: usize, intervals: usize) -> DesiredState<N> {
        let s = j as f64 / intervals as f64;
        self.at_time(s * self.duration())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_to_rest_matches_the_minimum_jerk_closed_form() {
        // Independent reference: q0 + h (10 s^3 - 15 s^4 + 6 s^5), s = t / T.
        let traj = JointTrajectory::rest_to_rest([0.2, -0.1], [1.3, 0.7], 5.0);
        for k in 0..=50 {
            let t = 5.0 * k as f64 / 50.0;
            let s = t / 5.0;
            let d = traj.at_time(t);
            for (i, (q0, qf)) in [(0.2, 1.3), (-0.1, 0.7)].into_iter().enumerate() {
                let h = qf - q0;
                let q = q0 + h * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
                let qd = h * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / 5.0;
                let qdd = h * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / 25.0;
                assert!((d.q[i] - q).abs() < 1e-12, "q at t={t}");
                assert!((d.qd[i] - qd).abs() < 1e-12, "qd at t={t}");
                assert!((d.qdd[i] - qdd).abs() < 1e-12, "qdd at t={t}");
            }
        }
    }

    #[test]
    fn general_boundary_conditions_are_met_at_both_ends() {
        let start = BoundaryState {
            position: 0.3,
            velocity: -0.7,
            acceleration: 2.0,
        };
        let end = BoundaryState {
            position: -1.1,
            velocity: 0.4,
            acceleration: -0.5,
        };
        let p = QuinticPolynomial::from_boundary(start, end, 2.5);
        let (q, qd, qdd) = p.evaluate(0.0);
        assert_eq!((q, qd, qdd), (0.3, -0.7, 2.0));
        let (q, qd, qdd) = p.evaluate(2.5);
        assert!((q + 1.1).abs() < 1e-12 && (qd - 0.4).abs() < 1e-12 && (qdd + 0.5).abs() < 1e-12);
        // velocity and acceleration are the derivatives of position (central differences)
        let h = 1e-5;
        for t in [0.4, 1.3, 2.2] {
            let (_, qd, qdd) = p.evaluate(t);
            let dq = (p.evaluate(t + h).0 - p.evaluate(t - h).0) / (2.0 * h);
            let dqd = (p.evaluate(t + h).1 - p.evaluate(t - h).1) / (2.0 * h);
            assert!((qd - dq).abs() < 1e-8 && (qdd - dqd).abs() < 1e-8);
        }
    }

    #[test]
    fn samples_use_the_fraction_of_the_task() {
        let traj = JointTrajectory::rest_to_rest([0.0], [1.0], 5.0);
        assert_eq!(traj.at_sample(0, 5000).q[0], 0.0);
        assert_eq!(traj.at_sample(5000, 5000).q[0], traj.at_time(5.0).q[0]);
        assert!((traj.at_sample(5000, 5000).q[0] - 1.0).abs() < 1e-12);
        assert_eq!(traj.at_sample(2500, 5000).q[0], traj.at_time(2.5).q[0]);
    }
}
