//! `rodilc study`: points equal `rodilc run --set`, resumability under SIGKILL,
//! independence of the thread count, failed points, and the errors found before any
//! point runs.

mod common;

use common::cli::{rodilc, rodilc_command, scratch, text};
use common::study::{results_without_time, run_ok, s, study_file, summary_without_timing, SWEEP};

#[test]
fn a_point_is_bit_identical_to_rodilc_run_with_the_same_overrides() {
    let dir = scratch("rodilc-study", "identical");
    let study = study_file(&dir, SWEEP);
    let out = dir.join("out");
    run_ok(&["study", s(&study), "--output", s(&out), "--quiet"]);
    let plan = std::fs::read_to_string(out.join("plan.jsonl")).unwrap();
    assert_eq!(plan.lines().count(), 14, "{plan}");
    // point 7: mass scale 1.3, w_u 0.0, seed 2
    let point: serde_json::Value = serde_json::from_str(plan.lines().nth(7).unwrap()).unwrap();
    let overrides: Vec<String> = point["overrides"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o.as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        overrides,
        ["uncertainty.mass_scale=1.3", "pso.w_u=0.0", "seed=2"]
    );
    let run_dir = dir.join("run");
    let mut args = vec![
        "run".to_string(),
        point["experiment"].as_str().unwrap().into(),
    ];
    for o in &overrides {
        args.extend(["--set".to_string(), o.clone()]);
    }
    args.extend(["--output", s(&run_dir), "--no-rrd", "--quiet", "--no-table"].map(String::from));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_ok(&args);
    let point_dir = out.join("points").join(point["hash"].as_str().unwrap());
    // summary.json: the same bytes but for when, how long and on how many threads it ran
    assert_eq!(
        summary_without_timing(&point_dir),
        summary_without_timing(&run_dir),
        "summary.json differs between the study's point and rodilc run"
    );
    for file in [
        "metrics.csv",
        "pso_final_trial.csv",
        "constant_final_trial.csv",
    ] {
        let a = std::fs::read(point_dir.join(file)).unwrap();
        let b = std::fs::read(run_dir.join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between the study's point and rodilc run"
        );
    }
    // the study's summary groups over the two seeds
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["points"], 14);
    assert_eq!(summary["ok"], 14);
    assert_eq!(summary["groups"].as_array().unwrap().len(), 14);
    assert_eq!(summary["groups"][0]["runs"], 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_study_resumes_to_the_results_of_an_uninterrupted_one_whatever_the_threads() {
    let dir = scratch("rodilc-study", "resume");
    // 40 trials of a larger swarm a point (several seconds in all), so that the kills land mid-study
    let study = study_file(
        &dir,
        &format!("{SWEEP}max_points: 14\n").replace("trials: 2", "trials: 30"),
    );
    let heavier = std::fs::read_to_string(dir.join("small.yaml"))
        .unwrap()
        .replace("trials: 3 ", "trials: 40 ")
        .replace("particles: 8", "particles: 24")
        .replace("iterations: 3", "iterations: 6");
    std::fs::write(dir.join("small.yaml"), heavier).unwrap();
    let whole = dir.join("whole");
    run_ok(&[
        "study",
        s(&study),
        "--output",
        s(&whole),
        "--quiet",
        "--threads",
        "2",
    ]);
    let killed = dir.join("killed");
    // finished points: folders under their real names
    let finished = |dir: &std::path::Path| {
        std::fs::read_dir(dir.join("points")).map_or(0, |entries| {
            entries
                .flatten()
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .count()
        })
    };
    // each kill lands just after one more point has finished, whatever the machine's
    // speed: the others are in flight
    for round in 1..=3 {
        let mut child = rodilc_command(&[
            "study",
            s(&study),
            "--output",
            s(&killed),
            "--quiet",
            "--threads",
            "1",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
        let waited = std::time::Instant::now();
        while finished(&killed) < round && waited.elapsed() < std::time::Duration::from_secs(120) {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        // every folder under its real name is a finished point
        if let Ok(entries) = std::fs::read_dir(killed.join("points")) {
            for entry in entries.flatten() {
                let name = entry.file_name().to_string_lossy().into_owned();
                if !name.starts_with('.') {
                    assert!(entry.path().join("point.json").exists(), "{name}");
                    assert!(entry.path().join("summary.json").exists(), "{name}");
                }
            }
        }
    }
    let out = run_ok(&[
        "study",
        s(&study),
        "--output",
        s(&killed),
        "--quiet",
        "--threads",
        "1",
    ]);
    let done_before: usize = out
        .split(" to run, ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(
        done_before > 0 && done_before < 14,
        "the kills did not land mid-study: {out}"
    );
    assert_eq!(results_without_time(&killed), results_without_time(&whole));
    let leftovers: Vec<String> = std::fs::read_dir(killed.join("points"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // a complete study runs nothing again
    let again = run_ok(&["study", s(&study), "--output", s(&killed), "--quiet"]);
    assert!(again.contains("0 to run, 14 done before"), "{again}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failing_point_is_recorded_and_the_study_goes_on() {
    let dir = scratch("rodilc-study", "failing");
    // scara_rrp's prismatic joint stops at 0.2 m: the paper's goal of 0.5236 leaves it
    let study = study_file(&dir, "axes:\n  robot: [paper_arm, scara_rrp]\n");
    let out_dir = dir.join("out");
    let out = rodilc(&["study", s(&study), "--output", s(&out_dir), "--quiet"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(err.contains("error: 1 points failed"), "{err}");
    assert!(err.contains("joint limits of robot `scara_rrp`"), "{err}");
    let csv = std::fs::read_to_string(out_dir.join("results.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 4, "{csv}");
    assert!(
        rows[1].starts_with("0,") && rows[1].contains(",ok,paper_arm,"),
        "{csv}"
    );
    assert!(
        rows[3].starts_with("1,") && rows[3].contains(",failed,scara_rrp,"),
        "{csv}"
    );
    assert!(rows[3].contains("joint limits"), "{csv}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_run_point_and_collect_give_the_one_machine_results_and_shards_split_the_plan() {
    let dir = scratch("rodilc-study", "distributed");
    let study = study_file(&dir, SWEEP);
    let whole = dir.join("whole");
    run_ok(&["study", s(&study), "--output", s(&whole), "--quiet"]);
    let points = dir.join("points.jsonl");
    run_ok(&["study", "plan", s(&study), "-o", s(&points)]);
    let plan = std::fs::read_to_string(&points).unwrap();
    assert_eq!(plan.lines().count(), 14);
    let spread = dir.join("spread");
    for k in (0..14).rev() {
        run_ok(&[
            "study",
            "run-point",
            s(&points),
            "--index",
            &k.to_string(),
            "--output",
            s(&spread),
        ]);
    }
    run_ok(&["study", "collect", s(&spread)]);
    assert_eq!(results_without_time(&spread), results_without_time(&whole));
    assert_eq!(
        std::fs::read_to_string(spread.join("summary.json")).unwrap(),
        std::fs::read_to_string(whole.join("summary.json")).unwrap()
    );
    // shards: disjoint, together the plan, the same split for `plan` and `study`
    let mut indices = Vec::new();
    for shard in ["0/3", "1/3", "2/3"] {
        let part = dir.join(format!("part-{}.jsonl", &shard[..1]));
        run_ok(&["study", "plan", s(&study), "-o", s(&part), "--shard", shard]);
        for line in std::fs::read_to_string(&part).unwrap().lines() {
            let p: serde_json::Value = serde_json::from_str(line).unwrap();
            indices.push(p["index"].as_u64().unwrap());
        }
    }
    indices.sort();
    assert_eq!(indices, (0..14).collect::<Vec<u64>>());
    let sharded = dir.join("sharded");
    let first = run_ok(&[
        "study",
        s(&study),
        "--output",
        s(&sharded),
        "--quiet",
        "--shard",
        "1/3",
    ]);
    assert!(first.contains("5 points, 5 to run"), "{first}");
    assert!(first.contains("5 ran, 0 failed, 9 not run"), "{first}");
    for shard in ["0/3", "2/3"] {
        run_ok(&[
            "study",
            s(&study),
            "--output",
            s(&sharded),
            "--quiet",
            "--shard",
            shard,
        ]);
    }
    assert_eq!(results_without_time(&sharded), results_without_time(&whole));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `rodilc ARGS`, which must fail before running anything, and returns stderr.
fn refused(args: &[&str]) -> String {
    let out = rodilc(args);
    let err = text(&out.stderr);
    assert!(!out.status.success(), "rodilc {args:?} succeeded\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn a_bad_study_is_refused_before_any_point_runs_naming_the_axis() {
    let dir = scratch("rodilc-study", "errors");
    let out = dir.join("out");
    let cases: &[(&str, &[&str])] = &[
        (
            "axes:\n  plant.mass_scale: [1.0, 1.15]\n",
            &["study.yaml:3:22: axes.plant.mass_scale: `--set plant.mass_scale=1.0`", "unknown field `plant`"],
        ),
        (
            "axes:\n  uncertainty.mass_scale: [1.0, abc]\n",
            &["study.yaml:3:33: axes.uncertainty.mass_scale:", "found the string \"abc\""],
        ),
        (
            "axes:\n  pso.w_u: []\n",
            &["study.yaml:3:12: axes.pso.w_u: the list of values is empty"],
        ),
        (
            "axes:\n  pso.w_u: { from: 0, to: 1, step: 0 }\n",
            &["study.yaml:3:36: axes.pso.w_u.step: the step is 0"],
        ),
        (
            "axes:\n  pso.w_u: { from: 0, to: 1, step: 0.1 }\nseeds: { from: 1, to: 10 }\nmax_points: 50\n",
            &["max_points: the study has 110 points (11 values of `pso.w_u`, 10 seeds), more than max_points 50"],
        ),
        (
            "axis:\n  pso.w_u: [0.1]\n",
            &["study.yaml:2:1: axis: unknown field `axis`", "did you mean `axes`?"],
        ),
        (
            "seeds: [1, 2.5]\n",
            &["study.yaml:2:12: seeds: a seed is a whole number >= 0, found the number `2.5`"],
        ),
    ];
    for (body, expected) in cases {
        let study = study_file(&dir, body);
        for args in [
            vec!["study", s(&study), "--output", s(&out)],
            vec!["study", "plan", s(&study), "-o", s(&dir.join("p.jsonl"))],
        ] {
            let err = refused(&args);
            for e in *expected {
                assert!(err.contains(e), "{body}\nexpected {e}\n{err}");
            }
        }
        assert!(!out.exists(), "{body}: the output folder was created");
    }
    // run-point: an index out of range, a points file of another study version
    let study = study_file(&dir, "seeds: [1, 2]\n");
    let points = dir.join("p.jsonl");
    run_ok(&["study", "plan", s(&study), "-o", s(&points)]);
    let err = refused(&[
        "study",
        "run-point",
        s(&points),
        "--index",
        "2",
        "--output",
        s(&out),
    ]);
    assert!(
        err.contains("--index 2: out of range;")
            && err.contains("holds 2 of the study's 2 points (indices 0 to 1)"),
        "{err}"
    );
    assert!(!out.exists());
    run_ok(&[
        "study",
        "run-point",
        s(&points),
        "--index",
        "0",
        "--output",
        s(&out),
    ]);
    let study = study_file(&dir, "seeds: [1, 2, 3]\n");
    run_ok(&["study", "plan", s(&study), "-o", s(&points)]);
    let err = refused(&[
        "study",
        "run-point",
        s(&points),
        "--index",
        "0",
        "--output",
        s(&out),
    ]);
    assert!(
        err.contains("these points are of study") && err.contains("another version"),
        "{err}"
    );
    let old = std::fs::read_to_string(&points)
        .unwrap()
        .replace("\"version\":1", "\"version\":7");
    std::fs::write(&points, old).unwrap();
    let err = refused(&[
        "study",
        "run-point",
        s(&points),
        "--index",
        "0",
        "--output",
        s(&out),
    ]);
    assert!(
        err.contains("p.jsonl:1: a points file of plan version 7"),
        "{err}"
    );
    let err = refused(&[
        "study",
        "plan",
        s(&study),
        "-o",
        s(&points),
        "--shard",
        "3/3",
    ]);
    assert!(
        err.contains("--shard 3/3: give `i/n` with 0 <= i < n"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rrd_records_every_point_and_the_first_converged_trial_against_each_axis_value() {
    use recording::readback::Recording;
    let dir = scratch("rodilc-study", "rrd");
    let study = study_file(
        &dir,
        "axes:\n  uncertainty.mass_scale: [1.0, 1.3]\nseeds: [1, 2]\n",
    );
    // a looser bound and more trials: seed 2 of the PSO case converges at trial 14
    let small = std::fs::read_to_string(dir.join("small.yaml"))
        .unwrap()
        .replace("trials: 3 ", "trials: 15 ")
        .replace("error_bound: 0.008", "error_bound: 0.02");
    std::fs::write(dir.join("small.yaml"), small).unwrap();
    let out = dir.join("out");
    run_ok(&["study", s(&study), "--output", s(&out), "--quiet", "--rrd"]);
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let converged: Vec<&str> = csv.lines().filter(|l| l.contains(",1.0,2,pso,")).collect();
    assert_eq!(converged.len(), 1, "{csv}");
    let first: f64 = converged[0].split(',').nth(6).unwrap().parse().unwrap();
    for entry in std::fs::read_dir(out.join("points")).unwrap().flatten() {
        assert!(entry.path().join("recording.rrd").exists());
    }
    let recording = Recording::read(&out.join("study.rrd")).unwrap();
    let timeline = "axis: uncertainty.mass_scale";
    let seed = recording.scalars("/study/pso/uncertainty.mass_scale/seed_2", timeline);
    assert_eq!(seed.len(), 1, "{:?}", recording.entity_paths());
    assert_eq!(
        (seed[0].time, seed[0].values.clone()),
        (Some(0), vec![first])
    );
    let median = recording.scalars("/study/pso/uncertainty.mass_scale/median", timeline);
    assert_eq!(median.len(), 1);
    let summary = recording.text_document("/study/summary").unwrap();
    assert!(summary.contains("uncertainty.mass_scale=1.3"), "{summary}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn collect_rrd_records_what_the_one_machine_study_records() {
    use recording::readback::Recording;
    let dir = scratch("rodilc-study", "collect-rrd");
    let study = study_file(
        &dir,
        "axes:\n  uncertainty.mass_scale: [1.0, 1.3]\n  pso.w_u: [0.0, 0.001]\nseeds: [1, 2]\n",
    );
    // as in the study-rrd test: converged runs to plot, the PSO case's seeds apart
    let small = std::fs::read_to_string(dir.join("small.yaml"))
        .unwrap()
        .replace("trials: 3 ", "trials: 15 ")
        .replace("error_bound: 0.008", "error_bound: 0.02");
    std::fs::write(dir.join("small.yaml"), small).unwrap();
    let whole = dir.join("whole");
    run_ok(&[
        "study",
        s(&study),
        "--output",
        s(&whole),
        "--quiet",
        "--rrd",
    ]);
    let points = dir.join("points.jsonl");
    run_ok(&["study", "plan", s(&study), "-o", s(&points)]);
    let spread = dir.join("spread");
    for k in 0..8 {
        let index = k.to_string();
        let args = ["study", "run-point", s(&points), "--index", &index];
        run_ok(&[&args[..], &["--output", s(&spread)]].concat());
    }
    run_ok(&["study", "collect", s(&spread)]);
    assert!(!spread.join("study.rrd").exists(), "collect without --rrd");
    let said = run_ok(&["study", "collect", s(&spread), "--rrd"]);
    assert!(said.contains("study.rrd"), "{said}");
    let ours = Recording::read(&spread.join("study.rrd")).unwrap();
    let theirs = Recording::read(&whole.join("study.rrd")).unwrap();
    // not two empty recordings: the first converged trials of seed 2 at mass scale
    // 1.0 are there, with the values of results.csv
    let csv = std::fs::read_to_string(whole.join("results.csv")).unwrap();
    let mut firsts: Vec<f64> = csv
        .lines()
        .filter(|l| l.contains(",ok,1.0,") && l.contains(",2,pso,"))
        .filter_map(|l| l.split(',').nth(7).unwrap().parse().ok())
        .collect();
    assert!(!firsts.is_empty(), "{csv}");
    let timeline = "axis: uncertainty.mass_scale";
    let seed_2 = ours.scalars("/study/pso/uncertainty.mass_scale/seed_2", timeline);
    let mut at_1: Vec<f64> = seed_2
        .iter()
        .filter(|r| r.time == Some(0))
        .flat_map(|r| r.values.clone())
        .collect();
    firsts.sort_by(f64::total_cmp);
    at_1.sort_by(f64::total_cmp);
    assert_eq!(at_1, firsts);
    // the same entities, timelines, values and summary as the one-machine study's
    let entities = ours.entity_paths();
    assert_eq!(entities, theirs.entity_paths());
    assert!(entities.len() >= 6, "{entities:?}");
    let timelines = ours.timelines();
    assert_eq!(timelines, theirs.timelines());
    // the study's own timelines (Rerun's `log_time` is the clock at logging)
    let axes: Vec<&String> = timelines
        .iter()
        .filter(|t| t.starts_with("axis: "))
        .collect();
    assert_eq!(axes.len(), 2, "{timelines:?}");
    for entity in &entities {
        for timeline in &axes {
            assert_eq!(
                ours.scalars(entity, timeline),
                theirs.scalars(entity, timeline),
                "{entity} on {timeline}"
            );
        }
    }
    let summary = ours.text_document("/study/summary").unwrap();
    assert!(summary.contains("pso.w_u=0.001"), "{summary}");
    assert_eq!(Some(summary), theirs.text_document("/study/summary"));
    std::fs::remove_dir_all(&dir).unwrap();
}
