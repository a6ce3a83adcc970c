//! The viewer layout sent with every recording (issue 4, item 3), built with the
//! Rust blueprint API of `re_sdk` 0.36 (`rerun::blueprint`).
//!
//! Rerun plots time series against the *active* timeline, one for the whole
//! viewer (views cannot choose their own yet, rerun issue #6828). The layout
//! therefore opens on the `trial` timeline, where the convergence, gain, cost
//! and swarm views read; the within-trial views (errors, trajectories, torques
//! of the last trial) and the arm's animation read on the `time` timeline, one
//! click away in the time panel.

use super::paths;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};

/// One case as the layout needs it.
#[derive(Clone, Debug)]
pub struct CaseLayout {
    pub name: String,
    pub has_swarm: bool,
}

fn series_view(
    title: &str,
    cases: &[CaseLayout],
    leaf: impl Fn(&str) -> Vec<String>,
) -> ContainerLike {
    let contents: Vec<String> = cases.iter().flat_map(|c| leaf(&c.name)).collect();
    TimeSeriesView::new(title).with_contents(contents).into()
}

/// The layout for the given cases.
pub fn layout(cases: &[CaseLayout]) -> Blueprint {
    let arm_contents: Vec<String> = cases
        .iter()
        .map(|c| format!("{}/**", paths::arm(&c.name)))
        .collect();
    let arm: ContainerLike = Spatial3DView::new(
        "arm of each case: desired end-effector path white, actual orange (timeline time animates the last trial)",
    )
    .with_origin("/")
    .with_contents(arm_contents)
    .into();

    let swarms: Vec<ContainerLike> = cases
        .iter()
        .filter(|c| c.has_swarm)
        .map(|c| {
            Spatial3DView::new(format!(
                "{}: PSO swarm in gain space (M1, M2, M3), yellow = low cost, red = global best path",
                c.name
            ))
            .with_origin(paths::swarm(&c.name))
            .into()
        })
        .collect();

    let mut left = vec![arm];
    if !swarms.is_empty() {
        left.push(Tabs::new(swarms).into());
    }
    let left = Vertical::new(left).with_row_shares([0.55, 0.45]);

    let mut convergence: Vec<String> = cases
        .iter()
        .map(|c| paths::metric(&c.name, "max_abs_error"))
        .collect();
    convergence.push(paths::ERROR_BOUND.to_string());
    let convergence: ContainerLike = TimeSeriesView::new(
        "max |e_i| per trial, both cases (strong: first case, pale: second; red: error bound)",
    )
    .with_contents(convergence)
    .into();

    let metrics = Horizontal::new([
        series_view("learning gains M_i", cases, |c| {
            vec![paths::metric(c, "gains")]
        }),
        series_view("cost J", cases, |c| vec![paths::metric(c, "cost")]),
        series_view("RMS error per joint", cases, |c| {
            vec![paths::metric(c, "rms_error")]
        }),
    ]);

    let last = |title: &str, signals: &[&str]| {
        series_view(title, cases, |c| {
            signals
                .iter()
                .map(|s| paths::last_trial_signal(c, s))
                .collect()
        })
    };
    let chart_contents: Vec<String> = cases
        .iter()
        .map(|c| format!("{}/**", paths::error_chart(&c.name)))
        .collect();
    let error_chart: ContainerLike = Spatial2DView::new(
        "position errors of the trial at the cursor, both cases (scrub the trial timeline)",
    )
    .with_origin("/")
    .with_contents(chart_contents)
    .into();
    let trial_views = Tabs::new([
        error_chart,
        last("position errors e, last trial (timeline time)", &["e"]),
        {
            // The desired motion is the same in every case: drawn once.
            let mut contents: Vec<String> = cases
                .iter()
                .take(1)
                .map(|c| paths::last_trial_signal(&c.name, "q_desired"))
                .collect();
            contents.extend(cases.iter().map(|c| paths::last_trial_signal(&c.name, "q")));
            TimeSeriesView::new("joint positions desired vs actual, last trial (timeline time)")
                .with_contents(contents)
                .into()
        },
        last("velocity errors ed, last trial (timeline time)", &["ed"]),
        last(
            "command u and learning feed-forward u_ff, last trial (timeline time)",
            &["u", "u_ff"],
        ),
        last("joint torques, last trial (timeline time)", &["torque"]),
        TextDocumentView::new("experiment file")
            .with_origin(paths::EXPERIMENT)
            .into(),
        TextDocumentView::new("robot file")
            .with_origin(paths::ROBOTS)
            .into(),
    ]);

    let right = Vertical::new([convergence, metrics.into(), trial_views.into()])
        .with_row_shares([0.42, 0.24, 0.34]);

    Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([0.4, 0.6]))
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(super::TRIAL_TIMELINE)
                .with_play_state(PlayState::Following),
        )
}
