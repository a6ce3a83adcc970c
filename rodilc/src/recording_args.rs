//! Command-line options of the Rerun recording, resolved into a
//! [`recording::RecordingConfig`], and what a recording that could not be written
//! says about them.

use recording::{
    RecordingConfig, RecordingError, RecordingSummary, DEFAULT_RRD_NAME, DEFAULT_VIEWER_URL,
};
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// Where a run's Rerun recording goes.
#[derive(Clone, Debug, Default, PartialEq, Eq, clap::Args)]
pub struct RecordingArgs {
    /// Write the Rerun recording to PATH (default: recording.rrd in the output folder)
    #[arg(long, value_name = "PATH", conflicts_with = "no_rrd")]
    pub rrd: Option<PathBuf>,
    /// Do not write a Rerun recording file
    #[arg(long)]
    pub no_rrd: bool,
    /// Start a Rerun viewer (the `rerun` binary on PATH) and stream the run to it live
    #[arg(long)]
    pub spawn: bool,
    /// Stream the run live to a running Rerun viewer [default URL: rerun+http://127.0.0.1:9876/proxy]
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_VIEWER_URL)]
    pub connect: Option<String>,
    /// Record every N-th control sample of each trial's signals (default: at most
    /// 500 samples per trial); the last trial of each case is always recorded in full
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub rrd_stride: Option<u64>,
}

/// The recording destinations resolved against the run's output folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordingPlan {
    pub rrd: Option<PathBuf>,
    pub spawn: bool,
    pub connect: Option<String>,
    pub stride: Option<usize>,
}

impl RecordingArgs {
    /// Destinations for a run writing into `output_dir`.
    pub fn plan(&self, output_dir: &Path) -> RecordingPlan {
        let rrd = if self.no_rrd {
            None
        } else {
            Some(
                self.rrd
                    .clone()
                    .unwrap_or_else(|| output_dir.join(DEFAULT_RRD_NAME)),
            )
        };
        RecordingPlan {
            rrd,
            spawn: self.spawn,
            connect: self.connect.clone(),
            stride: self.rrd_stride.map(|n| n as usize),
        }
    }
}

impl RecordingPlan {
    /// Whether anything is to be recorded at all.
    pub fn is_active(&self) -> bool {
        self.rrd.is_some() || self.spawn || self.connect.is_some()
    }

    /// The recorder's configuration for a recording named `recording_name`.
    pub fn config(&self, recording_name: &str) -> RecordingConfig {
        RecordingConfig {
            recording_name: recording_name.to_string(),
            rrd: self.rrd.clone(),
            spawn: self.spawn,
            connect: self.connect.clone(),
            series_stride: self.stride,
            arm_frames: RecordingConfig::ARM_FRAMES,
        }
    }
}

/// A recording whose file could not be written or put in place: the run fails.
#[derive(Debug)]
pub struct RecordingFailure {
    error: RecordingError,
    /// The recording file's path holds an earlier run's recording (the failed one is
    /// never put there).
    earlier_kept: Option<PathBuf>,
}

/// The problem of a recording that fails the run: its file could not be created,
/// written or put in place. Other problems (steps that failed to log, a viewer
/// that went away) are printed as warnings.
pub fn failure(outcome: Result<RecordingSummary, RecordingError>) -> Option<RecordingFailure> {
    let error = outcome.err()?;
    let path = match &error {
        RecordingError::File { path, .. }
        | RecordingError::Write { path, .. }
        | RecordingError::Finish { path, .. } => path,
        _ => {
            errln!("warning: recording: {error}");
            return None;
        }
    };
    let earlier_kept = path.exists().then(|| path.clone());
    Some(RecordingFailure {
        error,
        earlier_kept,
    })
}

impl RecordingFailure {
    /// The error and its `help:` and `note:` lines (what to do, what was kept).
    pub fn message(&self, results_written: bool) -> String {
        let kind = self.error.io_error().map(std::io::Error::kind);
        let less =
            "record less (`--rrd-stride N`), elsewhere (`--rrd PATH`) or not at all (`--no-rrd`)";
        let help = match kind {
            Some(ErrorKind::StorageFull) => format!("the disk is full: free some space, or {less}"),
            Some(ErrorKind::QuotaExceeded) => {
                format!("the disk quota is used up: free some space, or {less}")
            }
            Some(ErrorKind::FileTooLarge) => {
                format!("the file system refuses a file that large: {less}")
            }
            _ => "record elsewhere (`--rrd PATH`) or not at all (`--no-rrd`)".to_string(),
        };
        let mut note = String::from("this run's recording was removed");
        if results_written {
            note.insert_str(0, "the result files were written, ");
        }
        if let Some(path) = &self.earlier_kept {
            note.push_str(&format!(
                "; {} is still an earlier run's recording",
                path.display()
            ));
        }
        format!("{}\nhelp: {help}\nnote: {note}", self.error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        recording: RecordingArgs,
    }

    fn parse(args: &[&str]) -> Result<RecordingArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("rodilc").chain(args.iter().copied()))
            .map(|c| c.recording)
    }

    #[test]
    fn default_writes_into_the_output_folder() {
        let plan = parse(&[]).unwrap().plan(Path::new("out/paper"));
        assert_eq!(plan.rrd, Some(PathBuf::from("out/paper/recording.rrd")));
        assert!(!plan.spawn);
        assert_eq!(plan.connect, None);
        assert!(plan.is_active());
    }

    #[test]
    fn flags_choose_the_destinations() {
        let plan = parse(&["--rrd", "x.rrd", "--spawn"])
            .unwrap()
            .plan(Path::new("o"));
        assert_eq!(plan.rrd, Some(PathBuf::from("x.rrd")));
        assert!(plan.spawn);

        let plan = parse(&["--no-rrd"]).unwrap().plan(Path::new("o"));
        assert_eq!(plan.rrd, None);
        assert!(!plan.is_active());

        let plan = parse(&["--no-rrd", "--connect"])
            .unwrap()
            .plan(Path::new("o"));
        assert_eq!(plan.connect.as_deref(), Some(DEFAULT_VIEWER_URL));
        assert!(plan.is_active());

        let args = parse(&[
            "--connect",
            "rerun+http://10.0.0.2:9000/proxy",
            "--rrd-stride",
            "3",
        ])
        .unwrap();
        assert_eq!(
            args.connect.as_deref(),
            Some("rerun+http://10.0.0.2:9000/proxy")
        );
        assert_eq!(args.plan(Path::new("o")).stride, Some(3));
    }

    #[test]
    fn contradictory_or_bad_flags_are_rejected() {
        let err = parse(&["--rrd", "x.rrd", "--no-rrd"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--no-rrd"), "{err}");
        let err = parse(&["--rrd-stride", "0"]).unwrap_err().to_string();
        assert!(err.contains("--rrd-stride"), "{err}");
    }

    fn write_failure(path: &Path, kind: ErrorKind) -> RecordingFailure {
        failure(Err(RecordingError::Write {
            path: path.to_path_buf(),
            io: std::io::Error::from(kind),
        }))
        .unwrap()
    }

    #[test]
    fn a_full_disk_says_what_to_do_and_what_was_kept() {
        let path = Path::new("/nonexistent/out/recording.rrd");
        let enospc = std::io::Error::from_raw_os_error(28);
        let full = failure(Err(RecordingError::Write {
            path: path.to_path_buf(),
            io: enospc,
        }))
        .unwrap();
        assert_eq!(
            full.message(true),
            "cannot write the recording /nonexistent/out/recording.rrd: no space left on device\n\
             help: the disk is full: free some space, or record less (`--rrd-stride N`), \
             elsewhere (`--rrd PATH`) or not at all (`--no-rrd`)\n\
             note: the result files were written, this run's recording was removed"
        );
        assert!(full
            .message(false)
            .ends_with("\nnote: this run's recording was removed"));
        let quota = write_failure(path, ErrorKind::QuotaExceeded).message(true);
        assert!(quota.contains("help: the disk quota is used up"), "{quota}");
        let large = write_failure(path, ErrorKind::FileTooLarge).message(true);
        assert!(
            large.contains("help: the file system refuses a file that large"),
            "{large}"
        );
        let denied = write_failure(path, ErrorKind::PermissionDenied).message(true);
        assert!(
            denied.contains(": permission denied\nhelp: record elsewhere (`--rrd PATH`)"),
            "{denied}"
        );
    }

    #[test]
    fn an_earlier_recording_left_in_place_is_named() {
        let dir = std::env::temp_dir().join(format!("rodilc-failure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("recording.rrd");
        std::fs::write(&path, "earlier").unwrap();
        let message = write_failure(&path, ErrorKind::StorageFull).message(true);
        assert!(
            message.ends_with(&format!(
                "this run's recording was removed; {} is still an earlier run's recording",
                path.display()
            )),
            "{message}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn only_a_file_that_could_not_be_written_fails_the_run() {
        let logging = RecordingError::Logging {
            count: 1,
            first: "a chunk".into(),
        };
        assert!(failure(Err(logging)).is_none());
        let summary = RecordingSummary {
            rrd: None,
            trials: Vec::new(),
            interrupted: false,
        };
        assert!(failure(Ok(summary)).is_none());
    }
}
