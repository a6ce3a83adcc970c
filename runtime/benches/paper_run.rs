//! The paper run (docs/method.md §5, `experiments/paper.yaml`): 50 PSO-tuned trials of
//! 630 simulations each plus the constant-gain case. The whole run takes
//! seconds, too long for criterion's ten samples on a shared 2-core machine, so
//! this measures a scaled run — both cases with `trials = 2` — and the full
//! run's time is `25 x` the PSO case's share (see the report; the constant
//! case is ~0.1 % of it). `rodilc` prints the real full run's wall time.
//!
//! `paper_run/trials_5/...` runs the first five trials with 1 and 2 threads, with
//! and without pruning (docs/method.md §4.11), alternated, and prints beside
//! criterion's wall times the process CPU time (user + system) per run: on a
//! shared machine the wall-time ratio of 1 to 2 threads is noisy, the CPU time
//! shows what the second thread costs.

use criterion::{criterion_group, criterion_main, Criterion};
use runtime::experiment::{registered_robots, Experiment};
use runtime::run::run_experiment;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn paper(overrides: &[&str]) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Experiment::load(&path, &overrides, &registered_robots())
        .expect("experiments/paper.yaml is valid")
}

/// User + system CPU time of this process so far, in seconds (Linux; 0 elsewhere).
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // fields after the parenthesised command: state is field 3, utime 14, stime 15
    let rest = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // USER_HZ is 100 on Linux
    (ticks(11) + ticks(12)) / 100.0
}

fn paper_run(c: &mut Criterion) {
    eprintln!(
        "machine: {}",
        runtime::machine::describe(rayon::current_num_threads())
    );
    let e = paper(&["trials=2"]);
    if generated::ROBOTS.iter().all(|r| r.name != e.robot) {
        eprintln!("robot `{}` is not generated; nothing to benchmark", e.robot);
        return;
    }
    c.bench_function("paper_run/two_trials_per_case", |b| {
        b.iter(|| black_box(run_experiment(&e, &mut ()).unwrap()))
    });
    threads_and_pruning(c);
}

/// The first five trials with 1 and 2 threads, pruned and not.
fn threads_and_pruning(c: &mut Criterion) {
    let configs: Vec<(String, rayon::ThreadPool, Experiment)> = [1, 2]
        .into_iter()
        .flat_map(|threads| {
            ["true", "false"].into_iter().map(move |prune| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let name = format!("paper_run/trials_5/threads_{threads}/prune_{prune}");
                let prune = format!("pso.prune={prune}");
                (name, pool, paper(&["trials=5", &prune]))
            })
        })
        .collect();
    let mut group = c.benchmark_group("paper_run/trials_5");
    group.sample_size(10);
    for (name, pool, e) in &configs {
        group.bench_function(name.trim_start_matches("paper_run/trials_5/"), |b| {
            b.iter(|| pool.install(|| black_box(run_experiment(e, &mut ()).unwrap())))
        });
    }
    group.finish();
    // alternated runs, CPU time per run
    let rounds = 5;
    let mut cpu = vec![Vec::new(); configs.len()];
    let mut wall = vec![Vec::new(); configs.len()];
    for _ in 0..rounds {
        for (k, (_, pool, e)) in configs.iter().enumerate() {
            let (cpu0, wall0) = (process_cpu_seconds(), std::time::Instant::now());
            pool.install(|| black_box(run_experiment(e, &mut ()).unwrap()));
            wall[k].push(wall0.elapsed().as_secs_f64());
            cpu[k].push(process_cpu_seconds() - cpu0);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for (k, (name, _, _)) in configs.iter().enumerate() {
        eprintln!(
            "{name}: median of {rounds} alternated runs: wall {:.3} s, cpu {:.2} s",
            median(&mut wall[k]),
            median(&mut cpu[k])
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(8));
    targets = paper_run
}
criterion_main!(benches);
