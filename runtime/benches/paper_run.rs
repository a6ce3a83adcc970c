//! The paper run (docs/method.md §5, `experiments/paper.yaml`): 50 PSO-tuned trials of
//! 630 simulations each plus the constant-gain case. The whole run takes
//! seconds, too long for criterion's ten samples on a shared 2-core machine, so
//! this measures a scaled run — both cases with `trials = 2` — and the full
//! run's time is `25 x` the PSO case's share (see the report; the constant
//! case is ~0.1 % of it). `rodilc` prints the real full run's wall time.

use criterion::{criterion_group, criterion_main, Criterion};
use runtime::experiment::{registered_robots, Experiment};
use runtime::run::run_experiment;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn paper_run(c: &mut Criterion) {
    eprintln!(
        "machine: {}",
        runtime::machine::describe(rayon::current_num_threads())
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let overrides = ["trials=2".to_string()];
    let e = Experiment::load(&path, &overrides, &registered_robots())
        .expect("experiments/paper.yaml is valid");
    if generated::ROBOTS.iter().all(|r| r.name != e.robot) {
        eprintln!("robot `{}` is not generated; nothing to benchmark", e.robot);
        return;
    }
    c.bench_function("paper_run/two_trials_per_case", |b| {
        b.iter(|| black_box(run_experiment(&e, &mut ()).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(8));
    targets = paper_run
}
criterion_main!(benches);
