//! Running the real `rodilc` binary from the workspace root, as a user would.

use std::path::PathBuf;
use std::process::{Command, Output};

/// The workspace root (where `experiments/` and `robots/` live).
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// `rodilc ARGS` from the workspace root, backtraces off so output is what a user sees.
pub fn rodilc_command<A: AsRef<std::ffi::OsStr>>(args: &[A]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rodilc"));
    cmd.args(args).current_dir(ROOT).env("RUST_BACKTRACE", "0");
    cmd
}

/// Runs `rodilc ARGS` to completion.
pub fn rodilc(args: &[&str]) -> Output {
    rodilc_command(args).output().unwrap()
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh scratch directory for one test (`prefix` keeps test files apart).
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The text of a run's `summary.json` without its `run` block (start time, wall
/// time, threads: the one part that differs between two runs of the same
/// experiment); `None` when it has none.
pub fn without_timing(summary: &str) -> Option<String> {
    let start = summary.find("\n  \"run\": {\n")?;
    let end = start + summary[start..].find("\n  },")?;
    Some(format!(
        "{}{}",
        &summary[..start],
        &summary[end + "\n  },".len()..]
    ))
}
