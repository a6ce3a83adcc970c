//! Run folders: a run with `--set` in a folder of its own, a folder of another run's
//! results refused (unless `--force`), the provenance `summary.json` records,
//! `rodilc compare`, and the four-joint worked example of experiments/README.md.

mod common;

use common::cli::{rodilc, scratch, text, ROOT};
use serde_json::Value;
use sha2::Digest;
use std::path::{Path, PathBuf};

/// A copy of the paper's experiment whose `output` is `dir/paper`.
fn paper_in(dir: &Path) -> PathBuf {
    let paper = std::fs::read_to_string(Path::new(ROOT).join("experiments/paper.yaml")).unwrap();
    let text = paper.replace(
        "output: results/paper",
        &format!("output: {}", dir.join("paper").display()),
    );
    assert_ne!(text, paper);
    let file = dir.join("paper.yaml");
    std::fs::write(&file, text).unwrap();
    file
}

/// `rodilc run FILE ARGS --quiet --no-table --no-rrd`, which must succeed: its stdout.
fn run_ok(file: &Path, args: &[&str]) -> String {
    let mut all = vec!["run", file.to_str().unwrap()];
    all.extend(args);
    all.extend(["--quiet", "--no-table", "--no-rrd"]);
    let out = rodilc(&all);
    assert!(
        out.status.success(),
        "rodilc {all:?}\n{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// The folder of the first line of a run's stdout, `results go to DIR: ...`.
fn announced_folder(stdout: &str) -> PathBuf {
    let line = stdout.lines().next().unwrap_or_default();
    let folder = line
        .strip_prefix("results go to ")
        .and_then(|l| l.split(": with `--set`").next())
        .unwrap_or_else(|| panic!("no folder announced: {stdout}"));
    PathBuf::from(folder)
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn sha256_hex(bytes: &[u8]) -> String {
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

const SHORT: [&str; 4] = ["--set", "trials=1", "--set", "pso.iterations=1"];

#[test]
fn a_run_with_overrides_gets_a_folder_of_its_own_and_a_rerun_replaces_its_own_results() {
    let dir = scratch("rodilc-runs", "folders");
    let file = paper_in(&dir);
    let stdout = run_ok(&file, &SHORT);
    let recorded = summary(&announced_folder(&stdout));
    // the folder is named by the SHA-256 of the resolved experiment it records
    // (serde_json's maps keep their keys sorted: its compact text is canonical)
    let resolved = &recorded["provenance"]["resolved_experiment"];
    let sha = sha256_hex(serde_json::to_string(resolved).unwrap().as_bytes());
    assert_eq!(
        recorded["provenance"]["resolved_experiment_sha256"],
        sha.as_str()
    );
    let own = dir.join(format!("paper+{}", &sha[..8]));
    assert_eq!(
        stdout.lines().next().unwrap(),
        format!(
            "results go to {}: with `--set` a run gets a folder of its own, named by its resolved experiment's hash",
            own.display()
        )
    );
    assert_eq!(resolved["trials"], 1);
    assert!(
        !dir.join("paper").exists(),
        "the file's own folder is untouched"
    );
    // the same resolved experiment again: its own results are replaced
    let again = run_ok(&file, &SHORT);
    assert!(
        again.contains(&format!("results in {}\n", own.display())),
        "{again}"
    );
    // another seed is another run, in another folder
    let other = run_ok(&file, &[&SHORT[..], &["--set", "seed=2"]].concat());
    let other_sha = &summary(&announced_folder(&other))["provenance"]["resolved_experiment_sha256"];
    assert_ne!(other_sha.as_str().unwrap(), sha);
    let mut folders: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("paper+"))
        .collect();
    folders.sort();
    let mut expected = vec![
        format!("paper+{}", &sha[..8]),
        format!("paper+{}", &other_sha.as_str().unwrap()[..8]),
    ];
    expected.sort();
    assert_eq!(folders, expected);
    // the same experiment written otherwise (the default gains spelt out) is the same run
    let same = run_ok(&file, &[&SHORT[..], &["--set", "feedback.kp=10"]].concat());
    assert!(
        same.starts_with(&format!("results go to {}:", own.display())),
        "{same}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_folder_of_another_runs_results_is_refused_unless_forced() {
    let dir = scratch("rodilc-runs", "refused");
    let file = paper_in(&dir);
    let target = dir.join("mine");
    let output = ["--output", target.to_str().unwrap()];
    run_ok(&file, &[&SHORT[..], &output].concat());
    let before = std::fs::read(target.join("summary.json")).unwrap();
    let mut args = vec!["run", file.to_str().unwrap()];
    args.extend(SHORT);
    args.extend(["--set", "seed=2", "--quiet", "--no-rrd"]);
    args.extend(output);
    let out = rodilc(&args);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stderr),
        format!(
            "error: {} holds the results of another run (`paper` from {} with --set trials=1 --set pso.iterations=1); this run would replace them\n  help: give another `--output`, remove the folder, or add `--force` to replace them\n",
            target.display(),
            file.display()
        )
    );
    assert!(text(&out.stdout).is_empty(), "{}", text(&out.stdout));
    assert_eq!(std::fs::read(target.join("summary.json")).unwrap(), before);
    // --force replaces them
    args.push("--force");
    let out = rodilc(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(summary(&target)["seed"], 2);
    // a summary.json that records no experiment is not this run's either
    std::fs::write(target.join("summary.json"), "{}\n").unwrap();
    args.pop();
    let out = rodilc(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).starts_with(&format!(
            "error: {} holds results whose experiment is not recorded (a summary.json of an older rodilc, or not a run's); this run would replace them\n  help: ",
            target.display()
        )),
        "{}",
        text(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn summary_json_records_where_the_results_come_from() {
    let dir = scratch("rodilc-runs", "provenance");
    let file = paper_in(&dir);
    let target = dir.join("out");
    let before = format!("{:.0}", jiff::Timestamp::now());
    let started = std::time::Instant::now();
    let overrides = ["trials=1", "pso.iterations=1", "pso.w_u=0.01"];
    let mut args = vec!["--threads", "1", "--output", target.to_str().unwrap()];
    for o in &overrides {
        args.extend(["--set", o]);
    }
    run_ok(&file, &args);
    let elapsed = started.elapsed().as_secs_f64();
    let after = format!("{:.0}", jiff::Timestamp::now());
    let s = summary(&target);
    let p = &s["provenance"];
    assert_eq!(p["experiment_file"], file.to_str().unwrap());
    assert_eq!(p["overrides"], serde_json::json!(overrides));
    assert_eq!(p["resolved_experiment"]["pso"]["w_u"], 0.01);
    assert_eq!(p["resolved_experiment"]["pso"]["particles"], 30);
    assert_eq!(p["robot_file"], "robots/paper_arm.yaml");
    let robot = std::fs::read(Path::new(ROOT).join("robots/paper_arm.yaml")).unwrap();
    assert_eq!(p["robot_file_sha256"], sha256_hex(&robot).as_str());
    assert_eq!(p["rodilc_version"], env!("CARGO_PKG_VERSION"));
    let git = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(ROOT)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or("unknown".to_string(), |o| {
            text(&o.stdout).trim().to_string()
        });
    assert_eq!(p["git_revision"], git.as_str());
    // the volatile part: UTC start (RFC 3339 text orders as time), wall time, threads
    let run = &s["run"];
    let start = run["started"].as_str().unwrap();
    assert!(
        start.parse::<jiff::Timestamp>().is_ok() && start.ends_with('Z'),
        "{start}"
    );
    assert!(
        before.as_str() <= start && start <= after.as_str(),
        "{before} {start} {after}"
    );
    let wall = run["wall_time_s"].as_f64().unwrap();
    assert!(wall > 0.0 && wall < elapsed, "{wall} of {elapsed}");
    assert_eq!(run["threads"], 1);
    assert_eq!(s["error_bound"], serde_json::json!([0.008, 0.008, 0.008]));
    assert_eq!(s["joint_units"], serde_json::json!(["rad", "rad", "rad"]));
    // the resolved experiment is an experiment file: run as one, it is the same run,
    // so its results may replace these
    let resolved = dir.join("resolved.json");
    std::fs::write(
        &resolved,
        serde_json::to_string_pretty(&p["resolved_experiment"]).unwrap(),
    )
    .unwrap();
    run_ok(&resolved, &["--output", target.to_str().unwrap()]);
    let again = summary(&target);
    assert_eq!(
        again["provenance"]["resolved_experiment_sha256"],
        p["resolved_experiment_sha256"]
    );
    assert_eq!(again["cases"], s["cases"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_prints_the_cases_of_runs_side_by_side() {
    let dir = scratch("rodilc-runs", "compare");
    let file = paper_in(&dir);
    let (a, b) = (dir.join("a"), dir.join("b"));
    run_ok(
        &file,
        &[&SHORT[..], &["--output", a.to_str().unwrap()]].concat(),
    );
    run_ok(
        &file,
        &[
            &SHORT[..],
            &["--set", "seed=2", "--output", b.to_str().unwrap()],
        ]
        .concat(),
    );
    let out = rodilc(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    let rows: Vec<&str> = table.lines().collect();
    let cells = |label: &str| -> Vec<String> {
        let row = rows
            .iter()
            .find(|r| r.starts_with(label) && r[label.len()..].starts_with("  "))
            .unwrap_or_else(|| panic!("no row {label:?}:\n{table}"));
        row[label.len()..]
            .split("  ")
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map(str::to_string)
            .collect()
    };
    assert_eq!(
        rows[0].split_whitespace().collect::<Vec<_>>(),
        [a.to_str().unwrap(), b.to_str().unwrap()]
    );
    assert_eq!(cells("seed"), ["1", "2"]);
    assert_eq!(cells("error bound"), ["0.008 rad", "0.008 rad"]);
    assert_eq!(
        cells("overrides"),
        [
            "trials=1 pso.iterations=1",
            "trials=1 pso.iterations=1 seed=2"
        ]
    );
    let pso = rows.iter().position(|r| *r == "case `pso`").unwrap();
    let constant = rows.iter().position(|r| *r == "case `constant`").unwrap();
    assert!(pso < constant, "{table}");
    // each cell is the run's final trial, as its summary.json holds it, with the unit
    for (k, dir) in [&a, &b].iter().enumerate() {
        let s = summary(dir);
        let last = &s["cases"][0]["trials"][1];
        for joint in 0..3 {
            let row = rows[pso + 3 + joint];
            assert!(
                row.starts_with(&format!("  final max|e{}|", joint + 1)),
                "{table}"
            );
            let expected = format!("{:.6} rad", last["max_abs_error"][joint].as_f64().unwrap());
            let cells: Vec<&str> = row
                .split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .collect();
            assert_eq!(cells[1 + k], expected, "{table}");
        }
        let cost = format!("{:.5e}", last["cost"].as_f64().unwrap());
        let row = rows[pso + 6];
        assert!(
            row.starts_with("  final cost") && row.contains(&cost),
            "{table}"
        );
        let wall = format!(
            "{:.2} s ({} threads)",
            s["run"]["wall_time_s"].as_f64().unwrap(),
            s["run"]["threads"]
        );
        assert_eq!(cells("wall time")[k], wall, "{table}");
        assert_eq!(cells("started")[k], s["run"]["started"].as_str().unwrap());
    }
    assert_eq!(cells("  first converged trial"), ["never", "never"]);
    // folders that are not runs: every one reported, nothing printed
    let study = dir.join("study");
    std::fs::create_dir_all(&study).unwrap();
    std::fs::write(study.join("summary.json"), "{\"groups\": []}").unwrap();
    let missing = dir.join("missing");
    let out = rodilc(&[
        "compare",
        a.to_str().unwrap(),
        dir.to_str().unwrap(),
        missing.to_str().unwrap(),
        study.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stdout).is_empty());
    let help = "  help: give the output folders of `rodilc run` (results/<name>, or results/<name>+<hash> for a run with `--set`)";
    assert_eq!(
        text(&out.stderr),
        format!(
            "error: {d} is not a run folder: it has no summary.json\n{help}\n\
             error: {m}: no such folder\n{help}\n\
             error: {s} is a study's folder, not a run's\n  help: compare the study's points ({s}/points/<hash>) or read {s}/results.csv\n\
             error: cannot compare: 3 folders (above) are not run folders\n",
            d = dir.display(),
            m = missing.display(),
            s = study.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The worked example of experiments/README.md: the file shown there is
/// experiments/scara4.yaml, and running it gives what the README says.
#[test]
fn the_four_joint_example_of_the_experiments_readme_is_true() {
    let readme = std::fs::read_to_string(Path::new(ROOT).join("experiments/README.md")).unwrap();
    let file = std::fs::read_to_string(Path::new(ROOT).join("experiments/scara4.yaml")).unwrap();
    assert!(
        readme.contains(&format!("```yaml\n{file}```\n")),
        "experiments/README.md does not show experiments/scara4.yaml as it is"
    );
    let dir = scratch("rodilc-runs", "scara4");
    let out = rodilc(&[
        "run",
        "experiments/scara4.yaml",
        "--quiet",
        "--no-rrd",
        "--output",
        dir.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    let bounds = "[0.008 rad, 0.008 rad, 0.003 m, 0.008 rad]";
    for line in [
        format!("case `pso` (pso gains), robot scara_rrpr, error bound {bounds}"),
        "trial   max|e1| rad   max|e2| rad     max|e3| m   max|e4| rad        M1        M2        M3        M4         cost".to_string(),
        format!("pso: every joint below {bounds} from trial 23 on"),
        format!("constant: every joint below {bounds} from trial 31 on"),
    ] {
        assert!(stdout.lines().any(|l| l == line), "no line {line:?} in\n{stdout}");
        assert!(readme.contains(&line), "experiments/README.md does not say {line:?}");
    }
    let s = summary(&dir);
    assert_eq!(
        s["joint_units"],
        serde_json::json!(["rad", "rad", "m", "rad"])
    );
    assert_eq!(
        s["error_bound"],
        serde_json::json!([0.008, 0.008, 0.003, 0.008])
    );
    let resolved = &s["provenance"]["resolved_experiment"];
    assert_eq!(
        resolved["trajectory"]["start"],
        serde_json::json!(vec![0.0; 4])
    );
    assert_eq!(resolved["pso"]["lower"], serde_json::json!(vec![0.0; 4]));
    assert_eq!(resolved["pso"]["upper"], serde_json::json!(vec![0.5; 4]));
    assert_eq!(resolved["feedback"]["kv"], serde_json::json!(vec![6.3; 4]));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An experiment the reader accepts but the run refuses (a payload off the last link's
/// axis would change a parameter the generated code fixes at zero): the error in the
/// `error: ... / help: ...` form of every other error, and no trial run.
#[test]
fn an_error_of_the_run_itself_has_a_help_line() {
    let dir = scratch("rodilc-runs", "run-error");
    let out = rodilc(&[
        "run",
        "experiments/paper.yaml",
        "--set",
        "uncertainty.payload={mass: 0.5, position: [0.3, 0.1, 0.0]}",
        "--quiet",
        "--no-table",
        "--no-rrd",
        "--output",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stderr),
        "error: experiments/paper.yaml: uncertainty.payload changes com.y of link `link3`, \
         which is zero in the robot file and so fixed at zero in the generated code\n  \
         help: place the payload so that it keeps that value zero (e.g. on the link's axis)\n"
    );
    assert!(!dir.join("summary.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
