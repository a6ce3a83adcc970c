//! The `rodilc` command line, run as a user would.

mod common;

use common::cli::{rodilc, text};

#[test]
fn help_explains_the_commands_and_options() {
    let out = rodilc(&["--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for word in ["run", "robots", "dynamics", "experiments/paper.yaml"] {
        assert!(help.contains(word), "{help}");
    }
    let help = text(&rodilc(&["run", "--help"]).stdout);
    for word in [
        "--set",
        "KEY=VALUE",
        "--output",
        "--threads",
        "--quiet",
        "pso.w_u=0.01",
    ] {
        assert!(help.contains(word), "{help}");
    }
}

#[test]
fn a_missing_file_is_a_clear_error() {
    let out = rodilc(&["run", "no/such/experiment.yaml"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("no/such/experiment.yaml: cannot read the experiment file"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_invalid_file_reports_every_problem_with_its_line() {
    let dir = common::cli::scratch("rodilc-cli", "invalid");
    let file = dir.join("bad.yaml");
    std::fs::write(
        &file,
        "robot: no_such_robot\ntrials: -1\ntrajectory: { goal: 1 }\ncases: []\n",
    )
    .unwrap();
    let out = rodilc(&["run", file.to_str().unwrap(), "--set", "dt=fast"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    let f = file.display();
    assert!(
        err.contains(&format!(
            "{f}:1:8: robot: unknown robot `no_such_robot`; available robots:"
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "{f}:2:9: trials: expected a whole number >= 0, found the number `-1`"
        )),
        "{err}"
    );
    assert!(
        err.contains(
            "error: --set dt=fast: dt: expected a positive sample time in seconds, found the string \"fast\""
        ),
        "{err}"
    );
    for robot in generated::ROBOTS {
        assert!(err.contains(&format!("`{}`", robot.name)), "{err}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn dynamics_of_an_unknown_robot_lists_the_known_ones() {
    let out = rodilc(&["dynamics", "no_such_robot", "--q", "0"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("unknown robot `no_such_robot`; available robots:"),
        "{err}"
    );
    let out = rodilc(&["robots"]);
    assert!(out.status.success());
    let listing = text(&out.stdout);
    for robot in generated::ROBOTS {
        assert!(listing.contains(robot.name), "{listing}");
    }
}

#[test]
fn run_writes_the_result_files_and_prints_the_tables() {
    let dir = common::cli::scratch("rodilc-cli", "run");
    let out = rodilc(&[
        "run",
        "experiments/paper.yaml",
        "--set",
        "trials=2",
        "--set",
        "pso.iterations=2",
        "--quiet",
        "--output",
        dir.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}\n{}", stdout, text(&out.stderr));
    assert!(
        stdout.contains("case `pso` (pso gains), robot paper_arm, error bound 0.008"),
        "{stdout}"
    );
    assert!(
        stdout.contains("case `constant` (constant gains)"),
        "{stdout}"
    );
    assert!(stdout.contains("    2    "), "{stdout}");
    assert!(
        stdout.contains("pso: never stays below 0.008 rad"),
        "{stdout}"
    );
    for file in [
        "summary.json",
        "metrics.csv",
        "pso_final_trial.csv",
        "constant_final_trial.csv",
    ] {
        assert!(dir.join(file).exists(), "{file} missing");
        assert!(
            stdout.contains(&format!("\n  {}\n", dir.join(file).display())),
            "{file} is not listed:\n{stdout}"
        );
    }
    // the wall time comes with the machine it was measured on
    let cores = std::thread::available_parallelism().unwrap().get();
    assert!(
        stdout.contains(&format!(" core{}, ", if cores == 1 { "" } else { "s" }))
            && stdout.contains(" thread")
            && stdout.contains(&format!("); results in {}\n", dir.display())),
        "{stdout}"
    );
    // the recording is listed last, with how to open it
    let rrd = dir.join("recording.rrd");
    assert!(rrd.exists());
    assert!(
        stdout.ends_with(&format!(
            "  {} (the recording: `rerun {}`)\n",
            rrd.display(),
            rrd.display()
        )),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["cases"][1]["trials"][2]["gains"],
        serde_json::json!([0.05, 0.095, 0.06])
    );
    assert_eq!(summary["cases"][0]["trials"].as_array().unwrap().len(), 3);
    let series = std::fs::read_to_string(dir.join("constant_final_trial.csv")).unwrap();
    assert_eq!(series.lines().count(), 1 + 5001);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn dynamics_prints_the_registry_values_as_json() {
    let out = rodilc(&[
        "dynamics",
        "paper_arm",
        "--q",
        "-0.1,0.2,0.3",
        "--qd",
        "0.5,-0.4,0.3",
        "--qdd",
        "1,2,3",
        "--tau",
        "1,-2,0.5",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let robot = generated::ROBOTS
        .iter()
        .find(|r| r.name == "paper_arm")
        .unwrap();
    let (q, qd) = ([-0.1, 0.2, 0.3], [0.5, -0.4, 0.3]);
    let d = robot.dynamics;
    // serde_json prints exact shortest representations and, with
    // `float_roundtrip`, parses them back bit for bit
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        fn flatten(v: &serde_json::Value, out: &mut Vec<f64>) {
            match v {
                serde_json::Value::Array(items) => items.iter().for_each(|x| flatten(x, out)),
                x => out.push(x.as_f64().unwrap()),
            }
        }
        let mut out = Vec::new();
        flatten(v, &mut out);
        out
    };
    let same = |printed: &serde_json::Value, direct: Vec<f64>| {
        let printed = numbers(printed);
        assert_eq!(printed.len(), direct.len());
        assert_eq!(printed, direct, "JSON round trip is exact");
    };
    same(&json["mass_matrix"], d.mass_matrix(&q).unwrap().concat());
    same(
        &json["christoffel"],
        d.christoffel(&q).unwrap().concat().concat(),
    );
    same(&json["gravity"], d.gravity(&q).unwrap());
    same(
        &json["coriolis_centrifugal"],
        d.coriolis_centrifugal(&q, &qd).unwrap(),
    );
    same(
        &json["kinetic_energy"],
        vec![d.kinetic_energy(&q, &qd).unwrap()],
    );
    same(
        &json["inverse_dynamics"],
        d.inverse_dynamics(&q, &qd, &[1.0, 2.0, 3.0]).unwrap(),
    );
    same(
        &json["forward_dynamics"],
        d.forward_dynamics(&q, &qd, &[1.0, -2.0, 0.5]).unwrap(),
    );
    // the inverse of the printed forward dynamics gives back the torque
    let qdd: Vec<f64> = serde_json::from_value(json["forward_dynamics"].clone()).unwrap();
    let tau = d.inverse_dynamics(&q, &qd, &qdd).unwrap();
    for (t, expected) in tau.iter().zip([1.0, -2.0, 0.5]) {
        assert!((t - expected).abs() < 1e-12, "{tau:?}");
    }
    let out = rodilc(&["dynamics", "paper_arm", "--q", "1,2"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("q has 2 values, expected 3 for robot `paper_arm`"));
}

/// `--derivatives` prints the derivative kernels' values under their documented keys
/// (docs/method.md §1.9), bit for bit, and the printed matrices obey eq. (1.45):
/// `a ∂qdd/∂q = −∂Qu/∂q` where `qdd` is the printed forward dynamics.
#[test]
fn dynamics_prints_the_derivatives_as_json() {
    let (q, qd, tau) = ([0.4, -0.3, 0.8], [0.2, 0.6, -0.5], [1.5, -0.5, 2.0]);
    let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let (q_arg, qd_arg, tau_arg) = (list(&q), list(&qd), list(&tau));
    let out = rodilc(&[
        "dynamics",
        "paper_arm",
        "--q",
        &q_arg,
        "--qd",
        &qd_arg,
        "--tau",
        &tau_arg,
        "--qdd",
        "0,0,0",
        "--derivatives",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let matrix = |key: &str| -> Vec<Vec<f64>> {
        serde_json::from_value(json[key].clone()).unwrap_or_else(|e| panic!("{key}: {e}"))
    };
    let d = generated::ROBOTS
        .iter()
        .find(|r| r.name == "paper_arm")
        .unwrap()
        .dynamics;
    let fd = d.forward_dynamics_derivatives(&q, &qd, &tau).unwrap();
    let id = d.inverse_dynamics_derivatives(&q, &qd, &[0.0; 3]).unwrap();
    assert_eq!(matrix("inverse_dynamics_d_q"), id.d_q);
    assert_eq!(matrix("inverse_dynamics_d_qd"), id.d_qd);
    assert_eq!(matrix("forward_dynamics_d_q"), fd.d_q);
    assert_eq!(matrix("forward_dynamics_d_qd"), fd.d_qd);
    assert_eq!(matrix("forward_dynamics_d_tau"), fd.d_tau);
    let a = matrix("mass_matrix");
    let qdd: Vec<f64> = serde_json::from_value(json["forward_dynamics"].clone()).unwrap();
    let at_qdd = d.inverse_dynamics_derivatives(&q, &qd, &qdd).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            let a_dqdd: f64 = (0..3).map(|k| a[i][k] * fd.d_q[k][j]).sum();
            assert!(
                (a_dqdd + at_qdd.d_q[i][j]).abs() < 1e-10,
                "[{i}][{j}]: {a_dqdd} vs {}",
                -at_qdd.d_q[i][j]
            );
        }
    }
    // without --derivatives, none of the keys
    let out = rodilc(&["dynamics", "paper_arm", "--q", &q_arg, "--tau", &tau_arg]);
    assert!(!text(&out.stdout).contains("_d_q"), "{}", text(&out.stdout));
    // and nothing to differentiate is an error with help
    let out = rodilc(&["dynamics", "paper_arm", "--q", &q_arg, "--derivatives"]);
    assert!(!out.status.success());
    assert_eq!(
        text(&out.stderr),
        "error: --derivatives: nothing to differentiate\n\
         help: give `--qdd` for the derivatives of the inverse dynamics, `--tau` for those of the forward dynamics\n"
    );
}

#[test]
fn dynamics_refuses_non_finite_arguments() {
    for (flag, value) in [
        ("--q", "NaN,0,0"),
        ("--qd", "0,inf,0"),
        ("--tau", "0,0,-inf"),
    ] {
        let mut args = vec!["dynamics", "paper_arm", "--q", "0,0,0"];
        if flag == "--q" {
            args[3] = value;
        } else {
            args.extend([flag, value]);
        }
        let out = rodilc(&args);
        assert!(!out.status.success(), "{flag} {value}");
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!("error: {flag}: ")) && err.contains("is not a finite number"),
            "{err}"
        );
        assert!(text(&out.stdout).is_empty(), "{flag} {value}");
    }
}

/// The result files are written whatever happens to the printed report: stdout
/// closed by its reader (`| head -1`), stdout on a full device, stderr unwritable.
#[test]
fn results_survive_a_closed_or_full_output_stream() {
    use std::io::Read as _;
    use std::process::Stdio;
    let run = |name: &str| {
        let dir = common::cli::scratch("rodilc-cli", name);
        let cmd = common::cli::rodilc_command(&[
            "run",
            "experiments/paper.yaml",
            "--set",
            "trials=1",
            "--set",
            "pso.iterations=1",
            "--quiet",
            "--no-rrd",
            "--output",
            dir.to_str().unwrap(),
        ]);
        (dir, cmd)
    };
    let results_are_there = |dir: &std::path::Path| {
        for file in ["summary.json", "metrics.csv", "pso_final_trial.csv"] {
            assert!(
                dir.join(file).exists(),
                "{file} missing in {}",
                dir.display()
            );
        }
    };

    // `| head -1`: the reader takes one line and goes away
    let (dir, mut cmd) = run("closed-stdout");
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 1];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stderr).contains("panicked"),
        "{}",
        text(&out.stderr)
    );
    results_are_there(&dir);

    // `> /dev/full`: a real write error, reported, with the results written
    let (dir, mut cmd) = run("full-stdout");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = cmd.stdout(full).stderr(Stdio::piped()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("error: cannot write to standard output: no space left on device"),
        "{err}"
    );
    results_are_there(&dir);

    // `2> /dev/full`: messages are lost, nothing else
    let (dir, mut cmd) = run("full-stderr");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = cmd.stdout(Stdio::piped()).stderr(full).output().unwrap();
    assert!(out.status.success(), "{:?}", out.status);
    results_are_there(&dir);
    for dir in ["closed-stdout", "full-stdout", "full-stderr"] {
        let _ = std::fs::remove_dir_all(common::cli::scratch("rodilc-cli", dir));
    }
}

#[test]
fn the_thread_count_is_bounded() {
    for threads in ["0", "1000000"] {
        let out = rodilc(&[
            "run",
            "experiments/paper.yaml",
            "--threads",
            threads,
            "--no-rrd",
        ]);
        assert_eq!(out.status.code(), Some(1), "--threads {threads}");
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!("error: --threads {threads}: give 1 to "))
                && err.contains("cores of this machine"),
            "{err}"
        );
    }
}

/// SIGKILL at any point of a run leaves the folder with the previous complete results
/// or the new complete ones: never a truncated file, never a mix of two runs (the set
/// is swapped into place with one folder exchange).
#[test]
fn a_killed_run_leaves_the_previous_or_the_new_results() {
    let files = [
        "summary.json",
        "metrics.csv",
        "pso_final_trial.csv",
        "constant_final_trial.csv",
    ];
    let run = |seed: &str, dir: &std::path::Path| {
        common::cli::rodilc_command(&[
            "run",
            "experiments/paper.yaml",
            "--set",
            "trials=2",
            "--set",
            "pso.iterations=2",
            "--set",
            &format!("seed={seed}"),
            // the certificates (seconds at N = 5000) would only lengthen each run
            "--set",
            "certificates=off",
            "--quiet",
            "--no-table",
            "--no-rrd",
            "--output",
            dir.to_str().unwrap(),
            // the target holds the seed-1 run's results: the seed-2 run replaces them
            "--force",
        ])
    };
    // summary.json without its `run` block: the start and wall time of each run differ
    let contents = |dir: &std::path::Path| -> Vec<Vec<u8>> {
        files
            .iter()
            .map(|f| {
                let bytes = std::fs::read(dir.join(f)).unwrap_or_default();
                match String::from_utf8(bytes.clone())
                    .ok()
                    .and_then(|t| common::cli::without_timing(&t))
                {
                    Some(summary) if *f == "summary.json" => summary.into_bytes(),
                    _ => bytes,
                }
            })
            .collect()
    };
    let old_dir = common::cli::scratch("rodilc-kill", "old");
    assert!(run("1", &old_dir).output().unwrap().status.success());
    let new_dir = common::cli::scratch("rodilc-kill", "new");
    assert!(run("2", &new_dir).output().unwrap().status.success());
    let (old, new) = (contents(&old_dir), contents(&new_dir));
    assert_ne!(
        old[0], new[0],
        "the two seeds must give different summaries"
    );

    let target = common::cli::scratch("rodilc-kill", "target");
    let mut seen_new = false;
    for delay_ms in [0, 5, 20, 50, 100, 200, 300, 500, 800, 1200, 2000, 4000] {
        for (file, text) in files.iter().zip(&old) {
            std::fs::write(target.join(file), text).unwrap();
        }
        let mut child = run("2", &target)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL
        child.wait().unwrap();
        let now = contents(&target);
        assert!(
            now == old || now == new,
            "after a kill at {delay_ms} ms the folder holds neither complete result set"
        );
        seen_new |= now == new;
        let summary = String::from_utf8(now[0].clone()).unwrap();
        serde_json::from_str::<serde_json::Value>(&summary).unwrap();
    }
    assert!(
        seen_new,
        "no run finished within 4 s; the test saw only the old results"
    );
    // a run killed while staging leaves its hidden staging folder beside the target
    let parent = target.parent().unwrap();
    let prefix = format!(".{}.", target.file_name().unwrap().to_string_lossy());
    for entry in std::fs::read_dir(parent).unwrap().flatten() {
        if entry.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
    for dir in [old_dir, new_dir, target] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// Every key of `actual` and `expected` holds the same numbers to `tol` (relative to
/// the largest magnitude of the key, at least 1).
fn assert_same_numbers(what: &str, actual: &serde_json::Value, expected: &serde_json::Value) {
    fn flatten(v: &serde_json::Value, out: &mut Vec<f64>) {
        match v {
            serde_json::Value::Array(items) => items.iter().for_each(|x| flatten(x, out)),
            serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
            _ => {}
        }
    }
    let (a, e) = (actual.as_object().unwrap(), expected.as_object().unwrap());
    let keys =
        |o: &serde_json::Map<String, serde_json::Value>| o.keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(a), keys(e), "{what}: the keys differ");
    assert_eq!(a["robot"], e["robot"], "{what}");
    for key in e.keys() {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        flatten(&a[key], &mut x);
        flatten(&e[key], &mut y);
        assert_eq!(x.len(), y.len(), "{what}: {key}");
        let scale = y.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (i, (u, v)) in x.iter().zip(&y).enumerate() {
            assert!(
                (u - v).abs() <= 1e-12 * scale,
                "{what}: {key}[{i}]: {u} vs {v}"
            );
        }
    }
}

/// `model-gen eval` (the graph interpreter on the robot file, no build) and `rodilc
/// dynamics` (the compiled kernels) print the same JSON for every shipped robot, to
/// 1e-12, derivatives included (`--derivatives`: the interpreter solves with the
/// symbolic `LDLᵀ`, the compiled robot with the numeric one).
#[test]
fn dynamics_of_the_compiled_kernels_equal_the_interpreted_robot_file() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for robot in generated::ROBOTS {
        let file = robot::load::load_robot_file(&root.join(robot.source)).unwrap();
        let n = robot.dof;
        let values = |f: fn(usize) -> f64| (0..n).map(f).collect::<Vec<f64>>();
        let state = model_gen::evaluate::State {
            q: values(|i| 0.3 - 0.2 * i as f64),
            qd: values(|i| 0.5 + 0.1 * i as f64),
            qdd: Some(values(|i| -0.4 + 0.3 * i as f64)),
            tau: Some(values(|i| 1.0 - 0.7 * i as f64)),
            derivatives: true,
        };
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        let out = rodilc(&[
            "dynamics",
            robot.name,
            "--q",
            &list(&state.q),
            "--qd",
            &list(&state.qd),
            "--qdd",
            &list(state.qdd.as_ref().unwrap()),
            "--tau",
            &list(state.tau.as_ref().unwrap()),
            "--derivatives",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let compiled: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let interpreted = model_gen::evaluate::dynamics_json(&file, &state).unwrap();
        assert_same_numbers(robot.name, &compiled, &interpreted);
    }
}

/// A trial whose every joint is below the bound is marked `*`, and the mark is
/// explained under the table (the paper's PSO case gets there at trial 10).
#[test]
fn the_table_marks_trials_below_the_bound_and_explains_the_mark() {
    let dir = common::cli::scratch("rodilc-cli", "marks");
    let out = rodilc(&[
        "run",
        "experiments/paper.yaml",
        "--set",
        "trials=11",
        "--no-rrd",
        "--quiet",
        "--output",
        dir.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    let pso: Vec<&str> = stdout
        .split("case `constant`")
        .next()
        .unwrap()
        .lines()
        .collect();
    let marked: Vec<&str> = pso.iter().copied().filter(|l| l.ends_with("  *")).collect();
    assert_eq!(marked.len(), 2, "trials 10 and 11 are marked:\n{stdout}");
    assert!(marked[0].trim_start().starts_with("10 "), "{stdout}");
    let legend = pso
        .iter()
        .position(|l| *l == "* every joint below 0.008 rad in that trial");
    let last_row = pso.iter().position(|l| l.trim_start().starts_with("11 "));
    assert_eq!(legend, last_row.map(|i| i + 1), "{stdout}");
    std::fs::remove_dir_all(dir).unwrap();
}
