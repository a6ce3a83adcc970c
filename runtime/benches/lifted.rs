//! The lifted-system computations (docs/method.md §3.13) at the paper arm's sizes
//! (`n = 3`, `s = 6`) on the synthetic PD-controlled double integrator of §3.13.7:
//! at `N = 5000` a norm-optimal update on the Riccati path (and its one-off
//! factorisation) and the certificates by iteration; at `N = 1000` the dense `G`, the
//! normal matrix and its Cholesky solve.

use criterion::{criterion_group, criterion_main, Criterion};
use runtime::lifted::synthetic::PdDoubleIntegrator;
use runtime::lifted::*;
use std::hint::black_box;
use std::time::Duration;

fn error_signal(len: usize) -> Vec<f64> {
    (0..len).map(|i| (i as f64 * 0.37).sin() * 1e-3).collect()
}

fn long_horizon(c: &mut Criterion) {
    eprintln!("machine: {}", runtime::machine::describe(1));
    let sys = PdDoubleIntegrator::paper(3, 5000, 0.3, 1).system().unwrap();
    let weights = Weights::new(&sys, &[1.0; 3], &[1e-9; 3]).unwrap();
    let e = error_signal(sys.output_len());
    let mut group = c.benchmark_group("lifted_n5000");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("norm_optimal_riccati_factor", |b| {
        b.iter(|| black_box(NormOptimalRiccati::new(&sys, &weights).unwrap()))
    });
    let law = NormOptimalRiccati::new(&sys, &weights).unwrap();
    group.bench_function("norm_optimal_riccati_update", |b| {
        b.iter(|| black_box(law.update(black_box(&e)).unwrap()))
    });
    let mut y = vec![0.0; sys.output_len()];
    group.bench_function("g_times_v_forward_pass", |b| {
        b.iter(|| sys.apply(black_box(&e), &mut y))
    });
    let d_type = DType::new(&sys, &[0.05, 0.095, 0.06], 1e-3).unwrap();
    let options = CertificateOptions::default();
    group.bench_function("spectral_radius_d_type_diagonal_blocks", |b| {
        b.iter(|| black_box(spectral_radius(&sys, &d_type, &options).unwrap()))
    });
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    group.bench_function("norm_certificate_norm_optimal_lanczos", |b| {
        b.iter(|| black_box(induced_norm(&sys, &law, &options).unwrap()))
    });
    let gradient = Gradient::new(&sys, &[1.0; 3], 1.0).unwrap();
    group.bench_function("norm_certificate_gradient_lanczos", |b| {
        b.iter(|| black_box(induced_norm(&sys, &gradient, &options).unwrap()))
    });
    group.finish();
}

fn dense_moderate(c: &mut Criterion) {
    let sys = PdDoubleIntegrator::paper(3, 1000, 0.3, 2).system().unwrap();
    let weights = Weights::new(&sys, &[1.0; 3], &[1e-9; 3]).unwrap();
    let e = error_signal(sys.output_len());
    let mut group = c.benchmark_group("lifted_n1000");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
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
