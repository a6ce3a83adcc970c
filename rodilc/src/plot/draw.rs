//! The figures of a run (docs/method.md §5.7): convergence of `max_t |e_i|` against the
//! bound, the final trial's errors and torques, the learning gains per trial and the
//! swarm's best cost per iteration. Each is drawn once for SVG and once for PNG from
//! the same code, with the font bundled in the binary (no system font is needed).

use super::data::{CaseData, RunData};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What a drawing returns: the backend's error, if any.
pub type Drawn<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The font family the figures use; [`register_font`] provides it.
const FAMILY: &str = "sans-serif";

/// DejaVu Sans cut down to Latin-1, Greek and a few symbols (rodilc/fonts/LICENSE-DejaVu.txt).
const FONT: &[u8] = include_bytes!("../../fonts/DejaVuSans-subset.ttf");

/// Makes the bundled font the figures' `sans-serif` (once per process).
pub fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the bundled font cannot be read".to_string())
        })
        .clone()
}

/// One figure of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure {
    /// `max_t |e_i|` per trial against the bound, one panel per case.
    Convergence,
    /// The learning gains `M_i` per trial, one panel per case.
    Gains,
    /// The final trial's errors and torques against time, of the case with this index.
    FinalTrial(usize),
    /// The swarm's best cost per iteration and trial, of the (PSO) case with this index.
    Swarm(usize),
}

impl Figure {
    /// Every figure `run` has, in the order they are written.
    pub fn all(run: &RunData) -> Vec<Figure> {
        let mut figures = vec![Figure::Convergence, Figure::Gains];
        figures.extend((0..run.cases.len()).map(Figure::FinalTrial));
        let pso = run
            .cases
            .iter()
            .enumerate()
            .filter(|(_, c)| c.swarm.is_some());
        figures.extend(pso.map(|(index, _)| Figure::Swarm(index)));
        figures
    }

    /// The figure's file name without extension.
    pub fn stem(self, run: &RunData) -> String {
        match self {
            Figure::Convergence => "convergence".to_string(),
            Figure::Gains => "gains".to_string(),
            Figure::FinalTrial(c) => format!("{}_final_trial", run.cases[c].name),
            Figure::Swarm(c) => format!("{}_swarm_cost", run.cases[c].name),
        }
    }

    /// Width and height in pixels (and SVG user units).
    pub fn size(self, run: &RunData) -> (u32, u32) {
        let panels = run.cases.len() as u32;
        match self {
            Figure::Convergence | Figure::Gains => (1000, 50 + 380 * panels),
            Figure::FinalTrial(_) => (1000, 800),
            Figure::Swarm(_) => (1000, 560),
        }
    }

    /// Draws the figure onto `root`.
    pub fn draw<DB: DrawingBackend>(
        self,
        run: &RunData,
        root: &DrawingArea<DB, Shift>,
    ) -> Drawn<DB> {
        root.fill(&WHITE)?;
        let title = |what: &str| format!("{} ({}): {what}", run.experiment, run.robot);
        match self {
            Figure::Convergence => {
                let area =
                    root.titled(&title("max |e_i| per trial against the bound"), font(22))?;
                let panels = area.split_evenly((run.cases.len(), 1));
                for (case, panel) in run.cases.iter().zip(&panels) {
                    convergence_panel(run, case, panel)?;
                }
            }
            Figure::Gains => {
                let area = root.titled(&title("learning gains M_i per trial"), font(22))?;
                let panels = area.split_evenly((run.cases.len(), 1));
                for (case, panel) in run.cases.iter().zip(&panels) {
                    gains_panel(run, case, panel)?;
                }
            }
            Figure::FinalTrial(c) => {
                let case = &run.cases[c];
                let last = case.trials.last().map_or(0, |t| t.trial);
                let what = format!("case `{}`, final trial {last}", case.name);
                let area = root.titled(&title(&what), font(22))?;
                let (top, bottom) = area.split_vertically(area.dim_in_pixel().1 / 2);
                final_trial_panel(run, case, &top, Signal::Error)?;
                final_trial_panel(run, case, &bottom, Signal::Torque)?;
            }
            Figure::Swarm(c) => {
                let case = &run.cases[c];
                let what = format!("case `{}`, the swarm's best cost per iteration", case.name);
                let area = root.titled(&title(&what), font(22))?;
                swarm_panel(case, &area)?;
            }
        }
        root.present()
    }
}

fn font(size: u32) -> FontDesc<'static> {
    (FAMILY, size).into_font()
}

/// Colour of joint `i` (the ten colours of matplotlib's `tab10`).
pub fn joint_colour(i: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = TAB10[i % TAB10.len()];
    RGBColor(r, g, b)
}

/// Colour of a trial between the first (`fraction` 0, light) and the last (1, dark).
fn trial_colour(fraction: f64) -> RGBColor {
    let f = fraction.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(mix(253.0, 68.0), mix(180.0, 1.0), mix(60.0, 84.0))
}

/// A logarithmic axis range covering the positive finite `values`, widened to whole
/// decades' halves so that nothing sits on the frame.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if hi == 0.0 {
        return 0.1..10.0;
    }
    lo / 2.0..hi * 2.0
}

/// A linear axis range covering the finite `values` with a margin.
fn linear_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return -1.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    lo - pad..hi + pad
}

/// `range` with room above the data for a legend of `rows` entries in the upper right.
fn legend_room(range: std::ops::Range<f64>, rows: usize) -> std::ops::Range<f64> {
    let span = range.end - range.start;
    range.start..range.end + span * 0.1 * rows as f64
}

/// Tick labels of a whole-number axis (trials, iterations).
fn whole_label(v: &f64) -> String {
    format!("{v:.0}")
}

/// The trial axis of a case: its first to its last trial.
fn trial_range(case: &CaseData) -> std::ops::Range<f64> {
    let first = case.trials.first().map_or(0, |t| t.trial) as f64;
    let last = case.trials.last().map_or(0, |t| t.trial) as f64;
    if last > first {
        first..last
    } else {
        first - 0.5..first + 0.5
    }
}

/// Tick labels of a logarithmic axis: `1e-3`.
fn decade_label(v: &f64) -> String {
    format!("{v:.0e}")
}

/// The common unit of all joints, or `None` when they differ.
fn common_unit(units: &[&'static str]) -> Option<&'static str> {
    units.iter().all(|u| *u == units[0]).then(|| units[0])
}

fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Drawn<DB>
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(font(15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

fn convergence_panel<DB: DrawingBackend>(
    run: &RunData,
    case: &CaseData,
    area: &DrawingArea<DB, Shift>,
) -> Drawn<DB> {
    let errors = case
        .trials
        .iter()
        .flat_map(|t| t.max_abs_error.iter().copied());
    let y_range = log_range(errors.chain(run.bound.iter().copied()));
    let (lo, hi) = (y_range.start, y_range.end);
    let unit = common_unit(&run.position_units).unwrap_or("rad or m");
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("case `{}` ({} gains)", case.name, case.schedule),
            font(19),
        )
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(trial_range(case), y_range.log_scale())?;
    chart
        .configure_mesh()
        .x_desc("trial k")
        .x_label_formatter(&whole_label)
        .y_desc(format!("max_t |e_i| [{unit}]"))
        .y_label_formatter(&decade_label)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .draw()?;
    for i in 0..run.dof() {
        let colour = joint_colour(i);
        let points = case
            .trials
            .iter()
            .map(|t| (t.trial as f64, t.max_abs_error[i]))
            .filter(|(_, e)| e.is_finite() && *e > 0.0);
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)).point_size(3))?
            .label(format!("max|e_{}| [{}]", i + 1, run.position_units[i]))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(2)));
    }
    let (x0, x1) = (trial_range(case).start, trial_range(case).end);
    let uniform = run.bound.iter().all(|b| *b == run.bound[0]);
    for (i, &bound) in run.bound.iter().enumerate() {
        if uniform && i > 0 {
            break;
        }
        let (colour, label) = if uniform {
            (BLACK, format!("bound {bound} {unit}"))
        } else {
            let joint_unit = run.position_units[i];
            (
                joint_colour(i),
                format!("bound of joint {}: {bound} {joint_unit}", i + 1),
            )
        };
        let style = colour.stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, bound), (x1, bound)],
                10,
                6,
                style,
            ))?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], style));
    }
    let marker = RGBColor(0, 130, 60);
    match case.first_converged_trial {
        Some(k) => {
            let k = k as f64;
            let style = marker.stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new([(k, lo), (k, hi)], 4, 4, style))?
                .label(format!("first converged trial: {k}"))
                .legend(move |(x, y)| PathElement::new([(x + 11, y - 7), (x + 11, y + 7)], style));
        }
        None => {
            let last = case.trials.last().map_or(0, |t| t.trial);
            chart.draw_series(std::iter::once(Text::new(
                format!("not converged within {last} trials"),
                (x0, lo * 1.3),
                font(15).color(&marker),
            )))?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

fn gains_panel<DB: DrawingBackend>(
    run: &RunData,
    case: &CaseData,
    area: &DrawingArea<DB, Shift>,
) -> Drawn<DB> {
    let gains = case.trials.iter().flat_map(|t| t.gains.iter().copied());
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("case `{}` ({} gains)", case.name, case.schedule),
            font(19),
        )
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(
            trial_range(case),
            legend_room(linear_range(gains.chain([0.0])), run.dof()),
        )?;
    chart
        .configure_mesh()
        .x_desc("trial k")
        .x_label_formatter(&whole_label)
        .y_desc("learning gain M_i")
        .label_style(font(14))
        .axis_desc_style(font(16))
        .draw()?;
    for i in 0..run.dof() {
        let colour = joint_colour(i);
        let points = case.trials.iter().map(|t| (t.trial as f64, t.gains[i]));
        let unit = format!("{}/s²", run.position_units[i]);
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)).point_size(3))?
            .label(format!("M_{} [{unit}]", i + 1))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// The signal of a final-trial panel.
#[derive(Clone, Copy)]
enum Signal {
    Error,
    Torque,
}

fn final_trial_panel<DB: DrawingBackend>(
    run: &RunData,
    case: &CaseData,
    area: &DrawingArea<DB, Shift>,
    signal: Signal,
) -> Drawn<DB> {
    let series = match signal {
        Signal::Error => &case.final_trial.e,
        Signal::Torque => &case.final_trial.torque,
    };
    let t = &case.final_trial.t;
    let t_range = linear_range(t.iter().copied());
    let time = t_range.start.max(t[0])..t_range.end.min(t[t.len() - 1]).max(t[0] + 1e-9);
    let values = series.iter().flatten().copied();
    let (caption, y_desc) = match signal {
        Signal::Error => ("tracking error e_i = q_d,i − q_i", "e_i"),
        Signal::Torque => ("joint torque / force Qu_i", "Qu_i"),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(19))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(80)
        .build_cartesian_2d(time, legend_room(linear_range(values), series.len()))?;
    chart
        .configure_mesh()
        .x_desc("time t [s]")
        .y_desc(y_desc)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .draw()?;
    for (i, values) in series.iter().enumerate() {
        let colour = joint_colour(i);
        let unit = match signal {
            Signal::Error => run.position_units[i],
            Signal::Torque => run.effort_unit(i),
        };
        let points = t.iter().copied().zip(values.iter().copied());
        chart
            .draw_series(LineSeries::new(
                points.filter(|(_, v)| v.is_finite()),
                colour.stroke_width(2),
            ))?
            .label(format!(
                "{}_{} [{unit}]",
                y_desc.trim_end_matches("_i"),
                i + 1
            ))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// How many trials of the swarm figure the legend names (all are drawn).
const LABELLED_TRIALS: usize = 6;

fn swarm_panel<DB: DrawingBackend>(case: &CaseData, area: &DrawingArea<DB, Shift>) -> Drawn<DB> {
    let history = case.swarm.as_deref().unwrap_or_default();
    let mut trials: Vec<usize> = history.iter().map(|s| s.trial).collect();
    trials.dedup();
    let last_iteration = history.iter().map(|s| s.iteration).max().unwrap_or(0);
    let x_range = if last_iteration > 0 {
        0.0..last_iteration as f64
    } else {
        -0.5..0.5
    };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(
            x_range,
            log_range(history.iter().map(|s| s.best_cost)).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("swarm iteration")
        .x_label_formatter(&whole_label)
        .y_desc("best cost J so far")
        .y_label_formatter(&decade_label)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .draw()?;
    let step = trials.len().div_ceil(LABELLED_TRIALS).max(1);
    for (n, &trial) in trials.iter().enumerate() {
        let fraction = n as f64 / (trials.len().max(2) - 1) as f64;
        let colour = trial_colour(fraction);
        let points = history
            .iter()
            .filter(|s| s.trial == trial && s.best_cost.is_finite() && s.best_cost > 0.0)
            .map(|s| (s.iteration as f64, s.best_cost));
        let drawn = chart.draw_series(LineSeries::new(points, colour.stroke_width(2)))?;
        if n % step == 0 || n + 1 == trials.len() {
            drawn.label(format!("trial {trial}")).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(2))
            });
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}
