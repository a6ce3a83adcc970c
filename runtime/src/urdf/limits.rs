//! Joint limits versus an experiment's desired trajectory (issue 5; the
//! trajectories are SPEC §4's quintics).
//!
//! A quintic from `q0` to `qf` over `T` with zero velocity and acceleration at
//! both ends, `q(s) = q0 + (qf - q0)(10 s^3 - 15 s^4 + 6 s^5)`, `s = t / T`, is
//! monotonic, so it stays between `q0` and `qf`; its speed peaks at `s = 1/2`
//! with `15/8 |qf - q0| / T`. Position and velocity limits are checked on those
//! closed forms and are errors: the experiment must be refused. The effort
//! limit is checked on the nominal inverse dynamics along the desired
//! trajectory (sampled) and is a warning, since the controller's torque
//! differs from the nominal one by the feedback and the learned feed-forward.

use generated::{JointInfo, JointKind, RobotInfo};
use std::fmt;

/// Nominal inverse dynamics `(q, qd, qdd) -> Qu` (`None`: not available).
pub type NominalTorque<'a> = dyn Fn(&[f64], &[f64], &[f64]) -> Option<Vec<f64>> + 'a;

/// Number of samples of the desired trajectory for the effort check.
pub const EFFORT_SAMPLES: usize = 1000;

/// Which limit is exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    Lower,
    Upper,
    Velocity,
    Effort,
}

/// Errors refuse the experiment; warnings are reported and the run goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One limit that the desired trajectory exceeds.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// Joint index, 0-based.
    pub joint: usize,
    pub link: String,
    pub joint_kind: JointKind,
    pub kind: LimitKind,
    /// The extreme value the trajectory reaches (position, speed or |torque|).
    pub value: f64,
    pub limit: f64,
    /// Time at which it is reached, s.
    pub time: f64,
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
        )?;
        match self.kind {
            LimitKind::Lower | LimitKind::Upper => {
                write!(f, "; change the experiment's start or goal")
            }
            LimitKind::Velocity => write!(f, "; lengthen the experiment's duration"),
            LimitKind::Effort => write!(f, "; the motors may saturate, lengthen the duration"),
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
    pub violations: Vec<LimitViolation>,
}

impl LimitReport {
    pub fn errors(&self) -> impl Iterator<Item = &LimitViolation> {
        self.violations
            .iter()
            .filter(|v| v.severity == Severity::Error)
    }
    pub fn warnings(&self) -> impl Iterator<Item = &LimitViolation> {
        self.violations
            .iter()
            .filter(|v| v.severity == Severity::Warning)
    }
    pub fn has_errors(&self) -> bool {
        self.errors().next().is_some()
    }
    /// All errors as one message, one line each (`None` if there are none).
    pub fn error_message(&self, robot: &str) -> Option<String> {
        let lines: Vec<String> = self.errors().map(|v| format!("  {v}")).collect();
        (!lines.is_empty()).then(|| {
            format!(
                "the desired trajectory exceeds the joint limits of robot `{robot}`:\n{}",
                lines.join("\n")
            )
        })
    }
}

/// The quintic of SPEC §4 at `s = t / T`: position, velocity, acceleration.
pub fn quintic(q0: f64, qf: f64, duration: f64, t: f64) -> (f64, f64, f64) {
    let s = (t / duration).clamp(0.0, 1.0);
    let d = qf - q0;
    let (s2, s3) = (s * s, s * s * s);
    (
        q0 + d * (10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2),
        d / duration * (30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2),
        d / (duration * duration) * (60.0 * s - 180.0 * s2 + 120.0 * s3),
    )
}

/// Checks quintic moves `start[i] → goal[i]` over `duration` seconds against the
/// joints' position and velocity limits, and, given the nominal inverse
/// dynamics `torque(q, qd, qdd)`, against their effort limits.
pub fn check_quintic_limits(
    link_names: &[&str],
    joints: &[JointInfo],
    start: &[f64],
    goal: &[f64],
    duration: f64,
    torque: Option<&NominalTorque<'_>>,
) -> LimitReport {
    let mut violations = Vec::new();
    let n = joints.len().min(start.len()).min(goal.len());
    for i in 0..n {
        let joint = &joints[i];
        let link = link_names.get(i).copied().unwrap_or("?").to_string();
        let violation = |kind, value, limit, time, severity| LimitViolation {
            joint: i,
            link: link.clone(),
            joint_kind: joint.kind,
            kind,
            value,
            limit,
            time,
            severity,
        };
        let (q0, qf) = (start[i], goal[i]);
        let (low, low_time, high, high_time) = if q0 <= qf {
            (q0, 0.0, qf, duration)
        } else {
            (qf, duration, q0, 0.0)
        };
        if let Some(lower) = joint.lower {
            if low < lower {
                violations.push(violation(
                    LimitKind::Lower,
                    low,
                    lower,
                    low_time,
                    Severity::Error,
                ));
            }
        }
        if let Some(upper) = joint.upper {
            if high > upper {
                violations.push(violation(
                    LimitKind::Upper,
                    high,
                    upper,
                    high_time,
                    Severity::Error,
                ));
            }
        }
        if let Some(velocity) = joint.velocity {
            let peak = 15.0 / 8.0 * (qf - q0).abs() / duration;
            if peak > velocity {
                violations.push(violation(
                    LimitKind::Velocity,
                    peak,
                    velocity,
                    0.5 * duration,
                    Severity::Error,
                ));
            }
        }
    }
    if let Some(torque) = torque {
        // Peak |torque| per joint over the samples.
        let mut peak = vec![(0.0f64, 0.0f64); n];
        for k in 0..=EFFORT_SAMPLES {
            let t = duration * k as f64 / EFFORT_SAMPLES as f64;
            let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                (q[i], qd[i], qdd[i]) = quintic(start[i], goal[i], duration, t);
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
                if peak[i].0 > effort {
                    violations.push(LimitViolation {
                        joint: i,
                        link: link_names.get(i).copied().unwrap_or("?").to_string(),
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

/// [`check_quintic_limits`] for a registered robot, with its nominal dynamics.
pub fn check_robot_limits(
    robot: &RobotInfo,
    start: &[f64],
    goal: &[f64],
    duration: f64,
) -> LimitReport {
    let torque =
        |q: &[f64], qd: &[f64], qdd: &[f64]| robot.dynamics.inverse_dynamics(q, qd, qdd).ok();
    check_quintic_limits(
        robot.link_names,
        robot.joints,
        start,
        goal,
        duration,
        Some(&torque),
    )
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
            .map(|k| quintic(q0, qf, t, t * k as f64 / 10_000.0).1)
            .fold(0.0f64, f64::max);
        assert!((peak - 15.0 / 8.0 * 1.5 / 5.0).abs() < 1e-12, "{peak}");
        assert_eq!(quintic(q0, qf, t, 0.0), (q0, 0.0, 0.0));
        let (q, v, a) = quintic(q0, qf, t, t);
        assert!((q - qf).abs() < 1e-15 && v.abs() < 1e-15 && a.abs() < 1e-15);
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
            "joint 1 (`a`): the desired trajectory's position reaches 1.6 rad at t = 5 s, above the upper position limit 1 rad; change the experiment's start or goal"
        );
        assert_eq!(
            report.violations[2].to_string(),
            "joint 3 (`c`): the desired trajectory's position reaches -0.25 rad at t = 5 s, below the lower position limit 0 rad; change the experiment's start or goal"
        );
        let message = report.error_message("arm").unwrap();
        assert!(message.starts_with(
            "the desired trajectory exceeds the joint limits of robot `arm`:\n  joint 1"
        ));
        assert_eq!(message.lines().count(), 4);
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
}
