//! The destinations of a recording: an `.rrd` file, a running viewer (`--connect`),
//! a viewer started for the run (`--spawn`).

use super::observer::{RecordingConfig, RecordingError};
use super::rrd_sink::{self, RrdWriter};
use rerun::external::re_uri;
use rerun::sink::{GrpcSink, LogSink};
use runtime::output::temporary_sibling;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The opened sinks of a recording.
pub(crate) struct Destinations {
    pub sinks: Vec<Box<dyn LogSink>>,
    /// The `.rrd` file being written, if any.
    pub file: Option<RrdFile>,
    /// Whether one of them streams to a viewer (which must be flushed at the end).
    pub has_grpc: bool,
    /// Problems that did not stop the recording (e.g. no viewer for `--spawn` while
    /// a file is written anyway).
    pub warnings: Vec<String>,
}

/// The recording file, written under a temporary name (see
/// [`runtime::output::temporary_sibling`]) and put in place by [`RrdFile::finish`]
/// when it is complete.
pub(crate) struct RrdFile {
    /// Where the finished recording goes.
    pub path: PathBuf,
    /// Where it is written until then.
    pub temporary: PathBuf,
    writer: RrdWriter<BufWriter<File>>,
}

impl RrdFile {
    /// Creates the temporary file and the sink that writes into it.
    fn create(path: &Path) -> Result<(Self, rrd_sink::RrdSink<BufWriter<File>>), RecordingError> {
        let failed = |io: std::io::Error| RecordingError::File {
            path: path.to_path_buf(),
            io,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(failed)?;
        }
        let temporary = temporary_sibling(path);
        let file = File::create(&temporary).map_err(failed)?;
        let (sink, writer) = match rrd_sink::rrd_sink(BufWriter::with_capacity(1 << 16, file)) {
            Ok(opened) => opened,
            Err(io) => {
                let _ = std::fs::remove_file(&temporary);
                return Err(failed(io));
            }
        };
        let file = Self {
            path: path.to_path_buf(),
            temporary,
            writer,
        };
        Ok((file, sink))
    }

    /// Ends the file once the recording stream has let go of its sink: writes the
    /// footer, flushes it to the disk and renames it into place. On any failure the
    /// temporary file is removed, and whatever was at the final path (an earlier
    /// run's complete recording) stays as it was.
    pub fn finish(self) -> Result<(), RecordingError> {
        let written = self.writer.finish().and_then(|writer| {
            let file = writer.into_inner().map_err(|e| e.into_error())?;
            // errors the system reports only when the data reach the disk (EIO)
            file.sync_data()
        });
        let result = match written {
            Ok(()) => {
                std::fs::rename(&self.temporary, &self.path).map_err(|io| RecordingError::Finish {
                    path: self.path.clone(),
                    io,
                })
            }
            Err(io) => Err(RecordingError::Write {
                path: self.path.clone(),
                io,
            }),
        };
        if result.is_err() {
            let _ = std::fs::remove_file(&self.temporary);
        }
        result
    }
}

/// Opens every destination `config` asks for; at least one must open.
pub(crate) fn open(config: &RecordingConfig) -> Result<Destinations, RecordingError> {
    // checked before anything is created
    let connect = config.connect.as_deref().map(viewer_uri).transpose()?;
    let mut destinations = Destinations {
        sinks: Vec::new(),
        file: None,
        has_grpc: false,
        warnings: Vec::new(),
    };
    if let Some(path) = &config.rrd {
        let (file, sink) = RrdFile::create(path)?;
        destinations.sinks.push(Box::new(sink));
        destinations.file = Some(file);
    }
    if let Some(uri) = connect {
        destinations.sinks.push(Box::new(GrpcSink::new(uri)));
        destinations.has_grpc = true;
    }
    if config.spawn {
        if let Err(err) = destinations.add_spawned_viewer() {
            if let Some(file) = &destinations.file {
                let _ = std::fs::remove_file(&file.temporary);
            }
            return Err(err);
        }
    }
    if destinations.sinks.is_empty() {
        return Err(RecordingError::NoDestination);
    }
    Ok(destinations)
}

impl Destinations {
    /// Starts a viewer and streams to it; a missing viewer is only a warning when a
    /// file is written anyway.
    fn add_spawned_viewer(&mut self) -> Result<(), RecordingError> {
        match spawn_viewer() {
            Ok(url) => {
                self.sinks.push(Box::new(GrpcSink::new(viewer_uri(&url)?)));
                self.has_grpc = true;
            }
            Err(RecordingError::ViewerNotFound) if !self.sinks.is_empty() => {
                self.warnings.push(format!(
                    "{}; recording to the file only",
                    RecordingError::ViewerNotFound
                ));
            }
            Err(err) => return Err(err),
        }
        Ok(())
    }
}

fn viewer_uri(url: &str) -> Result<re_uri::ProxyUri, RecordingError> {
    let bad = |reason: String| RecordingError::BadUrl {
        url: url.to_string(),
        example: super::DEFAULT_VIEWER_URL,
        reason,
    };
    match url.parse::<re_uri::RedapUri>() {
        Ok(re_uri::RedapUri::Proxy(uri)) => Ok(uri),
        Ok(_) => Err(bad(
            "not a viewer proxy endpoint (it must end in /proxy)".into()
        )),
        Err(err) => Err(bad(err.to_string())),
    }
}

fn spawn_viewer() -> Result<String, RecordingError> {
    match rerun::spawn(&rerun::SpawnOptions::default()) {
        Ok(info) => Ok(format!("rerun+http://127.0.0.1:{}/proxy", info.port)),
        Err(rerun::SpawnError::ExecutableNotFoundInPath { .. })
        | Err(rerun::SpawnError::ExecutableNotFound { .. }) => Err(RecordingError::ViewerNotFound),
        Err(err) => Err(RecordingError::Spawn(err.to_string())),
    }
}
