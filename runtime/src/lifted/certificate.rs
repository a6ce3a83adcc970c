//! Convergence certificates of a linear law `Δu = L e` (docs/method.md §3.13.6): the
//! trial-to-trial error map `T = I − G L` (eq. (3.33)), its spectral radius
//! (asymptotic convergence, eq. (3.34)) and its induced 2-norm (monotone convergence,
//! eq. (3.35)). Exact from the diagonal blocks when `L` is causal (eq. (3.36)),
//! dense by faer's eigenvalue and singular value decompositions for moderate sizes, and
//! matrix-free beyond: the norm by Lanczos bidiagonalisation on `T` and `Tᵀ` with a
//! gap-independent probabilistic upper bound (the `lanczos` module, eq. (3.47)); the
//! spectral radius of a law that makes `G L` self-adjoint in a weighted inner product
//! (gradient, norm-optimal) as the norm of the symmetrised `T` (eq. (3.46)), and of any
//! other law by faer's Krylov–Schur iteration within a fixed budget of restarts; when
//! that does not converge (the eigenvalues of a long non-normal `T` cluster near 1), by
//! the bound `ρ(T) ≤ ‖T‖₂` (eq. (3.48)), so that every certificate ends in bounded time.

use super::lanczos::{
    norm_bounds, uniform_on_sphere, LanczosFailure, NormBound, Products, Stopping,
};
use super::laws::{LearningOperator, SelfAdjointForm};
use super::spectrum::self_adjoint_radius;
use super::system::check_dense_size;
use super::{LiftedError, LtvSystem};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::eigen::{partial_eigen, partial_eigen_scratch, PartialEigenParams};
use faer::matrix_free::{BiLinOp, LinOp};
use faer::{c64, Col, Mat, MatMut, MatRef, Par};

/// How a certificate is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strategy {
    /// Exact from the diagonal blocks when `L` is causal; otherwise dense up to
    /// [`CertificateOptions::dense_max`] rows of `T`, matrix-free above.
    #[default]
    Auto,
    /// Dense decompositions of `T` (refused above the memory limit).
    Dense,
    /// Iterations on `T` and `Tᵀ` (Lanczos; Krylov–Schur for the spectral radius of a law
    /// that is not self-adjoint in a weighted inner product, which needs `T` larger than
    /// 64×64).
    MatrixFree,
}

/// Options of the certificates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertificateOptions {
    /// Which method to use.
    pub strategy: Strategy,
    /// Largest `N·p` that [`Strategy::Auto`] treats densely.
    pub dense_max: usize,
    /// Largest dense matrix, in bytes.
    pub limit_bytes: usize,
    /// Absolute residual tolerance of the Krylov–Schur iteration (each returned eigenpair
    /// is checked again against it).
    pub tolerance: f64,
    /// Largest Krylov subspace of the Krylov–Schur iteration.
    pub krylov_dim: usize,
    /// Most restarts of the Krylov–Schur iteration (its budget: not converged by then,
    /// the spectral radius is bounded by the norm, [`Method::NormBound`]).
    pub max_restarts: usize,
    /// Seed of the start vectors.
    pub seed: u64,
    /// The Lanczos certificates stop when their upper bound is within `accuracy` of
    /// their lower bound (or the lower bound exceeds 1: `≥ 1` is then decided).
    pub accuracy: f64,
    /// The probability, over the random start, that a Lanczos upper bound is wrong
    /// (`δ` of eq. (3.47)).
    pub failure_probability: f64,
    /// Most steps of a Lanczos certificate (each one product with the operator and one
    /// with its transpose); not meeting the accuracy by then, the certificate is the
    /// wider bracket reached.
    pub max_steps: usize,
}

impl Default for CertificateOptions {
    fn default() -> Self {
        CertificateOptions {
            strategy: Strategy::Auto,
            dense_max: 1500,
            limit_bytes: super::DEFAULT_DENSE_LIMIT_BYTES,
            tolerance: 1e-6,
            // on the paper's arm at N·p = 15000 a converging Krylov–Schur run (a filtered
            // D-type law) needs one or two restarts; a non-converging one (a
            // norm-optimal law on a plant other than its model) costs ~0.1 s a restart
            krylov_dim: 64,
            max_restarts: 4,
            seed: 0x5eed,
            accuracy: 2e-3,
            failure_probability: 1e-6,
            max_steps: 400,
        }
    }
}

/// How an estimate was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Eigenvalues of the diagonal blocks `I − C B_k L_kk` of a causal `T` (exact).
    DiagonalBlocks,
    /// faer's dense eigenvalue decomposition of `T`.
    DenseEigenvalues,
    /// faer's dense singular values of `T`.
    DenseSingularValues,
    /// faer's Krylov–Schur iteration for the eigenvalue of largest magnitude.
    KrylovSchur,
    /// `ρ(T) ≤ ‖T‖₂` (eq. (3.48)), the norm by Lanczos: the spectral radius of a law
    /// whose Krylov–Schur iteration did not converge within its budget. Only the upper
    /// bound is known (`value` is the trivial lower bound 0).
    NormBound,
    /// The spectral radius of a gradient or norm-optimal law on the model it was built
    /// on from Lanczos on `A⁻¹` and `A` (eq. (3.49)): both ends of `T`'s real spectrum,
    /// `1 − ρ` to a relative accuracy.
    LanczosOnInverse,
    /// Lanczos bidiagonalisation from a random start for the largest singular value of
    /// `T` (the norm), or of the symmetrised `Q^{1/2} T Q^{−1/2}` (the spectral radius of
    /// a law that is self-adjoint in the `Q` inner product, eq. (3.46)), with the
    /// probabilistic upper bound of eq. (3.47).
    LanczosBidiagonalisation,
}

/// One certified quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value: `ρ(T)` or `‖T‖₂` (for the Lanczos method a lower bound, checked as
    /// `‖X y‖/‖y‖` for its Ritz vector `y` when the iteration met its accuracy; for
    /// [`Method::NormBound`] 0).
    pub value: f64,
    /// How it was obtained.
    pub method: Method,
    /// An upper bound on the quantity: `value` itself for the exact and dense methods
    /// (their error is rounding); for Lanczos the bound of eq. (3.47), which holds with
    /// probability at least `1 − failure_probability`; for Krylov–Schur `value` plus the
    /// checked eigenpair's residual; for [`Method::NormBound`] the norm's upper bound.
    pub upper_bound: f64,
}

impl Estimate {
    fn exact(value: f64, method: Method) -> Self {
        Estimate {
            value,
            method,
            upper_bound: value,
        }
    }
}

/// Both certificates of a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    /// `ρ(I − G L)`: the error converges (for any start) iff it is below 1.
    pub spectral_radius: Estimate,
    /// `‖I − G L‖₂`: below 1, `‖e‖₂` decreases in every trial.
    pub norm: Estimate,
}

impl Certificate {
    /// `ρ < 1` (its upper bound): asymptotic convergence of the error on the linear model.
    pub fn converges(&self) -> bool {
        self.spectral_radius.upper_bound < 1.0
    }
    /// `‖T‖₂ < 1` (its upper bound): monotone convergence of `‖e‖₂` on the linear model.
    pub fn monotone(&self) -> bool {
        self.norm.upper_bound < 1.0
    }
}

/// The error map `T = I − G L` as a matrix-free operator (`N·p × N·p`).
#[derive(Debug)]
pub struct ErrorMap<'a> {
    system: &'a LtvSystem,
    law: &'a dyn LearningOperator,
}

impl<'a> ErrorMap<'a> {
    /// `T` for `law` on `system`; the law's lengths must match the system's.
    pub fn new(system: &'a LtvSystem, law: &'a dyn LearningOperator) -> Result<Self, LiftedError> {
        for (what, expected, found) in [
            (
                "the law's error length",
                system.output_len(),
                law.error_len(),
            ),
            (
                "the law's update length",
                system.input_len(),
                law.update_len(),
            ),
        ] {
            if expected != found {
                return Err(LiftedError::Length {
                    what,
                    expected,
                    found,
                });
            }
        }
        Ok(ErrorMap { system, law })
    }

    /// `out = T e = e − G L e`.
    pub fn apply_vec(&self, e: &[f64], out: &mut [f64]) {
        let mut du = vec![0.0; self.system.input_len()];
        self.law.apply(e, &mut du);
        self.system.apply(&du, out);
        out.iter_mut().zip(e).for_each(|(o, e)| *o = e - *o);
    }

    /// `out = Tᵀ w = w − Lᵀ Gᵀ w`.
    pub fn apply_transpose_vec(&self, w: &[f64], out: &mut [f64]) {
        let mut gtw = vec![0.0; self.system.input_len()];
        self.system.apply_transpose(w, &mut gtw);
        self.law.apply_transpose(&gtw, out);
        out.iter_mut().zip(w).for_each(|(o, w)| *o = w - *o);
    }

    /// `T` as a dense matrix, refused above `limit_bytes`.
    pub fn dense(&self, limit_bytes: usize) -> Result<Mat<f64>, LiftedError> {
        let n = self.system.output_len();
        check_dense_size(
            "error map I − G L",
            n,
            n,
            limit_bytes,
            "Strategy::MatrixFree",
        )?;
        let mut t = Mat::zeros(n, n);
        let mut unit = vec![0.0; n];
        let mut column = vec![0.0; n];
        for j in 0..n {
            unit[j] = 1.0;
            self.apply_vec(&unit, &mut column);
            t.col_as_slice_mut(j).copy_from_slice(&column);
            unit[j] = 0.0;
        }
        Ok(t)
    }

    fn columns(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, transpose: bool) {
        let mut out = out;
        let n = rhs.nrows();
        let mut x = vec![0.0; n];
        let mut y = vec![0.0; n];
        for j in 0..rhs.ncols() {
            for i in 0..n {
                x[i] = rhs[(i, j)];
            }
            if transpose {
                self.apply_transpose_vec(&x, &mut y);
            } else {
                self.apply_vec(&x, &mut y);
            }
            for i in 0..n {
                out[(i, j)] = y[i];
            }
        }
    }
}

impl LinOp<f64> for ErrorMap<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.system.output_len()
    }
    fn ncols(&self) -> usize {
        self.system.output_len()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        self.columns(out, rhs, false);
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        self.columns(out, rhs, false);
    }
}

impl BiLinOp<f64> for ErrorMap<'_> {
    fn transpose_apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn transpose_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        self.columns(out, rhs, true);
    }
    fn adjoint_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        self.columns(out, rhs, true);
    }
}

/// The Krylov methods need `T` larger than twice faer's minimal subspace (32).
const KRYLOV_MIN_SIZE: usize = 65;

fn use_dense(size: usize, options: &CertificateOptions) -> bool {
    match options.strategy {
        Strategy::Dense => true,
        Strategy::MatrixFree => false,
        Strategy::Auto => size <= options.dense_max || size < KRYLOV_MIN_SIZE,
    }
}

fn start_vector(size: usize, seed: u64) -> Col<f64> {
    let v = uniform_on_sphere(size, seed);
    Col::from_fn(size, |i| v[i])
}

fn krylov_params(
    size: usize,
    options: &CertificateOptions,
) -> Result<PartialEigenParams, LiftedError> {
    if size < KRYLOV_MIN_SIZE {
        return Err(LiftedError::Parameter {
            what: "the size N·p of the error map for the matrix-free certificate",
            value: size as f64,
            expected: "at least 65 (use Strategy::Dense below)",
        });
    }
    Ok(PartialEigenParams {
        min_dim: 32,
        max_dim: options.krylov_dim.clamp(64, size - 1),
        max_restarts: options.max_restarts,
        ..Default::default()
    })
}

impl Products for ErrorMap<'_> {
    fn len(&self) -> usize {
        self.system.output_len()
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        self.apply_vec(x, out);
    }
    fn apply_transpose(&self, x: &[f64], out: &mut [f64]) {
        self.apply_transpose_vec(x, out);
    }
}

/// `X = Q^{1/2} T Q^{−1/2}` for a law with `G L` self-adjoint in the `Q` inner product:
/// symmetric, with the eigenvalues of `T` (eq. (3.46)).
struct Symmetrised<'a> {
    map: &'a ErrorMap<'a>,
    /// `√q` per output.
    root: Vec<f64>,
}

impl Symmetrised<'_> {
    fn scaled(&self, x: &[f64], power: f64) -> Vec<f64> {
        let p = self.root.len();
        x.iter()
            .enumerate()
            .map(|(i, v)| v * self.root[i % p].powf(power))
            .collect()
    }
}

impl Products for Symmetrised<'_> {
    fn len(&self) -> usize {
        self.map.len()
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        self.map.apply_vec(&self.scaled(x, -1.0), out);
        let p = self.root.len();
        out.iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v *= self.root[i % p]);
    }
    fn apply_transpose(&self, x: &[f64], out: &mut [f64]) {
        // X is symmetric (checked before use)
        self.apply(x, out);
    }
}

/// `|⟨X a, b⟩ − ⟨a, X b⟩|` relative to `‖X a‖ ‖b‖ + ‖a‖ ‖X b‖` for two random vectors.
fn asymmetry(x: &dyn Products, seed: u64) -> f64 {
    let n = x.len();
    let (a, b) = (
        uniform_on_sphere(n, seed ^ 1),
        uniform_on_sphere(n, seed ^ 2),
    );
    let (mut xa, mut xb) = (vec![0.0; n], vec![0.0; n]);
    x.apply(&a, &mut xa);
    x.apply(&b, &mut xb);
    let dot = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(u, v)| u * v).sum::<f64>();
    let norm = |p: &[f64]| dot(p, p).sqrt();
    (dot(&xa, &b) - dot(&a, &xb)).abs() / (norm(&xa) + norm(&xb)).max(f64::MIN_POSITIVE)
}

/// The largest relative asymmetry of the symmetrised map accepted as rounding.
const ASYMMETRY_LIMIT: f64 = 1e-10;

fn stopping(options: &CertificateOptions, relative: bool) -> Stopping {
    Stopping {
        accuracy: options.accuracy,
        relative,
        failure_probability: options.failure_probability,
        max_steps: options.max_steps,
        seed: options.seed,
    }
}

/// `‖x‖₂` by Lanczos (eq. (3.47)) to `options.accuracy`, absolute or `relative` to the
/// norm; the bracket reached when the accuracy is not met within `max_steps`.
pub(super) fn lanczos_estimate(
    x: &dyn Products,
    what: &str,
    options: &CertificateOptions,
    relative: bool,
) -> Result<Estimate, LiftedError> {
    let check = |name: &'static str, value: f64, ok: bool, expected: &'static str| {
        if value.is_finite() && ok {
            Ok(())
        } else {
            Err(LiftedError::Parameter {
                what: name,
                value,
                expected,
            })
        }
    };
    check(
        "the certificate accuracy",
        options.accuracy,
        options.accuracy > 0.0,
        "a finite number > 0",
    )?;
    check(
        "the certificate failure probability",
        options.failure_probability,
        options.failure_probability > 0.0 && options.failure_probability < 1.0,
        "a number in (0, 1)",
    )?;
    match norm_bounds(x, &stopping(options, relative)) {
        Ok(NormBound { lower, upper, .. }) => Ok(Estimate {
            value: lower,
            method: Method::LanczosBidiagonalisation,
            upper_bound: upper,
        }),
        // the bracket reached is valid, only wider than asked (the Ritz value of a
        // reorthogonalised bidiagonalisation is below ‖X‖₂; eq. (3.47) holds at any step)
        Err(LanczosFailure::NotConverged { lower, upper, .. }) => Ok(Estimate {
            value: lower,
            method: Method::LanczosBidiagonalisation,
            upper_bound: upper,
        }),
        Err(LanczosFailure::Inconsistent { ritz, recomputed }) => Err(LiftedError::NotConverged {
            what: format!(
                "the Lanczos bidiagonalisation for {what} (its Ritz value {ritz:.12} is \
                 {recomputed:.12} when recomputed: orthogonality lost)"
            ),
            help: "use Strategy::Dense on a shorter trial",
        }),
    }
}

/// The law's self-adjoint form, when it has one with every output weight `q > 0`.
fn symmetrising_form(system: &LtvSystem, law: &dyn LearningOperator) -> Option<SelfAdjointForm> {
    law.self_adjoint().filter(|form| {
        form.output_weights.len() == system.outputs()
            && form
                .output_weights
                .iter()
                .all(|&w| w > 0.0 && w.is_finite())
    })
}

/// `ρ(T)` of a self-adjoint law: by eq. (3.49) when `G` has a stable inverse, else
/// `‖Q^{1/2} T Q^{−1/2}‖₂` by Lanczos (eq. (3.46)); `None` when the symmetrised map is
/// not symmetric (the law's form symmetrises `G L` only for the model the law was built
/// on, not for another plant's `G`).
fn symmetrised_radius(
    map: &ErrorMap<'_>,
    form: &SelfAdjointForm,
    options: &CertificateOptions,
) -> Option<Result<Estimate, LiftedError>> {
    let x = Symmetrised {
        map,
        root: form.output_weights.iter().map(|q| q.sqrt()).collect(),
    };
    if asymmetry(&x, options.seed) > ASYMMETRY_LIMIT {
        return None;
    }
    if let Some(Ok(estimate)) = self_adjoint_radius(map.system, form, options) {
        return Some(Ok(estimate));
    }
    Some(lanczos_estimate(
        &x,
        "ρ(I − G L) = ‖Q^(1/2) (I − G L) Q^(−1/2)‖₂",
        options,
        false,
    ))
}

/// `ρ(I − G L)`, the spectral radius of the error map (eq. (3.34)).
pub fn spectral_radius(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Result<Estimate, LiftedError> {
    spectral_radius_or_norm_bound(system, law, options, || induced_norm(system, law, options))
}

/// [`spectral_radius`], bounded by `norm()` (the induced norm) when Krylov–Schur does
/// not converge within its budget.
fn spectral_radius_or_norm_bound(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
    norm: impl FnOnce() -> Result<Estimate, LiftedError>,
) -> Result<Estimate, LiftedError> {
    let map = ErrorMap::new(system, law)?;
    if options.strategy != Strategy::Dense {
        if let Some(blocks) = law.causal_diagonal() {
            return Ok(Estimate::exact(
                diagonal_block_radius(system, &blocks)?,
                Method::DiagonalBlocks,
            ));
        }
    }
    let size = system.output_len();
    if use_dense(size, options) {
        let t = map.dense(options.limit_bytes)?;
        let eigenvalues = t.eigenvalues().map_err(|_| LiftedError::NotConverged {
            what: "the dense eigenvalue decomposition of I − G L".to_string(),
            help: "try Strategy::MatrixFree",
        })?;
        let value = eigenvalues.iter().map(|z| z.norm()).fold(0.0, f64::max);
        return Ok(Estimate::exact(value, Method::DenseEigenvalues));
    }
    if let Some(form) = symmetrising_form(system, law) {
        if let Some(estimate) = symmetrised_radius(&map, &form, options) {
            return estimate;
        }
    }
    match krylov_schur_radius(&map, size, options)? {
        Some(estimate) => Ok(estimate),
        None => norm().map(|norm| Estimate {
            value: 0.0,
            method: Method::NormBound,
            upper_bound: norm.upper_bound,
        }),
    }
}

/// `ρ(T)` by faer's Krylov–Schur iteration, for laws without a symmetrising weight;
/// `None` when no eigenpair converged (and checked) within the budget.
fn krylov_schur_radius(
    map: &ErrorMap<'_>,
    size: usize,
    options: &CertificateOptions,
) -> Result<Option<Estimate>, LiftedError> {
    let params = krylov_params(size, options)?;
    let wanted = 4;
    let mut buffer = MemBuffer::new(partial_eigen_scratch(map, wanted, Par::Seq, params));
    let mut vectors = Mat::<c64>::zeros(size, wanted);
    let mut values = vec![c64::new(0.0, 0.0); wanted];
    let v0 = start_vector(size, options.seed);
    let info = partial_eigen(
        vectors.as_mut(),
        &mut values,
        map,
        v0.as_ref(),
        options.tolerance,
        Par::Seq,
        MemStack::new(&mut buffer),
        params,
    );
    // faer reports converged pairs; each is checked again here, as a safeguard
    let verified: Vec<(f64, f64)> = (0..info.n_converged_eigen)
        .map(|j| {
            (
                values[j].norm(),
                eigenpair_residual(map, values[j], vectors.as_ref().col(j)),
            )
        })
        .filter(|&(value, residual)| residual <= 10.0 * options.tolerance * value.max(1.0))
        .collect();
    Ok(verified
        .iter()
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|&(value, residual)| Estimate {
            value,
            method: Method::KrylovSchur,
            upper_bound: value + residual,
        }))
}

/// `‖T v − λ v‖ / ‖v‖` for a complex eigenpair of the real `T`.
fn eigenpair_residual(map: &ErrorMap<'_>, lambda: c64, v: faer::ColRef<'_, c64>) -> f64 {
    let n = v.nrows();
    let re: Vec<f64> = (0..n).map(|i| v[i].re).collect();
    let im: Vec<f64> = (0..n).map(|i| v[i].im).collect();
    let (mut t_re, mut t_im) = (vec![0.0; n], vec![0.0; n]);
    map.apply_vec(&re, &mut t_re);
    map.apply_vec(&im, &mut t_im);
    let mut residual = 0.0;
    let mut length = 0.0;
    for i in 0..n {
        let r_re = t_re[i] - (lambda.re * re[i] - lambda.im * im[i]);
        let r_im = t_im[i] - (lambda.re * im[i] + lambda.im * re[i]);
        residual += r_re * r_re + r_im * r_im;
        length += re[i] * re[i] + im[i] * im[i];
    }
    (residual / length.max(f64::MIN_POSITIVE)).sqrt()
}

/// `max_k ρ(I − C B_k L_kk)`: the spectral radius of a block lower-triangular `T`
/// (eq. (3.36)).
fn diagonal_block_radius(system: &LtvSystem, blocks: &[Mat<f64>]) -> Result<f64, LiftedError> {
    let mut radius = 0.0_f64;
    for (k, l_kk) in blocks.iter().enumerate() {
        let t_kk = Mat::<f64>::identity(system.outputs(), system.outputs())
            - system.diagonal_block(k) * l_kk;
        let eigenvalues = t_kk.eigenvalues().map_err(|_| LiftedError::NotConverged {
            what: format!("the eigenvalues of the diagonal block of I − G L at sample {k}"),
            help: "check the law's diagonal blocks for extreme values",
        })?;
        radius = eigenvalues.iter().map(|z| z.norm()).fold(radius, f64::max);
    }
    Ok(radius)
}

/// `‖I − G L‖₂`, the induced 2-norm of the error map (eq. (3.35)).
pub fn induced_norm(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Result<Estimate, LiftedError> {
    let map = ErrorMap::new(system, law)?;
    let size = system.output_len();
    if use_dense(size, options) {
        let t = map.dense(options.limit_bytes)?;
        let singular = t.singular_values().map_err(|_| LiftedError::NotConverged {
            what: "the dense singular value decomposition of I − G L".to_string(),
            help: "try Strategy::MatrixFree",
        })?;
        return Ok(Estimate::exact(
            singular.first().copied().unwrap_or(0.0),
            Method::DenseSingularValues,
        ));
    }
    lanczos_estimate(&map, "‖I − G L‖₂", options, false)
}

/// Both certificates of `law` on `system`, each one computed or the reason it could not
/// be. When the law makes `G L` self-adjoint with equal weights on every output, `T` is
/// symmetric and its norm is its spectral radius: the iteration runs once. The norm is
/// computed at most once, also when it bounds the spectral radius.
pub fn certify_each(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> (Result<Estimate, LiftedError>, Result<Estimate, LiftedError>) {
    let norm = std::cell::OnceCell::new();
    let norm_once = || {
        norm.get_or_init(|| induced_norm(system, law, options))
            .clone()
    };
    let spectral_radius = spectral_radius_or_norm_bound(system, law, options, norm_once);
    let uniform = symmetrising_form(system, law).is_some_and(|form| {
        let q = &form.output_weights;
        q.iter().all(|&w| w == q[0])
    });
    let norm = match &spectral_radius {
        Ok(radius)
            if uniform
                && matches!(
                    radius.method,
                    Method::LanczosBidiagonalisation | Method::LanczosOnInverse
                ) =>
        {
            Ok(*radius)
        }
        _ => norm_once(),
    };
    (spectral_radius, norm)
}

/// Both certificates of `law` on `system` ([`certify_each`]), or the first failure.
pub fn certify(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Result<Certificate, LiftedError> {
    let (spectral_radius, norm) = certify_each(system, law, options);
    Ok(Certificate {
        spectral_radius: spectral_radius?,
        norm: norm?,
    })
}
