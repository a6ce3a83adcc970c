//! The spectral radius of a self-adjoint law (gradient, norm-optimal) through the norms
//! of `A⁻¹` and `A` (docs/method.md §3.13.6, eq. (3.49)).
//!
//! For `L = β H Gᵀ Q` the symmetrised `S = Q^{1/2} G L Q^{−1/2}` is `β f(A Aᵀ)` with
//! `A = Q^{1/2} G B^{1/2}`, `β = 1` and `f(x) = x` (gradient with steps `B` per joint,
//! `H = B`), or `A = Q^{1/2} G R^{−1/2}` and `f(x) = x / (1 + x)` (norm-optimal,
//! `H = (GᵀQG + R)⁻¹`). The eigenvalues of
//! `T = I − G L` are `1 − β f(σ²)` over the singular values `σ` of `A`, so with `f`
//! increasing
//!
//! ```text
//!     ρ(T) = max(1 − β f(σ_min²), β f(σ_max²) − 1),   σ_min = 1 / ‖A⁻¹‖₂,   σ_max = ‖A‖₂
//! ```
//!
//! `A⁻¹` costs one block forward substitution with `G` (the inverse law's), and both
//! norms come from Lanczos with the gap-independent bound (3.47). On a long trial `ρ` is
//! within ~10⁻⁶ of 1 for a gradient law, far closer than any iteration on `T` itself can
//! resolve (its upper bound is `ρ + accuracy`); through `‖A⁻¹‖₂` the distance `1 − ρ`
//! itself is computed to a relative accuracy, so `ρ < 1` is decided.

use super::certificate::{lanczos_estimate, CertificateOptions, Estimate, Method};
use super::lanczos::Products;
use super::laws::{Inverse, LearningOperator, SelfAdjointForm, SelfAdjointKind};
use super::{LiftedError, LtvSystem};

/// `A = Q^{1/2} G R^{−1/2}` (or `A⁻¹ = R^{1/2} G⁻¹ Q^{−1/2}`), by its products; `R = I`
/// for the gradient law.
struct Scaled<'a> {
    system: &'a LtvSystem,
    /// `G⁻¹` (`None`: the operator is `A` itself).
    inverse: Option<&'a Inverse<'a>>,
    /// `√q` per output.
    output_root: Vec<f64>,
    /// `√r` per input.
    input_root: Vec<f64>,
}

fn scale(v: &mut [f64], roots: &[f64], power: f64) {
    let p = roots.len();
    v.iter_mut()
        .enumerate()
        .for_each(|(i, x)| *x *= roots[i % p].powf(power));
}

impl Products for Scaled<'_> {
    fn len(&self) -> usize {
        self.system.output_len()
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        let mut x = x.to_vec();
        match self.inverse {
            // A⁻¹ x = R^{1/2} G⁻¹ Q^{−1/2} x
            Some(inverse) => {
                scale(&mut x, &self.output_root, -1.0);
                inverse.apply(&x, out);
                scale(out, &self.input_root, 1.0);
            }
            // A x = Q^{1/2} G R^{−1/2} x
            None => {
                scale(&mut x, &self.input_root, -1.0);
                self.system.apply(&x, out);
                scale(out, &self.output_root, 1.0);
            }
        }
    }
    fn apply_transpose(&self, x: &[f64], out: &mut [f64]) {
        let mut x = x.to_vec();
        match self.inverse {
            Some(inverse) => {
                scale(&mut x, &self.input_root, 1.0);
                inverse.apply_transpose(&x, out);
                scale(out, &self.output_root, -1.0);
            }
            None => {
                scale(&mut x, &self.output_root, 1.0);
                self.system.apply_transpose(&x, out);
                scale(out, &self.input_root, -1.0);
            }
        }
    }
}

/// `ρ(I − G L)` by eq. (3.49) for a law of `form` built on `system` (its symmetry
/// checked by the caller). `None` when `A` is not square and invertible with a stable
/// inverse (the inverse law's conditions): then (3.46) applies instead.
pub(super) fn self_adjoint_radius(
    system: &LtvSystem,
    form: &SelfAdjointForm,
    options: &CertificateOptions,
) -> Option<Result<Estimate, LiftedError>> {
    let inverse = Inverse::new(system, 1.0).ok()?;
    // the gradient law's A = Q^{1/2} G B^{1/2} is eq. (3.49)'s with R = B⁻¹ and β = 1
    let (input_root, beta, saturating): (Vec<f64>, f64, bool) = match &form.kind {
        SelfAdjointKind::Gradient { steps } => {
            (steps.iter().map(|b| 1.0 / b.sqrt()).collect(), 1.0, false)
        }
        SelfAdjointKind::NormOptimal {
            input_weights,
            step,
        } => (
            input_weights.iter().map(|r| r.sqrt()).collect(),
            *step,
            true,
        ),
    };
    let operator = |inverse| Scaled {
        system,
        inverse,
        output_root: form.output_weights.iter().map(|q| q.sqrt()).collect(),
        input_root: input_root.clone(),
    };
    let (inverse_operator, direct_operator) = (operator(Some(&inverse)), operator(None));
    let parts = Parts {
        inverse: &inverse_operator,
        direct: &direct_operator,
        beta,
        saturating,
    };
    Some(parts.radius(options))
}

/// The operators and the form of eq. (3.49).
struct Parts<'a> {
    inverse: &'a Scaled<'a>,
    direct: &'a Scaled<'a>,
    beta: f64,
    /// `f(x) = x / (1 + x)` (norm-optimal) rather than `f(x) = x` (gradient).
    saturating: bool,
}

impl Parts<'_> {
    fn f(&self, x: f64) -> f64 {
        if self.saturating {
            x / (1.0 + x)
        } else {
            x
        }
    }

    fn radius(&self, options: &CertificateOptions) -> Result<Estimate, LiftedError> {
        let beta = self.beta;
        let inverse_norm = lanczos_estimate(
            self.inverse,
            "‖A⁻¹‖₂ (A = Q^(1/2) G R^(−1/2))",
            options,
            true,
        )?;
        // σ_min(A) = 1/‖A⁻¹‖₂: the lower end of the spectrum of S, the top of T's
        let low_end = |norm: f64| 1.0 - beta * self.f(norm.powi(-2));
        let (mut lower, mut upper) = (
            low_end(inverse_norm.value),
            low_end(inverse_norm.upper_bound),
        );
        // f < 1 for the norm-optimal law: with β ≤ 1 the top end β f(σ_max²) − 1 is < 0
        if !(self.saturating && beta <= 1.0) {
            let norm =
                lanczos_estimate(self.direct, "‖A‖₂ (A = Q^(1/2) G R^(−1/2))", options, true)?;
            let high_end = |norm: f64| beta * self.f(norm * norm) - 1.0;
            lower = lower.max(high_end(norm.value));
            upper = upper.max(high_end(norm.upper_bound));
        }
        Ok(Estimate {
            value: lower.max(0.0),
            method: Method::LanczosOnInverse,
            upper_bound: upper,
        })
    }
}
