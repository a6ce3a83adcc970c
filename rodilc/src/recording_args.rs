//! Command-line options of the Rerun recording, resolved into a
//! [`recording::RecordingConfig`].

use recording::{RecordingConfig, DEFAULT_RRD_NAME, DEFAULT_VIEWER_URL};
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
}
