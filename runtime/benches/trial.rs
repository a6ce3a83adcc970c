//! One 5 s trial at 1 ms of the paper's robot (docs/method.md §4), simulated for one
//! candidate gain (`f64`), for four at once (`wide::f64x4`, one per lane) and
//! for eight (`F64x8`, how the swarm is evaluated). Trials per second =
//! lanes / time; criterion's throughput is in lane-steps (one candidate advanced
//! by one control interval), so `1 / throughput` is the time per lane-step.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use generated::{RobotModel, RobotVisitor};
use runtime::experiment::{registered_robots, Experiment};
use runtime::lanes::Lanes;
use runtime::plant::true_params;
use runtime::run::{desired_trajectory, trial_settings};
use runtime::trial::{empty_series, BatchSimulator, NoRecording, TrialInputs};
use std::hint::black_box;
use std::path::Path;

fn paper() -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    Experiment::load(&path, &[], &registered_robots()).expect("experiments/paper.yaml is valid")
}

struct Bench<'a>(&'a mut Criterion, Experiment);

fn bench_scalar<R: RobotModel<N>, S: Lanes, const N: usize>(
    c: &mut Criterion,
    e: &Experiment,
    name: &str,
) {
    let nominal = R::nominal_params();
    let plant = true_params(&nominal, &R::LINK_NAMES, &e.uncertainty).unwrap();
    let sim = BatchSimulator::<R, S, N>::new(&nominal, &plant, trial_settings(e));
    let mut inputs = TrialInputs::first_trial(&desired_trajectory::<N>(e), e.intervals);
    // learn from trial 0 so that the feed-forward terms are those of a real learning trial
    let mut series = empty_series(N, e.intervals + 1);
    sim.simulate(&inputs, &[[0.0; N]], &mut series);
    let runtime::law::Law::Heuristic(law) = &e.learning.law else {
        panic!("the benchmark's experiment has a heuristic law");
    };
    inputs.learn_from(law, &series);
    let gains: Vec<[f64; N]> = (0..S::LANES).map(|l| [0.02 * (l + 1) as f64; N]).collect();
    // throughput in lane-steps: one candidate advanced by one control interval
    let (group, function) = name.split_once('/').expect("group/function");
    let mut group = c.benchmark_group(group);
    group.throughput(Throughput::Elements((S::LANES * e.intervals) as u64));
    group.bench_function(function, |b| {
        b.iter(|| black_box(sim.simulate(black_box(&inputs), &gains, &mut NoRecording)))
    });
    group.finish();
}

impl RobotVisitor for Bench<'_> {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        bench_scalar::<R, f64, N>(self.0, &self.1, "trial_5s_1ms/f64_one_candidate");
        bench_scalar::<R, wide::f64x4, N>(self.0, &self.1, "trial_5s_1ms/f64x4_four_candidates");
        bench_scalar::<R, runtime::lanes::F64x8, N>(
            self.0,
            &self.1,
            "trial_5s_1ms/f64x8_eight_candidates",
        );
    }
}

fn trial(c: &mut Criterion) {
    eprintln!("machine: {}", runtime::machine::describe(1));
    let e = paper();
    let robot = e.robot.clone();
    if generated::visit_robot(&robot, Bench(c, e)).is_none() {
        eprintln!("robot `{robot}` is not generated; nothing to benchmark");
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = trial
}
criterion_main!(benches);
