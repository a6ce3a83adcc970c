//! The exact linearisation (docs/method.md §4.10) of the paper's trial: `A_k`, `B_k` for
//! every one of the 5000 sample steps of paper_arm (5 s at 1 ms, RK4), along the
//! desired motion, on the nominal model.

use criterion::{criterion_group, criterion_main, Criterion};
use generated::{PaperArm, RobotModel};
use runtime::experiment::{registered_robots, Experiment};
use runtime::linearise::{linearise, OperatingPoint};
use runtime::run::{desired_trajectory, trial_settings};
use std::hint::black_box;
use std::path::Path;

fn linearise_paper_trial(c: &mut Criterion) {
    eprintln!("machine: {}", runtime::machine::describe(1));
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let e = Experiment::load(&path, &[], &registered_robots()).expect("paper.yaml is valid");
    let nominal = PaperArm::nominal_params();
    let settings = trial_settings::<3>(&e);
    let trajectory = desired_trajectory::<3>(&e);
    let points = OperatingPoint::along_desired::<PaperArm>(
        &trajectory,
        e.intervals,
        settings.control,
        &nominal,
    );
    c.bench_function("linearise_5s_1ms/paper_arm", |b| {
        b.iter(|| {
            black_box(
                linearise::<PaperArm, 3>(
                    &nominal,
                    &nominal,
                    &settings,
                    &trajectory,
                    black_box(&points),
                )
                .unwrap(),
            )
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = linearise_paper_trial
}
criterion_main!(benches);
