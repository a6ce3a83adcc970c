//! One 5 s trial at 1 ms of the paper's robot (docs/method.md §4), simulated for one
//! candidate gain (`f64`), for four at once (`wide::f64x4`, one per lane) and
//! for eight (`F64x8`, how the swarm is evaluated). Trials per second =
//! lanes / time; criterion's throughput is in lane-steps (one candidate advanced
//! by one control interval), so `1 / throughput` is the time per lane-step.
//!
//! Before criterion measures, the benchmark prints the floating-point operations
//! of one lane-step: the generated kernels a trial really calls (counted on a run
//! of the trial, `runtime::kernel_calls`) times the operation counts model-gen
//! emitted for them (`RobotModel::KERNEL_OPS`). A quick timing of its own (median
//! of rounds of trials) turns them into GFLOP/s per core, set against the
//! machine's nominal vector peak.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use generated::{KernelOps, RobotModel, RobotVisitor};
use runtime::experiment::{registered_robots, Experiment};
use runtime::kernel_calls::{count_kernel_calls, Counted};
use runtime::lanes::{F64x8, Lanes};
use runtime::plant::true_params;
use runtime::run::{desired_trajectory, trial_settings};
use runtime::trial::{empty_series, BatchSimulator, NoRecording, TrialInputs};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn paper() -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    Experiment::load(&path, &[], &registered_robots()).expect("experiments/paper.yaml is valid")
}

struct Bench<'a>(&'a mut Criterion, Experiment);

/// The trial a benchmark runs: the simulator, the inputs of a learning trial and one
/// gain per lane.
struct BenchTrial<R, S, const N: usize> {
    sim: BatchSimulator<R, S, N>,
    inputs: TrialInputs<N>,
    gains: Vec<[f64; N]>,
}

impl<R: RobotModel<N>, S: Lanes, const N: usize> BenchTrial<R, S, N> {
    fn new(e: &Experiment) -> Self {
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
        let gains = (0..S::LANES).map(|l| [0.02 * (l + 1) as f64; N]).collect();
        BenchTrial { sim, inputs, gains }
    }

    fn run(&self) {
        black_box(
            self.sim
                .simulate(black_box(&self.inputs), &self.gains, &mut NoRecording),
        );
    }
}

fn bench_scalar<R: RobotModel<N>, S: Lanes, const N: usize>(
    c: &mut Criterion,
    e: &Experiment,
    name: &str,
) {
    let trial = BenchTrial::<R, S, N>::new(e);
    // throughput in lane-steps: one candidate advanced by one control interval
    let (group, function) = name.split_once('/').expect("group/function");
    let mut group = c.benchmark_group(group);
    group.throughput(Throughput::Elements((S::LANES * e.intervals) as u64));
    group.bench_function(function, |b| b.iter(|| trial.run()));
    group.finish();
}

/// The kernel operations of one lane-step (one candidate, one control interval) of
/// the trial as it runs: the kernels called over one trial, counted, with their
/// emitted counts, divided by the intervals. Prints the calls and the sums.
fn operations_per_step<R: RobotModel<N>, const N: usize>(e: &Experiment) -> f64 {
    let trial = BenchTrial::<Counted<R>, f64, N>::new(e);
    let ((), calls) = count_kernel_calls(|| trial.run());
    let per_kernel = calls
        .ops_per_kernel::<R, N>()
        .unwrap_or_else(|e| panic!("{e}"));
    let intervals = e.intervals as f64;
    eprintln!(
        "kernel operations of one lane-step (`{}`, {} intervals, integrator {}):",
        R::NAME,
        e.intervals,
        trial.sim.settings().method.name()
    );
    eprintln!(
        "  {:<28} {:>10} {:>7} {:>7} {:>6} {:>5} {:>5} {:>6} {:>5}",
        "kernel", "calls/step", "adds", "muls", "fused", "divs", "negs", "flops", "trig"
    );
    let mut total = KernelOps::default();
    for (kernel, count, ops) in &per_kernel {
        let one = R::kernel_ops(kernel).expect("counted above");
        eprintln!(
            "  {:<28} {:>10.4} {:>7} {:>7} {:>6} {:>5} {:>5} {:>6} {:>5}",
            kernel,
            *count as f64 / intervals,
            one.adds,
            one.muls,
            one.fused,
            one.divs,
            one.negs,
            one.flops(),
            one.trig
        );
        total = total + *ops;
    }
    let per_step = |x: usize| x as f64 / intervals;
    eprintln!(
        "  per lane-step: {:.1} flops ({:.1} adds, {:.1} muls, {:.1} divs, {:.1} negs; \
         {:.1} add-multiply pairs fused), {:.1} sin_cos; the runtime's own arithmetic \
         (PD law, cost sums, RK4 stage sums) is not counted",
        per_step(total.flops()),
        per_step(total.adds),
        per_step(total.muls),
        per_step(total.divs),
        per_step(total.negs),
        per_step(total.fused),
        per_step(total.trig)
    );
    per_step(total.flops())
}

/// The median time per lane-step over `rounds` rounds of `trials` trials each, in ns.
fn time_per_lane_step<R: RobotModel<N>, S: Lanes, const N: usize>(
    e: &Experiment,
    rounds: usize,
    trials: usize,
) -> f64 {
    let trial = BenchTrial::<R, S, N>::new(e);
    trial.run(); // warm-up
    let mut round_times: Vec<f64> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..trials {
                trial.run();
            }
            start.elapsed().as_secs_f64()
        })
        .collect();
    round_times.sort_by(f64::total_cmp);
    let median = round_times[rounds / 2];
    median / (trials * S::LANES * e.intervals) as f64 * 1e9
}

/// One line of the throughput table: time per lane-step and GFLOP/s per core.
fn print_throughput(name: &str, flops_per_step: f64, ns_per_lane_step: f64, peak: Option<f64>) {
    let gflops = flops_per_step / ns_per_lane_step;
    let share = peak.map_or(String::new(), |p| {
        format!(", {:.1} % of the nominal peak", 100.0 * gflops / p)
    });
    eprintln!("  {name:<6} {ns_per_lane_step:>8.1} ns per lane-step, {gflops:>6.2} GFLOP/s{share}");
}

/// The nominal double-precision vector peak of one core in GFLOP/s, and how it was
/// derived: f64 lanes of the widest vector unit × 2 FMA pipes × 2 flops × the
/// clock `/proc/cpuinfo` reports. Nominal: the turbo clock, the real number of
/// pipes and the datapath width are not visible there. `None` without the file.
fn nominal_peak() -> Option<(f64, String)> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let field = |key: &str| {
        info.lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    };
    let mhz: f64 = field("cpu MHz")?.parse().ok()?;
    let flags = field("flags").unwrap_or_default();
    let has = |flag: &str| flags.split_whitespace().any(|f| f == flag);
    let isa_lanes = if has("avx512f") {
        8
    } else if has("avx2") && has("fma") {
        4
    } else {
        2
    };
    // AMD family 19h (Zen 3, Zen 4) executes a 512-bit operation as two 256-bit halves
    let amd_19h = field("vendor_id").as_deref() == Some("AuthenticAMD")
        && field("cpu family").as_deref() == Some("25");
    let (lanes, datapath) = if amd_19h && isa_lanes > 4 {
        (
            4,
            "256-bit FMA datapath of AMD family 19h, which splits 512-bit operations",
        )
    } else {
        (isa_lanes, "the widest vector instructions")
    };
    let peak = lanes as f64 * 2.0 * 2.0 * mhz / 1e3;
    let how = format!(
        "{lanes} f64 lanes ({datapath}) × 2 FMA pipes × 2 flops × {mhz:.0} MHz (`cpu MHz`)"
    );
    Some((peak, how))
}

/// Prints the operations of one lane-step, the time per lane-step of `f64`, `f64x4`
/// and `F64x8` from a quick timing of 5 rounds of 40 trials, and the GFLOP/s.
fn print_operations_and_throughput<R: RobotModel<N>, const N: usize>(e: &Experiment) {
    let flops = operations_per_step::<R, N>(e);
    let (rounds, trials) = (5, 40);
    let peak = nominal_peak();
    eprintln!(
        "kernel flops per time, median of {rounds} rounds of {trials} trials (this benchmark's \
         own timing, kernels' flops only):"
    );
    let p = peak.as_ref().map(|(p, _)| *p);
    print_throughput(
        "f64",
        flops,
        time_per_lane_step::<R, f64, N>(e, rounds, trials),
        p,
    );
    let f64x4 = time_per_lane_step::<R, wide::f64x4, N>(e, rounds, trials);
    print_throughput("f64x4", flops, f64x4, p);
    print_throughput(
        "F64x8",
        flops,
        time_per_lane_step::<R, F64x8, N>(e, rounds, trials),
        p,
    );
    match peak {
        Some((peak, how)) => {
            eprintln!("  nominal vector peak per core: {peak:.1} GFLOP/s = {how}")
        }
        None => eprintln!("  nominal vector peak: unknown (no /proc/cpuinfo)"),
    }
}

impl RobotVisitor for Bench<'_> {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        print_operations_and_throughput::<R, N>(&self.1);
        bench_scalar::<R, f64, N>(self.0, &self.1, "trial_5s_1ms/f64_one_candidate");
        bench_scalar::<R, wide::f64x4, N>(self.0, &self.1, "trial_5s_1ms/f64x4_four_candidates");
        bench_scalar::<R, F64x8, N>(self.0, &self.1, "trial_5s_1ms/f64x8_eight_candidates");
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
