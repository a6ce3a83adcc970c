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
/// (eq. (3.22)): `H_ij = B_iᵀ Φ(j+1, i+1)ᵀ W_{j+1} B_j` for `i ≤ j`, with the weighted
/// observability sums `W_t = CᵀQC + A_tᵀ W_{t+1} A_t`, `W_N = CᵀQC`; O(N² s² m), not
/// the O(N³ m³) of the product.
pub fn normal_matrix(
    system: &LtvSystem,
    weights: &Weights,
    limit_bytes: usize,
) -> Result<Mat<f64>, LiftedError> {
    let (s, m, n) = (system.states(), system.inputs(), system.samples());
    check_dense_size(
        "normal matrix GᵀQG + R",
        n * m,
        n * m,
        limit_bytes,
        "NormOptimalRiccati",
    )?;
    let ctqc = output_weight_matrix(system, weights);
    let mut h = Mat::<f64>::zeros(n * m, n * m);
    let mut w = ctqc.clone(); // W_N
    let mut z = Mat::<f64>::zeros(s, m);
    let mut v = vec![0.0; s * m];
    let mut next = vec![0.0; s * m];
    for j in (0..n).rev() {
        if j + 1 < n {
            // W_{j+1} = CᵀQC + A_{j+1}ᵀ W_{j+2} A_{j+1}
            let a = system.a(j + 1);
            let wa = &w * a;
            w = &ctqc + a.transpose() * &wa;
        }
        matmul(
            z.as_mut(),
            Accum::Replace,
            w.as_ref(),
            system.b(j),
            1.0,
            Par::Seq,
        );
        for col in 0..m {
            v[col * s..(col + 1) * s].copy_from_slice(z.col_as_slice(col));
        }
        for i in (0..=j).rev() {
            if i < j {
                // V ← A_{i+1}ᵀ V
                for col in 0..m {
                    let out = &mut next[col * s..(col + 1) * s];
                    out.fill(0.0);
                    mul_transpose_add(system.a_slice(i + 1), &v[col * s..(col + 1) * s], out);
                }
                std::mem::swap(&mut v, &mut next);
            }
            for col in 0..m {
                let mut block_col = vec![0.0; m];
                mul_transpose_add(
                    system.b_slice(i),
                    &v[col * s..(col + 1) * s],
                    &mut block_col,
                );
                for (row, value) in block_col.into_iter().enumerate() {
                    h[(i * m + row, j * m + col)] = value;
                    h[(j * m + col, i * m + row)] = value;
                }
            }
        }
        for (i, r) in weights.input.iter().enumerate() {
            h[(j * m + i, j * m + i)] += r;
        }
    }
    Ok(h)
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
