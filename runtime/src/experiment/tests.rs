use super::*;
use crate::control::LearningLaw;
use crate::law::Law;
use crate::plant::Payload;
use crate::pso::Topology;
use generated::{JointInfo, JointKind};

const PAPER: &str = include_str!("../../../experiments/paper.yaml");

const fn joint(kind: JointKind) -> JointInfo {
    JointInfo {
        kind,
        axis: [0.0, 0.0, 1.0],
        origin: [0.0; 3],
        lower: None,
        upper: None,
        velocity: None,
        effort: None,
    }
}

/// A four-joint SCARA-like robot: revolute, revolute, prismatic, revolute.
const RRPR: [JointInfo; 4] = [
    joint(JointKind::Revolute),
    joint(JointKind::Revolute),
    joint(JointKind::Prismatic),
    joint(JointKind::Revolute),
];

const RRR: [JointInfo; 3] = [joint(JointKind::Revolute); 3];

fn robots() -> Vec<AvailableRobot<'static>> {
    vec![
        AvailableRobot {
            name: "paper_arm",
            dof: 3,
            joints: &RRR,
        },
        AvailableRobot {
            name: "planar",
            dof: 2,
            joints: &[],
        },
        AvailableRobot {
            name: "rrpr",
            dof: 4,
            joints: &RRPR,
        },
    ]
}

fn parse(text: &str, overrides: &[&str]) -> Result<Experiment, ConfigErrors> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::parse(text, Path::new("exp.yaml"), "exp", &overrides, &robots())
}

fn messages(text: &str, overrides: &[&str]) -> Vec<String> {
    parse(text, overrides)
        .unwrap_err()
        .0
        .iter()
        .map(Diagnostic::headline)
        .collect()
}

#[test]
#[allow(clippy::approx_constant)] // the paper's rounded targets, as written in the file
fn paper_experiment_has_the_papers_values() {
    let e = parse(PAPER, &[]).unwrap();
    assert_eq!(e.name, "paper");
    assert_eq!(e.robot, "paper_arm");
    assert_eq!((e.dof, e.trials, e.intervals, e.seed), (3, 50, 5000, 1));
    assert_eq!((e.duration, e.dt), (5.0, 0.001));
    assert_eq!(e.integrator, IntegrationMethod::Rk4 { substeps: 1 });
    assert_eq!(e.uncertainty.mass_scale, vec![1.15; 3]);
    assert_eq!(e.trajectory.goal, vec![1.5708, 0.7854, 0.5236]);
    assert_eq!(e.trajectory.goal_velocity, vec![0.0; 3]);
    assert_eq!((e.kp.clone(), e.kv.clone()), (vec![10.0; 3], vec![6.3; 3]));
    assert_eq!(e.learning.law, Law::Heuristic(LearningLaw::SignD));
    assert_eq!(e.error_bound, vec![0.008; 3]);
    assert_eq!(e.joint_units, vec!["rad"; 3]);
    assert_eq!(e.pso.swarm, SwarmSettings::default());
    assert_eq!(e.pso.upper, vec![1.0, 0.5, 0.3]);
    assert_eq!(
        e.pso.weights,
        CostWeights {
            input_change: 0.001,
            error: 1.0,
            max_error: 0.0
        }
    );
    assert_eq!(e.cases.len(), 2);
    assert_eq!(e.cases[0].schedule, GainSchedule::Pso);
    assert_eq!(
        e.cases[1].schedule,
        GainSchedule::Constant {
            gains: vec![0.05, 0.095, 0.06]
        }
    );
    assert_eq!(e.output, PathBuf::from("results/paper"));
}

#[test]
fn defaults_fill_everything_optional() {
    let e = parse(
        "robot: paper_arm\ntrajectory: { goal: 1 }\ncases: [{ name: c, schedule: pso }]\n",
        &[],
    )
    .unwrap();
    assert_eq!(e.name, "exp");
    assert_eq!(e.output, PathBuf::from("results/exp"));
    assert_eq!(e.trajectory.goal, vec![1.0; 3]);
    assert_eq!(e.uncertainty.mass_scale, vec![1.0; 3]);
    assert_eq!(e.pso.lower, vec![0.0; 3]);
    assert_eq!(e.pso.upper, vec![1.0; 3]);
    assert_eq!(e.error_bound, vec![0.008; 3]);
    assert_eq!(e.pso.weights.input_change, 0.001);
    assert_eq!((e.trials, e.intervals), (50, 5000));
}

#[test]
fn overrides_change_any_field() {
    let e = parse(
        PAPER,
        &[
            "pso.w_u=0.01",
            "trials=80",
            "pso.topology=lbest",
            "cases.1.gains=[0.1, 0.2, 0.3]",
            "integrator={method: dopri5, relative_tolerance: 1e-10}",
            "uncertainty.payload.mass=0.5",
            "uncertainty.payload.position=[0.3, 0, 0]",
        ],
    )
    .unwrap();
    assert_eq!(e.pso.weights.input_change, 0.01);
    assert_eq!(e.trials, 80);
    assert_eq!(e.pso.swarm.topology, Topology::Ring);
    assert_eq!(
        e.cases[1].schedule,
        GainSchedule::Constant {
            gains: vec![0.1, 0.2, 0.3]
        }
    );
    let IntegrationMethod::DormandPrince(dp) = e.integrator else {
        panic!("{:?}", e.integrator)
    };
    assert_eq!(dp.relative_tolerance, 1e-10);
    assert_eq!(
        e.uncertainty.payload,
        Some(Payload {
            mass: 0.5,
            position: [0.3, 0.0, 0.0]
        })
    );
}

#[test]
fn unknown_robot_lists_the_available_ones() {
    let m = messages(PAPER, &["robot=scara"]);
    assert_eq!(
        m,
        vec!["--set robot=scara: robot: unknown robot `scara`; available robots: `paper_arm`, `planar`, `rrpr` (add a robot file to robots/ for another)"]
    );
    let text = PAPER.replace("robot: paper_arm", "robot: puma");
    let m = messages(&text, &[]);
    assert_eq!(m.len(), 1);
    assert!(
        m[0].starts_with("exp.yaml:5:8: robot: unknown robot `puma`"),
        "{}",
        m[0]
    );
}

#[test]
fn all_errors_are_collected_with_file_line_field_and_expectation() {
    let text = "\
robot: paper_arm
trials: many
dt: -1
trajectory:
  goal: [1, 2]
feedback: { kp: [1, 2, x] }
pso: { upper: [1, 1, 1], lower: [0, 2, 0], colour: red }
cases:
  - { name: pso, schedule: swarm }
  - { name: constant, schedule: constant }
";
    let m = messages(text, &[]);
    let expected = [
        "exp.yaml:2:9: trials: expected a whole number >= 0, found the string \"many\"",
        "exp.yaml:3:5: dt: expected a positive sample time in seconds, found -1",
        "exp.yaml:5:9: trajectory.goal: expected 3 numbers (one per joint), found 2",
        "exp.yaml:6:24: feedback.kp.2: expected a gain >= 0, found the string \"x\"",
        "exp.yaml:7:44: pso.colour: unknown field `colour`",
        "exp.yaml:7:15: pso.upper.1: upper bound 1 is below the lower bound 2",
        "exp.yaml:9:28: cases.0.schedule: unknown value `swarm`, expected one of `pso`, `constant`",
        "exp.yaml:10:5: cases.1: missing field `gains`",
    ];
    for e in expected {
        assert!(
            m.iter().any(|x| x == e),
            "missing {e:?} in\n{}",
            m.join("\n")
        );
    }
    assert_eq!(m.len(), expected.len(), "{}", m.join("\n"));
}

#[test]
fn an_empty_file_is_refused_at_its_start_and_overrides_can_fill_it() {
    for text in ["", "# only a comment\n", "\u{feff}"] {
        let m = messages(text, &[]);
        assert_eq!(
            m,
            ["exp.yaml:1:1: expected an experiment (a mapping), found nothing (null)"],
            "{text:?}"
        );
    }
    let e = parse(
        "",
        &[
            "robot=paper_arm",
            "trajectory.goal=[1, 0.5, 0.2]",
            "cases=[{ name: c, schedule: constant, gains: [0.1, 0.1, 0.1] }]",
        ],
    )
    .unwrap();
    assert_eq!((e.robot.as_str(), e.cases.len()), ("paper_arm", 1));
}

#[test]
fn structural_mistakes_are_explained() {
    let m = messages("robot: paper_arm\n", &[]);
    assert!(
        m.contains(&"exp.yaml:1:1: missing field `trajectory`".to_string()),
        "{m:?}"
    );
    assert!(m.iter().any(|x| x.contains("missing field `cases`")));
    let m = messages("- a\n- b\n", &[]);
    assert_eq!(m.len(), 1);
    assert!(
        m[0].starts_with(
            "exp.yaml:1:1: expected an experiment (a mapping), found a list of 2 items"
        ),
        "{}",
        m[0]
    );
    let m = messages("robot: [paper_arm\n", &[]);
    assert!(
        m[0].starts_with("exp.yaml:") && m[0].contains("yaml syntax error"),
        "{m:?}"
    );
    let m = messages(PAPER, &["duration=5.0005"]);
    assert!(
        m[0].contains("dt: duration 5.0005 s is not a whole number of samples of 0.001 s"),
        "{m:?}"
    );
    let m = messages(
        PAPER,
        &[
            "learning.proportional=[1, 1, 1]",
            "integrator.substeps=0",
            "cases.0.gains=1",
        ],
    );
    assert!(
        m.iter().any(|x| x
            .ends_with("learning.proportional: only used with `law: pd`; remove it or switch law")),
        "{m:?}"
    );
    assert!(
        m.iter().any(|x| x
            .contains("integrator.substeps: expected a whole number >= 1, found the number `0`")),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|x| x.contains("cases.0.gains: only used with `schedule: constant`")),
        "{m:?}"
    );
    let m = messages(PAPER, &["cases.1.name=pso"]);
    assert!(m[0].contains("duplicate case name `pso`"), "{m:?}");
    let m = messages(PAPER, &["cases.5.name=x", "nonsense"]);
    assert_eq!(m.len(), 2, "{m:?}");
    assert!(
        m[0].starts_with("--set cases.5.name=x: `cases.5`: the list has 2 items"),
        "{m:?}"
    );
}

#[test]
fn messages_are_lowercase_without_trailing_period() {
    let m = messages(
        "robot: x\ntrials: -3\npso: { w_u: -1, lower: [0, 0] }\ntrajectory: { goal: [1, 2] }\ncases: [{ name: a, schedule: pso }]\n",
        &[],
    );
    // with an unknown robot the other fields are still checked
    assert_eq!(m.len(), 3, "{m:?}");
    assert!(
        m[2].contains("pso.w_u: expected a weight >= 0, found -1"),
        "{m:?}"
    );
    for line in m {
        let message = line.rsplit(": ").next().unwrap();
        assert!(!line.ends_with('.'), "{line}");
        assert!(!message.starts_with(|c: char| c.is_uppercase()), "{line}");
    }
}

#[test]
fn numbers_and_keys_follow_the_robot_files_yaml_rules() {
    // one number dialect (YAML 1.2 core schema) for files and overrides alike
    let m = messages(PAPER, &["error_bound=0.00_8"]);
    assert_eq!(
        m,
        ["--set error_bound=0.00_8: error_bound: expected a positive error bound in rad, or a list of 3 (one per joint), found the string \"0.00_8\""]
    );
    let e = parse(PAPER, &["pso.particles=0x1E", "error_bound=8e-3"]).unwrap();
    assert_eq!((e.pso.swarm.particles, e.error_bound), (30, vec![0.008; 3]));
    let m = messages(PAPER, &["trials=1e3"]);
    assert_eq!(
        m,
        ["--set trials=1e3: trials: expected a whole number >= 0, found the number `1e3`"]
    );
    // duplicate keys are reported once per repetition, like in robot files
    let text = PAPER.replace("seed: 1", "seed: 1\nseed: 2");
    let errors = parse(&text, &[]).unwrap_err().0;
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].message.starts_with("duplicate field `seed`"),
        "{errors:?}"
    );
    // misspelt fields get a suggestion in the help line
    let errors = parse(PAPER, &["pso.uper=1"]).unwrap_err().0;
    assert_eq!(errors[0].message, "unknown field `uper`");
    assert!(
        errors[0]
            .help
            .as_deref()
            .is_some_and(|h| h.starts_with("did you mean `upper`?")),
        "{errors:?}"
    );
}

#[test]
fn a_desired_motion_that_overflows_is_refused() {
    let m = messages(PAPER, &["trajectory.goal=[1e308, 0, 0]"]);
    assert_eq!(m.len(), 1, "{m:?}");
    assert!(
        m[0].ends_with("trajectory: the desired motion of joint 1 overflows (it is not finite); give start, goal, velocities and accelerations of physical size"),
        "{m:?}"
    );
    // large but finite motions pass
    parse(PAPER, &["trajectory.goal=[1e3, 0, 0]"]).unwrap();
}

#[test]
fn every_size_has_a_limit_checked_before_the_run() {
    let cases = [
        ("trials=18446744073709551615", "trials: 18446744073709551615 is above the limit 100000 of this field"),
        ("pso.particles=1000000000", "pso.particles: 1000000000 is above the limit 10000 of this field"),
        ("pso.iterations=18446744073709551615", "pso.iterations: 18446744073709551615 is above the limit 10000 of this field"),
        ("integrator.substeps=1000000", "integrator.substeps: 1000000 is above the limit 10000 of this field"),
        ("dt=1e-9", "dt: duration 5.0 s at dt 1e-9 s is 5.0e9 samples per trial, above the limit 10000000"),
        ("dt=1e-300", "dt: duration 5.0 s at dt 1e-300 s is 5.0e300 samples per trial, above the limit 10000000"),
    ];
    for (set, expected) in cases {
        let m = messages(PAPER, &[set]);
        assert_eq!(m.len(), 1, "{set}: {m:?}");
        assert!(m[0].ends_with(expected), "{set}: {m:?}");
    }
    let m = messages(PAPER, &["duration=1e308", "dt=1"]);
    assert!(
        m.iter()
            .any(|x| x.contains("samples per trial, above the limit")),
        "{m:?}"
    );
    // within the sample limit, but the signals would not fit in memory
    let m = messages(PAPER, &["duration=100", "dt=1e-5"]);
    assert_eq!(m.len(), 1, "{m:?}");
    assert!(
        m[0].contains("the run would need about 12.7 GiB for its signals (10000001 samples × 3 joints × 2 cases), above the limit 8 GiB"),
        "{m:?}"
    );
}

#[test]
fn extreme_values_of_every_numeric_field_are_refused_or_bounded() {
    let fields = [
        "seed",
        "trials",
        "duration",
        "dt",
        "error_bound",
        "integrator.substeps",
        "uncertainty.mass_scale",
        "trajectory.goal",
        "trajectory.start_velocity",
        "feedback.kp",
        "feedback.kv",
        "divergence.max_position",
        "pso.particles",
        "pso.iterations",
        "pso.inertia",
        "pso.c1",
        "pso.lower",
        "pso.upper",
        "pso.w_u",
        "pso.w_max",
        "cases.1.gains",
    ];
    let values = [
        "0",
        "-1",
        "1e308",
        "-1e308",
        "1e-300",
        "18446744073709551615",
        ".nan",
        ".inf",
        "-.inf",
        "0x7FFFFFFFFFFFFFFF",
        "[]",
        "[1e308, 1e308, 1e308]",
        "",
    ];
    for field in fields {
        for value in values {
            let set = format!("{field}={value}");
            if let Ok(e) = parse(PAPER, &[set.as_str()]) {
                assert!(e.trials as u64 <= sizes::MAX_TRIALS, "{set}");
                assert!(e.intervals <= sizes::MAX_INTERVALS, "{set}");
                assert!(
                    e.pso.swarm.particles as u64 <= sizes::MAX_PARTICLES,
                    "{set}"
                );
                assert!(
                    e.pso.swarm.iterations as u64 <= sizes::MAX_ITERATIONS,
                    "{set}"
                );
                let bytes = sizes::estimated_run_bytes(e.intervals, e.dof, e.cases.len());
                assert!(bytes <= sizes::MAX_RUN_BYTES, "{set}");
                let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
                assert!(
                    finite(&e.kp) && finite(&e.kv) && finite(&e.trajectory.goal),
                    "{set}"
                );
                assert!(e.duration.is_finite() && e.dt.is_finite());
                assert!(e.error_bound.iter().all(|b| b.is_finite() && *b > 0.0));
            }
        }
    }
}

#[test]
fn case_names_fit_in_file_names() {
    let long = "c".repeat(300);
    let m = messages(PAPER, &[format!("cases.0.name={long}").as_str()]);
    assert_eq!(m.len(), 1, "{m:?}");
    assert!(
        m[0].ends_with(
            "cases.0.name: the case name has 300 characters, at most 64 (it names output files)"
        ),
        "{m:?}"
    );
}

#[test]
fn a_number_in_a_message_is_quoted_as_written() {
    let m = messages(
        "robot: paper_arm\ntrials: -1\ntrajectory: { goal: 1 }\ncases: []\n",
        &["seed=2."],
    );
    assert!(
        m.contains(
            &"exp.yaml:2:9: trials: expected a whole number >= 0, found the number `-1`"
                .to_string()
        ),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|x| x.ends_with("seed: expected a whole number >= 0, found the number `2.`")),
        "{m:?}"
    );
}

/// The experiment of a robot with four joints, written without one list: every
/// per-joint field a scalar or its default.
const FOUR_JOINTS: &str = "\
robot: rrpr
trajectory: { goal: [0.5, -0.4, 0.05, 0.3] }
cases:
  - { name: pso, schedule: pso }
  - { name: constant, schedule: constant, gains: 0.1 }
";

#[test]
fn defaults_and_scalars_fit_any_number_of_joints() {
    let e = parse(FOUR_JOINTS, &[]).unwrap();
    assert_eq!(e.dof, 4);
    assert_eq!(e.trajectory.start, vec![0.0; 4]);
    assert_eq!((e.kp.clone(), e.kv.clone()), (vec![10.0; 4], vec![6.3; 4]));
    assert_eq!(
        (e.pso.lower.clone(), e.pso.upper.clone()),
        (vec![0.0; 4], vec![1.0; 4])
    );
    assert_eq!(e.error_bound, vec![0.008; 4]);
    assert_eq!(e.joint_units, ["rad", "rad", "m", "rad"]);
    let e = parse(
        FOUR_JOINTS,
        &[
            "pso.upper=0.5",
            "feedback.kp=20",
            "error_bound=[0.01, 0.01, 0.002, 0.02]",
        ],
    )
    .unwrap();
    assert_eq!(
        (e.pso.upper.clone(), e.kp.clone()),
        (vec![0.5; 4], vec![20.0; 4])
    );
    assert_eq!(e.error_bound, [0.01, 0.01, 0.002, 0.02]);
    assert_eq!(e.bounds_text(), "[0.01 rad, 0.01 rad, 0.002 m, 0.02 rad]");
    assert_eq!(parse(PAPER, &[]).unwrap().bounds_text(), "0.008 rad");
}

#[test]
fn error_bounds_are_per_joint_with_the_joints_units_in_messages() {
    let m = messages(FOUR_JOINTS, &["error_bound=[0.01, 0.01, -1, 0.01]"]);
    assert_eq!(
        m,
        ["--set error_bound=[0.01, 0.01, -1, 0.01]: error_bound.2: expected a positive error bound in m (joint 3), found -1"]
    );
    let m = messages(FOUR_JOINTS, &["error_bound=0"]);
    assert_eq!(
        m,
        ["--set error_bound=0: error_bound: expected a positive error bound in each joint's unit (rad, rad, m, rad), found 0"]
    );
    let errors = parse(FOUR_JOINTS, &["error_bound=[0.01, 0.01]"])
        .unwrap_err()
        .0;
    assert_eq!(
        errors[0].headline(),
        "--set error_bound=[0.01, 0.01]: error_bound: expected 4 numbers (one per joint), found 2"
    );
    assert_eq!(
        errors[0].help(),
        Some("the robot has 4 joints: give 4 values, or one value for every joint (`error_bound: 0.01`)")
    );
}

/// A copied paper.yaml on the four-joint robot: what is still wrong is each list
/// of three, with what to do.
#[test]
fn a_copied_three_joint_file_says_what_to_change_for_four_joints() {
    let errors = parse(PAPER, &["robot=rrpr"]).unwrap_err().0;
    let fields: Vec<&str> = errors.iter().map(|d| d.field_path()).collect();
    assert_eq!(
        fields,
        [
            "trajectory.start",
            "trajectory.goal",
            "feedback.kp",
            "feedback.kv",
            "pso.lower",
            "pso.upper",
            "cases.1.gains"
        ]
    );
    for d in &errors {
        assert!(
            d.message()
                .starts_with("expected 4 numbers (one per joint), found 3"),
            "{d}"
        );
        assert!(
            d.help()
                .is_some_and(|h| h.starts_with("the robot has 4 joints")),
            "{d}"
        );
    }
}

#[test]
fn every_problem_of_the_reader_has_a_help_line() {
    let text = "\
robot: paper_arm
trials: many
dt: -1
trajectory:
  goal: [1, 2]
feedback: { kp: [1, 2, x] }
pso: { upper: [1, 1, 1], lower: [0, 2, 0], colour: red, topology: gbets }
learning: { law: sing_d }
cases:
  - { name: pso, schedule: cosntant }
  - { name: constant, schedule: constant }
  - { name: 'a b', schedule: pso }
";
    let errors = parse(
        text,
        &[
            "robot=paper_am",
            "pso.uper=1",
            "integrator.method=rk5",
            "cases.7.gains=1",
            "nonsense",
        ],
    )
    .unwrap_err()
    .0;
    for d in &errors {
        assert!(d.help().is_some(), "no help line: {d}");
    }
    let help_of = |field: &str| {
        errors
            .iter()
            .find(|d| d.field_path() == field)
            .and_then(|d| d.help())
            .unwrap_or_else(|| panic!("no diagnostic at {field}: {errors:?}"))
    };
    assert_eq!(help_of("dt"), "`dt` is the control sample time in seconds");
    assert_eq!(help_of("pso.topology"), "did you mean `gbest`?");
    assert_eq!(help_of("learning.law"), "did you mean `sign_d`?");
    assert_eq!(help_of("cases.0.schedule"), "did you mean `constant`?");
    assert_eq!(help_of("integrator.method"), "did you mean `rk4`?");
    assert_eq!(
        help_of("robot"),
        "did you mean `paper_arm`? `rodilc robots` lists the robots"
    );
    assert!(help_of("pso.uper").starts_with("did you mean `upper`?"));
    assert!(help_of("pso.colour").starts_with("valid fields here: particles,"));
    let nonsense = errors
        .iter()
        .find(|d| d.location() == "--set nonsense")
        .unwrap();
    assert_eq!(
        nonsense.to_string(),
        "error: --set nonsense: expected `key=value`, e.g. `pso.w_u=0.01`\n  help: `--set` takes a dotted field path and a yaml value, e.g. `--set pso.w_u=0.01` or `--set cases.1.gains=[0.1, 0.1, 0.1]`"
    );
    let rendered = ConfigErrors(errors.clone()).to_string();
    assert!(
        rendered.contains("error: --set pso.uper=1: pso.uper: unknown field `uper`\n  help: did you mean `upper`?"),
        "{rendered}"
    );
}

/// The resolved experiment is an experiment file: read back, it is the same
/// experiment, and its hash is the run's identity.
#[test]
fn the_resolved_experiment_reads_back_to_the_same_experiment() {
    for overrides in [
        &[][..],
        &["pso.w_u=0.01", "trials=80", "pso.topology=lbest"],
        &[
            "integrator={method: dopri5, relative_tolerance: 1e-10}",
            "uncertainty.payload={mass: 0.5, position: [0.3, 0, 0]}",
            "learning={law: pd, proportional: 0.2}",
            "error_bound=[0.01, 0.02, 0.03]",
        ],
    ] {
        let e = parse(PAPER, overrides).unwrap();
        let text = serde_json::to_string_pretty(&e.resolved()).unwrap();
        let back =
            Experiment::parse(&text, Path::new("exp.yaml"), "other", &[], &robots()).unwrap();
        // only where it was read from and written to are not part of it
        let same = Experiment {
            source: e.source.clone(),
            output: e.output.clone(),
            ..back.clone()
        };
        assert_eq!(same, e, "{overrides:?}");
        assert_eq!(back.resolved_sha256(), e.resolved_sha256());
    }
    let paper = parse(PAPER, &[]).unwrap();
    let sha = paper.resolved_sha256();
    assert_eq!(sha.len(), 64);
    // the same experiment written otherwise has the same identity ...
    let same = parse(PAPER, &["feedback.kp=10", "output=elsewhere"]).unwrap();
    assert_eq!(same.resolved_sha256(), sha);
    // ... and every change of what runs is another
    for set in [
        "seed=2",
        "trials=49",
        "pso.w_u=0.0011",
        "cases.1.gains.2=0.07",
        "name=p",
    ] {
        assert_ne!(
            parse(PAPER, &[set]).unwrap().resolved_sha256(),
            sha,
            "{set}"
        );
    }
    let folder = parse(PAPER, &["trials=80"]).unwrap().overridden_output();
    let hash = &parse(PAPER, &["trials=80"]).unwrap().resolved_sha256()[..8];
    assert_eq!(folder, PathBuf::from(format!("results/paper+{hash}")));
}

/// experiments/README.md names the folder of `paper.yaml --set trials=80`: it must be
/// the one a run uses (a new field of the resolved experiment changes it).
#[test]
fn the_run_folder_named_in_the_readme_is_the_one_a_run_uses() {
    let readme = include_str!("../../../experiments/README.md");
    let folder = parse(PAPER, &["trials=80"]).unwrap().overridden_output();
    assert_eq!(folder, PathBuf::from("results/paper+7753313e"));
    assert!(readme.contains("results go to results/paper+7753313e: "));
}

/// `uncertainty.set` and `certificates`: read, resolved and read back, and every bad
/// input a clear error naming the field.
#[test]
fn the_uncertainty_set_is_read_and_checked() {
    use crate::certification::{CertificateMode, MassScaleRanges, ScaleRange, SetSampling};
    let e = parse(
        PAPER,
        &["uncertainty.set={mass_scale: [1.0, 1.3], samples: 64}"],
    )
    .unwrap();
    let set = e.uncertainty_set.clone().unwrap();
    let range = |low, high| ScaleRange { low, high };
    assert_eq!(set.mass_scale, MassScaleRanges::Shared(range(1.0, 1.3)));
    assert_eq!(set.sampling, SetSampling::Random { samples: 64 });
    assert_eq!(e.uncertainty.mass_scale, vec![1.15; 3]);
    assert_eq!(e.certificates, CertificateMode::Auto);
    let e = parse(
        PAPER,
        &[
            "uncertainty.set={mass_scale: [[1, 1.2], [0.9, 1], [1.1, 1.1]], grid: 3}",
            "certificates=off",
        ],
    )
    .unwrap();
    let set = e.uncertainty_set.clone().unwrap();
    assert_eq!(
        set.mass_scale,
        MassScaleRanges::PerLink(vec![range(1.0, 1.2), range(0.9, 1.0), range(1.1, 1.1)])
    );
    assert_eq!(set.sampling, SetSampling::Grid { points: 3 });
    assert_eq!(set.plant_count(), 9);
    assert_eq!(set.plants(3, 1)[1], vec![1.0, 0.95, 1.1]);
    assert_eq!(e.certificates, CertificateMode::Off);
    // the resolved experiment holds both and reads back to the same experiment
    let text = serde_json::to_string(&e.resolved()).unwrap();
    let back = Experiment::parse(&text, Path::new("exp.yaml"), "other", &[], &robots()).unwrap();
    assert_eq!(back.uncertainty_set, e.uncertainty_set);
    assert_eq!(back.certificates, CertificateMode::Off);
    assert_eq!(back.resolved_sha256(), e.resolved_sha256());
    assert_ne!(
        e.resolved_sha256(),
        parse(PAPER, &[]).unwrap().resolved_sha256()
    );
    // a grid by default: 5 points per range
    let e = parse(PAPER, &["uncertainty.set={mass_scale: [1, 2]}"]).unwrap();
    assert_eq!(
        e.uncertainty_set.unwrap().plants(3, 1),
        [1.0, 1.25, 1.5, 1.75, 2.0].map(|s| vec![s; 3])
    );
    let rendered = |set: &str| -> Vec<String> {
        let errors = parse(PAPER, &[set]).unwrap_err().0;
        errors.iter().map(ToString::to_string).collect()
    };
    let cases: [(&str, &[&str]); 7] = [
        (
            "uncertainty.set={mass_scale: [1.3, 1.0], samples: 0}",
            &[
                "uncertainty.set.mass_scale: the range is inverted: low 1.3 is above high 1\n  help: write the range as [low, high]: [1, 1.3]",
                "uncertainty.set.samples: expected a whole number >= 1, found the number `0`\n  help: `uncertainty.set.samples` is the number of plants drawn from the ranges (seeded), a whole number >= 1",
            ],
        ),
        (
            "uncertainty.set={mass_scale: []}",
            &["uncertainty.set.mass_scale: expected a range [low, high] of two mass factors, found a list of 0 items\n  help: `uncertainty.set.mass_scale` is a range `[low, high]` of mass factors for all links, or one range per link"],
        ),
        (
            "uncertainty.set={mass_scale: [[1, 1.2], [1, 1.2]]}",
            &["uncertainty.set.mass_scale: expected 3 ranges (one per link), found 2\n  help: the robot has 3 links: give 3 ranges [low, high], or one range for all links"],
        ),
        (
            "uncertainty.set={mass_scale: [[1, 2], [1, 2], [1, 2]], grid: 11}",
            &["uncertainty.set: the grid has 1331 plants, above the limit 1024\n  help: give fewer `grid` points, a shared range instead of one per link, or draw `samples` plants"],
        ),
        (
            "uncertainty.set={mass_scale: [0, 1], samples: 2000, grid: 3}",
            &[
                "uncertainty.set.mass_scale.0: expected a positive mass factor, found 0\n  help: `uncertainty.set.mass_scale` is a range `[low, high]` of mass factors for all links, or one range per link",
                "uncertainty.set.grid: `grid` applies to a gridded set; with `samples` the plants are drawn\n  help: `uncertainty.set.grid` is the points per range of a gridded set (without `samples`), a whole number >= 2 (default 5)",
                "uncertainty.set.samples: 2000 is above the limit 1024 of this field\n  help: give a whole number from 1 to 1024",
            ],
        ),
        (
            "uncertainty.set={samples: 4}",
            &["uncertainty.set: missing field `mass_scale`"],
        ),
        (
            "certificates=maybe",
            &["certificates: unknown value `maybe`, expected one of `auto`, `off`\n  help: give one of `auto`, `off`"],
        ),
    ];
    for (set, expected) in cases {
        let found = rendered(set);
        eprintln!("{set}:\n{}", found.join("\n"));
        for e in expected {
            let e = format!("error: --set {set}: {e}");
            assert!(
                found.iter().any(|f| f.starts_with(&e)),
                "missing {e:?} in {found:#?}"
            );
        }
    }
}
