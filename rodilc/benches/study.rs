//! A study's overhead: 24 small points (2 mass scales × 3 cost weights × 4 seeds of
//! a 1 s, 3-trial paper experiment) run by `rodilc study` (one process: planning and
//! checking every point, hashing, a folder per point renamed into place,
//! aggregation), against the same points run back to back through
//! `runtime::run::run_experiment` and `write_results_to` in this process. Both on
//! one worker thread, so that the difference is the study's own work; points/s are
//! `24 / time`. Both write into fresh folders, and removing the previous
//! iteration's is not timed. Results in docs/studies.md.

use criterion::{criterion_group, criterion_main, Criterion};
use runtime::experiment::{registered_robots, Experiment};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const POINTS: usize = 24;

/// The small experiment and the study file in a scratch folder.
fn setup() -> (PathBuf, PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("rodilc-bench-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let paper = std::fs::read_to_string(root.join("experiments/paper.yaml")).unwrap();
    let small = paper
        .replace("trials: 50 ", "trials: 3 ")
        .replace("duration: 5.0", "duration: 1.0")
        .replace("particles: 30", "particles: 8")
        .replace("iterations: 20", "iterations: 3");
    std::fs::write(dir.join("small.yaml"), &small).unwrap();
    let study = dir.join("study.yaml");
    std::fs::write(
        &study,
        "experiment: small.yaml\naxes:\n  uncertainty.mass_scale: [1.0, 1.3]\n  pso.w_u: [0.0, 0.001, 0.01]\nseeds: { from: 1, to: 4 }\n",
    )
    .unwrap();
    (dir, study, small)
}

fn study_overhead(c: &mut Criterion) {
    let (dir, study, small) = setup();
    let rodilc = env!("CARGO_BIN_EXE_rodilc");
    let mut group = c.benchmark_group("study_24_points");
    // both write into fresh folders; removing the previous iteration's is not timed
    group.bench_function("rodilc_study", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let out = dir.join("out");
                let _ = std::fs::remove_dir_all(&out);
                let started = Instant::now();
                let status = Command::new(rodilc)
                    .args([
                        "study",
                        study.to_str().unwrap(),
                        "--output",
                        out.to_str().unwrap(),
                    ])
                    .args(["--quiet", "--threads", "1"])
                    .stdout(std::process::Stdio::null())
                    .status()
                    .unwrap();
                total += started.elapsed();
                assert!(status.success());
            }
            total
        })
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let source = dir.join("small.yaml");
    let mut overrides = Vec::new();
    for scale in ["1.0", "1.3"] {
        for w_u in ["0.0", "0.001", "0.01"] {
            for seed in 1..=4 {
                overrides.push(vec![
                    format!("uncertainty.mass_scale={scale}"),
                    format!("pso.w_u={w_u}"),
                    format!("seed={seed}"),
                ]);
            }
        }
    }
    assert_eq!(overrides.len(), POINTS);
    group.bench_function("back_to_back_in_process", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let _ = std::fs::remove_dir_all(dir.join("direct"));
                let started = Instant::now();
                pool.install(|| {
                    for (i, o) in overrides.iter().enumerate() {
                        let e =
                            Experiment::parse(&small, &source, "small", o, &registered_robots())
                                .unwrap();
                        let started = Instant::now();
                        let result = runtime::run::run_experiment(&e, &mut ()).unwrap();
                        let folder = dir.join("direct").join(i.to_string());
                        // the facts `rodilc run` records (the clock read as it does)
                        let facts = runtime::output::RunFacts {
                            rodilc_version: env!("CARGO_PKG_VERSION").into(),
                            git_revision: "unknown".into(),
                            overrides: o.clone(),
                            started: format!("{:.0}", jiff::Timestamp::now()),
                            wall_time_s: started.elapsed().as_secs_f64(),
                            threads: rayon::current_num_threads(),
                        };
                        runtime::output::write_results_to(&result, &folder, &facts).unwrap();
                    }
                });
                total += started.elapsed();
            }
            total
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(10));
    targets = study_overhead
}
criterion_main!(benches);
