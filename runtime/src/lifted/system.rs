//! The linear time-varying trial system and its lifted map `G` (docs/method.md §3.13,
//! eqs. (3.16)–(3.19)): dense, and matrix-free by a forward pass (`G v`) and an
//! adjoint pass (`Gᵀ w`), both O(N s²).

use super::kernels::{mul_add, mul_transpose_add};
use super::LiftedError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// The default cap on one dense matrix of this module: 1 GiB.
pub const DEFAULT_DENSE_LIMIT_BYTES: usize = 1 << 30;

/// `x_{k+1} = A_k x_k + B_k u_k`, `y_{k+1} = C x_{k+1}`, `x_0 = 0`, `k = 0..N−1`
/// (eq. (3.16)). Blocks are stored column-major, one after the other.
#[derive(Debug, Clone)]
pub struct LtvSystem {
    samples: usize,
    states: usize,
    inputs: usize,
    outputs: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

fn check_block(
    what: &'static str,
    sample: usize,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LiftedError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LiftedError::Shape {
            what,
            sample,
            expected_rows: rows,
            expected_cols: cols,
            found_rows: m.nrows(),
            found_cols: m.ncols(),
        });
    }
    for col in 0..cols {
        for row in 0..rows {
            let value = m[(row, col)];
            if !value.is_finite() {
                return Err(LiftedError::NotFinite {
                    what,
                    sample,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn push_column_major(m: MatRef<'_, f64>, out: &mut Vec<f64>) {
    for col in 0..m.ncols() {
        out.extend((0..m.nrows()).map(|row| m[(row, col)]));
    }
}

impl LtvSystem {
    /// The system from its Jacobians: `a[k]` is `A_k` (`s×s`), `b[k]` is `B_k` (`s×m`),
    /// `c` is `C` (`p×s`); `N = a.len() = b.len()`. Every entry must be finite.
    pub fn new(a: &[Mat<f64>], b: &[Mat<f64>], c: &Mat<f64>) -> Result<Self, LiftedError> {
        let samples = a.len();
        if samples == 0 {
            return Err(LiftedError::EmptyHorizon);
        }
        if b.len() != samples {
            return Err(LiftedError::Length {
                what: "the list of B_k",
                expected: samples,
                found: b.len(),
            });
        }
        let states = a[0].nrows();
        let inputs = b[0].ncols();
        let outputs = c.nrows();
        check_block("C", 0, c.as_ref(), outputs, states)?;
        let mut system = LtvSystem {
            samples,
            states,
            inputs,
            outputs,
            a: Vec::with_capacity(samples * states * states),
            b: Vec::with_capacity(samples * states * inputs),
            c: Vec::with_capacity(outputs * states),
        };
        for (k, (a_k, b_k)) in a.iter().zip(b).enumerate() {
            check_block("A_k", k, a_k.as_ref(), states, states)?;
            check_block("B_k", k, b_k.as_ref(), states, inputs)?;
            push_column_major(a_k.as_ref(), &mut system.a);
            push_column_major(b_k.as_ref(), &mut system.b);
        }
        push_column_major(c.as_ref(), &mut system.c);
        Ok(system)
    }

    /// The system from row-major data: `a` holds `N` blocks of `s×s` one after the
    /// other, each row-major; `b` holds `N` blocks of `s×m`; `c` is `p×s` row-major.
    pub fn from_row_major(
        states: usize,
        inputs: usize,
        outputs: usize,
        a: &[f64],
        b: &[f64],
        c: &[f64],
    ) -> Result<Self, LiftedError> {
        let block = states * states;
        if block == 0 || a.is_empty() {
            return Err(LiftedError::EmptyHorizon);
        }
        if !a.len().is_multiple_of(block) {
            return Err(LiftedError::Length {
                what: "the row-major data of A_k (a multiple of s·s)",
                expected: (a.len() / block + 1) * block,
                found: a.len(),
            });
        }
        let samples = a.len() / block;
        for (what, data, expected) in [
            ("the row-major data of B_k", b, samples * states * inputs),
            ("the row-major data of C", c, outputs * states),
        ] {
            if data.len() != expected {
                return Err(LiftedError::Length {
                    what,
                    expected,
                    found: data.len(),
                });
            }
        }
        let view = |data: &[f64], k: usize, rows: usize, cols: usize| {
            MatRef::from_row_major_slice(&data[k * rows * cols..(k + 1) * rows * cols], rows, cols)
                .to_owned()
        };
        let a_k: Vec<Mat<f64>> = (0..samples).map(|k| view(a, k, states, states)).collect();
        let b_k: Vec<Mat<f64>> = (0..samples).map(|k| view(b, k, states, inputs)).collect();
        Self::new(&a_k, &b_k, &view(c, 0, outputs, states))
    }

    /// `N`, the number of control samples (inputs `u_0..u_{N−1}`, outputs `y_1..y_N`).
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// `s`, the state dimension.
    pub fn states(&self) -> usize {
        self.states
    }
    /// `m`, the inputs per sample.
    pub fn inputs(&self) -> usize {
        self.inputs
    }
    /// `p`, the outputs per sample.
    pub fn outputs(&self) -> usize {
        self.outputs
    }
    /// `N·m`, the length of a lifted input `u`.
    pub fn input_len(&self) -> usize {
        self.samples * self.inputs
    }
    /// `N·p`, the length of a lifted output `y` (or error `e`).
    pub fn output_len(&self) -> usize {
        self.samples * self.outputs
    }

    pub(crate) fn a_slice(&self, k: usize) -> &[f64] {
        let n = self.states * self.states;
        &self.a[k * n..(k + 1) * n]
    }
    pub(crate) fn b_slice(&self, k: usize) -> &[f64] {
        let n = self.states * self.inputs;
        &self.b[k * n..(k + 1) * n]
    }
    pub(crate) fn c_slice(&self) -> &[f64] {
        &self.c
    }

    /// `A_k`.
    pub fn a(&self, k: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(self.a_slice(k), self.states, self.states)
    }
    /// `B_k`.
    pub fn b(&self, k: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(self.b_slice(k), self.states, self.inputs)
    }
    /// `C`.
    pub fn c(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.c, self.outputs, self.states)
    }

    /// The diagonal block `G_kk = C B_k` (`p×m`, eq. (3.18)).
    pub fn diagonal_block(&self, k: usize) -> Mat<f64> {
        let mut out = Mat::zeros(self.outputs, self.inputs);
        for j in 0..self.inputs {
            let mut column = vec![0.0; self.outputs];
            mul_add(
                &self.c,
                self.outputs,
                &self.b_slice(k)[j * self.states..(j + 1) * self.states],
                &mut column,
            );
            for (i, v) in column.into_iter().enumerate() {
                out[(i, j)] = v;
            }
        }
        out
    }

    /// `y = G u` by the forward pass (eq. (3.16)); `u` has `N·m` values, `y` `N·p`
    /// (layout of eq. (3.17)).
    ///
    /// # Panics
    /// If a length is not `N·m` or `N·p`.
    pub fn apply(&self, u: &[f64], y: &mut [f64]) {
        assert_eq!(u.len(), self.input_len(), "G·u: u has the wrong length");
        assert_eq!(y.len(), self.output_len(), "G·u: y has the wrong length");
        let (s, m, p) = (self.states, self.inputs, self.outputs);
        let mut x = vec![0.0; s];
        let mut next = vec![0.0; s];
        for k in 0..self.samples {
            next.fill(0.0);
            mul_add(self.a_slice(k), s, &x, &mut next);
            mul_add(self.b_slice(k), s, &u[k * m..(k + 1) * m], &mut next);
            std::mem::swap(&mut x, &mut next);
            let y_k = &mut y[k * p..(k + 1) * p];
            y_k.fill(0.0);
            mul_add(&self.c, p, &x, y_k);
        }
    }

    /// `out = Gᵀ w` by the adjoint (backward) pass (eq. (3.19)); `w` has `N·p` values,
    /// `out` `N·m`.
    ///
    /// # Panics
    /// If a length is not `N·p` or `N·m`.
    pub fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        assert_eq!(w.len(), self.output_len(), "Gᵀ·w: w has the wrong length");
        assert_eq!(
            out.len(),
            self.input_len(),
            "Gᵀ·w: out has the wrong length"
        );
        let (s, m, p) = (self.states, self.inputs, self.outputs);
        // lambda holds λ_{k+1} = Σ_{t ≥ k+1} Φ(t, k+1)ᵀ Cᵀ w_t
        let mut lambda = vec![0.0; s];
        let mut previous = vec![0.0; s];
        for k in (0..self.samples).rev() {
            if k + 1 < self.samples {
                previous.fill(0.0);
                mul_transpose_add(self.a_slice(k + 1), &lambda, &mut previous);
                std::mem::swap(&mut lambda, &mut previous);
            }
            mul_transpose_add(&self.c, &w[k * p..(k + 1) * p], &mut lambda);
            let out_k = &mut out[k * m..(k + 1) * m];
            out_k.fill(0.0);
            mul_transpose_add(self.b_slice(k), &lambda, out_k);
        }
    }

    /// The dense lifted matrix `G` (`N·p × N·m`, block lower-triangular, eq. (3.18)),
    /// built block row by block row in O(N² s² m): the responses `Φ(i+1, j+1) B_j` of
    /// all earlier inputs are carried as one `s × (i+1)·m` matrix, advanced by `A_i` and
    /// observed by `C` with two matrix products per sample; refused when it would need
    /// more than `limit_bytes`.
    pub fn dense(&self, limit_bytes: usize) -> Result<Mat<f64>, LiftedError> {
        let (s, m, p, n) = (self.states, self.inputs, self.outputs, self.samples);
        check_dense_size(
            "G",
            n * p,
            n * m,
            limit_bytes,
            "LtvSystem::apply and apply_transpose",
        )?;
        let mut g = Mat::<f64>::zeros(n * p, n * m);
        // responses[:, j·m..(j+1)·m] = Φ(i+1, j+1) B_j after sample i
        let mut responses = Mat::<f64>::zeros(s, n * m);
        let mut advanced = Mat::<f64>::zeros(s, n * m);
        for i in 0..n {
            let earlier = i * m;
            if earlier > 0 {
                matmul(
                    advanced.as_mut().subcols_mut(0, earlier),
                    Accum::Replace,
                    self.a(i),
                    responses.as_ref().subcols(0, earlier),
                    1.0,
                    Par::Seq,
                );
                std::mem::swap(&mut responses, &mut advanced);
            }
            responses
                .as_mut()
                .subcols_mut(earlier, m)
                .copy_from(self.b(i));
            matmul(
                g.as_mut().submatrix_mut(i * p, 0, p, earlier + m),
                Accum::Replace,
                self.c(),
                responses.as_ref().subcols(0, earlier + m),
                1.0,
                Par::Seq,
            );
        }
        Ok(g)
    }
}

/// Refuses a dense `rows × cols` matrix of `f64` above `limit_bytes`, naming the
/// matrix-free alternative.
pub(crate) fn check_dense_size(
    what: &'static str,
    rows: usize,
    cols: usize,
    limit_bytes: usize,
    alternative: &'static str,
) -> Result<(), LiftedError> {
    let needed = (rows as f64) * (cols as f64) * 8.0;
    if needed > limit_bytes as f64 {
        const MIB: f64 = 1024.0 * 1024.0;
        return Err(LiftedError::DenseTooLarge {
            what,
            rows,
            cols,
            needed_mib: needed / MIB,
            limit_mib: limit_bytes as f64 / MIB,
            alternative,
        });
    }
    Ok(())
}
