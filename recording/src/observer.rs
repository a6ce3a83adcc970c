//! [`RerunObserver`]: streams an experiment run into a Rerun recording. Its
//! destinations are opened in [`super::sinks`], each case's static layout is logged
//! by [`super::layout`].

use super::arm::{self, RobotDrawing};
use super::blueprint::{self, CaseLayout};
use super::layout::{self, Arm};
use super::sinks;
use super::style::{color, to_f32};
use super::{paths, plot2d, style, SIGNALS, TIME_TIMELINE, TRIAL_SIGNALS, TRIAL_TIMELINE};
use generated::Pose;
use rerun::log::Chunk;
use rerun::time::TimeInt;
use rerun::{
    AsComponents, RecordingStream, RecordingStreamBuilder, TimeColumn, TimePoint, Timeline,
};
use robot::diagnostic::io_reason;
use runtime::certification::CaseCertificates;
use runtime::experiment::ScheduleKind;
use runtime::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use std::collections::HashSet;
use std::path::PathBuf;
use std::time::Duration;

/// Where and how to record.
#[derive(Clone, Debug)]
pub struct RecordingConfig {
    /// Name shown in the viewer (e.g. the experiment's name).
    pub recording_name: String,
    /// `.rrd` file to write, if any.
    pub rrd: Option<PathBuf>,
    /// Start a viewer (`rerun` on PATH) and stream to it.
    pub spawn: bool,
    /// Stream to a running viewer at this URL (`rerun+http://host:port/proxy`).
    pub connect: Option<String>,
    /// Keep every `stride`-th sample of each trial's signals; `None`: at most
    /// [`RecordingConfig::MAX_SERIES_POINTS`] samples. The last trial of each case
    /// is always recorded in full.
    pub series_stride: Option<usize>,
    /// Frames of the arm's animation per trial (at most).
    pub arm_frames: usize,
}

impl RecordingConfig {
    /// Samples kept of each trial's signals by default (but the last trial's).
    pub const MAX_SERIES_POINTS: usize = 500;
    /// Frames of the arm's animation per trial by default.
    pub const ARM_FRAMES: usize = 250;

    /// A configuration writing only the file `rrd`.
    pub fn file(recording_name: impl Into<String>, rrd: impl Into<PathBuf>) -> Self {
        Self {
            recording_name: recording_name.into(),
            rrd: Some(rrd.into()),
            spawn: false,
            connect: None,
            series_stride: None,
            arm_frames: Self::ARM_FRAMES,
        }
    }
}

/// The experiment file, logged as a text document.
#[derive(Clone, Debug, Default)]
pub struct ExperimentDocument {
    /// Path as given on the command line.
    pub path: String,
    /// The file's text.
    pub text: String,
    /// `--set` overrides applied on top of the file.
    pub overrides: Vec<String>,
}

/// Why a recording could not be made or completed.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The recording file could not be created.
    #[error("cannot create the recording file {}: {}", path.display(), io_reason(io))]
    File {
        /// The recording file.
        path: PathBuf,
        /// The file system's error.
        io: std::io::Error,
    },
    /// The recording could not be written completely (a full disk, an I/O error):
    /// the partial file is removed.
    #[error("cannot write the recording {}: {}", path.display(), io_reason(io))]
    Write {
        /// The recording file.
        path: PathBuf,
        /// The file system's error.
        io: std::io::Error,
    },
    /// `--spawn` without a `rerun` binary on `PATH`.
    #[error(
        "the rerun viewer (`rerun`) was not found on PATH; install it with \
         `pip install rerun-sdk==0.36.3` or `cargo install rerun-cli --version 0.36.3 --locked`, \
         or drop --spawn and open the recording file later with `rerun FILE`"
    )]
    ViewerNotFound,
    /// The viewer binary was found but could not be started (the reason).
    #[error("cannot start the rerun viewer: {0}")]
    Spawn(String),
    /// A `--connect` URL Rerun cannot parse.
    #[error("--connect expects a viewer url like {example}, got {url:?}: {reason}")]
    BadUrl {
        /// The URL given.
        url: String,
        /// A URL of the expected form.
        example: &'static str,
        /// Rerun's parse error.
        reason: String,
    },
    /// The completed file could not be renamed from its temporary name into place.
    #[error("cannot put the finished recording in place at {}: {}", path.display(), io_reason(io))]
    Finish {
        /// The recording file.
        path: PathBuf,
        /// The file system's error.
        io: std::io::Error,
    },
    /// No file, `--spawn` nor `--connect`.
    #[error("nothing to record to: give an .rrd file, --spawn or --connect")]
    NoDestination,
    /// Rerun's recording stream failed.
    #[error("rerun: {0}")]
    Rerun(#[from] rerun::RecordingStreamError),
    /// A chunk could not be built.
    #[error("rerun: {0}")]
    Chunk(#[from] rerun::log::ChunkError),
    /// Data could not be serialised to Arrow.
    #[error("rerun: {0}")]
    Serialization(#[from] rerun::SerializationError),
    /// Flushing the stream failed (the reason).
    #[error("rerun: flushing the recording failed: {0}")]
    Flush(String),
    /// Logging steps failed during the run (each was skipped, the run went on).
    #[error("{count} recording step(s) failed, the first: {first}")]
    Logging {
        /// How many failed.
        count: usize,
        /// The first failure's message.
        first: String,
    },
}

impl RecordingError {
    /// The file system's error, when the recording file could not be created,
    /// written or put in place.
    pub fn io_error(&self) -> Option<&std::io::Error> {
        match self {
            Self::File { io, .. } | Self::Write { io, .. } | Self::Finish { io, .. } => Some(io),
            _ => None,
        }
    }
}

/// What was recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingSummary {
    /// The recording file written, if any.
    pub rrd: Option<PathBuf>,
    /// Per case (in start order): name and number of trials recorded.
    pub trials: Vec<(String, usize)>,
    /// Whether the run ended without finishing every case it started.
    pub interrupted: bool,
}

/// Looks up a robot's file and kinematics by registry name.
pub type RobotLookup = Box<dyn Fn(&str) -> Option<RobotDrawing> + Send>;

/// One trial's swarm, every gain dimension kept (the views show them three at a time).
struct SwarmBuffer {
    trial: usize,
    /// Every evaluated particle's gains, `dims` values each.
    positions: Vec<Vec<f64>>,
    /// Their exact costs (`NaN` for a pruned particle, whose cost is unknown).
    costs: Vec<f64>,
    /// The global best after each iteration.
    global_best: Vec<Vec<f64>>,
    global_best_cost: f64,
}

/// Where the chosen gains' label of swarm view `group` stands: above the middle of the
/// search box's top front edge (first dimension halfway, second at its lower bound,
/// third a tenth of its range above its upper bound).
fn chosen_label_anchor(case: &CaseInfo, group: usize) -> [f32; 3] {
    let lower = gain_group(&case.gain_lower, group);
    let upper = gain_group(&case.gain_upper, group);
    [
        0.5 * (lower[0] + upper[0]),
        lower[1],
        upper[2] + 0.1 * (upper[2] - lower[2]),
    ]
}

/// Particles in the swarm view's colour legend ([`RerunObserver::log_cost_legend`]).
const COST_LEGEND_STEPS: usize = 9;

/// `points` places evenly along a line above the search box's top back edge, lowest
/// cost on the left: the swarm view's colour legend (seen from its camera,
/// [`blueprint::swarm_eye`], the box's top back edge is its top edge on screen).
fn cost_legend_anchors(case: &CaseInfo, group: usize, points: usize) -> Vec<[f32; 3]> {
    let lower = gain_group(&case.gain_lower, group);
    let upper = gain_group(&case.gain_upper, group);
    let above = upper[2] + 0.45 * (upper[2] - lower[2]);
    (0..points)
        .map(|k| {
            let x = k as f32 / (points.max(2) - 1) as f32;
            [lower[0] + x * (upper[0] - lower[0]), upper[1], above]
        })
        .collect()
}

/// Where the label of gain axis `d` of a search box from `lo` with sides `size` goes:
/// a little beyond the axis' tip.
fn axis_label_anchor(lo: [f32; 3], size: [f32; 3], d: usize) -> [f32; 3] {
    let mut p = lo;
    p[d] += 1.12 * size[d];
    p
}

/// The gain dimensions `3 group .. 3 group + 3` of `x`, zero where `x` has none.
fn gain_group(x: &[f64], group: usize) -> [f32; 3] {
    let mut p = [0f32; 3];
    for (d, v) in x.iter().skip(3 * group).take(3).enumerate() {
        p[d] = *v as f32;
    }
    p
}

struct CaseState {
    info: CaseInfo,
    index: usize,
    arm: Option<Arm>,
    swarm: Option<SwarmBuffer>,
    desired_path_logged: bool,
    trials_logged: usize,
    last: Option<(TrialRecord, TrialSeries)>,
    finished: bool,
    first_converged: Option<usize>,
    /// Per trial logged: its number and its largest `max |e_i|` over the joints.
    peaks: Vec<(usize, f64)>,
    /// The lowest and highest `log10 J` logged (the cost view's axis).
    log10_cost_range: Option<[f64; 2]>,
}

/// Records an experiment run to Rerun; see the module docs for the layout.
pub struct RerunObserver {
    rec: RecordingStream,
    config: RecordingConfig,
    has_grpc: bool,
    experiment: ExperimentDocument,
    robot_lookup: RobotLookup,
    robots_logged: HashSet<String>,
    cases: Vec<CaseState>,
    warnings: Vec<String>,
    errors: Vec<String>,
    trial_timeline: Timeline,
    time_timeline: Timeline,
    /// The `.rrd` file until it is completed (see [`RerunObserver::close`]).
    file: Option<sinks::RrdFile>,
    /// Whether the run stopped before every case it started finished.
    interrupted: bool,
    /// Whether the recording has ended (see [`RerunObserver::end`]).
    ended: bool,
    /// The first problem of ending the recording, until it is reported.
    failure: Option<RecordingError>,
}

/// Rerun's `Mat3x3` is column-major; `Pose::rotation` is row-major.
fn rotation_columns(r: &[[f64; 3]; 3]) -> [[f32; 3]; 3] {
    let mut cols = [[0f32; 3]; 3];
    for c in 0..3 {
        for row in 0..3 {
            cols[c][row] = r[row][c] as f32;
        }
    }
    cols
}

impl RerunObserver {
    /// Opens the recording's destinations; robots are looked up in the generated
    /// registry.
    ///
    /// A missing viewer binary with `--spawn` is a warning (see [`Self::warnings`])
    /// when a file is written anyway, and an error otherwise.
    pub fn new(
        config: RecordingConfig,
        experiment: ExperimentDocument,
    ) -> Result<Self, RecordingError> {
        Self::with_robot_lookup(config, experiment, Box::new(arm::generated_robot))
    }

    /// As [`Self::new`], with robots resolved by `robot_lookup` (tests, tools).
    pub fn with_robot_lookup(
        config: RecordingConfig,
        experiment: ExperimentDocument,
        robot_lookup: RobotLookup,
    ) -> Result<Self, RecordingError> {
        let sinks::Destinations {
            sinks,
            file,
            has_grpc,
            warnings,
        } = sinks::open(&config)?;
        let rec = RecordingStreamBuilder::new("rodilc")
            .recording_name(config.recording_name.clone())
            .set_sinks(sinks)?;
        let observer = Self {
            rec,
            config,
            has_grpc,
            experiment,
            robot_lookup,
            robots_logged: HashSet::new(),
            cases: Vec::new(),
            warnings,
            errors: Vec::new(),
            trial_timeline: Timeline::new_sequence(TRIAL_TIMELINE),
            time_timeline: Timeline::new_duration(TIME_TIMELINE),
            file,
            interrupted: false,
            ended: false,
            failure: None,
        };
        observer.log_preamble()?;
        Ok(observer)
    }

    /// Problems that did not stop the recording (e.g. no viewer for `--spawn`).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    fn log_preamble(&self) -> Result<(), RecordingError> {
        self.rec
            .log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let mut doc = format!("# experiment `{}`\n\n", self.experiment.path);
        if !self.experiment.overrides.is_empty() {
            doc.push_str("overrides (`--set`):\n\n");
            for o in &self.experiment.overrides {
                doc.push_str(&format!("- `{o}`\n"));
            }
            doc.push('\n');
        }
        doc.push_str(&format!(
            "```yaml\n{}\n```\n",
            self.experiment.text.trim_end()
        ));
        self.rec
            .log_static(paths::EXPERIMENT, &rerun::TextDocument::from_markdown(doc))?;
        Ok(())
    }

    fn trial_point(&self, trial: usize) -> TimePoint {
        TimePoint::from([(self.trial_timeline, TimeInt::new_temporal(trial as i64))])
    }

    /// Trial `k` at time 0: per-trial data that should also show on `time`.
    fn trial_start_point(&self, trial: usize) -> TimePoint {
        TimePoint::from([
            (self.trial_timeline, TimeInt::new_temporal(trial as i64)),
            (self.time_timeline, TimeInt::new_temporal(0)),
        ])
    }

    fn send_row(
        &self,
        path: &str,
        point: TimePoint,
        archetype: &dyn AsComponents,
    ) -> Result<(), RecordingError> {
        let chunk = Chunk::builder(path)
            .with_archetype_auto_row(point, archetype)
            .build()?;
        self.rec.send_chunk(chunk);
        Ok(())
    }

    fn record_error(&mut self, result: Result<(), RecordingError>) {
        if let Err(err) = result {
            self.errors.push(err.to_string());
        }
    }

    fn case_index(&self, name: &str) -> Option<usize> {
        self.cases.iter().position(|c| c.info.name == name)
    }

    fn send_blueprint(&self) -> Result<(), RecordingError> {
        let layout: Vec<CaseLayout> = self
            .cases
            .iter()
            .map(|c| CaseLayout {
                name: c.info.name.clone(),
                has_swarm: c.info.schedule == ScheduleKind::Pso,
                dof: c.info.dof,
                log10_cost_range: c.finished.then_some(c.log10_cost_range).flatten(),
                error_chart_extent: plot2d::chart_extent(
                    c.index,
                    c.info.dof,
                    &c.info.joint_units,
                    &c.info.error_bounds,
                ),
                swarm_boxes: (0..paths::swarm_groups(c.info.gain_lower.len()))
                    .map(|g| {
                        [
                            gain_group(&c.info.gain_lower, g),
                            gain_group(&c.info.gain_upper, g),
                        ]
                    })
                    .collect(),
            })
            .collect();
        let bound = self
            .cases
            .first()
            .map(|c| c.info.error_bound)
            .unwrap_or(0.0);
        let eye = self
            .cases
            .iter()
            .filter_map(|c| c.arm.as_ref().map(|a| (a.spacing, a.reach)))
            .next()
            .map(|(spacing, reach)| blueprint::arm_eye(self.cases.len(), spacing, reach));
        blueprint::send(&self.rec, blueprint::layout(&layout, bound, eye))?;
        Ok(())
    }

    fn start_case(&mut self, case: &CaseInfo) -> Result<(), RecordingError> {
        let index = self.cases.len();
        let robot = (self.robot_lookup)(&case.robot);
        if robot.is_none() {
            self.warnings.push(format!(
                "robot {:?} is not in the generated registry; the recording has no 3D arm",
                case.robot
            ));
        }
        let arm_state = match robot {
            Some(drawing) => {
                if self.robots_logged.insert(case.robot.clone()) {
                    layout::log_robot_file(&self.rec, &case.robot, &drawing)?;
                }
                Some(layout::log_arm(&self.rec, case, index, drawing.kinematics)?)
            }
            None => None,
        };
        layout::log_case_series_styles(&self.rec, case, index)?;
        layout::log_error_bound(&self.rec, case)?;
        layout::log_case_summary(&self.rec, case)?;
        if case.schedule == ScheduleKind::Pso && !case.gain_lower.is_empty() {
            self.log_gain_box(case)?;
        }

        self.cases.push(CaseState {
            info: case.clone(),
            index,
            arm: arm_state,
            swarm: None,
            desired_path_logged: false,
            trials_logged: 0,
            last: None,
            finished: false,
            first_converged: None,
            peaks: Vec::new(),
            log10_cost_range: None,
        });
        self.send_blueprint()
    }

    /// The PSO search box and labelled axes in gain space.
    fn log_gain_box(&self, case: &CaseInfo) -> Result<(), RecordingError> {
        for group in 0..paths::swarm_groups(case.gain_lower.len()) {
            self.log_gain_box_group(case, group)?;
        }
        Ok(())
    }

    /// The search box and axes of gain dimensions `3 group + 1 ..= 3 group + 3`.
    fn log_gain_box_group(&self, case: &CaseInfo, group: usize) -> Result<(), RecordingError> {
        let first = 3 * group;
        let dims = case.gain_lower.len().saturating_sub(first).min(3);
        let mut lo = [0f32; 3];
        let mut size = [0f32; 3];
        for d in 0..dims {
            lo[d] = case.gain_lower[first + d] as f32;
            size[d] = (case.gain_upper[first + d] - case.gain_lower[first + d]) as f32;
        }
        let swarm = paths::swarm_group(&case.name, group);
        self.rec.log_static(
            format!("{swarm}/search_box"),
            &rerun::Boxes3D::from_mins_and_sizes([lo], [size])
                .with_colors([color([150, 150, 150])]),
        )?;
        let vectors: Vec<[f32; 3]> = (0..dims)
            .map(|d| {
                let mut v = [0f32; 3];
                v[d] = size[d];
                v
            })
            .collect();
        self.rec.log_static(
            format!("{swarm}/axes"),
            &rerun::Arrows3D::from_vectors(vectors)
                .with_origins(std::iter::repeat_n(lo, dims))
                .with_colors((first..first + dims).map(|d| color(style::joint_color(0, d)))),
        )?;
        // Each axis is labelled beyond its tip, not at its middle (where an arrow's label
        // goes): the middles of two short axes meet near the box's corner on screen, the
        // tips are three corners of the box apart.
        self.rec.log_static(
            format!("{swarm}/axis_labels"),
            &rerun::Points3D::new((0..dims).map(|d| axis_label_anchor(lo, size, d)))
                .with_labels((first..first + dims).map(|d| {
                    format!(
                        "M{} [{}, {}]",
                        d + 1,
                        case.gain_lower[d],
                        case.gain_upper[d]
                    )
                }))
                .with_radii([0.0f32])
                .with_show_labels(true)
                .with_colors((first..first + dims).map(|d| color(style::joint_color(0, d)))),
        )?;
        Ok(())
    }

    /// A case's certificates (docs/method.md §3.15) at trial 0: the table's lines as a
    /// text log, and each number as a scalar under `/<case>/certificates/`.
    fn log_certificates(
        &self,
        case: &CaseInfo,
        certificates: &CaseCertificates,
    ) -> Result<(), RecordingError> {
        let point = self.trial_point(0);
        let text = certificates.table(case.dof);
        self.send_row(
            paths::EVENTS,
            point.clone(),
            &rerun::TextLog::new(format!("{}: {}", case.name, text.trim_end())),
        )?;
        let robust = certificates.robust.as_ref();
        // the upper bounds: a number is certified when it is below 1 (for the exact and
        // dense methods the value itself)
        let worst = |w: Option<&runtime::certification::Worst>| w.map(|w| w.upper_bound);
        let values = [
            (
                "nominal_rho",
                certificates.nominal.spectral_radius.upper_bound(),
            ),
            ("nominal_norm", certificates.nominal.norm.upper_bound()),
            (
                "plant_rho",
                certificates.plant.spectral_radius.upper_bound(),
            ),
            ("plant_norm", certificates.plant.norm.upper_bound()),
            (
                "robust_rho",
                worst(robust.and_then(|r| r.worst_spectral_radius.as_ref())),
            ),
            (
                "robust_norm",
                worst(robust.and_then(|r| r.worst_norm.as_ref())),
            ),
        ];
        for (name, value) in values {
            if let Some(v) = value {
                self.send_row(
                    &paths::certificate(&case.name, name),
                    point.clone(),
                    &rerun::Scalars::new([v]),
                )?;
            }
        }
        Ok(())
    }

    fn log_metrics(&self, case: &CaseInfo, record: &TrialRecord) -> Result<(), RecordingError> {
        let point = self.trial_point(record.trial);
        for (name, values) in [
            ("max_abs_error", &record.max_abs_error),
            ("rms_error", &record.rms_error),
            ("gains", &record.gains),
        ] {
            self.send_row(
                &paths::metric(&case.name, name),
                point.clone(),
                &rerun::Scalars::new(values.iter().copied()),
            )?;
        }
        self.send_row(
            &paths::metric(&case.name, "cost"),
            point.clone(),
            &rerun::Scalars::new([record.cost]),
        )?;
        // `J` spans decades over the trials: its log10 too, as its own series (Rerun
        // 0.36 has no logarithmic axis); not for a cost that is zero or not finite.
        if record.cost.is_finite() && record.cost > 0.0 {
            self.send_row(
                &paths::metric(&case.name, "log10_cost"),
                point.clone(),
                &rerun::Scalars::new([record.cost.log10()]),
            )?;
        }
        if record.diverged {
            self.send_row(
                paths::EVENTS,
                point,
                &rerun::TextLog::new(format!("{}: trial {} diverged", case.name, record.trial))
                    .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
        Ok(())
    }

    fn log_signals(
        &self,
        case: &CaseInfo,
        index: usize,
        series: &TrialSeries,
        entity: impl Fn(&str) -> String,
        stride: usize,
        signals: &[(&str, &str)],
    ) -> Result<(), RecordingError> {
        let dof = series.dof;
        let samples = series.t.len();
        let idx = super::decimated_indices(samples, stride);
        for &(name, label) in signals {
            let Some(values) = super::signal(series, name) else {
                continue;
            };
            if values.len() < samples * dof || dof == 0 {
                continue;
            }
            let path = entity(name);
            let pale = name.ends_with("_desired") || name == "u_ff";
            self.rec.log_static(
                path.as_str(),
                &rerun::SeriesLines::new()
                    .with_names((0..dof).map(|i| format!("{}: {label}{}", case.name, i + 1)))
                    .with_colors(
                        (0..dof).map(|i| color(style::joint_color(index + usize::from(pale), i))),
                    )
                    .with_widths([1.5f32]),
            )?;
            let flat: Vec<f64> = idx
                .iter()
                .flat_map(|&j| values[j * dof..(j + 1) * dof].iter().copied())
                .collect();
            self.rec.send_columns(
                path.as_str(),
                [TimeColumn::new_duration_secs(
                    TIME_TIMELINE,
                    idx.iter().map(|&j| series.t[j]),
                )],
                rerun::Scalars::new(flat).columns(std::iter::repeat_n(dof, idx.len()))?,
            )?;
        }
        Ok(())
    }

    /// The 2D chart of this trial's position errors (follows the `trial` cursor).
    fn log_error_chart(
        &self,
        case: &CaseInfo,
        index: usize,
        trial: usize,
        series: &TrialSeries,
        stride: usize,
    ) -> Result<(), RecordingError> {
        let dof = series.dof;
        let samples = series.t.len();
        if dof == 0 || series.e.len() < samples * dof || samples == 0 {
            return Ok(());
        }
        let idx = super::decimated_indices(samples, stride);
        let chart = plot2d::error_chart(
            index,
            &format!("{}, trial {trial}: e_i(t)", case.name),
            &series.t,
            &series.e,
            dof,
            &idx,
            &case.error_bounds,
            &case.joint_units,
        );
        let base = paths::error_chart(&case.name);
        let point = self.trial_start_point(trial);
        self.send_row(
            &format!("{base}/frame"),
            point.clone(),
            &rerun::LineStrips2D::new([chart.frame, chart.zero_line])
                .with_colors([color([120, 120, 120])])
                .with_radii([0.003f32]),
        )?;
        let (lines, colors): (Vec<_>, Vec<_>) = chart.bound_lines.into_iter().unzip();
        self.send_row(
            &format!("{base}/bound"),
            point.clone(),
            &rerun::LineStrips2D::new(lines)
                .with_colors(colors.into_iter().map(color))
                .with_radii([0.003f32]),
        )?;
        self.send_row(
            &format!("{base}/curves"),
            point.clone(),
            &rerun::LineStrips2D::new(chart.curves)
                .with_colors((0..dof).map(|i| color(style::joint_color(0, i))))
                .with_radii([0.004f32]),
        )?;
        self.send_row(
            &format!("{base}/legend"),
            point.clone(),
            &rerun::Points2D::new(chart.legend.iter().map(|l| l.position))
                .with_labels(chart.legend.iter().map(|l| l.text.clone()))
                .with_radii([0.02f32])
                .with_show_labels(true)
                .with_colors(chart.legend.iter().map(|l| color(l.color))),
        )?;
        self.send_row(
            &format!("{base}/extent"),
            point.clone(),
            &rerun::Points2D::new(chart.extent)
                .with_radii([0.001f32])
                .with_colors([rerun::Color::from_unmultiplied_rgba(0, 0, 0, 0)]),
        )?;
        let (positions, texts): (Vec<[f32; 2]>, Vec<String>) = chart.labels.into_iter().unzip();
        self.send_row(
            &format!("{base}/labels"),
            point,
            &rerun::Points2D::new(positions)
                .with_labels(texts)
                .with_radii([0.001f32])
                .with_show_labels(true)
                .with_colors([color([220, 220, 220])]),
        )?;
        Ok(())
    }

    fn log_arm(
        &self,
        case: &CaseInfo,
        arm: &Arm,
        trial: usize,
        series: &TrialSeries,
        log_desired: bool,
    ) -> Result<(), RecordingError> {
        let dof = series.dof;
        let samples = series.t.len();
        if arm.kinematics.dof() != dof || series.q.len() < samples * dof || samples == 0 {
            return Ok(());
        }
        let frames =
            super::decimated_indices(samples, super::stride_for(samples, self.config.arm_frames));
        let links = arm.link_names.len();
        let mut translations = vec![Vec::with_capacity(frames.len()); links];
        let mut rotations = vec![Vec::with_capacity(frames.len()); links];
        let mut poses: Vec<Pose<f64>> = Vec::with_capacity(links);
        for &j in &frames {
            poses.clear();
            arm.kinematics
                .link_poses(&series.q[j * dof..(j + 1) * dof], &mut poses);
            for (l, pose) in poses.iter().enumerate().take(links) {
                translations[l].push(to_f32(pose.translation));
                rotations[l].push(rotation_columns(&pose.rotation));
            }
        }
        // The sleeves ride on the parent side: the link's pose with its joint at 0.
        let mut sleeve_translations = vec![Vec::with_capacity(frames.len()); arm.sleeves.len()];
        let mut sleeve_rotations = vec![Vec::with_capacity(frames.len()); arm.sleeves.len()];
        for &j in &frames {
            for (s, sleeve) in arm.sleeves.iter().enumerate() {
                poses.clear();
                arm.kinematics.link_poses(
                    &sleeve.parent_side(&series.q[j * dof..(j + 1) * dof]),
                    &mut poses,
                );
                if let Some(pose) = poses.get(sleeve.link) {
                    sleeve_translations[s].push(to_f32(pose.translation));
                    sleeve_rotations[s].push(rotation_columns(&pose.rotation));
                }
            }
        }
        let sleeve_paths: Vec<String> = arm
            .sleeves
            .iter()
            .map(|s| paths::sleeve(&case.name, &arm.link_names[s.link]))
            .collect();
        let link_paths: Vec<String> = arm
            .link_names
            .iter()
            .map(|name| paths::link(&case.name, name))
            .collect();
        translations.append(&mut sleeve_translations);
        rotations.append(&mut sleeve_rotations);
        for (l, path) in link_paths.iter().chain(&sleeve_paths).enumerate() {
            let transforms = rerun::Transform3D::update_fields()
                .with_many_translation(std::mem::take(&mut translations[l]))
                .with_many_mat3x3(std::mem::take(&mut rotations[l]))
                .columns_of_unit_batches()?;
            self.rec.send_columns(
                path.as_str(),
                [
                    TimeColumn::new_sequence(
                        TRIAL_TIMELINE,
                        std::iter::repeat_n(trial as i64, frames.len()),
                    ),
                    TimeColumn::new_duration_secs(
                        TIME_TIMELINE,
                        frames.iter().map(|&j| series.t[j]),
                    ),
                ],
                transforms,
            )?;
        }

        let path_idx = super::decimated_indices(samples, super::stride_for(samples, 500));
        let end_effector = |q: &[f64]| -> Vec<[f32; 3]> {
            let mut poses = Vec::with_capacity(links);
            path_idx
                .iter()
                .map(|&j| {
                    poses.clear();
                    arm.kinematics
                        .link_poses(&q[j * dof..(j + 1) * dof], &mut poses);
                    match (poses.last(), arm.shapes.last()) {
                        (Some(pose), Some(shape)) => to_f32(arm::link_tip(pose, shape)),
                        _ => [0.0; 3],
                    }
                })
                .collect()
        };
        let arm_path = paths::arm(&case.name);
        if log_desired && series.q_desired.len() >= samples * dof {
            self.rec.log_static(
                format!("{arm_path}/desired_path"),
                &rerun::LineStrips3D::new([end_effector(&series.q_desired)])
                    .with_colors([color(style::DESIRED_PATH_COLOR)])
                    .with_radii([0.004f32]),
            )?;
        }
        self.send_row(
            &format!("{arm_path}/actual_path"),
            self.trial_start_point(trial),
            &rerun::LineStrips3D::new([end_effector(&series.q)])
                .with_colors([color(style::ACTUAL_PATH_COLOR)])
                .with_radii([0.003f32])
                .with_labels([format!("trial {trial}")]),
        )?;
        Ok(())
    }

    fn log_swarm(
        &self,
        case: &CaseInfo,
        swarm: &SwarmBuffer,
        record: &TrialRecord,
    ) -> Result<(), RecordingError> {
        for group in 0..paths::swarm_groups(case.gain_lower.len()) {
            self.log_swarm_group(case, swarm, record, group)?;
        }
        Ok(())
    }

    /// The swarm in gain dimensions `3 group + 1 ..= 3 group + 3`.
    fn log_swarm_group(
        &self,
        case: &CaseInfo,
        swarm: &SwarmBuffer,
        record: &TrialRecord,
        group: usize,
    ) -> Result<(), RecordingError> {
        let path = paths::swarm_group(&case.name, group);
        let point = self.trial_start_point(swarm.trial);
        // Radius relative to the search box, so the cloud reads at any gain scale.
        let extent = case
            .gain_upper
            .iter()
            .zip(&case.gain_lower)
            .skip(3 * group)
            .take(3)
            .map(|(u, l)| (u - l).abs())
            .fold(0.0f64, f64::max)
            .max(1e-6);
        let radius = (0.006 * extent) as f32;
        self.send_row(
            &format!("{path}/particles"),
            point.clone(),
            &rerun::Points3D::new(swarm.positions.iter().map(|p| gain_group(p, group)))
                .with_colors(style::cost_colors(&swarm.costs).into_iter().map(color))
                .with_radii([radius]),
        )?;
        self.send_row(
            &format!("{path}/global_best_path"),
            point.clone(),
            &rerun::LineStrips3D::new([swarm.global_best.iter().map(|p| gain_group(p, group))])
                .with_colors([color(style::GBEST_COLOR)])
                .with_radii([radius * 0.4]),
        )?;
        let chosen = gain_group(&record.gains, group);
        self.send_row(
            &format!("{path}/global_best"),
            point.clone(),
            &rerun::Points3D::new([chosen])
                .with_colors([color(style::GBEST_COLOR)])
                .with_radii([radius * 2.5]),
        )?;
        // The chosen gains' label stands above the middle of the box's top front edge,
        // not at the ball: a ball at a corner of the box (gains at a bound, often) is at
        // the edge of the view, and a label centred on it was cut off there.
        let anchor = chosen_label_anchor(case, group);
        let label = format!(
            "chosen for trial {} (red ball): J = {:.4e}\nM = ({})",
            swarm.trial,
            swarm.global_best_cost,
            record
                .gains
                .iter()
                .map(|g| format!("{g:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
        );
        self.send_row(
            &format!("{path}/chosen_label"),
            point.clone(),
            &rerun::Points3D::new([anchor])
                .with_colors([color(style::GBEST_COLOR)])
                .with_radii([radius * 0.5])
                .with_labels([label])
                .with_show_labels(true),
        )?;
        self.log_cost_legend(&path, point.clone(), case, group, &swarm.costs, radius)?;
        self.send_row(
            &format!("{path}/chosen_leader"),
            point,
            &rerun::LineStrips3D::new([[anchor, chosen]])
                .with_colors([color(style::LEADER_COLOR)])
                .with_radii([radius * 0.15]),
        )?;
        Ok(())
    }

    /// The swarm view's colour legend for the trial's `costs`: a row of particles from the
    /// lowest cost (yellow, left) to the highest (purple, right), labelled with both, above
    /// the search box's top back edge (the view's title says grey is pruned or diverged).
    fn log_cost_legend(
        &self,
        path: &str,
        point: TimePoint,
        case: &CaseInfo,
        group: usize,
        costs: &[f64],
        radius: f32,
    ) -> Result<(), RecordingError> {
        let Some(range) = style::cost_range(costs) else {
            return Ok(());
        };
        let scale = style::cost_scale(range, COST_LEGEND_STEPS);
        let anchors = cost_legend_anchors(case, group, COST_LEGEND_STEPS);
        let last = scale.len() - 1;
        let labels = scale.iter().enumerate().map(|(k, (cost, _))| match k {
            0 => format!("lowest J {cost:.2e}"),
            k if k == last => format!("highest J {cost:.2e}"),
            _ => String::new(),
        });
        self.send_row(
            &format!("{path}/cost_legend"),
            point,
            &rerun::Points3D::new(anchors)
                .with_colors(scale.iter().map(|(_, c)| color(*c)))
                .with_radii([radius * 1.5])
                .with_labels(labels)
                .with_show_labels(true),
        )
    }

    fn log_trial(
        &mut self,
        case: &CaseInfo,
        record: &TrialRecord,
        series: &TrialSeries,
    ) -> Result<(), RecordingError> {
        let Some(ci) = self.case_index(&case.name) else {
            return Ok(());
        };
        self.log_metrics(case, record)?;
        let samples = series.t.len();
        let stride = self
            .config
            .series_stride
            .unwrap_or_else(|| super::stride_for(samples, RecordingConfig::MAX_SERIES_POINTS));
        let index = self.cases[ci].index;
        self.log_signals(
            case,
            index,
            series,
            |s| paths::trial_signal(&case.name, record.trial, s),
            stride,
            &TRIAL_SIGNALS,
        )?;
        self.log_error_chart(case, index, record.trial, series, stride)?;
        let state = &self.cases[ci];
        if let Some(arm) = &state.arm {
            self.log_arm(case, arm, record.trial, series, !state.desired_path_logged)?;
        }
        if let Some(swarm) = state.swarm.as_ref().filter(|s| s.trial == record.trial) {
            self.log_swarm(case, swarm, record)?;
        }
        let state = &mut self.cases[ci];
        let peak = record
            .max_abs_error
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        state.peaks.push((record.trial, peak));
        if record.cost.is_finite() && record.cost > 0.0 {
            let l = record.cost.log10();
            let [lo, hi] = state.log10_cost_range.unwrap_or([l, l]);
            state.log10_cost_range = Some([lo.min(l), hi.max(l)]);
        }
        state.desired_path_logged = true;
        state.swarm = None;
        state.trials_logged += 1;
        match &mut state.last {
            Some((r, s)) => {
                r.clone_from(record);
                s.clone_from(series);
            }
            None => state.last = Some((record.clone(), series.clone())),
        }
        Ok(())
    }

    /// Logs the last trial in full under `/C/last_trial`.
    fn log_last_trial(&mut self, ci: usize) -> Result<(), RecordingError> {
        let Some((record, series)) = self.cases[ci].last.take() else {
            return Ok(());
        };
        let case = self.cases[ci].info.clone();
        let index = self.cases[ci].index;
        self.log_signals(
            &case,
            index,
            &series,
            |s| paths::last_trial_signal(&case.name, s),
            1,
            &SIGNALS,
        )?;
        let state = &self.cases[ci];
        let mut summary = format!(
            "# case `{}`\n\n- schedule: {}\n- robot: {}\n- trials recorded: {}\n- last trial: {} (max |e_i| = {:?})\n- error bound: {}\n",
            case.name,
            case.schedule,
            case.robot,
            state.trials_logged,
            record.trial,
            record.max_abs_error,
            layout::bound_labels(&case).join(", ")
        );
        summary.push_str(&match (state.finished, state.first_converged) {
            (true, Some(k)) => format!("- every joint below the bound from trial {k} on\n"),
            (true, None) => "- never converged below the bound\n".to_string(),
            (false, _) => "- interrupted before the case finished\n".to_string(),
        });
        self.rec.log_static(
            paths::summary(&case.name),
            &rerun::TextDocument::from_markdown(summary),
        )?;
        Ok(())
    }

    /// Finishes the recording: logs each unfinished case's last trial in full,
    /// flushes every destination and completes the file. Call it also after an
    /// interrupted run; the file is readable with all trials logged so far.
    ///
    /// As an [`Observer`], the recording ends in `run_finished` (or when dropped);
    /// `finish` then returns how that went. A file that could not be written
    /// completely is [`RecordingError::Write`] (or [`RecordingError::Finish`]): it
    /// is removed, and an earlier recording at its path stays as it was.
    pub fn finish(mut self) -> Result<RecordingSummary, RecordingError> {
        self.end(false);
        match self.failure.take() {
            Some(err) => Err(err),
            None => Ok(self.summary()),
        }
    }

    /// Ends the recording once (see [`Self::finish`]): its first problem is kept
    /// in `failure` until reported. A file that could not be written is the problem
    /// reported over steps that failed to log (a flush of the failed file is one).
    fn end(&mut self, interrupted: bool) {
        if std::mem::replace(&mut self.ended, true) {
            return;
        }
        let logged = self.finalize(interrupted);
        let closed = self.close();
        self.failure = closed.and(logged).err();
    }

    /// Closes the destinations (the stream lets go of its sinks) and completes the
    /// file: its footer, then the rename from its temporary name into place.
    fn close(&mut self) -> Result<(), RecordingError> {
        self.rec.disconnect();
        match self.file.take() {
            Some(file) => file.finish(),
            None => Ok(()),
        }
    }

    fn summary(&self) -> RecordingSummary {
        RecordingSummary {
            rrd: self.config.rrd.clone(),
            trials: self
                .cases
                .iter()
                .map(|c| (c.info.name.clone(), c.trials_logged))
                .collect(),
            interrupted: self.interrupted,
        }
    }

    /// Logs what an unfinished case still needs and flushes the stream.
    fn finalize(&mut self, interrupted: bool) -> Result<(), RecordingError> {
        self.interrupted = interrupted;
        for ci in 0..self.cases.len() {
            if !self.cases[ci].finished {
                self.interrupted = true;
                let result = self.log_last_trial(ci);
                self.record_error(result);
                let point = self.trial_point(self.cases[ci].trials_logged.saturating_sub(1));
                let msg = format!(
                    "{}: run stopped after {} trial(s)",
                    self.cases[ci].info.name, self.cases[ci].trials_logged
                );
                let result = self.send_row(
                    paths::EVENTS,
                    point,
                    &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN),
                );
                self.record_error(result);
            }
        }
        let flushed = if self.has_grpc {
            self.rec.flush_with_timeout(Duration::from_secs(10))
        } else {
            self.rec.flush_blocking()
        };
        if let Err(err) = flushed {
            self.errors
                .push(format!("flushing the recording failed: {err}"));
        }
        match self.errors.first() {
            Some(first) => Err(RecordingError::Logging {
                count: self.errors.len(),
                first: first.clone(),
            }),
            None => Ok(()),
        }
    }
}

/// A warning on standard error; an unwritable stderr loses it, nothing else.
fn warn(err: &RecordingError) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "warning: recording: {err}");
}

impl Drop for RerunObserver {
    /// Ends the recording if nobody did; a problem nobody asked for is a warning.
    fn drop(&mut self) {
        self.end(false);
        if let Some(err) = self.failure.take() {
            warn(&err);
        }
    }
}

impl Observer for RerunObserver {
    fn case_started(&mut self, case: &CaseInfo) {
        if self.case_index(&case.name).is_some() {
            return;
        }
        let result = self.start_case(case);
        self.record_error(result);
    }

    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        let Some(ci) = self.case_index(&case.name) else {
            return;
        };
        let state = &mut self.cases[ci];
        let buffer = match &mut state.swarm {
            Some(b) if b.trial == swarm.trial => b,
            slot => slot.insert(SwarmBuffer {
                trial: swarm.trial,
                positions: Vec::new(),
                costs: Vec::new(),
                global_best: Vec::new(),
                global_best_cost: f64::INFINITY,
            }),
        };
        buffer
            .positions
            .extend(swarm.positions.iter().map(|p| p.to_vec()));
        // a pruned particle has no exact cost: drawn grey, like a diverged one
        let exact = |(&cost, &pruned): (&f64, &bool)| if pruned { f64::NAN } else { cost };
        buffer
            .costs
            .extend(swarm.costs.iter().zip(swarm.pruned).map(exact));
        buffer.global_best.push(swarm.global_best.to_vec());
        buffer.global_best_cost = swarm.global_best_cost;
    }

    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, series: &TrialSeries) {
        let result = self.log_trial(case, record, series);
        self.record_error(result);
    }

    fn case_certified(&mut self, case: &CaseInfo, certificates: &CaseCertificates) {
        let result = self.log_certificates(case, certificates);
        self.record_error(result);
    }

    fn case_finished(&mut self, case: &CaseInfo, first_converged_trial: Option<usize>) {
        let Some(ci) = self.case_index(&case.name) else {
            return;
        };
        self.cases[ci].finished = true;
        self.cases[ci].first_converged = first_converged_trial;
        let last_trial = self.cases[ci]
            .last
            .as_ref()
            .map(|(r, _)| r.trial)
            .unwrap_or(0);
        let result = self.log_last_trial(ci);
        self.record_error(result);
        // the cost view's axis now spans the case's costs
        let result = self.send_blueprint();
        self.record_error(result);
        let peak = first_converged_trial.and_then(|k| {
            self.cases[ci]
                .peaks
                .iter()
                .find(|(trial, _)| *trial == k)
                .map(|&(_, peak)| (k, peak))
        });
        if let Some((k, peak)) = peak.filter(|(_, p)| p.is_finite()) {
            let result =
                layout::log_first_converged(&self.rec, case, self.cases[ci].index, k, peak);
            self.record_error(result);
        }
        let msg = match first_converged_trial {
            Some(k) => format!(
                "{}: every joint below the error bound from trial {k} on",
                case.name
            ),
            None => format!(
                "{}: not below the error bound within {} trials",
                case.name, case.trials
            ),
        };
        let result = self.send_row(
            paths::EVENTS,
            self.trial_point(last_trial),
            &rerun::TextLog::new(msg),
        );
        self.record_error(result);
    }

    /// Ends the recording (the file is then complete, footer included, so the size
    /// printed is the finished file's). A problem is kept for [`RerunObserver::finish`],
    /// or printed as a warning when the observer is dropped without it.
    fn run_finished(&mut self, interrupted: bool) {
        self.end(interrupted);
        if self.failure.is_some() {
            return;
        }
        if let Some(path) = &self.config.rrd {
            use std::io::Write as _;
            let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
            let _ = writeln!(
                std::io::stderr(),
                "recording: {} ({:.1} MB); open it with `rerun {}`",
                path.display(),
                size as f64 / 1e6,
                path.display()
            );
        }
    }
}
