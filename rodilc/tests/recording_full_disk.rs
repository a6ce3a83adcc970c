//! A disk that fills up while the recording is written: `rodilc run` writes into a
//! small tmpfs mounted in a private mount namespace (`unshare -rm`, as root or in
//! a user namespace), sized so that the result files fit and the recording does not.
//! The run fails with a message naming the recording and the disk being full, the
//! result files are all there, and no partial recording is left.
//!
//! Where `unshare` or the mount is not available the tests say they were skipped;
//! under `CI` that is a failure.

mod common;

use common::cli::{rodilc_command, text, without_timing};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A short run of the paper's experiment: a recording of a few MB, result files
/// of a few hundred kB.
const SHORT: [&str; 15] = [
    "run",
    "experiments/paper.yaml",
    "--quiet",
    "--no-table",
    "--set",
    "trials=2",
    "--set",
    "pso.particles=8",
    "--set",
    "pso.iterations=3",
    "--set",
    "duration=1.0",
    "--output",
    "OUTPUT",
    // the earlier run's folder holds another run's results: replaced on purpose
    "--force",
];

const RESULT_FILES: [&str; 5] = [
    "constant_final_trial.csv",
    "metrics.csv",
    "pso_final_trial.csv",
    "pso_swarm_history.csv",
    "summary.json",
];

fn short_args(output: &Path) -> Vec<String> {
    SHORT
        .iter()
        .map(|a| match *a {
            "OUTPUT" => output.display().to_string(),
            a => a.to_string(),
        })
        .collect()
}

/// Whether a tmpfs can be mounted in a private mount namespace here.
fn tmpfs_available(dir: &Path) -> bool {
    let mount_point = dir.join("probe");
    std::fs::create_dir_all(&mount_point).unwrap();
    let probe = Command::new("unshare")
        .args(["-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs \"$0\""])
        .arg(&mount_point)
        .output();
    let problem = match probe {
        Ok(out) if out.status.success() => return true,
        Ok(out) => format!("cannot mount a tmpfs: {}", text(&out.stderr).trim()),
        Err(err) => format!("cannot run `unshare`: {err}"),
    };
    assert!(
        std::env::var_os("CI").is_none(),
        "CI needs `unshare -rm` and tmpfs mounts for the full-disk tests: {problem}"
    );
    eprintln!("skipped: {problem}");
    false
}

/// The short run on a normal disk, into `dir/reference`: its folder, the size of its
/// result files and of its recording, in bytes.
fn reference_run(dir: &Path) -> (PathBuf, u64, u64) {
    let folder = dir.join("reference");
    let out = rodilc_command(&short_args(&folder)).output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let size = |name: &str| std::fs::metadata(folder.join(name)).unwrap().len();
    let results = RESULT_FILES.iter().map(|f| size(f)).sum();
    let recording = size("recording.rrd");
    assert!(
        recording > 2 * results,
        "the recording ({recording} bytes) must be much larger than the result files \
         ({results} bytes) for a disk to hold these and not that"
    );
    (folder, results, recording)
}

/// The short run with its output folder `disk/out` on a tmpfs of `size_kb` kB
/// mounted at `disk`, `seed`'s files copied in first (an earlier run's); the
/// tmpfs's content is copied to `dir/after` before the namespace goes away.
fn run_on_small_disk(dir: &Path, size_kb: u64, seed: Option<&Path>) -> (Output, PathBuf) {
    let disk = dir.join("disk");
    let after = dir.join("after");
    std::fs::create_dir_all(&disk).unwrap();
    std::fs::create_dir_all(&after).unwrap();
    let script = r#"
        mount -t tmpfs -o "size=${SIZE_KB}k" tmpfs "$DISK" || exit 97
        if [ -n "$SEED" ]; then cp -a "$SEED" "$DISK/out" || exit 98; fi
        "$@"
        status=$?
        cp -a "$DISK/." "$AFTER/" || exit 99
        exit $status
    "#;
    let rodilc = rodilc_command(&short_args(&disk.join("out")));
    let mut command = Command::new("unshare");
    command
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(rodilc.get_program())
        .args(rodilc.get_args())
        .current_dir(rodilc.get_current_dir().unwrap())
        .env("RUST_BACKTRACE", "0")
        .env("SIZE_KB", size_kb.to_string())
        .env("DISK", &disk)
        .env("SEED", seed.map(Path::as_os_str).unwrap_or_default())
        .env("AFTER", &after);
    let out = command.output().unwrap();
    let code = out.status.code();
    assert!(
        !matches!(code, Some(97..=99)),
        "the test's own setup failed ({code:?}): {}",
        text(&out.stderr)
    );
    (out, after)
}

/// The names in `folder`, sorted.
fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The run failed for the recording, with the message and the result files of a
/// complete run (the same as the reference run's: the runs are deterministic).
fn assert_failed_with_complete_results(out: &Output, disk: &Path, after: &Path, reference: &Path) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let rrd = disk.join("out").join("recording.rrd");
    let message = format!(
        "error: cannot write the recording {}: no space left on device\n\
         help: the disk is full: free some space, or record less (`--rrd-stride N`), \
         elsewhere (`--rrd PATH`) or not at all (`--no-rrd`)\n\
         note: the result files were written, this run's recording was removed",
        rrd.display()
    );
    assert!(stderr.contains(&message), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        !stderr.contains("open it with"),
        "a failed recording reported as written: {stderr}"
    );
    // the report still lists the result files
    assert!(text(&out.stdout).contains("summary.json"));
    let summary = std::fs::read_to_string(after.join("out/summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(json["cases"].as_array().map(Vec::len), Some(2), "{summary}");
    // summary.json compared without its `run` block: the runs' start and wall times differ
    let contents = |path: &Path| {
        let bytes = std::fs::read(path).unwrap();
        match String::from_utf8(bytes.clone())
            .ok()
            .and_then(|t| without_timing(&t))
        {
            Some(summary) => summary.into_bytes(),
            None => bytes,
        }
    };
    for file in RESULT_FILES {
        assert!(
            contents(&after.join("out").join(file)) == contents(&reference.join(file)),
            "{file} differs from the complete run's"
        );
    }
    // nothing but the output folder on the disk: no staging folder left
    assert_eq!(names(after), ["out"]);
}

#[test]
fn a_full_disk_fails_the_run_after_writing_the_result_files() {
    let dir = common::cli::scratch("rodilc-full-disk", "fresh");
    if !tmpfs_available(&dir) {
        return;
    }
    let (reference, results, recording) = reference_run(&dir);
    // room for the result files, not for the recording
    let size_kb = (results + recording) / 2 / 1024;
    let (out, after) = run_on_small_disk(&dir, size_kb, None);
    assert_failed_with_complete_results(&out, &dir.join("disk"), &after, &reference);
    // no recording, whole or partial, under any name
    let mut expected = vec![".rodilc.lock"];
    expected.extend(RESULT_FILES);
    assert_eq!(names(&after.join("out")), expected);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_full_disk_leaves_an_earlier_recording_as_it_was() {
    let dir = common::cli::scratch("rodilc-full-disk", "earlier");
    if !tmpfs_available(&dir) {
        return;
    }
    let (reference, results, recording) = reference_run(&dir);
    // the earlier run: its complete recording, and results that are not this run's
    let earlier = dir.join("earlier");
    std::fs::create_dir_all(&earlier).unwrap();
    std::fs::copy(
        reference.join("recording.rrd"),
        earlier.join("recording.rrd"),
    )
    .unwrap();
    std::fs::write(earlier.join("summary.json"), "{}\n").unwrap();
    // beside the earlier recording: room for the result files, not for a second one
    let size_kb = (recording + (results + recording) / 2) / 1024;
    let (out, after) = run_on_small_disk(&dir, size_kb, Some(&earlier));
    let disk = dir.join("disk");
    assert_failed_with_complete_results(&out, &disk, &after, &reference);
    let stderr = text(&out.stderr);
    let kept = format!(
        "this run's recording was removed; {} is still an earlier run's recording",
        disk.join("out/recording.rrd").display()
    );
    assert!(stderr.contains(&kept), "{stderr}");
    assert!(
        std::fs::read(after.join("out/recording.rrd")).unwrap()
            == std::fs::read(reference.join("recording.rrd")).unwrap(),
        "the earlier recording changed"
    );
    let mut expected = vec![".rodilc.lock", "recording.rrd"];
    expected.extend(RESULT_FILES);
    expected.sort();
    assert_eq!(names(&after.join("out")), expected);
    std::fs::remove_dir_all(&dir).unwrap();
}
