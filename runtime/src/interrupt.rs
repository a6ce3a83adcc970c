//! Ctrl-C handling for experiment runs.
//!
//! The first SIGINT only raises a flag: the runner finishes the trial it is
//! simulating, stops, and the observers flush what they recorded (the `.rrd`
//! recording stays readable with every finished trial in it). The process then
//! exits with [`EXIT_CODE`]. A second SIGINT exits at once.
//!
//! The runner polls [`requested`] between trials; nothing here touches the
//! simulation loops.

use std::io::Write as _;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::OnceLock;

/// Exit status after an interrupted run (128 + SIGINT, the shell convention).
pub const EXIT_CODE: i32 = 130;

static REQUESTED: AtomicBool = AtomicBool::new(false);
static SIGNALS: AtomicUsize = AtomicUsize::new(0);
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// Installs the SIGINT handler (idempotent: later calls return the first result).
pub fn install_handler() -> Result<(), String> {
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                // a message that cannot be written (stderr closed) is lost, never a panic
                let mut stderr = std::io::stderr();
                if SIGNALS.fetch_add(1, Ordering::SeqCst) == 0 {
                    REQUESTED.store(true, Ordering::SeqCst);
                    let _ = writeln!(
                        stderr,
                        "\ninterrupted: finishing the current trial, then saving the results \
                         (press Ctrl-C again to abort at once)"
                    );
                } else {
                    let _ = writeln!(stderr, "\naborted");
                    std::process::exit(EXIT_CODE);
                }
            })
            .map_err(|err| format!("cannot install the Ctrl-C handler: {err}"))
        })
        .clone()
}

/// Whether the user asked the run to stop (Ctrl-C or [`request`]).
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Asks the run to stop after the current trial, as a first Ctrl-C does.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}
