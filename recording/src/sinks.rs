//! The destinations of a recording: an `.rrd` file, a running viewer (`--connect`),
//! a viewer started for the run (`--spawn`).

use super::observer::{RecordingConfig, RecordingError};
use rerun::external::re_uri;
use rerun::sink::{FileSink, GrpcSink, LogSink};
use runtime::output::temporary_sibling;

/// The opened sinks of a recording.
pub(crate) struct Destinations {
    pub sinks: Vec<Box<dyn LogSink>>,
    /// Whether one of them streams to a viewer (which must be flushed at the end).
    pub has_grpc: bool,
    /// Problems that did not stop the recording (e.g. no viewer for `--spawn` while
    /// a file is written anyway).
    pub warnings: Vec<String>,
}

/// Opens every destination `config` asks for; at least one must open.
pub(crate) fn open(config: &RecordingConfig) -> Result<Destinations, RecordingError> {
    let mut warnings = Vec::new();
    let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
    if let Some(path) = &config.rrd {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|err| RecordingError::File {
                path: path.clone(),
                source: rerun::sink::FileSinkError::CreateFile {
                    source: err,
                    path: path.clone(),
                },
            })?;
        }
        // written under a temporary name, renamed into place when the run ends
        let sink =
            FileSink::new(temporary_sibling(path)).map_err(|source| RecordingError::File {
                path: path.clone(),
                source,
            })?;
        sinks.push(Box::new(sink));
    }
    let mut has_grpc = false;
    if let Some(url) = &config.connect {
        sinks.push(Box::new(GrpcSink::new(viewer_uri(url)?)));
        has_grpc = true;
    }
    if config.spawn {
        match spawn_viewer() {
            Ok(url) => {
                sinks.push(Box::new(GrpcSink::new(viewer_uri(&url)?)));
                has_grpc = true;
            }
            Err(RecordingError::ViewerNotFound) if !sinks.is_empty() => {
                warnings.push(format!(
                    "{}; recording to the file only",
                    RecordingError::ViewerNotFound
                ));
            }
            Err(err) => return Err(err),
        }
    }
    if sinks.is_empty() {
        return Err(RecordingError::NoDestination);
    }
    Ok(Destinations {
        sinks,
        has_grpc,
        warnings,
    })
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
