//! Rerun recording of experiment runs (the data are those of docs/method.md §3–§5).
//!
//! [`RerunObserver`] implements [`runtime::observer::Observer`]: it logs at trial and
//! PSO-iteration granularity, never inside the simulation, and sends every
//! trial's time series as one `send_columns` batch per signal.
//!
//! Timelines: `trial` (sequence, the trial number `k`) and `time` (seconds within
//! a trial). Entity paths, per case `C` (e.g. `pso`, `constant`):
//!
//! | path | content | timelines |
//! | --- | --- | --- |
//! | `/C/metrics/{max_abs_error,rms_error,gains,cost,log10_cost}` | per-trial metrics (one series per joint; `log10_cost` is `log10 J`) | `trial` |
//! | `/C/metrics/first_converged` | a marker at the first trial from which every joint stays below the bound, at that trial's largest `max \|e_i\|` | `trial` |
//! | `/error_bound` | the error bound over the trial range: one series per distinct bound of the joints | `trial` |
//! | `/C/trials/kkk/{q,q_desired,e,ed,u,u_ff,torque}` | trial `k`'s signals, every `stride`-th sample | `time` |
//! | `/C/last_trial/…` | the same and `qd`, `qd_desired`, of the case's last trial, every sample | `time` |
//! | `/C/arm/<link>` | frustum mesh (static) and pose per frame | `trial`, `time` |
//! | `/C/arm/<link>_sleeve`, `/C/arm/<link>/rod` | a prismatic link's sleeve (on the parent side) and rod (static meshes; the sleeve's pose per frame) | `trial`, `time` |
//! | `/C/arm/desired_path`, `/C/arm/actual_path` | end-effector paths | static / `trial` |
//! | `/C/swarm/{particles,global_best_path,global_best,chosen_label,chosen_leader}` | every particle of every PSO iteration of trial `k`, coloured by cost; the chosen gains, their label above the search box and the line joining them (`swarm_M4-M6`, ...: the further gain dimensions) | `trial` |
//! | `/C/swarm/{search_box,axes,axis_labels}` | the PSO search box, its gain axes and their labels beyond the tips | static |
//! | `/C/swarm/cost_legend` | the colour legend of trial `k`'s costs: particles from the lowest (yellow) to the highest (purple), both labelled | `trial` |
//! | `/experiment`, `/robots/<name>` | the experiment and robot files | static |
//! | `/C/error_plot/…` | 2D chart of trial `k`'s errors, follows the `trial` cursor | `trial` |
//! | `/C/summary` | case settings and outcome (markdown) | static |
//! | `/events` | divergence, convergence, interruption | `trial` |
//!
//! Reading a recording back (the `readback` module) is for tests only: it is built with the
//! `readback` feature, which only dev-dependencies enable.

#![warn(missing_docs)]

pub mod arm;
pub mod blueprint;
mod layout;
mod observer;
pub mod plot2d;
#[cfg(feature = "readback")]
pub mod readback;
mod rrd_sink;
mod sinks;
pub mod study;
mod style;

pub use observer::{
    ExperimentDocument, RecordingConfig, RecordingError, RecordingSummary, RerunObserver,
    RobotLookup,
};

/// Default viewer address for `--connect` without a value.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// File name of the recording inside the output folder.
pub const DEFAULT_RRD_NAME: &str = "recording.rrd";

/// Sequence timeline: the trial number.
pub const TRIAL_TIMELINE: &str = "trial";
/// Duration timeline: seconds within a trial.
pub const TIME_TIMELINE: &str = "time";

/// The signals of a trial, as (entity name, series label) pairs.
pub const SIGNALS: [(&str, &str); 9] = [
    ("q", "q"),
    ("q_desired", "q_d"),
    ("qd", "qd"),
    ("qd_desired", "qd_d"),
    ("e", "e"),
    ("ed", "ed"),
    ("u", "u"),
    ("u_ff", "u_ff"),
    ("torque", "Qu"),
];

/// The signals recorded for every trial (the velocities `qd`, `qd_desired` only
/// for the last trial of each case).
pub const TRIAL_SIGNALS: [(&str, &str); 7] = [
    ("q", "q"),
    ("q_desired", "q_d"),
    ("e", "e"),
    ("ed", "ed"),
    ("u", "u"),
    ("u_ff", "u_ff"),
    ("torque", "Qu"),
];

/// Entity paths of the recording (see the module docs).
pub mod paths {
    /// The error bound's series.
    pub const ERROR_BOUND: &str = "/error_bound";
    /// The experiment file's document.
    pub const EXPERIMENT: &str = "/experiment";
    /// The robot files' documents (one per robot under it).
    pub const ROBOTS: &str = "/robots";
    /// Divergence, convergence and interruption messages.
    pub const EVENTS: &str = "/events";

    /// Per-trial metric `name` of `case` (`max_abs_error`, `rms_error`, `gains`, `cost`,
    /// `log10_cost`, `first_converged`).
    pub fn metric(case: &str, name: &str) -> String {
        format!("/{case}/metrics/{name}")
    }
    /// Certificate `name` of `case` (`nominal_rho`, `nominal_norm`, `plant_rho`,
    /// `plant_norm`, `robust_rho`, `robust_norm`), logged at trial 0.
    pub fn certificate(case: &str, name: &str) -> String {
        format!("/{case}/certificates/{name}")
    }
    /// Signal `signal` of trial `trial` of `case` (decimated).
    pub fn trial_signal(case: &str, trial: usize, signal: &str) -> String {
        format!("/{case}/trials/{trial:03}/{signal}")
    }
    /// Signal `signal` of `case`'s last trial, every sample.
    pub fn last_trial_signal(case: &str, signal: &str) -> String {
        format!("/{case}/last_trial/{signal}")
    }
    /// The arm of `case` (its base transform; the links under it).
    pub fn arm(case: &str) -> String {
        format!("/{case}/arm")
    }
    /// Link `link` of `case`'s arm (its mesh or box, its pose per frame).
    pub fn link(case: &str, link: &str) -> String {
        format!("/{case}/arm/{link}")
    }
    /// The sleeve of prismatic link `link`, fixed to its parent; the link's sliding rod is
    /// `<link>/rod`, under the link's own path.
    pub fn sleeve(case: &str, link: &str) -> String {
        format!("/{case}/arm/{link}_sleeve")
    }
    /// `case`'s PSO swarm in gain dimensions `M1 ..= M3`.
    pub fn swarm(case: &str) -> String {
        format!("/{case}/swarm")
    }
    /// The swarm in gain dimensions `M_{3g+1} ..= M_{3g+3}` (`g = group`): group 0 is
    /// [`swarm`], the others (robots with more than three joints) `/<case>/swarm_M4-M6`, ...
    pub fn swarm_group(case: &str, group: usize) -> String {
        if group == 0 {
            swarm(case)
        } else {
            format!("/{case}/swarm_M{}-M{}", 3 * group + 1, 3 * group + 3)
        }
    }
    /// How many groups of three gain dimensions `dims` gains make (at least one).
    pub fn swarm_groups(dims: usize) -> usize {
        dims.div_ceil(3).max(1)
    }
    /// The robot file of robot `name`.
    pub fn robot(name: &str) -> String {
        format!("/robots/{name}")
    }
    /// `case`'s 2D chart of the position errors of the trial at the cursor.
    pub fn error_chart(case: &str) -> String {
        format!("/{case}/error_plot")
    }
    /// `case`'s settings and outcome.
    pub fn summary(case: &str) -> String {
        format!("/{case}/summary")
    }
}

/// The signal named `name` (one of [`SIGNALS`]) of a trial's series.
pub fn signal<'a>(series: &'a runtime::observer::TrialSeries, name: &str) -> Option<&'a [f64]> {
    Some(match name {
        "q" => &series.q,
        "q_desired" => &series.q_desired,
        "qd" => &series.qd,
        "qd_desired" => &series.qd_desired,
        "e" => &series.e,
        "ed" => &series.ed,
        "u" => &series.u,
        "u_ff" => &series.u_ff,
        "torque" => &series.torque,
        _ => return None,
    })
}

/// Sample indices kept with a stride: `0, s, 2s, …` and always the last one.
pub fn decimated_indices(samples: usize, stride: usize) -> Vec<usize> {
    if samples == 0 {
        return Vec::new();
    }
    let stride = stride.max(1);
    let mut idx: Vec<usize> = (0..samples).step_by(stride).collect();
    if idx.last() != Some(&(samples - 1)) {
        idx.push(samples - 1);
    }
    idx
}

/// The smallest stride that keeps at most `max_points + 1` samples of a trial
/// (e.g. 5001 samples at 1 ms, 500 points: every 10th, 501 samples).
pub fn stride_for(samples: usize, max_points: usize) -> usize {
    samples.saturating_sub(1).div_ceil(max_points.max(1)).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_first_and_last_sample() {
        assert_eq!(decimated_indices(10, 4), vec![0, 4, 8, 9]);
        assert_eq!(decimated_indices(9, 4), vec![0, 4, 8]);
        assert_eq!(decimated_indices(3, 1), vec![0, 1, 2]);
        assert_eq!(decimated_indices(1, 7), vec![0]);
        assert!(decimated_indices(0, 3).is_empty());
        assert_eq!(stride_for(5001, 500), 10);
        assert_eq!(stride_for(5002, 500), 11);
        assert_eq!(stride_for(400, 500), 1);
        assert_eq!(decimated_indices(5001, stride_for(5001, 500)).len(), 501);
        assert!(decimated_indices(5002, stride_for(5002, 500)).len() <= 501);
    }
}
