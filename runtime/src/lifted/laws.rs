//! Linear learning laws `Δu = L e` on the lifted system (docs/method.md §3.13.3–§3.13.5):
//! gradient, inverse, D-type and any given dense `L`, behind one operator trait that the
//! certificates (§3.13.6) and the shaping (q-filter, lead, §3.13.5) work on.

use super::kernels::{mul_add, mul_transpose_add};
use super::{LiftedError, LtvSystem};
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// A linear learning law `Δu = L e`: `L` maps the last trial's lifted error
/// `e = (e_1..e_N)` (`N·p` values) to the feed-forward change `Δu = (Δu_0..Δu_{N−1})`
/// (`N·m` values), eq. (3.17)'s layout.
pub trait LearningOperator: Sync + std::fmt::Debug {
    /// `N·p`, the length of `e`.
    fn error_len(&self) -> usize;
    /// `N·m`, the length of `Δu`.
    fn update_len(&self) -> usize;
    /// `du = L e`.
    ///
    /// # Panics
    /// If a length differs from [`Self::error_len`] or [`Self::update_len`].
    fn apply(&self, e: &[f64], du: &mut [f64]);
    /// `out = Lᵀ w` (`w` of length `N·m`, `out` of length `N·p`).
    ///
    /// # Panics
    /// If a length differs.
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]);
    /// When `L` is causal in the lifted sense (block lower-triangular: `Δu_k` depends on
    /// `e_1..e_{k+1}` only), its diagonal blocks `L_kk` (`m×p`, `k = 0..N−1`); `None`
    /// otherwise. With it the spectral radius of `I − G L` is exact and cheap (§3.13.6).
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        None
    }
    /// When `L = β H Gᵀ Q` with `H` symmetric and `Q = diag(q)` per output (gradient,
    /// norm-optimal), so that `G L` is self-adjoint in the `Q` inner product, its form;
    /// `None` otherwise. With it (all `q > 0`) `T` has real eigenvalues and
    /// `ρ(I − G L) = ‖Q^{1/2} (I − G L) Q^{−1/2}‖₂` (eq. (3.46)), and the certificates
    /// bound the spectrum through `‖A⁻¹‖₂` and `‖A‖₂` (eq. (3.49)), after checking the
    /// symmetry on the system at hand.
    fn self_adjoint(&self) -> Option<SelfAdjointForm> {
        None
    }
    /// `L` as a dense `N·m × N·p` matrix (by default one application per column).
    fn dense(&self) -> Mat<f64> {
        let (rows, cols) = (self.update_len(), self.error_len());
        let mut l = Mat::zeros(rows, cols);
        let mut unit = vec![0.0; cols];
        let mut column = vec![0.0; rows];
        for j in 0..cols {
            unit[j] = 1.0;
            self.apply(&unit, &mut column);
            l.col_as_slice_mut(j).copy_from_slice(&column);
            unit[j] = 0.0;
        }
        l
    }
    /// `Δu = L e` with the length of `e` checked.
    fn update(&self, e: &[f64]) -> Result<Vec<f64>, LiftedError> {
        check_len("the error e", self.error_len(), e.len())?;
        let mut du = vec![0.0; self.update_len()];
        self.apply(e, &mut du);
        Ok(du)
    }
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), LiftedError> {
    if expected != found {
        return Err(LiftedError::Length {
            what,
            expected,
            found,
        });
    }
    Ok(())
}

/// Checks per-joint weights: `count` values, each finite and ≥ 0.
pub(crate) fn check_weights(
    which: &'static str,
    what: &'static str,
    count: usize,
    weights: &[f64],
) -> Result<Vec<f64>, LiftedError> {
    check_len(what, count, weights.len())?;
    for (joint, &value) in weights.iter().enumerate() {
        if !(value.is_finite() && value >= 0.0) {
            return Err(LiftedError::Weight {
                which,
                joint,
                value,
            });
        }
    }
    Ok(weights.to_vec())
}

pub(crate) fn check_scalar(
    what: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), LiftedError> {
    if !(value.is_finite() && ok) {
        return Err(LiftedError::Parameter {
            what,
            value,
            expected,
        });
    }
    Ok(())
}

/// Multiplies each sample's block of `v` by the per-joint diagonal `weights`.
pub(crate) fn scale_per_joint(v: &mut [f64], weights: &[f64]) {
    for block in v.chunks_exact_mut(weights.len()) {
        for (x, w) in block.iter_mut().zip(weights) {
            *x *= w;
        }
    }
}

/// The structure of a law that makes `G L` self-adjoint in the `Q` inner product
/// (eqs. (3.46), (3.49)).
#[derive(Debug, Clone, PartialEq)]
pub struct SelfAdjointForm {
    /// `q` per output (`Q = diag(q)`).
    pub output_weights: Vec<f64>,
    /// Which law.
    pub kind: SelfAdjointKind,
}

/// A self-adjoint law: `G L` is `G B Gᵀ Q` or `β G H Gᵀ Q` with `B`, `H` symmetric.
#[derive(Debug, Clone, PartialEq)]
pub enum SelfAdjointKind {
    /// `L = B Gᵀ Q`, `B = diag(b)` per input joint: the gradient law (eq. (3.24)) with a
    /// step per joint, all `b > 0`.
    Gradient {
        /// `b` per input joint.
        steps: Vec<f64>,
    },
    /// `L = β (GᵀQG + R)⁻¹ GᵀQ`: the norm-optimal law (eq. (3.21)) with one step `β`.
    NormOptimal {
        /// `r` per input (`R = diag(r)`).
        input_weights: Vec<f64>,
        /// `β > 0`.
        step: f64,
    },
}

impl SelfAdjointForm {
    /// The form of `diag(gains) L` for this form's `L`, when it is still self-adjoint:
    /// for the gradient law with any positive gains (`B` stays diagonal), for the
    /// norm-optimal law with equal ones (`diag(gains) H` is symmetric only then).
    pub fn scaled(mut self, gains: &[f64]) -> Option<Self> {
        if !gains.iter().all(|&g| g > 0.0 && g.is_finite()) {
            return None;
        }
        match &mut self.kind {
            SelfAdjointKind::Gradient { steps } if steps.len() == gains.len() => {
                steps.iter_mut().zip(gains).for_each(|(b, g)| *b *= g);
            }
            SelfAdjointKind::NormOptimal {
                input_weights,
                step,
            } if input_weights.len() == gains.len() && gains.iter().all(|&g| g == gains[0]) => {
                *step *= gains[0];
            }
            _ => return None,
        }
        Some(self)
    }
}

/// The gradient law `Δu = β Gᵀ Q e` (eq. (3.24)): one adjoint pass.
#[derive(Debug, Clone)]
pub struct Gradient<'a> {
    system: &'a LtvSystem,
    output_weights: Vec<f64>,
    beta: f64,
}

impl<'a> Gradient<'a> {
    /// `output_weights` is the diagonal of `Q` per output joint (`p` values, ≥ 0);
    /// `beta > 0` the step.
    pub fn new(
        system: &'a LtvSystem,
        output_weights: &[f64],
        beta: f64,
    ) -> Result<Self, LiftedError> {
        let q = check_weights(
            "output",
            "the output weights q",
            system.outputs(),
            output_weights,
        )?;
        check_scalar(
            "the gradient step β",
            beta,
            beta > 0.0,
            "a finite number > 0",
        )?;
        Ok(Gradient {
            system,
            output_weights: q,
            beta,
        })
    }
}

impl LearningOperator for Gradient<'_> {
    fn error_len(&self) -> usize {
        self.system.output_len()
    }
    fn update_len(&self) -> usize {
        self.system.input_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        let mut weighted = e.to_vec();
        scale_per_joint(&mut weighted, &self.output_weights);
        self.system.apply_transpose(&weighted, du);
        du.iter_mut().for_each(|x| *x *= self.beta);
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        self.system.apply(w, out);
        scale_per_joint(out, &self.output_weights);
        out.iter_mut().for_each(|x| *x *= self.beta);
    }
    fn self_adjoint(&self) -> Option<SelfAdjointForm> {
        Some(SelfAdjointForm {
            output_weights: self.output_weights.clone(),
            kind: SelfAdjointKind::Gradient {
                steps: vec![self.beta; self.system.inputs()],
            },
        })
    }
}

/// The largest condition number of a diagonal block `C B_k` the inverse law accepts.
pub const INVERSE_CONDITION_LIMIT: f64 = 1e12;

/// The largest growth of the inverse's zero dynamics over a trial that the inverse law
/// accepts: above it `G⁻¹` amplifies rounding errors beyond use.
pub const INVERSE_AMPLIFICATION_LIMIT: f64 = 1e8;

/// The inverse law `Δu = β G⁻¹ e` (eq. (3.25)) by block forward substitution on the
/// diagonal blocks `C B_k` (`m = p`).
#[derive(Debug, Clone)]
pub struct Inverse<'a> {
    system: &'a LtvSystem,
    beta: f64,
    /// `(C B_k)⁻¹`, column-major, one `m×m` block per sample.
    block_inverses: Vec<f64>,
}

fn invert_diagonal_block(
    system: &LtvSystem,
    k: usize,
    out: &mut Vec<f64>,
) -> Result<(), LiftedError> {
    let block = system.diagonal_block(k);
    let svd = block.svd().map_err(|_| LiftedError::NotConverged {
        what: format!("the SVD of C·B_k at sample {k}"),
        help: "check A_k and B_k for extreme values",
    })?;
    let sigma = svd.S().column_vector();
    let m = block.nrows();
    let (largest, smallest) = (sigma[0], sigma[m - 1]);
    let condition = if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    };
    if condition > INVERSE_CONDITION_LIMIT || !condition.is_finite() {
        // the input direction that is (nearly) lost: the right singular vector of σ_min
        let v = svd.V().col(m - 1);
        let joint = (0..m)
            .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
            .unwrap_or(0);
        return Err(LiftedError::SingularDiagonalBlock {
            sample: k,
            joint,
            condition,
            limit: INVERSE_CONDITION_LIMIT,
        });
    }
    let inverse = block.partial_piv_lu().inverse();
    for col in 0..m {
        out.extend((0..m).map(|row| inverse[(row, col)]));
    }
    Ok(())
}

impl<'a> Inverse<'a> {
    /// Needs `m = p` and every `C B_k` invertible (condition number at most
    /// [`INVERSE_CONDITION_LIMIT`]); `beta > 0` scales the step (`β = 1`: the error of
    /// the linear model is removed in one trial).
    pub fn new(system: &'a LtvSystem, beta: f64) -> Result<Self, LiftedError> {
        if system.inputs() != system.outputs() {
            return Err(LiftedError::NotSquare {
                inputs: system.inputs(),
                outputs: system.outputs(),
            });
        }
        check_scalar(
            "the inverse step β",
            beta,
            beta > 0.0,
            "a finite number > 0",
        )?;
        let m = system.inputs();
        let mut block_inverses = Vec::with_capacity(system.samples() * m * m);
        for k in 0..system.samples() {
            invert_diagonal_block(system, k, &mut block_inverses)?;
        }
        let law = Inverse {
            system,
            beta,
            block_inverses,
        };
        let amplification = law.zero_dynamics_amplification();
        if amplification.is_nan() || amplification > INVERSE_AMPLIFICATION_LIMIT {
            return Err(LiftedError::UnstableInverse {
                amplification,
                limit: INVERSE_AMPLIFICATION_LIMIT,
                samples: system.samples(),
            });
        }
        Ok(law)
    }

    /// The growth over the trial of the state left by the forward substitution, whose
    /// homogeneous part is the zero dynamics `ξ_{k+1} = (I − B_k (C B_k)⁻¹ C) A_k ξ_k`
    /// (eq. (3.25)): the largest column norm of their product from the identity.
    pub fn zero_dynamics_amplification(&self) -> f64 {
        let sys = self.system;
        let (s, m) = (sys.states(), sys.inputs());
        let mut basis: Vec<Vec<f64>> = (0..s)
            .map(|i| (0..s).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        let mut log_scale = 0.0_f64;
        let (mut free, mut y, mut u) = (vec![0.0; s], vec![0.0; m], vec![0.0; m]);
        for k in 0..sys.samples() {
            let mut largest = 0.0_f64;
            for column in basis.iter_mut() {
                free.fill(0.0);
                mul_add(sys.a_slice(k), s, column, &mut free);
                y.fill(0.0);
                mul_add(sys.c_slice(), m, &free, &mut y);
                u.fill(0.0);
                mul_add(self.block_inverse(k), m, &y, &mut u);
                u.iter_mut().for_each(|v| *v = -*v);
                mul_add(sys.b_slice(k), s, &u, &mut free);
                column.copy_from_slice(&free);
                largest = largest.max(column.iter().map(|v| v * v).sum::<f64>().sqrt());
            }
            if !largest.is_finite() {
                return f64::INFINITY;
            }
            if largest > 1e100 {
                basis.iter_mut().flatten().for_each(|v| *v /= largest);
                log_scale += largest.ln();
            }
        }
        let largest = basis
            .iter()
            .map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        (largest.ln() + log_scale).exp()
    }

    fn block_inverse(&self, k: usize) -> &[f64] {
        let m = self.system.inputs();
        &self.block_inverses[k * m * m..(k + 1) * m * m]
    }
}

impl LearningOperator for Inverse<'_> {
    fn error_len(&self) -> usize {
        self.system.output_len()
    }
    fn update_len(&self) -> usize {
        self.system.input_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        let sys = self.system;
        let (s, m) = (sys.states(), sys.inputs());
        let mut x = vec![0.0; s];
        let mut free = vec![0.0; s];
        let mut residual = vec![0.0; m];
        let mut predicted = vec![0.0; m];
        for k in 0..sys.samples() {
            // the free response A_k x_k, and what u_k must add to it: e_{k+1} − C A_k x_k
            free.fill(0.0);
            mul_add(sys.a_slice(k), s, &x, &mut free);
            residual.copy_from_slice(&e[k * m..(k + 1) * m]);
            predicted.fill(0.0);
            mul_add(sys.c_slice(), m, &free, &mut predicted);
            residual
                .iter_mut()
                .zip(&predicted)
                .for_each(|(r, y)| *r -= y);
            let u_k = &mut du[k * m..(k + 1) * m];
            u_k.fill(0.0);
            mul_add(self.block_inverse(k), m, &residual, u_k);
            mul_add(sys.b_slice(k), s, u_k, &mut free);
            std::mem::swap(&mut x, &mut free);
        }
        du.iter_mut().for_each(|v| *v *= self.beta);
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        // solves Gᵀ z = w backwards: w_j = B_jᵀ A_{j+1}ᵀ λ_{j+2} + (C B_j)ᵀ z_{j+1}
        let sys = self.system;
        let (s, m, n) = (sys.states(), sys.inputs(), sys.samples());
        let mut lambda = vec![0.0; s];
        let mut carried = vec![0.0; s];
        let mut residual = vec![0.0; m];
        let mut through = vec![0.0; m];
        for j in (0..n).rev() {
            carried.fill(0.0);
            if j + 1 < n {
                mul_transpose_add(sys.a_slice(j + 1), &lambda, &mut carried);
            }
            residual.copy_from_slice(&w[j * m..(j + 1) * m]);
            through.fill(0.0);
            mul_transpose_add(sys.b_slice(j), &carried, &mut through);
            residual.iter_mut().zip(&through).for_each(|(r, t)| *r -= t);
            let z = &mut out[j * m..(j + 1) * m];
            z.fill(0.0);
            mul_transpose_add(self.block_inverse(j), &residual, z);
            mul_transpose_add(sys.c_slice(), z, &mut carried);
            std::mem::swap(&mut lambda, &mut carried);
        }
        out.iter_mut().for_each(|v| *v *= self.beta);
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let m = self.system.inputs();
        Some(
            (0..self.system.samples())
                .map(|k| {
                    let b = self.block_inverse(k);
                    Mat::from_fn(m, m, |i, j| self.beta * b[j * m + i])
                })
                .collect(),
        )
    }
}

/// The D-type law `Δu_k = M (e_{k+1} − e_k) / dt` with `e_0 = 0` (eq. (3.27)), the
/// linear surrogate of the sign-D law (3.7) with a forward difference of the position
/// error; `M` diagonal per joint (`m = p`).
#[derive(Debug, Clone)]
pub struct DType {
    samples: usize,
    gains: Vec<f64>,
    dt: f64,
}

impl DType {
    /// `gains` is the diagonal of `M` (≥ 0, one per joint), `dt > 0` the sample time.
    pub fn new(system: &LtvSystem, gains: &[f64], dt: f64) -> Result<Self, LiftedError> {
        if system.inputs() != system.outputs() {
            return Err(LiftedError::NotSquare {
                inputs: system.inputs(),
                outputs: system.outputs(),
            });
        }
        let gains = check_weights("D-type gain", "the D-type gains M", system.inputs(), gains)?;
        check_scalar(
            "the sample time dt",
            dt,
            dt > 0.0,
            "a finite number > 0 (s)",
        )?;
        Ok(DType {
            samples: system.samples(),
            gains,
            dt,
        })
    }
}

impl LearningOperator for DType {
    fn error_len(&self) -> usize {
        self.samples * self.gains.len()
    }
    fn update_len(&self) -> usize {
        self.samples * self.gains.len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        let m = self.gains.len();
        for k in 0..self.samples {
            for i in 0..m {
                let previous = if k == 0 { 0.0 } else { e[(k - 1) * m + i] };
                du[k * m + i] = self.gains[i] * (e[k * m + i] - previous) / self.dt;
            }
        }
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let m = self.gains.len();
        for t in 0..self.samples {
            for i in 0..m {
                let next = if t + 1 == self.samples {
                    0.0
                } else {
                    w[(t + 1) * m + i]
                };
                out[t * m + i] = self.gains[i] * (w[t * m + i] - next) / self.dt;
            }
        }
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let m = self.gains.len();
        let block = Mat::from_fn(
            m,
            m,
            |i, j| if i == j { self.gains[i] / self.dt } else { 0.0 },
        );
        Some(vec![block; self.samples])
    }
}

/// Any law given as a dense matrix `L` (`N·m × N·p`), e.g. a planted gain; it counts as
/// causal when its blocks above the block diagonal are exactly zero.
#[derive(Debug, Clone)]
pub struct DenseLaw {
    matrix: Mat<f64>,
    inputs: usize,
    outputs: usize,
}

impl DenseLaw {
    /// `matrix` is `N·m × N·p` for `m` inputs and `p` outputs per sample.
    pub fn new(matrix: Mat<f64>, inputs: usize, outputs: usize) -> Result<Self, LiftedError> {
        let samples = matrix.nrows().checked_div(inputs).unwrap_or(0);
        if samples == 0 || matrix.nrows() != samples * inputs || matrix.ncols() != samples * outputs
        {
            return Err(LiftedError::Shape {
                what: "the dense law L",
                sample: 0,
                expected_rows: samples.max(1) * inputs,
                expected_cols: samples.max(1) * outputs,
                found_rows: matrix.nrows(),
                found_cols: matrix.ncols(),
            });
        }
        Ok(DenseLaw {
            matrix,
            inputs,
            outputs,
        })
    }
}

impl LearningOperator for DenseLaw {
    fn error_len(&self) -> usize {
        self.matrix.ncols()
    }
    fn update_len(&self) -> usize {
        self.matrix.nrows()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        du.fill(0.0);
        for (j, &ej) in e.iter().enumerate() {
            if ej != 0.0 {
                du.iter_mut()
                    .zip(self.matrix.col_as_slice(j))
                    .for_each(|(d, l)| *d += l * ej);
            }
        }
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self
                .matrix
                .col_as_slice(j)
                .iter()
                .zip(w)
                .map(|(l, x)| l * x)
                .sum();
        }
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let (m, p) = (self.inputs, self.outputs);
        let samples = self.matrix.nrows() / m;
        for col in 0..self.matrix.ncols() {
            let first_row = (col / p) * m; // rows of blocks above block row col/p are zero
            if self.matrix.col_as_slice(col)[..first_row]
                .iter()
                .any(|&v| v != 0.0)
            {
                return None;
            }
        }
        Some(
            (0..samples)
                .map(|k| Mat::from_fn(m, p, |i, j| self.matrix[(k * m + i, k * p + j)]))
                .collect(),
        )
    }
    fn dense(&self) -> Mat<f64> {
        self.matrix.clone()
    }
}
