//! Convergence certificates of a linear law `Δu = L e` (docs/method.md §3.13.6): the
//! trial-to-trial error map `T = I − G L` (eq. (3.33)), its spectral radius
//! (asymptotic convergence, eq. (3.34)) and its induced 2-norm (monotone convergence,
//! eq. (3.35)). Exact from the diagonal blocks when `L` is causal (eq. (3.36)),
//! dense by faer's eigenvalue and singular value decompositions for moderate sizes, and
//! matrix-free beyond by faer's Krylov–Schur (eigenvalues) and restarted Lanczos
//! bidiagonalisation (largest singular value) on `T` and `Tᵀ`.

use super::laws::LearningOperator;
use super::system::check_dense_size;
use super::{LiftedError, LtvSystem};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::eigen::{
    partial_eigen, partial_eigen_scratch, partial_svd, partial_svd_scratch, PartialEigenParams,
};
use faer::matrix_free::{BiLinOp, LinOp};
use faer::{c64, Col, Mat, MatMut, MatRef, Par};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How a certificate is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strategy {
    /// Exact from the diagonal blocks when `L` is causal; otherwise dense up to
    /// [`CertificateOptions::dense_max`] rows of `T`, matrix-free above.
    #[default]
    Auto,
    /// Dense decompositions of `T` (refused above the memory limit).
    Dense,
    /// Krylov iterations on `T` and `Tᵀ` (needs `T` larger than 64×64).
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
    /// Absolute residual tolerance of the Krylov iterations (each returned eigenpair is
    /// checked again against it).
    pub tolerance: f64,
    /// Largest Krylov subspace.
    pub krylov_dim: usize,
    /// Most restarts of a Krylov iteration.
    pub max_restarts: usize,
    /// Seed of the Krylov start vector.
    pub seed: u64,
}

impl Default for CertificateOptions {
    fn default() -> Self {
        CertificateOptions {
            strategy: Strategy::Auto,
            dense_max: 1500,
            limit_bytes: super::DEFAULT_DENSE_LIMIT_BYTES,
            tolerance: 1e-6,
            krylov_dim: 160,
            max_restarts: 100,
            seed: 0x5eed,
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
    /// faer's restarted Lanczos bidiagonalisation for the largest singular value.
    LanczosBidiagonalisation,
}

/// One certified quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value: `ρ(T)` or `‖T‖₂`.
    pub value: f64,
    /// How it was obtained.
    pub method: Method,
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
    /// `ρ < 1`: asymptotic convergence of the error on the linear model.
    pub fn converges(&self) -> bool {
        self.spectral_radius.value < 1.0
    }
    /// `‖T‖₂ < 1`: monotone convergence of `‖e‖₂` on the linear model.
    pub fn monotone(&self) -> bool {
        self.norm.value < 1.0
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = Col::from_fn(size, |_| rng.random_range(-1.0..1.0));
    let norm = v.norm_l2();
    v /= norm;
    v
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

/// `ρ(I − G L)`, the spectral radius of the error map (eq. (3.34)).
pub fn spectral_radius(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Result<Estimate, LiftedError> {
    let map = ErrorMap::new(system, law)?;
    if options.strategy != Strategy::Dense {
        if let Some(blocks) = law.causal_diagonal() {
            return Ok(Estimate {
                value: diagonal_block_radius(system, &blocks)?,
                method: Method::DiagonalBlocks,
            });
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
        return Ok(Estimate {
            value,
            method: Method::DenseEigenvalues,
        });
    }
    let params = krylov_params(size, options)?;
    let wanted = 4;
    let mut buffer = MemBuffer::new(partial_eigen_scratch(&map, wanted, Par::Seq, params));
    let mut vectors = Mat::<c64>::zeros(size, wanted);
    let mut values = vec![c64::new(0.0, 0.0); wanted];
    let v0 = start_vector(size, options.seed);
    let info = partial_eigen(
        vectors.as_mut(),
        &mut values,
        &map,
        v0.as_ref(),
        options.tolerance,
        Par::Seq,
        MemStack::new(&mut buffer),
        params,
    );
    // faer reports converged pairs; each is checked again here, as a safeguard
    let verified: Vec<f64> = (0..info.n_converged_eigen)
        .filter(|&j| {
            eigenpair_residual(&map, values[j], vectors.as_ref().col(j))
                <= 10.0 * options.tolerance * values[j].norm().max(1.0)
        })
        .map(|j| values[j].norm())
        .collect();
    if verified.is_empty() {
        return Err(LiftedError::NotConverged {
            what: format!(
                "the Krylov–Schur iteration for ρ(I − G L) ({} restarts, subspace {})",
                params.max_restarts, params.max_dim
            ),
            help: "the eigenvalues of a non-normal error map are ill-conditioned; rely on the \
                   norm certificate, or raise krylov_dim / max_restarts",
        });
    }
    Ok(Estimate {
        value: verified.into_iter().fold(0.0, f64::max),
        method: Method::KrylovSchur,
    })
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
        return Ok(Estimate {
            value: singular.first().copied().unwrap_or(0.0),
            method: Method::DenseSingularValues,
        });
    }
    let params = krylov_params(size, options)?;
    let wanted = 2;
    let mut buffer = MemBuffer::new(partial_svd_scratch(&map, wanted, Par::Seq, params));
    let mut left = Mat::<f64>::zeros(size, wanted);
    let mut right = Mat::<f64>::zeros(size, wanted);
    let mut values = vec![0.0; wanted];
    let v0 = start_vector(size, options.seed);
    let info = partial_svd(
        left.as_mut(),
        right.as_mut(),
        &mut values,
        &map,
        v0.as_ref(),
        options.tolerance,
        Par::Seq,
        MemStack::new(&mut buffer),
        params,
    );
    if info.n_converged_eigen == 0 {
        return Err(LiftedError::NotConverged {
            what: format!(
                "the Lanczos bidiagonalisation for ‖I − G L‖₂ ({} restarts, subspace {})",
                params.max_restarts, params.max_dim
            ),
            help: "raise krylov_dim / max_restarts, or use Strategy::Dense on a shorter trial",
        });
    }
    Ok(Estimate {
        value: values[..info.n_converged_eigen]
            .iter()
            .fold(0.0, |a: f64, b| a.max(b.abs())),
        method: Method::LanczosBidiagonalisation,
    })
}

/// Both certificates of `law` on `system`.
pub fn certify(
    system: &LtvSystem,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Result<Certificate, LiftedError> {
    Ok(Certificate {
        spectral_radius: spectral_radius(system, law, options)?,
        norm: induced_norm(system, law, options)?,
    })
}
