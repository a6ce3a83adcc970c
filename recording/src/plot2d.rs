//! A small 2D chart of one trial's position errors `e_i(t)` (docs/method.md §5: "position
//! errors over time"), drawn with line strips and labels and logged on the
//! `trial` timeline. Because 2D views show the latest data at the time cursor,
//! this chart follows the `trial` cursor — scrubbing it shows the errors shrink
//! trial by trial — while the time-series plots need the `time` timeline.

/// Width of a chart in view units.
pub const WIDTH: f32 = 2.6;
/// Half-height of a chart in view units.
pub const HALF_HEIGHT: f32 = 0.5;
/// Horizontal gap between the cases' charts.
pub const GAP: f32 = 0.6;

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
    /// Lines at `+bound` and `-bound` (empty if the bound is off the chart).
    pub bound_lines: Vec<Vec<[f32; 2]>>,
    /// Label anchors and texts.
    pub labels: Vec<([f32; 2], String)>,
    /// Legend entries, one per joint (`e1`, `e2`, …), right of the chart.
    pub legend: Vec<([f32; 2], String)>,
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

/// Builds the chart of `e` (row-major, `dof` per sample) over `t`, at chart
/// slot `slot` (0, 1, … from the left); `units` are the joints' (`rad`, `m`): the axis
/// shows the common one, and when they differ the legend shows each joint's.
pub fn error_chart(
    slot: usize,
    title: &str,
    t: &[f64],
    e: &[f64],
    dof: usize,
    indices: &[usize],
    bound: f64,
    units: &[&str],
) -> ErrorChart {
    let mixed = units.iter().any(|u| *u != units[0]);
    let axis_unit = match units.first() {
        Some(unit) if !mixed => unit.to_string(),
        _ => "rad | m".to_string(),
    };
    let x0 = slot as f32 * (WIDTH + GAP);
    let peak = indices
        .iter()
        .flat_map(|&j| e[j * dof..(j + 1) * dof].iter())
        .fold(
            0.0f64,
            |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
        );
    let y_max = nice_ceiling(peak.max(bound * 1.25));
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
    let bound_lines = if bound > 0.0 && bound <= y_max {
        [bound, -bound]
            .iter()
            .map(|&b| vec![[x0, y(b)], [x0 + WIDTH, y(b)]])
            .collect()
    } else {
        Vec::new()
    };
    let mut labels = vec![
        ([x0 + WIDTH / 2.0, -HALF_HEIGHT - 0.08], title.to_string()),
        ([x0 - 0.02, -HALF_HEIGHT], format!("+{y_max} {axis_unit}")),
        ([x0 - 0.02, HALF_HEIGHT], format!("-{y_max} {axis_unit}")),
        ([x0 - 0.02, 0.0], "0".to_string()),
        ([x0 + 0.08, HALF_HEIGHT + 0.07], "0 s".to_string()),
        ([x0 + WIDTH, HALF_HEIGHT + 0.07], format!("{t_end} s")),
    ];
    if !bound_lines.is_empty() {
        labels.push(([x0 + WIDTH + 0.02, y(bound)], format!("bound {bound}")));
    }
    let legend = (0..dof)
        .map(|i| {
            (
                [x0 + WIDTH + 0.08, 0.1 + 0.14 * i as f32],
                match units.get(i) {
                    Some(unit) if mixed => format!("e{} [{unit}]", i + 1),
                    _ => format!("e{}", i + 1),
                },
            )
        })
        .collect();
    ErrorChart {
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
        let chart = error_chart(1, "pso, trial 3", &t, &e, 2, &[0, 1, 2], 0.008, &["rad"; 2]);
        assert_eq!(chart.y_max, 0.02);
        assert_eq!(chart.x0, WIDTH + GAP);
        // Joint 1 at t = 2 s: right edge; -0.015 rad is 3/4 of the half-height downwards
        // in value, so +3/8 in y (y grows downwards).
        let end = chart.curves[0][2];
        assert!((end[0] - (chart.x0 + WIDTH)).abs() < 1e-6);
        assert!((end[1] - 0.75 * HALF_HEIGHT).abs() < 1e-6, "{end:?}");
        // The bound lines sit at -+0.008 / 0.02 of the half-height.
        assert_eq!(chart.bound_lines.len(), 2);
        assert!((chart.bound_lines[0][0][1] + 0.4 * HALF_HEIGHT).abs() < 1e-6);
        assert!(chart.labels.iter().any(|(_, s)| s == "+0.02 rad"));
        assert!(chart.labels.iter().any(|(_, s)| s == "2 s"));
        let legend: Vec<&str> = chart.legend.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(legend, ["e1", "e2"]);
        // a revolute and a prismatic joint: both units on the axis, each in the legend
        let chart = error_chart(0, "scara", &t, &e, 2, &[0, 1, 2], 0.008, &["rad", "m"]);
        assert!(chart.labels.iter().any(|(_, s)| s == "+0.02 rad | m"));
        let legend: Vec<&str> = chart.legend.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(legend, ["e1 [rad]", "e2 [m]"]);
    }
}
