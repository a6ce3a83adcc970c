//! The study adapters run for real: the Dask adapter against a LocalCluster it starts
//! (from the virtual environment `.ci/run` makes in target/ci-dask), and the Slurm
//! job-array script as Slurm would run its tasks. Both must collect exactly the
//! one-machine study's results.

mod common;

use common::cli::{scratch, text, ROOT};
use common::study::{results_without_time, run_ok, s, study_file, SWEEP};
use std::path::Path;
use std::process::Command;

/// The one-machine study of `SWEEP` in `dir/whole`.
fn one_machine(dir: &Path) -> std::path::PathBuf {
    let study = study_file(dir, SWEEP);
    let whole = dir.join("whole");
    run_ok(&["study", s(&study), "--output", s(&whole), "--quiet"]);
    whole
}

#[test]
fn the_dask_adapter_on_a_local_cluster_collects_the_one_machine_results() {
    let python = Path::new(ROOT).join("target/ci-dask/bin/python");
    if !python.exists() {
        let help = "python3 -m venv target/ci-dask && target/ci-dask/bin/python -m pip install 'dask[distributed]'";
        if std::env::var_os("CI").is_some() {
            panic!(
                "no dask environment at {} under CI; make it: {help}",
                python.display()
            );
        }
        println!(
            "skipped: no dask environment at {}; make it: {help}",
            python.display()
        );
        return;
    }
    let dir = scratch("rodilc-adapters", "dask");
    let whole = one_machine(&dir);
    let spread = dir.join("dask");
    let out = Command::new(&python)
        .arg(Path::new(ROOT).join("adapters/dask/rodilc_dask.py"))
        .args([
            s(&dir.join("study.yaml")),
            "--output",
            s(&spread),
            "--local",
            "2",
        ])
        .args(["--rodilc", env!("CARGO_BIN_EXE_rodilc")])
        .current_dir(&dir)
        .output()
        .unwrap();
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("14 of 14 points ran"), "{stdout}\n{stderr}");
    assert_eq!(results_without_time(&spread), results_without_time(&whole));
    assert_eq!(
        std::fs::read_to_string(spread.join("summary.json")).unwrap(),
        std::fs::read_to_string(whole.join("summary.json")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_slurm_array_tasks_collect_the_one_machine_results() {
    let dir = scratch("rodilc-adapters", "slurm");
    let whole = one_machine(&dir);
    let points = dir.join("points.jsonl");
    run_ok(&[
        "study",
        "plan",
        s(&dir.join("study.yaml")),
        "-o",
        s(&points),
    ]);
    let spread = dir.join("slurm");
    // an array of 4 tasks (smaller than the plan: each task takes every 4th point)
    for task in 0..4 {
        let out = Command::new("bash")
            .arg(Path::new(ROOT).join("adapters/slurm/study.sbatch"))
            .args([s(&points), s(&spread)])
            .env("RODILC", env!("CARGO_BIN_EXE_rodilc"))
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "4")
            .current_dir(ROOT)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}\n{}",
            text(&out.stdout),
            text(&out.stderr)
        );
    }
    run_ok(&["study", "collect", s(&spread)]);
    assert_eq!(results_without_time(&spread), results_without_time(&whole));
    std::fs::remove_dir_all(&dir).unwrap();
}
