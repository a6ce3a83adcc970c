//! The `LDLᵀ` factorisation of the mass matrix, numerically (docs/method.md §1.13,
//! eqs. (1.35)–(1.36)), for solving with many right-hand sides: the derivatives of
//! the forward dynamics (docs/method.md §1.17, eqs. (1.45)–(1.46)) are `a⁻¹` applied
//! to the columns of `∂Qu/∂q` and `∂Qu/∂qd`, and `a⁻¹` itself.
//!
//! The generated `forward_dynamics` kernel unrolls the same formulas symbolically for
//! one right-hand side; here they are loops over `N`, allocation-free and generic
//! over [`Scalar`], since `a` is symmetric positive definite (eq. (1.21)) no pivoting
//! is needed.

use crate::Scalar;

/// `a = L D Lᵀ`, `L` unit lower triangular (its strict lower part stored), `D`
/// diagonal (stored as `1/D_j`).
pub(crate) struct Ldl<S, const N: usize> {
    l: [[S; N]; N],
    d_inv: [S; N],
}

impl<S: Scalar, const N: usize> Ldl<S, N> {
    /// The factorisation of the symmetric positive definite `a` (eq. (1.35)).
    pub(crate) fn factor(a: &[[S; N]; N]) -> Self {
        let mut l = [[S::zero(); N]; N];
        let mut d = [S::zero(); N];
        let mut d_inv = [S::zero(); N];
        for j in 0..N {
            let mut dj = a[j][j];
            for k in 0..j {
                dj -= l[j][k] * l[j][k] * d[k];
            }
            d[j] = dj;
            d_inv[j] = S::one() / dj;
            for i in (j + 1)..N {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= l[i][k] * l[j][k] * d[k];
                }
                l[i][j] = s * d_inv[j];
            }
        }
        Ldl { l, d_inv }
    }

    /// `x = a⁻¹ rhs` by `L z = rhs`, `y = D⁻¹ z`, `Lᵀ x = y` (eq. (1.36)).
    pub(crate) fn solve(&self, rhs: [S; N]) -> [S; N] {
        let mut x = rhs;
        for i in 0..N {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
        }
        for i in (0..N).rev() {
            x[i] *= self.d_inv[i];
            for k in (i + 1)..N {
                x[i] -= self.l[k][i] * x[k];
            }
        }
        x
    }

    /// `scale · a⁻¹ b`, column by column.
    pub(crate) fn solve_columns(&self, b: &[[S; N]; N], scale: S) -> [[S; N]; N] {
        let mut out = [[S::zero(); N]; N];
        for j in 0..N {
            let column = self.solve(core::array::from_fn(|i| scale * b[i][j]));
            for i in 0..N {
                out[i][j] = column[i];
            }
        }
        out
    }

    /// `a⁻¹`.
    pub(crate) fn inverse(&self) -> [[S; N]; N] {
        let mut identity = [[S::zero(); N]; N];
        for (i, row) in identity.iter_mut().enumerate() {
            row[i] = S::one();
        }
        self.solve_columns(&identity, S::one())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        // a = M Mᵀ + I for a fixed M: symmetric positive definite
        let m = [[1.0, 0.2, -0.3], [0.4, 2.0, 0.1], [-0.5, 0.3, 1.5]];
        let a: [[f64; 3]; 3] = core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                (0..3).map(|k| m[i][k] * m[j][k]).sum::<f64>() + if i == j { 1.0 } else { 0.0 }
            })
        });
        let ldl = Ldl::factor(&a);
        let inverse = ldl.inverse();
        for i in 0..3 {
            for j in 0..3 {
                let product: f64 = (0..3).map(|k| a[i][k] * inverse[k][j]).sum();
                let identity = if i == j { 1.0 } else { 0.0 };
                assert!((product - identity).abs() < 1e-14, "{i} {j}: {product}");
            }
        }
        let x = ldl.solve([1.0, -2.0, 0.5]);
        for i in 0..3 {
            let ax: f64 = (0..3).map(|k| a[i][k] * x[k]).sum();
            assert!((ax - [1.0, -2.0, 0.5][i]).abs() < 1e-14);
        }
    }
}
