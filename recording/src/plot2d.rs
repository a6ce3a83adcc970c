//! A small 2D chart of one trial's position errors `e_i(t)` (docs/method.md §5: "position
//! errors over time"), drawn with line strips and labels and logged on the
//! `trial` timeline. Because 2D views show the latest data at the time cursor,
//! this chart follows the `trial` cursor — scrubbing it shows the errors shrink
//! trial by trial — while the time-series plots need the `time` timeline.

/// Width of a chart in view units.
pub const WIDTH: f32 = 2.6;
/// Half-height of a chart in view units.
pub const HALF_HEIGHT: f32 = 0.5;
/// Room left of a chart for its axis labels (`+0.05`, `-0.002`), in view units.
pub const AXIS_LABEL_ROOM: f32 = 0.5;
/// Height of the chart's time labels below it (`0 s`, `5 s`); the legend's rows start
/// below them.
pub const LEGEND_TOP: f32 = HALF_HEIGHT + 0.22;
/// Vertical distance between the legend's rows.
pub const LEGEND_ROW_HEIGHT: f32 = 0.15;
/// Room to the right of a chart before the next chart's axis labels.
pub const RIGHT_ROOM: f32 = 0.2;
/// Estimated width of a label character in view units. Labels keep their size in
/// pixels; the view's bounds are the charts' extents ([`chart_extent`]), which at the
/// layout's 1600 x 900 makes a view unit about 140 pixels, so this is 8 pixels, a
/// little more than a character of the viewer's label font.
pub const LABEL_CHAR_WIDTH: f32 = 0.06;

/// Joints that share an error bound (docs/method.md §4.8: one bound per joint, in the
/// joint's unit).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundGroup {
    /// The bound.
    pub bound: f64,
    /// The joints (0-based) it bounds.
    pub joints: Vec<usize>,
    /// Their unit: `rad`, `m`, or `rad | m` when the group has both.
    pub unit: String,
}

/// The joints' bounds grouped by value, in order of their first joint; a single
/// group when every joint has the same bound.
pub fn bound_groups(bounds: &[f64], units: &[&str]) -> Vec<BoundGroup> {
    let mut groups: Vec<BoundGroup> = Vec::new();
    for (joint, &bound) in bounds.iter().enumerate() {
        match groups.iter_mut().find(|g| g.bound == bound) {
            Some(group) => group.joints.push(joint),
            None => groups.push(BoundGroup {
                bound,
                joints: vec![joint],
                unit: String::new(),
            }),
        }
    }
    for group in &mut groups {
        let unit = |j: &usize| units.get(*j).copied().unwrap_or("rad");
        let first = group.joints.first().map(unit).unwrap_or("rad");
        group.unit = if group.joints.iter().all(|j| unit(j) == first) {
            first.to_string()
        } else {
            "rad | m".to_string()
        };
    }
    groups
}

impl BoundGroup {
    /// The joints it bounds, `e1, e2`.
    pub fn joint_names(&self) -> String {
        self.joints
            .iter()
            .map(|j| format!("e{}", j + 1))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// One legend entry of a chart: its anchor, text and colour.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// Where the text is centred.
    pub position: [f32; 2],
    /// `e1`, `e3 [m]`, `bound 0.008`, ...
    pub text: String,
    /// RGB.
    pub color: [u8; 3],
}

/// The geometry of one chart, in 2D view coordinates (y grows downwards).
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorChart {
    /// Left edge of the chart.
    pub x0: f32,
    /// Half-range of the vertical axis (rad, or m for prismatic joints).
    pub y_max: f64,
    /// The chart's frame, a closed strip.
    pub frame: Vec<[f32; 2]>,
    /// The line at zero error.
    pub zero_line: Vec<[f32; 2]>,
    /// One strip per joint.
    pub curves: Vec<Vec<[f32; 2]>>,
    /// Lines at `+bound` and `-bound` of each [`BoundGroup`] on the chart, with the
    /// group's colour.
    pub bound_lines: Vec<(Vec<[f32; 2]>, [u8; 3])>,
    /// Label anchors and texts.
    pub labels: Vec<([f32; 2], String)>,
    /// Legend entries below the chart: one per joint (`e1`, `e2`, …), then one per
    /// bound group (`bound 0.008`, or `bound 0.002 (e3)` when the joints' bounds
    /// differ), in rows as wide as the chart (below its time labels), as many rows as
    /// they need. Labels keep their size in pixels while the view zooms to fit the
    /// charts, side by side in a wide view: more width for a legend beside each chart
    /// would shrink the zoom and crowd the entries, rows below cost only height.
    pub legend: Vec<LegendEntry>,
    /// Two corners of the chart with its axis labels and legend: the 2D view fits its
    /// data's points, not their labels' text, so these corners (drawn invisible) keep
    /// every label in view.
    pub extent: [[f32; 2]; 2],
}

/// Rounds `x > 0` up to 1, 2 or 5 times a power of ten.
pub fn nice_ceiling(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= x * (1.0 - 1e-12) {
            return m * p;
        }
    }
    10.0 * p
}

/// Texts and colours of a chart's legend: the joints (each one's unit when they
/// differ), then the bound groups.
fn legend_texts(dof: usize, units: &[&str], groups: &[BoundGroup]) -> Vec<(String, [u8; 3])> {
    let mixed = units.iter().any(|u| *u != units[0]);
    let joints = (0..dof).map(|i| {
        let text = match units.get(i) {
            Some(unit) if mixed => format!("e{} [{unit}]", i + 1),
            _ => format!("e{}", i + 1),
        };
        (text, super::style::joint_color(0, i))
    });
    let bounds = groups.iter().enumerate().map(|(g, group)| {
        let text = if groups.len() == 1 {
            format!("bound {}", group.bound)
        } else {
            format!("bound {} ({})", group.bound, group.joint_names())
        };
        (text, super::style::bound_color(g))
    });
    joints.chain(bounds).collect()
}

/// Width of a label with text `text` at the layout's zoom ([`LABEL_CHAR_WIDTH`]).
fn label_width(text: &str) -> f32 {
    LABEL_CHAR_WIDTH * text.chars().count() as f32
}

/// Width of a legend entry with text `text`: its label and room for its dot.
fn entry_width(text: &str) -> f32 {
    label_width(text) + 0.12
}

/// Horizontal distance between the left edges of neighbouring charts: the chart and the
/// next chart's axis labels.
pub fn slot_width() -> f32 {
    WIDTH + RIGHT_ROOM + AXIS_LABEL_ROOM
}

/// The legend of the chart at `x0`: `texts` in rows as wide as the chart, below its time
/// labels.
fn legend_rows(x0: f32, texts: Vec<(String, [u8; 3])>) -> Vec<LegendEntry> {
    let mut legend = Vec::with_capacity(texts.len());
    let (mut left, mut y) = (x0, LEGEND_TOP);
    for (text, color) in texts {
        let width = entry_width(&text);
        if left > x0 && left + width > x0 + WIDTH {
            left = x0;
            y += LEGEND_ROW_HEIGHT;
        }
        legend.push(LegendEntry {
            position: [left + width / 2.0, y],
            text,
            color,
        });
        left += width;
    }
    legend
}

/// Two corners of the chart at `x0` with its labels and `legend`.
fn extent_of(x0: f32, legend: &[LegendEntry]) -> [[f32; 2]; 2] {
    let bottom = legend.last().map_or(LEGEND_TOP, |entry| entry.position[1]);
    [
        [x0 - AXIS_LABEL_ROOM, -HALF_HEIGHT - 0.15],
        [x0 + WIDTH + RIGHT_ROOM, bottom + 0.1],
    ]
}

/// The [`ErrorChart::extent`] of the chart at slot `slot` of a robot with `dof` joints,
/// `units` and `bounds`, known before any trial: the view's bounds are set to the
/// charts' extents (`crate::blueprint`), so they fill it and their labels, which keep
/// their size in pixels, have the room [`LABEL_CHAR_WIDTH`] assumes.
pub fn chart_extent(slot: usize, dof: usize, units: &[&str], bounds: &[f64]) -> [[f32; 2]; 2] {
    let x0 = slot as f32 * slot_width();
    let texts = legend_texts(dof, units, &bound_groups(bounds, units));
    extent_of(x0, &legend_rows(x0, texts))
}

/// A label whose text ends at `right`: labels are centred on their anchor.
fn right_aligned(right: f32, y: f32, text: String) -> ([f32; 2], String) {
    ([right - label_width(&text) / 2.0, y], text)
}

/// Builds the chart of `e` (row-major, `dof` per sample) over `t`, at chart
/// slot `slot` (0, 1, … from the left), titled `title` and the axis unit; `units` are
/// the joints' (`rad`, `m`): the title shows the common one (or `rad | m`), and when they
/// differ the legend shows each joint's; `bounds`
/// are the joints' error bounds, each drawn where it falls on the chart.
#[allow(clippy::too_many_arguments)]
pub fn error_chart(
    slot: usize,
    title: &str,
    t: &[f64],
    e: &[f64],
    dof: usize,
    indices: &[usize],
    bounds: &[f64],
    units: &[&str],
) -> ErrorChart {
    let mixed = units.iter().any(|u| *u != units[0]);
    let axis_unit = match units.first() {
        Some(unit) if !mixed => unit.to_string(),
        _ => "rad | m".to_string(),
    };
    let x0 = slot as f32 * slot_width();
    let peak = indices
        .iter()
        .flat_map(|&j| e[j * dof..(j + 1) * dof].iter())
        .fold(
            0.0f64,
            |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
        );
    let largest_bound = bounds.iter().copied().fold(0.0f64, f64::max);
    let y_max = nice_ceiling(peak.max(largest_bound * 1.25));
    let t_end = t.last().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let x = |time: f64| x0 + (time / t_end) as f32 * WIDTH;
    let y = |value: f64| -(value / y_max) as f32 * HALF_HEIGHT;
    let frame = vec![
        [x0, -HALF_HEIGHT],
        [x0 + WIDTH, -HALF_HEIGHT],
        [x0 + WIDTH, HALF_HEIGHT],
        [x0, HALF_HEIGHT],
        [x0, -HALF_HEIGHT],
    ];
    let zero_line = vec![[x0, 0.0], [x0 + WIDTH, 0.0]];
    let curves = (0..dof)
        .map(|i| {
            indices
                .iter()
                .map(|&j| [x(t[j]), y(e[j * dof + i].clamp(-y_max, y_max))])
                .collect()
        })
        .collect();
    let groups = bound_groups(bounds, units);
    let bound_lines = groups
        .iter()
        .enumerate()
        .filter(|(_, g)| g.bound > 0.0 && g.bound <= y_max)
        .flat_map(|(i, g)| {
            [g.bound, -g.bound].map(|b| {
                (
                    vec![[x0, y(b)], [x0 + WIDTH, y(b)]],
                    super::style::bound_color(i),
                )
            })
        })
        .collect();
    // the unit goes with the title, the ticks are numbers: right-aligned, they stay left
    // of the frame and clear of the title and the time labels
    let labels = vec![
        (
            [x0 + WIDTH / 2.0, -HALF_HEIGHT - 0.08],
            format!("{title} [{axis_unit}]"),
        ),
        right_aligned(x0 - 0.04, -HALF_HEIGHT, format!("+{y_max}")),
        right_aligned(x0 - 0.04, HALF_HEIGHT, format!("-{y_max}")),
        right_aligned(x0 - 0.04, 0.0, "0".to_string()),
        ([x0 + 0.08, HALF_HEIGHT + 0.07], "0 s".to_string()),
        ([x0 + WIDTH, HALF_HEIGHT + 0.07], format!("{t_end} s")),
    ];
    let legend = legend_rows(x0, legend_texts(dof, units, &groups));
    ErrorChart {
        extent: extent_of(x0, &legend),
        legend,
        x0,
        y_max,
        frame,
        zero_line,
        curves,
        bound_lines,
        labels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ceiling_rounds_up_to_1_2_5() {
        assert_eq!(nice_ceiling(0.0123), 0.02);
        assert_eq!(nice_ceiling(0.02), 0.02);
        assert_eq!(nice_ceiling(0.0021), 0.005);
        assert_eq!(nice_ceiling(0.7), 1.0);
        assert_eq!(nice_ceiling(3.0), 5.0);
        assert_eq!(nice_ceiling(0.0), 1.0);
    }

    #[test]
    fn chart_maps_time_and_error_into_the_frame() {
        let t = [0.0, 1.0, 2.0];
        // Two joints; joint 1 peaks at -0.015.
        let e = [0.0, 0.001, 0.01, -0.002, -0.015, 0.0];
        let bounds = [0.008; 2];
        let chart = error_chart(
            1,
            "pso, trial 3",
            &t,
            &e,
            2,
            &[0, 1, 2],
            &bounds,
            &["rad"; 2],
        );
        assert_eq!(chart.y_max, 0.02);
        assert_eq!(chart.x0, slot_width());
        // Joint 1 at t = 2 s: right edge; -0.015 rad is 3/4 of the half-height downwards
        // in value, so +3/8 in y (y grows downwards).
        let end = chart.curves[0][2];
        assert!((end[0] - (chart.x0 + WIDTH)).abs() < 1e-6);
        assert!((end[1] - 0.75 * HALF_HEIGHT).abs() < 1e-6, "{end:?}");
        // The bound lines sit at -+0.008 / 0.02 of the half-height.
        assert_eq!(chart.bound_lines.len(), 2);
        assert!((chart.bound_lines[0].0[0][1] + 0.4 * HALF_HEIGHT).abs() < 1e-6);
        assert!(chart.labels.iter().any(|(_, s)| s == "pso, trial 3 [rad]"));
        assert!(chart.labels.iter().any(|(_, s)| s == "+0.02"));
        assert!(chart.labels.iter().any(|(_, s)| s == "2 s"));
        let legend: Vec<&str> = chart.legend.iter().map(|l| l.text.as_str()).collect();
        assert_eq!(legend, ["e1", "e2", "bound 0.008"]);
        // the ticks end left of the frame (labels are centred on their anchor)
        for tick in ["+0.02", "-0.02", "0"] {
            let (anchor, _) = chart.labels.iter().find(|(_, s)| s == tick).unwrap();
            let right = anchor[0] + label_width(tick) / 2.0;
            assert!(
                right < chart.x0 && right > chart.x0 - 0.1,
                "{tick}: {anchor:?}"
            );
        }
        // the extent the view's bounds are made of before any trial is the chart's own
        assert_eq!(chart.extent, chart_extent(1, 2, &["rad"; 2], &bounds));
        // a revolute and a prismatic joint: both units on the axis, each in the legend
        let chart = error_chart(0, "scara", &t, &e, 2, &[0, 1, 2], &bounds, &["rad", "m"]);
        assert!(chart.labels.iter().any(|(_, s)| s == "scara [rad | m]"));
        let legend: Vec<&str> = chart.legend.iter().map(|l| l.text.as_str()).collect();
        assert_eq!(legend, ["e1 [rad]", "e2 [m]", "bound 0.008"]);
    }

    /// Joints with different bounds: a pair of lines and a legend entry per bound, each
    /// naming its joints; the group's unit is its joints' own.
    #[test]
    fn each_bound_is_drawn_where_the_joints_bounds_differ() {
        let groups = bound_groups(&[0.008, 0.008, 0.002], &["rad", "rad", "m"]);
        assert_eq!(groups.len(), 2);
        assert_eq!(
            (groups[0].bound, groups[0].joint_names()),
            (0.008, "e1, e2".into())
        );
        assert_eq!((groups[1].bound, groups[1].unit.as_str()), (0.002, "m"));
        let same = bound_groups(&[0.008; 3], &["rad", "rad", "m"]);
        assert_eq!((same.len(), same[0].unit.as_str()), (1, "rad | m"));

        let t = [0.0, 1.0];
        let e = [0.0; 6];
        let chart = error_chart(
            0,
            "",
            &t,
            &e,
            3,
            &[0, 1],
            &[0.008, 0.008, 0.002],
            &["rad", "rad", "m"],
        );
        // y_max = nice(1.25 * 0.008) = 0.01: lines at 0.8 and 0.2 of the half-height
        let heights: Vec<f32> = chart.bound_lines.iter().map(|(l, _)| l[0][1]).collect();
        let want = [-0.4, 0.4, -0.1, 0.1];
        for (h, w) in heights.iter().zip(want) {
            assert!((h - w).abs() < 1e-6, "{heights:?}");
        }
        assert_ne!(chart.bound_lines[0].1, chart.bound_lines[2].1);
        assert_eq!(
            chart.extent,
            chart_extent(0, 3, &["rad", "rad", "m"], &[0.008, 0.008, 0.002])
        );
        let legend: Vec<&str> = chart.legend.iter().map(|l| l.text.as_str()).collect();
        assert_eq!(
            legend,
            [
                "e1 [rad]",
                "e2 [rad]",
                "e3 [m]",
                "bound 0.008 (e1, e2)",
                "bound 0.002 (e3)"
            ]
        );
    }

    /// However many joints, the legend stays below the chart's time labels and within
    /// its width (more entries than fit one row start another row), inside the extent
    /// that keeps it in view.
    #[test]
    fn the_legend_fits_below_its_chart_for_any_number_of_joints() {
        for dof in [1, 3, 6, 7, 12, 20] {
            let units = vec!["rad"; dof];
            let bounds = vec![0.008; dof];
            let t = [0.0, 1.0];
            let e = vec![0.0; 2 * dof];
            let chart = error_chart(1, "", &t, &e, dof, &[0, 1], &bounds, &units);
            assert_eq!(chart.legend.len(), dof + 1);
            let x0 = chart.x0;
            for entry in &chart.legend {
                let [x, y] = entry.position;
                let half = LABEL_CHAR_WIDTH * entry.text.len() as f32 / 2.0;
                assert!(
                    y >= LEGEND_TOP && y < chart.extent[1][1],
                    "{dof}: {entry:?}"
                );
                assert!(x - half >= x0 && x + half <= x0 + WIDTH, "{dof}: {entry:?}");
            }
            // entries of one row do not overlap
            for pair in chart.legend.windows(2) {
                let (a, b) = (&pair[0], &pair[1]);
                if a.position[1] == b.position[1] {
                    let gap = b.position[0] - a.position[0];
                    let need = LABEL_CHAR_WIDTH * (a.text.len() + b.text.len()) as f32 / 2.0;
                    assert!(gap > need, "{dof}: {a:?} {b:?}");
                }
            }
            let rows = {
                let mut ys: Vec<f32> = chart.legend.iter().map(|l| l.position[1]).collect();
                ys.dedup();
                ys.len()
            };
            // six joints and the bound fit one row; twelve do not
            assert!(
                if dof <= 6 {
                    rows == 1
                } else {
                    dof < 12 || rows > 1
                },
                "{dof}: {rows} rows"
            );
        }
    }
}
