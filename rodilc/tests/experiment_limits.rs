//! Joint limits of the robot file against an experiment's desired trajectory
//! position and speed violations refuse the experiment, effort
//! violations warn.

use model_gen::derive::{derive, DeriveOptions};
use runtime::experiment::limits::{
    check_experiment_limits, experiment_trajectory, LimitKind, Severity, EFFORT_SAMPLES,
};
use runtime::experiment::{registered_robots, Experiment};
use std::path::Path;
use std::process::Command;

fn workspace() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn paper_with(overrides: &[&str]) -> Experiment {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::load(
        &workspace().join("experiments/paper.yaml"),
        &overrides,
        &registered_robots(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_paper_experiment_is_within_limits() {
    let report = check_experiment_limits(&paper_with(&[]));
    assert!(report.violations.is_empty(), "{report:?}");
}

#[test]
fn a_goal_beyond_the_position_limit_is_refused() {
    // scara_rrp: inner arm within +-2.5 rad, quill within [0, 0.2] m.
    let experiment = paper_with(&["robot=scara_rrp", "trajectory.goal=[3.0,0.5,-0.05]"]);
    let report = check_experiment_limits(&experiment);
    let found: Vec<(usize, LimitKind, Severity)> = report
        .violations
        .iter()
        .map(|v| (v.joint, v.kind, v.severity))
        .collect();
    assert_eq!(
        found,
        [
            (0, LimitKind::Upper, Severity::Error),
            (2, LimitKind::Lower, Severity::Error)
        ]
    );
    let message = report.error_message("scara_rrp").unwrap();
    assert_eq!(
        message,
        "the desired trajectory exceeds the joint limits of robot `scara_rrp`:\n  \
         joint 1 (`inner_arm`): the desired trajectory's position reaches 3 rad at t = 5 s, above the upper position limit 2.5 rad\n  \
         joint 3 (`quill`): the desired trajectory's position reaches -0.05 m at t = 5 s, below the lower position limit 0 m\n  \
         help: change the experiment's start or goal"
    );
}

#[test]
fn a_fast_motion_is_refused_for_speed_and_warned_for_effort() {
    let experiment = paper_with(&[
        "robot=scara_rrp",
        "trajectory.goal=[2.0,2.0,0.15]",
        "duration=0.3",
    ]);
    let report = check_experiment_limits(&experiment);
    // Peak speed of a rest-to-rest quintic: 15/8 * 2 / 0.3 = 12.5 rad/s > 6 and 7.
    let speeds: Vec<(usize, f64)> = report.errors().map(|v| (v.joint, v.value)).collect();
    assert_eq!(speeds.len(), 2, "{report:?}");
    for (joint, value) in &speeds {
        assert!(*joint < 2);
        assert!((value - 15.0 / 8.0 * 2.0 / 0.3).abs() < 1e-9, "{value}");
    }
    // Effort: the nominal torque along the trajectory, recomputed here with
    // model-gen's interpreter of the same robot file over the same samples.
    let robot = robot::load::load_robot_file(&workspace().join("robots/scara_rrp.yaml")).unwrap();
    let derivation = derive(&robot, &DeriveOptions::default());
    let params = robot.nominal_params();
    let trajectory = experiment_trajectory(&experiment);
    let mut peak = [0.0f64; 3];
    for k in 0..=EFFORT_SAMPLES {
        let t = 0.3 * k as f64 / EFFORT_SAMPLES as f64;
        let state: Vec<(f64, f64, f64)> = trajectory.iter().map(|p| p.evaluate(t)).collect();
        let q: Vec<f64> = state.iter().map(|s| s.0).collect();
        let qd: Vec<f64> = state.iter().map(|s| s.1).collect();
        let qdd: Vec<f64> = state.iter().map(|s| s.2).collect();
        let tau = derivation
            .evaluate(&params, &q, &qd, &qdd, &[])
            .inverse_dynamics;
        for i in 0..3 {
            peak[i] = peak[i].max(tau[i].abs());
        }
    }
    let efforts = [120.0, 60.0, 200.0];
    let expected: Vec<usize> = (0..3).filter(|&i| peak[i] > efforts[i]).collect();
    assert!(
        !expected.is_empty(),
        "peaks {peak:?} stay below the efforts"
    );
    let warnings: Vec<(usize, f64)> = report.warnings().map(|v| (v.joint, v.value)).collect();
    assert_eq!(
        warnings.iter().map(|w| w.0).collect::<Vec<_>>(),
        expected,
        "peaks {peak:?}"
    );
    for (joint, value) in warnings {
        assert!(
            (value - peak[joint]).abs() < 1e-9 * peak[joint],
            "{value} vs {}",
            peak[joint]
        );
    }
}

/// `rodilc run experiments/paper.yaml --quiet --set SET...`, which must fail with status
/// 1: its stderr.
fn refused_run(sets: &[&str]) -> String {
    let mut args = vec!["run", "experiments/paper.yaml", "--quiet"];
    for set in sets {
        args.extend(["--set", set]);
    }
    let out = Command::new(env!("CARGO_BIN_EXE_rodilc"))
        .args(args)
        .current_dir(workspace())
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn the_cli_refuses_an_experiment_beyond_the_limits() {
    let err = refused_run(&["robot=scara_rrp", "trajectory.goal=[3.0,0.5,0.1]"]);
    // the refusal in the `error: ... / help: ...` form, the violations between
    assert_eq!(
        err,
        "error: experiments/paper.yaml: the desired trajectory exceeds the joint limits of robot `scara_rrp`:\n  \
         joint 1 (`inner_arm`): the desired trajectory's position reaches 3 rad at t = 5 s, above the upper position limit 2.5 rad\n  \
         help: change the experiment's start or goal\n"
    );
}

/// A fast motion: refused for the speed, with the advice for it, and the effort warning
/// (printed first, the run is refused anyway) with its own help line.
#[test]
fn the_cli_gives_each_limit_its_help_line() {
    let err = refused_run(&[
        "robot=scara_rrp",
        "trajectory.goal=[2.0,2.0,0.15]",
        "duration=0.3",
    ]);
    let lines: Vec<&str> = err.lines().collect();
    let refusal = lines
        .iter()
        .position(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("{err}"));
    // warnings first, each followed by its help line
    assert!(refusal >= 2 && refusal % 2 == 0, "{err}");
    for pair in lines[..refusal].chunks(2) {
        assert!(pair[0].starts_with("warning: joint "), "{err}");
        assert!(pair[0].contains("above the effort limit"), "{err}");
        assert_eq!(
            pair[1], "  help: the motors may saturate, lengthen the duration",
            "{err}"
        );
    }
    assert_eq!(
        lines[refusal],
        "error: experiments/paper.yaml: the desired trajectory exceeds the joint limits of robot `scara_rrp`:"
    );
    assert_eq!(
        lines.last(),
        Some(&"  help: lengthen the experiment's duration"),
        "{err}"
    );
    assert_eq!(lines.len(), refusal + 4, "two joints too fast: {err}");
}
