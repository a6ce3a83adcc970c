//! The viewer layout sent with every recording, built with the
//! Rust blueprint API of `re_sdk` 0.36 (`rerun::blueprint`).
//!
//! Rerun plots time series against the *active* timeline, one for the whole
//! viewer (views cannot choose their own yet, rerun issue #6828). The layout
//! therefore opens on the `trial` timeline, where the convergence, gain, cost
//! and swarm views read; the within-trial views (errors, trajectories, torques
//! of the last trial) and the arm's animation read on the `time` timeline, one
//! click away in the time panel.
//!
//! The Rust API cannot set a view's properties (a time series' axis range and legend
//! corner, a 2D view's bounds, a 3D view's eye) in 0.36: [`send`] therefore renders
//! the blueprint through an in-memory stream, adds those property rows to the same
//! blueprint store — at `view/<id>/ScalarAxis`, `view/<id>/PlotLegend`,
//! `view/<id>/VisualBounds2D` and `view/<id>/EyeControls3D`, where the other SDKs put
//! them — and sends the whole to the recording.

use super::paths;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{LogMsg, StoreKind};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    EyeControls3D, PlotLegend, ScalarAxis, VisualBounds2D,
};
use rerun::external::re_sdk_types::blueprint::components::Corner2D;
use rerun::external::re_sdk_types::datatypes::Range2D;
use rerun::log::{Chunk, RowId};
use rerun::{AsComponents, RecordingStream, RecordingStreamBuilder, TimePoint, Timeline};

/// A blueprint with view properties the Rust API cannot set.
pub struct Layout {
    /// The containers and views.
    pub blueprint: Blueprint,
    /// Blueprint entity path and the property archetype's components.
    pub properties: Vec<(String, Vec<rerun::SerializedComponentBatch>)>,
}

fn view_path(view: &ContainerLike) -> Option<String> {
    match view {
        ContainerLike::View(v) => Some(v.blueprint_path().to_string()),
        _ => None,
    }
}

/// Sends `layout` to `rec` as its active and default blueprint.
pub fn send(rec: &RecordingStream, layout: Layout) -> Result<(), super::RecordingError> {
    let application_id = rec
        .store_info()
        .map(|info| info.application_id().clone())
        .unwrap_or_else(|| "rodilc".into());
    let (memory, storage) = RecordingStreamBuilder::new(application_id).memory()?;
    layout.blueprint.send(
        &memory,
        rerun::blueprint::BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    memory
        .flush_blocking()
        .map_err(|e| super::RecordingError::Flush(e.to_string()))?;
    let mut messages = Vec::new();
    let mut activation = None;
    for msg in storage.take() {
        match msg {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            msg if msg.store_id().kind() == StoreKind::Blueprint => messages.push(msg),
            _ => {} // the memory stream's own recording
        }
    }
    let Some(activation) = activation else {
        return Err(super::RecordingError::Flush(
            "the blueprint was not rendered".into(),
        ));
    };
    let point = TimePoint::from([(Timeline::new_sequence("blueprint"), 0)]);
    for (path, batches) in layout.properties {
        let chunk = Chunk::builder(path)
            .with_serialized_batches(RowId::new(), point.clone(), batches)
            .build()?;
        messages.push(LogMsg::ArrowMsg(
            activation.blueprint_id.clone(),
            chunk.to_arrow_msg()?,
        ));
    }
    rec.send_blueprint(messages, activation);
    Ok(())
}

/// Where a 3D view's camera starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    /// The camera's position (the view's frame: m for the arm, gains for the swarm).
    pub position: [f32; 3],
    /// The point the camera looks at.
    pub look_target: [f32; 3],
}

/// A camera seeing arms of reach `reach` standing at `x = 0, spacing, 2 spacing, …`
/// (`cases` of them) from the front (-y), a little from above.
pub fn arm_eye(cases: usize, spacing: f64, reach: f64) -> Eye {
    let span = spacing * cases.saturating_sub(1) as f64;
    let centre = [span / 2.0, 0.3 * reach, 0.45 * reach];
    let distance = 0.8 * (span + 2.0 * reach);
    let f = |v: f64| v as f32;
    Eye {
        position: [
            f(centre[0] + 0.25 * distance),
            f(centre[1] - distance),
            f(centre[2] + 0.55 * distance),
        ],
        look_target: centre.map(f),
    }
}

/// A camera seeing the PSO search box from `lower` to `upper` (its gain dimensions as
/// x, y, z) from the front left and above, so that the first gain axis runs to the right,
/// the second to the left into the view and the third up: their tips, where their labels
/// are, are far apart on screen.
pub fn swarm_eye(lower: [f32; 3], upper: [f32; 3]) -> Eye {
    let size: [f32; 3] = std::array::from_fn(|d| upper[d] - lower[d]);
    let diagonal = size.iter().map(|s| s * s).sum::<f32>().sqrt().max(1e-6);
    let target = [
        lower[0] + 0.45 * size[0],
        lower[1] + 0.5 * size[1],
        lower[2] + 0.6 * size[2],
    ];
    let distance = 1.05 * diagonal;
    Eye {
        position: [
            target[0] - 0.7 * distance,
            target[1] - 0.7 * distance,
            target[2] + 0.45 * distance,
        ],
        look_target: target,
    }
}

/// The property row that starts the camera of the view at `path` at `eye`, z up.
fn eye_property(path: &str, eye: Eye) -> (String, Vec<rerun::SerializedComponentBatch>) {
    (
        format!("{path}/EyeControls3D"),
        EyeControls3D::new()
            .with_position(eye.position)
            .with_look_target(eye.look_target)
            .with_eye_up([0.0f32, 0.0, 1.0])
            .as_serialized_batches(),
    )
}

/// One case as the layout needs it.
#[derive(Clone, Debug)]
pub struct CaseLayout {
    /// The case's name (the first segment of its entity paths).
    pub name: String,
    /// Whether the case's gains are PSO-tuned (it has swarm views).
    pub has_swarm: bool,
    /// Joints (and gain dimensions): the swarm is shown three dimensions per view.
    pub dof: usize,
    /// The lowest and highest `log10 J` of the case's trials, once the case has finished
    /// (the cost view's axis then spans them, see [`log10_cost_axis`]).
    pub log10_cost_range: Option<[f64; 2]>,
    /// Two corners of the case's error chart with its labels
    /// ([`crate::plot2d::chart_extent`]): the chart view's bounds are their union.
    pub error_chart_extent: [[f32; 2]; 2],
    /// Per swarm view (three gain dimensions each), the search box's lower and upper
    /// corner; empty without a swarm.
    pub swarm_boxes: Vec<[[f32; 3]; 2]>,
}

/// The vertical axis of a `log10 J` view whose series span `lo ..= hi`: widened to whole
/// steps of a power of ten (the plot's grid lines), one to six of them over a span of at
/// least 0.1, so that at least two ticks show and they are far enough apart to be
/// labelled (a cost that changes by a few percent would otherwise leave one labelled tick
/// in view), with 5 % room above and below.
pub fn log10_cost_axis(lo: f64, hi: f64) -> [f64; 2] {
    let span = (hi - lo).max(0.1);
    let mut step = 10f64.powf(span.log10().floor());
    if span / step > 5.0 {
        step *= 10.0;
    }
    let low = (lo / step).floor() * step;
    let high = (hi / step).ceil() * step;
    let pad = 0.05 * (high - low);
    [low - pad, high + pad]
}

/// Blueprint paths of the time-series views made so far (their legends go to the
/// top right, where the decaying curves leave room).
type LegendPaths = std::cell::RefCell<Vec<String>>;

fn with_legend(view: ContainerLike, legends: &LegendPaths) -> ContainerLike {
    if let Some(path) = view_path(&view) {
        legends.borrow_mut().push(path);
    }
    view
}

/// Legend entries a time-series view of the layout shows in full (about a dozen lines
/// at 1600 x 900; the metric row's views are the smallest): with more series, each case
/// gets its own view.
pub const LEGEND_ENTRIES: usize = 7;

/// Whether each case gets its own time-series views: the cases' joints together would
/// not fit one legend ([`LEGEND_ENTRIES`]).
pub fn views_per_case(cases: &[CaseLayout]) -> bool {
    cases.iter().map(|c| c.dof).sum::<usize>() > LEGEND_ENTRIES
}

/// The cases each time-series view shows: all in one, or one each when
/// [`views_per_case`].
fn view_groups(cases: &[CaseLayout]) -> Vec<Vec<&CaseLayout>> {
    if views_per_case(cases) {
        cases.iter().map(|c| vec![c]).collect()
    } else {
        vec![cases.iter().collect()]
    }
}

/// Time-series views of `leaf`'s entities, one per [`view_groups`] group (titled
/// `<case>: title` when each case has its own).
fn series_views(
    title: &str,
    cases: &[CaseLayout],
    leaf: impl Fn(&CaseLayout) -> Vec<String>,
    legends: &LegendPaths,
) -> Vec<ContainerLike> {
    let split = views_per_case(cases);
    view_groups(cases)
        .into_iter()
        .map(|group| {
            let title = match group.first() {
                Some(case) if split => format!("{}: {title}", case.name),
                _ => title.to_string(),
            };
            let contents: Vec<String> = group.into_iter().flat_map(&leaf).collect();
            with_legend(
                TimeSeriesView::new(title).with_contents(contents).into(),
                legends,
            )
        })
        .collect()
}

/// Views as one container: the view, or the views as tabs.
fn one_container(mut views: Vec<ContainerLike>) -> ContainerLike {
    if views.len() == 1 {
        views.remove(0)
    } else {
        Tabs::new(views).into()
    }
}

/// [`series_views`] as one container.
fn series_view(
    title: &str,
    cases: &[CaseLayout],
    leaf: impl Fn(&CaseLayout) -> Vec<String>,
    legends: &LegendPaths,
) -> ContainerLike {
    one_container(series_views(title, cases, leaf, legends))
}

/// The `log10 J` views, each with its axis over its cases' costs ([`log10_cost_axis`])
/// once every one of them has finished.
fn cost_views(
    cases: &[CaseLayout],
    legends: &LegendPaths,
    properties: &mut Vec<(String, Vec<rerun::SerializedComponentBatch>)>,
) -> ContainerLike {
    let views = series_views(
        "log10 of the cost J",
        cases,
        |c| vec![paths::metric(&c.name, "log10_cost")],
        legends,
    );
    for (view, group) in views.iter().zip(view_groups(cases)) {
        let ranges: Option<Vec<[f64; 2]>> = group.iter().map(|c| c.log10_cost_range).collect();
        let Some((path, ranges)) = view_path(view).zip(ranges) else {
            continue;
        };
        let lo = ranges.iter().map(|r| r[0]).fold(f64::INFINITY, f64::min);
        let hi = ranges
            .iter()
            .map(|r| r[1])
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() {
            let [low, high] = log10_cost_axis(lo, hi);
            properties.push((
                format!("{path}/ScalarAxis"),
                ScalarAxis::new()
                    .with_range(rerun::components::Range1D::new(low, high))
                    .as_serialized_batches(),
            ));
        }
    }
    one_container(views)
}

/// The error chart view's bounds: the union of the cases' chart extents, so that the
/// charts fill the view (the viewer's own fit left a margin of about 40 %, in which the
/// labels, fixed in pixels, crowded the shrunken charts).
fn error_chart_bounds(cases: &[CaseLayout]) -> Option<Vec<rerun::SerializedComponentBatch>> {
    let mut corners = cases.iter().flat_map(|c| c.error_chart_extent);
    let first = corners.next()?;
    let (lo, hi) = corners.fold((first, first), |(lo, hi), p| {
        (
            [lo[0].min(p[0]), lo[1].min(p[1])],
            [hi[0].max(p[0]), hi[1].max(p[1])],
        )
    });
    let range = Range2D {
        x_range: [f64::from(lo[0]), f64::from(hi[0])].into(),
        y_range: [f64::from(lo[1]), f64::from(hi[1])].into(),
    };
    Some(VisualBounds2D::new(range).as_serialized_batches())
}

/// The layout for the given cases; the convergence plot's vertical axis shows
/// `0 ..= 4 error_bound` (zoom out for the first trials).
pub fn layout(cases: &[CaseLayout], error_bound: f64, arm_eye: Option<Eye>) -> Layout {
    let mut properties = Vec::new();
    let legends = LegendPaths::default();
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
    if let (Some(path), Some(eye)) = (view_path(&arm), arm_eye) {
        properties.push(eye_property(&path, eye));
    }

    let swarms: Vec<ContainerLike> = cases
        .iter()
        .filter(|c| c.has_swarm)
        .flat_map(|c| {
            (0..paths::swarm_groups(c.dof)).map(move |group| {
                let dims: Vec<String> = (3 * group..(3 * group + 3).min(c.dof.max(1)))
                    .map(|d| format!("M{}", d + 1))
                    .collect();
                ContainerLike::from(
                    Spatial3DView::new(format!(
                        "{}: PSO swarm in gain space ({}), cost yellow (low) to purple (high), grey pruned or diverged, red = global best path",
                        c.name,
                        dims.join(", ")
                    ))
                    .with_origin(paths::swarm_group(&c.name, group)),
                )
            })
        })
        .collect();
    let boxes = cases
        .iter()
        .filter(|c| c.has_swarm)
        .flat_map(|c| &c.swarm_boxes);
    for (view, [lower, upper]) in swarms.iter().zip(boxes) {
        if let Some(path) = view_path(view) {
            properties.push(eye_property(&path, swarm_eye(*lower, *upper)));
        }
    }

    let mut left = vec![arm];
    if !swarms.is_empty() {
        left.push(Tabs::new(swarms).into());
    }
    let left = Vertical::new(left).with_row_shares([0.55, 0.45]);

    // The convergence view: the cases side by side when each has its own.
    let convergence = series_views(
        "max |e_i| per trial (red: bound; diamond: first converged trial; pale: second case)",
        cases,
        |c| {
            vec![
                paths::metric(&c.name, "max_abs_error"),
                paths::metric(&c.name, "first_converged"),
                paths::ERROR_BOUND.to_string(),
            ]
        },
        &legends,
    );
    if error_bound.is_finite() && error_bound > 0.0 {
        for path in convergence.iter().filter_map(view_path) {
            properties.push((
                format!("{path}/ScalarAxis"),
                ScalarAxis::new()
                    .with_range(rerun::components::Range1D::new(0.0, 4.0 * error_bound))
                    .as_serialized_batches(),
            ));
        }
    }
    let convergence: ContainerLike = if convergence.len() == 1 {
        one_container(convergence)
    } else {
        Horizontal::new(convergence).into()
    };

    let metrics = Horizontal::new([
        series_view(
            "learning gains M_i",
            cases,
            |c| vec![paths::metric(&c.name, "gains")],
            &legends,
        ),
        cost_views(cases, &legends, &mut properties),
        series_view(
            "RMS error per joint",
            cases,
            |c| vec![paths::metric(&c.name, "rms_error")],
            &legends,
        ),
    ]);

    let default_legends = LegendPaths::default();
    let last = |title: &str, signals: &[&str]| {
        series_views(
            title,
            cases,
            |c| {
                signals
                    .iter()
                    .map(|s| paths::last_trial_signal(&c.name, s))
                    .collect()
            },
            &default_legends,
        )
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
    if let (Some(path), Some(bounds)) = (view_path(&error_chart), error_chart_bounds(cases)) {
        properties.push((format!("{path}/VisualBounds2D"), bounds));
    }
    let split = views_per_case(cases);
    let mut trial_views = vec![error_chart];
    trial_views.extend(last(
        "position errors e, last trial (timeline time)",
        &["e"],
    ));
    trial_views.extend(series_views(
        "joint positions desired vs actual, last trial (timeline time)",
        cases,
        |c| {
            // The desired motion is the same in every case: drawn once (with the
            // first case) when the cases share a view.
            let first = cases.first().map(|f| f.name == c.name).unwrap_or(false);
            let mut contents = Vec::new();
            if split || first {
                contents.push(paths::last_trial_signal(&c.name, "q_desired"));
            }
            contents.push(paths::last_trial_signal(&c.name, "q"));
            contents
        },
        &default_legends,
    ));
    trial_views.extend(last(
        "velocity errors ed, last trial (timeline time)",
        &["ed"],
    ));
    trial_views.extend(last(
        "command u and learning feed-forward u_ff, last trial (timeline time)",
        &["u", "u_ff"],
    ));
    trial_views.extend(last(
        "joint torques, last trial (timeline time)",
        &["torque"],
    ));
    trial_views.push(
        TextDocumentView::new("experiment file")
            .with_origin(paths::EXPERIMENT)
            .into(),
    );
    trial_views.push(
        TextDocumentView::new("robot file")
            .with_origin(paths::ROBOTS)
            .into(),
    );
    let trial_views = Tabs::new(trial_views);

    // The metric row's views are the smallest: height for six legend lines (two cases of
    // three joints, or one case of six when each has its own views).
    let shares = if split {
        [0.33, 0.31, 0.36]
    } else {
        [0.38, 0.30, 0.32]
    };
    let right =
        Vertical::new([convergence, metrics.into(), trial_views.into()]).with_row_shares(shares);

    let blueprint =
        Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([0.4, 0.6]))
            .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
            .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
            .with_time_panel(
                TimePanel::new()
                    .with_state(PanelState::Collapsed)
                    .with_timeline(super::TRIAL_TIMELINE)
                    .with_play_state(PlayState::Following),
            );
    for path in legends.into_inner() {
        properties.push((
            format!("{path}/PlotLegend"),
            PlotLegend::new()
                .with_corner(Corner2D::RightTop)
                .as_serialized_batches(),
        ));
    }
    Layout {
        blueprint,
        properties,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cases(dof: usize) -> Vec<CaseLayout> {
        ["pso", "constant"]
            .map(|name| CaseLayout {
                name: name.into(),
                has_swarm: name == "pso",
                dof,
                log10_cost_range: None,
                error_chart_extent: crate::plot2d::chart_extent(0, dof, &["rad"; 3], &[0.008; 3]),
                swarm_boxes: Vec::new(),
            })
            .to_vec()
    }

    fn count(layout: &Layout, suffix: &str) -> usize {
        layout
            .properties
            .iter()
            .filter(|(path, _)| path.ends_with(suffix))
            .count()
    }

    /// Two three-joint cases share each view (6 legend entries fit); two six-joint cases
    /// (12) get a view each: two convergence views with the axis range, and twice the
    /// top-right legends (convergence, gains, log10 J, RMS).
    #[test]
    fn cases_whose_legends_do_not_fit_one_view_get_a_view_each() {
        assert!(!views_per_case(&cases(3)));
        assert!(views_per_case(&cases(6)));
        let shared = layout(&cases(3), 0.008, None);
        assert_eq!(count(&shared, "/ScalarAxis"), 1);
        assert_eq!(count(&shared, "/PlotLegend"), 4);
        let split = layout(&cases(6), 0.008, None);
        assert_eq!(count(&split, "/ScalarAxis"), 2);
        assert_eq!(count(&split, "/PlotLegend"), 8);
    }

    /// The error chart view is bounded by the union of the cases' chart extents: the
    /// left case's left edge to the right case's right edge, the taller legend's bottom.
    #[test]
    fn the_error_charts_fill_their_view() {
        use crate::plot2d::chart_extent;
        let mut both = cases(3);
        both[0].error_chart_extent = chart_extent(0, 3, &["rad"; 3], &[0.008; 3]);
        // twelve joints: two legend rows, the lower bottom
        both[1].error_chart_extent = chart_extent(1, 12, &["rad"; 12], &[0.008; 12]);
        let layout = layout(&both, 0.008, None);
        let bounds: Vec<_> = layout
            .properties
            .iter()
            .filter(|(path, _)| path.ends_with("/VisualBounds2D"))
            .collect();
        assert_eq!(bounds.len(), 1);
        let (lo, hi) = (both[0].error_chart_extent[0], both[1].error_chart_extent[1]);
        assert!(hi[1] > both[0].error_chart_extent[1][1]);
        let want = VisualBounds2D::new(Range2D {
            x_range: [f64::from(lo[0]), f64::from(hi[0])].into(),
            y_range: [f64::from(lo[1]), f64::from(hi[1])].into(),
        })
        .as_serialized_batches();
        assert_eq!(
            format!("{:?}", bounds[0].1),
            format!("{want:?}"),
            "the union of the extents"
        );
    }

    /// The swarm camera, for the paper's search box: seen through it, the first gain
    /// axis runs right, the second left and the third up from the box's corner, and the
    /// tips of the second and third (labelled there) are far apart on screen; every
    /// swarm view starts at it.
    #[test]
    fn the_swarm_camera_sets_the_gain_axes_apart() {
        let (lower, upper) = ([0.0f32; 3], [1.0f32, 0.5, 0.3]);
        let eye = swarm_eye(lower, upper);
        let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let cross = |a: [f32; 3], b: [f32; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let forward = sub(eye.look_target, eye.position);
        let right = cross(forward, [0.0, 0.0, 1.0]);
        let up = cross(right, forward);
        // perspective projection onto the image plane, in units of the view's half-size
        let project = |p: [f32; 3]| {
            let v = sub(p, eye.position);
            let depth = dot(v, forward) / dot(forward, forward).sqrt();
            [
                dot(v, right) / dot(right, right).sqrt() / depth,
                dot(v, up) / dot(up, up).sqrt() / depth,
            ]
        };
        let origin = project(lower);
        let tips = [0, 1, 2].map(|d| {
            let mut p = lower;
            p[d] = 1.12 * upper[d];
            project(p)
        });
        assert!(tips[0][0] > origin[0], "M1 runs right: {tips:?}");
        assert!(tips[1][0] < origin[0], "M2 runs left: {tips:?}");
        assert!(tips[2][1] > origin[1], "M3 runs up: {tips:?}");
        let apart =
            |a: [f32; 2], b: [f32; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        assert!(apart(tips[1], tips[2]) > 0.15, "{tips:?}");
        let mut six = cases(6);
        six[0].swarm_boxes = vec![[lower, upper], [lower, [0.3, 0.3, 0.3]]];
        assert_eq!(count(&layout(&six, 0.008, None), "/EyeControls3D"), 2);
    }

    /// The cost axis: whole steps of a power of ten around the costs, two labelled
    /// ticks at least (the PUMA's `log10 J` from -1.16 to -1.0 had one, at -1.1).
    #[test]
    fn the_cost_axis_spans_whole_ticks_around_the_costs() {
        let close =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        // step 0.1: -1.2 ..= -1.0, 5 % room
        assert!(close(log10_cost_axis(-1.16, -1.0), [-1.21, -0.99]));
        // step 1: -6 ..= -1
        assert!(close(log10_cost_axis(-5.3, -1.2), [-6.25, -0.75]));
        // eight decades: steps of 10, -10 ..= 0 (eight ticks of 1 would crowd the view)
        assert!(close(log10_cost_axis(-9.0, -1.0), [-10.5, 0.5]));
        // a cost that stays put: a span of 0.1 at least
        let [lo, hi] = log10_cost_axis(-2.05, -2.05);
        assert!(lo < -2.05 && hi > -2.05 && hi - lo >= 0.1, "{lo} {hi}");
        // finished cases set the range of their view, an unfinished one leaves it free
        let mut both = cases(3);
        assert_eq!(count(&layout(&both, 0.008, None), "/ScalarAxis"), 1);
        both[0].log10_cost_range = Some([-5.3, -1.2]);
        assert_eq!(count(&layout(&both, 0.008, None), "/ScalarAxis"), 1);
        both[1].log10_cost_range = Some([-4.0, -1.0]);
        assert_eq!(count(&layout(&both, 0.008, None), "/ScalarAxis"), 2);
        let mut split = cases(6);
        split[0].log10_cost_range = Some([-1.16, -1.0]);
        assert_eq!(count(&layout(&split, 0.008, None), "/ScalarAxis"), 3);
    }
}
