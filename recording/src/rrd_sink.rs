//! The `.rrd` file sink: Rerun's own encoder (the one its `FileSink` uses) writing
//! into any [`Write`], keeping the first write error so that the end of the run can
//! report it. (Rerun's `FileSink` only logs such an error and stops writing: a full
//! disk left a truncated file behind a run that looked successful.)
//!
//! The recording stream calls [`LogSink::send`] on its own forwarding thread, one
//! message at a time; each is encoded and written there and then, so a slow disk
//! holds the stream back (the backpressure `LogSink` asks for). The sink and its
//! [`RrdWriter`] share the encoder: the recorder keeps the writer and, once the stream
//! has let go of the sink, writes the footer with [`RrdWriter::finish`].

use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use std::io::{self, Write};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

/// What the sink and its writer share.
struct Shared<W: Write> {
    /// `None` once a write failed (nothing more is written) or the file is finished.
    encoder: Option<Encoder<W>>,
    /// The first failure.
    error: Option<io::Error>,
}

impl<W: Write> Shared<W> {
    /// Stops writing after `err`, keeping the first error.
    fn fail(&mut self, err: EncodeError) {
        if let Some(encoder) = self.encoder.take() {
            // unwrapped, the encoder does not try to write its footer when dropped
            drop(encoder.into_inner());
        }
        if self.error.is_none() {
            self.error = Some(io_error(err));
        }
    }
}

/// The I/O error behind an encoder's error; other failures (a message that cannot
/// be encoded) as an error of kind `Other`.
fn io_error(err: EncodeError) -> io::Error {
    match err {
        EncodeError::Write(err) => err,
        other => io::Error::other(format!("cannot encode the recording: {other}")),
    }
}

fn lock<W: Write>(shared: &Mutex<Shared<W>>) -> MutexGuard<'_, Shared<W>> {
    // a panic while encoding leaves the state as consistent as it was: go on
    shared.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The sink given to the recording stream.
pub(crate) struct RrdSink<W: Write> {
    shared: Arc<Mutex<Shared<W>>>,
}

/// The recorder's side of an [`RrdSink`]: the outcome of the whole file.
pub(crate) struct RrdWriter<W: Write> {
    shared: Arc<Mutex<Shared<W>>>,
}

/// A sink writing an `.rrd` stream into `writer` (its header at once) and the
/// writer that finishes it.
pub(crate) fn rrd_sink<W: Write + Send + 'static>(
    writer: W,
) -> io::Result<(RrdSink<W>, RrdWriter<W>)> {
    // Rerun's files are always compressed
    let encoder = Encoder::new_eager(
        CrateVersion::LOCAL,
        EncodingOptions::PROTOBUF_COMPRESSED,
        writer,
    )
    .map_err(io_error)?;
    let shared = Arc::new(Mutex::new(Shared {
        encoder: Some(encoder),
        error: None,
    }));
    Ok((
        RrdSink {
            shared: shared.clone(),
        },
        RrdWriter { shared },
    ))
}

impl<W: Write + Send + 'static> LogSink for RrdSink<W> {
    fn send(&self, msg: LogMsg) {
        let mut shared = lock(&self.shared);
        if let Some(encoder) = shared.encoder.as_mut() {
            if let Err(err) = encoder.append(&msg) {
                shared.fail(err);
            }
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        let mut shared = lock(&self.shared);
        if let Some(encoder) = shared.encoder.as_mut() {
            if let Err(err) = encoder.flush_blocking() {
                shared.fail(err);
            }
        }
        match &shared.error {
            Some(err) => Err(SinkFlushError::failed(format!(
                "cannot write the recording file: {err}"
            ))),
            None => Ok(()),
        }
    }

    /// Like Rerun's `FileSink`: the file is complete only with its footer.
    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl<W: Write> RrdWriter<W> {
    /// Writes the footer and flushes, once the stream sends nothing more: the writer
    /// when every byte of the file was written, else the first error.
    pub fn finish(self) -> io::Result<W> {
        let mut shared = lock(&self.shared);
        if let Some(mut encoder) = shared.encoder.take() {
            match encoder.finish().and_then(|()| encoder.flush_blocking()) {
                Ok(()) => return encoder.into_inner().map_err(io_error),
                Err(err) => {
                    shared.encoder = Some(encoder);
                    shared.fail(err);
                }
            }
        }
        Err(shared
            .error
            .take()
            .unwrap_or_else(|| io::Error::other("the recording file was already finished")))
    }

    /// The first failure so far, if any.
    #[cfg(test)]
    fn failed(&self) -> bool {
        lock(&self.shared).error.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::RecordingStreamBuilder;

    /// A writer into memory that fails with `kind` once it holds `capacity` bytes, as
    /// a full disk does (a write that does not fit writes what fits first).
    #[derive(Clone)]
    struct LimitedWriter {
        bytes: Arc<Mutex<Vec<u8>>>,
        capacity: Arc<Mutex<usize>>,
        kind: io::ErrorKind,
        /// Writes tried once full.
        refused: Arc<Mutex<usize>>,
    }

    impl LimitedWriter {
        fn new(capacity: usize, kind: io::ErrorKind) -> Self {
            Self {
                bytes: Arc::default(),
                capacity: Arc::new(Mutex::new(capacity)),
                kind,
                refused: Arc::default(),
            }
        }
        fn len(&self) -> usize {
            self.bytes.lock().unwrap().len()
        }
        /// No room for anything more.
        fn fill(&self) {
            *self.capacity.lock().unwrap() = self.len();
        }
        fn refused(&self) -> usize {
            *self.refused.lock().unwrap()
        }
    }

    impl Write for LimitedWriter {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            let mut bytes = self.bytes.lock().unwrap();
            let room = *self.capacity.lock().unwrap() - bytes.len();
            if room == 0 && !buf.is_empty() {
                *self.refused.lock().unwrap() += 1;
                return Err(io::Error::from(self.kind));
            }
            let n = room.min(buf.len());
            bytes.extend_from_slice(&buf[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    /// A recording stream whose only sink writes into `writer`.
    fn stream(writer: &LimitedWriter) -> (rerun::RecordingStream, RrdWriter<LimitedWriter>) {
        let (sink, file) = rrd_sink(writer.clone()).unwrap();
        let sinks: Vec<Box<dyn LogSink>> = vec![Box::new(sink)];
        let rec = RecordingStreamBuilder::new("rrd_sink_test")
            .set_sinks(sinks)
            .unwrap();
        (rec, file)
    }

    /// Logs `rows` rows of 1000 points each and flushes; whether the flush succeeded.
    fn log_rows(rec: &rerun::RecordingStream, rows: usize) -> bool {
        for i in 0..rows {
            rec.set_time_sequence("step", i as i64);
            let points: Vec<[f32; 3]> = (0..1000).map(|j| [i as f32, j as f32, 0.5]).collect();
            rec.log("points", &rerun::Points3D::new(points)).unwrap();
        }
        rec.flush_blocking().is_ok()
    }

    #[test]
    fn a_complete_file_has_every_message_and_the_footer() {
        let writer = LimitedWriter::new(usize::MAX, io::ErrorKind::StorageFull);
        let (rec, file) = stream(&writer);
        assert!(log_rows(&rec, 20));
        // as the recorder does: the stream lets go of the sink, then the file ends
        rec.disconnect();
        let written = file.finish().unwrap();
        let bytes = written.bytes.lock().unwrap().clone();
        // the stream footer ends the file: magic, identifier, one footer entry
        assert!(
            bytes.ends_with(b"RRF2FOOT\x01\x00\x00\x00"),
            "no stream footer at the end"
        );
        let messages = DecoderApp::decode_eager(&bytes[..]).unwrap();
        let mut points = 0;
        for msg in messages {
            if let LogMsg::ArrowMsg(_, arrow) = msg.unwrap() {
                points += arrow.batch.num_rows();
            }
        }
        assert!(points >= 20, "{points} rows decoded");
    }

    #[test]
    fn a_full_disk_is_the_error_of_the_file_and_nothing_is_written_after_it() {
        let writer = LimitedWriter::new(50_000, io::ErrorKind::StorageFull);
        let (rec, file) = stream(&writer);
        assert!(!log_rows(&rec, 200), "flushing a failed file succeeded");
        assert!(file.failed());
        rec.disconnect();
        assert_eq!(writer.len(), 50_000, "not written up to the limit");
        let err = file.finish().err().unwrap();
        assert_eq!(err.kind(), io::ErrorKind::StorageFull);
        // the first refused write was the last one tried: no later message, no footer
        assert_eq!(writer.refused(), 1);
    }

    #[test]
    fn a_footer_that_does_not_fit_is_an_error_too() {
        let writer = LimitedWriter::new(usize::MAX, io::ErrorKind::FileTooLarge);
        let (rec, file) = stream(&writer);
        assert!(log_rows(&rec, 5), "the messages fit");
        rec.disconnect();
        writer.fill();
        let err = file.finish().err().unwrap();
        assert_eq!(err.kind(), io::ErrorKind::FileTooLarge);
        assert_eq!(writer.refused(), 1);
    }

    #[test]
    fn a_header_that_cannot_be_written_fails_at_once() {
        let writer = LimitedWriter::new(0, io::ErrorKind::PermissionDenied);
        let err = rrd_sink(writer).err().unwrap();
        assert_eq!(err.kind(), io::ErrorKind::PermissionDenied);
    }
}
