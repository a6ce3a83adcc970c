//! The largest singular value of a matrix-free operator `X` by Golub–Kahan–Lanczos
//! bidiagonalisation (the right vectors reorthogonalised), from a random start, with an error
//! bound that does not depend on the gaps of the spectrum (docs/method.md §3.13.6,
//! eq. (3.47)).
//!
//! After `k` steps the largest Ritz value `θ_k` of `XᵀX` (the largest eigenvalue of
//! `B_kᵀ B_k`, `B_k` the bidiagonal) is the maximum of the Rayleigh quotient over the
//! Krylov space `span{v, XᵀX v, …, (XᵀX)^{k−1} v}`, so `√θ_k ≤ ‖X‖₂`. For a start `v`
//! uniform on the unit sphere, Kuczyński and Woźniakowski (SIAM J. Matrix Anal. Appl. 13,
//! 1992, Thm. 4.2) bound the probability of a relative shortfall `ε`:
//! `P(θ_k < (1 − ε) λ_max) ≤ 1.648 √n e^{−√ε (2k − 1)}`, whatever the eigenvalues, so a
//! cluster at the top of the spectrum (the sampled operators' quasi-continuous spectrum,
//! §3.13.7) costs nothing. Solving for `ε` at a failure probability `δ` gives the upper
//! bound `√(θ_k / (1 − ε_k))`; the iteration stops when it is within the requested
//! accuracy of the lower bound, or as soon as the lower bound exceeds 1 (then
//! `‖X‖₂ ≥ 1` is decided). The returned lower bound is recomputed as `‖X y‖ / ‖y‖` for the
//! Ritz vector `y`, and must agree with `√θ_k` (to 10⁻⁸, relative above 1 and absolute
//! below): a disagreement (lost orthogonality) is an error, not a number.

use faer::linalg::matmul::matmul;
use faer::{Accum, Col, Mat, Par, Side};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A square operator given by its products.
pub(crate) trait Products {
    /// `n`, the dimension.
    fn len(&self) -> usize;
    /// `out = X x`.
    fn apply(&self, x: &[f64], out: &mut [f64]);
    /// `out = Xᵀ x`.
    fn apply_transpose(&self, x: &[f64], out: &mut [f64]);
}

/// When to stop and how sure the upper bound is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stopping {
    /// Stop when `upper − lower ≤ accuracy` (times `lower` when `relative`).
    pub accuracy: f64,
    /// Whether `accuracy` is relative to the norm (for norms of any size, e.g. `‖G⁻¹‖₂`);
    /// absolute, the iteration also stops when the lower bound exceeds 1.
    pub relative: bool,
    /// `δ`: the probability (over the random start) that the upper bound is wrong.
    pub failure_probability: f64,
    /// The most steps (products with `X` and with `Xᵀ` each).
    pub max_steps: usize,
    /// Seed of the random start.
    pub seed: u64,
}

impl Stopping {
    /// Whether the bounds are close enough, or (absolute) `‖X‖₂ ≥ 1` is decided.
    fn met(&self, lower: f64, upper: f64) -> bool {
        if self.relative {
            upper - lower <= self.accuracy * lower
        } else {
            upper - lower <= self.accuracy || lower > 1.0 + 1e-12
        }
    }
}

/// `‖X‖₂ ∈ [lower, upper]` (the upper bound with probability ≥ 1 − δ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NormBound {
    /// `‖X y‖ / ‖y‖` for the Ritz vector `y`: a lower bound on `‖X‖₂`.
    pub lower: f64,
    /// The Kuczyński–Woźniakowski upper bound.
    pub upper: f64,
    /// Steps taken.
    pub steps: usize,
}

/// Why the iteration gave no bound.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LanczosFailure {
    /// The bounds were still further apart than the accuracy after the last step.
    NotConverged {
        /// Steps taken.
        steps: usize,
        /// The bounds reached.
        lower: f64,
        /// The upper bound reached.
        upper: f64,
    },
    /// The recomputed Ritz value disagrees with the bidiagonal's.
    Inconsistent {
        /// `√θ_k`.
        ritz: f64,
        /// `‖X y‖ / ‖y‖`.
        recomputed: f64,
    },
}

/// The relative shortfall `ε_k` of eq. (3.47) at failure probability `δ` after a Krylov
/// space of dimension `k` (counted conservatively as `k − 1` products); `None` while the
/// bound says nothing (`ε ≥ 1`).
pub(crate) fn relative_shortfall(dimension: usize, n: usize, delta: f64) -> Option<f64> {
    if dimension < 2 {
        return None;
    }
    let products = (dimension - 1) as f64;
    let log = (1.648 * (n as f64).sqrt() / delta).ln().max(0.0);
    let epsilon = (log / (2.0 * products - 1.0)).powi(2);
    (epsilon < 1.0).then_some(epsilon)
}

/// A start vector uniform on the unit sphere (normalised Gaussian, Box–Muller), seeded.
pub(crate) fn uniform_on_sphere(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v: Vec<f64> = (0..n)
        .map(|_| {
            let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
            let u2: f64 = rng.random();
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect();
    let length = norm(&v);
    scale(&mut v, 1.0 / length);
    v
}

/// `aᵀ b` with eight partial sums (so that the compiler vectorises it).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut partial = [0.0; 8];
    let (a_chunks, b_chunks) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = a_chunks
        .remainder()
        .iter()
        .zip(b_chunks.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a_chunks.zip(b_chunks) {
        for ((p, x), y) in partial.iter_mut().zip(x).zip(y) {
            *p += x * y;
        }
    }
    partial.iter().sum::<f64>() + tail
}

fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

fn scale(v: &mut [f64], factor: f64) {
    v.iter_mut().for_each(|x| *x *= factor);
}

/// The largest eigenvalue of the symmetric tridiagonal matrix with diagonal `d` and
/// off-diagonal `e` (`e[i]` couples `i` and `i + 1`), by Sturm-sequence bisection.
fn tridiagonal_largest(d: &[f64], e: &[f64]) -> f64 {
    let k = d.len();
    let off = |i: usize| if i < e.len() { e[i].abs() } else { 0.0 };
    let mut high = (0..k)
        .map(|i| d[i] + off(i) + if i > 0 { off(i - 1) } else { 0.0 })
        .fold(f64::MIN, f64::max);
    let mut low = (0..k)
        .map(|i| d[i] - off(i) - if i > 0 { off(i - 1) } else { 0.0 })
        .fold(f64::MAX, f64::min);
    // eigenvalues below x: the negative pivots of T − x I
    let below = |x: f64| {
        let mut count = 0;
        let mut q = 1.0;
        for i in 0..k {
            let coupling = if i > 0 { e[i - 1] * e[i - 1] } else { 0.0 };
            q = d[i] - x - if i > 0 { coupling / q } else { 0.0 };
            if q == 0.0 {
                q = -f64::EPSILON * (x.abs() + 1.0);
            }
            if q < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let middle = 0.5 * (low + high);
        if middle <= low || middle >= high {
            break;
        }
        if below(middle) == k {
            high = middle;
        } else {
            low = middle;
        }
    }
    high
}

/// Orthogonalises `x` against the first `count` columns of `basis` by classical
/// Gram–Schmidt, with a second pass only when the first removed most of `x` ("twice is
/// enough", Kahan–Parlett).
fn orthogonalise(basis: &Mat<f64>, count: usize, x: &mut [f64]) {
    let mut length = norm(x);
    for _ in 0..2 {
        let coefficients: Vec<f64> = (0..count).map(|j| dot(basis.col_as_slice(j), x)).collect();
        for (j, c) in coefficients.into_iter().enumerate() {
            x.iter_mut()
                .zip(basis.col_as_slice(j))
                .for_each(|(x, q)| *x -= c * q);
        }
        let after = norm(x);
        if after > 0.5 * length {
            break;
        }
        length = after;
    }
}

/// A new Lanczos vector shorter than this, relative to the largest coefficient so far,
/// means that the Krylov space is invariant: its Ritz value is then exact.
const BREAKDOWN: f64 = 1e-12;

/// The bounds on `‖X‖₂` (module documentation).
pub(crate) fn norm_bounds(x: &dyn Products, stop: &Stopping) -> Result<NormBound, LanczosFailure> {
    let n = x.len();
    let max_steps = stop.max_steps.clamp(1, n);
    let mut v_basis = Mat::<f64>::zeros(n, max_steps + 1);
    let mut u_basis = Mat::<f64>::zeros(n, max_steps.min(2));
    v_basis
        .col_as_slice_mut(0)
        .copy_from_slice(&uniform_on_sphere(n, stop.seed));
    let (mut alphas, mut betas) = (Vec::new(), Vec::new());
    let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
    let (mut lower, mut upper) = (0.0, f64::INFINITY);
    let mut steps = 0;
    let mut exact = false;
    // the largest α or β so far: a lower bound on ‖X‖₂, the scale of a breakdown
    let mut size = 0.0_f64;
    while steps < max_steps {
        let k = steps;
        // u_k = X v_k − β_{k−1} u_{k−1}; only the v are reorthogonalised (one-sided, which
        // keeps the singular values of B_k accurate, Simon–Zha) — the u by the recurrence
        x.apply(v_basis.col_as_slice(k), &mut u);
        if k > 0 {
            let beta = betas[k - 1];
            u.iter_mut()
                .zip(u_basis.col_as_slice((k - 1) % 2))
                .for_each(|(x, previous)| *x -= beta * previous);
        }
        let alpha = norm(&u);
        alphas.push(alpha);
        steps += 1;
        size = size.max(alpha);
        if alpha <= BREAKDOWN * size {
            exact = true; // X v_k lies in the span already: the Krylov space is invariant
        } else {
            scale(&mut u, 1.0 / alpha);
            u_basis.col_as_slice_mut(k % 2).copy_from_slice(&u);
            // v_{k+1} = Xᵀ u_k − α_k v_k, orthogonalised against all v
            x.apply_transpose(&u, &mut v);
            orthogonalise(&v_basis, k + 1, &mut v);
            let beta = norm(&v);
            size = size.max(beta);
            if beta <= BREAKDOWN * size {
                exact = true;
            } else {
                scale(&mut v, 1.0 / beta);
                v_basis.col_as_slice_mut(k + 1).copy_from_slice(&v);
            }
            betas.push(beta);
        }
        let theta = largest_ritz_value(&alphas, &betas);
        lower = theta.sqrt();
        upper = if exact {
            lower
        } else {
            relative_shortfall(steps, n, stop.failure_probability)
                .map_or(f64::INFINITY, |epsilon| (theta / (1.0 - epsilon)).sqrt())
        };
        if exact || stop.met(lower, upper) {
            break;
        }
    }
    if !(exact || stop.met(lower, upper)) {
        return Err(LanczosFailure::NotConverged {
            steps,
            lower,
            upper,
        });
    }
    let recomputed = verify(x, &v_basis, &alphas, &betas)?;
    Ok(NormBound {
        lower: recomputed,
        upper: upper.max(recomputed),
        steps,
    })
}

/// `θ_k`: the largest eigenvalue of `B_kᵀ B_k` (diagonal `α_i² + β_{i−1}²`, off-diagonal
/// `α_i β_i`).
fn largest_ritz_value(alphas: &[f64], betas: &[f64]) -> f64 {
    let k = alphas.len();
    let d: Vec<f64> = (0..k)
        .map(|i| alphas[i].powi(2) + if i > 0 { betas[i - 1].powi(2) } else { 0.0 })
        .collect();
    let e: Vec<f64> = (0..k - 1).map(|i| alphas[i] * betas[i]).collect();
    tridiagonal_largest(&d, &e)
}

/// `‖X y‖ / ‖y‖` for the Ritz vector `y = V_k s` of the largest Ritz value, checked
/// against `√θ_k`.
fn verify(
    x: &dyn Products,
    v_basis: &Mat<f64>,
    alphas: &[f64],
    betas: &[f64],
) -> Result<f64, LanczosFailure> {
    let k = alphas.len();
    let btb = Mat::<f64>::from_fn(k, k, |i, j| {
        let diagonal =
            |i: usize| alphas[i].powi(2) + if i > 0 { betas[i - 1].powi(2) } else { 0.0 };
        match (i as isize) - (j as isize) {
            0 => diagonal(i),
            1 => alphas[j] * betas[j],
            -1 => alphas[i] * betas[i],
            _ => 0.0,
        }
    });
    let ritz = largest_ritz_value(alphas, betas).sqrt();
    let inconsistent = |recomputed: f64| LanczosFailure::Inconsistent { ritz, recomputed };
    let eigen = btb
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| inconsistent(f64::NAN))?;
    let s = eigen.U().col(k - 1);
    let n = x.len();
    let mut y = Col::<f64>::zeros(n);
    matmul(
        y.as_mut().as_mat_mut(),
        Accum::Replace,
        v_basis.as_ref().subcols(0, k),
        s.as_mat(),
        1.0,
        Par::Seq,
    );
    let y: Vec<f64> = (0..n).map(|i| y[i]).collect();
    let mut xy = vec![0.0; n];
    x.apply(&y, &mut xy);
    let recomputed = norm(&xy) / norm(&y);
    // relative for norms above 1, absolute below: a norm at rounding level (the error
    // map of an exact inverse, ~1e-16) has no relative accuracy
    if !recomputed.is_finite() || (recomputed - ritz).abs() > 1e-8 * ritz.max(1.0) {
        return Err(inconsistent(recomputed));
    }
    Ok(recomputed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_finds_the_largest_eigenvalue_of_a_tridiagonal_matrix() {
        // the second-difference matrix: eigenvalues 2 − 2 cos(jπ/(k+1))
        let k = 50;
        let d = vec![2.0; k];
        let e = vec![-1.0; k - 1];
        let expected = 2.0 - 2.0 * (k as f64 * std::f64::consts::PI / (k as f64 + 1.0)).cos();
        assert!((tridiagonal_largest(&d, &e) - expected).abs() < 1e-13);
    }

    /// `X = diag(d)`: `‖X‖₂ = max |d_j|`, known exactly.
    struct Diagonal(Vec<f64>);

    impl Products for Diagonal {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn apply(&self, x: &[f64], out: &mut [f64]) {
            for ((o, x), d) in out.iter_mut().zip(x).zip(&self.0) {
                *o = d * x;
            }
        }
        fn apply_transpose(&self, x: &[f64], out: &mut [f64]) {
            self.apply(x, out);
        }
    }

    /// The spectrum of a sampled operator near its top (§3.13.7): `top (1 − (j/n)²/2)`,
    /// a quasi-continuous cluster with gaps of order `1/n²` at the top.
    fn clustered(n: usize, top: f64) -> Diagonal {
        Diagonal(
            (0..n)
                .map(|j| top * (1.0 - 0.5 * (j as f64 / n as f64).powi(2)))
                .collect(),
        )
    }

    fn stopping(accuracy: f64, seed: u64) -> Stopping {
        Stopping {
            accuracy,
            relative: false,
            failure_probability: 1e-6,
            max_steps: 400,
            seed,
        }
    }

    #[test]
    fn the_bounds_bracket_a_known_norm_in_a_cluster_within_the_accuracy() {
        let n = 20_000;
        let x = clustered(n, 0.9);
        let bound = norm_bounds(&x, &stopping(2e-3, 7)).unwrap();
        assert!(
            bound.lower <= 0.9 + 1e-15 && 0.9 <= bound.upper,
            "{bound:?}"
        );
        assert!(bound.upper - bound.lower <= 2e-3, "{bound:?}");
        // it stopped at the first step where eq. (3.47) gives the accuracy: one step
        // earlier the bound (even with the exact norm in place of θ) was still wider
        let earlier = relative_shortfall(bound.steps - 1, n, 1e-6).unwrap();
        assert!(0.9 / (1.0 - earlier).sqrt() - 0.9 > 2e-3, "{bound:?}");
    }

    #[test]
    fn the_shortfall_is_the_kuczynski_wozniakowski_bound_solved_for_epsilon() {
        // 1.648 √n e^{−√ε (2k − 1)} = δ with n = 10⁴, δ = 10⁻⁶, k = 100 products
        let epsilon = relative_shortfall(101, 10_000, 1e-6).unwrap();
        let expected = ((1.648e8_f64).ln() / 199.0).powi(2);
        assert!((epsilon - expected).abs() < 1e-15 && (epsilon - 0.0090397).abs() < 1e-6);
        assert_eq!(relative_shortfall(1, 10_000, 1e-6), None);
        assert_eq!(
            relative_shortfall(5, 10_000, 1e-6),
            None,
            "ε ≥ 1: no bound yet"
        );
    }

    #[test]
    fn a_norm_above_one_is_decided_as_soon_as_the_lower_bound_passes_one() {
        let n = 20_000;
        let below = norm_bounds(&clustered(n, 0.9), &stopping(1e-9, 3));
        assert!(
            matches!(below, Err(LanczosFailure::NotConverged { steps: 400, .. })),
            "{below:?}"
        );
        let above = norm_bounds(&clustered(n, 1.05), &stopping(1e-9, 3)).unwrap();
        assert!(
            above.lower > 1.0 && above.lower <= 1.05 + 1e-15,
            "{above:?}"
        );
        assert!(above.steps < 20, "{above:?}");
    }

    #[test]
    fn the_upper_bound_holds_for_every_seed_on_an_adversarial_spectrum() {
        // one eigenvalue 1 above a bulk spread over [0, 0.99]: until Lanczos finds it, the
        // Ritz value stays near 0.99, and the bound must still cover 1
        let n = 5_000;
        let mut d: Vec<f64> = (0..n).map(|j| 0.99 * j as f64 / n as f64).collect();
        d[n / 2] = 1.0;
        let x = Diagonal(d);
        for seed in 0..40 {
            let stop = stopping(0.02, seed);
            let bound = norm_bounds(&x, &stop).unwrap();
            assert!(
                bound.lower <= 1.0 + 1e-15 && bound.upper >= 1.0,
                "{seed}: {bound:?}"
            );
        }
    }

    #[test]
    fn an_invariant_krylov_space_gives_the_exact_norm() {
        // X = 0.3 I: the first Lanczos vector spans an invariant space
        let x = Diagonal(vec![-0.3; 500]);
        let bound = norm_bounds(&x, &stopping(1e-12, 1)).unwrap();
        assert_eq!(bound.steps, 1);
        assert!((bound.lower - 0.3).abs() < 1e-15 && bound.upper == bound.lower);
    }
}
