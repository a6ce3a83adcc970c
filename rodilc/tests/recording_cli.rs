//! `rodilc run` writes a Rerun recording: read back with Rerun's own
//! decoder, its values equal the run's `summary.json` and final-trial CSV; the
//! recording flags work; Ctrl-C leaves a readable recording of the trials done.

mod common;

use common::cli::{rodilc_command, text, ROOT};

use recording::paths;
use recording::readback::Recording;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A short version of the paper's experiment (same robot, both cases).
const SHORT: [&str; 8] = [
    "--set",
    "trials=3",
    "--set",
    "pso.particles=8",
    "--set",
    "pso.iterations=3",
    "--set",
    "duration=1.0",
];

/// `--spawn` uses Rerun's default port, 9876: the tests that spawn take turns,
/// and need it free (a viewer already there would receive the run instead).
static DEFAULT_VIEWER_PORT: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn lock_default_viewer_port() -> std::sync::MutexGuard<'static, ()> {
    let guard = DEFAULT_VIEWER_PORT
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    assert!(
        std::net::TcpListener::bind(("127.0.0.1", 9876)).is_ok(),
        "port 9876 is taken (a Rerun viewer running?): the --spawn tests need it free"
    );
    guard
}

/// `rodilc` arguments of the short run into `out`, then `extra`.
fn short_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let out = out.display().to_string();
    let head = [
        "run",
        "experiments/paper.yaml",
        "--quiet",
        "--no-table",
        "--output",
        &out,
    ];
    head.iter()
        .chain(&SHORT)
        .chain(extra)
        .map(|a| a.to_string())
        .collect()
}

fn short_run(out: &Path, extra: &[&str]) -> Output {
    let output = rodilc_command(&short_args(out, extra)).output().unwrap();
    assert!(
        output.status.success(),
        "rodilc failed: {}\n{}",
        text(&output.stdout),
        text(&output.stderr)
    );
    output
}

fn json_f64(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::INFINITY) // null: the cost of a diverged trial
}

fn json_vec(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(json_f64).collect()
}

/// Bit-equal: summary.json holds the shortest exact decimal of every value, and
/// serde_json's `float_roundtrip` reads it back exactly.
fn assert_same(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(
            g.to_bits(),
            w.to_bits(),
            "{what}: recorded {g}, summary.json {w}"
        );
    }
}

/// Columns of a CSV file by header name.
fn csv_columns(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, v) in line.split(',').enumerate() {
            cols[c].push(v.parse::<f64>().unwrap());
        }
    }
    (header, cols)
}

fn column<'a>(header: &[String], cols: &'a [Vec<f64>], name: &str) -> &'a [f64] {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    &cols[i]
}

/// Checks that the recording's metrics equal `summary.json`, trial by trial.
fn check_metrics_against_summary(rec: &Recording, summary: &Value) -> Vec<(String, usize)> {
    let mut counts = Vec::new();
    for case in summary["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let trials = case["trials"].as_array().unwrap();
        for (metric, key) in [
            ("max_abs_error", "max_abs_error"),
            ("rms_error", "rms_error"),
            ("gains", "gains"),
        ] {
            let rows = rec.scalars(&paths::metric(name, metric), "trial");
            assert_eq!(
                rows.len(),
                trials.len(),
                "{name} {metric}: rows vs summary.json trials"
            );
            for (row, t) in rows.iter().zip(trials) {
                assert_eq!(row.time, t["trial"].as_i64());
                assert_same(
                    &row.values,
                    &json_vec(&t[key]),
                    &format!("{name} {metric} trial {}", t["trial"]),
                );
            }
        }
        let rows = rec.scalars(&paths::metric(name, "cost"), "trial");
        assert_eq!(rows.len(), trials.len());
        for (row, t) in rows.iter().zip(trials) {
            assert_same(
                &row.values,
                &[json_f64(&t["cost"])],
                &format!("{name} cost"),
            );
        }
        counts.push((name.to_string(), trials.len()));
    }
    counts
}

#[test]
fn the_recording_holds_the_values_of_summary_json_and_the_final_trial_csv() {
    let dir = common::cli::scratch("rodilc-rec", "values");
    let out = short_run(&dir, &[]);
    let stderr = text(&out.stderr);
    let rrd = dir.join("recording.rrd");
    assert!(
        stderr.contains(&format!("recording: {}", rrd.display())),
        "{stderr}"
    );
    // the size reported is that of the finished file (footer included)
    let size = std::fs::metadata(&rrd).unwrap().len() as f64 / 1e6;
    assert!(
        stderr.contains(&format!("recording: {} ({size:.1} MB)", rrd.display())),
        "{size:.1} MB on disk: {stderr}"
    );
    let rec = Recording::read(&rrd).unwrap();
    check_recording_against_outputs(&rec, &dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Checks a recording of [`short_run`] against the run's `summary.json` and
/// final-trial CSVs in `dir`: metrics, signals, swarm, documents, arm.
fn check_recording_against_outputs(rec: &Recording, dir: &Path) {
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();

    let counts = check_metrics_against_summary(rec, &summary);
    assert_eq!(
        counts,
        vec![("pso".to_string(), 4), ("constant".to_string(), 4)]
    );

    // The final trial, sample by sample, equals <case>_final_trial.csv.
    for case in ["pso", "constant"] {
        let (header, cols) = csv_columns(&dir.join(format!("{case}_final_trial.csv")));
        let t = column(&header, &cols, "t");
        assert_eq!(t.len(), 1001, "1 s at 1 ms");
        for (signal, prefix) in [
            ("q_desired", "q_d"),
            ("q", "q"),
            ("e", "e"),
            ("u", "u"),
            ("torque", "torque"),
        ] {
            let rows = rec.scalars(&paths::last_trial_signal(case, signal), "time");
            assert_eq!(rows.len(), t.len(), "{case} {signal}");
            for (j, row) in rows.iter().enumerate() {
                assert_eq!(
                    row.time,
                    Some((t[j] * 1e9).round() as i64),
                    "{case} {signal} time of sample {j}"
                );
                for (i, value) in row.values.iter().enumerate() {
                    let want = column(&header, &cols, &format!("{prefix}_{}", i + 1))[j];
                    assert_eq!(*value, want, "{case} {signal}_{} at sample {j}", i + 1);
                }
            }
        }
        // Every trial's signals are there too (decimated).
        for k in 0..4 {
            let rows = rec.scalars(&paths::trial_signal(case, k, "e"), "time");
            assert_eq!(
                rows.len(),
                501,
                "{case} trial {k}: 1001 samples, every 2nd kept"
            );
        }
    }

    // The swarm: every particle of every evaluation (the initial swarm and 3
    // updates) per learning trial of the PSO case.
    let particles = rec.vec3_rows(
        &format!("{}/particles", paths::swarm("pso")),
        "Points3D:positions",
        "trial",
    );
    assert_eq!(
        particles.iter().map(|r| r.time).collect::<Vec<_>>(),
        vec![Some(1), Some(2), Some(3)]
    );
    for row in &particles {
        assert_eq!(row.values.len(), 8 * (3 + 1));
        for p in &row.values {
            assert!(
                p[0] >= 0.0
                    && p[0] <= 1.0
                    && p[1] >= 0.0
                    && p[1] <= 0.5
                    && p[2] >= 0.0
                    && p[2] <= 0.3,
                "{p:?} outside the PSO box"
            );
        }
    }
    // The chosen gains are the global best shown.
    let best = rec.vec3_rows(
        &format!("{}/global_best", paths::swarm("pso")),
        "Points3D:positions",
        "trial",
    );
    let pso_trials = summary["cases"][0]["trials"].as_array().unwrap();
    for row in &best {
        let gains = json_vec(&pso_trials[row.time.unwrap() as usize]["gains"]);
        let want: Vec<f32> = gains.iter().map(|&g| g as f32).collect();
        assert_eq!(row.values[0].to_vec(), want);
    }

    // Documents: the experiment file as run and the robot file.
    let experiment = rec.text_document(paths::EXPERIMENT).unwrap();
    let file = std::fs::read_to_string(Path::new(ROOT).join("experiments/paper.yaml")).unwrap();
    assert!(experiment.contains(file.trim_end()));
    assert!(experiment.contains("`trials=3`"), "{experiment}");
    let robot = rec.text_document(&paths::robot("paper_arm")).unwrap();
    let robot_file =
        std::fs::read_to_string(Path::new(ROOT).join("robots/paper_arm.yaml")).unwrap();
    assert!(robot.contains(robot_file.trim_end()));
    assert!(!rec.blueprint.is_empty() && rec.blueprint_activations > 0);
    assert_eq!(rec.recording_name.as_deref(), Some("paper"));
    // The arm: one mesh per link, animated on both timelines.
    for link in ["link1", "link2", "link3"] {
        assert_eq!(
            rec.row_count(&paths::link("pso", link), "Mesh3D:vertex_positions"),
            1
        );
        assert!(!rec
            .vec3_rows(&paths::link("pso", link), "Transform3D:translation", "time")
            .is_empty());
    }
}

#[test]
fn recording_flags_choose_the_file_or_none() {
    let dir = common::cli::scratch("rodilc-rec", "flags");
    short_run(&dir, &["--no-rrd", "--set", "trials=1"]);
    assert!(dir.join("summary.json").exists());
    assert!(
        !dir.join("recording.rrd").exists(),
        "--no-rrd wrote a recording"
    );

    let custom = dir.join("elsewhere/run.rrd");
    let custom_arg = custom.display().to_string();
    short_run(&dir, &["--rrd", &custom_arg, "--set", "trials=1"]);
    assert!(!dir.join("recording.rrd").exists());
    let rec = Recording::read(&custom).unwrap();
    assert_eq!(
        rec.scalars(&paths::metric("pso", "max_abs_error"), "trial")
            .len(),
        2
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn spawn_without_a_viewer_says_how_to_install_it_and_still_writes_the_file() {
    let _port = lock_default_viewer_port();
    let dir = common::cli::scratch("rodilc-rec", "spawn");
    let args = short_args(&dir, &["--spawn", "--set", "trials=1"]);
    let out = rodilc_command(&args)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("the rerun viewer (`rerun`) was not found on PATH"),
        "{err}"
    );
    assert!(err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(
        err.contains("cargo install rerun-cli --version 0.36.3 --locked"),
        "{err}"
    );
    assert!(Recording::read(&dir.join("recording.rrd")).is_ok());

    // Without a file to fall back on, it is an error.
    let out = rodilc_command(&args)
        .arg("--no-rrd")
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("was not found on PATH") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ctrl_c_stops_after_the_current_trial_and_leaves_a_readable_recording() {
    let dir = common::cli::scratch("rodilc-rec", "ctrl-c");
    let out_arg = dir.display().to_string();
    // Long enough that it is still running when interrupted.
    let mut child = rodilc_command(&[
        "run",
        "experiments/paper.yaml",
        "--quiet",
        "--no-table",
        "--output",
        &out_arg,
        "--set",
        "trials=400",
        "--set",
        "pso.particles=8",
        "--set",
        "pso.iterations=3",
    ])
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    // Wait until a few trials are in the recording, then interrupt. While the run
    // goes on the recording is written under a temporary name (the finished file is
    // renamed into place), so `recording.rrd` itself never exists half-written.
    let rrd = dir.join("recording.rrd");
    let partial = dir.join(format!(".recording.rrd.{}.tmp", child.id()));
    let started = Instant::now();
    while std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0) < 2_000_000 {
        assert!(
            !rrd.exists(),
            "a half-written recording under the real name"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no recording written"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(runtime::interrupt::EXIT_CODE),
        "{err}"
    );
    assert!(err.contains("interrupted"), "{err}");

    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let rec = Recording::read(&rrd).unwrap();
    let counts = check_metrics_against_summary(&rec, &summary);
    assert_eq!(counts.len(), 1, "interrupted in the first case: {counts:?}");
    assert!(counts[0].1 >= 1 && counts[0].1 < 401, "{counts:?}");
    // The last finished trial is there in full and is the final trial CSV.
    let (header, cols) = csv_columns(&dir.join("pso_final_trial.csv"));
    let e = rec.scalars(&paths::last_trial_signal("pso", "e"), "time");
    assert_eq!(e.len(), column(&header, &cols, "t").len());
    assert_eq!(
        e.last().unwrap().values[0],
        *column(&header, &cols, "e_1").last().unwrap()
    );
    let events = rec.strings(paths::EVENTS, "TextLog:text", "trial");
    assert!(
        events.iter().any(|e| e.contains("run stopped after")),
        "{events:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The real Rerun viewer binary (`pip install rerun-sdk==0.36.3`), when on PATH.
///
/// CI installs it (`.ci/run`), so there a missing viewer fails the test; on a
/// developer's machine without it the live-streaming tests say so and pass.
fn real_viewer() -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let found = std::env::split_paths(&path)
        .map(|dir| dir.join("rerun"))
        .find(|candidate| {
            Command::new(candidate)
                .arg("--version")
                .output()
                .is_ok_and(|out| out.status.success() && text(&out.stdout).contains("0.36"))
        });
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs the rerun 0.36 viewer on PATH: pip install rerun-sdk==0.36.3"
        );
        eprintln!("skipped: no rerun 0.36 viewer on PATH (pip install rerun-sdk==0.36.3)");
    }
    found
}

/// Waits until a TCP port accepts connections.
fn wait_for_port(port: u16, viewer: &mut std::process::Child) {
    let started = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            viewer.try_wait().unwrap().is_none(),
            "the viewer exited before listening on port {port}"
        );
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the viewer never listened on port {port}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Waits until `file` has stopped growing: the viewer has saved what it received.
fn wait_until_saved(file: &Path) {
    let started = Instant::now();
    let mut last = (0, Instant::now());
    while started.elapsed() < Duration::from_secs(60) {
        let len = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0);
        if len != last.0 {
            last = (len, Instant::now());
        } else if len > 0 && last.1.elapsed() > Duration::from_secs(2) {
            return;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Whether process `pid` is running (neither gone nor a zombie).
fn running(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        !stat
            .rsplit(')')
            .next()
            .unwrap_or("")
            .trim_start()
            .starts_with('Z')
    })
}

/// Stops a viewer, the leader of its own process group (pip's `rerun` is a
/// Python launcher running the real binary), with Ctrl-C, then makes sure no
/// process of the group is left.
fn interrupt(pid: &str) {
    let group = format!("-{pid}");
    let _ = Command::new("kill").args(["-INT", "--", &group]).status();
    let deadline = Instant::now() + Duration::from_secs(20);
    while running(pid) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = Command::new("kill")
        .args(["-KILL", "--", &group])
        .stderr(Stdio::null())
        .status();
}

fn free_port() -> u16 {
    std::net::TcpListener::bind(("127.0.0.1", 0))
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn connect_streams_the_whole_run_to_a_running_viewer() {
    let Some(rerun) = real_viewer() else { return };
    let dir = common::cli::scratch("rodilc-rec", "connect");
    let received = dir.join("received.rrd");
    let port = free_port();
    // A headless viewer process: its gRPC server saves what it receives.
    let mut viewer = Command::new(&rerun);
    std::os::unix::process::CommandExt::process_group(&mut viewer, 0);
    let mut viewer = viewer
        .args(["--port", &port.to_string(), "--save"])
        .arg(&received)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_port(port, &mut viewer);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    short_run(&dir, &["--no-rrd", "--connect", &url]);
    wait_until_saved(&received);
    interrupt(&viewer.id().to_string());
    viewer.wait().unwrap();
    assert!(!dir.join("recording.rrd").exists(), "--no-rrd wrote a file");
    let rec = Recording::read(&received).unwrap();
    check_recording_against_outputs(&rec, &dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn spawn_starts_the_viewer_on_path_and_streams_the_run_to_it() {
    let Some(rerun) = real_viewer() else { return };
    let _port = lock_default_viewer_port();
    let dir = common::cli::scratch("rodilc-rec", "spawn-live");
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let received = dir.join("received.rrd");
    let pid_file = dir.join("viewer.pid");
    // `rerun` on PATH is the real viewer, made to save what it receives (there is
    // no display here) and to leave its pid for the test to stop it.
    let wrapper = bin.join("rerun");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\n[ \"$1\" = --version ] && exec '{real}' \"$@\"\n\
             echo $$ > '{pid}'\nexec '{real}' \"$@\" --save '{save}'\n",
            real = rerun.display(),
            pid = pid_file.display(),
            save = received.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(
        &wrapper,
        std::os::unix::fs::PermissionsExt::from_mode(0o755),
    )
    .unwrap();
    let path = std::env::join_paths(
        std::iter::once(bin.clone())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();

    let args = short_args(&dir, &["--no-rrd", "--spawn"]);
    // The viewer inherits rodilc's stdout and stderr and outlives it: files, not
    // pipes, or reading them would wait for the viewer to end.
    let log = dir.join("rodilc.log");
    let status = rodilc_command(&args)
        .env("PATH", path)
        .stdout(std::fs::File::create(dir.join("rodilc.out")).unwrap())
        .stderr(std::fs::File::create(&log).unwrap())
        .status()
        .unwrap();
    let stderr = || std::fs::read_to_string(&log).unwrap_or_default();
    let pid = std::fs::read_to_string(&pid_file)
        .unwrap_or_else(|_| panic!("--spawn did not start `rerun`: {}", stderr()));
    let pid = pid.trim().to_string();
    // The viewer is not our child: wait for the file to settle, then Ctrl-C it.
    wait_until_saved(&received);
    interrupt(&pid);
    assert!(status.success(), "{}", stderr());
    let rec = Recording::read(&received).unwrap();
    check_recording_against_outputs(&rec, &dir);
    std::fs::remove_dir_all(&dir).unwrap();
}
