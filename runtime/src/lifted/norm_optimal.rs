//! Norm-optimal ILC (docs/method.md §3.13.3, eqs. (3.20)–(3.23)):
//! `Δu = argmin ‖e − G Δu‖²_Q + ‖Δu‖²_R`, i.e. `(GᵀQG + R) Δu = GᵀQ e`, solved densely
//! with faer's Cholesky, or on long horizons by the Riccati (LQ tracking) form of
//! Amann–Owens–Rogers (\[AOR\] in docs/method.md §6) in O(N s³) once per model and O(N s²) per update.

use super::kernels::{mul_add, mul_transpose_add};
use super::laws::{
    check_weights, scale_per_joint, LearningOperator, SelfAdjointForm, SelfAdjointKind,
};
use super::system::check_dense_size;
use super::{LiftedError, LtvSystem};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{DenseSolveCore, Llt, Solve};
use faer::traits::pulp;
use faer::{Accum, Mat, MatRef, Par, Side};

/// The diagonal weights of norm-optimal ILC: `Q = diag(q)` on every output sample,
/// `R = diag(r)` on every input sample (eq. (3.20)).
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    output: Vec<f64>,
    input: Vec<f64>,
}

impl Weights {
    /// `output` has `p` values (`q_i ≥ 0`), `input` `m` values (`r_i ≥ 0`).
    pub fn new(system: &LtvSystem, output: &[f64], input: &[f64]) -> Result<Self, LiftedError> {
        Ok(Weights {
            output: check_weights("output", "the output weights q", system.outputs(), output)?,
            input: check_weights("input", "the input weights r", system.inputs(), input)?,
        })
    }

    /// The form `L = (GᵀQG + R)⁻¹ GᵀQ` of the norm-optimal law with these weights.
    fn self_adjoint_form(&self) -> SelfAdjointForm {
        SelfAdjointForm {
            output_weights: self.output.clone(),
            kind: SelfAdjointKind::NormOptimal {
                input_weights: self.input.clone(),
                step: 1.0,
            },
        }
    }

    /// The diagonal of `Q` per output joint.
    pub fn output(&self) -> &[f64] {
        &self.output
    }
    /// The diagonal of `R` per input joint.
    pub fn input(&self) -> &[f64] {
        &self.input
    }
}

/// The normal matrix `H = GᵀQG + R` (`N·m × N·m`) by the structure of `G`
/// (eq. (3.22)): `H_ji = H_ijᵀ = B_jᵀ W_{j+1} Φ(j+1, i+1) B_i` for `j ≥ i`, with the
/// weighted observability sums `W_t = CᵀQC + A_tᵀ W_{t+1} A_t`, `W_N = CᵀQC`; O(N² s² m),
/// not the O(N³ m³) of the product. The columns of the lower triangle are the responses
/// of the inputs observed by `(W_{t+1} B_t)ᵀ`, computed by panels of 16 columns
/// and written contiguously; the upper triangle is their mirror (`H` exactly symmetric).
pub fn normal_matrix(
    system: &LtvSystem,
    weights: &Weights,
    limit_bytes: usize,
) -> Result<Mat<f64>, LiftedError> {
    let (m, n) = (system.inputs(), system.samples());
    check_dense_size(
        "normal matrix GᵀQG + R",
        n * m,
        n * m,
        limit_bytes,
        "NormOptimalRiccati",
    )?;
    let observations = weighted_input_observations(system, weights);
    let size = n * m;
    let mut h = Mat::<f64>::zeros(size, size);
    let mut panel = PanelResponses::new(system, &observations);
    for first_column in (0..size).step_by(PANEL_COLUMNS) {
        panel.compute(first_column);
        let end_column = (first_column + PANEL_COLUMNS).min(size);
        // the lower triangle, diagonal included: column c from row c on
        for (w, column) in (first_column..end_column).enumerate() {
            h.col_as_slice_mut(column)[column..].copy_from_slice(&panel.column(w)[column..]);
        }
        // its mirror: H[c, row] = H[row, c] for row > c
        for row in first_column + 1..size {
            let target = h.col_as_slice_mut(row);
            for (w, column) in (first_column..end_column.min(row)).enumerate() {
                target[column] = panel.column(w)[row];
            }
        }
    }
    for (k, r) in (0..size).zip(weights.input.iter().cycle()) {
        h[(k, k)] += r;
    }
    Ok(h)
}

/// `(W_{t+1} B_t)ᵀ` (`m×s`, column-major) for `t = 0..N−1`, one after the other, with
/// `W_N = CᵀQC`, `W_t = CᵀQC + A_tᵀ W_{t+1} A_t` (eq. (3.22)).
fn weighted_input_observations(system: &LtvSystem, weights: &Weights) -> Vec<f64> {
    let (s, m, n) = (system.states(), system.inputs(), system.samples());
    let ctqc = output_weight_matrix(system, weights);
    let mut out = vec![0.0; n * m * s];
    let mut w = ctqc.clone(); // W_N
    let mut wb = Mat::<f64>::zeros(s, m);
    for t in (0..n).rev() {
        if t + 1 < n {
            // W_{t+1} = CᵀQC + A_{t+1}ᵀ W_{t+2} A_{t+1}
            let a = system.a(t + 1);
            let wa = &w * a;
            w = &ctqc + a.transpose() * &wa;
        }
        matmul(
            wb.as_mut(),
            Accum::Replace,
            w.as_ref(),
            system.b(t),
            1.0,
            Par::Seq,
        );
        let block = &mut out[t * m * s..(t + 1) * m * s];
        for k in 0..s {
            for row in 0..m {
                block[k * m + row] = wb[(k, row)];
            }
        }
    }
    out
}

/// The number of lifted input columns whose responses are carried together through
/// the model: one pass over the `A_k` serves them all, and their products vectorise.
const PANEL_COLUMNS: usize = 16;

/// The responses of a panel of [`PANEL_COLUMNS`] consecutive lifted input columns `c`
/// (input `c mod m` at sample `c / m`) through the system, observed at every later
/// sample `t` by `O_t = (W_{t+1} B_t)ᵀ` (`m × s`): `O_t Φ(t+1, j+1) B_j` for `t ≥ j`,
/// 0 for `t < j`, for `t = j_0..N−1` from the panel's first sample `j_0` on: the
/// columns of the lower triangle of `GᵀQG` (eq. (3.22)).
struct PanelResponses<'a> {
    system: &'a LtvSystem,
    /// `O_t` column-major at `t·m·s`.
    observations: &'a [f64],
    state: Vec<[f64; PANEL_COLUMNS]>,
    next: Vec<[f64; PANEL_COLUMNS]>,
    /// Column `w` of the panel at `w·N·m`, row `t·m + i` for observation row `i` at `t`.
    out: Vec<f64>,
}

impl<'a> PanelResponses<'a> {
    fn new(system: &'a LtvSystem, observations: &'a [f64]) -> Self {
        let s = system.states();
        PanelResponses {
            system,
            observations,
            state: vec![[0.0; PANEL_COLUMNS]; s],
            next: vec![[0.0; PANEL_COLUMNS]; s],
            out: vec![0.0; PANEL_COLUMNS * system.input_len()],
        }
    }

    /// Computes the panel whose first column is `first_column` (its width is
    /// [`PANEL_COLUMNS`] or the columns left); the rows of [`Self::column`] from
    /// `j_0·m` on are valid.
    fn compute(&mut self, first_column: usize) {
        pulp::Arch::new().dispatch(PanelPass {
            panel: self,
            first_column,
        })
    }

    /// Column `w` of the last computed panel (`N·m` values).
    fn column(&self, w: usize) -> &[f64] {
        let len = self.system.input_len();
        &self.out[w * len..(w + 1) * len]
    }

    /// The pass of [`Self::compute`], inlined into each instruction set's dispatch so
    /// that the loops over the panel's columns vectorise.
    #[inline(always)]
    fn pass(&mut self, first_column: usize) {
        let sys = self.system;
        let (s, m, n) = (sys.states(), sys.inputs(), sys.samples());
        let len = n * m;
        let end_column = (first_column + PANEL_COLUMNS).min(len);
        let first_sample = first_column / m;
        self.state.fill([0.0; PANEL_COLUMNS]);
        for t in first_sample..n {
            if t > first_sample {
                // state ← A_t state (columns not yet started stay 0)
                let a = sys.a_slice(t);
                for (row, next) in self.next.iter_mut().enumerate() {
                    let mut acc = [0.0; PANEL_COLUMNS];
                    for (k, x_k) in self.state.iter().enumerate() {
                        let a_rk = a[k * s + row];
                        for (acc_w, x_kw) in acc.iter_mut().zip(x_k) {
                            *acc_w += a_rk * x_kw;
                        }
                    }
                    *next = acc;
                }
                std::mem::swap(&mut self.state, &mut self.next);
            }
            // the columns of the inputs at sample t start with B_t
            let b = sys.b_slice(t);
            for column in (t * m).max(first_column)..((t + 1) * m).min(end_column) {
                let (w, input) = (column - first_column, column - t * m);
                for (x_k, b_k) in self.state.iter_mut().zip(&b[input * s..(input + 1) * s]) {
                    x_k[w] = *b_k;
                }
            }
            let o = &self.observations[t * m * s..(t + 1) * m * s];
            for row in 0..m {
                let mut acc = [0.0; PANEL_COLUMNS];
                for (k, x_k) in self.state.iter().enumerate() {
                    let o_rk = o[k * m + row];
                    for (acc_w, x_kw) in acc.iter_mut().zip(x_k) {
                        *acc_w += o_rk * x_kw;
                    }
                }
                for (w, value) in acc.iter().take(end_column - first_column).enumerate() {
                    self.out[w * len + t * m + row] = *value;
                }
            }
        }
    }
}

/// [`PanelResponses::pass`] under [`pulp`]'s runtime dispatch (AVX2 or AVX-512 where
/// the CPU has it, scalar otherwise; the same operations in the same order either way).
struct PanelPass<'p, 'a> {
    panel: &'p mut PanelResponses<'a>,
    first_column: usize,
}

impl pulp::WithSimd for PanelPass<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        self.panel.pass(self.first_column)
    }
}

/// `CᵀQC` (`s×s`).
fn output_weight_matrix(system: &LtvSystem, weights: &Weights) -> Mat<f64> {
    let c = system.c();
    let qc = Mat::from_fn(c.nrows(), c.ncols(), |i, j| weights.output[i] * c[(i, j)]);
    c.transpose() * qc
}

/// Norm-optimal ILC with the dense normal matrix factored by faer's Cholesky (`LLᵀ`).
#[derive(Debug, Clone)]
pub struct NormOptimalDense<'a> {
    system: &'a LtvSystem,
    weights: Weights,
    factor: Llt<f64>,
}

impl<'a> NormOptimalDense<'a> {
    /// Builds and factors `H = GᵀQG + R`, refusing a matrix above `limit_bytes`.
    pub fn new(
        system: &'a LtvSystem,
        weights: &Weights,
        limit_bytes: usize,
    ) -> Result<Self, LiftedError> {
        let h = normal_matrix(system, weights, limit_bytes)?;
        Self::from_normal_matrix(system, weights, &h)
    }

    /// Factors a normal matrix built elsewhere (e.g. as `GᵀQG + R` from the dense `G`).
    pub fn from_normal_matrix(
        system: &'a LtvSystem,
        weights: &Weights,
        h: &Mat<f64>,
    ) -> Result<Self, LiftedError> {
        let factor = h
            .llt(Side::Lower)
            .map_err(|_| LiftedError::NotPositiveDefinite {
                what: "the normal matrix GᵀQG + R".to_string(),
            })?;
        Ok(NormOptimalDense {
            system,
            weights: weights.clone(),
            factor,
        })
    }

    /// `H⁻¹ b` for a right-hand side of `N·m` values.
    pub fn solve_normal(&self, b: &[f64]) -> Vec<f64> {
        let rhs = MatRef::from_column_major_slice(b, b.len(), 1);
        let x = self.factor.solve(rhs);
        x.col_as_slice(0).to_vec()
    }
}

impl LearningOperator for NormOptimalDense<'_> {
    fn error_len(&self) -> usize {
        self.system.output_len()
    }
    fn update_len(&self) -> usize {
        self.system.input_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        let mut weighted = e.to_vec();
        scale_per_joint(&mut weighted, &self.weights.output);
        let mut rhs = vec![0.0; self.system.input_len()];
        self.system.apply_transpose(&weighted, &mut rhs);
        du.copy_from_slice(&self.solve_normal(&rhs));
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        // Lᵀ = Q G H⁻¹ (H symmetric)
        let x = self.solve_normal(w);
        self.system.apply(&x, out);
        scale_per_joint(out, &self.weights.output);
    }
    fn self_adjoint(&self) -> Option<SelfAdjointForm> {
        Some(self.weights.self_adjoint_form())
    }
    fn dense(&self) -> Mat<f64> {
        // L = H⁻¹ GᵀQ, one solve with N·p right-hand sides
        let mut gtq = self
            .system
            .dense(usize::MAX)
            .unwrap()
            .transpose()
            .to_owned();
        let p = self.system.outputs();
        for col in 0..gtq.ncols() {
            let q = self.weights.output[col % p];
            gtq.col_as_slice_mut(col).iter_mut().for_each(|v| *v *= q);
        }
        self.factor.solve(gtq)
    }
}

/// Norm-optimal ILC on long horizons: the Riccati form (eq. (3.23)), exact for the
/// same cost. Built once per model (O(N s³)); each update is one backward and one
/// forward pass (O(N s²)).
#[derive(Debug, Clone)]
pub struct NormOptimalRiccati<'a> {
    system: &'a LtvSystem,
    weights: Weights,
    /// `K_k = S_k⁻¹ B_kᵀ P_{k+1} A_k` (`m×s`), column-major per sample.
    gains: Vec<f64>,
    /// `S_k⁻¹ = (R + B_kᵀ P_{k+1} B_k)⁻¹` (`m×m`), column-major per sample.
    inverse_s: Vec<f64>,
    /// `A_k − B_k K_k` (`s×s`), column-major per sample.
    closed_loop: Vec<f64>,
}

fn push_mat(m: &Mat<f64>, out: &mut Vec<f64>) {
    for col in 0..m.ncols() {
        out.extend_from_slice(m.col_as_slice(col));
    }
}

impl<'a> NormOptimalRiccati<'a> {
    /// Runs the backward Riccati recursion `P_N = CᵀQC`,
    /// `P_k = CᵀQC + A_kᵀ P_{k+1} A_k − A_kᵀ P_{k+1} B_k K_k` (eq. (3.23)).
    pub fn new(system: &'a LtvSystem, weights: &Weights) -> Result<Self, LiftedError> {
        let (s, m, n) = (system.states(), system.inputs(), system.samples());
        let ctqc = output_weight_matrix(system, weights);
        let r = Mat::from_fn(m, m, |i, j| if i == j { weights.input[i] } else { 0.0 });
        let mut p = ctqc.clone();
        let mut gains = vec![0.0; n * m * s];
        let mut inverse_s = vec![0.0; n * m * m];
        let mut closed_loop = vec![0.0; n * s * s];
        let (mut pa, mut pb) = (Mat::<f64>::zeros(s, s), Mat::<f64>::zeros(s, m));
        for k in (0..n).rev() {
            let (a, b) = (system.a(k), system.b(k));
            matmul(pa.as_mut(), Accum::Replace, p.as_ref(), a, 1.0, Par::Seq);
            matmul(pb.as_mut(), Accum::Replace, p.as_ref(), b, 1.0, Par::Seq);
            let s_k = &r + b.transpose() * &pb;
            let factor = s_k
                .llt(Side::Lower)
                .map_err(|_| LiftedError::NotPositiveDefinite {
                    what: format!("R + B_kᵀ P_(k+1) B_k of the Riccati recursion at sample {k}"),
                })?;
            let btpa = pb.transpose() * a;
            let gain = factor.solve(&btpa);
            let s_inv = factor.inverse();
            let acl = a - b * &gain;
            // P_k = [CᵀQC] + Aᵀ P (A − B K), symmetrised against rounding
            let mut next = a.transpose() * &pa - btpa.transpose() * &gain;
            if k > 0 {
                next += &ctqc;
            }
            p = Mat::from_fn(s, s, |i, j| 0.5 * (next[(i, j)] + next[(j, i)]));
            gains[k * m * s..(k + 1) * m * s].copy_from_slice(&flatten(&gain));
            inverse_s[k * m * m..(k + 1) * m * m].copy_from_slice(&flatten(&s_inv));
            closed_loop[k * s * s..(k + 1) * s * s].copy_from_slice(&flatten(&acl));
        }
        Ok(NormOptimalRiccati {
            system,
            weights: weights.clone(),
            gains,
            inverse_s,
            closed_loop,
        })
    }

    /// `H⁻¹ (GᵀQ e + b)` for an error `e` (`N·p`, or none) and an extra input-side
    /// right-hand side `b` (`N·m`, or none), by the affine backward pass and the forward
    /// pass of eq. (3.23).
    pub fn solve(&self, e: Option<&[f64]>, b: Option<&[f64]>) -> Vec<f64> {
        let sys = self.system;
        let (s, m, p, n) = (sys.states(), sys.inputs(), sys.outputs(), sys.samples());
        let mut weighted = vec![0.0; p];
        let add_output_term = |k: usize, g: &mut [f64], weighted: &mut [f64]| {
            // g += CᵀQ e_k  (e_k is the output after input k−1, stored at (k−1)·p)
            if let Some(e) = e {
                for i in 0..p {
                    weighted[i] = self.weights.output[i] * e[(k - 1) * p + i];
                }
                mul_transpose_add(sys.c_slice(), weighted, g);
            }
        };
        let mut g = vec![0.0; s];
        add_output_term(n, &mut g, &mut weighted);
        let mut feedforward = vec![0.0; n * m];
        let mut previous = vec![0.0; s];
        let mut correction = vec![0.0; s];
        let mut rhs = vec![0.0; m];
        for k in (0..n).rev() {
            // h_k = S_k⁻¹ (B_kᵀ g_{k+1} + b_k)
            rhs.fill(0.0);
            mul_transpose_add(sys.b_slice(k), &g, &mut rhs);
            if let Some(b) = b {
                rhs.iter_mut()
                    .zip(&b[k * m..(k + 1) * m])
                    .for_each(|(r, bk)| *r += bk);
            }
            mul_add(
                self.inverse_s(k),
                m,
                &rhs,
                &mut feedforward[k * m..(k + 1) * m],
            );
            if k == 0 {
                break;
            }
            // g_k = CᵀQ e_k + (A_k − B_k K_k)ᵀ g_{k+1} − K_kᵀ b_k
            previous.fill(0.0);
            mul_transpose_add(self.closed_loop(k), &g, &mut previous);
            if let Some(b) = b {
                correction.fill(0.0);
                mul_transpose_add(self.gain(k), &b[k * m..(k + 1) * m], &mut correction);
                previous
                    .iter_mut()
                    .zip(&correction)
                    .for_each(|(g, c)| *g -= c);
            }
            add_output_term(k, &mut previous, &mut weighted);
            std::mem::swap(&mut g, &mut previous);
        }
        // forward: Δu_k = −K_k ξ_k + h_k, ξ_{k+1} = A_k ξ_k + B_k Δu_k
        let mut du = feedforward;
        let mut xi = vec![0.0; s];
        let mut next = vec![0.0; s];
        let mut feedback = vec![0.0; m];
        for k in 0..n {
            feedback.fill(0.0);
            mul_add(self.gain(k), m, &xi, &mut feedback);
            let du_k = &mut du[k * m..(k + 1) * m];
            du_k.iter_mut().zip(&feedback).for_each(|(d, f)| *d -= f);
            next.fill(0.0);
            mul_add(sys.a_slice(k), s, &xi, &mut next);
            mul_add(sys.b_slice(k), s, du_k, &mut next);
            std::mem::swap(&mut xi, &mut next);
        }
        du
    }

    fn gain(&self, k: usize) -> &[f64] {
        let n = self.system.inputs() * self.system.states();
        &self.gains[k * n..(k + 1) * n]
    }
    fn inverse_s(&self, k: usize) -> &[f64] {
        let n = self.system.inputs() * self.system.inputs();
        &self.inverse_s[k * n..(k + 1) * n]
    }
    fn closed_loop(&self, k: usize) -> &[f64] {
        let n = self.system.states() * self.system.states();
        &self.closed_loop[k * n..(k + 1) * n]
    }
}

fn flatten(m: &Mat<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.nrows() * m.ncols());
    push_mat(m, &mut out);
    out
}

impl LearningOperator for NormOptimalRiccati<'_> {
    fn error_len(&self) -> usize {
        self.system.output_len()
    }
    fn update_len(&self) -> usize {
        self.system.input_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        du.copy_from_slice(&self.solve(Some(e), None));
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let x = self.solve(None, Some(w));
        self.system.apply(&x, out);
        scale_per_joint(out, &self.weights.output);
    }
    fn self_adjoint(&self) -> Option<SelfAdjointForm> {
        Some(self.weights.self_adjoint_form())
    }
}
