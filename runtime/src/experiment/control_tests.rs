//! `control.inner` and `learning.injection` (docs/method.md §3.12) in experiment files.

use super::*;
use crate::control::{ControlStructure, Injection, InnerLoop};

const PAPER: &str = include_str!("../../../experiments/paper.yaml");

fn robots() -> Vec<AvailableRobot<'static>> {
    vec![AvailableRobot {
        name: "paper_arm",
        dof: 3,
        joints: &[],
    }]
}

fn parse(text: &str, overrides: &[&str]) -> Result<Experiment, ConfigErrors> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::parse(text, Path::new("exp.yaml"), "exp", &overrides, &robots())
}

fn structure(overrides: &[&str]) -> ControlStructure {
    parse(PAPER, overrides).unwrap().control
}

fn errors(text: &str, overrides: &[&str]) -> Vec<(String, Option<String>)> {
    parse(text, overrides)
        .unwrap_err()
        .0
        .iter()
        .map(|d| (d.headline(), d.help.clone()))
        .collect()
}

#[test]
fn the_papers_controller_is_the_default() {
    assert_eq!(
        structure(&[]),
        ControlStructure {
            inner: InnerLoop::FeedbackLinearisation,
            injection: Injection::Acceleration
        }
    );
}

#[test]
fn inner_loop_and_injection_are_read_and_the_injection_defaults_by_loop() {
    let torque = |inner| ControlStructure {
        inner,
        injection: Injection::Torque,
    };
    assert_eq!(
        structure(&["learning.injection=torque"]),
        torque(InnerLoop::FeedbackLinearisation)
    );
    assert_eq!(
        structure(&["control.inner=pd_gravity"]),
        torque(InnerLoop::PdGravity)
    );
    assert_eq!(
        structure(&["control={inner: pd}", "learning.injection=torque"]),
        torque(InnerLoop::Pd)
    );
    assert_eq!(
        structure(&[
            "control.inner=feedback_linearisation",
            "learning.injection=acceleration"
        ]),
        ControlStructure::default()
    );
    // an empty value stands for the default
    let text = PAPER.replace("  law: sign_d", "  law: sign_d\n  injection:");
    assert_eq!(
        parse(&text, &[]).unwrap().control,
        ControlStructure::default()
    );
}

#[test]
fn acceleration_injection_into_a_pd_loop_is_refused_where_it_is_written() {
    let text = PAPER.replace(
        "  law: sign_d             # uff^k = uff^{k-1} + M^k sgn(ed^{k-1})",
        "  law: sign_d\n  injection: acceleration\ncontrol: { inner: pd }",
    );
    let e = errors(&text, &[]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(
        e[0].0,
        "exp.yaml:22:14: learning.injection: `acceleration` injection needs `control.inner: feedback_linearisation`; the `pd` inner loop takes a torque"
    );
    assert!(e[0]
        .1
        .as_deref()
        .unwrap()
        .starts_with("use `learning.injection: torque`"));
}

#[test]
fn unknown_values_and_fields_name_the_choices() {
    let e = errors(PAPER, &["control.inner=computed_torque"]);
    assert_eq!(
        e[0].0,
        "--set control.inner=computed_torque: control.inner: unknown value `computed_torque`, expected one of `feedback_linearisation`, `pd_gravity`, `pd`"
    );
    let e = errors(PAPER, &["learning.injection=force"]);
    assert_eq!(
        e[0].0,
        "--set learning.injection=force: learning.injection: unknown value `force`, expected one of `acceleration`, `torque`"
    );
    let e = errors(PAPER, &["control.iner=pd"]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(
        e[0].0,
        "--set control.iner=pd: control.iner: unknown field `iner`"
    );
    assert!(e[0].1.as_deref().unwrap().contains("did you mean `inner`?"));
    let e = errors(PAPER, &["control=pd"]);
    assert!(
        e[0].0
            .contains("control: expected the controller (a mapping)"),
        "{e:?}"
    );
}
