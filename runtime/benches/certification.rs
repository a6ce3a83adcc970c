//! What the certificates of a run (docs/method.md §3.15) add to the paper's run:
//! `experiments/paper.yaml` scaled to two trials per case (as `paper_run` does),
//! with `certificates: auto` (the default: per case a D-type-surrogate certificate on
//! the nominal model and on the plant, `N·p = 15000`, so `‖T‖₂` by Lanczos) and
//! with `certificates: off`, side by side. Their difference is the certificates'
//! time, which the full run pays once per case, not once per trial.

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

fn certificates(c: &mut Criterion) {
    eprintln!(
        "machine: {}",
        runtime::machine::describe(rayon::current_num_threads())
    );
    let mut group = c.benchmark_group("paper_run_two_trials");
    for mode in ["auto", "off"] {
        let set = format!("certificates={mode}");
        let e = paper(&["trials=2", &set]);
        group.bench_function(format!("certificates_{mode}"), |b| {
            b.iter(|| black_box(run_experiment(&e, &mut ()).unwrap()))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(20));
    targets = certificates
}
criterion_main!(benches);
