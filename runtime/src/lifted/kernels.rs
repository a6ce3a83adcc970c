//! Small dense kernels on column-major slices, for the per-sample blocks (a few rows and
//! columns) where calling a general matrix product per block would cost more in dispatch
//! than in arithmetic. Larger products go through faer.

/// `y += A x` for `A` (`rows × x.len()`, column-major).
#[inline]
pub(crate) fn mul_add(a: &[f64], rows: usize, x: &[f64], y: &mut [f64]) {
    debug_assert_eq!(a.len(), rows * x.len());
    debug_assert_eq!(y.len(), rows);
    for (column, &xj) in a.chunks_exact(rows).zip(x) {
        for (yi, &aij) in y.iter_mut().zip(column) {
            *yi += aij * xj;
        }
    }
}

/// `y += Aᵀ x` for `A` (`x.len() × y.len()`, column-major).
#[inline]
pub(crate) fn mul_transpose_add(a: &[f64], x: &[f64], y: &mut [f64]) {
    let rows = x.len();
    debug_assert_eq!(a.len(), rows * y.len());
    for (column, yj) in a.chunks_exact(rows).zip(y.iter_mut()) {
        *yj += column.iter().zip(x).map(|(aij, xi)| aij * xi).sum::<f64>();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    fn column_major(m: &Mat<f64>) -> Vec<f64> {
        (0..m.ncols())
            .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
            .collect()
    }

    #[test]
    fn kernels_match_faer_products() {
        let a = Mat::from_fn(3, 4, |i, j| (i as f64 + 1.0) * 0.5 - j as f64 * 0.25 + 0.1);
        let x = Mat::from_fn(4, 2, |i, j| (i * 3 + j) as f64 * 0.3 - 1.0);
        let w = Mat::from_fn(3, 1, |i, _| i as f64 - 0.7);
        let (a_s, x_s, w_s) = (column_major(&a), column_major(&x), column_major(&w));
        let mut out = vec![0.0; 3];
        mul_add(&a_s, 3, &x_s[..4], &mut out);
        for (got, want) in out.iter().zip(&column_major(&(&a * &x))[..3]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
        let mut out_t = vec![0.0; 4];
        mul_transpose_add(&a_s, &w_s, &mut out_t);
        let reference = column_major(&(a.transpose() * &w));
        for (got, want) in out_t.iter().zip(&reference) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }
}
