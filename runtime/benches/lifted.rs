//! The lifted-system computations (docs/method.md §3.13) on the exact linearisation of
//! the paper's trial (paper_arm, experiments/paper.yaml: 5 s at 1 ms, RK4, feedback
//! linearisation, §4.10), on the nominal model along the desired motion. At `N = 5000`:
//! a norm-optimal update on the Riccati path (and its one-off factorisation), `G v`, and
//! the certificates by iteration (both numbers of the norm-optimal and gradient laws on
//! the output `y = q + 0.05 s·qd`, on the model and, for norm-optimal, on a plant with
//! links 15 % heavier, and the norm of the D-type surrogate of the paper's gains on
//! `y = q`); at `N = 1000` (the first second) the dense `G`, the normal matrix and its
//! Cholesky solve. Besides criterion's wall-clock medians it prints the thread CPU time
//! of one certificate (from `/proc/thread-self/schedstat`), which a loaded machine
//! inflates far less.

use criterion::{criterion_group, criterion_main, Criterion};
use generated::{PaperArm, RobotModel};
use runtime::experiment::{registered_robots, Experiment};
use runtime::law::output_matrix;
use runtime::lifted::*;
use runtime::linearise::linearise_along_desired;
use runtime::run::{desired_trajectory, trial_settings};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// `τ` of the output `y = q + τ qd` of the model-based laws (s).
const VELOCITY_OUTPUT: f64 = 0.05;

/// The paper's trial cut to `duration`, linearised, observed through `y = q + τ qd`.
fn paper_arm_system(duration: f64, tau: f64) -> LtvSystem {
    paper_arm_plant_system(duration, tau, 1.0)
}

/// [`paper_arm_system`] with the links `mass_scale` times heavier than the model (the
/// controller still on the nominal model).
fn paper_arm_plant_system(duration: f64, tau: f64, mass_scale: f64) -> LtvSystem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let mut e = Experiment::load(&path, &[], &registered_robots()).expect("paper.yaml is valid");
    e.duration = duration;
    e.intervals = (duration / e.dt).round() as usize;
    let plant = PaperArm::nominal_params().with_mass_scale(&[mass_scale; 3]);
    let lin = linearise_along_desired::<PaperArm, 3>(
        &plant,
        &trial_settings::<3>(&e),
        &desired_trajectory::<3>(&e),
    )
    .expect("the paper's trial linearises");
    let c = output_matrix(3, tau);
    LtvSystem::from_row_major(lin.states(), 3, 3, &lin.a, &lin.b, &c).expect("finite Jacobians")
}

fn error_signal(len: usize) -> Vec<f64> {
    (0..len).map(|i| (i as f64 * 0.37).sin() * 1e-3).collect()
}

/// This thread's CPU time in seconds (Linux; `None` elsewhere).
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanoseconds: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(nanoseconds * 1e-9)
}

/// Prints the certificate once, with its wall and CPU time.
fn report(name: &str, run: impl Fn() -> String) {
    let (wall, cpu) = (Instant::now(), thread_cpu_seconds());
    let text = run();
    let cpu = cpu
        .zip(thread_cpu_seconds())
        .map_or("unknown".to_string(), |(a, b)| format!("{:.3} s", b - a));
    eprintln!(
        "{name}: {text} (one call: wall {:.3} s, thread CPU {cpu})",
        wall.elapsed().as_secs_f64()
    );
}

fn describe(estimate: &Estimate) -> String {
    format!(
        "{:.9} ≤ · ≤ {:.9} ({:?})",
        estimate.value, estimate.upper_bound, estimate.method
    )
}

fn long_horizon(c: &mut Criterion) {
    eprintln!("machine: {}", runtime::machine::describe(1));
    if let Ok(load) = std::fs::read_to_string("/proc/loadavg") {
        eprintln!("load average: {}", load.trim());
    }
    let sys = paper_arm_system(5.0, VELOCITY_OUTPUT);
    let position_output = paper_arm_system(5.0, 0.0);
    let weights = Weights::new(&sys, &[1.0; 3], &[1e-9; 3]).unwrap();
    let e = error_signal(sys.output_len());
    let mut group = c.benchmark_group("lifted_paper_arm_n5000");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("norm_optimal_riccati_factor", |b| {
        b.iter(|| black_box(NormOptimalRiccati::new(&sys, &weights).unwrap()))
    });
    let norm_optimal = NormOptimalRiccati::new(&sys, &weights).unwrap();
    group.bench_function("norm_optimal_riccati_update", |b| {
        b.iter(|| black_box(norm_optimal.update(black_box(&e)).unwrap()))
    });
    let mut y = vec![0.0; sys.output_len()];
    group.bench_function("g_times_v_forward_pass", |b| {
        b.iter(|| sys.apply(black_box(&e), &mut y))
    });
    // β σ_max(G)² ≈ 0.93 (σ_max(G)² ≈ 9.3·10⁻³ for this output)
    let gradient = Gradient::new(&sys, &[1.0; 3], 100.0).unwrap();
    let d_type = DType::new(&position_output, &[0.05, 0.095, 0.06], 1e-3).unwrap();
    let options = CertificateOptions {
        strategy: Strategy::MatrixFree,
        ..Default::default()
    };
    let certificates: [(&str, &dyn LearningOperator); 2] = [
        ("certificate_norm_optimal", &norm_optimal),
        ("certificate_gradient", &gradient),
    ];
    for (name, law) in certificates {
        report(name, || {
            let c = certify(&sys, law, &options).unwrap();
            format!(
                "ρ {}, norm {}",
                describe(&c.spectral_radius),
                describe(&c.norm)
            )
        });
    }
    // the norm-optimal law (built on the model) on the plant with links 15 % heavier: not
    // self-adjoint there, so Krylov–Schur within its budget, then ρ ≤ ‖T‖₂ (eq. (3.48))
    let plant = paper_arm_plant_system(5.0, VELOCITY_OUTPUT, 1.15);
    report("certificate_norm_optimal_on_the_plant", || {
        let c = certify(&plant, &norm_optimal, &options).unwrap();
        format!(
            "ρ {}, norm {}",
            describe(&c.spectral_radius),
            describe(&c.norm)
        )
    });
    report("norm_d_type_position_output", || {
        describe(&induced_norm(&position_output, &d_type, &options).unwrap())
    });
    group.bench_function("spectral_radius_d_type_diagonal_blocks", |b| {
        b.iter(|| black_box(spectral_radius(&position_output, &d_type, &options).unwrap()))
    });
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for (name, law) in certificates {
        group.bench_function(name, |b| {
            b.iter(|| black_box(certify(&sys, law, &options).unwrap()))
        });
    }
    group.bench_function("certificate_norm_optimal_on_the_plant", |b| {
        b.iter(|| black_box(certify(&plant, &norm_optimal, &options).unwrap()))
    });
    group.bench_function("norm_d_type_position_output", |b| {
        b.iter(|| black_box(induced_norm(&position_output, &d_type, &options).unwrap()))
    });
    group.finish();
}

fn dense_moderate(c: &mut Criterion) {
    let sys = paper_arm_system(1.0, VELOCITY_OUTPUT);
    let weights = Weights::new(&sys, &[1.0; 3], &[1e-9; 3]).unwrap();
    let e = error_signal(sys.output_len());
    let mut group = c.benchmark_group("lifted_paper_arm_n1000");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    report("dense_g", || {
        let g = sys.dense(usize::MAX).unwrap();
        format!("{}×{}", g.nrows(), g.ncols())
    });
    group.bench_function("dense_g", |b| {
        b.iter(|| black_box(sys.dense(usize::MAX).unwrap()))
    });
    group.bench_function("normal_matrix_structured", |b| {
        b.iter(|| black_box(normal_matrix(&sys, &weights, usize::MAX).unwrap()))
    });
    let h = normal_matrix(&sys, &weights, usize::MAX).unwrap();
    group.bench_function("cholesky_factor_and_solve", |b| {
        b.iter(|| {
            let law = NormOptimalDense::from_normal_matrix(&sys, &weights, &h).unwrap();
            black_box(law.update(&e).unwrap())
        })
    });
    group.finish();
}

criterion_group!(benches, long_horizon, dense_moderate);
criterion_main!(benches);
