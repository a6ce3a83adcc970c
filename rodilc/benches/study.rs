//! A study's overhead: 24 small points (2 mass scales × 3 cost weights × 4 seeds of
//! a 1 s, 3-trial paper experiment) run by `rodilc study` (one process: planning and
//! checking every point, hashing, a folder per point renamed into place,
//! aggregation), against the same points run back to back through
//! `runtime::run::run_experiment` and `write_results_to` in this process. Both on
//! one worker thread, so that the difference is the study's own work; points/s are
//! `24 / time`. Both write into fresh folders, and removing the previous
//! iteration's is not timed. Then both side by side: rounds of one of each in turn,
//! the median of the rounds' ratios printed. Results in docs/studies.md.

use criterion::{criterion_group, criterion_main, Criterion};
use nix::sys::resource::{getrusage, UsageWho};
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

/// The 24 points' overrides, in the study's plan order.
fn point_overrides() -> Vec<Vec<String>> {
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
    overrides
}

/// Removes the previous output of both (outside every measurement).
fn remove_outputs(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir.join("out"));
    let _ = std::fs::remove_dir_all(dir.join("direct"));
}

/// One `rodilc study --threads 1` of the 24 points into `out`; its wall time.
fn run_study_process(dir: &Path, study: &Path) -> Duration {
    let out = dir.join("out");
    let started = Instant::now();
    let status = Command::new(env!("CARGO_BIN_EXE_rodilc"))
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
    let elapsed = started.elapsed();
    assert!(status.success());
    elapsed
}

/// The 24 points back to back in this process on `pool`, into `direct`; the wall
/// time.
fn run_back_to_back(
    dir: &Path,
    small: &str,
    overrides: &[Vec<String>],
    pool: &rayon::ThreadPool,
) -> Duration {
    let source = dir.join("small.yaml");
    let started = Instant::now();
    pool.install(|| {
        for (i, o) in overrides.iter().enumerate() {
            let e = Experiment::parse(small, &source, "small", o, &registered_robots()).unwrap();
            let run_started = Instant::now();
            let result = runtime::run::run_experiment(&e, &mut ()).unwrap();
            let folder = dir.join("direct").join(i.to_string());
            // the facts `rodilc run` records (the clock read as it does)
            let facts = runtime::output::RunFacts {
                rodilc_version: env!("CARGO_PKG_VERSION").into(),
                git_revision: "unknown".into(),
                overrides: o.clone(),
                started: format!("{:.0}", jiff::Timestamp::now()),
                wall_time_s: run_started.elapsed().as_secs_f64(),
                threads: rayon::current_num_threads(),
            };
            runtime::output::write_results_to(&result, &folder, &facts).unwrap();
        }
    });
    started.elapsed()
}

fn study_overhead(c: &mut Criterion) {
    let (dir, study, small) = setup();
    let overrides = point_overrides();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("study_24_points");
    // both write into fresh folders; removing the previous iteration's is not timed
    group.bench_function("rodilc_study", |b| {
        b.iter_custom(|iters| {
            (0..iters)
                .map(|_| {
                    remove_outputs(&dir);
                    run_study_process(&dir, &study)
                })
                .sum()
        })
    });
    group.bench_function("back_to_back_in_process", |b| {
        b.iter_custom(|iters| {
            (0..iters)
                .map(|_| {
                    remove_outputs(&dir);
                    run_back_to_back(&dir, &small, &overrides, &pool)
                })
                .sum()
        })
    });
    group.finish();
    paired_rounds(&dir, &study, &small, &overrides, &pool);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The median of `values`.
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    (values[(n - 1) / 2] + values[n / 2]) / 2.0
}

/// User and system CPU time so far of this process (all threads) or of its
/// finished children, in seconds.
fn cpu_seconds(who: UsageWho) -> f64 {
    let usage = getrusage(who).unwrap();
    let seconds = |t: nix::sys::time::TimeVal| t.tv_sec() as f64 + t.tv_usec() as f64 * 1e-6;
    seconds(usage.user_time()) + seconds(usage.system_time())
}

/// Medians of one side of the paired rounds.
#[derive(Default)]
struct Side {
    wall: Vec<f64>,
    cpu: Vec<f64>,
}

impl Side {
    fn line(&mut self, name: &str) -> String {
        let (wall, cpu) = (median(&mut self.wall), median(&mut self.cpu));
        format!(
            "{name:<26} wall {:7.1} ms ({:5.1} points/s), CPU {:7.1} ms ({:5.1} points per CPU s)",
            wall * 1e3,
            POINTS as f64 / wall,
            cpu * 1e3,
            POINTS as f64 / cpu
        )
    }
}

/// The two side by side: rounds of one study and one back-to-back run in turn (the
/// order alternating), so that both see the same load; prints the medians of the
/// wall and CPU (user + system) times and of the rounds' ratios. A shared machine's
/// load drifts between criterion's two measurements, which the paired ratio
/// cancels; CPU time is what the other jobs on the machine inflate least.
fn paired_rounds(
    dir: &Path,
    study: &Path,
    small: &str,
    overrides: &[Vec<String>],
    pool: &rayon::ThreadPool,
) {
    const ROUNDS: usize = 15;
    let (mut process, mut direct) = (Side::default(), Side::default());
    let (mut wall_ratios, mut cpu_ratios) = (Vec::new(), Vec::new());
    let load_before = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    for round in 0..ROUNDS {
        let run_process = |side: &mut Side| {
            remove_outputs(dir);
            let cpu = cpu_seconds(UsageWho::RUSAGE_CHILDREN);
            side.wall.push(run_study_process(dir, study).as_secs_f64());
            side.cpu.push(cpu_seconds(UsageWho::RUSAGE_CHILDREN) - cpu);
        };
        let run_direct = |side: &mut Side| {
            remove_outputs(dir);
            let cpu = cpu_seconds(UsageWho::RUSAGE_SELF);
            side.wall
                .push(run_back_to_back(dir, small, overrides, pool).as_secs_f64());
            side.cpu.push(cpu_seconds(UsageWho::RUSAGE_SELF) - cpu);
        };
        if round % 2 == 0 {
            run_process(&mut process);
            run_direct(&mut direct);
        } else {
            run_direct(&mut direct);
            run_process(&mut process);
        }
        wall_ratios.push(process.wall[round] / direct.wall[round]);
        cpu_ratios.push(process.cpu[round] / direct.cpu[round]);
    }
    let load_after = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load = |text: &str| {
        text.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!("study_24_points side by side, {ROUNDS} paired rounds, medians:");
    println!("  {}", process.line("rodilc study (process)"));
    println!("  {}", direct.line("back to back in process"));
    let spread = |ratios: &mut Vec<f64>| {
        let m = median(ratios);
        format!(
            "{m:.3} (rounds {:.3} to {:.3})",
            ratios[0],
            ratios[ROUNDS - 1]
        )
    };
    println!(
        "  ratio study / back to back: wall {}, CPU {}",
        spread(&mut wall_ratios),
        spread(&mut cpu_ratios)
    );
    println!(
        "  load average before {}, after {}",
        load(&load_before),
        load(&load_after)
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(10));
    targets = study_overhead
}
criterion_main!(benches);
