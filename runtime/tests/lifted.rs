//! The lifted-system module (docs/method.md §3.13) on synthetic LTV systems: `G` dense
//! against matrix-free and against products of the Jacobians, the laws against their
//! defining equations, the q-filter against the Butterworth magnitude, and the
//! certificates against each other and against iterated trials.

use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use runtime::lifted::synthetic::PdDoubleIntegrator;
use runtime::lifted::*;

const UNLIMITED: usize = usize::MAX;

fn random_vector(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..len).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    norm(&diff) / norm(b).max(f64::MIN_POSITIVE)
}

fn mat_vec(m: &Mat<f64>, v: &[f64]) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)] * v[j]).sum())
        .collect()
}

fn system(joints: usize, samples: usize, seed: u64) -> LtvSystem {
    PdDoubleIntegrator::paper(joints, samples, 0.3, seed)
        .system()
        .unwrap()
}

/// The output `y = q + 0.05 s · qd` at `dt = 10 ms`: relative degree one, so `G` is well
/// conditioned (with `y = q` its smallest singular value underflows, §3.13.7).
fn conditioned_system(joints: usize, samples: usize, seed: u64) -> LtvSystem {
    PdDoubleIntegrator {
        dt: 0.01,
        velocity_output: 0.05,
        ..PdDoubleIntegrator::paper(joints, samples, 0.3, seed)
    }
    .system()
    .unwrap()
}

fn largest_singular_value(sys: &LtvSystem) -> f64 {
    sys.dense(UNLIMITED).unwrap().singular_values().unwrap()[0]
}

/// Every block `(i, j)` of the dense `G` is `C Φ(i+1, j+1) B_j` (by faer products, to
/// `tolerance` relative to the block), zero above the diagonal, and the diagonal blocks
/// are `C B_j`.
fn assert_blocks_are_products(sys: &LtvSystem, g: &Mat<f64>, tolerance: f64, what: &str) {
    let (p, m) = (sys.outputs(), sys.inputs());
    for j in 0..sys.samples() {
        let mut transition = sys.b(j).to_owned();
        for i in 0..sys.samples() {
            let block = g.as_ref().submatrix(i * p, j * m, p, m).to_owned();
            if i < j {
                assert!(
                    block.norm_max() == 0.0,
                    "{what}: block ({i}, {j}) above the diagonal"
                );
                continue;
            }
            if i > j {
                transition = sys.a(i) * &transition;
            }
            let expected = sys.c() * &transition;
            let error = (&block - &expected).norm_max();
            assert!(
                error <= tolerance * expected.norm_max().max(1e-300),
                "{what}: block ({i}, {j}): {error}"
            );
        }
        let diagonal = sys.diagonal_block(j);
        let block = g.as_ref().submatrix(j * p, j * m, p, m).to_owned();
        let error = (block - &diagonal).norm_max();
        assert!(
            error <= tolerance * diagonal.norm_max().max(1e-300),
            "{what}: diagonal block {j}: {error}"
        );
    }
}

#[test]
fn dense_g_is_the_product_of_the_jacobians() {
    let sys = system(2, 12, 1);
    let g = sys.dense(UNLIMITED).unwrap();
    assert_blocks_are_products(&sys, &g, 1e-15, "2 joints");
}

/// A system of the given shape with seeded random Jacobians, `A_k` within 0.2 of the
/// identity in every entry.
fn random_system(shape: (usize, usize, usize), samples: usize, seed: u64) -> LtvSystem {
    let (states, inputs, outputs) = shape;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut random = |rows, cols, identity: f64| {
        Mat::from_fn(rows, cols, |i, j| {
            let diagonal = if i == j { identity } else { 0.0 };
            diagonal + 0.2 * rng.random_range(-1.0..1.0)
        })
    };
    let a: Vec<Mat<f64>> = (0..samples).map(|_| random(states, states, 1.0)).collect();
    let b: Vec<Mat<f64>> = (0..samples).map(|_| random(states, inputs, 0.0)).collect();
    let c = random(outputs, states, 0.0);
    LtvSystem::new(&a, &b, &c).unwrap()
}

#[test]
fn dense_g_and_the_normal_matrix_hold_for_any_shape() {
    // odd s and p ≠ m; panels of columns that start inside a sample's inputs and a last
    // partial panel; a sample's inputs spread over two panels (m = 20); s = m = 1
    for (shape, samples, seed) in [((5, 3, 2), 13, 1), ((3, 20, 1), 4, 2), ((1, 1, 4), 40, 3)] {
        let sys = random_system(shape, samples, seed);
        let (p, m) = (sys.outputs(), sys.inputs());
        let g = sys.dense(UNLIMITED).unwrap();
        assert_eq!((g.nrows(), g.ncols()), (samples * p, samples * m));
        // faer's products may round differently (fused multiply-adds)
        assert_blocks_are_products(&sys, &g, 1e-14, &format!("{shape:?}"));
        let v = random_vector(sys.input_len(), seed);
        let mut gv = vec![0.0; sys.output_len()];
        sys.apply(&v, &mut gv);
        assert!(
            relative_difference(&gv, &mat_vec(&g, &v)) < 1e-12,
            "{shape:?}"
        );

        let q: Vec<f64> = (0..p).map(|i| 1.0 + i as f64).collect();
        let r: Vec<f64> = (0..m).map(|i| 1e-2 * (1.0 + i as f64)).collect();
        let weights = Weights::new(&sys, &q, &r).unwrap();
        let h = normal_matrix(&sys, &weights, UNLIMITED).unwrap();
        let qg = Mat::from_fn(g.nrows(), g.ncols(), |i, j| q[i % p] * g[(i, j)]);
        let mut reference = g.transpose() * &qg;
        for k in 0..sys.input_len() {
            reference[(k, k)] += r[k % m];
        }
        let error = (&h - &reference).norm_max() / reference.norm_max();
        assert!(error < 1e-12, "{shape:?}: relative error {error}");
        assert!(
            h == h.transpose().to_owned(),
            "{shape:?}: H is not symmetric"
        );
    }
}

#[test]
fn dense_and_matrix_free_g_agree_and_the_adjoint_is_the_transpose() {
    let sys = system(3, 300, 2);
    let g = sys.dense(UNLIMITED).unwrap();
    assert_eq!((g.nrows(), g.ncols()), (900, 900));
    for seed in 0..3 {
        let v = random_vector(sys.input_len(), 10 + seed);
        let w = random_vector(sys.output_len(), 20 + seed);
        let mut gv = vec![0.0; sys.output_len()];
        sys.apply(&v, &mut gv);
        let mut gtw = vec![0.0; sys.input_len()];
        sys.apply_transpose(&w, &mut gtw);
        assert!(relative_difference(&gv, &mat_vec(&g, &v)) < 1e-10);
        let gt = g.transpose().to_owned();
        assert!(relative_difference(&gtw, &mat_vec(&gt, &w)) < 1e-10);
        let (left, right) = (dot(&gv, &w), dot(&v, &gtw));
        assert!(
            (left - right).abs() <= 1e-12 * left.abs().max(right.abs()),
            "{left} vs {right}"
        );
    }
}

#[test]
fn row_major_data_gives_the_same_system() {
    let (a, b, c) = PdDoubleIntegrator::paper(2, 5, 0.3, 3).matrices();
    let row_major = |ms: &[Mat<f64>]| -> Vec<f64> {
        ms.iter()
            .flat_map(|m| (0..m.nrows()).flat_map(move |i| (0..m.ncols()).map(move |j| m[(i, j)])))
            .collect()
    };
    let from_rows = LtvSystem::from_row_major(
        4,
        2,
        2,
        &row_major(&a),
        &row_major(&b),
        &row_major(std::slice::from_ref(&c)),
    )
    .unwrap();
    let from_mats = LtvSystem::new(&a, &b, &c).unwrap();
    assert_eq!(from_rows.samples(), 5);
    for k in 0..5 {
        assert_eq!(from_rows.a(k).to_owned(), from_mats.a(k).to_owned());
        assert_eq!(from_rows.b(k).to_owned(), from_mats.b(k).to_owned());
    }
    assert_eq!(from_rows.c().to_owned(), c);
}

#[test]
fn the_structured_normal_matrix_equals_gtqg_plus_r() {
    let sys = conditioned_system(3, 40, 4);
    let weights = Weights::new(&sys, &[1.0, 2.0, 0.5], &[1e-3, 2e-3, 5e-4]).unwrap();
    let h = normal_matrix(&sys, &weights, UNLIMITED).unwrap();
    let g = sys.dense(UNLIMITED).unwrap();
    let n = sys.samples();
    let q = Mat::from_fn(3 * n, 3 * n, |i, j| {
        if i == j {
            weights.output()[i % 3]
        } else {
            0.0
        }
    });
    let r = Mat::from_fn(3 * n, 3 * n, |i, j| {
        if i == j {
            weights.input()[i % 3]
        } else {
            0.0
        }
    });
    let reference = g.transpose() * &q * &g + &r;
    let error = (&h - &reference).norm_max() / reference.norm_max();
    assert!(error < 1e-12, "relative error {error}");
}

fn assert_adjoint(law: &dyn LearningOperator, seed: u64) {
    let e = random_vector(law.error_len(), seed);
    let w = random_vector(law.update_len(), seed + 1);
    let mut le = vec![0.0; law.update_len()];
    law.apply(&e, &mut le);
    let mut ltw = vec![0.0; law.error_len()];
    law.apply_transpose(&w, &mut ltw);
    let (left, right) = (dot(&le, &w), dot(&e, &ltw));
    let scale = norm(&le) * norm(&w) + norm(&e) * norm(&ltw);
    assert!(
        (left - right).abs() <= 1e-11 * scale,
        "{law:?}: ⟨Le, w⟩ = {left}, ⟨e, Lᵀw⟩ = {right}"
    );
}

#[test]
fn norm_optimal_riccati_agrees_with_the_dense_cholesky_solution() {
    let sys = system(3, 400, 5);
    // r ≈ 10⁻⁶ σ_max(G)²: the normal matrix has a condition number of about 10⁶
    let r = 1e-6 * largest_singular_value(&sys).powi(2);
    let weights = Weights::new(&sys, &[1.0, 3.0, 0.7], &[r, 2.0 * r, 0.5 * r]).unwrap();
    let dense = NormOptimalDense::new(&sys, &weights, UNLIMITED).unwrap();
    let riccati = NormOptimalRiccati::new(&sys, &weights).unwrap();
    for seed in 0..3 {
        let e = random_vector(sys.output_len(), 30 + seed);
        let du_dense = dense.update(&e).unwrap();
        let du_riccati = riccati.update(&e).unwrap();
        let difference = relative_difference(&du_riccati, &du_dense);
        assert!(difference < 1e-9, "relative difference {difference}");
        // and the dense solution satisfies the normal equations (GᵀQG + R) Δu = GᵀQ e
        let h = normal_matrix(&sys, &weights, UNLIMITED).unwrap();
        let mut qe = e.clone();
        for (i, v) in qe.iter_mut().enumerate() {
            *v *= weights.output()[i % 3];
        }
        let mut gtqe = vec![0.0; sys.input_len()];
        sys.apply_transpose(&qe, &mut gtqe);
        assert!(relative_difference(&mat_vec(&h, &du_dense), &gtqe) < 1e-9);
    }
    assert_adjoint(&dense, 40);
    assert_adjoint(&riccati, 41);
}

#[test]
fn norm_optimal_update_is_the_minimiser_of_its_cost() {
    let sys = conditioned_system(2, 60, 6);
    let weights = Weights::new(&sys, &[1.0, 2.0], &[1e-4, 3e-4]).unwrap();
    let law = NormOptimalRiccati::new(&sys, &weights).unwrap();
    let e = random_vector(sys.output_len(), 7);
    let cost = |du: &[f64]| {
        let mut gdu = vec![0.0; sys.output_len()];
        sys.apply(du, &mut gdu);
        let tracking: f64 = (0..e.len())
            .map(|i| weights.output()[i % 2] * (e[i] - gdu[i]).powi(2))
            .sum();
        let effort: f64 = (0..du.len())
            .map(|i| weights.input()[i % 2] * du[i].powi(2))
            .sum();
        tracking + effort
    };
    let best = law.update(&e).unwrap();
    let optimum = cost(&best);
    for seed in 0..5 {
        let direction = random_vector(best.len(), 100 + seed);
        for step in [1e-3, 1e-1, 1.0] {
            let moved: Vec<f64> = best
                .iter()
                .zip(&direction)
                .map(|(b, d)| b + step * d)
                .collect();
            assert!(cost(&moved) > optimum, "a step of {step} lowered the cost");
        }
    }
}

#[test]
fn gradient_and_inverse_laws_follow_their_definitions() {
    let sys = conditioned_system(3, 50, 8);
    let g = sys.dense(UNLIMITED).unwrap();
    let e = random_vector(sys.output_len(), 9);
    let gradient = Gradient::new(&sys, &[1.0, 2.0, 4.0], 0.5).unwrap();
    let qe: Vec<f64> = e
        .iter()
        .enumerate()
        .map(|(i, v)| v * [1.0, 2.0, 4.0][i % 3])
        .collect();
    let expected: Vec<f64> = mat_vec(&g.transpose().to_owned(), &qe)
        .iter()
        .map(|v| 0.5 * v)
        .collect();
    assert!(relative_difference(&gradient.update(&e).unwrap(), &expected) < 1e-12);
    assert_adjoint(&gradient, 10);

    let inverse = Inverse::new(&sys, 1.0).unwrap();
    let du = inverse.update(&e).unwrap();
    assert!(
        relative_difference(&mat_vec(&g, &du), &e) < 1e-9,
        "G G⁻¹ e ≠ e"
    );
    assert_adjoint(&inverse, 11);
    let d_type = DType::new(&sys, &[0.5, 0.2, 0.1], 0.01).unwrap();
    assert_adjoint(&d_type, 12);
    let du = d_type.update(&e).unwrap();
    assert!((du[3] - 0.5 * (e[3] - e[0]) / 0.01).abs() < 1e-12);
    assert!(
        (du[1] - 0.2 * e[1] / 0.01).abs() < 1e-12,
        "e_0 = 0 before the first sample"
    );
}

#[test]
fn inverse_law_refuses_an_unstable_inverse() {
    // y = q under zero-order hold: a sampling zero near −1, pushed outside the unit
    // circle by the time-varying coupling
    let sys = system(3, 400, 5);
    let error = Inverse::new(&sys, 1.0).unwrap_err();
    let LiftedError::UnstableInverse {
        amplification,
        samples,
        ..
    } = error
    else {
        panic!("unexpected error {error}");
    };
    assert!(amplification > 1e20 && samples == 400, "{amplification}");
    assert!(error
        .to_string()
        .starts_with("the inverse of G is unstable: its zero dynamics grow by"));
    // the unperturbed loop has its zero on the unit circle: accepted
    let lti = PdDoubleIntegrator::paper(3, 400, 0.0, 5).system().unwrap();
    let law = Inverse::new(&lti, 1.0).unwrap();
    // (its growth is polynomial: about 5 per sample here)
    assert!(
        law.zero_dynamics_amplification() < 1e4,
        "{}",
        law.zero_dynamics_amplification()
    );
}

#[test]
fn inverse_law_names_the_sample_and_joint_of_a_singular_diagonal_block() {
    let (a, mut b, c) = PdDoubleIntegrator::paper(3, 20, 0.0, 1).matrices();
    // input joint 1 acts on nothing at sample 7
    for row in 0..6 {
        b[7][(row, 1)] = 0.0;
    }
    let sys = LtvSystem::new(&a, &b, &c).unwrap();
    let error = Inverse::new(&sys, 1.0).unwrap_err();
    match &error {
        LiftedError::SingularDiagonalBlock { sample, joint, .. } => {
            assert_eq!((*sample, *joint), (7, 1))
        }
        other => panic!("unexpected error {other}"),
    }
    let message = error.to_string();
    assert!(
        message.contains("at sample 7") && message.contains("input joint 1"),
        "{message}"
    );
    assert!(message.contains("help:"), "{message}");
}

#[test]
fn zero_phase_filter_keeps_symmetry_dc_and_attenuates_above_cutoff() {
    let dt = 1e-3;
    for order in [1, 2] {
        let filter = ZeroPhaseLowPass::new(10.0, dt, order).unwrap();
        let n = 2001;
        // a symmetric pulse about the middle sample, far from both edges
        let pulse: Vec<f64> = (0..n)
            .map(|k| (-((k as f64 - 1000.0) / 40.0).powi(2)).exp())
            .collect();
        let out = filter.filter(&pulse);
        for k in 0..n {
            assert!(
                (out[k] - out[n - 1 - k]).abs() < 1e-9,
                "order {order}: asymmetric at {k}"
            );
        }
        let peak = (0..n).max_by(|&i, &j| out[i].total_cmp(&out[j])).unwrap();
        assert_eq!(peak, 1000, "order {order}: the peak moved");
        // DC gain 1, edges included
        let constant = filter.filter(&vec![2.5; n]);
        assert!(
            constant.iter().all(|v| (v - 2.5).abs() < 1e-12),
            "order {order}: DC gain is not 1"
        );
        // sines: the interior amplitude is the squared Butterworth magnitude
        for frequency in [2.0, 10.0, 50.0, 200.0] {
            let sine: Vec<f64> = (0..n)
                .map(|k| (2.0 * std::f64::consts::PI * frequency * k as f64 * dt).sin())
                .collect();
            let out = filter.filter(&sine);
            let ratio = (std::f64::consts::PI * frequency * dt).tan()
                / (std::f64::consts::PI * 10.0 * dt).tan();
            let expected = 1.0 / (1.0 + ratio.powi(2 * order as i32));
            // least-squares gain on the interior, in phase with the input
            let interior = 500..1500;
            let gain = interior.clone().map(|k| out[k] * sine[k]).sum::<f64>()
                / interior.clone().map(|k| sine[k] * sine[k]).sum::<f64>();
            let quadrature: Vec<f64> = (0..n)
                .map(|k| (2.0 * std::f64::consts::PI * frequency * k as f64 * dt).cos())
                .collect();
            let phase = interior
                .clone()
                .map(|k| out[k] * quadrature[k])
                .sum::<f64>()
                / interior.map(|k| quadrature[k] * quadrature[k]).sum::<f64>();
            assert!(
                (gain - expected).abs() < 2e-3 * expected.max(1e-3),
                "order {order}, {frequency} Hz: {gain} vs {expected}"
            );
            assert!(
                phase.abs() < 1e-3,
                "order {order}, {frequency} Hz: quadrature {phase}"
            );
            if frequency >= 50.0 {
                assert!(
                    gain < 0.04,
                    "order {order}: {frequency} Hz passes with gain {gain}"
                );
            }
        }
        // the transpose is the adjoint
        let x = random_vector(300, 13);
        let y = random_vector(300, 14);
        let (left, right) = (
            dot(&filter.filter(&x), &y),
            dot(&x, &filter.filter_transpose(&y)),
        );
        assert!(
            (left - right).abs() < 1e-12 * left.abs().max(1.0),
            "{left} vs {right}"
        );
    }
    let lead = Lead::new(3);
    assert_eq!(
        lead.shift(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
        vec![4.0, 5.0, 6.0, 6.0, 6.0, 6.0]
    );
    let (x, y) = (random_vector(20, 15), random_vector(20, 16));
    assert!((dot(&lead.shift(&x), &y) - dot(&x, &lead.shift_transpose(&y))).abs() < 1e-14);
}

#[test]
fn shaped_laws_filter_each_joint_and_keep_the_adjoint() {
    let sys = conditioned_system(2, 100, 17);
    let filter = ZeroPhaseLowPass::new(2.0, 0.01, 2).unwrap();
    let law = Shaped::new(
        DType::new(&sys, &[0.3, 0.1], 0.01).unwrap(),
        2,
        Some(filter.clone()),
        Lead::new(2),
    )
    .unwrap();
    assert_adjoint(&law, 18);
    assert!(
        law.causal_diagonal().is_none(),
        "a filtered law is not causal"
    );
    let e = random_vector(sys.output_len(), 19);
    let raw = law.inner().update(&e).unwrap();
    let shaped = law.update(&e).unwrap();
    let joint1: Vec<f64> = raw.iter().skip(1).step_by(2).copied().collect();
    let expected = filter.filter(&Lead::new(2).shift(&joint1));
    let got: Vec<f64> = shaped.iter().skip(1).step_by(2).copied().collect();
    assert!(relative_difference(&got, &expected) < 1e-14);
    let mut bare = raw.clone();
    shape_update(&mut bare, 2, Some(&filter), Lead::new(2)).unwrap();
    assert_eq!(bare, shaped);
}

#[test]
fn bad_input_gets_clear_errors() {
    let sys = system(2, 50, 20);
    let message = Weights::new(&sys, &[1.0, -0.5], &[0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert_eq!(message, "output weight of joint 1 is -0.5, expected a finite number ≥ 0\nhelp: weights are per joint and may be zero but not negative");
    let message = Weights::new(&sys, &[1.0, 1.0], &[f64::NAN, 0.0])
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("input weight of joint 0 is NaN"),
        "{message}"
    );
    let message = ZeroPhaseLowPass::new(500.0, 1e-3, 2)
        .unwrap_err()
        .to_string();
    assert_eq!(message, "q_filter cutoff 500 Hz is at or above the Nyquist frequency 500 Hz (dt = 0.001 s)\nhelp: choose a cutoff below 1/(2 dt), typically well below it");
    assert!(matches!(
        ZeroPhaseLowPass::new(10.0, 1e-3, 3),
        Err(LiftedError::FilterOrder { order: 3 })
    ));
    assert!(ZeroPhaseLowPass::new(0.0, 1e-3, 1)
        .unwrap_err()
        .to_string()
        .contains("q_filter cutoff is 0"));
    let big = system(3, 5000, 21);
    let message = big
        .dense(DEFAULT_DENSE_LIMIT_BYTES)
        .unwrap_err()
        .to_string();
    assert_eq!(message, "the dense G would be 15000×15000 and need 1716.6 MiB, above the limit of 1024.0 MiB\nhelp: use the matrix-free path (LtvSystem::apply and apply_transpose) or raise the limit");
    let message = NormOptimalDense::new(
        &big,
        &Weights::new(&big, &[1.0; 3], &[1.0; 3]).unwrap(),
        DEFAULT_DENSE_LIMIT_BYTES,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(message, "the dense normal matrix GᵀQG + R would be 15000×15000 and need 1716.6 MiB, above the limit of 1024.0 MiB\nhelp: use the matrix-free path (NormOptimalRiccati) or raise the limit");
    let message = Shaped::new(
        DType::new(&sys, &[0.1, 0.1], 1e-3).unwrap(),
        2,
        None,
        Lead::new(50),
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.starts_with("lead of 50 samples does not fit a trial of 50 control samples"),
        "{message}"
    );
    let (a, mut b, c) = PdDoubleIntegrator::paper(2, 4, 0.0, 1).matrices();
    b[2][(3, 1)] = f64::INFINITY;
    assert_eq!(
        LtvSystem::new(&a, &b, &c).unwrap_err().to_string(),
        "B_k at sample 2 has a non-finite entry (inf) at row 3, column 1"
    );
    let message = LtvSystem::new(&a, &b[..3], &c).unwrap_err().to_string();
    assert_eq!(message, "the list of B_k has 3 values, expected 4");
    let message = LtvSystem::new(
        &a,
        &[
            Mat::zeros(4, 2),
            Mat::zeros(4, 3),
            Mat::zeros(4, 2),
            Mat::zeros(4, 2),
        ],
        &c,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(message, "B_k at sample 1 is 4×3, expected 4×2");
    assert_eq!(
        Gradient::new(&sys, &[1.0, 1.0], 1.0)
            .unwrap()
            .update(&[0.0; 3])
            .unwrap_err()
            .to_string(),
        "the error e has 3 values, expected 100"
    );
    let rectangular = LtvSystem::new(&a[..1], &[Mat::zeros(4, 1)], &c).unwrap();
    assert_eq!(
        Inverse::new(&rectangular, 1.0).unwrap_err().to_string(),
        "the inverse law needs as many inputs as outputs, the system has 1 inputs and 2 outputs"
    );
    let zero_weights = Weights::new(&sys, &[1.0, 0.0], &[0.0, 0.0]).unwrap();
    let message = NormOptimalRiccati::new(&sys, &zero_weights)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("is not positive definite") && message.contains("help:"),
        "{message}"
    );
}

fn iterate_trials(
    sys: &LtvSystem,
    law: &dyn LearningOperator,
    trials: usize,
    seed: u64,
) -> Vec<f64> {
    let mut e = random_vector(sys.output_len(), seed);
    let mut norms = vec![norm(&e)];
    let mut ge = vec![0.0; sys.output_len()];
    for _ in 0..trials {
        let du = law.update(&e).unwrap();
        sys.apply(&du, &mut ge);
        e.iter_mut().zip(&ge).for_each(|(e, g)| *e -= g);
        norms.push(norm(&e));
    }
    norms
}

fn dense_options() -> CertificateOptions {
    CertificateOptions {
        strategy: Strategy::Dense,
        ..Default::default()
    }
}

fn matrix_free_options() -> CertificateOptions {
    CertificateOptions {
        strategy: Strategy::MatrixFree,
        ..Default::default()
    }
}

#[test]
fn causal_certificates_come_exactly_from_the_diagonal_blocks() {
    // a short trial: the dense eigenvalues of a block-triangular T are ill-conditioned
    // (about ε^(1/N)), so the dense reference is only accurate for small N
    let sys = conditioned_system(2, 6, 22);
    let d_type = DType::new(&sys, &[6.0, 12.0], 0.01).unwrap();
    let exact = spectral_radius(&sys, &d_type, &CertificateOptions::default()).unwrap();
    assert_eq!(exact.method, Method::DiagonalBlocks);
    let dense = spectral_radius(&sys, &d_type, &dense_options()).unwrap();
    assert_eq!(dense.method, Method::DenseEigenvalues);
    assert!(
        (exact.value - dense.value).abs() < 1e-6,
        "{} vs {}",
        exact.value,
        dense.value
    );
    // the inverse law with step β leaves T = (1 − β) I
    let inverse = Inverse::new(&sys, 0.5).unwrap();
    let certificate = certify(&sys, &inverse, &CertificateOptions::default()).unwrap();
    assert!((certificate.spectral_radius.value - 0.5).abs() < 1e-9);
    assert!(
        (certificate.norm.value - 0.5).abs() < 1e-6,
        "{}",
        certificate.norm.value
    );
}

/// An iterative estimate brackets the dense value: `value ≤ dense ≤ upper_bound` (up to
/// rounding), and the bracket is as narrow as asked unless the value exceeds 1.
fn assert_brackets(name: &str, iterative: &Estimate, dense: f64, accuracy: f64) {
    let (lower, upper) = (iterative.value, iterative.upper_bound);
    assert!(
        lower <= dense + 1e-10 && dense <= upper + 1e-10,
        "{name}: dense {dense} outside [{lower}, {upper}]"
    );
    assert!(
        upper - lower <= accuracy || lower > 1.0,
        "{name}: [{lower}, {upper}] wider than {accuracy}"
    );
}

#[test]
fn dense_and_iterative_certificates_agree() {
    let sys = conditioned_system(3, 100, 23);
    let sigma_max = largest_singular_value(&sys);
    let r = 1e-3 * sigma_max * sigma_max;
    // unequal output weights: T is symmetric only in the Q inner product
    let weights = Weights::new(&sys, &[1.0, 2.0, 0.5], &[r, r, r]).unwrap();
    let norm_optimal = NormOptimalRiccati::new(&sys, &weights).unwrap();
    let gradient = Gradient::new(&sys, &[1.0; 3], 1.0 / (sigma_max * sigma_max)).unwrap();
    let filtered = Shaped::new(
        DType::new(&sys, &[10.0, 10.0, 10.0], 0.01).unwrap(),
        3,
        Some(ZeroPhaseLowPass::new(5.0, 0.01, 2).unwrap()),
        Lead::new(2),
    )
    .unwrap();
    // ρ of a law on the model it was built on: from ‖A⁻¹‖₂ (eq. (3.49)); with equal
    // output weights (the gradient law here) T is symmetric and its norm is ρ
    let (on_inverse, lanczos) = (Method::LanczosOnInverse, Method::LanczosBidiagonalisation);
    let laws: [(&str, &dyn LearningOperator, Method, Method); 3] = [
        ("norm-optimal", &norm_optimal, on_inverse, lanczos),
        ("gradient", &gradient, on_inverse, on_inverse),
        (
            "filtered D-type with lead",
            &filtered,
            Method::KrylovSchur,
            lanczos,
        ),
    ];
    for (name, law, radius_method, norm_method) in laws {
        let dense = certify(&sys, law, &dense_options()).unwrap();
        // Krylov–Schur with a budget larger than the default's (which is sized for long
        // trials, where it either converges in a restart or two or not at all)
        let budget = CertificateOptions {
            krylov_dim: 160,
            max_restarts: 100,
            ..matrix_free_options()
        };
        let iterative = certify(&sys, law, &budget).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(iterative.spectral_radius.method, radius_method, "{name}");
        assert_eq!(iterative.norm.method, norm_method, "{name}");
        let (rho_d, norm_d) = (dense.spectral_radius.value, dense.norm.value);
        let accuracy = matrix_free_options().accuracy;
        if radius_method == Method::KrylovSchur {
            let rho_i = iterative.spectral_radius.value;
            assert!(
                (rho_d - rho_i).abs() < 1e-8,
                "{name}: ρ dense {rho_d}, iterative {rho_i}"
            );
            // within the default budget it does not converge here, and the spectral
            // radius is bounded by the norm (eq. (3.48)), with no lower bound claimed
            let bounded = spectral_radius(&sys, law, &matrix_free_options()).unwrap();
            assert_eq!(bounded.method, Method::NormBound, "{name}");
            assert_eq!(bounded.value, 0.0);
            assert!(rho_d <= bounded.upper_bound && norm_d <= bounded.upper_bound + 1e-10);
        } else {
            assert_brackets(name, &iterative.spectral_radius, rho_d, accuracy);
        }
        assert_brackets(name, &iterative.norm, norm_d, accuracy);
        // asked for more, Lanczos gives the dense values to rounding, except that a
        // value above 1 is decided (and returned) as soon as the lower bound passes 1
        let tight = CertificateOptions {
            accuracy: 1e-10,
            ..budget
        };
        let (rho_t, norm_t) = (
            spectral_radius(&sys, law, &tight).unwrap().value,
            induced_norm(&sys, law, &tight).unwrap().value,
        );
        for (what, tight, dense) in [("norm", norm_t, norm_d), ("ρ", rho_t, rho_d)] {
            if dense > 1.0 + 1e-6 {
                assert!(
                    tight > 1.0 && tight <= dense + 1e-10,
                    "{name}: {what} {tight}"
                );
            } else {
                assert!(
                    (tight - dense).abs() < 1e-8,
                    "{name}: {what} {tight} vs {dense}"
                );
            }
        }
    }
}

/// The paper's trial (paper_arm, experiments/paper.yaml) cut to `duration`, exactly
/// linearised along the desired motion on the nominal model, observed through
/// `y = q + τ qd`.
fn paper_arm_system(duration: f64, tau: f64) -> LtvSystem {
    use generated::{PaperArm, RobotModel};
    use runtime::experiment::{registered_robots, Experiment};
    use runtime::law::output_matrix;
    use runtime::linearise::linearise_along_desired;
    use runtime::run::{desired_trajectory, trial_settings};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/paper.yaml");
    let mut e = Experiment::load(&path, &[], &registered_robots()).unwrap();
    e.duration = duration;
    e.intervals = (duration / e.dt).round() as usize;
    let lin = linearise_along_desired::<PaperArm, 3>(
        &PaperArm::nominal_params(),
        &trial_settings::<3>(&e),
        &desired_trajectory::<3>(&e),
    )
    .unwrap();
    LtvSystem::from_row_major(lin.states(), 3, 3, &lin.a, &lin.b, &output_matrix(3, tau)).unwrap()
}

#[test]
fn iterative_certificates_bracket_the_dense_ones_on_the_paper_arm() {
    let sys = paper_arm_system(0.4, 0.05);
    let position_output = paper_arm_system(0.4, 0.0);
    assert_eq!(sys.output_len(), 1200);
    let norm_optimal =
        NormOptimalRiccati::new(&sys, &Weights::new(&sys, &[1.0; 3], &[1e-9; 3]).unwrap()).unwrap();
    let gradient = Gradient::new(&sys, &[1.0; 3], 100.0).unwrap();
    let d_type = DType::new(&position_output, &[0.05, 0.095, 0.06], 1e-3).unwrap();
    let options = matrix_free_options();
    for (name, system, law) in [
        ("norm-optimal", &sys, &norm_optimal as &dyn LearningOperator),
        ("gradient", &sys, &gradient),
        ("D-type on y = q", &position_output, &d_type),
    ] {
        let dense = certify(system, law, &dense_options()).unwrap();
        let iterative = certify(system, law, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        eprintln!("{name}: dense {dense:?}\n   iterative {iterative:?}");
        assert_brackets(name, &iterative.norm, dense.norm.value, options.accuracy);
        if iterative.spectral_radius.method == Method::DiagonalBlocks {
            // exact; the dense eigenvalues of a block-triangular T are not (§3.13.6)
            assert!(iterative.spectral_radius.value < 1.0);
        } else {
            let rho = dense.spectral_radius.value;
            assert_brackets(name, &iterative.spectral_radius, rho, options.accuracy);
            // eq. (3.49): ρ < 1 decided, and 1 − ρ itself (6.3·10⁻⁸ for the gradient law)
            // to the Lanczos accuracy, relative
            let estimate = &iterative.spectral_radius;
            assert_eq!(estimate.method, Method::LanczosOnInverse, "{name}");
            assert!(estimate.upper_bound < 1.0, "{name}: {estimate:?}");
            let (gap, gap_bound) = (1.0 - rho, 1.0 - estimate.upper_bound);
            assert!(
                gap_bound <= gap * (1.0 + 1e-6)
                    && gap_bound >= gap * (1.0 - 3.0 * options.accuracy),
                "{name}: 1 − ρ {gap}, certified {gap_bound}"
            );
        }
    }
}

#[test]
fn a_gain_certified_monotone_decreases_the_error_in_every_trial() {
    let sys = conditioned_system(3, 200, 24);
    let weights = Weights::new(&sys, &[1.0, 1.0, 1.0], &[1e-8, 1e-8, 1e-8]).unwrap();
    let law = NormOptimalRiccati::new(&sys, &weights).unwrap();
    let certificate = certify(&sys, &law, &CertificateOptions::default()).unwrap();
    assert!(certificate.monotone(), "norm {}", certificate.norm.value);
    let norms = iterate_trials(&sys, &law, 20, 25);
    for pair in norms.windows(2) {
        assert!(
            pair[1] < pair[0],
            "‖e‖ went from {} to {}",
            pair[0],
            pair[1]
        );
        assert!(pair[1] <= certificate.norm.value * pair[0] * (1.0 + 1e-12));
    }
}

#[test]
fn a_planted_gain_with_spectral_radius_above_one_makes_the_error_grow() {
    let sys = conditioned_system(2, 150, 26);
    let law = Inverse::new(&sys, 2.5).unwrap();
    let certificate = certify(&sys, &law, &CertificateOptions::default()).unwrap();
    assert!(
        (certificate.spectral_radius.value - 1.5).abs() < 1e-9,
        "{}",
        certificate.spectral_radius.value
    );
    assert!(!certificate.converges());
    let norms = iterate_trials(&sys, &law, 10, 27);
    for pair in norms.windows(2) {
        assert!(
            pair[1] > 1.49 * pair[0],
            "‖e‖ went from {} to {}",
            pair[0],
            pair[1]
        );
    }
    // and a dense planted law: too large a D-type gain on a coarse grid
    let coarse = conditioned_system(2, 30, 28);
    let planted = DenseLaw::new(
        DType::new(&coarse, &[250.0, 250.0], 0.01).unwrap().dense(),
        2,
        2,
    )
    .unwrap();
    let rho = spectral_radius(&coarse, &planted, &CertificateOptions::default()).unwrap();
    assert_eq!(rho.method, Method::DiagonalBlocks);
    assert!(rho.value > 1.0, "{}", rho.value);
    let norms = iterate_trials(&coarse, &planted, 60, 29);
    assert!(
        norms[60] > 10.0 * norms[0],
        "‖e‖ {} → {}",
        norms[0],
        norms[60]
    );
}
