//! Joint limits versus an experiment's desired trajectory (the
//! trajectories are docs/method.md §4's quintics, one per joint, fixed by position,
//! velocity and acceleration at both ends).
//!
//! Position and speed limits are checked on the exact extremes of each quintic:
//! the ends of the motion and the interior roots of its derivative (velocity for
//! the position, acceleration for the speed), found by sign changes on a grid
//! and bisection to machine precision. Exceeding them is an error: the
//! experiment is refused. For a rest-to-rest quintic the position stays between
//! start and goal and the speed peaks at `t = T/2` with `15/8 |qf - q0| / T`.
//! The effort limit is checked on the nominal inverse dynamics sampled along
//! the desired trajectory and is a warning, since the controller's torque
//! differs from the nominal one by the feedback and the learned feed-forward.

use crate::experiment::Experiment;
use crate::trajectory::{BoundaryState, QuinticPolynomial};
use generated::{JointInfo, JointKind, RobotInfo};
use std::fmt;

/// Nominal inverse dynamics `(q, qd, qdd) -> Qu` (`None`: not available).
pub type NominalTorque<'a> = dyn Fn(&[f64], &[f64], &[f64]) -> Option<Vec<f64>> + 'a;

/// Number of samples of the desired trajectory for the effort check.
pub const EFFORT_SAMPLES: usize = 1000;

/// A limit counts as exceeded when the trajectory passes it by more than this
/// (relative to the limit, at least absolute): a goal set on the limit is
/// allowed despite the rounding of the polynomial's evaluation.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

fn exceeds(excess: f64, limit: f64) -> bool {
    excess > LIMIT_TOLERANCE * limit.abs().max(1.0)
}

/// Grid on which the roots of a quintic's derivatives are bracketed.
const ROOT_GRID: usize = 2000;

/// Which limit is exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// Below the lower position limit.
    Lower,
    /// Above the upper position limit.
    Upper,
    /// Faster than the velocity limit.
    Velocity,
    /// The nominal effort along the trajectory exceeds the effort limit.
    Effort,
}

/// Errors refuse the experiment; warnings are reported and the run goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The experiment is refused.
    Error,
    /// The experiment runs; the user is told.
    Warning,
}

/// One limit that the desired trajectory exceeds.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// Joint index, 0-based.
    pub joint: usize,
    /// The name of the link the joint moves.
    pub link: String,
    /// Revolute or prismatic: the unit of `value` and `limit`.
    pub joint_kind: JointKind,
    /// Which limit is exceeded.
    pub kind: LimitKind,
    /// The extreme value the trajectory reaches (position, speed or |torque|).
    pub value: f64,
    /// The limit from the robot file, in the same unit as `value`.
    pub limit: f64,
    /// Time at which it is reached, s.
    pub time: f64,
    /// Whether the violation refuses the experiment.
    pub severity: Severity,
}

impl fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let prismatic = self.joint_kind == JointKind::Prismatic;
        let (unit, what) = match self.kind {
            LimitKind::Lower | LimitKind::Upper => {
                (if prismatic { "m" } else { "rad" }, "position")
            }
            LimitKind::Velocity => (if prismatic { "m/s" } else { "rad/s" }, "speed"),
            LimitKind::Effort => (if prismatic { "N" } else { "N m" }, "nominal effort"),
        };
        let relation = match self.kind {
            LimitKind::Lower => "below the lower position limit",
            LimitKind::Upper => "above the upper position limit",
            LimitKind::Velocity => "above the velocity limit",
            LimitKind::Effort => "above the effort limit",
        };
        write!(
            f,
            "joint {} (`{}`): the desired trajectory's {what} reaches {} {unit} at t = {} s, {relation} {} {unit}",
            self.joint + 1,
            self.link,
            fmt_value(self.value),
            fmt_value(self.time),
            fmt_value(self.limit)
        )
    }
}

impl LimitViolation {
    /// What to do about it (the `help:` line).
    pub fn help(&self) -> &'static str {
        match self.kind {
            LimitKind::Lower | LimitKind::Upper => "change the experiment's start or goal",
            LimitKind::Velocity => "lengthen the experiment's duration",
            LimitKind::Effort => "the motors may saturate, lengthen the duration",
        }
    }
}

fn fmt_value(x: f64) -> String {
    let rounded = format!("{x:.6}");
    let trimmed = rounded.trim_end_matches('0').trim_end_matches('.');
    if trimmed.is_empty() || trimmed == "-" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}

/// Everything a trajectory exceeds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LimitReport {
    /// Every violation, joint by joint.
    pub violations: Vec<LimitViolation>,
}

impl LimitReport {
    /// The violations that refuse the experiment (position and velocity limits).
    pub fn errors(&self) -> impl Iterator<Item = &LimitViolation> {
        self.violations
            .iter()
            .filter(|v| v.severity == Severity::Error)
    }
    /// The violations that are only reported (effort limits).
    pub fn warnings(&self) -> impl Iterator<Item = &LimitViolation> {
        self.violations
            .iter()
            .filter(|v| v.severity == Severity::Warning)
    }
    /// Whether any violation refuses the experiment.
    pub fn has_errors(&self) -> bool {
        self.errors().next().is_some()
    }
    /// All errors as one message, one line each, then a `help:` line with what to
    /// change (`None` if there are none).
    pub fn error_message(&self, robot: &str) -> Option<String> {
        let lines: Vec<String> = self.errors().map(|v| format!("  {v}")).collect();
        let mut helps: Vec<&str> = Vec::new();
        for help in self.errors().map(LimitViolation::help) {
            if !helps.contains(&help) {
                helps.push(help);
            }
        }
        (!lines.is_empty()).then(|| {
            format!(
                "the desired trajectory exceeds the joint limits of robot `{robot}`:\n{}\n  help: {}",
                lines.join("\n"),
                helps.join("; ")
            )
        })
    }
}

/// The rest-to-rest quintic of docs/method.md §4 from `q0` to `qf` over `duration`.
pub fn rest_to_rest(q0: f64, qf: f64, duration: f64) -> QuinticPolynomial {
    QuinticPolynomial::from_boundary(
        BoundaryState::at_rest(q0),
        BoundaryState::at_rest(qf),
        duration,
    )
}

/// `(t, value)` of the smallest and the largest of `f` on `[0, T]`, where
/// `derivative` is `f'`: candidates are the ends and the roots of `f'`.
fn extremes(
    duration: f64,
    f: impl Fn(f64) -> f64,
    derivative: impl Fn(f64) -> f64,
) -> ((f64, f64), (f64, f64)) {
    let mut candidates = vec![0.0, duration];
    let step = duration / ROOT_GRID as f64;
    let mut previous = derivative(0.0);
    for k in 1..=ROOT_GRID {
        let t = step * k as f64;
        let current = derivative(t);
        if previous != 0.0 && current != 0.0 && (previous < 0.0) != (current < 0.0) {
            // Bisection of the bracket [t - step, t].
            let (mut a, mut b, mut fa) = (t - step, t, previous);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                let fm = derivative(m);
                if fm == 0.0 {
                    a = m;
                    b = m;
                    break;
                }
                if (fm < 0.0) == (fa < 0.0) {
                    a = m;
                    fa = fm;
                } else {
                    b = m;
                }
            }
            candidates.push(0.5 * (a + b));
        } else if current == 0.0 && k < ROOT_GRID {
            candidates.push(t);
        }
        previous = current;
    }
    let mut low = (0.0, f(0.0));
    let mut high = low;
    for t in candidates {
        let v = f(t);
        if v < low.1 {
            low = (t, v);
        }
        if v > high.1 {
            high = (t, v);
        }
    }
    (low, high)
}

/// Checks each joint's desired quintic against the joint's position and
/// velocity limits, and, given the nominal inverse dynamics `torque(q, qd, qdd)`,
/// against its effort limit.
pub fn check_trajectory_limits(
    link_names: &[&str],
    joints: &[JointInfo],
    trajectory: &[QuinticPolynomial],
    torque: Option<&NominalTorque<'_>>,
) -> LimitReport {
    let mut violations = Vec::new();
    let n = joints.len().min(trajectory.len());
    let link = |i: usize| link_names.get(i).copied().unwrap_or("?").to_string();
    for i in 0..n {
        let joint = &joints[i];
        let p = &trajectory[i];
        let violation = |kind, (time, value), limit, severity| LimitViolation {
            joint: i,
            link: link(i),
            joint_kind: joint.kind,
            kind,
            value,
            limit,
            time,
            severity,
        };
        let (low, high) = extremes(p.duration, |t| p.evaluate(t).0, |t| p.evaluate(t).1);
        if let Some(lower) = joint.lower {
            if exceeds(lower - low.1, lower) {
                violations.push(violation(LimitKind::Lower, low, lower, Severity::Error));
            }
        }
        if let Some(upper) = joint.upper {
            if exceeds(high.1 - upper, upper) {
                violations.push(violation(LimitKind::Upper, high, upper, Severity::Error));
            }
        }
        if let Some(velocity) = joint.velocity {
            let (slow, fast) = extremes(p.duration, |t| p.evaluate(t).1, |t| p.evaluate(t).2);
            let peak = if -slow.1 > fast.1 {
                (slow.0, -slow.1)
            } else {
                fast
            };
            if exceeds(peak.1 - velocity, velocity) {
                violations.push(violation(
                    LimitKind::Velocity,
                    peak,
                    velocity,
                    Severity::Error,
                ));
            }
        }
    }
    if let Some(torque) = torque {
        let duration = trajectory.first().map_or(0.0, |p| p.duration);
        // Peak |torque| per joint over the samples: (|tau|, t).
        let mut peak = vec![(0.0f64, 0.0f64); n];
        for k in 0..=EFFORT_SAMPLES {
            let t = duration * k as f64 / EFFORT_SAMPLES as f64;
            let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                (q[i], qd[i], qdd[i]) = trajectory[i].evaluate(t);
            }
            let Some(tau) = torque(&q, &qd, &qdd) else {
                break;
            };
            for i in 0..n.min(tau.len()) {
                if tau[i].abs() > peak[i].0 {
                    peak[i] = (tau[i].abs(), t);
                }
            }
        }
        for i in 0..n {
            if let Some(effort) = joints[i].effort {
                if exceeds(peak[i].0 - effort, effort) {
                    violations.push(LimitViolation {
                        joint: i,
                        link: link(i),
                        joint_kind: joints[i].kind,
                        kind: LimitKind::Effort,
                        value: peak[i].0,
                        limit: effort,
                        time: peak[i].1,
                        severity: Severity::Warning,
                    });
                }
            }
        }
    }
    LimitReport { violations }
}

/// [`check_trajectory_limits`] for rest-to-rest quintics `start[i] -> goal[i]`.
pub fn check_quintic_limits(
    link_names: &[&str],
    joints: &[JointInfo],
    start: &[f64],
    goal: &[f64],
    duration: f64,
    torque: Option<&NominalTorque<'_>>,
) -> LimitReport {
    let trajectory: Vec<QuinticPolynomial> = start
        .iter()
        .zip(goal)
        .map(|(&q0, &qf)| rest_to_rest(q0, qf, duration))
        .collect();
    check_trajectory_limits(link_names, joints, &trajectory, torque)
}

/// The desired quintics of an experiment (docs/method.md §4), one per joint.
pub fn experiment_trajectory(experiment: &Experiment) -> Vec<QuinticPolynomial> {
    let spec = &experiment.trajectory;
    let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
    (0..experiment.dof)
        .map(|i| {
            QuinticPolynomial::from_boundary(
                BoundaryState {
                    position: at(&spec.start, i),
                    velocity: at(&spec.start_velocity, i),
                    acceleration: at(&spec.start_acceleration, i),
                },
                BoundaryState {
                    position: at(&spec.goal, i),
                    velocity: at(&spec.goal_velocity, i),
                    acceleration: at(&spec.goal_acceleration, i),
                },
                experiment.duration,
            )
        })
        .collect()
}

/// Checks a loaded experiment's desired trajectory against its robot's joint
/// limits, with the robot's nominal dynamics for the effort check. The runtime
/// refuses an experiment with errors and prints the warnings.
pub fn check_experiment_limits(experiment: &Experiment) -> LimitReport {
    match generated::ROBOTS
        .iter()
        .find(|r| r.name == experiment.robot)
    {
        Some(robot) => check_robot_limits(robot, &experiment_trajectory(experiment)),
        None => LimitReport::default(),
    }
}

/// [`check_trajectory_limits`] for a registered robot, with its nominal dynamics.
pub fn check_robot_limits(robot: &RobotInfo, trajectory: &[QuinticPolynomial]) -> LimitReport {
    let torque =
        |q: &[f64], qd: &[f64], qdd: &[f64]| robot.dynamics.inverse_dynamics(q, qd, qdd).ok();
    check_trajectory_limits(robot.link_names, robot.joints, trajectory, Some(&torque))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(
        lower: Option<f64>,
        upper: Option<f64>,
        velocity: Option<f64>,
        effort: Option<f64>,
    ) -> JointInfo {
        JointInfo {
            kind: JointKind::Revolute,
            axis: [0.0, 0.0, 1.0],
            origin: [0.0; 3],
            lower,
            upper,
            velocity,
            effort,
        }
    }

    #[test]
    fn quintic_peak_speed_is_fifteen_eighths_of_the_mean() {
        // Numerical check of the closed form used for the velocity limit.
        let (q0, qf, t) = (0.2, 1.7, 5.0);
        let peak = (0..=10_000)
            .map(|k| rest_to_rest(q0, qf, t).evaluate(t * k as f64 / 10_000.0).1)
            .fold(0.0f64, f64::max);
        assert!((peak - 15.0 / 8.0 * 1.5 / 5.0).abs() < 1e-12, "{peak}");
        assert_eq!(rest_to_rest(q0, qf, t).evaluate(0.0), (q0, 0.0, 0.0));
        let (q, v, a) = rest_to_rest(q0, qf, t).evaluate(t);
        assert!(
            (q - qf).abs() < 1e-14 && v.abs() < 1e-14 && a.abs() < 1e-14,
            "{q} {v} {a}"
        );
    }

    #[test]
    fn position_and_velocity_violations_are_errors() {
        let joints = [
            joint(Some(-1.0), Some(1.0), Some(1.0), None),
            joint(Some(-1.0), Some(1.0), Some(0.1), None),
            joint(Some(0.0), None, None, None),
            joint(None, None, None, None),
        ];
        let report = check_quintic_limits(
            &["a", "b", "c", "d"],
            &joints,
            &[0.0, 0.0, 0.5, 0.0],
            &[1.6, 0.5, -0.25, 100.0],
            5.0,
            None,
        );
        let found: Vec<(usize, LimitKind)> = report
            .violations
            .iter()
            .map(|v| (v.joint, v.kind))
            .collect();
        assert_eq!(
            found,
            [
                (0, LimitKind::Upper),
                (1, LimitKind::Velocity),
                (2, LimitKind::Lower)
            ]
        );
        assert!(report.has_errors());
        let v = &report.violations[1];
        assert!((v.value - 15.0 / 8.0 * 0.5 / 5.0).abs() < 1e-15);
        assert_eq!(
            report.violations[0].to_string(),
            "joint 1 (`a`): the desired trajectory's position reaches 1.6 rad at t = 5 s, above the upper position limit 1 rad"
        );
        assert_eq!(
            report.violations[2].to_string(),
            "joint 3 (`c`): the desired trajectory's position reaches -0.25 rad at t = 5 s, below the lower position limit 0 rad"
        );
        let message = report.error_message("arm").unwrap();
        assert!(message.starts_with(
            "the desired trajectory exceeds the joint limits of robot `arm`:\n  joint 1"
        ));
        // three violations, then what to do about them, each advice once
        assert_eq!(message.lines().count(), 5);
        assert_eq!(
            message.lines().last(),
            Some(
                "  help: change the experiment's start or goal; lengthen the experiment's duration"
            )
        );
    }

    #[test]
    fn a_goal_on_the_limit_is_allowed() {
        let joints = [joint(Some(0.0), Some(1.0), Some(0.375), None)];
        // Peak speed 15/8 * 1 / 5 = 0.375 exactly.
        let report = check_quintic_limits(&["a"], &joints, &[0.0], &[1.0], 5.0, None);
        assert!(report.violations.is_empty(), "{report:?}");
    }

    #[test]
    fn effort_is_checked_on_the_given_torque_and_is_a_warning() {
        // A unit inertia: tau = qdd; the quintic's peak acceleration is
        // 10 / sqrt(3) |qf - q0| / T^2 at s = 1/2 -/+ sqrt(3)/6.
        let joints = [
            joint(None, None, None, Some(1.1)),
            joint(None, None, None, Some(1.2)),
        ];
        let torque = |_: &[f64], _: &[f64], qdd: &[f64]| Some(qdd.to_vec());
        let report = check_quintic_limits(
            &["a", "b"],
            &joints,
            &[0.0, 0.0],
            &[5.0, 5.0],
            5.0,
            Some(&torque),
        );
        assert_eq!(report.violations.len(), 1);
        let v = &report.violations[0];
        assert_eq!(
            (v.joint, v.kind, v.severity),
            (0, LimitKind::Effort, Severity::Warning)
        );
        let exact = 10.0 / 3f64.sqrt() * 5.0 / 25.0;
        assert!((v.value - exact).abs() < 1e-5, "{} vs {exact}", v.value);
        assert!(!report.has_errors());
        assert_eq!(report.warnings().count(), 1);
    }

    /// A quintic that leaves with speed overshoots its goal: the interior
    /// extreme is found and agrees with dense sampling.
    #[test]
    fn interior_extremes_of_a_general_quintic() {
        let p = QuinticPolynomial::from_boundary(
            BoundaryState {
                position: 0.0,
                velocity: 2.0,
                acceleration: 0.0,
            },
            BoundaryState {
                position: 1.0,
                velocity: 0.0,
                acceleration: -1.0,
            },
            2.0,
        );
        let samples = 200_000;
        let (mut max_q, mut max_t, mut max_v) = (f64::MIN, 0.0, 0.0f64);
        for k in 0..=samples {
            let t = 2.0 * k as f64 / samples as f64;
            let (q, v, _) = p.evaluate(t);
            if q > max_q {
                (max_q, max_t) = (q, t);
            }
            max_v = max_v.max(v.abs());
        }
        assert!(
            max_q > 1.05,
            "the test quintic should overshoot, max {max_q}"
        );
        let joints = [joint(Some(-0.5), Some(1.0), Some(1.0), None)];
        let report = check_trajectory_limits(&["a"], &joints, &[p], None);
        let kinds: Vec<LimitKind> = report.violations.iter().map(|v| v.kind).collect();
        assert_eq!(kinds, [LimitKind::Upper, LimitKind::Velocity]);
        let upper = &report.violations[0];
        assert!(
            (upper.value - max_q).abs() < 1e-9,
            "{} vs sampled {max_q}",
            upper.value
        );
        assert!(
            (upper.time - max_t).abs() < 1e-4,
            "{} vs sampled {max_t}",
            upper.time
        );
        assert!(upper.time > 0.0 && upper.time < 2.0);
        let velocity = &report.violations[1];
        assert!(
            (velocity.value - max_v).abs() < 1e-9,
            "{} vs sampled {max_v}",
            velocity.value
        );
    }
}
